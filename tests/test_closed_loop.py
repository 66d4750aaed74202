"""The closed loop: generated C, CasADi's VM and a plain NumPy RK4 agree; physics checks."""

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.signal as sig

from emseat_sym.backends.closed_loop import closed_loop, numpy_run
from emseat_sym.backends.loop_io import (PARAM_NAMES, STATE_NAMES, initial_state, output_row,
                                         param_vector)
from emseat_sym.runs import RUNS
from emseat_sym.toolchain.build import build_function
from emseat_sym.params import Params
from emseat_sym.study.road import filter_coefficients, road_profile
from emseat_sym.study.disturbance import disturbance_signal
from emseat_sym.study.simulate import build_simulator

needs_cc = pytest.mark.needs_cc
P = Params()
N = 1500


def _inputs(d_amp=800.0, seed=3):
    road = road_profile(N, P.sim.dt, seed=seed, speed=P.speed)
    params = P.with_overrides({"d_amp": d_amp, "d_period": 0.5})
    return road.zr, disturbance_signal(params, road.t)


@needs_cc
@pytest.mark.parametrize("name", list(RUNS))
def test_c_vm_and_numpy_agree(derivation, name):
    zr, d = _inputs()
    p = param_vector(P)
    run = closed_loop(derivation.laws[name], P.sim.dt).run(N)
    built = build_function(run)
    assert built.engine == "c"
    W = np.vstack([zr, d])
    x0 = initial_state(len(derivation.laws[name].states))
    Y_vm = np.array(run(x0, W, p, p)[1])
    Y_c = np.array(built.function(x0, W, p, p)[1])
    Y_np = numpy_run(derivation.laws[name], P.sim.dt, zr, d, p)
    scale = np.maximum(1.0, np.abs(Y_vm).max(axis=1, keepdims=True))
    assert np.abs(Y_c - Y_vm).max() <= 1e-9 * scale.max()
    assert (np.abs(Y_np - Y_vm) / scale).max() <= 1e-9


@needs_cc
def test_agreement_through_saturation_and_switching(derivation):
    """75 ms pulses of 10 kN drive the upper current into its 5 A limit; between them
    the magnets take turns."""
    zr, d = _inputs(d_amp=10000.0)
    p = param_vector(P)
    law = derivation.laws["sfc_derived"]
    built = build_function(closed_loop(law, P.sim.dt).run(N))
    Y_c = np.array(built.function(initial_state(), np.vstack([zr, d]), p, p)[1])
    Y_np = numpy_run(law, P.sim.dt, zr, d, p)
    iu, il = Y_c[output_row("i_upper")], Y_c[output_row("i_lower")]
    assert iu.max() == pytest.approx(5.0) and il.max() > 0.5 and (iu * il).max() == 0.0
    assert np.abs(Y_c - Y_np).max() <= 1e-9 * max(1.0, np.abs(Y_c).max())


def test_mismatched_controller_parameters_change_the_run(derivation):
    zr, d = _inputs()
    p = param_vector(P)
    pc = p.copy()
    pc[PARAM_NAMES.index("m_s")] = 70.0  # controller believes the occupant is lighter
    law = derivation.laws["sfc_derived"]
    run = closed_loop(law, P.sim.dt).run(N)
    Y1 = np.array(run(initial_state(), np.vstack([zr, d]), p, p)[1])
    Y2 = np.array(run(initial_state(), np.vstack([zr, d]), p, pc)[1])
    assert np.abs(Y1 - Y2).max() > 1e-6
    assert np.abs(numpy_run(law, P.sim.dt, zr, d, p, pc) - Y2).max() < 1e-9


def _passive_linear_model(params):
    v = params.vehicle
    a, b = filter_coefficients(params.road.road_class, params.speed)
    ms, mc, mt, ks, cs, kc, cc, kt = (v.m_s, v.m_c, v.m_t, v.k_s, v.c_s, v.k_c, v.c_c, v.k_t)
    A = np.zeros((7, 7))
    A[0, 1] = A[2, 3] = A[4, 5] = 1.0
    A[1, :4] = [-ks / ms, -cs / ms, ks / ms, cs / ms]
    A[3, :6] = [ks / mc, cs / mc, -(ks + kc) / mc, -(cs + cc) / mc, kc / mc, cc / mc]
    A[5, 2:] = [kc / mt, cc / mt, -(kc + kt) / mt, -cc / mt, kt / mt]
    A[6, 6] = -a
    B = np.zeros((7, 1))
    B[6, 0] = b
    return A, B


@needs_cc
@pytest.mark.slow
def test_passive_rms_matches_the_lyapunov_value():
    """Stationary seat-acceleration variance of the linear passive system + road filter.

    With the ISO convention the white noise has two-sided density 1/2, so
    A P + P Aᵀ + ½ B Bᵀ = 0 and var(z̈_s) = C P Cᵀ with C the seat-acceleration row.
    """
    params = P.with_overrides({"t_end": 600.0})
    A, B = _passive_linear_model(params)
    Pss = sla.solve_continuous_lyapunov(A, -0.5 * B @ B.T)
    expected = float(np.sqrt(A[1] @ Pss @ A[1]))
    sim = build_simulator(params, runs=("passive",))
    ms = []
    for seed in range(4):
        road = road_profile(params.n_steps, params.sim.dt, seed=seed, speed=params.speed)
        r = sim.simulate("passive", road.zr, np.zeros(params.n_steps))
        ms.append(np.mean(r.acc[5000:] ** 2))
    assert np.sqrt(np.mean(ms)) == pytest.approx(expected, rel=0.025)
    assert expected == pytest.approx(1.1956, rel=1e-3)


def test_sfc_follows_the_designed_linear_loop(derivation):
    """Without saturation the seat obeys z̈ = L y_d − k1 z − k2 ż (Eq. 34) sample by sample,
    and its trajectory is the designed G(s) = L/(s² + k2 s + k1) driven by y_d."""
    n = 8000
    road = road_profile(n, P.sim.dt, seed=1, speed=P.speed)
    sim_params = P.with_overrides({"t_end": n * P.sim.dt})
    sim = build_simulator(sim_params, derivation=derivation, runs=("sfc_derived",),
                          engine="casadi_vm")
    r = sim.simulate("sfc_derived", road.zr, np.zeros(n))
    assert max(r["i_upper"].max(), r["i_lower"].max()) < P.magnet.i_max
    k1, k2 = (float(k) for k in derivation.derived.k)
    L = float(derivation.derived.L)
    v = L * r.yd - k1 * r.zs - k2 * r["dz_s"]
    assert np.abs(r.acc - v).max() <= 1e-9 * np.abs(v).max()
    G = sig.lti([L], [1.0, k2, k1])
    _, z_lin, _ = sig.lsim(G, r.yd, r.t)
    err = r.zs - z_lin
    # The sampled (1 ms) controller departs from the continuous loop by O(dt).
    assert np.sqrt(np.mean(err ** 2)) < 0.01 * np.sqrt(np.mean(r.zs ** 2))
    # A wrong gain would not: k2 = 50 instead of 60 is far outside that band.
    _, z_wrong, _ = sig.lsim(sig.lti([L], [1.0, 50.0, k1]), r.yd, r.t)
    assert np.sqrt(np.mean((r.zs - z_wrong) ** 2)) > 3 * np.sqrt(np.mean(err ** 2))


def test_ismc_stays_near_its_sliding_surface(derivation):
    n = 8000
    road = road_profile(n, P.sim.dt, seed=2, speed=P.speed)
    sim_params = P.with_overrides({"t_end": n * P.sim.dt})
    sim = build_simulator(sim_params, derivation=derivation, runs=("ismc",), engine="casadi_vm")
    r = sim.simulate("ismc", road.zr, np.zeros(n))
    c0, c1 = float(derivation.ismc.c0), float(derivation.ismc.c1)
    s = c1 * r.zs + r["dz_s"] + c0 * r["xi"]
    scale = np.sqrt(np.mean((c1 * r.zs) ** 2))
    assert np.sqrt(np.mean(s ** 2)) < 0.02 * scale
    # ξ is the running integral of the error, forward Euler at dt.
    e = r.zs - r.yd
    assert r["xi"][1:] == pytest.approx(np.cumsum(e)[:-1] * P.sim.dt, abs=1e-12)


def test_state_layout():
    assert STATE_NAMES[:6] == ("z_s", "dz_s", "z_c", "dz_c", "z_t", "dz_t")
    assert len(param_vector(P)) == 12 and param_vector(P)[0] == P.vehicle.m_s
