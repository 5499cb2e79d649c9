"""Benchmark: the time loop of the virtual test bed (mmlib.testbed.experiments.simulate).

A deployment record is 100 040 control periods (4000 Hz from -5 s to 20 s, plus the
first gauge window); :func:`~mmlib.testbed.experiments.simulate` runs the records of a
batch together, one step of Python and numpy per period: the encoder quantisation, LAURA
P control, SARA PD with the FIR rate filter, the torque limits, the gauge averaging, and
one batched ``np.matmul(Phi_big, [x, w])`` that advances the discretised truth plant and
gives its outputs.  This times ``simulate`` on batches of 1, 8 and 64 deployment records
(``deploy_L2-015_im``, the committed settings; the time includes the few per-record
set-up operations, under 2 % of it), per record and per step.

The floor (issue 24): the plant's dense step is the only arithmetic that grows with the
state, ``(2n + n_out) x (2n + n_act + 1)`` multiply-adds per record and period
(123 x 120 for n = 57); the same batched matmul alone, on arrays of the loop's shapes,
over the same number of steps, is timed in the same run.  ``floor_ratio`` is the loop's
time over that floor at batch 64 (the regeneration's batches have up to 64 records) and
``overhead`` the share of the loop's time outside the floor; at batch 1 the loop is
the per-call cost of some twenty numpy calls per step, at batch 64 it is the matmul.

Targets (issue 24 item 4): floor_ratio at most 1.4 at batch 64 (1.5 before the loop
worked in preallocated buffers), under 25 us per step at batch 1 (45 us before).  A compiled loop or a modal reduction of
the plant would go below this floor; neither is in the compendium (see issue 24).

The last line is (one line)

    testbed_loop_s_per_record_b64=<x> s_per_record_b8=<x8> s_per_record_b1=<x1>
    per_step_us=<y> floor_s_per_record=<f> floor_ratio=<x/f>

(``per_step_us``: batch 64, the whole batch's step).  Run with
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

from mmlib.testbed import experiments, records  # noqa: E402
from mmlib.testbed.truth import truth_model  # noqa: E402

PATTERN = "deploy_L2-015_im_"  # 64 grid records, one batch of the regeneration


def n_steps(inst) -> int:
    """Control periods of a deployment record (as simulate counts them)."""
    dt, dec = inst.dt, inst.decimation
    k_first = int(round(experiments.DEPLOY_TIMES[0] / dt))
    k_last = int(round(experiments.DEPLOYMENT_END_S / dt))
    return k_last - (k_first - dec + 1) + 1


def floor_time(nb: int, shape: tuple[int, int], steps: int) -> float:
    """The batched plant step alone: ``np.matmul(Phi_big, xw, out=z)`` ``steps`` times."""
    rng = np.random.default_rng(0)
    Phi = rng.standard_normal((nb, *shape)) * 1e-2
    xw = rng.standard_normal((nb, shape[1], 1))
    z = np.empty((nb, shape[0], 1))
    t0 = time.perf_counter()
    for _ in range(steps):
        np.matmul(Phi, xw, out=z)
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
    res = {}
    for nb in sizes:
        t0 = time.perf_counter()
        experiments.simulate(specs[:nb], **st)
        t = time.perf_counter() - t0
        tf = floor_time(nb, shape, steps)
        res[nb] = (t, tf)
        print(f"batch {nb:3d}: {t:6.2f} s, {t / nb:.3f} s per record, {t / steps * 1e6:6.1f} us "
              f"per step; floor (batched matmul alone) {tf:6.2f} s = {tf / steps * 1e6:6.1f} us "
              f"per step ({flops * nb / tf / 1e9:.1f} GFLOP/s); loop / floor {t / tf:.2f}, "
              f"overhead {1 - tf / t:.0%}")
    big = max(sizes)
    t, tf = res[big]
    line = f"testbed_loop_s_per_record_b{big}={t / big:.3f}"
    for nb in sorted(sizes, reverse=True)[1:]:
        line += f" s_per_record_b{nb}={res[nb][0] / nb:.3f}"
    line += (f" per_step_us={t / steps * 1e6:.1f} floor_s_per_record={tf / big:.3f} "
             f"floor_ratio={t / tf:.2f}")
    print(line)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
