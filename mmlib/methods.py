"""Two active damping strategies of Chapter 1, as linear joint feedback on the thesis's models.

Chapter 7 asks to compare "some of the other active damping strategies
outlined in Chapter 1 both to each other and to the CM, ADM, and MIM
predictions".  The thesis gives no gains for them; each design rule here is
a named option, and the one free gain of each method is set so that the peak
joint torque after the release of §5.1.2 equals IM's (the same torque for
the same initial deflection, issue 14).

* :func:`inertial_damping_feedback` -- inertial damping after Lew and
  Trudnowski (Chapter 1): stiff joint PD plus feedback of the first elastic
  mode's velocity.  The modal velocity is "estimated from the strain
  gauges": in the linear model the gauges measure the elastic coordinates,
  and the estimate is their projection on the locked first mode
  (``eta' = phi^T M_ee q_e'``, a perfect estimator -- the named option
  ``estimate="modal_projection"``, the only one implemented).  The joint
  torque direction is the micro-manipulator's inertial coupling to that mode
  (``M_re phi``), so that the reaction on the structure is a modal damping
  force.  The stiff PD alone needs more torque after the release than IM
  (the micro-manipulator rides rigidly on the base), so inertial damping is
  held to IM's *total* peak torque by scaling (:data:`INERTIAL_BUDGET`
  ``"total"``): its elastic-feedback gain is the one whose elastic feedback
  alone peaks at the budget, and the whole feedback, stiff PD included, is then
  scaled by one factor until its total peak torque is the budget
  (:func:`match_total_torque`).  ``"modal_feedback"``, the earlier reading,
  holds only the elastic feedback to the budget (an unequal comparison: the
  total is then a median 2.1 times IM's on OLS).
* :func:`sharf_feedback` -- Sharf's method (Chapter 1): a desired damping
  wrench ``-c v_b`` on the macro-manipulator tip (the micro-manipulator
  base velocity), realised by micro-manipulator accelerations
  ``q_r'' = c M_br^+ v_b`` (the reaction of accelerating the micro-manipulator
  is ``-M_br q_r''``), plus a soft joint PD that keeps the micro-manipulator
  near its nominal configuration (the provision Sharf's formulation lacked),
  implemented by computed torque on the micro-manipulator inertia
  ``tau = M_rr q_r''_des`` (the base acceleration neglected, named option).
* :func:`match_torque` -- the free gain of either method for a torque budget, the
  peak torque of the free response from :func:`peak_torque` (that of
  :mod:`mmlib.simulate`, the one response routine: ``expm``, re-exported here),
  with the release's peak joint excursion and rate
  (:func:`mmlib.simulate.joint_peaks`) on the same samples;
  :func:`match_total_torque` -- a whole feedback scaled to the budget.

Every method returns a state-feedback matrix ``G`` (``tau_r = -G x``,
``x = [q, q']``) whose closed loop :func:`closed_loop_matrix` builds; κ is
the compendium's (:func:`mmlib.kappa.kappa_from_poles`).  That is the *ideal*
information (the exact state).  With ``observer=`` (an
:class:`mmlib.observers.Observer`, e.g. :func:`mmlib.observers.kalman_observer` from the
joint encoders and the links' strain gauges, §2.5) :func:`match_torque` and
:func:`match_total_torque` evaluate the same feedback of the *estimated* state,
``tau_r = -G x_hat``, on the plant-plus-observer loop released with the observer's
initial estimate: the information the rig has.

References
----------
Van Vliet (1997), Chapter 1 (Lew and Trudnowski; Sharf), §2.5, §3.4.1, §5.1.2,
Chapter 7.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from .kappa import kappa_from_poles
from .closedloop import state_matrix, verdict
from .modal import check_symmetric_pd, stiff_coordinates
from .simulate import joint_peaks, peak_torque
from .structures import LinearModel

__all__ = ["STIFF_FACTOR", "STIFF_ZETA", "INERTIAL_BUDGETS", "INERTIAL_BUDGET", "SHARF_PD_FACTOR",
           "SHARF_PD_ZETA", "inertial_damping_feedback", "sharf_feedback", "closed_loop_matrix",
           "peak_torque", "MethodDesign", "match_torque", "match_total_torque"]

#: Inertial damping: the "traditional, stiff PD gains" (Chapter 1) place the joint
#: frequency at this multiple of the locked first frequency ...
STIFF_FACTOR = 3.0
#: ... with this damping ratio.
STIFF_ZETA = 0.7
#: The readings of "inertial damping at IM's peak torque", by name.
INERTIAL_BUDGETS = {
    "total": "the whole joint torque over the release, stiff PD and elastic feedback, held to "
             "IM's peak, as every other method's: the elastic-feedback gain of "
             "'modal_feedback', then the whole feedback scaled by one factor until its total "
             "peak torque is IM's",
    "modal_feedback": "only the elastic state feedback added to the stiff PD held to IM's peak "
                      "(the stiff PD alone exceeds it after the release); the total is "
                      "reported beside it: an unequal budget, kept to show its effect",
}
#: Which torque of inertial damping is held to IM's peak (a key of :data:`INERTIAL_BUDGETS`):
#: the total, like for like.
INERTIAL_BUDGET = "total"
#: Sharf's method: the joint PD that keeps the micro-manipulator near its nominal
#: configuration is soft -- this fraction of the locked first frequency ...
SHARF_PD_FACTOR = 0.3
#: ... with this damping ratio.
SHARF_PD_ZETA = 0.7


def _parts(model: LinearModel, joints: Sequence[str]):
    r = model.index(list(joints))
    K = model.K
    e = stiff_coordinates(model, joints)
    Mee, Kee = model.M[np.ix_(e, e)], K[np.ix_(e, e)]
    check_symmetric_pd("M_ee", Mee)
    L = np.linalg.cholesky(Mee)
    Li = np.linalg.inv(L)
    w2, U = np.linalg.eigh(Li @ Kee @ Li.T)
    phi = Li.T @ U[:, 0]
    return r, e, float(np.sqrt(max(w2[0], 0.0))), phi


def inertial_damping_feedback(model: LinearModel, joints: Sequence[str], gain: float, *,
                              estimate: str = "modal_projection") -> np.ndarray:
    """``G`` of inertial damping: stiff PD plus first-mode velocity feedback.

    ``tau_r = -P q_r - D q_r' - gain (M_re phi) eta'`` with
    ``P = diag(M_rr) (STIFF_FACTOR omega_1)^2``,
    ``D = 2 STIFF_ZETA diag(M_rr) STIFF_FACTOR omega_1`` and
    ``eta' = phi^T M_ee q_e'`` (see module notes).  ``gain >= 0`` damps the
    mode (the sign is checked by a test: κ grows with a small gain).

    Returns
    -------
    ndarray, shape (r, 2n)
    """
    if estimate != "modal_projection":
        raise ValueError(f"estimate must be 'modal_projection', got {estimate!r}")
    r, e, w1, phi = _parts(model, joints)
    n = model.n
    m = np.diag(model.M)[r]
    G = np.zeros((len(r), 2 * n))
    G[np.arange(len(r)), r] = m * (STIFF_FACTOR * w1) ** 2
    G[np.arange(len(r)), [n + i for i in r]] = 2 * STIFF_ZETA * m * STIFF_FACTOR * w1
    b = model.M[np.ix_(r, e)] @ phi                    # joint torque direction M_re phi
    proj = phi @ model.M[np.ix_(e, e)]                 # eta' = proj . q_e'
    G[:, [n + i for i in e]] += gain * np.outer(b, proj)
    return G


def sharf_feedback(model: LinearModel, joints: Sequence[str], base: Sequence[str],
                   gain: float) -> np.ndarray:
    """``G`` of Sharf's method: damping wrench on the macro tip by micro accelerations.

    ``q_r''_des = gain M_br^+ v_b - (SHARF_PD_FACTOR omega_1)^2 q_r
    - 2 SHARF_PD_ZETA SHARF_PD_FACTOR omega_1 q_r'`` and
    ``tau_r = M_rr q_r''_des`` (see module notes); ``v_b`` the velocities of
    the ``base`` coordinates (the macro-manipulator tip).

    Returns
    -------
    ndarray, shape (r, 2n)
    """
    r, e, w1, phi = _parts(model, joints)
    b = model.index(list(base))
    n = model.n
    Mrr = model.M[np.ix_(r, r)]
    Mbr = model.M[np.ix_(b, r)]
    wp = SHARF_PD_FACTOR * w1
    acc = np.zeros((len(r), 2 * n))                    # q_r''_des = -acc x
    acc[np.arange(len(r)), r] = wp**2
    acc[np.arange(len(r)), [n + i for i in r]] = 2 * SHARF_PD_ZETA * wp
    acc[:, [n + i for i in b]] -= gain * np.linalg.pinv(Mbr)
    return Mrr @ acc


def closed_loop_matrix(model: LinearModel, joints: Sequence[str], G: np.ndarray) -> np.ndarray:
    """``A - B G`` of ``M q'' + K q = B tau_r``, ``tau_r = -G x``."""
    n = model.n
    r = model.index(list(joints))
    Minv = np.linalg.inv(model.M)
    B = np.zeros((2 * n, len(r)))
    B[n:] = Minv[:, r]
    return state_matrix(model.M, model.K, model.C) - B @ G


@dataclass
class MethodDesign:
    """Result of :func:`match_torque`.

    Attributes
    ----------
    gain : float
    kappa : float
        Eigenvalue κ of the closed loop (1/s); NaN where no pole qualifies.
    peak_torque : float
        Nm.
    matched : bool
        False where the budgeted torque is not within 1 % of the budget
        (the bracket cannot reach it, or the closed loop loses stability
        first): flagged, the κ is then that of the gain reached.
    stable : bool
    peak_excursion : float
        Largest joint excursion ``|q_r|`` over the release (rad), on the same
        samples as the torque (:func:`mmlib.simulate.joint_peaks`).
    peak_rate : float
        Largest joint rate ``|q_r'|`` (rad/s).
    """

    gain: float
    kappa: float
    peak_torque: float
    matched: bool
    stable: bool
    peak_excursion: float = float("nan")
    peak_rate: float = float("nan")


def _loop(model, joints, G, observer):
    """``(A, torque matrix)`` of the loop ``tau = -G x`` (ideal) or ``-G x_hat`` (observer)."""
    if observer is None:
        return closed_loop_matrix(model, joints, G), G
    return observer.closed_loop(G), observer.torque_matrix(G)


def _torque(G, observer):
    return G if observer is None else observer.torque_matrix(G)


def match_torque(model: LinearModel, joints: Sequence[str],
                 feedback: Callable[[float], np.ndarray], x0: np.ndarray, budget: float, *,
                 t_end: float, gain_range: tuple[float, float] = (1e-4, 1e4),
                 iterations: int = 20, samples: int = 800,
                 budgeted: Callable[[float], np.ndarray] | None = None,
                 observer=None) -> MethodDesign:
    """The gain of ``feedback(gain) -> G`` whose peak joint torque after ``x0`` is ``budget``.

    Bisection in ``log gain`` (the peak torque grows with the gain); the
    closed loop's κ at that gain (:func:`mmlib.kappa.kappa_from_poles`).
    ``budgeted(gain)``, if given, is the part of ``G`` whose torque is held to
    the budget (default all of ``G``); ``peak_torque`` reports the total.
    ``observer`` (an :class:`mmlib.observers.Observer`), if given, makes the loop
    ``tau = -G x_hat`` with the estimate of what the rig measures: the closed loop is plant
    plus observer, released from ``observer.initial(x0)``, its κ
    :meth:`~mmlib.observers.Observer.kappa` and its excursion and rate the plant's.
    """
    t = np.linspace(0.0, t_end, samples)
    part = feedback if budgeted is None else budgeted
    xs = x0 if observer is None else observer.initial(x0)

    def run(g):
        A, _ = _loop(model, joints, feedback(g), observer)
        return A, peak_torque(A, _torque(part(g), observer), xs, t)

    lo, hi = np.log(gain_range[0]), np.log(gain_range[1])
    _, p_lo = run(np.exp(lo))
    _, p_hi = run(np.exp(hi))
    if p_lo > budget:
        g = np.exp(lo)
    elif p_hi <= budget:
        g = np.exp(hi)
    else:
        for _ in range(iterations):
            mid = 0.5 * (lo + hi)
            if run(np.exp(mid))[1] > budget:
                hi = mid
            else:
                lo = mid
        g = np.exp(lo)
    A, p_part = run(g)
    # matched: the budgeted torque is within 1 % of the budget (not where the bisection
    # stopped at the edge of stability, or the bracket could not reach it)
    matched = bool(np.isfinite(p_part) and abs(p_part / budget - 1.0) <= 0.01)
    pk = peak_torque(A, _torque(feedback(g), observer), xs, t)
    stable = verdict(np.linalg.eigvals(A)) != "unstable"
    if observer is None:
        try:
            kap = kappa_from_poles(A, model.M, model.K).kappa
        except ValueError:
            kap = np.nan
        exc, rate = joint_peaks(A, x0, model.index(list(joints)), t)
    else:
        kap = observer.kappa(A)
        exc, rate = observer.joint_peaks(A, xs, t)
    return MethodDesign(float(g), float(kap), float(pk), matched, stable, exc, rate)


def match_total_torque(model: LinearModel, joints: Sequence[str], G: np.ndarray,
                       x0: np.ndarray, budget: float, *, t_end: float,
                       scale_range: tuple[float, float] = (1e-3, 1e1), scan: int = 41,
                       iterations: int = 20, samples: int = 800,
                       observer=None) -> MethodDesign:
    """The largest factor ``s`` whose feedback ``s G`` has total peak joint torque ``budget``.

    Every joint's torque, the whole feedback scaled by one factor (the reading ``"total"``
    of :data:`INERTIAL_BUDGETS`).  The peak torque of ``s G`` need not grow with ``s``
    (a full state feedback scaled down can lose stability: the stiff PD weakens under the
    elastic feedback), so the bracket is found by a scan down from the top of
    ``scale_range`` (``scan`` factors, evenly spaced in ``log s``): the first factor whose
    closed loop is not unstable and whose peak torque is within the budget, with the factor
    above it over the budget; then bisection in ``log s`` between the two.  Not matched
    (flagged) where no such crossing exists in the range.

    ``observer``: as :func:`match_torque` (the estimate in place of the state, the same
    scan and bisection on the plant-plus-observer loop).

    Returns
    -------
    MethodDesign
        ``gain`` is ``s``; torque, excursion and rate on ``samples`` points of
        ``[0, t_end]``.
    """
    G = np.asarray(G, float)
    t = np.linspace(0.0, t_end, samples)
    xs = x0 if observer is None else observer.initial(x0)

    def over(s):  # the torque of s G exceeds the budget (or has no finite peak)
        A, T = _loop(model, joints, s * G, observer)
        return not peak_torque(A, T, xs, t) <= budget

    logs = np.linspace(np.log(scale_range[1]), np.log(scale_range[0]), scan)
    hi = lo = None
    prev_over = over(np.exp(logs[0]))
    for a, b in zip(logs[:-1], logs[1:]):
        now_over = over(np.exp(b))
        if prev_over and not now_over:
            hi, lo = a, b
            break
        prev_over = now_over
    if hi is None:  # no crossing: the top of the range (under budget) or the bottom (over)
        s0 = np.exp(logs[0] if not over(np.exp(logs[0])) else logs[-1])
    else:
        for _ in range(iterations):
            mid = 0.5 * (lo + hi)
            if over(np.exp(mid)):
                hi = mid
            else:
                lo = mid
        s0 = np.exp(lo)
    # the design at s0, with match_torque's flags and release metrics (a range of one factor)
    return match_torque(model, joints, lambda s: s * G, x0, budget, t_end=t_end,
                        gain_range=(s0, s0), iterations=0, samples=samples, observer=observer)
