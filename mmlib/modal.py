"""Modal analysis, Guyan reduction, translational decoupling, the eq. 3.2 partition.

* :func:`modes` -- undamped modes of ``M q'' + K q = 0``;
* :func:`guyan`, :func:`guyan_model` -- Guyan (static) reduction, Appendix C;
* :func:`decouple_translations` -- principal translational directions of a
  base, eq. 3.21-3.23;
* :class:`Partition`, :func:`split` -- the blocks of eq. 3.2 for
  ``q = [q_e, q_r]``;
* :func:`dominant_mode` -- the dominant elastic mode with the
  micro-manipulator locked (§3.4.1, §4.3.2);
* :func:`eig_checked` -- eigen-decomposition of a closed-loop state matrix
  with every eigenvector checked by its residual.

References
----------
Van Vliet (1997), Appendix C (eq. C.1-C.10), §3.1 (eq. 3.1-3.2), §3.3.4
(eq. 3.21-3.23), §3.4.1, §4.3.2, §6.2.1 (eq. 6.1-6.4), Table 3.1.
R. J. Guyan, Reduction of stiffness and mass matrices, AIAA J. 3(2):380, 1965.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
import scipy.linalg as sla

from .checks import check_coordinate_names
from .structures import LinearModel

__all__ = [
    "ModalResult",
    "modes",
    "guyan",
    "guyan_model",
    "GuyanResult",
    "TranslationalDecoupling",
    "decouple_translations",
    "normalise_shape",
    "check_symmetric_pd",
    "metric_cosine",
    "Partition",
    "split",
    "dominant_mode",
    "absorber_mass_fraction",
    "eig_checked",
    "eig_checked_batch",
]


def metric_cosine(A: np.ndarray, u: np.ndarray, v: np.ndarray) -> float:
    """Cosine of the angle between ``u`` and ``v`` in the metric ``A``.

    ``u^T A v / sqrt(u^T A u  v^T A v)``.  Modes of ``K x = w^2 M x`` are
    orthogonal in both the ``K`` and the ``M`` metric, so a printed pair of
    modes whose ``K``-cosine is far from zero is inconsistent with ``K``
    (used to check Table 3.1 against eq. 6.1).
    """
    A = np.asarray(A, float)
    u = np.asarray(u, float)
    v = np.asarray(v, float)
    return float(u @ A @ v / np.sqrt((u @ A @ u) * (v @ A @ v)))


def check_symmetric_pd(name: str, A: np.ndarray, *, semi: bool = False, rtol: float = 1e-9) -> None:
    """Raise ``ValueError`` naming ``name`` unless ``A`` is symmetric (semi-)definite.

    Parameters
    ----------
    name : str
        Used in the message, e.g. ``"M"`` or ``"K_aa"``.
    A : ndarray
        Square matrix.
    semi : bool
        Accept positive semi-definite.
    """
    A = np.asarray(A, dtype=float)
    if A.ndim != 2 or A.shape[0] != A.shape[1]:
        raise ValueError(f"{name} must be square, got shape {A.shape}")
    if not np.all(np.isfinite(A)):
        raise ValueError(f"{name} contains non-finite entries")
    scale = max(np.abs(A).max(), 1e-300)
    if np.abs(A - A.T).max() > rtol * scale:
        raise ValueError(f"{name} is not symmetric (max asymmetry {np.abs(A - A.T).max():.3g})")
    w = np.linalg.eigvalsh(A)
    tol = -1e-12 * scale if semi else 0.0
    if (w.min() < tol) or (not semi and w.min() <= 1e-14 * scale):
        kind = "positive semi-definite" if semi else "positive definite"
        raise ValueError(f"{name} is not {kind} (smallest eigenvalue {w.min():.3g})")


def normalise_shape(v: np.ndarray, sign_index: int | None = None) -> np.ndarray:
    """Unit Euclidean norm, sign fixed so that ``v[sign_index] > 0``.

    With ``sign_index=None`` the largest-magnitude entry is made positive.
    The thesis prints base mode shapes of unit norm with ``y_S0 > 0``
    (Tables 3.1 and 6.2).
    """
    v = np.asarray(v, dtype=float)
    nrm = np.linalg.norm(v)
    if nrm == 0:
        raise ValueError("cannot normalise a zero mode shape")
    v = v / nrm
    k = int(np.argmax(np.abs(v))) if sign_index is None else sign_index
    return -v if v[k] < 0 else v


@dataclass
class ModalResult:
    """Undamped modes of ``M q'' + K q = 0``.

    Attributes
    ----------
    omega2 : ndarray
        Eigenvalues (rad^2/s^2), ascending.
    freq_hz : ndarray
        ``sqrt(omega2) / 2 pi``.
    vectors : ndarray, shape (n, n)
        Mass-normalised eigenvectors (columns), ``V^T M V = I``.
    names : list of str
        Coordinate names of the rows.
    """

    omega2: np.ndarray
    freq_hz: np.ndarray
    vectors: np.ndarray
    names: list

    def shape(self, mode: int, coords: Sequence[str], *, sign: str | None = None) -> np.ndarray:
        """Mode ``mode`` (0-based) restricted to ``coords``, unit norm.

        Parameters
        ----------
        mode : int
            Mode index, 0 for the lowest.
        coords : sequence of str
            Coordinates to keep (e.g. the SARA base ``x_S0, y_S0, theta_S0``).
        sign : str, optional
            Coordinate whose entry is made positive (default: the largest).
        """
        idx = [self.names.index(c) for c in coords]
        k = None if sign is None else list(coords).index(sign)
        return normalise_shape(self.vectors[idx, mode], k)


def modes(model_or_M, K: np.ndarray | None = None, names: Sequence[str] | None = None) -> ModalResult:
    """Solve the generalised symmetric eigenproblem ``K v = w^2 M v``.

    Parameters
    ----------
    model_or_M : LinearModel or ndarray
        A model, or the mass matrix (then give ``K``).
    K : ndarray, optional
    names : sequence of str, optional
        Row names when matrices are given.

    Returns
    -------
    ModalResult

    Raises
    ------
    ValueError
        If ``M`` is not symmetric positive definite or ``K`` not symmetric
        positive semi-definite.
    """
    if isinstance(model_or_M, LinearModel):
        M, K, names = model_or_M.M, model_or_M.K, model_or_M.names
    else:
        M = np.asarray(model_or_M, float)
        if K is None:
            raise ValueError("K is required when M is given as an array")
        names = list(names) if names is not None else [f"q{i}" for i in range(len(M))]
    check_symmetric_pd("M", M)
    check_symmetric_pd("K", K, semi=True)
    w2, V = sla.eigh(K, M)
    # rigid-body (zero-stiffness) modes come out as round-off of either sign
    return ModalResult(w2, np.sqrt(np.clip(w2, 0, None)) / (2 * np.pi), V, list(names))


@dataclass
class GuyanResult:
    """Guyan-reduced matrices onto master coordinates ``b`` (eq. C.7-C.10).

    Attributes
    ----------
    M_b, K_b : ndarray
        Reduced mass (eq. C.9) and stiffness (eq. C.10).
    T_G : ndarray
        Transformation ``x = T_G x_b`` in the *original* coordinate order.
    masters : list of str
    """

    M_b: np.ndarray
    K_b: np.ndarray
    T_G: np.ndarray
    masters: list


def guyan(M: np.ndarray, K: np.ndarray, masters: Sequence[int]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Guyan (static) reduction onto the master indices.

    Parameters
    ----------
    M, K : ndarray, shape (n, n)
        Symmetric mass and stiffness.
    masters : sequence of int
        Indices kept (``b`` in Appendix C); the others (``a``) carry no
        external force.

    Returns
    -------
    M_b, K_b, T_G : ndarray
        ``K_b = K_bb - K_ab^T K_aa^-1 K_ab`` (eq. C.4/C.10), ``M_b = T_G^T M T_G``
        (eq. C.8-C.9) and ``T_G`` (eq. C.7) with rows in the original order.

    Raises
    ------
    ValueError
        If ``K_aa`` is singular (a slave coordinate without stiffness: a
        mechanism that static condensation cannot remove).

    References
    ----------
    Van Vliet (1997), Appendix C, eq. C.4-C.10.
    """
    M = np.asarray(M, float)
    K = np.asarray(K, float)
    b = list(masters)
    a = [i for i in range(len(K)) if i not in b]
    Kaa, Kab = K[np.ix_(a, a)], K[np.ix_(a, b)]
    if a:
        try:
            c, low = sla.cho_factor(Kaa)
        except np.linalg.LinAlgError:
            raise ValueError(
                "Guyan reduction: K_aa (stiffness of the eliminated coordinates) is singular "
                "or not positive definite; every slave coordinate needs stiffness") from None
        X = sla.cho_solve((c, low), Kab)
    else:
        X = np.zeros((0, len(b)))
    T = np.zeros((len(K), len(b)))
    T[a] = -X
    T[b] = np.eye(len(b))
    Kb = T.T @ K @ T
    Mb = T.T @ M @ T
    return 0.5 * (Mb + Mb.T), 0.5 * (Kb + Kb.T), T


def guyan_model(model: LinearModel, masters: Sequence[str]) -> LinearModel:
    """Guyan-reduce a :class:`LinearModel` onto the named master coordinates.

    References
    ----------
    Van Vliet (1997), Appendix C; §3.3.4 (reduction for P-PED onto the SARA
    base with LAURA and the base body only); §4.1.2 (reduction for the
    Coupling Map with the complete, locked micro-manipulator).
    """
    idx = model.index(list(masters))
    Mb, Kb, T = guyan(model.M, model.K, idx)
    Cb = None if model.C is None else T.T @ model.C @ T  # passive damping, the same map
    return LinearModel(list(masters), Mb, Kb, {}, dict(model.info, guyan_T=T,
                                                       guyan_from=list(model.names)), Cb)


@dataclass
class TranslationalDecoupling:
    """Principal translational directions of a base (eq. 3.21-3.23).

    Attributes
    ----------
    Z : ndarray, shape (2, 2)
        Modal matrix of ``M_TT q'' + K_TT q = 0`` with unit-length columns,
        ordered stiff (largest ``k_hat``) first, as eq. 6.3-6.4 print.
    M_hat, K_hat : ndarray, shape (2, 2)
        ``Z^T M_TT Z`` and ``Z^T K_TT Z`` (diagonal).
    condition_number : float
        ``max(k_hat) / min(k_hat)`` (§6.2.1).
    """

    Z: np.ndarray
    M_hat: np.ndarray
    K_hat: np.ndarray
    condition_number: float

    @property
    def m_hat(self) -> np.ndarray:
        """Diagonal of ``M_hat`` (kg)."""
        return np.diag(self.M_hat).copy()

    @property
    def k_hat(self) -> np.ndarray:
        """Diagonal of ``K_hat`` (N/m)."""
        return np.diag(self.K_hat).copy()


def decouple_translations(M_b: np.ndarray, K_b: np.ndarray, translations: Sequence[int] = (0, 1),
                          *, normalisation: str = "unit") -> TranslationalDecoupling:
    """Diagonalise the translational base dynamics (eq. 3.22-3.23).

    Parameters
    ----------
    M_b, K_b : ndarray
        Base mass and stiffness (Guyan-reduced, 3x3 ``[x, y, theta]``).
    translations : sequence of int
        Indices of the translational coordinates ``q_bT``.
    normalisation : {"unit", "mass"}
        Column scaling of ``Z``.  ``"unit"`` (default): unit-length columns,
        so ``M_hat`` and ``K_hat`` keep units of kg and N/m along the principal
        directions (§3.3.4 calls the diagonal entries "the mass and stiffness
        along the principle directions"); this reproduces eq. 6.3-6.4.
        ``"mass"``: ``Z^T M Z = I`` (then ``K_hat`` holds ``omega^2``).

    Returns
    -------
    TranslationalDecoupling

    References
    ----------
    Van Vliet (1997), eq. 3.21-3.23, eq. 6.3-6.4.
    """
    t = list(translations)
    MTT = np.asarray(M_b, float)[np.ix_(t, t)]
    KTT = np.asarray(K_b, float)[np.ix_(t, t)]
    check_symmetric_pd("M_TT", MTT)
    check_symmetric_pd("K_TT", KTT)
    w2, V = sla.eigh(KTT, MTT)
    if normalisation == "unit":
        V = V / np.linalg.norm(V, axis=0)
    elif normalisation != "mass":
        raise ValueError(f"normalisation must be 'unit' or 'mass', got {normalisation!r}")
    Kh = V.T @ KTT @ V
    Mh = V.T @ MTT @ V
    order = np.argsort(-np.diag(Kh))
    V, Kh, Mh = V[:, order], Kh[np.ix_(order, order)], Mh[np.ix_(order, order)]
    # sign: first non-negligible component positive (directions, not senses)
    for j in range(V.shape[1]):
        k = int(np.argmax(np.abs(V[:, j])))
        if V[k, j] < 0:
            V[:, j] *= -1
    kh = np.diag(Kh)
    return TranslationalDecoupling(V, Mh, Kh, float(kh.max() / kh.min()))


# --------------------------------------------------------------------------
# partition of eq. 3.2 and the dominant mode (§3.4.1)
# --------------------------------------------------------------------------
@dataclass
class Partition:
    """Blocks of eq. 3.2 for ``q = [q_e, q_r]``.

    Attributes
    ----------
    e_names, r_names : list of str
        Elastic and rigid (micro-manipulator joint) coordinates.
    e_idx, r_idx : list of int
        Their indices in the model.
    M_ee, M_er, M_rr, K_ee : ndarray
    """

    e_names: list
    r_names: list
    e_idx: list
    r_idx: list
    M_ee: np.ndarray
    M_er: np.ndarray
    M_rr: np.ndarray
    K_ee: np.ndarray


def split(model: LinearModel, rigid: Sequence[str]) -> Partition:
    """Partition a model into elastic and rigid coordinates (eq. 3.2).

    Parameters
    ----------
    model : LinearModel
    rigid : sequence of str
        The micro-manipulator joint coordinates ``q_r``; every other
        coordinate is elastic.

    Raises
    ------
    ValueError
        If a name is unknown, if ``rigid`` is empty or covers every coordinate,
        or if the rigid coordinates carry stiffness (eq. 3.2 requires
        ``K_er = 0`` and ``K_rr = 0``: the micro-manipulator is rigid and its
        joints are free).

    References
    ----------
    Van Vliet (1997), eq. 3.1-3.2, eq. 4.1.
    """
    if not isinstance(model, LinearModel):
        raise ValueError(f"model must be a LinearModel, got {type(model).__name__}")
    r = check_coordinate_names(model, rigid, "rigid")
    r_idx = model.index(r)
    e_idx = [i for i in range(model.n) if i not in r_idx]
    if not e_idx:
        raise ValueError("rigid covers every coordinate: the model has no elastic coordinates")
    K = np.asarray(model.K, float)
    scale = max(np.abs(K).max(), 1e-300)
    if np.abs(K[r_idx]).max() > 1e-9 * scale:
        raise ValueError(
            f"rigid coordinates {r} carry stiffness (K_er or K_rr non-zero); eq. 3.2 needs "
            "free micro-manipulator joints")
    M = np.asarray(model.M, float)
    return Partition([model.names[i] for i in e_idx], r, e_idx, r_idx,
                     M[np.ix_(e_idx, e_idx)], M[np.ix_(e_idx, r_idx)], M[np.ix_(r_idx, r_idx)],
                     K[np.ix_(e_idx, e_idx)])


def stiff_coordinates(model: LinearModel, joints: Sequence[str], *, rtol: float = 1e-12
                      ) -> list[int]:
    """Indices of the coordinates that are not ``joints`` and carry stiffness.

    The elastic coordinates of a plant whose micro-manipulator joints are free:
    a row of ``K`` whose largest entry is below ``rtol`` times the largest of
    ``K`` belongs to a coordinate with no stiffness (a free joint) and is left
    out, so that ``K_ee`` is positive definite (eq. 3.2).

    Parameters
    ----------
    model : LinearModel
    joints : sequence of str
        The micro-manipulator joints (left out).
    rtol : float

    Returns
    -------
    list of int
    """
    r = set(model.index(list(joints)))
    K = model.K
    scale = max(np.abs(K).max(), 1e-300)
    return [i for i in range(model.n) if i not in r and np.abs(K[i]).max() > rtol * scale]


def dominant_mode(M_ee: np.ndarray, K_ee: np.ndarray, *, mode: int = 0,
                  shape_norm: str = "unit", norm_rows: Sequence[int] | None = None):
    """Dominant elastic mode with the micro-manipulator locked (§3.4.1, §4.3.2).

    Solves ``M_ee qdd_e + K_ee q_e = 0``.  The dominant mode is the pole
    "closest to the real axis" of the locked, undamped system (§3.4.1), i.e.
    the lowest frequency, ``mode=0``; other modes can be chosen (§4.3.1).

    Parameters
    ----------
    M_ee, K_ee : ndarray
    mode : int
        0-based mode index in ascending frequency.
    shape_norm : {"unit", "mass"}
        Scaling of ``q_e~`` (the thesis sets the amplitude ``A = 1`` in
        eq. 4.14 but does not state the scaling of the shape).  ``"unit"``
        (default): unit Euclidean norm over ``norm_rows``, the convention of
        the mode shapes the thesis prints (Tables 3.1, 6.2: unit norm at the
        micro-manipulator base).  ``"mass"``: ``q^T M_ee q = 1``.
    norm_rows : sequence of int, optional
        Rows of ``q_e`` whose Euclidean norm is one for ``"unit"`` (default
        all); e.g. the base coordinates, since only base motion couples to the
        joints (§4.3.2: "the measurements should be made on the
        micro-manipulator base").

    Returns
    -------
    omega : float
        Frequency (rad/s).
    shape : ndarray, shape (ne,)
        Sign fixed so that its largest-magnitude entry is positive.

    References
    ----------
    Van Vliet (1997), §3.4.1, §4.3.1-4.3.2, eq. 4.14.
    """
    check_symmetric_pd("M_ee", M_ee)
    check_symmetric_pd("K_ee", K_ee)
    n = np.shape(M_ee)[0]
    if not (isinstance(mode, (int, np.integer)) and 0 <= mode < n):
        raise ValueError(f"mode must be an integer in [0, {n - 1}], got {mode!r}")
    w2, V = sla.eigh(K_ee, M_ee)
    v = V[:, mode].copy()  # mass-normalised
    if shape_norm == "unit":
        rows = list(range(n)) if norm_rows is None else list(norm_rows)
        nrm = np.linalg.norm(v[rows])
        if nrm == 0:
            raise ValueError("the dominant mode has no motion in norm_rows")
        v = v / nrm
    elif shape_norm != "mass":
        raise ValueError(f"shape_norm must be 'unit' or 'mass', got {shape_norm!r}")
    k = int(np.argmax(np.abs(v)))
    return float(np.sqrt(max(w2[mode], 0.0))), (-v if v[k] < 0 else v)


# --------------------------------------------------------------------------
# closed-loop eigen-decomposition
# --------------------------------------------------------------------------
def eig_checked(A: np.ndarray):
    """Eigenvalues and eigenvectors of a state matrix, each vector checked by its residual.

    Used for the closed-loop state matrix ``x' = A x`` (``x = [q, q']``,
    :func:`mmlib.gains.closed_loop`) whose poles give kappa (eq. 4.17-4.18)
    and whose modes split a release response into its modal strain energies.

    The check: for every pair ``(s_k, w_k)`` from :func:`scipy.linalg.eig`
    the residual ``max |A w_k - s_k w_k|`` must not exceed
    ``1e-8 max(max|A|, 1)``.  LAPACK can return wrong eigenvectors for a
    nearly defective matrix (a free joint whose gain is round-off, e.g.
    ``cos^2(90 deg)`` in P-PED_A, §5.1.2); a vector that fails is recomputed
    as the null vector of ``A - s_k I`` (last right singular vector).  The
    eigenvalues are LAPACK's, unchanged.

    Parameters
    ----------
    A : ndarray, shape (m, m)

    Returns
    -------
    s : ndarray, shape (m,)
        Eigenvalues (complex).
    W : ndarray, shape (m, m)
        Eigenvectors (columns); those that failed the check recomputed.

    References
    ----------
    Van Vliet (1997), §3.4.1 (dominant pole), §4.4 (eq. 4.17-4.18).
    """
    s, W = sla.eig(A)
    scale = max(np.abs(A).max(), 1.0)
    res = np.abs(A @ W - W * s).max(axis=0)
    for k in np.flatnonzero(res > 1e-8 * scale):
        _, _, Vh = np.linalg.svd(A - s[k] * np.eye(len(A)))
        W[:, k] = Vh[-1].conj()
    return s, W


def eig_checked_batch(A: np.ndarray):
    """:func:`eig_checked` for a stack of state matrices, decomposed in one call.

    ``numpy.linalg.eig`` on the 3-D array ``A`` (LAPACK ``geev`` per matrix,
    without the Python loop), then the same residual check per eigenvector:
    a pair whose ``max |A w_k - s_k w_k|`` exceeds ``1e-8 max(max|A_i|, 1)``
    has its vector recomputed as the null vector of ``A_i - s_k I``.

    Parameters
    ----------
    A : ndarray, shape (N, m, m)

    Returns
    -------
    s : ndarray, shape (N, m)
    W : ndarray, shape (N, m, m)
        Eigenvectors in the columns of each ``W[i]``.

    References
    ----------
    Van Vliet (1997), §3.4.1, §4.4 (eq. 4.17-4.18).
    """
    A = np.asarray(A, float)
    if A.ndim != 3 or A.shape[1] != A.shape[2]:
        raise ValueError(f"A must have shape (N, m, m), got {A.shape}")
    s, W = np.linalg.eig(A)
    s = s.astype(complex)
    W = W.astype(complex)
    scale = np.maximum(np.abs(A).max(axis=(1, 2)), 1.0)
    res = np.abs(A @ W - W * s[:, None, :]).max(axis=1)
    bad_i, bad_k = np.nonzero(res > 1e-8 * scale[:, None])
    eye = np.eye(A.shape[1])
    for i, k in zip(bad_i, bad_k):
        _, _, Vh = np.linalg.svd(A[i] - s[i, k] * eye)
        W[i, :, k] = Vh[-1].conj()
    return s, W


def absorber_mass_fraction(model: LinearModel, joints: Sequence[str], *, mode: int = 0) -> float:
    """Share ``m_a`` of a locked mode's modal mass that the joints ``q_r`` carry.

    With the joints locked the structure vibrates in mode ``phi`` of
    ``(M_ee, K_ee)`` (:func:`split`, :func:`dominant_mode`), scaled to unit
    modal mass, ``phi^T M_ee phi = 1``.  Released, the joints let the part
    ``m_a = b^T M_rr^-1 b`` of it move relative to the structure, with the
    inertial coupling ``b = M_re phi``; ``1 - m_a`` stays (the Schur complement
    ``M_ee - M_er M_rr^-1 M_re`` in the mode).  ``0 <= m_a < 1``.

    The compendium's two readings of a micro-manipulator as a tuned absorber
    on the mode both start here, so that they use one quantity:

    * the split of the mode by joints tuned to it (IM, eq. 3.31):
      ``omega_e / sqrt(1 +- sqrt(m_a))``, exact for one joint coupled to one
      mode, about ``omega_e (1 -+ sqrt(m_a) / 2)``
      (:func:`mmlib.freqchange.frequency_readings`, Figure 6.6);
    * Den Hartog's mass ratio, absorber mass over main mass,
      ``mu = m_a / (1 - m_a)`` (:func:`mmlib.tuning.effective_mass_ratio`,
      the compendium's one ``mu``; for the two-mass system of Appendix B it
      is ``m_r / m_b``).

    The thesis's own ``mu`` (eq. 3.27-3.31) is a different quantity, the
    frequency ratio ``omega_e / omega_r`` of :func:`mmlib.gains.im_objective`.

    Parameters
    ----------
    model : LinearModel
        The manipulator with the joints free (no stiffness on ``joints``).
    joints : sequence of str
        The micro-manipulator joints ``q_r``.
    mode : int
        Locked mode (0: the dominant, §3.4.1).

    Returns
    -------
    float

    References
    ----------
    Van Vliet (1997), eq. 3.2 (partition), §3.4.1 (the damped vibration absorber
    analogy), §4.3 (eq. 4.14); Den Hartog (1956), §3.3.
    """
    p = split(model, joints)
    _, q = dominant_mode(p.M_ee, p.K_ee, mode=mode)
    phi = q / np.sqrt(q @ p.M_ee @ q)
    b = p.M_er.T @ phi
    return float(b @ np.linalg.solve(p.M_rr, b))
