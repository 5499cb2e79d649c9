"""The README's own-manipulator examples run and print what the README says (issues 15, 21).

The description file, the command and the printed output are read from README.md (the
blocks after the ``<!-- advise-example: ... -->`` markers), so a change of the library that
changes what the example prints fails here until the README is updated.
"""

from __future__ import annotations

import re
import shlex

import pytest

from mmlib import cli
from mmlib.paths import ROOT


def _blocks(kind: str = "advise") -> dict[str, tuple[str, str]]:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    pat = re.compile(rf"<!-- {kind}-example: (\w+)([^>]*?) -->\s*```\w*\n(.*?)```", re.S)
    return {m.group(1): (m.group(2).strip(), m.group(3)) for m in pat.finditer(text)}


def test_readme_has_the_three_blocks():
    b = _blocks()
    assert set(b) == {"file", "command", "output"}
    assert len(b["file"][1].strip().splitlines()) <= 20


@pytest.mark.parametrize("kind", ["advise", "study"])
def test_readme_example_prints_what_the_readme_says(kind, tmp_path, monkeypatch, capsys):
    name, toml = _blocks()["file"]  # the study example runs on the advise example's arm
    (tmp_path / name).write_text(toml, encoding="utf-8")
    b = _blocks(kind)
    assert set(b) >= {"command", "output"}
    line = b["command"][1].strip()
    assert line.startswith("$ python -m mmlib ")
    argv = shlex.split(line[len("$ python -m mmlib "):])
    monkeypatch.chdir(tmp_path)
    rc = cli.main(argv)
    out = capsys.readouterr().out
    assert rc == 0
    assert out.strip().splitlines() == b["output"][1].strip().splitlines()


def test_readme_example_output_says_what_the_issue_asks():
    """Modes, gains, a κ map and a recommendation (issue 15, "Done when")."""
    out = _blocks()["output"][1]
    for what in ("locked modes", "gains pped", "gains im", "kappa im", "kappa pped",
                 "cm pick", "adm pick", "mim pick", "recommendation:", "bound: decentralised joint PD",
                 "bound at im best", "mim pick W1"):
        assert what in out, what


def test_thesis_files_named_in_readme_exist():
    from mmlib.manipulator import MANIPULATORS_DIR
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    for name in ("laura_sara", "ols", "vs1", "vs2", "vs3", "vs4"):
        assert (MANIPULATORS_DIR / f"{name}.toml").is_file()
    assert "mmlib/manipulators/" in text


def test_make_lab_opens_jupyterlab_on_the_notebooks():
    """README, "Reading order": `make lab` runs the environment's JupyterLab on notebooks/."""
    import re
    import sys

    make = (ROOT / "Makefile").read_text(encoding="utf-8")
    rule = re.search(r"^lab: .*\n\t(.+)$", make, flags=re.M)
    assert rule and rule.group(1).strip() == "$(PY) -m jupyter lab notebooks"
    # `jupyter lab` dispatches to the jupyter-lab script beside the interpreter: the
    # environment's JupyterLab 4 (its metadata; starting it would cost 6 s of a fast test)
    from importlib.metadata import version
    from pathlib import Path

    assert (Path(sys.executable).parent / "jupyter-lab").is_file()
    assert (Path(sys.executable).parent / "jupyter").is_file()
    assert version("jupyterlab").split(".")[0] == "4"
    assert "make lab" in (ROOT / "README.md").read_text(encoding="utf-8")
