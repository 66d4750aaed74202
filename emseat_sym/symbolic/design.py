"""Stage 3 — design: specs → ζ, ωn → poles → gains; the integral sliding-mode law.

Everything here is symbolic and derived:

* :func:`spec_bounds` solves Eq. 28 for the smallest damping ratio and natural frequency
  that meet an overshoot and a peak-time specification (Eq. 29);
* :func:`state_feedback` matches the characteristic polynomial of the Brunovsky loop
  A − B K_T with the one the chosen poles give (Eq. 30–31) and picks the prefilter L from
  the final-value theorem (Eq. 32–33); :func:`state_feedback_from_gains` takes printed
  gains instead and recovers their poles;
* :func:`integral_sliding_mode` builds the integral sliding surface (Eq. 36), its coefficients c0, c1 from
  assigned poles (Eq. 42–43) and the control v = v_eq + v_s from the reaching law
  ṡ = −ε sgn(s) − λ s (Eq. 45–47);
* :mod:`emseat_sym.symbolic.laws` turns a law for v into coil currents.

Examples
--------
>>> b = spec_bounds(Specs(0.03, 0.15))
>>> round(float(b.zeta_min), 3), round(float(b.wn_min), 2)
(0.745, 31.39)
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from emseat_sym.errors import SpecError
from emseat_sym.symbolic.linearize import brunovsky
from emseat_sym.symbolic.symbols import SGN_S, V, XI, YD, Z, s

__all__ = [
    "Specs",
    "SpecBounds",
    "StateFeedbackDesign",
    "IsmcDesign",
    "exact",
    "spec_bounds",
    "second_order_poles",
    "zeta_wn_from_poles",
    "state_feedback",
    "state_feedback_from_gains",
    "integral_sliding_mode",
    "pole_placement",
    "ismc_law",
    "sfc_law",
]


def exact(value):
    """A float from the parameters as an exact SymPy rational (0.75 → 3/4)."""
    try:
        return _exact(value)
    except TypeError:                       # not hashable
        return sp.nsimplify(value, rational=True)


@lru_cache(maxsize=1024, typed=True)
def _exact(value):
    # SymPy's search for a simple number behind a float costs milliseconds for values
    # such as 68.63: each value is converted once per process
    return sp.nsimplify(value, rational=True)


# --------------------------------------------------------------------------- specs
@dataclass(frozen=True)
class Specs:
    """Step-response specifications of the closed loop (Sec. 3.1).

    Attributes
    ----------
    overshoot_max : float
        Largest overshoot as a fraction (0.03 = 3 %), in (0, 1).
    peak_time_max : float
        Largest peak time, s, > 0.

    Raises
    ------
    SpecError
        If a value is out of range or not finite.
    """

    overshoot_max: float
    peak_time_max: float

    def __post_init__(self):
        import math
        os_, tp = self.overshoot_max, self.peak_time_max
        if not (isinstance(os_, (int, float)) and math.isfinite(os_) and 0 < os_ < 1):
            raise SpecError(f"overshoot_max = {os_!r} is out of range; allowed (0, 1) "
                            "as a fraction (0.03 = 3 %)")
        if not (isinstance(tp, (int, float)) and math.isfinite(tp) and tp > 0):
            raise SpecError(f"peak_time_max = {tp!r} s is out of range; allowed (0, inf) s")


@dataclass(frozen=True)
class SpecBounds:
    """Smallest ζ and ωn that meet the specs (Eq. 29).

    Attributes
    ----------
    zeta_min : sympy.Expr
        ζ with overshoot e^{−ζπ/√(1−ζ²)} equal to the limit.
    wn_min : sympy.Expr
        ωn with peak time π/(ωn √(1−ζ²)) equal to the limit at ζ = ζ_min, rad/s.
    zeta_formula, wn_formula : sympy.Expr
        The same in closed form, in the symbols ``sigma`` and ``t_p``.
    """

    zeta_min: sp.Expr
    wn_min: sp.Expr
    zeta_formula: sp.Expr
    wn_formula: sp.Expr

    def wn_min_at(self, zeta, peak_time_max):
        """Smallest ωn meeting the peak time for a given ζ < 1, rad/s."""
        return sp.pi / (exact(peak_time_max) * sp.sqrt(1 - exact(zeta) ** 2))


def spec_bounds(specs: Specs) -> SpecBounds:
    """Solve Eq. 28 for the bounds of Eq. 29.

    The overshoot equation is squared after taking logarithms, solved for ζ, and the
    positive root kept; the peak-time equation is solved for ωn.
    """
    zeta = sp.Symbol("zeta", positive=True)
    wn = sp.Symbol("omega_n", positive=True)
    sigma = sp.Symbol("sigma", positive=True)
    tp = sp.Symbol("t_p", positive=True)
    # ln σ = −ζπ/√(1−ζ²)  ⇒  ζ²π² = ln²σ (1 − ζ²)
    roots = sp.solve(sp.Eq(zeta ** 2 * sp.pi ** 2, sp.log(sigma) ** 2 * (1 - zeta ** 2)), zeta)
    zeta_formula = [r for r in roots if r.is_positive is not False][0]
    wn_formula = sp.solve(sp.Eq(tp, sp.pi / (wn * sp.sqrt(1 - zeta ** 2))), wn)[0]
    subs = {sigma: exact(specs.overshoot_max), tp: exact(specs.peak_time_max)}
    zeta_min = zeta_formula.subs(subs)
    wn_min = wn_formula.subs({zeta: zeta_min, **subs})
    return SpecBounds(zeta_min=zeta_min, wn_min=wn_min,
                      zeta_formula=zeta_formula,
                      wn_formula=wn_formula.subs(zeta, zeta_formula))


def second_order_poles(zeta, wn):
    """Poles −ζωn ± jωn√(1−ζ²) (Eq. 30); real pair for ζ ≥ 1.

    Returns
    -------
    tuple of sympy.Expr
        Two poles, exact.
    """
    zeta, wn = exact(zeta), exact(wn)
    if zeta <= 0 or wn <= 0:
        raise SpecError(f"zeta = {zeta}, wn = {wn} must both be positive")
    root = sp.sqrt(zeta ** 2 - 1)
    return (sp.expand(-zeta * wn + wn * root), sp.expand(-zeta * wn - wn * root))


def zeta_wn_from_poles(poles):
    """ζ and ωn of a stable second-order pole pair (via s² + 2ζωn s + ωn²)."""
    a1, a0 = _monic_coefficients(poles)
    if not (a0 > 0 and a1 > 0):
        raise SpecError(f"poles {[complex(p) for p in poles]} are not a stable pair; "
                        "allowed: both in the open left half-plane")
    wn = sp.sqrt(a0)
    return sp.simplify(a1 / (2 * wn)), sp.simplify(wn)


def _monic_coefficients(poles):
    """[a_{n−1}, …, a_0] of ∏(s − p)."""
    poly = sp.Poly(sp.expand(sp.prod([s - p for p in poles])), s)
    # The poles are exact already; nsimplify here would hunt for closed forms (slow).
    coeffs = [sp.simplify(c) for c in poly.all_coeffs()[1:]]
    return coeffs


# --------------------------------------------------------------------------- state feedback
@dataclass(frozen=True)
class StateFeedbackDesign:
    """v = L v_c − K_T z for the Brunovsky chain (Eq. 26, 34).

    Attributes
    ----------
    name : str
    zeta, wn : sympy.Expr
        Damping ratio and natural frequency of the closed loop.
    poles : tuple of sympy.Expr
    k : tuple of sympy.Expr
        K_T = [k1, k2] (k1 on z1, 1/s², k2 on z2, 1/s).
    L : sympy.Expr
        Prefilter giving unit static gain (Eq. 33), 1/s².
    char_poly : sympy.Expr
        det(sI − (A − B K_T)).
    law : sympy.Expr
        v in terms of z1, z2 and y_d.
    """

    name: str
    zeta: sp.Expr
    wn: sp.Expr
    poles: tuple
    k: tuple
    L: sp.Expr
    char_poly: sp.Expr
    law: sp.Expr

    def closed_loop(self):
        """(A − B K_T, B L, C) of the linear loop from v_c to y."""
        A, B, C = brunovsky(len(self.k))
        K = sp.Matrix([list(self.k)])
        return A - B * K, B * self.L, C


def _gain_matching(poles):
    """K_T and L by coefficient matching for a chain of len(poles) integrators."""
    r = len(poles)
    A, B, C = brunovsky(r)
    ks = sp.symbols(f"k1:{r + 1}")
    K = sp.Matrix([ks])
    Acl = A - B * K
    char = sp.expand((s * sp.eye(r) - Acl).det())
    target = sp.expand(sp.prod([s - p for p in poles]))
    eqs = sp.Poly(char - target, s).all_coeffs()
    sol = sp.solve(eqs, ks, dict=True)[0]
    kvals = tuple(sp.simplify(sol[k]) for k in ks)
    Lsym = sp.Symbol("L")
    Acl_num = Acl.subs(sol)
    # Final-value theorem: G(0) = C (−Acl)^{-1} B L = 1 (Eq. 33).
    dc = (C * (-Acl_num).inv() * B)[0, 0] * Lsym
    Lval = sp.simplify(sp.solve(sp.Eq(dc, 1), Lsym)[0])
    return kvals, Lval, sp.expand(char.subs(sol))


def pole_placement(poles):
    """Gains of a chain of ``len(poles)`` integrators z_r⁽ʳ⁾ = v placed at ``poles``.

    Returns ``(k, L, char_poly)``: v = L y_d − Σ k_i z_i puts the closed-loop poles at
    ``poles`` with unit static gain from y_d to z_1 (Eq. 30–33 for any order).

    Examples
    --------
    >>> k, L, _ = pole_placement((-1, -2, -3))
    >>> k, L
    ((6, 11, 6), 6)
    """
    return _gain_matching(tuple(poles))


def sfc_law(k, L):
    """v = L y_d − Σ k_i z_i (Eq. 26, 34); gains may be numbers or symbols."""
    return sp.expand(L * YD - sum(ki * zi for ki, zi in zip(k, Z)))


def state_feedback(zeta, wn, name: str = "state_feedback") -> StateFeedbackDesign:
    """Pole placement from a chosen ζ and ωn (Eq. 30–34)."""
    poles = second_order_poles(zeta, wn)
    k, L, char = _gain_matching(poles)
    z_, w_ = zeta_wn_from_poles(poles)
    return StateFeedbackDesign(name=name, zeta=z_, wn=w_, poles=poles, k=k, L=L,
                               char_poly=char, law=sfc_law(k, L))


def state_feedback_from_gains(k1, k2, L, name: str = "given_gains") -> StateFeedbackDesign:
    """A design from printed gains: its poles, ζ and ωn are recovered from them."""
    k = (exact(k1), exact(k2))
    Lx = exact(L)
    char = sp.expand(s ** 2 + k[1] * s + k[0])
    poles = tuple(sp.roots(sp.Poly(char, s), multiple=True))
    z_, w_ = zeta_wn_from_poles(poles)
    return StateFeedbackDesign(name=name, zeta=z_, wn=w_, poles=poles, k=k, L=Lx,
                               char_poly=char, law=sfc_law(k, Lx))


# --------------------------------------------------------------------------- ISMC
@dataclass(frozen=True)
class IsmcDesign:
    """Integral sliding-mode design (Eq. 35–47).

    Attributes
    ----------
    poles : tuple of sympy.Expr
        Assigned poles of the sliding dynamics.
    c0, c1 : sympy.Expr
        Surface coefficients, s² + c1 s + c0 (Eq. 42–43); c0 in 1/s², c1 in 1/s.
    epsilon : sympy.Expr
        Switching gain ε of the reaching law, m/s² (s is in m/s).
    lam : sympy.Expr
        Proportional gain λ of the reaching law, 1/s.
    error : sympy.Expr
        e = z1 − y_d (Eq. 35).
    surface : sympy.Expr
        s = c1 z1 + z2 + c0 ξ with ξ = ∫e dt (Eq. 36).
    surface_rate : sympy.Expr
        ṡ along ż1 = z2, ż2 = v, ξ̇ = e (Eq. 37).
    v_eq, v_s, law : sympy.Expr
        Equivalent control (Eq. 38), switching part and v = v_eq + v_s (Eq. 47).
    sliding_poly : sympy.Expr
        Characteristic polynomial of the motion on s = 0 (Eq. 42).
    """

    poles: tuple
    c0: sp.Expr
    c1: sp.Expr
    epsilon: sp.Expr
    lam: sp.Expr
    error: sp.Expr
    surface: sp.Expr
    surface_rate: sp.Expr
    v_eq: sp.Expr
    v_s: sp.Expr
    law: sp.Expr
    sliding_poly: sp.Expr

    def linear_closed_loop(self):
        """The loop with the reaching law's linear part (ε sgn(s) left out).

        Returns
        -------
        A, B, C : sympy.Matrix
            States [z1, z2, ξ], input y_d, output z1.
        """
        states = sp.Matrix([Z[0], Z[1], XI])
        lin_law = self.law.subs(sp.sign(self.surface), 0)
        rhs = sp.Matrix([Z[1], lin_law, self.error])
        A = rhs.jacobian(states)
        B = rhs.jacobian(sp.Matrix([YD]))
        C = sp.Matrix([[1, 0, 0]])
        return A, B, C


def integral_sliding_mode(poles, epsilon, lam) -> IsmcDesign:
    """Integral sliding-mode controller for the double integrator (Eq. 35–47).

    Parameters
    ----------
    poles : sequence of two complex or sympy numbers
        Poles of the sliding motion; the paper uses −40 ± 20j.
    epsilon, lam : float
        Reaching-law gains ε ≥ 0 and λ ≥ 0 (Eq. 45).
    """
    if float(epsilon) < 0 or float(lam) < 0:
        raise SpecError(f"epsilon = {epsilon!r} and lam = {lam!r} must be >= 0")
    poles = tuple(sp.nsimplify(p) for p in poles)
    c1, c0 = _monic_coefficients(poles)
    eps, lamx = exact(epsilon), exact(lam)
    parts = ismc_law(c0, c1, eps, lamx)
    # Motion on the surface: s = 0 for all t ⇒ ṡ = 0 ⇒ z̈1 + c1 ż1 + c0 z1 = c0 y_d.
    sliding_poly = sp.expand(s ** 2 + c1 * s + c0)
    return IsmcDesign(poles=poles, c0=c0, c1=c1, epsilon=eps, lam=lamx,
                      sliding_poly=sliding_poly, **parts)


def ismc_law(c0, c1, epsilon, lam) -> dict:
    """Surface, ṡ and control of the integral sliding mode (Eq. 35–38, 45, 47).

    The coefficients may be numbers or symbols (the embeddable C keeps them as
    parameters).

    Returns
    -------
    dict
        ``error`` e = z1 − y_d, ``surface`` s = c1 z1 + z2 + c0 ξ, ``surface_rate`` ṡ
        along ż1 = z2, ż2 = v, ξ̇ = e, ``v_eq`` (ṡ = 0), ``law`` (ṡ = −ε sgn s − λ s)
        and ``v_s`` = law − v_eq.
    """
    e = Z[0] - YD
    surface = c1 * Z[0] + Z[1] + c0 * XI
    rate = (sp.Matrix([surface]).jacobian(sp.Matrix([Z[0], Z[1], XI]))
            * sp.Matrix([Z[1], V, e]))[0, 0]
    # ṡ is affine in v (s is linear in z2): ṡ = a v + b, so ṡ = r gives v = (r − b)/a.
    a = sp.expand(rate).coeff(V)
    b = sp.expand(rate - a * V)
    if a == 0 or a.has(V):
        raise SpecError("the sliding surface's rate does not depend on v")
    v_eq = sp.expand(-b / a)
    # Solve with sgn(s) as a placeholder: sympy would otherwise rewrite sign into Abs.
    sgn = SGN_S
    reach = -epsilon * sgn - lam * surface
    law = sp.expand((reach - b) / a).subs(sgn, sp.sign(surface))
    return {"error": e, "surface": surface, "surface_rate": rate, "v_eq": v_eq,
            "v_s": sp.expand(law - v_eq), "law": law}
