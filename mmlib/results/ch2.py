"""Chapter 2 tables: the impact tests (Table 2.5) and the model's frequencies (Table 2.6).

Registered tables
-----------------
``table_2_5``
    Per configuration I-IV and gauge S1-S4 (and their average ``avg``): the two
    eq. 2.5 fits' frequencies, damping ratios and r^2, with standard errors,
    beside the printed Table 2.5 frequencies (:mod:`mmlib.impact`).
``table_2_6``
    Predicted (rigid and compliant joints) against measured frequencies.

Scorecard groups ``ch2.table_2_5`` (§2.4.2: Table 2.5, Figure 2.9, the damping
bounds) and ``ch2.table_2_6``.

References
----------
Van Vliet (1997), §2.4.1-2.4.4, eq. 2.5, Figures 2.8-2.9, Tables 2.5-2.6.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import pandas as pd

from .. import impact, paths, thesis
from ..impact import GAUGES
from ..modal import modes
from ..models import laura_sara
from ..cache import cached
from .registry import register
from .scorecard import agrees, claim, claims_group

__all__ = ["table_2_5", "table_2_6", "measured_frequencies"]


def _pct(new, ref):
    return 100.0 * (np.asarray(new, float) / np.asarray(ref, float) - 1.0)


@lru_cache(maxsize=None)
def _fits() -> tuple[impact.GaugeFit, ...]:
    recs = impact.impact_records()
    missing = [c for c in thesis.IMPACT_CONFIGS if c not in recs]
    if missing:
        raise FileNotFoundError(f"no impact record for configuration(s) {missing} under "
                                f"{paths.DATA_RAW / 'impact'}")
    out = []
    for cfg in thesis.IMPACT_CONFIGS:
        out += impact.fit_impact_record(recs[cfg], GAUGES)
    return tuple(out)


@cached
def _table_2_5() -> pd.DataFrame:
    rows = []
    fits = _fits()
    for cfg in thesis.IMPACT_CONFIGS:
        sub = [g for g in fits if g.config == cfg]
        for j, g in enumerate(sub):
            f = g.fit
            rows.append(dict(config=cfg, gauge=g.gauge, mode1_hz=f.freq_hz[0],
                             mode2_hz=f.freq_hz[1], zeta1=f.zeta[0], zeta2=f.zeta[1], r2=f.r2,
                             mode1_se_hz=f.freq_stderr_hz[0], mode2_se_hz=f.freq_stderr_hz[1],
                             decay1_per_s=f.decay_per_s[0], decay2_per_s=f.decay_per_s[1],
                             thesis_mode1_hz=thesis.TABLE_2_5_GAUGES_HZ[cfg][0][GAUGES.index(g.gauge)],
                             thesis_mode2_hz=thesis.TABLE_2_5_GAUGES_HZ[cfg][1][GAUGES.index(g.gauge)],
                             record=g.record))
        d = pd.DataFrame(rows[-len(sub):])
        avg = {c: float(d[c].mean()) for c in ("mode1_hz", "mode2_hz", "zeta1", "zeta2", "r2",
                                               "decay1_per_s", "decay2_per_s")}
        for c in ("mode1_se_hz", "mode2_se_hz"):  # of the mean, gauges independent
            avg[c] = float(np.sqrt(np.sum(d[c] ** 2)) / len(d))
        rows.append(dict(config=cfg, gauge="avg", **avg,
                         thesis_mode1_hz=thesis.TABLE_2_5_AVG_HZ[cfg][0],
                         thesis_mode2_hz=thesis.TABLE_2_5_AVG_HZ[cfg][1],
                         record=sub[0].record))
    cols = ["config", "gauge", "mode1_hz", "mode2_hz", "zeta1", "zeta2", "r2", "mode1_se_hz",
            "mode2_se_hz", "decay1_per_s", "decay2_per_s", "thesis_mode1_hz", "thesis_mode2_hz",
            "record"]
    return pd.DataFrame(rows, columns=cols)


@register("table_2_5", description="Table 2.5: eq. 2.5 fits of the impact records "
          "(frequencies, damping ratios, r2 per gauge and avg) beside the printed frequencies")
def table_2_5() -> pd.DataFrame:
    """Table 2.5 from the impact records, with the printed frequencies beside.

    Columns ``config, gauge`` (S1-S4, ``avg``), ``mode1_hz, mode2_hz`` (damped
    frequencies ``omega/2 pi``), ``zeta1, zeta2``, ``r2``, the standard errors
    ``mode1_se_hz, mode2_se_hz`` (of the mean for ``avg``, gauges taken as
    independent), the decay rates ``decay1_per_s, decay2_per_s`` (``k`` of
    eq. 2.5), the printed ``thesis_mode1_hz, thesis_mode2_hz`` and the
    ``record``.  ``avg`` is the mean over the four gauges.
    """
    return _table_2_5().copy()


def measured_frequencies() -> pd.DataFrame:
    """The ``avg`` rows of :func:`table_2_5`, indexed by configuration (I-IV).

    ``measured_frequencies().loc[cfg, "mode1_hz"]`` is the measured mode-1
    frequency of Table 2.6.
    """
    t = _table_2_5()
    return t[t.gauge == "avg"].set_index("config").drop(columns="gauge").copy()


@lru_cache(maxsize=None)
def _table_2_6() -> pd.DataFrame:
    measured = measured_frequencies()
    rows = []
    for cfg, (tL2, tS1) in thesis.IMPACT_CONFIGS.items():
        f = {j: modes(laura_sara(tL2, tS1, joints=j, sara="locked")).freq_hz[:2]
             for j in ("rigid", "compliant")}
        for k in (0, 1):
            meas = float(measured.loc[cfg, f"mode{k + 1}_hz"])
            printed = thesis.TABLE_2_5_AVG_HZ[cfg][k]
            rows.append(dict(config=cfg, mode=k + 1, measured_hz=meas,
                             rigid_hz=f["rigid"][k], rigid_error_pct=_pct(f["rigid"][k], meas),
                             compliant_hz=f["compliant"][k],
                             compliant_error_pct=_pct(f["compliant"][k], meas),
                             thesis_measured_hz=printed,
                             rigid_error_vs_thesis_pct=_pct(f["rigid"][k], printed),
                             compliant_error_vs_thesis_pct=_pct(f["compliant"][k], printed)))
    return pd.DataFrame(rows)


@register("table_2_6", description="Table 2.6: predicted (rigid / compliant joints) vs "
          "measured frequencies, SARA locked, configurations I-IV")
def table_2_6() -> pd.DataFrame:
    """Table 2.6 of the thesis, recomputed.

    ``measured_hz`` is the average over the four gauges of the two-mode fits of
    the impact records (``table_2_5``; the records come from the virtual test
    bed); errors are ``100 (predicted / measured - 1)``.  The ``*_vs_thesis``
    columns measure against the printed Table 2.5 averages instead, for
    comparison with the thesis's error columns and §2.4.4.
    """
    return _table_2_6().copy()


@claims_group("ch2.table_2_5", evidence="test bed")
def table_2_5_claims() -> list[dict]:
    """Scorecard rows of §2.4.2 (Table 2.5, Figure 2.9, the damping bounds).

    All measured on the virtual test bed's records (evidence ``test bed``); the
    frequencies agree by construction (the truth model was calibrated to them).
    """
    t = _table_2_5()
    avg = t[t.gauge == "avg"].set_index("config")
    synth = ("records from the virtual test bed, whose truth model (couplers, SARA mass model) "
             "was calibrated to these Table 2.5 averages (residuals below 1 %): agreement is "
             "expected by construction and checks the fit, not the thesis; printed to 0.01 Hz")
    out = []
    for cfg in thesis.IMPACT_CONFIGS:
        for m in (1, 2):
            out.append(claim(f"Table 2.5 {cfg} avg mode {m} frequency", "Table 2.5", "Hz",
                             thesis.TABLE_2_5_AVG_HZ[cfg][m - 1],
                             float(avg.loc[cfg, f"mode{m}_hz"]), quantity="frequency",
                             note=synth, evidence="by construction"))
    f29 = thesis.FIGURE_2_9
    fc, fg = f29["config"], f29["gauge"]
    row = t[(t.config == fc) & (t.gauge == fg)].iloc[0]
    for m in (1, 2):
        out.append(claim(f"Figure 2.9 ({fc}, {fg}) mode {m} frequency", "§2.4.2", "Hz",
                         f29[f"mode{m}_hz"], float(row[f"mode{m}_hz"]), quantity="frequency",
                         note=synth, evidence="by construction"))
    cleaner = ("the synthetic gauges are cleaner than the laboratory's (2 microstrain white "
               "noise, no unmodelled dynamics beyond a weak third mode near 8 Hz), so r2 is "
               "higher")
    out.append(claim(f"r2 of the eq. 2.5 fit, Figure 2.9 ({fc}, {fg})", "§2.4.2, Figure 2.9",
                     "-", f29["r2"], float(row.r2), quantity="fit_r2", note=cleaner))
    g = t[t.gauge != "avg"]
    out.append(claim("median r2 of the eq. 2.5 fits, all configurations and gauges",
                     "§2.4.2 ('typical')", "-", f29["r2"], float(g.r2.median()),
                     quantity="fit_r2",
                     note=f"16 fits, r2 from {g.r2.min():.4f} to {g.r2.max():.4f}; " + cleaner))
    for m, bound in zip((1, 2), thesis.IMPACT_ZETA_BOUNDS):
        out.append(claim(f"largest mode-{m} damping ratio of the impact fits", "§2.4.2", "-",
                         bound, float(g[f"zeta{m}"].max()), kind="bound",
                         note=f"thesis: 'less than {bound:g}' (a bound); test-bed damping is "
                         "calibrated to kappa = 0.04 1/s of §6.2, not to these bounds"))
    return out


@claims_group("ch2.table_2_6")
def table_2_6_claims() -> list[dict]:
    """Scorecard rows of Table 2.6 (the design model's frequencies, SARA locked)."""
    out = []
    t26 = _table_2_6().set_index(["config", "mode"])
    for (cfg, mode), ref in thesis.TABLE_2_6.items():
        for col, key in (("rigid_hz", "rigid"), ("compliant_hz", "compliant")):
            val = float(t26.loc[(cfg, mode), col])
            note, misprint = "", False
            if (cfg, mode, key) == ("II", 2, "rigid"):
                implied = ref["meas"] * (1 + ref["rigid_err"] / 100)
                note = (f"likely misprint: the printed error {ref['rigid_err']}% with measured "
                        f"{ref['meas']} Hz implies {implied:.3f} Hz, not {ref[key]} Hz")
                misprint = agrees(round(implied, 3), val, "frequency")
            out.append(claim(f"Table 2.6 {cfg} mode {mode} {key}", "Table 2.6", "Hz", ref[key],
                             val, quantity="frequency", misprint=misprint, note=note))
    return out
