"""The best damping decentralised joint PD can reach, and a full-state LQR reference.

IM and P-PED are two recipes for the joint gains ``P``, ``D`` of the
micro-manipulator (Chapter 3).  How far are they from the best that joint
feedback of the same structure can do?  :func:`damping_bound` maximises the
compendium's eigenvalue κ (:func:`mmlib.kappa.kappa_from_poles`, eq.
4.17-4.18) over *decentralised* joint PD: diagonal ``P >= 0``, ``D >= 0`` on
the chosen micro-manipulator joints, at one configuration or many at once
(:func:`damping_bound_batch`, the closed loops of all configurations and
all search points decomposed in stacks).

The search (named options, each documented below): a compass (pattern)
search in the logarithms of the gains relative to a reference IM design
(``P_ref = diag(M_rr) omega_1^2``, ``D_ref = diag(M_rr) omega_1``, eq. 3.32
on the diagonal), from several starts -- the caller's gains (IM's, P-PED's)
and :data:`DEFAULT_STARTS` multiples of the reference.  The bound returned
is never below the κ of any start (the starts' own κ, evaluated exactly,
are part of the maximum), so "bound >= IM, P-PED" holds by construction
wherever their gains are starts; the search makes it a useful bound, not a
proof of optimality (κ is not concave in the gains).

:func:`lqr_reference` -- the full-state linear-quadratic regulator with the
same actuators (torques on the same joints) whose peak joint torque after
the release of §5.1.2 equals a given budget (IM's, :func:`pd_peak_torque`), for
comparison.  Both peaks are those of the exact response of
:func:`mmlib.simulate.peak_torque` (the matrix exponential).

References
----------
Van Vliet (1997), §3.3-3.4 (joint PD gains), §4.4 (κ), §5.1.2 (release from
``[1 cm, 0]``), Chapter 7.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
import scipy.linalg as sla

from .gains import closed_loop_matrices
from .closedloop import state_matrix
from .kappa import kappa_from_poles, kappa_from_poles_batch
from .modal import check_symmetric_pd, stiff_coordinates
from .simulate import peak_torque
from .structures import LinearModel

__all__ = ["DEFAULT_STARTS", "Bound", "damping_bound", "damping_bound_batch", "LQRReference",
           "lqr_reference", "pd_peak_torque", "reference_gains"]

#: Default starts of the search, ``(p, d)`` multiples of the reference design
#: ``P_ref = diag(M_rr) omega_1^2``, ``D_ref = diag(M_rr) omega_1`` (IM of eq. 3.32 on
#: the diagonal with zeta = 0.5, a softer and a stiffer variant).
DEFAULT_STARTS = ((1.0, 1.0), (0.3, 0.5), (3.0, 2.0))

_LOG_LO, _LOG_HI = -18.0, 8.0  # search box of log(gain / reference)


@dataclass
class Bound:
    """Result of :func:`damping_bound`.

    Attributes
    ----------
    kappa : float
        The largest eigenvalue κ found (1/s).
    P, D : ndarray
        Diagonal gain matrices that reach it.
    kappa_starts : ndarray
        κ of each start as given (NaN where no pole qualifies).
    from_start : bool
        True if a start's own gains are the best found (the search did not
        improve on it).
    iterations : int
    """

    kappa: float
    P: np.ndarray
    D: np.ndarray
    kappa_starts: np.ndarray
    from_start: bool
    iterations: int


def reference_gains(model: LinearModel, joints: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
    """``diag(M_rr) omega_1^2`` and ``diag(M_rr) omega_1``: the scale of the search.

    ``omega_1`` is the first frequency with the joints locked (§3.4.1).
    """
    r = model.index(list(joints))
    K = model.K
    e = stiff_coordinates(model, joints)
    Mee, Kee = model.M[np.ix_(e, e)], K[np.ix_(e, e)]
    check_symmetric_pd("M_ee", Mee)
    w1 = float(np.sqrt(max(sla.eigh(Kee, Mee, eigvals_only=True)[0], 0.0)))
    m = np.diag(model.M)[r]
    return m * w1**2, m * w1


def _kappa_stack(M, K, P, D, idx, objective):
    A = closed_loop_matrices(M, K, P, D, idx)
    bk = kappa_from_poles_batch(A, M, K, dominant=objective, missing="nan")
    return bk.kappa


def damping_bound_batch(models: Sequence[LinearModel], joints: Sequence[str], *,
                        starts: Sequence[Sequence[tuple]] | None = None,
                        default_starts: Sequence[tuple[float, float]] = DEFAULT_STARTS,
                        objective: str = "first_mode", step: float = 1.0,
                        min_step: float = 0.05, max_iter: int = 60) -> list[Bound]:
    """:func:`damping_bound` for many configurations, searched together.

    Parameters
    ----------
    models : sequence of LinearModel
        One plant per configuration, all with the same coordinates; joints
        free (zero stiffness on ``joints``), locked joints already dropped.
    joints : sequence of str
        The joints with PD gains.
    starts : sequence of sequence of (P, D), optional
        Per configuration, extra starts: ``P``, ``D`` diagonal matrices or
        vectors of their diagonals (e.g. IM's and P-PED's gains).  Zero
        gains start at the bottom of the search box.
    default_starts : sequence of (p, d)
        Multiples of :func:`reference_gains` used as further starts.
    objective : {"first_mode", "slowest_strain"}
        κ rule maximised (:func:`mmlib.kappa.kappa_from_poles`): the
        compendium's κ (default), or the slowest strain-carrying pole, which
        also stops the search from buying first-mode damping with a slower
        strain mode.
    step : float
        Initial step in ``log(gain)`` (1: a factor e).
    min_step : float
        The search of a configuration stops when its step falls below this.
    max_iter : int
        Iteration limit (each iteration evaluates ``4 r`` neighbours of every
        configuration and start, in one stack).

    Returns
    -------
    list of Bound
    """
    models = list(models)
    N = len(models)
    if N == 0:
        return []
    names = models[0].names
    if any(m.names != names for m in models):
        raise ValueError("all models must have the same coordinates")
    if objective not in ("first_mode", "slowest_strain"):
        raise ValueError(f"objective must be 'first_mode' or 'slowest_strain', got {objective!r}")
    joints = list(joints)
    idx = models[0].index(joints)
    r = len(idx)
    M = np.stack([m.M for m in models])
    K = np.stack([m.K for m in models])
    refs = [reference_gains(m, joints) for m in models]
    Pref = np.array([p for p, _ in refs])
    Dref = np.array([d for _, d in refs])
    x0, owner, given = [], [], []
    for i in range(N):
        extra = [] if starts is None else list(starts[i])
        for P, D in extra:
            p = np.diag(P) if np.ndim(P) == 2 else np.asarray(P, float)
            d = np.diag(D) if np.ndim(D) == 2 else np.asarray(D, float)
            given.append((i, p, d))
            with np.errstate(divide="ignore"):
                x = np.concatenate([np.log(np.maximum(p, 0) / Pref[i]),
                                    np.log(np.maximum(d, 0) / Dref[i])])
            x0.append(np.clip(x, _LOG_LO, _LOG_HI))
            owner.append(i)
        for a, b in default_starts:
            x0.append(np.concatenate([np.full(r, np.log(a)), np.full(r, np.log(b))]))
            owner.append(i)
    X = np.array(x0)
    owner = np.array(owner)
    S = len(X)

    def gains(Xs, own):
        return (np.exp(Xs[:, :r]) * Pref[own], np.exp(Xs[:, r:]) * Dref[own])

    def evaluate(Xs, own):
        p, d = gains(Xs, own)
        P = np.zeros((len(Xs), r, r))
        D = np.zeros((len(Xs), r, r))
        P[:, np.arange(r), np.arange(r)] = p
        D[:, np.arange(r), np.arange(r)] = d
        f = _kappa_stack(M[own], K[own], P, D, idx, objective)
        return np.where(np.isfinite(f), f, -np.inf)

    f = evaluate(X, owner)
    h = np.full(S, float(step))
    E = np.concatenate([np.eye(2 * r), -np.eye(2 * r)])
    it = 0
    while it < max_iter and np.any(h >= min_step):
        it += 1
        act = np.flatnonzero(h >= min_step)
        C = np.clip(X[act, None, :] + h[act, None, None] * E[None], _LOG_LO, _LOG_HI)
        own = np.repeat(owner[act], len(E))
        fc = evaluate(C.reshape(-1, 2 * r), own).reshape(len(act), len(E))
        j = np.argmax(fc, axis=1)
        best = fc[np.arange(len(act)), j]
        up = best > f[act] * (1 + 1e-9) + 1e-12
        X[act[up]] = C[up, j[up]]
        f[act[up]] = best[up]
        h[act[~up]] *= 0.5
    out = []
    for i in range(N):
        mine = np.flatnonzero(owner == i)
        k = mine[np.argmax(f[mine])]
        p, d = gains(X[k:k + 1], owner[k:k + 1])
        best_k, bestP, bestD, from_start = float(f[k]), np.diag(p[0]), np.diag(d[0]), False
        ks = []
        for j, pg, dg in (g for g in given if g[0] == i):
            A = closed_loop_matrices(M[i], K[i], np.diag(pg), np.diag(dg), idx)
            kk = kappa_from_poles_batch(A, M[i], K[i], dominant=objective, missing="nan").kappa[0]
            ks.append(kk)
            if np.isfinite(kk) and kk >= best_k:
                best_k, bestP, bestD, from_start = float(kk), np.diag(pg), np.diag(dg), True
        out.append(Bound(best_k, bestP, bestD, np.array(ks), from_start, it))
    return out


def damping_bound(model: LinearModel, joints: Sequence[str], *,
                  starts: Sequence[tuple] = (), **options) -> Bound:
    """Largest eigenvalue κ decentralised joint PD reaches at one configuration.

    Maximises κ (:func:`mmlib.kappa.kappa_from_poles`) over diagonal
    ``P >= 0``, ``D >= 0`` on ``joints`` of ``model`` (the plant: joints
    free, locked joints dropped); see the module notes and
    :func:`damping_bound_batch` for the options.

    Parameters
    ----------
    model : LinearModel
    joints : sequence of str
    starts : sequence of (P, D)
        Gains to start from and to beat (e.g. IM's and P-PED's diagonal
        gains); the result is never below their κ.
    **options
        ``default_starts``, ``objective``, ``step``, ``min_step``,
        ``max_iter`` of :func:`damping_bound_batch`.

    Returns
    -------
    Bound

    References
    ----------
    Van Vliet (1997), §3.3-3.4, §4.4 (eq. 4.17-4.18), Chapter 7.
    """
    return damping_bound_batch([model], joints, starts=[list(starts)], **options)[0]


@dataclass
class LQRReference:
    """Result of :func:`lqr_reference`.

    Attributes
    ----------
    kappa : float
        Eigenvalue κ of the LQR closed loop (1/s).
    rho : float
        Control weight ``R = rho I`` that meets the torque budget.
    peak_torque : float
        Largest joint torque magnitude after the release (Nm).
    matched : bool
        False where even the cheapest control tried (largest ``rho``) or the
        most expensive exceeds or cannot use the budget (flag, not a result).
    """

    kappa: float
    rho: float
    peak_torque: float
    matched: bool


def lqr_reference(model: LinearModel, joints: Sequence[str], x0: np.ndarray,
                  torque_budget: float, *, t_end: float | None = None,
                  rho_range: tuple[float, float] = (1e-6, 1e6), iterations: int = 24
                  ) -> LQRReference:
    """Full-state LQR with torques on ``joints`` and the peak torque of a budget.

    ``u = -G x`` minimising ``integral(x^T Q x + rho u^T u)`` with
    ``Q = blockdiag(K + K_j, M)`` -- the structural strain energy plus the
    kinetic energy, with a small joint-position weight ``K_j`` (one
    thousandth of ``max diag K`` per joint, so that the joints are
    detectable and return to their nominal configuration) -- and ``rho``
    found by bisection in ``log rho`` so that the peak ``|u|`` after the
    release ``x0`` equals ``torque_budget`` (the same torque as IM's for
    the same initial deflection, issue 14).

    Parameters
    ----------
    model : LinearModel
        Plant (joints free, locked joints dropped).
    joints : sequence of str
    x0 : ndarray, shape (2n,)
        Initial state (:func:`mmlib.simulate.base_deflection_state`).
    torque_budget : float
        Peak joint torque allowed (Nm).
    t_end : float, optional
        Horizon of the peak search (default 10 periods of the first locked
        mode).
    rho_range : (float, float)
        Bracket of the bisection.
    iterations : int

    Returns
    -------
    LQRReference
    """
    n = model.n
    idx = model.index(list(joints))
    M, K = model.M, model.K
    Minv = np.linalg.inv(M)
    A0 = state_matrix(M, K)
    Bq = np.zeros((n, len(idx)))
    Bq[idx, np.arange(len(idx))] = 1.0
    B = np.vstack([np.zeros((n, len(idx))), Minv @ Bq])
    Kj = np.zeros((n, n))
    Kj[idx, idx] = 1e-3 * np.abs(np.diag(K)).max()
    Q = sla.block_diag(K + Kj, M)
    if t_end is None:
        w1 = 2 * np.pi * np.sqrt(max(np.sort(np.abs(np.linalg.eigvals(Minv @ (K + Kj))))[
            len(idx)], 1e-12)) / (2 * np.pi)
        t_end = 10 * 2 * np.pi / max(w1, 1e-6)
    t = np.linspace(0.0, t_end, 1500)

    def design(rho):
        Pr = sla.solve_continuous_are(A0, B, Q, rho * np.eye(len(idx)))
        G = B.T @ Pr / rho
        Acl = A0 - B @ G
        return Acl, G, peak_torque(Acl, G, np.asarray(x0, float), t)

    lo, hi = np.log(rho_range[0]), np.log(rho_range[1])
    _, _, peak_lo = design(np.exp(lo))  # expensive control: large torque
    _, _, peak_hi = design(np.exp(hi))  # cheap control: small torque
    matched = peak_hi <= torque_budget <= peak_lo
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        _, _, pk = design(np.exp(mid))
        if pk > torque_budget:
            lo = mid
        else:
            hi = mid
    rho = float(np.exp(hi))
    Acl, G, pk = design(rho)
    kap = kappa_from_poles(Acl, M, K).kappa
    return LQRReference(float(kap), rho, float(pk), bool(matched))


def pd_peak_torque(model: LinearModel, joints: Sequence[str], P: np.ndarray, D: np.ndarray,
                   x0: np.ndarray, *, t_end: float, samples: int = 4000) -> float:
    """Largest joint torque ``|P q_r + D q_r'|`` after the release ``x0`` (Nm).

    The exact response of the closed loop (:func:`mmlib.simulate.peak_torque`, the
    matrix exponential) on ``samples`` points of ``[0, t_end]``; ``inf`` for unstable
    gains.  The torque budget of :func:`lqr_reference` and of the Chapter 1 methods
    (issue 14).
    """
    idx = model.index(list(joints))
    n = model.n
    A = closed_loop_matrices(model.M, model.K, P, D, idx)[0]
    G = np.zeros((len(idx), 2 * n))
    G[:, idx] = P
    G[:, [n + i for i in idx]] = D
    return peak_torque(A, G, np.asarray(x0, float), np.linspace(0.0, t_end, samples))
