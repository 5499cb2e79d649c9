"""The scorecard: every reproduced number beside the thesis's printed value.

Every row of ``data/derived/scorecard.csv`` is made by :func:`claim`, the one
place that turns a thesis value and a reproduced value into a verdict.  The
chapter modules of :mod:`mmlib.results` declare their rows with
:func:`claims_group`; :func:`claims` collects them in :data:`ORDER`.

Columns: ``claim, source, unit, thesis, reproduced, rel_diff, verdict, note,
claim_key``: one row per entry (below).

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

Kinds of evidence
-----------------
An agreement is only as strong as the evidence behind it (:data:`EVIDENCE`):

``independent``
    The compendium's number comes from the printed parameters by the
    thesis's method, and nothing in it was set from the value it is compared
    with.
``by construction``
    Agreement is expected whatever the thesis got right: the value checks
    the code, not the thesis (a fit of test-bed records whose truth model was
    calibrated to the same printed value; a formula of the thesis evaluated
    by the code that implements it).
``test bed``
    Measured on the virtual test bed's synthetic records (``data/raw``), not
    on the laboratory's: agreement says the test bed behaves as the thesis's
    laboratory did, a difference says it does not; neither confirms nor
    refutes the thesis's observation.
``laboratory``
    The compendium's number is a model prediction (the design model rebuilt
    from the printed parameters) and the thesis's a laboratory measurement of
    Chapter 6 (the measured κ of §6.2, the r² of the maps against the measured
    surfaces of §6.3.2, the additional experiments of §6.2.1).  The thesis
    computes no prediction of these numbers, so agreement is not a
    reproduction of its work: it says the design model predicts what the
    laboratory measured (a validation of the model), a difference that it does
    not (the thesis's own compliant-joint model is 5.6-9.2 % above the measured
    frequencies, Table 2.6).  Kept apart from ``independent`` reproductions, which
    compare a model number with the thesis's model number (Tables 2.6, 3.1
    and 6.2, eq. 3.25 and 6.1-6.4, Chapter 5's simulations, Figure 6.6).
    Table 2.5 and the other measured numbers of §2.4.2 and §6.2 are compared
    with the test bed's records instead (``test bed``, ``by construction``).

Verdicts (:data:`VERDICTS`): ``reproduced`` (independent agreement),
``differs``, ``by construction``, ``test bed agrees``, ``test bed differs``,
``model vs laboratory agrees``, ``model vs laboratory differs``, ``thesis
misprint``, ``thesis error``, ``finding``.  A by-construction claim that fails
reads ``differs``.  A claim that keeps a tolerance of its own (``tol=``) must
say why (``why=``), and the reason goes into its note.

Claims and entries
------------------
A row of the scorecard is an *entry*.  A printed table or matrix (Table 3.1,
eq. 6.1), a range ("between 14 % and 23 %") or one bound read in two ways
is one *claim* of several entries: its rows share a ``claim_key`` (``key=``
of :func:`claim`; a row standing alone is its own claim, keyed by its text).
A statement about several systems or configurations in turn ("the error is
less than 0.011 for VS1 and VS3", the peak κ at each LAURA angle) is a claim
per system.  :func:`by_claim` judges a claim by its worst entry (``_WORST``):
it is reproduced only when every entry is, differs when any entry differs,
and reads ``thesis misprint`` when its only entries outside the tolerance are
misprints.  The headline (:func:`headline`) counts claims and entries both,
so that a table of 32 entries counts once; entries of one claim with the same
printed value (Table 3.1's mode 1, complete and reduced model) are shown by
:func:`by_claim`'s count of distinct printed values.

A qualitative claim has no printed number: its ``thesis`` is NaN, its
``reproduced`` the measured quantity that decided it (in ``unit``), and
:func:`display` prints it as "holds" or "does not hold".
"""

from __future__ import annotations

import functools
import math
import re
from collections.abc import Callable
from dataclasses import dataclass

import pandas as pd


__all__ = [
    "COLUMNS",
    "EVIDENCE",
    "INDEPENDENT",
    "KINDS",
    "ORDER",
    "QUANTITIES",
    "Tolerance",
    "VERDICTS",
    "agrees",
    "by_claim",
    "chapter",
    "claim",
    "claims",
    "claims_group",
    "display",
    "groups",
    "headline",
    "holds",
    "markdown",
    "printed_resolution",
    "table",
]

#: Column order of the scorecard.
COLUMNS = ["claim", "source", "unit", "thesis", "reproduced", "rel_diff", "verdict", "note",
           "claim_key"]

#: The kinds of agreement (see the module notes).
KINDS = ("relative", "absolute", "bound", "qualitative", "misprint", "error", "finding")

#: The kinds of evidence (see the module notes).
EVIDENCE = ("independent", "by construction", "test bed", "laboratory")

#: The verdicts, in the order the scorecard is read.
VERDICTS = ("reproduced", "differs", "thesis misprint", "thesis error", "by construction",
            "model vs laboratory agrees", "model vs laboratory differs", "test bed agrees",
            "test bed differs", "finding")

#: The verdicts that count as independent reproductions in the headline.
INDEPENDENT = ("reproduced",)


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
         "ch2.table_2_5", "ch3.appendix_b", "ch6.figure_6_6", "ch5", "ch6.experiments",
         "ch6.other_experiments", "beyond")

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
          note: str = "", evidence: str = "independent", key: str | None = None) -> dict:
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
    evidence : {"independent", "by construction", "test bed", "laboratory"}
        What the agreement rests on (:data:`EVIDENCE`): a by-construction
        agreement reads ``by construction``, a test-bed claim ``test bed
        agrees`` or ``test bed differs``, a model prediction of a laboratory
        measurement ``model vs laboratory agrees`` or ``model vs laboratory
        differs``.
    key : str, optional
        The claim this row is an entry of (``claim_key``): the printed table,
        matrix or range ("Table 3.1", "eq. 6.1"); default ``text``, the row
        is a claim of its own (module notes, *Claims and entries*).

    Returns
    -------
    dict
        Keys :data:`COLUMNS`.

    Raises
    ------
    ValueError
        For an unknown kind, quantity or evidence, a numeric claim without
        tolerance, ``tol`` without ``why`` or a qualitative claim without
        ``holds``.
    """
    if evidence not in EVIDENCE:
        raise ValueError(f"unknown evidence {evidence!r}; known: {EVIDENCE}")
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
        thesis = float("nan")  # the thesis states no number; `reproduced` is what decided it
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
                rel_diff=rel, verdict=_with_evidence(verdict, evidence), note=note,
                claim_key=text if key is None else str(key))


#: The verdicts of agreement and difference of each kind of evidence but ``by construction``.
_RELABEL = {"test bed": ("test bed agrees", "test bed differs"),
            "laboratory": ("model vs laboratory agrees", "model vs laboratory differs")}


def _with_evidence(verdict: str, evidence: str) -> str:
    if evidence == "by construction" and verdict == "reproduced":
        return "by construction"
    if evidence in _RELABEL and verdict in ("reproduced", "differs"):
        return _RELABEL[evidence][verdict != "reproduced"]
    return verdict


def claims_group(name: str, *, evidence: str = "independent"
                 ) -> Callable[[Callable[[], list[dict]]], Callable[[], list[dict]]]:
    """Register a function returning scorecard rows as the group ``name``.

    ``name`` is ``MODULE`` or ``MODULE.PART`` (``"ch6.figure_6_6"``);
    :func:`claims` selects by either.  ``evidence`` is the group's kind of
    evidence (:data:`EVIDENCE`), applied to every row still marked
    ``reproduced`` or ``differs``: a row given ``evidence="by construction"``
    keeps its verdict.  The returned function applies it too.
    """
    if evidence not in EVIDENCE:
        raise ValueError(f"unknown evidence {evidence!r}; known: {EVIDENCE}")

    def decorator(func):
        if evidence == "independent":
            wrapped = func
        else:
            @functools.wraps(func)
            def wrapped():
                return [dict(r, verdict=_with_evidence(r["verdict"], evidence)) for r in func()]
        _GROUPS[name] = wrapped
        return wrapped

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


# -- reading the scorecard ---------------------------------------------------------------------
_HOLDS = ("reproduced", "by construction", "test bed agrees", "model vs laboratory agrees")


def holds(verdict: str) -> bool:
    """Whether a verdict means the claim holds on the compendium's numbers."""
    return verdict in _HOLDS


def chapter(source: str) -> str:
    """The chapter or appendix of a ``source`` ("Table 2.6" -> "Chapter 2", "eq. B.2" ->
    "Appendix B"): the first section, table, figure or equation number it names."""
    m = re.search(r"(?:§|Table |Figure |eq\. |App\. )([0-9]+|[A-Z])\b", str(source))
    if not m:
        return "other"
    key = m.group(1)
    return f"Chapter {key}" if key.isdigit() else f"Appendix {key}"


def _num(value: float, unit: str) -> str:
    if not math.isfinite(value):
        return ""
    text = f"{value:.4g}"
    return text if unit in ("", "-") or not isinstance(unit, str) else f"{text} {unit}"


def display(sc: pd.DataFrame) -> pd.DataFrame:
    """Scorecard rows as a reader reads them: words for qualitative claims, units, the note.

    Parameters
    ----------
    sc : pandas.DataFrame
        Rows of :func:`claims` or of ``data/derived/scorecard.csv``.

    Returns
    -------
    pandas.DataFrame
        ``claim, source, thesis, reproduced, rel_diff, verdict, note`` as
        text: numbers to 4 significant digits with their unit, ``rel_diff`` in
        per cent (empty where there is none); a qualitative claim (no
        printed number, not a finding) reads ``thesis`` "states it" and
        ``reproduced`` "holds: VALUE UNIT" or "does not hold: VALUE UNIT",
        VALUE being the measured quantity its note names; a finding's thesis
        reads "(not stated)".
    """
    rows = []
    for r in sc.itertuples(index=False):
        unit = r.unit if isinstance(r.unit, str) else ""
        thesis_v, rep = float(r.thesis), float(r.reproduced)
        if r.verdict == "finding":
            t, p = "(not stated)", _num(rep, unit)
        elif not math.isfinite(thesis_v):
            t = "states it"
            p = ("holds" if holds(r.verdict) else "does not hold") + ": " + _num(rep, unit)
        else:
            t, p = _num(thesis_v, unit), _num(rep, unit)
        rel = float(r.rel_diff)
        rows.append(dict(claim=r.claim, source=r.source, thesis=t, reproduced=p,
                         rel_diff=f"{rel:+.2%}" if math.isfinite(rel) else "",
                         verdict=r.verdict, note=r.note if isinstance(r.note, str) else ""))
    return pd.DataFrame(rows, columns=["claim", "source", "thesis", "reproduced", "rel_diff",
                                       "verdict", "note"])


def table(sc: pd.DataFrame, *, source: bool = False, widths: tuple[int, int] = (46, 60)) -> str:
    """Scorecard rows as a plain-text table with every note, for a notebook or a terminal.

    The rows of :func:`display`, the claim and the note wrapped to ``widths``
    characters, one blank-free block per claim.

    Parameters
    ----------
    sc : pandas.DataFrame
        Rows of :func:`claims` or of ``data/derived/scorecard.csv``.
    source : bool
        Add the source column.
    widths : (int, int)
        Widths of the claim and note columns.

    Returns
    -------
    str
    """
    import textwrap

    d = display(sc)
    cols = (["claim"] + (["source"] if source else [])
            + ["thesis", "reproduced", "rel_diff", "verdict", "note"])
    wrap = {"claim": widths[0], "note": widths[1]}
    cells = [[textwrap.wrap(str(r[c]), wrap[c]) or [""] if c in wrap else [str(r[c])]
              for c in cols] for _, r in d.iterrows()]
    w = [max([len(c)] + [len(line) for row in cells for line in row[i]])
         for i, c in enumerate(cols)]
    w[-1] = min(w[-1], widths[1])
    out = ["  ".join(c.ljust(w[i]) for i, c in enumerate(cols)).rstrip(),
           "  ".join("-" * w[i] for i in range(len(cols)))]
    for row in cells:
        for k in range(max(len(c) for c in row)):
            out.append("  ".join((c[k] if k < len(c) else "").ljust(w[i])
                                 for i, c in enumerate(row)).rstrip())
    return "\n".join(out)


#: Verdicts from the worst to the best: a claim of several entries reads the verdict of its
#: worst entry (:func:`by_claim`).  A difference outweighs a misprint, a misprint an agreement,
#: and among agreements the weaker evidence the stronger; a finding decides only a claim of
#: findings.
_WORST = ("differs", "model vs laboratory differs", "test bed differs", "thesis error",
          "thesis misprint", "by construction", "test bed agrees", "model vs laboratory agrees",
          "reproduced", "finding")

#: Verdicts whose rows compare the printed value itself (not a misprint's or an error's).
_COMPARED = ("reproduced", "differs", "by construction", "model vs laboratory agrees",
             "model vs laboratory differs", "test bed agrees", "test bed differs")


def _keys(sc: pd.DataFrame) -> pd.Series:
    """The claim key of every row: ``claim_key``, the row's own text where there is none."""
    if "claim_key" not in sc:
        return sc.claim.astype(str)
    keys = sc.claim_key.where(sc.claim_key.notna() & (sc.claim_key.astype(str) != ""), sc.claim)
    return keys.astype(str)


def by_claim(sc: pd.DataFrame) -> pd.DataFrame:
    """The scorecard one row per claim: the entries of a table, matrix or range together.

    Parameters
    ----------
    sc : pandas.DataFrame
        Rows of :func:`claims` or of ``data/derived/scorecard.csv`` (without
        ``claim_key`` every row is its own claim).

    Returns
    -------
    pandas.DataFrame
        In order of first appearance: ``claim_key``, ``source`` (of the first
        entry), ``entries``, ``verdict`` (of the worst entry, ``_WORST``),
        ``entries_by_verdict`` ("30 reproduced, 2 thesis misprint"),
        ``distinct_printed_values`` (distinct finite printed values and units
        among the entries: fewer than ``entries`` where entries repeat a
        printed number) and ``largest_abs_rel_diff`` (the largest
        ``|rel_diff|`` of the entries that compare the printed value itself,
        misprints, errors and findings left out; NaN where none has one).

    Raises
    ------
    ValueError
        For a verdict not in :data:`VERDICTS`.
    """
    unknown = set(sc.verdict) - set(VERDICTS)
    if unknown:
        raise ValueError(f"unknown verdicts {sorted(unknown)}; known: {VERDICTS}")
    rank = {v: i for i, v in enumerate(_WORST)}
    d = sc.assign(_key=_keys(sc).to_numpy())
    rows = []
    for key, g in d.groupby("_key", sort=False):
        counts = g.verdict.value_counts()
        verdict = min(counts.index, key=rank.__getitem__)
        printed = {(str(u), float(t)) for u, t in zip(g.unit, g.thesis) if math.isfinite(float(t))}
        rel = g.rel_diff[g.verdict.isin(_COMPARED)].astype(float).abs()
        rows.append(dict(
            claim_key=key, source=g.source.iloc[0], entries=len(g), verdict=verdict,
            entries_by_verdict=", ".join(f"{counts[v]} {v}" for v in VERDICTS if v in counts),
            distinct_printed_values=len(printed),
            largest_abs_rel_diff=float(rel.max()) if rel.notna().any() else float("nan")))
    return pd.DataFrame(rows, columns=["claim_key", "source", "entries", "verdict",
                                       "entries_by_verdict", "distinct_printed_values",
                                       "largest_abs_rel_diff"])


def headline(sc: pd.DataFrame) -> dict[str, int]:
    """Counts for the headline, of claims and of entries: independent reproductions first.

    A claim of several entries (a printed table, matrix or range) counts once,
    with the verdict of its worst entry (:func:`by_claim`); an entry is a row.

    Returns
    -------
    dict
        ``{"claims": total, "independent reproductions": n, VERDICT: n, ...}``
        counting claims, for every verdict of :data:`VERDICTS` other than
        ``reproduced`` (0 where none); then the same counts of entries, keyed
        ``"entries"``, ``"independent reproductions (entries)"`` and
        ``"VERDICT (entries)"``.
    """
    out: dict[str, int] = {}
    for unit, verdicts in (("claims", by_claim(sc).verdict), ("entries", sc.verdict)):
        counts = verdicts.value_counts()
        tail = "" if unit == "claims" else " (entries)"
        out[unit] = int(len(verdicts))
        out["independent reproductions" + tail] = int(sum(counts.get(v, 0) for v in INDEPENDENT))
        out.update({v + tail: int(counts.get(v, 0)) for v in VERDICTS if v not in INDEPENDENT})
    return out


def _md_cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def markdown(sc: pd.DataFrame, *, level: int = 1) -> str:
    """The scorecard as Markdown, grouped by verdict and chapter (``data/derived/scorecard.md``).

    Opens with the headline (:func:`headline`: claims, and entries in
    brackets) and the meaning of each verdict, then the claims of several
    entries (:func:`by_claim`), then one table per verdict and chapter with
    every entry and its note.  ``level`` is the heading level of the title
    (sections one below, chapters two below).
    """
    h = headline(sc)
    hd = "#" * level
    lines = [f"{hd} Scorecard", "",
             "Every claim of the thesis that this compendium checks, written by "
             "`python -m mmlib tables` (do not edit). The verdict policy is in "
             "`mmlib/results/scorecard.py`.", "",
             f"**{h['independent reproductions']} of {h['claims']} claims reproduced "
             f"independently** ({h['independent reproductions (entries)']} of {h['entries']} "
             "entries: a printed table, matrix or range is one claim of several entries, "
             "reproduced when every entry is); the other claims by kind, their entries in "
             "brackets: "
             + ", ".join(f"{v} {h[v]} ({h[v + ' (entries)']})" for v in VERDICTS
                         if v not in INDEPENDENT) + ".", "",
             "- *reproduced*: an independent computation from the printed parameters agrees "
             "within the rounding of the printed digits and the model tolerance.",
             "- *differs*: it does not; the note names the measured cause.",
             "- *thesis misprint* / *thesis error*: the evidence (in a notebook) shows the "
             "printed value is a misprint or the thesis is wrong.",
             "- *by construction*: agreement expected whatever the thesis got right; it checks "
             "the code, not the thesis.",
             "- *model vs laboratory agrees* / *model vs laboratory differs*: the design model's "
             "prediction beside a laboratory measurement of the thesis (Chapter 6); says whether "
             "the model predicts what the laboratory measured, not whether the thesis's own "
             "computation is reproduced.",
             "- *test bed agrees* / *test bed differs*: measured on the synthetic records of the "
             "virtual test bed (`data/raw`), not on the laboratory's; says whether the test bed "
             "behaves as the thesis's laboratory did, and neither confirms nor refutes the "
             "thesis's observation.",
             "- *finding*: a number the thesis does not state.", ""]
    bc = by_claim(sc)
    multi = bc[bc.entries > 1]
    if len(multi):
        lines += [f"{hd}# Claims of several entries ({len(multi)})", "",
                  "A claim reads the verdict of its worst entry; entries with the same printed "
                  "value check one printed number more than once.", "",
                  "| claim | source | entries | verdict | entries by verdict | distinct printed "
                  "values | largest abs rel_diff |", "|---|---|---|---|---|---|---|"]
        lines += ["| " + " | ".join(_md_cell(x) for x in (
            r.claim_key, r.source, r.entries, r.verdict, r.entries_by_verdict,
            r.distinct_printed_values,
            f"{r.largest_abs_rel_diff:.2%}" if math.isfinite(r.largest_abs_rel_diff) else ""))
            + " |" for r in multi.itertuples(index=False)]
        lines.append("")
    d = display(sc)
    d["chapter"] = sc.source.map(chapter).to_numpy()
    order = {v: i for i, v in enumerate(VERDICTS)}
    for verdict in sorted(d.verdict.unique(), key=lambda v: order.get(v, len(order))):
        dv = d[d.verdict == verdict]
        lines += [f"{hd}# {verdict} ({len(dv)} {'entry' if len(dv) == 1 else 'entries'})", ""]
        for ch in sorted(dv.chapter.unique(), key=_chapter_key):
            dc = dv[dv.chapter == ch]
            lines += [f"{hd}## {ch}", "",
                      "| claim | source | thesis | reproduced | rel_diff | note |",
                      "|---|---|---|---|---|---|"]
            lines += ["| " + " | ".join(_md_cell(x) for x in (r.claim, r.source, r.thesis,
                                                               r.reproduced, r.rel_diff,
                                                               r.note)) + " |"
                      for r in dc.itertuples(index=False)]
            lines.append("")
    return "\n".join(lines)


def _chapter_key(name: str) -> tuple:
    kind, _, key = name.partition(" ")
    return (kind != "Chapter", int(key) if key.isdigit() else 0, key)
