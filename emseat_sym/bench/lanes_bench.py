"""Stage 8 — bench of the lane runs: single run, threaded map and lanes side by side.

The measuring functions :func:`emseat_sym.bench.runner` (``emseat bench``) calls for the
lane engine, and the step's operation count and latency floor:

:func:`step_operations`  what one step costs: CasADi's instruction counts by operation,
                         and the divisions, square roots and products in its C.
:func:`latency_floor`    the longest chain of dependent operations from the state at t_k
                         to the state at t_{k+1}, weighted with typical latencies, as a
                         time per run at the processor's nominal clock.
:func:`time_single`      one compiled single run (``ClosedLoop.run``), as ``emseat bench``'s
                         ``c`` engine does it.
:func:`time_threaded_map` the batch as ``emseat bench`` runs it today: the summary
                         function of :mod:`emseat_sym.bench.runner` mapped over the runs
                         with threads.
:func:`time_lanes`       the same runs through a :class:`~emseat_sym.backends.lanes.LaneEngine`.
:func:`lanes_bench`      all of them in one call, with ratios; :func:`lanes_bench_text`.

Every timing is the median of ``repeat`` calls, with the minimum and the maximum, in wall
time, and the CPU time the process spent: on a shared machine wall time includes waiting
for a core, CPU time does not, so ``runs_per_cpu_s × threads`` is what the idle cores
would give. All batches run the same scenarios: the bench's run of the registry, no seat disturbance,
occupants drawn from :data:`~emseat_sym.bench.batch.BATCH_M_S_RANGE`, the controller
knowing the mass, the study's road with seeds ``seed … seed + roads − 1`` in turn.
"""

from __future__ import annotations

import os
import re
import tempfile
import time
from collections import Counter
from collections.abc import Sequence

import casadi
import numpy as np

from emseat_sym.backends.closed_loop import ClosedLoop, closed_loop
from emseat_sym.backends.lanes import DEFAULT_WIDTH, LaneEngine
from emseat_sym.backends.loop_io import PARAM_NAMES, initial_state, param_vector
from emseat_sym.bench.batch import BATCH_M_S_RANGE, summary_function
from emseat_sym.derivation import derive
from emseat_sym.limits import usable_cores
from emseat_sym.params import Params
from emseat_sym.progress import say
from emseat_sym.runs import BENCH_RUN
from emseat_sym.study.road import road_from_params
from emseat_sym.toolchain.arraycall import ArrayCall
from emseat_sym.toolchain.build import build_function
from emseat_sym.toolchain.generate import generate_c

__all__ = ["LATENCY_CYCLES", "step_operations", "latency_floor", "scenarios",
           "time_single", "time_threaded_map", "time_lanes", "lanes_bench",
           "lanes_bench_text"]

LATENCY_CYCLES = {"OP_ADD": 4, "OP_SUB": 4, "OP_MUL": 4, "OP_TWICE": 4, "OP_SQ": 4,
                  "OP_NEG": 1, "OP_DIV": 14, "OP_SQRT": 18, "OP_FABS": 1, "OP_FMIN": 4,
                  "OP_FMAX": 4, "OP_LT": 3, "OP_LE": 3, "OP_IF_ELSE_ZERO": 2,
                  "OP_SIGN": 4}
"""Typical latencies of double-precision operations on current x86-64 cores, cycles
(add/mul 4, divide 13–15, square root 15–20, compare and select a few)."""

_OP_NAMES = {getattr(casadi, n): n for n in dir(casadi) if n.startswith("OP_")}


def step_operations(cl: ClosedLoop) -> dict:
    """Operation count of one step of ``cl`` (one lane).

    Returns
    -------
    dict
        ``n_instructions`` (CasADi's, inputs/outputs/constants included),
        ``arithmetic`` (the rest), ``by_operation`` {CasADi name: count}, and
        ``c_divisions``, ``c_sqrt``, ``c_multiplications`` counted in CasADi's C of the
        step (squares count as multiplications there).
    """
    fn = cl.step
    ops = Counter(_OP_NAMES.get(fn.instruction_id(k), str(fn.instruction_id(k)))
                  for k in range(fn.n_instructions()))
    bookkeeping = {"OP_INPUT", "OP_OUTPUT", "OP_CONST"}
    with tempfile.TemporaryDirectory() as tmp:
        text = generate_c(fn, f"{cl.name}_step_count", tmp).c_path.read_text()
    body = text[text.index("static int casadi_f0"):]
    return {
        "n_instructions": fn.n_instructions(),
        "arithmetic": sum(v for k, v in ops.items() if k not in bookkeeping),
        "by_operation": dict(ops.most_common()),
        "c_divisions": len(re.findall(r"\ba\d+/a\d+|\)/", body)),
        "c_sqrt": body.count("sqrt("),
        "c_multiplications": len(re.findall(r"\*a\d+\)", body)) + body.count("casadi_sq("),
    }


def _clock_hz() -> float | None:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("cpu MHz"):
                    return float(line.split(":", 1)[1]) * 1e6
    except (OSError, ValueError):
        pass
    return None


def latency_floor(cl: ClosedLoop, n_steps: int, latencies=None) -> dict:
    """The step's loop-carried dependency chain and the run time it bounds.

    Walks the step's instructions; a value depending on the state input carries the
    longest latency sum of the operations leading to it from the state. Values that
    depend only on the road and the parameters are left out (a processor can compute
    them ahead). ``floor_s`` is chain × ``n_steps`` / clock, the shortest a run can take
    on one core that runs one chain at a time.
    """
    lat = dict(LATENCY_CYCLES if latencies is None else latencies)
    fn = cl.step
    depth: dict[int, float] = {}  # work slot -> (cycles, ops) for state-derived values
    ops_on: dict[int, int] = {}
    chain, chain_ops = 0.0, 0
    for k in range(fn.n_instructions()):
        op = fn.instruction_id(k)
        name = _OP_NAMES.get(op, str(op))
        args, out = fn.instruction_input(k), fn.instruction_output(k)
        if op == casadi.OP_INPUT:
            if args[0] == 0:
                depth[out[0]], ops_on[out[0]] = 0.0, 0
            else:
                depth.pop(out[0], None)
            continue
        if op == casadi.OP_OUTPUT:
            if out[0] == 0 and args[0] in depth and depth[args[0]] > chain:
                chain, chain_ops = depth[args[0]], ops_on[args[0]]
            continue
        live = [a for a in args if a in depth]
        if op == casadi.OP_CONST or not live:
            depth.pop(out[0], None)
            continue
        src = max(live, key=lambda a: depth[a])
        depth[out[0]] = depth[src] + lat.get(name, 4)
        ops_on[out[0]] = ops_on[src] + 1
    hz = _clock_hz()
    return {"chain_cycles": chain, "chain_operations": chain_ops, "clock_hz": hz,
            "floor_s": chain * n_steps / hz if hz else None, "latencies": lat}


def scenarios(params: Params, runs: int, roads: int = 8):
    """``(p[runs×12], zr[runs×N])`` of the bench's batch (see the module)."""
    rng = np.random.default_rng(params.road.seed)
    p = np.tile(param_vector(params), (runs, 1))
    p[:, PARAM_NAMES.index("m_s")] = rng.uniform(*BATCH_M_S_RANGE, runs)
    distinct = [road_from_params(params.with_overrides({"seed": params.road.seed + j})).zr
                for j in range(min(roads, runs))]
    zr = np.array([distinct[r % len(distinct)] for r in range(runs)])
    return p, zr


def _timed(fn, repeat: int) -> dict:
    fn()  # warm-up: page faults of the buffers, thread start-up
    wall, cpu = [], []
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return {"median_s": float(np.median(wall)), "min_s": float(np.min(wall)),
            "max_s": float(np.max(wall)), "cpu_median_s": float(np.median(cpu))}


def _rates(t: dict, runs: int, threads: int) -> dict:
    t = dict(t)
    t["runs"], t["threads"] = runs, threads
    t["runs_per_s"] = runs / t["median_s"]
    t["runs_per_s_best"] = runs / t["min_s"]
    # What the cores would give if they were ours alone: runs per CPU second × threads.
    t["runs_per_s_idle_cores"] = runs / t["cpu_median_s"] * threads if t["cpu_median_s"] else None
    return t


def time_single(cl: ClosedLoop, params: Params, repeat: int = 7) -> dict:
    """One compiled single run with its full trace (``emseat bench``'s ``c``)."""
    n = params.n_steps
    call = build_function(cl.run(n)).array_call()
    p, zr = scenarios(params, 1)
    W = np.asfortranarray(np.vstack([zr[0], np.zeros(n)]))
    t = _timed(lambda: call(initial_state(), W, p[0], p[0], copy=False), repeat)
    return _rates(t, 1, 1)


def time_threaded_map(cl: ClosedLoop, params: Params, runs: int = 256, repeat: int = 5,
                      threads: int | None = None) -> dict:
    """Today's batch: ``summary_function`` mapped over ``runs`` with threads (compute only)."""
    threads = _threads() if threads is None else int(threads)
    n = params.n_steps
    built = build_function(summary_function(cl, n))
    call = ArrayCall(built.function.map(runs, "thread", threads))
    p, zr = scenarios(params, runs)
    call.inputs[0][...] = zr.reshape(1, -1)
    call.inputs[1][...] = p.T
    t = _rates(_timed(call.evaluate, repeat), runs, threads)
    t["acc_rms"] = np.array(call.outputs[0][0], dtype=float)  # lanes_bench checks and drops it
    return t


def time_lanes(cl: ClosedLoop, params: Params, width: int = DEFAULT_WIDTH, runs: int = 256,
               repeat: int = 5, threads: int | None = None, engine: str = "lane_c",
               flags: Sequence[str] | None = None) -> dict:
    """The same runs through a :class:`LaneEngine`: compute only and with input copies."""
    threads = _threads() if threads is None else int(threads)
    n = params.n_steps
    t0 = time.perf_counter()
    eng = LaneEngine(cl, n, width=width, threads=threads, engine=engine, flags=flags,
                     blocks_per_call=-(-runs // width))
    build_s = time.perf_counter() - t0
    p, zr = scenarios(params, runs)
    acc_rms = eng.run(p, zr)["acc_rms"]  # also fills the buffers of the one call
    compute = _rates(_timed(lambda: _evaluate_only(eng, runs), repeat), runs, threads)
    whole = _timed(lambda: eng.run(p, zr), max(1, repeat // 2))
    compute.update({"width": width, "engine": engine, "build_s": build_s,
                    "with_inputs_runs_per_s": runs / whole["median_s"],
                    "so": eng.built.so_path.name if eng.built.so_path else None,
                    "acc_rms": acc_rms})
    return compute


def _evaluate_only(eng: LaneEngine, runs: int) -> None:
    eng.compiled_call(-(-runs // eng.width)).evaluate()


def _threads() -> int:
    return usable_cores()


def lanes_bench(params: Params | None = None, widths: Sequence[int] = (1, 2, 4, 8),
                runs: int = 256, repeat: int = 5, engines: Sequence[str] = ("lane_c",),
                progress: bool = False, cl: ClosedLoop | None = None) -> dict:
    """Single run, threaded map and lanes (each width and engine) in one call.

    Returns
    -------
    dict
        ``{"single", "threaded_map", "lanes": [...], "ratios", "default",
        "operations", "latency_floor", "loadavg_before", "loadavg_after"}``; ``ratios``
        compare runs/s (wall medians and CPU-time based) of each lane setting with the
        threaded map, and the single run's time with the latency floor. Each lane entry
        has ``max_dev_acc_rms``, the largest |acc_rms − the threaded map's| over the same
        scenarios (m/s²); ``default`` is the lane_c entry at
        :data:`~emseat_sym.backends.lanes.DEFAULT_WIDTH` with its ratio to the map (None
        if that width did not run). ``cl`` skips the derivation when given.
    """
    params = Params() if params is None else params
    load0 = _load()
    if cl is None:
        say(progress, f"deriving and compiling the {BENCH_RUN} closed loop ...")
        cl = closed_loop(derive(params).laws[BENCH_RUN], params.sim.dt)
    n = params.n_steps
    say(progress, "  single run ...")
    single = time_single(cl, params, repeat=max(repeat, 7))
    say(progress, f"  threaded map, {runs} runs ...")
    tmap = time_threaded_map(cl, params, runs, repeat)
    lanes = []
    for engine in engines:
        for w in widths:
            say(progress, f"  lanes {engine} W={w}, {runs} runs ...")
            lanes.append(time_lanes(cl, params, w, runs, repeat, engine=engine))
    floor = latency_floor(cl, n)
    reference = tmap.pop("acc_rms")
    for e in lanes:
        e["max_dev_acc_rms"] = float(np.max(np.abs(e.pop("acc_rms") - reference)))
    ratios = {f"{e['engine']}_W{e['width']}": {
        "over_threaded_map": e["runs_per_s"] / tmap["runs_per_s"],
        "over_threaded_map_cpu": (e["runs_per_s_idle_cores"] / tmap["runs_per_s_idle_cores"]),
    } for e in lanes}
    ratios["single_over_floor"] = (single["min_s"] / floor["floor_s"]
                                   if floor["floor_s"] else None)
    default = next(({"width": e["width"], "runs_per_s": e["runs_per_s"],
                     "runs_per_s_idle_cores": e["runs_per_s_idle_cores"],
                     **ratios[f"lane_c_W{e['width']}"]}
                    for e in lanes if e["engine"] == "lane_c" and e["width"] == DEFAULT_WIDTH),
                   None)
    return {"run": BENCH_RUN, "n_steps": n, "single": single, "threaded_map": tmap, "lanes": lanes,
            "ratios": ratios, "default": default, "operations": step_operations(cl),
            "latency_floor": floor,
            "loadavg_before": load0, "loadavg_after": _load()}


def _load():
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except (AttributeError, OSError):
        return None


def lanes_bench_text(r: dict) -> str:
    """:func:`lanes_bench`'s result as a table."""
    s, t, f, o = r["single"], r["threaded_map"], r["latency_floor"], r["operations"]
    lines = [f"lanes bench: {r.get('run', '')} {r['n_steps']} steps per run; load "
             f"{r['loadavg_before']} -> {r['loadavg_after']}",
             f"step: {o['arithmetic']} arithmetic operations ({o['c_divisions']} divisions, "
             f"{o['c_sqrt']} sqrt, {o['c_multiplications']} products in the C); chain "
             f"{f['chain_operations']} ops = {f['chain_cycles']:.0f} cycles"
             + (f" -> floor {f['floor_s'] * 1e3:.2f} ms/run at {f['clock_hz'] / 1e9:.2f} GHz"
                if f["floor_s"] else ""),
             f"single run: median {s['median_s'] * 1e3:.2f} ms (min {s['min_s'] * 1e3:.2f}, "
             f"max {s['max_s'] * 1e3:.2f}; cpu {s['cpu_median_s'] * 1e3:.2f})",
             "", f"{'method':18s} {'runs/s':>8s} {'best':>8s} {'idle-cores':>10s} "
                 f"{'x map':>6s} {'x map cpu':>9s}",
             f"{'threaded map':18s} {t['runs_per_s']:8.0f} {t['runs_per_s_best']:8.0f} "
             f"{t['runs_per_s_idle_cores']:10.0f} {1:6.2f} {1:9.2f}"]
    for e in r["lanes"]:
        key = f"{e['engine']}_W{e['width']}"
        q = r["ratios"][key]
        lines.append(f"{key:18s} {e['runs_per_s']:8.0f} {e['runs_per_s_best']:8.0f} "
                     f"{e['runs_per_s_idle_cores']:10.0f} {q['over_threaded_map']:6.2f} "
                     f"{q['over_threaded_map_cpu']:9.2f}")
    return "\n".join(lines)
