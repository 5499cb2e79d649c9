"""Exact free response of the linear closed loop and its strain energy.

The damping simulations of Chapter 5 release the manipulator from an initial
elastic deflection of the micro-manipulator base and record the strain
energy ``V = 1/2 q_e^T K_ee q_e`` (§4.4, §5.1.2).  For a linear model the
response is ``x(t) = expm(A t) x0`` with ``x = [q, q']``; it is computed
here exactly (matrix exponential, no step-size-dependent integrator).

This module is the compendium's one response routine: every time response of a
linear closed loop is a power of the transition matrix ``expm(A dt)``
(:func:`transition_matrix`) -- :func:`free_response` (the strain-energy records),
:func:`release_peaks` and :func:`peak_torque` (the peak joint torques that set the
torque budgets of :mod:`mmlib.bounds` and :mod:`mmlib.methods`), and the piecewise
constant gains of :func:`mmlib.tuning.im_online`.  None of them diagonalises ``A``:
the matrix exponential is exact for a defective ``A`` (a joint without gain, a
repeated pole), where ``W diag(exp(s t)) W^-1`` of an eigen-decomposition fails
silently (an ill-conditioned or singular ``W``).

References
----------
Van Vliet (1997), §4.4 (eq. 4.17-4.18), §5.1.2, §5.2.2.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
import scipy.linalg as sla

from .closedloop import verdict
from .gains import closed_loop
from .modal import guyan
from .structures import LinearModel

__all__ = [
    "transition_matrix",
    "free_response",
    "strain_energy",
    "base_deflection_state",
    "Response",
    "simulate_release",
    "ReleaseMetrics",
    "release_metrics",
    "release_peaks",
    "peak_torque",
    "joint_peaks",
]


def _times(t) -> np.ndarray:
    t = np.asarray(t, float)
    if t.ndim != 1 or t.size < 1:
        raise ValueError("t must be a non-empty 1-D array of times")
    if not np.all(np.isfinite(t)):
        raise ValueError("t contains non-finite values")
    if t[0] < 0 or np.any(np.diff(t) <= 0):
        raise ValueError("t must be non-negative and strictly increasing")
    return t


def _check_system(A, x0):
    A = np.asarray(A, float)
    x0 = np.asarray(x0, float).ravel()
    if A.ndim != 2 or A.shape[0] != A.shape[1] or A.shape[0] != x0.size:
        raise ValueError(f"A must be square of size len(x0) = {x0.size}, got {A.shape}")
    if not (np.all(np.isfinite(A)) and np.all(np.isfinite(x0))):
        raise ValueError("A and x0 must be finite")
    return A, x0


def _uniform(t: np.ndarray) -> bool:
    dt = np.diff(t)
    return bool(dt.size and np.allclose(dt, dt[0], rtol=1e-9, atol=0))


def transition_matrix(A: np.ndarray, dt: float) -> np.ndarray:
    """``expm(A dt)``: the exact transition ``x(t + dt) = expm(A dt) x(t)`` of ``x' = A x``.

    The matrix exponential (:func:`scipy.linalg.expm`), not an eigen-decomposition
    ``W diag(exp(s dt)) W^-1``: exact also for a defective ``A`` (a joint without
    gain, a repeated pole), where the eigenvector matrix ``W`` is singular.

    Parameters
    ----------
    A : ndarray, shape (m, m)
        State matrix.
    dt : float
        Time step (s), finite and non-negative.

    Returns
    -------
    ndarray, shape (m, m)
    """
    A = np.asarray(A, float)
    if A.ndim != 2 or A.shape[0] != A.shape[1]:
        raise ValueError(f"A must be square, got {A.shape}")
    if not np.all(np.isfinite(A)):
        raise ValueError("A must be finite")
    dt = float(dt)
    if not (np.isfinite(dt) and dt >= 0):
        raise ValueError(f"dt must be a finite, non-negative time, got {dt!r}")
    return sla.expm(A * dt)


#: Powers of the transition matrix applied at once by the blocked stepping.
_BLOCK = 256


def _blocked_response(Phi: np.ndarray, x0: np.ndarray, k: int,
                      C: np.ndarray | None = None) -> np.ndarray:
    """``C Phi^j x0`` for ``j = 0 .. k-1`` (``C`` default the identity), in blocks.

    The powers ``Phi^j`` of one block (``j < min(k, 256)``) are formed once, by doubling
    (``Phi^(h + j) = Phi^h Phi^j`` for ``j < h``, ``h = 1, 2, 4, ...``: eight stacked
    products for a block of 256 instead of 255 single ones); each block applies them
    at once to the state at its start, which one product with ``Phi^block`` advances
    to the next block.
    """
    m = Phi.shape[0]
    block = int(min(_BLOCK, k))
    powers = np.empty((block, m, m))
    powers[0] = np.eye(m)
    filled, Ph = 1, Phi  # Ph = Phi^filled
    while filled < block:
        n = min(filled, block - filled)
        powers[filled:filled + n] = Ph @ powers[:n]
        filled += n
        if filled < block:
            Ph = Ph @ Ph
    step = Phi @ powers[-1]
    if C is not None:
        powers = np.asarray(C, float) @ powers
    out = np.empty((k, powers.shape[1]))
    x = x0
    for b in range(0, k, block):
        n = min(block, k - b)
        out[b:b + n] = powers[:n] @ x
        x = step @ x
    return out


def free_response(A: np.ndarray, x0: np.ndarray, t) -> np.ndarray:
    """``x(t_k) = expm(A t_k) x0`` at the sample times ``t`` (exact).

    For uniformly spaced ``t`` the transition matrix ``expm(A dt)`` is formed
    once and applied repeatedly (exact up to round-off, and valid for
    defective ``A``, e.g. a joint without gain); otherwise ``expm`` is
    evaluated at every sample.

    Parameters
    ----------
    A : ndarray, shape (m, m)
        State matrix.
    x0 : ndarray, shape (m,)
        State at ``t = 0``.
    t : array_like, shape (k,)
        Non-negative, strictly increasing times (s).

    Returns
    -------
    X : ndarray, shape (k, m)
    """
    A, x0 = _check_system(A, x0)
    t = _times(t)
    X = np.empty((t.size, x0.size))
    X[0] = sla.expm(A * t[0]) @ x0
    if t.size == 1:
        return X
    if _uniform(t):
        Phi = transition_matrix(A, t[1] - t[0])
        for k in range(1, t.size):
            X[k] = Phi @ X[k - 1]
    else:
        for k in range(1, t.size):
            X[k] = sla.expm(A * t[k]) @ x0
    return X


def strain_energy(q: np.ndarray, K: np.ndarray) -> np.ndarray:
    """``V = 1/2 q^T K q`` for each row of ``q`` (§4.4).

    Parameters
    ----------
    q : ndarray, shape (k, n) or (n,)
        Displacements; for a full model pass ``K`` with zero rows for the
        micro-manipulator joints (eq. 3.2), so that ``V = 1/2 q_e^T K_ee q_e``.
    K : ndarray, shape (n, n)
        Structural stiffness (joint gains excluded).
    """
    q = np.atleast_2d(np.asarray(q, float))
    K = np.asarray(K, float)
    if q.shape[1] != K.shape[0]:
        raise ValueError(f"q has {q.shape[1]} columns but K is {K.shape}")
    return 0.5 * np.einsum("ki,ij,kj->k", q, K, q)


def base_deflection_state(model: LinearModel, base: Sequence[str], q_b0: Sequence[float], *,
                          rigid: Sequence[str] = (), shape: str = "static") -> np.ndarray:
    """Initial state ``[q, q']`` for a release from a base deflection (§5.1.2).

    The base coordinates are set to ``q_b0``, every velocity to zero and the
    micro-manipulator joints to their nominal angles (``q_r = 0``).  The
    thesis does not say how the other elastic coordinates of a structure
    with mass are set; ``shape`` makes this a choice.

    Parameters
    ----------
    model : LinearModel
    base : sequence of str
        Base coordinates deflected.
    q_b0 : sequence of float
        Their initial values (e.g. ``[0.01, 0]`` m, rad for the VS manipulators,
        §5.1.2).
    rigid : sequence of str
        Joint coordinates held at zero (they carry no stiffness, so they do not
        enter the static problem).
    shape : {"static", "base_only"}
        ``"static"`` (default): the deflected shape under a load applied at
        the base alone that produces ``q_b0`` with the joints held -- the
        Guyan shape ``q = T_G q_b0`` (Appendix C, eq. C.7), i.e. how a
        structure is deflected by a force at its tip and released.
        ``"base_only"``: all other elastic coordinates zero (a kinked
        structure; puts much energy into higher modes).

    Returns
    -------
    x0 : ndarray, shape (2n,)
    """
    b = list(base)
    bi = model.index(b)
    qb = np.asarray(q_b0, float).ravel()
    if qb.size != len(b):
        raise ValueError(f"q_b0 must have {len(b)} entries (one per base coordinate), got {qb.size}")
    if not np.all(np.isfinite(qb)):
        raise ValueError("q_b0 must be finite")
    ri = model.index(list(rigid)) if len(rigid) else []
    if set(ri) & set(bi):
        raise ValueError("base and rigid coordinates overlap")
    q = np.zeros(model.n)
    if shape == "static":
        keep = [i for i in range(model.n) if i not in ri]
        Ks = model.K[np.ix_(keep, keep)]
        masters = [keep.index(i) for i in bi]
        _, _, T = guyan(np.eye(len(keep)), Ks, masters)
        q[keep] = T @ qb
    elif shape == "base_only":
        q[bi] = qb
    else:
        raise ValueError(f"shape must be 'static' or 'base_only', got {shape!r}")
    return np.concatenate([q, np.zeros(model.n)])


@dataclass
class Response:
    """Free closed-loop response.

    Attributes
    ----------
    t : ndarray, shape (k,)
    q, qd : ndarray, shape (k, n)
        Displacements and velocities, columns in model order.
    V : ndarray, shape (k,)
        Strain energy of the structure (J).
    A : ndarray
        Closed-loop state matrix used.
    names : list of str
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    V: np.ndarray
    A: np.ndarray
    names: list


def simulate_release(model: LinearModel, rigid: Sequence[str], P: np.ndarray, D: np.ndarray,
                     t, *, base: Sequence[str], q_b0: Sequence[float], shape: str = "static",
                     C: np.ndarray | None = None) -> Response:
    """Release from a base deflection with joint PD gains; exact response and ``V(t)``.

    Parameters
    ----------
    model : LinearModel
        Structure plus micro-manipulator (joint coordinates without stiffness).
    rigid : sequence of str
        Joint coordinates controlled with ``tau_r = -P q_r - D q_r'``.
    P, D : ndarray
        Gain matrices.
    t : array_like
        Sample times (s).
    base, q_b0, shape
        Initial condition, see :func:`base_deflection_state`.
    C : ndarray, optional
        Passive (structural) damping matrix; default the model's own
        (:attr:`mmlib.structures.LinearModel.C`).

    References
    ----------
    Van Vliet (1997), §4.4, §5.1.2.
    """
    ri = model.index(list(rigid))
    cl = closed_loop(model.M, model.K, P, D, ri, model.C if C is None else C)
    x0 = base_deflection_state(model, base, q_b0, rigid=rigid, shape=shape)
    X = free_response(cl.A, x0, t)
    n = model.n
    q, qd = X[:, :n], X[:, n:]
    return Response(np.asarray(t, float), q, qd, strain_energy(q, model.K), cl.A,
                    list(model.names))


@dataclass(frozen=True)
class ReleaseMetrics:
    """The joints' peaks over a simulated release: what a comparison of methods holds equal.

    Attributes
    ----------
    peak_torque_Nm : float
        Largest ``|tau_i| = |(P q_r + D q_r')_i|`` over the joints and the samples (Nm,
        or N for a prismatic joint).
    peak_excursion_rad : float
        Largest ``|q_r,i|`` (rad, or m): how far the joints move from their nominal
        angles; the thesis's reason not to let IM's ζ go to zero (§3.4.1, §5.1.2) and
        its objection to Sharf's method (§1.3).
    peak_rate_rad_per_s : float
        Largest ``|q_r,i'|`` (rad/s, or m/s).
    t_end_s : float
        The last sample time: the peaks are over ``[0, t_end_s]``.
    samples : int
    """

    peak_torque_Nm: float
    peak_excursion_rad: float
    peak_rate_rad_per_s: float
    t_end_s: float
    samples: int


def release_metrics(X: np.ndarray, joint_index: Sequence[int], P: np.ndarray, D: np.ndarray,
                    t) -> ReleaseMetrics:
    """Peak joint torque, excursion and rate of a response ``X`` (:func:`free_response`).

    Parameters
    ----------
    X : ndarray, shape (k, 2n)
        States ``[q, q']`` at the sample times.
    joint_index : sequence of int
        Indices of the controlled joints ``q_r`` in ``q``.
    P, D : ndarray
        The joint gains, ``tau = -P q_r - D q_r'``.
    t : array_like, shape (k,)
        The sample times (s).

    Returns
    -------
    ReleaseMetrics

    Notes
    -----
    The peaks are those of the samples: sample finely enough for the fastest
    pole that carries joint motion (the Chapter 5 window samples the dominant
    pole at 40 points per cycle or more, :class:`mmlib.performance.FitWindow`).
    """
    X = np.atleast_2d(np.asarray(X, float))
    t = _times(t)
    if X.shape[0] != t.size or X.shape[1] % 2:
        raise ValueError(f"X must have one row per time and 2n columns, got {X.shape} for "
                         f"{t.size} times")
    n = X.shape[1] // 2
    idx = [int(i) for i in joint_index]
    q, qd = X[:, idx], X[:, [n + i for i in idx]]
    P, D = np.atleast_2d(np.asarray(P, float)), np.atleast_2d(np.asarray(D, float))
    tau = q @ P.T + qd @ D.T
    return ReleaseMetrics(float(np.abs(tau).max()), float(np.abs(q).max()),
                          float(np.abs(qd).max()), float(t[-1]), int(t.size))


def release_peaks(A: np.ndarray, x0: np.ndarray, joint_index: Sequence[int], P: np.ndarray,
                  D: np.ndarray, t_end: float, *, points_per_cycle: int = 40,
                  max_samples: int = 200_000) -> ReleaseMetrics:
    """:func:`release_metrics` of the exact response on a grid fine enough for every pole.

    A fit window samples for the dominant pole; the joint torque peaks in the first
    instants of a release, carried by faster poles.  Here the grid has
    ``points_per_cycle`` samples per period of the fastest pole of ``A`` (a sampled
    sinusoid's peak is then within ``1 - cos(pi / points_per_cycle)`` = 0.3 % of the
    true one), at most ``max_samples`` over ``[0, t_end]``.  The response is
    ``expm(A dt)`` applied step by step, as :func:`free_response` does, evaluated in
    blocks (the powers ``expm(A dt)^j`` of one block applied at once).

    Parameters
    ----------
    A : ndarray, shape (2n, 2n)
        Closed-loop state matrix.
    x0 : ndarray, shape (2n,)
    joint_index, P, D
        As :func:`release_metrics`.
    t_end : float
        End of the release (s).
    points_per_cycle : int
    max_samples : int

    Returns
    -------
    ReleaseMetrics
        ``samples`` says how finely the peaks were sampled.
    """
    A = np.asarray(A, float)
    x0 = np.asarray(x0, float).ravel()
    if not (np.isfinite(t_end) and t_end > 0):
        raise ValueError(f"t_end must be a positive time, got {t_end!r}")
    w = float(np.abs(np.linalg.eigvals(A)).max())
    dt = 2.0 * np.pi / (points_per_cycle * w) if w > 0 else t_end
    k = int(min(max(np.ceil(t_end / dt), 1), max_samples - 1))
    t = np.linspace(0.0, t_end, k + 1)
    X = _blocked_response(transition_matrix(A, t[1] - t[0]), x0, t.size)
    return release_metrics(X, joint_index, P, D, t)


def peak_torque(A: np.ndarray, G: np.ndarray, x0: np.ndarray, t) -> float:
    """Largest ``|(G x(t_k))_i|`` of the free response ``x(t) = expm(A t) x0`` on ``t``.

    The peak joint torque of a state feedback ``tau = -G x`` (for joint PD gains
    ``G = [P on q_r, D on q_r']``, the torque :func:`release_metrics` reports) after a
    release: the torque budget of :func:`mmlib.bounds.pd_peak_torque`,
    :func:`mmlib.bounds.lqr_reference` and :func:`mmlib.methods.match_torque`.  For
    uniformly spaced ``t`` the torques are ``G expm(A dt)^j x(t_0)``, stepped in blocks
    as :func:`release_peaks` does; otherwise from :func:`free_response`.  Exact (the
    matrix exponential) also for a defective ``A``.

    Parameters
    ----------
    A : ndarray, shape (m, m)
        Closed-loop state matrix.
    G : ndarray, shape (r, m)
        Torques ``G x`` whose peak is taken.
    x0 : ndarray, shape (m,)
        State at ``t = 0``.
    t : array_like, shape (k,)
        Non-negative, strictly increasing sample times (s); the peak is that of the
        samples.

    Returns
    -------
    float
        ``inf`` if ``A`` is unstable (:func:`mmlib.closedloop.verdict`): the torque grows
        without bound, whatever the window shows; ``inf`` also where the response
        overflows floating point although the eigen-solver calls every pole stable (an
        ill-conditioned loop: Sharf's feedback on OLS at ``(-90, -180)`` deg and gain
        1e-4 grows past 1e256 within 20 s), never a finite number read from it.
    """
    A, x0 = _check_system(A, x0)
    G = np.atleast_2d(np.asarray(G, float))
    if G.ndim != 2 or G.shape[1] != x0.size:
        raise ValueError(f"G must have {x0.size} columns, got {G.shape}")
    t = _times(t)
    if verdict(np.linalg.eigvals(A)) == "unstable":
        return float("inf")
    with np.errstate(over="ignore", invalid="ignore"):
        if _uniform(t):
            x = sla.expm(A * t[0]) @ x0 if t[0] > 0 else x0
            tau = _blocked_response(transition_matrix(A, t[1] - t[0]), x, t.size, G)
        else:
            tau = free_response(A, x0, t) @ G.T
    if not np.all(np.isfinite(tau)):  # overflow: no finite peak, beyond any budget
        return float("inf")
    return float(np.abs(tau).max())


def joint_peaks(A: np.ndarray, x0: np.ndarray, joint_index: Sequence[int], t, *,
                n: int | None = None) -> tuple:
    """Peak joint excursion ``|q_r|`` and rate ``|q_r'|`` of the free response on ``t``.

    The two release metrics beside the peak torque (:func:`peak_torque`) for any joint
    feedback (state feedback ``tau = -G x`` included, where :func:`release_metrics` needs
    joint PD gains): the response ``expm(A t) x0`` (:func:`free_response`), its joint
    rows ``q_r`` and ``q_r'``, largest over the joints and the samples.

    Parameters
    ----------
    A : ndarray, shape (N, N)
        Closed-loop state matrix, ``x = [q, q', ...]``.
    x0 : ndarray, shape (N,)
    joint_index : sequence of int
        Indices of the joint coordinates in ``q``.
    t : array_like
        Sample times (s).
    n : int, optional
        Number of coordinates ``q``, the rates ``q'`` following them; default ``N / 2``
        (the state ``[q, q']``).  A larger state carries more after ``q'`` (the estimate
        of a plant-plus-observer loop, :meth:`mmlib.observers.Observer.joint_peaks`).

    Returns
    -------
    excursion_rad, rate_rad_per_s : float
        ``inf`` for an unstable ``A`` (:func:`mmlib.closedloop.verdict`) or a response that
        overflows, as :func:`peak_torque`.
    """
    A, x0 = _check_system(A, x0)
    n = x0.size // 2 if n is None else int(n)
    r = np.asarray(joint_index, int)
    if r.size == 0 or r.min() < 0 or r.max() >= n:
        raise ValueError(f"joint_index must index the {n} coordinates, got {list(r)}")
    t = _times(t)
    if verdict(np.linalg.eigvals(A)) == "unstable":
        return float("inf"), float("inf")
    with np.errstate(over="ignore", invalid="ignore"):
        X = free_response(A, x0, t)
    if not np.all(np.isfinite(X)):
        return float("inf"), float("inf")
    return float(np.abs(X[:, r]).max()), float(np.abs(X[:, n + r]).max())
