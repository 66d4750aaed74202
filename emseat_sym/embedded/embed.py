"""Stage 5 — embed: the derived current laws as standalone C99; the committed generated/ tree.

The controller that runs on the seat's microcontroller is printed from the same SymPy
expressions the simulation uses (:class:`~emseat_sym.symbolic.design.ControllerLaw`), with SymPy's
C99 printer and common-subexpression elimination. The design results (gains k1, k2, L,
surface coefficients c0, c1, reaching-law gains ε, λ and the target ratio) are lifted out
of the expressions into a documented parameter struct, so an embedded engineer can
re-tune the occupant mass or a gain without regenerating code; the derived values are the
struct's defaults.

Lifting is checked, not trusted. The laws are rebuilt with the gains as symbols through
the same design functions (:func:`~emseat_sym.symbolic.design.controller_law`,
:func:`~emseat_sym.symbolic.design.required_force`), printed in stages that follow the paper
(y_d, e, s → v (Eq. 26 / 47) → F (Eq. 24) → currents (Eq. 27)), and before anything is
written two identities are verified symbolically: the stages compose to the lifted law,
and the lifted law with the default gains *is* the derivation's law. A failure raises
:class:`~emseat_sym.errors.CodegenError`.

:func:`write_generated` (the ``emseat codegen`` command) writes::

    controller/emseat_controller.h    API, parameter struct, defaults
    controller/emseat_controller.c    the two current laws
    controller/example/main.c         a tiny program that calls them
    closed_loop/{law}_closed_loop.c/.h  CasADi C of each closed loop (ode, controller,
                                        step, whole run)
    manifest.json                     SHA-256 of every file, tool versions, parameters

Every file is written atomically (temporary file + ``os.replace``) and the output is
byte-for-byte deterministic for given parameters and SymPy / CasADi versions.

Examples
--------
>>> src = controller_source()                                    # doctest: +SKIP
>>> sorted(src)                                                  # doctest: +SKIP
['emseat_controller.c', 'emseat_controller.h', 'example/main.c']
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

import sympy as sp
from sympy.printing.c import C99CodePrinter

from emseat_sym._atomic import atomic_write_bytes
from emseat_sym.symbolic.design import ismc_law, sfc_law
from emseat_sym.symbolic.laws import ControllerLaw, controller_law, required_force
from emseat_sym.symbolic.symbols import I_MAX, TS, V, XI, YD, Z
from emseat_sym.errors import CodegenError
from emseat_sym.symbolic.linearize import Linearization, feedback_linearize
from emseat_sym.symbolic.model import SYM, gaps, seat_subsystem
from emseat_sym.params import Params

__all__ = [
    "CField",
    "PARAM_FIELDS",
    "MEAS_FIELDS",
    "GAIN_SYMBOLS",
    "STRICT_CFLAGS",
    "CONTROLLER_FILES",
    "CLOSED_LOOP_LAWS",
    "EXAMPLE_MEAS",
    "EXAMPLE_ISMC_STEPS",
    "Stage",
    "EmbeddedLaw",
    "embedded_laws",
    "param_defaults",
    "controller_source",
    "write_generated",
]

#: Flags the controller source is required to compile cleanly with (issue 4).
STRICT_CFLAGS: tuple[str, ...] = ("-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic")

#: Files of the standalone controller, relative to ``generated/controller/``.
CONTROLLER_FILES: tuple[str, ...] = ("emseat_controller.h", "emseat_controller.c",
                                     "example/main.c")

#: Laws whose CasADi closed loop is written to ``generated/closed_loop/``.
CLOSED_LOOP_LAWS: tuple[str, ...] = ("passive", "sfc", "sfc_derived", "ismc")

_MANIFEST = "manifest.json"


@dataclass(frozen=True)
class CField:
    """One ``double`` field of a generated C struct.

    Attributes
    ----------
    name : str
        C field name (the paper's symbol).
    unit : str
        SI unit, ``1`` for a pure number.
    doc : str
        What it is.
    ref : str
        Where it comes from in the paper.
    """

    name: str
    unit: str
    doc: str
    ref: str


#: Fields of ``emseat_params_t``, in struct order.
PARAM_FIELDS: tuple[CField, ...] = (
    CField("m_s", "kg", "seat and occupant mass", "Table 1"),
    CField("k_s", "N/m", "seat suspension stiffness", "Table 1"),
    CField("c_s", "N s/m", "seat suspension damping", "Table 1"),
    CField("K", "N m^2/A^2", "magnet coefficient K = mu0 N^2 S / 4", "Eq. 7"),
    CField("z0", "m", "gap of the upper magnet at static equilibrium", "Eq. 10"),
    CField("gap_total", "m", "distance between the two magnet faces", "Eq. 11"),
    CField("i_max", "A", "coil current limit", "Sec. 5.2"),
    CField("ratio", "1", "target seat displacement per body displacement, y_d = ratio z_c",
           "Sec. 4.2"),
    CField("k1", "1/s^2", "state-feedback gain on z1 = z_s", "Eq. 26, 31"),
    CField("k2", "1/s", "state-feedback gain on z2 = dz_s", "Eq. 26, 31"),
    CField("L", "1/s^2", "state-feedback prefilter (unit static gain)", "Eq. 32-33"),
    CField("c0", "1/s^2", "sliding-surface coefficient of the error integral", "Eq. 36, 42"),
    CField("c1", "1/s", "sliding-surface coefficient of z1", "Eq. 36, 42"),
    CField("epsilon", "m/s^2", "reaching-law switching gain", "Eq. 45"),
    CField("lam", "1/s", "reaching-law proportional gain lambda", "Eq. 45"),
)

#: Fields of ``emseat_meas_t``, in struct order.
MEAS_FIELDS: tuple[CField, ...] = (
    CField("z_s", "m", "seat displacement (x1)", "Eq. 12"),
    CField("dz_s", "m/s", "seat velocity (x2)", "Eq. 12"),
    CField("z_c", "m", "body displacement", "Eq. 10"),
    CField("dz_c", "m/s", "body velocity", "Eq. 13"),
)

#: The design results as symbols; the values live in the C parameter struct.
GAIN_SYMBOLS: Mapping[str, sp.Symbol] = {
    n: sp.Symbol(n, real=True) for n in ("ratio", "k1", "k2", "L", "c0", "c1", "epsilon",
                                         "lam")
}

_PHYSICAL = {"m_s": SYM["m_s"], "k_s": SYM["k_s"], "c_s": SYM["c_s"], "K": SYM["K"],
             "z0": SYM["z0"], "gap_total": SYM["gap_total"], "i_max": I_MAX}
_PARAM_SYMBOLS = {**_PHYSICAL, **GAIN_SYMBOLS}
_MEAS_SYMBOLS = {"z_s": SYM["x1"], "dz_s": SYM["x2"], "z_c": SYM["z_c"],
                 "dz_c": SYM["dz_c"]}

# Names of the intermediate quantities of the staged laws.
_YD, _E, _S, _F, _DU, _DD = (sp.Symbol(n, real=True)
                             for n in ("y_d", "e", "s", "F", "delta_u", "delta_d"))
_OUTPUTS = ("i_upper", "i_lower", "xi_next")


# --------------------------------------------------------------------------- the laws
@dataclass(frozen=True)
class Stage:
    """One assignment of a staged law.

    Attributes
    ----------
    target : sympy.Symbol
        The quantity computed (a local in C), or an output name.
    expr : sympy.Expr
        Its value in the measured inputs, parameters and earlier targets.
    comment : str
        What it is, with unit and equation.
    """

    target: sp.Symbol
    expr: sp.Expr
    comment: str


@dataclass(frozen=True)
class EmbeddedLaw:
    """A current law with the gains as symbols, in the stages the C follows.

    Attributes
    ----------
    name : {"sfc", "ismc"}
    law : ControllerLaw
        The law rebuilt with :data:`GAIN_SYMBOLS` by the design functions.
    stages : tuple of Stage
        Intermediates then the outputs ``i_upper``, ``i_lower`` (and ``xi_next``).
    """

    name: str
    law: ControllerLaw
    stages: tuple

    def outputs(self) -> dict:
        """The stages composed into the output expressions (name → expression)."""
        env: dict = {}
        out = {}
        for st in self.stages:
            value = st.expr.xreplace(env)
            if st.target.name in _OUTPUTS:
                out[st.target.name] = value
            else:
                env[st.target] = value
        return out


def _same(a, b) -> bool:
    """Structural equality, else a zero difference after expansion / simplification."""
    a, b = sp.sympify(a), sp.sympify(b)
    if a == b:
        return True
    diff = sp.expand(a - b)
    return diff == 0 or sp.simplify(diff) == 0


def _require_same(what: str, a, b) -> None:
    if not _same(a, b):
        raise CodegenError(f"embedded {what} does not reproduce the derived law:\n"
                           f"  staged:  {a}\n  derived: {b}")


def _current_stages(law: ControllerLaw, lin: Linearization) -> list:
    """Gaps, F (Eq. 24) and the currents (Eq. 27) of a law, with named intermediates."""
    g = gaps()
    # The lower gap first: it contains the upper one's terms (δ_d = gap_total − δ_u).
    names = ((law.force, _F), (g["lower"], _DD), (g["upper"], _DU))
    i_up, i_lo = law.i_upper, law.i_lower
    for expr, sym in names:
        i_up, i_lo = i_up.subs(expr, sym), i_lo.subs(expr, sym)
    leftover = {SYM["x1"], SYM["z_c"], SYM["dz_c"], SYM["x2"], XI}
    if (i_up.free_symbols | i_lo.free_symbols) & leftover:
        raise CodegenError(f"{law.name}: the force or a gap does not appear as one term in "
                           "the current law; cannot stage it")
    return [
        Stage(_F, required_force(lin, V),
              "required magnet force, N, positive pulling the seat down (Eq. 24)"),
        Stage(_DU, g["upper"], "gap of the upper magnet, m (Eq. 10)"),
        Stage(_DD, SYM["gap_total"] - _DU, "gap of the lower magnet, m (Eq. 11)"),
        Stage(sp.Symbol("i_upper"), i_up,
              "upper-magnet current, A: on for F < 0 (Eq. 27)"),
        Stage(sp.Symbol("i_lower"), i_lo,
              "lower-magnet current, A: on for F > 0 (Eq. 27)"),
    ]


def _sfc(lin: Linearization) -> EmbeddedLaw:
    g = GAIN_SYMBOLS
    v_law = sfc_law((g["k1"], g["k2"]), g["L"])      # Eq. 26 with v_c = y_d
    law = controller_law("sfc", v_law, g["ratio"], lin)
    stages = [
        Stage(_YD, g["ratio"] * SYM["z_c"], "target seat displacement, m (Sec. 4.2)"),
        Stage(V, v_law.xreplace({YD: _YD, Z[0]: SYM["x1"], Z[1]: SYM["x2"]}),
              "new input of the linearized seat, m/s^2 (Eq. 26)"),
        *_current_stages(law, lin),
    ]
    return EmbeddedLaw("sfc", law, tuple(stages))


def _ismc(lin: Linearization) -> EmbeddedLaw:
    g = GAIN_SYMBOLS
    c0, c1, eps, lam = g["c0"], g["c1"], g["epsilon"], g["lam"]
    parts = ismc_law(c0, c1, eps, lam)                  # Eq. 35–47, gains as symbols
    e, surface = parts["error"], parts["surface"]
    law = controller_law("ismc", parts["law"], g["ratio"], lin, integral=True)
    sgn = sp.Symbol("sgn_s")
    # The same law with e and s kept as names, as the paper writes Eq. 47.
    rate_named = c1 * Z[1] + V + c0 * _E
    v_named = sp.solve(sp.Eq(rate_named, -eps * sgn - lam * _S), V)[0]
    x = {Z[0]: SYM["x1"], Z[1]: SYM["x2"], YD: _YD}
    stages = [
        Stage(_YD, g["ratio"] * SYM["z_c"], "target seat displacement, m (Sec. 4.2)"),
        Stage(_E, e.xreplace(x), "tracking error, m (Eq. 35)"),
        Stage(_S, surface.xreplace(x), "sliding surface, m/s (Eq. 36)"),
        Stage(V, v_named.xreplace(x).subs(sgn, sp.sign(_S)),
              "new input of the linearized seat, m/s^2 (Eq. 47)"),
        *_current_stages(law, lin),
        Stage(sp.Symbol("xi_next"), XI + TS * _E,
              "error integral after one sample period, m s (forward Euler of Eq. 36)"),
    ]
    return EmbeddedLaw("ismc", law, tuple(stages))


def embedded_laws(lin: Linearization | None = None) -> dict:
    """The SFC and ISMC laws with symbolic gains, staged for printing, and checked.

    Parameters
    ----------
    lin : Linearization, optional
        The seat's linearization with the lower magnet (derived if omitted).

    Returns
    -------
    dict of str to EmbeddedLaw
        ``{"sfc": …, "ismc": …}``.

    Raises
    ------
    CodegenError
        If the composed stages differ from the law the design functions build.
    """
    lin = feedback_linearize(seat_subsystem("lower")) if lin is None else lin
    laws = {"sfc": _sfc(lin), "ismc": _ismc(lin)}
    for name, emb in laws.items():
        out = emb.outputs()
        for key in ("i_upper", "i_lower", "xi_next"):
            expected = getattr(emb.law, key)
            staged = out.get(key, XI)  # a law without an integral leaves xi unchanged
            _require_same(f"{name}.{key}", staged, expected)
    return laws


def param_defaults(derivation, sfc: str = "derived") -> dict:
    """Values of :data:`PARAM_FIELDS` for a derivation.

    Parameters
    ----------
    derivation : Derivation
        From :func:`emseat_sym.derivation.derive`.
    sfc : {"derived", "paper"}
        Which state-feedback gains: derived from ζ, ωn (default) or printed in Eq. 34.

    Returns
    -------
    dict of str to float
        In :data:`PARAM_FIELDS` order.
    """
    if sfc not in ("derived", "paper"):
        raise CodegenError(f"sfc = {sfc!r} is not allowed; choose one of derived, paper")
    p = derivation.params
    design = derivation.derived if sfc == "derived" else derivation.paper
    sm = derivation.ismc
    values = {
        "m_s": p.vehicle.m_s, "k_s": p.vehicle.k_s, "c_s": p.vehicle.c_s, "K": p.magnet.K,
        "z0": p.magnet.z0, "gap_total": p.magnet.gap_total, "i_max": p.magnet.i_max,
        "ratio": derivation.laws["ismc"].ratio,
        "k1": design.k[0], "k2": design.k[1], "L": design.L,
        "c0": sm.c0, "c1": sm.c1, "epsilon": sm.epsilon, "lam": sm.lam,
    }
    return {f.name: float(values[f.name]) for f in PARAM_FIELDS}


def _check_against_derivation(emb: Mapping[str, EmbeddedLaw], derivation) -> None:
    """The lifted laws with the default gains must be the derivation's laws."""
    pairs = (("sfc_derived", "sfc", "derived"), ("sfc", "sfc", "paper"),
             ("ismc", "ismc", "derived"))
    d = derivation
    for law_name, emb_name, which in pairs:
        sm, design = d.ismc, (d.derived if which == "derived" else d.paper)
        subs = {GAIN_SYMBOLS["ratio"]: d.laws[law_name].ratio,
                GAIN_SYMBOLS["k1"]: design.k[0], GAIN_SYMBOLS["k2"]: design.k[1],
                GAIN_SYMBOLS["L"]: design.L, GAIN_SYMBOLS["c0"]: sm.c0,
                GAIN_SYMBOLS["c1"]: sm.c1, GAIN_SYMBOLS["epsilon"]: sm.epsilon,
                GAIN_SYMBOLS["lam"]: sm.lam}
        lifted, derived = emb[emb_name].law, d.laws[law_name]
        for key in ("force", "i_upper", "i_lower", "xi_next"):
            _require_same(f"{law_name}.{key} (lifted gains)",
                          getattr(lifted, key).subs(subs), getattr(derived, key))


# --------------------------------------------------------------------------- C printing
class _Printer(C99CodePrinter):
    """C99 printer with the struct's names, one-line ternaries and a zero-safe sign."""

    def __init__(self, names: Mapping[sp.Symbol, str]):
        super().__init__({"order": None})
        self._names = dict(names)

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
        return "0.0"


_C_NAMES = {**{s: n for n, s in _MEAS_SYMBOLS.items()}, **{s: n for n, s in
                                                           _PARAM_SYMBOLS.items()},
            XI: "xi_k", TS: "T_s"}


def _c_double(x: float) -> str:
    x = float(x)
    if x != x or x in (float("inf"), float("-inf")):
        raise CodegenError(f"parameter value {x!r} is not finite")
    text = repr(x)
    return text if any(c in text for c in ".eE") else text + ".0"


def _body(emb: EmbeddedLaw, outputs: Mapping[str, str]) -> list:
    """C statements of one law: locals for what it reads, the stages, the outputs."""
    printer = _Printer(_C_NAMES)
    needed = set()
    for st in emb.stages:
        needed |= st.expr.free_symbols
    lines = []
    for f in MEAS_FIELDS:
        if _MEAS_SYMBOLS[f.name] in needed:
            lines.append(f"    const double {f.name} = m->{f.name};")
    for f in PARAM_FIELDS:
        if _PARAM_SYMBOLS[f.name] in needed:
            lines.append(f"    const double {f.name} = p->{f.name};")
    if XI in needed:
        lines.append("    const double xi_k = *xi;")
    temps = sp.numbered_symbols("t", real=True)
    # Intermediates one by one; the outputs together, so that they share subexpressions.
    batches, outs = [], []
    for st in emb.stages:
        if st.target.name in _OUTPUTS:
            outs.append(st)
        else:
            batches.append([st])
    batches.append(outs)
    for batch in batches:
        replacements, reduced = sp.cse([st.expr for st in batch], symbols=temps,
                                       order="canonical")
        if replacements:
            lines.append("    /* shared subexpressions */")
        for sym, value in replacements:
            lines.append(f"    const double {sym.name} = {printer.doprint(value)};")
        for st, expr in zip(batch, reduced):
            lines.append(f"    /* {st.comment} */")
            value = printer.doprint(expr)
            if st.target.name in outputs:
                lines.append(f"    {outputs[st.target.name]} = {value};")
            else:
                lines.append(f"    const double {st.target.name} = {value};")
    return lines, needed


def _uses(needed) -> str:
    names = [f.name for f in PARAM_FIELDS if _PARAM_SYMBOLS[f.name] in needed]
    return ", ".join(names)


def _wrap_comment(text: str, indent: str = " * ", width: int = 88) -> list:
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


_HEADER_TOP = """\
/*
 * emseat_controller.h - sampled current laws of the electromagnetic active seat
 * suspension: state feedback (Eq. 26-34) and integral sliding mode (Eq. 35-47), each
 * turned into the two coil currents by the linearizing law (Eq. 24, 27).
 *
 * GENERATED by emseat_sym (`emseat codegen`) from the derived SymPy expressions; do
 * not edit, regenerate. generated/manifest.json records the SHA-256 of this file, the
 * tool versions and the parameters behind the defaults below.
 *
 * C99. No dynamic allocation, no recursion, no global or static mutable state: every
 * function is reentrant and touches only its arguments. Link with -lm.
 *
 * Conventions (SI units): displacements are positive upward, measured from static
 * equilibrium. The magnet force F is positive when it pulls the seat down (lower
 * magnet, gap delta_d = gap_total - delta_u) and negative when it pulls it up (upper
 * magnet, gap delta_u = z0 + z_c - z_s), Eq. 10-11. Only the magnet selected by the
 * sign of F carries current; at F = 0 both are off. Each current is
 * min(delta * sqrt(|F| / K), i_max) (Eq. 27). The laws assume
 * 0 < delta_u < gap_total (the armature between the magnets).
 */
#ifndef EMSEAT_CONTROLLER_H
#define EMSEAT_CONTROLLER_H

#ifdef __cplusplus
extern "C" {
#endif
"""

_HEADER_BOTTOM = """\
#ifdef __cplusplus
}
#endif

#endif /* EMSEAT_CONTROLLER_H */
"""


def _initializer(name: str, values: Mapping[str, float], doc: str) -> list:
    text = _wrap_comment(doc, indent=" *  ")
    lines = ["/** " + text[0][4:], *text[1:], " */", f"#define {name} {{ \\"]
    width = max(len(_c_double(v)) for v in values.values())
    for k, f in enumerate(PARAM_FIELDS):
        sep = "," if k < len(PARAM_FIELDS) - 1 else " "
        val = _c_double(values[f.name]) + sep
        lines.append(f"    {val:<{width + 1}} /* {f.name} */ \\")
    lines.append("}")
    return lines


def _header(derivation, sfc_needed, ismc_needed) -> str:
    fw = max(len(f.name) for f in PARAM_FIELDS) + 1
    lines = [_HEADER_TOP, "/** Parameters and gains of both laws (SI units). */",
             "typedef struct emseat_params {"]
    for f in PARAM_FIELDS:
        lines.append(f"    double {f.name + ';':<{fw}} /**< {f.doc}, {f.unit} ({f.ref}) */")
    lines += ["} emseat_params_t;", "",
              "/** Measured motion, sampled at the start of each control period. */",
              "typedef struct emseat_meas {"]
    mw = max(len(f.name) for f in MEAS_FIELDS) + 1
    for f in MEAS_FIELDS:
        lines.append(f"    double {f.name + ';':<{mw}} /**< {f.doc}, {f.unit} */")
    lines += ["} emseat_meas_t;", "",
              "/** X-macro over the fields of emseat_params_t, in order (for logging,",
              " *  serialising or reading parameters). */",
              "#define EMSEAT_PARAMS_FIELDS(X) \\"]
    for k, f in enumerate(PARAM_FIELDS):
        tail = " \\" if k < len(PARAM_FIELDS) - 1 else ""
        lines.append(f"    X({f.name}){tail}")
    lines.append("")
    p = derivation.params
    lines += _initializer(
        "EMSEAT_PARAMS_DEFAULT", param_defaults(derivation, "derived"),
        f"Initializer with the paper's parameters and the derived gains (state feedback "
        f"from zeta = {p.control.zeta:g}, wn = {p.control.wn:g} rad/s, Eq. 30-33).")
    lines.append("")
    lines += _initializer(
        "EMSEAT_PARAMS_PAPER_SFC", param_defaults(derivation, "paper"),
        "The same with the state-feedback gains printed in the paper (Eq. 34).")
    lines += ["", "/** Sample period the defaults were designed and simulated with, s. */",
              f"#define EMSEAT_T_S_DEFAULT {_c_double(p.sim.dt)}", "",
              "/** EMSEAT_PARAMS_DEFAULT as a value (for C++ or run-time initialisation). */",
              "emseat_params_t emseat_params_default(void);", "",
              "/** EMSEAT_PARAMS_PAPER_SFC as a value. */",
              "emseat_params_t emseat_params_paper_sfc(void);", ""]
    lines += [
        "/**",
        " * State-feedback current law: v = L y_d - k1 z_s - k2 dz_s with y_d = ratio z_c",
        " * (Eq. 26), then F (Eq. 24) and the currents (Eq. 27).",
        " *",
        *_wrap_comment(f"Reads the fields {_uses(sfc_needed)} of p."),
        " *",
        " * @param p        parameters and gains",
        " * @param m        measured seat and body motion",
        " * @param i_upper  out: upper-magnet current, A",
        " * @param i_lower  out: lower-magnet current, A",
        " * @return the magnet force the law asks for before saturation, N",
        " *         (positive pulling the seat down)",
        " */",
        "double emseat_sfc_currents(const emseat_params_t *p, const emseat_meas_t *m,",
        "                           double *i_upper, double *i_lower);",
        "",
        "/**",
        " * One sample of the integral sliding-mode law: e = z_s - y_d (Eq. 35),",
        " * s = c1 z_s + dz_s + c0 xi (Eq. 36), v = -c1 dz_s - c0 e - epsilon sgn(s) -",
        " * lam s (Eq. 47) with sgn(0) = 0 (Eq. 46), then F (Eq. 24) and the currents",
        " * (Eq. 27). The error integral advances by forward Euler: xi += T_s e.",
        " *",
        *_wrap_comment(f"Reads the fields {_uses(ismc_needed)} of p."),
        " *",
        " * @param p        parameters and gains",
        " * @param m        measured seat and body motion",
        " * @param T_s      sample period, s (> 0)",
        " * @param xi       in: error integral at this sample, out: at the next, m s",
        " *                 (start at 0)",
        " * @param i_upper  out: upper-magnet current, A",
        " * @param i_lower  out: lower-magnet current, A",
        " * @return the magnet force the law asks for before saturation, N",
        " *         (positive pulling the seat down)",
        " */",
        "double emseat_ismc_step(const emseat_params_t *p, const emseat_meas_t *m, "
        "double T_s,",
        "                        double *xi, double *i_upper, double *i_lower);",
        "",
        _HEADER_BOTTOM,
    ]
    return "\n".join(lines)


def _source(sfc_body, ismc_body) -> str:
    lines = [
        "/*",
        " * emseat_controller.c - GENERATED by emseat_sym (`emseat codegen`) from the derived",
        " * SymPy expressions; do not edit. See emseat_controller.h for the API and units.",
        " */",
        '#include "emseat_controller.h"',
        "",
        "#include <math.h>",
        "",
        "/* sgn of Eq. 46: 0 at 0 (and for NaN), unlike a copysign-based sign. */",
        "static inline double emseat_sgn_(double x)",
        "{",
        "    return (x > 0.0) ? 1.0 : ((x < 0.0) ? -1.0 : 0.0);",
        "}",
        "",
        "emseat_params_t emseat_params_default(void)",
        "{",
        "    const emseat_params_t p = EMSEAT_PARAMS_DEFAULT;",
        "    return p;",
        "}",
        "",
        "emseat_params_t emseat_params_paper_sfc(void)",
        "{",
        "    const emseat_params_t p = EMSEAT_PARAMS_PAPER_SFC;",
        "    return p;",
        "}",
        "",
        "double emseat_sfc_currents(const emseat_params_t *p, const emseat_meas_t *m,",
        "                           double *i_upper, double *i_lower)",
        "{",
        *sfc_body,
        "    return F;",
        "}",
        "",
        "double emseat_ismc_step(const emseat_params_t *p, const emseat_meas_t *m, "
        "double T_s,",
        "                        double *xi, double *i_upper, double *i_lower)",
        "{",
        *ismc_body,
        "    return F;",
        "}",
        "",
    ]
    return "\n".join(lines)


#: The example's measurement (z_s, dz_s, z_c, dz_c): seat 2 mm below and body 4 mm
#: above equilibrium, seat rising, body falling (SI units).
EXAMPLE_MEAS = (-0.002, 0.08, 0.004, -0.05)
#: ISMC samples the example runs from xi = 0 with the same measurement.
EXAMPLE_ISMC_STEPS = 3

_EXAMPLE = """\
/*
 * example/main.c - smallest use of the generated controller (GENERATED; see the README
 * section "Embedding the controller in C"). Build from generated/controller/:
 *
 *     cc -std=c99 -O2 -I. example/main.c emseat_controller.c -lm -o example
 */
#include <stdio.h>

#include "emseat_controller.h"

int main(void)
{
    const emseat_params_t p = EMSEAT_PARAMS_DEFAULT;
    /* seat 2 mm below, body 4 mm above equilibrium; seat rising, body falling */
    const emseat_meas_t m = {@MEAS@};
    double i_upper, i_lower, force;
    double xi = 0.0; /* ISMC error integral, m s: starts empty */
    int k;

    force = emseat_sfc_currents(&p, &m, &i_upper, &i_lower);
    printf("sfc  F = %.12g N  i_upper = %.12g A  i_lower = %.12g A\\n",
           force, i_upper, i_lower);
    for (k = 0; k < @STEPS@; ++k) {
        force = emseat_ismc_step(&p, &m, EMSEAT_T_S_DEFAULT, &xi, &i_upper, &i_lower);
        printf("ismc F = %.12g N  i_upper = %.12g A  i_lower = %.12g A  xi = %.12g m s\\n",
               force, i_upper, i_lower, xi);
    }
    return 0;
}
"""


def controller_source(derivation=None) -> dict:
    """Print the standalone controller C (nothing is written).

    Parameters
    ----------
    derivation : Derivation, optional
        Supplies the linearization and the default parameters (:func:`derive` of the
        paper's parameters if omitted).

    Returns
    -------
    dict of str to str
        Text of each of :data:`CONTROLLER_FILES`, keyed by its path relative to
        ``controller/``.

    Raises
    ------
    CodegenError
        If the staged or lifted laws do not reproduce the derivation's laws.
    """
    if derivation is None:
        from emseat_sym.derivation import derive
        derivation = derive()
    emb = embedded_laws(derivation.linearization)
    _check_against_derivation(emb, derivation)
    sfc_body, sfc_needed = _body(emb["sfc"], {"i_upper": "*i_upper",
                                              "i_lower": "*i_lower"})
    ismc_body, ismc_needed = _body(emb["ismc"], {"i_upper": "*i_upper",
                                                 "i_lower": "*i_lower", "xi_next": "*xi"})
    meas = ", ".join(_c_double(v) for v in EXAMPLE_MEAS)
    example = _EXAMPLE.replace("@MEAS@", f" {meas} ").replace("@STEPS@",
                                                                str(EXAMPLE_ISMC_STEPS))
    return {
        "emseat_controller.h": _header(derivation, sfc_needed, ismc_needed),
        "emseat_controller.c": _source(sfc_body, ismc_body),
        "example/main.c": example,
    }


# --------------------------------------------------------------------------- writing
def _tool_versions() -> dict:
    import casadi
    return {"sympy": sp.__version__, "casadi": casadi.__version__}


def write_generated(out_dir, params: Params | None = None, *, derivation=None,
                    laws: Sequence[str] = CLOSED_LOOP_LAWS) -> list:
    """Write the embeddable controller, the closed-loop C and the manifest.

    Parameters
    ----------
    out_dir : str or os.PathLike
        Destination (``generated/`` in the repository); created if needed. Files this
        function wrote before (listed in an existing manifest) that it no longer writes
        are removed, so the folder never keeps stale code.
    params : Params, optional
        Parameters (the paper's if omitted); they set the default struct values, the
        closed loops' step and run length.
    derivation : Derivation, optional
        Reused if given (it must come from ``params``); derived otherwise.
    laws : sequence of str
        Laws whose CasADi closed loop is written.

    Returns
    -------
    list of pathlib.Path
        Every file written, the manifest last.

    Raises
    ------
    CodegenError
        If the laws cannot be printed faithfully or a file cannot be written.
    """
    from emseat_sym.backends.closed_loop import closed_loop
    from emseat_sym.toolchain.codegen import CODEGEN_OPTIONS, generate_c
    from emseat_sym.derivation import derive

    params = Params() if params is None else params
    d = derive(params) if derivation is None else derivation
    if d.params != params:
        raise CodegenError("derivation was computed from other parameters than params")
    out = Path(out_dir).expanduser().resolve()
    unknown = [name for name in laws if name not in d.laws]
    if unknown:
        raise CodegenError(f"law {unknown[0]!r} is not derived; choose from "
                           f"{', '.join(d.laws)}")
    written: dict = {}
    try:
        for rel, text in controller_source(d).items():
            path = out / "controller" / rel
            atomic_write_bytes(path, text.encode("utf-8"))
            written[path.relative_to(out).as_posix()] = path
        for name in laws:
            cl = closed_loop(d.laws[name], params.sim.dt)
            src = generate_c([cl.ode, cl.controller, cl.step, cl.run(params.n_steps)],
                             f"{name}_closed_loop", out / "closed_loop")
            for path in (src.h_path, src.c_path):
                written[path.relative_to(out).as_posix()] = path
        old = out / _MANIFEST
        stale = []
        if old.is_file():
            try:
                stale = [r for r in json.loads(old.read_text("utf-8")).get("files", {})
                         if r not in written]
            except (ValueError, AttributeError):
                stale = []
        manifest = {
            "generator": "emseat_sym.embedded.embed.write_generated (emseat codegen)",
            "tools": _tool_versions(),
            "codegen_options": dict(CODEGEN_OPTIONS),
            "parameters": params.to_dict(),
            "files": {rel: {"sha256": hashlib.sha256(p.read_bytes()).hexdigest(),
                            "bytes": p.stat().st_size}
                      for rel, p in sorted(written.items())},
        }
        atomic_write_bytes(old, (json.dumps(manifest, indent=2, sort_keys=True) + "\n")
                           .encode("utf-8"))
        for rel in stale:
            target = (out / rel).resolve()
            if target.is_relative_to(out) and target.is_file():
                target.unlink()
    except OSError as exc:
        raise CodegenError(f"cannot write generated files into {out}: {exc}") from exc
    return [*(written[r] for r in sorted(written)), out / _MANIFEST]
