"""The C printer of the embeddable controller: staged laws → C99 header, source, example.

The staged laws of :mod:`emseat_sym.embedded.lift` (the current laws) and
:mod:`emseat_sym.embedded.coil_lift` (the bias-current and voltage drives) are printed
with SymPy's C99 printer
(:class:`StructPrinter`: struct field names, one-line ternaries for ``Piecewise``, a sign
that is 0 at 0 as Eq. 46 asks) after common-subexpression elimination. The fixed C text
— file comments, the API declarations, the skeleton of the source and the example
program — lives in template files next to this module (``templates/*.in``, read with
:mod:`importlib.resources`, ``$name`` placeholders of :class:`string.Template`); this
module fills in the struct fields, the initialisers and the law bodies.

One initialiser per gain source of :data:`emseat_sym.runs.GAIN_SOURCES` is written under
its :attr:`~emseat_sym.runs.GainSource.c_initializer` name, the first one being the
default; ``EMSEAT_PARAMS_DEFAULT`` and ``EMSEAT_PARAMS_PAPER_SFC`` remain as aliases of
the derived and the paper initialiser.

``precision="single"`` prints the same laws in ``float`` for a microcontroller with a
single-precision FPU (:mod:`emseat_sym.embedded.precision`): the laws through the printer
in single precision, the fixed text translated token by token.

Examples
--------
>>> c_double(2), c_double(1e-4)
('2.0', '0.0001')
>>> wrap_comment("Reads the fields m_s, k_s of p.")
[' * Reads the fields m_s, k_s of p.']
"""

from __future__ import annotations

from importlib import resources
from string import Template
from typing import Mapping

import sympy as sp
from sympy.codegen.ast import float32, real
from sympy.printing.c import C99CodePrinter

from emseat_sym.derivation import derive
from emseat_sym.embedded.coil_lift import (bias_guard_law, check_coil_laws, coil_laws,
                                           param_defaults)
from emseat_sym.embedded.fields import (COIL_MEAS_FIELDS, COIL_MEAS_SYMBOLS, MEAS_FIELDS,
                                        MEAS_SYMBOLS, PARAM_FIELDS, PARAM_ORDER_RULES,
                                        PARAM_SYMBOLS, param_rule)
from emseat_sym.embedded.lift import EmbeddedLaw, check_lifted_laws, embedded_laws
from emseat_sym.embedded.precision import c_type, check_precision, single_precision_text
from emseat_sym.errors import CodegenError
from emseat_sym.runs import GAIN_SOURCES
from emseat_sym.symbolic.coil_control import PSI_MIN
from emseat_sym.symbolic.symbols import COIL, TS, XI

__all__ = [
    "STRICT_CFLAGS",
    "CONTROLLER_FILES",
    "EXAMPLE_MEAS",
    "EXAMPLE_ISMC_STEPS",
    "StructPrinter",
    "c_double",
    "wrap_comment",
    "law_body",
    "param_checks",
    "gap_guard",
    "bias_guard",
    "template",
    "controller_source",
]

#: Flags the controller source is required to compile cleanly with.
STRICT_CFLAGS: tuple[str, ...] = ("-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic")

#: Files of the standalone controller, relative to ``generated/controller/``.
CONTROLLER_FILES: tuple[str, ...] = ("emseat_controller.h", "emseat_controller.c",
                                     "example/main.c")

#: The example's measurement (z_s, dz_s, z_c, dz_c): seat 2 mm below and body 4 mm
#: above equilibrium, seat rising, body falling (SI units).
EXAMPLE_MEAS = (-0.002, 0.08, 0.004, -0.05)
#: ISMC samples the example runs from xi = 0 with the same measurement.
EXAMPLE_ISMC_STEPS = 3

# Template file of each controller file.
_TEMPLATES = {"emseat_controller.h": "emseat_controller.h.in",
              "emseat_controller.c": "emseat_controller.c.in",
              "example/main.c": "example_main.c.in"}

# Where each output of a law goes in C (the functions' pointer arguments).
_C_OUTPUTS = {"i_upper": "*i_upper", "i_lower": "*i_lower", "xi_next": "*xi",
              "u_upper": "*u_upper", "u_lower": "*u_lower"}

# Comment above the initialiser of each gain source; {zeta}, {wn} are the chosen design.
class StructPrinter(C99CodePrinter):
    """C99 printer with the struct's names, one-line ternaries and a zero-safe sign.

    Parameters
    ----------
    names : mapping of sympy.Symbol to str
        C name of each symbol; others print as their SymPy name.
    precision : {"double", "single"}
        The real type: ``single`` prints ``float`` maths (``sqrtf``, ``1.0F``).

    Examples
    --------
    >>> from emseat_sym.symbolic.symbols import SYM
    >>> pr = StructPrinter({SYM["x1"]: "z_s"})
    >>> pr.doprint(sp.sign(SYM["x1"]))
    'emseat_sgn_(z_s)'
    >>> pr.doprint(sp.Piecewise((SYM["x1"], SYM["x1"] > 0), (0, True)))
    '((z_s > 0.0) ? (z_s) : (0.0))'
    >>> StructPrinter({}, "single").doprint(sp.sqrt(sp.Abs(SYM["x1"])) + 0.5)
    'sqrtf(fabsf(x1)) + 0.5F'
    """

    def __init__(self, names: Mapping[sp.Symbol, str], precision: str = "double"):
        single = check_precision(precision) == "single"
        super().__init__({"order": None, **({"type_aliases": {real: float32}} if single
                                             else {})})
        self._names = dict(names)
        self._zero = "0.0F" if single else "0.0"

    def _print_Symbol(self, expr):
        return self._names.get(expr, expr.name)

    def _print_sign(self, expr):
        return f"emseat_sgn_({self._print(expr.args[0])})"

    def _print_Piecewise(self, expr):
        if expr.args[-1].cond != sp.true:
            raise CodegenError("a Piecewise without a final (expr, True) branch has no "
                               "value everywhere; cannot print it as C")
        out = self._print(expr.args[-1].expr)
        for branch in reversed(expr.args[:-1]):
            out = f"(({self._print(branch.cond)}) ? ({self._print(branch.expr)}) : ({out}))"
        return out

    def _print_Zero(self, expr):
        return self._zero


_C_NAMES = {**{s: n for n, s in MEAS_SYMBOLS.items()},
            **{s: n for n, s in COIL_MEAS_SYMBOLS.items()},
            **{s: n for n, s in PARAM_SYMBOLS.items()}, XI: "xi_k", TS: "T_s",
            COIL["h"]: "h"}


# Symbols no shared subexpression may contain: psi * (1/h) overflows where psi / h does
# not (a tiny h), and the driver's unipolar bound R i - psi/h must hold for every h > 0.
_NOT_SHARED = (COIL["h"],)


def c_double(x: float) -> str:
    """A finite float as a C ``double`` literal that reads back to the same value."""
    x = float(x)
    if x != x or x in (float("inf"), float("-inf")):
        raise CodegenError(f"parameter value {x!r} is not finite")
    text = repr(x)
    return text if any(c in text for c in ".eE") else text + ".0"


def wrap_comment(text: str, indent: str = " * ", width: int = 88) -> list:
    """Lines of a block comment holding ``text``, each at most ``width`` characters."""
    words, lines, cur = text.split(), [], ""
    for w in words:
        if cur and len(indent) + len(cur) + 1 + len(w) > width:
            lines.append(indent + cur)
            cur = w
        else:
            cur = f"{cur} {w}" if cur else w
    if cur:
        lines.append(indent + cur)
    return lines


def template(name: str) -> Template:
    """The C template ``name`` of ``templates/`` (a :class:`string.Template`)."""
    text = resources.files(__package__).joinpath("templates", name).read_text("utf-8")
    return Template(text)


def law_body(emb: EmbeddedLaw, outputs: Mapping[str, str] = _C_OUTPUTS,
             precision: str = "double") -> tuple:
    """C statements of one law: locals for what it reads, the stages, the outputs.

    ``precision`` (:data:`~emseat_sym.embedded.precision.PRECISIONS`) is the real type of
    the locals and of the printed arithmetic.

    Returns
    -------
    lines : list of str
        The statements, indented for a function body.
    needed : set of sympy.Symbol
        The symbols the law reads.
    """
    printer = StructPrinter(_C_NAMES, precision)
    real_t = c_type(precision)
    needed = set()
    for st in emb.stages:
        needed |= st.expr.free_symbols
    lines = []
    for fields, symbols, struct in ((MEAS_FIELDS, MEAS_SYMBOLS, "m"),
                                    (COIL_MEAS_FIELDS, COIL_MEAS_SYMBOLS, "c"),
                                    (PARAM_FIELDS, PARAM_SYMBOLS, "p")):
        for f in fields:
            if symbols[f.name] in needed:
                lines.append(f"    const {real_t} {f.name} = {struct}->{f.name};")
    if XI in needed:
        lines.append(f"    const {real_t} xi_k = *xi;")
    temps = sp.numbered_symbols("t", real=True)
    # Intermediates one by one; the outputs together, so that they share subexpressions.
    batches = [[st] for st in emb.stages if not st.is_output]
    batches.append([st for st in emb.stages if st.is_output])
    for batch in batches:
        replacements, reduced = sp.cse([st.expr for st in batch], symbols=temps,
                                       order="canonical", ignore=_NOT_SHARED)
        if replacements:
            lines.append("    /* shared subexpressions */")
        for sym, value in replacements:
            lines.append(f"    const {real_t} {sym.name} = {printer.doprint(value)};")
        for st, expr in zip(batch, reduced):
            lines.append(f"    /* {st.comment} */")
            value = printer.doprint(expr)
            if st.name in outputs:
                lines.append(f"    {outputs[st.name]} = {value};")
            else:
                lines.append(f"    const {real_t} {st.name} = {value};")
    return lines, needed


def _rule_text(name: str) -> str:
    rule = param_rule(name)
    if rule.startswith("in "):
        return f"{name} must be {' or '.join(rule[3:].strip('{}').split(', '))}"
    return f"{name} must be finite" + ("" if rule == "finite" else f" and {rule}")


def _rule_condition(name: str) -> str:
    """C condition of a field's rule: finite, a sign rule, or one of a set of values."""
    rule = param_rule(name)
    if rule.startswith("in "):
        values = rule[3:].strip("{}").split(", ")
        return " || ".join(f"p->{name} == {c_double(float(v))}" for v in values)
    cond = f"isfinite(p->{name})"
    if rule != "finite":
        op, bound = rule.split()
        cond += f" && p->{name} {op} {c_double(float(bound))}"
    return cond


def param_checks() -> tuple:
    """C of ``emseat_params_problem()`` and the header's list of the rules it checks.

    Every field of :data:`PARAM_FIELDS` must be finite and meet its
    :func:`~emseat_sym.embedded.fields.param_rule`; then the order relations of
    :data:`~emseat_sym.embedded.fields.PARAM_ORDER_RULES` hold. A failing check returns
    its rule as text.

    Returns
    -------
    body : str
        The checks, indented for the function body.
    doc : str
        The sign and order rules as header comment lines.

    Examples
    --------
    >>> body, doc = param_checks()
    >>> body.splitlines()[0:3]
    ['    if (!(isfinite(p->m_s) && p->m_s > 0.0)) {', '        return "m_s must be finite and > 0";', '    }']
    >>> doc.splitlines()[-1]
    ' *   z0 < gap_total'
    """
    lines = []
    for f in PARAM_FIELDS:
        lines += [f"    if (!({_rule_condition(f.name)})) {{",
                  f'        return "{_rule_text(f.name)}";', "    }"]
    for a, op, b in PARAM_ORDER_RULES:
        lines += [f"    if (!(p->{a} {op} p->{b})) {{", f'        return "{a} must be {op} {b}";',
                  "    }"]
    signs = {}
    for f in PARAM_FIELDS:
        if param_rule(f.name) != "finite":
            signs.setdefault(param_rule(f.name), []).append(f.name)
    doc = [f" *   {', '.join(names)} {rule}" for rule, names in signs.items()]
    doc += [f" *   {a} {op} {b}" for a, op, b in PARAM_ORDER_RULES]
    return "\n".join(lines), "\n".join(doc)


def gap_guard(emb: EmbeddedLaw, precision: str = "double") -> dict:
    """Template values of the gap guard: the gaps printed as the law ``emb`` prints them
    (in ``precision``).

    Returns
    -------
    dict of str to str
        ``gap_locals`` (the fields the gaps read), ``gap_upper``, ``gap_lower`` (C
        expressions of δ_u and δ_d, the latter in terms of ``delta_u``) and
        ``meas_finite`` (every measurement field finite).
    """
    printer = StructPrinter(_C_NAMES, precision)
    stages = {st.name: st for st in emb.stages}
    try:
        upper, lower = stages["delta_u"].expr, stages["delta_d"].expr
    except KeyError as exc:
        raise CodegenError(f"{emb.name}: no gap stage {exc} to guard") from exc
    needed = (upper.free_symbols | lower.free_symbols)
    locals_ = [f"        const double {f.name} = m->{f.name};" for f in MEAS_FIELDS
               if MEAS_SYMBOLS[f.name] in needed]
    locals_ += [f"        const double {f.name} = p->{f.name};" for f in PARAM_FIELDS
                if PARAM_SYMBOLS[f.name] in needed]
    finite = " && ".join(f"isfinite(m->{f.name})" for f in MEAS_FIELDS)
    return {"gap_locals": "\n".join(locals_), "gap_upper": printer.doprint(upper),
            "gap_lower": printer.doprint(lower), "meas_finite": finite}


def bias_guard(emb: EmbeddedLaw, precision: str = "double") -> str:
    """C statements of the bias drive's guard: its coefficient b as the law computes it.

    The bias law divides by b + √(…) ≥ b, and b = 2K i0 (δ_u² + δ_d²) is positive for
    valid parameters unless it underflows; the guard computes b with the same statements
    as the law (the same stages, printed alike), so the division is safe whenever b > 0.
    """
    lines, _ = law_body(bias_guard_law(emb), outputs={}, precision=precision)
    return "\n".join(lines)


def _reads(needed) -> str:
    names = ", ".join(f.name for f in PARAM_FIELDS if PARAM_SYMBOLS[f.name] in needed)
    return "\n".join(wrap_comment(f"Reads the fields {names} of p."))


def _initializer(name: str, values: Mapping[str, float], doc: str) -> list:
    text = wrap_comment(doc, indent=" *  ")
    lines = ["/** " + text[0][4:], *text[1:], " */", f"#define {name} {{ \\"]
    width = max(len(c_double(v)) for v in values.values())
    for k, f in enumerate(PARAM_FIELDS):
        sep = "," if k < len(PARAM_FIELDS) - 1 else " "
        val = c_double(values[f.name]) + sep
        lines.append(f"    {val:<{width + 1}} /* {f.name} */ \\")
    lines.append("}")
    return lines


def _initializers(derivation) -> str:
    """One initialiser per gain source, separated by blank lines."""
    c = derivation.params.control
    blocks = []
    for src in GAIN_SOURCES.values():
        doc = (src.c_doc or "Initializer with the paper's parameters and the gains "
               + src.label + ".").format(zeta=c.zeta, wn=c.wn)
        blocks.append("\n".join(_initializer(src.c_initializer,
                                             param_defaults(derivation, src.name), doc)))
    return "\n\n".join(blocks)


def _names() -> dict:
    """Template names of the initialisers: ``default_init`` and ``init_<source>``."""
    inits = {f"init_{s.name}": s.c_initializer for s in GAIN_SOURCES.values()}
    return {"default_init": next(iter(GAIN_SOURCES.values())).c_initializer, **inits}


def _field_lines(fields, refs: bool) -> str:
    width = max(len(f.name) for f in fields) + 1
    lines = []
    for f in fields:
        doc = f"{f.doc}, {f.unit}" + (f" ({f.ref})" if refs and f.ref else "")
        lines.append(f"    double {f.name + ';':<{width}} /**< {doc} */")
    return "\n".join(lines)


def _header(derivation, needed: Mapping[str, set]) -> str:
    last = len(PARAM_FIELDS) - 1
    return template(_TEMPLATES["emseat_controller.h"]).substitute(
        param_rules=param_checks()[1],
        param_fields=_field_lines(PARAM_FIELDS, refs=True),
        meas_fields=_field_lines(MEAS_FIELDS, refs=False),
        coil_meas_fields=_field_lines(COIL_MEAS_FIELDS, refs=False),
        fields_xmacro="\n".join(f"    X({f.name})" + (" \\" if k < last else "")
                                for k, f in enumerate(PARAM_FIELDS)),
        initializers=_initializers(derivation),
        psi_min=f"{PSI_MIN:g}",
        t_s_default=c_double(derivation.params.sim.dt),
        **{f"{family}_reads": _reads(syms) for family, syms in needed.items()},
        **_names())


# The lifted and checked laws of the last few derivations, by their content key and the
# laws they hold (a derivation with its laws replaced is checked again): printing both
# precisions of one derivation lifts and checks its laws once.
_CHECKED: dict = {}
_CHECKED_KEEP = 4


def _checked_laws(derivation) -> tuple:
    """The current laws and the coil drives of ``derivation``, lifted and checked."""
    key = getattr(derivation, "key", None)
    if key is not None:
        key = (key, tuple((name, str(law.i_upper), str(law.i_lower), str(law.xi_next))
                          for name, law in sorted(derivation.laws.items())))
    if key is not None and key in _CHECKED:
        return _CHECKED[key]
    emb = embedded_laws(derivation.linearization)
    check_lifted_laws(emb, derivation)
    coil = coil_laws(emb)
    check_coil_laws(coil, derivation)
    if key is not None:
        while len(_CHECKED) >= _CHECKED_KEEP:
            _CHECKED.pop(next(iter(_CHECKED)))
        _CHECKED[key] = (emb, coil)
    return emb, coil


# What the single-precision files say of themselves: their command, and a first comment.
_SINGLE_ORIGIN = ("(`emseat codegen`)", "(`emseat export mcu`)")
_SINGLE_NOTE = ("/* Single precision: every real number is a float, for a single-precision "
                "FPU such as\n * the Cortex-M4F's; the laws of `emseat codegen`'s double "
                "version, printed in float. */\n")


def _single_file(text: str) -> str:
    """A double-precision controller file in single precision, naming its origin."""
    if _SINGLE_ORIGIN[0] not in text:
        raise CodegenError("a controller template no longer names `emseat codegen`")
    return _SINGLE_NOTE + single_precision_text(text.replace(*_SINGLE_ORIGIN))


def controller_source(derivation=None, precision: str = "double") -> dict:
    """Print the standalone controller C (nothing is written).

    Parameters
    ----------
    derivation : Derivation, optional
        Supplies the linearization and the default parameters (:func:`derive` of the
        paper's parameters if omitted).
    precision : {"double", "single"}
        ``double``: what ``emseat codegen`` writes. ``single``: the same laws, guards and
        API in ``float`` (``emseat export mcu``), header and source only (the example
        prints with ``printf``, which promotes to double).

    Returns
    -------
    dict of str to str
        Text of each of :data:`CONTROLLER_FILES` (the first two for ``single``), keyed by
        its path relative to ``controller/``.

    Raises
    ------
    CodegenError
        If the staged or lifted laws do not reproduce the derivation's laws.
    """
    check_precision(precision)
    if derivation is None:
        derivation = derive()
    emb, coil = _checked_laws(derivation)
    bodies, needed = {}, {}
    for family, law in {**emb, **coil}.items():
        lines, needed[family] = law_body(law, precision=precision)
        bodies[f"{family}_body"] = "\n".join(lines)
    guards = {"param_checks": param_checks()[0],
              **gap_guard(next(iter(emb.values())), precision),
              "coil_meas_finite": " && ".join(f"isfinite(c->{f.name})"
                                              for f in COIL_MEAS_FIELDS)}
    guards.update({f"{key}_guard": bias_guard(law, precision) for key, law in coil.items()
                   if any(st.name == "b_bias" for st in law.stages)})
    source = template(_TEMPLATES["emseat_controller.c"]).substitute(**bodies, **guards,
                                                                    **_names())
    if precision == "single":
        return {name: _single_file(text) for name, text in (
            ("emseat_controller.h", _header(derivation, needed)),
            ("emseat_controller.c", source))}
    example = template(_TEMPLATES["example/main.c"]).substitute(
        meas=", ".join(c_double(v) for v in EXAMPLE_MEAS), steps=EXAMPLE_ISMC_STEPS,
        **_names())
    return {"emseat_controller.h": _header(derivation, needed),
            "emseat_controller.c": source,
            "example/main.c": example}
