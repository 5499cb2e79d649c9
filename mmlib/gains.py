"""Active damping joint gains: Impedance Matching, P-PED and the closed loop.

The design procedures of thesis Chapter 3, for any manipulator given as
matrices (the recipes for the thesis's manipulators, LAURA-SARA, OLS and VS,
are in :mod:`mmlib.recipes`):

* :func:`im_objective` -- ``g(mu, zeta)`` of eq. 3.30;
* :func:`im_gains_full` -- eq. 3.32;
* :func:`im_gains_diagonal` -- the two-joint diagonal solution, eq. 3.33-3.39;
* :func:`im_tuning_frequencies` -- the frequencies IM is tuned to (§3.4.2);
* :func:`virtual_link_lengths`, :func:`virtual_jacobian` -- eq. 3.8-3.11;
* :func:`pped_joint_gains` -- eq. 3.20 from Cartesian spring/damper gains;
* :func:`pped_direction_gains`, :func:`pped_design`,
  :func:`pped_design_principal`, :func:`pped_design_axially_rigid` -- the
  complete P-PED procedure of §3.3.2-3.3.4 (principal directions, Appendix B
  optimum per direction from :mod:`mmlib.msd`, variants A / B, eq. 3.24,
  eq. 3.20, full or diagonal);
* :func:`closed_loop`, :class:`ClosedLoop` -- first-order state matrix and
  poles of ``M q'' + D' q' + (K + P') q = 0`` with joint gains on chosen
  coordinates;
* :class:`GainSet` -- the gains of one manipulator configuration and method,
  with the model they were designed on; :class:`GainStack` -- the same for a
  stack of configurations (the batched designs of :mod:`mmlib.gainmethods`).

:func:`im_gains_full`, :func:`im_gains_diagonal`, :func:`virtual_jacobian`,
:func:`pped_joint_gains` (and so :func:`pped_design_principal`,
:func:`pped_design_axially_rigid`) take one configuration or, with a leading
axis, a stack of them: one formula for both.  :func:`im_tuning_frequencies_batch`
is :func:`im_tuning_frequencies` for a stack.

References
----------
Van Vliet (1997), §3.3.2-3.3.4 (eq. 3.8-3.24), §3.4 (eq. 3.26-3.39),
Appendix B.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from . import msd
from .closedloop import state_matrix, verdict
from .modal import check_symmetric_pd, decouple_translations, modes
from .structures import LinearModel, check_positive

__all__ = [
    "im_objective",
    "im_gains_full",
    "im_gains_diagonal",
    "virtual_link_lengths",
    "virtual_jacobian",
    "pped_joint_gains",
    "pped_direction_gains",
    "PPEDDesign",
    "pped_design",
    "pped_design_principal",
    "pped_design_axially_rigid",
    "im_tuning_frequencies",
    "im_tuning_frequencies_batch",
    "GainSet",
    "GainStack",
    "ClosedLoop",
    "closed_loop",
    "closed_loop_matrices",
]


def im_objective(mu, zeta):
    """Impedance Matching objective ``g(mu, zeta)``, eq. 3.30.

    ``g = mu zeta / (mu^2 (mu^2 - 1)^2 + 4 zeta^2)``, proportional to the mean
    power the derivative gain dissipates for base motion at ``omega_e`` with
    ``mu = omega_e / omega_r`` (eq. 3.29).

    References
    ----------
    Van Vliet (1997), eq. 3.29-3.30, Figure 3.4.
    """
    mu = np.asarray(mu, float)
    zeta = np.asarray(zeta, float)
    return mu * zeta / (mu**2 * (mu**2 - 1.0) ** 2 + 4.0 * zeta**2)


def _check_spd(name: str, A: np.ndarray) -> None:
    """:func:`mmlib.modal.check_symmetric_pd` of one matrix, or of each of a stack (N, n, n)."""
    A = np.asarray(A, dtype=float)
    if A.ndim != 3:
        check_symmetric_pd(name, A)
        return
    if A.shape[1] != A.shape[2]:
        raise ValueError(f"{name} must be a stack of square matrices, got shape {A.shape}")
    if not np.all(np.isfinite(A)):
        raise ValueError(f"{name} contains non-finite entries")
    scale = np.maximum(np.abs(A).max(axis=(1, 2)), 1e-300)
    asym = np.abs(A - np.swapaxes(A, 1, 2)).max(axis=(1, 2))
    w = np.linalg.eigvalsh(A).min(axis=1)  # the rules of check_symmetric_pd, per matrix
    bad = np.flatnonzero((asym > 1e-9 * scale) | (w <= 1e-14 * scale))
    if bad.size:
        i = int(bad[0])
        check_symmetric_pd(f"{name}[{i}]", A[i])  # raises, naming what is wrong


def _check_positive_array(name: str, x) -> np.ndarray:
    """:func:`mmlib.structures.check_positive` of a scalar, or of every entry of an array."""
    x = np.asarray(x, float)
    if x.ndim == 0:
        return np.asarray(check_positive(name, float(x)))
    bad = np.flatnonzero(~(np.isfinite(x) & (x > 0)))
    if bad.size:
        check_positive(f"{name}[{int(bad[0])}]", float(x.ravel()[bad[0]]))
    return x


def im_gains_full(M_rr: np.ndarray, omega_e, zeta: float = 0.5):
    """Full Impedance Matching gain matrices, eq. 3.32.

    ``P = M_rr omega_e^2``, ``D = 2 zeta M_rr omega_e``: every closed-loop
    micro-manipulator frequency (base fixed) is ``omega_e``.

    Parameters
    ----------
    M_rr : ndarray, shape (n, n) or (N, n, n)
        Micro-manipulator mass matrix block (symmetric positive definite); a
        leading axis stacks configurations.
    omega_e : float or ndarray, shape (N,)
        Tuned frequency (rad/s), normally the dominant (first) frequency; one
        per configuration for a stack.
    zeta : float
        Damping ratio (default 0.5, §6.2.2).

    Returns
    -------
    P, D : ndarray
        Shaped as ``M_rr``.

    References
    ----------
    Van Vliet (1997), eq. 3.32, eq. 5.3.
    """
    _check_spd("M_rr", M_rr)
    M = np.asarray(M_rr, float)
    w = _check_positive_array("omega_e", omega_e)
    z = check_positive("zeta", zeta)
    if M.ndim == 3:
        w = np.broadcast_to(w, M.shape[:1])[:, None, None]
    elif w.ndim:
        raise ValueError("one M_rr takes one omega_e")
    else:
        w = float(w)
    return M * w**2, 2.0 * z * M * w


def im_gains_diagonal(M_rr: np.ndarray, omega_1, omega_2, zeta: float = 0.5, *,
                      root: str = "rule_of_thumb"):
    """Diagonal two-joint Impedance Matching gains, eq. 3.33-3.39.

    Chooses ``p_1, p_2`` so that the two closed-loop frequencies of the
    micro-manipulator (base fixed, eq. 3.36) are ``omega_1`` and
    ``omega_2``, then ``d_i = 2 zeta sqrt(m_ii p_i)`` (eq. 3.39).  For one
    configuration or, with a leading axis, a stack of them at once (the
    same formula, element by element).

    Parameters
    ----------
    M_rr : ndarray, shape (2, 2) or (N, 2, 2)
        Mass matrix of the two active joints.
    omega_1, omega_2 : float or ndarray, shape (N,)
        Tuned frequencies (rad/s), e.g. the first two LAURA-SARA frequencies
        with SARA locked, reduced by 7 % for the experiments (§3.4.2).
    zeta : float
        Damping ratio (default 0.5).
    root : {"rule_of_thumb", "printed", "other"}
        Eq. 3.37 has two solutions (signs of the square root swapped).
        ``"printed"``: the signs as printed (minus in ``p_1``); without
        inertial coupling it tunes joint 1 alone to ``omega_1``.  ``"other"``:
        the reversed signs.  ``"rule_of_thumb"`` (default, §3.4.2: "focus the
        first mode in the larger micro-manipulator joint"): the solution in
        which the joint with the larger diagonal inertia ``m_ii`` has the
        lower uncoupled frequency ``p_i / m_ii``.

    Returns
    -------
    P, D : ndarray, shape (2, 2) or (N, 2, 2)
        Diagonal gain matrices.

    Raises
    ------
    ValueError
        If the requested pair has no real solution (negative discriminant of
        eq. 3.37), naming the frequencies (and, for a stack, the first
        configuration without one).

    References
    ----------
    Van Vliet (1997), eq. 3.33-3.39.
    """
    _check_spd("M_rr", M_rr)
    M = np.asarray(M_rr, float)
    if M.shape[-2:] != (2, 2):
        raise ValueError(f"M_rr must be 2x2 for the diagonal IM solution, got {M.shape}")
    stack = M.ndim == 3
    w1 = _check_positive_array("omega_1", omega_1)
    w2 = _check_positive_array("omega_2", omega_2)
    if not stack and (w1.ndim or w2.ndim):
        raise ValueError("one M_rr takes one omega_1 and one omega_2")
    if stack:
        w1, w2 = np.broadcast_to(w1, M.shape[:1]), np.broadcast_to(w2, M.shape[:1])
    z = check_positive("zeta", zeta)
    if root not in ("rule_of_thumb", "printed", "other"):
        raise ValueError(f"root must be 'rule_of_thumb', 'printed' or 'other', got {root!r}")
    N = np.linalg.inv(M)
    n11, n22, n12 = N[..., 0, 0], N[..., 1, 1], N[..., 0, 1]
    l1, l2 = w1**2, w2**2
    det = n11 * n22 - n12**2
    disc = (l1 + l2) ** 2 - 4.0 * n11 * n22 * l1 * l2 / det
    bad = np.flatnonzero(np.atleast_1d(disc < 0))
    if bad.size:
        i = int(bad[0])
        at = f"configuration {i}: " if stack else ""
        a, b, d = (float(np.atleast_1d(x)[i]) for x in (w1, w2, disc))
        raise ValueError(
            f"{at}no real diagonal IM gains place the frequencies at omega_1 = {a:.4g} and "
            f"omega_2 = {b:.4g} rad/s: eq. 3.37 discriminant is {d:.4g} < 0 "
            f"(the ratio omega_2/omega_1 = {b / a:.4g} is too close to 1 for this M_rr)")
    r = np.sqrt(disc)
    printed = ((l1 + l2 - r) / (2 * n11), (l1 + l2 + r) / (2 * n22))
    other = ((l1 + l2 + r) / (2 * n11), (l1 + l2 - r) / (2 * n22))
    m11, m22 = M[..., 0, 0], M[..., 1, 1]
    if root == "printed":
        use_printed = np.ones(np.shape(m11), bool)
    elif root == "other":
        use_printed = np.zeros(np.shape(m11), bool)
    else:  # the joint with the larger m_ii (joint 1 on a tie) gets the lower p_i / m_ii
        u1, u2 = printed[0] / m11, printed[1] / m22
        first = m11 >= m22
        use_printed = np.where(first, u1, u2) <= np.where(first, u2, u1)
    p = [np.where(use_printed, printed[k], other[k]) for k in (0, 1)]
    d = [2 * z * np.sqrt(m11 * p[0]), 2 * z * np.sqrt(m22 * p[1])]
    P = np.zeros(M.shape)
    D = np.zeros(M.shape)
    for k in (0, 1):
        P[..., k, k] = p[k]
        D[..., k, k] = d[k]
    return P, D


def virtual_link_lengths(masses: Sequence[float], r_cg: Sequence[float],
                         lengths: Sequence[float]) -> np.ndarray:
    """Virtual manipulator link lengths, eq. 3.8-3.10 (any number of links).

    ``L_vi = (m_i r_i + (sum_{j>i} m_j) L_i) / sum_j m_j``.

    Parameters
    ----------
    masses, r_cg, lengths : sequence of float
        Body masses (kg), frame-to-centre-of-mass distances and frame-to-next-
        frame distances (m) of the micro-manipulator bodies, base excluded
        (the last length is unused).

    References
    ----------
    Van Vliet (1997), eq. 3.8-3.10 (after Vafa [25]).
    """
    m = np.array([check_positive(f"masses[{i}]", v) for i, v in enumerate(masses)])
    r = np.asarray(r_cg, float)
    L = np.asarray(lengths, float)
    if not (len(m) == len(r) == len(L)):
        raise ValueError("masses, r_cg and lengths must have the same length")
    total = m.sum()
    outboard = np.concatenate([np.cumsum(m[::-1])[::-1][1:], [0.0]])
    return (m * r + outboard * L) / total


def virtual_jacobian(Lv: Sequence[float], angles, *, base_angle: float = 0.0,
                     degrees: bool = False) -> np.ndarray:
    """Virtual manipulator Jacobian ``J_cm`` (2 x n), eq. 3.11.

    Parameters
    ----------
    Lv : sequence of float
        Virtual link lengths (:func:`virtual_link_lengths`).
    angles : array_like, shape (n,) or (N, n)
        Nominal relative joint angles; a leading axis stacks configurations
        (then ``J_cm`` has shape ``(N, 2, n)``).
    base_angle : float
        Orientation of the first joint's zero direction in the frame in which
        ``J_cm`` is expressed (0 for the SARA base frame).
    degrees : bool
        Angles in degrees.

    References
    ----------
    Van Vliet (1997), eq. 3.11-3.14.
    """
    conv = np.pi / 180.0 if degrees else 1.0
    th = base_angle * conv + np.cumsum(np.asarray(angles, float) * conv, axis=-1)
    Lv = np.asarray(Lv, float)
    n = len(Lv)
    J = np.zeros(th.shape[:-1] + (2, n))
    for j in range(n):
        J[..., 0, j] = -np.sum(Lv[j:] * np.sin(th[..., j:]), axis=-1)
        J[..., 1, j] = np.sum(Lv[j:] * np.cos(th[..., j:]), axis=-1)
    return J


def pped_joint_gains(J_cm: np.ndarray, K_r: np.ndarray, C_r: np.ndarray, *,
                     diagonal: bool = False):
    """P-PED joint gains ``P = J^T K_r J``, ``D = J^T C_r J`` (eq. 3.20).

    Parameters
    ----------
    J_cm : ndarray, shape (2, n) or (N, 2, n)
        A leading axis stacks configurations (then ``P``, ``D`` are (N, n, n)).
    K_r, C_r : ndarray, shape (2, 2) or (N, 2, 2)
        Cartesian spring and damper gains in the frame of ``J_cm`` (diagonal
        in the principal directions; transformed by eq. 3.24 otherwise).
    diagonal : bool
        Keep only the diagonal of ``P`` and ``D`` (§3.3.4, used in the
        experiments).

    References
    ----------
    Van Vliet (1997), eq. 3.20, §3.3.4.
    """
    J = np.asarray(J_cm, float)
    K_r = np.asarray(K_r, float)
    C_r = np.asarray(C_r, float)
    Jt = np.swapaxes(J, -1, -2)
    P = Jt @ K_r @ J
    D = Jt @ C_r @ J
    # entries that are round-off of an exact zero (cos^2(90 deg) ~ 4e-33) become zero, so
    # that a joint without gain is exactly free (the scale per configuration)
    jmax = np.maximum(np.abs(J).max(axis=(-2, -1)), 1e-300)
    for X, G in ((P, K_r), (D, C_r)):
        tol = 1e-13 * np.abs(G).max(axis=(-2, -1)) * jmax ** 2
        X[np.abs(X) < np.asarray(tol)[..., None, None]] = 0.0
    if diagonal:
        k = np.arange(P.shape[-1])
        Pd, Dd = np.zeros(P.shape), np.zeros(D.shape)
        Pd[..., k, k], Dd[..., k, k] = P[..., k, k], D[..., k, k]
        P, D = Pd, Dd
    return P, D


@dataclass
class ClosedLoop:
    """First-order closed-loop model ``x' = A x``, ``x = [q, q']``.

    Attributes
    ----------
    A : ndarray, shape (2n, 2n)
    poles : ndarray
        Eigenvalues of ``A`` sorted by increasing damping ratio.
    freq_hz : ndarray
        Damped frequency ``|Im s| / 2 pi`` of each pole.
    zeta : ndarray
        Damping ratio ``-Re s / |s|`` (1 for real negative poles).
    """

    A: np.ndarray
    poles: np.ndarray
    freq_hz: np.ndarray
    zeta: np.ndarray

    def lowest(self, n: int = 2, *, fmin_hz: float = 0.05) -> np.ndarray:
        """The ``n`` lowest-frequency oscillatory poles (``Im s > 0``, above ``fmin_hz``).

        These are the slow closed-loop modes -- structural or micro-manipulator
        joint modes alike; which one dominates the elastic response is the
        business of :mod:`mmlib.kappa`.
        """
        sel = self.poles[(self.poles.imag > 0) & (self.freq_hz > fmin_hz)]
        return sel[np.argsort(sel.imag)][:n]

    @property
    def verdict(self) -> str:
        """``"stable"``, ``"marginal"`` or ``"unstable"``, under the one tolerance of
        :mod:`mmlib.closedloop` (:func:`mmlib.closedloop.verdict`)."""
        return verdict(self.poles)

    @property
    def stable(self) -> bool:
        """Not unstable: :attr:`verdict` is ``"stable"`` or ``"marginal"``.

        Full P-PED on three joints (eq. 3.20, rank two) leaves a joint direction
        without stiffness or damping, a double zero pole that rounding splits into
        real parts of about 1e-8 of the largest pole: marginal, not an instability.
        """
        return self.verdict != "unstable"


def closed_loop(M: np.ndarray, K: np.ndarray, P: np.ndarray, D: np.ndarray,
                idx: Sequence[int], C: np.ndarray | None = None, *,
                require_stable: bool = False) -> ClosedLoop:
    """Closed loop of ``M q'' + C q' + K q = tau`` with ``tau_r = -P q_r - D q_r'``.

    Parameters
    ----------
    M, K : ndarray, shape (n, n)
        Manipulator mass and stiffness (eq. 3.1).
    P, D : ndarray, shape (m, m)
        Joint proportional and derivative gains acting on the coordinates
        ``idx`` (the micro-manipulator joints ``q_r``).
    idx : sequence of int
        Indices of the controlled coordinates.
    C : ndarray, optional
        Passive damping matrix (default none).
    require_stable : bool
        Raise ``ValueError`` (naming the worst pole) if the closed loop has a
        pole in the right half plane.

    Returns
    -------
    ClosedLoop
    """
    check_symmetric_pd("M", M)
    A = state_matrix(M, K, C, P=P, D=D, idx=list(idx))
    s = np.linalg.eigvals(A)
    mag = np.abs(s)
    zeta = np.where(mag > 0, -s.real / np.where(mag > 0, mag, 1.0), 1.0)
    order = np.argsort(zeta)
    s, zeta = s[order], zeta[order]
    cl = ClosedLoop(A, s, np.abs(s.imag) / (2 * np.pi), zeta)
    if require_stable and not cl.stable:  # the verdict of mmlib.closedloop
        worst = s[np.argmax(s.real)]
        raise ValueError(f"unstable gains: closed-loop pole {worst:.4g} has positive real part "
                         f"({worst.imag / (2 * np.pi):.3g} Hz)")
    return cl


def pped_direction_gains(m_hat: Sequence[float], k_hat: Sequence[float], m_r: float, *,
                         variant: str = "both", branch: str = "repeated"):
    """Optimal spring and damper gains along each principal direction (§3.3.3-3.3.4).

    Parameters
    ----------
    m_hat, k_hat : sequence of float
        Base mass (kg) and stiffness (N/m) along each principal translational
        direction (diagonals of eq. 3.23).  ``numpy.inf`` marks a rigid
        direction (an axially rigid link, §5.1.1).
    m_r : float
        Total micro-manipulator mass (the virtual manipulator's tip mass).
    variant : {"both", "A", "B"}
        ``"both"``: every direction with its own stiffness (the experiments,
        §3.3.4 last paragraph).  ``"A"`` (P-PED_A): the stiffest direction is
        dropped, its gains are zero.  ``"B"`` (P-PED_B): the stiffest
        direction's stiffness is set equal to the most compliant one's.
    branch : {"repeated", "optimal"}
        Passed to :func:`mmlib.msd.optimal_gains_analytic`; the thesis uses
        the repeated-pole design of eq. B.5-B.8 ("repeated").

    Returns
    -------
    k_r, c_r : ndarray
        Gains per direction (N/m, Ns/m).

    References
    ----------
    Van Vliet (1997), §3.3.3, §3.3.4 "Poorly Conditioned Base Stiffness
    Matrix", Appendix B.
    """
    m_hat = np.asarray(m_hat, float)
    k_hat = np.asarray(k_hat, float)
    if m_hat.shape != k_hat.shape or m_hat.ndim != 1:
        raise ValueError("m_hat and k_hat must be 1-D of equal length")
    check_positive("m_r", m_r)
    for i, (m, k) in enumerate(zip(m_hat, k_hat)):
        check_positive(f"m_hat[{i}]", m)
        if not (k > 0):
            raise ValueError(f"k_hat[{i}] must be positive, got {k!r}")
    stiff = int(np.argmax(k_hat))
    k_use = k_hat.copy()
    if variant == "both":
        if not np.all(np.isfinite(k_hat)):
            raise ValueError("variant 'both' needs finite stiffness in every direction; "
                             "use 'A' or 'B' for a rigid direction")
    elif variant == "B":
        k_use[stiff] = k_hat.min()
    elif variant != "A":
        raise ValueError(f"variant must be 'both', 'A' or 'B', got {variant!r}")
    k_r = np.zeros(len(k_hat))
    c_r = np.zeros(len(k_hat))
    for i in range(len(k_hat)):
        if variant == "A" and i == stiff:
            continue
        g = msd.optimal_gains_analytic(m_hat[i], m_r, k_use[i], branch=branch)
        k_r[i], c_r[i] = g.k_r, g.c_r
    return k_r, c_r


@dataclass
class PPEDDesign:
    """The intermediate and final quantities of a P-PED design.

    Attributes
    ----------
    Z : ndarray (2, 2)
        Principal directions (unit columns) in the base frame.
    m_hat, k_hat : ndarray
        Base mass and stiffness along them.
    k_r_hat, c_r_hat : ndarray
        Optimal spring / damper gains per direction.
    K_r, C_r : ndarray (2, 2)
        Cartesian gains in the base frame, eq. 3.24.
    J_cm : ndarray (2, n)
        Virtual manipulator Jacobian.
    P, D : ndarray (n, n)
        Joint gain matrices, eq. 3.20 (diagonal part only if requested).
    """

    Z: np.ndarray
    m_hat: np.ndarray
    k_hat: np.ndarray
    k_r_hat: np.ndarray
    c_r_hat: np.ndarray
    K_r: np.ndarray
    C_r: np.ndarray
    J_cm: np.ndarray
    P: np.ndarray
    D: np.ndarray


def pped_design(M_b: np.ndarray, K_b: np.ndarray, m_r: float, J_cm: np.ndarray, *,
                translations: Sequence[int] = (0, 1), variant: str = "both",
                diagonal: bool = False, branch: str = "repeated") -> PPEDDesign:
    """P-PED joint gains for a micro-manipulator on a (reduced) flexible base.

    The procedure of §3.3.2-3.3.4: take the translational block of the base
    mass and stiffness (``M_b``, ``K_b`` already Guyan-reduced onto the base
    when the structure has mass, §3.3.4 "Significant Macro-Manipulator
    Mass"), decouple it into principal directions (eq. 3.21-3.23, unit-length
    ``Z``), compute the Appendix B optimum per direction
    (:func:`pped_direction_gains`), transform back (eq. 3.24) and map to the
    joints through the virtual manipulator (eq. 3.20).

    Parameters
    ----------
    M_b, K_b : ndarray
        Base mass and stiffness (e.g. 3x3 over ``[x, y, theta]``).
    m_r : float
        Total micro-manipulator mass.
    J_cm : ndarray, shape (2, n)
        Virtual manipulator Jacobian in the base frame (eq. 3.11).
    translations : sequence of int
        Indices of the two translational base coordinates.
    variant : {"both", "A", "B"}
        See :func:`pped_direction_gains`.
    diagonal : bool
        Keep only the diagonals of the joint gain matrices (§3.3.4, the
        experiments).
    branch : {"repeated", "optimal"}
        Appendix B branch for over-damped directions.

    Returns
    -------
    PPEDDesign

    References
    ----------
    Van Vliet (1997), eq. 3.20-3.24, §6.2.1.
    """
    dec = decouple_translations(M_b, K_b, translations)
    return pped_design_principal(dec.Z, dec.m_hat, dec.k_hat, m_r, J_cm, variant=variant,
                                 diagonal=diagonal, branch=branch)


def pped_design_principal(Z: np.ndarray, m_hat, k_hat, m_r: float, J_cm: np.ndarray, *,
                          variant: str = "both", diagonal: bool = False,
                          branch: str = "repeated") -> PPEDDesign:
    """P-PED from given principal directions ``Z`` (columns) and their ``m_hat``, ``k_hat``.

    The core of :func:`pped_design` (eq. 3.24 and 3.20 after the Appendix B
    optimum per direction); also used directly for axially rigid links
    (:func:`pped_design_axially_rigid`).
    """
    Z = np.asarray(Z, float)
    k_r, c_r = pped_direction_gains(m_hat, k_hat, m_r, variant=variant, branch=branch)
    Zi = np.linalg.inv(Z)
    K_r = Zi.T @ np.diag(k_r) @ Zi
    C_r = Zi.T @ np.diag(c_r) @ Zi
    P, D = pped_joint_gains(J_cm, K_r, C_r, diagonal=diagonal)
    return PPEDDesign(Z, np.asarray(m_hat, float), np.asarray(k_hat, float), k_r, c_r, K_r, C_r,
                      np.asarray(J_cm, float), P, D)


def pped_design_axially_rigid(M_b: np.ndarray, K_b: np.ndarray, m_r: float, J_cm: np.ndarray, *,
                              y_index: int = 0, variant: str = "A", diagonal: bool = False,
                              branch: str = "repeated") -> PPEDDesign:
    """P-PED on a base whose link is axially rigid (VS and OLS manipulators, §5.1-5.2).

    The base coordinates hold no axial translation, so the principal
    directions are the link axis (x of the base frame, infinitely stiff) and
    the transverse direction y with ``m_y = M_b[y, y]``, ``k_y = K_b[y, y]``
    (the translational block of eq. 3.22; the rotation is neglected, §3.3.2).
    The axial mass is taken equal to ``m_y`` (the base translates as one
    body), which P-PED_B needs and which makes eq. 5.2 hold.

    Parameters
    ----------
    variant : {"A", "B"}
        P-PED_A drops the axial direction, P-PED_B gives it the transverse
        stiffness (§3.3.4, §5.1.2).
    """
    if variant not in ("A", "B"):
        raise ValueError(f"an axially rigid base needs variant 'A' or 'B', got {variant!r}")
    M_b = np.asarray(M_b, float)
    K_b = np.asarray(K_b, float)
    m_y = float(M_b[y_index, y_index])
    k_y = float(K_b[y_index, y_index])
    return pped_design_principal(np.eye(2), [m_y, m_y], [np.inf, k_y], m_r, J_cm,
                                 variant=variant, diagonal=diagonal, branch=branch)


def im_tuning_frequencies(locked_model, n: int = 2, *, reduction: float = 0.0) -> np.ndarray:
    """Frequencies (rad/s) Impedance Matching is tuned to (§3.4.1-3.4.2).

    The first ``n`` modal frequencies of the manipulator with the
    micro-manipulator locked at its nominal configuration, optionally reduced
    by a fraction: the thesis reduced them by 7 % for the experiments because
    the model over-estimated the measured frequencies (§3.4.2,
    :data:`mmlib.recipes.IM_REDUCTION`); the simulations of Chapter 5 use the
    model frequencies.

    Parameters
    ----------
    locked_model : LinearModel
        Model with the micro-manipulator joints dropped.
    n : int
    reduction : float
        Fraction in [0, 1).
    """
    if not (0.0 <= reduction < 1.0):
        raise ValueError(f"reduction must be in [0, 1), got {reduction!r}")
    w = 2 * np.pi * modes(locked_model).freq_hz[:n]
    return w * (1.0 - reduction)


def im_tuning_frequencies_batch(locked, n: int = 2, *, reduction: float = 0.0) -> np.ndarray:
    """:func:`im_tuning_frequencies` for a stack of locked models at once (§3.4.1-3.4.2).

    The first ``n`` frequencies of ``K v = w^2 M v`` per configuration, by one
    batched Cholesky reduction (``L^-1 K L^-T``, ``M = L L^T``) and one batched
    symmetric eigenvalue problem instead of :func:`mmlib.modal.modes` per
    configuration; the same numbers to rounding (``tests/test_batched.py``).

    Parameters
    ----------
    locked : ModelStack or LinearModel
        Anything with ``M`` and ``K`` of shape ``(N, m, m)`` (or ``(m, m)``): the
        micro-manipulator joints dropped (:meth:`mmlib.models.ModelStack.drop`).
    n : int
    reduction : float
        Fraction in [0, 1).

    Returns
    -------
    ndarray, shape (N, n)
        Rad/s.

    Raises
    ------
    ValueError
        If some ``M`` is not positive definite, naming the first.

    References
    ----------
    Van Vliet (1997), §3.4.1-3.4.2.
    """
    if not (0.0 <= reduction < 1.0):
        raise ValueError(f"reduction must be in [0, 1), got {reduction!r}")
    M = np.asarray(locked.M, float)
    M = M[None] if M.ndim == 2 else M
    K = np.broadcast_to(np.asarray(locked.K, float), M.shape)
    try:
        L = np.linalg.cholesky(M)
    except np.linalg.LinAlgError:
        _check_spd("M", M)  # names the first matrix that is not positive definite
        raise
    Li = np.linalg.inv(L)
    w2 = np.linalg.eigvalsh(Li @ K @ np.swapaxes(Li, 1, 2))
    # rigid-body (zero-stiffness) modes come out as round-off of either sign (as modes)
    w = 2 * np.pi * (np.sqrt(np.clip(w2, 0, None)) / (2 * np.pi))[:, :n]
    return w * (1.0 - reduction)


# --------------------------------------------------------------------------
# the gains of one configuration
# --------------------------------------------------------------------------
@dataclass
class GainSet:
    """Joint gains for one manipulator configuration and method.

    Built by the recipes of :mod:`mmlib.recipes` (§5.1.2, §5.2.2, §6.2).

    Attributes
    ----------
    method : str
        ``"pped_a"``, ``"pped_b"``, ``"pped"`` (both directions, the
        experiments) or ``"im"``.
    joints : list of str
        Coordinates the gains act on (rows/columns of ``P`` and ``D``).
    P, D : ndarray
        Proportional (Nm/rad) and derivative (Nm s/rad) gain matrices.
    locked : list of str
        Micro-manipulator coordinates held (stiffly) at their nominal value
        (the SARA wrist for diagonal IM, §3.4.2); dropped in the closed loop.
    info : dict
        Intermediate quantities (PPEDDesign, tuned frequencies, ...).
    model : LinearModel, optional
        The complete model of the configuration the gains were designed for,
        micro-manipulator joints free (none of ``locked`` dropped); the
        default plant of :meth:`plant` and :meth:`closed_loop`.
    """

    method: str
    joints: list
    P: np.ndarray
    D: np.ndarray
    locked: list
    info: dict
    model: LinearModel | None = field(default=None, repr=False, compare=False)

    def plant(self, model: LinearModel | None = None) -> LinearModel:
        """The model the gains act on: ``model`` (default :attr:`model`), ``locked`` dropped.

        Raises
        ------
        ValueError
            If no model is given and the gain set carries none.
        """
        m = self.model if model is None else model
        if m is None:
            raise ValueError("this GainSet carries no model: pass the model with its "
                             "micro-manipulator free")
        return m.drop(self.locked) if self.locked else m

    def closed_loop(self, model: LinearModel | None = None, *,
                    require_stable: bool = False) -> ClosedLoop:
        """Closed loop of ``model`` (default :attr:`model`) under these gains.

        ``model`` has its micro-manipulator free; the ``locked`` joints are
        dropped (:meth:`plant`) and ``P``, ``D`` act on ``joints``
        (:func:`closed_loop`), with the model's passive damping
        (:attr:`mmlib.structures.LinearModel.C`) where it has one.
        """
        m = self.plant(model)
        return closed_loop(m.M, m.K, self.P, self.D, m.index(self.joints), m.C,
                           require_stable=require_stable)


@dataclass
class GainStack:
    """Joint gains of one method at ``N`` configurations: a stack of :class:`GainSet`.

    Built by the batched designs (:func:`mmlib.gainmethods.design_im_batch`,
    :func:`mmlib.gainmethods.design_pped_batch`) for sweeps over configurations;
    the same gains as the :class:`GainSet` of each configuration.

    Attributes
    ----------
    method : str
    joints : list of str
        Coordinates the gains act on (the same in every configuration).
    P, D : ndarray, shape (N, r, r)
        Proportional and derivative gains per configuration.
    locked : list of str
        Micro-manipulator coordinates held at their nominal value (dropped in
        the closed loop), as :attr:`GainSet.locked`.
    info : dict
        Intermediate quantities, stacked (``omega_tuned`` of shape (N, k), a
        :class:`PPEDDesign` with stacked ``J_cm``, ``P``, ``D``).
    model : ModelStack, optional
        The models the gains were designed for (:class:`mmlib.models.ModelStack`),
        micro-manipulator free.
    """

    method: str
    joints: list
    P: np.ndarray
    D: np.ndarray
    locked: list
    info: dict
    model: object = field(default=None, repr=False, compare=False)

    def __len__(self) -> int:
        return self.P.shape[0]

    def plant(self, model=None):
        """The models the gains act on (default :attr:`model`), ``locked`` dropped."""
        m = self.model if model is None else model
        if m is None:
            raise ValueError("this GainStack carries no model: pass the model stack with its "
                             "micro-manipulator free")
        return m.drop(self.locked) if self.locked else m

    def gain_set(self, i: int) -> GainSet:
        """Configuration ``i`` as a :class:`GainSet` (its model without frames)."""
        info = {}
        for k, v in self.info.items():
            if isinstance(v, PPEDDesign):
                v = PPEDDesign(v.Z, v.m_hat, v.k_hat, v.k_r_hat, v.c_r_hat, v.K_r, v.C_r,
                               v.J_cm[i], v.P[i], v.D[i])
            elif isinstance(v, np.ndarray) and v.ndim and v.shape[0] == len(self):
                v = v[i]
            info[k] = v
        model = None if self.model is None else self.model.model(i)
        return GainSet(self.method, list(self.joints), self.P[i], self.D[i], list(self.locked),
                       info, model=model)


def closed_loop_matrices(M: np.ndarray, K: np.ndarray, P: np.ndarray, D: np.ndarray,
                         idx: Sequence[int], C: np.ndarray | None = None) -> np.ndarray:
    """State matrices ``A`` of :func:`closed_loop` for a stack of configurations at once.

    ``A_i = [[0, I], [-M_i^-1 (K_i + P_i'), -M_i^-1 (C_i + D_i')]]`` with the joint
    gains ``P_i``, ``D_i`` added on the coordinates ``idx`` (eq. 3.1 with
    ``tau_r = -P q_r - D q_r'``), built with batched linear algebra for sweeps
    over configurations or gains.

    Parameters
    ----------
    M, K : ndarray, shape (N, n, n) or (n, n)
    P, D : ndarray, shape (N, r, r) or (r, r)
    idx : sequence of int
        The ``r`` controlled coordinates (the same in every configuration).
    C : ndarray, shape (N, n, n) or (n, n), optional
        Passive damping (default none: the design model of the thesis;
        :func:`mmlib.damping.structural_damping` builds one).

    Returns
    -------
    ndarray, shape (N, 2n, 2n)
    """
    A = state_matrix(M, K, C, P=P, D=D, idx=list(idx))  # the one closed loop
    return A if A.ndim == 3 else A[None]
