"""A disk cache for the long studies, so that one ``make reproduce`` computes each once.

``python -m mmlib tables`` and the chapter notebooks both need the Chapter 5
studies, the κ of every deployment record and the Appendix C grids.  Each
runs in its own process, so an in-memory cache cannot share them.
:func:`cached` keeps a function's result in memory and in
``.cache/mmlib/`` (ignored by git), under a key made of

* the function's module and name and its arguments;
* a fingerprint of the code and the data: the text of every ``mmlib``
  source file the function's module can run -- its *import closure*, every
  ``mmlib`` module it imports, at module level or inside a function, and
  theirs in turn (read with :mod:`ast`; the packages' ``__init__`` files on
  the way count as well), and the package's data files (``*.toml``) --,
  ``data/raw/MANIFEST.sha256`` and the numpy, scipy and pandas versions.

Any change of the code a study can run, of the records or of the numerical
stack is a new key: a cached result is never older than what would be
computed, and an edit of a module no study imports (``plotting.py``,
``cli.py``) recomputes nothing.  Set
``MMLIB_CACHE=0`` to compute everything afresh (nothing is read or written), or
``MMLIB_CACHE_DIR=DIR`` to keep the cache in ``DIR`` (``make check`` rebuilds every
table from an empty one).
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

__all__ = ["CACHE_DIR", "cached", "closure", "enabled", "fingerprint"]

#: Where cached results live (ignored by git); ``MMLIB_CACHE_DIR`` moves it.
CACHE_DIR = (Path(os.environ["MMLIB_CACHE_DIR"]).resolve() if os.environ.get("MMLIB_CACHE_DIR")
             else paths.ROOT / ".cache" / "mmlib")

F = TypeVar("F", bound=Callable)


def enabled() -> bool:
    """False when the environment sets ``MMLIB_CACHE=0``."""
    return os.environ.get("MMLIB_CACHE", "1").strip() not in ("0", "false", "no", "off")


_PKG = Path(__file__).parent


def _module_files() -> dict[str, Path]:
    out = {}
    for p in sorted(_PKG.rglob("*.py")):
        parts = list(p.relative_to(_PKG.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = p
    return out


def _imports_of(mod: str, files: dict[str, Path]) -> set[str]:
    """The ``mmlib`` modules that ``mod`` imports anywhere in its text."""
    import ast

    path = files[mod]
    is_pkg = path.name == "__init__.py"
    out = set()
    for node in ast.walk(ast.parse(path.read_bytes(), str(path))):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = mod.split(".") if is_pkg else mod.split(".")[:-1]
                base = base[: len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            names = [target] + [f"{target}.{a.name}" for a in node.names]
        else:
            continue
        for n in names:
            while n and n not in files:
                n = n.rpartition(".")[0]
            if n:
                out.add(n)
    return out


@functools.lru_cache(maxsize=None)
def closure(module: str) -> tuple[str, ...]:
    """``module`` and every ``mmlib`` module it can run, sorted (see the module notes)."""
    files = _module_files()
    if module not in files:
        return tuple(sorted(files))  # not an mmlib module (a test's): everything
    seen, todo = set(), [module]
    while todo:
        m = todo.pop()
        if m in seen:
            continue
        seen.add(m)
        parts = m.split(".")
        todo += [".".join(parts[:i]) for i in range(1, len(parts))]  # packages on the way
        todo += sorted(_imports_of(m, files) - seen)
    return tuple(sorted(seen))


@functools.lru_cache(maxsize=None)
def fingerprint(module: str | None = None) -> str:
    """SHA-256 over the sources ``module`` can run (all when None), the package's data
    files, the raw-data manifest and the numerical stack."""
    h = hashlib.sha256()
    pkg = _PKG
    files = _module_files()
    mods = sorted(files) if module is None else closure(module)
    for m in mods:
        p = files[m]
        h.update(str(p.relative_to(pkg)).encode())
        h.update(p.read_bytes())
    for p in sorted(pkg.rglob("*.toml")):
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
            ident = (f"{func.__module__}.{func.__qualname__}{key!r}"
                     f"{fingerprint(func.__module__)}")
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
