"""The skyhook and H2 / LQG designs are their forms with the values put in: the same
expressions as written out term by term, for the family's weights and for the
frequency-shaped force weight (one more estimate state)."""

import dataclasses

import numpy as np
import pytest
import sympy as sp

from emseat_sym.control.h2_synthesis import synthesize
from emseat_sym.control.laws import h2, skyhook
from emseat_sym.params import Params
from emseat_sym.symbolic.parametric import gains_of, kind_of, substituted_fields, template_of
from emseat_sym.symbolic.model import gaps
from emseat_sym.symbolic.symbols import I_MAX, SYM, TS, XI


def _term_by_term(params, weights):
    """The H2 law's expressions written with SymPy's arithmetic, one gain at a time."""
    d = synthesize(params, weights)
    x1, x2, z_c, dz_c = (SYM[n] for n in ("x1", "x2", "z_c", "dz_c"))
    xi_c = sp.Symbol(h2.FLOOR_INTEGRATOR, real=True)
    xh = [sp.Symbol(n, real=True) for n in h2.estimate_names(d.states)]
    y = [x2 - XI, dz_c - xi_c, x1 - z_c]

    def gain(c):
        return sp.Float(float(f"{float(c):.{h2.DIGITS}g}"), 17)

    def row(cs, qs):
        return sp.Add(*(gain(c) * q for c, q in zip(cs, qs) if c != 0.0))
    n = len(xh)
    post = np.eye(n) - d.M @ d.Cy
    force = row((-d.K @ post)[0], xh) + row((-d.K @ d.M)[0], y)
    g = gaps()   # SymPy's own Min and Max, with their search for an order
    applied = sp.Max(sp.Min(force, SYM["K"] * I_MAX ** 2 / g["lower"] ** 2),
                     -SYM["K"] * I_MAX ** 2 / g["upper"] ** 2)
    Ax, Ay = d.Ad @ post, d.Ad @ d.M
    f_t = sp.Symbol("F_t", real=True)
    w_f = 2 * sp.pi * sp.Rational(1, 10)
    states = {xi_c: xi_c + TS * w_f * (dz_c - xi_c)}
    states.update({q: (row(Ax[k], xh) + row(Ay[k], y) + gain(d.Bd[k, 0]) * f_t).subs(f_t, applied)
                   for k, q in enumerate(xh)})
    return force, applied, states


@pytest.mark.parametrize("changes, shaped", [({}, False), ({"m_s": 71.5, "k_s": 31000.0}, False),
                                             ({}, True)])
def test_the_h2_design_is_its_law_written_term_by_term(changes, shaped):
    p = Params().with_overrides(changes)
    weights = (dataclasses.replace(h2.WEIGHTS, force_hf=1e-5) if shaped else h2.WEIGHTS)
    design = h2.h2_design(p, weights)
    force, applied, states = _term_by_term(p, weights)
    assert sp.srepr(design.force) == sp.srepr(force)
    assert sp.srepr(design.applied) == sp.srepr(applied)
    assert list(design.states) == list(states)
    for q, e in states.items():
        assert sp.srepr(design.states[q]) == sp.srepr(e), q
    # the template and its values give the design back; the kind tells the layout
    t = template_of(design)
    values = gains_of(t, design)
    put = substituted_fields(dict(t.fields), values)
    assert put["states"] == design.states and put["force"] == design.force
    assert kind_of(design).count(",") == len(design.synthesis.states) - 1
    assert not put["force"].has(*t.symbols)


def test_a_design_not_made_from_the_form_has_no_gains():
    design = h2.h2_design(Params())
    assert gains_of(template_of(design), dataclasses.replace(design, gains=None)) is None


@pytest.mark.parametrize("values", [skyhook.DESIGN_VALUES, (2.1, 0.4, 0.05)])
def test_the_skyhook_design_is_its_force_expanded(values):
    design = skyhook.skyhook_design(values)
    x1, x2, z_c, dz_c = (SYM[n] for n in ("x1", "x2", "z_c", "dz_c"))
    g = skyhook.skyhook_gains(SYM["k_s"], SYM["m_s"], design.soft_hz, design.zeta_sky,
                              design.zeta_rel, design.leak_hz, pi=sp.pi)
    force = sp.expand(g["c_sky"] * (x2 - XI) + g["c_rel"] * (x2 - dz_c)
                      - g["k_soft"] * (x1 - z_c))
    assert sp.srepr(design.force) == sp.srepr(force)
    assert design.xi_next == XI + TS * g["w_f"] * (x2 - XI)
    assert gains_of(template_of(design), design) is not None
