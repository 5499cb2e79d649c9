"""Damping performance studies: κ over configurations, maps, correlations (Chapter 5).

For a manipulator family (VS1-VS4 over the link angle, OLS over the SARA
shoulder and elbow angles) this module computes, per configuration and
method (``pped_a``, ``pped_b``, ``im``):

* κ from the closed-loop poles (the readings ``"first_mode"``, the pole
  carrying the locked first mode, and ``"slowest_strain"`` of
  :data:`mmlib.kappa.READINGS`);
* κ from the simulated strain-energy history after the release from the
  standard base deflection ``q_b0 = [1 cm, 0]`` (§5.1.2), fitted over a stated
  window (the reading ``"time_history"``);
* the change of the dominant frequency and mode shape under the IM
  compliance (Figures 5.3, 5.6, 5.11, 5.16);
* the three prediction maps on the same configurations.

References
----------
Van Vliet (1997), Chapter 5; §4.4 (κ); §5.1.3 (r², mode-shape error).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np
import pandas as pd

from . import gainmethods, grids, kappa, maps, recipes, simulate
from .gains import GainSet
from .modal import eig_checked
from .models import SARA_JOINTS, VS_SYSTEMS, ols, vs_manipulator
from .progress import Progress
from .stats import r2
from .structures import LinearModel

__all__ = [
    "FitWindow",
    "DEFAULT_WINDOW",
    "Q_B0",
    "KAPPA_COLUMNS",
    "case_kappa",
    "VS_GRID_DEG",
    "OLS_GRID_DEG",
    "OLS_MATRICES",
    "vs_study",
    "ols_study",
    "grid_study",
    "FLAGS",
    "vs_maps",
    "ols_maps",
    "correlations",
]

#: Standard initial base deflection ``[y_b, theta_b]`` (m, rad), §5.1.2.
Q_B0 = (0.01, 0.0)

#: The κ columns of :func:`case_kappa` and the named reading of
#: :data:`mmlib.kappa.READINGS` each one holds (:func:`mmlib.kappa.reading`).
KAPPA_COLUMNS = {
    "kappa_per_s": "first_mode",
    "kappa_slowest_per_s": "slowest_strain",
    "kappa_fit_per_s": "time_history",
}


@dataclass(frozen=True)
class FitWindow:
    """How the time-history κ is sampled and fitted.

    The release from ``[1 cm, 0]`` puts much of the strain energy into the
    faster modes, so a fit from ``t = 0`` measures a mixture that depends on
    the initial condition (which §5.1.2 says κ does not).  The fit therefore
    starts once the other strain-carrying modes hold less than
    ``residual_share`` of the dominant mode's strain energy (their decay is
    known from the simulated closed loop), and runs until the dominant mode
    has decayed by ``decay_span`` (``kappa * window = decay_span``), at
    least ``min_cycles`` of its ``sin^2`` cycles and at most to ``t_max``.

    Attributes
    ----------
    residual_share : float
    decay_span : float
    min_cycles : float
    t_max : float
        Longest simulated time (s).
    samples_per_cycle : float
        Sampling rate in samples per dominant-mode ``sin^2`` cycle (at least
        ``fs_min`` Hz).
    fs_min : float
    method : str
        :func:`mmlib.kappa.fit_decay` method.
    """

    residual_share: float = 0.01
    decay_span: float = 4.0
    min_cycles: float = 6.0
    t_max: float = 60.0
    samples_per_cycle: float = 16.0
    fs_min: float = 20.0
    method: str = "sine2"

    def times(self, dominant: complex, others: Sequence[tuple[complex, float]],
              dominant_amp: float) -> tuple[np.ndarray, float]:
        """Sample times and fit start for a dominant pole and the other poles' amplitudes."""
        sig_d = -dominant.real
        w = abs(dominant.imag)
        t_start = 0.0
        for s, amp in others:
            sig = -s.real
            if amp <= 0 or sig <= sig_d:
                if amp > self.residual_share * dominant_amp and sig <= sig_d:
                    t_start = self.t_max / 2  # a slower strain mode never dies out first
                continue
            # amp exp(-2 sig t) <= share * dominant_amp exp(-2 sig_d t)
            need = np.log(amp / (self.residual_share * dominant_amp)) / (2 * (sig - sig_d))
            t_start = max(t_start, need)
        t_start = min(t_start, self.t_max / 2)
        cycle = np.pi / w  # period of sin^2
        span = self.decay_span / (2 * sig_d) if sig_d > 0 else np.inf
        length = min(max(span, self.min_cycles * cycle), self.t_max - t_start)
        fs = max(self.fs_min, self.samples_per_cycle / cycle)
        return np.arange(0.0, t_start + length + 0.5 / fs, 1.0 / fs), t_start


#: The window rule used for the Chapter 5 tables.
DEFAULT_WINDOW = FitWindow()


def modal_strain(A, x0, K, n):
    """Poles (upper half plane) and the strain-energy amplitude each carries from ``x0``.

    Parameters
    ----------
    A : ndarray, shape (2n, 2n)
        Closed-loop state matrix ``[q, q']``.
    x0 : ndarray, shape (2n,)
        Initial state.
    K : ndarray, shape (n, n)
        Stiffness whose energy ``q^T K q / 2`` is the strain energy (eq. 4.17).
    n : int
        Number of coordinates.

    Returns
    -------
    list of (complex, float)
        Each oscillating pole and the amplitude ``2 Re(v^H K v)`` of the strain
        energy it carries; the time-history κ window (:class:`FitWindow`) waits
        for the fast ones to decay.
    """
    s, W = eig_checked(A)
    c = np.linalg.lstsq(W, x0.astype(complex), rcond=None)[0]
    out = []
    for k in range(len(s)):
        if s[k].imag <= 1e-9 * max(1.0, abs(s[k])):
            continue
        v = W[:n, k] * c[k]
        out.append((complex(s[k]), float(2 * np.real(v.conj() @ K @ v))))
    return out


def case_kappa(gs: GainSet, base: Sequence[str], *, model: LinearModel | None = None,
               window: FitWindow = DEFAULT_WINDOW, q_b0: Sequence[float] = Q_B0,
               time_history: bool = True, metrics: bool = False) -> dict:
    """κ of one configuration and gain set, from the poles and from a simulated record.

    Parameters
    ----------
    gs : GainSet
        Gains (its ``locked`` joints are dropped from the model).
    base : sequence of str
        Base coordinates deflected at release.
    model : LinearModel, optional
        The manipulator with its micro-manipulator free (joint coordinates
        without stiffness); default ``gs.model``, the model the recipe
        designed the gains on (:mod:`mmlib.recipes`).
    window : FitWindow
        Sampling and fit-window rule.
    q_b0 : sequence of float
    time_history : bool
        Also simulate and fit (slower).
    metrics : bool
        With ``time_history``, also the release metrics of the same release
        (:func:`mmlib.simulate.release_peaks`, sampled for the fastest pole):
        ``peak_torque_Nm``, ``peak_excursion_rad``, ``peak_rate_rad_per_s`` over
        ``[0, release_t_end_s]``, the end of the fitted record.

    Returns
    -------
    dict
        ``kappa_per_s`` (the first-mode pole), ``kappa_slowest_per_s``
        (the least-damped strain-carrying pole), ``stable``, and with
        ``time_history`` ``kappa_fit_per_s``, ``kappa_fit_stderr_per_s``,
        ``fit_r2``, ``fit_t_start_s`` (NaN where the fit refuses the record).
        The κ columns are the named readings of :data:`KAPPA_COLUMNS`
        (:func:`mmlib.kappa.reading`).
    """
    m = gs.plant(model)
    cl = gs.closed_loop(model)
    out = dict(stable=cl.stable)
    pk = kappa.reading(cl, m.M, m.K, KAPPA_COLUMNS["kappa_per_s"])
    out["kappa_per_s"] = pk.kappa
    out["kappa_slowest_per_s"] = kappa.reading(cl, m.M, m.K,
                                               KAPPA_COLUMNS["kappa_slowest_per_s"]).kappa
    if time_history:
        x0 = simulate.base_deflection_state(m, base, q_b0, rigid=gs.joints)
        comps = modal_strain(cl.A, x0, m.K, m.n)
        k = int(np.argmin([abs(s - pk.pole) for s, _ in comps]))
        others = [c for i, c in enumerate(comps) if i != k]
        t, t_start = window.times(pk.pole, others, comps[k][1])
        out["fit_t_start_s"] = t_start
        if metrics:  # on a grid fine enough for the fast poles that carry the torque peak
            rm = simulate.release_peaks(cl.A, x0, m.index(gs.joints), gs.P, gs.D, float(t[-1]))
            out.update(peak_torque_Nm=rm.peak_torque_Nm, peak_excursion_rad=rm.peak_excursion_rad,
                       peak_rate_rad_per_s=rm.peak_rate_rad_per_s, release_t_end_s=rm.t_end_s)
        try:
            f = kappa.reading(cl, m.M, m.K, KAPPA_COLUMNS["kappa_fit_per_s"], x0=x0, t=t,
                              t_start=t_start, method=window.method)
            out.update(kappa_fit_per_s=f.kappa, kappa_fit_stderr_per_s=f.stderr, fit_r2=f.r2)
        except ValueError:
            out.update(kappa_fit_per_s=np.nan, kappa_fit_stderr_per_s=np.nan, fit_r2=np.nan)
    return out


def vs_study(systems: Sequence = tuple(VS_SYSTEMS), theta_deg: Sequence[float] | None = None,
             methods: Sequence[str] = recipes.METHODS["vs"], *, zeta: float = recipes.IM_ZETA,
             window: FitWindow = DEFAULT_WINDOW, time_history: bool = True,
             progress=None) -> pd.DataFrame:
    """κ of the VS manipulators over the link angle (Figure 5.2), with the IM mode change.

    Parameters
    ----------
    systems : sequence of str or VSParameters
        ``"VS1"``-``"VS4"`` or custom parameters (e.g. another joint position).
    theta_deg : sequence of float, optional
        Link angles; default :data:`VS_GRID_DEG`.
    progress : file-like or False, optional
        Where progress lines go: default the terminal (:func:`mmlib.progress.terminal`),
        never a notebook's stored output; ``False`` for none.

    Returns
    -------
    DataFrame
        ``system, theta_r_deg, method, kappa_per_s, kappa_slowest_per_s,
        kappa_fit_per_s, kappa_fit_stderr_per_s, fit_r2, stable``, and for
        ``im`` rows ``freq_change`` (fraction, Figure 5.3) and
        ``mode_shape_error`` (Figure 5.6).
    """
    th = VS_GRID_DEG if theta_deg is None else np.asarray(theta_deg, float)
    rows = []
    jobs = [(s, a) for s in systems for a in th]
    bar = Progress("VS", len(jobs), stream=progress)
    for sys_p, a in jobs:
        name = sys_p if isinstance(sys_p, str) else sys_p.name
        for meth in methods:
            gs = recipes.vs_gains(meth, sys_p, a, zeta=zeta)
            row = dict(system=name, theta_r_deg=a, method=meth)
            row.update(case_kappa(gs, ["y_b", "theta_b"], window=window,
                                  time_history=time_history))
            if meth == "im":
                ch = maps.dominant_mode_change(gs.model, ["theta_r"], gs.P)
                row.update(freq_change=ch.frac_change, mode_shape_error=ch.shape_error)
            rows.append(row)
        bar.step()
    return pd.DataFrame(rows)


#: The 15 deg OLS grid of §5.2.1: -180..165 deg, 24 x 24 = 576 unique configurations
#: (plots repeat the -180 deg edge at +180 deg).
OLS_GRID_DEG = grids.OLS_DEG
#: The VS link-angle grid: 5 deg steps over 360 deg (72 unique angles).
VS_GRID_DEG = grids.VS_DEG


#: Gain-matrix structure per method for the OLS simulations.  §5.2.2 presents
#: *diagonal* IM results ("Only the diagonal gain matrix results are presented
#: here"); for P-PED it describes the *full* 3 x 3 matrices ("Each element of
#: the 3 x 3 matrices is a non-linear function of the SARA joint angles"), and
#: the diagonal restriction of §3.3.4 is an experimental measure.  These are the
#: registry's defaults (:mod:`mmlib.gainmethods`): P-PED full, IM diagonal.
OLS_MATRICES = {n: gainmethods.get(n).option("matrices").default
                for n in gainmethods.names(axially_rigid=True)}


def ols_study(theta_s1_deg: Sequence[float] | None = None,
              theta_s2_deg: Sequence[float] | None = None,
              methods: Sequence[str] = recipes.METHODS["ols"], *,
              matrices: dict | str | None = None,
              zeta: float = recipes.IM_ZETA, reduction: float = 0.0,
              window: FitWindow = DEFAULT_WINDOW,
              time_history: bool = True, progress=None) -> pd.DataFrame:
    """κ of the OLS manipulator over (theta_S1, theta_S2), theta_S3 = 0 (Figures 5.8-5.11, 5.16).

    Parameters
    ----------
    theta_s1_deg, theta_s2_deg : sequence of float, optional
        Grid axes; default :data:`OLS_GRID_DEG` (15 deg, 24 x 24 unique
        configurations).
    matrices : dict or {"full", "diagonal"}, optional
        Gain-matrix structure per method (default :data:`OLS_MATRICES`), or
        one structure for all.
    reduction : float
        IM frequency reduction (0 for the simulations;
        :data:`mmlib.recipes.IM_REDUCTION` is the experiments' choice, §3.4.2).
    progress : file-like or False, optional
        As :func:`vs_study`.

    Returns
    -------
    DataFrame
        ``theta_s1_deg, theta_s2_deg, method, kappa_*`` as :func:`vs_study`,
        and for ``im`` rows ``freq_change`` and ``mode_shape_error``.
    """
    g1 = OLS_GRID_DEG if theta_s1_deg is None else theta_s1_deg
    g2 = OLS_GRID_DEG if theta_s2_deg is None else theta_s2_deg
    if matrices is None:
        matrices = OLS_MATRICES
    elif isinstance(matrices, str):
        matrices = {m: matrices for m in methods}
    for meth in methods:
        if matrices.get(meth) not in ("full", "diagonal"):
            raise ValueError(f"matrices for {meth!r} must be 'full' or 'diagonal', "
                             f"got {matrices.get(meth)!r}")
    def design(c, meth):
        gs = recipes.ols_gains(meth, c["theta_s1_deg"], c["theta_s2_deg"], 0.0,
                               diagonal=matrices[meth] == "diagonal", zeta=zeta,
                               reduction=reduction)
        return gs, dict(matrices=matrices[meth])

    configs = [dict(theta_s1_deg=a, theta_s2_deg=b) for a in g1 for b in g2]
    return grid_study(configs, design, methods, ["y_b", "theta_b"], window=window,
                      time_history=time_history, label="OLS", progress=progress)


#: Per-configuration flags of :func:`grid_study` with ``flags=True`` (``flag`` column).
FLAGS = ("ok", "im_no_real_gains", "unstable", "no_dominant_pole")


def grid_study(configs: Sequence[dict], design: Callable, methods: Sequence[str],
               base: Sequence[str], *, window: FitWindow = DEFAULT_WINDOW,
               q_b0: Sequence[float] = Q_B0, time_history: bool = True, flags: bool = False,
               metrics: bool = False, label: str = "study", progress=None) -> pd.DataFrame:
    """The Chapter 5 study of one manipulator over a set of configurations.

    For each configuration and method: the gains (``design``), the three κ
    readings of :func:`case_kappa` -- ``kappa_per_s`` the first-mode pole
    (eq. 4.17), ``kappa_slowest_per_s`` the slowest strain-carrying pole,
    ``kappa_fit_per_s`` the strain-energy fit of the simulated release from
    ``q_b0`` (eq. 4.18, §5.1.2) -- and for IM the change of the dominant mode
    under the IM compliance (Figures 5.3, 5.6, 5.11).  :func:`ols_study` is
    this study on :func:`mmlib.models.ols` with :func:`mmlib.recipes.ols_gains`;
    :func:`mmlib.study.study` is it on a described manipulator.

    Parameters
    ----------
    configs : sequence of dict
        One dict of configuration columns per configuration (e.g.
        ``theta_s1_deg, theta_s2_deg``), copied into each row.
    design : callable
        ``design(config, method) -> (GainSet or None, dict)``: the gains and
        extra columns of the row (e.g. ``matrices``).  ``None`` gains mean the
        method has no design there; the dict then carries the ``flag``.
    methods : sequence of str
    base : sequence of str
        Base coordinates deflected at release.
    window, q_b0, time_history
        As :func:`case_kappa`.
    flags : bool
        Add a ``flag`` column (:data:`FLAGS`) and flag, instead of raising,
        a closed loop without a pole carrying the locked first mode.
    metrics : bool
        Add the release metrics of each simulated release (:func:`case_kappa`).
    label : str
        Progress label.
    progress : file-like or False, optional
        As :func:`vs_study`.

    Returns
    -------
    DataFrame
        The configuration columns, ``method``, the design's columns, the
        columns of :func:`case_kappa`, and for ``im`` rows ``freq_change`` and
        ``mode_shape_error``.
    """
    rows = []
    bar = Progress(label, len(configs), stream=progress)
    for c in configs:
        for meth in methods:
            gs, extra = design(c, meth)
            row = dict(c, method=meth, **extra)
            if gs is None:
                if flags:
                    row.setdefault("flag", "im_no_real_gains")
                    row.setdefault("stable", False)
                rows.append(row)
                continue
            try:
                row.update(case_kappa(gs, base, window=window, q_b0=q_b0,
                                      time_history=time_history, metrics=metrics))
            except ValueError:
                if not flags:
                    raise
                row.update(stable=gs.closed_loop().stable, flag="no_dominant_pole")
                rows.append(row)
                continue
            if flags:
                row["flag"] = "ok" if row["stable"] else "unstable"
            if meth == "im":
                ch = maps.dominant_mode_change(gs.plant(), gs.joints, gs.P)
                row.update(freq_change=ch.frac_change, mode_shape_error=ch.shape_error)
            rows.append(row)
        bar.step()
    return pd.DataFrame(rows)


def vs_maps(systems: Sequence = tuple(VS_SYSTEMS),
            theta_deg: Sequence[float] | None = None) -> pd.DataFrame:
    """CM, ADM, MIM of the VS manipulators over the link angle (Figure 5.4).

    Returns ``system, theta_r_deg, map, value`` with each map normalised to a
    maximum of one per system.
    """
    th = VS_GRID_DEG if theta_deg is None else np.asarray(theta_deg, float)
    rows = []
    for s in systems:
        vals = {k: [] for k in ("cm", "adm", "mim")}
        for a in th:
            pm = maps.prediction_maps(vs_manipulator(s, a), ["theta_r"], ["y_b", "theta_b"])
            for k in vals:
                vals[k].append(pm[k])
        name = s if isinstance(s, str) else s.name
        for k, v in vals.items():
            for a, x in zip(th, maps.normalise(v)):
                rows.append(dict(system=name, theta_r_deg=a, map=k, value=x))
    return pd.DataFrame(rows)


def ols_maps(theta_s1_deg: Sequence[float] | None = None,
             theta_s2_deg: Sequence[float] | None = None,
             rigid: Sequence[str] = tuple(SARA_JOINTS)) -> pd.DataFrame:
    """CM, ADM, MIM of OLS over (theta_S1, theta_S2) (Figures 5.13-5.15), normalised.

    ``rigid`` is ``q_r``: all three SARA joints, as §5.2.1 defines it.
    """
    g1 = OLS_GRID_DEG if theta_s1_deg is None else theta_s1_deg
    g2 = OLS_GRID_DEG if theta_s2_deg is None else theta_s2_deg
    df = maps.evaluate_grid(lambda a, b: ols(a, b, 0.0), g1, g2,
                            rigid=list(rigid), base=["y_b", "theta_b"], progress=False)
    tidy = df.melt(id_vars=["theta_s1_deg", "theta_s2_deg"],
                   value_vars=["cm_norm", "adm_norm", "mim_norm"], var_name="map")
    tidy["map"] = tidy["map"].str.replace("_norm", "", regex=False)
    return tidy


def correlations(perf: pd.DataFrame, pred: pd.DataFrame, keys: Sequence[str],
                 kappa_col: str = "kappa_per_s", by: Sequence[str] = ()) -> pd.DataFrame:
    """r² of each map against each method (Figures 5.5, 5.12, 6.10).

    Parameters
    ----------
    perf : DataFrame
        Tidy κ table with ``method`` and ``kappa_col``.
    pred : DataFrame
        Tidy map table with ``map`` and ``value``.
    keys : sequence of str
        Configuration columns common to both (e.g. ``theta_r_deg``).
    by : sequence of str
        Extra grouping (e.g. ``system``).

    Returns
    -------
    DataFrame ``[*by,] map, method, r2``.
    """
    rows = []
    keys = list(keys)
    by = list(by)
    groups = perf.groupby(by) if by else [((), perf)]
    for gkey, sub in groups:
        gkey = gkey if isinstance(gkey, tuple) else (gkey,)
        psub = pred
        for col, v in zip(by, gkey):
            psub = psub[psub[col] == v]
        for meth, ms in sub.groupby("method"):
            for mp, ps in psub.groupby("map"):
                j = ms.merge(ps, on=keys + by)
                ok = np.isfinite(j[kappa_col]) & np.isfinite(j["value"])
                rows.append(dict(zip(by, gkey), map=mp, method=meth,
                                 r2=r2(j.loc[ok, "value"], j.loc[ok, kappa_col])))
    return pd.DataFrame(rows)
