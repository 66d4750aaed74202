"""``emseat bench``: the generated C against the other ways to run the same closed loop.

One scenario — the registry's bench run (:data:`emseat_sym.runs.BENCH_RUN`), no seat
disturbance, ``t_end`` at the fixed step ``dt`` (30 s at 1 ms by default) on the study's
ISO 8608 road — is run by every engine of :data:`~emseat_sym.bench.engines.ENGINES`.

Each engine's time is the wall time of one call from the scenario's NumPy inputs to the
seat-acceleration trace as a NumPy array, median over ``repeat`` calls; the CasADi-based
engines get one untimed warm-up call first. Every engine is checked against ``c``: the
fixed-step ones must agree to :data:`AGREEMENT_TOL`, the adaptive one is reported as it
is. ``c`` is always run, as the reference.

The batch (:mod:`emseat_sym.bench.batch`) runs many occupants over many roads. The lane
runs (:mod:`emseat_sym.bench.lanes_bench`) put the single run, the threaded ``map``
batch and the lane engine side by side on the same scenarios. The whole-process
sections (:mod:`emseat_sym.bench.process_bench`) time ``emseat derive`` cached and
uncached, ``emseat reproduce`` warm and cold, after a study with one change (``whatif``)
and on a fresh cache (``cold``), ``emseat sweep --retune`` over grid points new to the
cache (``retune``), ``emseat codegen`` after a derive (``codegen``), and
``import emseat_sym``. Each section
can be selected (:data:`~emseat_sym.bench.goals.SECTIONS`); the result is judged
against :data:`TARGETS` and :data:`~emseat_sym.bench.goals.GOALS`, and the goals are read
on this machine through its speed (:func:`~emseat_sym.bench.goals.machine_speed`): the
``c`` engine's time on the default scenario, or where that did not run a short probe of
the same run (:func:`probe_c_run`).

A full default bench takes about two minutes on the 2-core development machine, most
of it in the cold and warm studies and the three Python engines (``scipy_rk45`` alone
needs a few seconds per run); ``quick`` cuts it to a fast subset
(:data:`~emseat_sym.bench.goals.QUICK`).
"""

from __future__ import annotations

import math
import resource
import time
from collections.abc import Sequence

import numpy as np

from emseat_sym.backends.closed_loop import closed_loop
from emseat_sym.backends.loop_io import initial_state, param_vector
from emseat_sym.bench.batch import BATCH_CHUNK, check_count, run_batch, thread_count
from emseat_sym.bench.coil_bench import coil_bench
from emseat_sym.bench.engines import ENGINES, REFERENCE_ENGINE, Scenario, parse_engines
from emseat_sym.bench.goals import QUICK, evaluate_goals, machine_speed, parse_sections
from emseat_sym.bench.machine import machine_info
from emseat_sym.bench.mcu_bench import mcu_section
from emseat_sym.bench.sections import lanes_section, process_sections
from emseat_sym.derivation import derive
from emseat_sym.errors import CodegenError, ParameterError
from emseat_sym.limits import check_work, estimate_work, run_cost_text
from emseat_sym.params import Params
from emseat_sym.progress import finite_or_none, say
from emseat_sym.runs import BENCH_RUN
from emseat_sym.study.road import road_from_params
from emseat_sym.study.sweep_bench import sweep_benchmark
from emseat_sym.toolchain.build import build_function

__all__ = ["AGREEMENT_TOL", "TARGETS", "PROBE_REPEAT", "run_bench", "bench_scenario",
           "probe_c_run"]

PROBE_REPEAT = 7
"""Timed calls of :func:`probe_c_run` (the median is used)."""

AGREEMENT_TOL = 1e-9
"""Largest seat-acceleration deviation from ``c`` (m/s²) a fixed-step engine may show."""

TARGETS = {
    "c_median_s": 3e-3,
    "python_control_over_c": 100.0,
    "batch_runs_per_s": 600.0,
}
"""Targets on the 2-core machine: a ``c`` run at or under 3 ms, ``c`` at least 100×
faster than ``python_control``, and a batch of 600 runs/s or more."""


def _time_engine(name: str, scenario: Scenario, repeat: int) -> tuple[list[float], np.ndarray]:
    engine = ENGINES[name]
    call = engine.prepare(scenario)
    if engine.warm_up:
        call()
    times, acc = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        acc = call()
        times.append(time.perf_counter() - t0)
    return times, acc


def _targets(results: dict, batch_result: dict | None) -> dict:
    targets = {}
    if REFERENCE_ENGINE in results:
        c_median = results[REFERENCE_ENGINE]["median_s"]
        targets["c_median_s"] = {"target": TARGETS["c_median_s"], "value": c_median,
                                 "met": c_median <= TARGETS["c_median_s"]}
    if "python_control" in results:
        ratio = results["python_control"]["ratio_to_c"]
        targets["python_control_over_c"] = {"target": TARGETS["python_control_over_c"],
                                            "value": ratio,
                                            "met": ratio >= TARGETS["python_control_over_c"]}
    if batch_result is None:
        return targets
    rate = batch_result["runs_per_s"]
    targets["batch_runs_per_s"] = {"target": TARGETS["batch_runs_per_s"], "value": rate,
                                   "met": rate is not None and rate >= TARGETS["batch_runs_per_s"]}
    return targets


def run_bench(params: Params | None = None, repeat: int | None = 5, batch: int | None = 1000,
              engines: str | Sequence[str] | None = None, progress: bool = False,
              sections: str | Sequence[str] | None = None, quick: bool = False) -> dict:
    """Time every selected section; the ``emseat bench --json`` object.

    Parameters
    ----------
    params : Params, optional
        The scenario's parameters (``t_end``, ``dt``, road, vehicle); the defaults give
        the paper's 30 s at 1 ms on a class-C road at 60 km/h.
    repeat : int or None
        Timed calls per engine and lane setting (>= 1); the median is reported. None:
        5, or 3 with ``quick``.
    batch : int or None
        Runs in the batch (>= 1); None: 1000, or 200 with ``quick``.
    engines : str, sequence of str or None
        Comma-separated subset of :data:`~emseat_sym.bench.engines.ENGINES` (``c`` is
        always run); None for all (``c`` only with ``quick``).
    progress : bool
        Print a line on stderr as each engine starts.
    sections : str, sequence of str or None
        Comma-separated subset of :data:`~emseat_sym.bench.goals.SECTIONS`; None for all.
        ``params`` apply to the in-process sections (engines, batch, lanes, mcu); the
        whole-process ones time the commands with their defaults, as the goals mean.
    quick : bool
        The fast subset of :data:`~emseat_sym.bench.goals.QUICK`.

    Returns
    -------
    dict
        ``{"scenario", "engines": {NAME: {"median_s", "ratio_to_c", "max_dev", ...}},
        "batch": {"runs", "seconds", "runs_per_s", "threads", ...}, "targets",
        "machine", "sections", "quick", "lanes", "derive", "study", "whatif", "cold",
        "retune", "codegen", "import", "goals",
        "run_time"}``; ``max_dev`` is the largest |seat acceleration − c's| in m/s²,
        ``ratio_to_c`` the engine's median over c's; a section that did not run has no
        key. ``run_time`` holds the bench's wall seconds and CPU seconds (its own and
        its children's). Non-finite numbers are None, so the object is valid JSON.

    Raises
    ------
    ParameterError
        On an unknown engine or section, ``repeat`` or ``batch`` below 1, or ``params``
        that is not a :class:`~emseat_sym.params.Params`; a
        :class:`~emseat_sym.limits.WorkLimitError` (before anything is compiled) if the
        runs or the batch exceed the work limits.
    CodegenError
        If no C compiler is available (the bench compares against compiled C).

    Examples
    --------
    >>> r = run_bench(Params().with_overrides({"t_end": 0.05}), repeat=1, batch=2,
    ...               engines="casadi_vm")                         # doctest: +SKIP
    >>> sorted(r["engines"]), r["batch"]["runs"]                   # doctest: +SKIP
    (['c', 'casadi_vm'], 2)
    """
    params = Params() if params is None else params
    if not isinstance(params, Params):
        raise ParameterError(f"params = {type(params).__name__} is not allowed; pass a Params")
    repeat = check_count("repeat", (QUICK["repeat"] if quick else 5) if repeat is None
                         else repeat)
    batch = check_count("batch", (QUICK["batch"] if quick else 1000) if batch is None
                        else batch)
    names = parse_engines(QUICK["engines"] if quick and engines is None else engines)
    chosen = parse_sections(sections)
    n = params.n_steps
    # Before anything is derived or compiled: the single runs hold full traces, the
    # batch keeps summaries (one chunk of roads at a time).
    check_work(estimate_work(n, len(names) * (repeat + 1), held_runs=len(names)),
               what=f"the bench's {run_cost_text(params.sim.t_end, params.sim.dt, len(names))}")
    check_work(estimate_work(n, batch, held_runs=BATCH_CHUNK), what=f"--batch {batch}")
    machine = machine_info()  # first, so that the load average is the machine's, not ours
    clock = _clock()
    out: dict = {"sections": list(chosen), "quick": bool(quick)}
    out.update(process_sections(chosen, quick, progress))
    if "sweep" in chosen:
        n_sweep = 1000 if quick else 10_000
        say(progress, f"  sweep of {n_sweep} runs, local and on 2 Dask workers ...")
        out["sweep"] = sweep_benchmark(n_sweep, progress=progress)
    if "mcu" in chosen:
        say(progress, "  mcu: the controller in float, on the host and in QEMU ...")
        out["mcu"] = mcu_section(params, progress=progress)
    if not {"engines", "batch", "lanes"} & set(chosen):
        return _finish(out, machine, clock, progress)

    say(progress, f"deriving the {BENCH_RUN} law and compiling its closed loop ...")
    scenario = bench_scenario(params)

    results: dict[str, dict] = {}
    reference = None
    for name in names if "engines" in chosen else ():
        say(progress, f"  {name:15s} {repeat} x {params.sim.t_end:g} s ...")
        times, acc = _time_engine(name, scenario, repeat)
        if name == REFERENCE_ENGINE:
            reference = acc
        dev = (float(np.max(np.abs(acc - reference))) if acc.shape == reference.shape
               else math.inf)
        fixed = ENGINES[name].fixed_step
        results[name] = {
            "median_s": float(np.median(times)),
            "min_s": float(np.min(times)),
            "times_s": [float(t) for t in times],
            "max_dev": finite_or_none(dev),
            "fixed_step": fixed,
            "agrees": bool(dev <= AGREEMENT_TOL) if fixed else None,
            "description": ENGINES[name].description,
        }
    for entry in results.values():
        entry["ratio_to_c"] = entry["median_s"] / results[REFERENCE_ENGINE]["median_s"]

    batch_result = None
    if "batch" in chosen:
        say(progress, f"  batch           {batch} runs on {thread_count()} threads ...")
        batch_result = run_batch(params, scenario.cl, scenario.built.array_call(), batch)
    if "lanes" in chosen:
        out["lanes"] = lanes_section(params, scenario.cl, quick, repeat, progress)
    out.update({
        "scenario": {
            "controller": BENCH_RUN,
            "disturbance": "none",
            "t_end_s": params.sim.t_end,
            "dt_s": params.sim.dt,
            "n_steps": n,
            "road_class": params.road.road_class,
            "speed_kmh": params.road.speed_kmh,
            "road_seed": params.road.seed,
            "noise_convention": params.road.noise_convention,
            "repeat": repeat,
            "is_default": params == Params(),
        },
        "targets": _targets(results, batch_result),
    })
    if "engines" in chosen:
        out["engines"] = results
        out["coil"] = coil_bench(params, scenario, repeat)
    if batch_result is not None:
        out["batch"] = batch_result
    return _finish(out, machine, clock, progress)



def bench_scenario(params: Params) -> Scenario:
    """The bench's scenario for ``params``: the bench run's law, its compiled whole run and
    the road, undisturbed.

    Raises
    ------
    CodegenError
        If no C compiler is available.
    """
    law = derive(params).laws[BENCH_RUN]
    cl = closed_loop(law, params.sim.dt)
    run_fn = cl.run(params.n_steps)
    built = build_function(run_fn)
    if built.engine != "c":
        raise CodegenError("emseat bench compares against compiled C, but no C compiler "
                           "was found (set $CC or install cc)")
    road = road_from_params(params)
    p = param_vector(params)
    return Scenario(
        law=law, cl=cl, run_fn=run_fn, built=built, x0=initial_state(),
        # Column-major, as CasADi stores it: handing W to the compiled run is then one
        # contiguous copy instead of a transposing one.
        W=np.asfortranarray(np.vstack([road.zr, np.zeros(params.n_steps)])), p=p,
        pc=p.copy())


def probe_c_run(repeat: int = PROBE_REPEAT) -> float:
    """Seconds of the fastest of ``repeat`` calls of the ``c`` engine on the default
    scenario: the machine's speed when the engines section did not run on it."""
    times, _ = _time_engine(REFERENCE_ENGINE, bench_scenario(Params()), repeat)
    return float(np.min(times))


def _machine_speed(out: dict, progress: bool) -> dict | None:
    """From the engines section if it ran the default scenario; else a probe, if any goal
    is judged at all (the tiny scenarios of the tests judge none). The fastest call is
    used: it is the one least slowed by other work on the machine."""
    c = out.get("engines", {}).get(REFERENCE_ENGINE)
    if c is not None and out.get("scenario", {}).get("is_default"):
        return machine_speed(c["min_s"], "engines")
    if all(g["met"] is None for g in evaluate_goals(out).values()):
        return None
    say(progress, "  machine speed: the compiled 30 s run ...")
    return machine_speed(probe_c_run(), "probe")


def _clock() -> tuple[float, float, float]:
    child = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.perf_counter(), time.process_time(), child.ru_utime + child.ru_stime


def _finish(out: dict, machine: dict, clock: tuple[float, float, float],
            progress: bool = False) -> dict:
    speed = _machine_speed(out, progress)
    if speed is not None:
        out["machine_speed"] = speed
    wall, cpu, child = (now - then for now, then in zip(_clock(), clock))
    machine["loadavg_after"] = machine_info()["loadavg_1_5_15min"]
    out["machine"] = machine
    out["run_time"] = {"wall_s": wall, "cpu_s": cpu, "children_cpu_s": child}
    out["goals"] = evaluate_goals(out)
    return out
