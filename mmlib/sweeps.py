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
* :func:`gain_stacks_kappa` -- κ of gains designed in stacks
  (:class:`mmlib.gains.GainStack`);
* :func:`ols_kappa_grid` -- the OLS study of §5.2 (eigenvalue κ only) on any
  grid, gains included, models and designs batched over the grid
  (:func:`mmlib.recipes.ols_gain_stacks`).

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
from .gains import GainSet, GainStack, closed_loop_matrices
from .kappa import kappa_from_poles_batch
from .progress import Progress

__all__ = ["gain_sets_kappa", "gain_stacks_kappa", "ols_kappa_grid"]


def _kappa_stack(M, K, P, D, idx, *, dominant: str, chunk: int, missing: str, C=None):
    """κ, frequency, ζ and the stability flag of stacked closed loops, in chunks of ``chunk``."""
    N = P.shape[0]
    M = np.broadcast_to(M, (N,) + M.shape[-2:])
    K = np.broadcast_to(K, (N,) + K.shape[-2:])
    if C is not None:
        C = np.broadcast_to(C, (N,) + C.shape[-2:])
    kap, frq, zet = np.full(N, np.nan), np.full(N, np.nan), np.full(N, np.nan)
    stab = np.zeros(N, bool)
    for lo in range(0, N, chunk):
        sel = slice(lo, lo + chunk)
        A = closed_loop_matrices(M[sel], K[sel], P[sel], D[sel], idx,
                                 None if C is None else C[sel])
        bk = kappa_from_poles_batch(A, M[sel], K[sel], dominant=dominant, missing=missing)
        kap[sel], frq[sel], zet[sel] = bk.kappa, bk.freq_hz, bk.zeta
        stab[sel] = not_unstable(bk.poles)
    return kap, frq, zet, stab


def gain_sets_kappa(gain_sets: Sequence[GainSet], *, dominant: str = "first_mode",
                    chunk: int = 2048, missing: str = "raise",
                    C: Sequence[np.ndarray | None] | None = None) -> pd.DataFrame:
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
    C : sequence of ndarray or None, optional
        Passive damping of each gain set's plant (shape ``(n, n)`` on the
        plant's coordinates, :func:`mmlib.damping.structural_damping`; None
        for none), one per gain set; default the plants' own
        (:attr:`mmlib.structures.LinearModel.C`, none in the design model of
        the thesis).

    Returns
    -------
    DataFrame
        One row per gain set, in order: ``kappa_per_s``, ``freq_hz``,
        ``zeta``, ``stable`` (every non-zero pole in the open left half plane).
    """
    plants = [g.plant() for g in gain_sets]
    if C is None and any(m.C is not None for m in plants):
        C = [m.C for m in plants]
    if C is not None and len(C) != len(gain_sets):
        raise ValueError(f"C has {len(C)} entries for {len(gain_sets)} gain sets")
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
        M = np.stack([plants[i].M for i in members])
        K = np.stack([plants[i].K for i in members])
        P = np.stack([gain_sets[i].P for i in members])
        D = np.stack([gain_sets[i].D for i in members])
        Cm = None
        if C is not None and any(C[i] is not None for i in members):
            n = len(names)
            Cm = np.stack([np.zeros((n, n)) if C[i] is None else np.asarray(C[i], float)
                           for i in members])
        kap[members], frq[members], zet[members], stab[members] = _kappa_stack(
            M, K, P, D, idx, dominant=dominant, chunk=chunk, missing=missing, C=Cm)
    return pd.DataFrame(dict(kappa_per_s=kap, freq_hz=frq, zeta=zet, stable=stab))


def gain_stacks_kappa(stacks: Sequence[GainStack], *, dominant: str = "first_mode",
                      chunk: int = 2048, missing: str = "raise") -> list[pd.DataFrame]:
    """Eigenvalue κ of stacks of gain sets (:class:`mmlib.gains.GainStack`), decomposed in stacks.

    :func:`gain_sets_kappa` for gains designed in stacks
    (:func:`mmlib.recipes.ols_gain_stacks`): each stack's plant
    (:meth:`mmlib.gains.GainStack.plant`, its ``M`` and ``K`` already stacked)
    and gains give the closed loops directly, no per-configuration model.

    Parameters
    ----------
    stacks : sequence of GainStack
        Each carrying its :class:`mmlib.models.ModelStack`.
    dominant, chunk, missing
        As :func:`gain_sets_kappa`.

    Returns
    -------
    list of DataFrame
        One per stack, one row per configuration, columns as :func:`gain_sets_kappa`.

    References
    ----------
    Van Vliet (1997), §3.4.1, §4.4 (eq. 4.17-4.18).
    """
    out = []
    for g in stacks:
        m = g.plant()
        kap, frq, zet, stab = _kappa_stack(m.M, m.K, g.P, g.D, m.index(list(g.joints)),
                                           dominant=dominant, chunk=chunk, missing=missing)
        out.append(pd.DataFrame(dict(kappa_per_s=kap, freq_hz=frq, zeta=zet, stable=stab)))
    return out


def ols_kappa_grid(theta_s1_deg: Sequence[float], theta_s2_deg: Sequence[float],
                   methods: Sequence[str] = recipes.METHODS["ols"], *,
                   matrices: dict | None = None, zeta: float = recipes.IM_ZETA,
                   reduction: float = 0.0, progress=None) -> pd.DataFrame:
    """Eigenvalue κ of OLS over a ``(theta_S1, theta_S2)`` grid, ``theta_S3 = 0`` (§5.2).

    The eigenvalue κ of :func:`mmlib.performance.ols_study` (``time_history=False``):
    the same gains, designed for the whole grid at once
    (:func:`mmlib.recipes.ols_gain_stacks`: batched models and designs, the
    numbers of :func:`mmlib.recipes.ols_gain_sets`), and the same κ,
    decomposed in stacks (:func:`gain_stacks_kappa`).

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
        Terminal progress (:class:`mmlib.progress.Progress`), one step per method.

    Returns
    -------
    DataFrame
        ``theta_s1_deg, theta_s2_deg, method, matrices, kappa_per_s, freq_hz,
        zeta, stable``: configurations in grid order (``theta_s1_deg`` outer),
        the methods of each configuration in the order given.
    """
    if matrices is None:
        matrices = {"pped_a": "full", "pped_b": "full", "im": "diagonal"}
    for meth in methods:
        if matrices.get(meth) not in ("full", "diagonal"):
            raise ValueError(f"matrices for {meth!r} must be 'full' or 'diagonal', "
                             f"got {matrices.get(meth)!r}")
    methods = list(methods)
    diag = {m: matrices[m] == "diagonal" for m in methods}
    s1 = np.asarray(theta_s1_deg, float).ravel()
    s2 = np.asarray(theta_s2_deg, float).ravel()
    a = np.repeat(s1, len(s2))
    b = np.tile(s2, len(s1))
    bar = Progress("OLS batched", len(methods), stream=progress)
    stacks = recipes.ols_gain_stacks(a, b, 0.0, methods=methods, diagonal=diag, zeta=zeta,
                                     reduction=reduction)
    n_m = len(methods)
    cols = {c: np.empty(len(a) * n_m, t) for c, t in
            (("kappa_per_s", float), ("freq_hz", float), ("zeta", float), ("stable", bool))}
    for j, meth in enumerate(methods):
        k = gain_stacks_kappa([stacks[meth]])[0]
        for c in cols:
            cols[c][j::n_m] = k[c].to_numpy()
        bar.step()
    out = pd.DataFrame(dict(theta_s1_deg=np.repeat(a, n_m), theta_s2_deg=np.repeat(b, n_m),
                            method=methods * len(a),
                            matrices=[matrices[m] for m in methods] * len(a)))
    return pd.concat([out, pd.DataFrame(cols)], axis=1)
