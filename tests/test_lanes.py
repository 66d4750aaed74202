"""Lane runs: every lane is the single-run engine, and lanes do not leak into each other."""

import numpy as np
import pytest

from emseat_sym.backends.closed_loop import closed_loop
from emseat_sym.backends.loop_io import (OUTPUT_NAMES, PARAM_NAMES, STATE_NAMES, initial_state,
                                         param_vector)
from emseat_sym.backends.lane_codegen import LANE_CFLAGS, step_c
from emseat_sym.backends.lanes import (SUMMARY_NAMES, LaneEngine, build_lanes, lane_step,
                                       lanes_batch)
from emseat_sym.backends.run_engine import RunEngine, RunRoads
from emseat_sym.errors import ParameterError
from emseat_sym.params import Params
from emseat_sym.study.road import road_from_params
from emseat_sym.study.simulate import SIMULATOR_BASE, SIMULATOR_CFLAGS
from emseat_sym.toolchain.build import build_function
from emseat_sym.toolchain.compiler import find_compiler

pytestmark = pytest.mark.skipif(find_compiler() is None, reason="needs a C compiler")

N = 2000  # 2 s at 1 ms: long enough for the ISMC to switch and the magnets to saturate
RUNS = 6  # not a multiple of the width: the last lane-block is padded


@pytest.fixture(scope="module")
def scenarios():
    """Six different occupants, roads and disturbances; one controller mistuned."""
    P = Params()
    rng = np.random.default_rng(7)
    p = np.tile(param_vector(P), (RUNS, 1))
    p[:, PARAM_NAMES.index("m_s")] = rng.uniform(60.0, 120.0, RUNS)
    pc = p.copy()
    pc[2, PARAM_NAMES.index("m_s")] = 70.0
    zr = np.array([road_from_params(P.with_overrides({"seed": s})).zr[:N]
                   for s in range(RUNS)])
    d = rng.normal(0.0, 20.0, (RUNS, N))
    return P, p, pc, zr, d


@pytest.fixture(scope="module")
def ismc(derivation):
    return closed_loop(derivation.laws["ismc"], Params().sim.dt)


def _single(cl, p, pc, zr, d):
    """Traces and summaries of each scenario from the single-run engine."""
    run = build_function(cl.run(N)).array_call()
    traces, stats = [], []
    for r in range(len(p)):
        _, Y = run(initial_state(), np.vstack([zr[r], d[r]]), p[r], pc[r])
        d_up = p[r][PARAM_NAMES.index("z0")] + Y[STATE_NAMES.index("z_c")] - Y[0]
        d_lo = p[r][PARAM_NAMES.index("gap_total")] - d_up
        rms = {n: np.sqrt(np.mean(Y[OUTPUT_NAMES.index(k)] ** 2))
               for n, k in (("acc_rms", "acc"), ("i_upper_rms", "i_upper"),
                            ("i_lower_rms", "i_lower"))}
        rms["min_gap"] = np.min(np.minimum(d_up, d_lo))
        traces.append(Y)
        stats.append([rms[n] for n in SUMMARY_NAMES])
    return traces, np.array(stats).T


@pytest.fixture(scope="module")
def reference(ismc, scenarios):
    _, p, pc, zr, d = scenarios
    return _single(ismc, p, pc, zr, d)


@pytest.mark.parametrize("engine,width", [("lane_c", 4), ("lane_c", 2), ("casadi", 4)])
def test_every_lane_summary_equals_the_single_run(ismc, scenarios, reference, engine, width):
    _, p, pc, zr, d = scenarios
    got = LaneEngine(ismc, N, width=width, engine=engine, threads=2,
                     blocks_per_call=1).run(p, zr, d, pc)
    want = reference[1]
    for i, name in enumerate(SUMMARY_NAMES):
        np.testing.assert_allclose(got[name], want[i], rtol=1e-12, atol=0, err_msg=name)
    # The runs really differ, so equality is not a coincidence of identical inputs.
    assert np.ptp(got["acc_rms"]) > 1e-3


@pytest.mark.parametrize("engine", ["lane_c", "casadi"])
def test_every_lane_trace_equals_the_single_run(ismc, scenarios, reference, engine):
    _, p, pc, zr, d = scenarios
    W = 4
    built = build_lanes(ismc, W, N, trace=True, engine=engine)
    sel = [0, 2, 3, 5]
    w = np.vstack([zr[sel], d[sel]])
    (Y,) = built.array_call()(np.tile(initial_state()[:, None], (1, W)), w,
                              p[sel].T, pc[sel].T)
    Y = Y.reshape(len(OUTPUT_NAMES), W, N)
    for lane, r in enumerate(sel):
        for row, name in enumerate(OUTPUT_NAMES):
            want = reference[0][r][row]
            np.testing.assert_allclose(Y[row, lane], want, rtol=1e-12,
                                       atol=1e-12 * np.abs(want).max(), err_msg=name)


def test_permuting_the_scenarios_permutes_the_results(ismc, scenarios):
    _, p, pc, zr, d = scenarios
    engine = LaneEngine(ismc, N, width=4, threads=2)
    base = engine.run(p, zr, d, pc)
    perm = np.array([5, 3, 0, 4, 1, 2])
    moved = engine.run(p[perm], zr[perm], d[perm], pc[perm])
    for name in SUMMARY_NAMES:
        # Bit for bit: a lane's numbers cannot depend on its neighbours or its slot.
        np.testing.assert_array_equal(moved[name], base[name][perm], err_msg=name)


def test_shared_road_and_defaults(ismc, scenarios):
    _, p, _, zr, _ = scenarios
    shared = lanes_batch(ismc, p[:3], zr[0], width=2)
    each = lanes_batch(ismc, p[:3], np.tile(zr[0], (3, 1)), d=np.zeros((3, N)),
                       pc=p[:3], width=2)
    for name in SUMMARY_NAMES:
        np.testing.assert_array_equal(shared[name], each[name])


def test_every_law_has_a_lane_form(derivation):
    """Every law runs in final lanes (the sweep's); the summary lanes take the laws whose
    state is the seat's and ξ, and refuse the others by name."""
    from emseat_sym.backends.lanes import lane_final_step
    from emseat_sym.backends.loop_io import N_STATE
    for name, law in derivation.laws.items():
        cl = closed_loop(law, 1e-3)
        assert lane_final_step(cl, 2).size1_in(0) == 2 * cl.step.size1_in(0)
        if cl.step.size1_in(0) == N_STATE:
            src = step_c(lane_step(cl, 1), f"{name}_step")
            assert "a0" in src and "lane_store" in src
        else:
            with pytest.raises(ParameterError, match=f"{name!r} has \\d+ .*final lanes"):
                lane_step(cl, 1)


def test_bad_inputs_are_refused(ismc):
    engine = LaneEngine(ismc, 10, width=2, threads=1)
    p = param_vector(Params())
    with pytest.raises(ParameterError, match="zr"):
        engine.run(np.tile(p, (3, 1)), np.zeros((2, 10)))
    with pytest.raises(ParameterError, match="p has shape"):
        engine.run(p[:5], np.zeros(10))
    with pytest.raises(ParameterError, match="width"):
        LaneEngine(ismc, 10, width=0)
    with pytest.raises(ParameterError, match="engine"):
        build_lanes(ismc, 2, 10, engine="gpu")


def test_step_operation_count_and_chain(ismc):
    from emseat_sym.bench.lanes_bench import latency_floor, step_operations
    ops = step_operations(ismc)
    assert ops["by_operation"]["OP_DIV"] == ops["c_divisions"] == 13
    assert ops["by_operation"]["OP_SQRT"] == ops["c_sqrt"] == 2
    chain = latency_floor(ismc, 1000)
    # Four dependent RK4 stages, each at least a multiply-add deep.
    assert 4 * 2 <= chain["chain_operations"] < ops["arithmetic"]


def test_a_measured_loops_final_lanes_equal_its_single_runs(derivation, scenarios):
    """A loop that carries its measures (the sweep's): each lane's final state, layer
    included, is the single run's, bit for bit, the padded last block too."""
    from emseat_sym.backends.measure_layer import seat_measure_layer
    from emseat_sym.evaluation.wk_filter import weighting_sos
    P, p, pc, zr, d = scenarios
    layer = seat_measure_layer(weighting_sos(1.0 / P.sim.dt), P.sim.dt)
    cl = closed_loop(derivation.laws["ismc"], P.sim.dt, measures=layer)
    x0 = np.concatenate([initial_state(), layer.initial(0.5, P.magnet.delta_min)])
    engine = LaneEngine(cl, N, width=4, threads=1, final=True)
    S = engine.run(p, zr, d, pc=pc, x0=x0)["state"]
    run = build_function(cl.run(N)).array_call()
    for r in range(RUNS):
        X, Y = run(x0, np.vstack([zr[r], d[r]]), p[r], pc[r])
        assert np.array_equal(S[:, r], np.asarray(X)[:, -1]), r
        assert np.asarray(Y).shape[0] == len(OUTPUT_NAMES)      # y without the layer
    # at other optimisation levels, none at all included (each helper is inlined into
    # every clone: a call left out of line took another ABI and crashed at -O0 and -Og)
    flags = tuple("-O0" if f == "-O3" else f for f in LANE_CFLAGS)
    other = LaneEngine(cl, N, width=4, threads=1, final=True, flags=flags)
    assert other.built.so_path != engine.built.so_path
    assert np.array_equal(other.run(p, zr, d, pc=pc, x0=x0)["state"], S)
    # a small sweep's engine: the step folded into a run that hands on its state only
    whole = RunEngine(cl, N, base=SIMULATOR_BASE, flags=SIMULATOR_CFLAGS)
    assert (whole.n_state, whole.n_control) == (engine.n_state, engine.n_control)
    assert np.array_equal(whole.run(p, whole.roads(zr, d), pc=pc, x0=x0)["state"], S)
    with pytest.raises(ParameterError, match="x0 is needed"):
        whole.run(p, whole.roads(zr, d), pc=pc)
    with pytest.raises(ParameterError, match="pass what roads"):
        whole.run(p, zr, pc=pc, x0=x0)
    with pytest.raises(ParameterError, match=r"d has shape \(6, 10\)"):
        whole.roads(zr, d[:, :10])
    short = RunEngine(cl, 10, base=SIMULATOR_BASE, flags=SIMULATOR_CFLAGS)
    with pytest.raises(ParameterError, match=r"zr has shape \(6, 2000\); allowed \(runs, 10\)"):
        short.run(p, whole.roads(zr, d), pc=pc, x0=x0)
    with pytest.raises(ParameterError, match=r"d has shape \(5, 2000\)"):
        whole.run(p, RunRoads(zr, d[:5]), pc=pc, x0=x0)
    with pytest.raises(ParameterError, match="n_steps = 2.5 is not an integer; allowed"):
        RunEngine(cl, 2.5)
    with pytest.raises(ParameterError, match="x0 is needed"):
        engine.run(p, zr)
    with pytest.raises(ParameterError, match="lane_c engine"):
        build_lanes(cl, 4, N, engine="casadi", final=True)


def test_roads_laid_out_once_give_every_engine_the_numbers_of_its_own_layout(
        ismc, derivation, scenarios):
    """A sweep chunk lays its roads out once for every law (LaneEngine.roads); each
    engine's run on them is its run on the arrays, over several calls (the last padded)."""
    _, p, pc, zr, d = scenarios
    sfc = closed_loop(derivation.laws["sfc"], Params().sim.dt)
    engines = [LaneEngine(cl, N, width=4, threads=1, blocks_per_call=1) for cl in (ismc, sfc)]
    roads = engines[0].roads(zr, d)
    assert len(roads.calls) == 2                      # six runs, four lanes per call
    for engine in engines:
        want = engine.run(p, zr, d, pc)
        got = engine.run(p, roads, pc=pc)
        for name in SUMMARY_NAMES:
            np.testing.assert_array_equal(got[name], want[name], err_msg=name)
    other = LaneEngine(ismc, N, width=2, threads=1, blocks_per_call=1)
    with pytest.raises(ParameterError, match="roads laid out for"):
        other.run(p, roads, pc=pc)
    with pytest.raises(ParameterError, match="d is laid out with the roads"):
        engines[0].run(p, roads, d, pc)


def test_a_loop_with_gains_as_inputs_runs_in_final_lanes(derivation, scenarios, ismc):
    """A law's form (its gains inputs of the loop, after the 12 plant values of ``pc``):
    each lane with its own gains is the single run of that loop, bit for bit, and agrees
    with the loop holding the values to rounding; lanes that read 12 values refuse it."""
    from emseat_sym.parametric import form_law
    P, p, pc, zr, d = scenarios
    form = derivation.law_form("ismc")
    law, gains = form_law(form)
    cl = closed_loop(law, P.sim.dt, gains=gains)
    assert cl.step.size1_in(3) == len(PARAM_NAMES) + len(gains) > len(PARAM_NAMES)
    g = np.tile(form.values, (RUNS, 1))
    g[4] *= 1.05                                    # one lane with other gains
    pcg = np.hstack([pc, g])
    engine = LaneEngine(cl, N, width=4, threads=1, final=True)
    assert engine.n_control == pcg.shape[1]
    S = engine.run(p, zr, d, pc=pcg, x0=initial_state())["state"]
    run = build_function(cl.run(N)).array_call()
    baked = build_function(ismc.run(N)).array_call()
    for r in range(RUNS):
        w = np.vstack([zr[r], d[r]])
        X, _ = run(initial_state(), w, p[r], pc[r], g[r])     # the gains read once
        assert np.array_equal(S[:, r], np.asarray(X)[:, -1]), r
        Xb = np.asarray(baked(initial_state(), w, p[r], pc[r])[0])[:, -1]
        close = np.allclose(S[:, r], Xb, rtol=1e-9, atol=1e-12)
        assert close == (r != 4), r
    with pytest.raises(ParameterError, match="pc is needed"):
        engine.run(p, zr, d, x0=initial_state())
    with pytest.raises(ParameterError, match="pc has shape"):
        engine.run(p, zr, d, pc=pc, x0=initial_state())
    with pytest.raises(ParameterError, match="final lanes"):
        build_lanes(cl, 4, N)
