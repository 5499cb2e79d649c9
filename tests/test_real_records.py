"""Records as they come from a real rig (issue 12): each bad record is built in a temporary
folder from a copy of a committed record; nothing under data/ changes.

Every case either gives the clean record's answer (gauge offset: kappa within 1 %, zeta within
5 %) or is refused with a one-line message naming the file and the field, with a non-zero exit.
"""

import gzip
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from mmlib import paths
from mmlib.cli import main
from mmlib.data import DataError, read_record
from mmlib.experiment import KAPPA_WINDOW, experiment_kappa
from mmlib.impact import fit_impact_record

RAW = paths.DATA_RAW
IMPACT = "impact_IV"
DEPLOY = "deploy_L2-015_im_S1+045_S2-090"
GAUGES = ("S1", "S2", "S3", "S4")


def _data_state():
    import hashlib

    return sorted((str(p.relative_to(paths.DATA)), hashlib.sha256(p.read_bytes()).hexdigest())
                  for p in paths.DATA.rglob("*") if p.is_file())


@pytest.fixture(scope="module", autouse=True)
def data_untouched():
    before = _data_state()
    yield
    assert _data_state() == before, "a test changed files under data/"


def _copy(tmp_path: Path, name: str, sub: str) -> Path:
    for ext in (".csv.gz", ".json"):
        shutil.copy2(RAW / sub / f"{name}{ext}", tmp_path / f"{name}{ext}")
    return tmp_path / name


def _edit(base: Path, frame=None, meta=None) -> Path:
    """Rewrite a copied record: ``frame(df) -> df`` and ``meta(dict) -> None``."""
    csv, js = base.with_name(base.name + ".csv.gz"), base.with_name(base.name + ".json")
    if frame is not None:
        with gzip.open(csv, "rb") as fh:
            df = pd.read_csv(fh)
        df = frame(df)
        with gzip.open(csv, "wt") as fh:
            df.to_csv(fh, index=False)
    if meta is not None:
        m = json.loads(js.read_text())
        meta(m)
        js.write_text(json.dumps(m))
    return base


def _add(c):
    def f(df):
        for g in GAUGES:
            df[f"{g}_microstrain"] = df[f"{g}_microstrain"] + c
        return df
    return f


@pytest.fixture(scope="module")
def clean_kappa():
    return experiment_kappa(read_record(RAW / "deployment" / DEPLOY), KAPPA_WINDOW).kappa


@pytest.fixture(scope="module")
def clean_zeta():
    return {f.gauge: f.fit.zeta[0] for f in fit_impact_record(RAW / "impact" / IMPACT)}


def _run(capsys, *argv):
    code = main(list(argv))
    cap = capsys.readouterr()
    return code, cap.out, cap.err


def _one_line_error(err: str, *needles):
    lines = [l for l in err.splitlines() if l.strip()]
    assert lines and all(l.startswith("error: ") for l in lines), err
    assert "Traceback" not in err
    for n in needles:
        assert n in err, (n, err)


# -- 1. offsets -------------------------------------------------------------------------
@pytest.mark.parametrize("c", [2.0, 5.0, 100.0])
def test_impact_offset_leaves_zeta(tmp_path, clean_zeta, c):
    rec = _edit(_copy(tmp_path, IMPACT, "impact"), frame=_add(c))
    fits = fit_impact_record(rec)
    for f in fits:
        assert f.fit.zeta[0] == pytest.approx(clean_zeta[f.gauge], rel=0.05)
        assert f.fit.offset == pytest.approx(c, abs=0.5)


@pytest.mark.parametrize("c", [100.0, 1000.0, -3000.0])
def test_kappa_offset_leaves_kappa(tmp_path, clean_kappa, c):
    rec = _edit(_copy(tmp_path, DEPLOY, "deployment"), frame=_add(c))
    r = experiment_kappa(read_record(rec), KAPPA_WINDOW)
    assert r.flag == "ok"
    assert r.kappa == pytest.approx(clean_kappa, rel=0.01)


def test_kappa_strain_zero_none_is_biased_by_an_offset(tmp_path, clean_kappa):
    """The alternative reading (strain as recorded) is what the offset term protects from."""
    import dataclasses

    rec = _edit(_copy(tmp_path, DEPLOY, "deployment"), frame=_add(1000.0))
    r = experiment_kappa(read_record(rec), dataclasses.replace(KAPPA_WINDOW, strain_zero="none"))
    assert not (r.flag == "ok" and abs(r.kappa / clean_kappa - 1) < 0.01)


# -- 2. guards of kappa, exit status and --json ---------------------------------------------
def test_kappa_refuses_clipped_gauges(tmp_path, capsys):
    def clip(df):
        y = df["S1_microstrain"]
        lim = 0.5 * y[df.time_s >= 1].abs().max()
        df["S1_microstrain"] = y.clip(-lim, lim)
        return df
    rec = _edit(_copy(tmp_path, DEPLOY, "deployment"), frame=clip)
    code, out, err = _run(capsys, "kappa", str(rec), "--json")
    assert code == 1
    (row,) = json.loads(out)
    assert row["flag"] == "refused" and "clipped" in row["reason"] and row["kappa_per_s"] is None
    assert "r2" in row
    _one_line_error(err, str(rec) + ".json", "clipped")


def test_kappa_refuses_a_constant_gauge(tmp_path, capsys):
    def dead(df):
        df["S3_microstrain"] = 0.0
        return df
    rec = _edit(_copy(tmp_path, DEPLOY, "deployment"), frame=dead)
    code, out, err = _run(capsys, "kappa", str(rec))
    assert code == 1 and "constant" in err and "S3" in err


def test_kappa_several_records_each_a_line_any_refusal_fails(tmp_path, capsys):
    good = _copy(tmp_path, DEPLOY, "deployment")
    d2 = tmp_path / "b"
    d2.mkdir()
    bad = _edit(_copy(d2, DEPLOY, "deployment"), frame=lambda df: df[df.time_s < 1.3])
    code, out, err = _run(capsys, "kappa", str(good), str(bad), "--json")
    assert code == 1
    rows = json.loads(out)
    assert [r["flag"] for r in rows] == ["ok", "refused"]
    assert all({"flag", "reason", "r2"} <= set(r) for r in rows)
    assert rows[0]["r2"] > 0.9 and rows[1]["reason"]


# -- 3. time origin -------------------------------------------------------------------------
def test_event_time_s_moves_the_origin(tmp_path, clean_kappa, clean_zeta, capsys):
    def shift(df):
        df["time_s"] = (df["time_s"] + 1000.0).round(2)
        return df
    rec = _edit(_copy(tmp_path, DEPLOY, "deployment"), frame=shift,
                meta=lambda m: m.update(event_time_s=1000.0))
    assert experiment_kappa(read_record(rec), KAPPA_WINDOW).kappa == pytest.approx(clean_kappa,
                                                                                     rel=1e-6)
    imp = _edit(_copy(tmp_path, IMPACT, "impact"), frame=shift,
                meta=lambda m: m.update(event_time_s=1000.0))
    z = {f.gauge: f.fit.zeta[0] for f in fit_impact_record(imp)}
    assert z == pytest.approx(clean_zeta, rel=1e-6)
    # shifted stamps without the field: refused, naming it
    d2 = tmp_path / "b"
    d2.mkdir()
    rec2 = _edit(_copy(d2, DEPLOY, "deployment"), frame=shift,
                 meta=lambda m: m.pop("event_time_s", None))
    code, _, err = _run(capsys, "kappa", str(rec2))
    assert code == 1
    _one_line_error(err, "event_time_s", str(rec2) + ".json")


def test_committed_records_write_event_time_and_links():
    for sub, name in (("impact", IMPACT), ("deployment", DEPLOY)):
        m = json.loads((RAW / sub / f"{name}.json").read_text())
        assert m["event_time_s"] == 0.0
        assert {lk["name"] for lk in m["links"]} == {str(g["link"])
                                                      for g in m["gauge_positions"].values()}


# -- 4. kind -------------------------------------------------------------------------------
def test_commands_name_the_wrong_kind(capsys):
    code, _, err = _run(capsys, "fit-impact", DEPLOY)
    assert code == 1
    _one_line_error(err, "'kind'", "'deployment'", "needs an 'impact' record")
    code, _, err = _run(capsys, "kappa", IMPACT)
    assert code == 1
    _one_line_error(err, "'kind'", "needs a 'deployment' record")


# -- 5. link geometry -------------------------------------------------------------------------
def test_unknown_link_and_gauge_outside_the_link(tmp_path, capsys):
    def unknown(m):
        m["gauge_positions"]["S1"]["link"] = "link9"
    rec = _edit(_copy(tmp_path, DEPLOY, "deployment"), meta=unknown)
    code, _, err = _run(capsys, "kappa", str(rec))
    assert code == 1
    _one_line_error(err, "gauge_positions.S1.link", "link9")
    d2 = tmp_path / "b"
    d2.mkdir()

    def outside(m):
        m["gauge_positions"]["S2"]["position_m"] = 0.7
    rec = _edit(_copy(d2, DEPLOY, "deployment"), meta=outside)
    code, _, err = _run(capsys, "kappa", str(rec))
    assert code == 1
    _one_line_error(err, "gauge_positions.S2.position_m", "outside")


def test_links_scale_energy_not_kappa(tmp_path, clean_kappa):
    """Stiffer links scale V, not its decay: κ is the same with any common EI."""
    def stiff(m):
        for lk in m["links"]:
            lk["EI_Nm2"] *= 3.0
    rec = _edit(_copy(tmp_path, DEPLOY, "deployment"), meta=stiff)
    assert experiment_kappa(read_record(rec), KAPPA_WINDOW).kappa == pytest.approx(
        clean_kappa, rel=1e-6)


def test_without_links_laura_is_used_and_said(tmp_path, clean_kappa, capsys):
    rec = _edit(_copy(tmp_path, DEPLOY, "deployment"), meta=lambda m: m.pop("links"))
    code, out, _ = _run(capsys, "kappa", str(rec))
    assert code == 0 and "LAURA default" in out
    r = experiment_kappa(read_record(rec), KAPPA_WINDOW)
    assert not r.links_from_record and r.kappa == pytest.approx(clean_kappa, rel=1e-9)


def test_one_gauge_per_link_cantilever_mode_shape():
    """One gauge on a clamped-free link in its first mode gives the beam's exact energy."""
    from mmlib.strain import cantilever_curvature_shape, gauge_strain_energy

    L, EI, c = 0.8, 40.0, 0.003
    x = np.linspace(0.0, L, 20001)
    kap = 0.01 * cantilever_curvature_shape(x, L)          # curvature of the mode (1/m)
    U_exact = 0.5 * EI * np.trapezoid(kap * kap, x)
    xg = 0.2
    eps = -c * 0.01 * cantilever_curvature_shape(xg, L) * 1e6    # microstrain at the gauge
    U = gauge_strain_energy({"G": [eps]}, {"G": {"link": "a", "position_m": xg,
                                                 "half_thickness_m": c}},
                            links={"a": (EI, L)})
    assert U[0] == pytest.approx(U_exact, rel=1e-6)


# -- 6. one schema: units ------------------------------------------------------------------
def test_units_micro_epsilon_and_degree_accepted(tmp_path, clean_kappa):
    def cols(df):
        return df.rename(columns=lambda c: c.replace("_microstrain", "_µε").replace("_deg", "_°"))

    def meta(m):
        for ch in m["channels"]:
            ch["name"] = ch["name"].replace("_microstrain", "_µε").replace("_deg", "_°")
            ch["unit"] = {"microstrain": "µε", "deg": "°"}.get(ch["unit"], ch["unit"])
    rec = read_record(_edit(_copy(tmp_path, DEPLOY, "deployment"), frame=cols, meta=meta))
    assert "S1_microstrain" in rec.frame and "theta_S1_deg" in rec.frame
    assert experiment_kappa(rec, KAPPA_WINDOW).kappa == pytest.approx(clean_kappa, rel=1e-9)


def test_synthetic_needs_testbed_fields_laboratory_does_not(tmp_path):
    rec = _edit(_copy(tmp_path, IMPACT, "impact"), meta=lambda m: m.pop("seed"))
    with pytest.raises(DataError, match="'seed'"):
        read_record(rec)
    _edit(rec, meta=lambda m: m.update(provenance="laboratory"))
    assert read_record(rec).meta["provenance"] == "laboratory"


def test_laboratory_folder_has_its_own_manifest(tmp_path, monkeypatch):
    from mmlib import data

    raw = tmp_path / "raw"
    lab = raw / data.LABORATORY_DIR
    lab.mkdir(parents=True)
    rec = _edit(_copy(lab, IMPACT, "impact"), meta=lambda m: m.update(provenance="laboratory"))
    monkeypatch.setattr(paths, "DATA_RAW", raw)
    with pytest.raises(DataError, match="manifest not found"):
        read_record(rec)
    (lab / data.MANIFEST_NAME).write_text("".join(
        f"{data.sha256_file(lab / f)}  {f}\n" for f in (f"{IMPACT}.csv.gz", f"{IMPACT}.json")))
    assert read_record(rec).verified


# -- 7. no traceback; messages name the file and the field ------------------------------------
def test_gauge_positions_empty_and_missing_position(tmp_path, capsys):
    rec = _edit(_copy(tmp_path, DEPLOY, "deployment"), meta=lambda m: m.update(gauge_positions=[]))
    code, _, err = _run(capsys, "kappa", str(rec))
    assert code == 1
    _one_line_error(err, "'gauge_positions'", str(rec) + ".json")
    d2 = tmp_path / "b"
    d2.mkdir()
    rec = _edit(_copy(d2, DEPLOY, "deployment"),
                meta=lambda m: m["gauge_positions"]["S1"].pop("position_m"))
    code, _, err = _run(capsys, "kappa", str(rec))
    assert code == 1
    _one_line_error(err, "gauge_positions.S1.position_m", "required field missing")


def test_a_strain_channel_without_a_position_is_refused(tmp_path, capsys):
    # dropping the gauge would change the energy silently (one gauge on link 1 instead of two)
    rec = _edit(_copy(tmp_path, DEPLOY, "deployment"),
                meta=lambda m: m["gauge_positions"].pop("S2"))
    code, _, err = _run(capsys, "kappa", str(rec))
    assert code == 1
    _one_line_error(err, "gauge_positions.S2", "S2_microstrain")


def test_directory_path_says_so(tmp_path, capsys):
    code, _, err = _run(capsys, "kappa", str(tmp_path))
    assert code == 1
    _one_line_error(err, "is a directory")


def test_dropped_rows_are_a_gap_at_a_row(tmp_path, capsys):
    rec = _edit(_copy(tmp_path, IMPACT, "impact"),
                frame=lambda df: df.drop(index=range(300, 310)).reset_index(drop=True))
    code, _, err = _run(capsys, "fit-impact", str(rec))
    assert code == 1
    _one_line_error(err, "'time_s'", "gap of 10 missing sample(s) at data row 301")


def test_tables_with_a_corrupted_record_no_traceback(tmp_path):
    raw = tmp_path / "raw"
    (raw / "impact").mkdir(parents=True)
    for cfg in ("I", "II", "III", "IV"):
        _copy(raw / "impact", f"impact_{cfg}", "impact")
    shutil.copy2(RAW / "MANIFEST.sha256", raw / "MANIFEST.sha256")
    with open(raw / "impact" / "impact_II.csv.gz", "r+b") as fh:   # damage the bytes
        fh.seek(200)
        fh.write(b"\0" * 16)
    code = ("import sys; from pathlib import Path; import mmlib.paths as p; "
            f"p.DATA_RAW = Path({str(raw)!r}); from mmlib.cli import main; "
            f"sys.exit(main(['tables', 'table_2_5', '--out', {str(tmp_path / 'out')!r}]))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=600, env=dict(os.environ, MMLIB_CACHE="0"))
    assert out.returncode == 1, out.stderr
    err = [l for l in out.stderr.splitlines() if l.startswith("error:")]
    assert len(err) == 1 and "impact_II.csv.gz" in err[0] and "'sha256'" in err[0]
    assert "Traceback" not in out.stderr and not (tmp_path / "out" / "table_2_5.csv").exists()


# -- 8. --modes and --band --------------------------------------------------------------------
def test_fit_impact_modes_and_band(capsys):
    code, out, err = _run(capsys, "fit-impact", IMPACT, "--modes", "1", "--band", "2", "4",
                          "--json", "--gauges", "S1")
    assert code == 1 and "not 'ok'" in err  # one mode of two: a poor fit, flagged, exit 1
    (row,) = json.loads(out)
    # the second mode of configuration IV found alone in 2-4 Hz (the truth model's, 2.84 Hz,
    # calibrated to Table 2.5's 2.82 Hz within 0.9 %), and the first (0.52 Hz), left out,
    # named in the flag
    from mmlib.testbed import calibrate

    truth_hz = calibrate.stored_fit().truth_hz[3, 1]  # IV mode 2, SARA locked, undamped
    assert row["mode1_hz"] == pytest.approx(truth_hz, abs=0.02) and "mode2_hz" not in row
    from mmlib.fitting import R2_MIN

    r2 = float(re.search(r"poor fit: r2 ([0-9.]+)", row["flag"]).group(1))
    assert r2 < R2_MIN and "residual peak at 0.51" in row["flag"]
    code, out, _ = _run(capsys, "fit-impact", IMPACT, "--modes", "1", "--band", "2", "4",
                        "--json", "--gauges", "S1", "--accept-poor")
    assert code == 0 and json.loads(out)[0]["ok"] is False
    code, _, err = _run(capsys, "fit-impact", IMPACT, "--band", "4", "2")
    assert code == 2 and "--band" in err


# -- 11. the test bed stops cleanly -------------------------------------------------------------
def test_testbed_write_interrupted_leaves_target_and_no_staging(tmp_path, monkeypatch):
    from mmlib.testbed import records

    target = tmp_path / "raw"
    (target / "impact").mkdir(parents=True)
    (target / "impact" / "keep.json").write_text("{}")

    def boom(root, *a, **k):
        (Path(root) / "impact").mkdir()
        raise KeyboardInterrupt
    monkeypatch.setattr(records, "generate", boom)
    with pytest.raises(KeyboardInterrupt):
        records.regenerate(target, write=True, progress=None)
    assert [p.name for p in tmp_path.iterdir()] == ["raw"]
    assert (target / "impact" / "keep.json").read_text() == "{}"


def test_testbed_removes_a_stale_staging_folder(tmp_path, monkeypatch):
    from mmlib.testbed import records

    stale = tmp_path / ".raw-new-999999999-abc"       # no such process
    stale.mkdir()
    said = []
    records._remove_stale_staging(tmp_path, said.append)
    assert not stale.exists() and "stale staging" in said[0]


@pytest.mark.parametrize("signal", ["growing", "noise"])
def test_kappa_refuses_records_that_do_not_decay(tmp_path, capsys, signal):
    def f(df):
        t = df.time_s.to_numpy()
        rng = np.random.default_rng(1)
        for g in GAUGES:
            y = (5 * np.exp(0.1 * t) * np.cos(np.pi * t) if signal == "growing"
                 else rng.normal(0.0, 2.0, t.size))
            df[f"{g}_microstrain"] = np.round(y, 2)
        return df
    rec = _edit(_copy(tmp_path, DEPLOY, "deployment"), frame=f)
    code, out, err = _run(capsys, "kappa", str(rec), "--json")
    assert code == 1 and json.loads(out)[0]["flag"] == "refused"
    _one_line_error(err, "not decaying")


def _descendants(pid: int) -> list[int]:
    """Every process below ``pid`` (its children, theirs, ...), by ``pgrep -P``."""
    out = []
    for c in subprocess.run(["pgrep", "-P", str(pid)], capture_output=True,
                            text=True).stdout.split():
        out += [int(c)] + _descendants(int(c))
    return out


def _running(pid: int) -> bool:
    try:
        return "zombie" not in Path(f"/proc/{pid}/status").read_text()
    except FileNotFoundError:
        return False


@pytest.mark.parametrize("sig", ["SIGINT", "SIGTERM"])
def test_testbed_write_stops_on_signal(tmp_path, sig):
    """SIGINT / SIGTERM to the process group of ``testbed --write --jobs 2`` while both
    workers simulate: exit 130 / 143, no traceback, the workers and every other process of
    the run gone, no staging folder, the target untouched (here a scratch target)."""
    import re
    import signal
    import time

    target = tmp_path / "raw"
    target.mkdir()
    (target / "keep.txt").write_text("old")
    p = subprocess.Popen([sys.executable, "-m", "mmlib", "testbed", "--write", "--jobs", "2",
                          "--out", str(target)], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                         text=True, start_new_session=True,
                         env=dict(os.environ, PYTHONUNBUFFERED="1"))
    lines, simulating = [], set()
    for line in p.stdout:    # each worker says when it starts simulating a batch
        lines.append(line)
        m = re.match(r"\s+simulating \d+ \w+ records in process (\d+)$", line)
        if m:
            simulating.add(int(m.group(1)))
        if len(simulating) == 2:
            break
    assert len(simulating) == 2, "".join(lines)
    t0 = time.monotonic()
    while not simulating <= set(procs := _descendants(p.pid)) and time.monotonic() - t0 < 10:
        time.sleep(0.1)      # the workers are processes of the run
    assert simulating <= set(procs), (simulating, procs)
    os.killpg(p.pid, getattr(signal, sig))
    rest, _ = p.communicate(timeout=120)
    out = "".join(lines) + rest
    assert p.returncode == {"SIGINT": 130, "SIGTERM": 143}[sig], out
    assert "untouched" in rest and "Traceback" not in out, out
    assert "Exception in thread" not in out and "UserWarning" not in out, out
    assert sorted(q.name for q in tmp_path.iterdir()) == ["raw"]      # no .raw-new-*
    assert [q.name for q in target.iterdir()] == ["keep.txt"]
    t0 = time.monotonic()
    while any(_running(q) for q in procs) and time.monotonic() - t0 < 5:
        time.sleep(0.05)
    assert not [q for q in procs if _running(q)], "processes of the run still running"
