"""Embeddable C99 of any :class:`~emseat_sym.symbolic.plant.Law`: one header, one source.

The law is printed from its SymPy expressions (common subexpressions shared, SymPy's
C99 printer with the toolkit's zero-safe ``sign`` and one-line ternaries), as a
function of the measured signals, the references, a parameter struct and the law's
state struct::

    int PREFIX_step(const double meas[PREFIX_N_MEAS], const double ref[PREFIX_N_REF],
                    const PREFIX_params *p, PREFIX_state *s, double out[PREFIX_N_OUT]);

``meas`` holds the law's measured signals in :attr:`Law.measures` order, ``out`` the
inputs it drives in :attr:`Law.drives` order, clipped to :attr:`Law.limits` after the
finiteness check; ``p`` the plant parameters as the
controller knows them and the law's own, by name; ``PREFIX_DEFAULTS`` their design
values. No allocation, no global state. The step returns 0, or -1 (outputs and state
left as they were) when a result is not finite.

Examples
--------
>>> import sympy as sp
>>> from emseat_sym.symbolic.plant import Law, Plant, Quantity as Q
>>> plant = Plant("cart", states=(Q("x", "m"), Q("v", "m/s")), inputs=(Q("F", "N"),),
...               parameters=(Q("m", "kg", value=1.0),),
...               rhs=lambda s: [s("v"), s("F") / s("m")])
>>> k = sp.Symbol("k", real=True)
>>> law = Law("pd", drives={"F": -k * plant.symbol("x")}, measures=("x",),
...           parameters={k: 4.0})
>>> src = law_c_source(plant, law, "cart")
>>> "int cart_step(" in src["cart.h"], "out[0] = " in src["cart.c"]
(True, True)
"""

from __future__ import annotations

import sympy as sp

from emseat_sym.embedded.cprinter import StructPrinter, c_double
from emseat_sym.errors import CodegenError
from emseat_sym.symbolic.plant import Law, Plant

__all__ = ["law_c_source"]


def law_c_source(plant: Plant, law: Law, prefix: str) -> dict:
    """``{"PREFIX.h": text, "PREFIX.c": text}`` of ``law`` on ``plant``.

    Raises
    ------
    CodegenError
        If the law says it is not embeddable, or ``prefix`` is not a C identifier.
    """
    if not law.embeddable:
        raise CodegenError(f"law {law.name!r} has no embeddable C")
    if not prefix.isidentifier():
        raise CodegenError(f"prefix {prefix!r} is not a C identifier")
    law.check(plant)
    P = prefix.upper()
    params = [(plant.symbol(q.name), q.name, q.value, q.unit) for q in plant.parameters]
    params += [(s, str(s), v, "") for s, v in law.parameters.items()]
    states = list(law.states)
    names = {plant.symbol(n): f"meas[{k}]" for k, n in enumerate(law.measures)}
    names.update({r: f"ref[{k}]" for k, r in enumerate(law.references)})
    names.update({s: f"p->{n}" for s, n, _, _ in params})
    names.update({s: f"s->{s}" for s in states})
    exprs = [sp.sympify(law.drives[n]) for n in law.drives] + [
        sp.sympify(law.states[s]) for s in states]
    shared, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("t_"))
    pr = StructPrinter(names)
    body = [f"    const double {t} = {pr.doprint(e)};" for t, e in shared]
    n_out = len(law.drives)
    body += [f"    const double r{k} = {pr.doprint(e)};" for k, e in enumerate(reduced)]
    finite = " && ".join(f"isfinite(r{k})" for k in range(len(reduced))) or "1"
    body += [f"    if (!({finite})) return -1;"]
    for k, n in enumerate(law.drives):
        lo_hi = law.limits.get(n)
        body.append(f"    out[{k}] = r{k};" if lo_hi is None else
                    f"    out[{k}] = fmin(fmax(r{k}, {c_double(lo_hi[0])}), "
                    f"{c_double(lo_hi[1])});")
    body += [f"    s->{s} = r{n_out + k};" for k, s in enumerate(states)]
    fields = "\n".join(f"    double {n};{f'   /* {u} */' if u else ''}"
                       for _, n, _, u in params) or "    double unused_;"
    sfields = "\n".join(f"    double {s};" for s in states) or "    double unused_;"
    header = f"""/* {prefix}.h: the law {law.name!r} on the plant {plant.name!r}, printed by emseat_sym. */
#ifndef {P}_H
#define {P}_H

#define {P}_N_MEAS {len(law.measures)}   /* {', '.join(law.measures) or '-'} */
#define {P}_N_REF {len(law.references)}    /* {', '.join(map(str, law.references)) or '-'} */
#define {P}_N_OUT {n_out}    /* {', '.join(law.drives)} */

typedef struct {{
{fields}
}} {prefix}_params;

typedef struct {{
{sfields}
}} {prefix}_state;

extern const {prefix}_params {P}_DEFAULTS;

int {prefix}_step(const double meas[{P}_N_MEAS], const double ref[{P}_N_REF],
                  const {prefix}_params *p, {prefix}_state *s, double out[{P}_N_OUT]);

#endif
"""
    defaults = ",\n".join(f"    .{n} = {c_double(v)}" for _, n, v, _ in params) or "    0"
    source = f"""/* {prefix}.c: the law {law.name!r} on the plant {plant.name!r}, printed by emseat_sym. */
#include <math.h>
#include "{prefix}.h"

static inline double emseat_sgn_(double x) {{ return (x > 0.0) - (x < 0.0); }}

const {prefix}_params {P}_DEFAULTS = {{
{defaults}
}};

int {prefix}_step(const double meas[{P}_N_MEAS], const double ref[{P}_N_REF],
                  const {prefix}_params *p, {prefix}_state *s, double out[{P}_N_OUT])
{{
    (void)meas; (void)ref; (void)p; (void)s;
{chr(10).join(body)}
    return 0;
}}
"""
    return {f"{prefix}.h": header, f"{prefix}.c": source}
