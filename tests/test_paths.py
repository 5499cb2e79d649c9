import importlib
import subprocess
import sys
from pathlib import Path

import pytest

from mmlib import paths


def test_root_is_the_repository():
    assert paths.ROOT.is_absolute()
    assert (paths.ROOT / "pyproject.toml").is_file()
    assert (paths.ROOT / "mmlib" / "paths.py").is_file()
    assert Path(paths.__file__).resolve().parent.parent == paths.ROOT


def test_layout():
    assert paths.NOTEBOOKS == paths.ROOT / "notebooks"
    assert paths.DATA == paths.ROOT / "data"
    assert paths.DATA_RAW == paths.DATA / "raw"
    assert paths.DATA_DERIVED == paths.DATA / "derived"
    assert paths.TABLES == paths.DATA_DERIVED / "tables"
    assert paths.FIGURES == paths.DATA_DERIVED / "figures"
    assert paths.THESIS == paths.ROOT.parent / "shared" / "thesis.md"
    for name in paths.__all__:
        value = getattr(paths, name)
        if isinstance(value, Path):
            assert value.is_absolute(), name


def test_independent_of_working_directory(tmp_path, monkeypatch):
    before = paths.ROOT
    monkeypatch.chdir(tmp_path)
    reloaded = importlib.reload(paths)
    assert reloaded.ROOT == before
    out = subprocess.run(
        [sys.executable, "-c", "from mmlib import paths; print(paths.TABLES)"],
        cwd=tmp_path, capture_output=True, text=True, check=True,
    )
    assert Path(out.stdout.strip()) == before / "data" / "derived" / "tables"


def test_ensure_dir_creates_nested(tmp_path):
    target = tmp_path / "a" / "b" / "c"
    got = paths.ensure_dir(target)
    assert isinstance(got, Path) and got == target and target.is_dir()
    assert paths.ensure_dir(str(target)) == target  # idempotent, accepts str


def test_ensure_dir_rejects_files(tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    with pytest.raises(NotADirectoryError, match="file"):
        paths.ensure_dir(f)
    with pytest.raises(NotADirectoryError, match="sub"):
        paths.ensure_dir(f / "sub")
