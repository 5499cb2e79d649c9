"""Damping performance prediction maps: Coupling, Accelerative Damping, Modal Inertia.

Each map reduces the linearised model at one nominal micro-manipulator
configuration to one scalar; evaluated over a grid of configurations and
normalised to a maximum of one it gives the surfaces of Figures 5.4, 5.10 and
6.7-6.9.

* Coupling Map (CM, §4.1, after Torres): ``Q = G^T K_b^-1 G`` with the
  disturbance matrix ``G = -M_b^-1 M_br`` of the (Guyan-reduced) model on a
  massless structure (eq. 4.3-4.10); the measure is the Euclidean norm of the
  vector of eigenvalues of ``Q``.
* Accelerative Damping Map (ADM, §4.2): ``R = M_er^T K_ee^-1 M_er``
  (eq. 4.11-4.13); the measure is the norm of the eigenvalues of ``R``.
* Modal Inertia Map (MIM, §4.3): ``tau_r,max = M_er^T omega_e^2 q_e~``
  (eq. 4.14-4.16) for the dominant (lowest, §3.4.1) elastic mode with the
  micro-manipulator locked; the measure is ``|tau_r,max|``.

The partition of eq. 3.1-3.2 is ``q = [q_e, q_r]``: ``q_r`` are the
micro-manipulator joint coordinates (they carry no stiffness), ``q_e`` all
others (flexible structure with its joints held by gains, and the
micro-manipulator base); it and the dominant mode come from
:func:`mmlib.modal.split` and :func:`mmlib.modal.dominant_mode`.  The
LAURA-SARA grid of Figures 6.7-6.9 is :func:`mmlib.recipes.laura_sara_grid`.

Also here: re-expressing the base coordinates about another reference point
(the frame-dependence check of §4.1.2) and the change of the dominant mode
when the micro-manipulator is given its gains instead of being locked
(Figures 5.3, 5.6, 6.6).

References
----------
Van Vliet (1997), §3.1 (eq. 3.1-3.2), §3.4.1 (dominant mode), Chapter 4
(eq. 4.1-4.16), §5.1.3 (normalisation, mode-shape error), Appendix C (Guyan
reduction for the CM).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np
import pandas as pd
import scipy.linalg as sla

from .checks import check_coordinate_names
from .modal import check_symmetric_pd, dominant_mode, guyan_model, split
from .progress import Progress
from .structures import LinearModel

__all__ = [
    "coupling_matrix",
    "coupling_measure",
    "coupling_map",
    "accelerative_damping_matrix",
    "accelerative_damping_measure",
    "accelerative_damping_map",
    "modal_inertia",
    "modal_inertia_map",
    "prediction_maps",
    "evaluate_grid",
    "normalise",
    "shift_base_frame",
    "mode_shape_error",
    "DominantModeChange",
    "dominant_mode_change",
]


def _eig_norm(S: np.ndarray) -> float:
    """Euclidean norm of the eigenvalue vector of a symmetric matrix."""
    return float(np.linalg.norm(np.linalg.eigvalsh(0.5 * (S + S.T))))


# --------------------------------------------------------------------------
# Coupling Map
# --------------------------------------------------------------------------
def _coupling_block(name: str, X, rows: int) -> np.ndarray:
    """A finite 2-D mass-coupling block with ``rows`` rows, or ``ValueError`` naming it."""
    X = np.asarray(X, float)
    if X.ndim != 2 or X.shape[0] != rows:
        raise ValueError(f"{name} must have {rows} rows, got shape {X.shape}")
    if not np.all(np.isfinite(X)):
        raise ValueError(f"{name} contains non-finite entries")
    return X


def coupling_matrix(M_b: np.ndarray, M_br: np.ndarray, K_b: np.ndarray) -> np.ndarray:
    """Coupling matrix ``Q = G^T K_b^-1 G``, ``G = -M_b^-1 M_br`` (eq. 4.5, 4.10).

    Parameters
    ----------
    M_b : ndarray, shape (nb, nb)
        Base mass block of the simplified model (eq. 4.2).
    M_br : ndarray, shape (nb, nr)
        Base-joint inertial coupling.
    K_b : ndarray, shape (nb, nb)
        Base stiffness (massless flexible structure).

    Returns
    -------
    Q : ndarray, shape (nr, nr)
        Symmetric positive semi-definite.

    References
    ----------
    Van Vliet (1997), eq. 4.3-4.10 (after Torres [21]).
    """
    check_symmetric_pd("M_b", M_b)
    check_symmetric_pd("K_b", K_b)
    M_br = _coupling_block("M_br", M_br, np.shape(M_b)[0])
    G = -sla.solve(M_b, M_br, assume_a="pos")
    Q = G.T @ sla.solve(K_b, G, assume_a="pos")
    return 0.5 * (Q + Q.T)


def coupling_measure(M_b, M_br, K_b) -> float:
    """Coupling Map value: Euclidean norm of the eigenvalues of ``Q`` (§4.1.1)."""
    return _eig_norm(coupling_matrix(M_b, M_br, K_b))


def coupling_map(model: LinearModel, rigid: Sequence[str], base: Sequence[str]) -> float:
    """Coupling Map value of a model at its nominal configuration.

    The structure's internal coordinates (all elastic coordinates not in
    ``base``) are removed by Guyan reduction of the complete model -- the
    micro-manipulator included -- onto ``base + rigid`` (§4.1.2 "Model
    Simplifications", Appendix C).  A model whose elastic coordinates are
    all base coordinates (massless structure, the VS manipulators of §5.1.1)
    is used as it is.

    Parameters
    ----------
    model : LinearModel
    rigid : sequence of str
        Micro-manipulator joint coordinates ``q_r``.
    base : sequence of str
        Micro-manipulator base coordinates ``q_b``.

    References
    ----------
    Van Vliet (1997), eq. 4.2-4.10, §4.1.2, Appendix C.
    """
    part = split(model, rigid)
    b = check_coordinate_names(model, base, "base")
    if set(b) & set(part.r_names):
        raise ValueError("base and rigid coordinates overlap")
    red = guyan_model(model, b + part.r_names) if len(b) < len(part.e_names) else model
    M_b, M_br, _, K_b, _, _ = red.partition(part.r_names)
    # partition() returns blocks in the order of the non-rigid names; reorder to ``b``
    nb = [n for n in red.names if n not in part.r_names]
    o = [nb.index(n) for n in b]
    return coupling_measure(M_b[np.ix_(o, o)], M_br[o], K_b[np.ix_(o, o)])


# --------------------------------------------------------------------------
# Accelerative Damping Map
# --------------------------------------------------------------------------
def accelerative_damping_matrix(M_er: np.ndarray, K_ee: np.ndarray) -> np.ndarray:
    """Accelerative damping matrix ``R = M_er^T K_ee^-1 M_er`` (eq. 4.13).

    ``1/2 qdd_r^T R qdd_r`` is the strain energy of the structure under the
    wrench ``M_er qdd_r`` that joint accelerations from rest apply (eq.
    4.11-4.12).

    Parameters
    ----------
    M_er : ndarray, shape (ne, nr)
    K_ee : ndarray, shape (ne, ne)
        Symmetric positive definite stiffness of the flexible structure.

    References
    ----------
    Van Vliet (1997), eq. 4.11-4.13.
    """
    check_symmetric_pd("K_ee", K_ee)
    M_er = _coupling_block("M_er", M_er, np.shape(K_ee)[0])
    R = M_er.T @ sla.solve(K_ee, M_er, assume_a="pos")
    return 0.5 * (R + R.T)


def accelerative_damping_measure(M_er, K_ee) -> float:
    """ADM value: Euclidean norm of the eigenvalues of ``R`` (§4.2.1)."""
    return _eig_norm(accelerative_damping_matrix(M_er, K_ee))


def accelerative_damping_map(model: LinearModel, rigid: Sequence[str]) -> float:
    """ADM value of a model at its nominal configuration (eq. 4.11-4.13).

    No reduction is needed: the complete ``K_ee`` and ``M_er`` are used
    (§4.2.1).
    """
    p = split(model, rigid)
    return accelerative_damping_measure(p.M_er, p.K_ee)


# --------------------------------------------------------------------------
# Modal Inertia Map
# --------------------------------------------------------------------------
def modal_inertia(M_ee, K_ee, M_er, *, mode: int = 0, shape_norm: str = "unit",
                  norm_rows: Sequence[int] | None = None) -> np.ndarray:
    """Peak locking torques ``tau_r,max = M_er^T omega_e^2 q_e~`` (eq. 4.16).

    The joint torques that hold the micro-manipulator at its nominal
    configuration at the instant of peak structural acceleration
    ``omega_e^2 q_e~`` of the dominant mode with amplitude ``A = 1``
    (eq. 4.14-4.15).  The modal inertia is ``numpy.linalg.norm`` of the
    result.  Sign convention: the torque is the inertial reaction
    ``M_er^T qdd_e`` as eq. 4.16 prints it.

    Parameters
    ----------
    M_ee, K_ee, M_er : ndarray
    mode, shape_norm, norm_rows
        See :func:`mmlib.modal.dominant_mode`.

    References
    ----------
    Van Vliet (1997), eq. 4.14-4.16.
    """
    M_er = np.asarray(M_er, float)
    if M_er.ndim != 2 or M_er.shape[0] != np.shape(M_ee)[0]:
        raise ValueError(f"M_er must have {np.shape(M_ee)[0]} rows, got shape {M_er.shape}")
    w, q = dominant_mode(M_ee, K_ee, mode=mode, shape_norm=shape_norm, norm_rows=norm_rows)
    return M_er.T @ (w**2 * q)


def modal_inertia_map(model: LinearModel, rigid: Sequence[str], *, mode: int = 0,
                      shape_norm: str = "unit", norm_coords: Sequence[str] | None = None
                      ) -> float:
    """MIM value ``|tau_r,max|`` of a model at its nominal configuration.

    Parameters
    ----------
    model : LinearModel
    rigid : sequence of str
        Micro-manipulator joints (locked for the mode, eq. 4.16).
    mode, shape_norm : see :func:`mmlib.modal.dominant_mode`.
    norm_coords : sequence of str, optional
        Elastic coordinates of unit norm (default all elastic coordinates);
        give the base coordinates for the Table 6.2 convention.

    References
    ----------
    Van Vliet (1997), §4.3.2, eq. 4.14-4.16.
    """
    p = split(model, rigid)
    rows = None
    if norm_coords is not None:
        nc = check_coordinate_names(model, norm_coords, "norm_coords")
        missing = [c for c in nc if c not in p.e_names]
        if missing:
            raise ValueError(f"norm_coords must be elastic coordinates; {missing} are not")
        rows = [p.e_names.index(c) for c in nc]
    tau = modal_inertia(p.M_ee, p.K_ee, p.M_er, mode=mode, shape_norm=shape_norm,
                        norm_rows=rows)
    return float(np.linalg.norm(tau))


def prediction_maps(model: LinearModel, rigid: Sequence[str], base: Sequence[str], *,
                    mode: int = 0, shape_norm: str = "unit", norm_coords=None) -> dict:
    """All three map values at one configuration: ``{"cm", "adm", "mim"}``."""
    return dict(cm=coupling_map(model, rigid, base),
                adm=accelerative_damping_map(model, rigid),
                mim=modal_inertia_map(model, rigid, mode=mode, shape_norm=shape_norm,
                                      norm_coords=norm_coords))


# --------------------------------------------------------------------------
# grids and normalisation
# --------------------------------------------------------------------------
def normalise(values) -> np.ndarray:
    """Divide by the maximum so the map is dimensionless with maximum one (§5.1.3).

    Raises
    ------
    ValueError
        If ``values`` is empty, non-finite, negative or all zero.
    """
    v = np.asarray(values, float)
    if v.size == 0:
        raise ValueError("values must not be empty")
    if not np.all(np.isfinite(v)):
        raise ValueError("values contains non-finite entries")
    if v.min() < 0:
        raise ValueError("map values must be non-negative (norms)")
    if v.max() <= 0:
        raise ValueError("values are all zero: cannot normalise")
    return v / v.max()


def evaluate_grid(build: Callable[[float, float], LinearModel], theta_S1: Sequence[float],
                  theta_S2: Sequence[float], *, rigid: Sequence[str], base: Sequence[str],
                  mode: int = 0, shape_norm: str = "unit", norm_coords=None,
                  progress: bool | None = None) -> pd.DataFrame:
    """Evaluate CM, ADM and MIM over a grid of two nominal joint angles.

    Parameters
    ----------
    build : callable
        ``build(theta_S1, theta_S2) -> LinearModel`` at that configuration.
    theta_S1, theta_S2 : sequence of float
        Grid axes (passed to ``build`` as they are, e.g. degrees).
    rigid, base, mode, shape_norm, norm_coords
        See :func:`prediction_maps`.
    progress : bool, optional
        Print a progress line to the terminal (:func:`mmlib.progress.terminal`) every
        tenth of the grid; default on
        for grids of more than 400 points.

    Returns
    -------
    pandas.DataFrame
        Columns ``theta_s1_deg, theta_s2_deg, cm, adm, mim`` and the
        normalised ``cm_norm, adm_norm, mim_norm`` (maximum one over the grid).
    """
    a1 = np.asarray(theta_S1, float).ravel()
    a2 = np.asarray(theta_S2, float).ravel()
    if a1.size == 0 or a2.size == 0:
        raise ValueError("theta_S1 and theta_S2 must not be empty")
    if not (np.all(np.isfinite(a1)) and np.all(np.isfinite(a2))):
        raise ValueError("theta_S1 and theta_S2 must be finite")
    total = a1.size * a2.size
    progress = total > 400 if progress is None else progress
    rows = []
    bar = Progress("prediction maps", total, stream=None if progress else False)
    for s1 in a1:
        for s2 in a2:
            vals = prediction_maps(build(float(s1), float(s2)), rigid, base, mode=mode,
                                   shape_norm=shape_norm, norm_coords=norm_coords)
            rows.append(dict(theta_s1_deg=s1, theta_s2_deg=s2, **vals))
            bar.step()
    df = pd.DataFrame(rows)
    for c in ("cm", "adm", "mim"):
        df[c + "_norm"] = normalise(df[c].to_numpy())
    return df


# --------------------------------------------------------------------------
# frame dependence (§4.1.2)
# --------------------------------------------------------------------------
def shift_base_frame(model: LinearModel, base: Sequence[str], dx: float, dy: float
                     ) -> LinearModel:
    """Re-express planar base coordinates about a reference point moved by ``(dx, dy)``.

    With ``base = [x, y, theta]`` the displacement of the body-fixed point at
    ``(dx, dy)`` (global axes) from the original reference is
    ``x' = x - dy theta``, ``y' = y + dx theta``, ``theta' = theta``.  The new
    coordinates ``q'`` satisfy ``q = T q'`` and the model becomes
    ``M' = T^T M T``, ``K' = T^T K T``: the same physical system, described
    in a different base frame.

    Parameters
    ----------
    model : LinearModel
    base : sequence of 3 str
        Names of ``x``, ``y`` and ``theta`` of the base frame.
    dx, dy : float
        Offset of the new reference point (m, global axes).

    References
    ----------
    Van Vliet (1997), §4.1.2 "Frame Dependence".
    """
    b = check_coordinate_names(model, base, "base")
    if len(b) != 3:
        raise ValueError(f"base must name x, y and theta, got {b}")
    for nm, v in (("dx", dx), ("dy", dy)):
        if not np.isfinite(float(v)):
            raise ValueError(f"{nm} must be finite, got {v!r}")
    ix, iy, it = model.index(b)
    T = np.eye(model.n)
    # old in terms of new: x = x' + dy theta, y = y' - dx theta
    T[ix, it] = float(dy)
    T[iy, it] = -float(dx)
    M = T.T @ model.M @ T
    K = T.T @ model.K @ T
    return LinearModel(list(model.names), 0.5 * (M + M.T), 0.5 * (K + K.T), {},
                       dict(model.info, base_shift=(float(dx), float(dy))))


# --------------------------------------------------------------------------
# effect of the joint gains on the dominant mode (Figures 5.3, 5.6, 6.6)
# --------------------------------------------------------------------------
def mode_shape_error(u, v, metric: np.ndarray | None = None) -> float:
    """Sine of the angle between two mode shapes (§5.1.3).

    ``sqrt(1 - cos^2)`` with ``cos = u^T W v / sqrt(u^T W u v^T W v)``;
    ``W`` is the identity (the thesis's plain angle) unless ``metric`` is
    given.  Independent of the scaling and sign of either vector.

    References
    ----------
    Van Vliet (1997), §5.1.3 "Modal Inertia Map", Figure 5.6.
    """
    u = np.asarray(u, float).ravel()
    v = np.asarray(v, float).ravel()
    if u.shape != v.shape:
        raise ValueError(f"u and v must have the same length, got {u.size} and {v.size}")
    W = np.eye(u.size) if metric is None else np.asarray(metric, float)
    uu, vv = u @ W @ u, v @ W @ v
    if uu <= 0 or vv <= 0:
        raise ValueError("mode shapes must be non-zero")
    c = (u @ W @ v) / np.sqrt(uu * vv)
    return float(np.sqrt(max(0.0, 1.0 - c * c)))


@dataclass
class DominantModeChange:
    """The dominant mode locked and with joint gains (Figures 5.3, 5.6, 6.6).

    Attributes
    ----------
    omega_locked, omega_gains : float
        Dominant frequency (rad/s) with the micro-manipulator locked and with
        its proportional gains as joint springs.
    frac_change : float
        ``omega_gains / omega_locked - 1``.
    shape_error : float
        Sine of the angle between the two ``q_e`` shapes.
    shape_locked, shape_gains : ndarray
        ``q_e`` parts (unit norm).
    index : int
        Mode index (ascending frequency) of the tracked mode with gains.
    """

    omega_locked: float
    omega_gains: float
    frac_change: float
    shape_error: float
    shape_locked: np.ndarray
    shape_gains: np.ndarray
    index: int


def dominant_mode_change(model: LinearModel, rigid: Sequence[str], P: np.ndarray, *,
                         mode: int = 0, coords: Sequence[str] | None = None
                         ) -> DominantModeChange:
    """Change of the dominant mode when the joints get gains ``P`` instead of being locked.

    The locked dominant mode is mode ``mode`` of ``(M_ee, K_ee)``.  With gains
    the micro-manipulator joints become springs ``P`` ("when IM compliance
    is introduced", §5.1.2-5.1.3) and the undamped modes of
    ``(M, K + P)`` are computed; the tracked mode is the one whose ``q_e``
    part is closest (smallest mode-shape error) to the locked shape.  The
    derivative gains are left out so that frequency and shape stay real, as
    the thesis's "compliance" wording suggests.

    Parameters
    ----------
    model : LinearModel
    rigid : sequence of str
        Joint coordinates ``q_r``.
    P : ndarray, shape (nr, nr)
        Proportional gain matrix (symmetric positive definite).
    mode : int
        Locked dominant mode (0: lowest, §3.4.1).
    coords : sequence of str, optional
        Elastic coordinates on which the shapes are compared (default all;
        e.g. the base coordinates).

    References
    ----------
    Van Vliet (1997), §5.1.2 (Figure 5.3), §5.1.3 (Figure 5.6), §6.2.2
    (Figure 6.6).
    """
    p = split(model, rigid)
    P = np.asarray(P, float)
    if P.shape != (len(p.r_idx), len(p.r_idx)):
        raise ValueError(f"P must be {len(p.r_idx)}x{len(p.r_idx)}, got {P.shape}")
    check_symmetric_pd("P", P)
    rows = (list(range(len(p.e_idx))) if coords is None
            else [p.e_names.index(c)
                  for c in check_coordinate_names(model, coords, "coords")])
    w0, q0 = dominant_mode(p.M_ee, p.K_ee, mode=mode)
    Kc = np.array(model.K, float)
    Kc[np.ix_(p.r_idx, p.r_idx)] += P
    w2, V = sla.eigh(Kc, model.M)
    Ve = V[p.e_idx][rows]
    errs = [mode_shape_error(q0[rows], Ve[:, j]) if np.linalg.norm(Ve[:, j]) > 0 else 1.0
            for j in range(V.shape[1])]
    j = int(np.argmin(errs))
    w1 = float(np.sqrt(max(w2[j], 0.0)))
    qg = Ve[:, j] / np.linalg.norm(Ve[:, j])
    if qg @ q0[rows] < 0:
        qg = -qg
    q0r = q0[rows] / np.linalg.norm(q0[rows])
    return DominantModeChange(w0, w1, w1 / w0 - 1.0, float(errs[j]), q0r, qg, j)
