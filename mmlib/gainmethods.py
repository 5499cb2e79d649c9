"""One registry of the gain methods: their names, what each drives, and its options with defaults.

The thesis designs micro-manipulator joint gains two ways (Chapter 3): P-PED, the
Appendix B optimum applied along the principal directions of the macro-manipulator's
stiffness at the micro base (§3.3), and Impedance Matching, the joints tuned to the
locked structural frequencies (§3.4).  Behind an axially rigid link (the VS and OLS
manipulators of Chapter 5) P-PED has two variants, P-PED_A and P-PED_B (§3.3.4,
§5.1.2).  Every name a table, a recipe, a description file's ``[design]`` or the
command line uses for a method is a key of :data:`METHODS`:

========  ==================  ======================================================
name      label               where it applies
========  ==================  ======================================================
``pped``  P-PED               any base; both base translations (§3.3.4, the
                              experiments); behind an axially rigid link a
                              description's ``[design.pped] variant`` chooses A or B
``pped_a``  P-PED_A           axially rigid link only (§3.3.4, Chapter 5)
``pped_b``  P-PED_B           axially rigid link only (§3.3.4, Chapter 5)
``im``    Impedance Matching  any manipulator (§3.4)
========  ==================  ======================================================

The design functions are :mod:`mmlib.recipes` (the thesis's manipulators) and
:func:`mmlib.advise.design_gains` (a described manipulator); both take their method
names, the options' defaults and their checks from here.

References
----------
Van Vliet (1997), §3.3-3.4 (eq. 3.20-3.39), §5.1.2, §5.2.2, §6.2.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

__all__ = ["Option", "GainMethod", "METHODS", "DESIGN_METHODS", "get", "names", "label"]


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
    """

    name: str
    label: str
    family: str
    variant: str | None
    base: str
    joints: str
    options: tuple
    reference: str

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
_IM_OPTIONS = (
    Option("matrices", "diagonal",
           "'diagonal': two joints tuned to the first two locked frequencies, eq. 3.33-3.39, the "
           "others locked; 'full': every joint tuned to the first, eq. 3.32 (§3.4.1-3.4.2)",
           ("diagonal", "full")),
    Option("zeta", 0.5, "damping ratio, 'a compromise value of zeta = 0.5' (§5.1.2, §6.2.2)"),
    Option("reduction", 0.0,
           "fraction the locked frequencies are reduced by before tuning: 0 in the simulations, "
           "0.07 in the experiments ('the model frequencies were therefore reduced by 7 %', "
           "§3.4.2)"),
)
_PPED_JOINTS = "every micro joint, through the virtual manipulator (eq. 3.8-3.11)"

#: The registry, in the order tables list the methods.
METHODS: dict[str, GainMethod] = {m.name: m for m in (
    GainMethod("pped", "P-PED", "pped", "both", "any", _PPED_JOINTS,
               (Option("variant", "both",
                       "'both' base translations (§3.3.4, last paragraph; the experiments); "
                       "behind an axially rigid link 'A' or 'B' (then the variant's own name)",
                       ("both", "A", "B")), _PPED_MATRICES),
               "§3.3.2-3.3.4, eq. 3.20-3.24, Appendix B"),
    GainMethod("pped_a", "P-PED_A", "pped", "A", "axially_rigid", _PPED_JOINTS,
               (_PPED_MATRICES,), "§3.3.4, §5.1.2, eq. 5.2"),
    GainMethod("pped_b", "P-PED_B", "pped", "B", "axially_rigid", _PPED_JOINTS,
               (_PPED_MATRICES,), "§3.3.4, §5.1.2, eq. 5.2"),
    GainMethod("im", "Impedance Matching", "im", None, "any",
               "diagonal: the first two micro joints (the others locked); full: every micro joint",
               _IM_OPTIONS, "§3.4.1-3.4.2, eq. 3.31-3.39"),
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
