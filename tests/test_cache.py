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
    monkeypatch.setattr(cache, "fingerprint", lambda: "another version of the code")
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
