"""mmlib.parallel.pmap, the one parallel map: task order, errors, interrupts, a Dask cluster."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from mmlib.parallel import pmap


def _square_slowly(x):  # module level: the workers import it by name
    time.sleep(0.3 if x % 3 == 0 else 0.01)  # later tasks finish first
    return x * x, os.getpid()


def _fail_on_two(x):
    if x == 2:
        raise ValueError(f"task {x} refused")
    time.sleep(0.05)
    return x


def _pid_after(seconds):
    time.sleep(seconds)
    return os.getpid()


def _signal_handlers(_):
    return signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)


def _alive(pid: int) -> bool:
    try:
        return "zombie" not in Path(f"/proc/{pid}/status").read_text()
    except FileNotFoundError:
        return False


def _wait_gone(pids, timeout=10.0) -> float:
    t0 = time.monotonic()
    while any(_alive(p) for p in pids) and time.monotonic() - t0 < timeout:
        time.sleep(0.05)
    assert not any(_alive(p) for p in pids), f"workers still running: {pids}"
    return time.monotonic() - t0


class _Steps:
    def __init__(self):
        self.n = 0

    def step(self):
        self.n += 1


@pytest.mark.parametrize("jobs", [1, 2])
def test_results_come_in_task_order(jobs):
    tasks = list(range(7))
    steps = _Steps()
    out = list(pmap(_square_slowly, tasks, jobs=jobs, progress=steps))
    assert [r for r, _ in out] == [x * x for x in tasks]
    assert steps.n == len(tasks)
    pids = {p for _, p in out}
    if jobs == 1:
        assert pids == {os.getpid()}       # a plain loop in this process
    else:
        assert os.getpid() not in pids and len(pids) == 2


@pytest.mark.parametrize("jobs", [1, 2])
def test_an_exception_in_a_task_propagates_with_its_message(jobs):
    with pytest.raises(ValueError, match="task 2 refused"):
        list(pmap(_fail_on_two, range(6), jobs=jobs))


def test_jobs_below_one_is_refused():
    with pytest.raises(ValueError, match="jobs must be at least 1"):
        list(pmap(_fail_on_two, [1, 3], jobs=0))


def test_workers_leave_ctrl_c_to_the_parent():
    (h,) = set(pmap(_signal_handlers, range(2), jobs=2))
    assert h == (signal.SIG_IGN, signal.SIG_DFL)


def test_closing_the_map_early_kills_the_workers():
    it = pmap(_pid_after, [0.0, 30.0, 30.0, 30.0], jobs=2)
    first = next(it)
    t0 = time.monotonic()
    it.close()                       # what an exception in the caller's loop does
    assert time.monotonic() - t0 < 10
    _wait_gone([first], timeout=5)


def test_workers_exit_when_the_parent_is_killed(tmp_path):
    code = ("import sys, time; from mmlib.parallel import pmap\n"
            "def busy(x):\n"
            "    import os; print(os.getpid(), flush=True)\n"
            "    t = time.time()\n"
            "    while time.time() - t < 60: pass\n"
            "list(pmap(busy, range(2), jobs=2))\n")
    (tmp_path / "busy.py").write_text(code)
    p = subprocess.Popen([sys.executable, str(tmp_path / "busy.py")], stdout=subprocess.PIPE,
                         text=True, start_new_session=True,
                         env=dict(os.environ, PYTHONPATH=str(Path(__file__).parents[1])))
    workers = [int(p.stdout.readline()) for _ in range(2)]   # both are computing
    os.kill(p.pid, signal.SIGKILL)
    p.wait()
    assert _wait_gone(workers, timeout=5) < 3       # the watchdog polls every 0.5 s


def test_ctrl_c_while_the_workers_start_prints_no_traceback(tmp_path):
    # the workers take about a second to start (a fresh interpreter, numpy, joblib): a
    # Ctrl-C to the process group then must reach the parent only
    code = ("import sys, time; from mmlib.parallel import pmap\n"
            "print('launching', flush=True)\n"
            "try:\n"
            "    list(pmap(time.sleep, [5, 5, 5], jobs=2))\n"
            "except KeyboardInterrupt:\n"
            "    sys.exit(130)\n")
    (tmp_path / "start.py").write_text(code)
    p = subprocess.Popen([sys.executable, str(tmp_path / "start.py")], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, start_new_session=True,
                         env=dict(os.environ, PYTHONPATH=str(Path(__file__).parents[1])))
    assert p.stdout.readline() == "launching\n"
    time.sleep(0.4)
    kids = [int(k) for k in subprocess.run(["pgrep", "-P", str(p.pid)], capture_output=True,
                                           text=True).stdout.split()]
    os.killpg(p.pid, signal.SIGINT)
    _, err = p.communicate(timeout=60)
    assert p.returncode == 130 and "Traceback" not in err, err
    _wait_gone(kids, timeout=5)


def test_a_map_on_a_local_dask_cluster_equals_the_serial_one(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    import joblib

    from mmlib.testbed import records
    from mmlib.testbed.experiments import impact_specs

    specs = impact_specs()[:2]
    for i, s in enumerate(specs):
        s.index = i                       # as in campaign.all_specs
    tasks = list(range(7))

    serial = list(pmap(records._generate_group, [([s], str(tmp_path / "serial"), None)
                                                 for s in specs], jobs=1))
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        worker_pids = set(client.run(os.getpid).values())
        with joblib.parallel_config(backend="dask"):
            out = list(pmap(_square_slowly, tasks, jobs=2))
            on_dask = list(pmap(records._generate_group, [([s], str(tmp_path / "dask"), None)
                                                          for s in specs], jobs=2))
    assert [r for r, _ in out] == [x * x for x in tasks]
    assert {p for _, p in out} <= worker_pids       # ran on the cluster's workers
    assert len(on_dask) == len(serial) == 2
    # the same records, within the measured cross-machine tolerances: the cluster's workers
    # may round as another BLAS set-up does (mmlib.testbed.compare)
    from mmlib.testbed.compare import compare_records

    def sidecars(root):
        return sorted(p.relative_to(root) for p in root.rglob("*.json"))

    names = sidecars(tmp_path / "serial")
    assert len(names) == 2 and names == sidecars(tmp_path / "dask")
    for n in names:
        c = compare_records(tmp_path / "serial" / n, tmp_path / "dask" / n)
        assert c.status in ("identical", "within tolerance"), c.problems


def test_only_lokys_management_threads_are_quieted():
    # an abort may race loky's executor-management thread into a KeyError that it prints
    # as a thread traceback; pmap's hook drops exactly those, every other thread's reach the
    # hook that was there before
    import threading

    from mmlib.parallel import _quiet_loky_threads

    class LokyThread(threading.Thread):
        pass

    LokyThread.__module__ = "joblib.externals.loky.process_executor"

    def boom():
        raise KeyError(1)

    seen = []
    outer = threading.excepthook
    threading.excepthook = lambda args: seen.append(type(args.thread))
    try:
        previous = _quiet_loky_threads()
        for cls in (LokyThread, threading.Thread):
            t = cls(target=boom)
            t.start()
            t.join()
        threading.excepthook = previous
    finally:
        threading.excepthook = outer
    assert seen == [threading.Thread]
