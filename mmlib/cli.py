"""Command line: ``python -m mmlib SUBCOMMAND ...``.

Subcommands
-----------
tables [NAME ...] [--out DIR] [--list] [--quiet]
    Build derived tables and write them as CSV (default
    ``data/derived/tables/``).
notebooks [NAME ...] [--timeout S]
    Execute notebooks in place, in sorted order.

Adding a subcommand
-------------------
Write a pair of functions, ``_add_NAME(subparsers)`` which adds the parser
and sets ``func=_run_NAME``, and ``_run_NAME(args) -> int``; then append
``_add_NAME`` to :data:`SUBCOMMANDS`. Expected errors are raised as
:class:`CLIError` (or :class:`OSError`) and become one ``error: ...`` line on
stderr with no traceback.

Exit codes: 0 success, 1 runtime failure (for example an unwritable output
directory or a failing notebook), 2 usage error (bad option, unknown table
or notebook name).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence

__all__ = ["CLIError", "SUBCOMMANDS", "build_parser", "main"]

PROG = "python -m mmlib"


class CLIError(Exception):
    """An expected error, reported as ``error: MESSAGE`` with `exit_code`.

    Parameters
    ----------
    message : str
    exit_code : int, default 1
    """

    def __init__(self, message: str, exit_code: int = 1) -> None:
        super().__init__(message)
        self.message = message
        self.exit_code = exit_code


def _os_error_message(exc: OSError) -> str:
    """One line for an OSError: its message and the path if not included."""
    msg = exc.strerror or str(exc)
    if exc.filename and str(exc.filename) not in msg:
        msg = f"{msg}: {exc.filename}"
    return msg


# -- tables -----------------------------------------------------------------
def _add_tables(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "tables",
        help="build derived tables and write them as CSV",
        description=(
            "Build the registered derived tables and write each to OUT/NAME.csv "
            "(atomically), printing every table. Without NAME, all tables are written."
        ),
    )
    p.add_argument("names", nargs="*", metavar="NAME", help="table(s) to write (default: all)")
    p.add_argument(
        "--out",
        metavar="DIR",
        default=None,
        help="output directory (default: data/derived/tables in the repository; "
        "the scorecard goes to data/derived)",
    )
    p.add_argument("--list", action="store_true", help="list the tables and exit")
    p.add_argument("-q", "--quiet", action="store_true", help="do not print the tables")
    p.set_defaults(func=_run_tables)


def _run_tables(args: argparse.Namespace) -> int:
    from . import tables

    if args.list:
        for name in tables.available():
            print(f"{name}\t{tables.describe(name)}")
        return 0
    try:
        written = tables.write(args.names or None, args.out, echo=not args.quiet)
    except tables.UnknownTableError as exc:
        raise CLIError(exc.message, exit_code=2) from exc
    if args.quiet:
        for path in written:
            print(path)
    return 0


# -- notebooks ----------------------------------------------------------------
def _add_notebooks(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "notebooks",
        help="execute notebooks in place",
        description=(
            "Execute notebooks in place with a fresh kernel of this Python, in sorted "
            "file-name order, working directory notebooks/. Without NAME, all "
            "notebooks/*.ipynb are run."
        ),
    )
    p.add_argument(
        "names",
        nargs="*",
        metavar="NAME",
        help="notebook file(s) or names in notebooks/ (default: all)",
    )
    p.add_argument(
        "--timeout",
        type=int,
        default=1200,
        metavar="S",
        help="per-cell time limit in seconds (default: %(default)s)",
    )
    p.set_defaults(func=_run_notebooks)


def _run_notebooks(args: argparse.Namespace) -> int:
    from . import notebooks

    try:
        notebooks.execute(args.names or None, timeout=args.timeout)
    except FileNotFoundError as exc:
        raise CLIError(str(exc), exit_code=2) from exc
    except notebooks.NotebookExecutionError as exc:
        raise CLIError(str(exc), exit_code=1) from exc
    return 0


#: Functions that each add one subcommand, in the order shown by ``--help``.
SUBCOMMANDS: list[Callable[[argparse._SubParsersAction], None]] = [
    _add_tables,
    _add_notebooks,
]


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser with every subcommand of :data:`SUBCOMMANDS`.

    Returns
    -------
    argparse.ArgumentParser
    """
    from . import __version__

    parser = argparse.ArgumentParser(
        prog=PROG,
        description=(
            "mmlib: reproducible compendium for active damping of macro-micro "
            "manipulators (Van Vliet, 1997)."
        ),
    )
    parser.add_argument("--version", action="version", version=f"mmlib {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for add in SUBCOMMANDS:
        add(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments without the program name; default ``sys.argv[1:]``.

    Returns
    -------
    int
        Exit code: 0 success (also for ``--help``), 1 runtime failure, 2 usage
        error. Never raises :class:`SystemExit`.
    """
    parser = build_parser()
    try:
        args = parser.parse_args(list(argv) if argv is not None else None)
    except SystemExit as exc:  # --help, --version, usage errors
        return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 2)
    try:
        return int(args.func(args))
    except CLIError as exc:
        print(f"error: {exc.message}", file=sys.stderr)
        return exc.exit_code
    except OSError as exc:
        print(f"error: {_os_error_message(exc)}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
