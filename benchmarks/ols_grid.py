"""Benchmark: the OLS grid of Chapter 5 with the eigenvalue and the time-history kappa.

Times the full 15 deg OLS grid (576 configurations x 3 methods) with

1. the eigenvalue kappa (closed-loop poles),
2. the time-history kappa (exact release response + fit, mmlib.performance),
3. a straightforward baseline: scipy.integrate.solve_ivp of the closed loop per
   configuration followed by the same fit, on a sample of configurations, scaled
   to the grid,

and prints the ratios and the largest kappa difference between the fast path
(the exact response + fit of mmlib.performance) and the solve_ivp baseline on the
same configurations -- the same quantity computed two ways.  How the fitted kappa
compares with the eigenvalue kappa is printed as well (a finding, not an
accuracy measure: slow non-dominant poles and beating make them differ in some
configurations; see notebook 05).  The last line is

    speedup_vs_solve_ivp=<x> max_kappa_rel_diff=<y>

Run with ``.venv/bin/python benchmarks/ols_grid.py`` (single-threaded BLAS is
set here, as in the Makefile).
"""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import time  # noqa: E402

import numpy as np  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402

from mmlib import kappa, performance as pf, recipes, simulate  # noqa: E402

METHODS = recipes.METHODS["ols"]
SAMPLE = 24  # configurations timed with solve_ivp (every 24th of the grid)


def baseline(a, b, meth):
    """solve_ivp (RK45, rtol 1e-8) of the closed loop, then the same window and fit."""
    diag = pf.OLS_MATRICES[meth] == "diagonal"
    gs = recipes.ols_gains(meth, a, b, 0.0, diagonal=diag)
    m = gs.plant()
    cl = gs.closed_loop()
    pk = kappa.kappa_from_poles(cl, m.M, m.K)
    x0 = simulate.base_deflection_state(m, ["y_b", "theta_b"], pf.Q_B0, rigid=gs.joints)
    comps = pf.modal_strain(cl.A, x0, m.K, m.n)
    k = int(np.argmin([abs(s - pk.pole) for s, _ in comps]))
    t, t_start = pf.DEFAULT_WINDOW.times(pk.pole, [c for i, c in enumerate(comps) if i != k],
                                         comps[k][1])
    sol = solve_ivp(lambda _t, x: cl.A @ x, (t[0], t[-1]), x0, t_eval=t, rtol=1e-8, atol=1e-12)
    V = simulate.strain_energy(sol.y[: m.n].T, m.K)
    try:
        return kappa.fit_decay(t, V, t_start=t_start).kappa, pk.kappa
    except ValueError:
        return np.nan, pk.kappa


def main():
    g = pf.OLS_GRID_DEG
    t0 = time.perf_counter()
    eig = pf.ols_study(g, g, METHODS, time_history=False, progress=None)
    t_eig = time.perf_counter() - t0
    t0 = time.perf_counter()
    th = pf.ols_study(g, g, METHODS, time_history=True, progress=None)
    t_th = time.perf_counter() - t0
    n = len(g) ** 2
    configs = [(a, b) for a in g for b in g][::SAMPLE]
    t0 = time.perf_counter()
    ivp = {}
    for a, b in configs:
        for meth in METHODS:
            ivp[(a, b, meth)] = baseline(a, b, meth)[0]
    t_ivp = (time.perf_counter() - t0) * n / len(configs)
    fast = th.set_index(["theta_s1_deg", "theta_s2_deg", "method"]).kappa_fit_per_s
    diffs = [abs(fast.loc[key] / v - 1) for key, v in ivp.items()
             if np.isfinite(v) and np.isfinite(fast.loc[key]) and v > 0.02]
    print(f"OLS grid: {n} configurations x {len(METHODS)} methods")
    print(f"eigenvalue kappa          : {t_eig:8.2f} s")
    print(f"exact time history + fit  : {t_th:8.2f} s")
    print(f"solve_ivp + fit (scaled)  : {t_ivp:8.2f} s  ({len(configs)} configurations timed)")
    print(f"ratio solve_ivp / eigenvalue   : {t_ivp / t_eig:8.1f}")
    print(f"ratio solve_ivp / time history : {t_ivp / t_th:8.1f}")
    fit_rel = (th.kappa_fit_per_s / eig.kappa_per_s - 1).abs()
    ok = np.isfinite(fit_rel) & (eig.kappa_per_s > 0.02)
    print(f"time-history vs eigenvalue kappa: median |rel diff| {fit_rel[ok].median():.2e}, "
          f"share within 1 % {(fit_rel[ok] <= 0.01).mean():.2f}")
    print(f"speedup_vs_solve_ivp={t_ivp / t_eig:.1f} max_kappa_rel_diff={max(diffs):.3g}")


if __name__ == "__main__":
    main()
