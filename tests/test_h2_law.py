"""The frequency-weighted H2 / LQG comfort law: what it reads, its design checked by
python-control and by an independent spectral model, and its closed loop in the study."""

import math

import control
import numpy as np
import pytest
import sympy as sp

from emseat_sym.blas import one_blas_thread

from emseat_sym.backends.closed_loop import closed_loop, numpy_run
from emseat_sym.backends.loop_io import OUTPUT_NAMES, initial_state, param_vector
from emseat_sym.control import h2_synthesis as syn
from emseat_sym.control.laws import h2 as law
from emseat_sym.evaluation.iso2631 import weighted_rms
from emseat_sym.params import Params
from emseat_sym.runs import LAW_H2, REFERENCE_RUN, find_run
from emseat_sym.shaping import wk_state_space
from emseat_sym.evaluation.iso2631 import wk_transfer
from emseat_sym.study.h2 import tune_h2
from emseat_sym.study.road import road_from_params, road_profile
from emseat_sym.study.simulate import build_simulator
from emseat_sym.study.skyhook import tune_skyhook
from emseat_sym.symbolic.symbols import SYM, XI
from emseat_sym.toolchain.build import build_function

P = Params()
RUN = find_run(LAW_H2).name


@pytest.fixture(scope="module")
def tuning():
    return tune_h2(P)


def test_wk_state_space_is_the_weighting():
    A, B, C, D = wk_state_space()
    f = np.array([0.2, 1.0, 5.0, 16.0, 80.0])
    H = control.ss(A, B, C, D)(2j * np.pi * f)
    np.testing.assert_allclose(np.ravel(H), wk_transfer(f), rtol=1e-9)


def test_the_law_reads_what_a_seat_carries(derivation):
    """Displacements only as their difference, the velocities only through the
    accelerometers' leaky integrators (ξ for the seat, ξ_c for the floor)."""
    h = derivation.laws[RUN]
    x1, x2, z_c, dz_c = (SYM[n] for n in ("x1", "x2", "z_c", "dz_c"))
    xi_c = sp.Symbol(law.FLOOR_INTEGRATOR, real=True)
    c = sp.Symbol("c", real=True)
    estimate = [q for q in h.states if q != xi_c]
    assert [str(q) for q in estimate] == list(law.estimate_names())
    for e in (h.force, *(h.states[q] for q in estimate)):
        assert sp.expand(e.subs({x1: x1 + c, z_c: z_c + c}, simultaneous=True) - e) == 0
        assert sp.expand(e.subs({x2: x2 + c, XI: XI + c}, simultaneous=True) - e) == 0
        assert sp.expand(e.subs({dz_c: dz_c + c, xi_c: xi_c + c}, simultaneous=True) - e) == 0
    assert h.force.free_symbols <= {x1, x2, z_c, dz_c, XI, xi_c, *estimate}


def test_python_control_verdict(tuning):
    """The sampled LQG is stable and its H2 norm (the RMS a_w on the road) reaches the aim
    against both seats at the conventional seat's travel on the same model."""
    assert tuning.spectral_radius < 1.0
    assert tuning.travel_rms == pytest.approx(tuning.conventional_travel_rms, rel=0.02)
    assert tuning.reduction_vs_passive_pct >= 60.0
    assert tuning.reduction_vs_conventional_pct >= 25.0
    # measured: 80.1 % and 39.6 %
    assert tuning.reduction_vs_passive_pct == pytest.approx(80.1, abs=0.5)
    assert tuning.reduction_vs_conventional_pct == pytest.approx(39.6, abs=0.5)
    # the frontier trades comfort for travel, monotonically
    a_w = [row[1] for row in tuning.frontier]
    travel = [row[2] for row in tuning.frontier]
    assert a_w == sorted(a_w) and travel == sorted(travel, reverse=True)


@pytest.mark.parametrize("m_s", [80.0, 76.0])
def test_synthesis_is_python_controls_bit_for_bit(m_s):
    """The design's sampling, LQR, Kalman filter and Lyapunov solution, done on SciPy in
    python-control's steps, equal python-control's own (``method="scipy"``) exactly, both
    on one BLAS thread."""
    one_blas_thread(_python_controls_steps)(m_s)


def _python_controls_steps(m_s):
    p = P.with_overrides({"m_s": m_s})
    d = syn.synthesize(p, law.WEIGHTS)
    model = syn.design_model(p, law.WEIGHTS.leak_hz)
    n = model.A.shape[0]
    sysd = control.c2d(control.ss(model.A, np.hstack([model.B, model.G]), np.eye(n),
                                  np.zeros((n, 2))), d.dt, "zoh")
    assert np.array_equal(d.Ad, sysd.A) and np.array_equal(d.Bd, sysd.B[:, :1])
    assert np.array_equal(d.Gd, sysd.B[:, 1:])
    W = np.diag([1.0, law.WEIGHTS.travel, law.WEIGHTS.force])
    Q, R = model.Cz.T @ W @ model.Cz * d.dt, model.Dz.T @ W @ model.Dz * d.dt
    K, _, reg = control.dlqr(d.Ad, d.Bd, Q, R, model.Cz.T @ W @ model.Dz * d.dt,
                             method="scipy")
    assert np.array_equal(d.K, K)
    assert d.regulator_poles == tuple(complex(q) for q in reg)
    Qn = np.diag([syn.ROAD_PSD_TWO_SIDED / d.dt, law.WEIGHTS.force_noise ** 2 / d.dt])
    Rn = np.diag([law.WEIGHTS.velocity_noise ** 2] * 2 + [law.WEIGHTS.stroke_noise ** 2])
    L, _, est = control.dlqe(d.Ad, np.hstack([d.Gd, d.Bd]), d.Cy, Qn, Rn, method="scipy")
    assert np.array_equal(d.L, L)
    assert d.estimator_poles == tuple(complex(q) for q in est)
    Acl, Bcl, _ = syn.loop_matrices(d)
    assert np.array_equal(syn._dlyap(Acl, Bcl @ Bcl.T),
                          control.dlyap(Acl, Bcl @ Bcl.T, method="scipy"))


def test_the_law_carries_the_tuned_stroke_weight(tuning):
    assert law.TRAVEL_WEIGHT == float(f"{tuning.travel_weight:.3g}")
    assert tuning.used_travel_weight == law.TRAVEL_WEIGHT


def test_h2_norm_by_python_control_and_the_spectral_model(tuning):
    """The passive seat's a_w from the discrete Lyapunov equation equals the frequency
    grid of the skyhook tuning's independent spectral model; the law's H2 norm from the
    closed loop's frequency response equals the Lyapunov one."""
    sky = tune_skyhook(P)
    assert tuning.passive_a_w == pytest.approx(sky.passive_a_w, rel=0.01)
    assert tuning.conventional_a_w == pytest.approx(sky.conventional_a_w, rel=0.01)
    d = syn.synthesize(P, law.WEIGHTS)
    Acl, Bcl, Ccl = syn.loop_matrices(d)
    sys = control.ss(Acl, Bcl, Ccl[:1], 0, d.dt)
    w = np.linspace(0.0, np.pi, 400_001)
    H = np.ravel(sys(np.exp(1j * w)))
    a_w = math.sqrt(np.trapezoid(np.abs(H) ** 2, w) / np.pi)
    assert a_w == pytest.approx(tuning.a_w, rel=0.01)


@pytest.mark.needs_cc
def test_generated_c_matches_sympy(derivation):
    """The compiled closed loop carries the estimate (18 states after ξ) and equals the
    loop of lambdified SymPy; its outputs keep the rows of every other run."""
    h = derivation.laws[RUN]
    n = 1500
    road = road_profile(n, P.sim.dt, seed=3, speed=P.speed)
    d = np.zeros(n)
    p = param_vector(P)
    run = closed_loop(h, P.sim.dt).run(n)
    assert run.size_in(0) == (len(OUTPUT_NAMES) - 3 + len(h.states), 1)
    x0 = initial_state(len(h.states))
    X, Y = build_function(run).function(x0, np.vstack([road.zr, d]), p, p)
    Y = np.array(Y)
    assert Y.shape == (len(OUTPUT_NAMES), n) and np.array(X).shape == (x0.size, n)
    Y_np = numpy_run(h, P.sim.dt, road.zr, d, p)
    scale = np.maximum(1.0, np.abs(Y).max(axis=1, keepdims=True))
    assert (np.abs(Y - Y_np) / scale).max() <= 1e-9


@pytest.fixture(scope="module")
def runs(derivation):
    sim = build_simulator(P, derivation=derivation,
                          runs=(REFERENCE_RUN, "conventional", RUN))
    road = road_from_params(P)
    return {n: sim.simulate(n, road.zr, np.zeros(P.n_steps)) for n in sim.runs}


@pytest.mark.needs_cc
def test_simulated_check(runs, tuning):
    """Seed 0, clean road, the ideal current sources: the aim against both seats with a
    stroke within 15 % of the conventional seat's and the currents far from i_max."""
    fs = 1.0 / P.sim.dt
    a = {n: weighted_rms(r.acc, fs) for n, r in runs.items()}
    stroke = {n: float(np.sqrt(np.mean((r.zs - r.zc) ** 2))) for n, r in runs.items()}
    assert 100 * (1 - a[RUN] / a[REFERENCE_RUN]) >= 60.0
    assert 100 * (1 - a[RUN] / a["conventional"]) >= 25.0
    # measured: a_w 0.191 m/s² (82.8 % and 42.5 % below), stroke 4.9 against 4.4 mm
    assert a[RUN] == pytest.approx(0.191, abs=0.005)
    assert stroke[RUN] <= 1.15 * stroke["conventional"]
    # the linear model's a_w holds in the time domain within 10 %
    assert a[RUN] == pytest.approx(tuning.a_w, rel=0.10)
    i_peak = max(runs[RUN]["i_upper"].max(), runs[RUN]["i_lower"].max())
    assert 0.5 < i_peak < 0.5 * P.magnet.i_max
