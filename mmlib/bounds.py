"""The best joint PD found (a lower bound on the optimum), and a full-state LQR reference.

IM and P-PED are two recipes for the joint gains ``P``, ``D`` of the
micro-manipulator (Chapter 3).  How far are they from the best that joint
feedback of the same structure can do?  :func:`damping_bound` searches for the
largest eigenvalue κ (:func:`mmlib.kappa.kappa_from_poles`, eq. 4.17-4.18; by
default of the slowest strain-carrying pole, :data:`DEFAULT_OBJECTIVE`) over
*decentralised* joint PD -- diagonal ``P >= 0``, ``D >= 0`` on the chosen
micro-manipulator joints -- or over full (coupled) ``P``, ``D``, the output
feedback of the same joint encoders (``structure="coupled"``), optionally within a
peak joint torque after a release (:class:`TorqueLimit`), at one configuration or
many at once (:func:`damping_bound_batch`, the closed loops of all configurations
and all search points decomposed in stacks).

What it returns is the best found, a lower bound on the optimum (κ is not concave
in the gains, and the search is local): ratios of a method's κ to it are upper
bounds on the method's share of the optimum.  The search (named options, each
documented in :func:`damping_bound_batch`): a compass (pattern) search in the
logarithms of the gains relative to a reference IM design (``P_ref = diag(M_rr)
omega_1^2``, ``D_ref = diag(M_rr) omega_1``, eq. 3.32 on the diagonal) from
several starts -- the caller's gains (IM's, P-PED's) and :data:`DEFAULT_STARTS`
multiples of the reference -- then a Nelder-Mead polish from the best point
(:data:`POLISH_ITER`, :data:`POLISH_SCALES`).  The polish is needed: the optimum is
typically a kink where poles coalesce (Appendix B's repeated-pole design, eq.
B.5-B.8), where the compass search stalls; on Appendix B's 2-DOF absorber the search
reaches the analytic optimum (``tests/test_bounds.py``).  The result is never below
the κ of a given start within the limit (their own κ, evaluated exactly, are part of
the maximum).

The torque of a point is the peak of ``|P q_r + D q_r'|`` over the samples of the
limit, from the eigen-decomposition of its closed loop (:func:`peak_torques`, checked
against the matrix exponential of :func:`mmlib.simulate.peak_torque`), computed only
where the search would take the point; points over the limit are rejected.

:func:`lqr_reference` -- the full-state linear-quadratic regulator with the
same actuators (torques on the same joints) whose peak joint torque after
the release of §5.1.2 equals a given budget (IM's, :func:`pd_peak_torque`).  It
uses the full state, not the joint encoders, so it says nothing about what joint
feedback leaves; the output-feedback reference is ``structure="coupled"``.

References
----------
Van Vliet (1997), §3.3-3.4 (joint PD gains), §4.4 (κ), §5.1.2 (release from
``[1 cm, 0]``), Appendix B (the 2-DOF absorber's optimum), Chapter 7.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
import scipy.linalg as sla

from .gains import closed_loop_matrices
from .closedloop import state_matrix
from .kappa import kappa_from_poles, kappa_from_poles_batch
from .modal import check_symmetric_pd, stiff_coordinates
from .simulate import peak_torque
from .structures import LinearModel

__all__ = ["DEFAULT_STARTS", "DEFAULT_OBJECTIVE", "TORQUE_RTOL", "POLISH_ITER", "POLISH_SCALES",
           "TorqueLimit", "Bound", "damping_bound", "damping_bound_batch", "peak_torques",
           "LQRReference", "lqr_reference", "pd_peak_torque", "reference_gains"]

#: Default starts of the search, ``(p, d)`` multiples of the reference design
#: ``P_ref = diag(M_rr) omega_1^2``, ``D_ref = diag(M_rr) omega_1`` (IM of eq. 3.32 on
#: the diagonal with zeta = 0.5, a softer and a stiffer variant).
DEFAULT_STARTS = ((1.0, 1.0), (0.3, 0.5), (3.0, 2.0))

_LOG_LO, _LOG_HI = -18.0, 8.0  # search box of log(gain / reference)


#: The κ rule the search maximises by default: the slowest strain-carrying pole
#: (:data:`mmlib.kappa.READINGS`).  The first-mode pole's κ can be bought with a slower
#: strain mode (OLS at (-165, 120) deg: first-mode 15.79 1/s against slowest-strain
#: 1.51), so a first-mode maximum says little about the damping left.
DEFAULT_OBJECTIVE = "slowest_strain"

#: Relative tolerance of the torque limit: a point is feasible where its peak torque is
#: within ``budget (1 + TORQUE_RTOL)`` (IM's own gains, whose peak is the budget, are).
TORQUE_RTOL = 1e-9

#: Nelder-Mead polish of :func:`damping_bound_batch`: iterations per simplex size, and
#: the sizes of the successive fresh simplices (search coordinates: log-gains).
POLISH_ITER = 60
POLISH_SCALES = (0.3, 0.05, 0.01)


@dataclass(frozen=True)
class TorqueLimit:
    """A peak-torque constraint of :func:`damping_bound_batch`.

    Feasible gains have ``max_k max_i |tau_i(t_k)| <= budget`` for the release ``x0``,
    ``t_k`` the ``samples`` points of ``np.linspace(0, t_end, samples)`` (the samples of
    :func:`pd_peak_torque`), ``tau = P q_r + D q_r'`` on the searched joints.

    Attributes
    ----------
    x0 : ndarray, shape (2n,)
    t_end : float
    samples : int
    budget : float
        Nm.
    """

    x0: np.ndarray
    t_end: float
    samples: int
    budget: float


@dataclass
class Bound:
    """Result of :func:`damping_bound`: the best gains found (a lower bound on the optimum).

    Attributes
    ----------
    kappa : float
        κ of the objective rule at the best gains found (1/s); NaN where no start was
        feasible.
    P, D : ndarray
        Gain matrices that reach it (diagonal for ``structure="decentralised"``).
    kappa_starts : ndarray
        κ of each given start as given (NaN where no pole qualifies or over the budget).
    from_start : bool
        True if a given start's own gains are the best found (the search did not
        improve on it).
    iterations : int
        Compass iterations.
    kappa_first_mode : float
        First-mode κ of the same gains (1/s).
    kappa_start_finals : ndarray
        κ each searched start ended its compass search at (NaN: dropped, over the budget).
    peak_torque, torque_budget : float
        Peak torque of the best gains and the limit (Nm); NaN without a limit.
    kappa_compass : float
        The best κ of the compass search before the polish.
    """

    kappa: float
    P: np.ndarray
    D: np.ndarray
    kappa_starts: np.ndarray
    from_start: bool
    iterations: int
    kappa_first_mode: float = np.nan
    kappa_start_finals: np.ndarray = field(default_factory=lambda: np.zeros(0))
    peak_torque: float = np.nan
    torque_budget: float = np.nan
    kappa_compass: float = np.nan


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


def _kappa_stack(M, K, P, D, idx, objective, C=None):
    A = closed_loop_matrices(M, K, P, D, idx, C)
    bk = kappa_from_poles_batch(A, M, K, dominant=objective, missing="nan")
    return bk.kappa


def _torque_matrix(P, D, idx, n):
    """``G`` of the joint torques ``G x = P q_r + D q_r'`` for a stack of gains."""
    P = np.asarray(P, float)
    G = np.zeros(P.shape[:-1] + (2 * n,))
    G[..., idx] = P
    G[..., [n + i for i in idx]] = D
    return G


def peak_torques(A, G, x0, t_end, samples: int, *, budget=None, chunk: int = 400,
                 cond_max: float = 1e8) -> np.ndarray:
    """Peak torques ``max_k max_i |(G x(t_k))_i|`` of releases, for a stack of closed loops.

    ``x(t) = V exp(Λ t) V^-1 x0`` from the eigen-decomposition ``A = V Λ V^-1`` of each
    closed loop, on the uniform samples ``t_k = k t_end / (samples - 1)``, ``k < samples``
    (the samples of :func:`pd_peak_torque` and :func:`mmlib.simulate.peak_torque` on
    ``np.linspace(0, t_end, samples)``), in chunks of ``chunk`` samples (``exp(Λ t)`` of a
    chunk from the previous one's times ``exp(Λ chunk dt)``): a closed loop is
    done once the envelope ``sum_j |(G V)_ij c_j| exp(Re(λ_j) t)`` (an upper bound of
    every later sample, all poles decaying) is below its peak so far, or, with ``budget``,
    once its peak exceeds the budget (or its envelope is within it).  A loop whose modal
    sum amplifies the state more than ``cond_max`` (``max_i sum_j |V_ij c_j| / max|x0|``,
    ``c = V^-1 x0``: near a defective ``A``, e.g. the coalescing poles of Appendix B's
    optimum, where the modes cancel) is computed by :func:`mmlib.simulate.peak_torque`
    instead (the matrix exponential, exact there too).  Conjugate pole pairs are summed
    once (twice the real part).

    Parameters
    ----------
    A : ndarray, shape (N, m, m)
    G : ndarray, shape (N, r, m) or (r, m)
    x0 : ndarray, shape (N, m) or (m,)
    t_end : float or ndarray, shape (N,)
    samples : int
    budget : float or ndarray, shape (N,), optional
        Where given, the test ``peak <= budget`` is all that is computed: a loop is done
        once its peak exceeds the budget (reported with a peak known only to exceed it)
        or once the envelope is within it (reported with its peak so far, within the
        budget).
    chunk : int
    cond_max : float

    Returns
    -------
    ndarray, shape (N,)
        ``inf`` for a loop with a growing pole.
    """
    A = np.asarray(A, float)
    N, m = A.shape[0], A.shape[1]
    G = np.broadcast_to(np.asarray(G, float), (N,) + np.shape(G)[-2:])
    x0 = np.broadcast_to(np.asarray(x0, float), (N, m))
    t_end = np.broadcast_to(np.asarray(t_end, float), (N,))
    dt = t_end / max(int(samples) - 1, 1)
    lim = None if budget is None else np.broadcast_to(np.asarray(budget, float), (N,))
    out = np.zeros(N)
    s, V = np.linalg.eig(A)
    s = s.astype(complex)
    V = V.astype(complex)
    smax = np.maximum(np.abs(s).max(axis=1), 1.0)
    unstable = s.real.max(axis=1) > 1e-12 * smax
    out[unstable] = np.inf
    todo = np.flatnonzero(~unstable)
    a = np.zeros((N,) + G.shape[1:2] + (m,), complex)
    amp = np.full(N, np.inf)
    if todo.size:
        with np.errstate(all="ignore"):
            c = np.linalg.solve(V[todo], x0[todo].astype(complex)[..., None])[..., 0]
            a[todo] = np.einsum("brm,bmk->brk", G[todo].astype(complex), V[todo]) * c[:, None, :]
            # amplification of the modal sum, max_i sum_j |V_ij c_j| / max|x0| (large near a
            # defective A, where the modes cancel)
            amp[todo] = (np.abs(V[todo]) * np.abs(c)[:, None, :]).sum(axis=2).max(axis=1) / \
                np.maximum(np.abs(x0[todo]).max(axis=1), 1e-300)
    slow = ~unstable & ~(amp <= cond_max)
    for i in np.flatnonzero(slow):
        out[i] = peak_torque(A[i], G[i], x0[i], np.linspace(0.0, t_end[i], int(samples)))
    todo = np.flatnonzero(~unstable & ~slow)
    if todo.size:
        # conjugate pairs: u = sum over Im s >= 0 of w Re(a e^{s t}), w = 2 for a pair, 1 real
        tol = 1e-12 * smax[todo, None]
        neg = s[todo].imag < -tol
        order = np.argsort(neg, axis=1, kind="stable")
        keep_m = int((~neg).sum(axis=1).max())
        order = order[:, :keep_m]
        sr = np.take_along_axis(s[todo], order, axis=1)
        w = np.where(np.take_along_axis(s[todo].imag, order, axis=1) > tol, 2.0, 1.0)
        w = np.where(np.take_along_axis(neg, order, axis=1), 0.0, w)
        ar_ = np.take_along_axis(a[todo], np.broadcast_to(order[:, None, :],
                                 (todo.size, a.shape[1], keep_m)), axis=2) * w[:, None, :]
        s_, a = np.zeros((N, keep_m), complex), np.zeros((N, a.shape[1], keep_m), complex)
        s_[todo], a[todo] = sr, ar_
        s = s_
        sub = np.arange(todo.size)
        k = np.arange(min(int(chunk), int(samples)))
        with np.errstate(over="ignore", invalid="ignore"):
            E = np.exp(s[todo, :, None] * (dt[todo, None] * k[None])[:, None, :])  # first chunk
            z = np.exp(s[todo] * (dt[todo] * len(k))[:, None])  # one chunk on
        for k0 in range(0, int(samples), len(k)):
            if not sub.size:
                break
            if k0:
                E = E * z[sub, :, None]
            n_k = min(len(k), int(samples) - k0)
            with np.errstate(over="ignore", invalid="ignore"):
                u = np.matmul(a[todo[sub]], E[:, :, :n_k]).real
                pk = np.abs(u).max(axis=(1, 2))
            pk = np.where(np.isfinite(pk), pk, np.inf)
            out[todo[sub]] = np.maximum(out[todo[sub]], pk)
            t_last = dt[todo[sub]] * (k0 + n_k - 1)
            env = (np.abs(a[todo[sub]]) * np.exp(s[todo[sub]].real * t_last[:, None])[:, None, :]
                   ).sum(axis=2).max(axis=1)
            if lim is None:
                done = env <= out[todo[sub]]
            else:
                done = (out[todo[sub]] > lim[todo[sub]]) | (env <= lim[todo[sub]])
            keep = ~done
            sub, E = sub[keep], E[keep]
    return out


def damping_bound_batch(models: Sequence[LinearModel], joints: Sequence[str], *,
                        starts: Sequence[Sequence[tuple]] | None = None,
                        default_starts: Sequence[tuple[float, float]] = DEFAULT_STARTS,
                        objective: str = DEFAULT_OBJECTIVE, step: float = 1.0,
                        min_step: float = 0.05, max_iter: int = 60,
                        torque: Sequence[TorqueLimit | None] | None = None,
                        structure: str = "decentralised", polish: int = POLISH_ITER,
                        polish_scales: Sequence[float] = POLISH_SCALES,
                        shrink_tries: int = 4) -> list[Bound]:
    """:func:`damping_bound` for many configurations, searched together.

    The search, per configuration: a compass (pattern) search from every start (all
    configurations' starts and their ``4 r`` neighbours, ``r`` the number of joints,
    decomposed in one stack per iteration), then a Nelder-Mead polish from the best point
    found (all configurations in lockstep, ``polish`` iterations from a fresh simplex of
    each size of ``polish_scales``).  The polish is there because the optimum is typically
    a kink where two poles coalesce (Appendix B's design, eq. B.5-B.8): a compass search
    with axis directions stalls on the ridge leading to it (on the 2-DOF absorber it stops
    at 66-99 % of the analytic κ; ``tests/test_bounds.py``).

    With a torque limit a point is feasible where its peak torque (:func:`peak_torques`)
    is within ``budget (1 + TORQUE_RTOL)``; infeasible points are rejected (treated as
    ``-inf``, the torque computed only where the point would otherwise be accepted).  A
    start over the budget is scaled down (all gains divided by ``e``, up to
    ``shrink_tries`` times) and dropped if still over.

    Parameters
    ----------
    models : sequence of LinearModel
        One plant per configuration, all with the same coordinates; joints
        free (zero stiffness on ``joints``), locked joints already dropped;
        with its passive damping where it has one (:attr:`LinearModel.C`).
    joints : sequence of str
        The joints with PD gains.
    starts : sequence of sequence of (P, D), optional
        Per configuration, extra starts: ``P``, ``D`` diagonal matrices or
        vectors of their diagonals (e.g. IM's and P-PED's gains).  Zero
        gains start at the bottom of the search box.  Their own κ (exact
        gains) is part of the maximum where they are feasible.
    default_starts : sequence of (p, d)
        Multiples of :func:`reference_gains` used as further starts.
    objective : {"slowest_strain", "first_mode"}
        κ rule maximised (:func:`mmlib.kappa.kappa_from_poles`): the slowest
        strain-carrying pole (default, :data:`DEFAULT_OBJECTIVE`), or the pole
        carrying the locked first mode, which a search can buy with a slower
        strain mode (the first-mode κ of the best design is reported either way).
    step : float
        Initial step in ``log(gain)`` (1: a factor e).
    min_step : float
        The compass search of a start stops when its step falls below this.
    max_iter : int
        Iteration limit of the compass search.
    torque : sequence of TorqueLimit or None, optional
        Per configuration, the peak-torque constraint (None: unconstrained).
    structure : {"decentralised", "coupled"}
        ``"decentralised"``: diagonal ``P >= 0``, ``D >= 0`` (log-gains).
        ``"coupled"``: full ``P``, ``D`` (the output feedback of the same
        joint encoders, angles and rates): the diagonal in log-gains, each
        off-diagonal entry ``y sqrt(ref_i ref_j)``, ``y`` starting at 0 and kept in
        the box of the log-gains, ``[-18, 8]``.
    polish : int
        Nelder-Mead iterations per simplex size (0: no polish).
    polish_scales : sequence of float
        Sizes of the polish's successive fresh simplices (in the search coordinates).
    shrink_tries : int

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
    if structure not in ("decentralised", "coupled"):
        raise ValueError(f"structure must be 'decentralised' or 'coupled', got {structure!r}")
    torque = [None] * N if torque is None else list(torque)
    if len(torque) != N:
        raise ValueError(f"torque needs one entry per model ({N}), got {len(torque)}")
    joints = list(joints)
    idx = models[0].index(joints)
    n = models[0].n
    r = len(idx)
    M = np.stack([m.M for m in models])
    K = np.stack([m.K for m in models])
    # the plants' passive damping (LinearModel.C), zero where a plant has none
    Cs = (np.stack([np.zeros((n, n)) if m.C is None else np.asarray(m.C, float)
                    for m in models]) if any(m.C is not None for m in models) else None)

    def damp(own):
        return None if Cs is None else Cs[own]

    refs = [reference_gains(m, joints) for m in models]
    Pref = np.array([p for p, _ in refs])
    Dref = np.array([d for _, d in refs])
    off = [(i, j) for i in range(r) for j in range(r) if i != j] if structure == "coupled" else []
    nx = 2 * r + 2 * len(off)
    limited = np.array([t is not None for t in torque])
    X0s = np.stack([np.zeros(2 * n) if t is None else np.asarray(t.x0, float) for t in torque])
    Tend = np.array([1.0 if t is None else float(t.t_end) for t in torque])
    Tn = {int(t.samples) for t in torque if t is not None}
    if len(Tn) > 1:
        raise ValueError("every torque limit must use the same number of samples")
    samples = Tn.pop() if Tn else 0
    Bud = np.array([np.inf if t is None else float(t.budget) for t in torque])

    def gains(Xs, own):
        P = np.zeros((len(Xs), r, r))
        D = np.zeros((len(Xs), r, r))
        ar = np.arange(r)
        P[:, ar, ar] = np.exp(Xs[:, :r]) * Pref[own]
        D[:, ar, ar] = np.exp(Xs[:, r:2 * r]) * Dref[own]
        for k, (i, j) in enumerate(off):
            P[:, i, j] = Xs[:, 2 * r + k] * np.sqrt(Pref[own, i] * Pref[own, j])
            D[:, i, j] = Xs[:, 2 * r + len(off) + k] * np.sqrt(Dref[own, i] * Dref[own, j])
        return P, D

    def kappa_of(P, D, own, rule=objective):
        f = _kappa_stack(M[own], K[own], P, D, idx, rule, damp(own))
        return np.where(np.isfinite(f), f, -np.inf)

    def feasible_gains(P, D, own):
        ok = np.ones(len(own), bool)
        lim = limited[own]
        if lim.any():
            o = own[lim]
            A = closed_loop_matrices(M[o], K[o], P[lim], D[lim], idx, damp(o))
            pk = peak_torques(A, _torque_matrix(P[lim], D[lim], idx, n), X0s[o], Tend[o],
                              samples, budget=Bud[o] * (1 + TORQUE_RTOL))
            ok[lim] = pk <= Bud[o] * (1 + TORQUE_RTOL)
        return ok

    def evaluate(Xs, own, lazy=False):
        """κ, ``-inf`` where infeasible (``lazy``: κ only, the caller tests the torque)."""
        Xs = np.clip(Xs, _LOG_LO, _LOG_HI)
        P, D = gains(Xs, own)
        f = kappa_of(P, D, own)
        if lazy:
            return f
        w = np.flatnonzero(np.isfinite(f) & limited[own])
        if w.size:
            ok = feasible_gains(P[w], D[w], own[w])
            f[w[~ok]] = -np.inf
        return f

    def feasible(Xs, own):
        P, D = gains(np.clip(Xs, _LOG_LO, _LOG_HI), own)
        return feasible_gains(P, D, own)

    # the starts
    x0, owner, given = [], [], []
    for i in range(N):
        extra = [] if starts is None else list(starts[i])
        for P, D in extra:
            p = np.diag(P) if np.ndim(P) == 2 else np.asarray(P, float)
            d = np.diag(D) if np.ndim(D) == 2 else np.asarray(D, float)
            given.append((i, p, d))
            with np.errstate(divide="ignore"):
                x = np.concatenate([np.log(np.maximum(p, 0) / Pref[i]),
                                    np.log(np.maximum(d, 0) / Dref[i]), np.zeros(nx - 2 * r)])
            x0.append(np.clip(x, _LOG_LO, _LOG_HI))
            owner.append(i)
        for a, b in default_starts:
            x0.append(np.concatenate([np.full(r, np.log(a)), np.full(r, np.log(b)),
                                      np.zeros(nx - 2 * r)]))
            owner.append(i)
    X = np.array(x0).reshape(-1, nx)
    owner = np.array(owner, int)
    f = evaluate(X, owner)
    for _ in range(int(shrink_tries)):  # starts over the budget: all gains / e
        bad = np.flatnonzero(~np.isfinite(f))
        if not bad.size:
            break
        X[bad, :2 * r] -= 1.0
        X[bad, 2 * r:] /= np.e
        f[bad] = evaluate(X[bad], owner[bad])
    h = np.where(np.isfinite(f), float(step), 0.0)  # a start still over the budget: dropped
    E = np.concatenate([np.eye(nx), -np.eye(nx)])
    it = 0
    while it < max_iter and np.any(h >= min_step):
        it += 1
        act = np.flatnonzero(h >= min_step)
        C = np.clip(X[act, None, :] + h[act, None, None] * E[None], _LOG_LO, _LOG_HI)
        own = np.repeat(owner[act], len(E))
        fc = evaluate(C.reshape(-1, nx), own, lazy=True).reshape(len(act), len(E))
        ar = np.arange(len(act))
        checked = np.zeros(fc.shape, bool)
        for _ in range(len(E) + 1):  # the torque of the best candidate only, then the next
            j = np.argmax(fc, axis=1)
            best = fc[ar, j]
            up = best > f[act] * (1 + 1e-9) + 1e-12
            w = np.flatnonzero(up & limited[owner[act]] & ~checked[ar, j])
            if not w.size:
                break
            ok = feasible(C[w, j[w]], owner[act[w]])
            checked[w, j[w]] = True
            fc[w[~ok], j[w[~ok]]] = -np.inf
        X[act[up]] = C[up, j[up]]
        f[act[up]] = best[up]
        h[act[~up]] *= 0.5
    f_starts = f.copy()
    # the polish: Nelder-Mead from each configuration's best point
    top = np.array([np.flatnonzero(owner == i)[np.argmax(f[owner == i])] for i in range(N)])
    xb, fb = X[top].copy(), f[top].copy()
    live = np.flatnonzero(np.isfinite(fb))
    for scale in (polish_scales if polish > 0 else ()):
        if not live.size:
            break
        xs, fs = _nelder_mead(evaluate, feasible, limited, xb[live], fb[live], live, float(scale),
                              int(polish))
        better = fs > fb[live]
        xb[live[better]], fb[live[better]] = xs[better], fs[better]
    out = []
    Pb, Db = gains(np.clip(xb, _LOG_LO, _LOG_HI), np.arange(N))
    for i in range(N):
        mine = np.flatnonzero(owner == i)
        best_k, bestP, bestD, from_start = float(fb[i]), Pb[i], Db[i], False
        ks = []
        for _, pg, dg in (g for g in given if g[0] == i):
            P1, D1 = np.diag(pg)[None], np.diag(dg)[None]
            kk = float(kappa_of(P1, D1, np.array([i]))[0])
            if np.isfinite(kk) and limited[i] and not feasible_gains(P1, D1, np.array([i]))[0]:
                kk = -np.inf
            ks.append(kk if np.isfinite(kk) else np.nan)
            if np.isfinite(kk) and kk >= best_k:
                best_k, bestP, bestD, from_start = kk, P1[0], D1[0], True
        kfm = float(kappa_of(bestP[None], bestD[None], np.array([i]), "first_mode")[0])
        pk = np.nan
        if limited[i]:
            A = closed_loop_matrices(M[i], K[i], bestP[None], bestD[None], idx,
                                     None if Cs is None else Cs[i][None])
            pk = float(peak_torques(A, _torque_matrix(bestP[None], bestD[None], idx, n),
                                    X0s[i], Tend[i], samples)[0])
        fin = f_starts[mine]
        out.append(Bound(best_k if np.isfinite(best_k) else np.nan, bestP, bestD, np.array(ks),
                         from_start, it, kappa_first_mode=kfm if np.isfinite(kfm) else np.nan,
                         kappa_start_finals=np.where(np.isfinite(fin), fin, np.nan),
                         peak_torque=pk, torque_budget=float(Bud[i]) if limited[i] else np.nan,
                         kappa_compass=float(np.nanmax(np.where(np.isfinite(fin), fin, np.nan)))
                         if np.isfinite(fin).any() else np.nan))
    return out


def _nelder_mead(f, feasible, limited, x0, f0, own, scale, iters):
    """Batched Nelder-Mead maximisation from ``x0`` (B, nx), one simplex per row.

    The simplices (``x0`` and ``x0 + scale e_k``) advance in lockstep with the standard
    moves (reflection 1, expansion 2, contractions 1/2, shrink 1/2); the four trial points
    of every row are evaluated in one stack (``f(X, own, lazy=True)``: κ only), and the
    torque (``feasible``) is tested only for the point each row's move would take, an
    infeasible one counting ``-inf`` and the move chosen again.  Returns the best vertex
    and value of each row.
    """
    B, nx = x0.shape
    Sx = x0[:, None, :] + np.vstack([np.zeros((1, nx)), scale * np.eye(nx)])[None]
    Fx = np.empty((B, nx + 1))
    Fx[:, 0] = f0
    Fx[:, 1:] = f(Sx[:, 1:].reshape(-1, nx), np.repeat(own, nx)).reshape(B, nx)
    act = np.arange(B)

    def choose(fr, fe, foc, fic, fbest, fsec, fw):
        ch = np.full(fr.shape, -1)
        ch[(fr > fbest) & (fe > fr)] = 1
        ch[(fr > fbest) & ~(fe > fr)] = 0
        ch[(fr <= fbest) & (fr > fsec)] = 0
        ch[(fr <= fsec) & (fr > fw) & (foc >= fr)] = 2
        ch[(fr <= fw) & (fic > fw)] = 3
        return ch

    for _ in range(iters):
        if not act.size:
            break
        o = np.argsort(-Fx[act], axis=1, kind="stable")
        Sx[act] = np.take_along_axis(Sx[act], o[..., None], axis=1)
        Fx[act] = np.take_along_axis(Fx[act], o, axis=1)
        S_, F_ = Sx[act], Fx[act]
        c = S_[:, :-1].mean(axis=1)
        d = c - S_[:, -1]
        T = np.stack([c + d, c + 2 * d, c + 0.5 * d, c - 0.5 * d], axis=1)
        Ft = f(T.reshape(-1, nx), np.repeat(own[act], 4), lazy=True).reshape(len(act), 4)
        fbest, fsec, fw = F_[:, 0], F_[:, -2], F_[:, -1]
        checked = np.zeros(Ft.shape, bool)
        for _ in range(5):
            ch = choose(*Ft.T, fbest, fsec, fw)
            w = np.flatnonzero((ch >= 0) & limited[own[act]])
            w = w[~checked[w, ch[w]]]
            if not w.size:
                break
            ok = feasible(T[w, ch[w]], own[act[w]])
            checked[w, ch[w]] = True
            Ft[w[~ok], ch[w[~ok]]] = -np.inf
        mv = np.flatnonzero(ch >= 0)
        Sx[act[mv], -1] = T[mv, ch[mv]]
        Fx[act[mv], -1] = Ft[mv, ch[mv]]
        sh = np.flatnonzero(ch < 0)
        if sh.size:
            a = act[sh]
            Sx[a, 1:] = Sx[a, :1] + 0.5 * (Sx[a, 1:] - Sx[a, :1])
            Fx[a, 1:] = f(Sx[a, 1:].reshape(-1, nx), np.repeat(own[a], nx)).reshape(len(a), nx)
        F_ = Fx[act]
        top = F_.max(axis=1)
        fin = np.isfinite(top)
        low = np.where(np.isfinite(F_), F_, top[:, None]).min(axis=1)
        spread = np.where(fin, top - low, 0.0)
        size = np.abs(Sx[act] - Sx[act, :1]).max(axis=(1, 2))
        keep = (size > 1e-7) & ~(fin & (spread <= 1e-10 * np.abs(top)) & (size < 1e-3))
        act = act[keep]
    k = np.argmax(Fx, axis=1)
    return Sx[np.arange(B), k], Fx[np.arange(B), k]


def damping_bound(model: LinearModel, joints: Sequence[str], *,
                  starts: Sequence[tuple] = (), torque: TorqueLimit | None = None,
                  **options) -> Bound:
    """The best joint PD found at one configuration: a lower bound on the optimum κ.

    Maximises κ (:func:`mmlib.kappa.kappa_from_poles`, by default of the slowest
    strain-carrying pole) over diagonal ``P >= 0``, ``D >= 0`` on ``joints`` of ``model``
    (the plant: joints free, locked joints dropped), optionally within a peak-torque
    limit; see the module notes and :func:`damping_bound_batch` for the search and its
    options.  The best found, not a proof of optimality: κ is not concave in the gains.

    Parameters
    ----------
    model : LinearModel
    joints : sequence of str
    starts : sequence of (P, D)
        Gains to start from and to beat (e.g. IM's and P-PED's diagonal
        gains); the result is never below the κ of those within the limit.
    torque : TorqueLimit, optional
    **options
        ``default_starts``, ``objective``, ``step``, ``min_step``, ``max_iter``,
        ``structure``, ``polish``, ``polish_scales``, ``shrink_tries`` of
        :func:`damping_bound_batch`.

    Returns
    -------
    Bound

    References
    ----------
    Van Vliet (1997), §3.3-3.4, §4.4 (eq. 4.17-4.18), Appendix B, Chapter 7.
    """
    return damping_bound_batch([model], joints, starts=[list(starts)], torque=[torque],
                               **options)[0]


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
    A0 = state_matrix(M, K, model.C)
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
    A = closed_loop_matrices(model.M, model.K, P, D, idx, model.C)[0]
    G = np.zeros((len(idx), 2 * n))
    G[:, idx] = P
    G[:, [n + i for i in idx]] = D
    return peak_torque(A, G, np.asarray(x0, float), np.linspace(0.0, t_end, samples))
