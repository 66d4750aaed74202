"""Stage 1 — model: equations of motion, the magnet force law and the seat's affine form.

The quarter car's equations of motion (paper Eq. 1 and 6) are derived here from
Lagrange's equations with Rayleigh dissipation rather than typed in; the electromagnet
enters as a generalised force (Eq. 5, 7) acting between the seat armature and the body
that carries the magnets. The seat subsystem is then brought into the control-affine form
ẋ = f(x) + g(x) u, y = h(x) with u = i² (Eq. 12–16).

Sign conventions (the paper's): displacements are positive upward and measured from
static equilibrium (the seat spring carries the occupant's weight, so gravity does not
appear); the magnet force ``F`` is positive when it pulls the seat **down** (the lower
magnet, gap δ_d), negative when it pulls it up (the upper magnet, gap δ_u); the external
disturbance ``d`` on the seat is positive downward too.

Examples
--------
>>> eqs = equations_of_motion(with_magnet=False)
>>> len(eqs)
3
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from emseat_sym.cache import memoized
from emseat_sym.errors import ParameterError
from emseat_sym.symbolic.symbols import DELTA, DISPLAY, PLANT_STATE, SYM, t
__all__ = [
    "MAGNETS",
    "AffineSystem",
    "equations_of_motion",
    "plant_rhs",
    "force_law",
    "coefficient_K",
    "gaps",
    "magnet_for_force",
    "signed_magnet_force",
    "seat_subsystem",
    "display_names",
]

MAGNETS = ("lower", "upper")
"""The two magnets. ``lower`` pulls the seat down (F > 0), ``upper`` pulls it up."""


def _coords():
    """Generalised coordinates z_s(t), z_c(t), z_t(t) and the road z_r(t)."""
    return (sp.Function("z_s")(t), sp.Function("z_c")(t), sp.Function("z_t")(t),
            sp.Function("z_r")(t))


def equations_of_motion(with_magnet: bool = True, with_disturbance: bool = False):
    """Equations of motion of the seat–body–tire model from Lagrange's equations.

    Kinetic energy T, spring potential V and Rayleigh dissipation D of the three masses,
    with the magnet force ``F`` (positive downward on the seat, equal and opposite on the
    body that carries the magnets) and optionally the seat disturbance ``d`` (positive
    downward on the seat) as generalised forces.

    Parameters
    ----------
    with_magnet : bool
        Include the electromagnet force (Eq. 6); without it the result is Eq. 1.
    with_disturbance : bool
        Include the external force ``d`` on the seat (Sec. 4.2).

    Returns
    -------
    list of sympy.Eq
        ``m_s z̈_s = …``, ``m_c z̈_c = …``, ``m_t z̈_t = …`` (forces in N).
    """
    return list(_lagrange_equations(bool(with_magnet), bool(with_disturbance)))


@lru_cache(maxsize=None)
def _lagrange_equations(with_magnet: bool, with_disturbance: bool):
    """Lagrange's equations, computed once per combination of forces."""
    z_s, z_c, z_t, z_r = _coords()
    s = SYM
    q = [z_s, z_c, z_t]
    T = sum(sp.Rational(1, 2) * m * qi.diff(t) ** 2 for m, qi in zip((s["m_s"], s["m_c"], s["m_t"]), q))
    V = sp.Rational(1, 2) * (s["k_s"] * (z_s - z_c) ** 2 + s["k_c"] * (z_c - z_t) ** 2
                             + s["k_t"] * (z_t - z_r) ** 2)
    D = sp.Rational(1, 2) * (s["c_s"] * (z_s.diff(t) - z_c.diff(t)) ** 2
                             + s["c_c"] * (z_c.diff(t) - z_t.diff(t)) ** 2)
    F = s["F"] if with_magnet else 0
    d = s["d"] if with_disturbance else 0
    Q = [-F - d, F, 0]
    L = T - V
    eqs = []
    for qi, Qi, m in zip(q, Q, (s["m_s"], s["m_c"], s["m_t"])):
        lagrange = (L.diff(qi.diff(t)).diff(t) - L.diff(qi) + D.diff(qi.diff(t)) - Qi)
        acc = qi.diff(t, 2)
        # Isolate m q̈ on the left, the forces on the right.
        rhs = sp.expand(m * acc - lagrange)
        eqs.append(sp.Eq(m * acc, rhs))
    return tuple(eqs)


def plant_rhs(with_magnet: bool = True, with_disturbance: bool = True):
    """First-order form of the full plant: state, inputs and ẋ.

    Returns
    -------
    X : sympy.Matrix
        States ``[z_s, dz_s, z_c, dz_c, z_t, dz_t]`` (m, m/s).
    inputs : tuple of sympy.Symbol
        ``(z_r, F, d)``: road (m), magnet force (N, positive downward on the seat),
        seat disturbance (N, positive downward).
    rhs : sympy.Matrix
        ẋ, solved from :func:`equations_of_motion`.

    Solved once per combination of forces and kept in the content cache (a process that
    builds a loop finds it there instead of running Lagrange's equations and the solve);
    each call returns its own copy of ``X`` and ``rhs``.
    """
    X, inputs, rhs = _plant_rhs(bool(with_magnet), bool(with_disturbance))
    return sp.Matrix(X), inputs, sp.Matrix(rhs)


@lru_cache(maxsize=None)
def _plant_rhs(with_magnet: bool, with_disturbance: bool):
    return memoized("symbolic_plant_rhs", ("plant_rhs", with_magnet, with_disturbance,
                                           sp.__version__),
                    lambda: _solved_rhs(with_magnet, with_disturbance))


def _solved_rhs(with_magnet: bool, with_disturbance: bool):
    eqs = equations_of_motion(with_magnet, with_disturbance)
    z_s, z_c, z_t, z_r = _coords()
    X = sp.Matrix(PLANT_STATE)
    funcs = [z_s, z_c, z_t]
    accs = sp.solve(eqs, [f.diff(t, 2) for f in funcs], dict=True)[0]
    repl = {}
    for k, f in enumerate(funcs):
        repl[f.diff(t)] = X[2 * k + 1]
    for k, f in enumerate(funcs):
        repl[f] = X[2 * k]
    repl[z_r] = SYM["z_r"]
    rhs = []
    for k, f in enumerate(funcs):
        rhs.append(X[2 * k + 1])
        rhs.append(sp.expand(accs[f.diff(t, 2)].subs(repl)))
    return sp.ImmutableMatrix(X), (SYM["z_r"], SYM["F"], SYM["d"]), sp.ImmutableMatrix(rhs)


def coefficient_K():
    """K = μ0 N² S / 4, N m²/A² (Eq. 7)."""
    return SYM["mu_0"] * SYM["N"] ** 2 * SYM["S"] / 4


def force_law(i=None, delta=None):
    """Attraction of one magnet, F = K i² / δ² (Eq. 5 with Eq. 7), N."""
    i = SYM["i"] if i is None else i
    delta = SYM["delta"] if delta is None else delta
    return SYM["K"] * i ** 2 / delta ** 2


def gaps(x1=None, z_c=None):
    """Gaps of the upper and lower magnet to the armature (Eq. 10, 11), m.

    Returns
    -------
    dict
        ``{"upper": δ_u, "lower": δ_d}`` with δ_u = z0 + z_c − z_s and
        δ_d = gap_total − δ_u.
    """
    x1 = SYM["x1"] if x1 is None else x1
    z_c = SYM["z_c"] if z_c is None else z_c
    delta_u = SYM["z0"] + z_c - x1
    return {"upper": delta_u, "lower": SYM["gap_total"] - delta_u}


def magnet_for_force(F):
    """The magnet that produces a force of this sign (Sec. 2.2.2): F > 0 → lower."""
    return "lower" if F > 0 else "upper"


def signed_magnet_force(i_upper, i_lower, delta_upper, delta_lower):
    """Net magnet force on the seat, positive downward, N.

    The lower magnet pulls the seat down, the upper one pulls it up.
    """
    return force_law(i_lower, delta_lower) - force_law(i_upper, delta_upper)


@dataclass(frozen=True)
class AffineSystem:
    """A SISO control-affine system ẋ = f(x) + g(x) u, y = h(x).

    Attributes
    ----------
    x : sympy.Matrix
        State vector (column).
    f, g : sympy.Matrix
        Drift and input vector fields (columns, same length as ``x``).
    h : sympy.Expr
        Output.
    u : sympy.Symbol
        The input symbol.
    name : str
    """

    x: sp.Matrix
    f: sp.Matrix
    g: sp.Matrix
    h: sp.Expr
    u: sp.Symbol
    name: str = "system"

    def rhs(self):
        """ẋ = f + g u."""
        return self.f + self.g * self.u


def seat_subsystem(magnet: str = "lower") -> AffineSystem:
    """The seat subsystem in affine form (Eq. 12–16), derived from the seat equation.

    x = [x1, x2] = [z_s, ż_s]; the body motion z_c, ż_c enters as a measured exogenous
    signal (symbols ``z_c``, ``dz_c``); u = i² (A²); y = x1. The active gap is kept as
    δ(x1), an unspecified function of x1 (the paper's "primary function of x1"), so the
    linearization does not depend on which magnet is active; substitute
    :func:`gaps` for the numbers.

    Parameters
    ----------
    magnet : {"lower", "upper"}
        ``lower`` gives the paper's form g = [0, −K/(δ² m_s)] (F > 0); ``upper`` flips
        the sign of g.

    Raises
    ------
    ValueError
        For any other magnet name.
    """
    if magnet not in MAGNETS:
        raise ParameterError(f"magnet = {magnet!r} is not allowed; choose one of lower, upper")
    s = SYM
    x1, x2, u = s["x1"], s["x2"], s["u"]
    delta = DELTA
    seat_eq = equations_of_motion(with_magnet=True)[0]
    z_s, z_c, _, _ = _coords()
    sign = 1 if magnet == "lower" else -1
    acc = sp.solve(seat_eq, z_s.diff(t, 2))[0]
    acc = acc.subs({s["F"]: sign * s["K"] * u / delta ** 2})
    acc = acc.subs({z_s.diff(t): x2, z_c.diff(t): s["dz_c"]}).subs({z_s: x1, z_c: s["z_c"]})
    acc = sp.expand(acc)
    g2 = sp.simplify(acc.diff(u))
    f2 = sp.expand(acc - g2 * u)
    return AffineSystem(
        x=sp.Matrix([x1, x2]),
        f=sp.Matrix([x2, f2]),
        g=sp.Matrix([0, g2]),
        h=x1,
        u=u,
        name=f"seat ({magnet} magnet)",
    )


def display_names(expr):
    """Replace δ(x1) by the plain symbol ``delta`` for printing and JSON output."""
    expr = sp.sympify(expr)
    return expr.subs(sp.Derivative(DELTA, SYM["x1"]), DISPLAY["ddelta_dx1"]).subs(
        DELTA, DISPLAY["delta"])
