"""The C structs of the embeddable controller: their fields, units, docs and symbols.

``emseat_params_t`` carries every value the two current laws read. Its physical and
chosen fields (m_s … i_max, ratio, epsilon, lam) are parameters of
:class:`~emseat_sym.params.Params`, so their unit, description and source come from the
parameter metadata (:func:`~emseat_sym.params.field_info`); only the gains the design
derives (k1, k2, L, c0, c1), which are results rather than parameters, are described
here. ``emseat_meas_t`` holds the measured motion.

Each field is also tied to the SymPy symbol it stands for in the lifted laws
(:data:`PARAM_SYMBOLS`, :data:`MEAS_SYMBOLS`).

Examples
--------
>>> [f.name for f in PARAM_FIELDS]
['m_s', 'k_s', 'c_s', 'K', 'z0', 'gap_total', 'i_max', 'ratio', 'k1', 'k2', 'L', 'c0', 'c1', 'epsilon', 'lam']
>>> PARAM_FIELDS[2]
CField(name='c_s', unit='N s/m', doc='seat suspension damping', ref='Table 1')
>>> PARAM_SYMBOLS["i_max"], MEAS_SYMBOLS["z_s"]
(i_max, x1)

What ``emseat_params_check()`` in C demands of each field (every field must be finite;
the sign rules are those of the parameter metadata; a field without a rule, such as a
gain, only has to be finite):

>>> param_rule("K"), param_rule("c_s"), param_rule("k1")
('> 0', '>= 0', 'finite')
>>> PARAM_ORDER_RULES
(('z0', '<', 'gap_total'),)
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType
from typing import Mapping

import sympy as sp

from emseat_sym.params import field_info
from emseat_sym.symbolic.symbols import GAIN_SYMBOLS, I_MAX, SYM

__all__ = ["CField", "PARAM_FIELDS", "MEAS_FIELDS", "PARAM_SYMBOLS", "MEAS_SYMBOLS",
           "PARAM_RULES", "PARAM_ORDER_RULES", "param_rule"]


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


def _from_params(name: str) -> CField:
    info = field_info(name)
    return CField(info.name, info.unit, info.doc, info.ref)


# The design results that are not parameters: described here, not in params.
_DERIVED_GAINS = {
    "k1": CField("k1", "1/s^2", "state-feedback gain on z1 = z_s", "Eq. 26, 31"),
    "k2": CField("k2", "1/s", "state-feedback gain on z2 = dz_s", "Eq. 26, 31"),
    "L": CField("L", "1/s^2", "state-feedback prefilter (unit static gain)", "Eq. 32-33"),
    "c0": CField("c0", "1/s^2", "sliding-surface coefficient of the error integral",
                 "Eq. 36, 42"),
    "c1": CField("c1", "1/s", "sliding-surface coefficient of z1", "Eq. 36, 42"),
}

_PARAM_ORDER = ("m_s", "k_s", "c_s", "K", "z0", "gap_total", "i_max", "ratio", "k1", "k2",
                "L", "c0", "c1", "epsilon", "lam")

#: Fields of ``emseat_params_t``, in struct order.
PARAM_FIELDS: tuple[CField, ...] = tuple(
    _DERIVED_GAINS[n] if n in _DERIVED_GAINS else _from_params(n) for n in _PARAM_ORDER)

#: Fields of ``emseat_meas_t``, in struct order.
MEAS_FIELDS: tuple[CField, ...] = (
    CField("z_s", "m", "seat displacement (x1)", "Eq. 12"),
    CField("dz_s", "m/s", "seat velocity (x2)", "Eq. 12"),
    CField("z_c", "m", "body displacement", "Eq. 10"),
    CField("dz_c", "m/s", "body velocity", "Eq. 13"),
)

#: The symbol each parameter field stands for in the lifted laws (gains as symbols).
PARAM_SYMBOLS: Mapping[str, sp.Symbol] = MappingProxyType({
    **{n: SYM[n] for n in ("m_s", "k_s", "c_s", "K", "z0", "gap_total")},
    "i_max": I_MAX,
    **GAIN_SYMBOLS,
})

#: The symbol each measurement field stands for (the seat's states x1, x2 and the body).
MEAS_SYMBOLS: Mapping[str, sp.Symbol] = MappingProxyType({
    "z_s": SYM["x1"], "dz_s": SYM["x2"], "z_c": SYM["z_c"], "dz_c": SYM["dz_c"]})

#: Sign rule of a parameter field beyond being finite: ``"> 0"`` or ``">= 0"``. They mirror
#: the lower bounds of :mod:`emseat_sym.params` (a mass, a stiffness, a magnet constant,
#: a gap and a current limit must be positive; a damping and the reaching-law gains may
#: be zero). Fields not listed (the gains k1 … c1 and ratio) need only be finite.
PARAM_RULES: Mapping[str, str] = MappingProxyType({
    "m_s": "> 0", "k_s": "> 0", "c_s": ">= 0", "K": "> 0", "z0": "> 0",
    "gap_total": "> 0", "i_max": "> 0", "epsilon": ">= 0", "lam": ">= 0"})

#: Order relations between fields ``(a, op, b)`` meaning ``a op b``: the armature's
#: equilibrium lies strictly between the magnet faces (Eq. 10-11).
PARAM_ORDER_RULES: tuple = (("z0", "<", "gap_total"),)


def param_rule(name: str) -> str:
    """The rule of parameter field ``name`` besides being finite (``"finite"`` if none)."""
    return PARAM_RULES.get(name, "finite")
