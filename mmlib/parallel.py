"""One parallel map for the compendium: :func:`pmap`, on joblib.

Every parallel loop of the package (the test bed's record generation, the
record loss budget, the regeneration-sensitivity ensemble) goes through
:func:`pmap`.  It runs the tasks in joblib's ``loky`` worker processes, or on
whatever backend an enclosing :func:`joblib.parallel_config` names, for
example a Dask cluster::

    import joblib
    from distributed import Client

    client = Client("tcp://scheduler:8786")
    with joblib.parallel_config(backend="dask"):
        ...  # every pmap in here runs its tasks on the cluster

Results come back in task order whatever order the workers finish in, so a
parallel run gives the same results as a serial one: only where the
arithmetic runs changes.

Interrupts: the workers ignore SIGINT (Ctrl-C reaches the whole process
group; the parent alone handles it), die on SIGTERM, and exit by themselves
within about a second when their parent dies (``kill -9``).  A
``KeyboardInterrupt`` (or any exception) in the parent kills the workers
before it propagates -- joblib aborts the call and terminates them -- when
it is raised while the parent waits for a result, or, if the caller closes
the generator on the way out (:func:`contextlib.closing`), while it uses one.
"""

from __future__ import annotations

import contextlib
import os
import signal
import threading
import time
import warnings
from collections.abc import Callable, Iterable, Iterator
from typing import Any

__all__ = ["pmap"]


def _worker_start() -> None:
    """Start-up of a worker process: leave Ctrl-C to the parent, exit with the parent.

    SIGINT reaches the whole process group; only the parent handles it (it aborts
    the map, which kills the workers).  The worker starts with SIGINT blocked
    (:func:`pmap` blocks it while the workers are launched), so a Ctrl-C during
    its start-up stays pending until it is ignored here instead of interrupting
    its imports.  A watchdog thread ends the worker when it is re-parented (the
    parent killed with SIGKILL), so no orphan keeps computing: loky's own workers
    would finish their task and then wait, orphaned, for their idle timeout.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # discards a Ctrl-C held back at start-up
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    parent = os.getppid()

    def _watch():
        while os.getppid() == parent:
            time.sleep(0.5)
        os._exit(1)

    threading.Thread(target=_watch, name="mmlib-parent-watch", daemon=True).start()


def _quiet_loky_threads():
    """Stop printing exceptions of loky's executor-management thread; return the old hook.

    Aborting a map (Ctrl-C, SIGTERM, a task's error) while loky is still starting or
    feeding its workers races its management thread, which may then fail on a work item
    the abort removed (``KeyError`` in ``add_call_item_to_queue``) and print a thread
    traceback although nothing is lost: the map is abandoned and its workers killed.
    Exceptions of every other thread reach the previous :func:`threading.excepthook`.
    """
    previous = threading.excepthook

    def hook(args):
        if type(args.thread).__module__.startswith("joblib.externals.loky"):
            return
        previous(args)

    threading.excepthook = hook
    return previous


def pmap(func: Callable[[Any], Any], tasks: Iterable, *, jobs: int,
         progress=None) -> Iterator:
    """``func(task)`` for every task, yielded in task order as the results arrive.

    Parameters
    ----------
    func : callable
        A function of one argument, importable by the workers (a module-level
        function; joblib pickles it with cloudpickle otherwise).
    tasks : iterable
        The arguments, one per call (turned into a list first).
    jobs : int
        Worker processes.  With ``jobs == 1`` or fewer than two tasks the calls run
        one after the other in this process.  Otherwise they run in joblib's
        ``loky`` processes, or on the backend of an enclosing
        :func:`joblib.parallel_config` (``backend="dask"``: on the Dask cluster of
        the active ``distributed.Client``, which decides how many run at once).
    progress : object with a ``step()`` method, optional
        For example a :class:`mmlib.progress.Progress`; stepped once per result.

    Yields
    ------
    object
        ``func(task)``, in the order of ``tasks``.

    Raises
    ------
    ValueError
        If ``jobs`` is less than 1.
    Exception
        An exception a task raises, with its message (the remaining tasks are
        cancelled and the workers stopped).

    Notes
    -----
    Leaving the loop early (``break``, an exception in its body, Ctrl-C) stops the
    workers only once the generator is closed: wrap it in
    :func:`contextlib.closing` when the loop body can raise, so that they are
    gone before the exception propagates (the callers in :mod:`mmlib.testbed`
    do).  Arguments reach the workers pickled (joblib's memory mapping of large
    arrays is off), as with :mod:`concurrent.futures`.
    """
    tasks = list(tasks)
    if jobs < 1:
        raise ValueError(f"jobs must be at least 1, not {jobs}")
    if jobs == 1 or len(tasks) < 2:
        for t in tasks:
            r = func(t)
            if progress is not None:
                progress.step()
            yield r
        return
    import joblib

    # no backend named: loky (joblib's default), unless parallel_config names another;
    # the initializer reaches loky's executor (the dask and thread backends ignore it)
    run = joblib.Parallel(n_jobs=jobs, return_as="generator", prefer="processes",
                          max_nbytes=None, initializer=_worker_start)
    results, mask, completed = None, None, False
    # kept after an abort (the process is on its way out), restored after a full map
    previous_hook = _quiet_loky_threads()
    if hasattr(signal, "pthread_sigmask"):
        # the workers are launched by this thread in run(): with SIGINT blocked they start
        # with it blocked (until _worker_start ignores it), and a Ctrl-C meanwhile is raised
        # here once it is unblocked, inside the try.  Python 3.11's multiprocessing resource
        # tracker unblocks SIGINT when it is launched: launch it first.
        from multiprocessing import resource_tracker

        resource_tracker.ensure_running()
        mask = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        results = run(joblib.delayed(func)(t) for t in tasks)
        if mask is not None:
            signal.pthread_sigmask(signal.SIG_SETMASK, mask)
            mask = None
        for r in results:
            if progress is not None:
                progress.step()
            yield r
        completed = True
    finally:
        if completed:
            threading.excepthook = previous_hook
        if mask is not None:
            signal.pthread_sigmask(signal.SIG_SETMASK, mask)
        if results is not None:
            # closing a generator that is not exhausted aborts the call: joblib kills the
            # workers (SIGKILL) and waits for them; its warning that tasks were cancelled
            # says what we meant
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", UserWarning)
                with contextlib.suppress(Exception):
                    results.close()
