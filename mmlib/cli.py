"""Command line: ``python -m mmlib SUBCOMMAND ...``.

Each subcommand imports the modules it needs when it runs (function-level
imports, so that ``--help`` and the light commands start without loading
pandas, scipy, matplotlib or the test bed).

Subcommands
-----------
tables [NAME ...] [--out DIR] [--list] [--quiet] [--show]
    Build derived tables and write them as CSV (default
    ``data/derived/tables/``).
check [NAME ...] [--regenerated DIR] [--keep DIR] [--jobs N] [--json]
    Rebuild the tables into a scratch folder from an empty cache and compare
    them with ``data/derived/`` within each table's stated tolerance
    (:mod:`mmlib.results.check`); ``make check``.
notebooks [NAME ...] [--timeout S]
    Execute notebooks in place, in sorted order.
testbed [--check | --write] [--only TEXT] [--jobs N] [--json]
    Regenerate the virtual test bed's records (``data/raw/``) into a scratch
    folder and compare them with ``data/raw/MANIFEST.sha256`` (default), or
    replace ``data/raw/`` with them (``--write``).
fit-impact RECORD... [--channels S1,S3] [--modes N|auto] [--start S|auto|pulse] [--band LO HI]
           [--no-offset] [--accept-poor] [--json] [--plot] [--out PATH]
    Fit eq. 2.5 (decaying sinusoids) to the vibration channels of impact
    records and print frequencies, decay rates, damping ratios, r^2, the
    quality flag, zeta per window and a matrix-pencil cross-check per channel;
    exit 1 when a fit is not ``ok`` unless ``--accept-poor``.
import FILE --kind impact --unit UNIT [--rate HZ] [--event-time S] [--columns LIST] [--out DIR]
    Write a record (CSV.gz + sidecar, ``provenance: laboratory``) from a CSV /
    TSV / LabVIEW ``.lvm`` / MATLAB ``.mat`` file (:mod:`mmlib.importer`).
kappa RECORD... [--t-start S] [--manifest FILE] [--json]
    Experimental kappa of deployment records (link strain energy from the
    gauges, fitted with the compendium's window ``KAPPA_WINDOW``).
advise FILE [--method im|pped|all] [--grid DEG] [--macro JOINT=DEG] [--out DIR] [--no-bound]
       [--json]
    For a manipulator description file (:mod:`mmlib.manipulator`): locked
    modes, gains, eigenvalue kappa over the micro joint grid, the three maps,
    their picks and regret, the decentralised-PD bound (unless ``--no-bound``).
study FILE [--method LIST] [--grid DEG] [--macro JOINT=DEG] [--no-time-history] [--out DIR]
      [--json]
    The Chapter 5 study of a described manipulator (:mod:`mmlib.study`): per
    method the kappa surfaces (first-mode pole, slowest strain pole, release
    fit), the maps, their r2, the picks and regret; tidy CSVs with ``--out``.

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
from pathlib import Path

from . import paths
from .importer import add_parser as _add_import  # standard library only at import time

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
            "(atomically), printing one line per table (--show prints the tables). Without "
            "NAME, all tables are written."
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
    p.add_argument("-q", "--quiet", action="store_true",
                   help="print only the paths written (no progress lines)")
    p.add_argument("--show", action="store_true", help="also print each table's text")
    p.add_argument("--jobs", type=int, default=2, metavar="N",
                   help="processes that build tables at the same time (default 2; they "
                   "share the cache, so 1 is used when MMLIB_CACHE=0)")
    # internal: a builder process of --jobs (mmlib.results.check.build_in_processes)
    p.add_argument("--frames-to", metavar="DIR", default=None, help=argparse.SUPPRESS)
    p.set_defaults(func=_run_tables)


def _run_tables(args: argparse.Namespace) -> int:
    from . import results

    if args.list:
        for name in results.available():
            print(f"{name}\t{results.describe(name)}")
        return 0
    import functools

    from . import cache
    from .data import DataError
    from .results import check

    if args.jobs < 1:
        raise CLIError("--jobs must be at least 1", exit_code=2)
    # builders in processes share the studies through the cache: one process without it
    many = (functools.partial(check.build_in_processes, jobs=args.jobs)
            if args.jobs > 1 and cache.enabled() else None)
    try:
        if args.frames_to is not None:
            import pandas as pd

            for i, name in enumerate(results.REGISTRY.check(args.names), 1):
                if not args.quiet:
                    print(f"building {name} ({i}/{len(args.names)})", file=sys.stderr,
                          flush=True)
                pd.to_pickle(results.build(name), Path(args.frames_to) / f"{name}.pkl")
            return 0
        written = results.write(args.names or None, args.out, echo=not args.quiet,
                                show=args.show, build_many=many)
    except check.BuildError as exc:
        raise CLIError(f"{exc}; nothing written", exit_code=1) from exc
    except results.UnknownTableError as exc:
        raise CLIError(exc.message, exit_code=2) from exc
    except DataError as exc:  # a bad record under data/raw: names the file and the field
        raise CLIError(f"{exc} (nothing written)", exit_code=1) from exc
    except ValueError as exc:  # a record the analysis refuses (the message names it)
        where = next((n for n in getattr(exc, "__notes__", []) if n.startswith("while")), "")
        raise CLIError(f"{exc} ({where}; nothing written)" if where
                       else f"{exc} (nothing written)", exit_code=1) from exc
    if args.quiet:
        for path in written:
            print(path)
    return 0


# -- check ------------------------------------------------------------------
def _add_check(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "check",
        help="rebuild the tables from an empty cache and compare them with data/derived",
        description=(
            "Rebuild every registered table (or NAME ...) into a scratch folder from an "
            "empty cache and compare each with the committed CSV under data/derived, "
            "within the table's tolerance (mmlib.results.check.TOLERANCES). Prints one "
            "line per table and one per cell beyond tolerance (table, column, row, both "
            "values); exits 1 if any differs."
        ),
    )
    p.add_argument("names", nargs="*", metavar="NAME", help="table(s) to check (default: all)")
    p.add_argument("--regenerated", metavar="DIR", default=None,
                   help="compare the tables already in DIR instead of rebuilding them")
    p.add_argument("--keep", metavar="DIR", default=None,
                   help="rebuild into DIR (kept) instead of a temporary folder")
    p.add_argument("--jobs", type=int, default=2, metavar="N",
                   help="processes that build tables (default 2)")
    p.add_argument("--json", action="store_true", help="print the comparison as JSON")
    p.set_defaults(func=_run_check)


def _run_check(args: argparse.Namespace) -> int:
    import json
    import tempfile

    from . import results
    from .results import check

    try:
        names = results.REGISTRY.check(args.names) if args.names else results.available()
        for n in names:
            check.tolerance_of(n)
    except results.UnknownTableError as exc:
        raise CLIError(exc.message, exit_code=2) from exc
    except KeyError as exc:
        raise CLIError(str(exc.args[0]), exit_code=1) from exc
    if args.jobs < 1:
        raise CLIError("--jobs must be at least 1", exit_code=2)
    with tempfile.TemporaryDirectory(prefix="mmlib-check-") as tmp:
        if args.regenerated is not None:
            regen = Path(args.regenerated)
            if not regen.is_dir():
                raise CLIError(f"--regenerated {regen}: not a directory", exit_code=2)
        else:
            regen = Path(args.keep) if args.keep else Path(tmp) / "tables"
            try:
                check.rebuild(names, regen, cache_dir=Path(tmp) / "cache", jobs=args.jobs)
            except check.BuildError as exc:
                raise CLIError(str(exc), exit_code=1) from exc
        reports = check.compare_dirs(paths.TABLES, regen, names)
    bad = [r for r in reports if not r.ok]
    if args.json:
        print(json.dumps(dict(ok=not bad, regenerated=str(regen) if args.regenerated or args.keep
                              else None, tables=[r.as_dict() for r in reports]),
                         indent=1, allow_nan=False, default=float))
    else:
        for r in reports:
            print(r.line())
            for f in r.flipped:
                print(f"    flag changed in its band: {f}")
            for d in r.differences:
                print(f"    {d.line()}")
        n_id = sum(r.identical for r in reports)
        print(f"{len(reports)} tables: {n_id} identical, {len(reports) - n_id - len(bad)} "
              f"within tolerance, {len(bad)} differ")
    return 1 if bad else 0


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


# -- testbed ------------------------------------------------------------------
def _add_testbed(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "testbed",
        help="regenerate the virtual test bed records and check them against the manifest",
        description=(
            "Simulate every record of the virtual LAURA-SARA test bed (impact tests of "
            "thesis 2.4.1, deployment experiments of 6.1) deterministically into a scratch "
            "folder and compare it with the committed record (--check, the default): "
            "'identical' when its checksums are the manifest's (the same machine), 'equal "
            "within tolerance' when every channel, its kappa or impact fit and its sidecar "
            "agree within the measured cross-machine tolerances (mmlib.testbed.compare), "
            "and a failure otherwise; the committed files must match data/raw/MANIFEST.sha256. "
            "--write replaces data/raw/ with the regenerated records and a new manifest."
        ),
    )
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--check", action="store_true", help="compare with the manifest (default)")
    mode.add_argument("--write", action="store_true", help="replace data/raw/ (atomically)")
    p.add_argument("--only", metavar="TEXT", default=None,
                   help="check only records whose id contains TEXT (e.g. impact_IV)")
    p.add_argument("--jobs", type=int, default=2, metavar="N",
                   help="worker processes (default: %(default)s)")
    p.add_argument("--out", metavar="DIR", default=None,
                   help="records root (default: data/raw in the repository)")
    p.add_argument("--json", action="store_true",
                   help="with --check: print the per-record comparison as JSON")
    p.set_defaults(func=_run_testbed)


def _run_testbed(args: argparse.Namespace) -> int:
    import os

    # one BLAS thread per worker process: the loop is many small products
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    import json

    from .paths import DATA_RAW
    from .testbed.records import (RecordError, Terminated, check_regeneration, regenerate,
                                  terminate_on_sigterm)

    if args.jobs < 1:
        raise CLIError("--jobs must be at least 1", exit_code=2)
    if args.json and args.write:
        raise CLIError("--json goes with --check", exit_code=2)
    target = args.out or DATA_RAW
    terminate_on_sigterm()  # SIGTERM cleans up like Ctrl-C: workers stopped, staging removed
    progress = (lambda m: print(m, file=sys.stderr)) if args.json else print
    try:
        if args.write:
            regenerate(target, write=True, jobs=args.jobs, progress=progress)
            return 0
        if args.json:  # progress (workers' too) to stderr: stdout carries the JSON alone
            import contextlib

            with contextlib.redirect_stdout(sys.stderr):
                report = check_regeneration(target, pattern=args.only, jobs=args.jobs,
                                            progress=progress)
        else:
            report = check_regeneration(target, pattern=args.only, jobs=args.jobs,
                                        progress=progress)
    except RecordError as exc:
        raise CLIError(str(exc), exit_code=1) from exc
    except Terminated:
        print("terminated: workers stopped, staging folder removed, "
              f"{target} untouched", file=sys.stderr)
        return 143
    except KeyboardInterrupt:
        print("interrupted: workers stopped, staging folder removed, "
              f"{target} untouched", file=sys.stderr)
        return 130
    if args.json:
        print(json.dumps(report.as_dict(), indent=1, allow_nan=False))
    else:
        for p in report.problems:
            print(f"MISMATCH {p}")
    return 0 if report.ok else 1


def _per_record(specs, work):
    """Run ``work(spec)`` for each record; print data and fit errors, keep going.

    Returns ``(results, failed)``: ``[(spec, result), ...]`` of the records
    that worked and the number that did not.
    """
    from .data import DataError

    results, failed = [], 0
    for spec in specs:
        try:
            results.append((spec, work(spec)))
        except DataError as exc:
            print(f"error: {exc}", file=sys.stderr)
            failed += 1
        except (ValueError, KeyError) as exc:
            msg = exc.args[0] if isinstance(exc, KeyError) and exc.args else str(exc)
            print(f"error: {spec}: {msg}", file=sys.stderr)
            failed += 1
    return results, failed


# -- fit-impact ---------------------------------------------------------------
def _add_fit_impact(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "fit-impact",
        help="fit decaying sinusoids (eq. 2.5) to impact records",
        description=(
            "Re-fit impact records (thesis 2.4.2): for each vibration channel (strain, "
            "acceleration, velocity, displacement or volts), a sum of decaying sinusoids "
            "(eq. 2.5) refined by non-linear least squares over the free decay, with a "
            "quality flag, the damping of each mode over successive windows and an "
            "independent matrix-pencil estimate beside it. RECORD is dir/NAME, dir/NAME.json "
            "or dir/NAME.csv.gz (e.g. data/raw/impact/impact_IV), or a bare NAME under "
            "data/raw; records in the schema of data/raw/README.md are validated (and, "
            "under data/raw or with --manifest, checked against the SHA-256 manifest). "
            "Exit status 1 when a record is refused or a fit is not 'ok' (unless "
            "--accept-poor)."
        ),
    )
    p.add_argument("records", nargs="+", metavar="RECORD", help="impact record(s)")
    p.add_argument("--channels", "--gauges", dest="channels", default=None, metavar="LIST",
                   help="comma-separated channels, e.g. S1,S3 or acc (default: every "
                        "vibration channel)")
    p.add_argument("--modes", default="auto", metavar="N|auto",
                   help="decaying sinusoids per channel: a number (2 as eq. 2.5, started from "
                        "the DFT peaks) or 'auto' (default: the order a matrix pencil finds "
                        "stable across model orders, started from its estimates)")
    p.add_argument("--start", default="auto", metavar="S|auto|pulse",
                   help="start of the fit window in s after the event, 'pulse' (the pulse "
                        "end of the sidecar, as Table 2.5) or 'auto' (default: after the "
                        "impact transient, mmlib.impact.detect_start)")
    p.add_argument("--band", type=float, nargs=2, default=None, metavar=("LO", "HI"),
                   help="search band of the initial estimates in Hz (default: 1/T to 95 %% "
                        "of Nyquist)")
    p.add_argument("--no-offset", action="store_true",
                   help="fit the literal eq. 2.5 (no constant per channel); by default each "
                        "channel's fit has a constant offset term, as real sensors carry one")
    p.add_argument("--accept-poor", action="store_true",
                   help="exit 0 even when a fit's flag is not 'ok' (its numbers are printed "
                        "with the flag either way)")
    p.add_argument("--manifest", default=None, metavar="FILE",
                   help="SHA-256 manifest to verify the records against")
    p.add_argument("--json", action="store_true",
                   help="print one JSON list, one object per channel, with the same facts "
                        "as the text")
    p.add_argument("--plot", action="store_true",
                   help="save a Figure 2.9-style plot (data vs fit, and zeta per window) per "
                        "record")
    p.add_argument("--out", default=None, metavar="PATH",
                   help="with --plot: a directory, or a .png file for a single record "
                        "(default: build/fit-impact/fit_NAME.png in the repository, an "
                        "untracked folder)")
    p.set_defaults(func=_run_fit_impact)


def _fit_row(gf) -> dict:
    """The facts of one channel's fit, for --json (the text prints the same)."""
    from .advise import json_number

    f = gf.fit
    row = dict(record=gf.record, channel=gf.channel, gauge=gf.gauge, unit=gf.unit,
               quantity=gf.quantity, start_s=gf.start_s, start_rule=gf.start_rule,
               n_modes=f.n_modes, order_rule=gf.order_rule)
    for i in range(f.n_modes):
        row[f"mode{i + 1}_hz"] = float(f.freq_hz[i])
    for i in range(f.n_modes):
        row[f"zeta{i + 1}"] = float(f.zeta[i])
    modes = []
    for i in range(f.n_modes):
        m = dict(freq_hz=float(f.freq_hz[i]), freq_stderr_hz=json_number(f.freq_stderr_hz[i]),
                 decay_per_s=float(f.decay_per_s[i]),
                 decay_stderr_per_s=json_number(f.decay_stderr_per_s[i]),
                 zeta=float(f.zeta[i]), zeta_stderr=json_number(f.zeta_stderr[i]),
                 amplitude=float(f.amplitude[i]))
        if gf.trend is not None:
            m["damping_windows"] = dict(
                t_start_s=[float(v) for v in gf.trend.t_start_s],
                zeta=[json_number(v) for v in gf.trend.zeta[i]],
                amplitude=[json_number(v) for v in gf.trend.amplitude[i]],
                change=json_number(gf.trend.change[i]), verdict=gf.trend.verdict[i])
        if gf.estimate is not None:
            j = gf.estimate.nearest(f.freq_hz[i])
            m["pencil"] = None if j is None else dict(
                freq_hz=float(gf.estimate.freq_hz[j]), zeta=float(gf.estimate.zeta[j]))
        modes.append(m)
    row["modes"] = modes
    if gf.estimate is not None:
        row["pencil_freq_hz"] = [float(v) for v in gf.estimate.freq_hz]
        row["pencil_zeta"] = [float(v) for v in gf.estimate.zeta]
        row["close_modes"] = [[float(a), float(b)] for a, b in gf.estimate.close_pairs]
    row["offset"] = float(f.offset) if f.model.offset else None
    row["offset_unit"] = gf.unit
    row["r2"] = float(f.r2)
    row["residual_lag1_autocorrelation"] = float(gf.residual_rho)
    row["flag"] = gf.flag
    row["ok"] = gf.ok
    return row


def _fit_text(gf) -> list[str]:
    f = gf.fit
    lines = [f"{gf.record}  {gf.gauge}  ({gf.quantity}, {gf.unit})  start {gf.start_s:.4g} s "
             f"({gf.start_rule}), {f.n_modes} mode(s) ({gf.order_rule}), window "
             f"{f.t_start:.4g}-{f.t_end:.4g} s"]
    for i in range(f.n_modes):
        txt = (f"  f{i + 1} = {f.freq_hz[i]:.4f} +- {f.freq_stderr_hz[i]:.4f} Hz, "
               f"k{i + 1} = {f.decay_per_s[i]:.4f} 1/s, zeta{i + 1} = {f.zeta[i]:.4f} +- "
               f"{f.zeta_stderr[i]:.4f}")
        if gf.estimate is not None:
            j = gf.estimate.nearest(f.freq_hz[i])
            txt += ("; pencil: none near" if j is None else
                    f"; pencil {gf.estimate.freq_hz[j]:.4f} Hz, zeta "
                    f"{gf.estimate.zeta[j]:.4f}")
        if gf.trend is not None:
            txt += f"; windows: {gf.trend.verdict[i]}"
        lines.append(txt)
    if gf.estimate is not None and gf.estimate.close_pairs:
        pairs = ", ".join(f"{a:.4f}/{b:.4f} Hz" for a, b in gf.estimate.close_pairs)
        lines.append(f"  close modes (closer than the DFT main lobe): {pairs}")
    c = f"c = {f.offset:.4g} {gf.unit}, " if f.model.offset else ""
    lines.append(f"  {c}r2 = {f.r2:.4f}, residual lag-1 autocorrelation {gf.residual_rho:.2f} "
                 "(the +- assume 0, white residuals), flag: " + gf.flag)
    return lines


def _run_fit_impact(args: argparse.Namespace) -> int:
    import json
    import math
    from pathlib import Path

    from .impact import fit_impact_record
    from .paths import ROOT
    from .plotting import figure_2_9

    if args.modes == "auto":
        n_modes = "auto"
    else:
        try:
            n_modes = int(args.modes)
        except ValueError:
            raise CLIError(f"--modes must be a positive integer or 'auto', got {args.modes!r}",
                           exit_code=2) from None
        if n_modes < 1:
            raise CLIError("--modes must be at least 1", exit_code=2)
    if args.start in ("auto", "pulse"):
        start = args.start
    else:
        try:
            start = float(args.start)
        except ValueError:
            start = float("nan")
        if not math.isfinite(start):
            raise CLIError(f"--start must be a number of seconds, 'auto' or 'pulse', got "
                           f"{args.start!r}", exit_code=2)
    band = None
    if args.band is not None:
        lo, hi = args.band
        if not (math.isfinite(lo) and math.isfinite(hi) and 0 <= lo < hi):
            raise CLIError(f"--band LO HI needs 0 <= LO < HI (Hz), got {lo:g} {hi:g}",
                           exit_code=2)
        band = (lo, hi)
    channels = None
    if args.channels:
        channels = [g.strip() for g in args.channels.split(",") if g.strip()]
    out_file = None
    out_dir = None
    if args.out is not None:
        if Path(args.out).suffix.lower() == ".png":
            if len(args.records) != 1:
                raise CLIError("--out FILE.png needs exactly one RECORD (give a directory)",
                               exit_code=2)
            out_file = Path(args.out)
        else:
            out_dir = Path(args.out)
    elif args.plot:
        out_dir = ROOT / "build" / "fit-impact"
    rows = []
    offset = not args.no_offset
    done, failed = _per_record(args.records, lambda spec: fit_impact_record(
        spec, channels, n_modes=n_modes, manifest=args.manifest, offset=offset, band=band,
        start=start, trend=True, estimate=True))
    if done and not args.json:
        print("eq. 2.5 " + ("with a constant offset per channel (c)" if offset
                            else "without offset (--no-offset)")
              + f"; flag 'ok' needs r2 >= {_fit_thresholds()[0]:g} and no residual peak "
                f"above {_fit_thresholds()[1]:g} dB of the data's largest")
    poor = 0
    for spec, fits in done:
        for gf in fits:
            rows.append(_fit_row(gf))
            poor += not gf.ok
            if not args.json:
                print("\n".join(_fit_text(gf)))
        if args.plot:
            import matplotlib

            matplotlib.use("Agg")
            import matplotlib.pyplot as plt

            from .plotting import savefig

            fig = figure_2_9(fits)
            name = f"fit_{fits[0].record}"
            if out_file is not None:
                target = savefig(fig, out_file.stem, directory=out_file.parent)
            else:
                target = savefig(fig, name, directory=out_dir)
            plt.close(fig)
            print(f"wrote {target}", file=sys.stderr)
    if args.json:
        print(json.dumps(rows, indent=1))
    if poor and not args.accept_poor:
        print(f"error: {poor} fit(s) not 'ok' (see each flag; --accept-poor to exit 0)",
              file=sys.stderr)
        return 1
    return 1 if failed else 0


def _fit_thresholds() -> tuple[float, float]:
    from .fitting import R2_MIN, RESIDUAL_PEAK_DB

    return R2_MIN, RESIDUAL_PEAK_DB


# -- kappa ----------------------------------------------------------------------
def _kappa_description() -> str:
    from .experiment import KAPPA_WINDOW

    return (
            "Experimental kappa of deployment records (thesis 4.4, 6.2): the link strain "
            "energy from the gauges (links and gauge positions from the sidecar; LAURA's "
            "links when it has no 'links' field, said in the output), each gauge referenced "
            "to its strain zero (the window mean, refined by an offset term fitted with the "
            "decaying vibration, so a constant gauge offset does not change kappa), fitted "
            "after the event (sidecar event_time_s, the gain switch) with "
            "mmlib.experiment.experiment_kappa and the compendium's window KAPPA_WINDOW: "
            f"{KAPPA_WINDOW.describe()}. Clipped, constant or non-decaying gauges and windows "
            "too short are refused (exit status 1). RECORD is dir/NAME, dir/NAME.json or "
            "dir/NAME.csv.gz (e.g. data/raw/deployment/deploy_L2+060_im_S1+000_S2+000), or a "
            "bare NAME under data/raw; records are validated against the schema of "
            "data/raw/README.md (and, under data/raw or with --manifest, against the SHA-256 "
            "manifest).")


class _KappaHelp(argparse.Action):
    """``-h``: the description quotes KAPPA_WINDOW's values, imported only when asked."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS,
                 help="show this help message and exit"):
        super().__init__(option_strings=option_strings, dest=dest, default=default, nargs=0,
                         help=help)

    def __call__(self, parser, namespace, values, option_string=None):
        parser.description = _kappa_description()
        parser.print_help()
        parser.exit()


def _add_kappa(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "kappa",
        help="experimental kappa (strain-energy decay rate) of deployment records",
        description="Experimental kappa of deployment records (see -h).",
        add_help=False,
    )
    p.add_argument("-h", "--help", action=_KappaHelp)
    p.add_argument("records", nargs="+", metavar="RECORD", help="deployment record(s)")
    p.add_argument("--t-start", type=float, default=None, metavar="S",
                   help="start of the fit window in s after the event (default: that of "
                        "KAPPA_WINDOW, quoted above)")
    p.add_argument("--manifest", default=None, metavar="FILE",
                   help="SHA-256 manifest to verify the records against")
    p.add_argument("--json", action="store_true",
                   help="print one JSON list of {record, kappa_per_s, kappa_stderr, r2, "
                        "freq_hz, flag, reason, links} (NaN as null) instead of the text table")
    p.set_defaults(func=_run_kappa)


def _run_kappa(args: argparse.Namespace) -> int:
    import dataclasses
    import json
    import math

    from .data import read_record
    from .experiment import KAPPA_WINDOW, experiment_kappa

    window = KAPPA_WINDOW
    if args.t_start is not None:
        if not math.isfinite(args.t_start):
            raise CLIError(f"--t-start must be a finite number, got {args.t_start!r}",
                           exit_code=2)
        if window.t_end is not None and args.t_start >= window.t_end:
            raise CLIError(f"--t-start {args.t_start:g} must be before the window end "
                           f"{window.t_end:g} s", exit_code=2)
        window = dataclasses.replace(window, t_start=args.t_start)

    def _num(v: float) -> float | None:
        v = float(v)
        return v if math.isfinite(v) else None

    def work(spec):
        rec = read_record(spec, manifest=args.manifest)
        return rec, experiment_kappa(rec, window)

    rows = []
    header_done = False
    done, failed = _per_record(args.records, work)
    for spec, (rec, r) in done:
        links = "record" if r.links_from_record else "LAURA default (no 'links' field)"
        rows.append(dict(record=rec.name, kappa_per_s=_num(r.kappa),
                         kappa_stderr=_num(r.stderr), r2=_num(r.r2), freq_hz=_num(r.freq_hz),
                         flag=r.flag, reason=r.reason or None, links=links))
        if r.refused:
            failed += 1
            print(f"error: {rec.json_path}: refused: {r.reason}", file=sys.stderr)
        if not args.json:
            if not header_done:
                print(f"{'record':<34} {'kappa_per_s':>11} {'stderr':>9} {'r2':>7}  flag")
                header_done = True
            note = "" if r.links_from_record else "  (links: LAURA default)"
            print(f"{rec.name:<34} {r.kappa:>11.4f} {r.stderr:>9.4f} {r.r2:>7.4f}  {r.flag}"
                  + (f": {r.reason}" if r.reason else "") + note)
    if args.json:
        print(json.dumps(rows, indent=1, allow_nan=False))
    return 1 if failed else 0


def _add_advise(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "advise",
        help="where to put the micro-manipulator and which gains to use, for a description file",
        description=(
            "Read a manipulator description (TOML, see mmlib.manipulator; the thesis's "
            "manipulators are in mmlib/manipulators/) and report the locked modes, the gains, "
            "the eigenvalue kappa over the micro joint grid, the three prediction maps, each "
            "map's pick with its regret, the kappa-best configurations and the attainable "
            "bound: the largest kappa decentralised joint PD (diagonal P, D >= 0 on IM's "
            "joints; mmlib.bounds.damping_bound) reaches at each method's kappa-best "
            "configuration and at the MIM's pick, with each method's kappa as a fraction of "
            "it (mmlib.advise.decentralised_pd_bound)."),
    )
    p.add_argument("file", metavar="FILE", help="manipulator description (.toml)")
    p.add_argument("--method", choices=("im", "pped", "all"), default="all",
                   help="gain method (default all: the file's [design] methods)")
    p.add_argument("--grid", type=float, default=15.0, metavar="DEG",
                   help="grid step of the micro joints with a range (default 15 deg)")
    p.add_argument("--macro", action="append", default=[], metavar="JOINT=DEG",
                   help="change a macro joint angle of the file (repeatable), e.g. L2=45")
    p.add_argument("--out", metavar="DIR",
                   help="write tidy CSVs and PNGs (kappa surface, maps) to DIR")
    p.add_argument("--no-bound", action="store_true",
                   help="skip the attainable bound (the report says 'bound: not available', "
                        "the JSON has \"bound\": null)")
    p.add_argument("--json", action="store_true", help="print a JSON summary instead of text")
    p.set_defaults(func=_run_advise)


def _macro(items: Sequence[str]) -> dict:
    """``--macro JOINT=DEG`` options as ``{joint: deg}`` (CLIError naming the bad one)."""
    import math

    macro = {}
    for item in items:
        name, sep, val = item.partition("=")
        try:
            macro[name.strip()] = float(val)
        except ValueError:
            sep = ""
        if not sep or not math.isfinite(macro.get(name.strip(), math.nan)):
            raise CLIError(f"--macro {item!r}: expected JOINT=DEG, e.g. L2=45", 2)
    return macro


def _description(args: argparse.Namespace):
    """The description file of ``args.file`` with the ``--macro`` angles applied."""
    from . import manipulator

    desc = manipulator.load(args.file)
    macro = _macro(args.macro)
    return desc.with_macro(**macro) if macro else desc


def _print_result(args: argparse.Namespace, summary: dict, report: str, files) -> None:
    """``--json``: the summary with the files written; else the report and a line per file."""
    import json

    if args.json:
        summary["files"] = [str(f) for f in files]
        print(json.dumps(summary, indent=1, allow_nan=False))
    else:
        print(report)
        for f in files:
            print(f"wrote {f}")


def _run_advise(args: argparse.Namespace) -> int:
    from . import advise, manipulator

    try:
        desc = _description(args)
        methods = None if args.method == "all" else (args.method,)
        hook = None if args.no_bound else advise.decentralised_pd_bound
        adv = advise.advise(desc, methods=methods, step_deg=args.grid, bound=hook)
    except (manipulator.DescriptionError, ValueError) as exc:
        raise CLIError(str(exc), 2) from None
    files = advise.write(adv, args.out) if args.out else []
    _print_result(args, advise.summary(adv), advise.report(adv), files)
    return 0


def _add_study(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "study",
        help="the Chapter 5 study (kappa surfaces, maps, r2, picks) of a description file",
        description=(
            "Run the study the thesis ran for OLS (Chapter 5) on a manipulator description "
            "(TOML, see mmlib.manipulator): per configuration of the micro joint grid and per "
            "gain method, three named kappa readings (the first-mode pole, eq. 4.17-4.18; the "
            "slowest strain-carrying pole; the strain-energy fit of the simulated release "
            "from 1 cm of base deflection, §5.1.2), the CM, ADM and MIM maps, the r2 of each "
            "map against each method, each map's pick and its regret (mmlib.study). "
            "Configurations the method cannot trust are flagged and left out of every "
            "statistic."),
    )
    p.add_argument("file", metavar="FILE", help="manipulator description (.toml)")
    p.add_argument("--method", metavar="LIST",
                   help="comma-separated gain methods: im, pped, and behind an axially rigid "
                        "link pped_a, pped_b (default: the file's [design] methods)")
    p.add_argument("--grid", type=float, default=15.0, metavar="DEG",
                   help="grid step of the micro joints with a range (default 15 deg)")
    p.add_argument("--macro", action="append", default=[], metavar="JOINT=DEG",
                   help="change a macro joint angle of the file (repeatable), e.g. L2=45")
    p.add_argument("--no-time-history", action="store_true",
                   help="poles only: skip the simulated releases and their fits")
    p.add_argument("--out", metavar="DIR",
                   help="write kappa.csv, maps.csv, r2.csv, picks.csv, best.csv to DIR")
    p.add_argument("--json", action="store_true", help="print a JSON summary instead of text")
    p.set_defaults(func=_run_study)


def _run_study(args: argparse.Namespace) -> int:
    from . import manipulator, study

    try:
        desc = _description(args)
        methods = None
        if args.method is not None:
            methods = [m.strip() for m in args.method.split(",") if m.strip()]
            if not methods:
                raise CLIError(f"--method {args.method!r}: no method named", 2)
        if args.out:  # refuse an unusable --out before the study runs, not after
            from .io import ensure_writable_dir
            ensure_writable_dir(args.out)
        st = study.study(desc, methods=methods, step_deg=args.grid,
                         time_history=not args.no_time_history)
    except (manipulator.DescriptionError, ValueError) as exc:
        raise CLIError(str(exc), 2) from None
    files = study.write(st, args.out) if args.out else []
    _print_result(args, study.summary(st), study.report(st), files)
    return 0


#: Functions that each add one subcommand, in the order shown by ``--help``.
SUBCOMMANDS: list[Callable[[argparse._SubParsersAction], None]] = [
    _add_tables,
    _add_check,
    _add_notebooks,
    _add_testbed,
    _add_fit_impact,
    _add_kappa,
    _add_advise,
    _add_study,
    _add_import,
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
