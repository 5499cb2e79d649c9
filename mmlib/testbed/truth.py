"""Truth model of the virtual LAURA-SARA test bed.

The thesis's measurements are not public, so the compendium records its own
experiments on a *truth model* that is deliberately richer than the design
model of :func:`mmlib.models.laura_sara`.  Each difference is a named,
switchable field of :class:`TruthParameters`:

``n_elements`` (default 8)
    Each flexible link is discretised into several Euler-Bernoulli elements
    instead of the single element of the design model (§2.3.1 "Links").  A
    single cubic element with consistent mass over-estimates the link
    frequencies slightly and cannot represent the higher link modes (the
    10.9 Hz peak of Figure 2.8).
``coupler_compliance`` (default True)
    A rotational spring between each link end and its coupler (the "standard
    input and output couplers" of §2.3.1).  §2.4.4 attributes the 6-9 %
    over-estimate of the measured frequencies to "unmodelled compliance in many
    bodies of the physical system.  In particular, the cantilevered link
    assumption is suspect."  Four stiffnesses (:data:`COUPLERS`); the root
    ones of each cantilevered link (``k_coupler_shoulder``,
    ``k_coupler_elbow_out``) are calibrated once, with the two SARA mass
    corrections below, by the least-squares fit of
    :mod:`mmlib.testbed.calibrate` against the Table 2.5 averages; the distal
    ones are rigid (test bed 1.4; test beds 1.1-1.3 calibrated the distal ones,
    :data:`mmlib.testbed.calibrate.PREVIOUS_ADOPTED`).
``sara_mass_correction`` (default True)
    Two corrections of the SARA mass model, the second suspect of §2.4.4 ("a
    problem with the SARA mass model"), calibrated with the couplers:
    ``sara0_cg_lateral``, a sideways offset of the SARA base's centre of mass
    from the link-2 axis (the base carries the *flotation arm* whose two air
    pads form a tripod with the LAURA elbow bearing, §2.2.3, while Table 2.4
    gives a single distance ``r_cg``, which the design model puts on the axis),
    and ``sara_arm_cg_shift``, a common shift of the SARA1-SARA3 centres of
    mass along the arm (cables through the joints, §2.2.2, fasteners).  A
    lateral offset breaks the mirror symmetry of the straight-elbow
    configurations, so it moves the frequencies of III and IV at first order
    and those of I and II only at second order.
``structural_damping`` (default True)
    Stiffness-proportional (Kelvin-Voigt) damping ``C = beta K`` of the link
    elements and couplers; ``link_beta`` is a nominal value for an aluminium
    bar with bolted couplers, not fitted (§2.4.2: second-mode ``zeta`` below
    0.01).
``joint_friction`` (default True)
    Linear viscous friction in the LAURA harmonic-drive joints, between the
    input assembly and the rotor (Wright's gearbox model "comprising stiffness,
    linear viscous friction and static friction", §2.3.1, which the design
    model drops) and in the SARA direct-drive joints.  The LAURA coefficient
    is set by :mod:`mmlib.testbed.calibrate` so that the first-mode strain
    energy decay with SARA locked averages ``kappa = 0.04 1/s`` over
    configurations I-IV, the "small observed structural damping from the
    impact experiments" of §6.2; the SARA value is nominal.
``torque_limits`` (default True)
    SARA commanded torques saturate at the Table 2.1 maximum torques (1.36 Nm
    shoulder, 0.85 Nm elbow and wrist).  Applied by the controller in
    :mod:`mmlib.testbed.experiments`.

The plant returned by :func:`truth_model` has **no** proportional gains in
it: the LAURA gains 8000 / 4000 Nm/rad of §2.4.1 are applied by the
discrete-time controller through the quantised encoders.  With every
addition switched off (:meth:`TruthParameters.design_equivalent`) and the
LAURA gains added as continuous springs (:meth:`TruthPlant.stiffness_with_gains`)
the plant equals the design model exactly.

The chain of frames, joints and bodies is the design model's own,
:func:`mmlib.models.laura_sara_frames` (global X along LAURA link 2, link 1
at ``-theta_L2``, harmonic-drive joints of eq. 2.1-2.3, SARA relative joint
angles, Figure 2.6), called with the gains left out and with the truth
model's links and SARA mass corrections.

References
----------
Van Vliet (1997), §2.1, §2.3 (eq. 2.1-2.4, Tables 2.2-2.4), §2.4.2, §2.4.4,
Table 2.1, §2.5.2, §6.2.
"""

from __future__ import annotations

from dataclasses import dataclass, field, asdict

import numpy as np
import scipy.linalg as sla

from ..models import (LAURA_SARA_COORDINATES, SARA_JOINTS, LauraSaraParameters,
                      laura_sara_angles, laura_sara_frames)
from ..structures import (Assembly, Frame, beam_mass, beam_stiffness, check_positive,
                          rotation_2d)

__all__ = [
    "TruthParameters",
    "TruthPlant",
    "truth_model",
    "GAUGES",
    "ACTUATORS",
    "ENCODERS",
    "CALIBRATED",
    "PREVIOUS_CALIBRATED",
]

#: Strain gauge names: S1, S2 on link 1, S3, S4 on link 2 (Figure 2.6).
GAUGES = ("S1", "S2", "S3", "S4")
#: Actuated joints (controller torque inputs) in plant order.
ACTUATORS = ("L1", "L2", "S1", "S2", "S3")
#: Encoders: LAURA rotor-minus-input angles (output referred), SARA joint angles.
ENCODERS = ("L1", "L2", "S1", "S2", "S3")

#: Coupler stiffness fields of :class:`TruthParameters`, proximal to distal.
COUPLERS = ("k_coupler_shoulder", "k_coupler_elbow_in", "k_coupler_elbow_out", "k_coupler_sara")

#: Calibrated values written by :mod:`mmlib.testbed.calibrate` (run
#: ``python -m mmlib.testbed.calibrate`` to recompute; the notebook
#: T-Virtual-Test-Bed shows the fit and its residuals).  Coupler stiffnesses
#: in Nm/rad, centre-of-mass offsets in m, air-bearing drag in N s/m.
#: Test bed 1.4 (issue 25's adoption rule): compliance at the roots of the two cantilevered
#: links, the distal couplers rigid (test beds 1.1-1.3: :data:`PREVIOUS_CALIBRATED`).
CALIBRATED = dict(
    k_coupler_shoulder=1556.40,
    k_coupler_elbow_in=float("inf"),
    k_coupler_elbow_out=1728.65,
    k_coupler_sara=float("inf"),
    sara0_cg_lateral=-0.0522136,
    sara_arm_cg_shift=-0.0127433,
    c_air_bearing=0.170708,
)
#: The calibration of test beds 1.1-1.3 (:data:`mmlib.testbed.calibrate.PREVIOUS_ADOPTED`):
#: the distal couplers of each link, the proximal ones rigid (``TruthParameters`` defaults).
PREVIOUS_CALIBRATED = dict(
    k_coupler_elbow_in=495.919,
    k_coupler_sara=549.037,
    sara0_cg_lateral=-0.0379659,
    sara_arm_cg_shift=-0.0149266,
    c_air_bearing=0.168937,
)


@dataclass(frozen=True)
class TruthParameters:
    """Numbers and switches of the truth model.

    Attributes
    ----------
    design : LauraSaraParameters
        The design-model numbers (Tables 2.2, 2.4, §2.3.1) the truth model
        starts from; unchanged by the test bed.
    n_elements : int
        Beam elements per flexible link (design model: 1, §2.3.1).
    coupler_compliance : bool
        Rotational springs at the link couplers (§2.4.4).
    k_coupler_shoulder, k_coupler_elbow_in, k_coupler_elbow_out : float
        Couplers of link 1 at the LAURA1 output and at the LAURA2 input, and
        of link 2 at the LAURA2 output (Nm/rad; ``inf`` is rigid;
        ``k_coupler_shoulder`` and ``k_coupler_elbow_out`` calibrated,
        ``k_coupler_elbow_in`` rigid in :data:`CALIBRATED`).
    k_coupler_sara : float
        Stiffness of the coupler between link 2 and the SARA base (Nm/rad;
        rigid in :data:`CALIBRATED`).
    sara_lock_compliance : bool
        With ``sara="locked"`` (the impact tests of §2.4.1), SARA's mechanical
        joint locks as stiff springs instead of dropped coordinates.
    k_lock_sara : float
        Stiffness of each SARA joint lock (Nm/rad; nominal 1000, not fitted:
        §2.4.1 prints none; it acts in the impact tests only).
    sara_mass_correction : bool
        Apply :attr:`sara0_cg_lateral` and :attr:`sara_arm_cg_shift` (§2.4.4).
    sara0_cg_lateral : float
        Offset of the SARA base centre of mass along the base frame's y axis
        (m; calibrated).  With the elbow bent by +45 deg (configurations III,
        IV) a negative value lies on the outer side of the bend; the thesis
        does not say which way the elbow was bent, and a bend of -45 deg with
        the opposite offset is the same system mirrored.
    sara_arm_cg_shift : float
        Added to ``r_cg`` of SARA1, SARA2 and SARA3 (m, positive outwards
        along the arm; calibrated).
    structural_damping : bool
        Stiffness-proportional damping of links and couplers.
    link_beta : float
        ``C = beta K`` coefficient (s).  1e-4 s gives ``zeta = 0.0011`` at
        3.5 Hz, within the "less than 0.01" of §2.4.2 for the second mode;
        nominal, not fitted.
    joint_friction : bool
        Viscous friction at the LAURA and SARA joints.
    c_joint_laura : float
        Viscous friction at each LAURA joint between input and rotor, output
        referred (Nm s/rad; nominal, not calibrated: the structural damping of
        §6.2 is fitted by :attr:`c_air_bearing`).
    c_joint_sara : float
        Viscous friction of each SARA joint (Nm s/rad); nominal 0.005, small
        against the damping gains (direct drive, "low static and viscous
        friction", §2.2.1).
    air_bearing_drag : bool
        Viscous drag of the three air films (LAURA elbow, two SARA pads, §2.2.3).
    c_air_bearing : float
        Drag of each air film (N s/m; calibrated to the structural damping
        ``kappa = 0.04 1/s`` of §6.2, :func:`mmlib.testbed.calibrate.fit_air_bearing_drag`).
    torque_limits : bool
        Saturate SARA torques at :attr:`sara_torque_limits`.
    sara_torque_limits : tuple of float
        Table 2.1 maximum torques: 1.36 Nm shoulder (T-3910), 0.85 Nm elbow
        and wrist (T-2171).
    gauge_positions : tuple of float
        Position of S1-S4 along the flexible length of their link, measured
        from the proximal end of the flexible part (m).  The thesis shows the
        gauges only in Figure 2.6 (not reproduced in the text); default 0.10 m
        and 0.40 m on each 0.5 m link: clear of the couplers, and two points at
        which the (nearly linear) bending moment of each link is sampled, so
        that its two elastic degrees of freedom follow from the gauges.
    gauge_face : {"+y", "-y"}
        Face of the link the gauges are bonded to, in the link's local axes
        (x along the link, y counter-clockwise normal).  Strain is tension
        positive on that face.
    """

    design: LauraSaraParameters = field(default_factory=LauraSaraParameters)
    n_elements: int = 8
    coupler_compliance: bool = True
    k_coupler_shoulder: float = float("inf")
    k_coupler_elbow_in: float = 1.0e4
    k_coupler_elbow_out: float = float("inf")
    k_coupler_sara: float = 1.0e4
    sara_lock_compliance: bool = True
    k_lock_sara: float = 1.0e3
    sara_mass_correction: bool = True
    sara0_cg_lateral: float = 0.0
    sara_arm_cg_shift: float = 0.0
    structural_damping: bool = True
    link_beta: float = 1.0e-4
    joint_friction: bool = True
    c_joint_laura: float = 10.0
    c_joint_sara: float = 0.005
    air_bearing_drag: bool = True
    c_air_bearing: float = 1.0
    torque_limits: bool = True
    sara_torque_limits: tuple = (1.36, 0.85, 0.85)
    gauge_positions: tuple = (0.10, 0.40, 0.10, 0.40)
    gauge_face: str = "+y"

    def __post_init__(self):
        if int(self.n_elements) != self.n_elements or self.n_elements < 1:
            raise ValueError(f"TruthParameters.n_elements must be a positive integer, "
                             f"got {self.n_elements!r}")
        for f in COUPLERS:
            v = float(getattr(self, f))
            if not (v > 0):
                raise ValueError(f"TruthParameters.{f} must be positive (inf: rigid), got {v!r}")
        check_positive("TruthParameters.k_lock_sara", self.k_lock_sara)
        for f in ("sara0_cg_lateral", "sara_arm_cg_shift"):
            if not np.isfinite(getattr(self, f)):
                raise ValueError(f"TruthParameters.{f} must be finite, got {getattr(self, f)!r}")
        for f in ("link_beta", "c_joint_laura", "c_joint_sara", "c_air_bearing"):
            check_positive(f"TruthParameters.{f}", getattr(self, f), allow_zero=True)
        if len(self.sara_torque_limits) != 3:
            raise ValueError("TruthParameters.sara_torque_limits needs 3 values (S1, S2, S3)")
        for v in self.sara_torque_limits:
            check_positive("TruthParameters.sara_torque_limits", v)
        if len(self.gauge_positions) != 4:
            raise ValueError("TruthParameters.gauge_positions needs 4 values (S1-S4)")
        for g, s, link in zip(GAUGES, self.gauge_positions,
                              (self.design.link1, self.design.link1,
                               self.design.link2, self.design.link2)):
            if not (0.0 <= s <= link.length):
                raise ValueError(f"TruthParameters.gauge_positions: {g} at {s} m is outside "
                                 f"the {link.length} m flexible length of {link.name}")
        if self.gauge_face not in ("+y", "-y"):
            raise ValueError(f"TruthParameters.gauge_face must be '+y' or '-y', "
                             f"got {self.gauge_face!r}")

    @classmethod
    def calibrated(cls, **changes) -> "TruthParameters":
        """The test bed's truth model: defaults with the calibrated values.

        Parameters
        ----------
        **changes
            Further field overrides (for example ``n_elements=12``).
        """
        vals = {k: v for k, v in CALIBRATED.items() if v is not None}
        vals.update(changes)
        return cls(**vals)

    @classmethod
    def design_equivalent(cls, **changes) -> "TruthParameters":
        """Every addition switched off: one element, rigid couplers, no damping,
        no torque limits.  With the LAURA gains as springs this is the design
        model."""
        vals = dict(n_elements=1, coupler_compliance=False, sara_lock_compliance=False,
                    sara_mass_correction=False,
                    structural_damping=False, air_bearing_drag=False,
                    joint_friction=False, torque_limits=False)
        vals.update(changes)
        return cls(**vals)

    def describe(self) -> dict:
        """JSON-ready description (for the record sidecars)."""
        d = asdict(self)
        d.pop("design")
        d["design"] = "mmlib.models.LauraSaraParameters() (thesis values)"
        return d


@dataclass
class TruthPlant:
    """Linear open-loop truth plant ``M q'' + C q' + K q = B u + F f``.

    Attributes
    ----------
    names : list of str
        Coordinates: the design coordinates of Table 2.3 (without the SARA
        joints when locked) followed by the interior beam nodes
        (``linkK_nJ_x/y/theta``) and coupler rotations (``linkK_cP/cD``).
    M, C, K : ndarray
        Mass, damping and stiffness (no controller gains in ``K``).
    B : ndarray, shape (n, n_act)
        Generalised forces of the actuator torques :attr:`actuators`.
    E : ndarray, shape (n_enc, n)
        Encoder angles (rad, deviations from nominal) of :attr:`encoders`.
    G : ndarray, shape (4, n)
        Bending strain (microstrain) of gauges S1-S4.
    F_elbow : ndarray, shape (n, 2)
        Generalised forces of a global ``(F_x, F_y)`` force at the LAURA elbow
        joint axis (the impact point of §2.4.1).
    base : ndarray, shape (3, n)
        SARA base displacement ``[x_S0, y_S0, theta_S0]`` (m, m, rad).
    actuators, encoders : list of str
    info : dict
        Configuration, ``n_elements`` and ``K_links``, the stiffness of the two
        links' beam elements alone (``0.5 q^T K_links q`` is their strain energy,
        bending and axial; couplers and joints excluded).
    """

    names: list
    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    B: np.ndarray
    E: np.ndarray
    G: np.ndarray
    F_elbow: np.ndarray
    base: np.ndarray
    actuators: list
    encoders: list
    info: dict

    @property
    def n(self) -> int:
        """Number of coordinates."""
        return len(self.names)

    def index(self, name: str) -> int:
        """Index of coordinate ``name`` (``KeyError`` naming it)."""
        if name not in self.names:
            raise KeyError(f"coordinate {name!r} not in the truth plant")
        return self.names.index(name)

    def stiffness_with_gains(self, gains: dict) -> np.ndarray:
        """``K`` plus continuous proportional gains on encoder angles.

        Parameters
        ----------
        gains : dict
            Encoder name -> gain (Nm/rad), for example ``{"L1": 8000, "L2": 4000}``.
        """
        K = self.K.copy()
        for nm, p in gains.items():
            e = self.E[self.encoders.index(nm)]
            b = self.B[:, self.actuators.index(nm)]
            K += p * np.outer(b, e)
        return K


def _hermite_curvature_row(Ta: np.ndarray, Tb: np.ndarray, alpha: float, le: float,
                           xi: float) -> np.ndarray:
    """Row mapping q to w'' at local position ``xi`` of an element (1/m)."""
    c, s = np.cos(alpha), np.sin(alpha)
    # local transverse displacement v = -s dx + c dy; rotation unchanged
    v1 = -s * Ta[0] + c * Ta[1]
    v2 = -s * Tb[0] + c * Tb[1]
    p1, p2 = Ta[2], Tb[2]
    return ((-6 + 12 * xi) * v1 + le * (-4 + 6 * xi) * p1 + (6 - 12 * xi) * v2
            + le * (-2 + 6 * xi) * p2) / le**2


def truth_model(theta_L2: float = 0.0, theta_S1: float = 0.0, theta_S2: float = 0.0,
                theta_S3: float = 0.0, *, sara: str = "full",
                params: TruthParameters | None = None, degrees: bool = True) -> TruthPlant:
    """Assemble the open-loop truth plant at a nominal configuration.

    Parameters
    ----------
    theta_L2, theta_S1, theta_S2, theta_S3 : float
        Nominal LAURA elbow and SARA joint angles, as in
        :func:`mmlib.models.laura_sara`.
    sara : {"full", "locked"}
        SARA joints free (actuated) or mechanically locked (impact tests,
        §2.4.1; the SARA joint coordinates are dropped).
    params : TruthParameters, optional
        Default :meth:`TruthParameters.calibrated`.
    degrees : bool

    Returns
    -------
    TruthPlant
    """
    tp = params if params is not None else TruthParameters.calibrated()
    if sara not in ("full", "locked"):
        raise ValueError(f"sara must be 'full' or 'locked', got {sara!r}")
    p = tp.design
    tL2, t1, t2, t3 = laura_sara_angles(theta_L2, theta_S1, theta_S2, theta_S3, degrees=degrees)
    n_el = int(tp.n_elements)
    cc = tp.coupler_compliance
    kc = {  # coupler stiffness, inf = rigid (no coupler coordinate)
        "link1_cP": tp.k_coupler_shoulder, "link1_cD": tp.k_coupler_elbow_in,
        "link2_cP": tp.k_coupler_elbow_out, "link2_cD": tp.k_coupler_sara,
    } if cc else {}
    kc = {k: v for k, v in kc.items() if np.isfinite(v)}
    extra = []
    for k in (1, 2):
        if f"link{k}_cP" in kc:
            extra.append(f"link{k}_cP")
        for j in range(1, n_el):
            extra += [f"link{k}_n{j}_x", f"link{k}_n{j}_y", f"link{k}_n{j}_theta"]
        if f"link{k}_cD" in kc:
            extra.append(f"link{k}_cD")
    names = list(LAURA_SARA_COORDINATES) + extra
    asm = Assembly(names)
    Kstruct = np.zeros((asm.n, asm.n))  # link and coupler stiffness (structural damping)
    Klinks = np.zeros((asm.n, asm.n))  # the links' beam elements only (their strain energy)

    gp = tp.gauge_positions
    link_gauges = {"link1": [("S1", gp[0]), ("S2", gp[1])],
                   "link2": [("S3", gp[2]), ("S4", gp[3])]}
    gauge_rows = {}

    def link(name, fl, prox: Frame, dist: Frame):
        # the link builder of laura_sara_frames: n_el elements, coupler springs, gauges
        alpha = prox.angle
        e = np.array([np.cos(alpha), np.sin(alpha)])
        p0, T0 = prox.point([fl.proximal_ext, 0.0])
        back = rotation_2d(-dist.angle) @ (-fl.distal_ext * e)
        pn, Tn = dist.point(back)
        if abs(np.linalg.norm(pn - p0) - fl.length) > 1e-9 * max(1.0, fl.length):
            raise ValueError(f"{name} geometry inconsistent")
        T0 = T0.copy()
        Tn = Tn.copy()
        for T, frame_T, cname in ((T0, prox.T, f"{name}_cP"), (Tn, dist.T, f"{name}_cD")):
            if cname in kc:
                T[2] = asm.row(cname)
                d = (asm.row(cname) - frame_T[2])[None, :]
                Ks = d.T @ np.array([[kc[cname]]]) @ d
                asm.K += Ks
                Kstruct[:] += Ks
        nodes = [T0]
        for j in range(1, n_el):
            nodes.append(np.vstack([asm.row(f"{name}_n{j}_x"), asm.row(f"{name}_n{j}_y"),
                                    asm.row(f"{name}_n{j}_theta")]))
        nodes.append(Tn)
        le = fl.length / n_el
        c, s = e
        R = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
        Ke = beam_stiffness(fl.E, fl.A, fl.I, le)
        Me = beam_mass(fl.density * fl.A, le, axial_inertia=p.axial_inertia)
        for j in range(n_el):
            T = np.vstack([R @ nodes[j], R @ nodes[j + 1]])
            Ks = T.T @ Ke @ T
            asm.K += Ks
            Kstruct[:] += Ks
            Klinks[:] += Ks
            asm.M += T.T @ Me @ T
        sign = 1.0 if tp.gauge_face == "+y" else -1.0
        for g, sg in link_gauges[name]:
            j = min(int(sg / le), n_el - 1)
            xi = (sg - j * le) / le
            curv = _hermite_curvature_row(nodes[j], nodes[j + 1], alpha, le, xi)
            # strain on the face at local y = sign * h/2: eps = -y w''
            gauge_rows[g] = -sign * 0.5 * fl.thickness * curv * 1e6

    # the design model's chain (Figure 2.6) without the LAURA gains P, which the
    # controller applies; SARA arm bodies present also when locked
    smc = tp.sara_mass_correction
    fr = laura_sara_frames(asm, tL2, t1, t2, t3, params=p, P=(0.0, 0.0), link=link,
                           sara0_cg_lateral=tp.sara0_cg_lateral if smc else 0.0,
                           sara_arm_cg_shift=tp.sara_arm_cg_shift if smc else 0.0)
    L1r, L2i, L2r, S0 = fr["L1r"], fr["L2i"], fr["L2r"], fr["S0"]

    # actuators and encoders
    enc_L1 = L1r.T[2] - 0.0
    enc_L2 = L2r.T[2] - L2i.T[2]
    rows_E = [enc_L1, enc_L2] + [asm.row(nm) for nm in SARA_JOINTS]
    E = np.vstack(rows_E)
    B = E.T.copy()  # torque tau_r acts on (theta_r - theta_i) (eq. 2.2); SARA on theta_Si

    # damping
    C = np.zeros((asm.n, asm.n))
    if tp.structural_damping:
        C += tp.link_beta * Kstruct
    if tp.joint_friction:
        for r in rows_E[:2]:
            C += tp.c_joint_laura * np.outer(r, r)
        for r in rows_E[2:]:
            C += tp.c_joint_sara * np.outer(r, r)
    if tp.air_bearing_drag:
        # viscous drag of the air films (absolute velocity): one bearing under the
        # LAURA elbow joint, two SARA pads (taken at the SARA base origin), §2.2.3
        for T, count in ((L2i.T[:2], 1.0), (S0.T[:2], 2.0)):
            C += count * tp.c_air_bearing * (T.T @ T)

    M = 0.5 * (asm.M + asm.M.T)
    K = 0.5 * (asm.K + asm.K.T)
    C = 0.5 * (C + C.T)
    G = np.vstack([gauge_rows[g] for g in GAUGES])
    F_elbow = L2i.T[:2].T.copy()
    base = S0.T.copy()
    keep = list(range(asm.n))
    actuators, encoders = list(ACTUATORS), list(ENCODERS)
    if sara == "locked" and tp.sara_lock_compliance:
        for nm in SARA_JOINTS:
            r = np.zeros(asm.n)
            r[names.index(nm)] = 1.0
            K += tp.k_lock_sara * np.outer(r, r)
    if sara == "locked" and not tp.sara_lock_compliance:
        drop = {names.index(nm) for nm in SARA_JOINTS}
        keep = [i for i in range(asm.n) if i not in drop]
    if sara == "locked":
        actuators, encoders = ["L1", "L2"], ["L1", "L2"]
        B = B[:, :2]
        E = E[:2]
    ix = np.ix_(keep, keep)
    Kl = 0.5 * (Klinks + Klinks.T)
    info = dict(theta_L2_deg=np.degrees(tL2), theta_S_deg=tuple(np.degrees([t1, t2, t3])),
                sara=sara, n_elements=n_el, K_links=Kl[ix])
    return TruthPlant([names[i] for i in keep], M[ix], C[ix], K[ix], B[keep], E[:, keep],
                      G[:, keep], F_elbow[keep], base[:, keep], actuators, encoders, info)


def truth_frequencies(config_angles, *, params: TruthParameters | None = None,
                      laura_gains=None, n: int = 2) -> np.ndarray:
    """Lowest ``n`` undamped frequencies (Hz), SARA locked, LAURA gains as springs.

    Parameters
    ----------
    config_angles : tuple
        ``(theta_L2, theta_S1)`` in degrees (an impact configuration of §2.4.1).
    params : TruthParameters, optional
    laura_gains : tuple, optional
        ``(P_L1, P_L2)``; default the design's compliant gains 8000 / 4000 Nm/rad.
    n : int
    """
    tp = params if params is not None else TruthParameters.calibrated()
    pg = laura_gains or (tp.design.shoulder.P_compliant, tp.design.elbow.P_compliant)
    plant = truth_model(config_angles[0], config_angles[1], sara="locked", params=tp)
    K = plant.stiffness_with_gains({"L1": pg[0], "L2": pg[1]})
    w2 = sla.eigh(K, plant.M, eigvals_only=True)
    return np.sqrt(np.clip(w2[:n], 0, None)) / (2 * np.pi)


__all__.append("truth_frequencies")
