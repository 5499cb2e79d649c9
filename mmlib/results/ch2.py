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

import pandas as pd

from .. import thesis
from ..studies.chapter2 import impact_fit_table, measured_frequencies, model_frequencies
from .registry import register
from .scorecard import agrees, claim, claims_group

__all__ = ["table_2_5", "table_2_6", "measured_frequencies"]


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
    return impact_fit_table().copy()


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
    return model_frequencies().copy()


@claims_group("ch2.table_2_5", evidence="test bed")
def table_2_5_claims() -> list[dict]:
    """Scorecard rows of §2.4.2 (Table 2.5, Figure 2.9, the damping bounds).

    All measured on the virtual test bed's records (evidence ``test bed``); the
    frequencies agree by construction (the truth model was calibrated to them).
    """
    t = impact_fit_table()
    avg = t[t.gauge == "avg"].set_index("config")
    synth = ("records from the virtual test bed, whose truth model (couplers, SARA mass model) "
             "was calibrated to these Table 2.5 averages (residuals within 1.1 %): agreement is "
             "expected by construction and checks the fit, not the thesis; printed to 0.01 Hz")
    out = []
    for cfg in thesis.IMPACT_CONFIGS:
        for m in (1, 2):
            out.append(claim(f"Table 2.5 {cfg} avg mode {m} frequency", "Table 2.5", "Hz",
                             thesis.TABLE_2_5_AVG_HZ[cfg][m - 1],
                             float(avg.loc[cfg, f"mode{m}_hz"]), quantity="frequency",
                             note=synth, evidence="by construction", key="Table 2.5"))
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
    t26 = model_frequencies().set_index(["config", "mode"])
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
                             val, quantity="frequency", misprint=misprint, note=note,
                             key="Table 2.6"))
    return out
