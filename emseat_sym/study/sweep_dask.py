"""Sweep chunks as tasks on a Dask cluster.

:func:`dask_client` connects to a scheduler address or starts a LocalCluster here
(``local:N``: N one-thread worker processes); :func:`drive_dask` keeps two chunks per
worker in flight. Each task is the same :func:`~emseat_sym.study.sweep.evaluate_chunk`
a local worker process runs, with the same simulator (built once per worker process
from the compile cache), so the numbers do not depend on where a chunk ran.

Distributed's defaults cost a CPU-bound sweep on a small machine about 40 % of its
throughput; a cluster started here turns them off (:data:`LOCAL_CLUSTER_CONFIG`):

* the nannies give their workers ``MALLOC_TRIM_THRESHOLD_=65536``; glibc then no longer
  raises its mmap threshold, so every array of 128 kB or more (a 30 000-step trace is
  240 kB) is mapped and faulted in afresh: about 3 400 instead of 300 page faults and
  7-11 ms more system time per run;
* diagnostics for a dashboard such a cluster does not have (a stack sampler every 10 ms
  in each worker, an event-loop tick every 20 ms in scheduler, nannies and workers,
  system and memory monitors) take about 7 % of a core in this process and 4 % in each
  idle worker; turned down, 1 % and 0.5 %.

Measured on two cores (2 080 runs on 2 workers): with the defaults the workers spent
46 ms of CPU per run and this process (client, scheduler, nannies) 11 % of the sweep's
CPU; with these settings 28 ms per run, as in a local worker process, and 3 %.

A cluster at an address keeps its own settings; start its workers with the same
settings (``distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_: null`` above
all) for the same throughput.
"""

from __future__ import annotations

import itertools
from typing import Any, Callable

from emseat_sym.errors import ParameterError
from emseat_sym.limits import raise_pending

__all__ = ["LOCAL_CLUSTER_CONFIG", "dask_client", "drive_dask"]

LOCAL_CLUSTER_CONFIG = {
    # No trim threshold: glibc keeps adapting its mmap threshold (see the notes above).
    "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
    # Dashboard diagnostics: the stack sampler, the event-loop tick, the monitors.
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "5s",
    "distributed.worker.memory.monitor-interval": "1s",
}
"""Dask settings of a ``local:N`` cluster; a cluster at an address keeps its own."""


def dask_client(dask: Any, timeout: float = 10.0):
    """A Dask client and whether it owns its cluster, from ``local:N``, an address or
    an existing ``distributed.Client``.

    Raises
    ------
    ParameterError
        On a malformed spec or a scheduler that does not answer within ``timeout`` s.
    """
    try:
        import distributed
    except ImportError:
        raise ParameterError("--dask needs the 'distributed' package; pip install "
                             "'dask[distributed]'") from None
    if isinstance(dask, distributed.Client):
        return dask, False
    spec = str(dask).strip()
    if spec.startswith("local:"):
        try:
            n = int(spec[6:])
        except ValueError:
            n = 0
        if not 1 <= n <= 256:
            raise ParameterError(f"--dask {spec!r}: local:N needs N workers, 1 .. 256")
        import logging

        from dask import config
        with config.set(LOCAL_CLUSTER_CONFIG):
            cluster = distributed.LocalCluster(n_workers=n, threads_per_worker=1,
                                               processes=True, dashboard_address=None,
                                               silence_logs=logging.ERROR)
        return distributed.Client(cluster), True
    if not spec or " " in spec:
        raise ParameterError(f"--dask {spec!r} is neither local:N nor a scheduler address")
    try:
        _probe(spec, float(timeout))
        client = distributed.Client(spec, timeout=f"{float(timeout)}s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise ParameterError(f"Dask scheduler {spec!r} is unreachable within "
                             f"{float(timeout):g} s ({type(exc).__name__})") from None
    try:
        client.wait_for_workers(1, timeout=float(timeout))
    except (OSError, TimeoutError) as exc:
        client.close()
        raise ParameterError(f"Dask scheduler {spec!r} has no workers: none joined within "
                             f"{float(timeout):g} s (start some, or use --dask "
                             f"local:N)") from exc
    return client, True


def _probe(address: str, timeout: float) -> None:
    """Ask the scheduler at ``address`` who it is, all within ``timeout`` seconds.

    distributed bounds the TCP connection by its timeout but not the handshake that
    follows: a peer that accepts and never answers would keep a client waiting for
    ever. The question runs on an event loop of its own, in a thread of its own, so that
    it works where the caller already runs one (a notebook).

    Raises
    ------
    TimeoutError, OSError
        No answer within ``timeout``, or no connection.
    """
    import asyncio
    import threading

    from distributed.core import rpc

    async def identity():
        async with rpc(address, timeout=timeout) as scheduler:
            return await scheduler.identity()

    failure: list = []

    def ask() -> None:
        try:
            asyncio.run(asyncio.wait_for(identity(), timeout))
        except BaseException as exc:  # noqa: BLE001 - handed to the caller's thread
            failure.append(exc)

    thread = threading.Thread(target=ask, name="emseat-dask-probe", daemon=True)
    thread.start()
    thread.join()
    if failure:
        exc = failure[0]
        raise exc if isinstance(exc, (OSError, TimeoutError, ValueError)) else \
            OSError(f"{type(exc).__name__}: {exc}")


def drive_dask(tasks: list, client, done: Callable, evaluate: Callable) -> None:
    """Run ``evaluate(task)`` for each task on ``client``'s workers, at most two tasks per
    worker in flight (memory bounded by the chunk), calling ``done(task, result)`` in
    this process as each finishes; on an error or interrupt the rest is cancelled."""
    from distributed import as_completed

    n_workers = max(1, len(client.scheduler_info().get("workers", {})))
    queue = iter(tasks)
    pending: dict = {}          # future key -> (future, task)
    stream = as_completed()

    def submit(task) -> None:
        fut = client.submit(evaluate, task, pure=False)
        pending[fut.key] = (fut, task)
        stream.add(fut)

    for task in itertools.islice(queue, 2 * n_workers):   # bounded: two per worker
        submit(task)
    try:
        for fut in stream:
            _, task = pending.pop(fut.key)
            done(task, fut.result())
            fut.release()
            raise_pending()     # an interruption a library call swallowed ends it here
            nxt = next(queue, None)
            if nxt is not None:
                submit(nxt)
    except BaseException:
        client.cancel([f for f, _ in pending.values()])
        raise
