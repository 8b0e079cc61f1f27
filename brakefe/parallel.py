"""Share independent small dense jobs over the cores (forked worker processes).

Each job of this package's sweeps is a small dense eigen-problem (about 75-150 unknowns), far too
small for multi-threaded BLAS, so parallelism comes from processes, each with one BLAS thread.
"""

from __future__ import annotations

import os
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from typing import Callable, Sequence, TypeVar

from threadpoolctl import threadpool_limits

__all__ = ["map_jobs"]

J = TypeVar("J")
R = TypeVar("R")


def _single_threaded(job):
    fn, arg = job
    with threadpool_limits(limits=1, user_api="blas"):
        return fn(arg)


def map_jobs(fn: Callable[[J], R], jobs: Sequence[J], workers: int | None = None) -> list[R]:
    """``[fn(job) for job in jobs]``, shared over ``workers`` processes (default: one per core).

    ``fn`` must be a module-level function. With one worker or one job everything runs in this
    process. Workers are forked, so large read-only inputs are not copied up front.
    """
    workers = min(os.cpu_count() or 1, len(jobs)) if workers is None else min(workers, len(jobs))
    tasks = [(fn, job) for job in jobs]
    if workers <= 1:
        return [_single_threaded(t) for t in tasks]
    with ProcessPoolExecutor(max_workers=workers, mp_context=get_context("fork")) as pool:
        return list(pool.map(_single_threaded, tasks))
