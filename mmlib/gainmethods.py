"""One registry of the gain methods: their names, what each drives, its options with defaults,
and the function that designs its gains.

The thesis designs micro-manipulator joint gains two ways (Chapter 3): P-PED, the
Appendix B optimum applied along the principal directions of the macro-manipulator's
stiffness at the micro base (§3.3), and Impedance Matching, the joints tuned to the
locked structural frequencies (§3.4).  Behind an axially rigid link (the VS and OLS
manipulators of Chapter 5) P-PED has two variants, P-PED_A and P-PED_B (§3.3.4,
§5.1.2).  Every name a table, a recipe, a description file's ``[design]`` or the
command line uses for a method is a key of :data:`METHODS`:

==========  ==================  ==================  ==========================================
name        label               design              where it applies
==========  ==================  ==================  ==========================================
``pped``    P-PED               :func:`design_pped` any base; both base translations (§3.3.4,
                                                    the experiments); behind an axially rigid
                                                    link a description's ``[design.pped]
                                                    variant`` chooses A or B
``pped_a``  P-PED_A             :func:`design_pped` axially rigid link only (§3.3.4, Chapter 5)
``pped_b``  P-PED_B             :func:`design_pped` axially rigid link only (§3.3.4, Chapter 5)
``im``      Impedance Matching  :func:`design_im`   any manipulator (§3.4)
==========  ==================  ==================  ==========================================

The design functions are here, one per method family, and are the only code that turns
the built inputs (models, base matrices, the virtual manipulator's Jacobian) into a
:class:`mmlib.gains.GainSet`: :func:`design_im` (eq. 3.31-3.39, eq. 5.3) and
:func:`design_pped` (eq. 3.20-3.24, §3.3.4, eq. 5.2), reached as
``get(name).design``, and their batched forms for a stack of configurations,
:func:`design_im_batch` and :func:`design_pped_batch` (``get(name).design_batch``,
returning a :class:`mmlib.gains.GainStack`), which share the formula code of the
per-configuration designs.  The callers build the models and pass the options:
:mod:`mmlib.recipes` for the thesis's manipulators (LAURA-SARA, OLS, VS) and
:func:`mmlib.advise.design_gains` for a described manipulator; both take the method
names, the options' defaults and the design from here, and dispatch on
:attr:`GainMethod.family` / :attr:`GainMethod.variant`, not on name literals.

Why here and not in a module of their own: the design functions need the eq.-level pieces
of :mod:`mmlib.gains`, and :mod:`mmlib.gains` with everything it imports
(:mod:`mmlib.msd`, :mod:`mmlib.closedloop`, :mod:`mmlib.modal`, :mod:`mmlib.checks`,
:mod:`mmlib.structures`) imports none of this registry, :mod:`mmlib.recipes`,
:mod:`mmlib.advise` or :mod:`mmlib.manipulator`; so the registry imports it directly and
:mod:`mmlib.manipulator` (which reads the options' defaults here) gains no cycle.

References
----------
Van Vliet (1997), §3.3-3.4 (eq. 3.20-3.39), §5.1.2 (eq. 5.2-5.3), §5.2.2, §6.2.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Sequence

import numpy as np

from .gains import (GainSet, GainStack, PPEDDesign, im_gains_diagonal, im_gains_full,
                    im_tuning_frequencies, im_tuning_frequencies_batch, pped_design,
                    pped_design_axially_rigid, pped_design_principal)
from .structures import LinearModel

__all__ = ["Option", "GainMethod", "METHODS", "DESIGN_METHODS", "get", "names", "label",
           "design_im", "design_pped", "design_im_batch", "design_pped_batch"]


@dataclass(frozen=True)
class Option:
    """One option of a gain method.

    Attributes
    ----------
    name : str
        The keyword (and the key of a description's ``[design.<method>]`` table).
    default
        Its value unless given.
    doc : str
        What it does, with the thesis section.
    choices : tuple or None
        The allowed values of a categorical option.
    """

    name: str
    default: Any
    doc: str
    choices: tuple | None = None


@dataclass(frozen=True)
class GainMethod:
    """A gain method of the registry.

    Attributes
    ----------
    name : str
        Registry key, e.g. ``"pped_a"``.
    label : str
        As the thesis writes it, e.g. ``"P-PED_A"``.
    family : {"pped", "im"}
    variant : str or None
        P-PED's treatment of the base translations: ``"both"``, ``"A"``, ``"B"``.
    base : {"any", "axially_rigid"}
        Where the method applies: ``"axially_rigid"`` needs a micro base behind an
        axially rigid link (no axial stiffness to decouple, §5.1.1).
    joints : str
        The joints it drives.
    options : tuple of Option
    reference : str
        Thesis sections and equations.
    design : callable
        The function that designs the method's gains from built inputs and returns a
        :class:`mmlib.gains.GainSet`: :func:`design_pped` for the P-PED family (the
        caller passes the method's :attr:`variant`, or a description's), :func:`design_im`
        for Impedance Matching.  :mod:`mmlib.recipes` and :func:`mmlib.advise.design_gains`
        call it as ``get(name).design(...)``.
    design_batch : callable
        The same design for a stack of configurations, returning a
        :class:`mmlib.gains.GainStack`: :func:`design_pped_batch`, :func:`design_im_batch`
        (:func:`mmlib.recipes.ols_gain_stacks` calls it as ``get(name).design_batch(...)``).
    """

    name: str
    label: str
    family: str
    variant: str | None
    base: str
    joints: str
    options: tuple
    reference: str
    design: Callable[..., GainSet]
    design_batch: Callable[..., GainStack] | None = None

    def option(self, name: str) -> Option:
        """The option ``name`` (``KeyError`` naming the method's options otherwise)."""
        for o in self.options:
            if o.name == name:
                return o
        raise KeyError(f"{self.name} has no option {name!r}; options: "
                       + ", ".join(o.name for o in self.options))

    def defaults(self) -> dict:
        """``{option: default}``."""
        return {o.name: o.default for o in self.options}


_PPED_MATRICES = Option(
    "matrices", "full",
    "'full': the 3 x 3 (or 2 x 2) matrices of eq. 3.20 and 3.24 through the virtual "
    "manipulator; 'diagonal': their diagonal, the experiments' restriction (§3.3.4, §6.2.1)",
    ("full", "diagonal"))
_IM_MATRICES = Option(
    "matrices", "diagonal",
    "'diagonal': two joints tuned to the first two locked frequencies, eq. 3.33-3.39, the "
    "others locked; 'full': every joint tuned to the first, eq. 3.32 (§3.4.1-3.4.2)",
    ("diagonal", "full"))
_IM_OPTIONS = (
    _IM_MATRICES,
    Option("zeta", 0.5, "damping ratio, 'a compromise value of zeta = 0.5' (§5.1.2, §6.2.2)"),
    Option("reduction", 0.0,
           "fraction the locked frequencies are reduced by before tuning: 0 in the simulations, "
           "0.07 in the experiments ('the model frequencies were therefore reduced by 7 %', "
           "§3.4.2)"),
)
_PPED_JOINTS = "every micro joint, through the virtual manipulator (eq. 3.8-3.11)"


# --------------------------------------------------------------------------
# the design functions, one per family
# --------------------------------------------------------------------------
def _check_choice(what: str, value, choices: tuple) -> None:
    if value not in choices:
        raise ValueError(f"{what} must be one of {', '.join(map(repr, choices))}, got {value!r}")


def design_im(full: LinearModel, locked: LinearModel, joints: Sequence[str], *, matrices: str,
              zeta: float, reduction: float, M_rr: np.ndarray | None = None) -> GainSet:
    """Impedance Matching gains on built models (§3.4.1-3.4.2).

    The tuning frequencies are the first locked frequencies (``locked``, the
    micro-manipulator locked at its nominal configuration, §3.4.1), reduced by
    ``reduction`` (:func:`mmlib.gains.im_tuning_frequencies`, §3.4.2).

    Parameters
    ----------
    full : LinearModel
        The complete model of the configuration, micro-manipulator free; the gain set's
        ``model`` and the source of the joints' mass block.
    locked : LinearModel
        The same configuration with the micro joints locked (dropped).
    joints : sequence of str
        The micro joint coordinates of ``full``, from the base outwards.
    matrices : {"diagonal", "full"}
        ``"diagonal"``: the first two joints tuned to the first two locked frequencies
        (eq. 3.33-3.39, :func:`mmlib.gains.im_gains_diagonal`), the other joints locked.
        ``"full"``: every joint tuned to the first locked frequency, ``P = M_rr omega^2``,
        ``D = 2 zeta M_rr omega`` (eq. 3.32, :func:`mmlib.gains.im_gains_full`; on one
        joint eq. 5.3, ``p = J_r omega_e^2``, ``d = 2 zeta J_r omega_e``).
    zeta : float
        Damping ratio (0.5, §5.1.2, §6.2.2).
    reduction : float
        Fraction the locked frequencies are reduced by (0 in the simulations, 0.07 in the
        experiments, §3.4.2).
    M_rr : ndarray, optional
        Mass matrix of the tuned joints (the first two for ``"diagonal"``, all for
        ``"full"``); default their block of ``full.M``.  The VS recipe gives ``[[J_r]]``
        (eq. 5.3).

    Returns
    -------
    GainSet
        Method ``"im"``, ``info["omega_tuned"]`` the tuning frequencies (rad/s),
        ``model`` ``full``.

    Raises
    ------
    ValueError
        For an unknown ``matrices``, or where diagonal IM has no real solution (eq. 3.37).

    References
    ----------
    Van Vliet (1997), §3.4.1-3.4.2, eq. 3.31-3.39, eq. 5.3.
    """
    _check_choice("matrices", matrices, _IM_MATRICES.choices)
    w = im_tuning_frequencies(locked, 2 if matrices == "diagonal" else 1, reduction=reduction)
    act, P, D, held = _im_gains(full, w, joints, matrices=matrices, zeta=zeta, M_rr=M_rr)
    return GainSet("im", act, P, D, held, dict(omega_tuned=w), model=full)


def _im_gains(full, w: np.ndarray, joints: Sequence[str], *, matrices: str, zeta: float,
              M_rr: np.ndarray | None):
    """IM gains from the tuning frequencies ``w`` (last axis): one configuration or a stack.

    ``full`` is a model (:class:`LinearModel`) or a stack of them
    (:class:`mmlib.models.ModelStack`) with ``w`` of shape ``(N, k)``.  Returns the
    active joints, ``P``, ``D`` and the locked joints (eq. 3.32, 3.33-3.39).
    """
    joints = list(joints)
    act, held = (joints[:2], joints[2:]) if matrices == "diagonal" else (joints, [])
    if M_rr is None:
        idx = full.index(act)
        M_rr = full.M[..., idx, :][..., idx]
    M_rr = np.asarray(M_rr, float)
    if w.ndim == 2 and M_rr.ndim == 2:  # one M_rr given for the stack (VS, eq. 5.3)
        M_rr = np.broadcast_to(M_rr, (w.shape[0],) + M_rr.shape)
    if matrices == "diagonal":
        P, D = im_gains_diagonal(M_rr, w[..., 0], w[..., 1], zeta)
    else:
        P, D = im_gains_full(M_rr, w[..., 0], zeta)
    return act, P, D, held


def design_im_batch(full, locked, joints: Sequence[str], *, matrices: str, zeta: float,
                    reduction: float, M_rr: np.ndarray | None = None) -> GainStack:
    """:func:`design_im` for a stack of configurations at once (§3.4.1-3.4.2).

    The tuning frequencies of every configuration in one batched eigenvalue
    problem (:func:`mmlib.gains.im_tuning_frequencies_batch`), then the gains of
    eq. 3.32 or eq. 3.33-3.39 element by element over the stack (the same
    :func:`mmlib.gains.im_gains_full`, :func:`mmlib.gains.im_gains_diagonal` as
    :func:`design_im`).

    Parameters
    ----------
    full, locked : ModelStack
        :class:`mmlib.models.ModelStack` of the configurations, micro-manipulator
        free and locked (:meth:`mmlib.models.ModelStack.drop`).
    joints, matrices, zeta, reduction, M_rr
        As :func:`design_im`; ``M_rr`` one matrix for all or a stack.

    Returns
    -------
    GainStack
        Method ``"im"``, ``info["omega_tuned"]`` of shape ``(N, k)`` (rad/s),
        ``model`` ``full``.

    Raises
    ------
    ValueError
        For an unknown ``matrices``, or where diagonal IM has no real solution
        (eq. 3.37), naming the first such configuration.

    References
    ----------
    Van Vliet (1997), §3.4.1-3.4.2, eq. 3.31-3.39, eq. 5.3.
    """
    _check_choice("matrices", matrices, _IM_MATRICES.choices)
    w = im_tuning_frequencies_batch(locked, 2 if matrices == "diagonal" else 1,
                                    reduction=reduction)
    act, P, D, held = _im_gains(full, w, joints, matrices=matrices, zeta=zeta, M_rr=M_rr)
    return GainStack("im", act, P, D, held, dict(omega_tuned=w), model=full)


def design_pped(base_M: np.ndarray, base_K: np.ndarray, m_r: float, J: np.ndarray,
                joints: Sequence[str], *, variant: str, matrices: str, axially_rigid: bool,
                y_index: int = 0, decouple: bool = True, name: str = "pped",
                model: LinearModel | None = None) -> GainSet:
    """P-PED gains from the base matrices and the virtual manipulator (§3.3.2-3.3.4).

    The Appendix B optimum per principal direction of the base (eq. 3.21-3.23),
    transformed back to the base frame (eq. 3.24) and mapped to the joints through the
    virtual manipulator, ``P = J^T K_r J``, ``D = J^T C_r J`` (eq. 3.20).

    Parameters
    ----------
    base_M, base_K : ndarray
        Base mass and stiffness at the micro base, Guyan-reduced onto the base
        coordinates where the structure has mass (§3.3.4): ``[x, y, theta]`` (the
        translations first), or ``[y, theta]`` behind an axially rigid link.
    m_r : float
        Total micro-manipulator mass (the virtual manipulator's tip mass).
    J : ndarray, shape (2, n)
        Virtual manipulator Jacobian in the base frame (eq. 3.8-3.11).
    joints : sequence of str
        The ``n`` micro joint coordinates the gains act on.
    variant : {"both", "A", "B"}
        ``"both"``: both base translations with their own stiffness (§3.3.4 last
        paragraph, the experiments); behind an axially rigid link ``"A"`` (P-PED_A, the
        rigid axial direction dropped) or ``"B"`` (P-PED_B, given the transverse
        stiffness), §3.3.4, §5.1.2, eq. 5.2.
    matrices : {"full", "diagonal"}
        The full matrices of eq. 3.20 or their diagonal (§3.3.4, §6.2.1).
    axially_rigid : bool
        A base behind an axially rigid link (:func:`mmlib.gains.pped_design_axially_rigid`:
        principal directions the link axis and ``y``, §5.1.1); otherwise the translational
        block is decoupled (:func:`mmlib.gains.pped_design`).
    y_index : int
        Index of the transverse translation ``y`` in ``base_M`` (axially rigid only).
    decouple : bool
        Not axially rigid only.  ``True`` (default, §3.3.4): decouple the translational
        block into principal directions first.  ``False``: take the base ``x`` and ``y``
        as if they were principal, ``m_hat``, ``k_hat`` the first two diagonal entries of
        ``base_M``, ``base_K`` (the "without first decoupling" gains of §6.2.1).
    name : str
        The gain set's method name (``"pped"``, ``"pped_a"``, ``"pped_b"``).
    model : LinearModel, optional
        The complete model of the configuration (micro-manipulator free) the gain set
        carries.

    Returns
    -------
    GainSet
        ``info["design"]`` the :class:`mmlib.gains.PPEDDesign`; no joint locked.

    Raises
    ------
    ValueError
        For an unknown ``matrices``, ``decouple=False`` behind an axially rigid link, or
        a variant the base does not allow (``"both"`` behind an axially rigid link).

    References
    ----------
    Van Vliet (1997), §3.3.2-3.3.4, eq. 3.20-3.24, §5.1.2 (eq. 5.2), §6.2.1, Appendix B.
    """
    d = _pped(base_M, base_K, m_r, J, variant=variant, matrices=matrices,
              axially_rigid=axially_rigid, y_index=y_index, decouple=decouple)
    return GainSet(name, list(joints), d.P, d.D, [], dict(design=d), model=model)


def _pped(base_M, base_K, m_r, J, *, variant, matrices, axially_rigid, y_index,
          decouple) -> PPEDDesign:
    """The P-PED design of :func:`design_pped`; ``J`` of one configuration or a stack.

    The principal directions and the Appendix B gains per direction depend on the
    base only, so a stack of Jacobians (shape ``(N, 2, n)``) shares them and only
    eq. 3.20 is evaluated per configuration (:func:`mmlib.gains.pped_joint_gains`).
    """
    _check_choice("matrices", matrices, _PPED_MATRICES.choices)
    diagonal = matrices == "diagonal"
    if axially_rigid:
        if not decouple:
            raise ValueError("decouple=False is for a base with both translations; behind an "
                             "axially rigid link the principal directions are given (§5.1.1)")
        return pped_design_axially_rigid(base_M, base_K, m_r, J, y_index=y_index,
                                         variant=variant, diagonal=diagonal)
    if decouple:
        return pped_design(base_M, base_K, m_r, J, variant=variant, diagonal=diagonal)
    return pped_design_principal(np.eye(2), np.diag(base_M)[:2], np.diag(base_K)[:2], m_r, J,
                                 variant=variant, diagonal=diagonal)


def design_pped_batch(base_M: np.ndarray, base_K: np.ndarray, m_r: float, J: np.ndarray,
                      joints: Sequence[str], *, variant: str, matrices: str, axially_rigid: bool,
                      y_index: int = 0, decouple: bool = True, name: str = "pped",
                      model=None) -> GainStack:
    """:func:`design_pped` for a stack of configurations at once (§3.3.2-3.3.4).

    One base (its principal directions and the Appendix B optimum per direction,
    eq. 3.21-3.24, computed once) and a stack of virtual-manipulator Jacobians:
    ``P = J^T K_r J``, ``D = J^T C_r J`` (eq. 3.20) for every configuration in one
    batched product (:func:`mmlib.gains.pped_joint_gains`, the function
    :func:`design_pped` uses).

    Parameters
    ----------
    base_M, base_K, m_r, joints, variant, matrices, axially_rigid, y_index, decouple, name
        As :func:`design_pped`.
    J : ndarray, shape (N, 2, n)
        Virtual manipulator Jacobians (:func:`mmlib.gains.virtual_jacobian` of the
        stacked angles, eq. 3.8-3.11).
    model : ModelStack, optional
        The complete models of the configurations (micro-manipulator free).

    Returns
    -------
    GainStack
        ``info["design"]`` the :class:`mmlib.gains.PPEDDesign` with stacked ``J_cm``,
        ``P``, ``D``; no joint locked.

    References
    ----------
    Van Vliet (1997), §3.3.2-3.3.4, eq. 3.20-3.24, §5.1.2 (eq. 5.2), §6.2.1, Appendix B.
    """
    J = np.asarray(J, float)
    if J.ndim != 3:
        raise ValueError(f"J must be a stack of shape (N, 2, n), got {J.shape}")
    d = _pped(base_M, base_K, m_r, J, variant=variant, matrices=matrices,
              axially_rigid=axially_rigid, y_index=y_index, decouple=decouple)
    return GainStack(name, list(joints), d.P, d.D, [], dict(design=d), model=model)


#: The registry, in the order tables list the methods.
METHODS: dict[str, GainMethod] = {m.name: m for m in (
    GainMethod("pped", "P-PED", "pped", "both", "any", _PPED_JOINTS,
               (Option("variant", "both",
                       "'both' base translations (§3.3.4, last paragraph; the experiments); "
                       "behind an axially rigid link 'A' or 'B' (then the variant's own name)",
                       ("both", "A", "B")), _PPED_MATRICES),
               "§3.3.2-3.3.4, eq. 3.20-3.24, Appendix B", design_pped, design_pped_batch),
    GainMethod("pped_a", "P-PED_A", "pped", "A", "axially_rigid", _PPED_JOINTS,
               (_PPED_MATRICES,), "§3.3.4, §5.1.2, eq. 5.2", design_pped, design_pped_batch),
    GainMethod("pped_b", "P-PED_B", "pped", "B", "axially_rigid", _PPED_JOINTS,
               (_PPED_MATRICES,), "§3.3.4, §5.1.2, eq. 5.2", design_pped, design_pped_batch),
    GainMethod("im", "Impedance Matching", "im", None, "any",
               "diagonal: the first two micro joints (the others locked); full: every micro joint",
               _IM_OPTIONS, "§3.4.1-3.4.2, eq. 3.31-3.39, eq. 5.3", design_im, design_im_batch),
)}
#: The names a description's ``[design] methods`` lists (the variant is an option there).
DESIGN_METHODS = ("im", "pped")


def get(name: str) -> GainMethod:
    """The method ``name``.

    Raises
    ------
    ValueError
        For an unknown name, listing the registry's.
    """
    if name not in METHODS:
        raise ValueError(f"method must be one of {', '.join(map(repr, METHODS))}, got {name!r}")
    return METHODS[name]


def names(*, axially_rigid: bool | None = None) -> tuple:
    """Method names, in the registry's order.

    Parameters
    ----------
    axially_rigid : bool, optional
        ``None`` (default): every name.  ``True``: the methods of a micro base behind an
        axially rigid link as the thesis's Chapter 5 names them (``pped_a``, ``pped_b``,
        ``im``).  ``False``: those of a base with axial stiffness (``pped``, ``im``).
    """
    if axially_rigid is None:
        return tuple(METHODS)
    if axially_rigid:
        return tuple(n for n, m in METHODS.items() if m.variant != "both")
    return tuple(n for n, m in METHODS.items() if m.base == "any")


def label(name: str) -> str:
    """The thesis's name of a method (``"P-PED_A"``, ``"Impedance Matching"``)."""
    return get(name).label
