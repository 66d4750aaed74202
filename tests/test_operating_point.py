"""The plant at an operating point (bias currents, static load) and the loops about it."""

import numpy as np
import pytest
from scipy.linalg import expm

from emseat_sym.backends.control_systems import linear_loop, linearized, plant_system
from emseat_sym.backends.operating_point import (OP_INPUTS, OP_OUTPUTS, linear_loop_at,
                                                 operating_point)
from emseat_sym.errors import ParameterError
from emseat_sym.params import Params

P = Params()
K, Z0, GAP, M_S, K_S = (P.magnet.K, P.magnet.z0, P.magnet.gap_total, P.vehicle.m_s,
                        P.vehicle.k_s)


@pytest.fixture(scope="module")
def op():
    """Unequal bias currents and 150 N on the seat: every gap and gain differs."""
    return operating_point(P, i_bias=(1.0, 1.5), load=150.0)


def test_the_plant_is_at_rest_there(op):
    rhs = plant_system(P)._rhs(0.0, np.array(op.states), np.array(op.inputs))
    assert np.max(np.abs(rhs)) < 1e-9          # accelerations, m/s^2 (measured 4e-15)
    zs, _, zc, _, zt, _ = op.states
    # Eq. 6 at rest, written out: the tire carries the load, the seat spring the load
    # and the magnets' net force F = K (i_l^2/d_d^2 - i_u^2/d_u^2)
    du, dd = Z0 + zc - zs, GAP - (Z0 + zc - zs)
    assert op.gaps == pytest.approx((du, dd), abs=1e-15)
    F = K * (1.5 ** 2 / dd ** 2 - 1.0 ** 2 / du ** 2)
    assert op.force == pytest.approx(F, rel=1e-12)
    assert K_S * (zs - zc) == pytest.approx(-(F + 150.0), rel=1e-12)
    assert P.vehicle.k_t * zt == pytest.approx(-150.0, rel=1e-12)
    # the seat sits lower than the unbiased magnets and the load alone would put it
    assert zs - zc < -150.0 / K_S and op.force > 0


def test_current_gain_is_2K_i0_over_delta0_squared(op):
    du, dd = op.gaps
    gain_u, gain_l = -2 * K * 1.0 / du ** 2, 2 * K * 1.5 / dd ** 2
    assert op.current_gain == pytest.approx((gain_u, gain_l), rel=1e-12)
    assert gain_l == pytest.approx(1130.03, abs=0.01)      # N/A, lower gap 178.5 mm
    sys = linearized(P, "ismc", at=op)
    assert sys.input_labels == list(OP_INPUTS) and sys.output_labels == list(OP_OUTPUTS)
    seat = sys.state_labels.index("dz_s")
    # Eq. 6: m_s z_s'' = ... - F, so a current's column is -dF/di / m_s
    B = np.asarray(sys.B)
    assert B[seat, OP_INPUTS.index("di_lower")] == pytest.approx(-gain_l / M_S, rel=1e-12)
    assert B[seat, OP_INPUTS.index("di_upper")] == pytest.approx(-gain_u / M_S, rel=1e-12)
    # the force output moves by the same gains
    D = np.asarray(sys.D)
    row = OP_OUTPUTS.index("force")
    assert D[row, 2:] == pytest.approx([gain_u, gain_l], rel=1e-12)
    # python-control's own numerical linearization of the nonlinear plant agrees
    pc = plant_system(P).linearize(np.array(op.states), np.array(op.inputs))
    assert np.asarray(pc.B)[:, :2] == pytest.approx(B[:6, 2:], rel=1e-5, abs=1e-9)


def test_held_currents_add_the_magnets_negative_spring(op):
    """The passive run keeps the bias: the plant with held currents, as python-control
    linearizes it numerically."""
    lin = linear_loop_at(P, "passive", op)
    pc = plant_system(P).linearize(np.array(op.states), np.array(op.inputs))
    assert np.allclose(lin.A, pc.A, rtol=1e-5, atol=1e-6)
    du, dd = op.gaps
    k_mag = -2 * K * (1.5 ** 2 / dd ** 3 + 1.0 ** 2 / du ** 3)
    assert op.stroke_stiffness == pytest.approx(k_mag, rel=1e-12)
    # seat row: -(k_s + dF/d(z_s - z_c)) / m_s on z_s
    assert lin.A[1, 0] == pytest.approx(-(K_S + k_mag) / M_S, rel=1e-12)
    assert op.stable and K_S + k_mag > 0
    # at the default 2.5 A bias the negative spring (37.5 kN/m) beats k_s: unstable
    at_bias = operating_point(P)
    assert at_bias.stroke_stiffness == pytest.approx(-37500.0, rel=1e-12)
    assert not at_bias.stable and at_bias.force == 0.0
    sampled = linear_loop_at(P, "passive", op, dt=1e-3)
    assert np.allclose(sampled.A, expm(lin.A * 1e-3), rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("run", ["sfc", "ismc", "sfc_integral"])
def test_the_drive_delivers_the_laws_force_about_the_bias(op, run):
    at_rest = linear_loop(P, run)
    lin = linear_loop_at(P, run, op)
    # exact inversion of the force law: the loop in force coordinates is the one at rest
    assert np.allclose(lin.A, at_rest.A, rtol=1e-12, atol=1e-9)
    n = len(at_rest.outputs)
    assert np.allclose(lin.C[:n], at_rest.C, rtol=1e-12, atol=1e-9)
    # and the current rows are the bias drive's: small state offsets through the exact
    # force law give the law's force change, to second order
    iu, il = OP_OUTPUTS.index("i_upper"), OP_OUTPUTS.index("i_lower")
    rng = np.random.default_rng(1)
    x = rng.standard_normal(lin.A.shape[0]) * 1e-7
    zs, zc = op.states[0] + x[0], op.states[2] + x[2]
    du = Z0 + zc - zs
    i_u, i_l = op.i_upper + lin.C[iu] @ x, op.i_lower + lin.C[il] @ x
    dF = K * (i_l ** 2 / (GAP - du) ** 2 - i_u ** 2 / du ** 2) - op.force
    want = lin.C[OP_OUTPUTS.index("force")] @ x
    assert abs(want) > 1e-3 and dF == pytest.approx(want, rel=1e-3)
    # currents move in opposite directions, by the control current i_c
    assert lin.C[iu] == pytest.approx(-lin.C[il], rel=1e-12)
    # sampled with the currents held: the negative spring acts between the samples
    assert np.max(np.abs(np.linalg.eigvals(linear_loop_at(P, run, op, dt=1e-3).A))) < 1


def test_a_magnet_without_bias_takes_no_control_current():
    """The paper's one-magnet drive at a loaded point: only the lower coil works."""
    op = operating_point(P, i_bias=(0.0, 1.0), load=-100.0)
    lin = linear_loop_at(P, "sfc", op)
    assert op.current_gain[0] == 0.0 and op.current_gain[1] > 0
    assert np.all(lin.C[OP_OUTPUTS.index("i_upper")] == 0)
    assert np.any(lin.C[OP_OUTPUTS.index("i_lower")] != 0)


def test_existing_linearization_is_unchanged():
    a, b = linearized(P, "sfc"), linear_loop(P, "sfc").statespace()
    assert np.array_equal(a.A, b.A) and np.array_equal(a.B, b.B)
    assert a.input_labels == ["z_r", "d"]


@pytest.mark.parametrize("kwargs, word", [
    ({"i_bias": -1.0}, "i_upper"), ({"i_bias": (1.0, 9.0)}, "i_lower"),
    ({"i_bias": (1.0, 2.0, 3.0)}, "i_bias"), ({"load": float("nan")}, "load"),
    ({"i_bias": (0.0, 5.0), "load": 2000.0}, "onto a magnet")])
def test_bad_operating_points_name_the_problem(kwargs, word):
    with pytest.raises(ParameterError, match=word):
        operating_point(P, **kwargs)


def test_bad_at_is_refused(op):
    with pytest.raises(ParameterError, match="OperatingPoint"):
        linear_loop_at(P, "sfc", (1.0, 1.0))
    with pytest.raises(ParameterError, match="cache"):
        linearized(P, "sfc", at=op, cache=True)
    with pytest.raises(ParameterError, match="current gain"):
        linear_loop_at(P, "sfc", operating_point(P, i_bias=0.0, load=10.0))
