"""The scorecard: every reproduced number beside the thesis's printed value.

Every row of ``data/derived/scorecard.csv`` is made by :func:`claim`, the one
place that turns a thesis value and a reproduced value into a verdict.  The
chapter modules of :mod:`mmlib.results` declare their rows with
:func:`claims_group`; :func:`claims` collects them in :data:`ORDER`.

Columns: ``claim, source, unit, thesis, reproduced, rel_diff, verdict, note``.

Kinds of agreement
------------------
``relative`` / ``absolute``
    A printed number.  Reproduced when
    ``|reproduced - thesis| <= resolution + model tolerance``: the rounding
    interval of the printed digits (half a unit of the last printed digit,
    :func:`printed_resolution`) plus the model tolerance of the kind of
    quantity (:data:`QUANTITIES`), relative to ``|thesis|`` or absolute.
``bound``
    "less than", "at most", "as low as": a statement about one side of a
    number.  Reproduced when the value is on the stated side of the printed
    bound widened by its rounding interval only: a model tolerance would let
    a value twice the bound pass.
``qualitative``
    A statement without a number ("consistently better", "nearly
    identical"); ``holds`` decides, and the claim's note says which measured
    quantity was read and, where a word had to be given a threshold, which.
``misprint`` / ``error``
    Where the evidence (in a notebook) shows the printed value is a misprint
    or the thesis is wrong, the verdict says so (``thesis misprint``,
    ``thesis error``); where the evidence does not hold, the claim is judged
    as a printed number.
``finding``
    A number the thesis does not state.

Verdicts: ``reproduced``, ``differs``, ``thesis misprint``, ``thesis error``,
``finding``.  A claim that keeps a tolerance of its own (``tol=``) must say
why (``why=``), and the reason goes into its note.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import pandas as pd


__all__ = [
    "COLUMNS",
    "KINDS",
    "ORDER",
    "QUANTITIES",
    "Tolerance",
    "agrees",
    "claim",
    "claims",
    "claims_group",
    "groups",
    "printed_resolution",
]

#: Column order of the scorecard.
COLUMNS = ["claim", "source", "unit", "thesis", "reproduced", "rel_diff", "verdict", "note"]

#: The kinds of agreement (see the module notes).
KINDS = ("relative", "absolute", "bound", "qualitative", "misprint", "error", "finding")


@dataclass(frozen=True)
class Tolerance:
    """Model tolerance of one kind of quantity.

    Attributes
    ----------
    kind : {"relative", "absolute"}
    value : float
        Fraction of ``|thesis|`` (relative) or in the claim's unit (absolute).
    why : str
        The reason for the size.
    """

    kind: str
    value: float
    why: str


#: The tolerance policy: the model tolerance of each kind of quantity, added to the
#: rounding interval of the printed digits.
QUANTITIES: dict[str, Tolerance] = {
    "frequency": Tolerance(
        "relative", 0.01,
        "natural frequencies of a model rebuilt from the printed parameters; the link density, "
        "section details and joint positions are not all printed (§2.3)"),
    "mode_shape": Tolerance(
        "absolute", 0.002, "components of a unit-norm mode shape at the SARA base"),
    "stiffness": Tolerance(
        "relative", 0.003,
        "entries of a stiffness matrix of the same model, E implied by eq. 3.25 itself"),
    "stiffness_ratio": Tolerance(
        "relative", 0.006,
        "a ratio of two stiffnesses (condition number): twice the stiffness tolerance"),
    "error_points": Tolerance(
        "absolute", 0.1,
        "a percentage-point error of the Guyan reduction: the difference of two frequencies of "
        "one model, so the model's own 1 % largely cancels"),
    "kappa": Tolerance(
        "relative", 0.10,
        "decay rates from a reconstructed model (or its test bed) whose geometry and gains are "
        "not all printed; the thesis prints two digits"),
    "map_r2": Tolerance(
        "absolute", 0.10,
        "r2 between a prediction map and a kappa surface, both from a reconstructed model"),
    "fit_r2": Tolerance(
        "absolute", 0.01, "r2 of one decaying-sinusoid fit to a strain-gauge record"),
    "small_difference": Tolerance(
        "relative", 0.25,
        "mode-shape errors and frequency changes: differences of two nearly equal model states, "
        "which amplify every parameter error"),
    "identity": Tolerance(
        "relative", 1e-9,
        "a value the thesis derives by a formula, evaluated with the compendium's own gains: "
        "agreement checks the code, not the thesis"),
    "numerical": Tolerance(
        "absolute", 1e-6,
        "an analytic result against a numerical optimum: agreement to solver precision"),
}

#: Order of the claim groups in the scorecard (groups not listed follow in
#: registration order).
ORDER = ("ch2.table_2_6", "ch3.table_3_1", "ch6.stiffness", "ch3.eq_3_25", "appc",
         "ch2.table_2_5", "ch3.appendix_b", "ch6.figure_6_6", "ch5", "ch6.experiments", "beyond")

_GROUPS: dict[str, Callable[[], list[dict]]] = {}


def printed_resolution(value: float) -> float:
    """Half a unit of the last printed digit of ``value`` (its rounding interval).

    The printed values of :mod:`mmlib.thesis` are typed as printed, so the
    shortest representation of the float carries the printed digits:
    ``0.43 -> 0.005``, ``1.648e5 -> 50``, ``22550 -> 5``, ``14.0 -> 0.5``.

    Parameters
    ----------
    value : float

    Returns
    -------
    float
        0 for 0 or a non-finite value.
    """
    value = float(value)
    if value == 0.0 or not math.isfinite(value):
        return 0.0
    digits = repr(abs(value))  # the shortest representation: the typed digits
    if "e" in digits:
        m, _, e = digits.partition("e")
        frac = m.partition(".")[2]
        last = int(e) - len(frac)
    else:
        whole, _, frac = digits.partition(".")
        frac = frac.rstrip("0")
        if frac:
            last = -len(frac)
        else:
            stripped = whole.rstrip("0")
            last = len(whole) - len(stripped) if stripped else 0
    return 0.5 * 10.0 ** last


def _rel(reproduced: float, thesis: float) -> float:
    if thesis == 0 or not (math.isfinite(thesis) and math.isfinite(reproduced)):
        return float("nan")
    return (reproduced - thesis) / abs(thesis)


def agrees(thesis: float, reproduced: float, quantity: str, *, tol: float | None = None,
           resolution: float | None = None) -> bool:
    """Whether ``reproduced`` agrees with the printed ``thesis`` under the policy.

    ``|reproduced - thesis| <= resolution + model tolerance``: the resolution
    is :func:`printed_resolution` of ``thesis`` unless given (0 for a value the
    thesis states exactly, such as "critically damped", ζ = 1), the model
    tolerance that of ``quantity`` (:data:`QUANTITIES`) or ``tol`` (in the
    quantity's kind).
    """
    q = QUANTITIES[quantity]
    tol = q.value if tol is None else tol
    res = printed_resolution(thesis) if resolution is None else float(resolution)
    allowed = res + (tol * abs(thesis) if q.kind == "relative" else tol)
    return bool(abs(float(reproduced) - float(thesis)) <= allowed)


def claim(text: str, source: str, unit: str, thesis: float, reproduced: float, *,
          quantity: str | None = None, kind: str | None = None, side: str = "upper",
          holds: bool | None = None, misprint: bool = False, error: bool = False,
          tol: float | None = None, resolution: float | None = None, why: str = "",
          note: str = "") -> dict:
    """One scorecard row with its verdict.

    Parameters
    ----------
    text : str
        The claim, as a phrase.
    source : str
        Where the thesis states it (section, table, equation).
    unit : str
    thesis, reproduced : float
        The printed value (NaN when the thesis states none) and the
        compendium's.
    quantity : str, optional
        A key of :data:`QUANTITIES`: the model tolerance, and the kind
        (relative or absolute) when ``kind`` is not given.
    kind : str, optional
        One of :data:`KINDS`; default the quantity's kind.
    side : {"upper", "lower"}
        For ``kind="bound"``: ``thesis`` is an upper bound (``reproduced <=
        thesis``) or a lower one.
    holds : bool, optional
        For ``qualitative``: whether the statement holds on the compendium's
        numbers.
    misprint, error : bool
        The evidence that the printed value is a misprint, or that the thesis
        is wrong, holds: the verdict says so instead of comparing numbers.
    tol : float, optional
        A tolerance of this claim's own, in the quantity's kind; needs ``why``.
    resolution : float, optional
        The rounding interval of ``thesis``; default
        :func:`printed_resolution` (give 0 for a value stated exactly).
    why : str
        The reason for ``tol``; appended to the note.
    note : str

    Returns
    -------
    dict
        Keys :data:`COLUMNS`.

    Raises
    ------
    ValueError
        For an unknown kind or quantity, a numeric claim without tolerance,
        ``tol`` without ``why`` or a qualitative claim without ``holds``.
    """
    thesis = float(thesis)
    reproduced = float(reproduced)
    if quantity is not None and quantity not in QUANTITIES:
        raise ValueError(f"unknown quantity {quantity!r}; known: {sorted(QUANTITIES)}")
    if tol is not None and not why:
        raise ValueError(f"claim {text!r}: a tolerance of its own needs a reason (why=)")
    if kind is None:
        if quantity is None:
            raise ValueError(f"claim {text!r}: give a quantity or a kind")
        kind = QUANTITIES[quantity].kind
    if kind not in KINDS:
        raise ValueError(f"unknown kind {kind!r}; known: {KINDS}")
    if why:
        note = f"{note}; {why}" if note else why
    rel = _rel(reproduced, thesis)
    if error:
        verdict = "thesis error"
    elif misprint:
        verdict = "thesis misprint"
    elif kind == "finding":
        verdict, rel = "finding", float("nan")
    elif kind == "qualitative":
        if holds is None:
            raise ValueError(f"claim {text!r}: a qualitative claim needs holds=")
        verdict, rel = ("reproduced" if holds else "differs"), float("nan")
    elif kind == "bound":
        res = printed_resolution(thesis) if resolution is None else float(resolution)
        ok = reproduced <= thesis + res if side == "upper" else reproduced >= thesis - res
        verdict = "reproduced" if ok else "differs"
    else:
        if quantity is None:
            raise ValueError(f"claim {text!r}: a {kind} claim needs a quantity")
        if QUANTITIES[quantity].kind != kind:
            raise ValueError(f"claim {text!r}: quantity {quantity!r} is {QUANTITIES[quantity].kind}")
        verdict = "reproduced" if agrees(thesis, reproduced, quantity, tol=tol,
                                                 resolution=resolution) else "differs"
    return dict(claim=text, source=source, unit=unit, thesis=thesis, reproduced=reproduced,
                rel_diff=rel, verdict=verdict, note=note)


def claims_group(name: str) -> Callable[[Callable[[], list[dict]]], Callable[[], list[dict]]]:
    """Register a function returning scorecard rows as the group ``name``.

    ``name`` is ``MODULE`` or ``MODULE.PART`` (``"ch6.figure_6_6"``);
    :func:`claims` selects by either.
    """

    def decorator(func):
        _GROUPS[name] = func
        return func

    return decorator


def groups() -> list[str]:
    """The registered group names in scorecard order."""
    listed = [g for g in ORDER if g in _GROUPS]
    return listed + [g for g in _GROUPS if g not in listed]


def claims(*parts: str) -> pd.DataFrame:
    """Scorecard rows of the named groups or modules (all when none is named).

    Parameters
    ----------
    *parts : str
        Group names (``"ch6.figure_6_6"``) or module names (``"ch6"``: every
        group of that module).  Building only the parts a notebook shows
        avoids running every study.

    Returns
    -------
    pandas.DataFrame
        Columns :data:`COLUMNS`.

    Raises
    ------
    ValueError
        For a name that is neither a group nor a module with groups.
    """
    names = groups()
    chosen = []
    for p in parts:
        hit = [g for g in names if g == p or g.split(".")[0] == p]
        if not hit:
            raise ValueError(f"unknown claim group {p!r}; available: {names}")
        chosen += [g for g in hit if g not in chosen]
    rows = []
    for g in (chosen or names):
        rows += _GROUPS[g]()
    return pd.DataFrame(rows, columns=COLUMNS)
