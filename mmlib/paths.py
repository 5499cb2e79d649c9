"""Repository paths, computed from this file's location.

Every path the compendium reads or writes is defined here, relative to the
repository root found from ``Path(__file__).resolve()``. Nothing depends on
the current working directory, so notebooks, tests and the command line all
agree on where data lives.

Attributes
----------
ROOT : pathlib.Path
    Repository root (the directory holding ``pyproject.toml``).
NOTEBOOKS : pathlib.Path
    ``ROOT/notebooks`` -- the executable notebooks.
DATA : pathlib.Path
    ``ROOT/data``.
DATA_RAW : pathlib.Path
    ``ROOT/data/raw`` -- immutable input records (impact tests, deployment
    experiments) with their checksum manifest; written only by the test bed's
    ``python -m mmlib testbed --write``.
DATA_DERIVED : pathlib.Path
    ``ROOT/data/derived`` -- everything code writes (committed).
TABLES : pathlib.Path
    ``DATA_DERIVED/tables`` -- CSV files written by ``python -m mmlib tables``.
FIGURES : pathlib.Path
    ``DATA_DERIVED/figures`` -- figures saved by notebooks; the environment
    variable ``MMLIB_FIGURES`` points it elsewhere (``make test`` sends the
    figures of the nbval run to a scratch folder, so that the tests write
    nothing into the repository: a PNG's bytes depend on the machine's
    rounding and font rendering).
THESIS : pathlib.Path
    ``ROOT.parent/shared/thesis.md`` -- the thesis text. It lives outside the
    repository and may not exist; check ``THESIS.exists()`` before use.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = [
    "ROOT",
    "NOTEBOOKS",
    "DATA",
    "DATA_RAW",
    "DATA_DERIVED",
    "TABLES",
    "FIGURES",
    "THESIS",
    "ensure_dir",
]

ROOT: Path = Path(__file__).resolve().parent.parent
NOTEBOOKS: Path = ROOT / "notebooks"
DATA: Path = ROOT / "data"
DATA_RAW: Path = DATA / "raw"
DATA_DERIVED: Path = DATA / "derived"
TABLES: Path = DATA_DERIVED / "tables"
FIGURES: Path = (Path(os.environ["MMLIB_FIGURES"]).resolve() if os.environ.get("MMLIB_FIGURES")
                 else DATA_DERIVED / "figures")
THESIS: Path = ROOT.parent / "shared" / "thesis.md"


def ensure_dir(path: str | os.PathLike[str]) -> Path:
    """Create a directory (and its parents) if needed and return it.

    Parameters
    ----------
    path : str or os.PathLike
        Directory to create. Relative paths are taken relative to the current
        working directory, as usual; prefer the absolute constants of this
        module.

    Returns
    -------
    pathlib.Path
        The directory, as a :class:`~pathlib.Path`.

    Raises
    ------
    NotADirectoryError
        If `path`, or one of its parents, exists and is not a directory.
    PermissionError
        If the directory cannot be created for lack of permission.

    Examples
    --------
    >>> from mmlib.paths import ensure_dir, FIGURES
    >>> ensure_dir(FIGURES) == FIGURES
    True
    """
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise NotADirectoryError(f"not a directory: {p}")
    try:
        p.mkdir(parents=True, exist_ok=True)
    except FileExistsError as exc:  # a parent component is a regular file
        raise NotADirectoryError(f"cannot create directory {p}: {exc}") from exc
    except NotADirectoryError as exc:
        raise NotADirectoryError(f"cannot create directory {p}: {exc}") from exc
    return p
