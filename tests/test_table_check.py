"""The regeneration check (``make check``) catches what it must and lets through only what it states."""

import json
import shutil

import numpy as np
import pandas as pd
import pytest

from mmlib import cli, paths
from mmlib.results import REGISTRY, check
from mmlib.results.check import Band, Tolerance, compare_tables
from mmlib.testing import round_up


def _frame():
    return pd.DataFrame(dict(config=["I", "II", "III"], laura2_deg=[-15.0, 60.0, 0.0],
                             kappa_per_s=[0.5, 1.25, 0.0], stable=[True, False, True],
                             rho=[0.99, 1.0 + 2e-8, 0.97]))


def test_every_table_has_a_stated_tolerance():
    assert set(check.TOLERANCES) == set(REGISTRY.names())
    for name in REGISTRY.names():
        tol = check.tolerance_of(name)
        assert tol.kind in ("closed form", "numerical") and tol.reason, name
        if tol.kind == "closed form":
            assert all(r <= 1e-9 for r, _ in tol.columns.values()) and tol.rtol <= 1e-9, name


def test_tolerances_follow_from_the_measured_differences():
    # MARGIN times the measurement, rounded up to one significant digit; never below 1e-9
    for name, cols in check.MEASURED.items():
        tol = check.TOLERANCES[name]
        for col, (rel, ab) in cols.items():
            assert tol.of(col) == (max(1e-9, round_up(check.MARGIN * rel)),
                                   round_up(check.MARGIN * ab)), (name, col)
    assert check.tolerance_of("damping_bound").of("kappa_pped_a_per_s")[0] <= 1e-9
    assert check.tolerance_of("table_2_6").of("config") == (1e-9, 0.0)  # unmeasured: strict


def test_measure_splits_relative_and_near_zero_differences():
    a = pd.DataFrame(dict(x=[100.0, 1.0, 1e-6, 0.0], s=["a", "b", "c", "d"]))
    b = pd.DataFrame(dict(x=[100.0 * (1 + 2e-9), 1.0, 3e-6, 1e-12], s=["a", "b", "c", "d"]))
    rel, ab = check.measure(a, b)["x"]
    assert rel == pytest.approx(2e-9) and ab == pytest.approx(2e-6)
    assert check.measure(a, a) == {}
    rel, ab = check.measure(a, b, absolute=["x"])["x"]
    assert rel == 0.0 and ab == pytest.approx(2e-6)
    # the tolerance derived from it lets the measured differences through, 3x over
    cols = check.tolerance_from(check.measure(a, b))
    assert compare_tables("t", a, b, Tolerance(columns=cols)).ok
    assert not compare_tables("t", a, b, Tolerance()).ok


def test_identical_frames_pass():
    a = _frame()
    rep = compare_tables("t", a, a.copy(), Tolerance())
    assert rep.ok and rep.worst == 0.0 and rep.cells == a.size


def test_a_number_beyond_tolerance_is_named_by_table_column_and_row():
    a = _frame()
    b = a.copy()
    b.loc[1, "kappa_per_s"] = 1.25 * (1 + 3e-9)
    rep = compare_tables("t", a, b, Tolerance(rtol=1e-9))
    assert not rep.ok and len(rep.differences) == 1
    d = rep.differences[0]
    assert (d.table, d.column, d.row) == ("t", "kappa_per_s", 1)
    assert "config=II" in d.line() and "CSV line 3" in d.line()
    # within a looser tolerance it passes, and the report says how much of it was used
    rep = compare_tables("t", a, b, Tolerance(rtol=1e-8))
    assert rep.ok and 0.2 < rep.worst < 0.4 and rep.worst_column == "kappa_per_s"


def test_zero_is_not_compared_bare():
    a = _frame()
    b = a.copy()
    b.loc[2, "kappa_per_s"] = 1e-17
    assert not compare_tables("t", a, b, Tolerance()).ok          # no atol: any change fails
    assert compare_tables("t", a, b, Tolerance(atol=1e-15)).ok


def test_nan_text_and_shape():
    a = _frame()
    b = a.copy()
    b.loc[0, "kappa_per_s"] = np.nan
    assert [d.column for d in compare_tables("t", a, b, Tolerance(rtol=1)).differences] == [
        "kappa_per_s"]
    b = a.copy()
    b.loc[0, "config"] = "IV"
    assert compare_tables("t", a, b, Tolerance(rtol=1)).differences[0].allowed == "text exact"
    assert compare_tables("t", a, a.iloc[:2], Tolerance()).differences[0].column == "(rows)"
    assert compare_tables("t", a, a.drop(columns="rho"),
                          Tolerance()).differences[0].column == "(columns)"
    b = a.copy()
    b.loc[1, "stable"] = True
    assert not compare_tables("t", a, b, Tolerance(rtol=1)).ok  # a flag, no band: exact


def test_a_flag_may_change_only_inside_its_band():
    a = _frame()
    b = a.copy()
    b.loc[1, "stable"] = True
    b.loc[1, "rho"] = 1.0 - 3e-8
    tol = Tolerance(rtol=1e-6, flips={"stable": Band("rho", 1.0, 1e-7)})
    rep = compare_tables("t", a, b, tol)
    assert rep.ok and len(rep.flipped) == 1 and "row 1" in rep.flipped[0]
    b.loc[0, "stable"] = False  # rho 0.99: far from the unit circle
    rep = compare_tables("t", a, b, tol)
    assert [(d.column, d.row) for d in rep.differences] == [("stable", 0)]


def _copy_committed(tmp_path, names):
    out = tmp_path / "regen"
    out.mkdir()
    for n in names:
        src = (paths.DATA_DERIVED if n == "scorecard" else paths.TABLES) / f"{n}.csv"
        shutil.copy(src, out / f"{n}.csv")
    return out


def test_the_committed_tables_pass_against_themselves(tmp_path):
    names = REGISTRY.names()
    reps = check.compare_dirs(paths.TABLES, _copy_committed(tmp_path, names), names)
    assert all(r.ok and r.identical for r in reps), [r.line() for r in reps if not r.ok]


def test_check_fails_when_a_committed_table_is_altered_by_hand(tmp_path, capsys):
    # A copy of the committed tables, one of which is edited as by hand: the command line
    # must exit 1 and name the table, column and row.
    names = ["table_2_6", "damping_bound", "scorecard"]
    regen = _copy_committed(tmp_path, names)
    assert cli.main(["check", *names, "--regenerated", str(regen)]) == 0
    df = pd.read_csv(regen / "table_2_6.csv")
    col = "compliant_hz"
    df.loc[3, col] *= 1.001
    df.to_csv(regen / "table_2_6.csv", index=False)
    capsys.readouterr()
    assert cli.main(["check", *names, "--regenerated", str(regen)]) == 1
    out = capsys.readouterr().out
    assert f"table_2_6: column {col}, row 3" in out and "1 differ" in out
    assert cli.main(["check", *names, "--regenerated", str(regen), "--json"]) == 1
    facts = json.loads(capsys.readouterr().out)
    bad = [t for t in facts["tables"] if not t["ok"]]
    assert not facts["ok"] and [t["table"] for t in bad] == ["table_2_6"]
    assert (bad[0]["differences"][0]["column"], bad[0]["differences"][0]["row"]) == (col, 3)


def test_check_refuses_a_scorecard_md_that_is_not_the_csvs_rendering(tmp_path, monkeypatch):
    sc = tmp_path / "derived"
    (sc / "tables").mkdir(parents=True)
    shutil.copy(paths.DATA_DERIVED / "scorecard.csv", sc / "scorecard.csv")
    (sc / "scorecard.md").write_text((paths.DATA_DERIVED / "scorecard.md").read_text() + "x\n")
    regen = _copy_committed(tmp_path, ["scorecard"])
    rep, = check.compare_dirs(sc / "tables", regen, ["scorecard"])
    assert not rep.ok and rep.differences[0].column == "scorecard.md"
    # the summary counts it as differing, not as identical (the CSVs alone are)
    assert not rep.identical and "DIFFERS" in rep.line()


def test_check_names_an_unknown_table_and_a_missing_directory(tmp_path, capsys):
    assert cli.main(["check", "no_such_table", "--regenerated", str(tmp_path)]) == 2
    assert "no_such_table" in capsys.readouterr().err
    assert cli.main(["check", "table_2_6", "--regenerated", str(tmp_path / "nope")]) == 2
    assert "nope" in capsys.readouterr().err
    # a regenerated folder without the table: a difference naming the file, not a traceback
    assert cli.main(["check", "table_2_6", "--regenerated", str(tmp_path)]) == 1
    assert "table_2_6.csv" in capsys.readouterr().out


def test_partition_spreads_the_heavy_units_and_leaves_the_scorecard_last():
    groups = check.partition(REGISTRY.names(), 2)
    assert len(groups) == 2 and sorted(sum(groups, [])) == sorted(
        n for n in REGISTRY.names() if n != "scorecard")
    where = {check.unit_of(n): i for i, g in enumerate(groups) for n in g}
    # the two heaviest units go to different builders, and the builders' measured loads
    # differ by at most the heaviest unit (greedy, heaviest first)
    heavy = sorted(where, key=lambda u: -check.UNIT_SECONDS.get(u, 1.0))
    assert where[heavy[0]] != where[heavy[1]]
    load = [sum(check.UNIT_SECONDS.get(u, 1.0) for u in where if where[u] == i) for i in (0, 1)]
    assert abs(load[0] - load[1]) <= check.UNIT_SECONDS[heavy[0]]
    # a unit is never split: the tables of one study share a builder
    for i, g in enumerate(groups):
        assert all(where[check.unit_of(n)] == i for n in g)
    assert check.partition(["table_2_5", "scorecard"], 4) == [["table_2_5"]]


def test_rebuild_runs_its_builders_with_one_blas_thread(tmp_path, monkeypatch):
    # `python -m mmlib check` outside make: the builders still get make's thread settings
    # (a variable the caller set is kept)
    seen = []

    class Builder:
        def __init__(self, cmd, env, stdout):
            seen.append((cmd, env))

        def wait(self):
            return 0

    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        monkeypatch.delenv(var, raising=False)
    monkeypatch.setenv("MKL_NUM_THREADS", "3")
    monkeypatch.setattr(check.subprocess, "Popen", Builder)
    check.rebuild(["table_2_5", "eq_3_25"], tmp_path / "out", cache_dir=tmp_path / "c", jobs=2)
    assert seen and all(env["OPENBLAS_NUM_THREADS"] == "1" and env["OMP_NUM_THREADS"] == "1"
                        and env["MKL_NUM_THREADS"] == "3" for _, env in seen)
    assert all(str(tmp_path / "c") in env["MMLIB_CACHE_DIR"] for _, env in seen)
