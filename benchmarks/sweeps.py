"""Benchmark: the batched eigenvalue κ of the OLS 5 deg grid, gains included.

The OLS grid of §5.2 at 5 deg (72 x 72 = 5184 configurations) x 3 methods
(P-PED_A, P-PED_B full, IM diagonal), each closed loop designed
(:func:`mmlib.recipes.ols_gain_sets`) and its eigenvalue κ computed in stacks
(:func:`mmlib.sweeps.ols_kappa_grid`).  The per-closed-loop baseline is
:func:`mmlib.performance.ols_study` with ``time_history=False`` (one
:func:`mmlib.recipes.ols_gains` and one :func:`mmlib.kappa.kappa_from_poles`
per closed loop), timed on every ``SAMPLE``-th configuration and scaled to the
grid; the largest κ difference between the two on those configurations is
printed as a check.  The last line is

    ols_5deg_eigen_kappa_s=<x> per_loop_us=<y> speedup_vs_loop=<z>

Run with ``.venv/bin/python benchmarks/sweeps.py`` (single-threaded BLAS is
set here, as in the Makefile).  Target: under 10 s on 2 cores (issue 14).
"""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import time  # noqa: E402

import numpy as np  # noqa: E402

from mmlib import grids, performance as pf, recipes, sweeps  # noqa: E402

GRID = grids.circle(5.0)
METHODS = recipes.METHODS["ols"]
SAMPLE = 4  # the loop baseline runs on every 4th configuration (scaled to the grid)


def main():
    t0 = time.perf_counter()
    b = sweeps.ols_kappa_grid(GRID, GRID, METHODS, progress=False)
    t_b = time.perf_counter() - t0
    n_loops = len(b)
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
    print(f"ols_5deg_eigen_kappa_s={t_b:.2f} per_loop_us={1e6 * t_b / n_loops:.0f} "
          f"speedup_vs_loop={t_l / t_b:.1f}")


if __name__ == "__main__":
    main()
