"""The shared worker pool: reused across calls, one BLAS thread per worker, replaced when broken."""

from __future__ import annotations

import os
from concurrent.futures.process import BrokenProcessPool

import pytest

from brakefe import parallel


def _pid_and_blas(_job):
    from threadpoolctl import threadpool_info

    return os.getpid(), max((i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"), default=1)


def _die(job):
    if job == 0:
        os._exit(1)
    return job


def test_pool_is_reused_and_workers_run_one_blas_thread():
    first = parallel.map_jobs(_pid_and_blas, list(range(8)), workers=2)
    pool = parallel.executor(2)
    second = parallel.map_jobs(_pid_and_blas, list(range(8)), workers=2)
    # the same pool and its processes (which of them takes which job is the scheduler's affair)
    assert parallel.executor(2) is pool
    pids = {p for p, _ in first + second}
    assert pids <= set(pool._processes) and os.getpid() not in pids
    assert {n for _, n in first + second} == {1}
    assert parallel.map_jobs(_pid_and_blas, [0], workers=2)[0][0] == os.getpid()  # one job: here


def test_a_pool_broken_by_a_dead_worker_is_replaced():
    with pytest.raises(BrokenProcessPool):  # the retry meets the same fatal job
        parallel.map_jobs(_die, [0, 1, 2, 3], workers=2)
    assert parallel.map_jobs(_die, [1, 2, 3], workers=2) == [1, 2, 3]  # a fresh pool


def test_in_process_blocks_of_several_threads_end_in_any_order():
    """Tasks of one Dask worker run in_process() in threads of their own; whatever order their
    blocks end in, the process is back to using its pool after the last."""
    import threading

    from brakefe import parallel

    a_in, b_in, a_out = threading.Event(), threading.Event(), threading.Event()
    inside = []

    def first():
        with parallel.in_process():
            a_in.set()
            b_in.wait(10)
        a_out.set()

    def second():
        a_in.wait(10)
        with parallel.in_process():
            b_in.set()
            a_out.wait(10)
            inside.append(parallel.in_process_only())  # the other block has ended, this one not

    threads = [threading.Thread(target=first), threading.Thread(target=second)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(20)
    assert inside == [True] and not parallel.in_process_only()
