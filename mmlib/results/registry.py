"""The registry of derived tables behind ``python -m mmlib tables``.

A derived table is a zero-argument function that returns a
:class:`pandas.DataFrame`, registered under a name with :func:`register`::

    from mmlib.results.registry import register

    @register("modal_frequencies", description="Natural frequencies of LAURA-SARA")
    def modal_frequencies():
        ...
        return df

:func:`write` builds tables and writes them to ``data/derived/tables/NAME.csv``
(atomically, via :mod:`mmlib.io`), so every CSV under ``data/derived/tables``
can be regenerated with one command.

This module imports nothing of the tables it holds: the chapter modules of
:mod:`mmlib.results` register themselves when :mod:`mmlib.results` imports
them, in the explicit order of :data:`mmlib.results.MODULES`.

Tests replace the registry with a fresh one::

    monkeypatch.setattr(registry, "REGISTRY", registry.Registry())
"""

from __future__ import annotations

import os
import re
import sys
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO, TypeVar

import pandas as pd

from .. import paths
from ..io import ensure_writable_dir, write_csv_atomic, write_text_atomic

__all__ = [
    "Registry",
    "REGISTRY",
    "TableSpec",
    "UnknownTableError",
    "available",
    "build",
    "read",
    "describe",
    "register",
    "write",
]

_NAME_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")

TableFunc = Callable[[], pd.DataFrame]
F = TypeVar("F", bound=TableFunc)


class UnknownTableError(KeyError):
    """A table name that is not registered.

    Parameters
    ----------
    names : str or list of str
        The unknown name(s).
    available : list of str
        The registered names, in registration order.

    Attributes
    ----------
    names : list of str
    available : list of str
    """

    def __init__(self, names: str | list[str], available: list[str]) -> None:
        self.names = [names] if isinstance(names, str) else list(names)
        self.available = list(available)
        super().__init__(self.message)

    @property
    def message(self) -> str:
        """Human-readable message, ``unknown table 'x'; available: a, b``."""
        quoted = ", ".join(repr(n) for n in self.names)
        noun = "table" if len(self.names) == 1 else "tables"
        avail = ", ".join(self.available) if self.available else "(none)"
        return f"unknown {noun} {quoted}; available: {avail}"

    def __str__(self) -> str:  # KeyError would repr() the message
        return self.message


@dataclass(frozen=True)
class TableSpec:
    """A registered table.

    Attributes
    ----------
    name : str
        Registry name; also the CSV file stem.
    func : callable
        Zero-argument function returning a :class:`pandas.DataFrame`.
    description : str
        One-line description, shown by ``python -m mmlib tables --list``.
    default_dir : pathlib.Path, optional
        Where :func:`write` puts this table when no ``out`` is given
        (default :data:`mmlib.paths.TABLES`); the scorecard lives in
        ``data/derived/``.
    companions : dict of str to callable, optional
        Further files written beside the CSV: file name -> function of the
        table returning the file's text (the scorecard's ``scorecard.md``).
    """

    name: str
    func: TableFunc
    description: str
    default_dir: Path | None = None
    companions: dict[str, Callable[[pd.DataFrame], str]] | None = None


class Registry:
    """An ordered collection of :class:`TableSpec`."""

    def __init__(self) -> None:
        self._specs: dict[str, TableSpec] = {}

    # -- population -------------------------------------------------------
    def add(self, spec: TableSpec) -> None:
        """Add a table; re-registering the same function replaces it.

        Raises
        ------
        ValueError
            If the name is invalid as a file stem, or already taken by a
            different function.
        """
        if not _NAME_RE.match(spec.name):
            raise ValueError(
                f"invalid table name {spec.name!r}: use letters, digits, '_', '-', '.'"
            )
        old = self._specs.get(spec.name)
        if old is not None and _func_id(old.func) != _func_id(spec.func):
            raise ValueError(
                f"table {spec.name!r} is already registered by {_func_id(old.func)}"
            )
        self._specs[spec.name] = spec

    # -- queries ----------------------------------------------------------
    def names(self) -> list[str]:
        """Registered names in registration order."""
        return list(self._specs)

    def get(self, name: str) -> TableSpec:
        """Return the spec of `name` or raise :class:`UnknownTableError`."""
        try:
            return self._specs[name]
        except KeyError:
            raise UnknownTableError(name, list(self._specs)) from None

    def check(self, names: Iterable[str]) -> list[str]:
        """Return `names` without duplicates, or raise if any is unknown."""
        wanted = list(dict.fromkeys(names))
        unknown = [n for n in wanted if n not in self._specs]
        if unknown:
            raise UnknownTableError(unknown, list(self._specs))
        return wanted


def _func_id(func: Callable[..., object]) -> str:
    return f"{getattr(func, '__module__', '?')}.{getattr(func, '__qualname__', repr(func))}"


#: The registry used by the module-level functions (replaceable in tests).
REGISTRY = Registry()


def register(name: str, *, description: str,
             default_dir: str | os.PathLike[str] | None = None,
             companions: dict[str, Callable[[pd.DataFrame], str]] | None = None
             ) -> Callable[[F], F]:
    """Register a zero-argument function returning a DataFrame as a table.

    Parameters
    ----------
    name : str
        Table name, used as the CSV file stem (letters, digits, ``_``, ``-``
        and ``.``).
    description : str
        One-line description.
    default_dir : str or os.PathLike, optional
        Output directory used by :func:`write` when it is given no ``out``.
    companions : dict of str to callable, optional
        Text files :func:`write` writes beside the CSV (name -> function of
        the table returning the text), atomically.

    Returns
    -------
    callable
        A decorator that registers the function and returns it unchanged.

    Raises
    ------
    ValueError
        If the name is invalid or already registered by another function.
    """

    def decorator(func: F) -> F:
        if not callable(func):
            raise TypeError(f"@register({name!r}) must decorate a function")
        REGISTRY.add(TableSpec(name=name, func=func, description=str(description).strip(),
                               default_dir=None if default_dir is None else Path(default_dir),
                               companions=dict(companions) if companions else None))
        return func

    return decorator


def available() -> list[str]:
    """Return the registered table names, in registration order.

    Returns
    -------
    list of str
    """
    return REGISTRY.names()


def describe(name: str) -> str:
    """Return the description of a table.

    Parameters
    ----------
    name : str

    Returns
    -------
    str

    Raises
    ------
    UnknownTableError
        If `name` is not registered.
    """
    return REGISTRY.get(name).description


def build(name: str) -> pd.DataFrame:
    """Build one table.

    Parameters
    ----------
    name : str

    Returns
    -------
    pandas.DataFrame

    Raises
    ------
    UnknownTableError
        If `name` is not registered (the message lists the available names).
    TypeError
        If the table function does not return a DataFrame.
    """
    spec = REGISTRY.get(name)
    try:
        df = spec.func()
    except Exception as exc:
        exc.add_note(f"while building table {name!r} ({_func_id(spec.func)})")
        raise
    if not isinstance(df, pd.DataFrame):
        raise TypeError(
            f"table {name!r} ({_func_id(spec.func)}) returned {type(df).__name__}, "
            "not a pandas DataFrame"
        )
    return df


def read(name: str) -> pd.DataFrame:
    """Read a table as :func:`write` last wrote it (``DIR/NAME.csv``).

    For notebooks that quote the computed outputs rather than recompute them
    (the Chapter 7 summary reads the scorecard that ``python -m mmlib tables``
    wrote): ``make reproduce`` writes the tables before it runs the notebooks.

    Parameters
    ----------
    name : str
        A registered table.

    Returns
    -------
    pandas.DataFrame

    Raises
    ------
    UnknownTableError
        If `name` is not registered.
    FileNotFoundError
        If the table has not been written yet (the message says how to write it).
    """
    spec = REGISTRY.get(name)
    path = (spec.default_dir or paths.TABLES) / f"{name}.csv"
    if not path.is_file():
        raise FileNotFoundError(f"{_display_path(path)}: not written yet; "
                                f"run `python -m mmlib tables {name}`")
    return pd.read_csv(path)


def _display_path(path: Path) -> str:
    try:
        return str(path.resolve().relative_to(paths.ROOT))
    except ValueError:
        return str(path)


def write(
    names: Iterable[str] | None = None,
    out: str | os.PathLike[str] | None = None,
    *,
    echo: bool = True,
    show: bool = False,
    stream: TextIO | None = None,
    build_many: Callable[[list[str]], dict[str, pd.DataFrame]] | None = None,
) -> list[Path]:
    """Build tables and write each to ``OUT/NAME.csv`` (and its companion files).

    All names are validated before anything is built, and all tables are
    built before anything is written: an unknown name, or a table function
    that raises, leaves the output directory untouched. Each file is written
    atomically with :func:`mmlib.io.write_csv_atomic`.

    Parameters
    ----------
    names : iterable of str, optional
        Tables to write; all registered tables when None or empty.
        Duplicates are written once.
    out : str or os.PathLike, optional
        Output directory (created if needed); default
        :data:`mmlib.paths.TABLES`.
    echo : bool, default True
        Print one line per table: ``building NAME (i/n)`` on standard error
        while it is built, then ``== NAME -> PATH (description)``.
    show : bool, default False
        Also print each table's text (``DataFrame.to_string``) under its line.
    stream : file-like, optional
        Where to print the written lines and tables; default :data:`sys.stdout`.
    build_many : callable, optional
        Called once with the selected names after they and the output directories are
        checked; returns ``{name: DataFrame}`` of the tables it built (some or all; the
        rest are built here, in order, after it).  ``python -m mmlib tables --jobs N``
        passes :func:`mmlib.results.check.build_in_processes`.

    Returns
    -------
    list of pathlib.Path
        The files written, in order.

    Raises
    ------
    UnknownTableError
        If any name is unknown; nothing is written.
    OSError
        If the output directory cannot be created or written to (the
        message names it).
    """
    names = list(names) if names is not None else []
    selected = REGISTRY.check(names) if names else REGISTRY.names()
    stream = stream if stream is not None else sys.stdout

    def out_dir(name: str) -> Path:
        if out is not None:
            return Path(out)
        return REGISTRY.get(name).default_dir or paths.TABLES

    for d in dict.fromkeys(out_dir(n) for n in selected):
        ensure_writable_dir(d)  # fail before the (possibly slow) builds

    built = build_many(list(selected)) if build_many is not None else {}
    rest = [n for n in selected if n not in built]
    frames = []
    for name in selected:
        if name in built:
            frames.append((name, built[name]))
            continue
        if echo:
            i = rest.index(name) + 1
            print(f"building {name} ({i}/{len(rest)})", file=sys.stderr, flush=True)
        frames.append((name, build(name)))
    written: list[Path] = []
    for name, df in frames:
        target = write_csv_atomic(df, out_dir(name) / f"{name}.csv")
        written.append(target)
        for fname, render in (REGISTRY.get(name).companions or {}).items():
            written.append(write_text_atomic(render(df), out_dir(name) / fname))
        if echo:
            desc = REGISTRY.get(name).description
            header = f"== {name} -> {_display_path(target)}"
            print(header + (f"  ({desc})" if desc else ""), file=stream)
            if show:
                print(df.to_string(), file=stream)
                print(file=stream)
    if echo and not selected:
        print("no tables are registered", file=stream)
    return written
