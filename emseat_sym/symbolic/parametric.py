"""Laws with their gains as symbols, and values put into them by substitution.

A design's law for v (:mod:`emseat_sym.symbolic.design`, :mod:`emseat_sym.symbolic.laws_extra`)
has the same form for every value of its gains: v = L y_d − k1 z1 − k2 z2 (Eq. 26, 34),
the integral sliding mode's v = v_eq − ε sgn(s) − λ s (Eq. 47), and so on. The current
law built from it (Eq. 27: the linearizing force, the magnet chosen by its sign, each
current saturated) is derived once with the gains as symbols (:func:`template_of`,
:func:`law_with_gains`); a design's numbers then enter by :func:`substitute`, which
evaluates sums, products, powers and ``Piecewise`` as SymPy's constructors do but
rebuilds ``Min``, ``Max`` and relations of signals without comparing their arguments
again (that comparison is what costs when a current law is derived).

A design of another kind may bring its own template: its ``law_template()`` gives a
:class:`LawTemplate` whose ``fields`` are the design's expressions with its values as
symbols, and its ``template_values()`` those values (None when the design is not its
template at them), so that the design's expressions are the template's with the values
put in (the skyhook and the H2 / LQG laws' designs are made so).

:func:`gains_of` says whether the template gives a design's own law back exactly; a
derivation that finds it does not derives the design's law anew.

Examples
--------
>>> from emseat_sym.symbolic.design import state_feedback
>>> d = state_feedback(0.75, 40)
>>> template = template_of(d)
>>> template.names
('k1', 'k2', 'L')
>>> values = gains_of(template, d)
>>> [int(values[q]) for q in template.symbols]
[1600, 60, 1600]
>>> substitute(template.law, values) == d.law
True
"""

from __future__ import annotations

import dataclasses
import types
from dataclasses import dataclass
from typing import Callable

import sympy as sp
from sympy.core.relational import Relational
from sympy.functions.elementary.miscellaneous import MinMaxBase

from emseat_sym.symbolic.design import IsmcDesign, StateFeedbackDesign, ismc_law, sfc_law
from emseat_sym.symbolic.laws import ControllerLaw
from emseat_sym.symbolic.laws_extra import (BoundaryLayerDesign, IntegralFeedbackDesign,
                                            saturation)
from emseat_sym.symbolic.symbols import XI, Z

__all__ = ["LawTemplate", "RATIO", "LAW_FIELDS", "kind_of", "template_of", "gains_of",
           "substitute", "substituted_fields", "law_with_gains", "law_symbols"]

RATIO = sp.Symbol("_gain_ratio", real=True)
"""The target fraction y_d / z_c as a symbol in a law with symbolic gains."""


@dataclass(frozen=True)
class LawTemplate:
    """A design's law for v with its gains as symbols.

    Attributes
    ----------
    kind : str
        The design's kind (:func:`kind_of`).
    names : tuple of str
        The gains, in the order of :attr:`symbols`.
    symbols : tuple of sympy.Symbol
    law : sympy.Expr or None
        v in z1, z2, y_d, ξ and the gain symbols; None for a design whose law is not
        made from a law for v.
    fields : tuple of (str, expression) pairs
        The further attributes of the design its family's current law reads, in the
        gain symbols (an expression, or a dict of symbol to expression).
    """

    kind: str
    names: tuple
    symbols: tuple
    law: sp.Expr | None
    fields: tuple = ()

    def stand_in(self) -> types.SimpleNamespace:
        """An object with the design's attributes in the gain symbols, from which the
        family's current law derives the law with symbolic gains."""
        return types.SimpleNamespace(law=self.law, **dict(self.fields))

    def seed(self, design) -> dict:
        """``{template expression: the design's}`` of every field: what substituting
        the design's values into the template gives (for a design that is its
        template at its values)."""
        out = {} if self.law is None else {self.law: design.law}
        for name, expr in self.fields:
            if isinstance(expr, dict):
                mine = getattr(design, name)
                out.update({e: mine[q] for q, e in expr.items()})
            else:
                out[expr] = getattr(design, name)
        return out


def _sym(name: str) -> sp.Symbol:
    return sp.Symbol(f"_gain_{name}", real=True)


def _boundary_law(g) -> sp.Expr:
    parts = ismc_law(g["c0"], g["c1"], 0, g["lam"])
    return sp.expand(parts["law"]) - g["epsilon"] * saturation(parts["surface"] / g["phi"])


# design class -> (gain names, law of the gain symbols, the design's gain values)
_FORMS: dict[type, tuple[tuple, Callable, Callable]] = {
    StateFeedbackDesign: (("k1", "k2", "L"),
                          lambda g: sfc_law((g["k1"], g["k2"]), g["L"]),
                          lambda d: (*d.k, d.L)),
    IsmcDesign: (("c0", "c1", "epsilon", "lam"),
                 lambda g: ismc_law(g["c0"], g["c1"], g["epsilon"], g["lam"])["law"],
                 lambda d: (d.c0, d.c1, d.epsilon, d.lam)),
    IntegralFeedbackDesign: (("k_xi", "k1", "k2"),
                             lambda g: sp.expand(-g["k_xi"] * XI - g["k1"] * Z[0]
                                                 - g["k2"] * Z[1]),
                             lambda d: tuple(d.k)),
    BoundaryLayerDesign: (("c0", "c1", "lam", "epsilon", "phi"), _boundary_law,
                          lambda d: (d.c0, d.c1, d.lam, d.epsilon, d.phi)),
}


def kind_of(design) -> str:
    """The kind of ``design`` a template is made for: its class name, or the kind of
    the template it brings (which may tell its layout, as the H2 law's states)."""
    own = getattr(design, "law_template", None)
    return own().kind if own is not None else type(design).__name__


def template_of(design) -> LawTemplate | None:
    """The template of ``design``'s law, or None for a design of another kind."""
    own = getattr(design, "law_template", None)
    if own is not None:
        return own()
    form = _FORMS.get(type(design))
    if form is None:
        return None
    names, law, _ = form
    symbols = tuple(_sym(n) for n in names)
    return LawTemplate(type(design).__name__, names, symbols, law(dict(zip(names, symbols))))


def gains_of(template: LawTemplate, design) -> dict | None:
    """``{symbol: value}`` of ``design``'s gains, or None unless the template with them
    is the design's law exactly (a design that brings its template says so itself:
    its :meth:`template_values`, made with its expressions from the template)."""
    if kind_of(design) != template.kind:
        return None
    if getattr(design, "law_template", None) is not None:
        own = design.template_values()
        return None if own is None else dict(zip(template.symbols, own))
    form = _FORMS.get(type(design))
    if form is None:
        return None
    values = dict(zip(template.symbols, (sp.sympify(v) for v in form[2](design))))
    return values if substitute(template.law, values) == design.law else None


def _kept_as_is(old, new) -> bool:
    """Whether an argument rebuilt from ``old`` as ``new`` leaves its Min, Max or
    relation as it is: it is ``old`` itself, or it still depends on a signal (the
    comparisons evaluation would try cannot decide then)."""
    return new == old or (bool(new.free_symbols) and not new.is_Number)


_KEPT = (MinMaxBase, Relational)


def _scaled_atom(c, q) -> bool:
    """Whether ``c * q`` is a float gain on a signal or a Min / Max, which SymPy's
    product keeps as ``Mul(c, q)`` (a finite float other than 0 and ±1 first)."""
    return (isinstance(c, sp.Float) and c.is_finite is not False and c not in (0, 1, -1)
            and (q.is_Symbol or isinstance(q, MinMaxBase)) and q.is_commutative)


def _gain_times(c, q):
    """``c * q`` for a float gain ``c`` on a signal, a Min / Max or a sum of those with
    integer weights, as SymPy builds it (a gain times a sum is distributed), without its
    general product; None where it is not of that kind. A zero gain gives 0."""
    if c is sp.S.Zero and (q.is_Symbol or q.is_Add or isinstance(q, MinMaxBase)):
        return sp.S.Zero
    if _scaled_atom(c, q):
        return sp.Mul._from_args((c, q))
    if q.is_Add:
        terms = []
        for t in q.args:
            k, a = t.as_coeff_Mul()
            if not (k.is_Integer and (a.is_Symbol or isinstance(a, MinMaxBase))):
                return None
            terms.append(sp.Mul._from_args((c * k, a)) if _scaled_atom(c * k, a) else None)
        return None if None in terms else _float_sum(terms)
    return None


def _float_sum(args):
    """``Add(*args)`` of float gains on distinct signals (or Min / Max) and sums of
    those, as SymPy's sum builds it (nested sums flattened, terms in its canonical
    order), without its general term collection; None where the terms are of another
    kind or two are on the same signal."""
    from sympy.core.add import _addsort
    terms, seen = [], set()
    for a in args:
        if a is sp.S.Zero:
            continue
        for t in (a.args if a.is_Add else (a,)):
            if not (t.is_Mul and len(t.args) == 2 and _scaled_atom(*t.args)):
                return None
            if t.args[1] in seen:
                return None
            seen.add(t.args[1])
            terms.append(t)
    if len(terms) < 2:
        return None
    _addsort(terms)
    return sp.Add._from_args(terms)


def _real_finite(e) -> bool:
    """Whether ``e`` is seen to be real and finite from its form: numbers, real finite
    symbols, and sums, products, Min and Max of those."""
    if e.is_Number:
        return e.is_finite is True
    if e.is_Symbol:
        return e.is_extended_real is True and e.is_finite is True
    if e.is_Add or e.is_Mul or isinstance(e, MinMaxBase):
        return all(_real_finite(a) for a in e.args)
    return False


def _of_unknown_sign(term) -> bool:
    """Whether ``term`` is a number, positive symbols and one real signal of no known
    sign: a product whose sign and zero SymPy cannot tell."""
    signals = 0
    for f in (term.args if term.is_Mul else (term,)):
        if f.is_Number or (f.is_Symbol and f.is_extended_positive):
            continue
        if not (f.is_Symbol and f.is_extended_real and f.is_extended_positive is None
                and f.is_extended_negative is None and f.is_zero is None):
            return False
        signals += 1
    return signals == 1


def _of_no_sign(arg) -> bool:
    """Whether ``arg`` is a sum, with no number term, of real finite terms (no sum among
    their factors), one of them at least of unknown sign (:func:`_of_unknown_sign`), with
    fewer terms led by a negative number than others: SymPy can prove no sign of it, nor
    that it is zero, and extracts none (its canonical forms keep it as it is)."""
    if not arg.is_Add or arg.args[0].is_Number:
        return False
    negative, unknown = 0, False
    for t in arg.args:
        # (a sum as a factor may carry a sign SymPy's signsimp moves out of it)
        if not _real_finite(t) or (t.is_Mul and any(f.is_Add for f in t.args)):
            return False
        negative += bool(t.is_Mul and t.args[0].is_Number and t.args[0] < 0)
        unknown = unknown or _of_unknown_sign(t)
    return unknown and 2 * negative < len(arg.args)


def _abs_as_is(arg):
    """``Abs(arg)`` as SymPy's ``Abs`` gives it for an ``arg`` of no sign
    (:func:`_of_no_sign`): unevaluated (its evaluation would ask every term's sign and
    find none); None for any other argument."""
    return sp.Abs(arg, evaluate=False) if _of_no_sign(arg) else None


def _branch_as_is(pairs):
    """``Piecewise((e, F > 0), (0, True))`` (or F < 0) as SymPy's ``Piecewise`` gives
    it for an F of no sign (:func:`_of_no_sign`): its canonical condition is F > 0
    itself; None for any other form."""
    if len(pairs) != 2 or pairs[1].cond is not sp.true or pairs[1].expr != 0:
        return None
    e, cond = pairs[0].args
    if (type(cond) not in (sp.StrictGreaterThan, sp.StrictLessThan) or cond.rhs != 0
            or isinstance(e, sp.Piecewise) or not _of_no_sign(cond.lhs)):
        return None
    return sp.Piecewise(*pairs, evaluate=False)


def substitute(expr, values: dict, memo: dict | None = None):
    """``expr`` with the symbols of ``values`` replaced, evaluated as it is rebuilt.

    Sums, products, powers, functions and ``Piecewise`` (which puts its conditions in
    a canonical form, by the signs of their coefficients) are evaluated by their
    constructors as in a fresh derivation; a ``Min``, ``Max`` or relation whose changed
    arguments still depend on the signals is rebuilt without evaluation, which would
    compare arguments that cannot be compared and leave them as they are.
    """
    memo = {} if memo is None else memo
    expr = sp.sympify(expr)
    if expr in memo:
        return memo[expr]
    if not expr.args:
        out = values.get(expr, expr)
    else:
        args = tuple(substitute(a, values, memo) for a in expr.args)
        if args == expr.args:
            out = expr
        elif isinstance(expr, _KEPT) and all(map(_kept_as_is, expr.args, args)):
            out = expr.func(*args, evaluate=False)
        else:
            fast = (_gain_times(*args) if expr.is_Mul and len(args) == 2 else
                    _float_sum(args) if expr.is_Add else
                    _abs_as_is(args[0]) if isinstance(expr, sp.Abs) else
                    _branch_as_is(args) if isinstance(expr, sp.Piecewise) else None)
            out = expr.func(*args) if fast is None else fast
    memo[expr] = out
    return out


LAW_FIELDS = ("v", "force", "i_upper", "i_lower", "xi_next", "ratio")
"""The expression fields of a :class:`~emseat_sym.symbolic.laws.ControllerLaw` (its
further ``states`` beside them)."""


def substituted_fields(fields: dict, values: dict, memo: dict | None = None) -> dict:
    """:func:`substitute` of each value of ``fields`` (an expression, or a dict of
    symbol to expression: its values), with one ``memo``."""
    memo = {} if memo is None else memo
    return {name: ({q: substitute(e, values, memo) for q, e in expr.items()}
                   if isinstance(expr, dict) else substitute(expr, values, memo))
            for name, expr in fields.items()}


def law_symbols(law: ControllerLaw) -> set:
    """The symbols of every expression of ``law`` (its further states' included)."""
    out = set()
    for e in (*(getattr(law, f) for f in LAW_FIELDS), *law.states.values()):
        out |= sp.sympify(e).free_symbols
    return out


def law_with_gains(law: ControllerLaw, values: dict, memo: dict | None = None) -> ControllerLaw:
    """A current law with symbolic gains (``values``: symbol → number, the target fraction
    under :data:`RATIO` among them) at those values. ``memo`` may hold what parts of it
    are at these values already (:meth:`LawTemplate.seed`)."""
    fields = {f: getattr(law, f) for f in LAW_FIELDS}
    if law.states:
        fields["states"] = dict(law.states)
    return dataclasses.replace(law, **substituted_fields(fields, values, memo))
