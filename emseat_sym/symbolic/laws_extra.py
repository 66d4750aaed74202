"""Stronger laws and fairer targets: integral state feedback, a boundary-layer sliding
mode, anti-windup for the integral, and a low-passed target.

Each builder returns a :class:`~emseat_sym.symbolic.laws.ControllerLaw` (or the design of
v it is made from) in the same z-coordinates and with the same linearizing current law
(Eq. 18, 24, 27) as the paper's controllers, so that every backend (CasADi closed loop,
NumPy twin, python-control models) runs them unchanged.

* :func:`integral_state_feedback` — state feedback with the error integral ξ (LQI-like):
  v = −k_ξ ξ − k1 z1 − k2 z2 on the chain ξ̇ = z1 − y_d, ż1 = z2, ż2 = v, with three
  poles: the pair the specs give (Eq. 29–30) and a real pole
  :data:`INTEGRAL_POLE_FACTOR` times farther out than the pair's real part, so the pair
  stays dominant. The integral removes the static error a constant disturbance force
  leaves under plain state feedback. The target enters through the integral only (no
  feedforward of y_d, L = 0): a feedforward k1 y_d would put a zero at −k_ξ/k1 and
  give about 27 % overshoot; without it the loop from y_d has the three poles alone.
* :func:`boundary_layer_sliding_mode` — the integral sliding mode (Eq. 36–47) with a
  switching gain ε that exceeds the matched disturbance bound |d|/m_s
  (:func:`switching_gain`) and sat(s/φ) in place of sgn(s). φ follows
  :func:`boundary_layer_width`: inside the layer the switching term acts as a gain ε/φ
  on s equal to λ, so the sampled reaching dynamics have the gain 2λ and 2λ T_s ≤ 1 at
  the paper's values (no sign flip of s from one sample to the next).
* :func:`with_anti_windup` — conditional integration: ξ is held while the active magnet's
  unsaturated current δ √(|F|/K) exceeds i_max (the clamp form of anti-windup).
* :func:`lowpass_target_law` — a target that follows the body only slowly:
  y_d = z_c − HP(z_c) = LP(z_c), a first-order low-pass at :data:`TARGET_CORNER_HZ`
  whose state is the law's ξ (ξ̇ = ω_f (z_c − ξ)). Below the corner the seat moves with
  the body, so the magnets do not fight the spring there; above it the seat is held
  still in space (skyhook-like), where Wk weights the vibration.

Examples
--------
>>> d = integral_state_feedback(0.75, 40)
>>> [round(float(k)) for k in d.k]
[240000, 10600, 210]
>>> round(float(boundary_layer_width(15, 500)), 3)
0.03
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import sympy as sp

from emseat_sym.errors import SpecError
from emseat_sym.symbolic.coil_control import pole_placement
from emseat_sym.symbolic.design import exact, ismc_law, second_order_poles
from emseat_sym.symbolic.laws import ControllerLaw, controller_law
from emseat_sym.symbolic.linearize import Linearization
from emseat_sym.symbolic.minmax import max_of, min_of
from emseat_sym.symbolic.model import gaps
from emseat_sym.symbolic.symbols import I_MAX, SYM, TS, XI, YD, Z

__all__ = [
    "INTEGRAL_POLE_FACTOR",
    "EPSILON_MARGIN",
    "TARGET_CORNER_HZ",
    "IntegralFeedbackDesign",
    "BoundaryLayerDesign",
    "integral_state_feedback",
    "switching_gain",
    "boundary_layer_width",
    "boundary_layer_sliding_mode",
    "with_anti_windup",
    "lowpass_target_law",
    "saturation",
]

INTEGRAL_POLE_FACTOR = 5
"""The integral state feedback's real pole is this many times the pair's real part."""

EPSILON_MARGIN = sp.Rational(3, 2)
"""The boundary-layer sliding mode's ε is this factor above the disturbance bound."""

TARGET_CORNER_HZ = sp.Rational(2, 5)
"""Corner of the low-passed target, Hz: the lower band limit of the Wk weighting
(ISO 2631-1), below which vibration does not count towards a_w."""


@dataclass(frozen=True)
class IntegralFeedbackDesign:
    """v = −k_ξ ξ − k1 z1 − k2 z2 with ξ̇ = z1 − y_d (the target enters through ξ).

    Attributes
    ----------
    name : str
    poles : tuple of sympy.Expr
        The specs' pair and the real pole.
    k : tuple of sympy.Expr
        (k_ξ, k1, k2): 1/s³, 1/s², 1/s.
    L : sympy.Expr
        Feedforward of y_d, 1/s² (0: the integral alone gives the unit static gain).
    char_poly : sympy.Expr
    law : sympy.Expr
        v in z1, z2, y_d and ξ.
    """

    name: str
    poles: tuple
    k: tuple
    L: sp.Expr
    char_poly: sp.Expr
    law: sp.Expr

    def closed_loop(self):
        """(A, B, C) of the linear loop, states [z1, z2, ξ], input y_d, output z1."""
        states = sp.Matrix([Z[0], Z[1], XI])
        rhs = sp.Matrix([Z[1], self.law, Z[0] - YD])
        return rhs.jacobian(states), rhs.jacobian(sp.Matrix([YD])), sp.Matrix([[1, 0, 0]])


def integral_state_feedback(zeta, wn, factor=INTEGRAL_POLE_FACTOR,
                            name: str = "integral_state_feedback") -> IntegralFeedbackDesign:
    """Three-pole design from the same specs: −ζωn ± jωn√(1−ζ²) and −factor·ζωn.

    The augmented chain (ξ, z1, z2) is a chain of three integrators, so
    :func:`~emseat_sym.symbolic.coil_control.pole_placement` gives its gains by
    coefficient matching: s³ + k2 s² + k1 s + k_ξ = ∏(s − p).
    """
    pair = second_order_poles(zeta, wn)
    real = -exact(factor) * exact(zeta) * exact(wn)
    chain = pole_placement(pair + (real,))
    k_xi, k1, k2 = chain.k
    law = sp.expand(-k_xi * XI - k1 * Z[0] - k2 * Z[1])
    return IntegralFeedbackDesign(name=name, poles=chain.poles, k=(k_xi, k1, k2), L=sp.S(0),
                                  char_poly=chain.char_poly, law=law)


def saturation(x):
    """sat(x) = min(1, max(−1, x)) (built without comparing a long x with ±1, which
    cannot be ordered when x depends on the signals, :mod:`~emseat_sym.symbolic.minmax`)."""
    return min_of(1, max_of(-1, x))


def switching_gain(d_amp, m_s, margin=EPSILON_MARGIN):
    """ε = margin · |d_amp| / m_s, m/s²: above the matched disturbance's acceleration."""
    return exact(margin) * abs(exact(d_amp)) / exact(m_s)


def boundary_layer_width(epsilon, lam):
    """φ = ε / λ, m/s: inside the layer the switching term adds a gain ε/φ = λ on s."""
    lam = exact(lam)
    if lam <= 0:
        raise SpecError(f"lam = {lam} must be > 0 for a boundary layer")
    return exact(epsilon) / lam


@dataclass(frozen=True)
class BoundaryLayerDesign:
    """Integral sliding mode with sat(s/φ) (Eq. 36–47 with a boundary layer).

    Attributes
    ----------
    poles : tuple
    c0, c1, epsilon, lam, phi : sympy.Expr
        Surface coefficients, switching gain (m/s²), reaching gain (1/s), layer width
        (m/s).
    surface : sympy.Expr
    law : sympy.Expr
        v = v_eq − ε sat(s/φ) − λ s.
    """

    poles: tuple
    c0: sp.Expr
    c1: sp.Expr
    epsilon: sp.Expr
    lam: sp.Expr
    phi: sp.Expr
    surface: sp.Expr
    law: sp.Expr


def boundary_layer_sliding_mode(poles, epsilon, lam, phi) -> BoundaryLayerDesign:
    """The integral sliding mode's v with the switching term smoothed in a layer of φ."""
    poles = tuple(sp.nsimplify(p) for p in poles)
    poly = sp.Poly(sp.expand(sp.prod([sp.Symbol("s") - p for p in poles])), sp.Symbol("s"))
    c1, c0 = (sp.simplify(c) for c in poly.all_coeffs()[1:])
    eps, lamx, phix = exact(epsilon), exact(lam), exact(phi)
    parts = ismc_law(c0, c1, 0, lamx)        # v_eq − λ s
    s_ = parts["surface"]
    law = sp.expand(parts["law"]) - eps * saturation(s_ / phix)
    return BoundaryLayerDesign(poles=poles, c0=c0, c1=c1, epsilon=eps, lam=lamx, phi=phix,
                               surface=s_, law=law)


def with_anti_windup(law: ControllerLaw, name: str) -> ControllerLaw:
    """``law`` with its integral held while the active magnet's current saturates."""
    g = gaps()
    F = law.force
    mag = sp.sqrt(sp.Abs(F) / SYM["K"])
    saturated = sp.Or(sp.And(F > 0, g["lower"] * mag > I_MAX),
                      sp.And(F < 0, g["upper"] * mag > I_MAX))
    xi_next = sp.Piecewise((XI, saturated), (law.xi_next, True))
    return dataclasses.replace(law, name=name, xi_next=xi_next)


def lowpass_target_law(name: str, v_law, lin: Linearization | None = None,
                       corner_hz=TARGET_CORNER_HZ) -> ControllerLaw:
    """A law of v with y_d = LP(z_c), the low-pass state carried in ξ.

    ξ_{k+1} = ξ_k + T_s ω_f (z_c − ξ_k) (forward Euler of ξ̇ = ω_f (z_c − ξ)) and y_d = ξ.
    The law's ``ratio`` is 0: the target is no fixed fraction of z_c.
    """
    wf = 2 * sp.pi * exact(corner_hz)
    law = controller_law(name, sp.sympify(v_law).subs(YD, XI), 0, lin, integral=False)
    return dataclasses.replace(law, xi_next=XI + TS * wf * (SYM["z_c"] - XI))
