"""The passive seat with its best damping on the study's road (study/baselines.py)."""

import pytest

from emseat_sym.errors import ParameterError
from emseat_sym.params import Params
from emseat_sym.runs import REFERENCE_RUN
from emseat_sym.study.baselines import damping_ratio, optimal_passive_damping, passive_cost
from emseat_sym.study.simulate import build_simulator


@pytest.fixture(scope="module")
def optimum():
    p = Params()
    sim = build_simulator(p, runs=(REFERENCE_RUN,))
    return sim, optimal_passive_damping(p, sim=sim)


def test_optimum_is_a_minimum(optimum):
    sim, opt = optimum
    j0 = passive_cost(sim, opt.c_s)
    assert j0 == pytest.approx(opt.a_w, rel=1e-12)
    for f in (0.9, 0.97, 1.03, 1.1):
        assert passive_cost(sim, opt.c_s * f) > j0


def test_optimum_beats_the_paper_damper(optimum):
    _, opt = optimum
    assert opt.c_s > opt.c_s_paper
    assert opt.zeta > opt.zeta_paper
    assert opt.a_w < opt.a_w_paper
    assert opt.a_w_reduction_pct == pytest.approx(100 * (1 - opt.a_w / opt.a_w_paper))
    assert opt.zeta_paper == pytest.approx(300 / (2 * (35000 * 80) ** 0.5))


def test_paper_cost_is_the_study_passive_run(optimum):
    sim, opt = optimum
    assert passive_cost(sim, 300.0) == pytest.approx(opt.a_w_paper, rel=1e-12)


def test_bounds_are_checked():
    with pytest.raises(ParameterError):
        optimal_passive_damping(Params(), bounds=(100.0, 50.0))
    assert damping_ratio(Params(), 0.0) == 0.0


# ------------------------------------------------- the conventional seat, the rigid floor
import math  # noqa: E402

import numpy as np  # noqa: E402
from scipy import signal  # noqa: E402

from emseat_sym.study.baselines import (conventional_seat, natural_frequency_hz,  # noqa: E402
                                        rigid_floor_acceleration, rigid_floor_a_w)
from emseat_sym.study.road import road_from_params  # noqa: E402
from tests.test_comfort import weighted_rms_fft  # noqa: E402


def test_conventional_seat_has_its_frequency_and_damping():
    p = Params()
    seat = conventional_seat(p)
    # by hand: 80 (2π 1.2)² = 4547.9 N/m and 2 · 0.65 · √(4547.9 · 80) = 784.14 N s/m
    assert seat["k_s"] == pytest.approx(4547.91, abs=0.05)
    assert seat["c_s"] == pytest.approx(784.14, abs=0.05)
    q = p.with_overrides(seat)
    assert natural_frequency_hz(q) == pytest.approx(1.2, rel=1e-12)
    assert damping_ratio(q) == pytest.approx(0.65, rel=1e-12)
    # a heavier occupant gets a stiffer spring at the same frequency
    assert conventional_seat(p.with_overrides({"m_s": 100.0}))["k_s"] == pytest.approx(
        seat["k_s"] * 100 / 80, rel=1e-12)


def _rigid_floor_by_lsim(p, zr):
    """The rigid-seat car written out again from its masses, springs and dampers."""
    v = p.vehicle
    M = np.diag([v.m_c + v.m_s, v.m_t])
    K = np.array([[v.k_c, -v.k_c], [-v.k_c, v.k_c + v.k_t]])
    C = np.array([[v.c_c, -v.c_c], [-v.c_c, v.c_c]])
    Mi = np.linalg.inv(M)
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-Mi @ K, -Mi @ C]])
    B = np.concatenate([[0.0, 0.0], Mi @ np.array([0.0, v.k_t])])[:, None]
    sys = signal.StateSpace(A, B, A[2:3], np.zeros((1, 1)))   # body acceleration
    d = sys.to_discrete(p.sim.dt, method="zoh")
    _, y, _ = signal.dlsim(d, zr)
    return y[:, 0]


@pytest.fixture(scope="module")
def baseline_runs():
    p = Params()
    sim = build_simulator(p, runs=(REFERENCE_RUN, "conventional", "skyhook"))
    road = road_from_params(p)
    d0 = np.zeros(p.n_steps)
    return p, sim, road, {n: sim.simulate(n, road.zr, d0) for n in sim.runs}


def test_rigid_floor_reproduced_independently(baseline_runs):
    p, _, road, runs = baseline_runs
    acc = rigid_floor_acceleration(p, road.zr)
    ref = _rigid_floor_by_lsim(p, road.zr)
    assert np.max(np.abs(acc - ref)) < 1e-8 * np.max(np.abs(ref))
    fs = 1.0 / p.sim.dt
    floor = weighted_rms_fft(ref, fs)
    assert rigid_floor_a_w(p, road.zr) == pytest.approx(floor, rel=5e-3)
    # the paper's passive seat amplifies the rigid-seat floor: SEAT ≈ 128 % (seed 0)
    seat = 100 * weighted_rms_fft(runs[REFERENCE_RUN].acc, fs) / floor
    assert seat == pytest.approx(127.7, abs=1.0)


def test_conventional_run_rides_its_own_seat(baseline_runs):
    p, sim, _, runs = baseline_runs
    plant = sim.plants["conventional"]
    assert natural_frequency_hz(plant) == pytest.approx(1.2, rel=1e-12)
    assert damping_ratio(plant) == pytest.approx(0.65, rel=1e-12)
    fs = 1.0 / p.sim.dt
    a_conv = weighted_rms_fft(runs["conventional"].acc, fs)
    a_pass = weighted_rms_fft(runs[REFERENCE_RUN].acc, fs)
    # a_w ≈ 0.33 m/s², about 70 % below the paper's passive seat on seed 0
    assert a_conv == pytest.approx(0.333, abs=0.01)
    assert 100 * (1 - a_conv / a_pass) == pytest.approx(70.1, abs=1.0)


# ------------------------------------------------------- softening + skyhook law
def test_skyhook_reads_no_absolute_displacement(derivation):
    import sympy as sp
    from emseat_sym.control.laws.skyhook import skyhook_gains
    from emseat_sym.symbolic.symbols import SYM, XI
    law = derivation.laws["skyhook"]
    F = law.force
    x1, x2, z_c, dz_c = (SYM[n] for n in ("x1", "x2", "z_c", "dz_c"))
    assert sp.simplify(sp.diff(F, x1) + sp.diff(F, z_c)) == 0   # only z_s − z_c
    vals = {SYM["k_s"]: 35000.0, SYM["m_s"]: 80.0}
    g = skyhook_gains(35000.0, 80.0)
    assert float(sp.diff(F, x1).subs(vals)) == pytest.approx(-g["k_soft"], rel=1e-12)
    assert float(sp.diff(F, XI).subs(vals)) == pytest.approx(-g["c_sky"], rel=1e-12)
    assert float(sp.diff(F, dz_c).subs(vals)) == pytest.approx(-g["c_rel"], rel=1e-12)
    assert float(sp.diff(F, x2).subs(vals)) == pytest.approx(g["c_sky"] + g["c_rel"],
                                                             rel=1e-12)
    # softened to 1.87 Hz: k_s − k_soft = m_s (2π 1.87)²
    assert 35000.0 - g["k_soft"] == pytest.approx(80.0 * (2 * math.pi * 1.87) ** 2,
                                                  rel=1e-12)


def test_skyhook_constants_are_the_tuned_optimum():
    from emseat_sym.study.skyhook import tune_skyhook
    t = tune_skyhook(Params())
    assert t.soft_hz == pytest.approx(t.used_soft_hz, rel=0.01)
    assert t.zeta_sky == pytest.approx(t.used_zeta_sky, rel=0.01)
    assert t.zeta_rel == pytest.approx(t.used_zeta_rel, rel=0.02)
    # the travel limit binds: the optimum uses the conventional seat's stroke
    assert t.travel_rms == pytest.approx(t.conventional_travel_rms, rel=1e-3)
    # the spectral model's conventional seat agrees with the 0.34 m/s²
    assert t.conventional_a_w == pytest.approx(0.337, abs=0.005)
    assert t.used_a_w < 0.9 * t.conventional_a_w


def test_skyhook_run_beats_both_baselines(baseline_runs):
    p, _, _, runs = baseline_runs
    fs = 1.0 / p.sim.dt
    a = {n: weighted_rms_fft(r.acc, fs) for n, r in runs.items()}
    assert a["skyhook"] == pytest.approx(0.280, abs=0.01)              # seed 0
    assert 100 * (1 - a["skyhook"] / a["conventional"]) == pytest.approx(16.1, abs=1.5)
    assert 100 * (1 - a["skyhook"] / a[REFERENCE_RUN]) == pytest.approx(74.9, abs=1.0)
    r = runs["skyhook"]
    stroke = np.sqrt(np.mean((r.zs - r.zc) ** 2))
    conv = runs["conventional"]
    assert stroke < 1.1 * np.sqrt(np.mean((conv.zs - conv.zc) ** 2))
    assert max(np.max(r["i_upper"]), np.max(r["i_lower"])) < p.magnet.i_max   # unsaturated
