"""The SymPy symbols of plant and controller: one registry, named as in the paper.

Every stage builds its expressions from these objects, so that an expression derived in
one module is the same SymPy object in the next (SymPy identifies symbols by name and
assumptions: two ``Symbol("x1")`` with different assumptions are different symbols).

Examples
--------
>>> SYM["m_s"], SYM["m_s"].is_positive
(m_s, True)
>>> DELTA
delta(x1)
>>> [str(z) for z in Z], XI, YD, V
(['z1', 'z2'], xi, y_d, v)
>>> sorted(GAIN_SYMBOLS)
['L', 'c0', 'c1', 'epsilon', 'k1', 'k2', 'lam', 'ratio']
"""

from __future__ import annotations

from types import MappingProxyType

import sympy as sp

from emseat_sym.seat_signals import STATES

__all__ = [
    "t",
    "s",
    "SYM",
    "PLANT_STATE",
    "DELTA",
    "Z",
    "XI",
    "YD",
    "V",
    "TS",
    "I_MAX",
    "I_UPPER",
    "I_LOWER",
    "GAIN_SYMBOLS",
    "VOLTAGE_GAIN_SYMBOLS",
    "STAGE_SYMBOLS",
    "COIL_STAGE_SYMBOLS",
    "SGN_S",
    "DISPLAY",
    "COIL",
]

t = sp.Symbol("t", real=True)
"""Time, s."""

s = sp.Symbol("s")
"""Laplace variable."""

_pos = dict(positive=True)

SYM = MappingProxyType({
    # Table 1 and Sec. 4.2 (positive) ...
    "m_s": sp.Symbol("m_s", **_pos),
    "m_c": sp.Symbol("m_c", **_pos),
    "m_t": sp.Symbol("m_t", **_pos),
    "k_s": sp.Symbol("k_s", **_pos),
    "c_s": sp.Symbol("c_s", **_pos),
    "k_c": sp.Symbol("k_c", **_pos),
    "c_c": sp.Symbol("c_c", **_pos),
    "k_t": sp.Symbol("k_t", **_pos),
    "K": sp.Symbol("K", **_pos),
    "mu_0": sp.Symbol("mu_0", **_pos),
    "N": sp.Symbol("N", **_pos),
    "S": sp.Symbol("S", **_pos),
    "z0": sp.Symbol("z0", **_pos),
    "gap_total": sp.Symbol("gap_total", **_pos),
    # ... the seat subsystem's states (Eq. 12), the measured body motion and the signals
    "x1": sp.Symbol("x1", real=True),
    "x2": sp.Symbol("x2", real=True),
    "z_c": sp.Symbol("z_c", real=True),
    "dz_c": sp.Symbol("dz_c", real=True),
    "u": sp.Symbol("u", real=True),
    "i": sp.Symbol("i", nonnegative=True),
    "delta": sp.Symbol("delta", positive=True),
    "F": sp.Symbol("F", real=True),
    "d": sp.Symbol("d", real=True),
    "z_r": sp.Symbol("z_r", real=True),
})
"""Parameters (positive), states and signals, keyed by their names."""

PLANT_STATE = tuple(sp.Symbol(name, real=True) for name in STATES)
"""State of the 3-DOF plant: seat, body and tire displacement and velocity (m, m/s)."""

DELTA = sp.Function("delta")(SYM["x1"])
"""The active magnet's gap as an undetermined function of the seat position x1 (m)."""

Z = sp.symbols("z1 z2", real=True)
"""Linearized coordinates z = φ(x) (Eq. 19–21)."""

XI = sp.Symbol("xi", real=True)
"""Integral of the tracking error, ∫ (z_s − y_d) dt, m s (Eq. 36)."""

YD = sp.Symbol("y_d", real=True)
"""Target seat displacement (the reference v_c of Eq. 26), m."""

V = sp.Symbol("v", real=True)
"""New input of the linearized system, m/s²."""

TS = sp.Symbol("T_s", positive=True)
"""Controller sample period, s."""

I_MAX = sp.Symbol("i_max", positive=True)
"""Current limit, A."""

I_UPPER, I_LOWER = sp.symbols("i_u i_l", nonnegative=True)
"""Coil currents of the upper and lower magnet as plant inputs, A."""

GAIN_SYMBOLS = MappingProxyType({
    n: sp.Symbol(n, real=True)
    for n in ("ratio", "k1", "k2", "L", "c0", "c1", "epsilon", "lam")})
"""The design results as symbols, for laws whose gains are run-time parameters."""

VOLTAGE_GAIN_SYMBOLS = MappingProxyType({
    n: sp.Symbol(n, real=True) for n in ("k1_v", "k2_v", "k3_v", "L_v")})
"""Gains on z1, z2, z3 and the prefilter of the voltage-input (relative-degree-3) design,
as symbols, for the embeddable voltage law."""

STAGE_SYMBOLS = MappingProxyType({
    n: sp.Symbol(n, real=True) for n in ("y_d", "e", "s", "F", "delta_u", "delta_d")})
"""Intermediate quantities of a staged law: target, error, surface, force and gaps."""

COIL_STAGE_SYMBOLS = MappingProxyType({
    n: sp.Symbol(n, real=True) for n in (
        "a_bias", "b_bias", "c_bias", "i_c", "psi_law", "psi_bias", "u_upper_law",
        "u_lower_law")})
"""Intermediates of the staged coil laws: the bias drive's quadratic (its coefficients
and the control current i_c), the flux the voltage law is evaluated at, the upper coil's
bias flux and the voltages the laws ask for before the driver's limits."""

SGN_S = sp.Symbol("sgn_s")
"""Placeholder for sgn(s) while solving the reaching law (SymPy would rewrite sign)."""

DISPLAY = MappingProxyType({
    # Plain symbols without assumptions, so that Eq(delta, 0) survives printing.
    "delta": sp.Symbol("delta"),
    "ddelta_dx1": sp.Symbol("ddelta_dx1"),
    "F": sp.Symbol("F"),
    "delta_d": sp.Symbol("delta_d"),
    "delta_u": sp.Symbol("delta_u"),
})
"""Names used when expressions are shown to a reader (text and JSON)."""

COIL = MappingProxyType({
    "psi_u": sp.Symbol("psi_u", nonnegative=True),
    "psi_l": sp.Symbol("psi_l", nonnegative=True),
    "psi": sp.Symbol("psi", real=True),
    "u_u": sp.Symbol("u_u", real=True),
    "u_l": sp.Symbol("u_l", real=True),
    "u_c": sp.Symbol("u_c", real=True),
    "R": sp.Symbol("R", positive=True),
    "i0": sp.Symbol("i0", nonnegative=True),
    "i_c": sp.Symbol("i_c", real=True),
    "F_opp": sp.Symbol("F_opp", nonnegative=True),
    "a_c": sp.Symbol("a_c", real=True),
    "phi_mag": sp.Symbol("phi_mag", real=True),
    "Rm": sp.Symbol("R_m", positive=True),
    "wire_area": sp.Symbol("A_w", positive=True),
    "turn_length": sp.Symbol("l_t", positive=True),
    "rho_cu": sp.Symbol("rho_Cu", positive=True),
    "density_cu": sp.Symbol("rho_m", positive=True),
    "omega_i": sp.Symbol("omega_i", positive=True),
    "i_cmd": sp.Symbol("i_cmd", nonnegative=True),
    "x3": sp.Symbol("x3", real=True),
    "V_bat": sp.Symbol("V_bat", positive=True),
    "recovery": sp.Symbol("recovery", nonnegative=True),
    "h": sp.Symbol("h", positive=True),
})
"""Coil quantities: flux linkages (V s), voltages (V), resistance (ohm), bias and control
currents (A), the opposite magnet's force (N), the body acceleration (m/s^2), the
magnetic flux (Wb) and reluctance (1/H), the winding's wire and copper data and the inner
current loop's bandwidth (rad/s); the driver's supply (V), its recovery flag (1 when it
can apply -V_bat, 0 for a freewheeling driver) and the inner loop's update period h (s)."""
