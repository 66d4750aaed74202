"""The C structs of the embeddable controller: their fields, units, docs and symbols.

``emseat_params_t`` carries every value the laws read: the two current laws and the
coil-aware drives (bias currents, coil voltages). Its physical and chosen fields
(m_s … i_max, ratio, epsilon, lam, V_bat, i0) are parameters of
:class:`~emseat_sym.params.Params`, so their unit, description and source come from the
parameter metadata (:func:`~emseat_sym.params.field_info`); the gains the designs derive
(k1, k2, L, c0, c1 and the voltage design's k1_v, k2_v, k3_v, L_v), the coil resistance
R (from the wire or given) and the driver's recovery flag are described here.
``emseat_meas_t`` holds the measured motion, ``emseat_coil_meas_t`` what the voltage law
measures besides (both flux linkages and the body acceleration).

Each field is also tied to the SymPy symbol it stands for in the lifted laws
(:data:`PARAM_SYMBOLS`, :data:`MEAS_SYMBOLS`).

Examples
--------
>>> [f.name for f in PARAM_FIELDS][:15]
['m_s', 'k_s', 'c_s', 'K', 'z0', 'gap_total', 'i_max', 'ratio', 'k1', 'k2', 'L', 'c0', 'c1', 'epsilon', 'lam']
>>> [f.name for f in PARAM_FIELDS][15:]
['R', 'V_bat', 'recovery', 'i0', 'k1_v', 'k2_v', 'k3_v', 'L_v']
>>> [f.name for f in COIL_MEAS_FIELDS]
['psi_upper', 'psi_lower', 'a_c']
>>> PARAM_FIELDS[2]
CField(name='c_s', unit='N s/m', doc='seat suspension damping', ref='Table 1')
>>> PARAM_SYMBOLS["i_max"], MEAS_SYMBOLS["z_s"]
(i_max, x1)

What ``emseat_params_check()`` in C demands of each field (every field must be finite;
the sign rules are those of the parameter metadata; a field without a rule, such as a
gain, only has to be finite):

>>> param_rule("K"), param_rule("c_s"), param_rule("k1"), param_rule("recovery")
('> 0', '>= 0', 'finite', 'in {0, 1}')
>>> PARAM_ORDER_RULES
(('z0', '<', 'gap_total'),)
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType
from typing import Mapping

import sympy as sp

from emseat_sym.params import field_info
from emseat_sym.symbolic.symbols import COIL, GAIN_SYMBOLS, I_MAX, SYM, VOLTAGE_GAIN_SYMBOLS

__all__ = ["CField", "PARAM_FIELDS", "MEAS_FIELDS", "COIL_MEAS_FIELDS", "PARAM_SYMBOLS",
           "MEAS_SYMBOLS", "COIL_MEAS_SYMBOLS", "PARAM_RULES", "PARAM_ORDER_RULES",
           "param_rule"]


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


def _from_params(name: str, c_name: str | None = None) -> CField:
    info = field_info(name)
    return CField(info.name if c_name is None else c_name, info.unit, info.doc, info.ref)


# The design results that are not parameters: described here, not in params.
_DERIVED_GAINS = {
    "k1": CField("k1", "1/s^2", "state-feedback gain on z1 = z_s", "Eq. 26, 31"),
    "k2": CField("k2", "1/s", "state-feedback gain on z2 = dz_s", "Eq. 26, 31"),
    "L": CField("L", "1/s^2", "state-feedback prefilter (unit static gain)", "Eq. 32-33"),
    "c0": CField("c0", "1/s^2", "sliding-surface coefficient of the error integral",
                 "Eq. 36, 42"),
    "c1": CField("c1", "1/s", "sliding-surface coefficient of z1", "Eq. 36, 42"),
    "R": CField("R", "ohm", "resistance of each coil (from the wire, or as given)", "Eq. 2-7"),
    "recovery": CField("recovery", "1", "driver: 1 if it applies down to -V_bat "
                       "(energy recovery), 0 if only 0 to V_bat", "Sec. 5.2"),
    "k1_v": CField("k1_v", "1/s^3", "voltage design: gain on z1 = z_s", "Eq. 30-31, r = 3"),
    "k2_v": CField("k2_v", "1/s^2", "voltage design: gain on z2 = dz_s", "Eq. 30-31, r = 3"),
    "k3_v": CField("k3_v", "1/s", "voltage design: gain on z3 = ddz_s", "Eq. 30-31, r = 3"),
    "L_v": CField("L_v", "1/s^3", "voltage design: prefilter (unit static gain)",
                  "Eq. 32-33, r = 3"),
}

# Struct fields that are parameters under another name (C name -> parameter).
_RENAMED = {"i0": "i_bias"}

_PARAM_ORDER = ("m_s", "k_s", "c_s", "K", "z0", "gap_total", "i_max", "ratio", "k1", "k2",
                "L", "c0", "c1", "epsilon", "lam", "R", "V_bat", "recovery", "i0", "k1_v",
                "k2_v", "k3_v", "L_v")

#: Fields of ``emseat_params_t``, in struct order.
PARAM_FIELDS: tuple[CField, ...] = tuple(
    _DERIVED_GAINS[n] if n in _DERIVED_GAINS else _from_params(_RENAMED.get(n, n), n)
    for n in _PARAM_ORDER)

#: Fields of ``emseat_meas_t``, in struct order.
MEAS_FIELDS: tuple[CField, ...] = (
    CField("z_s", "m", "seat displacement (x1)", "Eq. 12"),
    CField("dz_s", "m/s", "seat velocity (x2)", "Eq. 12"),
    CField("z_c", "m", "body displacement", "Eq. 10"),
    CField("dz_c", "m/s", "body velocity", "Eq. 13"),
)

#: Fields of ``emseat_coil_meas_t``, in struct order: what the voltage law measures
#: besides the motion.
COIL_MEAS_FIELDS: tuple[CField, ...] = (
    CField("psi_upper", "V s", "flux linkage of the upper coil (psi = 2 K i / delta_u)",
           "Eq. 4, 7"),
    CField("psi_lower", "V s", "flux linkage of the lower coil (psi = 2 K i / delta_d)",
           "Eq. 4, 7"),
    CField("a_c", "m/s^2", "body acceleration", "Eq. 13"),
)

#: The symbol each parameter field stands for in the lifted laws (gains as symbols).
PARAM_SYMBOLS: Mapping[str, sp.Symbol] = MappingProxyType({
    **{n: SYM[n] for n in ("m_s", "k_s", "c_s", "K", "z0", "gap_total")},
    "i_max": I_MAX,
    **GAIN_SYMBOLS,
    **{n: COIL[n] for n in ("R", "V_bat", "recovery", "i0")},
    **VOLTAGE_GAIN_SYMBOLS,
})

#: The symbol each measurement field stands for (the seat's states x1, x2 and the body).
MEAS_SYMBOLS: Mapping[str, sp.Symbol] = MappingProxyType({
    "z_s": SYM["x1"], "dz_s": SYM["x2"], "z_c": SYM["z_c"], "dz_c": SYM["dz_c"]})

#: The symbol each coil measurement field stands for.
COIL_MEAS_SYMBOLS: Mapping[str, sp.Symbol] = MappingProxyType({
    "psi_upper": COIL["psi_u"], "psi_lower": COIL["psi_l"], "a_c": COIL["a_c"]})

#: Rule of a parameter field beyond being finite: ``"> 0"``, ``">= 0"`` or ``"in {0, 1}"``.
#: They mirror the lower bounds of :mod:`emseat_sym.params` (a mass, a stiffness, a magnet
#: constant, a gap, a current limit and the supply must be positive; a damping, the
#: reaching-law gains and the coil resistance may be zero); the bias current must be
#: positive (the bias drive divides by a multiple of it) and the recovery flag is 0 or 1.
#: Fields not listed (the gains and ratio) need only be finite.
PARAM_RULES: Mapping[str, str] = MappingProxyType({
    "m_s": "> 0", "k_s": "> 0", "c_s": ">= 0", "K": "> 0", "z0": "> 0",
    "gap_total": "> 0", "i_max": "> 0", "epsilon": ">= 0", "lam": ">= 0",
    "R": ">= 0", "V_bat": "> 0", "recovery": "in {0, 1}", "i0": "> 0"})

#: Order relations between fields ``(a, op, b)`` meaning ``a op b``: the armature's
#: equilibrium lies strictly between the magnet faces (Eq. 10-11).
PARAM_ORDER_RULES: tuple = (("z0", "<", "gap_total"),)


def param_rule(name: str) -> str:
    """The rule of parameter field ``name`` besides being finite (``"finite"`` if none)."""
    return PARAM_RULES.get(name, "finite")
