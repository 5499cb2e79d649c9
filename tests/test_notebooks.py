import sys

import nbformat
import pytest
from nbformat.v4 import new_code_cell, new_notebook

from mmlib import notebooks, paths
from mmlib.cli import main


def _write(path, *sources):
    nb = new_notebook(cells=[new_code_cell(s) for s in sources])
    nb.metadata["kernelspec"] = {"name": "some-other-kernel", "display_name": "x", "language": "python"}
    nbformat.write(nb, path)
    return path


@pytest.fixture
def nbdir(tmp_path, monkeypatch):
    d = tmp_path / "notebooks"
    d.mkdir()
    monkeypatch.setattr(paths, "NOTEBOOKS", d)
    return d


def test_find_sorted_and_by_name(nbdir):
    for name in ["02-b.ipynb", "01-a.ipynb", "10-c.ipynb"]:
        _write(nbdir / name, "1")
    assert [p.name for p in notebooks.find()] == ["01-a.ipynb", "02-b.ipynb", "10-c.ipynb"]
    assert [p.name for p in notebooks.find(["10-c", "01-a.ipynb"])] == ["01-a.ipynb", "10-c.ipynb"]
    with pytest.raises(FileNotFoundError, match="available: 01-a.ipynb, 02-b.ipynb, 10-c.ipynb"):
        notebooks.find(["nope"])


def test_kernelspec_resolves_to_this_interpreter():
    spec = notebooks.CurrentEnvKernelSpecManager().get_kernel_spec("python3")
    assert spec.argv[0] == sys.executable
    assert spec.argv[1:3] == ["-m", "ipykernel_launcher"]


def test_execute_in_place(nbdir, capsys):
    nb_path = _write(
        nbdir / "01-run.ipynb",
        "import os, sys\nprint(sys.executable)\nprint(os.getcwd())",
        "import matplotlib.pyplot as plt\nfrom mmlib import style\nstyle.setup()\n"
        "fig, ax = plt.subplots()\nax.plot([0, 1])",
    )
    assert main(["notebooks"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("[1/1] 01-run.ipynb ... done in ")
    nb = nbformat.read(nb_path, as_version=4)
    assert nb.metadata["kernelspec"]["name"] == "python3"
    printed = nb.cells[0].outputs[0]["text"].splitlines()
    assert printed == [sys.executable, str(nbdir)]
    # MPLBACKEND=Agg from make must not stop figures being embedded.
    assert any("image/png" in o.get("data", {}) for o in nb.cells[1].outputs)
    assert "execution" not in nb.cells[0].metadata  # no timing noise in diffs


def test_failing_cell_names_notebook_and_leaves_it_untouched(nbdir, capsys):
    good = _write(nbdir / "01-good.ipynb", "x = 1")
    bad = _write(nbdir / "02-bad.ipynb", "x = 1", "raise ValueError('broken on purpose')")
    before = bad.read_text()
    with pytest.raises(notebooks.NotebookExecutionError) as info:
        notebooks.execute()
    assert str(info.value).startswith("02-bad.ipynb: cell 1 raised ValueError: broken on purpose")
    assert bad.read_text() == before
    assert nbformat.read(good, as_version=4).metadata["kernelspec"]["name"] == "python3"
    assert "[2/2] 02-bad.ipynb ... FAILED" in capsys.readouterr().out


def test_no_notebooks(nbdir, capsys):
    assert notebooks.execute() == []
    assert "no notebooks" in capsys.readouterr().out
