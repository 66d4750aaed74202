"""Sweep chunks on the lane engine (a small sweep on final runs), with the measures
accumulated inside the compiled loop.

A sweep that keeps no traces needs only each run's measures, and those are sums,
extremes and a filter over the samples (:mod:`emseat_sym.backends.measure_layer`). Here
each law's closed loop is built with the seat's measures layer — the ISO 2631-1 Wk
weighting of :func:`~emseat_sym.evaluation.wk_filter.weighting_sos` at 1/dt, MTVV over
1 s — and compiled once per process as a lane run
(:class:`~emseat_sym.backends.lanes.LaneEngine`, ``final``), which advances four runs per
instruction and returns each run's final state (a small sweep: each law's final run, see
below). The measures of a cell are then a few
divisions and roots of that state (:meth:`~emseat_sym.backends.measure_layer.MeasureLayer.finish`):
nothing of length N leaves the compiled code but the road and the disturbance going in.

Every lane computes the single compiled run's operations in the same order, so a cell
equals the same loop run alone (:meth:`~emseat_sym.backends.closed_loop.ClosedLoop.run`)
exactly. Against the NumPy measures over the traces
(:func:`~emseat_sym.evaluation.metrics.measure_run`) the sums agree to rounding (about
1e-13 relative) and MTVV is never above and at most a few tenths of a percent below
(0.23 % over a 10,080-run sweep; it is looked at on 10 ms block boundaries, see the
layer's notes).

A sweep that designs the controllers at every grid point (``retune``) runs each law's
form instead: the law the derivation's structure holds, with its gains as inputs of the
loop and each point's values of them in the run's controller vector
(:func:`lane_engines` with ``forms``). The gains of the H2 law alone are 377 numbers
that change with m_s; a loop holding them is 50 kB of C and some 10 s of the compiler
per point, the form's is compiled once for the whole grid. It is the loop a study runs
(:func:`~emseat_sym.study.simulate.build_simulator`); its arithmetic rounds the products
of gains that the law with the values put in folds exactly, so a cell agrees with the
lanes of a sweep at one design, which hold the values, to rounding (about 1e-12
relative), not bit for bit.

A sweep of fewer than 500 runs of a law (:attr:`~emseat_sym.study.sweep_grid.SweepPlan.build`
``study``) runs the same measured loops one scenario after another instead
(:class:`~emseat_sym.backends.run_engine.RunEngine`): each law's step folded into a run
that hands on its state only costs the compiler a tenth of the lane run, and gives the
same cells to the last bit.

:func:`lanes_apply` says which chunks run so: the ideal current sources, the
compiled engine and no traces; the others run as before
(:func:`~emseat_sym.study.sweep.evaluate_chunk`).
"""

from __future__ import annotations

import math
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from emseat_sym.backends.loop_io import param_vector
from emseat_sym.derivation import derivation_key, derive
from emseat_sym.errors import ParameterError
from emseat_sym.limits import result_of, usable_cores
from emseat_sym.evaluation.metrics import reduction_pct
from emseat_sym.evaluation.wk_filter import weighting_sos
from emseat_sym.runs import CASES, REFERENCE_RUN, get_run
from emseat_sym.study.disturbance import disturbance_signal
from emseat_sym.study.road import road_from_params
from emseat_sym.study.sweep_results import measure_names
from emseat_sym.system.actuators import get_actuator
from emseat_sym.toolchain.compiler import find_compiler

__all__ = ["MEASURE_MODES", "lanes_apply", "lane_engines", "prepare_lane_calls",
           "forget_engines", "evaluate_chunk_lanes", "cell_measures"]

MEASURE_MODES = ("loop", "traces")
"""Where a sweep computes its measures: ``loop`` inside the compiled loop on the lane
engine where a chunk allows it, ``traces`` with NumPy over each run's traces."""

_ENGINES: dict = {}   # per process: (design or form key, dt, N, flags, law) -> (engine, layer)
_ENGINE_LIMIT = 64
_ROADS: dict = {}                # per process: road_profile's arguments -> RoadProfile
_ROAD_LIMIT = 64


def lanes_apply(measures: str, traces, engine: str, actuator) -> bool:
    """Whether a chunk runs here: measures in the loop asked for, no ``traces``, the
    compiled ``engine`` with a compiler found, and the ideal current sources."""
    if measures != "loop" or traces or engine != "c":
        return False
    act = get_actuator(actuator)
    return act.name == "ideal" and find_compiler() is not None


def forget_engines() -> None:
    """Drop the lane engines (and the roads) this process keeps for sweeps."""
    _ENGINES.clear()
    _ROADS.clear()


def prepare_lane_calls(engines: dict, runs: int) -> None:
    """Build each engine's compiled call for a chunk of ``runs`` runs per law (a
    ``Function.map`` over its lane-blocks, some 30 ms of CasADi's work per law), so that
    workers forked afterwards start with them instead of each building its own."""
    for engine, *_ in engines.values():
        if not hasattr(engine, "compiled_call"):  # a RunEngine: one call, made when built
            continue
        blocks = -(-int(runs) // engine.width)
        while blocks > 0:
            engine.compiled_call(min(blocks, engine.blocks_per_call))
            blocks -= engine.blocks_per_call


def _road(pt):
    """:func:`~emseat_sym.study.road.road_from_params` of ``pt``, kept per process by what
    it reads: a grid over the plant runs the same road seeds at every point."""
    r = pt.road
    key = (pt.n_steps, pt.sim.dt, r.road_class, pt.speed, r.n0, r.n00,
           r.noise_convention, r.seed)
    road = _ROADS.get(key)
    if road is None:
        while len(_ROADS) >= _ROAD_LIMIT:
            _ROADS.pop(next(iter(_ROADS)))
        road = _ROADS[key] = road_from_params(pt)
    return road


def lane_engines(design, laws, forms: bool = False, build: str = "sweep", *,
                 threads: int = 1) -> dict:
    """This process's compiled runs with the measures layer (lane runs, or final runs for
    a small sweep) for the controllers designed at ``design``, law → (engine, layer,
    gains), built once, then reused.

    ``build`` is the sweep's (:attr:`~emseat_sym.study.sweep_grid.SweepPlan.build`):
    ``sweep`` compiles each loop's lane run, ``study`` (a sweep of a few runs per law)
    its final run, to run one scenario after another
    (:class:`~emseat_sym.backends.run_engine.RunEngine`, a tenth of the compiler's time);
    both give the same numbers to the last bit.

    Without ``forms`` each law's loop holds the design's values (``gains`` is empty).
    With ``forms`` a law put together from the derivation's structure runs the loop of
    its form (:meth:`~emseat_sym.derivation.Derivation.law_form`), its gains inputs of
    the loop: one engine serves every design of that structure, and ``gains`` holds the
    values of ``design``, to follow the plant parameters in each run's ``pc``. A sweep
    that designs the controllers at every point (``retune``) so compiles each law once;
    its cells agree with the lanes holding the values to rounding (about 1e-12)."""
    from emseat_sym.backends.lane_codegen import LANE_CFLAGS
    from emseat_sym.backends.lanes import LaneEngine
    from emseat_sym.backends.measure_layer import seat_measure_layer
    from emseat_sym.backends.run_engine import RunEngine
    from emseat_sym.study.simulate import SIMULATOR_BASE, SIMULATOR_CFLAGS
    if build not in ("sweep", "study"):
        raise ParameterError(f"build = {build!r} is not allowed; choose sweep or study")
    if not isinstance(forms, bool):
        raise ParameterError(f"forms = {forms!r} is not allowed; allowed True or False")
    flags = LANE_CFLAGS if build == "sweep" else ("final run", SIMULATOR_BASE,
                                                  *SIMULATOR_CFLAGS)
    dt, n = design.sim.dt, design.n_steps
    key = derivation_key(design)
    # each law's form (None: its loop holds the design's values); cached, it is read
    # without SymPy
    d = derive(design) if forms else None
    form_of = {law: None if d is None else d.law_form(law) for law in laws}

    def engine_key(law):
        f = form_of[law]
        return (key, dt, n, flags, law) if f is None else ("form", f.key, dt, n, flags, law)

    missing = [law for law in laws if engine_key(law) not in _ENGINES]
    if missing:
        layer = seat_measure_layer(weighting_sos(1.0 / dt, "Wk"), dt)
        derived: list = []
        deriving = threading.Lock()

        def loop(law):
            """The measured loop of ``law``, built only if no object is found."""
            def make():
                from emseat_sym.backends.closed_loop import closed_loop  # SymPy
                with deriving:
                    if not derived:
                        derived.append(derive(design) if d is None else d)
                if form_of[law] is not None:
                    law_f, gains = derived[0].form_law(law)
                    return closed_loop(law_f, dt, measures=layer, gains=gains)
                return closed_loop(derived[0].laws[law], dt, measures=layer)
            return make

        def engine(law):
            # what determines the object: the derivation (its key covers the package's
            # source) or the law's form (the structure's key covers it), the law, the
            # step and the layer
            f = form_of[law]
            parts = {"derivation": key} if f is None else {"law_form": f.key}
            parts.update({"law": law, "dt": dt, "measures": {
                "sos": [list(r) for r in layer.sos], "window": layer.window,
                "blocks": layer.blocks}})
            if build == "study":
                return RunEngine(loop(law), n, parts=parts, base=SIMULATOR_BASE,
                                 flags=SIMULATOR_CFLAGS)
            return LaneEngine(loop(law), n, threads=threads, final=True, parts=parts,
                              flags=flags)

        while len(_ENGINES) + len(missing) > _ENGINE_LIMIT and _ENGINES:
            _ENGINES.pop(next(iter(_ENGINES)))
        # A law whose object the cache lacks is built and compiled (a first sweep after
        # a change to the code or the design): the compilers run side by side on the
        # usable cores, each while the next law's C is written; a found object loads.
        with ThreadPoolExecutor(max_workers=min(usable_cores(), len(missing)),
                                thread_name_prefix="emseat-lanes") as pool:
            futures = [pool.submit(engine, law) for law in missing]
            try:
                built = [result_of(f) for f in futures]
            except BaseException:
                for f in futures:
                    f.cancel()
                raise
        for law, eng in zip(missing, built):
            _ENGINES[engine_key(law)] = (eng, layer)
    out = {}
    for law in laws:
        f = form_of[law]
        gains = np.asarray(() if f is None else f.values, dtype=float)
        out[law] = (*_ENGINES[engine_key(law)], gains)
    return out


def cell_measures(m: dict, k: int, V_bat: float, reference: float | None) -> list:
    """One cell's row in :func:`~emseat_sym.study.sweep_results.measure_names` order from
    the layer's measures ``m`` (arrays over runs) of run ``k``; the reduction against
    ``reference`` (the reference run's acc_rms; 0.0 without one, as the study does)."""
    a_rms = float(m["acc_rms"][k])
    named = {name: float(m[name][k]) for name in _SAME}
    named.update(acc_rms=a_rms,
                 acc_reduction_pct=0.0 if reference is None else reduction_pct(a_rms,
                                                                               reference),
                 energy_J_per_h=float(V_bat * m["i_mean_sum"][k]) * 3600.0)
    return [named[name] for name in measure_names()]


_SAME = ("acc_wk_rms", "vdv", "err_mean", "err_var", "i_upper_max", "i_lower_max", "mtvv",
         "crest_factor", "stroke_max")
"""The measures a sweep cell takes from the layer as they are."""


def evaluate_chunk_lanes(task) -> dict:
    """:func:`~emseat_sym.study.sweep.evaluate_chunk` of a chunk :func:`lanes_apply`
    accepts, on the lane engine: the same arrays (``values``, ``contact_t``,
    ``seconds``, ``engine``) and ``measures`` = ``loop``."""
    t0 = time.perf_counter()
    n_s, n_l, n_c = len(task.scenarios), len(task.laws), len(task.cases)
    values = np.full((n_s, n_l, n_c, len(measure_names())), np.nan)
    contact_t = np.full((n_s, n_l, n_c), np.nan)
    act = get_actuator(task.actuator)
    groups: dict = {}   # design key -> scenario indices (one design without retune)
    for k, (point, _) in enumerate(task.scenarios):
        design = point if task.retune else task.nominal
        groups.setdefault(derivation_key(design), (design, []))[1].append(k)
    for design, ks in groups.values():
        _group(task, act, design, ks, values, contact_t)
    return {"values": values, "contact_t": contact_t,
            "seconds": np.array(time.perf_counter() - t0), "engine": np.array("c"),
            "measures": np.array("loop")}


def _group(task, act, design, ks, values, contact_t) -> None:
    """The runs of scenarios ``ks`` (one design) into ``values`` and ``contact_t``."""
    engines = lane_engines(design, task.simulated, task.retune, task.build)
    n, dt = design.n_steps, design.sim.dt
    kept = {law: j for j, law in enumerate(task.laws)}
    rows = [(k, c) for k in ks for c in range(len(task.cases))]
    P, PC, ZR, D, pts = [], [], [], [], {}
    for k in ks:
        point, seed = task.scenarios[k]
        pt = point.with_overrides({"seed": int(seed)})
        if pt.n_steps != n or pt.sim.dt != dt:
            raise ParameterError("every grid point of a sweep has the design's step and "
                                 "run length")
        pts[k] = pt
        road = _road(pt)
        p = param_vector(point)
        pc = p if task.retune else param_vector(task.nominal)
        for case in task.cases:
            P.append(p)
            PC.append(pc)
            ZR.append(road.zr)
            D.append(disturbance_signal(pt, road.t) if CASES[case].disturbed
                     else np.zeros(n))
    P, PC = (np.asarray(a, dtype=float) for a in (P, PC))
    # laid out once for every law's engine (they share width, length and calls)
    roads = next(iter(engines.values()))[0].roads(np.asarray(ZR), np.asarray(D))
    reference = [None] * len(rows)
    ref_lost = [False] * len(rows)
    for law in task.simulated:
        engine, layer, gains = engines[law]
        pc_law = PC if not gains.size else np.hstack([PC, np.tile(gains, (len(PC), 1))])
        run = get_run(law)
        starts = {}
        for k in ks:
            x_act = act.initial_state(pts[k], run)
            # a law's further states (an estimator's) start at zero between the
            # actuator's and the layer's
            further = engine.n_state - x_act.size - len(layer.state_names)
            starts[k] = np.concatenate([x_act, np.zeros(max(further, 0)),
                                        layer.initial(pts[k].control.ratio,
                                                      pts[k].magnet.delta_min)])
        X0 = np.array([starts[k] for k, _ in rows])
        S = engine.run(P, roads, pc=pc_law, x0=X0)["state"]
        m = layer.finish(S[S.shape[0] - len(layer.state_names):], n, dt)
        j = kept.get(law)
        for r, (k, c) in enumerate(rows):
            first = m["contact_k"][r]
            if math.isfinite(first):
                if law == REFERENCE_RUN:
                    ref_lost[r] = True
                if j is not None:
                    contact_t[k, j, c] = float(first) * dt
                continue
            row = cell_measures(m, r, pts[k].magnet.V_bat, reference[r])
            if law == REFERENCE_RUN:
                reference[r] = row[0]
            if j is not None:
                if ref_lost[r]:
                    row[1] = math.nan
                values[k, j, c] = row
