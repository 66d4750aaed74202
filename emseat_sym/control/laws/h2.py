"""A frequency-weighted H2 / LQG comfort law from sensors a seat can carry.

The law is the discrete LQG of :mod:`emseat_sym.control.h2_synthesis`: the car linearized
about rest with the force F as its input, the ISO 8608 road's shaping filter and the
ISO 2631-1 Wk weighting of the seat acceleration as states, the cost
E[a_w² + ρ_t (z_s − z_c)² + ρ_F F²], and a Kalman filter on what a seat carries:

* the seat's and the floor's accelerometers, integrated by leaky integrators (corner
  :data:`~emseat_sym.control.laws.skyhook.LEAK_HZ`, as the skyhook law's): the law's
  states ξ (seat) and ξ_c (floor), ξ̇ = ω_f (ż − ξ) by forward Euler, give the velocities
  v_s = ż_s − ξ and v_c = ż_c − ξ_c, the accelerometers' z̈ / (s + ω_f) written on the
  velocities the plant holds;
* the relative displacement z_s − z_c (the armature's stroke, Eq. 9);

no absolute displacement enters the law. Each sample the filter corrects its prior
estimate x̂⁻ (the 17 states of :data:`~emseat_sym.control.h2_synthesis.DESIGN_STATES`,
the law's further states after ξ_c) with the measurements, the force is F = −K x̂ (positive
downward on the seat, Eq. 18), and the prior of the next sample is A_d x̂ + B_d F̃ with F̃
the force the saturated currents make (F clipped to K i_max² / δ² of the magnet that
pulls), so a saturated current does not wind the estimate up.

The force goes through the inversion of every current law of the seat
(:func:`~emseat_sym.symbolic.laws.force_currents`: the magnet chosen by the sign of F,
each current δ √(|F|/K) saturated at i_max, Eq. 27). The gains are designed for the
nominal plant, road and sample time of the parameters and carried rounded to
:data:`DIGITS` significant digits, so the printed law does not depend on the last bits
of the Riccati solutions.

The law's expressions have one form for every plant and weight: sums of the gains times
the estimate's states and the measurements, and the force applied. That form, with the
gains as symbols (:func:`law_form`), is written once per layout of the estimate and kept
in the content cache; a design puts its rounded gains into it by substitution
(:func:`~emseat_sym.symbolic.parametric.substitute`, the same expressions as written
out term by term), and the parametric derivation derives the law of the form once.

The design values are :data:`WEIGHTS`: the force weight, the sensor noises and the force
error the filter allows are fixed; the stroke weight ρ_t is the one at which the linear
loop's RMS stroke on the road equals the conventional seat's
(:func:`emseat_sym.study.h2.tune_h2`), rounded to three digits; a test keeps it there.
A seat to be built runs the same family with a frequency-shaped force weight
(``force_hf`` above ``force_hf_hz``) that makes it tolerate computation delay
(:func:`emseat_sym.study.h2.delay_weights`); its law then carries the low-passed force
as one more state, ``xh_F_lp``.

Examples
--------
>>> WEIGHTS.travel, WEIGHTS.force
(1060.0, 1e-07)
>>> len(estimate_names())
17
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

from emseat_sym.cache import memoized
from emseat_sym.control.laws.base import LawFamily
from emseat_sym.errors import ParameterError
from emseat_sym.control.laws.skyhook import LEAK_HZ
from emseat_sym.runs import LAW_H2

__all__ = ["H2Weights", "TRAVEL_WEIGHT", "FORCE_WEIGHT", "VELOCITY_NOISE", "STROKE_NOISE",
           "FORCE_NOISE", "WEIGHTS", "DIGITS", "FLOOR_INTEGRATOR", "estimate_names",
           "H2LawDesign", "applied_force", "delivered_states", "h2_design", "h2_law", "H2"]


@dataclass(frozen=True)
class H2Weights:
    """The design values of the law.

    Attributes
    ----------
    travel : float
        ρ_t, weight of the stroke against a_w, (m/s²)²/m².
    force : float
        ρ_F, weight of the force, (m/s²)²/N².
    velocity_noise : float
        RMS of the integrated accelerometers' noise over one sample, m/s.
    stroke_noise : float
        RMS of the relative displacement sensor's noise over one sample, m.
    force_noise : float
        Intensity of the force error the Kalman filter allows on the seat, N s^1/2.
    leak_hz : float
        Corner of the accelerometers' leaky integrators, Hz.
    force_hf : float
        ρ_h, weight of the force above ``force_hf_hz`` (the frequency-shaped force
        weight, :mod:`~emseat_sym.control.h2_synthesis`), (m/s²)²/N²; 0: none.
    force_hf_hz : float
        Its corner f_h, Hz.
    """

    travel: float
    force: float
    velocity_noise: float
    stroke_noise: float
    force_noise: float
    leak_hz: float
    force_hf: float = 0.0
    force_hf_hz: float = 20.0


TRAVEL_WEIGHT = 1060.0
"""ρ_t, the stroke's weight against a_w, (m/s²)²/m²."""

FORCE_WEIGHT = 1e-7
"""ρ_F, the force's weight against a_w, (m/s²)²/N²."""

VELOCITY_NOISE = 1e-4
"""RMS noise of each integrated accelerometer per sample, m/s."""

STROKE_NOISE = 1e-5
"""RMS noise of the relative displacement sensor per sample, m."""

FORCE_NOISE = 30.0
"""Intensity of the force error the Kalman filter allows on the seat, N s^1/2."""

WEIGHTS = H2Weights(travel=TRAVEL_WEIGHT, force=FORCE_WEIGHT, velocity_noise=VELOCITY_NOISE,
                    stroke_noise=STROKE_NOISE, force_noise=FORCE_NOISE,
                    leak_hz=float(LEAK_HZ))
"""The law's design values."""

DIGITS = 10
"""Significant digits of the gains the law carries."""

DESIGN = "wk_lqg"
"""The design's key (:attr:`~emseat_sym.runs.Run.design`)."""



def estimate_names(states=None) -> tuple[str, ...]:
    """Names of the law's estimate states, ``xh_`` and the design model's state
    (``states``, default :data:`~emseat_sym.control.h2_synthesis.DESIGN_STATES`), in its
    order."""
    from emseat_sym.control.h2_synthesis import DESIGN_STATES
    return tuple(f"xh_{n}" for n in (DESIGN_STATES if states is None else states))

FLOOR_INTEGRATOR = "xi_c"
"""Name of the floor accelerometer's leaky-integrator state (m/s)."""


@dataclass(frozen=True)
class H2LawDesign:
    """The synthesized design and the law's expressions.

    Attributes
    ----------
    synthesis : emseat_sym.control.h2_synthesis.H2Design
        python-control's result (matrices at full precision).
    force : sympy.Expr
        F in x1, x2, z_c, dz_c, ξ and the estimate's prior.
    applied : sympy.Expr
        F̃, the force the saturated currents make, in F and the gaps.
    states : dict of sympy.Symbol to sympy.Expr
        ξ_c and the estimate's states after one sample.
    xi_next : sympy.Expr
        ξ after one sample.
    gains : tuple or None
        The rounded gains put into :func:`law_form` to make the expressions above, in
        its symbols' order (None for a design whose expressions were made otherwise).
    """

    synthesis: object
    force: object
    applied: object
    states: dict
    xi_next: object
    gains: tuple | None = field(default=None, compare=False)

    def law_template(self):
        """The form this design's expressions are made of
        (:class:`~emseat_sym.symbolic.parametric.LawTemplate`)."""
        return law_form(self.synthesis.states)

    def template_values(self):
        """:attr:`gains`: the values that put into :meth:`law_template` give this
        design's expressions."""
        return self.gains


def _rounded(x: float):
    """A gain as the law carries it; an exact zero where the synthesis gives 0, so that
    the term drops out of its sum."""
    import sympy as sp
    if float(x) == 0.0:
        return sp.Integer(0)
    return sp.Float(float(f"{float(x):.{DIGITS}g}"), 17)


def _signals(states):
    """The estimate's states, the measurements (:data:`MEASUREMENTS` of the synthesis:
    the integrated accelerometers' velocities and the stroke), ξ_c and F̃'s symbol."""
    import sympy as sp
    from emseat_sym.symbolic.symbols import SYM, XI
    x1, x2, z_c, dz_c = (SYM[n] for n in ("x1", "x2", "z_c", "dz_c"))
    xi_c = sp.Symbol(FLOOR_INTEGRATOR, real=True)
    xh = [sp.Symbol(n, real=True) for n in estimate_names(states)]
    return xh, [x2 - XI, dz_c - xi_c, x1 - z_c], xi_c


def _gain_rows(d) -> list:
    """The law's gains as rows of numbers: the force's (on the estimate's prior and
    the measurements), then each estimate state's (the same, and on F̃)."""
    import numpy as np
    n = len(d.states)
    post_x = np.eye(n) - d.M @ d.Cy                # x̂ = post_x x̂⁻ + M y
    Kx, Ky = -d.K @ post_x, -d.K @ d.M
    Ax, Ay = d.Ad @ post_x, d.Ad @ d.M
    return ([[*Kx[0], *Ky[0]]]
            + [[*Ax[k], *Ay[k], d.Bd[k, 0]] for k in range(n)])


def law_form(states):
    """The law's expressions for the estimate's states ``states`` with every gain a
    symbol (:class:`~emseat_sym.symbolic.parametric.LawTemplate`, fields ``force``,
    ``applied``, ``states``, ``xi_next``), written once per process and kept in the
    content cache."""
    return _kept_form(tuple(states))


@lru_cache(maxsize=None)
def _kept_form(states: tuple):
    import sympy as sp
    return memoized("h2_law_form", (states, sp.__version__), lambda: _written_form(states))


def _written_form(states):
    import sympy as sp
    from emseat_sym.symbolic.parametric import LawTemplate
    from emseat_sym.symbolic.symbols import TS, XI, SYM
    xh, y, xi_c = _signals(states)
    n, inputs = len(xh), [*xh, *y]
    names = [f"h2_{r}_{j}" for r in range(n + 1) for j in range(len(inputs) + (r > 0))]
    symbols = tuple(sp.Symbol(f"_gain_{q}", real=True) for q in names)
    rows, at = [], 0
    for r in range(n + 1):
        width = len(inputs) + (r > 0)
        rows.append(symbols[at:at + width])
        at += width
    force = sp.Add(*(c * q for c, q in zip(rows[0], inputs)))
    applied = applied_force(force)
    w_f = 2 * sp.pi * sp.Rational(LEAK_HZ.numerator, LEAK_HZ.denominator)
    out = {xi_c: xi_c + TS * w_f * (SYM["dz_c"] - xi_c)}
    out.update({q: sp.Add(*(c * e for c, e in zip(row, inputs))) + row[-1] * applied
                for q, row in zip(xh, rows[1:])})
    return LawTemplate(f"H2LawDesign[{','.join(states)}]", tuple(names), symbols, None,
                       (("force", force), ("applied", applied), ("states", out),
                        ("xi_next", XI + TS * w_f * (SYM["x2"] - XI))))


def applied_force(force):
    """F̃, the force the magnets' saturated currents make of the required ``force`` (F
    clipped to K i_max² / δ² of the magnet that pulls, Eq. 5 and 27): what the estimate's
    prediction is told the seat got on the current sources."""
    from emseat_sym.symbolic.minmax import max_of, min_of
    from emseat_sym.symbolic.model import gaps
    from emseat_sym.symbolic.symbols import I_MAX, SYM
    g = gaps()
    K_m = SYM["K"]
    # (no order between the force and the bounds can be proved: built without the search)
    return max_of(min_of(force, K_m * I_MAX ** 2 / g["lower"] ** 2),
                  -K_m * I_MAX ** 2 / g["upper"] ** 2)


def delivered_states(law, delivered) -> dict:
    """``law``'s further states with the force its estimate is told of replaced by
    ``delivered`` (an expression of the law's force: what another actuator's clipped
    command makes), so that the estimate follows what that actuator delivers. A law
    without the magnets' :func:`applied_force` in its states is given back as it is."""
    from emseat_sym.symbolic.symbols import SYM
    states = dict(getattr(law, "states", {}))
    if not states:
        return states
    swap = {applied_force(law.force): delivered}
    out = {q: e.xreplace(swap) for q, e in states.items()}
    if any(e.has(SYM["K"]) for e in out.values()):
        raise ParameterError(f"the states of {law.name!r} read the magnets' force in a form "
                             "other than applied_force(force); cannot tell them the force "
                             "the actuator delivers")
    return out


def h2_design(params, weights: H2Weights = WEIGHTS) -> H2LawDesign:
    """The law's design for ``params`` with the design values ``weights`` (default
    :data:`WEIGHTS`, the family's design; an actuator's own come from
    :func:`emseat_sym.study.comfort.comfort_designs`)."""
    from emseat_sym.control.h2_synthesis import synthesize
    from emseat_sym.symbolic.parametric import substituted_fields
    d = synthesize(params, weights)
    form = law_form(d.states)
    gains = tuple(_rounded(c) for row in _gain_rows(d) for c in row)
    made = substituted_fields(dict(form.fields), dict(zip(form.symbols, gains)))
    return H2LawDesign(synthesis=d, gains=gains, **made)


def h2_law(name: str, design: H2LawDesign):
    """The sampled current law of ``design``
    (:class:`~emseat_sym.symbolic.laws.ControllerLaw` with its further states, ratio 0)."""
    import sympy as sp
    from emseat_sym.symbolic.laws import ControllerLaw, force_currents
    from emseat_sym.symbolic.symbols import SYM
    x1, x2, z_c, dz_c = (SYM[n] for n in ("x1", "x2", "z_c", "dz_c"))
    F = design.force
    v = sp.expand((SYM["k_s"] * (z_c - x1) + SYM["c_s"] * (dz_c - x2) - F) / SYM["m_s"])
    i_upper, i_lower = force_currents(F)
    return ControllerLaw(name=name, v=v, force=F, i_upper=i_upper, i_lower=i_lower,
                         xi_next=design.xi_next, ratio=sp.Integer(0),
                         states=dict(design.states))


class _H2(LawFamily):
    def designs(self, params) -> dict:
        return {DESIGN: h2_design(params)}

    def current_law(self, run, designs, ratio, lin):
        return h2_law(run.name, designs[run.design])


H2 = _H2(LAW_H2, "frequency-weighted H2 / LQG (Wk-weighted seat acceleration, stroke and "
         "force) with a Kalman filter on the seat's and floor's accelerometers and the "
         "relative displacement")
"""The family: the seat's and the body's motion as measured (velocities only through the
accelerometers' leaky integrators, displacements only as their difference); not in the
embeddable C."""
