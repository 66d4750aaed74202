"""Throughput of sweeps: local worker processes and a local Dask cluster side by side.

:func:`sweep_benchmark` times one scenario (every law, clean and disturbed) in this
process, then the same sweep of at least ``n_runs`` runs on the local worker pool and
on a Dask LocalCluster (started by :func:`~emseat_sym.study.sweep_dask.dask_client`, so with
its :data:`~emseat_sym.study.sweep_dask.LOCAL_CLUSTER_CONFIG`), and reports

* ``local_efficiency`` = local runs/s × single-run time ÷ cores (1.0 is every core
  running single runs back to back, nothing lost to scheduling or start-up; the single
  run is the compiled whole-run simulator with the NumPy measures over its trace, so a
  sweep with the measures in the loop on the lane engine,
  :mod:`emseat_sym.study.sweep_lanes`, goes above 1);
* ``local_runs_per_s`` and ``local_runs_per_s_idle_cores`` (the same from CPU time,
  runs ÷ CPU seconds × cores); ``measured_in`` says where the sweep's measures were
  computed (``loop`` or ``traces``);
  ``local_efficiency_cpu`` is the same from CPU time (single-run CPU seconds × runs ÷
  the CPU seconds of every process of the local sweep);
* ``dask_vs_local`` = Dask runs/s ÷ local runs/s;
* ``dask_vs_local_cpu``, the same from CPU time: the CPU seconds of every process of
  the local sweep ÷ those of the Dask sweep (what idle cores would give two CPU-bound
  sweeps); ``dask_scheduler_share`` is the part of the Dask sweep's CPU spent in this
  process (client, scheduler and nannies of the LocalCluster);
* ``max_abs_diff``, the largest difference between the two sweeps' numbers (0 expected).

What is counted is the same for both: the sweep's wall time from the call to its
result, with its workers' start (both use the same engine: the lane runs with the
measures in the loop, or where those do not apply the compiled whole-run simulator of
:func:`~emseat_sym.study.simulate.build_simulator`). The compiled loops are derived and
compiled before the timing where the cache does not hold them yet (``build_seconds``,
the cost of a first sweep after a change to the code or the design), and dropped from
memory: where the local workers are forked, the sweep loads them once in this process
(counted) and the workers start with them; where they are spawned, and on Dask, each
worker imports the package and loads the compiled loops with its first chunk. The LocalCluster's start-up (scheduler,
nannies, workers importing ``distributed``) is reported apart (``dask_startup_s``), as a
cluster at an address would be running already. CPU time is ``getrusage`` of the local
pool's reaped children and of each Dask worker (asked before and after the sweep), plus
this process's own. On a machine that other work shares, the wall ratios move with its
load (``loadavg`` before and after); the CPU ones much less.
"""

from __future__ import annotations

import math
import os
import resource
import time

import numpy as np

from emseat_sym.limits import usable_cores, worker_context
from emseat_sym.params import Params
from emseat_sym.study.sweep_dask import dask_client
from emseat_sym.study.sweep_grid import sweep_plan
from emseat_sym.study.sweep_lanes import lane_engines, lanes_apply
from emseat_sym.study.sweep_results import measure_names

__all__ = ["sweep_benchmark"]


def _loadavg() -> list[float] | None:
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except OSError:
        return None


def _cpu_seconds(who: int = resource.RUSAGE_SELF) -> float:
    r = resource.getrusage(who)
    return r.ru_utime + r.ru_stime


def _worker_cpu_seconds(client) -> float:
    """The summed CPU seconds of the Dask workers so far."""
    return float(sum(client.run(_cpu_seconds).values()))


def sweep_benchmark(n_runs: int = 10_000, params: Params | None = None,
                    dask_workers: int = 2, workers: int | None = None, repeat: int = 5,
                    progress: bool = False, chunk: int | None = None) -> dict:
    """Measure sweep throughput; see the module notes for the numbers returned.

    Parameters
    ----------
    n_runs : int
        Smallest number of simulated runs per sweep (grid over m_s × 10 seeds).
    params : Params, optional
    dask_workers : int
        Workers of the LocalCluster (0 skips the Dask sweep).
    workers : int, optional
        Local worker processes (default: the usable cores).
    repeat : int
        Repetitions of the single-scenario timing (the median is used).
    """
    import xarray as xr

    from emseat_sym.study.sweep import ChunkTask, evaluate_chunk, forget_simulators, sweep
    params = Params() if params is None else params
    cores = usable_cores() if workers is None else int(workers)
    seeds = 10
    probe = sweep_plan(params, {}, seeds=1)
    per_scenario = probe.n_runs
    count = max(2, math.ceil(n_runs / per_scenario / seeds))
    grid = {"m_s": f"60:100:{count}"}
    plan = sweep_plan(params, grid, seeds=seeds)
    # the single-run yardstick: one scenario's runs one at a time, measured on traces
    task = ChunkTask(0, (plan.scenario(0),), plan.nominal, plan.laws, plan.simulated_laws,
                     plan.cases, False, measures="traces")
    evaluate_chunk(task)                     # build the simulator outside the timing
    times, cpu_times = [], []
    for _ in range(max(1, int(repeat))):
        t0, c0 = time.perf_counter(), time.process_time()
        evaluate_chunk(task)
        times.append(time.perf_counter() - t0)
        cpu_times.append(time.process_time() - c0)
    single = float(np.median(times)) / per_scenario
    # The sweep's own compiled loops (the lane runs with the measures in the loop) are
    # built here once, outside the timing, as the single run's simulator was: a first
    # sweep after a change to the code or the design derives and compiles them (reported
    # as build_seconds); the timed sweeps load them, as every later sweep does.
    t0 = time.perf_counter()
    if lanes_apply("loop", (), "c", plan.actuator):
        lane_engines(plan.nominal, plan.simulated_laws, build=plan.build)
    build_s = time.perf_counter() - t0
    forget_simulators()                      # the sweep loads its own, counted
    start = worker_context().get_start_method()
    load0 = _loadavg()
    c0, p0 = _cpu_seconds(resource.RUSAGE_CHILDREN), _cpu_seconds()
    t0 = time.perf_counter()
    local_stats: dict = {}
    local = sweep(params, grid, seeds=seeds, workers=cores, progress=progress,
                  plots=False, chunk=chunk, stats=local_stats)
    local_s = time.perf_counter() - t0
    local_workers_cpu = _cpu_seconds(resource.RUSAGE_CHILDREN) - c0
    local_cpu = local_workers_cpu + _cpu_seconds() - p0
    out = {
        "runs": plan.n_runs, "runs_per_scenario": per_scenario, "cores": cores,
        "build_seconds": build_s,
        "local_start_method": start,
        "single_run_s": single,
        "single_run_cpu_s": float(np.median(cpu_times)) / per_scenario,
        "local_seconds": local_s, "local_cpu_s": local_cpu,
        "local_worker_cpu_per_run_s": local_workers_cpu / plan.n_runs,
        "local_efficiency_cpu": plan.n_runs * float(np.median(cpu_times)) / per_scenario
        / local_cpu,
        "local_runs_per_s": plan.n_runs / local_s,
        "local_runs_per_s_idle_cores": plan.n_runs / local_cpu * cores,
        "measured_in": str(local.attrs.get("measures", "traces")),
        "local_efficiency": plan.n_runs / local_s * single / cores,
        # Inside the chunks: seconds per run as the workers saw it (above single_run_s
        # when the cores were shared) and the workers' busy fraction of the wall time.
        "local_run_s_in_chunks": local_stats["chunk_seconds"] / plan.n_runs,
        "local_busy": local_stats["chunk_seconds"] / (local_s * cores),
        "measures": list(measure_names()), "loadavg_before": load0,
    }
    if dask_workers:
        t0 = time.perf_counter()
        client, _ = dask_client(f"local:{int(dask_workers)}")
        out["dask_startup_s"] = time.perf_counter() - t0
        try:
            w0, p0 = _worker_cpu_seconds(client), _cpu_seconds()
            t0 = time.perf_counter()
            dask_stats: dict = {}
            remote = sweep(params, grid, seeds=seeds, dask=client, progress=progress,
                           plots=False, chunk=chunk, stats=dask_stats)
            dask_s = time.perf_counter() - t0
            dask_workers_cpu = _worker_cpu_seconds(client) - w0
            here_cpu = _cpu_seconds() - p0
        finally:
            cluster = client.cluster
            client.close()
            cluster.close()
        diff = max(float(np.nanmax(np.abs(local[v].values - remote[v].values), initial=0.0))
                   for v in measure_names())
        xr.testing.assert_identical(local.drop_attrs(), remote.drop_attrs())
        out.update({"dask_workers": int(dask_workers), "dask_seconds": dask_s,
                    "dask_runs_per_s": plan.n_runs / dask_s,
                    "dask_vs_local": local_s / dask_s, "max_abs_diff": diff,
                    "dask_cpu_s": dask_workers_cpu + here_cpu,
                    "dask_worker_cpu_per_run_s": dask_workers_cpu / plan.n_runs,
                    "dask_scheduler_share": here_cpu / (dask_workers_cpu + here_cpu),
                    "dask_vs_local_cpu": local_cpu / (dask_workers_cpu + here_cpu),
                    "dask_run_s_in_chunks": dask_stats["chunk_seconds"] / plan.n_runs,
                    "dask_busy": dask_stats["chunk_seconds"] / (dask_s * dask_workers)})
    out["loadavg_after"] = _loadavg()
    return out
