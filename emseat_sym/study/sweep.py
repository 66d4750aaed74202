"""Parameter sweeps: every controller over a grid of plants, roads and seeds.

A sweep runs each law of :data:`emseat_sym.runs.RUNS` (clean and disturbed, as the study
does) on every grid point × road seed and keeps the measures of each run. A grid axis
changes the plant — the compiled closed loop takes the plant's parameter vector ``p``
and the controller's ``pc`` as inputs — so the controllers stay designed for the nominal
parameters (a robustness study) unless ``retune`` designs them for each point, in which
case a cell equals the single study of that point. Control parameters (ζ, ωn, ...) only
enter the design, so an axis over one needs ``retune``; each distinct design is derived
(cached on disk) and compiled (cached by content) once per worker process.

Scenarios are cut into chunks; a chunk is evaluated in one worker, which builds its
simulator once and returns the measures only (and the traces only if asked). Chunks run
in this process, in a pool of local worker processes, or as tasks on a Dask cluster
(``dask="local:N"`` starts one here, or a scheduler address; see
:mod:`emseat_sym.study.sweep_dask` for the settings a CPU-bound sweep needs there); the
numbers do not depend on where a chunk ran.

Examples
--------
>>> ds = sweep(grid={"m_s": "70,90"}, seeds=1, laws=[REFERENCE_RUN],
...            progress=False, workers=1)                      # doctest: +SKIP
>>> ds["acc_wk_rms"].dims                                      # doctest: +SKIP
('m_s', 'seed', 'law', 'case')
"""

from __future__ import annotations

import contextlib
import math
import os
import time
from dataclasses import dataclass
from functools import lru_cache
from typing import Any, Callable

import numpy as np

from emseat_sym.backends.loop_io import MAPACCUM_BASE
from emseat_sym.backends.loop_io import param_vector
from emseat_sym.errors import ContactError, ParameterError
from emseat_sym.derivation import derivation_key
from emseat_sym.limits import (WAKE_SECONDS, raise_pending, result_of, usable_cores,
                               worker_context, worker_init)
from emseat_sym.evaluation.filters import compiled_loops
from emseat_sym.evaluation.iso2631 import check_measurable
from emseat_sym.evaluation.metrics import measure_run
from emseat_sym.params import Params
from emseat_sym.paramspec import require_positive, shown
from emseat_sym.progress import one_line_warning, progress_bar, say
from emseat_sym.runs import CASES, REFERENCE_RUN, get_run
from emseat_sym.study.road import road_from_params
from emseat_sym.study.disturbance import disturbance_signal
from emseat_sym.study.simulate import build_simulator
from emseat_sym.study.sweep_dask import dask_client, drive_dask
from emseat_sym.study.sweep_grid import SweepPlan, sweep_plan
from emseat_sym.study.sweep_lanes import (MEASURE_MODES, evaluate_chunk_lanes, forget_engines,
                                          lane_engines, lanes_apply, prepare_lane_calls)
from emseat_sym.study.outdir import staged_output
from emseat_sym.study.results import new_run_id
from emseat_sym.study.sweep_results import (PartStore, build_dataset, load_dataset_libraries,
                                            measure_names, provenance, sweep_key,
                                            write_sweep_files)
from emseat_sym.system.actuator import PLANT_OUTPUTS
from emseat_sym.system.actuators import get_actuator
from emseat_sym.toolchain.compiler import DEFAULT_CFLAGS

__all__ = [
    "DEFAULT_CHUNK",
    "TRACE_SIGNALS",
    "default_chunk",
    "ChunkTask",
    "evaluate_chunk",
    "forget_simulators",
    "sweep",
]

DEFAULT_CHUNK = 8
"""Most scenarios per chunk by default (a scenario is one grid point and seed: laws ×
cases runs); see :func:`default_chunk`."""

_MIN_CHUNKS = 16


def default_chunk(n_scenarios: int) -> int:
    """Scenarios per chunk when none is asked for: :data:`DEFAULT_CHUNK`, fewer for a
    small sweep so that it still has 16 chunks (the progress bar moves at each one).

    It depends on the sweep alone, not on the workers, so that ``resume`` finds the
    chunks of a run on another number of workers.

    Examples
    --------
    >>> default_chunk(2), default_chunk(40), default_chunk(10_000)
    (1, 2, 8)
    """
    return max(1, min(DEFAULT_CHUNK, n_scenarios // _MIN_CHUNKS))

TRACE_SIGNALS = ("z_s", "z_c", "acc", "i_upper", "i_lower")
"""Signals kept per run with ``traces=True``."""

MAX_DASK_TIMEOUT = 86_400.0
"""Longest wait for a Dask scheduler, s (a day)."""
_SIMULATORS: dict = {}          # per process: design key -> Simulator
_SIMULATOR_LIMIT = 8


@dataclass(frozen=True)
class ChunkTask:
    """One chunk of scenarios, self-contained so that it can be shipped to a worker.

    Attributes
    ----------
    index : int
    scenarios : tuple of (Params, int)
        Plant parameters of the grid point and road seed, per scenario.
    nominal : Params
        The design point without ``retune``.
    laws : tuple of str
        The laws kept; ``simulated`` adds the reference run first.
    simulated : tuple of str
    cases : tuple of str
    retune : bool
    traces : tuple of str
        Signals to return in full (empty: measures only).
    engine : str
    actuator : str or Actuator
        What drives the seat (:data:`~emseat_sym.system.actuators.ACTUATORS`); an
        actuator object travels with the task, so a worker needs no registration.
    measures : str
        ``loop`` (accumulated in the compiled loop on the lane engine where the chunk
        allows, :mod:`emseat_sym.study.sweep_lanes`) or ``traces`` (NumPy over traces).
    build : str
        How the single-run loops are compiled (:attr:`SweepPlan.build`): ``sweep`` for
        the fastest run, ``study`` as a study compiles them.
    """

    index: int
    scenarios: tuple
    nominal: Params
    laws: tuple
    simulated: tuple
    cases: tuple
    retune: bool
    traces: tuple = ()
    engine: str = "c"
    actuator: Any = "ideal"
    measures: str = "loop"
    build: str = "sweep"


def forget_simulators() -> None:
    """Drop the simulators and lane engines this process keeps for sweeps (the next
    sweep builds them)."""
    _SIMULATORS.clear()
    forget_engines()


def _simulator(design: Params, laws: tuple, engine: str, actuator: Any = "ideal",
               build: str = "sweep"):
    """This process's simulator for the design of ``design`` on ``actuator`` (built once,
    then reused), its loops compiled for the fastest run (``build="sweep"``) or as a
    study compiles them (``"study"``, :attr:`SweepPlan.build`)."""
    act = get_actuator(actuator)
    key = (derivation_key(design), design.sim.dt, design.n_steps, tuple(laws), engine,
           act.name, type(act).__qualname__, build)
    sim = _SIMULATORS.get(key)
    if sim is None:
        while len(_SIMULATORS) >= _SIMULATOR_LIMIT:
            _SIMULATORS.pop(next(iter(_SIMULATORS)))
        fastest = {} if build == "study" else dict(base=MAPACCUM_BASE, flags=DEFAULT_CFLAGS)
        sim = build_simulator(design, runs=laws, engine=engine, actuator=act, **fastest)
        _SIMULATORS[key] = sim
    return sim


_REDUCTION = measure_names().index("acc_reduction_pct")


@lru_cache(maxsize=None)
def _plant_rows(output_names: tuple) -> dict:
    """Row of each of :data:`PLANT_OUTPUTS` in a closed loop's outputs ``output_names``."""
    return {name: output_names.index(name) for name in PLANT_OUTPUTS}


def _scenario(task: ChunkTask, point: Params, seed: int, values: np.ndarray,
              contact_t: np.ndarray, traces: dict) -> None:
    """Run every law and case of one scenario into ``values[law, case, measure]``."""
    sim = _simulator(point if task.retune else task.nominal, task.simulated, task.engine,
                     task.actuator, task.build)
    act = sim.actuator
    rows = _plant_rows(act.output_names)
    # each run on the actuator's loaded parameters (its armature on the seat)
    p = param_vector(act.loaded(point))
    pc = p if task.retune else param_vector(act.loaded(task.nominal))
    pt = point.with_overrides({"seed": int(seed)})
    road = road_from_params(pt)
    n, dt = pt.n_steps, pt.sim.dt
    t = np.arange(n) * dt
    ratio = float(pt.control.ratio)
    kept = {law: j for j, law in enumerate(task.laws)}
    loaded = act.loaded(pt)
    inputs = act.run_inputs(loaded)     # the actuator's run-time values (e.g. R)
    for c, case in enumerate(task.cases):
        d = disturbance_signal(pt, road.t) if CASES[case].disturbed else np.zeros(n)
        W = np.vstack([road.zr, d])
        ref: float | None = None
        ref_lost = False
        for law in task.simulated:
            x0 = sim.initial_state(law, pt)
            _, Y = sim.runs[law](x0, W, p, pc, *inputs)
            Y = np.array(Y)
            j = kept.get(law)
            if j is not None:
                for sig in task.traces:
                    traces[sig][j, c] = Y[rows[sig]]
            try:
                act.check_contact(t, Y, pt, run=law, case=case)
            except ContactError as exc:
                if law == REFERENCE_RUN:
                    ref_lost = True
                if j is not None:
                    contact_t[j, c] = exc.t
                continue
            zs, zc = Y[rows["z_s"]], Y[rows["z_c"]]
            m = measure_run(Y[rows["acc"]], zs, ratio * zc, Y[rows["i_upper"]],
                            Y[rows["i_lower"]], dt, pt.magnet.V_bat,
                            acc_rms_reference=ref)
            if law == REFERENCE_RUN:
                ref = m.acc_rms
            if j is not None:
                own = act.measures(Y, loaded, get_run(law))
                row = [*m.to_dict().values(), float(np.max(np.abs(zs - zc))),
                       *(own.get(name, math.nan) for name in act.measure_names)]
                if ref_lost:
                    row[_REDUCTION] = math.nan       # no reference, no reduction
                values[j, c] = row


def evaluate_chunk(task: ChunkTask) -> dict:
    """The measures (and traces, if asked) of one chunk: the work of one task.

    Returns
    -------
    dict of str to numpy.ndarray
        ``values`` (scenario, law, case, measure), ``contact_t`` (scenario, law, case;
        NaN without contact), ``trace_<signal>`` (scenario, law, case, step) if asked,
        ``seconds`` (wall time of the chunk) and ``measures`` (``loop`` where the lane
        engine computed them in the loop, :mod:`emseat_sym.study.sweep_lanes`, else
        ``traces``).
    """
    if lanes_apply(task.measures, task.traces, task.engine, task.actuator):
        return evaluate_chunk_lanes(task)
    t0 = time.perf_counter()
    n_s, n_l, n_c = len(task.scenarios), len(task.laws), len(task.cases)
    values = np.full((n_s, n_l, n_c, len(measure_names(task.actuator))), np.nan)
    contact_t = np.full((n_s, n_l, n_c), np.nan)
    n_steps = task.nominal.n_steps
    traces = {sig: np.full((n_s, n_l, n_c, n_steps), np.nan) for sig in task.traces}
    for k, (point, seed) in enumerate(task.scenarios):
        _scenario(task, point, seed, values[k], contact_t[k],
                  {sig: arr[k] for sig, arr in traces.items()})
    engines = {_simulator(point if task.retune else task.nominal, task.simulated,
                          task.engine, task.actuator, task.build).engine
               for point, _ in task.scenarios}
    out = {"values": values, "contact_t": contact_t,
           "seconds": np.array(time.perf_counter() - t0),
           "engine": np.array("c" if engines <= {"c"} else "casadi_vm"),
           "measures": np.array("traces")}
    out.update({f"trace_{sig}": arr for sig, arr in traces.items()})
    return out


def evaluate_chunk_in_worker(task: ChunkTask) -> dict:
    """:func:`evaluate_chunk` in a Dask worker, whose warnings read as the command's
    (``emseat: warning: ...``, one line) rather than as Python's default."""
    import warnings
    warnings.showwarning = one_line_warning
    return evaluate_chunk(task)


# --------------------------------------------------------------------------- executors
def _local_pool(workers: int, plan: SweepPlan, engine: str, n_tasks: int,
                progress: bool = False, inloop: bool = False, chunk: int | None = None):
    """The worker processes of a local sweep, started now (None: run in this process).

    Where workers are forked (:func:`~emseat_sym.limits.worker_context`), this process
    first builds the design's simulator (or its lane engines, with the calls the chunks
    of ``chunk`` scenarios make) and loads the measures' compiled filter loops
    (:func:`~emseat_sym.evaluation.filters.compiled_loops`), and the workers start with
    them and with every module loaded instead of importing the package and loading the
    compiled loops each.
    They are started before any other thread (the progress bar's) exists.
    """
    workers = min(workers, n_tasks)
    if workers <= 1:
        return None
    from concurrent.futures import ProcessPoolExecutor
    forked = worker_context().get_start_method() == "fork"
    if forked:   # the measures' compiled filter loops, loaded once for every worker
        compiled_loops()
    if forked and (inloop or not plan.retune):   # (retuned lanes: one form per law)
        say(progress, f"{_label(progress)}: {_BUILDING}")
        if inloop:
            engines = lane_engines(plan.nominal, plan.simulated_laws, plan.retune, plan.build)
            chunk = chunk or default_chunk(plan.n_scenarios)
            for scenarios in {chunk, plan.n_scenarios % chunk} - {0}:
                prepare_lane_calls(engines, scenarios * len(plan.cases))
        else:
            _simulator(plan.nominal, plan.simulated_laws, engine, plan.actuator,
                       plan.build)
    else:
        say(progress, f"{_label(progress)}: {_WORKERS_BUILD}")
    context = worker_context()  # asked again: a build that left a thread running means spawn
    pool = ProcessPoolExecutor(workers, mp_context=context, initializer=worker_init,
                               initargs=(os.getpid(),))
    if context.get_start_method() == "fork":
        try:
            result_of(pool.submit(int))  # a forking pool starts every worker at its first task
        except BaseException:
            pool.shutdown(wait=False, cancel_futures=True)
            raise
    return pool


def _label(progress) -> str:
    """The progress lines' label: the one ``progress`` gives, default ``sweep``."""
    return progress if isinstance(progress, str) else "sweep"


_BUILDING = "deriving and compiling the closed loops (kept for the next run) ..."
_WORKERS_BUILD = ("each worker derives and compiles the closed loops before its "
                  "first chunk (kept for the next run) ...")


def _drive_local(tasks: list, pool, workers: int, done: Callable) -> None:
    if pool is None or len(tasks) <= 1:
        for task in tasks:
            done(task, evaluate_chunk(task))
        return
    from concurrent.futures import FIRST_COMPLETED, wait
    try:
        pending, queue = {}, iter(tasks)
        for task in queue:        # at most two chunks per worker in flight
            pending[pool.submit(evaluate_chunk, task)] = task
            if len(pending) >= 2 * workers:
                break
        load_dataset_libraries()  # while the workers run, not after the last chunk
        while pending:
            raise_pending()
            finished, _ = wait(pending, timeout=WAKE_SECONDS, return_when=FIRST_COMPLETED)
            for fut in finished:
                done(pending.pop(fut), fut.result())
                nxt = next(queue, None)
                if nxt is not None:
                    pending[pool.submit(evaluate_chunk, nxt)] = nxt
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        raise


# --------------------------------------------------------------------------- the sweep
def _check_count(name: str, value, default: int, hi: int) -> int:
    if value is None:
        return default
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) \
            or not 1 <= int(value) <= hi:
        raise ParameterError(f"{name} = {shown(value)} is not allowed; a whole number "
                             f"1 .. {hi}")
    return int(value)


def _trace_signals(traces) -> tuple[str, ...]:
    if not traces:
        return ()
    if traces is True:
        return TRACE_SIGNALS
    if isinstance(traces, str) and traces.strip() == "all":
        return TRACE_SIGNALS
    if isinstance(traces, str):
        names = tuple(s.strip() for s in traces.split(","))
    elif isinstance(traces, (list, tuple)):
        names = tuple(traces)
    else:
        raise ParameterError(f"traces = {shown(traces)} is not allowed; True, 'all' or "
                             f"signals of {', '.join(TRACE_SIGNALS)}")
    for s in names:
        if s not in TRACE_SIGNALS:
            raise ParameterError(f"trace signal {shown(s)} is not allowed; choose all or "
                                 f"from {', '.join(TRACE_SIGNALS)}")
    if len(set(names)) != len(names):
        raise ParameterError(f"traces = {shown(traces)} names a signal twice")
    return names


def sweep(params: Params | None = None, grid=None, seeds: Any = 1, laws=None, cases=None,
          retune: bool = False, workers: int | None = None, dask: Any = None,
          chunk: int | None = None, traces: Any = False, out=None, resume: bool = False,
          progress: bool = True, plots: bool = True, engine: str = "c",
          allow_implausible: bool = False, dask_timeout: float = 10.0,
          stats: dict | None = None, plant: Any = "ideal", measures: str = "loop"):
    """Run every law and case over a grid of parameters and road seeds.

    Parameters
    ----------
    params : Params, optional
        Nominal parameters (the controllers' design point unless ``retune``).
    grid : mapping of axis to spec or values, or sequence of ``name=spec`` strings
        See :mod:`emseat_sym.study.sweep_grid`; empty for the nominal point only.
    seeds : int or sequence of int
        ``N`` means road seeds 0 .. N-1.
    laws, cases : sequence of str, optional
        Registry names (default: all). The reference run is always simulated, since
        reductions are measured against it, but kept only if asked.
    retune : bool
        Design the controllers for each grid point (``pc`` = the point's parameters).
    workers : int, optional
        Local worker processes (default: the usable cores; 1 runs in this process).
    dask : str or distributed.Client, optional
        ``local:N`` (a LocalCluster of N one-thread processes started here) or a
        scheduler address; chunks then run as Dask tasks instead of locally.
    chunk : int, optional
        Scenarios per task (default :func:`default_chunk`).
    traces : bool or sequence of str
        Keep full traces of :data:`TRACE_SIGNALS` (or the ones named) per run.
    out : path, optional
        Folder for ``sweep.nc``, ``sweep.csv``, ``sweep.mat`` and the figures, replaced
        as one unit when the sweep completes (:mod:`emseat_sym.study.outdir`); finished chunks are
        kept in ``out/.sweep-parts/`` until then.
    resume : bool
        Reuse the chunks a previous, interrupted run of the same sweep kept in ``out``.
    progress : bool or str
        A progress bar with ETA on stderr; a string is its label (default ``sweep``).
    plots : bool
        Save the figures of :mod:`emseat_sym.reporting.sweep_plots` beside the files.
    engine : {"c", "casadi_vm"}
    allow_implausible : bool
        Accept grid points outside the plausible parameter ranges.
    dask_timeout : float
        Seconds to wait for a scheduler before giving up, in (0, 86400].
    stats : dict, optional
        Filled with ``chunks_run`` and ``chunk_seconds`` (the summed wall time of the
        chunks evaluated now, as the workers measured it).
    plant : str or Actuator
        What drives the seat (:data:`~emseat_sym.system.actuators.ACTUATORS`; default the
        ideal current sources, ``coil`` for the R–L coils on the supply); ``laws`` are
        the runs it drives (:func:`~emseat_sym.study.sweep_grid.sweep_runs`).
    measures : {"loop", "traces"}
        ``loop``: accumulated inside the compiled loop on the lane engine
        (:mod:`emseat_sym.study.sweep_lanes`) wherever that can run (no ``traces``, the
        ``c`` engine, the ideal current sources), else over the traces; ``traces``:
        always with NumPy over each run's traces, as the study measures.

    Returns
    -------
    xarray.Dataset
        One variable per measure (``units`` attribute), dimensions: the grid axes,
        ``seed``, ``law``, ``case``; provenance in ``attrs``.

    Raises
    ------
    ParameterError
        On bad input (before anything runs or is written).
    """
    workers = _check_count("workers", workers, usable_cores(), 1024)
    signals = _trace_signals(traces)
    if engine not in ("c", "casadi_vm"):
        raise ParameterError(f"engine = {engine!r} is not allowed; choose one of c, casadi_vm")
    if measures not in MEASURE_MODES:
        raise ParameterError(f"measures = {shown(measures)} is not allowed; choose one of "
                             f"{', '.join(MEASURE_MODES)}")
    dask_timeout = require_positive("--dask-timeout", dask_timeout, " s", hi=MAX_DASK_TIMEOUT)
    # The work and memory (traces included) are checked from the counts, before a grid
    # point is built.
    plan = sweep_plan(params, grid, seeds, laws, cases, retune, allow_implausible,
                      traces=signals, workers=workers if dask is None else 1,
                      actuator=plant)
    check_measurable(plan.nominal)
    chunk = _check_count("chunk", chunk, default_chunk(plan.n_scenarios), 10 ** 6)
    if resume and out is None:
        raise ParameterError("--resume needs --out: the kept chunks live in that folder")
    with contextlib.ExitStack() as stack:
        # Checked and its staging folder made before any work (a bad --out is the user's
        # mistake); the files are swapped in as one set when the sweep is complete.
        staged = (stack.enter_context(staged_output(out, new_run_id(plan.seeds[0])))
                  if out is not None else None)
        client, owned = dask_client(dask, dask_timeout) if dask is not None else (None, False)
        try:
            return _execute(plan, workers, client, chunk, signals, staged, resume,
                            progress, plots, engine, {} if stats is None else stats,
                            measures)
        finally:
            if owned:
                cluster = client.cluster
                client.close()
                if cluster is not None:
                    cluster.close()


def _execute(plan: SweepPlan, workers, client, chunk, signals, staged, resume, progress,
             plots, engine, stats: dict, measures: str = "loop"):
    inloop = lanes_apply(measures, signals, engine, plan.actuator)
    pool = (_local_pool(workers, plan, engine, math.ceil(plan.n_scenarios / chunk), progress,
                        inloop, chunk) if client is None else None)
    try:
        return _collect(plan, pool, workers, client, chunk, signals, staged, resume,
                        progress, plots, engine, stats, measures)
    finally:
        if pool is not None:
            pool.shutdown(wait=True, cancel_futures=True)


def _collect(plan: SweepPlan, pool, workers, client, chunk, signals, staged, resume,
             progress, plots, engine, stats: dict, measures: str = "loop"):
    n_s, n_l, n_c = plan.n_scenarios, len(plan.laws), len(plan.cases)
    n_steps = plan.nominal.n_steps
    values = np.full((n_s, n_l, n_c, len(measure_names(plan.actuator))), np.nan)
    contact_t = np.full((n_s, n_l, n_c), np.nan)
    traces = {sig: np.full((n_s, n_l, n_c, n_steps), np.nan) for sig in signals}
    engines: set = set()
    modes: set = set()
    per_scenario = len(plan.simulated_laws) * n_c
    store = (PartStore(staged.out, sweep_key(plan, chunk, signals, f"{engine}/{measures}"))
             if staged is not None else None)
    if pool is None:        # a pool says so itself (its parent may build for its workers)
        say(progress, f"{_label(progress)}: "
                      f"{_BUILDING if client is None else _WORKERS_BUILD}")
    bar = progress_bar(plan.n_runs, "run", _label(progress), bool(progress))

    def misfit(index: int, result: dict) -> str | None:
        """Why a kept chunk's arrays are not those of chunk ``index`` (None if they are)."""
        k = min(index * chunk + chunk, n_s) - index * chunk
        want = {"values": (k,) + values.shape[1:], "contact_t": (k,) + contact_t.shape[1:],
                **{f"trace_{sig}": (k, n_l, n_c, n_steps) for sig in signals}}
        for name, shape in want.items():
            if name not in result:
                return f"no {name} array"
            if result[name].shape != shape:
                return f"{name} has shape {result[name].shape}, not {shape}"
        return None

    def place(index: int, result: dict) -> None:
        k0 = index * chunk
        k1 = min(k0 + chunk, n_s)
        values[k0:k1] = result["values"]
        contact_t[k0:k1] = result["contact_t"]
        for sig in signals:
            traces[sig][k0:k1] = result[f"trace_{sig}"]
        engines.add(str(result.get("engine", engine)))
        modes.add(str(result.get("measures", "traces")))
        bar.update((k1 - k0) * per_scenario)

    stats.update(chunks_run=0, chunk_seconds=0.0)

    def done(task: ChunkTask, result: dict) -> None:
        stats["chunks_run"] += 1
        stats["chunk_seconds"] += float(result["seconds"])
        if store is not None:
            store.save(task.index, result)
        place(task.index, result)

    n_chunks = math.ceil(n_s / chunk)
    finished = set()
    if store is not None and resume:
        for index in sorted(i for i in store.done() if i < n_chunks):
            result = store.load(index, check=lambda arrays, i=index: misfit(i, arrays))
            if result is not None:
                place(index, result)
                finished.add(index)
    tasks = []
    for index in range(n_chunks):
        if index in finished:
            continue
        ks = range(index * chunk, min((index + 1) * chunk, n_s))
        tasks.append(ChunkTask(index=index, scenarios=tuple(plan.scenario(k) for k in ks),
                               nominal=plan.nominal, laws=plan.laws,
                               simulated=plan.simulated_laws, cases=plan.cases,
                               retune=plan.retune, traces=signals, engine=engine,
                               actuator=plan.actuator, measures=measures,
                               build=plan.build))
    try:
        if client is not None:
            drive_dask(tasks, client, done, evaluate_chunk_in_worker)
        else:
            _drive_local(tasks, pool, workers, done)
    finally:
        bar.close()
    used = "c" if engines <= {"c"} else "casadi_vm"
    attrs = provenance(plan, used)
    attrs["measures"] = "+".join(sorted(modes)) or measures
    ds = build_dataset(plan, values, contact_t, attrs, traces, plan.nominal.sim.dt)
    if staged is not None:
        write_sweep_files(ds, staged.stage, plan.nominal, plan.actuator,
                          plan.points if plan.retune else None)
        if plots:
            from emseat_sym.reporting.sweep_plots import save_sweep_figures
            save_sweep_figures(ds, staged.stage)
        staged.commit()
        store.clear()
    return ds
