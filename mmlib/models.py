"""Manipulator descriptions and their linearised models.

:class:`LauraSaraParameters` collects the numbers of thesis Chapter 2
(Tables 2.2 and 2.4, §2.3.1 joint data, eq. 3.25 link stiffness) and
:func:`laura_sara` assembles the 13-DOF model of Table 2.3 at any nominal
configuration ``(theta_L2, theta_S1, theta_S2, theta_S3)``.  The chain of
frames, joints, bodies and links of Figure 2.6 is built by
:func:`laura_sara_frames`, which the truth model of the virtual test bed
(:mod:`mmlib.testbed.truth`) shares, with hooks for what it adds.

Where the numbers live (one source):

* The numbers of LAURA-SARA (Table 2.2 extensions, Table 2.4 bodies, §2.3.1
  harmonic drives, §2.1 link section) and of OLS (§5.2.1) are typed once, in
  the description files ``mmlib/manipulators/laura_sara.toml`` and
  ``ols.toml``.  :func:`laura_sara_parameters` and :func:`ols_parameters`
  read them through the user-facing loader (:func:`mmlib.manipulator.load`,
  which validates them); the defaults of :class:`LauraSaraParameters`,
  :class:`OLSParameters` and of :class:`FlexibleLink`'s section (LAURA
  link 1) are those of the package's files, read once.  Edit a file and the
  design model, the truth model of the test bed and the description-file
  models all change together.
* What the files do not hold stays here as a modelling option: ``P_rigid``
  (1e9 Nm/rad standing for a rigid rotor, §2.3.1), ``gain_location``, the
  Table 2.4 body names, and which Table 2.4 masses are zero (notes a, c).
  Table 2.4's LAURA inertias are the harmonic drives' ``I_i, I_r, I_o`` of
  the file, entered once there and shown twice here (as a body and as a
  joint inertia).
* LAURA-SARA and OLS are read from their TOML (above); the VS systems go the
  other way.  Table 5.1 (:data:`VS_SYSTEMS`, §5.1.1) is typed once, here, and
  VS1-VS4 are written to their TOML from it: the description files
  ``vs1.toml`` ... ``vs4.toml`` are :func:`vs_description` of
  :data:`VS_SYSTEMS`, written by :func:`write_vs_descriptions` (not by hand;
  ``tests/test_models.py`` checks they match, ``tests/test_manipulator.py``
  that they build :func:`vs_manipulator`).  This direction because
  :class:`VSParameters` is not recoverable exactly from a file: ``R_b`` is in
  it only through the base inertia ``m_b R_b^2 / 2``.

Readings of the thesis that the code makes (each is an option):

* Global frame: origin at the LAURA shoulder axis, X axis along the LAURA
  elbow output (link 2) at the nominal configuration, so link 1 lies at
  ``-theta_L2`` (§2.3.3).  The SARA base frame then has the global
  orientation, so base coordinates are "expressed in the SARA base frame".
* Harmonic-drive joints (eq. 2.1-2.3): LAURA angles are absolute; the shoulder
  input is the ground; the proportional gain ``P`` acts between input and
  rotor (in series with the gearbox stiffness ``k_g``).  ``joints="rigid"``
  uses ``P = 1e9``, ``joints="compliant"`` the experimental gains 8000 / 4000
  Nm/rad (§2.3.1).
* SARA joint coordinates are *relative* joint angles, so locking SARA
  (§2.4.3) is dropping them.
* Links: one Euler-Bernoulli element each, 0.5 m of 50 x 6.35 mm aluminium
  bending about the weak axis (§2.1), with the rigid massless extensions of
  Table 2.2.  ``E`` is the value implied by eq. 3.25 (70.05 GPa); the density
  (2700 kg/m^3, 6061-T6 of Appendix A) is not printed in the thesis.
* The LAURA2 joint mass (7.558 kg, "complete joint mass", Table 2.4 note b)
  sits at the elbow axis; LAURA1 output inertia is about the shoulder axis
  (note d), so its mass is not needed.

References
----------
Van Vliet (1997), §2.1, §2.3, Tables 2.2-2.4, eq. 2.1-2.4, eq. 3.25.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Callable, Literal

import numpy as np

from . import manipulator
from .structures import Assembly, Frame, LinearModel, check_positive

__all__ = [
    "RigidBody",
    "HarmonicDriveJoint",
    "FlexibleLink",
    "LauraSaraParameters",
    "laura_sara_parameters",
    "LAURA_SARA_COORDINATES",
    "LAURA_COORDINATES",
    "SARA_BASE",
    "SARA_JOINTS",
    "LAURA_SARA_FRAMES",
    "laura_sara_angles",
    "laura_sara_frames",
    "laura_sara",
    "VSParameters",
    "VS_SYSTEMS",
    "VS_COORDINATES",
    "vs_manipulator",
    "vs_description",
    "write_vs_descriptions",
    "OLSParameters",
    "ols_parameters",
    "OLS_COORDINATES",
    "ols",
    "ModelStack",
    "ols_batch",
]

#: The 13 coordinates of Table 2.3, in order.
LAURA_SARA_COORDINATES = [
    "theta_L1r", "theta_L1o", "x_L2", "y_L2", "theta_L2i", "theta_L2r", "theta_L2o",
    "x_S0", "y_S0", "theta_S0", "theta_S1", "theta_S2", "theta_S3",
]
#: LAURA coordinates (frames 1-5 of Table 2.3).
LAURA_COORDINATES = LAURA_SARA_COORDINATES[:7]
#: SARA base (micro-manipulator base) coordinates, ``q_b`` of §6.2.1.
SARA_BASE = ["x_S0", "y_S0", "theta_S0"]
#: SARA joint coordinates (relative joint angles), ``q_r``.
SARA_JOINTS = ["theta_S1", "theta_S2", "theta_S3"]
#: Body frames 1-9 of Table 2.3 / Figure 2.6, as named by :func:`laura_sara_frames`.
LAURA_SARA_FRAMES = ["L1r", "L1o", "L2i", "L2r", "L2o", "S0", "S1", "S2", "S3"]


@functools.lru_cache(maxsize=None)
def _thesis_fields(name: str) -> dict[str, Any]:
    """Parameter fields read from the package's description file ``name`` (read once)."""
    build = {"laura_sara": _laura_sara_fields, "ols": _ols_fields}[name]
    return build(manipulator.load(manipulator.thesis_file(name)))


def _thesis_default(name: str, key: str, attr: str | None = None):
    """A dataclass field whose default is field ``key`` (or its ``attr``) of file ``name``."""
    def factory():
        v = _thesis_fields(name)[key]
        if attr is not None:
            return getattr(v, attr)
        return dict(v) if isinstance(v, dict) else v  # a fresh dict per instance

    return field(default_factory=factory)


def _refuse(desc: manipulator.Description, what: str, msg: str):
    raise ValueError(f"{desc.file}: {what}: mmlib.models {msg}")


@dataclass(frozen=True)
class RigidBody:
    """A rigid body of Table 2.4.

    Attributes
    ----------
    name : str
    mass : float
        kg (0 where the thesis marks it "not required").
    r_cg : float
        Frame origin to centre of mass along the frame x axis (m).
    I_cg : float
        Inertia about the centre of mass (kg m^2).
    L : float
        Frame origin to the next body frame origin (m).
    """

    name: str
    mass: float
    r_cg: float
    I_cg: float
    L: float = 0.0

    def __post_init__(self):
        check_positive(f"{self.name}.mass", self.mass, allow_zero=True)
        check_positive(f"{self.name}.I_cg", self.I_cg, allow_zero=True)
        check_positive(f"{self.name}.L", self.L, allow_zero=True)
        if not np.isfinite(self.r_cg):
            raise ValueError(f"{self.name}.r_cg must be finite, got {self.r_cg!r}")


@dataclass(frozen=True)
class HarmonicDriveJoint:
    """A LAURA harmonic-drive joint (§2.3.1, eq. 2.1-2.3).

    Attributes
    ----------
    N : float
        Gear ratio (51 shoulder, 50 elbow).
    k_g : float
        Gearbox stiffness (Nm/rad; 18000 shoulder, 10000 elbow [26]).
    P_compliant : float
        Experimental proportional gain (Nm/rad; 8000 shoulder, 4000 elbow).
    I_i, I_r, I_o : float
        Input, rotor and output inertias (kg m^2, Table 2.4).
    """

    name: str
    N: float
    k_g: float
    P_compliant: float
    I_i: float
    I_r: float
    I_o: float

    def __post_init__(self):
        for f in ("N", "k_g", "P_compliant"):
            check_positive(f"{self.name}.{f}", getattr(self, f))
        for f in ("I_i", "I_r", "I_o"):
            check_positive(f"{self.name}.{f}", getattr(self, f), allow_zero=True)


@dataclass(frozen=True)
class FlexibleLink:
    """A LAURA flexible link: one beam element with rigid extensions.

    The defaults of ``length``, ``E``, ``width``, ``thickness`` and
    ``density`` are those of LAURA link 1 in ``manipulators/laura_sara.toml``
    (the one source, see the module notes), so ``FlexibleLink("link", 0, 0)``
    is LAURA's link section.

    Attributes
    ----------
    length : float
        Flexible length (m; 0.500, §2.1).
    proximal_ext, distal_ext : float
        Rigid massless extensions (m; Table 2.2).
    E : float
        Young's modulus (Pa).  Default 70.05e9, the value that reproduces
        eq. 3.25 with this section (k_xx = EA/L = 4.448e7 N/m and
        k_thetatheta = 4EI/L = 597.9 Nm/rad give 70.05 GPa and 70.04 GPa).
    width, thickness : float
        Section (m): 50 x 6.35 mm; in-plane bending uses ``thickness``
        (I = width thickness^3 / 12), the weak axis.
    density : float
        kg/m^3; 2700 (6061-T6, Appendix A); not printed in the thesis.
    """

    name: str
    proximal_ext: float
    distal_ext: float
    length: float = _thesis_default("laura_sara", "link1", "length")
    E: float = _thesis_default("laura_sara", "link1", "E")
    width: float = _thesis_default("laura_sara", "link1", "width")
    thickness: float = _thesis_default("laura_sara", "link1", "thickness")
    density: float = _thesis_default("laura_sara", "link1", "density")

    def __post_init__(self):
        for f in ("length", "E", "width", "thickness"):
            check_positive(f"{self.name}.{f}", getattr(self, f))
        for f in ("proximal_ext", "distal_ext", "density"):
            check_positive(f"{self.name}.{f}", getattr(self, f), allow_zero=True)

    @property
    def A(self) -> float:
        """Cross-section area (m^2)."""
        return self.width * self.thickness

    @property
    def I(self) -> float:
        """Second moment of area for in-plane (weak-axis) bending (m^4)."""
        return self.width * self.thickness**3 / 12.0

    @property
    def total_length(self) -> float:
        """Frame-to-frame length, extensions included (m)."""
        return self.proximal_ext + self.length + self.distal_ext


@dataclass(frozen=True)
class LauraSaraParameters:
    """All numbers of the LAURA-SARA design model (thesis Chapter 2).

    The defaults of ``bodies``, ``shoulder``, ``elbow``, ``link1``,
    ``link2`` and ``axial_inertia`` are read from
    ``manipulators/laura_sara.toml`` (once; see the module notes and
    :func:`laura_sara_parameters`); ``P_rigid`` and ``gain_location`` are
    modelling options of this module.  Use :func:`dataclasses.replace` to
    change one and re-run, for example ``replace(LauraSaraParameters(),
    P_rigid=1e8)``, or :meth:`with_link_property`.

    Attributes
    ----------
    bodies : dict of RigidBody
        Table 2.4: the LAURA inertias are the file's harmonic-drive
        inertias, ``L`` of the LAURA outputs its link lengths, the LAURA2
        masses its ``[[macro.body]]`` in frames ``L2i``, ``L2r``, ``L2o``
        (the complete joint mass on the rotor, note b), SARA0-SARA3 its
        ``[micro.base]`` and ``[[micro.joint]]``.
    shoulder, elbow : HarmonicDriveJoint
        §2.3.1 (N, k_g, P) with Table 2.4 inertias.
    link1, link2 : FlexibleLink
        §2.1 and Table 2.2.
    P_rigid : float
        Proportional gain standing for a rigid rotor-input connection (1e9
        Nm/rad, §2.3.1).
    axial_inertia : bool
        Consistent axial mass of the links (the file's ``axial_inertia``,
        the same for both links; True).
    gain_location : {"rotor", "output"}
        Where the proportional gain acts (eq. 2.3: between input and rotor,
        the default); ``"output"`` is the alternative reading that the
        printed Table 2.6 rules out (see notebook 02-Model).
    """

    bodies: dict = _thesis_default("laura_sara", "bodies")
    shoulder: HarmonicDriveJoint = _thesis_default("laura_sara", "shoulder")
    elbow: HarmonicDriveJoint = _thesis_default("laura_sara", "elbow")
    link1: FlexibleLink = _thesis_default("laura_sara", "link1")
    link2: FlexibleLink = _thesis_default("laura_sara", "link2")
    P_rigid: float = 1e9
    axial_inertia: bool = _thesis_default("laura_sara", "axial_inertia")
    gain_location: str = "rotor"

    def __post_init__(self):
        check_positive("P_rigid", self.P_rigid)
        for key in ("LAURA1_output", "LAURA2_output"):
            L = self.bodies[key].L
            link = self.link1 if key == "LAURA1_output" else self.link2
            if abs(L - link.total_length) > 1e-9:
                raise ValueError(
                    f"{key}.L = {L} m but {link.name} with extensions is {link.total_length} m")

    def with_link_property(self, **changes) -> "LauraSaraParameters":
        """Copy with the same change applied to both links (e.g. ``density=0``)."""
        return replace(self, link1=replace(self.link1, **changes),
                       link2=replace(self.link2, **changes))


def _flexible_link(desc: manipulator.Description, link: manipulator.Link,
                   name: str) -> FlexibleLink:
    """A description file's link as a :class:`FlexibleLink`, the numbers as written."""
    if None in (link.width_m, link.thickness_m, link.density_kg_m3):
        _refuse(desc, f"[macro.chain '{link.name}']", "needs E_Pa, width_m, thickness_m and "
                "density_kg_m3 (a FlexibleLink is a section, not EI_Nm2 and EA_N)")
    distal = (link.distal_rigid_m if link.distal_rigid_given_m is None
              else link.distal_rigid_given_m)
    return FlexibleLink(name, proximal_ext=link.proximal_rigid_m, distal_ext=distal,
                        length=link.flexible_length_m, E=link.E_Pa, width=link.width_m,
                        thickness=link.thickness_m, density=link.density_kg_m3)


def _sara_bodies(desc: manipulator.Description) -> dict[str, RigidBody]:
    """SARA0-SARA3 of Table 2.4 from a file's ``[micro.base]`` and ``[[micro.joint]]``."""
    b = desc.base
    out = {"SARA0": RigidBody("SARA0", b.mass_kg, b.r_cg_m, b.I_cg_kgm2, b.joint_offset_m)}
    for i, j in enumerate(desc.joints, 1):
        out[f"SARA{i}"] = RigidBody(f"SARA{i}", j.mass_kg, j.r_cg_m, j.I_cg_kgm2, j.length_m)
    return out


def _laura_sara_fields(desc: manipulator.Description) -> dict[str, Any]:
    """The fields of :class:`LauraSaraParameters` held by a LAURA-SARA description file."""
    HD, Link = manipulator.HarmonicDrive, manipulator.Link
    kinds = [type(e) for e in desc.chain]
    if kinds != [HD, Link, HD, Link] or desc.coordinates() != LAURA_SARA_COORDINATES:
        _refuse(desc, "[macro.chain]", "reads LAURA-SARA: harmonic drive L1, link, harmonic "
                "drive L2, link, base S0 and joints S1-S3 (Table 2.3's coordinates), got "
                f"{desc.coordinates()}")
    if desc.reference_link != desc.chain[3].name:
        _refuse(desc, "[manipulator] key 'reference_link'",
                "puts the global X axis along link 2 (§2.3.3)")
    L1, lk1, L2, lk2 = desc.chain
    if lk1.axial_inertia != lk2.axial_inertia:
        _refuse(desc, "[macro.chain] key 'axial_inertia'", "has one axial_inertia for both links")
    mass = {fr: (0.0, 0.0) for fr in ("L2i", "L2r", "L2o")}
    for body in desc.bodies:
        if body.frame not in mass or mass[body.frame] != (0.0, 0.0):
            _refuse(desc, f"[macro.body '{body.name}']", "holds one LAURA2 joint mass in each "
                    "of frames L2i, L2r, L2o (Table 2.4 note b), nothing in "
                    f"{body.frame!r} (or a second one)")
        if body.I_cg_kgm2 != 0.0 or body.r_cg_lateral_m != 0.0:
            _refuse(desc, f"[macro.body '{body.name}']", "takes the LAURA inertias from the "
                    "harmonic drives: give I_cg_kgm2 there and no r_cg_lateral_m")
        mass[body.frame] = (body.mass_kg, body.r_cg_m)

    def joint(name, hd):
        return HarmonicDriveJoint(name, N=hd.gear_ratio, k_g=hd.k_g_Nm_per_rad,
                                  P_compliant=hd.P_Nm_per_rad, I_i=hd.I_input_kgm2,
                                  I_r=hd.I_rotor_kgm2, I_o=hd.I_output_kgm2)

    # Table 2.4 (frames 1-9); the LAURA1 masses are "not required" (note a): zero
    bodies = {
        "LAURA1_rotor": RigidBody("LAURA1_rotor", 0.0, 0.0, L1.I_rotor_kgm2, 0.0),
        "LAURA1_output": RigidBody("LAURA1_output", 0.0, 0.0, L1.I_output_kgm2, lk1.length_m),
        "LAURA2_input": RigidBody("LAURA2_input", *mass["L2i"], L2.I_input_kgm2, 0.0),
        "LAURA2_rotor": RigidBody("LAURA2_rotor", *mass["L2r"], L2.I_rotor_kgm2, 0.0),
        "LAURA2_output": RigidBody("LAURA2_output", *mass["L2o"], L2.I_output_kgm2,
                                   lk2.length_m),
    }
    bodies.update(_sara_bodies(desc))
    return dict(bodies=bodies, shoulder=joint("LAURA1", L1), elbow=joint("LAURA2", L2),
                link1=_flexible_link(desc, lk1, "link1"), link2=_flexible_link(desc, lk2, "link2"),
                axial_inertia=lk1.axial_inertia)


def laura_sara_parameters(path: str | Path | None = None) -> LauraSaraParameters:
    """LAURA-SARA parameters from a description file (default the package's, the thesis's).

    Parameters
    ----------
    path : str or Path, optional
        A LAURA-SARA description (the layout of ``manipulators/laura_sara.toml``:
        harmonic drive ``L1``, link, harmonic drive ``L2``, link, base ``S0``,
        joints ``S1``-``S3``).  Default that file, read once:
        ``laura_sara_parameters() == LauraSaraParameters()``.

    Returns
    -------
    LauraSaraParameters
        Bodies (Table 2.4), joints (§2.3.1) and links (§2.1, Table 2.2) of the
        file; ``P_rigid`` and ``gain_location`` the defaults.

    Raises
    ------
    mmlib.manipulator.DescriptionError
        If the file is not a valid description.
    ValueError
        If it is not laid out as LAURA-SARA, or holds what these parameters
        cannot (a body outside the LAURA2 frames, a link given by ``EI_Nm2``).
    """
    if path is None:
        return LauraSaraParameters()
    return LauraSaraParameters(**_laura_sara_fields(manipulator.load(path)))


Joints = Literal["rigid", "compliant"]
Sara = Literal["full", "locked", "base"]
#: A link builder for :func:`laura_sara_frames`:
#: ``link(name, flexible_link, proximal_frame, distal_frame)``.
LinkBuilder = Callable[[str, FlexibleLink, Frame, Frame], None]


def laura_sara_angles(theta_L2: float = 0.0, theta_S1: float = 0.0, theta_S2: float = 0.0,
                      theta_S3: float = 0.0, *, degrees: bool = True
                      ) -> tuple[float, float, float, float]:
    """Nominal configuration ``(theta_L2, theta_S1, theta_S2, theta_S3)`` in radians.

    Parameters
    ----------
    theta_L2, theta_S1, theta_S2, theta_S3 : float
        LAURA elbow angle ``theta_L2o - theta_L2i`` and SARA joint angles
        (§2.3.3).
    degrees : bool
        The angles are in degrees (default) or already in radians.

    Returns
    -------
    tuple of float
        The four angles in radians.

    Raises
    ------
    ValueError
        Naming the first angle that is not finite.
    """
    conv = np.pi / 180.0 if degrees else 1.0
    angles = tuple(float(a) * conv for a in (theta_L2, theta_S1, theta_S2, theta_S3))
    for nm, v in zip(("theta_L2", "theta_S1", "theta_S2", "theta_S3"), angles):
        if not np.isfinite(v):
            raise ValueError(f"{nm} must be finite, got {v!r}")
    return angles


def _check_sara(sara: str) -> None:
    """ValueError unless ``sara`` is one of the model readings ``"full"``, ``"locked"``, ``"base"``."""
    if sara not in ("full", "locked", "base"):
        raise ValueError(f"sara must be 'full', 'locked' or 'base', got {sara!r}")


def laura_sara_frames(asm: Assembly, theta_L2: float, theta_S1: float, theta_S2: float,
                      theta_S3: float, *, params: LauraSaraParameters,
                      P: tuple[float, float], link: LinkBuilder | None = None,
                      sara_arm: bool = True, sara0_cg_lateral: float = 0.0,
                      sara_arm_cg_shift: float = 0.0) -> dict[str, Frame]:
    """Build the LAURA-SARA chain of Figure 2.6 into an assembly.

    The frames, joints, bodies and links common to the design model
    (:func:`laura_sara`) and the truth model of the virtual test bed
    (:func:`mmlib.testbed.truth.truth_model`), in this order:

    1. LAURA shoulder (frames 1, 2 of Table 2.3): rotor and output of a
       harmonic-drive joint (eq. 2.1-2.3) whose input is the ground, at the
       origin, oriented along link 1 at ``-theta_L2`` (the global X axis lies
       along link 2, §2.3.3).
    2. LAURA elbow (frames 3-5) at ``LAURA1_output.L`` along link 1: input
       ``x_L2, y_L2, theta_L2i``, rotor and output (at ``+theta_L2``) of the
       second harmonic-drive joint, and the complete joint mass (Table 2.4
       note b) on the three bodies.
    3. Link 1 from the LAURA1 output to the LAURA2 input.
    4. SARA base (frame 6) at ``LAURA2_output.L`` along global X, its
       coordinates ``x_S0, y_S0, theta_S0``, and link 2 from the LAURA2
       output to it; the SARA0 body (§2.3.2).
    5. SARA shoulder, elbow and wrist (frames 7-9) at the Table 2.4 ``L``
       along the arm, relative joint angles ``theta_S1``-``theta_S3`` at
       the nominal angles, and (``sara_arm``) the SARA1-SARA3 bodies.

    Parameters
    ----------
    asm : Assembly
        Receives the frames and the ``M`` and ``K`` contributions; its
        coordinates must include :data:`LAURA_SARA_COORDINATES` (and
        whatever coordinates ``link`` uses).
    theta_L2, theta_S1, theta_S2, theta_S3 : float
        Nominal configuration in radians (see :func:`laura_sara_angles`).
    params : LauraSaraParameters
        Bodies (Table 2.4), joints (§2.3.1) and links (Table 2.2).
    P : tuple of float
        Proportional gains ``(P_shoulder, P_elbow)`` of eq. 2.3 (Nm/rad),
        acting where ``params.gain_location`` says.  Zero leaves them out
        (the test bed applies its gains in the controller).
    link : callable, optional
        ``link(name, flexible_link, proximal, distal)`` places link
        ``"link1"`` (``params.link1``, LAURA1 output to LAURA2 input) and
        ``"link2"`` (``params.link2``, LAURA2 output to SARA base).  Default:
        one Euler-Bernoulli element cantilevered in the proximal frame with
        the rigid extensions of Table 2.2 (:meth:`Assembly.add_beam`,
        §2.3.1 "Links").  The truth model passes its multi-element links
        with coupler springs.
    sara_arm : bool
        Add the SARA1-SARA3 bodies (default).  False leaves only the SARA
        base body, the base model of Table 3.1; the arm frames are still
        built.
    sara0_cg_lateral : float
        Offset of the SARA base centre of mass along the base frame's y axis
        (m).  Zero in the thesis (Table 2.4 gives one distance ``r_cg``);
        the test bed's SARA mass correction.
    sara_arm_cg_shift : float
        Added to ``r_cg`` of SARA1-SARA3 (m).  Zero in the thesis; the test
        bed's SARA mass correction.

    Returns
    -------
    dict of Frame
        The body frames :data:`LAURA_SARA_FRAMES` (``"L1r"`` ... ``"S3"``).
        ``asm.frames`` also holds the ``"ground"`` frame (and any frames
        ``link`` stores).

    References
    ----------
    Van Vliet (1997), §2.3.1-2.3.3, Figure 2.6, Tables 2.2-2.4, eq. 2.1-2.3.
    """
    tL2, t1, t2, t3 = laura_sara_angles(theta_L2, theta_S1, theta_S2, theta_S3, degrees=False)
    p = params
    b = p.bodies

    def single_element(name, fl, prox, dist):  # §2.3.1 "Links"
        asm.add_beam(name, prox, dist, length=fl.length, E=fl.E, A=fl.A, I=fl.I,
                     mass_per_length=fl.density * fl.A, proximal_ext=fl.proximal_ext,
                     distal_ext=fl.distal_ext, axial_inertia=p.axial_inertia)

    link = single_element if link is None else link
    P1, P2 = P

    # LAURA shoulder (frames 1, 2): input fixed to the ground
    alpha1 = -tL2  # link 1 direction; global X lies along link 2
    L1r = asm.child_frame("L1r", asm.ground_frame("ground", angle=alpha1), theta_abs="theta_L1r")
    L1o = asm.child_frame("L1o", asm.frames["ground"], theta_abs="theta_L1o")
    asm.add_harmonic_drive(np.zeros(asm.n), L1r.T[2], L1o.T[2], I_i=p.shoulder.I_i,
                           I_r=p.shoulder.I_r, I_o=p.shoulder.I_o, N=p.shoulder.N,
                           k_g=p.shoulder.k_g, P=P1, gain_location=p.gain_location)

    # LAURA elbow (frames 3-5) at the end of link 1
    o3 = np.array([np.cos(alpha1), np.sin(alpha1)]) * b["LAURA1_output"].L
    L2i = asm.free_frame("L2i", o3, alpha1, "x_L2", "y_L2", "theta_L2i")
    L2r = asm.child_frame("L2r", L2i, theta_abs="theta_L2r")
    L2o = asm.child_frame("L2o", L2i, rel_angle=tL2, theta_abs="theta_L2o")
    asm.add_harmonic_drive(L2i.T[2], L2r.T[2], L2o.T[2], I_i=p.elbow.I_i, I_r=p.elbow.I_r,
                           I_o=p.elbow.I_o, N=p.elbow.N, k_g=p.elbow.k_g, P=P2,
                           gain_location=p.gain_location)
    # translational mass of the elbow joint (complete joint mass on the rotor body)
    for key, fr in (("LAURA2_input", L2i), ("LAURA2_rotor", L2r), ("LAURA2_output", L2o)):
        asm.add_body(fr, b[key].mass, b[key].r_cg, 0.0)

    link("link1", p.link1, L1o, L2i)  # LAURA1 output -> LAURA2 input

    # SARA base (frame 6) at the end of link 2
    o6 = o3 + np.array([1.0, 0.0]) * b["LAURA2_output"].L
    S0 = asm.free_frame("S0", o6, 0.0, "x_S0", "y_S0", "theta_S0")
    link("link2", p.link2, L2o, S0)  # LAURA2 output -> SARA base
    asm.add_body(S0, b["SARA0"].mass, b["SARA0"].r_cg, b["SARA0"].I_cg,
                 r_cg_lateral=sara0_cg_lateral)

    # SARA arm (frames 7-9): relative joint angles
    S1 = asm.child_frame("S1", S0, (b["SARA0"].L, 0.0), rel_angle=t1, theta_rel="theta_S1")
    S2 = asm.child_frame("S2", S1, (b["SARA1"].L, 0.0), rel_angle=t2, theta_rel="theta_S2")
    S3 = asm.child_frame("S3", S2, (b["SARA2"].L, 0.0), rel_angle=t3, theta_rel="theta_S3")
    if sara_arm:
        for key, fr in (("SARA1", S1), ("SARA2", S2), ("SARA3", S3)):
            asm.add_body(fr, b[key].mass, b[key].r_cg + sara_arm_cg_shift, b[key].I_cg)
    return dict(L1r=L1r, L1o=L1o, L2i=L2i, L2r=L2r, L2o=L2o, S0=S0, S1=S1, S2=S2, S3=S3)


def laura_sara(theta_L2: float = 0.0, theta_S1: float = 0.0, theta_S2: float = 0.0,
               theta_S3: float = 0.0, *, joints: Joints = "compliant", sara: Sara = "full",
               params: LauraSaraParameters | None = None, degrees: bool = True) -> LinearModel:
    """Linearised LAURA-SARA model (eq. 2.4) at a nominal configuration.

    Parameters
    ----------
    theta_L2 : float
        Nominal LAURA elbow angle ``theta_L2o - theta_L2i`` (§2.3.3).
    theta_S1, theta_S2, theta_S3 : float
        Nominal SARA joint angles (straight out at zero).
    joints : {"compliant", "rigid"}
        ``P`` in eq. 2.3: the experimental gains (8000 / 4000 Nm/rad) or
        ``params.P_rigid`` (1e9), §2.3.1 and Table 2.6.
    sara : {"full", "locked", "base"}
        ``"full"``: all 13 coordinates of Table 2.3.  ``"locked"``: SARA joints
        mechanically locked, their coordinates dropped (§2.4.3, 10
        coordinates).  ``"base"``: SARA arm removed, only the SARA0 body at
        the LAURA tip (Table 3.1 and eq. 6.1-6.4, 10 coordinates).
    params : LauraSaraParameters, optional
        Model numbers; default the thesis values.
    degrees : bool
        Angles in degrees (default) or radians.

    Returns
    -------
    LinearModel
        Coordinates named as in :data:`LAURA_SARA_COORDINATES` (fewer when
        SARA is locked or reduced to its base); frames ``"L1o"``, ``"L2i"``, ``"L2o"``,
        ``"S0"``, ``"S1"``, ``"S2"``, ``"S3"`` for plotting.

    Notes
    -----
    The chain is :func:`laura_sara_frames` with single-element links.

    References
    ----------
    Van Vliet (1997), §2.3, eq. 2.1-2.4, Tables 2.2-2.4.
    """
    p = params or LauraSaraParameters()
    if joints not in ("rigid", "compliant"):
        raise ValueError(f"joints must be 'rigid' or 'compliant', got {joints!r}")
    _check_sara(sara)
    tL2, t1, t2, t3 = laura_sara_angles(theta_L2, theta_S1, theta_S2, theta_S3, degrees=degrees)
    asm = Assembly(LAURA_SARA_COORDINATES)
    P = ((p.shoulder.P_compliant, p.elbow.P_compliant) if joints == "compliant"
         else (p.P_rigid, p.P_rigid))
    laura_sara_frames(asm, tL2, t1, t2, t3, params=p, P=P, sara_arm=sara in ("full", "locked"))

    info = dict(theta_L2_deg=np.degrees(tL2), theta_S_deg=tuple(np.degrees([t1, t2, t3])),
                joints=joints, sara=sara)
    model = asm.model(**info)
    if sara != "full":
        model = model.drop(SARA_JOINTS)
    return model


# --------------------------------------------------------------------------
# Chapter 5 manipulators: VS1-VS4 and OLS
# --------------------------------------------------------------------------
@dataclass(frozen=True)
class VSParameters:
    """A very simple (VS) manipulator of Table 5.1 (§5.1.1).

    Attributes
    ----------
    name : str
    m_b, R_b : float
        Round base mass (kg) and radius (m); its inertia is that of a disc,
        ``m_b R_b^2 / 2`` (not printed; a "round base").
    m_r, L_r : float
        Rigid link mass (kg) and length (m), a uniform rod:
        ``J_r = m_r L_r^2 / 3`` about the joint (§5.1.2, eq. 5.3).
    L_e : float
        Flexible link length (m), massless, axially rigid.
    E : float
        68.95 GPa (§5.1.1).
    width, thickness : float
        10 cm x 1 cm section; bending in the plane about the weak axis
        (``I = width thickness^3 / 12``) unless ``bending="strong"``.
    joint_position : {"centre", "rim"}
        Where the micro-manipulator joint sits on the base; not stated in the
        thesis.  ``"centre"`` (default): on the base axis, the link tip; the
        simplest reading, and the one under which the virtual manipulator of
        eq. 5.1 is measured from the base frame origin.  ``"rim"``: at
        ``R_b`` along the flexible link's axis.
    bending : {"weak", "strong"}
    """

    name: str
    L_e: float
    L_r: float
    m_b: float = 3.0
    R_b: float = 0.1
    m_r: float = 1.0
    E: float = 68.95e9
    width: float = 0.10
    thickness: float = 0.01
    joint_position: str = "centre"
    bending: str = "weak"

    def __post_init__(self):
        for f in ("L_e", "L_r", "m_b", "R_b", "m_r", "E", "width", "thickness"):
            check_positive(f"{self.name}.{f}", getattr(self, f))
        if self.joint_position not in ("centre", "rim"):
            raise ValueError(f"{self.name}.joint_position must be 'centre' or 'rim', "
                             f"got {self.joint_position!r}")
        if self.bending not in ("weak", "strong"):
            raise ValueError(f"{self.name}.bending must be 'weak' or 'strong', got {self.bending!r}")

    @property
    def I_area(self) -> float:
        """Second moment of area for in-plane bending (m^4)."""
        b, h = (self.width, self.thickness) if self.bending == "weak" else (self.thickness,
                                                                             self.width)
        return b * h**3 / 12.0

    @property
    def J_r(self) -> float:
        """Rigid link inertia about its joint, ``m_r L_r^2 / 3`` (kg m^2)."""
        return self.m_r * self.L_r**2 / 3.0


#: Table 5.1.
VS_SYSTEMS = {
    "VS1": VSParameters("VS1", L_e=1.0, L_r=0.2),
    "VS2": VSParameters("VS2", L_e=1.0, L_r=1.0),
    "VS3": VSParameters("VS3", L_e=3.0, L_r=0.2),
    "VS4": VSParameters("VS4", L_e=3.0, L_r=1.0),
}

#: VS coordinates (§5.1.1): base transverse and angular deflection, link angle.
VS_COORDINATES = ["y_b", "theta_b", "theta_r"]


def vs_manipulator(system: str | VSParameters, theta_r: float = 0.0, *, locked: bool = False,
                   base_only: bool = False, axially_rigid: bool = True,
                   degrees: bool = True) -> LinearModel:
    """Linearised VS manipulator ``q = [y_b, theta_b, theta_r]`` (§5.1.1).

    A single rigid link on a round base at the tip of a massless, axially
    rigid flexible link cantilevered at the ground along the global X axis.

    Parameters
    ----------
    system : str or VSParameters
        ``"VS1"``-``"VS4"`` (Table 5.1) or custom parameters.
    theta_r : float
        Nominal link angle (0 along the flexible link, outward).
    locked : bool
        Drop ``theta_r`` (micro-manipulator locked).
    base_only : bool
        Omit the rigid link (the P-PED base model, §3.3.4).
    axially_rigid : bool
        Drop the axial base coordinate ``x_b`` (default, §5.1.1); with False
        it stays, with the link's axial stiffness ``E A / L_e`` (used to move
        the base frame off the link axis, §4.1.2 "Frame Dependence").
    degrees : bool

    References
    ----------
    Van Vliet (1997), §5.1.1, Table 5.1, Figure 5.1.
    """
    p = VS_SYSTEMS[system] if isinstance(system, str) else system
    th = float(theta_r) * (np.pi / 180.0 if degrees else 1.0)
    if not np.isfinite(th):
        raise ValueError(f"theta_r must be finite, got {theta_r!r}")
    asm = Assembly(["x_b"] + VS_COORDINATES)
    g = asm.ground_frame("ground")
    base = asm.free_frame("S0", (p.L_e, 0.0), 0.0, "x_b", "y_b", "theta_b")
    asm.add_beam("link", g, base, length=p.L_e, E=p.E, A=p.width * p.thickness, I=p.I_area,
                 mass_per_length=0.0)
    asm.add_body(base, p.m_b, 0.0, 0.5 * p.m_b * p.R_b**2)
    offset = 0.0 if p.joint_position == "centre" else p.R_b
    link = asm.child_frame("S1", base, (offset, 0.0), rel_angle=th, theta_rel="theta_r")
    if not base_only:
        asm.add_body(link, p.m_r, p.L_r / 2.0, p.m_r * p.L_r**2 / 12.0)
    model = asm.model(system=p.name, theta_r_deg=np.degrees(th))
    if axially_rigid:
        model = model.drop(["x_b"])
    if locked or base_only:
        model = model.drop(["theta_r"])
    return model


def _toml_string(s: str) -> str:
    """A TOML basic string (JSON's escapes are TOML's)."""
    import json
    return json.dumps(s, ensure_ascii=False)


_VS_DESIGN = """\
[design]                          # §5.1.2
methods = ["pped", "im"]
[design.im]
matrices = "full"                 # eq. 5.3
zeta = 0.5
[design.pped]
variant = "A"
matrices = "full"
"""


def vs_description(p: VSParameters) -> str:
    """Description-file text (:mod:`mmlib.manipulator`) of a VS manipulator (§5.1.1).

    The package's ``manipulators/vs1.toml`` ... ``vs4.toml`` are this text for
    :data:`VS_SYSTEMS` (Table 5.1), written by :func:`write_vs_descriptions`:
    :data:`VS_SYSTEMS` is the one source of their numbers.  Every number is
    computed from ``p`` as :func:`vs_manipulator` computes it (base disc inertia
    ``0.5 m_b R_b^2``, rod ``m_r L_r^2 / 12`` about its centre ``L_r / 2``) and
    written with ``repr(float)``, so it reads back exactly; ``joint_position``
    gives ``joint_offset_m`` (``"centre"`` 0, ``"rim"`` ``R_b``) and
    ``bending="strong"`` swaps ``width_m`` and ``thickness_m`` (the file's
    ``I = width thickness^3 / 12``).  The ``[design]`` section is §5.1.2's.

    Raises
    ------
    ValueError
        If the file's schema cannot express ``p`` (the message names what).
    """
    if not isinstance(p, VSParameters):
        raise TypeError(f"p must be VSParameters, not {type(p).__name__}")
    if not p.name or not p.name.isprintable():
        raise ValueError(f"VSParameters.name {p.name!r} cannot be written in a description "
                         "file's header comment (needs printable characters)")
    f = lambda x: repr(float(x))  # noqa: E731 -- exact round trip
    thesis_system = VS_SYSTEMS.get(p.name) == p
    b, h = (p.width, p.thickness) if p.bending == "weak" else (p.thickness, p.width)
    I_b = 0.5 * p.m_b * p.R_b**2                       # as vs_manipulator
    I_r = p.m_r * p.L_r**2 / 12.0
    offset = 0.0 if p.joint_position == "centre" else p.R_b
    where = ("at the base centre" if p.joint_position == "centre"
             else "on the base rim (R_b along the flexible link)")
    if thesis_system:
        source = ("# Written by mmlib.models.write_vs_descriptions from mmlib.models.VS_SYSTEMS "
                  "(Table 5.1): do not edit; change VS_SYSTEMS and re-run it.")
        what, kind = "Table 5.1", "of Table 5.1"
    else:
        source = ("# Written by mmlib.models.vs_description from custom VSParameters "
                  "(not a system of Table 5.1).")
        what, kind = "custom VS manipulator (§5.1.1)", "like those of Table 5.1"
    section = (f"{p.width * 100:g} cm x {p.thickness * 100:g} cm, E {p.E / 1e9:g} GPa, "
               f"bending about the {p.bending} axis")

    def kv(key: str, value: str, comment: str = "") -> str:
        line = f"{key} = {value}"
        return f"{line:<32}  # {comment}" if comment else line

    lines = [
        f"# {p.name}, a very simple manipulator {kind} (Van Vliet 1997, §5.1.1): a massless,",
        f"# axially rigid flexible link ({section})",
        f"# cantilevered at the ground, a {p.m_b:g} kg round base of radius {p.R_b:g} m "
        "(disc inertia m R^2 / 2), and",
        f"# one uniform rigid link of {p.m_r:g} kg and length L_r on a joint {where}.",
        "# Coordinates: y_b, theta_b, theta_r.",
        source,
        "",
        "[manipulator]",
        kv("name", _toml_string(p.name)),
        kv("description", _toml_string(f"{what}: L_e = {f(p.L_e)} m, L_r = {f(p.L_r)} m")),
        "",
        "[[macro.chain]]",
        kv("type", '"link"'),
        kv("name", '"link"'),
        kv("length_m", f(p.L_e)),
        kv("E_Pa", f(p.E)),
        kv("width_m", f(b), "" if p.bending == "weak" else
           "bending = 'strong': width and thickness swapped"),
        kv("thickness_m", f(h)),
        kv("mass_per_length_kg_m", "0.0", "massless (§5.1.1)"),
        kv("axially_rigid", "true"),
        "",
        "[micro.base]",
        kv("name", '"b"'),
        kv("mass_kg", f(p.m_b)),
        kv("r_cg_m", "0.0"),
        kv("I_cg_kgm2", f(I_b), f"{p.m_b:g} kg x ({p.R_b:g} m)^2 / 2"),
        kv("joint_offset_m", f(offset), "joint " + ("at the base centre" if offset == 0.0 else "on the base rim")
           + " (VSParameters.joint_position)"),
        "",
        "[[micro.joint]]",
        kv("name", '"r"'),
        kv("length_m", f(p.L_r)),
        kv("mass_kg", f(p.m_r)),
        kv("r_cg_m", f(p.L_r / 2.0)),
        kv("I_cg_kgm2", f(I_r), "m L_r^2 / 12 (uniform rod)"),
        kv("range_deg", "[-180.0, 180.0]"),
        "",
    ]
    text = "\n".join(lines) + "\n" + _VS_DESIGN
    # what the schema holds must be what p says (else the file would describe another system)
    d = manipulator.loads(text, f"{p.name} description")
    link, base, joint = d.links[-1], d.base, d.joints[0]
    for what_, got, want in [
            ("L_e (length_m)", link.length_m, p.L_e), ("E (E_Pa)", link.E_Pa, p.E),
            ("section area width * thickness (A_m2)", link.A_m2, p.width * p.thickness),
            (f"I_area of {p.bending}-axis bending (I_m4)", link.I_m4, p.I_area),
            ("m_b (mass_kg)", base.mass_kg, p.m_b), ("base I_cg", base.I_cg_kgm2, I_b),
            ("joint_position (joint_offset_m)", base.joint_offset_m, offset),
            ("L_r (length_m)", joint.length_m, p.L_r), ("m_r (mass_kg)", joint.mass_kg, p.m_r),
            ("rod I_cg", joint.I_cg_kgm2, I_r)]:
        if got != want:
            raise ValueError(f"{p.name}: the description-file schema cannot express {what_}: "
                             f"{want!r} reads back as {got!r}")
    return text


def write_vs_descriptions(directory: str | Path | None = None) -> list[Path]:
    """Write ``vs1.toml`` ... ``vs4.toml`` from :data:`VS_SYSTEMS` (Table 5.1), atomically.

    ``directory`` defaults to the package's ``manipulators`` folder
    (:data:`mmlib.manipulator.MANIPULATORS_DIR`), whose committed files must be
    exactly :func:`vs_description` of :data:`VS_SYSTEMS` (``tests/test_models.py``);
    re-run this after changing :data:`VS_SYSTEMS`.  Returns the paths written.
    """
    from .io import write_text_atomic

    folder = Path(manipulator.MANIPULATORS_DIR if directory is None else directory)
    return [write_text_atomic(vs_description(p), folder / f"{name.lower()}.toml")
            for name, p in VS_SYSTEMS.items()]


#: OLS coordinates (§5.2.1).
OLS_COORDINATES = ["y_b", "theta_b", "theta_S1", "theta_S2", "theta_S3"]


@dataclass(frozen=True)
class OLSParameters:
    """The OLS manipulator (One Link plus SARA, §5.2.1).

    Attributes
    ----------
    link : FlexibleLink
        1.215 m of the LAURA section (E 70.05 GPa, 2700 kg/m^3), with the
        outer rigid extensions of Table 2.2 (0.115 m at the shoulder, 0.200 m
        at the SARA coupler), so that link plus extensions equals LAURA
        straight out (1.53 m, "the length matches that of LAURA in the
        straight-out configuration").  One beam element, cantilevered at the
        ground, axially rigid.
    bodies : dict of RigidBody
        SARA0-SARA3 of Table 2.4.

    The defaults are read from ``manipulators/ols.toml`` (once; see the
    module notes and :func:`ols_parameters`).
    """

    link: FlexibleLink = _thesis_default("ols", "link")
    bodies: dict = _thesis_default("ols", "bodies")


def _ols_fields(desc: manipulator.Description) -> dict[str, Any]:
    """The fields of :class:`OLSParameters` held by an OLS description file."""
    if ([type(e) for e in desc.chain] != [manipulator.Link]
            or desc.coordinates() != OLS_COORDINATES):
        _refuse(desc, "[macro.chain]", "reads OLS: one axially rigid link, base b and joints "
                f"S1-S3 (§5.2.1), got {desc.coordinates()}")
    if desc.bodies:
        _refuse(desc, f"[macro.body '{desc.bodies[0].name}']", "puts no body on the OLS link")
    return dict(link=_flexible_link(desc, desc.chain[0], "OLS link"), bodies=_sara_bodies(desc))


def ols_parameters(path: str | Path | None = None) -> OLSParameters:
    """OLS parameters from a description file (default the package's, the thesis's).

    Parameters
    ----------
    path : str or Path, optional
        An OLS description (the layout of ``manipulators/ols.toml``: one
        axially rigid link, base ``b``, joints ``S1``-``S3``).  Default that
        file, read once: ``ols_parameters() == OLSParameters()``.

    Returns
    -------
    OLSParameters
        The link (§5.2.1, Table 2.2 extensions) and SARA0-SARA3 (Table 2.4).

    Raises
    ------
    mmlib.manipulator.DescriptionError
        If the file is not a valid description.
    ValueError
        If it is not laid out as OLS or holds a body on the link.
    """
    if path is None:
        return OLSParameters()
    return OLSParameters(**_ols_fields(manipulator.load(path)))


def ols(theta_S1: float = 0.0, theta_S2: float = 0.0, theta_S3: float = 0.0, *,
        sara: Sara = "full", params: OLSParameters | None = None,
        degrees: bool = True) -> LinearModel:
    """Linearised OLS manipulator, ``q = [y_b, theta_b, theta_S1, theta_S2, theta_S3]``.

    Parameters
    ----------
    theta_S1, theta_S2, theta_S3 : float
        Nominal SARA joint angles.
    sara : {"full", "locked", "base"}
        As in :func:`laura_sara`.
    params : OLSParameters, optional

    References
    ----------
    Van Vliet (1997), §5.2.1, Figure 5.7.
    """
    p = params or OLSParameters()
    _check_sara(sara)
    conv = np.pi / 180.0 if degrees else 1.0
    t1, t2, t3 = (float(a) * conv for a in (theta_S1, theta_S2, theta_S3))
    b = p.bodies
    asm, S0 = _ols_base_assembly(p)
    S1 = asm.child_frame("S1", S0, (b["SARA0"].L, 0.0), rel_angle=t1, theta_rel="theta_S1")
    S2 = asm.child_frame("S2", S1, (b["SARA1"].L, 0.0), rel_angle=t2, theta_rel="theta_S2")
    S3 = asm.child_frame("S3", S2, (b["SARA2"].L, 0.0), rel_angle=t3, theta_rel="theta_S3")
    if sara in ("full", "locked"):
        for key, fr in (("SARA1", S1), ("SARA2", S2), ("SARA3", S3)):
            asm.add_body(fr, b[key].mass, b[key].r_cg, b[key].I_cg)
    model = asm.model(theta_S_deg=tuple(np.degrees([t1, t2, t3])), sara=sara).drop(["x_b"])
    if sara != "full":
        model = model.drop(SARA_JOINTS)
    return model


def _ols_base_assembly(p: OLSParameters) -> tuple[Assembly, Frame]:
    """The angle-independent part of :func:`ols`: the link and the SARA0 body (§5.2.1).

    Coordinates ``[x_b] + OLS_COORDINATES``; returns the assembly and the SARA
    base frame ``S0`` the arm hangs on.
    """
    b = p.bodies
    fl = p.link
    asm = Assembly(["x_b"] + OLS_COORDINATES)
    g = asm.ground_frame("ground")
    S0 = asm.free_frame("S0", (fl.total_length, 0.0), 0.0, "x_b", "y_b", "theta_b")
    asm.add_beam("link", g, S0, length=fl.length, E=fl.E, A=fl.A, I=fl.I,
                 mass_per_length=fl.density * fl.A, proximal_ext=fl.proximal_ext,
                 distal_ext=fl.distal_ext)
    asm.add_body(S0, b["SARA0"].mass, b["SARA0"].r_cg, b["SARA0"].I_cg)
    return asm, S0


@dataclass
class ModelStack:
    """Linearised models of one manipulator at ``N`` configurations: stacked ``M``, ``K``.

    The batched counterpart of :class:`mmlib.structures.LinearModel` (same
    coordinates in every configuration), for sweeps over configurations
    (:func:`ols_batch`).  No frames are kept.

    Attributes
    ----------
    names : list of str
        Coordinate names.
    M, K : ndarray, shape (N, n, n)
        Symmetric mass and stiffness per configuration (``K`` may be a
        read-only broadcast view where it does not depend on the configuration).
    info : dict
        Build options (e.g. ``theta_S_deg`` of shape ``(N, 3)``).
    """

    names: list[str]
    M: np.ndarray
    K: np.ndarray
    info: dict = field(default_factory=dict)

    @property
    def n(self) -> int:
        """Number of coordinates."""
        return len(self.names)

    def __len__(self) -> int:
        return self.M.shape[0]

    #: Indices of the named coordinates (:meth:`LinearModel.index`, which reads only ``names``).
    index = LinearModel.index

    def drop(self, names) -> "ModelStack":
        """The stack with the named coordinates locked (as :meth:`LinearModel.drop`)."""
        drop = set(self.index(list(names)))
        keep = [i for i in range(self.n) if i not in drop]
        return ModelStack([self.names[i] for i in keep], self.M[:, keep][:, :, keep],
                          self.K[:, keep][:, :, keep],
                          dict(self.info, dropped=list(self.info.get("dropped", []))
                               + list(names)))

    def model(self, i: int) -> LinearModel:
        """Configuration ``i`` as a :class:`LinearModel` (no frames)."""
        return LinearModel(list(self.names), self.M[i].copy(), self.K[i].copy(), {},
                           dict(self.info, index=int(i)))


def _rigid_body_mass_batch(mass: float, rx: np.ndarray, ry: np.ndarray,
                           I_cg: float) -> np.ndarray:
    """:func:`mmlib.structures.rigid_body_mass` for a stack of ``r = (rx, ry)``: (N, 3, 3)."""
    A = np.zeros(rx.shape + (3, 3))
    A[:, 0, 0] = A[:, 1, 1] = mass
    A[:, 0, 2] = A[:, 2, 0] = -mass * ry
    A[:, 1, 2] = A[:, 2, 1] = mass * rx
    A[:, 2, 2] = I_cg + mass * (rx * rx + ry * ry)
    return A


def _arm_mass_batch(asm: Assembly, parent: Frame, links, angles: np.ndarray) -> np.ndarray:
    """``asm.M`` plus a serial arm of rigid bodies on ``parent``, for a stack of joint angles.

    :meth:`Assembly.child_frame` (relative joint angles, origin at ``L`` along
    the parent's x axis) and :meth:`Assembly.add_body` (centre of mass at
    ``r_cg`` along the frame's x axis), vectorised over the configurations:
    the frame maps ``T`` (eq. 2.4 small displacements) and the body matrices
    are stacks, ``M += T^T A T`` in one ``matmul``.

    Parameters
    ----------
    asm : Assembly
        For the coordinate rows of the joint angles.
    parent : Frame
        The frame the first joint sits on (angle-independent).
    links : sequence of (offset, joint coordinate, RigidBody)
        From the base outwards: the joint's offset along its parent's x axis
        (m), its coordinate and the body it carries.
    angles : ndarray, shape (N, len(links))
        Nominal relative joint angles (rad).

    Returns
    -------
    ndarray, shape (N, n, n)
        ``asm.M`` with the arm's contributions added body by body, in the order
        of :func:`ols` (not symmetrised).
    """
    N = angles.shape[0]
    T = np.array(np.broadcast_to(parent.T, (N,) + parent.T.shape))
    ang = np.full(N, float(parent.angle))
    M = np.array(np.broadcast_to(asm.M, (N, asm.n, asm.n)))
    for j, (offset, coord, body) in enumerate(links):
        c, s = np.cos(ang), np.sin(ang)
        rx, ry = c * offset, s * offset  # the joint's origin from the parent's (Frame.point)
        child = T.copy()
        child[:, 0] = T[:, 0] - ry[:, None] * T[:, 2]
        child[:, 1] = T[:, 1] + rx[:, None] * T[:, 2]
        child[:, 2] = T[:, 2] + asm.row(coord)
        ang = ang + angles[:, j]
        d0, d1 = np.cos(ang), np.sin(ang)
        A = _rigid_body_mass_batch(body.mass, body.r_cg * d0, body.r_cg * d1, body.I_cg)
        M += np.swapaxes(child, 1, 2) @ A @ child
        T = child
    return M


def ols_batch(theta_S1, theta_S2, theta_S3=0.0, *, sara: Sara = "full",
              params: OLSParameters | None = None, degrees: bool = True) -> ModelStack:
    """:func:`ols` at many configurations at once: stacked ``M``, ``K`` (§5.2.1).

    The angle-independent part -- the cantilevered link (one beam element,
    axially rigid) and the SARA0 body -- is assembled once
    (:func:`_ols_base_assembly`, the code :func:`ols` uses); the SARA1-SARA3
    bodies, the only angle-dependent terms, are added for every configuration
    at once with numpy over the stack.  ``K`` does not depend on the angles.
    The same numbers as :func:`ols` configuration by configuration
    (``tests/test_batched.py``, 1e-10 relative).

    Parameters
    ----------
    theta_S1, theta_S2, theta_S3 : float or array_like
        Nominal SARA joint angles, broadcast to one 1-D stack of ``N``.
    sara : {"full", "locked", "base"}
        As in :func:`ols`.
    params : OLSParameters, optional
    degrees : bool

    Returns
    -------
    ModelStack
        Coordinates as :func:`ols` (``OLS_COORDINATES``, fewer when SARA is
        locked or reduced to its base); ``info["theta_S"]`` the angles as given
        (shape ``(N, 3)``, in degrees if ``info["degrees"]``) and
        ``info["theta_S_deg"]`` in degrees.

    References
    ----------
    Van Vliet (1997), §5.2.1, Figure 5.7.
    """
    p = params or OLSParameters()
    _check_sara(sara)
    conv = np.pi / 180.0 if degrees else 1.0
    a = np.broadcast_arrays(*(np.atleast_1d(np.asarray(x, float)) for x in
                              (theta_S1, theta_S2, theta_S3)))
    given = np.stack([x.ravel() for x in a], axis=1)
    angles = given * conv
    if not np.all(np.isfinite(angles)):
        raise ValueError("the SARA joint angles must be finite")
    N = angles.shape[0]
    b = p.bodies
    asm, S0 = _ols_base_assembly(p)
    if sara in ("full", "locked"):
        links = [(b["SARA0"].L, "theta_S1", b["SARA1"]), (b["SARA1"].L, "theta_S2", b["SARA2"]),
                 (b["SARA2"].L, "theta_S3", b["SARA3"])]
        M = _arm_mass_batch(asm, S0, links, angles)
    else:
        M = np.broadcast_to(asm.M, (N, asm.n, asm.n))
    M = 0.5 * (M + np.swapaxes(M, 1, 2))  # as Assembly.model
    K = 0.5 * (asm.K + asm.K.T)
    keep = [i for i, nm in enumerate(asm.names) if nm != "x_b"
            and (sara == "full" or nm not in SARA_JOINTS)]
    K = np.broadcast_to(K[np.ix_(keep, keep)], (N, len(keep), len(keep)))
    return ModelStack([asm.names[i] for i in keep], np.ascontiguousarray(M[:, keep][:, :, keep]),
                      K, dict(theta_S=given, degrees=degrees, theta_S_deg=np.degrees(angles),
                              sara=sara))
