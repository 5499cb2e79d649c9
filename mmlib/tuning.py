"""Impedance Matching tuning beyond the thesis: ζ, Den Hartog's absorber and retuning.

Chapter 7 asks for "the effect of different micro-manipulator damping
ratios, ζ, and of adjusting the 'tuned' micro-manipulator frequencies
online".  This module holds the pieces:

* :func:`den_hartog_ratio`, :func:`den_hartog_zeta` -- Den Hartog's optimum
  tuning of a damped vibration absorber (frequency ratio ``1/(1+mu)`` and
  damping ratio ``sqrt(3 mu / (8 (1+mu)^3))``, ``mu = m_r / m_b``);
* :func:`appendix_b_tuning` -- the frequency ratio and damping ratio of the
  Appendix B design (eq. B.5-B.8) in the absorber's own terms: the ratio is
  exactly Den Hartog's ``1/(1+mu)``;
* :func:`effective_mass_ratio` -- an absorber mass ratio ``mu`` for a
  micro-manipulator on a flexible structure, per configuration;
* :func:`retuned_im` -- IM gains of a gain set with the tuned frequencies
  scaled (eq. 3.32, 3.33-3.39);
* :func:`im_fixed_point` -- IM retuned to the closed-loop dominant frequency
  it produces, iterated to convergence (the offline form of the online
  adjustment hypothesised in §5.2.2 and Chapter 7);
* :func:`release_joint_peaks`, :func:`pareto_efficient` -- the joint motion a
  gain set costs in the release of §5.1.2, and the damping-motion trade-off
  of §3.4.1 and §5.1.2 ("larger values of ζ are required to limit the
  magnitude of micro-manipulator joint motions") as a Pareto front.

References
----------
Van Vliet (1997), §3.4 (eq. 3.26-3.39), §5.1.2, §5.2.2, Chapter 7,
Appendix B (eq. B.5-B.8); J. P. Den Hartog, *Mechanical Vibrations* (1956),
§3.3.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from . import msd, simulate
from .gains import GainSet, im_gains_diagonal, im_gains_full
from .kappa import kappa_from_poles
from .modal import absorber_mass_fraction
from .simulate import transition_matrix
from .structures import LinearModel
from .sweeps import gain_sets_kappa

__all__ = [
    "ZETAS",
    "den_hartog_ratio",
    "den_hartog_zeta",
    "appendix_b_tuning",
    "effective_mass_ratio",
    "retuned_im",
    "FixedPoint",
    "im_fixed_point",
    "RETUNE_SCALES",
    "im_fixed_point_batch",
    "im_best_scale",
    "OnlineRetuning",
    "OnlineResult",
    "im_online",
    "release_joint_peaks",
    "first_mode_strain_share",
    "pareto_efficient",
]

#: The damping ratios of the ζ sweep: from lightly damped to critical.
#: The thesis's compromise value 0.5 (§5.1.2) is among them.
ZETAS = (0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 1.0)


def release_joint_peaks(gs: GainSet, x0: np.ndarray, t) -> tuple[float, float]:
    """Peak joint excursion and rate of the release of ``gs`` from ``x0``, on the samples ``t``.

    The quantities of :func:`mmlib.simulate.joint_peaks` (largest ``|q_r|`` and
    ``|q_r'|`` over the controlled joints and the samples of the exact free
    response), evaluated as the peak of ``|S x(t_k)|`` with ``S`` selecting the
    joint rows (:func:`mmlib.simulate.peak_torque`, which steps ``expm(A dt)``
    in blocks on a uniform grid: the same numbers, about ten times faster, for
    the many releases of the ζ sweep).

    Parameters
    ----------
    gs : GainSet
    x0 : ndarray, shape (2n,)
        Initial state of ``gs.plant()``.
    t : array_like
        Sample times (s), uniformly spaced for the fast path.

    Returns
    -------
    excursion_rad, rate_rad_per_s : float
        ``inf`` for an unstable closed loop.

    References
    ----------
    Van Vliet (1997), §3.4.1 ("peak damping performance must therefore be
    traded off against manipulator motion constraints"), §5.1.2.
    """
    m = gs.plant()
    A = gs.closed_loop().A
    r = m.index(gs.joints)
    S = np.zeros((len(r), 2 * m.n))
    S[np.arange(len(r)), r] = 1.0
    Sd = np.zeros_like(S)
    Sd[np.arange(len(r)), [m.n + i for i in r]] = 1.0
    return simulate.peak_torque(A, S, x0, t), simulate.peak_torque(A, Sd, x0, t)


def first_mode_strain_share(gs: GainSet, x0: np.ndarray, t) -> np.ndarray:
    """Share of the strain energy that the first-mode pole holds, at the times ``t``.

    The release from ``x0`` with the gains of ``gs`` is split over the closed-loop
    poles (:func:`mmlib.performance.modal_strain`: each oscillating pole's
    strain-energy amplitude ``a_k``, decaying as ``exp(2 Re(s_k) t)``, cross terms
    between poles left out); the share of the pole that carries the locked first
    mode (:func:`mmlib.kappa.kappa_from_poles`) is ``a_1 e^{2 Re(s_1) t} / sum_k
    a_k e^{2 Re(s_k) t}``.  A time-history κ fitted where this share is small
    measures the other poles, not the first-mode pole (§4.4).

    Parameters
    ----------
    gs : GainSet
    x0 : ndarray, shape (2n,)
    t : array_like
        Times (s).

    Returns
    -------
    ndarray
        One share per time (NaN where no pole carries strain energy).
    """
    from .performance import modal_strain  # performance builds on recipes, not on tuning

    m = gs.plant()
    cl = gs.closed_loop()
    pole = kappa_from_poles(cl, m.M, m.K).pole
    comps = modal_strain(cl.A, np.asarray(x0, float), m.K, m.n)
    s = np.array([c[0] for c in comps])
    a = np.clip(np.array([c[1] for c in comps]), 0.0, None)
    k = int(np.argmin(np.abs(s - pole)))
    e = a[None, :] * np.exp(2.0 * s.real[None, :] * np.atleast_1d(np.asarray(t, float))[:, None])
    tot = e.sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(tot > 0, e[:, k] / tot, np.nan)


def pareto_efficient(gain, cost) -> np.ndarray:
    """Which points are Pareto-efficient for ``gain`` up and ``cost`` down.

    A point is efficient when no other point has ``gain >=`` and ``cost <=``
    with one of them strict; points with a NaN in either are not efficient
    (and dominate nothing).

    Parameters
    ----------
    gain, cost : array_like, shape (k,)
        E.g. mean κ and mean peak joint excursion per ζ.

    Returns
    -------
    ndarray of bool, shape (k,)
    """
    g = np.asarray(gain, float)
    c = np.asarray(cost, float)
    if g.shape != c.shape or g.ndim != 1:
        raise ValueError(f"gain and cost must be 1-d of one length, got {g.shape}, {c.shape}")
    ok = np.isfinite(g) & np.isfinite(c)
    out = np.zeros(g.size, bool)
    for i in np.flatnonzero(ok):
        dom = ok & (g >= g[i]) & (c <= c[i]) & ((g > g[i]) | (c < c[i]))
        out[i] = not dom.any()
    return out


def den_hartog_ratio(mu):
    """Den Hartog's optimum absorber tuning ``omega_r / omega_b = 1 / (1 + mu)``.

    ``omega_r = sqrt(k_r / m_r)`` is the absorber's frequency on a fixed base,
    ``omega_b = sqrt(k_b / m_b)`` the primary mass's without absorber,
    ``mu = m_r / m_b``.  It equalises the two fixed points of the primary
    mass's frequency response (Den Hartog 1956, §3.3).
    """
    mu = np.asarray(mu, float)
    return 1.0 / (1.0 + mu)


def den_hartog_zeta(mu):
    """Den Hartog's optimum absorber damping ratio ``sqrt(3 mu / (8 (1 + mu)^3))``.

    ``zeta = c_r / (2 m_r omega_r)`` at the tuning of :func:`den_hartog_ratio`
    (Den Hartog 1956, §3.3; the "flat-top" frequency response).
    """
    mu = np.asarray(mu, float)
    return np.sqrt(3.0 * mu / (8.0 * (1.0 + mu) ** 3))


def appendix_b_tuning(m_b: float, m_r: float, k_b: float) -> tuple[float, float]:
    """Frequency ratio and damping ratio of the Appendix B design (eq. B.5-B.8).

    The gains of :func:`mmlib.msd.optimal_gains_analytic` expressed as an
    absorber: ``omega_r / omega_b`` with ``omega_r = sqrt(k_r / m_r)``,
    ``omega_b = sqrt(k_b / m_b)``, and ``zeta_r = c_r / (2 m_r omega_r)``.

    Matching the constant terms of eq. B.3 and B.4 gives
    ``(sigma_1 sigma_2)^2 = k_b k_r / (m_b m_r)``; with eq. B.7,
    ``k_r = m_eff sigma_1 sigma_2`` and ``m_eff = m_b m_r / (m_b + m_r)``, this
    is ``k_r = k_b m_b m_r / (m_b + m_r)^2``, i.e.
    ``omega_r / omega_b = 1 / (1 + mu)``: Den Hartog's tuning
    (:func:`den_hartog_ratio`), for every ``mu``.  The damping differs:
    eq. B.8 gives ``zeta_r = sqrt(mu / (1 + mu))`` (``c_r = 2 sqrt(k_b m_b)
    (m_r / (m_b + m_r))^{3/2}``), larger than Den Hartog's
    (:func:`den_hartog_zeta`): the repeated-pole design maximises the
    smallest damping ratio, Den Hartog minimises the peak response.

    Returns
    -------
    ratio, zeta_r : float

    References
    ----------
    Van Vliet (1997), Appendix B, eq. B.3-B.8.
    """
    g = msd.optimal_gains_analytic(m_b, m_r, k_b)
    w_r = np.sqrt(g.k_r / m_r)
    return float(w_r / np.sqrt(k_b / m_b)), float(g.c_r / (2.0 * m_r * w_r))


def effective_mass_ratio(model: LinearModel, joints: Sequence[str], *, mode: int = 0) -> float:
    """Den Hartog's absorber mass ratio ``mu`` of a micro-manipulator for one structural mode.

    ``mu = m_a / (1 - m_a)``, absorber mass over main mass, with ``m_a`` the share
    of the locked mode's modal mass that the joints carry
    (:func:`mmlib.modal.absorber_mass_fraction`).  It is exactly ``m_r / m_b`` for
    the two-mass system of Appendix B (coordinates ``y_b`` and the relative
    ``y_r``), and the per-configuration reading of Den Hartog's ``mu`` for a
    manipulator.  This is the compendium's one ``mu``;
    the Figure 6.6 split is written in ``m_a`` itself.

    Parameters
    ----------
    model : LinearModel
        Manipulator with the joints free (zero stiffness on ``joints``).
    joints : sequence of str
        The micro-manipulator joints ``q_r``.
    mode : int
        Locked mode (0: the dominant, §3.4.1).

    Returns
    -------
    float

    References
    ----------
    Van Vliet (1997), eq. 3.2 (partition), §3.4.1, §4.3 (eq. 4.14);
    Den Hartog (1956), §3.3.
    """
    m_a = absorber_mass_fraction(model, joints, mode=mode)
    return m_a / (1.0 - m_a)


def retuned_im(gs: GainSet, scale: float | Sequence[float], *, zeta: float) -> GainSet:
    """IM gains of ``gs`` with its tuned frequencies multiplied by ``scale``.

    One joint or full IM (``len(omega_tuned) == 1``): eq. 3.32 with
    ``omega_e -> scale omega_e``; two-joint diagonal IM: eq. 3.33-3.39 with
    both frequencies scaled (a scalar keeps their ratio).

    Parameters
    ----------
    gs : GainSet
        An IM gain set from :mod:`mmlib.recipes` (``info["omega_tuned"]``).
    scale : float or sequence of float
    zeta : float
        Damping ratio.

    Returns
    -------
    GainSet
        ``info["omega_tuned"]`` the new frequencies.
    """
    if gs.method != "im":
        raise ValueError(f"retuned_im needs an IM gain set, got {gs.method!r}")
    w = np.asarray(gs.info["omega_tuned"], float) * np.asarray(scale, float)
    m = gs.plant()
    idx = m.index(gs.joints)
    M_rr = m.M[np.ix_(idx, idx)]
    if len(gs.joints) == 2 and len(w) == 2:
        P, D = im_gains_diagonal(M_rr, w[0], w[1], zeta)
    else:
        P, D = im_gains_full(M_rr, w[0], zeta)
    return GainSet("im", list(gs.joints), P, D, list(gs.locked), dict(omega_tuned=w),
                   model=gs.model)


@dataclass
class FixedPoint:
    """Result of :func:`im_fixed_point`.

    Attributes
    ----------
    kappa : float
        Eigenvalue κ at the fixed point (1/s).
    scale : float
        Tuned frequency / locked frequency at the fixed point.
    iterations : int
    converged : bool
    gains : GainSet
        The retuned gains.
    """

    kappa: float
    scale: float
    iterations: int
    converged: bool
    gains: GainSet


def im_fixed_point(gs: GainSet, *, zeta: float, tol: float = 1e-6, max_iter: int = 50,
                   relax: float = 1.0) -> FixedPoint:
    """IM retuned to the closed-loop dominant frequency it produces, to a fixed point.

    IM tunes the micro-manipulator to the dominant frequency with the joints
    *locked*; its own compliance then moves that frequency (Figures 5.3,
    5.11, 6.6), which §5.2.2 holds responsible for the truncated region and
    proposes to follow online.  Offline: tune to ``omega``, compute the
    closed-loop frequency ``omega_cl(omega)`` of the pole that carries the
    locked first mode (:func:`mmlib.kappa.kappa_from_poles`), retune to it
    (both tuned frequencies scaled by ``omega_cl / omega_1``,
    :func:`retuned_im`), until ``|omega_cl / omega - 1| < tol``.

    Parameters
    ----------
    gs : GainSet
        IM gains at the configuration (locked-system tuning).
    zeta : float
    tol : float
    max_iter : int
    relax : float
        Under-relaxation of the update of the scale (1: plain iteration).

    Returns
    -------
    FixedPoint
        ``converged`` False if ``max_iter`` was reached (the last iterate is
        returned and must be flagged by the caller).
    """
    w1 = float(np.asarray(gs.info["omega_tuned"], float)[0])
    s = 1.0
    g = gs
    m = gs.plant()
    for it in range(1, max_iter + 1):
        g = retuned_im(gs, s, zeta=zeta)
        pk = kappa_from_poles(g.closed_loop(), m.M, m.K)
        w_cl = 2 * np.pi * pk.freq_hz
        target = w_cl / w1
        if abs(target / s - 1.0) < tol:
            return FixedPoint(pk.kappa, s, it, True, g)
        s = (1 - relax) * s + relax * target
    pk = kappa_from_poles(g.closed_loop(), m.M, m.K)
    return FixedPoint(pk.kappa, s, max_iter, False, g)


#: Tuning scales (tuned frequency / locked frequency) searched by
#: :func:`im_best_scale`: 0.3 to 1.5 in steps of 0.05.
RETUNE_SCALES = tuple(np.round(np.arange(0.30, 1.5001, 0.05), 2))


def im_fixed_point_batch(gain_sets: Sequence[GainSet], *, zeta: float, tol: float = 1e-6,
                         max_iter: int = 50) -> list[FixedPoint]:
    """:func:`im_fixed_point` for many configurations, each iteration decomposed in one stack.

    The same iteration (``relax = 1``), all configurations advanced together
    (:func:`mmlib.sweeps.gain_sets_kappa`); each configuration stops when it
    has converged.
    """
    gs = list(gain_sets)
    N = len(gs)
    w1 = np.array([float(np.asarray(g.info["omega_tuned"], float)[0]) for g in gs])
    s = np.ones(N)
    done = np.zeros(N, bool)
    its = np.zeros(N, int)
    kap = np.full(N, np.nan)
    cur = list(gs)
    for it in range(1, max_iter + 1):
        act = np.flatnonzero(~done)
        if act.size == 0:
            break
        sets = [retuned_im(gs[i], s[i], zeta=zeta) for i in act]
        k = gain_sets_kappa(sets, missing="nan")
        target = 2 * np.pi * k.freq_hz.to_numpy() / w1[act]
        for j, i in enumerate(act):
            cur[i] = sets[j]
            kap[i] = k.kappa_per_s.iloc[j]
            its[i] = it
            if not np.isfinite(target[j]) or target[j] <= 0:
                done[i] = True  # no qualifying pole: stop, not converged
                its[i] = max_iter + 1
            elif abs(target[j] / s[i] - 1.0) < tol:
                done[i] = True
            else:
                s[i] = target[j]
    conv = done & (its <= max_iter)
    return [FixedPoint(float(kap[i]), float(s[i]), int(min(its[i], max_iter)), bool(conv[i]),
                       cur[i]) for i in range(N)]


def im_best_scale(gain_sets: Sequence[GainSet], *, zeta: float,
                  scales: Sequence[float] = RETUNE_SCALES) -> tuple[np.ndarray, np.ndarray]:
    """The tuning scale in ``scales`` that maximises the eigenvalue κ, per configuration.

    An *oracle*: at each configuration it searches the κ it is judged by, which
    no scheme running on the manipulator can measure; an offline upper reference
    for any retuning that moves the tuned frequencies together
    (:func:`retuned_im`), what the best single retuning of IM would give there.

    Returns
    -------
    kappa, scale : ndarray, shape (N,)
        The best κ (1/s) and the scale that reaches it (NaN where no scale
        gives a qualifying pole).
    """
    gs = list(gain_sets)
    sc = np.asarray(scales, float)
    sets = [retuned_im(g, x, zeta=zeta) for g in gs for x in sc]
    k = gain_sets_kappa(sets, missing="nan").kappa_per_s.to_numpy().reshape(len(gs), len(sc))
    kk = np.where(np.isfinite(k), k, -np.inf)
    j = np.argmax(kk, axis=1)
    best = kk[np.arange(len(gs)), j]
    ok = np.isfinite(best)
    return np.where(ok, best, np.nan), np.where(ok, sc[j], np.nan)


@dataclass(frozen=True)
class OnlineRetuning:
    """The online retuning scheme of :func:`im_online`.

    Estimator (the stated choice): zero crossings of the first
    micro-manipulator joint's encoder signal ``q_r1`` (its angle about the
    nominal configuration, the only measurement used).  At every upward
    zero crossing (time found by linear interpolation between samples) the
    interval since the previous one is one period of the motion the joint
    sees; its frequency ``omega_est`` sets the new tuning scale
    ``omega_est / omega_1`` (clipped to ``scale_limits``), and the IM gains
    are recomputed (:func:`retuned_im`) and held until the next crossing.

    Attributes
    ----------
    periods : float
        Simulated time in periods of the locked first mode.
    samples_per_period : int
        Sampling (and gain-update) grid: the response is advanced exactly
        (:func:`mmlib.simulate.transition_matrix`, the matrix exponential
        of the closed loop with the gains in force) from sample to sample; a new gain takes effect at the sample after
        the crossing that produced it.
    scale_limits : (float, float)
        Range of the tuning scale.
    fit_start_periods : float
        Start of the κ fit (locked periods): after the first updates.
    """

    periods: float = 30.0
    samples_per_period: int = 32
    scale_limits: tuple[float, float] = (0.3, 1.5)
    fit_start_periods: float = 4.0


@dataclass
class OnlineResult:
    """Result of :func:`im_online`.

    Attributes
    ----------
    kappa, kappa_stderr : float
        Time-history κ of the strain energy (envelope fit,
        :func:`mmlib.kappa.fit_decay`); NaN where the fit refuses the record.
    updates : int
        Gain updates made.
    final_scale : float
        Tuning scale in force at the end.
    """

    kappa: float
    kappa_stderr: float
    updates: int
    final_scale: float


def im_online(gs: GainSet, x0: np.ndarray, *, zeta: float, update: bool = True,
              scheme: OnlineRetuning = OnlineRetuning()) -> OnlineResult:
    """Release with IM whose tuned frequencies follow the joint encoder online.

    Simulates the release from ``x0`` (§5.1.2) with piecewise-constant IM
    gains, retuned by :class:`OnlineRetuning` from the micro-manipulator's
    own joint encoder, and fits κ to the strain energy ``q^T K q / 2``
    (eq. 4.17-4.18).  With ``update=False`` the same simulation and fit with
    the gains as designed: the like-for-like reference.

    Parameters
    ----------
    gs : GainSet
        IM gains as designed (locked tuning).
    x0 : ndarray, shape (2n,)
        Initial state of ``gs.plant()``.
    zeta : float
    update : bool
    scheme : OnlineRetuning

    Returns
    -------
    OnlineResult

    References
    ----------
    Van Vliet (1997), §5.2.2 ("adjusting the micro-manipulator gain matrices
    online"), Chapter 7, §4.4.
    """
    from .kappa import fit_decay

    m = gs.plant()
    n = m.n
    j = m.index(gs.joints)[0]
    w1 = float(np.asarray(gs.info["omega_tuned"], float)[0])
    T1 = 2 * np.pi / w1
    dt = T1 / scheme.samples_per_period
    steps = int(np.ceil(scheme.periods * scheme.samples_per_period))
    lo, hi = scheme.scale_limits

    def phi(g):  # exact discretisation expm(A dt) of the closed loop with the gains in force
        return transition_matrix(g.closed_loop().A, dt)

    Phi = phi(gs)
    x = np.asarray(x0, float).copy()
    t = np.arange(steps + 1) * dt
    V = np.empty(steps + 1)
    V[0] = 0.5 * x[:n] @ m.K @ x[:n]
    last_up = None
    updates = 0
    s = 1.0
    for k in range(steps):
        y0 = x[j]
        x = Phi @ x
        V[k + 1] = 0.5 * x[:n] @ m.K @ x[:n]
        y1 = x[j]
        if update and y0 < 0.0 <= y1:
            tc = t[k] + dt * (-y0) / (y1 - y0)
            if last_up is not None and tc > last_up:
                s_new = float(np.clip(T1 / (tc - last_up), lo, hi))
                if s_new != s:
                    s = s_new
                    Phi = phi(retuned_im(gs, s, zeta=zeta))
                    updates += 1
            last_up = tc
    try:
        f = fit_decay(t, V, t_start=scheme.fit_start_periods * T1, method="envelope")
        kap, se = f.kappa, f.stderr
    except ValueError:
        kap, se = np.nan, np.nan
    return OnlineResult(float(kap), float(se), updates, s)
