import json
import os
import stat

import numpy as np
import pandas as pd
import pytest

from mmlib.io import ensure_writable_dir, write_csv_atomic, write_json_atomic, write_text_atomic


def _leftovers(directory):
    return sorted(p.name for p in directory.iterdir() if p.name.endswith(".tmp"))


def test_csv_roundtrip_creates_parents(tmp_path):
    df = pd.DataFrame({"mode": [1, 2], "f_hz": [3.25, 11.5]})
    target = tmp_path / "x" / "y" / "t.csv"
    assert write_csv_atomic(df, target) == target
    assert target.read_text() == "mode,f_hz\n1,3.25\n2,11.5\n"
    pd.testing.assert_frame_equal(pd.read_csv(target), df)
    assert _leftovers(target.parent) == []


def test_csv_index_written_only_when_meaningful(tmp_path):
    df = pd.DataFrame({"v": [1.0]}, index=pd.Index(["a"], name="key"))
    write_csv_atomic(df, tmp_path / "named.csv")
    assert (tmp_path / "named.csv").read_text() == "key,v\na,1.0\n"
    write_csv_atomic(df, tmp_path / "forced.csv", index=False)
    assert (tmp_path / "forced.csv").read_text() == "v\n1.0\n"


def test_csv_file_mode_follows_umask(tmp_path):
    old = os.umask(0o022)
    try:
        target = write_csv_atomic(pd.DataFrame({"a": [1]}), tmp_path / "m.csv")
    finally:
        os.umask(old)
    assert stat.S_IMODE(target.stat().st_mode) == 0o644


def test_existing_target_intact_when_to_csv_fails(tmp_path, monkeypatch):
    target = tmp_path / "t.csv"
    target.write_text("old content\n")

    def boom(self, *args, **kwargs):
        # write something first, so that a partial file would be visible
        args[0].write("partial")
        raise RuntimeError("formatting failed")

    monkeypatch.setattr(pd.DataFrame, "to_csv", boom)
    with pytest.raises(RuntimeError, match="formatting failed"):
        write_csv_atomic(pd.DataFrame({"a": [1]}), target)
    assert target.read_text() == "old content\n"
    assert _leftovers(tmp_path) == []


def test_existing_target_intact_when_replace_fails(tmp_path, monkeypatch):
    target = tmp_path / "t.txt"
    target.write_text("old")

    def no_replace(src, dst):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", no_replace)
    with pytest.raises(OSError, match="No space"):
        write_text_atomic("new", target)
    assert target.read_text() == "old"
    assert _leftovers(tmp_path) == []


def test_unwritable_directory_message_names_path(tmp_path):
    # Root ignores permission bits, so make the parent a regular file instead.
    blocker = tmp_path / "blocker"
    blocker.write_text("")
    target = blocker / "sub" / "t.csv"
    with pytest.raises(OSError) as info:
        write_csv_atomic(pd.DataFrame({"a": [1]}), target)
    assert str(blocker / "sub") in str(info.value)
    assert isinstance(info.value, NotADirectoryError)
    with pytest.raises(NotADirectoryError, match="blocker"):
        ensure_writable_dir(blocker)


def test_text_and_json(tmp_path):
    write_text_atomic("héllo\n", tmp_path / "a.txt")
    assert (tmp_path / "a.txt").read_bytes() == "héllo\n".encode()
    with pytest.raises(TypeError):
        write_text_atomic(b"bytes", tmp_path / "b.txt")

    obj = {"n": np.int64(3), "x": np.float64(0.5), "v": np.arange(3), "p": tmp_path / "q"}
    target = write_json_atomic(obj, tmp_path / "d" / "o.json")
    text = target.read_text()
    assert text.endswith("}\n")
    assert json.loads(text) == {"n": 3, "x": 0.5, "v": [0, 1, 2], "p": str(tmp_path / "q")}


def test_json_unserialisable_writes_nothing(tmp_path):
    target = tmp_path / "o.json"
    target.write_text("{}\n")
    with pytest.raises(TypeError):
        write_json_atomic({"f": object()}, target)
    assert target.read_text() == "{}\n"
    assert _leftovers(tmp_path) == []
