"""Record files, their schema, the manifest and regeneration.

Layout under a records root (``data/raw/``)::

    impact/impact_I.csv.gz            impact/impact_I.json
    deployment/deploy_L2-015_pped_S1+045_S2-090.csv.gz  (+ .json)
    MANIFEST.sha256                   (``sha256sum -c`` format, records only)
    README.md                         (the schema, for people)

Each ``.csv.gz`` holds one test: a ``time_s`` column and one column per
channel, the unit in the column name (``S1_microstrain``, ``theta_S1_deg``,
``tau_S1_Nm``).  gzip with ``mtime = 0`` and no file name, so that the bytes
depend only on the content.  The ``.json`` sidecar holds the configuration,
rates, channel descriptions, gauge positions, gains, the test-bed version and
seed and ``"provenance": "synthetic"``; :func:`read_record` validates it and
reports a bad file or field by name.

References
----------
Van Vliet (1997), §2.4.1, §2.5.2, §6.1.
"""

from __future__ import annotations

import contextlib
import gzip
import io
import os
import shutil
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from .. import data as data_mod
from ..data import DataError, sha256_file  # the test bed may use the analysis side, never the reverse
from ..io import write_bytes_atomic, write_json_atomic, write_text_atomic
from ..parallel import pmap
from ..recipes import IM_REDUCTION, IM_ZETA
from .campaign import all_specs
from .compare import compare_records
from .experiments import (DEPLOY_TIMES, DEPLOYMENT_END_S, IMPACT_DURATION_S, LAURA_GAINS,
                          LAURA_TORQUE_LIMITS, TABLE_6_1, ImpactPulse, Record, StiffPD, Spec,
                          simulate)
from ..models import FlexibleLink
from .instruments import Instruments
from .truth import GAUGES, TruthParameters

__all__ = ["TESTBED_VERSION", "MANIFEST", "REQUIRED_META", "record_path", "write_record",
           "read_record", "sha256_file", "write_manifest", "check_manifest",
           "generate", "regenerate", "check_regeneration", "RegenerationCheck",
           "default_settings", "RecordError", "FLOAT_FORMATS", "Terminated",
           "terminate_on_sigterm"]

#: Version of the test bed; changes whenever the records would change.
TESTBED_VERSION = "1.4.0"
#: Manifest file name.
MANIFEST = "MANIFEST.sha256"
#: Sidecar fields every test-bed record has (:data:`mmlib.data.REQUIRED_FIELDS` and
#: :data:`mmlib.data.SYNTHETIC_FIELDS`, which :func:`read_record` checks).
REQUIRED_META = data_mod.REQUIRED_FIELDS + data_mod.SYNTHETIC_FIELDS
#: Decimals written per channel unit (CSV text).
FLOAT_FORMATS = {"s": 2, "microstrain": 2, "deg": 5, "Nm": 4}


class RecordError(ValueError):
    """A record file or its sidecar is missing, malformed or inconsistent."""


def record_path(root: str | os.PathLike, record_id: str, kind: str) -> tuple[Path, Path]:
    """``(csv_gz, json)`` paths of a record under ``root``."""
    sub = {"impact": "impact", "deployment": "deployment"}.get(kind)
    if sub is None:
        raise RecordError(f"record {record_id}: unknown kind {kind!r}")
    d = Path(root) / sub
    return d / f"{record_id}.csv.gz", d / f"{record_id}.json"


def _channel_info(col: str) -> dict:
    name, unit = col.rsplit("_", 1)
    if name == "time":
        desc = "time (s); the sidecar field time_reference says where t = 0 is"
    elif name in GAUGES:
        desc = (f"bending strain of gauge {name} (tension positive on the gauged face), "
                "sampled at 4000 Hz and averaged on line over the 40 samples ending at "
                "the time stamp")
    elif name.startswith("theta_L"):
        desc = (f"LAURA{name[-1]} encoder angle (rotor relative to the joint input, "
                "output referred; 214400 pulses/rev), absolute, at the time stamp")
    elif name.startswith("theta_S"):
        ppr = 8000 if name.endswith("1") else 10000
        desc = f"SARA{name[-1]} encoder joint angle ({ppr} pulses/rev), at the time stamp"
    elif name.startswith("tau_"):
        desc = (f"commanded torque of joint {name[4:]} (after saturation), held over the "
                "4000 Hz control period starting at the time stamp")
    else:  # pragma: no cover
        desc = ""
    return dict(name=col, unit=unit, description=desc)


def _csv_bytes(df: pd.DataFrame) -> bytes:
    out = pd.DataFrame(index=df.index)
    for c in df.columns:
        unit = c.rsplit("_", 1)[1]
        d = FLOAT_FORMATS[unit]
        v = np.round(df[c].to_numpy(float), d)
        v[v == 0] = 0.0  # no "-0.00"
        out[c] = [f"{x:.{d}f}" for x in v]
    buf = io.StringIO()
    out.to_csv(buf, index=False, lineterminator="\n")
    return gzip.compress(buf.getvalue().encode("utf-8"), compresslevel=9, mtime=0)


def _sidecar(rec: Record, *, params: TruthParameters, inst: Instruments, pulse: ImpactPulse,
             stiff: StiffPD, data_file: str) -> dict:
    s = rec.spec
    g = rec.meta["gains"]
    tp_d = params.describe()
    gauge_pos = {}
    # the design model's link (the analysis reads EI and the flexible length from here)
    fl = FlexibleLink("link", 0.0, 0.0)
    links = [dict(name=f"link{i}", flexible_length_m=fl.length, EI_Nm2=fl.E * fl.I)
             for i in (1, 2)]
    for i, gname in enumerate(GAUGES):
        link = "link1" if i < 2 else "link2"
        gauge_pos[gname] = dict(link=link, position_m=params.gauge_positions[i],
                                measured_from="proximal end of the 0.500 m flexible length "
                                              "(after the Table 2.2 extension)",
                                face=params.gauge_face, half_thickness_m=0.00635 / 2)
    meta = dict(
        record_id=s.record_id,
        kind=s.kind,
        provenance="synthetic",
        description=("Virtual LAURA-SARA test bed (mmlib.testbed); stands in for the "
                     "unpublished laboratory records of Van Vliet (1997)."),
        testbed_version=TESTBED_VERSION,
        seed=rec.meta["seed"],
        configuration=dict(theta_L2_deg=s.theta_L2, theta_S1_deg=s.theta_S1,
                           theta_S2_deg=s.theta_S2, theta_S3_deg=s.theta_S3,
                           config=s.config or None, method=s.method or None,
                           series=s.series if s.kind == "deployment" else None,
                           sara="locked (mechanically)" if s.kind == "impact" else "actuated"),
        sampling_rate_hz=inst.record_rate_hz,
        control_rate_hz=inst.control_rate_hz,
        gauge_sample_rate_hz=inst.control_rate_hz,
        gauge_average_samples=inst.decimation,
        data_file=data_file,
        event_time_s=0.0,
        links=links,
        channels=[_channel_info(c) for c in rec.data.columns],
        gauge_positions=gauge_pos,
        instruments=inst.describe(),
        truth_model=tp_d,
    )
    if s.kind == "impact":
        meta["time_reference"] = "t = 0 at the start of the impact pulse"
        meta["duration_s"] = IMPACT_DURATION_S
        meta["impact"] = dict(peak_N=pulse.peak_N, duration_s=pulse.duration_s,
                              direction_deg=pulse.direction_deg, shape="half sine",
                              point="LAURA elbow joint axis (frame L2i origin)")
        meta["controller"] = dict(laura_P_Nm_per_rad=list(LAURA_GAINS), laura_D=0.0,
                                  sara="mechanically locked")
    else:
        L1s, L1f, L2s, L2f = TABLE_6_1[int(s.theta_L2)]
        meta["time_reference"] = ("t = 0 at the switch from stiff PD to the damping gains; "
                                  "LAURA moves from t = -5 s to t = -2 s")
        meta["trajectory"] = dict(laura1_start_deg=L1s, laura1_finish_deg=L1f,
                                  laura2_start_deg=L2s, laura2_finish_deg=L2f,
                                  t_start_s=DEPLOY_TIMES[0], t_finish_s=DEPLOY_TIMES[1],
                                  t_switch_s=DEPLOY_TIMES[2], t_end_s=DEPLOYMENT_END_S,
                                  profile="constant joint rate (Table 6.1)")
        meta["controller"] = dict(
            laura_P_Nm_per_rad=list(LAURA_GAINS), laura_D=0.0,
            laura_torque_limits_Nm=list(LAURA_TORQUE_LIMITS),
            sara_torque_limits_Nm=list(params.sara_torque_limits),
            sara_joints=["S1", "S2", "S3"],
            stiff_pd=dict(freq_hz=stiff.freq_hz, zeta=stiff.zeta,
                          P_Nm_per_rad=np.asarray(g["stiff_P"]).tolist(),
                          D_Nm_s_per_rad=np.asarray(g["stiff_D"]).tolist()),
            damping=dict(method=s.method, diagonal=s.series != "full", zeta=IM_ZETA,
                         reduction=IM_REDUCTION if s.method == "im" else None,
                         decoupled=(s.series != "undecoupled") if s.method == "pped" else None,
                         computed_by="mmlib.recipes.laura_sara_gains (design model)",
                         joints=g["joints"], locked_by_stiff_pd=g["locked"],
                         P_Nm_per_rad=np.asarray(g["P"]).tolist(),
                         D_Nm_s_per_rad=np.asarray(g["D"]).tolist(), **g["info"]),
            rate_estimate="backward difference + FIR(50) low-pass (instruments.fir_*)",
        )
    return meta


def write_record(root, rec: Record, **settings) -> tuple[Path, Path]:
    """Write one record (``.csv.gz`` and ``.json``) atomically under ``root``."""
    csv_path, json_path = record_path(root, rec.spec.record_id, rec.spec.kind)
    meta = _sidecar(rec, data_file=csv_path.name, **settings)
    write_bytes_atomic(_csv_bytes(rec.data), csv_path)
    write_json_atomic(meta, json_path)
    return csv_path, json_path


def read_record(path: str | os.PathLike) -> tuple[pd.DataFrame, dict]:
    """Read a record (give the ``.csv.gz`` or the ``.json``) and validate it.

    The test bed reads its records through the analysis side's one reader,
    :func:`mmlib.data.read_record` (the schema of ``data/raw/README.md`` and
    ``mmlib/record.schema.json``; checksums when a manifest applies).

    Returns
    -------
    data : pandas.DataFrame
    meta : dict

    Raises
    ------
    RecordError
        Naming the file and the field that is missing or inconsistent (the
        :class:`mmlib.data.DataError`'s message).
    """
    try:
        rec = data_mod.read_record(path)
    except DataError as exc:
        raise RecordError(str(exc)) from exc
    return rec.frame, rec.meta


def _record_files(root: Path) -> list[Path]:
    files = []
    for sub in ("impact", "deployment"):
        d = root / sub
        if d.is_dir():
            files += sorted(p for p in d.iterdir()
                            if p.is_file() and (p.name.endswith(".csv.gz")
                                                or p.suffix == ".json"))
    return files


def write_manifest(root: str | os.PathLike) -> Path:
    """Write ``root/MANIFEST.sha256`` over every record file (``sha256sum`` format)."""
    root = Path(root)
    lines = [f"{sha256_file(p)}  {p.relative_to(root).as_posix()}\n"
             for p in _record_files(root)]
    return write_text_atomic("".join(lines), root / MANIFEST)


def _parse_manifest(path: Path) -> dict:
    if not path.exists():
        raise RecordError(f"{path}: manifest missing")
    try:
        return data_mod.read_manifest(path)
    except DataError as exc:
        raise RecordError(str(exc)) from exc


def check_manifest(root: str | os.PathLike, manifest: str | os.PathLike | None = None,
                   *, only: set | None = None) -> list[str]:
    """Compare the record files under ``root`` with a manifest.

    Parameters
    ----------
    root : path
        Records root.
    manifest : path, optional
        Manifest file (default ``root/MANIFEST.sha256``).
    only : set of str, optional
        Relative paths to check (others in the manifest are ignored); by
        default every manifest entry, and record files not listed are
        reported.

    Returns
    -------
    list of str
        Problems (empty when everything matches).
    """
    root = Path(root)
    entries = _parse_manifest(Path(manifest) if manifest else root / MANIFEST)
    problems = []
    for rel, digest in entries.items():
        if only is not None and rel not in only:
            continue
        p = root / rel
        if not p.exists():
            problems.append(f"{rel}: missing")
        elif sha256_file(p) != digest:
            problems.append(f"{rel}: checksum differs from the manifest")
    if only is None:
        for p in _record_files(root):
            rel = p.relative_to(root).as_posix()
            if rel not in entries:
                problems.append(f"{rel}: not in the manifest")
    else:
        for rel in only:
            if rel not in entries:
                problems.append(f"{rel}: not in the manifest")
    return problems


# --------------------------------------------------------------------------
# generation
# --------------------------------------------------------------------------
class Terminated(KeyboardInterrupt):
    """Raised in the main process on SIGTERM (see :func:`terminate_on_sigterm`)."""


def terminate_on_sigterm() -> None:
    """SIGTERM raises :class:`Terminated`, SIGINT ``KeyboardInterrupt`` (main thread only).

    Both unwind through :func:`generate` (:func:`mmlib.parallel.pmap` kills the
    workers) and the ``except BaseException`` cleanup of :func:`regenerate`
    (staging folder removed).
    """
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        return

    def _raise(signum, frame):
        raise Terminated(signum)

    signal.signal(signal.SIGTERM, _raise)
    # a process started in the background of a script inherits SIGINT ignored: restore
    # Python's Ctrl-C (KeyboardInterrupt) so that SIGINT to the process group stops the run
    signal.signal(signal.SIGINT, signal.default_int_handler)


def _remove_stale_staging(parent: Path, say) -> None:
    """Remove ``.raw-new-PID-*`` / ``.raw-old-PID`` folders of processes no longer running."""
    for d in sorted(parent.glob(".raw-new-*")) + sorted(parent.glob(".raw-old-*")):
        if not d.is_dir():
            continue
        parts = d.name.split("-")
        pid = int(parts[2]) if len(parts) > 2 and parts[2].isdigit() else None
        if pid is not None and pid != os.getpid():
            try:
                os.kill(pid, 0)
                continue  # a live run owns it
            except ProcessLookupError:
                pass
            except PermissionError:
                continue
        shutil.rmtree(d, ignore_errors=True)
        say(f"removed stale staging folder {d} (left by an interrupted run)")


def default_settings() -> dict:
    """The settings every committed record is simulated with (keyword arguments of
    :func:`~mmlib.testbed.experiments.simulate` and :func:`write_record`)."""
    return dict(params=TruthParameters.calibrated(), inst=Instruments(), pulse=ImpactPulse(),
                stiff=StiffPD())


def _generate_group(args) -> list[str]:
    specs, root, stream = args
    st = default_settings()
    if stream is None:
        prog = None
    else:  # a worker process prints to the parent's stream (stdout, or stderr with --json)
        def prog(msg):
            print(msg, file=getattr(sys, stream), flush=True)
        prog(f"  simulating {len(specs)} {specs[0].kind} records in process {os.getpid()}")
    recs = simulate(specs, progress=prog, **st)
    out = []
    for r in recs:
        c, j = write_record(root, r, **st)
        out += [str(c), str(j)]
    return out


def _stdout_name() -> str:
    """``"stderr"`` when :data:`sys.stdout` writes to file descriptor 2 (redirected)."""
    try:
        return "stderr" if sys.stdout.fileno() == 2 else "stdout"
    except (AttributeError, OSError, ValueError):  # a captured stream
        return "stdout"


def select(pattern: str | None = None) -> list[Spec]:
    """Specs whose record id contains ``pattern`` (all when None)."""
    specs = all_specs()
    if pattern:
        specs = [s for s in specs if pattern in s.record_id]
    return specs


def generate(root: str | os.PathLike, specs: list[Spec] | None = None, *, jobs: int = 2,
             progress=print) -> list[Path]:
    """Simulate ``specs`` (default: all) and write their records under ``root``.

    Deployments are simulated in groups of one LAURA angle, method and series (up to 64
    records per task), spread over ``jobs`` processes by
    :func:`mmlib.parallel.pmap` (or over a Dask cluster inside
    ``joblib.parallel_config(backend="dask")``); the records do not depend on where
    they were simulated.
    """
    specs = all_specs() if specs is None else specs
    groups = {}
    for s in specs:
        key = (s.kind, s.theta_L2 if s.kind == "deployment" else 0, s.method, s.series)
        groups.setdefault(key, []).append(s)
    stream = None if progress is None else _stdout_name()
    tasks = [(g, str(root), stream) for g in groups.values()]
    written = []
    t0 = time.time()
    say = progress or (lambda *_: None)
    say(f"test bed {TESTBED_VERSION}: {len(specs)} records in {len(tasks)} batches, "
        f"{jobs} process(es)")
    # pmap: results in task order; an exception here (Ctrl-C, SIGTERM's Terminated, a
    # worker's error) closes it, which kills the workers before it propagates
    with contextlib.closing(pmap(_generate_group, tasks, jobs=jobs)) as results:
        for i, files in enumerate(results, 1):
            written += [Path(f) for f in files]
            say(f"batch {i}/{len(tasks)} done ({len(files) // 2} records, "
                f"{time.time() - t0:.0f} s)")
    return written


def regenerate(target: str | os.PathLike, *, write: bool = False, pattern: str | None = None,
               jobs: int = 2, progress=print) -> list[str]:
    """Regenerate records: replace ``data/raw`` (``write``), or check them.

    The check (the default) is :func:`check_regeneration`; this returns its problems.

    Parameters
    ----------
    target : path
        The records root (``data/raw``).
    write : bool
        Replace ``target``'s records and manifest by the regenerated ones (all
        records only); the new tree is built next to ``target`` and swapped in
        with two renames, and the README is carried over.
    pattern : str, optional
        Only records whose id contains it (check mode only).
    jobs : int
    progress : callable or None

    Returns
    -------
    list of str
        Problems found by the check (empty on success or after writing).
    """
    target = Path(target)
    say = progress or (lambda *_: None)
    if write:
        if pattern:
            raise RecordError("--write regenerates every record; do not combine with --only")
        target.parent.mkdir(parents=True, exist_ok=True)
        _remove_stale_staging(target.parent, say)
        scratch = Path(tempfile.mkdtemp(prefix=f".raw-new-{os.getpid()}-", dir=target.parent))
        try:
            generate(scratch, jobs=jobs, progress=progress)
            write_manifest(scratch)
            readme = target / "README.md"
            if readme.exists():
                shutil.copy2(readme, scratch / "README.md")
            lab = target / "laboratory"  # laboratory records are kept, with their manifest
            if lab.is_dir():
                shutil.copytree(lab, scratch / "laboratory")
            old = None
            if target.exists():
                old = target.with_name(f".raw-old-{os.getpid()}")
                os.replace(target, old)
            os.replace(scratch, target)
            if old is not None:
                shutil.rmtree(old)
        except BaseException:
            shutil.rmtree(scratch, ignore_errors=True)
            raise
        say(f"wrote {target} and {target / MANIFEST}")
        return []
    return check_regeneration(target, pattern=pattern, jobs=jobs, progress=progress).problems


@dataclass
class RegenerationCheck:
    """What :func:`check_regeneration` found.

    Attributes
    ----------
    comparisons : list of mmlib.testbed.compare.Comparison
        One per regenerated record, in generation order.
    problems : list of str
        Every reason to fail: records that differ beyond tolerance, committed files
        whose checksums disagree with the manifest, records missing on either side.
    """

    comparisons: list = field(default_factory=list)
    problems: list = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.problems

    def counts(self) -> dict:
        """Status -> number of records."""
        out: dict = {}
        for c in self.comparisons:
            out[c.status] = out.get(c.status, 0) + 1
        return out

    def summary(self) -> str:
        """One line: the counts and the verdict."""
        n = self.counts()
        parts = [f"{n.get(k, 0)} {k}" for k in ("identical", "within tolerance", "differs")]
        verdict = ("regenerated records agree with the committed ones" if self.ok
                   else f"{len(self.problems)} problem(s)")
        return f"{len(self.comparisons)} records: " + ", ".join(parts) + f"; {verdict}"

    def as_dict(self) -> dict:
        """The same facts for ``--json``."""
        return dict(ok=self.ok, counts=self.counts(), problems=list(self.problems),
                    records=[c.as_dict() for c in self.comparisons], summary=self.summary())


def check_regeneration(target: str | os.PathLike, *, pattern: str | None = None,
                       jobs: int = 2, progress=print) -> RegenerationCheck:
    """Regenerate records into a scratch folder and compare them with the committed ones.

    A record whose files have the manifest's checksums is ``identical``; any other is
    compared by what it means (:func:`mmlib.testbed.compare.compare_records`: every
    channel, κ or the impact fit, and the sidecar, within the measured tolerances of
    :data:`mmlib.testbed.compare.TOLERANCES`) and is ``within tolerance`` or
    ``differs``.  The committed files are checked against the manifest as well
    (integrity: those must match byte for byte).

    Parameters
    ----------
    target : path
        The records root (``data/raw``).
    pattern : str, optional
        Only records whose id contains it.
    jobs : int
    progress : callable or None
        Gets the generation's progress and one line per record.
    """
    target = Path(target)
    say = progress or (lambda *_: None)
    out = RegenerationCheck()
    with tempfile.TemporaryDirectory(prefix="mmlib-testbed-") as tmp:
        specs = select(pattern)
        if not specs:
            raise RecordError(f"no record id contains {pattern!r}")
        files = generate(tmp, specs, jobs=jobs, progress=progress)
        rel = {Path(f).relative_to(tmp).as_posix() for f in files}
        entries = _parse_manifest(target / MANIFEST)
        committed = check_manifest(target, only=rel if pattern else None)
        out.problems += [f"committed {p}" for p in committed]
        bad = {p.split(":", 1)[0] for p in committed}
        for s in specs:
            new_c, new_j = record_path(tmp, s.record_id, s.kind)
            old_c, old_j = record_path(target, s.record_id, s.kind)
            rels = [q.relative_to(target).as_posix() for q in (old_c, old_j)]
            if any(r in bad or r not in entries for r in rels):
                continue  # reported by the integrity check
            same = all(entries[r] == sha256_file(q) for r, q in zip(rels, (new_c, new_j)))
            try:
                comp = compare_records(old_c, new_c, identical=same)
            except DataError as exc:
                out.problems.append(f"{s.record_id}: {exc}")
                continue
            out.comparisons.append(comp)
            say(comp.line())
            if not comp.ok:
                out.problems.append(comp.line())
        if pattern is None:
            listed = set(entries)
            out.problems += [f"{r}: in the manifest but not generated"
                             for r in sorted(listed - rel)]
    say(out.summary())
    return out
