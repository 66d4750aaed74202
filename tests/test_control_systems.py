"""python-control models of the plant and the loops (backends/control_systems.py)."""

import control
import numpy as np
import pytest

from emseat_sym.backends.control_systems import (LINEAR_OUTPUTS, LOOP_OUTPUTS, PLANT_OUTPUTS,
                                                 closed_loop_system, linearized, loop_currents,
                                                 plant_system, zoh_response)
from emseat_sym.backends.plant_outputs import PLANT_STATES, plant_outputs
from emseat_sym.derivation import derive
from emseat_sym.errors import ParameterError
from emseat_sym.params import Params
from emseat_sym.runs import REFERENCE_RUN, RUNS, controlled_runs, find_run
from emseat_sym.study.road import road_from_params
from emseat_sym.study.simulate import build_simulator


@pytest.fixture(scope="module")
def setup():
    p = Params()
    d = derive(p)
    return p, d


@pytest.fixture(scope="module")
def c_run(setup):
    """The compiled closed loop of the integral law on the study's road."""
    p, d = setup
    name = find_run("ismc").name
    sim = build_simulator(p, derivation=d, runs=(name,))
    road = road_from_params(p)
    return sim.simulate(name, road.zr, np.zeros(p.n_steps)), road


def test_plant_signature():
    sys = plant_system(Params())
    assert sys.input_labels == ["i_upper", "i_lower", "z_r", "d"]
    assert sys.state_labels == list(PLANT_STATES)
    assert sys.output_labels == list(PLANT_OUTPUTS)
    assert sys.isctime()


def test_plant_matches_generated_c_over_2s(setup, c_run):
    """python-control on the C run's held currents and road reproduces the C's states."""
    p, _ = setup
    r, road = c_run
    n = int(round(2.0 / p.sim.dt))
    U = np.vstack([r["i_upper"], r["i_lower"], road.zr, np.zeros(p.n_steps)])[:, :n]
    assert np.max(U[:2]) > 0.1          # the magnets do work in this stretch
    X, Y = zoh_response(plant_system(p), r.t[:n], U)
    for k, name in enumerate(PLANT_STATES):
        ref = r[name][:n]
        err = np.max(np.abs(X[k] - ref)) / np.max(np.abs(ref))
        # Measured 2.4e-7 at worst (tire velocity): the C's fixed-step RK4 error.
        assert err < 1e-6, (name, err)
    acc = r["acc"][:n]
    assert np.max(np.abs(Y[PLANT_OUTPUTS.index("acc_s")] - acc)) / np.max(np.abs(acc)) < 1e-6


def test_plant_outputs_vectorized_match_c_acceleration(setup, c_run):
    p, _ = setup
    r, road = c_run
    st = np.vstack([r[n] for n in PLANT_STATES])
    out = plant_outputs(p, st, r["i_upper"], r["i_lower"], road.zr, 0.0)
    assert np.allclose(out["acc_s"], r["acc"], rtol=0, atol=1e-9 * np.max(np.abs(r["acc"])))
    assert np.allclose(out["tire_load"], p.vehicle.k_t * (road.zr - r["z_t"]))
    # The body equation written out: springs, dampers and the magnets' reaction.
    v, mg = p.vehicle, p.magnet
    zs, vs, zc, vc, zt, vt = st
    up = mg.z0 + zc - zs
    lo = mg.gap_total - up
    F = mg.K * (r["i_lower"] ** 2 / lo ** 2 - r["i_upper"] ** 2 / up ** 2)
    body = (v.k_s * (zs - zc) + v.c_s * (vs - vc) - v.k_c * (zc - zt) - v.c_c * (vc - vt)
            + F) / v.m_c
    assert np.allclose(out["acc_c"], body, rtol=1e-9, atol=1e-9 * np.max(np.abs(body)))


def test_plant_outputs_rejects_bad_shape():
    with pytest.raises(ParameterError):
        plant_outputs(Params(), np.zeros((5, 3)), 0, 0, 0, 0)


def test_closed_loop_currents_are_the_law(setup):
    p, d = setup
    law = d.laws[find_run("sfc", "derived").name]
    sys = closed_loop_system(p, law)
    assert sys.output_labels == list(LOOP_OUTPUTS)
    x = np.array([0.004, -0.03, 0.01, 0.02, 0.0, 0.0, 0.0])
    y = sys.output(0.0, x, [0.0, 0.0])
    iu, il, F = loop_currents(p, law)(list(x))
    assert y[LOOP_OUTPUTS.index("i_upper")] == pytest.approx(iu)
    assert y[LOOP_OUTPUTS.index("i_lower")] == pytest.approx(il)
    # The currents deliver the requested force exactly (unsaturated).
    up = p.magnet.z0 + x[2] - x[0]
    lo = p.magnet.gap_total - up
    delivered = p.magnet.K * (il ** 2 / lo ** 2 - iu ** 2 / up ** 2)
    assert delivered == pytest.approx(F, rel=1e-12)
    assert abs(F) > 10.0
    # Static equilibrium at rest with no road.
    assert np.allclose(sys.dynamics(0.0, np.zeros(7), [0.0, 0.0]), 0.0)


@pytest.mark.parametrize("name", [r.name for r in RUNS.values()])
def test_linearized_matches_numeric_linearization(name):
    """The symbolic Jacobian in force coordinates equals python-control's numeric one."""
    p = Params().with_overrides({"epsilon": 0.0})   # sgn(s) has no derivative at s = 0
    law = derive(p).laws[name]
    lin = linearized(p, law)
    num = control.linearize(closed_loop_system(p, law), np.zeros(7), [0.0, 0.0], eps=1e-7)
    n = lin.nstates
    rows = [LOOP_OUTPUTS.index(o) for o in LINEAR_OUTPUTS]
    scale = np.max(np.abs(lin.A))
    assert np.allclose(lin.A, num.A[:n, :n], atol=1e-5 * scale)
    assert np.allclose(lin.B, num.B[:n], atol=1e-5 * np.max(np.abs(lin.B)))
    assert np.allclose(lin.C, num.C[rows][:, :n], atol=1e-5 * np.max(np.abs(lin.C)))
    assert np.all(np.real(np.linalg.eigvals(lin.A)) < 0)


def test_linearized_passive_is_the_open_plant():
    p = Params()
    lin = linearized(p, derive(p).laws[REFERENCE_RUN])
    plant = control.linearize(plant_system(p), np.zeros(6), np.zeros(4))
    assert lin.nstates == 6
    assert np.allclose(lin.A, plant.A, rtol=1e-6, atol=1e-6)
    # The seat alone is a 3.33 Hz, ζ = 0.09 resonator; on the moving body its mode is
    # at 3.75 Hz with ζ = 0.124 (measured), the lightest-damped of the three.
    wn, zeta, _ = control.damp(lin, doprint=False)
    k = np.argmin(zeta)
    assert 3.6 < wn[k] / (2 * np.pi) < 3.9 and zeta[k] < 0.13


def test_linearized_seat_follows_the_design(setup):
    """After feedback linearization z̈_s = v − d/m_s with v = L y_d − k1 z_s − k2 ż_s.

    A constant push d also moves the body (through the magnets' reaction), and the
    target follows it: statically k1 z_s = L ratio z_c − d/m_s.
    """
    p, d = setup
    for run in controlled_runs():
        if run.integral or d.laws[run.name].ratio == 0:  # no target ratio · z_c
            continue
        lin = linearized(p, d.laws[run.name])
        design = d.paper if run.design == "paper" else d.derived
        k1, L = float(design.k[0]), float(design.L)
        g_s = control.dcgain(lin[LINEAR_OUTPUTS.index("z_s"), 1])
        g_c = control.dcgain(lin[LINEAR_OUTPUTS.index("z_c"), 1])
        ratio = p.control.ratio
        assert k1 * g_s - L * ratio * g_c == pytest.approx(-1.0 / p.vehicle.m_s, rel=1e-9)


def test_integral_law_rejects_a_constant_force(setup):
    p, d = setup
    run = find_run("ismc")
    lin = linearized(p, d.laws[run.name])
    assert lin.nstates == 7
    g_s = control.dcgain(lin[LINEAR_OUTPUTS.index("z_s"), 1])
    g_c = control.dcgain(lin[LINEAR_OUTPUTS.index("z_c"), 1])
    assert abs(g_s) > 1e-6                       # the seat moves with the body ...
    assert abs(g_s - p.control.ratio * g_c) < 1e-9 * abs(g_s)   # ... on target


def test_zoh_response_checks_input():
    sys = plant_system(Params())
    with pytest.raises(ParameterError):
        zoh_response(sys, [0.0, 1e-3], np.zeros((3, 2)))
    with pytest.raises(ParameterError):
        zoh_response(sys, [0.0, 0.0], np.zeros((4, 2)))
