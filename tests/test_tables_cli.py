import subprocess
import sys

import pandas as pd
import pytest

from mmlib import paths
from mmlib.cli import main


@pytest.fixture
def demo(table_registry):
    """A fresh registry with two small test tables."""
    tables = table_registry

    @tables.register("demo_modes", description="Two demo modes")
    def demo_modes():
        return pd.DataFrame({"mode": [1, 2], "f_hz": [3.5, 12.25]})

    @tables.register("demo_gains", description="Demo gains")
    def demo_gains():
        return pd.DataFrame({"k": [0.1]}, index=pd.Index(["joint1"], name="joint"))

    return tables


# -- registry ---------------------------------------------------------------
def test_registry_api(demo):
    assert demo.available() == ["demo_modes", "demo_gains"]  # registration order
    assert demo.describe("demo_gains") == "Demo gains"
    df = demo.build("demo_modes")
    assert list(df.columns) == ["mode", "f_hz"]


def test_unknown_table_error(demo):
    with pytest.raises(demo.UnknownTableError) as info:
        demo.build("nosuch")
    assert isinstance(info.value, KeyError)
    assert str(info.value) == "unknown table 'nosuch'; available: demo_modes, demo_gains"
    with pytest.raises(KeyError):
        demo.describe("nosuch")


def test_register_rejects_bad_and_duplicate_names(demo):
    with pytest.raises(ValueError, match="invalid table name"):
        demo.register("../evil", description="")(lambda: pd.DataFrame())
    with pytest.raises(ValueError, match="already registered"):
        demo.register("demo_modes", description="")(lambda: pd.DataFrame())


def test_build_checks_return_type(demo):
    @demo.register("not_a_frame", description="")
    def not_a_frame():
        return [1, 2]

    with pytest.raises(TypeError, match="not_a_frame"):
        demo.build("not_a_frame")


def test_write_validates_all_names_first(demo, tmp_path):
    out = tmp_path / "out"
    with pytest.raises(demo.UnknownTableError, match="'nosuch'"):
        demo.write(["demo_modes", "nosuch"], out, echo=False)
    assert not out.exists()


def test_write_all_and_echo(demo, tmp_path, capsys):
    written = demo.write(None, tmp_path, show=True)
    assert [p.name for p in written] == ["demo_modes.csv", "demo_gains.csv"]
    assert (tmp_path / "demo_modes.csv").read_text() == "mode,f_hz\n1,3.5\n2,12.25\n"
    assert (tmp_path / "demo_gains.csv").read_text() == "joint,k\njoint1,0.1\n"
    out = capsys.readouterr().out
    assert "== demo_modes -> " in out and "(Two demo modes)" in out
    assert "12.25" in out


def test_write_default_out_is_tables_dir(demo, tmp_path, monkeypatch):
    monkeypatch.setattr(paths, "TABLES", tmp_path / "tables")
    (written,) = demo.write(["demo_gains"], echo=False)
    assert written == tmp_path / "tables" / "demo_gains.csv"


# -- the results package ------------------------------------------------------
def test_registry_module_imports_no_table():
    """The registry imports none of the tables it holds (one-way structure)."""
    import ast

    import mmlib.results.registry as reg

    tree = ast.parse(open(reg.__file__).read())
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level == 1:
            pytest.fail(f"registry imports .{node.module} (line {node.lineno})")
    assert reg.Registry().names() == []


def test_results_registers_every_module_in_order():
    import mmlib.results as results

    names = results.available()
    owners = [results.REGISTRY.get(n).func.__module__.rsplit(".", 1)[-1] for n in names]
    # tables come module by module, in the order of MODULES, the scorecard last
    seen = list(dict.fromkeys(owners))
    assert seen == [m for m in results.MODULES if m in seen]
    assert names[-1] == "scorecard" and owners[-1] == "summary"
    # the public interface: every table of the README is there
    for n in ("table_2_5", "table_2_6", "table_3_1", "appendix_b", "kappa_checks", "fig_5_12",
              "fig_6_10", "appendix_c", "conclusions", "scorecard"):
        assert n in names


# -- command line -------------------------------------------------------------
def test_cli_unknown_table(demo, tmp_path, capsys):
    assert main(["tables", "nosuch", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.strip() == "error: unknown table 'nosuch'; available: demo_modes, demo_gains"
    assert list(tmp_path.iterdir()) == []


def test_cli_unwritable_out(demo, tmp_path, capsys):
    # chmod does not stop root, so make --out's parent a regular file.
    blocker = tmp_path / "not_a_dir"
    blocker.write_text("")
    out = blocker / "tables"
    assert main(["tables", "--out", str(out)]) == 1
    captured = capsys.readouterr()
    assert str(out) in captured.err
    assert captured.err.startswith("error: ")
    assert "Traceback" not in captured.err
    assert captured.out == ""


def test_cli_writes_csv(demo, tmp_path, capsys):
    assert main(["tables", "demo_modes", "--out", str(tmp_path)]) == 0
    assert pd.read_csv(tmp_path / "demo_modes.csv").shape == (2, 2)
    assert not (tmp_path / "demo_gains.csv").exists()
    assert "demo_modes" in capsys.readouterr().out


def test_write_prints_one_line_per_table_unless_shown(demo, tmp_path, capsys):
    demo.write(None, tmp_path)
    cap = capsys.readouterr()
    assert cap.out.splitlines() == [l for l in cap.out.splitlines() if l.startswith("== ")]
    assert len(cap.out.splitlines()) == 2 and "12.25" not in cap.out
    assert "building demo_modes (1/2)" in cap.err


def test_cli_list_and_quiet(demo, tmp_path, capsys):
    assert main(["tables", "--list"]) == 0
    assert capsys.readouterr().out.splitlines() == [
        "demo_modes\tTwo demo modes",
        "demo_gains\tDemo gains",
    ]
    assert main(["tables", "-q", "--out", str(tmp_path)]) == 0
    assert capsys.readouterr().out.splitlines() == [
        str(tmp_path / "demo_modes.csv"),
        str(tmp_path / "demo_gains.csv"),
    ]


def test_cli_usage_errors_return_2(capsys):
    assert main([]) == 2
    assert main(["no-such-command"]) == 2
    assert "usage:" in capsys.readouterr().err
    assert main(["--help"]) == 0


def test_cli_unknown_notebook(capsys):
    assert main(["notebooks", "no-such-notebook"]) == 2
    assert "unknown notebook 'no-such-notebook'" in capsys.readouterr().err


@pytest.mark.parametrize("argv", [["--help"], ["tables", "--help"], ["notebooks", "--help"]])
def test_module_help_runs(argv, tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "mmlib", *argv],
        capture_output=True, text=True, cwd=tmp_path, timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("usage: python -m mmlib")
    if argv[0] == "tables":
        assert "--out DIR" in proc.stdout


def test_write_uses_a_tables_own_default_dir(table_registry, tmp_path, monkeypatch):
    import pandas as pd

    monkeypatch.setattr(table_registry.paths, "TABLES", tmp_path / "tables")
    table_registry.register("card", description="d", default_dir=tmp_path / "derived")(
        lambda: pd.DataFrame({"a": [1]}))
    table_registry.register("plain", description="d")(lambda: pd.DataFrame({"b": [2]}))
    written = table_registry.write(echo=False)
    assert written == [tmp_path / "derived" / "card.csv", tmp_path / "tables" / "plain.csv"]
    # an explicit --out wins over the table's default
    assert table_registry.write(["card"], tmp_path / "o", echo=False) == [tmp_path / "o" / "card.csv"]


def test_scorecard_lives_in_data_derived():
    import mmlib.results as results

    assert results.REGISTRY.get("scorecard").default_dir == paths.DATA_DERIVED


# -- builders in processes (tables --jobs N) ------------------------------------
def test_jobs_build_the_package_tables_in_processes_as_in_one(tmp_path, monkeypatch):
    """``build_in_processes`` gives the frames one process builds (two cheap tables of two
    modules, so two builder processes), and leaves the scorecard to the caller."""
    from mmlib import results
    from mmlib.results import check

    monkeypatch.setenv("MMLIB_CACHE_DIR", str(tmp_path / "cache"))
    names = ["eq_3_25", "appendix_c_sweep", "scorecard"]
    assert len(check.partition(names, 2)) == 2
    frames = check.build_in_processes(names, jobs=2)
    assert sorted(frames) == ["appendix_c_sweep", "eq_3_25"]
    for n, df in frames.items():
        pd.testing.assert_frame_equal(df, results.build(n), check_exact=False, rtol=1e-9)


def test_jobs_leave_tables_of_another_registry_to_this_process(demo, tmp_path):
    from mmlib.results import check

    assert check.build_in_processes(["demo_modes", "demo_gains"], jobs=2) == {}
    assert main(["tables", "--jobs", "2", "-q", "--out", str(tmp_path)]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["demo_gains.csv", "demo_modes.csv"]


def test_a_failed_builder_writes_nothing_and_says_so_in_one_line(demo, tmp_path, capsys,
                                                                  monkeypatch):
    from mmlib.results import check

    def failing(names, jobs):
        raise check.BuildError("building demo_modes failed (exit 1)")

    monkeypatch.setattr(check, "build_in_processes", failing)
    monkeypatch.delenv("MMLIB_CACHE", raising=False)  # builders need the cache
    assert main(["tables", "--out", str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert err.strip() == "error: building demo_modes failed (exit 1); nothing written"
    assert list(tmp_path.iterdir()) == []
    assert main(["tables", "--jobs", "0", "--out", str(tmp_path)]) == 2
    assert "--jobs must be at least 1" in capsys.readouterr().err
