"""Share independent small dense jobs over the cores: one reusable pool of worker processes.

Each job of this package's sweeps is a small dense eigen-problem (about 75-150 unknowns), far too
small for multi-threaded BLAS, so parallelism comes from processes, each with one BLAS thread.

The pool (``concurrent.futures.ProcessPoolExecutor``) is created on first use and reused by every
later call (a pool per call cost ~0.1 s each), grown when more workers are asked for, replaced
once if a worker dies, and shut down at exit. Jobs are module-level functions of picklable
arguments and rely on no state inherited from this process, so the workers may be started any
way; they are forked where the platform can (instant, and a user's script needs no
``if __name__ == "__main__"`` guard), else spawned. ``BRAKEFE_START_METHOD=forkserver`` (or
``spawn``) starts them from a clean process instead, e.g. when the calling program holds threads
a fork should not copy.
"""

from __future__ import annotations

import atexit
import contextlib
import multiprocessing
import os
import threading
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from multiprocessing import get_all_start_methods, get_context
from typing import Callable, Sequence, TypeVar

from threadpoolctl import threadpool_limits

__all__ = ["map_jobs", "executor", "shutdown", "in_process", "in_process_only"]

J = TypeVar("J")
R = TypeVar("R")

#: Modules a forkserver imports once, so that its workers start with them loaded.
PRELOAD = ["brakefe.analysis.stability", "brakefe.analysis.sweeps"]

_pool: ProcessPoolExecutor | None = None
_size = 0
_limits = None  # the worker's BLAS limit (kept referenced for the worker's life)
_in_process = 0  # blocks of in_process() under way, in any thread of this process
_in_process_lock = threading.Lock()


def _init_worker() -> None:
    global _limits
    _limits = threadpool_limits(limits=1, user_api="blas")


def executor(workers: int) -> ProcessPoolExecutor:
    """The shared pool, with at least ``workers`` processes."""
    global _pool, _size
    if _pool is None or _size < workers:
        shutdown()
        methods = get_all_start_methods()
        method = os.environ.get("BRAKEFE_START_METHOD") or ("fork" if "fork" in methods else "spawn")
        if method not in methods:
            raise ValueError(f"BRAKEFE_START_METHOD = {method!r}: must be one of {', '.join(methods)}")
        ctx = get_context(method)
        if method == "forkserver":
            ctx.set_forkserver_preload(PRELOAD)
        _pool = ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_init_worker)
        _size = workers
    return _pool


def shutdown() -> None:
    """Stop the shared pool (a new one starts on the next parallel call)."""
    global _pool, _size
    if _pool is not None:
        _pool.shutdown(wait=True, cancel_futures=True)
    _pool, _size = None, 0


atexit.register(shutdown)


@contextlib.contextmanager
def in_process():
    """Run every :func:`map_jobs` of the block, and its meshing, in this process: inside a task
    of a distributed study (:mod:`brakefe.uq.engine`) the task is the unit of parallelism, and a
    Dask worker may not start processes of its own. Counted, not a flag, so that the blocks of
    several threads (tasks of one worker) nest and end in any order."""
    global _in_process
    with _in_process_lock:
        _in_process += 1
    try:
        yield
    finally:
        with _in_process_lock:
            _in_process -= 1


def in_process_only() -> bool:
    """Whether work must stay in this process: inside :func:`in_process`, or in a daemonic
    process (a default Dask worker, a pool worker), which may not have children."""
    return _in_process > 0 or multiprocessing.current_process().daemon


def map_jobs(fn: Callable[[J], R], jobs: Sequence[J], workers: int | None = None) -> list[R]:
    """``[fn(job) for job in jobs]``, shared over ``workers`` processes (default: one per core).

    ``fn`` must be a module-level function and the jobs picklable. With one worker or one job
    everything runs in this process (with one BLAS thread). A pool broken by a dead worker is
    replaced once.
    """
    workers = min(os.cpu_count() or 1, len(jobs)) if workers is None else min(workers, len(jobs))
    if workers <= 1 or in_process_only():
        with threadpool_limits(limits=1, user_api="blas"):
            return [fn(job) for job in jobs]
    try:
        return list(executor(workers).map(fn, jobs))
    except BrokenProcessPool:
        shutdown()
        return list(executor(workers).map(fn, jobs))
