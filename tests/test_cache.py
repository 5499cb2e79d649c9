"""The disk cache of the long studies: a cached value is never older than the code."""

from __future__ import annotations

import pandas as pd
import pytest

from mmlib import cache


@pytest.fixture
def tmp_cache(tmp_path, monkeypatch):
    monkeypatch.setattr(cache, "CACHE_DIR", tmp_path / "cache")
    monkeypatch.delenv("MMLIB_CACHE", raising=False)
    return tmp_path / "cache"


def _counting():
    calls = []

    @cache.cached
    def study(n=3):
        calls.append(n)
        return pd.DataFrame({"x": range(n)})

    return study, calls


def test_second_process_reads_the_disk(tmp_cache):
    study, calls = _counting()
    a = study()
    assert calls == [3] and len(list(tmp_cache.glob("*.pkl"))) == 1
    study.cache_clear()  # as a fresh process would be
    b = study()
    assert calls == [3]
    pd.testing.assert_frame_equal(a, b)
    study(n=4)  # other arguments, other entry
    assert calls == [3, 4]


def test_a_change_of_the_code_is_a_new_key(tmp_cache, monkeypatch):
    study, calls = _counting()
    study()
    study.cache_clear()
    monkeypatch.setattr(cache, "fingerprint", lambda *module: "another version of the code")
    study()
    assert calls == [3, 3]


def test_fingerprint_covers_sources_and_manifest():
    fp = cache.fingerprint()
    assert len(fp) == 64 and fp == cache.fingerprint()


def test_disabled_reads_and_writes_nothing(tmp_cache, monkeypatch):
    monkeypatch.setenv("MMLIB_CACHE", "0")
    study, calls = _counting()
    study()
    study.cache_clear()
    study()
    assert calls == [3, 3] and not tmp_cache.exists()


def test_a_damaged_file_is_recomputed(tmp_cache):
    study, calls = _counting()
    study()
    (path,) = tmp_cache.glob("*.pkl")
    path.write_bytes(b"not a pickle")
    study.cache_clear()
    pd.testing.assert_frame_equal(study(), pd.DataFrame({"x": range(3)}))
    assert calls == [3, 3]


def test_a_study_keys_on_its_import_closure_only():
    # every module that defines a cached study: its closure holds what it runs (the
    # analysis it imports, lazily or not) and not the figures or the command line, so an
    # edit of plotting.py recomputes nothing
    from mmlib import paths

    studies = []
    for p in sorted((paths.ROOT / "mmlib").rglob("*.py")):
        if "@cached" in p.read_text():
            rel = p.relative_to(paths.ROOT).with_suffix("")
            studies.append(".".join(rel.parts))
    assert "mmlib.studies.chapter6" in studies and "mmlib.cache" not in studies
    # the studies live below the tables (issue 21's study layer): none in mmlib.results, and
    # no study's closure reaches a results module, so editing a table's shape or a claim's
    # text recomputes nothing
    assert not [m for m in studies if m.startswith("mmlib.results")]
    for mod in studies:
        c = cache.closure(mod)
        assert mod in c and "mmlib.cache" in c, mod
        assert mod.rpartition(".")[0] in c  # its package
        assert "mmlib.plotting" not in c and "mmlib.cli" not in c, mod
        assert not [m for m in c if m.startswith("mmlib.results")], mod
    # the test bed's studies reach the comparison and the analysis it uses
    c = cache.closure("mmlib.testbed.budget")
    assert {"mmlib.testbed.sensitivity", "mmlib.testbed.compare", "mmlib.experiment"} <= set(c)
    assert cache.fingerprint("mmlib.studies.chapter2") != cache.fingerprint("mmlib.studies.chapter6")
    assert cache.fingerprint() == cache.fingerprint(None)


def test_closure_follows_imports_inside_functions(tmp_path, monkeypatch):
    # a lazy import that closes over another module counts, as for the structure test
    pkg = tmp_path / "mmlib"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "sub" / "__init__.py").write_text("")
    (pkg / "a.py").write_text("def f():\n    from .sub import b\n    return b\n")
    (pkg / "sub" / "b.py").write_text("from .. import c\n")
    (pkg / "c.py").write_text("X = 1\n")
    (pkg / "d.py").write_text("import numpy\n")
    monkeypatch.setattr(cache, "_PKG", pkg)
    cache.closure.cache_clear()
    try:
        assert cache.closure("mmlib.a") == ("mmlib", "mmlib.a", "mmlib.c", "mmlib.sub",
                                            "mmlib.sub.b")
    finally:
        cache.closure.cache_clear()
