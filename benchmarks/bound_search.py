"""Benchmark: the search of the best decentralised PD on all its grids, against its floor.

The table ``damping_bound`` (:func:`mmlib.studies.beyond.bound_results`, uncached): VS1-VS4
at 5 deg, OLS at 15 deg (IM's plant and P-PED's), LAURA-SARA at 45 deg at both LAURA
angles, each configuration searched within IM's peak joint torque
(:func:`mmlib.bounds.damping_bound_batch`: compass search from every start, Nelder-Mead
polish, the torque of a point only where it would be taken), and the coupled
output-feedback reference on the OLS 90 deg subset.

The floor (issue 24): ``np.linalg.eig`` of the same stacked closed-loop matrices the search
evaluates -- every stack :func:`mmlib.gains.closed_loop_matrices` builds inside
:mod:`mmlib.bounds`, for κ and for the torque histories -- timed in the same run, as each
stack is built (its time is taken out of the search's).  A profile line splits the search
into the κ of the points (:func:`mmlib.kappa.kappa_from_poles_batch`), the torque histories
(:func:`mmlib.bounds.peak_torques`) and the rest, and names what limits the ratio.  The last
line is

    bound_search_s=<x> stacks=<n> matrices=<m> floor_s=<f> floor_ratio=<x/f>

Run with ``.venv/bin/python benchmarks/bound_search.py`` (single-threaded BLAS is set here,
as in the Makefile).  Target: floor_ratio at most 20 (issue 24, item 2).
"""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ["MMLIB_CACHE"] = "0"

import time  # noqa: E402

import numpy as np  # noqa: E402

from mmlib import bounds  # noqa: E402
from mmlib.studies import beyond  # noqa: E402

_clock = dict(floor=0.0, kappa=0.0, torque=0.0, search=0.0, stacks=0, matrices=0)


def _timed_floor(build):
    def wrapper(*args, **kwargs):
        A = build(*args, **kwargs)
        t0 = time.perf_counter()
        np.linalg.eig(A)
        _clock["floor"] += time.perf_counter() - t0
        _clock["stacks"] += 1
        _clock["matrices"] += A.shape[0]
        return A
    return wrapper


def _timed(fn, key):
    def wrapper(*args, **kwargs):
        f0 = _clock["floor"]
        t0 = time.perf_counter()
        out = fn(*args, **kwargs)
        _clock[key] += time.perf_counter() - t0 - (_clock["floor"] - f0)
        return out
    return wrapper


def main():
    bounds.closed_loop_matrices = _timed_floor(bounds.closed_loop_matrices)
    bounds.kappa_from_poles_batch = _timed(bounds.kappa_from_poles_batch, "kappa")
    bounds.peak_torques = _timed(bounds.peak_torques, "torque")
    bounds.damping_bound_batch = _timed(bounds.damping_bound_batch, "search")
    t0 = time.perf_counter()
    df = beyond.bound_results.__wrapped__()
    t_all = time.perf_counter() - t0 - _clock["floor"]
    c = _clock
    search, floor = c["search"], c["floor"]
    # peak_torques nested in the search's κ-free parts; κ of the final gains is part of kappa
    rest = max(search - c["kappa"] - c["torque"], 0.0)
    print(f"damping_bound: {len(df)} configurations, "
          + ", ".join(f"{s} {n}" for s, n in df.system.value_counts(sort=False).items()))
    print(f"search (damping_bound_batch, the floor's eig taken out): {search:8.2f} s "
          f"(bound_results in all {t_all:.2f} s)")
    print(f"floor: np.linalg.eig of the same {c['matrices']} closed-loop matrices in "
          f"{c['stacks']} stacks: {floor:8.2f} s")
    print(f"ratio to the floor: {search / floor:.1f}")
    parts = {"the kappa of the points (kappa_from_poles_batch: its eig, eigenvector checks, "
             "strain shares, overlaps)": c["kappa"],
             "the torque histories (peak_torques: eig, modal sums over 4000 samples)":
                 c["torque"],
             "the rest (closed-loop stacking, compass and Nelder-Mead bookkeeping)": rest}
    print("profile: " + "; ".join(f"{k}: {v:.2f} s" for k, v in parts.items()))
    k = max(parts, key=parts.get)
    print(f"limited by {k}")
    print(f"bound_search_s={search:.2f} stacks={c['stacks']} matrices={c['matrices']} "
          f"floor_s={floor:.2f} floor_ratio={search / floor:.1f}")


if __name__ == "__main__":
    main()
