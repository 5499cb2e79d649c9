"""Experimental κ from deployment records (thesis Chapter 6).

A deployment record (``data/raw/deployment``, schema in ``data/raw/README.md``)
holds the four strain gauges, the joint angles and the commanded torques from
``t = -5 s``; at ``t = 0`` SARA switches from stiff PD to the damping gains.
Here the link strain energy is computed from the gauges
(:mod:`mmlib.strain`, with the design model's link stiffness) and κ is
fitted to it after the switch with :func:`mmlib.kappa.fit_decay`.

The analysis reads records through :mod:`mmlib.data` only; it never imports
the test bed.

References
----------
Van Vliet (1997), §6.1-6.2 (procedure, Figure 6.3), §4.4 (κ).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
import pandas as pd

from . import kappa, thesis
from .data import Record, list_records, read_record
from .progress import Progress
from .models import FlexibleLink
from .strain import gauge_strain_energy

__all__ = ["KappaWindow", "KAPPA_WINDOW", "record_strain_energy", "ExperimentKappa",
           "experiment_kappa", "kappa_table"]

#: Gauge channels of a record.
GAUGES = ("S1", "S2", "S3", "S4")


def record_strain_energy(rec: Record, link: FlexibleLink | None = None) -> np.ndarray:
    """Link strain energy ``V(t)`` (J) of a record from its four gauges.

    Parameters
    ----------
    rec : Record
    link : FlexibleLink, optional
        Link section and stiffness (default: the design model's LAURA link,
        E = 70.05 GPa, 50 x 6.35 mm, 0.5 m).
    """
    fl = link or FlexibleLink("link", 0.0, 0.0)
    gpos = rec.meta.get("gauge_positions")
    if not isinstance(gpos, dict):
        raise ValueError(f"{rec.path}: field 'gauge_positions' missing or not an object")
    strain = {g: rec.channel(f"{g}_microstrain") for g in GAUGES if g in gpos}
    return gauge_strain_energy(strain, {g: gpos[g] for g in strain}, fl.E * fl.I, fl.length)


@dataclass(frozen=True)
class KappaWindow:
    """Fit window of the experimental κ.

    Attributes
    ----------
    t_start : float
        Start of the fit (s after the switch at t = 0).
    t_end : float or None
        End of the fit (default: end of the record).
    method : str
        :func:`mmlib.kappa.fit_decay` method.
    offset : bool
        Fit a constant floor (gauge noise puts a positive bias into ``V``).
    peak_search : float
        The fit starts at the largest ``V`` within ``peak_search`` seconds of
        ``t_start`` (0 disables).  After the switch the new gains can keep
        pumping energy between SARA and the structure for a moment, so ``V``
        may still *rise* at ``t_start``; eq. 4.18 describes the decay that
        follows, which starts at that peak.
    """

    t_start: float = 0.0
    t_end: float | None = None
    method: str = "sine2"
    offset: bool = True
    peak_search: float = 3.0


#: The compendium's fit window of the experimental κ (Chapter 6 tables, ``python -m mmlib
#: kappa``): from the largest strain energy within 3 s of t = 1 s after the switch, so that
#: the transient the gain switch excites in the faster modes (a few Hz and up) has decayed
#: and the fit sees a decay; notebook 06 shows other start times.
KAPPA_WINDOW = KappaWindow(t_start=1.0)


@dataclass
class ExperimentKappa:
    """κ of one record with its quality.

    Attributes
    ----------
    kappa, stderr : float
        1/s (NaN when the fit refuses the record).
    r2 : float
        Goodness of the fit.
    freq_hz : float
        The dominant vibration frequency (``V`` oscillates at twice it).
    flag : str
        ``"ok"``; ``"low r2"`` (r2 < 0.8); ``"uncertain"`` (stderr > 20 % of κ);
        or the fit's refusal message.
    """

    kappa: float
    stderr: float
    r2: float
    freq_hz: float
    flag: str


def experiment_kappa(rec: Record, window: KappaWindow = KappaWindow()) -> ExperimentKappa:
    """Fit κ to the strain energy of a deployment record after the switch (§6.2)."""
    V = record_strain_energy(rec)
    t = rec.t
    t_end = t[-1] if window.t_end is None else window.t_end
    t0 = window.t_start
    if window.peak_search > 0:
        sel = (t >= t0) & (t <= t0 + window.peak_search)
        if sel.any():
            t0 = float(t[sel][np.argmax(V[sel])])
    try:
        f = kappa.fit_decay(t, V, t_start=t0, t_end=t_end, method=window.method,
                            offset=window.offset)
    except ValueError as exc:
        return ExperimentKappa(np.nan, np.nan, np.nan, np.nan, f"refused: {exc}")
    flag = "ok"
    if f.r2 < 0.8:
        flag = "low r2"
    elif f.stderr > 0.2 * abs(f.kappa):
        flag = "uncertain"
    return ExperimentKappa(f.kappa, f.stderr, f.r2, f.freq_hz, flag)


def kappa_table(records: Sequence | None = None, window: KappaWindow = KappaWindow(), *,
                progress=None) -> pd.DataFrame:
    """κ of many deployment records (default: all under ``data/raw/deployment``).

    Parameters
    ----------
    records : sequence of path or Record, optional
    window : KappaWindow
    progress : file-like or False, optional
        Where progress lines go (default the terminal, :func:`mmlib.progress.terminal`);
        ``False`` for none.

    Returns
    -------
    DataFrame
        ``record, laura2_deg, theta_s1_deg, theta_s2_deg, method, kappa_per_s,
        kappa_stderr, fit_r2, freq_hz, flag``, the saturation shares of
        :func:`saturation_share` and ``saturated`` (``sat_after_share`` above
        :data:`SATURATED_SHARE`: the decay is not the linear κ the maps predict).
    """
    paths = list_records("deployment") if records is None else list(records)
    rows = []
    bar = Progress("kappa: records", len(paths), stream=progress, every=50)
    for p in paths:
        rec = p if isinstance(p, Record) else read_record(p)
        cfg = rec.meta["configuration"]
        r = experiment_kappa(rec, window)
        sat = saturation_share(rec)
        rows.append(dict(record=rec.meta["record_id"], laura2_deg=float(cfg["theta_L2_deg"]),
                         theta_s1_deg=float(cfg["theta_S1_deg"]),
                         theta_s2_deg=float(cfg["theta_S2_deg"]), method=cfg["method"],
                         kappa_per_s=r.kappa, kappa_stderr=r.stderr, fit_r2=r.r2,
                         freq_hz=r.freq_hz, flag=r.flag, **sat,
                         saturated=bool(sat["sat_after_share"] > SATURATED_SHARE)))
        bar.step()
    return pd.DataFrame(rows)


#: Share of samples after the switch with a SARA torque at its limit above which a
#: record's decay is flagged ``saturated`` (a saturated decay is not linear).
SATURATED_SHARE = 0.05


def saturation_share(rec: Record, limits: Sequence[float] = thesis.SARA_MAX_TORQUE_NM, *,
                     hold: Sequence[float] = thesis.DEPLOY_HOLD_S, rtol: float = 1e-6) -> dict:
    """Share of recorded samples with a SARA torque at its Table 2.1 limit.

    Parameters
    ----------
    rec : Record
        A deployment record with channels ``tau_S1_Nm``, ``tau_S2_Nm``, ``tau_S3_Nm``.
    limits : sequence of float
        Maximum torques (Nm), Table 2.1.
    hold : (float, float)
        The stiff-PD hold after the LAURA motion, ending at the switch to the
        damping gains (s, §6.1).
    rtol : float
        A torque within this fraction of its limit counts as at the limit.

    Returns
    -------
    dict
        ``sat_before_S1_share``: share of the hold with ``|tau_S1|`` at its limit;
        ``sat_after_share``: share of the samples after the switch with any SARA
        torque at its limit; ``sat_after_S1_share``: the same for S1 alone.

    References
    ----------
    Van Vliet (1997), Table 2.1, §6.1.
    """
    f = rec.frame
    t = rec.t
    at = np.column_stack([np.abs(f[f"tau_{j}_Nm"].to_numpy()) >= lim * (1 - rtol)
                          for j, lim in zip(("S1", "S2", "S3"), limits)])
    before = (t >= hold[0]) & (t < hold[1])
    after = t >= hold[1]
    return dict(sat_before_S1_share=float(at[before, 0].mean()),
                sat_after_share=float(at[after].any(axis=1).mean()),
                sat_after_S1_share=float(at[after, 0].mean()))


__all__ += ["SATURATED_SHARE", "saturation_share"]
