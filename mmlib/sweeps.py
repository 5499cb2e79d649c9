"""Eigenvalue κ over many closed loops at once: sweeps over configurations and gains.

:func:`mmlib.performance.case_kappa` decomposes one closed loop at a time.
For sweeps -- a 5 deg OLS grid, a ζ sweep, a gain optimisation -- this
module stacks the closed-loop state matrices of many gain sets
(:func:`mmlib.gains.closed_loop_matrices`) and decomposes the 3-D array in
one call (:func:`mmlib.kappa.kappa_from_poles_batch`, eigenvector checks
kept).  The κ definition is that of :func:`mmlib.kappa.kappa_from_poles`
(the pole carrying the locked first mode, eq. 4.17-4.18), so a batched κ
equals the loop κ.

* :func:`gain_sets_kappa` -- κ of any list of :class:`mmlib.gains.GainSet`;
* :func:`ols_kappa_grid` -- the OLS study of §5.2 (eigenvalue κ only) on any
  grid, gains included (:func:`mmlib.recipes.ols_gain_sets`).

References
----------
Van Vliet (1997), §3.4.1, §4.4 (eq. 4.17-4.18), §5.2.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
import pandas as pd

from . import recipes
from .closedloop import not_unstable
from .gains import GainSet, closed_loop_matrices
from .kappa import kappa_from_poles_batch
from .progress import Progress

__all__ = ["gain_sets_kappa", "ols_kappa_grid"]


def gain_sets_kappa(gain_sets: Sequence[GainSet], *, dominant: str = "first_mode",
                    chunk: int = 2048, missing: str = "raise") -> pd.DataFrame:
    """Eigenvalue κ of many gain sets, decomposed in stacks.

    Gain sets whose plants have the same coordinates and whose gains act on
    the same joints are stacked together (each gain set's own model,
    :meth:`mmlib.gains.GainSet.plant`).

    Parameters
    ----------
    gain_sets : sequence of GainSet
        Each carrying its model.
    dominant : str
        Dominant-pole rule of :func:`mmlib.kappa.kappa_from_poles`.
    chunk : int
        Largest stack decomposed in one call (memory).
    missing : {"raise", "nan"}
        A closed loop without a qualifying pole raises or gets NaN
        (:func:`mmlib.kappa.kappa_from_poles_batch`).

    Returns
    -------
    DataFrame
        One row per gain set, in order: ``kappa_per_s``, ``freq_hz``,
        ``zeta``, ``stable`` (every non-zero pole in the open left half plane).
    """
    plants = [g.plant() for g in gain_sets]
    groups: dict = {}
    for i, (g, m) in enumerate(zip(gain_sets, plants)):
        groups.setdefault((tuple(m.names), tuple(g.joints)), []).append(i)
    n_all = len(gain_sets)
    kap = np.full(n_all, np.nan)
    frq = np.full(n_all, np.nan)
    zet = np.full(n_all, np.nan)
    stab = np.zeros(n_all, bool)
    for (names, joints), members in groups.items():
        idx = plants[members[0]].index(list(joints))
        for lo in range(0, len(members), chunk):
            sel = members[lo:lo + chunk]
            M = np.stack([plants[i].M for i in sel])
            K = np.stack([plants[i].K for i in sel])
            P = np.stack([gain_sets[i].P for i in sel])
            D = np.stack([gain_sets[i].D for i in sel])
            A = closed_loop_matrices(M, K, P, D, idx)
            bk = kappa_from_poles_batch(A, M, K, dominant=dominant, missing=missing)
            kap[sel], frq[sel], zet[sel] = bk.kappa, bk.freq_hz, bk.zeta
            stab[sel] = not_unstable(np.linalg.eigvals(A))
    return pd.DataFrame(dict(kappa_per_s=kap, freq_hz=frq, zeta=zet, stable=stab))


def ols_kappa_grid(theta_s1_deg: Sequence[float], theta_s2_deg: Sequence[float],
                   methods: Sequence[str] = recipes.METHODS["ols"], *,
                   matrices: dict | None = None, zeta: float = recipes.IM_ZETA,
                   reduction: float = 0.0, progress=None) -> pd.DataFrame:
    """Eigenvalue κ of OLS over a ``(theta_S1, theta_S2)`` grid, ``theta_S3 = 0`` (§5.2).

    The eigenvalue κ of :func:`mmlib.performance.ols_study` (``time_history=False``):
    the same gains (:func:`mmlib.recipes.ols_gain_sets`, one model per
    configuration) and the same κ, decomposed in stacks
    (:func:`gain_sets_kappa`).

    Parameters
    ----------
    theta_s1_deg, theta_s2_deg : sequence of float
        Grid axes (deg).
    methods : sequence of str
    matrices : dict, optional
        ``method -> "full" | "diagonal"``; default
        :data:`mmlib.performance.OLS_MATRICES` (full P-PED, diagonal IM).
    zeta, reduction : float
        IM damping ratio and frequency reduction.
    progress : file-like or False, optional
        Terminal progress (:class:`mmlib.progress.Progress`).

    Returns
    -------
    DataFrame
        ``theta_s1_deg, theta_s2_deg, method, matrices, kappa_per_s, freq_hz,
        zeta, stable``.
    """
    if matrices is None:
        matrices = {"pped_a": "full", "pped_b": "full", "im": "diagonal"}
    for meth in methods:
        if matrices.get(meth) not in ("full", "diagonal"):
            raise ValueError(f"matrices for {meth!r} must be 'full' or 'diagonal', "
                             f"got {matrices.get(meth)!r}")
    diag = {m: matrices[m] == "diagonal" for m in methods}
    jobs = [(float(a), float(b)) for a in theta_s1_deg for b in theta_s2_deg]
    bar = Progress("OLS batched", len(jobs), stream=progress)
    sets, rows = [], []
    for a, b in jobs:
        gs = recipes.ols_gain_sets(a, b, 0.0, methods=methods, diagonal=diag, zeta=zeta,
                                   reduction=reduction)
        for meth in methods:
            sets.append(gs[meth])
            rows.append(dict(theta_s1_deg=a, theta_s2_deg=b, method=meth,
                             matrices=matrices[meth]))
        bar.step()
    out = pd.DataFrame(rows)
    k = gain_sets_kappa(sets)
    return pd.concat([out, k], axis=1)
