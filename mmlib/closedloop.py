"""The one closed loop: state matrix, poles and one stability verdict.

Every linear closed loop of the compendium -- the design model under joint PD gains
(eq. 3.1 with ``tau_r = -P q_r - D q_r'``), the test bed's truth model with its gains
acting through input and output maps, the passive plant, a stack of configurations
-- is ``x' = A x`` with ``x = [q, q']`` and

.. math::

    A = \\begin{bmatrix} 0 & I \\\\ -M^{-1} (K + P') & -M^{-1} (C + D') \\end{bmatrix}

where ``P'``, ``D'`` are the joint gains placed on the controlled coordinates
(``idx``) or mapped through an input matrix ``B`` and an output matrix ``E``
(``B P E``, ``B D E``: the test bed's joints act on its plant's coordinates that
way).  :func:`state_matrix` builds it, for one configuration or a stack of them
(leading axis), and nothing else in :mod:`mmlib` does (``tests/test_structure.py``
greps for the pattern).

Stability has one tolerance, :data:`STABILITY_RTOL`, and three states
(:func:`verdict`):

``"unstable"``
    a pole with ``Re s > STABILITY_RTOL * max|s|``;
``"marginal"``
    no such pole, but one with ``|Re s| <= STABILITY_RTOL * max|s|``: a zero or
    rounding-level pole pair, the joint direction that a rank-deficient gain (full
    P-PED on three joints, eq. 3.20: rank two) leaves without stiffness or damping,
    or a mode no gain reaches;
``"stable"``
    every pole with ``Re s < -STABILITY_RTOL * max|s|``.

For a discrete loop (:func:`discrete_verdict`) the same tolerance is taken relative to
the unit circle: ``|z| > 1 + STABILITY_RTOL`` is unstable, ``|z| >= 1 - STABILITY_RTOL``
marginal.  The tolerance is 1e-6 because the rounding-level poles of the compendium
lie below 1e-8 of the largest pole (full P-PED's double zero pole splits into real
parts of up to 3.5e-6 1/s against poles of ~1e3 1/s; the discrete loops' marginal
spectral radii lie within 4e-13 of 1) while the smallest genuine margins lie above
4e-6 (the discrete loops' nearest spectral radius to 1 that is not rounding-level:
``data/derived/tables/full_matrix_stability.csv``).

The tolerance is also a resolution: a mode whose κ (``-2 Re s``, eq. 4.17) is below
``2 STABILITY_RTOL max|s|`` -- 8e-3 1/s on LAURA-SARA, whose fastest joint poles lie
near 4e3 1/s -- is ``"marginal"``, not ``"stable"`` (diagonal P-PED at
``(-15, -90, 0)`` deg leaves the first mode with κ = 3.7e-5 1/s).  ``stable``
flags elsewhere (:attr:`mmlib.gains.ClosedLoop.stable`) mean *not unstable*.

The κ of a closed loop is read three ways, named in :data:`mmlib.kappa.READINGS` and
computed by :func:`mmlib.kappa.reading` (the columns of
:data:`mmlib.performance.KAPPA_COLUMNS`):

``"first_mode"``
    ``-2 Re s`` of the pole carrying the locked first structural mode (eq. 4.17;
    :func:`mmlib.kappa.kappa_from_poles`), the compendium's eigenvalue κ;
``"slowest_strain"``
    ``-2 Re s`` of the least-damped pole that carries strain energy (the same
    function, ``dominant="slowest_strain"``);
``"time_history"``
    the fitted decay of the strain energy of a simulated release (eq. 4.18;
    :func:`mmlib.simulate.free_response`, the one response routine, then
    :func:`mmlib.kappa.fit_decay`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

__all__ = ["STABILITY_RTOL", "VERDICTS", "state_matrix", "verdict", "discrete_verdict",
           "not_unstable"]

#: The one stability tolerance (see the module notes).
STABILITY_RTOL = 1e-6

#: The three verdicts, from best to worst.
VERDICTS = ("stable", "marginal", "unstable")


def _place(X: np.ndarray | None, G: np.ndarray | None, idx, B, E, N: int, n: int) -> np.ndarray:
    out = (np.zeros((N, n, n)) if X is None
           else np.array(np.broadcast_to(np.asarray(X, float), (N, n, n))))
    if G is None:
        return out
    G = np.asarray(G, float)
    if B is not None:
        B = np.asarray(B, float)
        E = np.asarray(E, float)
        return out + B @ G @ E
    m = len(idx)
    ii = np.ix_(idx, idx)
    out[:, ii[0], ii[1]] += np.broadcast_to(G, (N, m, m))
    return out


def state_matrix(M: np.ndarray, K: np.ndarray, C: np.ndarray | None = None, *,
                 P: np.ndarray | None = None, D: np.ndarray | None = None,
                 idx: Sequence[int] | None = None, B: np.ndarray | None = None,
                 E: np.ndarray | None = None) -> np.ndarray:
    """State matrix ``A`` of ``M q'' + (C + D') q' + (K + P') q = 0`` (see the module notes).

    Parameters
    ----------
    M, K : ndarray, shape (n, n) or (N, n, n)
        Mass and stiffness (eq. 3.1); a leading axis stacks configurations.
    C : ndarray, optional
        Passive damping (default none).
    P, D : ndarray, shape (r, r) or (N, r, r), optional
        Joint proportional and derivative gains (default none: the passive plant).
    idx : sequence of int, optional
        The ``r`` controlled coordinates the gains act on.
    B, E : ndarray, shape (n, r) and (r, n), optional
        Instead of ``idx``: the gains act as ``B P E`` and ``B D E`` (joint torques
        ``B`` from joint coordinates ``E q``).

    Returns
    -------
    ndarray, shape (2n, 2n) or (N, 2n, 2n)
        With a leading axis if any input had one.

    References
    ----------
    Van Vliet (1997), eq. 3.1 (the equations of motion), §3.2 (joint PD control).
    """
    M = np.asarray(M, float)
    K = np.asarray(K, float)
    if (P is not None or D is not None) and idx is None and B is None:
        raise ValueError("gains need the controlled coordinates idx, or B and E")
    if (B is None) != (E is None):
        raise ValueError("B and E go together")
    arrays = [X for X in (M, K, C, P, D) if X is not None]
    batched = any(np.ndim(X) == 3 for X in arrays)
    N = max((np.shape(X)[0] for X in arrays if np.ndim(X) == 3), default=1)
    n = M.shape[-1]
    idx = None if idx is None else list(idx)
    Kc = _place(K, P, idx, B, E, N, n)
    Cc = _place(C, D, idx, B, E, N, n)
    Minv = np.linalg.inv(np.broadcast_to(M, (N, n, n)))
    A = np.zeros((N, 2 * n, 2 * n))
    A[:, :n, n:] = np.eye(n)
    A[:, n:, :n] = -Minv @ Kc
    A[:, n:, n:] = -Minv @ Cc
    return A if batched else A[0]


def verdict(poles: np.ndarray, rtol: float = STABILITY_RTOL):
    """``"stable"``, ``"marginal"`` or ``"unstable"`` of continuous poles (module notes).

    Parameters
    ----------
    poles : array_like, shape (m,) or (N, m)
        Poles of one loop, or of a stack of loops (one row each).
    rtol : float
        Default :data:`STABILITY_RTOL`; given only to show its effect.

    Returns
    -------
    str, or ndarray of str for a stack
    """
    s = np.asarray(poles, complex)
    one = s.ndim == 1
    s = np.atleast_2d(s)
    tol = rtol * np.abs(s).max(axis=1, keepdims=True)
    unstable = (s.real > tol).any(axis=1)
    marginal = (np.abs(s.real) <= tol).any(axis=1)
    out = np.where(unstable, "unstable", np.where(marginal, "marginal", "stable"))
    return str(out[0]) if one else out


def discrete_verdict(radius, rtol: float = STABILITY_RTOL):
    """The verdict of a discrete loop from its spectral radius ``max |z|`` (module notes).

    Parameters
    ----------
    radius : float or array_like
    rtol : float
        Default :data:`STABILITY_RTOL`.

    Returns
    -------
    str, or ndarray of str
    """
    r = np.asarray(radius, float)
    out = np.where(r > 1.0 + rtol, "unstable", np.where(r >= 1.0 - rtol, "marginal", "stable"))
    return str(out) if out.ndim == 0 else out


def not_unstable(poles: np.ndarray, rtol: float = STABILITY_RTOL):
    """True where :func:`verdict` is ``"stable"`` or ``"marginal"`` (a loop that does not grow)."""
    v = verdict(poles, rtol)
    return (v != "unstable") if isinstance(v, np.ndarray) else v != "unstable"
