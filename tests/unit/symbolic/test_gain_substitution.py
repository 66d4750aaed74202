"""Laws with symbolic gains and the substitution that puts numbers into them."""

import pytest
import sympy as sp

from emseat_sym.symbolic import laws_extra as lx
from emseat_sym.symbolic.design import integral_sliding_mode, state_feedback, state_feedback_from_gains
from emseat_sym.symbolic.laws import controller_law
from emseat_sym.symbolic.parametric import (RATIO, gains_of, law_with_gains, substitute,
                                            template_of)
from emseat_sym.symbolic.symbols import I_MAX, SYM, XI, Z


@pytest.mark.parametrize("design", [
    state_feedback(0.75, 40), state_feedback(1.3, 12.5),
    state_feedback_from_gains(1206.25, 35.0, 1206.25),
    integral_sliding_mode((-40 + 20j, -40 - 20j), 15, 500),
    lx.integral_state_feedback(0.8, 45),
    lx.boundary_layer_sliding_mode((-40 + 20j, -40 - 20j), sp.Rational(300, 19), 500,
                                   sp.Rational(3, 95)),
])
def test_each_template_gives_its_designs_law_back(design):
    t = template_of(design)
    values = gains_of(t, design)
    assert values is not None and set(values) == set(t.symbols)
    assert sp.srepr(substitute(t.law, values)) == sp.srepr(design.law)


def test_a_design_of_another_kind_has_no_template_and_a_wrong_one_no_gains():
    assert template_of(object()) is None
    sfc = template_of(state_feedback(0.75, 40))
    assert gains_of(sfc, integral_sliding_mode((-40 + 20j, -40 - 20j), 15, 500)) is None


def test_substitution_evaluates_as_a_fresh_expression():
    x, k = SYM["x1"], sp.Symbol("k", real=True)
    y = SYM["x2"]
    e = sp.Min(sp.Piecewise((sp.sqrt(sp.Abs(k * x + 2 * x)), k * x > 0), (0, True)), I_MAX)
    # a condition's canonical form follows its coefficients' signs (k y − x > 0 is
    # x − k y < 0 for k > 0)
    f = sp.Min(sp.Piecewise((sp.Abs(k * y - x), k * y - x > 0), (0, True)), I_MAX)
    for v in (sp.Integer(3), sp.Rational(-7, 2), sp.Integer(0), sp.Integer(-2)):
        assert sp.srepr(substitute(f, {k: v})) == sp.srepr(f.xreplace({k: v})), v
        assert sp.srepr(substitute(e, {k: v})) == sp.srepr(e.xreplace({k: v})), v
    # a number where a signal was: Min and Piecewise are evaluated
    assert substitute(sp.Max(-1, k * x), {x: sp.Integer(2), k: sp.Integer(5)}) == 10


@pytest.mark.parametrize("zeta, wn, ratio", [(0.75, 40, 0.5), (0.9, 25, 0.25)])
def test_a_current_law_with_gains_put_in_is_the_law_derived_with_them(zeta, wn, ratio):
    d = state_feedback(zeta, wn)
    t = template_of(d)
    law = controller_law("x", t.law, RATIO)
    put = law_with_gains(law, {**gains_of(t, d), RATIO: sp.nsimplify(ratio)})
    fresh = controller_law("x", d.law, ratio)
    for f in ("v", "force", "i_upper", "i_lower", "xi_next", "ratio"):
        assert sp.srepr(getattr(put, f)) == sp.srepr(getattr(fresh, f)), f
    assert not put.force.has(*t.symbols) and put.force.has(Z[0]) is False
    assert XI not in put.v.free_symbols


def test_float_gains_on_signals_are_put_in_as_sympy_builds_them():
    """Sums of float gains on signals, on a Min / Max and on differences of signals are
    rebuilt without SymPy's general sum and product: the same expressions."""
    x1, x2, z_c = SYM["x1"], SYM["x2"], SYM["z_c"]
    c = sp.symbols("c0:5", real=True)
    clip = sp.Max(sp.Min(x1, I_MAX), -I_MAX)
    e = c[0] * x1 + c[1] * (x2 - XI) + c[2] * z_c + c[3] * clip + c[4] * (z_c - x1)
    for numbers in ((1.25, -2.5, 3e-9, -7.0, 0.5), (0.0, 1.0, -1.0, 2.0, 4.0),
                    (-0.1, 0.0, 0.0, 0.0, -3.0), (2.0, 0.25, -0.75, 0.0, -2.0)):
        values = {q: (sp.Integer(0) if v == 0 else sp.Float(v, 17))
                  for q, v in zip(c, numbers)}
        got, want = substitute(e, values), e.xreplace(values)
        assert got == want and sp.srepr(got) == sp.srepr(want), numbers


def test_the_magnitude_and_branches_of_a_float_gain_sum_are_what_sympy_gives():
    """|F| and the branch F > 0 of a sum of float gains on signals: kept as they are
    where no sign can be proved or extracted, and where more gains are negative (or the
    signals are positive) SymPy's own evaluation."""
    x1, x2, z_c = SYM["x1"], SYM["x2"], SYM["z_c"]
    c = sp.symbols("c0:3", real=True)
    for atoms in ((x1, x2, z_c), (x1, x2, SYM["m_s"]), (SYM["k_s"], SYM["m_s"], SYM["K"])):
        f = sum(k * q for k, q in zip(c, atoms))
        # the current of the magnet that pulls: its condition's canonical form follows
        # the gains' signs
        i = sp.Piecewise((SYM["gap_total"] * sp.sqrt(sp.Abs(f) / SYM["K"]), f > 0), (0, True))
        j = sp.Piecewise((sp.Abs(f), f < 0), (0, True))
        for numbers in ((1.5, 2.5, -0.5), (-1.5, -2.5, 0.5), (1.5, -2.5, 3.0), (-2.0, -3.0, -4.0)):
            values = {q: sp.Float(v, 17) for q, v in zip(c, numbers)}
            for e in (sp.Abs(f), i, j):
                got, want = substitute(e, values), e.xreplace(values)
                assert got == want and sp.srepr(got) == sp.srepr(want), (atoms, numbers, e)


def test_the_currents_of_a_force_with_parameters_and_a_clip_are_what_sympy_gives():
    """The magnet currents of a force in the seat's parameters (positive symbols), the
    signals and a clipped term, with exact gains put in: as SymPy evaluates them."""
    x1, x2, z_c = SYM["x1"], SYM["x2"], SYM["z_c"]
    m, k = SYM["m_s"], SYM["k_s"]
    c = sp.symbols("c0:4", real=True)
    f = (c[0] * m * x1 + k * (z_c - x1) + c[1] * m * x2 + c[2] * m * XI
         + c[3] * m * sp.Min(1, sp.Max(-1, c[0] * x1 + x2)))
    g = sp.expand(f)

    def current(f):
        return sp.Min(sp.Piecewise((SYM["gap_total"] * sp.sqrt(sp.Abs(f) / SYM["K"]), f > 0),
                                   (0, True)), I_MAX)
    for numbers in ((42000, 580, 10 ** 6, 15), (-42000, -580, -10 ** 6, -15),
                    (sp.Rational(1, 3), -2, 5, sp.Rational(-7, 2)), (0, 0, 3, 0)):
        values = {q: sp.sympify(v) for q, v in zip(c, numbers)}
        for e in (sp.Abs(f), current(f), sp.Abs(g), current(g), current(-g)):
            got, want = substitute(e, values), e.xreplace(values)
            assert got == want and sp.srepr(got) == sp.srepr(want), (numbers, e)
