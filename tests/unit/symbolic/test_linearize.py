"""Feedback linearization: symbolic results against numbers, on the seat and textbook systems."""

import functools

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings, strategies as st

from emseat_sym.errors import EmseatError
from emseat_sym.symbolic.linearize import (brunovsky, feedback_linearize, lie_derivative,
                                           relative_degree)
from emseat_sym.symbolic.model import AffineSystem
from emseat_sym.symbolic.model import gaps, seat_subsystem
from emseat_sym.symbolic.symbols import SYM

S = SYM
NUM = {S["m_s"]: 80.0, S["k_s"]: 35000.0, S["c_s"]: 300.0, S["K"]: 12.0,
       S["z0"]: 0.2, S["gap_total"]: 0.4}


def seat_numeric(magnet="lower"):
    """Seat system with δ(x1) replaced by its gap and the paper's numbers."""
    sys = seat_subsystem(magnet)
    delta = sp.Function("delta")(S["x1"])
    sub = {delta: gaps()[magnet]}
    f = sys.f.subs(sub).subs(NUM)
    g = sys.g.subs(sub).subs(NUM)
    return sys, f, g


def pendulum(output="angle"):
    x1, x2, u = sp.symbols("x1 x2 u", real=True)
    g, l, m, b = sp.symbols("g l m b", positive=True)
    f = sp.Matrix([x2, -(g / l) * sp.sin(x1) - b / (m * l ** 2) * x2])
    gv = sp.Matrix([0, 1 / (m * l ** 2)])
    h = x1 if output == "angle" else x2
    return AffineSystem(sp.Matrix([x1, x2]), f, gv, h, u, "pendulum"), (g, l, m, b)


def maglev_ball():
    """Ball below an electromagnet with coil dynamics: the textbook relative-degree-3 case."""
    x1, x2, x3, u = sp.symbols("x1 x2 x3 u", real=True)
    g, c, m, R, L = sp.symbols("g c m R L", positive=True)
    f = sp.Matrix([x2, g - c * x3 ** 2 / (m * x1 ** 2), -R * x3 / L])
    gv = sp.Matrix([0, 0, 1 / L])
    return AffineSystem(sp.Matrix([x1, x2, x3]), f, gv, x1, u, "maglev"), (g, c, m, R, L)


seat_states = st.tuples(st.floats(-0.05, 0.05), st.floats(-1, 1), st.floats(-0.05, 0.05),
                        st.floats(-1, 1))
ARGS = [S["x1"], S["x2"], S["z_c"], S["dz_c"]]


@functools.lru_cache(maxsize=None)
def seat_lambdas(magnet="lower"):
    """Numeric h, f, g, the symbolic Lie derivatives and α + βv, each lambdified once."""
    sys, f, g = seat_numeric(magnet)
    x = sys.x
    lf = lie_derivative(sys.h, f, x)
    lam = lambda e: sp.lambdify(ARGS, e, "numpy")
    lin = feedback_linearize(sys)
    delta = sp.Function("delta")(S["x1"])
    v = sp.Symbol("v")
    u_law = (lin.alpha + lin.beta * v).subs(delta, gaps()[magnet]).subs(NUM)
    return dict(
        h=lam(sys.h), lf=lam(lf), lf2=lam(lie_derivative(sys.h, f, x, 2)),
        lglf=lam(lie_derivative(lf, g, x)), f=lam(f), g=lam(g),
        acc=sp.lambdify(ARGS + [S["u"]], (f + g * S["u"])[1]),
        u_law=sp.lambdify(ARGS + [v], u_law))


def _fd_lie_ext(fun, field, pt, ext, eps=1e-6):
    """Central finite-difference (∇_x fun)·field at x = pt, exogenous values ext fixed."""
    grad = np.array([(fun(*(pt + eps * e), *ext) - fun(*(pt - eps * e), *ext)) / (2 * eps)
                     for e in np.eye(len(pt))])
    return grad @ np.asarray(field(*pt, *ext), dtype=float).ravel()


@settings(max_examples=60, deadline=None)
@given(seat_states)
def test_seat_lie_derivatives_match_finite_differences(state):
    x1v, x2v, zc, dzc = state
    L = seat_lambdas()
    pt, ext = np.array([x1v, x2v]), (zc, dzc)
    assert L["lf"](*pt, *ext) == pytest.approx(_fd_lie_ext(L["h"], L["f"], pt, ext), abs=1e-6)
    assert L["lf2"](*pt, *ext) == pytest.approx(_fd_lie_ext(L["lf"], L["f"], pt, ext),
                                               rel=1e-6, abs=1e-6)
    assert L["lglf"](*pt, *ext) == pytest.approx(_fd_lie_ext(L["lf"], L["g"], pt, ext), rel=1e-6)
    assert _fd_lie_ext(L["h"], L["g"], pt, ext) == pytest.approx(0.0, abs=1e-9)


def test_seat_relative_degree_and_laws(derivation):
    lin = derivation.linearization
    delta = sp.Function("delta")(S["x1"])
    assert lin.relative_degree == 2 and lin.full_state and lin.proven
    assert sp.simplify(lin.beta + delta ** 2 * S["m_s"] / S["K"]) == 0
    ref_alpha = delta ** 2 * (S["k_s"] * S["z_c"] + S["c_s"] * S["dz_c"] - S["k_s"] * S["x1"]
                              - S["c_s"] * S["x2"]) / S["K"]
    assert sp.simplify(lin.alpha - ref_alpha) == 0
    assert lin.phi == sp.Matrix([S["x1"], S["x2"]])
    A, B, C = brunovsky(2)
    assert (lin.A, lin.B, lin.C) == (A, B, C) == (sp.Matrix([[0, 1], [0, 0]]), sp.Matrix([0, 1]),
                                                  sp.Matrix([[1, 0]]))
    assert lin.degree.singular_set == sp.Eq(delta, 0)


@settings(max_examples=60, deadline=None)
@given(seat_states, st.floats(-50, 50), st.sampled_from(["lower", "upper"]))
def test_alpha_beta_against_a_numeric_solve(state, v, magnet):
    """Solve ẍ1(u) = v for u numerically and compare with α + β v."""
    from scipy.optimize import brentq
    L = seat_lambdas(magnet)
    u_num = brentq(lambda u: L["acc"](*state, u) - v, -1e6, 1e6, xtol=1e-12, rtol=1e-14)
    assert L["u_law"](*state, v) == pytest.approx(u_num, rel=1e-8, abs=1e-8)


def test_pendulum_gives_the_computed_torque_law():
    sys, (g, l, m, b) = pendulum()
    lin = feedback_linearize(sys)
    x1, x2 = sys.x
    assert lin.relative_degree == 2 and lin.proven
    assert sp.simplify(lin.alpha - (m * g * l * sp.sin(x1) + b * x2)) == 0
    assert sp.simplify(lin.beta - m * l ** 2) == 0
    assert lin.degree.singular_set == sp.false


def test_pendulum_velocity_output_has_relative_degree_one():
    sys, _ = pendulum("velocity")
    lin = feedback_linearize(sys)
    assert lin.relative_degree == 1 and not lin.full_state
    assert lin.A == sp.Matrix([[0]]) and lin.B == sp.Matrix([[1]])


def test_maglev_ball_relative_degree_three():
    sys, (g, c, m, R, L) = maglev_ball()
    lin = feedback_linearize(sys)
    x1, x2, x3 = sys.x
    assert lin.relative_degree == 3 and lin.proven
    assert sp.simplify(lin.degree.coefficient + 2 * c * x3 / (m * x1 ** 2 * L)) == 0
    # Not defined without coil current, nor at the magnet face.
    singular = lin.degree.singular_set
    assert singular.subs(x3, 0) == sp.true
    assert singular.subs({x3: 1, x1: 0}) == sp.true
    assert singular.subs({x3: 1, x1: sp.Rational(1, 100)}) == sp.false
    assert lin.phi == sp.Matrix([x1, x2, g - c * x3 ** 2 / (m * x1 ** 2)]).applyfunc(sp.expand)


def test_no_relative_degree_raises():
    x1, x2, u = sp.symbols("x1 x2 u")
    sys = AffineSystem(sp.Matrix([x1, x2]), sp.Matrix([x2, 0]), sp.Matrix([1, 0]), x2, u, "odd")
    # y = x2 with ẋ2 = 0 never sees u.
    with pytest.raises(EmseatError, match="no relative degree"):
        relative_degree(sys)


def test_lie_derivative_order_zero_and_negative():
    x1, x2 = sp.symbols("x1 x2")
    assert lie_derivative(x1, sp.Matrix([x2, 0]), sp.Matrix([x1, x2]), 0) == x1
    with pytest.raises(ValueError):
        lie_derivative(x1, sp.Matrix([x2, 0]), sp.Matrix([x1, x2]), -1)
