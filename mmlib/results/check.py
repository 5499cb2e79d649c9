"""The regeneration check behind ``make check``: every table rebuilt and compared with ``data/derived/``.

``python -m mmlib check`` builds every registered table into a scratch folder
from an empty cache (:envvar:`MMLIB_CACHE_DIR` pointed at a new directory) and
compares each CSV with the committed one, cell by cell, under the table's
:class:`Tolerance` in :data:`TOLERANCES`:

* the shape and the column names (in order) must be the same;
* a text cell (and a ``True``/``False`` one) must be the same, except a
  *classification* that :attr:`Tolerance.flips` allows to change: a stability
  flag may change only in a row whose deciding quantity lies, in both tables,
  within a stated band around its threshold (a spectral radius within
  ``1 ± 1e-6`` of the unit circle, say) -- a rounding-level pole, which another
  CPU may put on either side;
* a number must satisfy ``|new - old| <= atol + rtol * |old|`` (NaN matches
  NaN only, ``inf`` matches ``inf`` of the same sign).

Two kinds of table (:attr:`Tolerance.kind`):

``"closed form"``
    Tables computed from formulas, linear algebra on small matrices and the
    records' fixed analysis: ``rtol = 1e-9`` (the issue's bound), and an
    ``atol`` only where a quantity is zero in exact arithmetic (it is stated).
``"numerical"``
    Tables built from simulations, optimisers, iterative fits, the calibrated
    truth model, or differences of nearly equal eigenvalues, whose last digits
    depend on the CPU's rounding (as the records' do, :mod:`mmlib.testbed.compare`):
    each column that differed gets the largest difference measured between two
    machines (an Intel machine that wrote the committed tables and an AMD EPYC
    with AVX2), times :data:`MARGIN`, rounded up to one significant digit -- the
    rule of :func:`mmlib.testing.round_up` (:func:`tolerance_from`); a column
    that did not differ keeps ``rtol = 1e-9``.  The measurements are
    :data:`MEASURED`, the reason of each table :data:`_SPEC`.

The companion ``scorecard.md`` is compared by what it is: the committed file
must be what :func:`mmlib.results.scorecard.markdown` renders of the committed
``scorecard.csv``.

A failure names the table, the column, the row (its CSV line and leading key
cells), both values and the tolerance; the check exits non-zero on any.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
import tempfile
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

__all__ = [
    "Band",
    "BuildError",
    "Difference",
    "MARGIN",
    "MEASURED",
    "TOLERANCES",
    "TableReport",
    "Tolerance",
    "compare_dirs",
    "compare_tables",
    "measure",
    "partition",
    "rebuild",
    "tolerance_from",
    "tolerance_of",
    "unit_of",
]

#: Factor between the largest measured cross-machine difference and the tolerance.
MARGIN = 3.0


@dataclass(frozen=True)
class Band:
    """Where a classification may change between machines.

    A cell of the flag column may differ only if, in both tables, the row's
    ``quantity`` lies within ``halfwidth`` of ``threshold``.

    Attributes
    ----------
    quantity : str
        The numeric column the flag is decided from.
    threshold : float
        Its decision threshold.
    halfwidth : float
        Half-width of the band of rounding-level values.
    """

    quantity: str
    threshold: float
    halfwidth: float

    def holds(self, value: float) -> bool:
        """True if ``value`` lies in the band."""
        return bool(np.isfinite(value) and abs(value - self.threshold) <= self.halfwidth)


@dataclass(frozen=True)
class Tolerance:
    """How closely a regenerated table must match the committed one.

    Attributes
    ----------
    kind : str
        ``"closed form"`` or ``"numerical"`` (see the module notes).
    rtol, atol : float
        Relative and absolute tolerance of every numeric column.
    columns : mapping of str to (rtol, atol)
        Per-column tolerances that replace the table's.
    flips : mapping of str to Band
        Flag columns that may change inside a band (see :class:`Band`).
    reason : str
        Why the tolerance is what it is (the measurement, or the zero it covers).
    """

    kind: str = "closed form"
    rtol: float = 1e-9
    atol: float = 0.0
    columns: Mapping[str, tuple[float, float]] = field(default_factory=dict)
    flips: Mapping[str, Band] = field(default_factory=dict)
    reason: str = ""

    def of(self, column: str) -> tuple[float, float]:
        """``(rtol, atol)`` of ``column``."""
        return tuple(self.columns.get(column, (self.rtol, self.atol)))  # type: ignore[return-value]


@dataclass(frozen=True)
class Difference:
    """One cell (or one structural fact) beyond tolerance.

    Attributes
    ----------
    table, column : str
    row : int or None
        0-based row (None for a difference of shape or columns).
    key : str
        The row's leading cells, ``name=value`` (empty if none).
    committed, regenerated : str
        Both values as text.
    allowed : str
        The tolerance that was exceeded.
    """

    table: str
    column: str
    row: int | None
    key: str
    committed: str
    regenerated: str
    allowed: str

    def line(self) -> str:
        """One line: ``TABLE: column C, row R (KEY): committed A, regenerated B (ALLOWED)``."""
        where = "" if self.row is None else f", row {self.row} (CSV line {self.row + 2}"
        if self.row is not None:
            where += f"; {self.key})" if self.key else ")"
        return (f"{self.table}: column {self.column}{where}: committed {self.committed}, "
                f"regenerated {self.regenerated} ({self.allowed})")

    def as_dict(self) -> dict:
        return dict(table=self.table, column=self.column, row=self.row, key=self.key,
                    committed=self.committed, regenerated=self.regenerated,
                    allowed=self.allowed)


@dataclass
class TableReport:
    """The comparison of one table.

    Attributes
    ----------
    table : str
    kind : str
        The tolerance kind.
    cells : int
        Cells compared.
    identical : bool
        True if the two files are byte-identical.
    worst : float
        Largest ``|new - old| / (atol + rtol |old|)`` over the numeric cells
        (the share of the tolerance used; 0 if identical).
    worst_column : str
    flipped : list of str
        Flag cells that changed inside their band (allowed; listed).
    differences : list of Difference
    """

    table: str
    kind: str
    cells: int = 0
    identical: bool = False
    worst: float = 0.0
    worst_column: str = ""
    flipped: list[str] = field(default_factory=list)
    differences: list[Difference] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.differences

    def line(self) -> str:
        """One summary line for the table."""
        if self.identical:
            state = "identical"
        elif self.ok:
            state = f"within tolerance ({self.worst:.2g} of it, {self.worst_column})"
        else:
            state = f"DIFFERS in {len(self.differences)} cell(s)"
        extra = f"; {len(self.flipped)} flag(s) changed in their band" if self.flipped else ""
        return f"{self.table} [{self.kind}]: {state}{extra}"

    def as_dict(self) -> dict:
        return dict(table=self.table, kind=self.kind, cells=self.cells,
                    identical=self.identical, ok=self.ok, worst=self.worst,
                    worst_column=self.worst_column, flipped=list(self.flipped),
                    differences=[d.as_dict() for d in self.differences])


def _fmt(v: float) -> str:
    return "(empty)" if math.isnan(v) else repr(v)


def _texts(s: pd.Series) -> np.ndarray:
    """The cells as text, a missing one as ``(empty)`` (so that two missing cells agree)."""
    return np.array(["(empty)" if pd.isna(v) else str(v) for v in s.to_numpy(object)], object)


def _key(df: pd.DataFrame, i: int, upto: int = 4) -> str:
    parts = []
    for c in list(df.columns)[:upto]:
        v = df[c].iloc[i]
        if isinstance(v, float) and math.isnan(v):
            continue
        parts.append(f"{c}={v}")
    return ", ".join(parts)


def _as_number(s: pd.Series) -> np.ndarray | None:
    if s.dtype == bool or not (pd.api.types.is_numeric_dtype(s) or s.isna().all()):
        return None
    return s.to_numpy(dtype=float)


def compare_tables(name: str, committed: pd.DataFrame, regenerated: pd.DataFrame,
                   tol: Tolerance, *, limit: int = 20) -> TableReport:
    """Compare two versions of one table cell by cell (see the module notes).

    Parameters
    ----------
    name : str
        The table's name, for the report.
    committed, regenerated : pandas.DataFrame
        As read by :func:`pandas.read_csv`.
    tol : Tolerance
    limit : int, default 20
        Most differences listed (the count is exact only up to it).

    Returns
    -------
    TableReport
    """
    rep = TableReport(table=name, kind=tol.kind)
    a, b = committed, regenerated
    if list(a.columns) != list(b.columns):
        gone = [c for c in a.columns if c not in b.columns]
        new = [c for c in b.columns if c not in a.columns]
        same = "(same set, other order)" if not gone and not new else "(none)"
        rep.differences.append(Difference(
            name, "(columns)", None, "", "only " + (", ".join(map(str, gone)) or same),
            "only " + (", ".join(map(str, new)) or same), "columns must be the same"))
        return rep
    if len(a) != len(b):
        rep.differences.append(Difference(name, "(rows)", None, "", str(len(a)), str(len(b)),
                                          "row count must be the same"))
        return rep
    rep.cells = a.size
    for col in a.columns:
        if col in tol.flips:
            continue
        xa, xb = _as_number(a[col]), _as_number(b[col])
        if xa is None or xb is None:
            sa, sb = _texts(a[col]), _texts(b[col])
            for i in np.flatnonzero(sa != sb):
                rep.differences.append(Difference(name, col, int(i), _key(a, int(i)),
                                                  sa[i], sb[i], "text exact"))
            continue
        rtol, atol = tol.of(col)
        bad = np.zeros(len(xa), bool)
        na, nb = np.isnan(xa), np.isnan(xb)
        bad |= na != nb
        both = ~na & ~nb
        inf = both & (np.isinf(xa) | np.isinf(xb))
        bad |= inf & (xa != xb)
        fin = both & ~inf
        allowed = atol + rtol * np.abs(xa)
        with np.errstate(invalid="ignore"):
            err = np.where(fin, np.abs(xb - xa), 0.0)
        over = fin & (err > allowed)
        bad |= over
        with np.errstate(divide="ignore", invalid="ignore"):
            share = np.where(fin & (err > 0), err / np.where(allowed > 0, allowed, np.nan), 0.0)
        share = np.where(np.isnan(share), np.inf, share)  # a difference under a zero tolerance
        if fin.any() and share[fin].max() > rep.worst:
            rep.worst, rep.worst_column = float(share[fin].max()), str(col)
        for i in np.flatnonzero(bad):
            rep.differences.append(Difference(
                name, col, int(i), _key(a, int(i)), _fmt(float(xa[i])), _fmt(float(xb[i])),
                f"rtol {rtol:g}, atol {atol:g}"))
    for col, band in tol.flips.items():
        if col not in a.columns:
            continue
        if band.quantity not in a.columns:
            rep.differences.append(Difference(
                name, band.quantity, None, "", "missing", "missing",
                f"the quantity that decides {col} must be a column"))
            continue
        qa = pd.to_numeric(a[band.quantity], errors="coerce").to_numpy(float)
        qb = pd.to_numeric(b[band.quantity], errors="coerce").to_numpy(float)
        sa, sb = _texts(a[col]), _texts(b[col])
        for i in np.flatnonzero(sa != sb):
            i = int(i)
            if band.holds(qa[i]) and band.holds(qb[i]):
                rep.flipped.append(f"{col}, row {i} ({_key(a, i)}): {sa[i]} -> {sb[i]} "
                                   f"({band.quantity} {float(qa[i])!r} -> {float(qb[i])!r})")
            else:
                rep.differences.append(Difference(
                    name, col, i, _key(a, i), sa[i], sb[i],
                    f"may change only where {band.quantity} is within {band.halfwidth:g} "
                    f"of {band.threshold:g} in both ({float(qa[i])!r}, {float(qb[i])!r})"))
    del rep.differences[limit:]
    return rep


def compare_dirs(committed: str | os.PathLike[str], regenerated: str | os.PathLike[str],
                 names: Iterable[str], *, scorecard_dir: str | os.PathLike[str] | None = None,
                 tolerances: Mapping[str, Tolerance] | None = None) -> list[TableReport]:
    """Compare ``regenerated/NAME.csv`` with the committed ``NAME.csv`` for each name.

    Parameters
    ----------
    committed : path
        The committed tables (``data/derived/tables``).
    regenerated : path
        The folder the tables were rebuilt into (all of them, the scorecard too).
    names : iterable of str
        Tables to compare.
    scorecard_dir : path, optional
        Where the committed ``scorecard.csv`` and ``scorecard.md`` live
        (default: the parent of ``committed``).
    tolerances : mapping, optional
        Default :data:`TOLERANCES`.

    Returns
    -------
    list of TableReport
        One per name; a missing or unreadable file is a difference naming it.
    """
    from .scorecard import markdown

    tolerances = TOLERANCES if tolerances is None else tolerances
    committed, regenerated = Path(committed), Path(regenerated)
    sc_dir = committed.parent if scorecard_dir is None else Path(scorecard_dir)
    reports = []
    for name in names:
        tol = tolerance_of(name, tolerances)
        old = (sc_dir if name == "scorecard" else committed) / f"{name}.csv"
        new = regenerated / f"{name}.csv"
        frames = []
        for label, p in (("committed", old), ("regenerated", new)):
            try:
                frames.append(pd.read_csv(p))
            except (OSError, ValueError, pd.errors.ParserError) as exc:
                frames.append(f"{p}: {type(exc).__name__}: {exc}".splitlines()[0])
        if any(isinstance(f, str) for f in frames):
            rep = TableReport(table=name, kind=tol.kind)
            rep.differences.append(Difference(
                name, "(file)", None, "", frames[0] if isinstance(frames[0], str) else "read",
                frames[1] if isinstance(frames[1], str) else "read", "both files must read"))
            reports.append(rep)
            continue
        rep = compare_tables(name, frames[0], frames[1], tol)
        rep.identical = old.read_bytes() == new.read_bytes()
        if rep.identical:
            rep.worst, rep.worst_column = 0.0, ""
        if name == "scorecard":
            md = sc_dir / "scorecard.md"
            text = md.read_text(encoding="utf-8") if md.is_file() else None
            if text != markdown(frames[0]):
                rep.differences.append(Difference(
                    name, "scorecard.md", None, "", "committed scorecard.md",
                    "markdown() of the committed scorecard.csv",
                    "the committed scorecard.md must be the committed CSV's rendering"))
                rep.identical = False  # the pair of files is not: the CSV alone may be
        reports.append(rep)
    return reports


class BuildError(RuntimeError):
    """A table that could not be rebuilt (the message names the tables and the exit code)."""


def unit_of(name: str) -> str:
    """The build unit of a table: its module, or the table itself if :data:`UNITS` splits it off.

    Tables of one unit share the studies they are built from, so they are built in one
    process (a study cached by one builder is not there yet for the other).
    """
    from . import REGISTRY

    return UNITS.get(name) or REGISTRY.get(name).func.__module__.rpartition(".")[2]


def partition(names: Iterable[str], jobs: int) -> list[list[str]]:
    """Split the tables among ``jobs`` builders, the scorecard left out (it is built last).

    Units (:func:`unit_of`) are dealt heaviest first to the least loaded builder, by
    their measured cold-build seconds (:data:`UNIT_SECONDS`; 1 s if not listed).

    Parameters
    ----------
    names : iterable of str
    jobs : int

    Returns
    -------
    list of list of str
        At most ``jobs`` non-empty groups, each in registration order.
    """
    from . import REGISTRY

    names = [n for n in names if n != "scorecard"]
    order = {n: i for i, n in enumerate(REGISTRY.names())}
    units: dict[str, list[str]] = {}
    for n in names:
        units.setdefault(unit_of(n), []).append(n)
    groups: list[list[str]] = [[] for _ in range(max(1, jobs))]
    load = [0.0] * len(groups)
    for u in sorted(units, key=lambda u: -UNIT_SECONDS.get(u, 1.0)):
        i = int(np.argmin(load))
        groups[i] += units[u]
        load[i] += UNIT_SECONDS.get(u, 1.0)
    return [sorted(g, key=order.__getitem__) for g in groups if g]


def _stderr_fd():
    try:
        return sys.stderr.fileno()
    except (AttributeError, OSError, ValueError):  # a captured stream (tests)
        return None


def rebuild(names: Iterable[str], out: str | os.PathLike[str], *,
            cache_dir: str | os.PathLike[str], jobs: int = 2) -> list[str]:
    """Build tables into ``out`` from the (empty) cache ``cache_dir``, in ``jobs`` processes.

    Each builder is ``python -m mmlib tables NAME ... --out OUT`` with
    ``MMLIB_CACHE_DIR=cache_dir``; they run at the same time, then the
    scorecard (if asked for) is built from what they cached.  Their progress
    goes to standard error.

    Parameters
    ----------
    names : iterable of str
    out, cache_dir : path
    jobs : int, default 2

    Returns
    -------
    list of str
        The tables built.

    Raises
    ------
    BuildError
        If a builder fails (its own error line is on standard error above).
    """
    names = list(names)
    out, cache_dir = Path(out), Path(cache_dir)
    out.mkdir(parents=True, exist_ok=True)
    cache_dir.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, MMLIB_CACHE_DIR=str(cache_dir.resolve()))
    env.setdefault("MPLBACKEND", "Agg")
    stages = [partition(names, jobs)] + ([[["scorecard"]]] if "scorecard" in names else [])
    for stage in stages:
        _run_builders(stage, ["--out", str(out)], env)
    return names


def _run_builders(groups: list[list[str]], args: list[str], env: dict) -> None:
    """Run ``python -m mmlib tables GROUP... ARGS`` for every group at once and wait for all.

    Each builder gets one BLAS thread unless ``env`` says otherwise, as make sets: two
    builders and their worker processes share the cores, and idle OpenBLAS threads spin
    (20 min instead of 11 on 2 cores).  Their progress goes to standard error.

    Raises
    ------
    BuildError
        Naming every builder that failed and its exit code.
    """
    env = dict(env)
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        env.setdefault(var, "1")
    procs = [(g, subprocess.Popen([sys.executable, "-m", "mmlib", "tables", *g, *args],
                                  env=env, stdout=_stderr_fd()))
             for g in groups]
    failed = [(g, p.wait()) for g, p in procs]
    failed = [(g, rc) for g, rc in failed if rc != 0]
    if failed:
        raise BuildError("; ".join(f"building {', '.join(g)} failed (exit {rc})"
                                   for g, rc in failed))


def build_in_processes(names: Iterable[str], jobs: int = 2) -> dict[str, pd.DataFrame]:
    """Build tables in ``jobs`` processes that share the cache, and return them.

    The tables of :func:`partition` are built by ``python -m mmlib tables NAME ...
    --frames-to DIR`` processes at the same time (each pickles its frames to a scratch
    folder, read back here); the scorecard, which quotes the others through the cache, and
    any table that a fresh ``import mmlib.results`` does not register (a test's own
    registry), are left to the caller, who builds them after.  This is how ``python -m
    mmlib tables`` uses both cores: the studies are cached to disk
    (:mod:`mmlib.cache`), so the caller's later builds read what the builders computed.

    Parameters
    ----------
    names : iterable of str
    jobs : int, default 2

    Returns
    -------
    dict
        ``{name: DataFrame}`` of the tables the builders made.

    Raises
    ------
    BuildError
        If a builder fails (its own one-line error is on standard error above).
    """
    from . import MODULES
    from .registry import REGISTRY

    own = {f"{__package__}.{m}" for m in MODULES}
    names = [n for n in names if n != "scorecard" and REGISTRY.get(n).func.__module__ in own]
    groups = partition(names, jobs)
    if len(groups) < 2:
        return {}
    with tempfile.TemporaryDirectory(prefix="mmlib-tables-") as tmp:
        _run_builders(groups, ["--frames-to", tmp], dict(os.environ))
        return {n: pd.read_pickle(Path(tmp) / f"{n}.pkl") for g in groups for n in g}


#: A cell whose committed magnitude is below this share of its column's largest
#: (``scale="max"``) or of its median magnitude (``scale="median"``, for a column of
#: many units, the scorecard's) counts as *tiny* in :func:`measure`: a value near
#: zero (an r² of 0.01, a pole at zero, a residual of 1e-11), whose difference is
#: measured absolutely.
TINY = {"max": 1e-3, "median": 1e-6}


def measure(committed: pd.DataFrame, regenerated: pd.DataFrame,
            absolute: Iterable[str] = (), scale: str = "max") -> dict[str, tuple[float, float]]:
    """The cross-machine difference of each numeric column that differs.

    For each column: ``(rel, abs)`` -- the largest relative difference over the
    cells whose committed magnitude is at least :data:`TINY` ``[scale]`` of the
    column's largest (or median) magnitude, and the largest absolute difference
    over the others.

    Parameters
    ----------
    committed, regenerated : pandas.DataFrame
        Two versions of one table, same shape and columns.
    absolute : iterable of str
        Columns measured absolutely throughout (every cell counts as tiny):
        quantities that are zero in exact arithmetic up to rounding, such as the
        largest real part of a marginally stable loop.
    scale : {"max", "median"}
        What a cell is tiny against (see :data:`TINY`).

    Returns
    -------
    dict of str to (float, float)
        Only the columns with a nonzero difference.
    """
    absolute = set(absolute)
    out = {}
    for col in committed.columns:
        xa, xb = _as_number(committed[col]), _as_number(regenerated[col])
        if xa is None or xb is None:
            continue
        fin = np.isfinite(xa) & np.isfinite(xb)
        xa, xb = xa[fin], xb[fin]
        err = np.abs(xb - xa)
        if not (err > 0).any():
            continue
        mag = np.abs(xa)
        nz = mag[mag > 0]
        ref = (0.0 if not nz.size else nz.max() if scale == "max" else np.median(nz))
        big = ((mag >= TINY[scale] * ref) & (mag > 0) if col not in absolute
               else np.zeros(len(xa), bool))
        rel = float((err[big] / mag[big]).max()) if big.any() else 0.0
        ab = float(err[~big].max()) if (~big).any() else 0.0
        out[str(col)] = (rel, ab)
    return out


def tolerance_from(measured: Mapping[str, tuple[float, float]], *, margin: float = MARGIN
                   ) -> dict[str, tuple[float, float]]:
    """Per-column ``(rtol, atol)`` that cover ``margin`` times the measured differences.

    Each is ``margin`` times the measurement rounded up to one significant digit
    (:func:`mmlib.testing.round_up`); ``rtol`` is at least 1e-9, the closed-form
    bound.
    """
    from ..testing import round_up

    return {c: (max(1e-9, round_up(margin * r)), round_up(margin * a))
            for c, (r, a) in measured.items()}


def _tolerances() -> dict[str, Tolerance]:
    out = {}
    for name, spec in _SPEC.items():
        cols = tolerance_from(MEASURED.get(name, {}))
        numerical = any(r > 1e-9 for r, _ in cols.values()) or name in _FLIPS
        out[name] = Tolerance(kind="numerical" if numerical else "closed form",
                              columns=cols, flips=_FLIPS.get(name, {}), reason=spec)
    return out


def tolerance_of(name: str, tolerances: Mapping[str, Tolerance] | None = None) -> Tolerance:
    """The :class:`Tolerance` of table ``name`` (KeyError naming it if none is stated)."""
    tolerances = TOLERANCES if tolerances is None else tolerances
    try:
        return tolerances[name]
    except KeyError:
        raise KeyError(f"table {name!r} has no tolerance in mmlib.results.check.TOLERANCES; "
                       "state whether it is closed form or a simulation") from None


#: Tables built in a unit other than their module's (:func:`unit_of`): the loss budget's
#: simulated records share no study with the other test-bed tables; the structural-damping
#: comparison of notebook 08's LAURA-SARA results reads the ``beyond`` studies (without
#: damping) beside their damped runs, so it is built where they are.
UNITS: dict[str, str] = {"testbed_loss_budget": "testbed_budget.loss_budget",
                         "structural_beyond": "beyond", "structural_beyond_bound": "beyond"}

#: Seconds each unit took in one cold two-builder ``python -m mmlib tables`` on 2 cores
#: (2026-12-18, after the compiled test-bed loop): used only to balance :func:`partition`.
UNIT_SECONDS: dict[str, float] = {
    "beyond": 320.0, "testbed_budget": 240.0, "testbed_budget.loss_budget": 206.0,
    "testbed_filters": 68.0, "ch6": 42.0, "ch5": 27.0, "structural": 9.0, "ch3": 5.0,
    "appc": 1.0, "ch7": 1.0,
}

#: The largest cross-machine difference of each column that differed, ``{table: {column:
#: (rel, abs)}}`` (:func:`measure`), between the committed tables (written on an Intel machine)
#: and a cold rebuild on an AMD EPYC (AVX2), numpy 2.4.6 with its OpenBLAS, on 2026-12-17.
#: Columns not listed were identical.
MEASURED: dict[str, dict[str, tuple[float, float]]] = {
    "table_2_5": {
        "mode1_hz": (1.1e-16, 0.0),
        "zeta1": (1.8e-15, 0.0),
        "zeta2": (2.5e-16, 0.0),
        "mode1_se_hz": (4.3e-15, 0.0),
        "mode2_se_hz": (2.4e-15, 0.0),
        "decay1_per_s": (1.7e-15, 0.0),
        "decay2_per_s": (1.8e-16, 0.0),
    },
    "table_2_6": {
        "rigid_hz": (2.2e-10, 0.0),
        "rigid_error_pct": (2.5e-09, 0.0),
        "compliant_hz": (7.2e-11, 0.0),
        "compliant_error_pct": (1.2e-09, 0.0),
        "rigid_error_vs_thesis_pct": (2.7e-09, 0.0),
        "compliant_error_vs_thesis_pct": (1.2e-09, 0.0),
    },
    "table_3_1": {
        "freq_hz": (1.7e-11, 0.0),
        "x_S0": (1.3e-11, 0.0),
        "y_S0": (5.3e-12, 0.0),
        "theta_S0": (2.6e-12, 0.0),
    },
    "appendix_b": {
        "k_r_numeric": (3.7e-05, 0.0),
        "c_r_numeric": (1.2e-05, 0.0),
        "min_damping_ratio": (2.5e-08, 0.0),
        "slowest_decay_analytic_per_s": (2.9e-05, 0.0),
        "slowest_decay_numeric_per_s": (0.0022, 0.0),
    },
    "gains_examples": {
        "p": (1.4e-11, 2.5e-13),
        "d": (7.2e-12, 3.3e-19),
    },
    "kappa_checks": {
        "kappa_eig": (2.3e-14, 0.0),
        "kappa_fit": (9.4e-10, 0.0),
        "kappa_stderr": (1.7e-08, 4.2e-14),
        "fit_r2": (5.3e-16, 0.0),
        "rel_fit": (1.1e-06, 4.4e-10),
    },
    "prediction_maps": {
        "cm": (5.9e-15, 0.0),
        "adm": (3.3e-15, 0.0),
        "mim": (3.5e-11, 0.0),
        "cm_norm": (1.3e-15, 0.0),
        "adm_norm": (2.2e-15, 0.0),
        "mim_norm": (5.3e-11, 0.0),
    },
    "fig_5_2": {
        "kappa_per_s": (6.8e-12, 8e-14),
        "kappa_fit_per_s": (2.9e-08, 4.9e-10),
        "kappa_fit_stderr_per_s": (1.8e-06, 7.7e-13),
        "fit_r2": (1.6e-09, 0.0),
    },
    "fig_5_3": {
        "freq_change": (7.3e-11, 9.5e-15),
    },
    "fig_5_4": {
        "value": (1.5e-14, 0.0),
    },
    "fig_5_5": {
        "r2": (6.5e-13, 0.0),
    },
    "fig_5_6": {
        "mode_shape_error": (8.4e-11, 0.0),
    },
    "fig_5_8_to_5_10": {
        "kappa_per_s": (1.1e-11, 2.5e-14),
        "kappa_fit_per_s": (4.8e-09, 1.3e-12),
        "kappa_fit_stderr_per_s": (2.1e-08, 1e-13),
        "fit_r2": (4.5e-13, 0.0),
    },
    "fig_5_11": {
        "freq_change": (6e-12, 0.0),
    },
    "fig_5_12": {
        "r2": (7.5e-14, 3.9e-18),
    },
    "fig_5_13_to_5_15": {
        "value": (3.3e-15, 0.0),
    },
    "fig_5_16": {
        "mode_shape_error": (1.2e-09, 0.0),
    },
    "ols_alternatives": {
        "kappa_per_s": (2.8e-12, 1.1e-14),
    },
    "table_6_2": {
        "x_S0": (7e-12, 0.0),
        "y_S0": (1.8e-12, 0.0),
        "theta_S0": (1.8e-12, 0.0),
    },
    "stiffness_6_1_to_6_4": {
        "k_xy": (1.9e-16, 0.0),
        "k_yy": (6.9e-16, 0.0),
        "k_ytheta": (1.2e-15, 0.0),
        "k_thetatheta": (1e-15, 0.0),
        "khat_1": (3.2e-16, 9.1e-13),
        "khat_2": (1.9e-15, 0.0),
        "condition_number": (0.0, 9.9e-14),
    },
    "dominant_mode_change": {
        "omega_locked": (2.4e-11, 0.0),
        "omega_gains": (2.6e-11, 0.0),
        "frac_change": (1e-08, 0.0),
        "shape_error": (6.8e-09, 0.0),
        "frac_change_pd": (3.9e-08, 2.2e-11),
        "kappa_eig": (1.4e-09, 0.0),
    },
    "fig_6_4_6_5": {
        "kappa_per_s": (1.4e-08, 0.0),
        "kappa_stderr": (1.7e-08, 0.0),
        "fit_r2": (2.2e-13, 0.0),
    },
    "fig_6_7_to_6_9": {
        "value": (7e-11, 0.0),
    },
    "fig_6_10": {
        "r2": (8.1e-09, 1.6e-11),
        "r2_with_saturated": (8.1e-09, 1.6e-11),
    },
    "pped_other_experiments": {
        "kappa_per_s": (1.7e-09, 0.0),
        "fit_r2": (3.9e-13, 0.0),
        "kappa_grid_per_s": (1.4e-08, 0.0),
        "grid_mean_kappa_per_s": (2.5e-10, 0.0),
    },
    "fig_6_6_readings": {
        "ols_max_change_pct": (5.4e-13, 0.0),
        "laura_sara_m15_max_change_pct": (7.3e-11, 0.0),
        "laura_sara_60_max_change_pct": (5.7e-11, 0.0),
        "ols_centre_change_pct": (5.4e-13, 0.0),
        "laura_sara_centre_change_pct": (5.7e-11, 0.0),
    },
    "fig_6_6_absorber": {
        "m_a_min": (6.9e-12, 0.0),
        "m_a_mean": (8.7e-14, 0.0),
        "m_a_max": (1.4e-12, 0.0),
        "split_max_pct": (7e-13, 0.0),
        "change_max_pct": (3.2e-11, 0.0),
        "r_change_vs_split": (4.4e-11, 0.0),
    },
    "ch6_predicted": {
        "kappa_per_s": (2e-09, 2.4e-12),
        "kappa_fit_per_s": (1.3e-09, 7.5e-14),
        "fit_r2": (1.1e-12, 0.0),
    },
    "ch6_surface_comparison": {
        "records": (8.1e-09, 1.6e-11),
        "predicted_poles": (3.9e-10, 1.2e-12),
        "predicted_fit": (5.9e-10, 1.3e-12),
    },
    "truncated_centre": {
        "kappa_centre_per_s": (1.7e-10, 0.0),
        "kappa_peak_per_s": (4e-10, 0.0),
        "share": (3.3e-10, 0.0),
        "freq_change_centre_pct": (3.2e-11, 0.0),
    },
    "full_matrix_stability": {
        "design_max_real_per_s": (0.0, 2.6e-06),
        "truth_max_real_per_s": (6.8e-05, 0.0),
        "truth_kappa_per_s": (6.8e-05, 0.0),
        "discrete_spectral_radius": (2.3e-11, 0.0),
        "delay_margin_continuous_ms": (3e-08, 0.0),
        "delay_margin_discrete_ms": (7.3e-08, 1.1e-12),
    },
    "testbed_loss_budget": {
        "peak_kappa_per_s": (6.6e-05, 0.0),
        "mean_kappa_per_s": (0.00018, 0.0),
        "r2_adm": (0.011, 8.8e-05),
        "r2_mim": (0.017, 0.0),
    },
    "calibration_band": {
        "table_2_5_rms_pct": (0.00012, 0.0),
        "table_2_5_max_pct": (0.013, 0.0),
        "c_air_bearing": (3.6e-05, 0.0),
        "residual_I_mode1_pct": (0.082, 0.0),
        "residual_I_mode2_pct": (0.04, 0.0),
        "residual_II_mode1_pct": (0.024, 0.0),
        "residual_II_mode2_pct": (0.32, 0.0),
        "residual_III_mode1_pct": (0.16, 0.0),
        "residual_III_mode2_pct": (0.019, 0.0),
        "residual_IV_mode1_pct": (0.013, 0.0),
        "residual_IV_mode2_pct": (0.034, 0.0),
        "im_peak_m15_per_s": (0.0025, 0.0),
        "im_mean_m15_per_s": (0.0036, 0.0),
        "r2_adm_im_m15": (0.00071, 0.0),
        "r2_mim_im_m15": (0.001, 0.0),
        "im_peak_60_per_s": (0.0017, 0.0),
        "im_mean_60_per_s": (0.0036, 0.0),
        "r2_adm_im_60": (0.001, 0.0),
        "r2_mim_im_60": (0.001, 0.0),
        "im_surfaces_r2": (0.00083, 0.0),
        # issue 25's wider family (added 2026-12-18, not measured on a second machine): the
        # P-PED means as the IM means above; the fitted values of the same re-fits (the
        # re-fit of the adopted set moved k_coupler_sara by 0.6 %, test_testbed), 5 % allowed;
        # the near-rigid root couplers (3.9e5-1.5e6 Nm/rad) lie on flat directions of the
        # objective and may move by their own size; a count of averages within rounding by one
        "pped_mean_m15_per_s": (0.0036, 0.0),
        "pped_mean_60_per_s": (0.0036, 0.0),
        "table_2_5_n_within_rounding": (0.0, 1.0),
        "fit_k_coupler_shoulder": (1.0, 0.0),
        "fit_k_coupler_elbow_out": (1.0, 0.0),
        **{f"fit_{f}": (0.05, 0.0) for f in (
            "k_coupler_elbow_in", "k_coupler_sara", "sara0_cg_lateral", "sara_arm_cg_shift",
            "k_lock_sara", "kg_scale", "link_E_scale", "link_thickness_scale")},
    },
    # not measured across machines: the differences full_matrix_stability measured for the
    # same calibrated truth model in the same discrete loop (kappa 6.8e-5, radii 2.3e-11)
    "rate_filter_options": {
        "pped_kappa_mean_per_s": (6.8e-05, 0.0),
        "im_kappa_mean_per_s": (6.8e-05, 0.0),
        "hold_doubled_radius_max": (2.3e-11, 0.0),
        "hold_doubled_high_radius_max": (2.3e-11, 0.0),
    },
    "pped_special_configurations": {
        "stiff_share": (1.8e-14, 0.0),
        "kappa_diagonal_per_s": (4.8e-09, 2.4e-12),
        "kappa_full_per_s": (3.3e-09, 3.8e-12),
        "kappa_undecoupled_per_s": (1.1e-08, 1.7e-12),
        "truth_kappa_per_s": (5.6e-05, 0.0),
        "discrete_spectral_radius": (2.3e-13, 0.0),
    },
    "strain_energy_reconstruction": {
        "V_err_median_pct": (8.9e-06, 0.0),
        "V_err_max_pct": (2.5e-07, 0.0),
        "kappa_truth_per_s": (1.4e-09, 0.0),
        "kappa_gauges_per_s": (3.5e-09, 0.0),
        "kappa_err_pct": (2.6e-05, 0.0),
    },
    "regeneration_ensemble": {
        "value": (0.0, 1e-09),
        "difference": (8.3e-06, 3.8e-06),
    },
    "regeneration_sensitivity": {
        "spread": (5e-08, 0.0),
        "spread_median": (8.4e-06, 1.2e-07),
        "derived_tolerance": (5e-08, 0.0),
        "gain_error_min": (9.4e-06, 3.1e-06),
        "gain_error_max": (1.2e-06, 0.0),
    },
    "appendix_c": {
        "exact_hz": (1.3e-10, 0.0),
        "reduced_hz": (1.6e-12, 0.0),
        "rel_error": (4e-07, 1.3e-10),
    },
    "appendix_c_sweep": {
        "exact_hz": (4.9e-12, 0.0),
        "reduced_hz": (4.5e-13, 0.0),
        "rel_error": (3.1e-08, 0.0),
    },
    "zeta_sweep": {
        "zeta": (6.3e-12, 0.0),
        "mu_eff": (1.3e-11, 1.7e-18),
        "zeta_den_hartog": (6.3e-12, 0.0),
        "kappa_per_s": (2.6e-09, 5.7e-12),
        # added 2026-12-18, not yet measured on a second machine: peaks of the exact release
        # with the same gains whose eigenvalue kappa is above, so kappa_per_s's difference is
        # carried over to them
        "peak_excursion_rad": (2.6e-09, 5.7e-12),
        "peak_rate_rad_per_s": (2.6e-09, 5.7e-12),
    },
    "im_retuning": {
        "kappa_fixed_per_s": (1.3e-09, 1.8e-14),
        "kappa_fixed_point_per_s": (9.1e-10, 2e-14),
        "fixed_point_scale": (1.5e-10, 0.0),
        "kappa_oracle_scale_per_s": (4.4e-10, 6.4e-15),
        "kappa_designed_th_per_s": (4.8e-07, 3e-14),
        "kappa_online_per_s": (6.9e-07, 4.4e-15),
        "online_final_scale": (7.6e-10, 0.0),
        # added 2026-12-18, not yet measured on a second machine: a fit of a simulated release
        # (as kappa_designed_th_per_s) and modal strain shares of the designed gains (as
        # kappa_fixed_per_s), whose measured differences are carried over
        "kappa_designed_fit_window_per_s": (4.8e-07, 3e-14),
        "first_mode_share_release": (1.3e-09, 1.8e-14),
        "first_mode_share_fit_start": (1.3e-09, 1.8e-14),
        "first_mode_share_fit_end": (1.3e-09, 1.8e-14),
        "first_mode_share_ch6_release": (1.3e-09, 1.8e-14),
    },
    "damping_bound": {
        # exact evaluations of given gains, measured
        "kappa_im_per_s": (1.3e-09, 3.6e-12),
        "kappa_im_slowest_per_s": (1.3e-09, 3.6e-12),
        "kappa_pped_per_s": (4e-09, 8.3e-13),
        "kappa_pped_a_per_s": (3.2e-12, 5.2e-14),
        "kappa_pped_b_per_s": (8.9e-12, 5.8e-14),
        "kappa_pped_a_full_per_s": (4.4e-13, 2e-15),
        "kappa_pped_b_full_per_s": (5.5e-12, 0.0),
        # the same evaluations by the slowest-strain rule and the exact releases' peak
        # torques: not measured on a second machine, the measured kappa_im_slowest_per_s and
        # csd_methods' torque_budget_Nm carried over
        "kappa_pped_slowest_per_s": (4e-09, 8.3e-13),
        "kappa_pped_a_slowest_per_s": (1.3e-09, 3.6e-12),
        "kappa_pped_b_slowest_per_s": (1.3e-09, 3.6e-12),
        "kappa_pped_a_full_slowest_per_s": (1.3e-09, 3.6e-12),
        "kappa_pped_b_full_slowest_per_s": (1.3e-09, 3.6e-12),
        "torque_budget_Nm": (3.3e-11, 0.0),
        "pped_torque_ratio": (3.3e-11, 0.0),
        "pped_a_torque_ratio": (3.3e-11, 0.0),
        "pped_b_torque_ratio": (3.3e-11, 0.0),
        "pped_a_full_torque_ratio": (3.3e-11, 0.0),
        "pped_b_full_torque_ratio": (3.3e-11, 0.0),
        # the search's results: not measured on a second machine; the cross-machine spread of
        # the first-mode compass search this one replaced (6 %, 2 of 990 rows in another local
        # optimum) carried over
        "kappa_best_per_s": (0.058, 1.7e-14),
        "kappa_best_first_mode_per_s": (0.058, 1.7e-14),
        "best_torque_ratio": (0.058, 1.7e-14),
        "search_spread": (0.058, 1.7e-14),
        "polish_gain": (0.058, 1.7e-14),
        "im_fraction": (0.058, 8.7e-14),
        "pped_fraction": (0.058, 1.5e-12),
        "pped_a_fraction": (0.058, 3.9e-15),
        "pped_b_fraction": (0.058, 0.0),
        "pped_a_full_fraction": (0.058, 9.7e-16),
        "pped_b_full_fraction": (0.058, 0.0),
        "kappa_coupled_per_s": (0.058, 1.7e-14),
        "kappa_coupled_first_mode_per_s": (0.058, 1.7e-14),
        "coupled_torque_ratio": (0.058, 1.7e-14),
        "decentralised_fraction": (0.058, 1.7e-14),
        "plant_margin": (0.12, 0.12),  # a difference of two results of the search (above)
    },
    "configuration_choice": {
        "kappa_pick_per_s": (3.4e-10, 7.4e-13),
        "kappa_best_per_s": (1.1e-10, 0.0),
        "regret": (3.4e-10, 0.0),
    },
    "csd_methods": {
        "kappa_per_s": (1.1e-09, 1.2e-12),
        "gain": (1.2e-16, 2.8e-17),
        "peak_torque_Nm": (0.0049, 1.1e-10),
        "torque_budget_Nm": (3.3e-11, 0.0),
        # added 2026-12-18 with the total-torque budget, not yet measured on a second
        # machine: set by the same bisection as peak_torque_Nm, so its measured difference
        # is carried over to them (the rows of the measured information, the same bisection
        # on the plant-plus-observer loop, likewise)
        "scale": (0.0049, 1.1e-10),
        "peak_excursion_rad": (0.0049, 1.1e-10),
        "peak_rate_rad_per_s": (0.0049, 1.1e-10),
    },
    "csd_methods_r2": {
        "r2": (3e-10, 4.2e-13),
    },
    "csd_observer_sensitivity": {
        # added 2026-12-18, not measured on a second machine: csd_methods' columns carried
        # over (its measured rows, the same bisection on the plant-plus-observer loop)
        "kappa_per_s": (1.1e-09, 1.2e-12),
        "scale": (0.0049, 1.1e-10),
        "kappa_ideal_per_s": (1.1e-09, 1.2e-12),
    },
    # the structural-damping study (added 2026-12-18, not measured on a second machine):
    # ch6_predicted's measured eigenvalue and fit differences carried over (the same plants,
    # gains and fits), with an absolute 1e-10 1/s on every kappa for the poles near zero (the
    # marginal slow poles, whose kappa is at rounding level) and 1e-12 on the energy shares
    "structural_damping": {"kappa_per_s": (2e-09, 1e-10), "kappa_slowest_per_s": (2e-09, 1e-10)},
    "structural_damping_means": {c: (2e-09, 1e-10) for c in (
        "mean_kappa_per_s", "median_kappa_per_s", "mean_kappa_slowest_per_s",
        "median_kappa_slowest_per_s", "max_kappa_slowest_per_s")},
    "structural_damping_ratios": {"zeta": (1e-09, 1e-12)},
    "structural_slow_mode": {"slow_kappa_per_s": (2e-09, 1e-10),
                             "first_kappa_per_s": (2e-09, 1e-10),
                             **{f"{w}_{e}_share_{p}": (1e-09, 1e-12)
                                for w in ("slow", "first") for e, parts in (
                                    ("strain", ("link1", "link2", "shoulder", "elbow")),
                                    ("kinetic", ("SARA0", "SARA1", "SARA2", "SARA3", "link1",
                                                 "link2", "LAURA_joints")))
                                for p in parts},
                             "release_strain_ratio_ch6": (1e-09, 1e-12),
                             "release_strain_ratio_08": (1e-09, 1e-12)},
    "structural_release": {"kappa_per_s": (2e-09, 1e-10), "kappa_slowest_per_s": (2e-09, 1e-10),
                           "kappa_fit_per_s": (1.3e-09, 1e-10),
                           "kappa_fit_stderr_per_s": (1.3e-09, 1e-10), "fit_r2": (1.1e-12, 0.0),
                           "first_mode_share_fit_start": (1e-09, 1e-12),
                           "first_mode_share_fit_end": (1e-09, 1e-12)},
    # notebook 08's LAURA-SARA results without and with structural damping (added 2026-12-18,
    # not measured on a second machine): means of the columns above, so the largest
    # measured difference of what they summarise is carried over -- csd_methods' bisection
    # (0.0049) for the comparison, the search's spread (0.058) for the best PD found
    "structural_beyond": {"value_none": (0.0049, 1.1e-10), "value_damped": (0.0049, 1.1e-10)},
    "structural_beyond_bound": {"value_none": (0.058, 1.7e-14),
                                "value_damped": (0.058, 1.7e-14)},
    "scorecard": {
        "reproduced": (0.0025, 2.9e-12),
        "rel_diff": (0.0, 9.4e-05),
    },
}

#: Classifications that may change where their quantity is rounding-level (see :class:`Band`):
#: full P-PED's double zero pole has real parts up to 3e-6 1/s on either side of zero (measured
#: 2.6e-6 apart between the two machines), 1e-8 of the largest pole.
_FLIPS: dict[str, dict[str, Band]] = {
    "full_matrix_stability": {"design_stable": Band("design_max_real_per_s", 0.0, 1e-5)},
    # the best decentralised PD found: which plant's search won, and whether the best sits at
    # IM's torque, may change where the search's own spread (6 %, carried over above) reaches
    # the decision: the two plants' bests within 12 % of each other (each may move 6 %), the
    # torque ratio within 6 % of the at-the-limit threshold 0.99
    "damping_bound": {"best_plant": Band("plant_margin", 0.0, 0.12),
                      "best_at_torque_limit": Band("best_torque_ratio", 0.99, 0.06)},
}

#: Columns measured absolutely (:func:`measure`'s ``absolute``), and the scorecard's scale.
ABSOLUTE: dict[str, tuple[str, ...]] = {"full_matrix_stability": ("design_max_real_per_s",),
                                        "scorecard": ("rel_diff",)}
SCALE: dict[str, str] = {"scorecard": "median"}

#: Why each table's tolerance is what it is (every registered table has one).
_SPEC: dict[str, str] = {
    'table_2_5': 'eq. 2.5 fits of the impact records (a fixed nonlinear least squares on fixed data)',
    'table_2_6': 'eigenvalues of the locked models (differences of 2e-10 relative); the percentage errors amplify them by f / (f - f_measured)',
    'table_3_1': 'eigenvectors of the complete and Guyan-reduced models',
    'eq_3_25': 'a formula',
    'appendix_b': "the numerical max-min optimum of Appendix B is an optimiser's (Nelder-Mead): its last digits move by up to 4e-5 and the slowest decay at it by 2e-3",
    'gains_examples': 'gain matrices from eigenvectors and small solves; entries that are zero in exact arithmetic differ by 3e-13 (atol)',
    'kappa_checks': 'the strain-energy fits of simulated releases (kappa_fit, its stderr, rel_fit)',
    'prediction_maps': 'modal quantities of the design model',
    'fig_5_2': 'the strain-energy fits of the simulated VS releases (kappa_fit, stderr, r2)',
    'fig_5_3': 'differences of nearly equal eigenfrequencies',
    'fig_5_4': 'modal quantities',
    'fig_5_5': 'r2 of maps against eigenvalue kappa',
    'fig_5_6': 'eigenvector differences',
    'fig_5_8_to_5_10': 'the strain-energy fits of the simulated OLS releases (the eigenvalue kappa itself within 3e-11)',
    'fig_5_11': 'differences of nearly equal eigenfrequencies',
    'fig_5_12': 'r2 of maps against kappa',
    'fig_5_13_to_5_15': 'modal quantities',
    'fig_5_16': 'eigenvector differences (1.2e-9 measured)',
    'ols_alternatives': 'eigenvalue kappa',
    'table_6_2': 'eigenvectors',
    'stiffness_6_1_to_6_4': 'Guyan reduction and condition numbers',
    'dominant_mode_change': "differences of nearly equal frequencies and mode shapes (relative change of 1e-3 carries the eigen-solver's 1e-11 as 1e-8)",
    'fig_6_4_6_5': 'the kappa fits of the deployment records (an iterative fit of records whose last digits depend on the CPU, issue 20)',
    'fig_6_7_to_6_9': 'modal quantities',
    'fig_6_10': "r2 against the records' kappa fits",
    'pped_other_experiments': 'the kappa fits of the deployment records',
    'fig_6_6_readings': 'eigenfrequency changes',
    'fig_6_6_absorber': 'modal mass ratios',
    'ch6_predicted': 'eigenvalue kappa and fits of simulated releases',
    'structural_damping': 'eigenvalue kappa of LAURA-SARA with and without structural damping (mmlib.damping)',
    'structural_damping_means': 'means and medians of structural_damping',
    'structural_damping_ratios': 'damping ratios of the SARA-locked modes under each damping reading (closed form of the eigenvalues)',
    'structural_slow_mode': "IM's slowest strain-carrying pole: frequency, kappa, energy shares, class",
    'structural_release': 'fits of simulated releases with and without structural damping',
    'structural_beyond': "means of notebook 08's LAURA-SARA studies (eigenvalue kappa, fits, bisections) without and with structural damping",
    'structural_beyond_bound': 'means of the best decentralised PD search without and with structural damping (a search: its spread)',
    'ch6_surface_comparison': "r2 and means of the records' kappa fits",
    'truncated_centre': "the records' kappa fits (4e-10 measured)",
    'full_matrix_stability': "the truth model is the calibrated one (an optimiser's fit, issue 20): its poles and kappa move by 7e-5; design_max_real_per_s of full P-PED is a rounding-level real part of a double zero pole (absolute, 3e-6 measured), and design_stable flips with it",
    'testbed_loss_budget': "the calibrated truth model (an optimiser's fit) and simulated records",
    'calibration_band': "each row is an optimiser's calibration (ALTERNATIVES and issue 25's wider family): its residuals move by up to 0.3 of themselves (the flat directions of issue 20's band); fitted near-rigid couplers lie on flat directions",
    'pped_special_configurations': "the calibrated truth model's kappa (an optimiser's fit)",
    'strain_energy_reconstruction': 'simulated records of the calibrated truth model',
    'rate_filter_options': "eigenvalues of the discrete loop of the calibrated truth model (an optimiser's fit): full_matrix_stability's measured differences of the same kappa and radii; delays and rate noise are formulas; shares and the hold's zeta limit count verdicts far from the unit circle",
    'regeneration_ensemble': 'differences of regenerated records (simulations)',
    'regeneration_sensitivity': 'spreads of the jitter ensemble (simulations)',
    'appendix_c': "relative errors of nearly equal frequencies (an error of 1e-4 carries the eigen-solver's 1e-11 as 4e-7)",
    'appendix_c_sweep': 'relative errors of nearly equal frequencies',
    'conclusions': 'text quoting the tables',
    'zeta_sweep': 'eigenvalue kappa over a fine zeta grid',
    'den_hartog_check': 'formulas',
    'im_retuning': 'the online-retuning simulations and the fixed-point iteration',
    'damping_bound': "the best found is an optimiser's search (multi-start compass search, Nelder-Mead polish, torque limit): a machine's rounding can end it in another local optimum (kappa_best_per_s, the fractions of it, the coupled reference)",
    'configuration_choice': 'picks and regret from eigenvalue kappa',
    'csd_methods': 'peak torques of simulated releases and the gains, scales, excursions and rates their bisection sets (5e-3)',
    'csd_methods_r2': 'r2 against eigenvalue kappa',
    'csd_observer_sensitivity': "csd_methods' measured rows over the filter's process noise: the scales the torque bisection sets (5e-3)",
    'scorecard': "quotes every table: reproduced values carry their tables' differences (2.5e-3 relative: the calibration band); rel_diff is absolute (values near zero); verdicts, notes and claim keys exact",
}

#: The tolerance of every registered table: ``MARGIN`` times :data:`MEASURED`, rounded up
#: (:func:`tolerance_from`); "closed form" where every column holds 1e-9.
TOLERANCES: dict[str, Tolerance] = _tolerances()
