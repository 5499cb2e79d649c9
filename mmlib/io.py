"""Atomic writers for derived outputs.

Every file the compendium writes goes through these functions. Each writes
to a temporary file in the target's own directory and then moves it onto the
target with :func:`os.replace`, which is atomic on POSIX file systems. So a
reader never sees a half-written file, and when writing fails for any reason
(an exception while formatting, a full disk, ...) the temporary file is
removed and an existing target is left exactly as it was.

Parent directories are created as needed. When the target directory cannot
be created or written to, an :class:`OSError` (usually
:class:`PermissionError` or :class:`NotADirectoryError`) is raised whose
message names the path.

Output is deterministic: UTF-8, ``"\\n"`` line endings, and (for JSON) a
trailing newline.
"""

from __future__ import annotations

import errno
import json
import os
import tempfile
from collections.abc import Callable
from contextlib import suppress
from pathlib import Path
from typing import IO, Any

import numpy as np
import pandas as pd

__all__ = [
    "ensure_writable_dir",
    "write_bytes_atomic",
    "write_csv_atomic",
    "write_text_atomic",
    "write_json_atomic",
]


def _umask_mode() -> int:
    """Return the mode a plain ``open(path, "w")`` would give a new file."""
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def _reraise_for_dir(exc: OSError, target: Path, directory: Path) -> OSError:
    """Return an OSError like `exc` whose message names `directory`.

    `target` is the file being written, or `directory` itself when only the
    directory is being prepared. A :class:`FileExistsError` from ``mkdir``
    (a path component is a regular file) becomes :class:`NotADirectoryError`.
    """
    what = f"cannot write {target}" if target != directory else f"cannot write to {directory}"
    if isinstance(exc, PermissionError):
        return PermissionError(
            exc.errno, f"{what}: directory {directory} is not writable", str(directory)
        )
    if isinstance(exc, (NotADirectoryError, FileExistsError)):
        return NotADirectoryError(
            errno.ENOTDIR,
            f"{what}: {directory} is not a directory (or one of its parents is a file)",
            str(directory),
        )
    return type(exc)(
        exc.errno, f"{what}: cannot create a file in {directory}: {exc.strerror or exc}",
        str(directory),
    )


def ensure_writable_dir(path: str | os.PathLike[str]) -> Path:
    """Create a directory if needed and check that files can be made in it.

    Parameters
    ----------
    path : str or os.PathLike
        The directory.

    Returns
    -------
    pathlib.Path
        The directory.

    Raises
    ------
    OSError
        :class:`NotADirectoryError` if `path` or a parent is a regular file,
        :class:`PermissionError` if it cannot be created or written to; the
        message names the directory.
    """
    directory = Path(path)
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise _reraise_for_dir(exc, directory, directory) from exc
    if not directory.is_dir():
        raise NotADirectoryError(
            errno.ENOTDIR, f"cannot write to {directory}: it is not a directory", str(directory)
        )
    if not os.access(directory, os.W_OK | os.X_OK):
        raise PermissionError(
            errno.EACCES,
            f"cannot write to {directory}: directory {directory} is not writable",
            str(directory),
        )
    return directory


def _atomic_write(path: str | os.PathLike[str], writer: Callable[[IO], None], *,
                  binary: bool = False) -> Path:
    """Write through `writer` to a temporary file, then move it onto `path`.

    Parameters
    ----------
    path : str or os.PathLike
        Target file.
    writer : callable
        Called with an open text file (UTF-8, no newline translation), or a
        binary file when `binary`; it writes the content.
    binary : bool, default False
        Open the temporary file in binary mode.

    Returns
    -------
    pathlib.Path
        The target path.
    """
    target = Path(path)
    directory = target.parent
    try:
        directory.mkdir(parents=True, exist_ok=True)
        fd, tmp_name = tempfile.mkstemp(
            prefix=f".{target.name}.", suffix=".tmp", dir=directory
        )
    except OSError as exc:
        raise _reraise_for_dir(exc, target, directory) from exc
    tmp = Path(tmp_name)
    try:
        opened = os.fdopen(fd, "wb") if binary else os.fdopen(
            fd, "w", encoding="utf-8", newline="")
        with opened as fh:
            writer(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, _umask_mode())
        os.replace(tmp, target)
    except BaseException:
        with suppress(OSError):
            tmp.unlink()
        raise
    return target


def write_bytes_atomic(data: bytes, path: str | os.PathLike[str]) -> Path:
    """Write bytes (a PNG, say) to a file atomically.

    Parameters
    ----------
    data : bytes
    path : str or os.PathLike
        Target file; its parent directory is created if needed.

    Returns
    -------
    pathlib.Path
        The target path.
    """
    return _atomic_write(path, lambda fh: fh.write(data), binary=True)


def write_text_atomic(text: str, path: str | os.PathLike[str]) -> Path:
    """Write a string to a file atomically.

    Parameters
    ----------
    text : str
        Content, written as UTF-8 without newline translation.
    path : str or os.PathLike
        Target file; parent directories are created.

    Returns
    -------
    pathlib.Path
        The target path.

    Raises
    ------
    OSError
        If the target directory cannot be created or written to (the message
        names the path). An existing target is left untouched.
    """
    if not isinstance(text, str):
        raise TypeError(f"text must be str, not {type(text).__name__}")
    return _atomic_write(path, lambda fh: fh.write(text))


def _json_default(obj: Any) -> Any:
    """Convert NumPy scalars and arrays, paths and sets for :mod:`json`."""
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    if isinstance(obj, (set, frozenset)):
        return sorted(obj)
    raise TypeError(f"object of type {type(obj).__name__} is not JSON serializable")


def write_json_atomic(
    obj: Any, path: str | os.PathLike[str], *, indent: int | None = 2, sort_keys: bool = False
) -> Path:
    """Write an object as JSON atomically.

    NumPy scalars and arrays, :class:`os.PathLike` objects and sets are
    converted. The text ends with a newline. Non-finite floats are written as
    ``NaN``/``Infinity`` (Python's :mod:`json` default).

    Parameters
    ----------
    obj : object
        JSON-serialisable object.
    path : str or os.PathLike
        Target file; parent directories are created.
    indent : int or None, default 2
        Passed to :func:`json.dumps`.
    sort_keys : bool, default False
        Passed to :func:`json.dumps`.

    Returns
    -------
    pathlib.Path
        The target path.

    Raises
    ------
    TypeError
        If `obj` is not serialisable; nothing is written.
    OSError
        If the target directory cannot be created or written to.
    """
    # Serialise first, so that a TypeError leaves no trace on disk at all.
    text = json.dumps(
        obj, indent=indent, sort_keys=sort_keys, ensure_ascii=False, default=_json_default
    )
    return write_text_atomic(text + "\n", path)


def write_csv_atomic(
    df: pd.DataFrame,
    path: str | os.PathLike[str],
    *,
    index: bool | None = None,
    **to_csv_kwargs: Any,
) -> Path:
    """Write a DataFrame to CSV atomically.

    Parameters
    ----------
    df : pandas.DataFrame
        The table.
    path : str or os.PathLike
        Target file; parent directories are created.
    index : bool or None, default None
        Write the index? ``None`` writes it unless it is a default
        :class:`~pandas.RangeIndex` (``0, 1, 2, ...`` without a name).
    **to_csv_kwargs
        Further keyword arguments for :meth:`pandas.DataFrame.to_csv`
        (for example ``float_format``).

    Returns
    -------
    pathlib.Path
        The target path.

    Raises
    ------
    TypeError
        If `df` is not a DataFrame.
    OSError
        If the target directory cannot be created or written to (the message
        names the path). An existing target is left untouched; so it is if
        formatting the CSV raises.
    """
    if not isinstance(df, pd.DataFrame):
        raise TypeError(f"df must be a pandas DataFrame, not {type(df).__name__}")
    if index is None:
        idx = df.index
        index = not (
            isinstance(idx, pd.RangeIndex)
            and idx.name is None
            and idx.start == 0
            and idx.step == 1
        )
    to_csv_kwargs.setdefault("lineterminator", "\n")
    return _atomic_write(path, lambda fh: df.to_csv(fh, index=index, **to_csv_kwargs))
