"""A disk cache for the long studies, so that one ``make reproduce`` computes each once.

``python -m mmlib tables`` and the chapter notebooks both need the Chapter 5
studies, the κ of every deployment record and the Appendix C grids.  Each
runs in its own process, so an in-memory cache cannot share them.
:func:`cached` keeps a function's result in memory and in
``.cache/mmlib/`` (ignored by git), under a key made of

* the function's module and name and its arguments;
* a fingerprint of the code and the data: the text of every ``mmlib``
  source file, ``data/raw/MANIFEST.sha256`` and the numpy, scipy and pandas
  versions.

Any change of the code, the records or the numerical stack is a new key: a
cached result is never older than what would be computed.  Set
``MMLIB_CACHE=0`` to compute everything afresh (nothing is read or written).
"""

from __future__ import annotations

import functools
import hashlib
import os
import pickle
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

import numpy
import pandas
import scipy

from . import paths
from .io import write_bytes_atomic

__all__ = ["CACHE_DIR", "cached", "enabled", "fingerprint"]

#: Where cached results live (ignored by git).
CACHE_DIR = paths.ROOT / ".cache" / "mmlib"

F = TypeVar("F", bound=Callable)


def enabled() -> bool:
    """False when the environment sets ``MMLIB_CACHE=0``."""
    return os.environ.get("MMLIB_CACHE", "1").strip() not in ("0", "false", "no", "off")


@functools.lru_cache(maxsize=1)
def fingerprint() -> str:
    """SHA-256 over the mmlib sources, the raw-data manifest and the numerical stack."""
    h = hashlib.sha256()
    pkg = Path(__file__).parent
    for p in sorted(pkg.rglob("*.py")):
        h.update(str(p.relative_to(pkg)).encode())
        h.update(p.read_bytes())
    manifest = paths.DATA_RAW / "MANIFEST.sha256"
    if manifest.is_file():
        h.update(manifest.read_bytes())
    for mod in (numpy, scipy, pandas):
        h.update(f"{mod.__name__}={mod.__version__}".encode())
    return h.hexdigest()


def cached(func: F) -> F:
    """Memoise ``func`` in memory and on disk (see the module notes).

    The arguments must have a stable ``repr`` (numbers, strings, tuples).
    """
    memo: dict = {}

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        key = (args, tuple(sorted(kwargs.items())))
        if key in memo:
            return memo[key]
        path = None
        if enabled():
            ident = f"{func.__module__}.{func.__qualname__}{key!r}{fingerprint()}"
            path = CACHE_DIR / f"{hashlib.sha256(ident.encode()).hexdigest()[:32]}.pkl"
            if path.is_file():
                try:
                    memo[key] = pickle.loads(path.read_bytes())
                    return memo[key]
                except Exception:  # a damaged cache file is recomputed, not trusted
                    pass
        value = func(*args, **kwargs)
        memo[key] = value
        if path is not None:
            try:
                write_bytes_atomic(pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL), path)
            except OSError:  # a read-only checkout still computes
                pass
        return value

    wrapper.cache_clear = memo.clear  # type: ignore[attr-defined]
    return wrapper  # type: ignore[return-value]
