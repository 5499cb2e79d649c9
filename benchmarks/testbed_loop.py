"""Benchmark: the time loop of the virtual test bed (mmlib.testbed.experiments.simulate).

A deployment record is 100 040 control periods (4000 Hz from -5 s to 20 s, plus the
first gauge window).  The loop (the encoder quantisation, LAURA P control, SARA PD with
the FIR rate filter, the torque limits, the gauge averaging, and the plant's dense step
``[x, y] = Phi_big [x, w]``) is compiled, one call per record
(:mod:`mmlib.testbed._loop`, numba, issue 24 item 4).  This times ``simulate`` on
batches of 1, 8 and 64 deployment records (``deploy_L2-015_im``, the committed settings;
the time includes the per-record set-up: the truth model, its discretisation, the gains),
per record and per period.

The floor: the plant's dense step is the only arithmetic that grows with the state,
``(2n + n_out) x (2n + n_act + 1)`` multiply-adds per record and period (123 x 120 for
n = 57).  ``floor_s_per_record`` is that step alone, compiled the same way (the same loops
over a matrix of the loop's shape), over the same number of periods; ``floor_ratio`` the
loop's time per record at batch 64 over it.  ``numpy_floor_s_per_record`` is the floor of
the numpy loop this replaced: its batched ``np.matmul`` alone at batch 64 (the batch's
matrices, 7.5 MB, streamed from memory every period), for comparison.

Targets (issue 24 item 4): floor_ratio at most 1.4 at batch 64; the numpy loop was at
0.46 / 0.62 / 1.9 s per record at batch 64 / 8 / 1 (its floor 0.38 s per record).

The last line is (one line)

    testbed_loop_s_per_record_b64=<x> s_per_record_b8=<x8> s_per_record_b1=<x1>
    per_step_us=<y> floor_s_per_record=<f> floor_ratio=<x/f> numpy_floor_s_per_record=<g>

(``per_step_us``: one record's period at batch 64).  Run with
``.venv/bin/python benchmarks/testbed_loop.py`` (single-threaded BLAS is set here);
``--sizes 1,8`` for a quicker run.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from numba import njit  # noqa: E402

from mmlib.testbed import experiments, records  # noqa: E402
from mmlib.testbed._loop import plant_step  # noqa: E402
from mmlib.testbed.truth import truth_model  # noqa: E402

PATTERN = "deploy_L2-015_im_"  # 64 grid records, one batch of the regeneration


def n_steps(inst) -> int:
    """Control periods of a deployment record (as simulate counts them)."""
    dt, dec = inst.dt, inst.decimation
    k_first = int(round(experiments.DEPLOY_TIMES[0] / dt))
    k_last = int(round(experiments.DEPLOYMENT_END_S / dt))
    return k_last - (k_first - dec + 1) + 1


def numpy_floor_time(nb: int, shape: tuple[int, int], steps: int) -> float:
    """The numpy loop's plant step alone: ``np.matmul(Phi_big, xw, out=z)`` ``steps`` times."""
    rng = np.random.default_rng(0)
    Phi = rng.standard_normal((nb, *shape)) * 1e-2
    xw = rng.standard_normal((nb, shape[1], 1))
    z = np.empty((nb, shape[0], 1))
    t0 = time.perf_counter()
    for _ in range(steps):
        np.matmul(Phi, xw, out=z)
    return time.perf_counter() - t0


@njit(cache=False)
def _plant_steps(phiT, xw, z, n_x, steps):
    for _ in range(steps):
        plant_step(phiT, xw, z)
        for i in range(n_x):
            xw[i] = z[i]


def floor_time(shape: tuple[int, int], n_x: int, steps: int) -> float:
    """One record's plant step alone: :func:`mmlib.testbed._loop.plant_step`, ``steps`` times."""
    rng = np.random.default_rng(0)
    phiT = np.ascontiguousarray(rng.standard_normal(shape).T * 1e-2)
    xw = rng.standard_normal(shape[1])
    z = np.empty(shape[0])
    _plant_steps(phiT, xw.copy(), z, n_x, 10)  # compile
    t0 = time.perf_counter()
    _plant_steps(phiT, xw, z, n_x, steps)
    return time.perf_counter() - t0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", default="1,8,64", help="batch sizes (comma separated)")
    args = ap.parse_args()
    sizes = [int(s) for s in args.sizes.split(",")]
    st = records.default_settings()
    specs = records.select(PATTERN)
    if max(sizes) > len(specs):
        raise SystemExit(f"only {len(specs)} records match {PATTERN!r}")
    steps = n_steps(st["inst"])
    s0 = specs[0]
    plant = truth_model(s0.theta_L2, s0.theta_S1, s0.theta_S2, s0.theta_S3, sara="full",
                        params=st["params"])
    n_x, n_out, n_in = 2 * plant.n, len(plant.encoders) + 4, plant.B.shape[1] + 1
    shape = (n_x + n_out, n_x + n_in)
    flops = 2 * shape[0] * shape[1] * steps  # per record
    print(f"deployment record: {steps} steps, plant step {shape[0]} x {shape[1]} "
          f"({flops / 1e9:.2f} GFLOP per record)")
    experiments.simulate(specs[:1], **st)  # the loop compiled (or read from numba's cache)
    tf = floor_time(shape, n_x, steps)
    res = {}
    for nb in sizes:
        t0 = time.perf_counter()
        experiments.simulate(specs[:nb], **st)
        t = time.perf_counter() - t0
        res[nb] = t
        print(f"batch {nb:3d}: {t:6.2f} s, {t / nb:.3f} s per record, "
              f"{t / nb / steps * 1e6:5.2f} us per record and period; loop / floor "
              f"{t / nb / tf:.2f}")
    big = max(sizes)
    tn = numpy_floor_time(64, shape, steps) / 64
    print(f"floor: the plant step alone {tf:.3f} s per record ({flops / tf / 1e9:.1f} GFLOP/s); "
          f"the numpy loop's floor (batched matmul at 64) {tn:.3f} s per record")
    t = res[big]
    line = f"testbed_loop_s_per_record_b{big}={t / big:.3f}"
    for nb in sorted(sizes, reverse=True)[1:]:
        line += f" s_per_record_b{nb}={res[nb] / nb:.3f}"
    line += (f" per_step_us={t / big / steps * 1e6:.2f} floor_s_per_record={tf:.3f} "
             f"floor_ratio={t / big / tf:.2f} numpy_floor_s_per_record={tn:.3f}")
    print(line)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
