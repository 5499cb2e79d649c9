"""Benchmark: regeneration time of the virtual test bed records.

Usage::

    python benchmarks/testbed_regen.py          # one batch of each kind, extrapolated
    python benchmarks/testbed_regen.py --full   # the full regeneration (python -m mmlib testbed)

Prints wall-clock times; nothing is asserted (speed is measured here, not in tests).
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

from mmlib.testbed import campaign, experiments, records  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--full", action="store_true", help="time the full regeneration")
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    specs = campaign.all_specs()
    if args.full:
        t0 = time.perf_counter()
        with tempfile.TemporaryDirectory() as tmp:
            records.generate(tmp, specs, jobs=args.jobs)
        print(f"full regeneration ({len(specs)} records, {args.jobs} jobs): "
              f"{time.perf_counter() - t0:.1f} s")
        return 0
    imp = [s for s in specs if s.kind == "impact"]
    t0 = time.perf_counter()
    experiments.simulate(imp)
    t_imp = time.perf_counter() - t0
    dep = [s for s in specs if s.kind == "deployment"]
    batch = dep[:64]
    t0 = time.perf_counter()
    experiments.simulate(batch)
    t_batch = time.perf_counter() - t0
    t0 = time.perf_counter()
    experiments.simulate(dep[:1])
    t_one = time.perf_counter() - t0
    print(f"impact tests (4 records, one batch): {t_imp:.1f} s")
    print(f"one deployment record alone: {t_one:.1f} s")
    print(f"deployment batch of 64: {t_batch:.1f} s ({t_batch / 64:.2f} s per record)")
    n_batches = -(-len(dep) // 64)
    print(f"extrapolated full regeneration on one core: {t_imp + n_batches * t_batch:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
