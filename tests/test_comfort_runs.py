"""The fair baselines and stronger laws: their generated C against SymPy, their designs,
the tuned passive seat in the study, the tracking-error mean from the end position, and
the ranking section of the report."""

import numpy as np
import pytest

import emseat_sym.runs as registry
from emseat_sym.backends.closed_loop import closed_loop, numpy_run
from emseat_sym.backends.loop_io import gap_values, initial_state, output_row, param_vector
from emseat_sym.params import Params
from emseat_sym.study.road import road_profile
from emseat_sym.study.disturbance import disturbance_signal
from emseat_sym.study.simulate import build_simulator
from emseat_sym.symbolic import laws_extra as lx
from emseat_sym.toolchain.build import build_function

P = Params()
N = 1500
NEW_LAWS = (registry.LAW_SFC_INTEGRAL, registry.LAW_ISMC_BOUNDARY,
            registry.LAW_ISMC_ANTIWINDUP, registry.LAW_SFC_LOWPASS)
NEW_RUNS = [r.name for r in registry.RUNS.values() if r.law in NEW_LAWS or r.plant]


def _inputs(d_amp=800.0, seed=3):
    road = road_profile(N, P.sim.dt, seed=seed, speed=P.speed)
    params = P.with_overrides({"d_amp": d_amp, "d_period": 0.5})
    return road.zr, disturbance_signal(params, road.t)


def test_every_new_law_is_a_run():
    assert {registry.RUNS[r].law for r in NEW_RUNS} >= set(NEW_LAWS)
    # four laws and two seats of their own plant (Wk-optimal damper, conventional seat)
    assert len(NEW_RUNS) == 6


@pytest.mark.needs_cc
@pytest.mark.parametrize("name", NEW_RUNS)
@pytest.mark.parametrize("d_amp", [800.0, 10000.0])
def test_generated_c_matches_sympy(derivation, name, d_amp):
    """Compiled CasADi C of the closed loop = the loop of lambdified SymPy expressions,
    also where 10 kN pulses saturate the current (anti-windup and sat(s/φ) active)."""
    zr, d = _inputs(d_amp)
    p = param_vector(P)
    law = derivation.laws[name]
    built = build_function(closed_loop(law, P.sim.dt).run(N))
    assert built.engine == "c"
    Y_c = np.array(built.function(initial_state(), np.vstack([zr, d]), p, p)[1])
    Y_np = numpy_run(law, P.sim.dt, zr, d, p)
    # compare up to the armature's contact with a magnet (a real run stops there)
    up, lo = gap_values(Y_c[output_row("z_s")], Y_c[output_row("z_c")], P.magnet.z0,
                        P.magnet.gap_total)
    bad = ~np.isfinite(up) | (np.minimum(up, lo) <= P.magnet.delta_min)
    n = int(np.argmax(bad)) if bad.any() else N
    assert n > 50
    Y_c, Y_np = Y_c[:, :n], Y_np[:, :n]
    scale = np.maximum(1.0, np.abs(Y_c).max(axis=1, keepdims=True))
    assert (np.abs(Y_c - Y_np) / scale).max() <= 1e-9


@pytest.mark.needs_cc
def test_anti_windup_holds_the_integral_only_in_saturation(derivation):
    ismc = registry.find_run(registry.LAW_ISMC).name
    aw = registry.find_run(registry.LAW_ISMC_ANTIWINDUP).name
    p = param_vector(P)
    for d_amp, differs in ((800.0, False), (10000.0, True)):
        zr, d = _inputs(d_amp)
        Y = {n: numpy_run(derivation.laws[n], P.sim.dt, zr, d, p) for n in (ismc, aw)}
        sat = Y[aw][output_row("i_upper")].max() >= P.magnet.i_max - 1e-9
        assert sat == differs
        gap = np.abs(Y[aw][output_row("xi")] - Y[ismc][output_row("xi")]).max()
        assert (gap > 1e-6) == differs


def test_integral_state_feedback_meets_the_specs():
    import control
    d = lx.integral_state_feedback(P.control.zeta, P.control.wn)
    A, B, C = (np.array(M.tolist(), dtype=float) for M in d.closed_loop())
    assert sorted(np.linalg.eigvals(A).real) == pytest.approx([-150.0, -30.0, -30.0])
    info = control.step_info(control.ss(A, B, C, 0), T=np.linspace(0, 1, 20001))
    assert info["SteadyStateValue"] == pytest.approx(1.0, rel=1e-6)
    assert info["Overshoot"] <= 100 * P.control.overshoot_max
    assert info["PeakTime"] <= P.control.peak_time_max


def test_boundary_layer_gain_is_above_the_bound(derivation):
    eps = lx.switching_gain(P.disturbance.d_amp, P.vehicle.m_s)
    assert float(eps) > P.disturbance.d_amp / P.vehicle.m_s
    phi = lx.boundary_layer_width(eps, P.control.lam)
    assert float(eps / phi) == pytest.approx(P.control.lam)
    # the sampled reaching dynamics inside the layer: gain 2 λ, 2 λ T_s <= 1
    assert 2 * P.control.lam * P.sim.dt <= 1.0


def test_tuned_passive_run_uses_the_optimal_damping(tmp_path):
    from emseat_sym.study.baselines import optimal_passive_damping
    params = P.with_overrides({"t_end": 5.0})
    tuned = next(r.name for r in registry.RUNS.values() if r.plant)
    sim = build_simulator(params, runs=(registry.REFERENCE_RUN, tuned), engine="casadi_vm")
    opt = optimal_passive_damping(params, sim=sim)
    assert sim.plants[tuned].vehicle.c_s == pytest.approx(opt.c_s)
    road = road_profile(params.n_steps, params.sim.dt, seed=0, speed=params.speed)
    r = sim.simulate(tuned, road.zr, np.zeros(params.n_steps))
    assert r.plant.vehicle.c_s == pytest.approx(opt.c_s)
    assert r.acc_c.shape == r.acc.shape


def test_error_mean_follows_from_the_end_position(derivation):
    from emseat_sym.evaluation.metrics import measure_run
    from emseat_sym.study.comfort_keys import end_position_error_mean
    params = P.with_overrides({"t_end": 5.0})
    sim = build_simulator(params, derivation=derivation, engine="casadi_vm",
                          runs=[r.name for r in registry.ideal_runs()
                                if r.law in (registry.LAW_SFC, registry.LAW_ISMC)])
    road = road_profile(params.n_steps, params.sim.dt, seed=0, speed=params.speed)
    dist = disturbance_signal(params, road.t)
    for name in sim.runs:
        for d in (np.zeros(params.n_steps), dist):
            r = sim.simulate(name, road.zr, d)
            m = measure_run(r.acc, r.zs, r.yd, r["i_upper"], r["i_lower"], params.sim.dt,
                            params.magnet.V_bat)
            pred = end_position_error_mean(r, params, derivation.laws[name])
            assert pred == pytest.approx(m.err_mean, rel=0.03, abs=2e-7)


def _fake_results():
    runs = {}
    for k, r in enumerate(registry.RUNS.values()):
        m = {"acc_rms": 1.0 + k, "acc_wk_rms": 0.5 + k, "seat_factor_pct": 10.0 + k,
             "i_rms": float(k), "travel_used": 0.01, "tire_load_rms": 600.0,
             "acc_hf_rms": 0.001, "di_dt_max": 10.0, "iso_method": "rms",
             "iso_value": 0.5 + k, "vdv_8h": 5.0, "health_zone": "below",
             "err_mean": 1e-5, "err_mean_end_position": 1e-5}
        runs[r.name] = {c: dict(m) for c in registry.CASES}
    return {"runs": runs}


def test_ranking_section_renders():
    from emseat_sym.reporting.comfort_section import claims, comfort_ranking_section
    from emseat_sym.reporting.report import render_report_md
    res = _fake_results()
    lines = comfort_ranking_section(res)
    text = "\n".join(lines)
    for r in registry.RUNS.values():
        assert r.label in text
    assert "tracking-error mean is not a performance figure" in text
    verdicts = claims(res["runs"])
    assert len(verdicts) >= 6 and all(h in (True, False, None) for _, _, h in verdicts)
    assert text in render_report_md(res)


def test_tradeoff_figure_has_one_marker_per_run():
    from emseat_sym.reporting.comfort_figures import tradeoff_figure
    fig = tradeoff_figure(_fake_results())
    assert len(fig.axes[0].lines) == len(registry.RUNS)


def test_the_bode_data_found_again_is_the_computed_data(paper_study, tmp_path, monkeypatch):
    import numpy as np

    from emseat_sym.reporting.comfort_figures import bode_figure_jobs
    from emseat_sym.study.results import study_traces
    monkeypatch.setenv("EMSEAT_CACHE_DIR", str(tmp_path))
    import dataclasses
    traces = study_traces(paper_study)
    bode_figure_jobs(paper_study, traces)                # computes and keeps
    again = bode_figure_jobs(paper_study, traces)        # finds
    assert len(list((tmp_path / "bode_data").glob("*.pickle"))) == 1
    plain = dataclasses.replace(paper_study, derivation=dataclasses.replace(
        paper_study.derivation, key=None))               # no key: computed, not kept
    first = bode_figure_jobs(plain, traces)
    assert first.keys() == again.keys()
    for name in first:
        (c1, kind1, e1), (c2, kind2, e2) = first[name].args, again[name].args
        assert kind1 == kind2 and c1.keys() == c2.keys() and e1.keys() == e2.keys() and e1
        for label in c1:
            assert np.array_equal(c1[label][1], c2[label][1])
        for label in e1:
            assert np.array_equal(e1[label][0].H, e2[label][0].H)


def test_tradeoff_tire_axis_is_not_blown_up_from_a_fraction_of_a_percent():
    from emseat_sym.reporting.comfort_figures import TIRE_AXIS_MIN_SPAN, fig_tradeoff
    points = [("a", "tab:blue", 0.010, 1.10, 655.0), ("b", "tab:red", 0.025, 0.30, 656.4)]
    fig = fig_tradeoff(points, "clean")
    lo, hi = fig.axes[1].get_xlim()
    assert hi - lo == pytest.approx(TIRE_AXIS_MIN_SPAN * 655.7, rel=1e-9)
    assert lo < 655.0 and hi > 656.4
    notes = [t.get_text() for t in fig.axes[1].texts]
    assert notes == ["all runs within 1.4 N (0.21 %)"]
    wide = fig_tradeoff([("a", None, 0.01, 1.0, 500.0), ("b", None, 0.02, 0.5, 700.0)], "clean")
    assert not wide.axes[1].texts and wide.axes[1].get_xlim()[1] - \
        wide.axes[1].get_xlim()[0] > 200.0
