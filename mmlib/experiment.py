"""Experimental κ from deployment records (thesis Chapter 6).

A deployment record (``data/raw/deployment``, schema in ``data/raw/README.md``)
holds the four strain gauges, the joint angles and the commanded torques from
``t = -5 s``; at ``t = 0`` SARA switches from stiff PD to the damping gains.
Here the link strain energy is computed from the gauges
(:mod:`mmlib.strain`, with the record's ``links`` or, when absent, the design
model's LAURA link), each gauge referenced to its strain zero (an offset term
fitted over the window, :func:`strain_zero`), and κ is fitted to it after the
switch (``event_time_s``) with :func:`mmlib.kappa.fit_decay`.

The analysis reads records through :mod:`mmlib.data` only; it never imports
the test bed.

References
----------
Van Vliet (1997), §6.1-6.2 (procedure, Figure 6.3), §4.4 (κ).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
import pandas as pd

from . import checks, kappa, thesis
from .data import (DataError, Record, event_time, list_records, read_record, require_kind,
                   resolve_record)
from .progress import Progress
from .models import FlexibleLink
from .strain import gauge_strain_energy

__all__ = ["KappaWindow", "KAPPA_WINDOW", "record_strain_energy", "record_links",
           "default_links", "strain_zero", "ZERO_PASSES", "ExperimentKappa",
           "experiment_kappa", "kappa_table", "SATURATED_SHARE", "saturation_share"]

#: Gauge channels of the LAURA-SARA records.
GAUGES = ("S1", "S2", "S3", "S4")


def default_links(gauge_links) -> dict:
    """LAURA's link (design model, :class:`mmlib.models.FlexibleLink`) for every link name.

    Used when a record has no ``links`` field (E = 70.05 GPa, 50 x 6.35 mm, 0.5 m).
    """
    fl = FlexibleLink("link", 0.0, 0.0)
    return {str(name): (fl.E * fl.I, fl.length) for name in gauge_links}


def record_links(rec: Record) -> tuple[dict, bool]:
    """Link geometry of a record: ``({name: (EI_Nm2, flexible_length_m)}, from_record)``.

    From the sidecar field ``links`` when present, else LAURA's link for every
    link that ``gauge_positions`` names (``from_record`` False: the output says so).
    """
    links = rec.meta.get("links")
    if links:
        return ({str(lk["name"]): (float(lk["EI_Nm2"]), float(lk["flexible_length_m"]))
                 for lk in links}, True)
    gp = rec.meta.get("gauge_positions") or {}
    return default_links({str(g["link"]) for g in gp.values()}), False


def _gauges(rec: Record) -> dict:
    """``gauge_positions`` entries of the gauges the record has a strain channel for."""
    gpos = rec.meta.get("gauge_positions")
    if not isinstance(gpos, dict) or not gpos:
        raise DataError(rec.json_path, "gauge_positions",
                        "must name at least one gauge: {name: {link, position_m, "
                        "half_thickness_m}}")
    have = set(rec.gauges)
    unplaced = sorted(have - set(gpos))
    if unplaced:  # a strain channel the energy would silently leave out
        raise DataError(rec.json_path, f"gauge_positions.{unplaced[0]}",
                        f"missing: the record has a strain channel {unplaced[0]}_microstrain "
                        "but no position for it (give its link, position_m and half_thickness_m)")
    used = {g: gpos[g] for g in gpos if g in have}
    if not used:
        raise DataError(rec.json_path, "gauge_positions",
                        f"names gauges {sorted(gpos)} but the record has no channel "
                        f"NAME_microstrain for any of them (channels: {', '.join(rec.channels)})")
    return used


def record_strain_energy(rec: Record, link: FlexibleLink | None = None, *,
                         zero: dict | None = None) -> np.ndarray:
    """Link strain energy ``V(t)`` (J) of a record from its strain gauges.

    Parameters
    ----------
    rec : Record
    link : FlexibleLink, optional
        One link section for every link (overrides the record's ``links``).
        Default: the record's ``links``, or LAURA's (:func:`record_links`).
    zero : dict, optional
        Gauge name -> strain zero (microstrain) subtracted before squaring
        (:func:`strain_zero`); default none (the strain as recorded).

    Raises
    ------
    DataError
        For a record without usable gauges (field ``gauge_positions``).
    ValueError
        For a gauge on an unknown link or outside its flexible length.
    """
    gauges = _gauges(rec)
    zero = zero or {}
    strain = {g: rec.channel(f"{g}_microstrain") - float(zero.get(g, 0.0)) for g in gauges}
    if link is not None:
        return gauge_strain_energy(strain, gauges, link.E * link.I, link.length)
    links, _ = record_links(rec)
    return gauge_strain_energy(strain, gauges, links=links)


@dataclass(frozen=True)
class KappaWindow:
    """Fit window of the experimental κ.

    Attributes
    ----------
    t_start : float
        Start of the fit (s after the event: the switch at ``event_time_s``).
    t_end : float or None
        End of the fit (s after the event; default: end of the record).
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
    strain_zero : {"fit", "none"}
        How the strain zero of each gauge is found before squaring (§4.4: V is
        the energy of the vibration about the equilibrium, so a constant gauge
        offset must not enter it).  ``"fit"`` (default): an offset term fitted
        per gauge over the window, see :func:`strain_zero`; ``"none"``: the
        strain as recorded (a gauge offset ``c`` then adds ``2 c eps + c^2``
        terms to ``V`` and biases κ).
    clip_run : int or None
        Refuse a record whose gauge holds its extreme this many samples in a
        row inside the window (saturation, as :func:`mmlib.fitting.fit_decaying_sinusoids`).
    """

    t_start: float = 0.0
    t_end: float | None = None
    method: str = "sine2"
    offset: bool = True
    peak_search: float = 3.0
    strain_zero: str = "fit"
    clip_run: int | None = 5

    def __post_init__(self):
        if self.strain_zero not in ("fit", "none"):
            raise ValueError(f"strain_zero must be 'fit' or 'none', got {self.strain_zero!r}")

    def describe(self) -> str:
        """One line with the window's values (for ``--help`` and reports)."""
        end = "the end of the record" if self.t_end is None else f"{self.t_end:g} s"
        return (f"fit from the largest V within {self.peak_search:g} s of t = {self.t_start:g} s "
                f"after event_time_s to {end}, method {self.method!r}, constant floor "
                f"{'on' if self.offset else 'off'}, strain zero {self.strain_zero!r}, "
                f"clipped gauges refused (run {self.clip_run})")


#: The compendium's fit window of the experimental κ (Chapter 6 tables, ``python -m mmlib
#: kappa``): from the largest strain energy within 3 s of t = 1 s after the switch, so that
#: the transient the gain switch excites in the faster modes (a few Hz and up) has decayed
#: and the fit sees a decay; notebook 06 shows other start times.
KAPPA_WINDOW = KappaWindow(t_start=1.0)

#: Refinement passes of :func:`strain_zero` after the first zero.
ZERO_PASSES = 2
#: Length (s) of the record's end whose mean is the fall-back first zero.
ZERO_TAIL_S = 2.0


def strain_zero(t: np.ndarray, strain: dict, kappa_per_s: float, freq_hz: float) -> dict:
    """Refine each gauge's strain zero with an offset term (one pass of :func:`strain_zero`).

    Over the window ``t``, each gauge's strain (already less its current zero)
    is fitted by linear least squares with
    ``delta + exp(-kappa tau / 2) (p cos w tau + q sin w tau)``, ``tau = t - t[0]``,
    ``w = 2 pi freq_hz``: the strain of the mode whose energy decays at κ
    (amplitude at κ/2) about a constant; ``delta`` is the correction.

    Returns
    -------
    dict
        Gauge -> ``delta`` (microstrain).

    Raises
    ------
    ValueError
        When the window cannot separate a constant from the decaying
        oscillation (fewer than one cycle, or a decay so fast that the
        oscillation's mean over the window is not small).
    """
    tau = t - t[0]
    w = 2 * np.pi * freq_hz
    e = np.exp(-0.5 * kappa_per_s * tau)
    B = np.column_stack([np.ones_like(tau), e * np.cos(w * tau), e * np.sin(w * tau)])
    Bn = B / np.linalg.norm(B, axis=0)
    sv = np.linalg.svd(Bn, compute_uv=False)
    if sv[-1] / sv[0] < 1e-3 or w * tau[-1] < 2 * np.pi:
        raise ValueError("cannot estimate the strain zero: the fit window does not separate a "
                         "constant from the decaying vibration (record too short after the event)")
    out = {}
    for g, y in strain.items():
        coef, *_ = np.linalg.lstsq(B, y, rcond=None)
        out[g] = float(coef[0])
    return out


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
        or ``"refused"``.
    reason : str
        Why the record was refused (empty otherwise).
    strain_zero_microstrain : dict
        Gauge -> the strain zero subtracted (empty with ``strain_zero="none"``).
    links_from_record : bool
        False when the record has no ``links`` and LAURA's were used.
    """

    kappa: float
    stderr: float
    r2: float
    freq_hz: float
    flag: str
    reason: str = ""
    strain_zero_microstrain: dict = field(default_factory=dict)
    links_from_record: bool = True

    @property
    def refused(self) -> bool:
        return self.flag == "refused"


def _refused(reason: str, links_from_record: bool = True) -> ExperimentKappa:
    return ExperimentKappa(np.nan, np.nan, np.nan, np.nan, "refused", reason,
                           links_from_record=links_from_record)


def experiment_kappa(rec: Record, window: KappaWindow = KappaWindow()) -> ExperimentKappa:
    """Fit κ to the strain energy of a deployment record after the switch (§6.2, eq. 4.18).

    Times are taken from the event ``event_time_s`` (the gain switch; 0 when
    absent).  The gauges are checked in the window (clipped or constant:
    refused), their zero is found as ``window.strain_zero`` says (see
    :func:`strain_zero`: the window mean, or the mean of the last
    :data:`ZERO_TAIL_S` s if V less the window mean cannot be fitted, then
    :data:`ZERO_PASSES` passes of
    an offset term fitted with the κ and frequency of the previous fit, so a
    constant offset of any size leaves κ unchanged), and κ is fitted with
    :func:`mmlib.kappa.fit_decay`.

    Raises
    ------
    DataError
        For a record that is not a deployment, has no usable gauges, or whose
        ``event_time_s`` lies outside its time stamps.
    """
    require_kind(rec, "deployment", "kappa")
    gauges = _gauges(rec)
    links, from_record = record_links(rec)
    te = event_time(rec, window.t_start)
    t = rec.t - te
    t_end = t[-1] if window.t_end is None else window.t_end
    zsel = (t >= window.t_start) & (t <= t_end)
    raw = {g: rec.channel(f"{g}_microstrain") for g in gauges}
    for g, y in raw.items():
        yw = y[zsel]
        if yw.size and np.ptp(yw) == 0:
            return _refused(f"gauge {g} is constant in the fit window (a dead or "
                            "disconnected gauge)", from_record)
        try:
            checks.check_clipped(yw, window.clip_run, what=f"gauge {g}")
        except ValueError as exc:
            return _refused(str(exc), from_record)

    def fit(zero):
        try:
            V = gauge_strain_energy({g: raw[g] - zero.get(g, 0.0) for g in gauges}, gauges,
                                    links=links)
        except ValueError as exc:
            raise DataError(rec.json_path, "gauge_positions", str(exc)) from exc
        t0 = window.t_start
        if window.peak_search > 0:
            sel = (t >= t0) & (t <= t0 + window.peak_search)
            if sel.any():
                t0 = float(t[sel][np.argmax(V[sel])])
        return kappa.fit_decay(t, V, t_start=t0, t_end=t_end, method=window.method,
                               offset=window.offset)

    zero: dict = {}
    try:
        if window.strain_zero == "fit":
            # first zero: the window mean, or (if V less it cannot be fitted: a fast decay
            # whose mean is not small) the mean of the last ZERO_TAIL_S s; both move with a
            # constant offset, so the result does not depend on it
            tz = t[zsel]
            tail = tz >= tz[-1] - ZERO_TAIL_S
            try:
                zero = {g: float(np.mean(y[zsel])) for g, y in raw.items()}
                f = fit(zero)
            except ValueError:
                zero = {g: float(np.mean(y[zsel][tail])) for g, y in raw.items()}
                f = fit(zero)
            for _ in range(ZERO_PASSES):
                d = strain_zero(tz, {g: raw[g][zsel] - zero[g] for g in gauges}, f.kappa,
                                f.freq_hz)
                zero = {g: zero[g] + d[g] for g in gauges}
                f = fit(zero)
        else:
            f = fit(zero)
    except ValueError as exc:
        if isinstance(exc, DataError):
            raise
        return _refused(str(exc), from_record)
    flag = "ok"
    if f.r2 < 0.8:
        flag = "low r2"
    elif f.stderr > 0.2 * abs(f.kappa):
        flag = "uncertain"
    return ExperimentKappa(f.kappa, f.stderr, f.r2, f.freq_hz, flag, "", zero, from_record)


def kappa_table(records: Sequence | None = None,
                window: KappaWindow | Sequence[KappaWindow] = KappaWindow(), *,
                series: str | None = None, progress=None) -> pd.DataFrame:
    """κ of many deployment records (default: all under ``data/raw/deployment``).

    Parameters
    ----------
    records : sequence of path or Record, optional
    window : KappaWindow or sequence of KappaWindow
        The fit window.  Several windows (a window-sensitivity study, §6.2) are fitted
        on each record as it is read, so the records are read once: the table then has
        one row per record and window, the window's start in ``window_t_start_s``.
    series : str, optional
        Only the records of this series (the sidecar's ``configuration.series``,
        ``"grid"`` when absent), e.g. ``"grid"`` for the §6.1 grid; default all.
    progress : file-like or False, optional
        Where progress lines go (default the terminal, :func:`mmlib.progress.terminal`);
        ``False`` for none.

    Returns
    -------
    DataFrame
        ``record, laura2_deg, theta_s1_deg, theta_s2_deg, method, series, kappa_per_s,
        kappa_stderr, fit_r2, freq_hz, flag``, the saturation shares of
        :func:`saturation_share` and ``saturated`` (``sat_after_share`` above
        :data:`SATURATED_SHARE`: the decay is not the linear κ the maps predict).
        ``series`` is the sidecar's ``configuration.series`` (which experiments
        the record belongs to, e.g. ``"grid"``, ``"special"``, ``"full"``,
        ``"undecoupled"``); a record without the field counts as ``"grid"``.
    """
    paths = list_records("deployment") if records is None else list(records)
    several = not isinstance(window, KappaWindow)
    windows = list(window) if several else [window]
    rows = []
    bar = Progress("kappa: records", len(paths), stream=progress, every=50)
    for p in paths:
        if series is not None and not isinstance(p, Record) and _sidecar_series(p) not in (
                None, series):
            bar.step()  # another series: its data are not read (a sidecar that does not say
            continue    # is read in full below and refused there, naming the field)
        rec = p if isinstance(p, Record) else read_record(p)
        cfg = _table_configuration(rec)
        bar.step()
        if series is not None and cfg["series"] != series:
            continue
        sat = saturation_share(rec)
        for w in windows:
            r = experiment_kappa(rec, w)
            rows.append(dict(record=rec.meta["record_id"],
                             **({"window_t_start_s": w.t_start} if several else {}),
                             laura2_deg=float(cfg["theta_L2_deg"]),
                             theta_s1_deg=float(cfg["theta_S1_deg"]),
                             theta_s2_deg=float(cfg["theta_S2_deg"]), method=cfg["method"],
                             series=cfg["series"],
                             kappa_per_s=r.kappa, kappa_stderr=r.stderr, fit_r2=r.r2,
                             freq_hz=r.freq_hz,
                             flag=f"refused: {r.reason}" if r.refused else r.flag, **sat,
                             saturated=bool(sat["sat_after_share"] > SATURATED_SHARE)))  # NaN: False
    return pd.DataFrame(rows)


def _sidecar_series(path) -> str | None:
    """The ``configuration.series`` of the sidecar of ``path`` (``"grid"`` when absent), read
    without the record's data; None where the sidecar does not say it plainly (not found, not
    readable JSON, no ``configuration`` object, a series that is not a string)."""
    try:
        _, json_path = resolve_record(path)
        meta = json.loads(json_path.read_text(encoding="utf-8"))
    except (DataError, OSError, UnicodeDecodeError, ValueError):
        return None
    cfg = meta.get("configuration") if isinstance(meta, dict) else None
    if not isinstance(cfg, dict):
        return None
    v = cfg.get("series") or "grid"
    return v if isinstance(v, str) else None


def _table_configuration(rec: Record) -> dict:
    """The sidecar's ``configuration`` fields :func:`kappa_table` needs, checked.

    Raises :class:`mmlib.data.DataError` naming the file and the field when one is
    missing or of the wrong type; ``series`` defaults to ``"grid"``.
    """
    cfg = rec.meta.get("configuration")
    if not isinstance(cfg, dict):
        raise DataError(rec.json_path, "configuration", "an object is needed for a kappa table")
    for name in ("theta_L2_deg", "theta_S1_deg", "theta_S2_deg"):
        v = cfg.get(name)
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise DataError(rec.json_path, f"configuration.{name}",
                            f"a number is needed for a kappa table, got {v!r}")
    for name, default in (("method", None), ("series", "grid")):
        v = cfg.get(name, default)
        if v is None and default is not None:
            v = default
        if not isinstance(v, str) or not v:
            raise DataError(rec.json_path, f"configuration.{name}",
                            f"a non-empty string is needed for a kappa table, got {v!r}")
    return dict(cfg, series=cfg.get("series") or "grid")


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
        torque at its limit; ``sat_after_S1_share``: the same for S1 alone.  NaN
        for a record without the three torque channels.

    References
    ----------
    Van Vliet (1997), Table 2.1, §6.1.
    """
    f = rec.frame
    names = [f"tau_{j}_Nm" for j in ("S1", "S2", "S3")]
    if any(n not in f for n in names):  # a record without torque channels: not known
        return dict(sat_before_S1_share=np.nan, sat_after_share=np.nan,
                    sat_after_S1_share=np.nan)
    t = rec.t - rec.event_time_s  # the switch is the record's event (event_time_s)
    at = np.column_stack([np.abs(f[f"tau_{j}_Nm"].to_numpy()) >= lim * (1 - rtol)
                          for j, lim in zip(("S1", "S2", "S3"), limits)])
    before = (t >= hold[0]) & (t < hold[1])
    after = t >= hold[1]
    return dict(sat_before_S1_share=float(at[before, 0].mean()),
                sat_after_share=float(at[after].any(axis=1).mean()),
                sat_after_S1_share=float(at[after, 0].mean()))

