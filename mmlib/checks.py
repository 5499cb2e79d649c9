"""Input checks shared by the analysis modules: sampled records and coordinate names.

A neutral module (it imports nothing from :mod:`mmlib`), so that the modules
that fit records (:mod:`mmlib.kappa`, :mod:`mmlib.fitting`) and those that
partition models (:mod:`mmlib.modal`, :mod:`mmlib.maps`) share one check
without importing each other.

* :func:`check_series` -- a sampled record ``(t, y)``: the strain-energy
  record of eq. 4.18 (§4.4) or the strain record of eq. 2.5 (§2.4.2);
* :func:`check_coordinate_names` -- names of model coordinates, e.g. the
  micro-manipulator joints ``q_r`` of eq. 3.2.

References
----------
Van Vliet (1997), §2.4.2 (eq. 2.5), §3.1 (eq. 3.2), §4.4 (eq. 4.18).
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

__all__ = ["check_series", "check_clipped", "check_coordinate_names"]


def check_series(t, y, *, what: str = "V"):
    """Validate a sampled record: 1-D, equal length, finite, strictly increasing ``t``.

    Parameters
    ----------
    t : array_like
        Sample times (s).
    y : array_like
        Samples at ``t``, e.g. the strain energy ``V`` of eq. 4.18 or a
        gauge strain (eq. 2.5).
    what : str
        Name of ``y`` in the messages.

    Returns
    -------
    t, y : ndarray
        As float arrays.

    Raises
    ------
    ValueError
        Naming the problem: not 1-D, different lengths, non-finite values
        (with their count in ``y``), or ``t`` not strictly increasing.

    References
    ----------
    Van Vliet (1997), §2.4.2, §4.4.
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if t.ndim != 1 or y.ndim != 1:
        raise ValueError(f"t and {what} must be 1-D arrays, got shapes {t.shape} and {y.shape}")
    if t.size != y.size:
        raise ValueError(f"t and {what} must have the same length, got {t.size} and {y.size}")
    if not np.all(np.isfinite(t)):
        raise ValueError("t contains non-finite values (NaN or inf)")
    if not np.all(np.isfinite(y)):
        n_bad = int(np.sum(~np.isfinite(y)))
        raise ValueError(f"{what} contains {n_bad} non-finite values (NaN or inf)")
    if t.size > 1 and np.any(np.diff(t) <= 0):
        raise ValueError("t must be strictly increasing")
    return t, y


def check_clipped(y, run: int | None, *, what: str = "record") -> None:
    """Refuse a saturated signal: its maximum or minimum held ``run`` samples in a row.

    Parameters
    ----------
    y : array_like
        Samples (a gauge strain, eq. 2.5 or §4.4).
    run : int or None
        Longest allowed run at an extreme is ``run - 1``; None disables the check.
    what : str
        Name of the signal in the message.

    Raises
    ------
    ValueError
        ``"<what> is clipped: ..."``: a saturated gauge cannot be fitted by eq.
        2.5, nor does its square give the strain energy of eq. 4.18.
    """
    y = np.asarray(y, dtype=float)
    if run is None or y.size < run:
        return
    for ext, label in ((y.max(), "maximum"), (y.min(), "minimum")):
        at = (y == ext).astype(np.int8)
        # longest run of consecutive samples at the extreme
        if at.sum() < run:
            continue
        edges = np.diff(np.concatenate([[0], at, [0]]))
        starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
        longest = int((ends - starts).max())
        if longest >= run:
            raise ValueError(f"{what} is clipped: its {label} {ext:g} is held for {longest} "
                             f"consecutive samples (clip_run = {run}); a saturated signal "
                             "cannot be fitted")


def check_coordinate_names(model, names: str | Sequence[str], what: str) -> list[str]:
    """Validate names of coordinates of ``model``: known, at least one, no duplicates.

    Parameters
    ----------
    model : LinearModel
        Any object with a ``names`` list (the coordinate names).
    names : str or sequence of str
        A single name or a sequence of names.
    what : str
        What the names are (e.g. ``"rigid"``, ``"base"``), used in the messages.

    Returns
    -------
    list of str
        ``names`` as a list.

    Raises
    ------
    ValueError
        If ``names`` is empty, names a coordinate ``model`` does not have, or
        repeats a name.

    References
    ----------
    Van Vliet (1997), eq. 3.1-3.2 (the partition ``q = [q_e, q_r]``).
    """
    if isinstance(names, str):
        names = [names]
    names = list(names)
    if not names:
        raise ValueError(f"{what} must name at least one coordinate")
    for nm in names:
        if nm not in model.names:
            raise ValueError(f"{what}: coordinate {nm!r} not in model; have {model.names}")
    if len(set(names)) != len(names):
        raise ValueError(f"{what} has duplicate names: {names}")
    return names
