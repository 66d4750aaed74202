"""Tests for the SymPy → CasADi bridge: numeric agreement with lambdify, errors, scale."""

from __future__ import annotations

import math
import sys

import casadi as ca
import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from emseat_sym.backends import casadi_bridge
from emseat_sym.backends.casadi_bridge import SUPPORTED_CONSTRUCTS, to_casadi
from emseat_sym.errors import BridgeError

x, y = sp.symbols("x y", real=True)

# Generous enough for a different summation order, tight enough to catch a wrong formula.
RTOL, ATOL = 1e-12, 1e-12
EXAMPLES = settings(max_examples=40, deadline=None, database=None)


def _floats(lo: float, hi: float) -> st.SearchStrategy[float]:
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


WIDE = (-10.0, 10.0)
POSITIVE = (1e-3, 10.0)
UNIT = (-1.0, 1.0)

# (id, expression in x and y, domain of x, domain of y)
CASES = [
    ("add", x + y + 3, WIDE, WIDE),
    ("mul", 2 * x * y, WIDE, WIDE),
    ("div", x / y, WIDE, POSITIVE),
    ("neg_rational", -sp.Rational(2, 7) * x + sp.Float(0.125), WIDE, WIDE),
    ("number_symbols", sp.pi * x + sp.E - sp.GoldenRatio * y, WIDE, WIDE),
    ("pow_int", x**3 - y**2 + x**5, WIDE, WIDE),
    ("pow_neg_int", x**-1 + y**-3, POSITIVE, POSITIVE),
    ("sqrt", sp.sqrt(x), POSITIVE, WIDE),
    ("pow_neg_half", x ** sp.Rational(-1, 2), POSITIVE, WIDE),
    ("pow_rational", x ** sp.Rational(3, 2) + x ** sp.Rational(1, 3), POSITIVE, WIDE),
    ("pow_float", x**1.7, POSITIVE, WIDE),
    ("pow_symbolic", x**y, POSITIVE, (-3.0, 3.0)),
    ("exp", sp.exp(x), WIDE, WIDE),
    ("log", sp.log(x), POSITIVE, WIDE),
    ("sin", sp.sin(x), WIDE, WIDE),
    ("cos", sp.cos(x), WIDE, WIDE),
    ("tan", sp.tan(x), (-1.5, 1.5), WIDE),
    ("sinh", sp.sinh(x), WIDE, WIDE),
    ("cosh", sp.cosh(x), WIDE, WIDE),
    ("tanh", sp.tanh(x), WIDE, WIDE),
    ("asin", sp.asin(x), UNIT, WIDE),
    ("acos", sp.acos(x), UNIT, WIDE),
    ("atan", sp.atan(x), WIDE, WIDE),
    ("atan2", sp.atan2(y, x), WIDE, WIDE),
    ("sign", sp.sign(x) * y, WIDE, WIDE),
    ("abs", sp.Abs(x - y), WIDE, WIDE),
    ("min", sp.Min(x, y, sp.Rational(1, 2)), WIDE, WIDE),
    ("max", sp.Max(x, y, -sp.Rational(1, 2)), WIDE, WIDE),
    ("piecewise", sp.Piecewise((x**2, x < -1), (sp.sin(x), x <= 1), (1 - y, True)), WIDE, WIDE),
    ("lt", x < y, WIDE, WIDE),
    ("le", x <= y, WIDE, WIDE),
    ("gt", x > y, WIDE, WIDE),
    ("ge", x >= y, WIDE, WIDE),
    ("and", sp.And(x > 0, y < sp.Rational(1, 2), x < 5), WIDE, WIDE),
    ("or", sp.Or(x > 0, y > 0), WIDE, WIDE),
    ("not", sp.Not(sp.And(x > 0, y > 0)), WIDE, WIDE),
    ("piecewise_logic", sp.Piecewise((x, sp.Or(x > 2, sp.Eq(y, 0))), (y, sp.Ne(x, y)), (0, True)),
     WIDE, WIDE),
]


def _function(name: str, symbols, outputs) -> ca.Function:
    """An SX function of scalar ``symbols`` whose outputs are ``outputs`` translated."""
    args = [ca.SX.sym(s.name) for s in symbols]
    mapping = dict(zip(symbols, args))
    return ca.Function(name, args, [to_casadi(o, mapping) for o in outputs])


def _pair(expr: sp.Basic):
    """The same expression as a CasADi function and as a NumPy function."""
    f_cas = _function("f", [x, y], [expr])
    f_np = sp.lambdify((x, y), expr, "numpy")
    return (lambda a, b: float(f_cas(a, b))), (lambda a, b: float(f_np(a, b)))


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_construct_agrees_with_lambdify(case):
    _, expr, x_dom, y_dom = case
    f_cas, f_np = _pair(expr)

    @EXAMPLES
    @given(a=_floats(*x_dom), b=_floats(*y_dom))
    def check(a, b):
        expected = f_np(a, b)
        assert math.isclose(f_cas(a, b), expected, rel_tol=RTOL, abs_tol=ATOL), (a, b)

    check()


def test_equality_relationals_on_equal_arguments():
    # random floats are almost never equal, so hit Eq / Ne on purpose
    f_eq, _ = _pair(sp.Eq(x, y))
    f_ne, _ = _pair(sp.Ne(x, y))
    assert f_eq(1.5, 1.5) == 1.0 and f_eq(1.5, 2.0) == 0.0
    assert f_ne(1.5, 1.5) == 0.0 and f_ne(1.5, 2.0) == 1.0


def test_sign_of_zero_is_zero():
    f, _ = _pair(sp.sign(x) + 0 * y)
    assert f(0.0, 0.0) == 0.0
    assert f(-0.0, 0.0) == 0.0
    assert f(-3.0, 0.0) == -1.0


def test_boolean_atoms_are_one_and_zero():
    assert float(ca.evalf(to_casadi(sp.true, {}))) == 1.0
    assert float(ca.evalf(to_casadi(sp.false, {}))) == 0.0
    assert float(ca.evalf(to_casadi(sp.Integer(7), {}))) == 7.0
    assert float(ca.evalf(to_casadi(2.5, {}))) == 2.5


# A stand-in for the controller's shape: a sliding variable with sign(), a force law
# whose magnet is chosen by the force's sign, sqrt of a clamped argument, saturation.
_s = x + 2 * y
_F = -3 * x - y / 2 - 2 * sp.sign(_s) * sp.sqrt(sp.Abs(_s))
_i = sp.Piecewise(
    (sp.sqrt(sp.Max(_F, 0) / 12) * (sp.Rational(1, 100) - x / 100), _F > 0),
    (-sp.sqrt(sp.Max(-_F, 0) / 12) * (sp.Rational(1, 100) + x / 100), True),
)
COMPOSITE = sp.Min(sp.Max(_i, -sp.Rational(5, 2)), sp.Rational(5, 2)) + sp.exp(-(y**2)) * sp.cos(
    x
) + sp.atan2(y, 1 + x**2)


@EXAMPLES
@given(a=_floats(*WIDE), b=_floats(*WIDE))
def test_composite_expression_agrees_with_lambdify(a, b):
    f_cas, f_np = _COMPOSITE_PAIR
    with np.errstate(invalid="ignore"):  # numpy.select evaluates every branch
        expected = f_np(a, b)
    assert math.isclose(f_cas(a, b), expected, rel_tol=1e-10, abs_tol=1e-12)


_COMPOSITE_PAIR = _pair(COMPOSITE)


def test_composite_with_mx_symbols():
    X, Y = ca.MX.sym("x"), ca.MX.sym("y")
    expr = to_casadi(COMPOSITE, {x: X, y: Y})
    assert isinstance(expr, ca.MX)
    f_mx = ca.Function("f", [X, Y], [expr])
    f_cas, _ = _COMPOSITE_PAIR
    for a, b in [(0.3, -1.2), (-4.0, 2.0), (7.5, 0.0), (0.0, 0.0)]:
        assert float(f_mx(a, b)) == pytest.approx(f_cas(a, b), rel=1e-14, abs=1e-15)


@pytest.mark.parametrize("kind", [ca.SX, ca.MX])
def test_piecewise_untaken_nan_branch_does_not_leak(kind):
    F = sp.Symbol("F", real=True)
    Fc = kind.sym("F")
    guarded = ca.Function(
        "g", [Fc], [to_casadi(sp.Piecewise((sp.sqrt(F), F > 0), (0, True)), {F: Fc})]
    )
    assert float(guarded(-4.0)) == 0.0
    assert float(guarded(4.0)) == 2.0
    # the derivative is guarded the same way
    jac = ca.Function("j", [Fc], [ca.jacobian(guarded(Fc), Fc)])
    assert float(jac(-4.0)) == 0.0
    # ... and a branch that *is* taken still reports its NaN honestly
    honest = ca.Function(
        "h", [Fc], [to_casadi(sp.Piecewise((sp.log(F), F < 1), (0, True)), {F: Fc})]
    )
    assert math.isnan(float(honest(-1.0)))


def test_matrix_keeps_shape_and_values():
    m = sp.Matrix([[x, 1, x * y], [sp.sin(y), 2, x - y]])
    X, Y = ca.SX.sym("x"), ca.SX.sym("y")
    out = to_casadi(m, {x: X, y: Y})
    assert out.shape == (2, 3)
    got = ca.Function("m", [X, Y], [out])(0.5, 2.0).full()
    expected = np.array(sp.lambdify((x, y), m, "numpy")(0.5, 2.0), dtype=float)
    np.testing.assert_allclose(got, expected, rtol=1e-15)
    assert to_casadi(sp.Matrix([x, y]), {x: X, y: Y}).shape == (2, 1)


def test_shared_subtrees_are_translated_once(monkeypatch):
    calls = []

    def counting_sin(arg):
        calls.append(arg)
        return ca.sin(arg)

    monkeypatch.setitem(casadi_bridge._UNARY, sp.sin, counting_sin)
    shared = sp.sin(x * y)
    # One call translates every entry of a Matrix with one memo.
    f = _function("f", [x, y], [sp.Matrix([shared**2 + shared * y + sp.exp(shared),
                                           shared + 1, 2 * shared])])
    assert len(calls) == 1
    out = f(0.3, 0.7).full().ravel()
    s = math.sin(0.21)
    assert out[0] == pytest.approx(s**2 + s * 0.7 + math.exp(s), rel=1e-14)
    np.testing.assert_allclose(out[1:], [s + 1, 2 * s], rtol=1e-15)


def test_3000_term_sum_translates_without_recursion_error():
    syms = sp.symbols("a0:3000")
    expr = sp.Add(*[(k % 7 - 3) * s for k, s in enumerate(syms)])
    X = ca.SX.sym("a", len(syms))
    f = ca.Function("big", [X], [to_casadi(expr, dict(zip(syms, ca.vertsplit(X))))])
    values = np.linspace(-1.0, 1.0, 3000)
    expected = sum((k % 7 - 3) * v for k, v in enumerate(values))
    assert float(f(values)) == pytest.approx(expected, rel=1e-12, abs=1e-10)


def test_nesting_deeper_than_the_recursion_limit():
    depth = sys.getrecursionlimit() + 500
    expr = x
    for _ in range(depth):  # unevaluated, so SymPy itself does not recurse building it
        expr = sp.Add(sp.sin(expr, evaluate=False), 1, evaluate=False)
    f = _function("deep", [x], [expr])
    value = 0.3
    for _ in range(depth):
        value = math.sin(value) + 1
    assert float(f(0.3)) == pytest.approx(value, rel=1e-12)


# ----------------------------------------------------------------------------- errors


def test_unsupported_function_names_type_and_subexpression():
    with pytest.raises(BridgeError) as info:
        to_casadi(1 + sp.gamma(x + 1), {x: ca.SX.sym("x")})
    message = str(info.value)
    assert "gamma" in message and "gamma(x + 1)" in message
    assert "supported constructs" in message and "Piecewise" in message


def test_undefined_function_is_rejected():
    f = sp.Function("f")
    with pytest.raises(BridgeError, match=r"undefined function 'f'.*f\(x\)"):
        to_casadi(f(x) * 2, {x: ca.SX.sym("x")})


def test_missing_symbol_lists_provided_symbols():
    z = sp.Symbol("z_c")
    with pytest.raises(BridgeError) as info:
        to_casadi(x + y + z, {x: ca.SX.sym("x"), y: ca.SX.sym("y")})
    message = str(info.value)
    assert "'z_c'" in message and "x, y" in message
    with pytest.raises(BridgeError, match="'y'"):
        to_casadi(x * y, {x: ca.SX.sym("x")})


def test_piecewise_without_true_branch_is_rejected():
    with pytest.raises(BridgeError, match="True"):
        to_casadi(sp.Piecewise((x, x > 0), (-x, x < -1)), {x: ca.SX.sym("x")})


def test_long_offending_expression_is_truncated():
    syms = sp.symbols("q0:400")
    with pytest.raises(BridgeError) as info:
        to_casadi(sp.gamma(sp.Add(*syms)), {s: ca.SX.sym(s.name) for s in syms})
    assert "..." in str(info.value)
    assert len(str(info.value)) < 1000


@pytest.mark.parametrize(
    "bad",
    [sp.I * x, sp.nan, sp.zoo + x, sp.Derivative(sp.Function("g")(x), x)],
    ids=["imaginary", "nan", "zoo", "derivative"],
)
def test_other_unsupported_constructs(bad):
    with pytest.raises(BridgeError):
        to_casadi(bad, {x: ca.SX.sym("x")})


def test_bad_mapping_and_inputs_are_rejected():
    with pytest.raises(BridgeError, match="sympy.Symbol"):
        to_casadi(x, {"x": ca.SX.sym("x")})
    with pytest.raises(BridgeError, match="1x1"):
        to_casadi(x, {x: ca.SX.sym("x", 2)})
    with pytest.raises(BridgeError):
        to_casadi("x + 1", {x: ca.SX.sym("x")})


def test_supported_constructs_cover_the_brief():
    for name in ["Add", "Mul", "Pow", "Piecewise", "Min", "Max", "sign", "Abs", "atan2", "And",
                 "Or", "Not", "StrictLessThan", "Equality", "Unequality"]:
        assert name in SUPPORTED_CONSTRUCTS
