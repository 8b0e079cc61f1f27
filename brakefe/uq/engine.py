"""The samples of a study as tasks of Dask distributed: an in-process ``LocalCluster`` by default,
or an existing cluster (``dask scheduler`` / ``dask worker``, dask-jobqueue, Kubernetes).

Each task evaluates one :class:`~brakefe.uq.sample.Sample` (:func:`~brakefe.uq.sample.evaluate`),
keyed by the content hash of its inputs (``brakefe-sample-<hash>``: the same sample is never
computed twice in one cluster), with its BLAS threads pinned, and is retried on another worker
when its worker dies (``RETRIES``). Results come back as they finish, and the caller writes each
one atomically at once, so an interrupted study loses only the samples under way; Ctrl-C cancels
every task still queued.

Workers need no configuration of ours: a task starts no process of its own (meshing and the
sweeps' jobs run inside the task, :func:`brakefe.parallel.in_process`), so default, daemonic
workers under their nanny serve, and Dask cancels and restarts tasks itself. Each local worker
runs one task at a time
(``threads_per_worker=1``, one BLAS thread: :mod:`brakefe.uq.study`) with its memory limit,
beyond which Dask restarts it and retries the task, and declares that memory as its resource
``memory``; each task asks for the memory its meshes need
(:func:`~brakefe.uq.sample.memory_estimate`), so a worker never runs more at once than it holds.
Workers of another cluster that declare ``--resources memory=BYTES`` are scheduled the same way;
where they declare none, tasks ask for nothing.
"""

from __future__ import annotations

import contextlib
import logging
import os
from typing import Callable, Iterator, Sequence

from brakefe.params import CaseError
from brakefe.uq.sample import Sample, evaluate, memory_estimate

__all__ = ["RETRIES", "cluster_client", "run_tasks"]

_log = logging.getLogger(__name__)

#: Times a task is retried when its worker dies (e.g. out of memory).
RETRIES = 2


@contextlib.contextmanager
def cluster_client(workers: int | None = None, scheduler: str | None = None,
                   memory: str | int = "auto") -> Iterator["object"]:
    """A ``dask.distributed.Client``: of the cluster at ``scheduler`` (``tcp://HOST:PORT``), else
    of a new ``LocalCluster`` of ``workers`` processes (default: one per core) with one thread
    each and ``memory`` per worker (``"auto"``: the machine's memory shared; bytes, or a string
    such as ``"8GB"``); closed (the local cluster stopped) on exit."""
    from dask.distributed import Client, LocalCluster

    if scheduler is not None:
        client = Client(scheduler, timeout="30s")
        try:
            yield client
        finally:
            client.close()
        return
    from dask.utils import parse_bytes
    from distributed.system import MEMORY_LIMIT

    n = workers or os.cpu_count() or 1
    limit = MEMORY_LIMIT // n if memory == "auto" else parse_bytes(memory) if isinstance(memory, str) else int(memory)
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                           memory_limit=limit, resources={"memory": float(limit)},
                           silence_logs=logging.WARNING)
    client = Client(cluster)
    try:
        yield client
    finally:
        client.close()
        cluster.close()


def _case_memory(sample: Sample) -> float:
    """The memory a case's sample asks for (:func:`~brakefe.uq.sample.memory_estimate`)."""
    try:
        case = sample.case()
    except CaseError:  # an invalid sample is recorded at once, with next to no memory
        return 0.0
    return memory_estimate(case)


def run_tasks(client, samples: Sequence, on_result: Callable[[dict], None], task: Callable = evaluate,
              memory: Callable | None = _case_memory) -> None:
    """Evaluate ``samples`` on ``client``'s cluster by ``task`` (default: a case's sample,
    :func:`~brakefe.uq.sample.evaluate`; any function of a sample with ``key`` and ``record``
    returning its record), calling ``on_result(record)`` for each as it finishes (in the order
    they finish); ``memory(sample)`` [bytes] is what each asks of workers that declare theirs
    (None: nothing asked). A task that fails even after its retries (its worker died each time)
    gives a record with status ``failed``. When ``on_result`` raises (the study stops early) or on
    KeyboardInterrupt, every task not yet finished is cancelled and the exception raised."""
    from dask.distributed import as_completed

    held = [w.get("resources", {}).get("memory") for w in client.scheduler_info()["workers"].values()]
    largest = min(held) if held and all(held) else None  # every worker declares its memory

    def asks(s) -> dict | None:
        return None if largest is None or memory is None else {"memory": min(memory(s), largest)}

    futures = {client.submit(task, s, key=f"brakefe-sample-{s.key}", pure=False,
                             retries=RETRIES, resources=asks(s)): s for s in samples}
    try:
        for future in as_completed(futures):
            s = futures[future]
            if future.status == "finished":
                on_result(future.result())
            else:
                exc = future.exception()
                on_result(s.record(f"failed: {type(exc).__name__}: {exc} (after {RETRIES} retries)"))
    except BaseException:
        client.cancel(list(futures))
        raise
