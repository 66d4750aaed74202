"""Stage 5 — lane C: a one-lane SX step written out as C that runs W lanes per instruction.

CasADi's code generator writes a step of ``W`` copies (:func:`emseat_sym.backends.lanes.lane_step`)
as one long scalar block; the compiler does not vectorise it and the processor is left
issuing one instruction per lane and operation. This module writes the *one-lane* step's
instruction list (``casadi.Function.instruction_*``) instead as a loop over ``W`` lanes
whose body is the step, with every value a scalar of the current lane, and lets the C
compiler vectorise that loop (two lanes per SSE2 instruction on any x86-64, more where
the flags allow). Each operation is printed as CasADi prints it, so every lane computes
the same IEEE operations in the same order as CasADi's own C of the same function: the
results are identical, not merely close. ``fmin`` is the one exception in form: C99's
``fmin`` is a library call that blocks vectorisation, so it is written as comparisons
that give the same value except for the sign of a zero when both arguments are zeros.

The file holds the CasADi C API of one function (``{name}``, ``{name}_work``,
``{name}_sparsity_in`` …) so that ``casadi.external`` loads it like any generated
function, and ``Function.map`` can spread lane-blocks over threads. Evaluation keeps
everything on the stack, so concurrent calls are safe.

Three drivers fold the step over a run of N steps:

``summary``  ``(x0[7×W], w[2W×N], p[12×W], pc[12×W]) -> stats[4×W]`` — per lane the
             RMS seat acceleration, the smallest gap and the RMS coil currents.
``trace``    ``(x0[7×W], w[2W×N], p[12×W], pc[12×W]) -> Y[10W×N]`` — every output,
             row ``e * W + l`` for output ``e`` of lane ``l``.
``final``    ``(s0[S×W], w[2W×N], p[12×W], pc[C×W]) -> sN[S×W]`` — the whole state after
             the run (a loop whose state carries its measures,
             :mod:`emseat_sym.backends.measure_layer`), S entries per lane; C is 12, or
             more for a law whose gains are inputs of the loop.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Sequence
from pathlib import Path

import casadi

from emseat_sym._atomic import atomic_write_bytes
from emseat_sym.cache import default_cache_dir
from emseat_sym.errors import CodegenError
from emseat_sym.toolchain.build import BuiltFunction, load_external
from emseat_sym.toolchain.compiler import compile_shared

__all__ = ["LANE_CFLAGS", "step_c", "run_c_source", "build_lane_run"]

LANE_CFLAGS: tuple[str, ...] = ("-O3", "-fPIC", "-shared", "-ffp-contract=off",
                                "-fno-math-errno")
"""Compiler flags of the lane runs: the toolchain's defaults plus ``-fno-math-errno``,
which lets ``sqrt`` compile to the (correctly rounded, vectorisable) instruction instead
of a library call kept for setting ``errno`` on a negative argument; no result changes.
No ``-march``: the object must run on any x86-64 (SSE2), as the rest of the toolkit's."""

# GCC/Clang vector extensions: arithmetic is elementwise IEEE, a comparison gives an
# integer vector of -1 (true) or 0, so selections are written with bit masks.
_BINARY = {casadi.OP_ADD: "({a}+{b})", casadi.OP_SUB: "({a}-{b})",
           casadi.OP_MUL: "({a}*{b})", casadi.OP_DIV: "({a}/{b})",
           casadi.OP_LT: "lane_bool({a}<{b})", casadi.OP_LE: "lane_bool({a}<={b})",
           casadi.OP_EQ: "lane_bool({a}=={b})", casadi.OP_NE: "lane_bool({a}!={b})",
           casadi.OP_AND: "lane_bool(({a}!=0.)&({b}!=0.))",
           casadi.OP_OR: "lane_bool(({a}!=0.)|({b}!=0.))",
           casadi.OP_IF_ELSE_ZERO: "lane_if_else_zero({a},{b})",
           casadi.OP_FMIN: "lane_fmin({a},{b})", casadi.OP_FMAX: "lane_fmax({a},{b})"}
_UNARY = {casadi.OP_NEG: "(-{a})", casadi.OP_TWICE: "(2.*{a})", casadi.OP_SQ: "({a}*{a})",
          casadi.OP_SQRT: "lane_sqrt({a})", casadi.OP_FABS: "lane_fabs({a})",
          casadi.OP_SIGN: "lane_sign({a})", casadi.OP_ASSIGN: "{a}",
          casadi.OP_INV: "(1./{a})", casadi.OP_NOT: "lane_bool({a}==0.)"}

_PRELUDE = """\
/* Lane-interleaved closed-loop run, written by emseat_sym.backends.lane_codegen. */
#include <math.h>
#include <string.h>
typedef long long int casadi_int;
typedef double casadi_real;
#ifndef CASADI_SYMBOL_EXPORT
  #if defined(_WIN32) || defined(__WIN32__) || defined(__CYGWIN__)
    #define CASADI_SYMBOL_EXPORT __declspec(dllexport)
  #elif defined(__GNUC__)
    #define CASADI_SYMBOL_EXPORT __attribute__ ((visibility ("default")))
  #else
    #define CASADI_SYMBOL_EXPORT
  #endif
#endif
/* One object for any x86-64: the run is compiled for the baseline (SSE2) and for the
   AVX2 and AVX-512 levels, and the loader picks the best the processor has. */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(LANE_NO_CLONES)
  #define LANE_CLONES __attribute__ ((target_clones ("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
  #define LANE_CLONES
#endif
typedef double vd __attribute__ ((vector_size (8*W)));
typedef long long vl __attribute__ ((vector_size (8*W)));
#define LANE_SEL(m, x, y) ((vd) (((m) & (vl) (x)) | (~(m) & (vl) (y))))
/* Every helper is inlined at any optimisation level: a call left out of line would pass
   the vectors by another ABI than the AVX clones expect. */
#define LANE_INLINE static inline __attribute__ ((always_inline))
static const double lane_one_ = 1.0, lane_minus_one_ = -1.0;
LANE_INLINE vd lane_splat(double c) { vd v; int l; for (l=0; l<W; ++l) v[l] = c; return v; }
LANE_INLINE vd lane_bool(vl m) { return (vd) (m & (vl) lane_splat(lane_one_)); }
/* c ? x : 0 with c a double: any nonzero c (NaN too) is true */
LANE_INLINE vd lane_if_else_zero(vd c, vd x) { return (vd) ((c != 0.) & (vl) x); }
LANE_INLINE vd lane_fabs(vd x) {
  return (vd) ((vl) x & ~(vl) lane_splat(-0.0)); }
/* x<0 ? -1 : x>0 ? 1 : x */
LANE_INLINE vd lane_sign(vd x) {
  vl lt = x < 0., gt = x > 0.;
  return LANE_SEL(lt, lane_splat(lane_minus_one_), LANE_SEL(gt, lane_splat(lane_one_), x)); }
/* fmin: the smaller, the number if one is NaN; x for equal arguments */
LANE_INLINE vd lane_fmin(vd x, vd y) {
  vl pick_y = ~(x < y) & ((y < x) | (x != x));
  return LANE_SEL(pick_y, y, x); }
LANE_INLINE vd lane_fmax(vd x, vd y) {
  vl pick_y = ~(x > y) & ((y > x) | (x != x));
  return LANE_SEL(pick_y, y, x); }
LANE_INLINE vd lane_sqrt(vd x) { vd r; int l; for (l=0; l<W; ++l) r[l] = sqrt(x[l]); return r; }
LANE_INLINE vd lane_load(const double* p) { vd v; memcpy(&v, p, sizeof v); return v; }
LANE_INLINE void lane_store(double* p, vd v) { memcpy(p, &v, sizeof v); }
"""


def _literal(value: float) -> str:
    if value != value:
        return "NAN"
    if value in (float("inf"), float("-inf")):
        return "INFINITY" if value > 0 else "(-INFINITY)"
    return repr(float(value))


def step_c(fn: casadi.Function, name: str) -> str:
    """C of ``fn`` (an SX function of dense vectors) as a function over W lanes.

    ``static void {name}(const double* in0, …, double* out0, …)``: input ``i`` holds
    ``n_i × W`` values element-major (element ``e`` of lane ``l`` at ``e * W + l``),
    outputs likewise; ``W`` is a macro of the file. Every value is a vector of the W
    lanes (GCC/Clang vector extensions), every operation one elementwise operation.

    Raises
    ------
    CodegenError
        If ``fn`` uses an operation this writer does not know, or is not an SX function.
    """
    if not fn.is_a("SXFunction"):
        raise CodegenError(f"{fn.name()!r} is not an SX function; lane C needs one")
    n_in, n_out = fn.n_in(), fn.n_out()
    params = ([f"const double* restrict in{i}" for i in range(n_in)]
              + [f"double* restrict out{i}" for i in range(n_out)])
    body = []
    for k in range(fn.n_instructions()):
        op = fn.instruction_id(k)
        out = fn.instruction_output(k)
        args = fn.instruction_input(k)
        if op == casadi.OP_INPUT:
            body.append(f"a{out[0]}=lane_load(in{args[0]}+{args[1]}*W);")
        elif op == casadi.OP_OUTPUT:
            body.append(f"lane_store(out{out[0]}+{out[1]}*W, a{args[0]});")
        elif op == casadi.OP_CONST:
            body.append(f"a{out[0]}=lane_splat({_literal(fn.instruction_constant(k))});")
        elif op in _BINARY:
            body.append(f"a{out[0]}=" + _BINARY[op].format(a=f"a{args[0]}", b=f"a{args[1]}")
                        + ";")
        elif op in _UNARY:
            body.append(f"a{out[0]}=" + _UNARY[op].format(a=f"a{args[0]}") + ";")
        else:
            raise CodegenError(f"operation {op} in {fn.name()!r} has no lane C form")
    n_w = max(fn.sz_w(), 1)
    decl = ", ".join(f"a{i}" for i in range(n_w))
    lines = [f"LANE_INLINE void {name}({', '.join(params)}) {{", f"  vd {decl};"]
    lines += [f"  {s}" for s in body]
    lines += ["}", ""]
    return "\n".join(lines)


def _api(name: str, shapes_in, names_in, shapes_out, names_out) -> str:
    def switch(items, fmt):
        cases = "".join(f"    case {i}: return {fmt(v)};\n" for i, v in enumerate(items))
        return f"  switch (i) {{\n{cases}    default: return 0;\n  }}\n"

    sp = [f"static const casadi_int {name}_s{i}[3] = {{{r}, {c}, 1}};"
          for i, (r, c) in enumerate([*shapes_in, *shapes_out])]
    n_in = len(shapes_in)
    return "\n".join(sp) + f"""
CASADI_SYMBOL_EXPORT int {name}(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem) {{
  return {name}_eval(arg, res);
}}
CASADI_SYMBOL_EXPORT int {name}_checkout(void) {{ return 0; }}
CASADI_SYMBOL_EXPORT void {name}_release(int mem) {{ }}
CASADI_SYMBOL_EXPORT void {name}_incref(void) {{ }}
CASADI_SYMBOL_EXPORT void {name}_decref(void) {{ }}
CASADI_SYMBOL_EXPORT casadi_int {name}_n_in(void) {{ return {n_in}; }}
CASADI_SYMBOL_EXPORT casadi_int {name}_n_out(void) {{ return {len(shapes_out)}; }}
CASADI_SYMBOL_EXPORT casadi_real {name}_default_in(casadi_int i) {{ return 0; }}
CASADI_SYMBOL_EXPORT const char* {name}_name_in(casadi_int i) {{
{switch(names_in, lambda s: f'"{s}"')}}}
CASADI_SYMBOL_EXPORT const char* {name}_name_out(casadi_int i) {{
{switch(names_out, lambda s: f'"{s}"')}}}
CASADI_SYMBOL_EXPORT const casadi_int* {name}_sparsity_in(casadi_int i) {{
{switch(range(n_in), lambda j: f"{name}_s{j}")}}}
CASADI_SYMBOL_EXPORT const casadi_int* {name}_sparsity_out(casadi_int i) {{
{switch(range(len(shapes_out)), lambda j: f"{name}_s{n_in + j}")}}}
CASADI_SYMBOL_EXPORT int {name}_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w) {{
  if (sz_arg) *sz_arg = {n_in};
  if (sz_res) *sz_res = {len(shapes_out)};
  if (sz_iw) *sz_iw = 0;
  if (sz_w) *sz_w = 0;
  return 0;
}}
"""


def run_c_source(step: casadi.Function, name: str, width: int, n_steps: int,
                 kind: str, n_state: int, n_param: int, n_out: int,
                 summary_rows: Sequence[int] = (), gap_row: int = -1,
                 n_control: int | None = None) -> str:
    """The whole C file of one lane run (``kind`` "summary" or "trace"), see the module.

    ``step`` is the one-lane step: for "summary" ``(s, w, p, pc) -> s_next`` with the
    state's last four entries the three sums and the smallest gap; for "trace"
    ``(x, w, p, pc) -> (x_next, y)`` with ``n_out`` outputs; for "final"
    ``(s, w, p, pc) -> s_next``. ``n_state`` is the size of the part of ``x0`` given per
    lane (the closed-loop state; for "final" the whole state), ``n_param`` that of ``p``
    and ``n_control`` that of ``pc`` (default ``n_param``; more with a law whose gains
    are inputs).
    """
    W, N = int(width), int(n_steps)
    n_pc = n_param if n_control is None else int(n_control)
    ns = step.size1_in(0)
    if W & (W - 1):
        raise CodegenError(f"width = {W} is not a power of two (vector extensions need one)")
    src = [f"#define W {W}", f"#define N {N}", _PRELUDE, step_c(step, f"{name}_step")]
    load = ["  if (!arg[0] || !arg[1] || !arg[2] || !arg[3]) return 1;",
            "  for (l=0; l<W; ++l) {",
            f"    for (e=0; e<{n_state}; ++e) s[e*W+l] = arg[0][l*{n_state}+e];",
            f"    for (e=0; e<{n_param}; ++e) p[e*W+l] = arg[2][l*{n_param}+e];",
            f"    for (e=0; e<{n_pc}; ++e) pc[e*W+l] = arg[3][l*{n_pc}+e];", "  }"]
    if kind == "summary":
        body = [f"LANE_CLONES static int {name}_eval(const casadi_real** arg, casadi_real** res) {{",
                f"  double s[{ns}*W], t[{ns}*W], p[{n_param}*W], pc[{n_pc}*W];",
                "  int l, e; long k;", *load,
                f"  for (e={n_state}*W; e<{ns - 1}*W; ++e) s[e] = 0.;",
                f"  for (e={ns - 1}*W; e<{ns}*W; ++e) s[e] = INFINITY;",
                "  for (k=0; k<N; k+=2) {",
                f"    {name}_step(s, arg[1]+k*2*W, p, pc, t);",
                f"    if (k+1 == N) {{ for (e=0; e<{ns}*W; ++e) s[e] = t[e]; break; }}",
                f"    {name}_step(t, arg[1]+(k+1)*2*W, p, pc, s);",
                "  }",
                "  if (!res[0]) return 0;",
                "  for (l=0; l<W; ++l) {"]
        for j, row in enumerate(summary_rows):
            body.append(f"    res[0][l*{len(summary_rows) + 1}+{j if j == 0 else j + 1}] = "
                        f"sqrt(s[{row}*W+l]/{float(N)!r});")
        body += [f"    res[0][l*{len(summary_rows) + 1}+1] = s[{gap_row}*W+l];", "  }",
                 "  return 0;", "}", ""]
        shapes_out, names_out = [(len(summary_rows) + 1, W)], ["stats"]
    elif kind == "final":
        body = [f"LANE_CLONES static int {name}_eval(const casadi_real** arg, casadi_real** res) {{",
                f"  double s[{ns}*W], t[{ns}*W], p[{n_param}*W], pc[{n_pc}*W];",
                "  int l, e; long k;", *load,
                "  for (k=0; k<N; k+=2) {",
                f"    {name}_step(s, arg[1]+k*2*W, p, pc, t);",
                f"    if (k+1 == N) {{ for (e=0; e<{ns}*W; ++e) s[e] = t[e]; break; }}",
                f"    {name}_step(t, arg[1]+(k+1)*2*W, p, pc, s);",
                "  }",
                "  if (!res[0]) return 0;",
                f"  for (l=0; l<W; ++l) for (e=0; e<{ns}; ++e) res[0][l*{ns}+e] = s[e*W+l];",
                "  return 0;", "}", ""]
        shapes_out, names_out = [(ns, W)], ["sN"]
    elif kind == "trace":
        body = [f"LANE_CLONES static int {name}_eval(const casadi_real** arg, casadi_real** res) {{",
                f"  double s[{ns}*W], t[{ns}*W], p[{n_param}*W], pc[{n_pc}*W];",
                f"  double y[{n_out}*W];",
                "  int l, e; long k;", *load,
                "  for (k=0; k<N; ++k) {",
                f"    {name}_step(s, arg[1]+k*2*W, p, pc, t, y);",
                f"    for (e=0; e<{ns}*W; ++e) s[e] = t[e];",
                f"    if (res[0]) for (e=0; e<{n_out}*W; ++e) res[0][k*{n_out}*W+e] = y[e];",
                "  }", "  return 0;", "}", ""]
        shapes_out, names_out = [(n_out * W, N)], ["Y"]
    else:
        raise CodegenError(f"kind = {kind!r}; allowed 'summary', 'trace' or 'final'")
    shapes_in = [(n_state, W), (2 * W, N), (n_param, W), (n_pc, W)]
    src += body
    src.append(_api(name, shapes_in, ["x0", "w", "p", "pc"], shapes_out, names_out))
    return "\n".join(src)


def build_lane_run(source: str, name: str, *, flags: Sequence[str] | None = None,
                   cache_dir: str | os.PathLike | None = None):
    """Write ``source`` into the compile cache, compile it (or reuse) and load ``name``.

    Returns
    -------
    emseat_sym.toolchain.build.BuiltFunction
        ``engine="c"``; raises CompileError when no compiler is found (lane runs have no
        virtual-machine fallback: use :func:`emseat_sym.backends.lanes.lane_run` there).
    """
    digest = hashlib.sha256(source.encode()).hexdigest()
    cache = Path(cache_dir).expanduser() if cache_dir is not None else default_cache_dir()
    c_path = cache / "src" / f"lanes-{digest[:16]}" / f"{name}.c"
    if not c_path.is_file():
        c_path.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_bytes(c_path, source.encode())
    so = compile_shared(c_path, flags=LANE_CFLAGS if flags is None else tuple(flags),
                        cache_dir=cache)
    return BuiltFunction(load_external(name, so), "c", so, digest)
