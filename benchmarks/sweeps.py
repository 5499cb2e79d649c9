"""Benchmark: the batched eigenvalue κ of the OLS 5 deg grid, gains included.

The OLS grid of §5.2 at 5 deg (72 x 72 = 5184 configurations) x 3 methods
(P-PED_A, P-PED_B full, IM diagonal), the models and gains of the whole grid
designed at once (:func:`mmlib.recipes.ols_gain_stacks`: the batched assembly
:func:`mmlib.models.ols_batch` and the batched designs of
:mod:`mmlib.gainmethods`) and the eigenvalue κ computed in stacks
(:func:`mmlib.sweeps.ols_kappa_grid`).  The per-closed-loop baseline is
:func:`mmlib.performance.ols_study` with ``time_history=False`` (one
:func:`mmlib.recipes.ols_gains` and one :func:`mmlib.kappa.kappa_from_poles`
per closed loop), timed on every ``SAMPLE``-th configuration and scaled to the
grid; the largest κ difference between the two on those configurations is
printed as a check.

The floor (issue 24): the same stacked closed-loop state matrices decomposed by
``np.linalg.eig`` alone (with eigenvectors, which the κ of eq. 4.17 needs to
find the pole carrying the locked mode; the time without vectors is printed
too), timed in the same run.  A profile line splits the batched time into its
parts: the gain designs (models and designs batched over the grid), the
stacking of the closed-loop matrices, the batched κ (the decomposition and the
pole choice) and the stability flag (:func:`mmlib.closedloop.not_unstable` of
the poles that decomposition returns), and names what limits the ratio to the floor.
The last line is

    ols_5deg_eigen_kappa_s=<x> per_loop_us=<y> speedup_vs_loop=<z> floor_s=<f> floor_ratio=<x/f>

Run with ``.venv/bin/python benchmarks/sweeps.py`` (single-threaded BLAS is
set here, as in the Makefile).  Targets: under 10 s on 2 cores (issue 14); floor_ratio at
most 3 (issue 24, item 1: reached with the batched models and designs).
"""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import time  # noqa: E402

import numpy as np  # noqa: E402

from mmlib import gains, grids, kappa, performance as pf, recipes, sweeps  # noqa: E402
from mmlib.closedloop import not_unstable  # noqa: E402

GRID = grids.circle(5.0)
METHODS = recipes.METHODS["ols"]
SAMPLE = 4  # the loop baseline runs on every 4th configuration (scaled to the grid)


def _parts():
    """The batched path of :func:`mmlib.sweeps.ols_kappa_grid` in its parts, timed."""
    diag = {m: pf.OLS_MATRICES[m] == "diagonal" for m in METHODS}
    a, c = np.repeat(GRID, len(GRID)), np.tile(GRID, len(GRID))
    t0 = time.perf_counter()
    sets = recipes.ols_gain_stacks(a, c, 0.0, methods=METHODS, diagonal=diag)
    t_design = time.perf_counter() - t0
    t0 = time.perf_counter()
    stacks = []
    for m in METHODS:  # as mmlib.sweeps.gain_stacks_kappa: one stack per method
        g = sets[m]
        pl = g.plant()
        A = gains.closed_loop_matrices(pl.M, pl.K, g.P, g.D, pl.index(list(g.joints)))
        stacks.append((A, pl.M, pl.K))
    t_stack = time.perf_counter() - t0
    t0 = time.perf_counter()
    bks = [kappa.kappa_from_poles_batch(A, M, K, missing="nan") for A, M, K in stacks]
    t_kappa = time.perf_counter() - t0
    t0 = time.perf_counter()
    for bk in bks:
        not_unstable(bk.poles)
    t_stab = time.perf_counter() - t0
    t0 = time.perf_counter()
    for A, _, _ in stacks:
        np.linalg.eig(A)
    t_floor = time.perf_counter() - t0
    t0 = time.perf_counter()
    for A, _, _ in stacks:
        np.linalg.eigvals(A)
    t_vals = time.perf_counter() - t0
    shapes = ", ".join(f"{A.shape[0]} of {A.shape[1]}x{A.shape[2]}" for A, _, _ in stacks)
    return dict(design=t_design, stack=t_stack, kappa=t_kappa, stability=t_stab,
                floor=t_floor, eigvals=t_vals, shapes=shapes)


def _limit(parts) -> str:
    """What limits the batched time: the largest part beyond the floor's decomposition."""
    beyond = dict(parts)
    beyond["kappa"] = max(parts["kappa"] - parts["floor"], 0.0)
    what = {"design": "the gain designs",
            "stack": "the stacking of the closed-loop matrices",
            "kappa": "the pole choice of kappa_from_poles_batch beyond eig (eigenvector "
                     "checks, strain shares, overlaps)",
            "stability": "the stability verdict on the poles"}
    k = max(what, key=lambda x: beyond[x])
    return f"{what[k]} ({beyond[k]:.2f} s beyond the floor)"


def main():
    # one configuration first: the one-off costs (reading the OLS description file,
    # first calls into LAPACK) are not the grid's
    sweeps.ols_kappa_grid(GRID[:1], GRID[:1], METHODS, progress=False)
    t0 = time.perf_counter()
    b = sweeps.ols_kappa_grid(GRID, GRID, METHODS, progress=False)
    t_b = time.perf_counter() - t0
    n_loops = len(b)
    parts = _parts()
    configs = [(a, c) for a in GRID for c in GRID][::SAMPLE]
    t0 = time.perf_counter()
    loop = [pf.ols_study([a], [c], METHODS, time_history=False, progress=False)
            for a, c in configs]
    t_l = (time.perf_counter() - t0) * (len(GRID) ** 2) / len(configs)
    ref = np.concatenate([x.kappa_per_s.to_numpy() for x in loop])
    bi = b.set_index(["theta_s1_deg", "theta_s2_deg", "method"]).kappa_per_s
    got = np.array([bi.loc[(a, c, m)] for a, c in configs for m in METHODS])
    diff = np.abs(got - ref).max()
    print(f"OLS 5 deg grid: {len(GRID) ** 2} configurations x {len(METHODS)} methods "
          f"= {n_loops} closed loops")
    print(f"batched eigenvalue kappa (gains included): {t_b:8.2f} s")
    print(f"loop (scaled from {len(configs)} configurations): {t_l:8.2f} s")
    print(f"largest |kappa batched - kappa loop| on the sample: {diff:.2e} 1/s")
    f = parts["floor"]
    print(f"floor: np.linalg.eig of the stacked closed-loop matrices ({parts['shapes']}) "
          f"{f:.2f} s ({parts['eigvals']:.2f} s without eigenvectors)")
    keys = ("design", "stack", "kappa", "stability")
    total = sum(parts[k] for k in keys)
    print("profile of the batched path (run again in parts): "
          + ", ".join(f"{k} {parts[k]:.2f} s ({100 * parts[k] / total:.0f} %)" for k in keys)
          + f"; what limits it: {_limit(parts)}")
    print(f"ols_5deg_eigen_kappa_s={t_b:.2f} per_loop_us={1e6 * t_b / n_loops:.0f} "
          f"speedup_vs_loop={t_l / t_b:.1f} floor_s={f:.2f} floor_ratio={t_b / f:.1f}")


if __name__ == "__main__":
    main()
