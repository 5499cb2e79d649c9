"""Impact-test analysis of §2.4.2: eq. 2.5 fits of the impact records, Table 2.5.

The records are read from ``data/raw/impact/`` through :mod:`mmlib.data`
(schema and manifest checks) and fitted with
:func:`mmlib.fitting.fit_decaying_sinusoids`; :mod:`mmlib.testbed` is never
imported, so a laboratory record in the same schema is analysed the same way.

Registered here (import from :mod:`mmlib.tabledefs` to populate the registry):

``table_2_5``
    Per configuration I-IV and gauge S1-S4 (and their average ``avg``): the
    two fitted frequencies, damping ratios and r^2, with standard errors, beside
    the printed Table 2.5 frequencies.

:func:`measured_frequencies` returns the ``avg`` rows (for ``table_2_6``'s
``measured_hz``); :func:`impact_claims` returns scorecard rows.

The fit window
--------------
eq. 2.5 describes the free decay, which starts when the pulse has ended and
the on-line gauge average (§2.5.2: 4000 Hz averaged to 100 Hz) no longer holds
samples from the pulse: :func:`free_decay_start` is the first sample at or
after ``impact.duration_s + gauge_average_samples / gauge_sample_rate_hz``
(0.005 s + 0.010 s for the test-bed records, so the fit starts at 0.02 s);
``t >= 0`` when a record lacks those fields.  The window ends with the
record (10 s, §2.4.1).

References
----------
Van Vliet (1997), §2.4.1-2.4.2, eq. 2.5, Figures 2.8-2.9, Table 2.5, §2.5.2.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import pandas as pd

from . import data, thesis
from .fitting import SinusoidFit, fit_decaying_sinusoids
from .tables import register

__all__ = [
    "FIGURE_2_9",
    "ZETA_BOUNDS",
    "R2_FIGURE_2_9",
    "FREQ_RTOL",
    "GaugeFit",
    "free_decay_start",
    "fit_impact_record",
    "impact_records",
    "table_2_5",
    "measured_frequencies",
    "impact_claims",
    "figure_2_9",
]

#: Table 2.5, per-gauge rows: config -> ((S1-S4 mode 1), (S1-S4 mode 2)) in Hz.
#: (Only the ``avg`` rows are in :mod:`mmlib.thesis`; these belong there too.)
#: §2.4.2 / Figure 2.9: the sample fit (configuration IV, gauge S3).
FIGURE_2_9 = dict(config="IV", gauge="S3", r2=0.985, mode1_hz=0.52, mode2_hz=2.82)
R2_FIGURE_2_9 = FIGURE_2_9["r2"]
#: §2.4.2: "damping ratios ... less than 0.06 for the first mode and 0.01 for the second".
ZETA_BOUNDS = (0.06, 0.01)
#: Tolerance of the frequency claims: the truth model was calibrated to the
#: Table 2.5 averages with residuals below 1 % (mmlib.testbed.calibrate); the
#: impact fits recover the truth-model frequencies within 0.001 Hz.
FREQ_RTOL = 0.01
#: Tolerance of the r^2 claim (absolute).
R2_ATOL = 0.01
GAUGES = ("S1", "S2", "S3", "S4")


@dataclass
class GaugeFit:
    """One gauge of one record and its eq. 2.5 fit."""

    record: str
    config: str | None
    gauge: str
    t: np.ndarray
    y: np.ndarray
    fit: SinusoidFit


def free_decay_start(meta: dict) -> float:
    """Earliest time (s) whose gauge sample holds no part of the impact pulse.

    ``impact.duration_s + gauge_average_samples / gauge_sample_rate_hz`` from
    the sidecar (0 for any field that is missing).
    """
    imp = meta.get("impact") or {}
    t_end = float(imp.get("duration_s", 0.0) or 0.0)
    n_avg = meta.get("gauge_average_samples")
    fs_g = meta.get("gauge_sample_rate_hz")
    if n_avg and fs_g:
        t_end += float(n_avg) / float(fs_g)
    return t_end


def fit_impact_record(record: data.Record | str | os.PathLike, gauges=None, *,
                      n_modes: int = 2, manifest=None) -> list[GaugeFit]:
    """Fit eq. 2.5 to every strain gauge of an impact record.

    Parameters
    ----------
    record : Record or path
        A :class:`mmlib.data.Record` or anything :func:`mmlib.data.read_record`
        accepts.
    gauges : list of str, optional
        Default all ``S*_microstrain`` channels of the record.
    n_modes : int, default 2
    manifest : path, optional
        Passed to :func:`mmlib.data.read_record`.

    Returns
    -------
    list of GaugeFit

    Raises
    ------
    mmlib.data.DataError
        For a record that fails the schema or checksum checks.
    ValueError
        From the fit, with the record and gauge prefixed to the message.
    """
    rec = record if isinstance(record, data.Record) else data.read_record(record,
                                                                          manifest=manifest)
    gauges = list(gauges) if gauges is not None else rec.gauges
    if not gauges:
        raise ValueError(f"record {rec.name}: no strain-gauge channels (S*_microstrain)")
    t_all = rec.t
    t0 = free_decay_start(rec.meta)
    sel = t_all >= t0 - 1e-9
    cfg = (rec.meta.get("configuration") or {}).get("config")
    out = []
    for g in gauges:
        y = rec.channel(g)
        try:
            f = fit_decaying_sinusoids(t_all[sel], y[sel], n_modes)
        except ValueError as exc:
            raise ValueError(f"record {rec.name}, gauge {g}: {exc}") from exc
        out.append(GaugeFit(rec.name, cfg, g, t_all, y, f))
    return out


def impact_records() -> dict[str, object]:
    """Sidecars of the impact records under ``data/raw``, by configuration (I-IV)."""
    out = {}
    for p in data.list_records("impact"):
        rec_meta = data.read_record(p, verify=False).meta  # cheap: verified when fitted
        cfg = rec_meta["configuration"].get("config")
        if cfg is not None:
            out[cfg] = p
    return out


@lru_cache(maxsize=None)
def _fits() -> tuple[GaugeFit, ...]:
    recs = impact_records()
    missing = [c for c in thesis.IMPACT_CONFIGS if c not in recs]
    if missing:
        raise FileNotFoundError(f"no impact record for configuration(s) {missing} under "
                                f"{data.paths.DATA_RAW / 'impact'}")
    out = []
    for cfg in thesis.IMPACT_CONFIGS:
        out += fit_impact_record(recs[cfg], GAUGES)
    return tuple(out)


@lru_cache(maxsize=None)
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


def _claim(claim, source, unit, ref, val, ok, note):
    return dict(claim=claim, source=source, unit=unit, thesis=float(ref), reproduced=float(val),
                rel_diff=(float(val) - ref) / abs(ref), verdict="reproduced" if ok else "differs",
                note=note)


def impact_claims() -> list[dict]:
    """Scorecard rows of §2.4.2 (Table 2.5, Figure 2.9, the damping bounds)."""
    t = _table_2_5()
    avg = t[t.gauge == "avg"].set_index("config")
    synth = ("records from the virtual test bed, whose truth model (couplers, SARA mass model) "
             "was calibrated to these Table 2.5 averages (residuals below 1 %): agreement is "
             "expected by "
             "construction and checks the fit, not the thesis; printed to 0.01 Hz; "
             f"tolerance {FREQ_RTOL:.0%}")
    out = []
    for cfg in thesis.IMPACT_CONFIGS:
        for m in (1, 2):
            ref = thesis.TABLE_2_5_AVG_HZ[cfg][m - 1]
            val = float(avg.loc[cfg, f"mode{m}_hz"])
            out.append(_claim(f"Table 2.5 {cfg} avg mode {m} frequency", "Table 2.5", "Hz", ref,
                              val, abs(val / ref - 1) <= FREQ_RTOL, synth))
    fc, fg = FIGURE_2_9["config"], FIGURE_2_9["gauge"]
    row = t[(t.config == fc) & (t.gauge == fg)].iloc[0]
    for m in (1, 2):
        ref = FIGURE_2_9[f"mode{m}_hz"]
        val = float(row[f"mode{m}_hz"])
        out.append(_claim(f"Figure 2.9 ({fc}, {fg}) mode {m} frequency", "§2.4.2", "Hz", ref,
                          val, abs(val / ref - 1) <= FREQ_RTOL, synth))
    cleaner = ("the synthetic gauges are cleaner than the laboratory's (2 microstrain white "
               "noise, no unmodelled dynamics beyond a weak third mode near 8 Hz), so r2 is "
               f"higher; agreement means |diff| <= {R2_ATOL:g}")
    val = float(row.r2)
    out.append(_claim(f"r2 of the eq. 2.5 fit, Figure 2.9 ({fc}, {fg})", "§2.4.2, Figure 2.9",
                      "-", R2_FIGURE_2_9, val, abs(val - R2_FIGURE_2_9) <= R2_ATOL, cleaner))
    g = t[t.gauge != "avg"]
    val = float(g.r2.median())
    out.append(_claim("median r2 of the eq. 2.5 fits, all configurations and gauges",
                      "§2.4.2 ('typical')", "-", R2_FIGURE_2_9, val,
                      abs(val - R2_FIGURE_2_9) <= R2_ATOL,
                      f"16 fits, r2 from {g.r2.min():.4f} to {g.r2.max():.4f}; " + cleaner))
    for m, bound in ((1, ZETA_BOUNDS[0]), (2, ZETA_BOUNDS[1])):
        val = float(g[f"zeta{m}"].max())
        out.append(_claim(f"largest mode-{m} damping ratio of the impact fits", "§2.4.2", "-",
                          bound, val, val < bound,
                          f"thesis: 'less than {bound:g}' (a bound); test-bed damping is "
                          "calibrated to kappa = 0.04 1/s of §6.2, not to these bounds"))
    return out


def figure_2_9(fits: list[GaugeFit], *, title: str | None = None):
    """Figure 2.9-style plot: each gauge's record (dots) and its eq. 2.5 fit (line).

    Parameters
    ----------
    fits : list of GaugeFit
        As returned by :func:`fit_impact_record`.
    title : str, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    n = len(fits)
    fig, axes = plt.subplots(n, 1, figsize=(6.4, 1.9 * n + 0.6), sharex=True, squeeze=False)
    for ax, gf in zip(axes[:, 0], fits):
        f = gf.fit
        sel = gf.t >= f.t_start - 1e-9
        ax.plot(gf.t, gf.y, ".", ms=2.0, color="0.45", label="data")
        ax.plot(gf.t[sel], f.predict(gf.t[sel]), "-", lw=1.0, color="C0", label="eq. 2.5 fit")
        ax.set_ylabel(f"{gf.gauge} (µε)")
        ax.set_title(f"{gf.gauge}: " + ", ".join(f"{fh:.3f} Hz" for fh in f.freq_hz)
                     + ", ζ = " + ", ".join(f"{z:.4f}" for z in f.zeta)
                     + f", $r^2$ = {f.r2:.4f}", fontsize=9, loc="left")
    axes[0, 0].legend(loc="lower right", bbox_to_anchor=(1.0, 1.0), ncol=2, fontsize=8)
    axes[-1, 0].set_xlabel("time after impact (s)")
    rec = fits[0].record if fits else ""
    fig.suptitle(title or f"{rec}: strain gauge data and decaying sinusoid fit (cf. Figure 2.9)",
                 fontsize=10)
    fig.tight_layout()
    return fig
