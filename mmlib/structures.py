"""Generic builder for planar, linearised macro-micro manipulator models.

The thesis models LAURA-SARA (Chapter 2), the VS and OLS manipulators
(Chapter 5) as planar chains of rigid bodies, flexible links and joints,
linearised about a nominal configuration (eq. 2.4 and 3.1):

.. math:: \\mathbf M(\\bar q)\\,\\ddot q + \\mathbf K(\\bar q)\\, q = \\tau .

This module supplies the pieces and their assembly:

* :class:`Assembly` holds the named generalised coordinates and accumulates
  ``M`` and ``K`` from energy contributions ``1/2 (T q)^T A (T q)``.
* :class:`Frame` is a body-fixed planar frame whose small displacement
  ``[dx, dy, dtheta]`` (global axes) is a linear map ``T @ q`` of the
  coordinates.  Frames are built from coordinates (:meth:`Assembly.free_frame`),
  from a parent frame (:meth:`Assembly.child_frame`) or fixed to the ground.
* :func:`beam_stiffness` / :func:`beam_mass` give the planar Euler-Bernoulli
  element (axial bar plus cubic Hermite bending, consistent mass including
  axial inertia); :meth:`Assembly.add_beam` places one between two frames
  with rigid massless extensions at either end (Table 2.2).
* :meth:`Assembly.add_body` adds a rigid body (mass, centre-of-mass offset
  ``r_cg`` along the frame's x axis, ``I_cg``; Table 2.4).
* :func:`harmonic_drive_inertia` and :func:`harmonic_drive_stiffness` are
  eq. 2.2 and 2.3; :meth:`Assembly.add_harmonic_drive` places them.

Everything is linear algebra on numpy arrays; the result of an assembly is a
:class:`LinearModel` (names, ``M``, ``K``) with helpers to drop (lock)
coordinates and to index partitions.

References
----------
C. J. Van Vliet, *Predicted and Observed Active Damping Performance of
Macro-Micro Manipulators*, M.A.Sc. thesis, University of Victoria, 1997,
§2.3 (eq. 2.1-2.4, Tables 2.2-2.4) and §3.1 (eq. 3.1-3.2).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Sequence

import numpy as np

__all__ = [
    "check_positive",
    "beam_stiffness",
    "beam_mass",
    "cantilever_tip_stiffness",
    "rigid_body_mass",
    "harmonic_drive_inertia",
    "harmonic_drive_stiffness",
    "rotation_2d",
    "Frame",
    "Assembly",
    "LinearModel",
]


# --------------------------------------------------------------------------
# input validation
# --------------------------------------------------------------------------
def check_positive(name: str, value: float, *, allow_zero: bool = False) -> float:
    """Return ``float(value)`` or raise ``ValueError`` naming the field.

    Parameters
    ----------
    name : str
        Field name used in the error message (for example ``"mass"``).
    value : float
        The value to check; must be finite and positive (or zero when
        ``allow_zero``).
    allow_zero : bool, optional
        Accept zero (massless links, zero offsets).
    """
    v = float(value)
    if not np.isfinite(v):
        raise ValueError(f"{name} must be finite, got {value!r}")
    if v < 0 or (v == 0 and not allow_zero):
        kind = "non-negative" if allow_zero else "positive"
        raise ValueError(f"{name} must be {kind}, got {value!r}")
    return v


# --------------------------------------------------------------------------
# element matrices
# --------------------------------------------------------------------------
def beam_stiffness(E: float, A: float, I: float, L: float) -> np.ndarray:
    """Planar Euler-Bernoulli beam element stiffness (local axes).

    Parameters
    ----------
    E : float
        Young's modulus (Pa).
    A : float
        Cross-section area (m^2), for the axial stiffness ``EA/L``.
    I : float
        Second moment of area for in-plane bending (m^4).
    L : float
        Element length (m).

    Returns
    -------
    K : ndarray, shape (6, 6)
        Stiffness for local DOFs ``[u1, v1, phi1, u2, v2, phi2]`` (axial,
        transverse, rotation at each node).  Its tip block with node 1 fixed
        is the cantilever matrix of eq. 3.25.

    References
    ----------
    Van Vliet (1997), §2.3.1 "Links" and eq. 3.25.
    """
    E = check_positive("E", E)
    A = check_positive("A", A)
    I = check_positive("I", I)
    L = check_positive("length", L)
    K = np.zeros((6, 6))
    ka = E * A / L
    K[np.ix_([0, 3], [0, 3])] = ka * np.array([[1.0, -1.0], [-1.0, 1.0]])
    b = E * I / L**3 * np.array(
        [
            [12.0, 6 * L, -12.0, 6 * L],
            [6 * L, 4 * L**2, -6 * L, 2 * L**2],
            [-12.0, -6 * L, 12.0, -6 * L],
            [6 * L, 2 * L**2, -6 * L, 4 * L**2],
        ]
    )
    K[np.ix_([1, 2, 4, 5], [1, 2, 4, 5])] = b
    return K


def beam_mass(mass_per_length: float, L: float, *, axial_inertia: bool = True) -> np.ndarray:
    """Consistent mass matrix of the planar beam element (local axes).

    Parameters
    ----------
    mass_per_length : float
        ``rho * A`` (kg/m); zero gives a massless link (VS manipulators, §5.1.1).
    L : float
        Element length (m).
    axial_inertia : bool, optional
        Include the axial (bar) consistent mass ``m/6 [[2, 1], [1, 2]]``.
        Default True: Table 3.1 and eq. 3.25 need it (§2.3.1, a consistent
        mass matrix); set False to see its (small) effect.

    Returns
    -------
    M : ndarray, shape (6, 6)
        Mass matrix for ``[u1, v1, phi1, u2, v2, phi2]``; the translational
        entries of each direction sum to the element mass ``rho A L``.
    """
    mpl = check_positive("mass_per_length", mass_per_length, allow_zero=True)
    L = check_positive("length", L)
    m = mpl * L
    M = np.zeros((6, 6))
    if axial_inertia:
        M[np.ix_([0, 3], [0, 3])] = m / 6.0 * np.array([[2.0, 1.0], [1.0, 2.0]])
    t = m / 420.0 * np.array(
        [
            [156.0, 22 * L, 54.0, -13 * L],
            [22 * L, 4 * L**2, 13 * L, -3 * L**2],
            [54.0, 13 * L, 156.0, -22 * L],
            [-13 * L, -3 * L**2, -22 * L, 4 * L**2],
        ]
    )
    M[np.ix_([1, 2, 4, 5], [1, 2, 4, 5])] = t
    return M


def cantilever_tip_stiffness(E: float, A: float, I: float, L: float) -> np.ndarray:
    """Tip stiffness ``[[k_xx,0,0],[0,k_yy,k_ytheta],[0,k_ytheta,k_thetatheta]]``.

    The 3x3 stiffness of a cantilevered link at its tip, in the link frame
    (eq. 3.25): the node-2 block of :func:`beam_stiffness`.

    References
    ----------
    Van Vliet (1997), eq. 3.25.
    """
    return beam_stiffness(E, A, I, L)[3:, 3:].copy()


def rigid_body_mass(mass: float, r: Sequence[float], I_cg: float) -> np.ndarray:
    """Mass matrix of a rigid body for its frame's ``[dx, dy, dtheta]``.

    Parameters
    ----------
    mass : float
        Body mass (kg).
    r : (2,) array_like
        Global vector from the frame origin to the centre of mass at the
        nominal configuration (m).
    I_cg : float
        Moment of inertia about the centre of mass (kg m^2).

    Returns
    -------
    ndarray, shape (3, 3)
        ``[[m, 0, -m r_y], [0, m, m r_x], [-m r_y, m r_x, I_cg + m |r|^2]]``.
    """
    m = check_positive("mass", mass, allow_zero=True)
    J = check_positive("I_cg", I_cg, allow_zero=True)
    rx, ry = float(r[0]), float(r[1])
    return np.array(
        [
            [m, 0.0, -m * ry],
            [0.0, m, m * rx],
            [-m * ry, m * rx, J + m * (rx * rx + ry * ry)],
        ]
    )


def harmonic_drive_inertia(I_i: float, I_r: float, I_o: float, N: float) -> np.ndarray:
    """Harmonic-drive joint inertia matrix, eq. 2.2, for ``[theta_i, theta_r, theta_o]``.

    The rotor's effective inertia is ``I_r`` when it turns with the input
    assembly and ``N^2 I_r`` for relative motion (§2.3.1).

    References
    ----------
    Van Vliet (1997), eq. 2.1-2.2 (after Wright [26]).
    """
    I_i = check_positive("I_i", I_i, allow_zero=True)
    I_r = check_positive("I_r", I_r, allow_zero=True)
    I_o = check_positive("I_o", I_o, allow_zero=True)
    N = check_positive("N", N)
    a, b = I_r * (0.25 + N * N), I_r * (0.25 - N * N)
    return np.array([[I_i + a, b, 0.0], [b, a, 0.0], [0.0, 0.0, I_o]])


def harmonic_drive_stiffness(k_g: float, P: float, *, gain_location: str = "rotor") -> np.ndarray:
    """Gearbox stiffness plus proportional gain, eq. 2.2 (``K_g``) + eq. 2.3 (``P``).

    Parameters
    ----------
    k_g : float
        Gearbox stiffness between rotor and output (Nm/rad).
    P : float
        Proportional gain (Nm/rad).
    gain_location : {"rotor", "output"}
        ``"rotor"`` (default, eq. 2.3): ``P`` acts between input and rotor,
        in series with ``k_g``.  ``"output"``: ``P`` acts between input and
        output, in parallel with the rotor-gearbox chain -- an alternative
        reading kept only to show that the printed frequencies rule it out.

    References
    ----------
    Van Vliet (1997), eq. 2.2-2.3.
    """
    k_g = check_positive("k_g", k_g)
    P = check_positive("P", P, allow_zero=True)
    Kg = np.array([[0.0, 0.0, 0.0], [0.0, k_g, -k_g], [0.0, -k_g, k_g]])
    if gain_location == "rotor":
        pair = (0, 1)
    elif gain_location == "output":
        pair = (0, 2)
    else:
        raise ValueError(f"gain_location must be 'rotor' or 'output', got {gain_location!r}")
    i, j = pair
    Kg[i, i] += P
    Kg[j, j] += P
    Kg[i, j] -= P
    Kg[j, i] -= P
    return Kg


def rotation_2d(angle: float) -> np.ndarray:
    """2x2 rotation matrix for ``angle`` (rad)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s], [s, c]])


# --------------------------------------------------------------------------
# frames and assembly
# --------------------------------------------------------------------------
@dataclass
class Frame:
    """A body-fixed planar frame at the nominal configuration.

    Attributes
    ----------
    name : str
    origin : ndarray, shape (2,)
        Nominal global position of the origin (m).
    angle : float
        Nominal global orientation of the frame's x axis (rad).
    T : ndarray, shape (3, n)
        Maps the coordinate vector ``q`` to the frame's small displacement
        ``[dx, dy, dtheta]`` in global axes.
    """

    name: str
    origin: np.ndarray
    angle: float
    T: np.ndarray

    def point(self, offset_local: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
        """Nominal position and displacement map of a point fixed in this frame.

        Parameters
        ----------
        offset_local : (2,) array_like
            Point position in this frame's axes (m).

        Returns
        -------
        position : ndarray, shape (2,)
            Nominal global position.
        T : ndarray, shape (3, n)
            ``[dx, dy, dtheta]`` of the point: ``d_frame + dtheta x r``.
        """
        r = rotation_2d(self.angle) @ np.asarray(offset_local, dtype=float)
        T = self.T.copy()
        T[0] = self.T[0] - r[1] * self.T[2]
        T[1] = self.T[1] + r[0] * self.T[2]
        return self.origin + r, T

    def direction(self) -> np.ndarray:
        """Unit vector of the frame's x axis (global)."""
        return np.array([np.cos(self.angle), np.sin(self.angle)])


@dataclass
class LinearModel:
    """Linearised model ``M q'' + C q' + K q = tau`` with named coordinates.

    Attributes
    ----------
    names : list of str
        Coordinate names (for LAURA-SARA, the symbols of Table 2.3).
    M, K : ndarray, shape (n, n)
        Symmetric mass and stiffness matrices (SI units; N, m, rad).
    frames : dict
        The :class:`Frame` objects used to build the model (for plotting and
        for expressing results at named points), with maps over ``names``.
    info : dict
        Free-form description of the build options.
    C : ndarray, shape (n, n), optional
        Passive (structural) damping.  None, the default, is the design model of the
        thesis (eq. 2.4, 3.1: no damping); :func:`mmlib.damping.structural_damping` builds
        one from measured damping ratios (§2.4.2, Table 2.5) and :meth:`with_damping`
        attaches it.  Every closed loop built on the model includes it
        (:meth:`mmlib.gains.GainSet.closed_loop`, :func:`mmlib.sweeps.gain_sets_kappa`,
        :func:`mmlib.simulate.simulate_release`, :mod:`mmlib.bounds`, :mod:`mmlib.methods`,
        :mod:`mmlib.observers`); the gain designs read ``M`` and ``K`` only (the gains of
        the thesis are designed on the undamped model, §3.4, §6.2).
    """

    names: list[str]
    M: np.ndarray
    K: np.ndarray
    frames: dict = field(default_factory=dict)
    info: dict = field(default_factory=dict)
    C: np.ndarray | None = None

    @property
    def n(self) -> int:
        """Number of coordinates."""
        return len(self.names)

    def index(self, names: Sequence[str] | str) -> list[int]:
        """Indices of the named coordinates (``KeyError`` naming a missing one)."""
        if isinstance(names, str):
            names = [names]
        out = []
        for nm in names:
            if nm not in self.names:
                raise KeyError(f"coordinate {nm!r} not in model; have {self.names}")
            out.append(self.names.index(nm))
        return out

    def drop(self, names: Sequence[str]) -> "LinearModel":
        """Return the model with the named coordinates held at zero (locked).

        Dropping rows and columns is exact when the dropped coordinates are
        relative joint angles (a locked joint, §2.4.3) or constrained
        translations (an axially rigid link, §5.1.1).
        """
        drop = set(self.index(list(names)))
        keep = np.array([i for i in range(self.n) if i not in drop], dtype=np.intp)
        frames = {
            k: Frame(f.name, f.origin, f.angle, f.T.take(keep, axis=1))
            for k, f in self.frames.items()
        }
        return LinearModel(
            [self.names[i] for i in keep],
            self.M.take(keep, axis=0).take(keep, axis=1),
            self.K.take(keep, axis=0).take(keep, axis=1),
            frames,
            dict(self.info, dropped=list(self.info.get("dropped", [])) + list(names)),
            None if self.C is None else self.C.take(keep, axis=0).take(keep, axis=1),
        )

    def with_damping(self, C: np.ndarray | None) -> "LinearModel":
        """The same model with passive damping ``C`` (None: none); ``M``, ``K`` shared.

        Raises
        ------
        ValueError
            If ``C`` is not a finite ``(n, n)`` matrix.
        """
        if C is not None:
            C = np.asarray(C, float)
            if C.shape != (self.n, self.n) or not np.all(np.isfinite(C)):
                raise ValueError(f"C must be a finite ({self.n}, {self.n}) matrix, "
                                 f"got shape {C.shape}")
        return replace(self, C=C)

    def partition(self, names: Sequence[str]):
        """Split into ``(M_aa, M_ab, M_bb, K_aa, K_ab, K_bb)`` with ``b`` = ``names``."""
        b = self.index(list(names))
        a = [i for i in range(self.n) if i not in b]
        M, K = self.M, self.K
        return (
            M[np.ix_(a, a)], M[np.ix_(a, b)], M[np.ix_(b, b)],
            K[np.ix_(a, a)], K[np.ix_(a, b)], K[np.ix_(b, b)],
        )


class Assembly:
    """Accumulates ``M`` and ``K`` of a planar linearised model.

    Parameters
    ----------
    names : sequence of str
        Generalised coordinates, in order.

    Notes
    -----
    Every contribution is an energy ``1/2 (T q)^T A (T q)``; adding it is
    ``M += T^T A T`` (kinetic) or ``K += T^T A T`` (potential).  With the
    frame displacement maps expressed in global axes, all contributions are
    written in the same (nominal, linearised) configuration, as eq. 2.4.
    """

    def __init__(self, names: Sequence[str]):
        names = list(names)
        if len(set(names)) != len(names):
            raise ValueError(f"duplicate coordinate names in {names}")
        self.names = names
        self.n = len(names)
        self.M = np.zeros((self.n, self.n))
        self.K = np.zeros((self.n, self.n))
        self.frames: dict[str, Frame] = {}
        self.beams: list[str] = []

    # -- coordinate maps ----------------------------------------------------
    def row(self, name: str | None) -> np.ndarray:
        """Unit row selecting coordinate ``name`` (zeros when ``None``: ground)."""
        r = np.zeros(self.n)
        if name is not None:
            if name not in self.names:
                raise KeyError(f"coordinate {name!r} not in {self.names}")
            r[self.names.index(name)] = 1.0
        return r

    def _store(self, frame: Frame) -> Frame:
        if frame.name in self.frames:
            raise ValueError(f"frame {frame.name!r} defined twice")
        self.frames[frame.name] = frame
        return frame

    def ground_frame(self, name: str, origin=(0.0, 0.0), angle: float = 0.0) -> Frame:
        """A frame fixed to the ground."""
        return self._store(Frame(name, np.asarray(origin, float), float(angle), np.zeros((3, self.n))))

    def free_frame(self, name: str, origin, angle: float, x: str | None, y: str | None,
                   theta: str | None) -> Frame:
        """A frame whose global ``x``, ``y`` and absolute ``theta`` are coordinates."""
        T = np.vstack([self.row(x), self.row(y), self.row(theta)])
        return self._store(Frame(name, np.asarray(origin, float), float(angle), T))

    def child_frame(self, name: str, parent: Frame, offset_local=(0.0, 0.0), *,
                    rel_angle: float = 0.0, theta_abs: str | None = None,
                    theta_rel: str | None = None) -> Frame:
        """A frame whose origin is a point of ``parent``.

        Parameters
        ----------
        parent : Frame
        offset_local : (2,) array_like
            Origin in the parent's axes (m).
        rel_angle : float
            Nominal angle relative to the parent (rad).
        theta_abs : str, optional
            Coordinate that is this frame's *absolute* rotation (HD joint
            bodies of LAURA, eq. 2.2).
        theta_rel : str, optional
            Coordinate that is this frame's rotation *relative to the parent*
            (a joint angle; SARA joints).  With neither, the frame is rigidly
            attached to the parent.
        """
        if theta_abs is not None and theta_rel is not None:
            raise ValueError("give at most one of theta_abs and theta_rel")
        origin, T = parent.point(offset_local)
        if theta_abs is not None:
            T[2] = self.row(theta_abs)
        elif theta_rel is not None:
            T[2] = parent.T[2] + self.row(theta_rel)
        return self._store(Frame(name, origin, parent.angle + float(rel_angle), T))

    # -- contributions ------------------------------------------------------
    def add_mass(self, T: np.ndarray, A: np.ndarray) -> None:
        """Add kinetic energy ``1/2 (T q')^T A (T q')``."""
        self.M += T.T @ A @ T

    def add_stiffness(self, T: np.ndarray, A: np.ndarray) -> None:
        """Add potential energy ``1/2 (T q)^T A (T q)``."""
        self.K += T.T @ A @ T

    def add_body(self, frame: Frame, mass: float, r_cg: float, I_cg: float,
                 r_cg_lateral: float = 0.0) -> None:
        """Rigid body fixed in ``frame`` with its centre of mass at ``r_cg`` on the x axis.

        Parameters
        ----------
        frame : Frame
        mass : float
            kg.
        r_cg : float
            Distance from the frame origin to the centre of mass along the
            frame's x axis (m; Table 2.4, where the centre of mass lies on the
            line between joint axes, §3.3.2).
        I_cg : float
            Moment of inertia about the centre of mass (kg m^2).
        r_cg_lateral : float, optional
            Offset of the centre of mass along the frame's y axis (m); zero in
            every thesis model (Table 2.4 gives one distance per body), used by
            the truth model of the virtual test bed.
        """
        check_positive("mass", mass, allow_zero=True)
        check_positive("I_cg", I_cg, allow_zero=True)
        if not np.isfinite(r_cg_lateral):
            raise ValueError(f"r_cg_lateral must be finite, got {r_cg_lateral!r}")
        d = frame.direction()
        r = r_cg * d + r_cg_lateral * np.array([-d[1], d[0]])
        self.add_mass(frame.T, rigid_body_mass(mass, r, I_cg))

    def add_rotary_inertia(self, frame: Frame, J: float) -> None:
        """Rotational inertia ``J`` (kg m^2) about the frame origin, no translation mass."""
        J = check_positive("J", J, allow_zero=True)
        self.add_mass(frame.T[2:3], np.array([[J]]))

    def add_harmonic_drive(self, theta_i: np.ndarray, theta_r: np.ndarray, theta_o: np.ndarray,
                           *, I_i: float, I_r: float, I_o: float, N: float, k_g: float,
                           P: float, gain_location: str = "rotor") -> None:
        """Place a harmonic-drive joint (eq. 2.1-2.3).

        Parameters
        ----------
        theta_i, theta_r, theta_o : ndarray, shape (n,)
            Rows mapping ``q`` to the absolute input, rotor and output angles
            (a zero row for an input fixed to the ground).
        I_i, I_r, I_o, N, k_g, P : float
            Input, rotor and output inertias (kg m^2), gear ratio, gearbox
            stiffness and proportional gain (Nm/rad).  ``P`` acts between
            input and rotor (eq. 2.3), in series with ``k_g``.
        gain_location : {"rotor", "output"}
            See :func:`harmonic_drive_stiffness`.
        """
        T = np.vstack([theta_i, theta_r, theta_o])
        self.add_mass(T, harmonic_drive_inertia(I_i, I_r, I_o, N))
        self.add_stiffness(T, harmonic_drive_stiffness(k_g, P, gain_location=gain_location))

    def add_beam(self, name: str, proximal: Frame, distal: Frame, *, length: float, E: float,
                 A: float,
                 I: float, mass_per_length: float, proximal_ext: float = 0.0,
                 distal_ext: float = 0.0, axial_inertia: bool = True,
                 n_elements: int = 1) -> None:
        """A flexible link from ``proximal`` to ``distal`` along the proximal x axis.

        The beam starts ``proximal_ext`` along the proximal frame's x axis and
        ends ``distal_ext`` before the distal frame origin, the rigid massless
        extensions of Table 2.2.  Nodes are rigidly attached to the frames, so
        a link "cantilevered" in its proximal frame (§2.3.1) results.

        Parameters
        ----------
        name : str
            Link name; the two beam nodes are stored as frames ``name + "_n1"``
            and ``name + "_n2"`` (for drawing deflected shapes).
        n_elements : int
            Number of equal beam elements.  The thesis design model uses one
            (§2.3.1); more need interior node coordinates and are not
            supported by this method (the test bed builds its own).
        """
        if n_elements != 1:
            raise ValueError("add_beam places a single element (thesis §2.3.1)")
        check_positive("proximal_ext", proximal_ext, allow_zero=True)
        check_positive("distal_ext", distal_ext, allow_zero=True)
        L = check_positive("length", length)
        alpha = proximal.angle
        e = np.array([np.cos(alpha), np.sin(alpha)])
        p1, T1 = proximal.point([proximal_ext, 0.0])
        # distal node: distal_ext back from the distal origin along the link axis
        back = rotation_2d(-distal.angle) @ (-distal_ext * e)
        p2, T2 = distal.point(back)
        if abs(np.linalg.norm(p2 - p1) - L) > 1e-9 * max(1.0, L):
            raise ValueError(
                f"beam geometry inconsistent: node distance {np.linalg.norm(p2 - p1):.6g} m "
                f"!= length {L:.6g} m"
            )
        c, s = e
        R = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
        T = np.vstack([R @ T1, R @ T2])
        self.add_stiffness(T, beam_stiffness(E, A, I, L))
        self.add_mass(T, beam_mass(mass_per_length, L, axial_inertia=axial_inertia))
        self._store(Frame(name + "_n1", p1, alpha, T1))
        self._store(Frame(name + "_n2", p2, alpha, T2))
        self.beams.append(name)

    def model(self, **info) -> LinearModel:
        """Finish: return the symmetric :class:`LinearModel`."""
        M = 0.5 * (self.M + self.M.T)
        K = 0.5 * (self.K + self.K.T)
        return LinearModel(list(self.names), M, K, dict(self.frames),
                           dict(info, beams=list(self.beams)))
