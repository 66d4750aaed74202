"""Negative-stiffness softening and skyhook damping from sensors a seat can carry.

The law asks the magnets for the force (positive downward on the seat, the convention of
Eq. 18)

    F = c_sky ŵ_s + c_rel (ż_s − ż_c) − k_soft (z_s − z_c),

that is an upward force −c_sky ŵ_s − c_rel (ż_s − ż_c) + k_soft (z_s − z_c) on the seat:

* ŵ_s is the seat's absolute velocity as a seat accelerometer gives it, integrated by a
  leaky integrator (corner :data:`LEAK_HZ`) so that its offset does not drift:
  ŵ_s = z̈_s / (s + ω_f) = s/(s + ω_f) · ż_s. The law carries the integrator's low-passed
  part in its state ξ (ξ̇ = ω_f (ż_s − ξ), forward Euler) and reads ŵ_s = ż_s − ξ, the
  same transfer written on the velocity the plant holds;
* z_s − z_c is the relative displacement sensor (the armature's stroke, Eq. 9), and
  ż_s − ż_c its rate; no absolute displacement enters the law;
* k_soft < k_s softens the seat spring to the natural frequency :data:`SOFT_HZ` on the
  seat mass, k_soft = k_s − m_s ω_t²; c_sky = 2 ζ_sky ω_t m_s and c_rel = 2 ζ_rel ω_t m_s
  with the damping ratios :data:`SKYHOOK_ZETA` and :data:`RELATIVE_ZETA` at ω_t. The
  gains are written in the controller's copy of k_s and m_s, so they follow the
  occupant the controller is told of.

The force goes through the same inversion as every current law of the seat (magnet
chosen by the sign of F, each current δ √(|F|/K) saturated at i_max, Eq. 27,
:func:`~emseat_sym.symbolic.laws.force_currents`).

The three design values are the optimum the toolkit finds at the paper's parameters
(:func:`emseat_sym.study.skyhook.tune_skyhook`: the Wk-weighted RMS seat acceleration on
the ISO 8608 road's spectrum at the study's speed, minimised with the RMS stroke held to
the conventional seat's), rounded to three digits; a test keeps them at that optimum.

Examples
--------
>>> g = skyhook_gains(35000.0, 80.0)
>>> round(g["k_soft"]), round(g["c_sky"]), round(g["c_rel"])
(23956, 665, 163)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from functools import lru_cache

from emseat_sym.control.laws.base import LawFamily
from emseat_sym.runs import LAW_SKYHOOK

__all__ = ["SOFT_HZ", "SKYHOOK_ZETA", "RELATIVE_ZETA", "LEAK_HZ", "skyhook_gains",
           "SkyhookDesign", "DESIGN_VALUES", "skyhook_design", "skyhook_law", "SKYHOOK"]

SOFT_HZ = Fraction(187, 100)
"""Natural frequency the softening leaves of the seat spring on the seat mass, Hz."""

SKYHOOK_ZETA = Fraction(354, 1000)
"""Skyhook damping ratio at the softened frequency, 1."""

RELATIVE_ZETA = Fraction(865, 10000)
"""Added relative (seat to floor) damping ratio at the softened frequency, 1."""

LEAK_HZ = Fraction(1, 10)
"""Corner of the seat accelerometer's leaky integrator, Hz: below the 0.4 Hz lower band
limit of the Wk weighting (ISO 2631-1), so the velocity estimate is whole in the band."""


def skyhook_gains(k_s, m_s, soft_hz=SOFT_HZ, zeta_sky=SKYHOOK_ZETA,
                  zeta_rel=RELATIVE_ZETA, leak_hz=LEAK_HZ, pi=math.pi) -> dict:
    """``k_soft`` (N/m), ``c_sky``, ``c_rel`` (N s/m) and ``w_f`` (rad/s) of the law for a
    seat of stiffness ``k_s`` and mass ``m_s``; numbers or SymPy expressions (pass
    ``pi=sympy.pi`` with symbols)."""
    w_t = 2 * pi * soft_hz
    return {"k_soft": k_s - m_s * w_t ** 2, "c_sky": 2 * zeta_sky * w_t * m_s,
            "c_rel": 2 * zeta_rel * w_t * m_s, "w_f": 2 * pi * leak_hz}


@dataclass(frozen=True)
class SkyhookDesign:
    """The law's design values (exact) and its force in the measured signals.

    Attributes
    ----------
    soft_hz, zeta_sky, zeta_rel, leak_hz : sympy.Expr
    force : sympy.Expr
        F in x1, x2, z_c, dz_c, ξ and the controller's k_s, m_s, N.
    xi_next : sympy.Expr
        The leaky integrator's state after one sample, m/s.
    """

    soft_hz: object
    zeta_sky: object
    zeta_rel: object
    leak_hz: object
    force: object
    xi_next: object

    def law_template(self):
        """The form of the design's expressions with its four values as symbols
        (:class:`~emseat_sym.symbolic.parametric.LawTemplate`), which
        :func:`skyhook_design` puts the values into."""
        return _form()

    def template_values(self) -> tuple:
        """The design values in :meth:`law_template`'s order."""
        return (self.soft_hz, self.zeta_sky, self.zeta_rel, self.leak_hz)


def skyhook_law(name: str, design: SkyhookDesign):
    """The sampled current law of ``design``
    (:class:`~emseat_sym.symbolic.laws.ControllerLaw`, its ratio 0: no target)."""
    import sympy as sp
    from emseat_sym.symbolic.laws import ControllerLaw, force_currents
    from emseat_sym.symbolic.symbols import SYM, XI
    x1, x2, z_c, dz_c = (SYM[n] for n in ("x1", "x2", "z_c", "dz_c"))
    F = design.force
    # the seat acceleration the model gives under F (what v is for the other laws)
    v = sp.expand((SYM["k_s"] * (z_c - x1) + SYM["c_s"] * (dz_c - x2) - F) / SYM["m_s"])
    i_upper, i_lower = force_currents(F)
    return ControllerLaw(name=name, v=v, force=F, i_upper=i_upper, i_lower=i_lower,
                         xi_next=design.xi_next, ratio=sp.Integer(0))


DESIGN_VALUES = (SOFT_HZ, SKYHOOK_ZETA, RELATIVE_ZETA)
"""The design values the law carries by default: (f_t in Hz, ζ_sky, ζ_rel)."""


@lru_cache(maxsize=1)
def _form():
    """The design's force and ξ update with (f_t, ζ_sky, ζ_rel, f_leak) as symbols,
    written once per process."""
    import sympy as sp
    from emseat_sym.symbolic.parametric import LawTemplate
    from emseat_sym.symbolic.symbols import SYM, TS, XI
    x1, x2, z_c, dz_c = (SYM[n] for n in ("x1", "x2", "z_c", "dz_c"))
    names = ("soft_hz", "zeta_sky", "zeta_rel", "leak_hz")
    symbols = tuple(sp.Symbol(f"_gain_skyhook_{n}", positive=True) for n in names)
    g = skyhook_gains(SYM["k_s"], SYM["m_s"], *symbols, pi=sp.pi)
    force = sp.expand(g["c_sky"] * (x2 - XI) + g["c_rel"] * (x2 - dz_c)
                      - g["k_soft"] * (x1 - z_c))
    return LawTemplate("SkyhookDesign", names, symbols, None,
                       (("force", force), ("xi_next", XI + TS * g["w_f"] * (x2 - XI))))


def skyhook_design(values=DESIGN_VALUES) -> SkyhookDesign:
    """The law's design for ``values`` = (f_t in Hz, ζ_sky, ζ_rel), exact fractions or
    numbers (a number is taken as the fraction of its decimal digits, so a design is
    known by what it prints); the default :data:`DESIGN_VALUES` is the family's design.
    Its expressions are the form's (:meth:`SkyhookDesign.law_template`) with the values
    put in."""
    import sympy as sp
    from emseat_sym.symbolic.parametric import substituted_fields
    values = [sp.Rational(q.numerator, q.denominator) if isinstance(q, Fraction)
              else sp.Rational(repr(float(q)))
              for q in (*values, LEAK_HZ)]
    form = _form()
    made = substituted_fields(dict(form.fields), dict(zip(form.symbols, values)))
    return SkyhookDesign(*values, **made)


class _Skyhook(LawFamily):
    def designs(self, params) -> dict:
        return {"softening_skyhook": skyhook_design()}

    def current_law(self, run, designs, ratio, lin):
        return skyhook_law(run.name, designs[run.design])


SKYHOOK = _Skyhook(LAW_SKYHOOK, "negative-stiffness softening and skyhook damping from a "
                   "seat accelerometer and the relative displacement")
"""The family: the seat's and the body's motion as measured (the seat velocity only
through the leaky integrator, displacements only as their difference); not in the
embeddable C."""
