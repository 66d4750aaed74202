"""Measures inside the compiled loop: the weighting against the frequency domain on the
study's runs, the in-loop measures against the NumPy ones on the same traces, and every
sweep cell on the lane engine against the same loop run alone."""

from __future__ import annotations

import math

import numpy as np
import pytest

from emseat_sym.backends import lane_codegen
from emseat_sym.backends.closed_loop import closed_loop
from emseat_sym.backends.run_engine import RunEngine
from emseat_sym.backends.loop_io import N_STATE, param_vector
from emseat_sym.backends.measure_layer import seat_measure_layer
from emseat_sym.errors import ParameterError
from emseat_sym.evaluation.metrics import measure_run
from emseat_sym.evaluation.wk_filter import weighting_sos, weighting_transfer
from emseat_sym.parametric import form_law
from emseat_sym.params import Params
from emseat_sym.runs import CASES, REFERENCE_RUN, get_run, ideal_runs
from emseat_sym.study.disturbance import disturbance_signal
from emseat_sym.study.road import road_from_params
from emseat_sym.study.simulate import SIMULATOR_BASE, SIMULATOR_CFLAGS
from emseat_sym.study import sweep_grid
from emseat_sym.study.sweep import sweep
from emseat_sym.study.sweep_lanes import cell_measures
from emseat_sym.study.sweep_results import measure_names
from emseat_sym.system.actuators import get_actuator
from emseat_sym.toolchain.build import build_function

pytestmark = pytest.mark.needs_cc
xr = pytest.importorskip("xarray")

RUNS = [r.name for r in ideal_runs() if not r.plant]
EXACT = tuple(m for m in measure_names() if m != "mtvv")
REL = 1e-9          # in-loop sums against NumPy's over the trace (pairwise) sums
MTVV_REL = 5e-3     # in-loop MTVV: the running RMS at 10 ms block boundaries only


@pytest.fixture(scope="module")
def layer(paper_params):
    dt = paper_params.sim.dt
    return seat_measure_layer(weighting_sos(1.0 / dt), dt)


_LOOPS: dict = {}   # the built single-run loop of each law, as the engine reuses it


def _built(function):
    """The compiled run, cut for compile time as the study's loops are (the same bits as
    base 200 at ``-O3``, in a fraction of gcc's time)."""
    return build_function(function, flags=SIMULATOR_CFLAGS).array_call()


def _loop(derivation, layer, law, dt: float, n: int, form: bool = False):
    """The measured loop of ``law`` and its compiled run: with ``form`` the loop the study
    runs (the law's form, its gains an input, given here), else the one holding the
    values (the lanes' of a sweep at one design)."""
    key = (id(derivation), id(layer), law, dt, n, form)
    if key not in _LOOPS:
        f = derivation.law_form(law) if form else None
        if f is not None and f.names:
            law_f, gains = form_law(f)
            cl = closed_loop(law_f, dt, measures=layer, gains=gains)
            run = _built(cl.run(n, SIMULATOR_BASE))
            call = (lambda *a, run=run, g=np.asarray(f.values): run(*a, g))
        else:
            cl = closed_loop(derivation.laws[law], dt, measures=layer)
            call = _built(cl.run(n, SIMULATOR_BASE))
        _LOOPS[key] = (cl, call)
    return _LOOPS[key]


def _single(derivation, layer, law, params, zr, d, p, pc, form: bool = False) -> dict:
    """The layer's measures of one compiled run of the measured loop (CasADi's C of
    the step folded with mapaccum: the single-run engine)."""
    n = params.n_steps
    cl, call = _loop(derivation, layer, law, params.sim.dt, n, form)
    x_act = get_actuator("ideal").initial_state(params, get_run(law))
    n_layer = len(layer.state_names)
    further = cl.step.size1_in(0) - x_act.size - n_layer   # a law's own states, at zero
    x0 = np.concatenate([x_act, np.zeros(further),
                         layer.initial(params.control.ratio, params.magnet.delta_min)])
    X, _ = call(x0, np.vstack([zr, d]), p, pc)
    return layer.finish(np.asarray(X)[-n_layer:, -1], n, params.sim.dt)


def test_wk_filter_agrees_with_the_frequency_domain_on_the_studys_runs(paper_study):
    fs = 1.0 / paper_study.params.sim.dt
    sos = weighting_sos(fs)
    from scipy import signal
    worst = 0.0
    for (run, case), r in paper_study.results.items():
        acc = r.acc
        X = np.fft.rfft(acc)
        f = np.fft.rfftfreq(acc.size, 1.0 / fs)
        ref = np.sqrt(np.mean(np.fft.irfft(X * weighting_transfer(f), n=acc.size) ** 2))
        got = np.sqrt(np.mean(signal.sosfilt(sos, acc) ** 2))
        worst = max(worst, abs(got / ref - 1.0))
    assert worst < 0.01


def test_in_loop_measures_agree_with_the_numpy_measures(paper_study, derivation, layer):
    pt = paper_study.params
    p = param_vector(pt)
    for (run, case), r in paper_study.results.items():
        if run not in RUNS:
            continue
        m = _single(derivation, layer, run, pt, r.zr, r.d, p, p, form=True)
        ref = measure_run(r.acc, r.zs, r.ratio * r.zc, r["i_upper"], r["i_lower"],
                          pt.sim.dt, pt.magnet.V_bat)
        got = dict(zip(measure_names(), cell_measures(m, 0, pt.magnet.V_bat, None)))
        for name, want in ref.to_dict().items():
            if name == "mtvv":
                assert want * (1 - MTVV_REL) <= got[name] <= want * (1 + 1e-12), (run, case)
            else:
                assert got[name] == pytest.approx(want, rel=REL, abs=1e-15), (run, case, name)
        assert got["stroke_max"] == np.max(np.abs(r.zs - r.zc))
        assert m["contact_k"][0] == math.inf


GRID = dict(grid={"m_s": "70,95"}, seeds=[0, 3], workers=1, progress=False, plots=False)


@pytest.fixture(scope="module")
def lanes_sweep():
    """A small sweep on the lane engine (as one of 500 runs of a law or more runs), its
    lanes compiled at -O1: the same bits as at -O3 (tests/test_lanes.py checks -O0) in
    half of gcc's time."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(sweep_grid, "STUDY_BUILD_RUNS", 1)
        mp.setattr(lane_codegen, "LANE_CFLAGS",
                   tuple("-O1" if f == "-O3" else f for f in lane_codegen.LANE_CFLAGS))
        out = sweep(**GRID)
    assert out.attrs["measures"] == "loop"
    return out


def test_a_small_sweep_runs_each_laws_final_run_and_gives_the_lanes_cells(lanes_sweep):
    """Below 500 runs of a law each measured loop runs as one compiled final run, one
    scenario after another: the cells are the lanes' to the last bit."""
    from emseat_sym.study import sweep_lanes
    sweep_lanes.forget_engines()
    small = sweep(**GRID)
    assert small.attrs["measures"] == "loop"
    engines = [e for e, _ in sweep_lanes._ENGINES.values()]
    assert engines and all(isinstance(e, RunEngine) for e in engines)
    for name in measure_names():
        np.testing.assert_array_equal(small[name].values, lanes_sweep[name].values,
                                      err_msg=name)


def test_every_lane_cell_equals_the_single_compiled_run(lanes_sweep, derivation, layer):
    assert lanes_sweep.attrs["measures"] == "loop"
    nominal = Params()
    pc = param_vector(nominal)
    for m_s in (70.0, 95.0):
        for seed in (0, 3):
            pt = nominal.with_overrides({"m_s": m_s, "seed": seed})
            road = road_from_params(pt)
            p = param_vector(pt)
            for case in CASES:
                d = (disturbance_signal(pt, road.t) if CASES[case].disturbed
                     else np.zeros(pt.n_steps))
                ref = None
                for law in RUNS:
                    m = _single(derivation, layer, law, pt, road.zr, d, p, pc)
                    row = cell_measures(m, 0, pt.magnet.V_bat, ref)
                    if law == REFERENCE_RUN:
                        ref = row[0]
                    cell = lanes_sweep.sel(m_s=m_s, seed=seed, law=law, case=case)
                    for name, want in zip(measure_names(), row):
                        assert float(cell[name]) == pytest.approx(want, rel=1e-12,
                                                                  abs=1e-300), \
                            (m_s, seed, law, case, name)


def test_lane_cells_agree_with_the_trace_measures(lanes_sweep):
    traced = sweep(grid={"m_s": "70,95"}, seeds=[0, 3], workers=1, progress=False,
                   plots=False, measures="traces")
    assert traced.attrs["measures"] == "traces"
    for name in EXACT:
        np.testing.assert_allclose(lanes_sweep[name].values, traced[name].values,
                                   rtol=REL, atol=1e-15, err_msg=name)
    a, b = lanes_sweep["mtvv"].values, traced["mtvv"].values
    assert np.all(a <= b * (1 + 1e-12)) and np.all(a >= b * (1 - MTVV_REL))


def test_contact_in_the_loop_is_the_trace_checks(derivation):
    kw = dict(grid={"delta_min": [0.195]}, seeds=[0], laws=[REFERENCE_RUN, RUNS[1]],
              workers=1, progress=False, plots=False)
    loop, traced = sweep(**kw), sweep(measures="traces", **kw)
    np.testing.assert_array_equal(loop["contact_t"].values, traced["contact_t"].values)
    assert np.nansum(loop["contact"].values) >= 1
    for name in EXACT:
        np.testing.assert_allclose(loop[name].values, traced[name].values, rtol=REL,
                                   atol=1e-15, err_msg=name)


def test_dask_cells_equal_the_local_ones(lanes_sweep):
    from emseat_sym.study.sweep_dask import dask_client
    client, owned = dask_client("local:2")
    try:
        on_dask = sweep(grid={"m_s": "70,95"}, seeds=[0, 3], dask=client, progress=False,
                        plots=False)
    finally:
        cluster = client.cluster
        client.close()
        if owned and cluster is not None:
            cluster.close()
    assert on_dask.attrs["measures"] == "loop"
    for name in measure_names():
        np.testing.assert_array_equal(on_dask[name].values, lanes_sweep[name].values)


def test_a_retuned_sweep_compiles_each_law_once_and_agrees_with_its_studies():
    """With retune each law's lanes run its form, the gains inputs of the loop: one
    engine per law for the whole grid, whose cells agree with the loops that hold each
    point's values (the trace measures of the single-run engine) to rounding."""
    from emseat_sym.study import sweep_lanes
    laws = ["ismc_boundary", "h2_lqg"]     # 6 and 377 gains, the H2 law with states
    kw = dict(grid={"m_s": "70,95"}, seeds=[0], laws=laws, retune=True, workers=1,
              progress=False, plots=False)
    sweep_lanes.forget_engines()
    loop = sweep(**kw)
    keys = list(sweep_lanes._ENGINES)
    assert sorted(k[-1] for k in keys) == sorted({REFERENCE_RUN, *laws})
    assert all(k[0] == "form" for k in keys)
    # a sweep of a few runs per law runs each law's final run, one scenario at a time
    assert all(isinstance(sweep_lanes._ENGINES[k][0], RunEngine) for k in keys)
    with pytest.raises(ParameterError, match="build = 'fast' is not allowed"):
        sweep_lanes.lane_engines(Params(), laws, build="fast")
    traced = sweep(measures="traces", **kw)
    assert loop.attrs["measures"] == "loop" and traced.attrs["measures"] == "traces"
    for name in EXACT:
        np.testing.assert_allclose(loop[name].values, traced[name].values, rtol=REL,
                                   atol=1e-15, err_msg=name)
    a, b = loop["mtvv"].values, traced["mtvv"].values
    assert np.all(a <= b * (1 + 1e-12)) and np.all(a >= b * (1 - MTVV_REL))
    # the two points' designs differ, and so do their cells
    eps = loop["acc_rms"].sel(law="ismc_boundary", case="clean").values
    assert abs(eps[0] / eps[1] - 1.0) > 1e-3
    # another grid point runs the same engines
    sweep(**{**kw, "grid": {"m_s": "83"}})
    assert list(sweep_lanes._ENGINES) == keys
