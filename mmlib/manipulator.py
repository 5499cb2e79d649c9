"""Your own macro-micro manipulator: a declarative TOML description and its models.

A description file (read with the standard library's :mod:`tomllib`) says what
the thesis's models are made of (§2.3, §5.1.1, §5.2.1): a planar *macro*
chain of joints and flexible links cantilevered at the ground, the
micro-manipulator's *base* body at the tip of the last link, and the
micro-manipulator's rigid links and joints.  :func:`load` reads and validates
it and returns a :class:`Description` whose :meth:`Description.model` builds
the same :class:`mmlib.structures.LinearModel` objects that
:mod:`mmlib.models` builds (``M q'' + K q = tau``, eq. 2.4 / 3.1), so every
other module of ``mmlib`` (modes, gains, maps, κ) applies unchanged.

File layout (every key carries its unit; see ``manipulators/*.toml`` for the
thesis's manipulators and the README for a two-link arm)::

    [manipulator]      name, description, reference_link
    [[macro.chain]]    type = "harmonic_drive" | "spring" | "link", in order from the ground
    [[macro.body]]     rigid bodies / couplers fixed in a named frame
    [micro.base]       the micro-manipulator base body and its frame name
    [[micro.joint]]    micro links: joint angle, range, mass, r_cg, I_cg, length
    [[gauge]]          optional strain gauges (fields of the records' sidecars)
    [design]           gain methods and their options (Chapter 3), maps' q_r

Coordinates are named from the elements (Table 2.3's convention): a
harmonic-drive joint ``J`` has ``theta_Jr`` (rotor) and ``theta_Jo`` (output)
absolute angles, and, when it sits at the end of a link, its input frame
``Ji`` has ``x_J, y_J, theta_Ji``; a spring joint ``J`` has the relative angle
``theta_J`` (and the same input coordinates); the micro base ``B`` has
``x_B, y_B, theta_B`` (only ``y_B, theta_B`` behind an axially rigid link,
``y_B`` then transverse to the link, §5.1.1); micro joint ``S`` has the
relative angle ``theta_S``.  Frames: ``ground``, ``Ji`` / ``Jr`` / ``Jo`` of a
harmonic drive, ``Ji`` / ``Jo`` of a spring joint, ``B`` and each micro joint
``S``; bodies name one of them in ``frame``.

Validation raises :class:`DescriptionError` naming the file, the table and the
key (missing, unknown, wrong type, non-positive, a link whose parts do not add
up to its length, a joint angle outside its range, a body in an unknown frame,
a macro-manipulator without stiffness in some direction).

References
----------
Van Vliet (1997), §2.3 (eq. 2.1-2.4, Tables 2.2-2.4), §3.3.2 (eq. 3.8-3.11),
§5.1.1 (Table 5.1), §5.2.1.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from . import gainmethods
from .gainmethods import DESIGN_METHODS
from .structures import Assembly, Frame, LinearModel

__all__ = [
    "DescriptionError",
    "HarmonicDrive",
    "SpringJoint",
    "Link",
    "Body",
    "MicroBase",
    "MicroJoint",
    "Gauge",
    "Design",
    "Description",
    "load",
    "loads",
    "MANIPULATORS_DIR",
    "thesis_file",
]

#: Folder of the thesis's manipulators written as description files (package data,
#: so that ``mmlib.manipulator.thesis_file("ols")`` works from any installation).
MANIPULATORS_DIR = Path(__file__).resolve().parent / "manipulators"


def thesis_file(name: str) -> Path:
    """Path of a thesis manipulator's description: ``laura_sara``, ``ols``, ``vs1`` ... ``vs4``."""
    p = MANIPULATORS_DIR / f"{name}.toml"
    if not p.is_file():
        have = ", ".join(sorted(q.stem for q in MANIPULATORS_DIR.glob("*.toml")))
        raise FileNotFoundError(f"no description {name!r} in {MANIPULATORS_DIR}; have {have}")
    return p


class DescriptionError(ValueError):
    """A description file that cannot be built; the message names file, table and key."""


# --------------------------------------------------------------------------
# key reading with messages that name file, table and key
# --------------------------------------------------------------------------
class _Table:
    def __init__(self, file: str, where: str, data: Any):
        self.file, self.where = file, where
        if not isinstance(data, Mapping):
            self.fail(None, f"must be a table, got {type(data).__name__}")
        self.data = dict(data)
        self.used: set[str] = set()

    def fail(self, key: str | None, msg: str):
        k = f" key '{key}'" if key else ""
        raise DescriptionError(f"{self.file}: [{self.where}]{k}: {msg}")

    def has(self, key: str) -> bool:
        return key in self.data

    def get(self, key: str, default: Any = ..., kind: str = "float", *, positive: bool = False,
            nonneg: bool = False, choices: tuple | None = None):
        self.used.add(key)
        if key not in self.data:
            if default is ...:
                self.fail(key, "missing")
            return default
        v = self.data[key]
        if kind == "float":
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                self.fail(key, f"must be a number, got {v!r}")
            v = float(v)
            if not math.isfinite(v):
                self.fail(key, f"must be finite, got {v!r}")
            if positive and v <= 0:
                self.fail(key, f"must be positive, got {v!r}")
            if nonneg and v < 0:
                self.fail(key, f"must be non-negative, got {v!r}")
        elif kind == "str":
            if not isinstance(v, str) or not v:
                self.fail(key, f"must be a non-empty string, got {v!r}")
            if choices is not None and v not in choices:
                self.fail(key, f"must be one of {', '.join(map(repr, choices))}, got {v!r}")
        elif kind == "bool":
            if not isinstance(v, bool):
                self.fail(key, f"must be true or false, got {v!r}")
        elif kind == "range":
            if (not isinstance(v, list) or len(v) != 2
                    or any(isinstance(x, bool) or not isinstance(x, (int, float)) for x in v)):
                self.fail(key, f"must be [low, high] in degrees, got {v!r}")
            v = (float(v[0]), float(v[1]))
            if not all(map(math.isfinite, v)) or v[0] > v[1]:
                self.fail(key, f"must be finite with low <= high, got {list(v)!r}")
        elif kind == "strlist":
            if not isinstance(v, list) or not all(isinstance(x, str) for x in v):
                self.fail(key, f"must be a list of strings, got {v!r}")
            v = list(v)
        elif kind == "table":
            v = _Table(self.file, self._sub(key), v)
        elif kind == "tables":
            if not isinstance(v, list):
                self.fail(key, "must be an array of tables ([[...]])")
            v = [_Table(self.file, f"{self._sub(key)} #{i + 1}", x) for i, x in enumerate(v)]
        return v

    def _sub(self, key: str) -> str:
        return key if self.where == "top level" else f"{self.where}.{key}"

    def finish(self) -> None:
        extra = sorted(set(self.data) - self.used)
        if extra:
            self.fail(extra[0], f"unknown key (allowed here: {', '.join(sorted(self.used))})")


def _name(t: _Table, *, identifier: bool = True) -> str:
    n = t.get("name", kind="str")
    if identifier and not n.replace("_", "").isalnum():
        t.fail("name", f"must be letters, digits and '_' only, got {n!r}")
    t.where = f"{t.where} '{n}'"
    return n


# --------------------------------------------------------------------------
# elements
# --------------------------------------------------------------------------
@dataclass(frozen=True)
class HarmonicDrive:
    """A harmonic-drive joint with a proportional servo (eq. 2.1-2.3, §2.3.1).

    Attributes
    ----------
    name : str
    gear_ratio : float
        ``N``.
    k_g_Nm_per_rad : float
        Gearbox stiffness between rotor and output.
    P_Nm_per_rad : float
        Proportional gain between input and rotor (eq. 2.3), in series with
        ``k_g``; a locked-rotor servo.
    I_input_kgm2, I_rotor_kgm2, I_output_kgm2 : float
        Inertias of eq. 2.2 (Table 2.4 ``I_cg``).
    angle_deg : float
        Nominal joint angle, output relative to input.
    """

    name: str
    gear_ratio: float
    k_g_Nm_per_rad: float
    P_Nm_per_rad: float
    I_input_kgm2: float
    I_rotor_kgm2: float
    I_output_kgm2: float
    angle_deg: float = 0.0


@dataclass(frozen=True)
class SpringJoint:
    """A revolute joint held by a plain torsional spring ``k`` (a servo's P, or a compliant joint).

    Attributes
    ----------
    name : str
    k_Nm_per_rad : float
    angle_deg : float
        Nominal joint angle.
    """

    name: str
    k_Nm_per_rad: float
    angle_deg: float = 0.0


@dataclass(frozen=True)
class Link:
    """A flexible link: one Euler-Bernoulli element with rigid extensions (§2.3.1, Table 2.2).

    Attributes
    ----------
    name : str
    length_m : float
        Frame to frame (joint axis to joint axis, or to the micro base frame).
    flexible_length_m : float
        Length of the beam element.
    proximal_rigid_m : float
        Rigid massless extension before the beam; the rest of ``length_m`` is
        the distal extension.
    EA_N, EI_Nm2 : float
        Axial and in-plane bending stiffness.
    mass_per_length_kg_m : float
        ``rho A`` (zero: a massless link, §5.1.1).
    axial_inertia : bool
        Consistent axial mass (§2.3.1).
    axially_rigid : bool
        Drop the axial coordinate of the distal frame (§5.1.1).
    E_Pa, A_m2, I_m4 : float
        The factors used to build the element (``E`` 1 when ``EA_N`` and
        ``EI_Nm2`` are given directly); kept so that a file with ``E_Pa`` and
        a section builds the floating-point-identical matrix of
        :mod:`mmlib.models`.
    width_m, thickness_m, density_kg_m3, distal_rigid_given_m : float or None
        The section, density and distal extension as the file writes them
        (None where it does not).  The model does not use them (it builds
        from the attributes above); :mod:`mmlib.models` builds its
        ``FlexibleLink`` from them, bit for bit (``distal_rigid_m``, the rest
        of ``length_m``, can differ from the written value in the last digit).
    """

    name: str
    length_m: float
    flexible_length_m: float
    proximal_rigid_m: float
    E_Pa: float
    A_m2: float
    I_m4: float
    mass_per_length_kg_m: float
    axial_inertia: bool = True
    axially_rigid: bool = False
    width_m: float | None = None
    thickness_m: float | None = None
    density_kg_m3: float | None = None
    distal_rigid_given_m: float | None = None

    @property
    def EA_N(self) -> float:
        return self.E_Pa * self.A_m2

    @property
    def EI_Nm2(self) -> float:
        return self.E_Pa * self.I_m4

    @property
    def distal_rigid_m(self) -> float:
        return self.length_m - self.flexible_length_m - self.proximal_rigid_m

    @property
    def mass_kg(self) -> float:
        return self.mass_per_length_kg_m * self.flexible_length_m


@dataclass(frozen=True)
class Body:
    """A rigid body or coupler fixed in a named frame (Table 2.4).

    Attributes
    ----------
    name, frame : str
    mass_kg, r_cg_m, I_cg_kgm2 : float
        Mass, centre of mass along the frame's x axis, inertia about it.
    r_cg_lateral_m : float
        Centre of mass along the frame's y axis.
    """

    name: str
    frame: str
    mass_kg: float
    r_cg_m: float = 0.0
    I_cg_kgm2: float = 0.0
    r_cg_lateral_m: float = 0.0


@dataclass(frozen=True)
class MicroBase:
    """The micro-manipulator base (SARA0, the VS round base): its frame and body.

    Attributes
    ----------
    name : str
        Frame name ``B``; coordinates ``x_B, y_B, theta_B``.
    mass_kg, r_cg_m, I_cg_kgm2 : float
    joint_offset_m : float
        Base frame origin to the first micro joint along the base x axis
        (Table 2.4 ``L`` of SARA0; ``R_b`` for a VS joint on the rim).
    """

    name: str
    mass_kg: float
    r_cg_m: float
    I_cg_kgm2: float
    joint_offset_m: float = 0.0


@dataclass(frozen=True)
class MicroJoint:
    """A micro-manipulator joint and the rigid link it drives (Table 2.4, Table 5.1).

    Attributes
    ----------
    name : str
        Coordinate ``theta_<name>`` (relative joint angle).
    length_m : float
        Joint axis to the next joint axis (zero for the last link).
    mass_kg, r_cg_m, I_cg_kgm2 : float
        The link's mass, centre of mass from the joint along the link, inertia.
    angle_deg : float
        Nominal joint angle (used where the grid does not vary it).
    range_deg : tuple of float
        Joint range; ``advise`` grids joints with a range of non-zero width.
    """

    name: str
    length_m: float
    mass_kg: float
    r_cg_m: float
    I_cg_kgm2: float
    angle_deg: float = 0.0
    range_deg: tuple = (-180.0, 180.0)

    @property
    def coordinate(self) -> str:
        return f"theta_{self.name}"


@dataclass(frozen=True)
class Gauge:
    """A strain gauge on a link (fields of the records' sidecars, ``gauge_positions``)."""

    name: str
    link: str
    position_m: float
    face: str = "+y"
    half_thickness_m: float | None = None


@dataclass(frozen=True)
class Design:
    """Gain and map options (Chapter 3, §4.1; defaults the Chapter 5 simulations).

    The methods, the options and their defaults are the registry's
    (:mod:`mmlib.gainmethods`).

    Attributes
    ----------
    methods : tuple of str
        ``"im"`` and/or ``"pped"``.
    im_matrices : {"diagonal", "full"}
        Diagonal two-joint IM (eq. 3.33-3.39: the first two micro joints tuned
        to the first two locked frequencies, the others locked) or full IM
        (eq. 3.32, all joints tuned to the first).
    im_zeta : float
        Damping ratio (0.5, §5.1.2).
    im_reduction : float
        Fraction the locked frequencies are reduced by before tuning (0 for
        simulations, 0.07 for the LAURA-SARA experiments, §3.4.2).
    pped_variant : {"both", "A", "B"}
        ``"both"`` base translations (§3.3.4 last paragraph) for a base with
        ``x`` and ``y``; ``"A"`` / ``"B"`` behind an axially rigid link.
    pped_matrices : {"full", "diagonal"}
    map_joints : tuple of str or None
        ``q_r`` of the maps (micro joint names); the others are locked for
        the maps.  Default all micro joints.
    """

    methods: tuple = ("pped", "im")
    im_matrices: str = gainmethods.get("im").option("matrices").default
    im_zeta: float = gainmethods.get("im").option("zeta").default
    im_reduction: float = gainmethods.get("im").option("reduction").default
    pped_variant: str = gainmethods.get("pped").option("variant").default
    pped_matrices: str = gainmethods.get("pped").option("matrices").default
    map_joints: tuple | None = None


# --------------------------------------------------------------------------
# the description
# --------------------------------------------------------------------------
@dataclass(frozen=True)
class Description:
    """A macro-micro manipulator read from a description file.

    Attributes
    ----------
    name, description : str
    file : str
        The file it was read from (for messages).
    chain : tuple
        :class:`HarmonicDrive`, :class:`SpringJoint` and :class:`Link` from the ground.
    bodies : tuple of Body
    base : MicroBase
    joints : tuple of MicroJoint
    gauges : tuple of Gauge
    design : Design
    reference_link : str or None
        The global X axis lies along this link at the nominal configuration
        (LAURA-SARA: ``link2``, §2.3.3); default the ground frame is global.
    """

    name: str
    description: str
    file: str
    chain: tuple
    bodies: tuple
    base: MicroBase
    joints: tuple
    gauges: tuple = ()
    design: Design = field(default_factory=Design)
    reference_link: str | None = None

    # -- names ----------------------------------------------------------------
    @property
    def links(self) -> list[Link]:
        return [e for e in self.chain if isinstance(e, Link)]

    @property
    def axially_rigid(self) -> bool:
        """The last link is axially rigid: the base has no axial coordinate (§5.1.1)."""
        return self.links[-1].axially_rigid

    @property
    def base_coordinates(self) -> list[str]:
        """``q_b``: the micro base frame's coordinates."""
        b = self.base.name
        return ([] if self.axially_rigid else [f"x_{b}"]) + [f"y_{b}", f"theta_{b}"]

    @property
    def micro_coordinates(self) -> list[str]:
        """``q_r``: the micro joints' relative angles, in order."""
        return [j.coordinate for j in self.joints]

    @property
    def map_coordinates(self) -> list[str]:
        """``q_r`` of the prediction maps (:attr:`Design.map_joints`)."""
        if self.design.map_joints is None:
            return self.micro_coordinates
        return [f"theta_{n}" for n in self.design.map_joints]

    @property
    def macro_mass_kg(self) -> float:
        """Links plus bodies fixed in macro frames (the base body excluded)."""
        micro_frames = {self.base.name} | {j.name for j in self.joints}
        return (sum(lk.mass_kg for lk in self.links)
                + sum(b.mass_kg for b in self.bodies if b.frame not in micro_frames))

    @property
    def micro_mass_kg(self) -> float:
        """The micro-manipulator's links (``m_r`` of eq. 3.8-3.10)."""
        return float(sum(j.mass_kg for j in self.joints))

    @property
    def grid_joints(self) -> list[MicroJoint]:
        """Micro joints whose range has non-zero width (the ``advise`` grid)."""
        return [j for j in self.joints if j.range_deg[1] > j.range_deg[0]]

    def coordinates(self) -> list[str]:
        """All coordinates in assembly order (macro chain, base, micro joints)."""
        names: list[str] = []
        prev_link = False
        for e in self.chain:
            if isinstance(e, Link):
                prev_link = True
                continue
            if prev_link:
                names += [f"x_{e.name}", f"y_{e.name}", f"theta_{e.name}i"]
            if isinstance(e, HarmonicDrive):
                names += [f"theta_{e.name}r", f"theta_{e.name}o"]
            else:
                names.append(f"theta_{e.name}")
            prev_link = False
        return names + self.base_coordinates + self.micro_coordinates

    # -- configurations -------------------------------------------------------
    def micro_angles(self, micro_deg: Mapping[str, float] | None = None) -> list[float]:
        """Nominal micro joint angles (deg), ``micro_deg`` overriding the file's by joint name.

        Raises
        ------
        DescriptionError
            For an unknown joint name or an angle outside the joint's range.
        """
        micro_deg = dict(micro_deg or {})
        names = [j.name for j in self.joints]
        for k in micro_deg:
            if k not in names:
                raise DescriptionError(f"{self.file}: no micro joint {k!r}; have {names}")
        out = []
        for j in self.joints:
            a = float(micro_deg.get(j.name, j.angle_deg))
            lo, hi = j.range_deg
            if not (lo - 1e-9 <= a <= hi + 1e-9):
                raise DescriptionError(f"{self.file}: [micro.joint '{j.name}'] key 'angle_deg': "
                                       f"{a:g} deg is outside range_deg [{lo:g}, {hi:g}]")
            out.append(a)
        return out

    def with_macro(self, **angles_deg: float) -> "Description":
        """Copy with macro joint angles changed, e.g. ``desc.with_macro(L2=45.0)``."""
        chain = list(self.chain)
        names = [e.name for e in chain if not isinstance(e, Link)]
        for k, v in angles_deg.items():
            if k not in names:
                raise DescriptionError(f"{self.file}: no macro joint {k!r}; have {names}")
            i = [e.name for e in chain].index(k)
            chain[i] = replace(chain[i], angle_deg=float(v))
        return replace(self, chain=tuple(chain))

    # -- building -------------------------------------------------------------
    def model(self, micro_deg: Mapping[str, float] | None = None, *, micro: str = "full"
              ) -> LinearModel:
        """The linearised model (eq. 2.4) at the nominal configuration.

        Parameters
        ----------
        micro_deg : mapping, optional
            Micro joint angles (deg) by joint name; default the file's ``angle_deg``.
        micro : {"full", "locked", "base"}
            As ``sara`` of :func:`mmlib.models.laura_sara`: joints free (no
            stiffness, eq. 3.2), locked (coordinates dropped, §2.4.3), or
            the micro links removed (only the base body, the P-PED base
            model of §3.3.4).

        Returns
        -------
        LinearModel
            Coordinates :meth:`coordinates` (minus dropped ones).
        """
        if micro not in ("full", "locked", "base"):
            raise ValueError(f"micro must be 'full', 'locked' or 'base', got {micro!r}")
        angles = np.radians(self.micro_angles(micro_deg))
        asm = Assembly(self.coordinates())
        # absolute link directions with the ground at 0, then rotate so that the
        # reference link lies along global X (§2.3.3)
        a, link_angle = 0.0, {}
        for e in self.chain:
            if isinstance(e, Link):
                link_angle[e.name] = a
            else:
                a += math.radians(e.angle_deg)
        ground_angle = -link_angle[self.reference_link] if self.reference_link else 0.0

        frame = asm.ground_frame("ground", angle=ground_angle)
        pending: Link | None = None  # a link waiting for its distal frame
        prox: Frame | None = None
        for e in self.chain:
            if isinstance(e, Link):
                pending, prox = e, frame
                continue
            if pending is not None:
                inp = self._link_end(asm, pending, prox, f"{e.name}i", f"x_{e.name}",
                                     f"y_{e.name}", f"theta_{e.name}i")
                pending = None
            else:
                inp = frame
            rel = math.radians(e.angle_deg)
            if isinstance(e, HarmonicDrive):
                r = asm.child_frame(f"{e.name}r", inp, theta_abs=f"theta_{e.name}r")
                o = asm.child_frame(f"{e.name}o", inp, rel_angle=rel, theta_abs=f"theta_{e.name}o")
                asm.add_harmonic_drive(inp.T[2], r.T[2], o.T[2], I_i=e.I_input_kgm2,
                                       I_r=e.I_rotor_kgm2, I_o=e.I_output_kgm2, N=e.gear_ratio,
                                       k_g=e.k_g_Nm_per_rad, P=e.P_Nm_per_rad)
            else:
                o = asm.child_frame(f"{e.name}o", inp, rel_angle=rel, theta_rel=f"theta_{e.name}")
                row = asm.row(f"theta_{e.name}")[None, :]
                asm.add_stiffness(row, np.array([[e.k_Nm_per_rad]]))
            frame = o
        b = self.base
        coords = ((None, f"y_{b.name}", f"theta_{b.name}") if self.axially_rigid
                  else (f"x_{b.name}", f"y_{b.name}", f"theta_{b.name}"))
        base = self._link_end(asm, pending, prox, b.name, *coords)
        asm.add_body(base, b.mass_kg, b.r_cg_m, b.I_cg_kgm2)
        parent, offset = base, b.joint_offset_m
        for j, th in zip(self.joints, angles):
            fr = asm.child_frame(j.name, parent, (offset, 0.0), rel_angle=float(th),
                                 theta_rel=j.coordinate)
            if micro != "base":
                asm.add_body(fr, j.mass_kg, j.r_cg_m, j.I_cg_kgm2)
            parent, offset = fr, j.length_m
        micro_frames = {j.name for j in self.joints}
        for body in self.bodies:
            if micro == "base" and body.frame in micro_frames:
                continue  # the base model carries no micro links (§3.3.4)
            asm.add_body(asm.frames[body.frame], body.mass_kg, body.r_cg_m, body.I_cg_kgm2,
                         r_cg_lateral=body.r_cg_lateral_m)
        model = asm.model(manipulator=self.name, micro=micro,
                          micro_deg=tuple(np.degrees(angles)))
        if micro != "full":
            model = model.drop(self.micro_coordinates)
        return model

    @staticmethod
    def _link_end(asm: Assembly, link: Link, prox: Frame, name: str, x, y, theta) -> Frame:
        """Distal frame of ``link`` (free coordinates) and the beam from ``prox`` to it."""
        d = prox.direction()
        origin = prox.origin + link.length_m * d
        if x is None:  # axially rigid: y is transverse to the link (§5.1.1)
            T = np.vstack([-d[1] * asm.row(y), d[0] * asm.row(y), asm.row(theta)])
            fr = Frame(name, np.asarray(origin, float), float(prox.angle), T)
            asm.frames[name] = fr
        else:
            fr = asm.free_frame(name, origin, prox.angle, x, y, theta)
        asm.add_beam(link.name, prox, fr, length=link.flexible_length_m, E=link.E_Pa,
                     A=link.A_m2, I=link.I_m4, mass_per_length=link.mass_per_length_kg_m,
                     proximal_ext=link.proximal_rigid_m, distal_ext=link.distal_rigid_m,
                     axial_inertia=link.axial_inertia)
        return fr

    def frame_names(self) -> list[str]:
        """Names of the frames bodies may be fixed in."""
        out = ["ground"]
        for e in self.chain:
            if isinstance(e, HarmonicDrive):
                out += [f"{e.name}i", f"{e.name}r", f"{e.name}o"]
            elif isinstance(e, SpringJoint):
                out += [f"{e.name}i", f"{e.name}o"]
        return out + [self.base.name] + [j.name for j in self.joints]


# --------------------------------------------------------------------------
# parsing
# --------------------------------------------------------------------------
def _link(t: _Table, name: str) -> Link:
    L = t.get("length_m", positive=True)
    flex = t.get("flexible_length_m", L, positive=True)
    prox = t.get("proximal_rigid_m", 0.0, nonneg=True)
    dist = w = h = rho = None
    if t.has("distal_rigid_m"):
        dist = t.get("distal_rigid_m", nonneg=True)
        if abs(prox + flex + dist - L) > 1e-9 * max(1.0, L):
            t.fail("distal_rigid_m", f"the link does not close: proximal_rigid_m + "
                   f"flexible_length_m + distal_rigid_m = {prox + flex + dist:.6g} m but "
                   f"length_m = {L:.6g} m")
    elif prox + flex > L * (1 + 1e-12):
        t.fail("flexible_length_m", f"the link does not close: proximal_rigid_m + "
               f"flexible_length_m = {prox + flex:.6g} m exceeds length_m = {L:.6g} m")
    sec = t.has("width_m") or t.has("thickness_m") or t.has("E_Pa")
    if sec:
        E = t.get("E_Pa", positive=True)
        w = t.get("width_m", positive=True)
        h = t.get("thickness_m", positive=True)
        A, I = w * h, w * h**3 / 12.0
        for k in ("EA_N", "EI_Nm2"):
            if t.has(k):
                t.fail(k, "give either E_Pa, width_m, thickness_m or EA_N, EI_Nm2, not both")
    else:
        E = 1.0
        I = t.get("EI_Nm2", positive=True)
        A = t.get("EA_N", positive=True)
    if t.has("density_kg_m3"):
        if not sec:
            t.fail("density_kg_m3", "needs the section (width_m, thickness_m); give "
                   "mass_per_length_kg_m instead")
        if t.has("mass_per_length_kg_m"):
            t.fail("mass_per_length_kg_m", "give density_kg_m3 or mass_per_length_kg_m, not both")
        rho = t.get("density_kg_m3", nonneg=True)
        mpl = rho * A
    else:
        mpl = t.get("mass_per_length_kg_m", nonneg=True)
    return Link(name, L, flex, prox, E, A, I, mpl,
                axial_inertia=t.get("axial_inertia", True, "bool"),
                axially_rigid=t.get("axially_rigid", False, "bool"),
                width_m=w, thickness_m=h, density_kg_m3=rho, distal_rigid_given_m=dist)


def _parse(data: Mapping, file: str) -> Description:
    top = _Table(file, "top level", data)
    man = top.get("manipulator", kind="table")
    name = man.get("name", kind="str")
    descr = man.get("description", "", kind="str") if man.has("description") else ""
    ref = man.get("reference_link", None, kind="str")
    man.finish()

    macro = top.get("macro", kind="table")
    chain_t = macro.get("chain", kind="tables")
    bodies_t = macro.get("body", [], kind="tables")
    macro.finish()
    if not chain_t:
        macro.fail("chain", "needs at least one link")
    chain, seen = [], set()
    for i, t in enumerate(chain_t):
        kind = t.get("type", kind="str", choices=("harmonic_drive", "spring", "link"))
        nm = _name(t)
        if nm in seen:
            t.fail("name", f"{nm!r} used twice")
        seen.add(nm)
        if kind == "link":
            if chain and isinstance(chain[-1], Link):
                t.fail("type", "two links in a row: put a joint between them")
            chain.append(_link(t, nm))
        elif kind == "harmonic_drive":
            if t.has("P_Nm_per_rad") and t.get("P_Nm_per_rad") == 0:
                t.fail("P_Nm_per_rad", "singular stiffness: with P = 0 nothing holds the rotor "
                       "to the input (eq. 2.3), so the joint turns freely; give the servo's "
                       "proportional gain")
            chain.append(HarmonicDrive(
                nm, t.get("gear_ratio", positive=True), t.get("k_g_Nm_per_rad", positive=True),
                t.get("P_Nm_per_rad", nonneg=True), t.get("I_input_kgm2", 0.0, nonneg=True),
                t.get("I_rotor_kgm2", nonneg=True), t.get("I_output_kgm2", nonneg=True),
                t.get("angle_deg", 0.0)))
        else:
            chain.append(SpringJoint(nm, t.get("k_Nm_per_rad", positive=True),
                                     t.get("angle_deg", 0.0)))
        t.finish()
    if not isinstance(chain[-1], Link):
        chain_t[-1].fail("type", "the chain must end with a link carrying the micro base")
    links = [e.name for e in chain if isinstance(e, Link)]
    if any(lk.axially_rigid for lk in chain[:-1] if isinstance(lk, Link)):
        macro.fail("chain", "only the last link may be axially_rigid")
    if ref is not None and ref not in links:
        man.fail("reference_link", f"{ref!r} is not a link; have {links}")

    micro = top.get("micro", kind="table")
    bt = micro.get("base", kind="table")
    base = MicroBase(_name(bt), bt.get("mass_kg", nonneg=True), bt.get("r_cg_m", 0.0),
                     bt.get("I_cg_kgm2", nonneg=True), bt.get("joint_offset_m", 0.0, nonneg=True))
    bt.finish()
    joints_t = micro.get("joint", kind="tables")
    micro.finish()
    if not joints_t:
        micro.fail("joint", "needs at least one micro joint")
    joints = []
    for t in joints_t:
        nm = _name(t)
        if nm in seen or nm == base.name:
            t.fail("name", f"{nm!r} used twice")
        seen.add(nm)
        j = MicroJoint(nm, t.get("length_m", 0.0, nonneg=True), t.get("mass_kg", positive=True),
                       t.get("r_cg_m"), t.get("I_cg_kgm2", nonneg=True), t.get("angle_deg", 0.0),
                       t.get("range_deg", (-180.0, 180.0), "range"))
        lo, hi = j.range_deg
        if not (lo <= j.angle_deg <= hi):
            t.fail("angle_deg", f"{j.angle_deg:g} deg is outside range_deg [{lo:g}, {hi:g}]")
        joints.append(j)
        t.finish()

    desc = Description(name, descr, file, tuple(chain), (), base, tuple(joints),
                       reference_link=ref)
    frames = desc.frame_names()
    bodies = []
    for t in bodies_t:
        nm = _name(t, identifier=False)
        fr = t.get("frame", kind="str")
        if fr not in frames or fr == "ground":
            t.fail("frame", f"{fr!r} is not a frame of a moving body; have {frames[1:]}")
        bodies.append(Body(nm, fr, t.get("mass_kg", nonneg=True), t.get("r_cg_m", 0.0),
                           t.get("I_cg_kgm2", 0.0, nonneg=True), t.get("r_cg_lateral_m", 0.0)))
        t.finish()

    gauges = []
    for t in top.get("gauge", [], kind="tables"):
        nm = _name(t)
        lk = t.get("link", kind="str")
        if lk not in links:
            t.fail("link", f"{lk!r} is not a link; have {links}")
        pos = t.get("position_m", nonneg=True)
        flex = next(e for e in chain if e.name == lk).flexible_length_m
        if pos > flex:
            t.fail("position_m", f"{pos:g} m is beyond the flexible length {flex:g} m "
                   "(measured from the proximal end of the flexible length)")
        gauges.append(Gauge(nm, lk, pos, t.get("face", "+y", "str", choices=("+y", "-y")),
                            t.get("half_thickness_m", None, positive=True)))
        t.finish()

    design = Design()
    if top.has("design"):
        dt = top.get("design", kind="table")
        methods = tuple(dt.get("methods", list(design.methods), "strlist"))
        for m in methods:
            if m not in DESIGN_METHODS:
                dt.fail("methods", f"unknown method {m!r}; use "
                        + " and/or ".join(map(repr, DESIGN_METHODS)))
        kw: dict[str, Any] = dict(methods=methods)
        im, pped = gainmethods.get("im"), gainmethods.get("pped")
        if dt.has("im"):
            it = dt.get("im", kind="table")
            o = im.option("matrices")
            kw.update(im_matrices=it.get("matrices", o.default, "str", choices=o.choices),
                      im_zeta=it.get("zeta", im.option("zeta").default, positive=True),
                      im_reduction=it.get("reduction", im.option("reduction").default,
                                          nonneg=True))
            if kw["im_reduction"] >= 1:
                it.fail("reduction", f"must be a fraction in [0, 1), got {kw['im_reduction']!r}")
            it.finish()
        if dt.has("pped"):
            pt = dt.get("pped", kind="table")
            ov, om = pped.option("variant"), pped.option("matrices")
            kw.update(pped_variant=pt.get("variant", ov.default, "str", choices=ov.choices),
                      pped_matrices=pt.get("matrices", om.default, "str", choices=om.choices))
            pt.finish()
        if dt.has("maps"):
            mt = dt.get("maps", kind="table")
            mj = mt.get("joints", kind="strlist")
            for n in mj:
                if n not in [j.name for j in joints]:
                    mt.fail("joints", f"{n!r} is not a micro joint")
            kw["map_joints"] = tuple(mj)
            mt.finish()
        dt.finish()
        design = Design(**kw)
    if design.im_matrices == "diagonal" and "im" in design.methods and len(joints) < 2:
        design = replace(design, im_matrices="full")  # one joint: eq. 5.3 is full IM
    axial = chain[-1].axially_rigid
    if "pped" in design.methods:
        if axial and design.pped_variant == "both":
            design = replace(design, pped_variant="A")
        elif not axial and design.pped_variant != "both":
            raise DescriptionError(f"{file}: [design.pped] key 'variant': 'A' and 'B' need an "
                                   "axially rigid last link (§5.1.2); use 'both'")
    top.finish()
    desc = replace(desc, bodies=tuple(bodies), gauges=tuple(gauges), design=design)
    _check_stiffness(desc)
    return desc


def _check_stiffness(desc: Description) -> None:
    """Refuse a macro-manipulator that is a mechanism (K singular with the micro locked)."""
    m = desc.model(micro="locked")
    w, v = np.linalg.eigh(m.K)
    scale = max(np.abs(m.K).max(), 1e-300)
    if w[0] <= 1e-12 * scale:
        top = [m.names[k] for k in np.argsort(-np.abs(v[:, 0]))[:3]]
        raise DescriptionError(
            f"{desc.file}: [macro.chain]: singular stiffness: with the micro joints locked, a "
            f"motion of {', '.join(top)} (largest parts) stores no strain energy")
    wm = np.linalg.eigvalsh(m.M)
    if wm[0] <= 1e-12 * max(np.abs(m.M).max(), 1e-300):
        raise DescriptionError(
            f"{desc.file}: [macro]: singular mass matrix: some coordinate carries no inertia "
            f"(give the joint rotor/output inertia or a body in its frame)")


def loads(text: str, file: str = "<string>") -> Description:
    """Parse a description from TOML text (``file`` names it in messages)."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise DescriptionError(f"{file}: not valid TOML: {exc}") from None
    return _parse(data, file)


def load(path) -> Description:
    """Read and validate a description file.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    Description
        Build models with :meth:`Description.model`.

    Raises
    ------
    DescriptionError
        Naming the file, the table and the key.
    OSError
        If the file cannot be read.
    """
    p = Path(path)
    return loads(p.read_text(encoding="utf-8"), str(p.name if p.parent == Path() else p))
