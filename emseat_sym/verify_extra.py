"""Stage 4 for the designs of :mod:`emseat_sym.symbolic.laws_extra`: python-control checks.

Each check builds the design's linear loop from the design (or, for the low-passed
target, from the sampled law the plant sees), and judges it as it is:

* :func:`check_integral_feedback` — the augmented chain (ξ, z1, z2): controllability of
  the chain and observability of the loop, the three gains against ``control.place`` and
  ``control.acker`` for the designed poles, the loop's poles, the step from y_d (on a
  fine grid and from the exact partial-fraction response), the static gain, and the
  static gain from a constant matched disturbance (zero: what the integral is for), from
  the exact transfer.
* :func:`check_boundary_layer` — the loop inside the layer |s| < φ, where sat(s/φ) = s/φ
  is linear and the reaching gain is λ + ε/φ: the surface coefficients against
  ``place``/``acker`` on the chain (ξ, z1), the loop's poles (the sliding pair and
  −(λ + ε/φ)), the step from y_d, ε against the matched disturbance bound |d|/m_s, and
  the longest sample period for which the sampled reaching dynamics keep the sign of s.
  A step of y_d leaves s at zero (s does not contain y_d), so it never leaves the layer
  and the linear analysis is exact for it.
* :func:`check_lowpass_target` — the tracking loop (y_d → z1, judged against the specs)
  and the low-pass with it: the transfer from z_c to the seat displacement of the
  linearized loop, ξ̇ = (ξ_next − ξ)/T_s taken from the law. Its static gain is 1 (the
  seat follows the body slowly; the law's fixed ``ratio`` is 0 by construction), its
  poles are the tracking pair and −ω_f.

The analytic step metrics are those of the exact response y(t) = G(0) + Σ rᵢ/pᵢ e^{pᵢt}
(distinct poles pᵢ, residues rᵢ, 30 digits); its peak is the root of the impulse
response Σ rᵢ e^{pᵢt} that gives the largest y, found from the sign changes on the grid.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np
import sympy as sp

from emseat_sym.symbolic.design import Specs, zeta_wn_from_poles
from emseat_sym.symbolic.laws_extra import saturation
from emseat_sym.symbolic.linearize import brunovsky
from emseat_sym.symbolic.symbols import SYM, TS, XI, YD, Z
from emseat_sym.verify import (STEP_POINTS, StepMetrics, judge_step, kept, numeric_complex,
                               numeric_matrix, placed_gains, python_control, step_horizon,
                               step_metrics)

__all__ = [
    "POLE_TOL",
    "LoopCheck",
    "exact_transfer",
    "exact_step_metrics",
    "check_integral_feedback",
    "check_boundary_layer",
    "check_lowpass_target",
    "loop_check_dict",
    "loop_check_lines",
]

POLE_TOL = 1e-9
"""Largest difference of the scaled characteristic polynomials accepted as the designed
poles (:func:`_poles_agree`)."""

_DIGITS = 30
_S = sp.Symbol("s")


def _sorted(poles) -> tuple:
    return tuple(sorted((complex(p) for p in poles), key=lambda p: (p.real, p.imag)))


def _poles_agree(found, designed) -> bool:
    """Whether ``found`` are the ``designed`` poles: their characteristic polynomials,
    in s/ω with ω the largest |p|, agree to :data:`POLE_TOL`. Unlike the eigenvalues,
    which a repeated pole perturbs by √ε, the coefficients are well conditioned."""
    designed = [complex(p) for p in designed]
    w = max(abs(p) for p in designed) or 1.0
    a = np.poly([complex(p) / w for p in found])
    b = np.poly([p / w for p in designed])
    return a.shape == b.shape and bool(np.max(np.abs(a - b)) <= POLE_TOL * np.max(np.abs(b)))


def _mpc(x):
    import mpmath
    re, im = sp.N(x, _DIGITS + 5).as_real_imag()
    return mpmath.mpc(mpmath.mpf(str(re)), mpmath.mpf(str(im)))


def exact_transfer(A, B, C) -> tuple:
    """Numerator and denominator (``sympy.Poly`` in s) of C (sI − A)⁻¹ B, common factors
    cancelled exactly, so that a mode the input does not excite drops out."""
    A, B, C = sp.Matrix(A), sp.Matrix(B), sp.Matrix(C)
    M = _S * sp.eye(A.shape[0]) - A
    G = sp.cancel((C * M.adjugate() * B)[0, 0] / M.det())
    num, den = (sp.Poly(q, _S) for q in sp.fraction(G))
    lead = den.LC()
    return sp.Poly(num.as_expr() / lead, _S), sp.Poly(den.as_expr() / lead, _S)


def exact_step_metrics(num, den, t_end: float) -> tuple[float, float, float]:
    """Overshoot, peak time (s) and static gain of the exact step response of num/den.

    The peak is searched on (0, ``t_end``]. Returns (0, inf, G(0)) for a response
    without a peak above its final value, and NaN for the overshoot and peak time if the
    poles are not distinct.
    """
    import mpmath
    if den.eval(0) == 0:
        return math.nan, math.nan, math.inf
    G0 = num.eval(0) / den.eval(0)
    g0 = float(G0)
    dden = den.diff(_S)
    if sp.gcd(den, dden).degree() > 0:          # a repeated pole
        return math.nan, math.nan, g0
    poles = den.nroots(n=_DIGITS, maxsteps=200)
    with mpmath.workdps(_DIGITS):
        p = [_mpc(q) for q in poles]
        r = [_mpc(num.eval(q) / dden.eval(q)) for q in poles]
        g = mpmath.mpf(str(sp.N(G0, _DIGITS + 5)))

        def y(t):
            return mpmath.re(g + sum(ri / pi * mpmath.exp(pi * t) for ri, pi in zip(r, p)))

        def h(t):
            return mpmath.re(sum(ri * mpmath.exp(pi * t) for ri, pi in zip(r, p)))

        t = np.linspace(0.0, t_end, STEP_POINTS)[1:]
        pn, rn = np.array([complex(q) for q in p]), np.array([complex(q) for q in r])
        hn = np.real(np.exp(np.outer(t, pn)) @ rn)
        # a local maximum of y: h goes from + to −
        falls = np.nonzero((hn[:-1] > 0) & (hn[1:] <= 0))[0]
        best_y, best_t = g, math.inf
        for i in falls:
            root = mpmath.findroot(h, (mpmath.mpf(t[i]), mpmath.mpf(t[i + 1])),
                                   solver="anderson")
            if y(root) > best_y:
                best_y, best_t = y(root), root
        if not math.isfinite(best_t) or g == 0:
            return 0.0, math.inf, g0
        return float(best_y / g - 1), float(best_t), g0


@dataclass(frozen=True)
class LoopCheck:
    """Verification of one design of :mod:`~emseat_sym.symbolic.laws_extra`.

    Attributes
    ----------
    name : str
        The run whose law the design gives.
    loop : str
        What the loop is (states, input, output).
    order, observability_rank : int
        Of the loop that is judged (from y_d).
    controllability_rank : int
        Of the chain the law's v acts on: (ξ, z1, z2) where the law integrates the
        error, (z1, z2) otherwise; full when it equals that chain's length.
    poles : tuple of complex
        The designed poles of the loop.
    closed_loop_poles : tuple of complex
        The eigenvalues python-control finds, sorted by real part.
    poles_agree : bool
        Within :data:`POLE_TOL` of the designed ones.
    k, place_k, acker_k : tuple of float
        The design's gains and what ``control.place`` / ``control.acker`` give for the
        same poles on the same chain (``place`` equals ``acker`` for repeated poles).
    gains_agree : bool
        ``k`` matches both to 1e-9 relative.
    step : StepMetrics
        Of the loop from y_d to z1; the analytic values are the exact response's.
    meets_overshoot, meets_peak_time, meets_static_error, meets_specs : bool
        The step judged against the specs (σ, t_p, e_p = 0).
    details : dict of str to float or bool
        What is particular to the design (see each check).
    """

    name: str
    loop: str
    order: int
    controllability_rank: int
    observability_rank: int
    poles: tuple
    closed_loop_poles: tuple
    poles_agree: bool
    k: tuple
    place_k: tuple
    acker_k: tuple
    gains_agree: bool
    step: StepMetrics
    meets_overshoot: bool
    meets_peak_time: bool
    meets_static_error: bool
    meets_specs: bool
    details: dict = field(default_factory=dict)


def _chain_rank(n: int) -> int:
    A, B, _ = brunovsky(n)
    return int(np.linalg.matrix_rank(python_control().ctrb(numeric_matrix(A), numeric_matrix(B))))


def _loop(name, loop, A, B, C, designed, gains, specs: Specs, pair, chain: int,
          details) -> LoopCheck:
    """The common part: poles, ranks and the judged step of the loop (A, B, C)."""
    control = python_control()
    An, Bn, Cn = numeric_matrix(A), numeric_matrix(B), numeric_matrix(C)
    sys = control.ss(An, Bn, Cn, 0.0)
    cl = _sorted(control.poles(sys))
    zeta, wn = (float(q) for q in zeta_wn_from_poles(pair))
    # An unexcited mode (the reaching pole) is cancelled before the step is analysed.
    num, den = exact_transfer(A, B, C)
    judged = control.tf([float(q) for q in num.all_coeffs()],
                        [float(q) for q in den.all_coeffs()])
    step = step_metrics(judged, zeta, wn)
    os_a, tp_a, _ = exact_step_metrics(num, den, step_horizon(judged, zeta, wn))
    step = dataclasses.replace(step, overshoot_analytic=os_a, peak_time_analytic=tp_a)
    meets_os, meets_tp, meets_se = judge_step(step, specs)
    k, place_k, acker_k, agree = gains
    return LoopCheck(
        name=name, loop=loop, order=An.shape[0], controllability_rank=_chain_rank(chain),
        observability_rank=int(np.linalg.matrix_rank(control.obsv(An, Cn))),
        poles=_sorted(numeric_complex(p) for p in designed), closed_loop_poles=cl,
        poles_agree=_poles_agree(cl, [numeric_complex(p) for p in designed]), k=k,
        place_k=place_k,
        acker_k=acker_k, gains_agree=agree, step=step, meets_overshoot=meets_os,
        meets_peak_time=meets_tp, meets_static_error=meets_se,
        meets_specs=meets_os and meets_tp and meets_se, details=details)


def check_integral_feedback(design, specs: Specs, name: str) -> LoopCheck:
    """Check an :class:`~emseat_sym.symbolic.laws_extra.IntegralFeedbackDesign`.

    ``details``: ``disturbance_static_gain``, z1 per unit constant acceleration acting on
    ż2 at steady state (0 with the integral).
    """
    inputs = (name, design.poles, design.k, design.L, design.law, specs)
    return kept("check_integral_feedback", inputs,
                lambda: _check_integral_feedback(design, specs, name))


def _check_integral_feedback(design, specs: Specs, name: str) -> LoopCheck:
    A, B, C = design.closed_loop()
    # a matched disturbance acceleration enters where v does (ż2); its static gain from
    # the exact transfer, where the integral makes it exactly zero (a floating-point
    # solve leaves round-off of about 1e-20 whose digits depend on the process)
    num, den = exact_transfer(A, sp.Matrix([0, 1, 0]), C)
    g0 = num.eval(0) / den.eval(0) if den.eval(0) != 0 else sp.oo
    details = {"disturbance_static_gain": float(g0)}
    return _loop(name, "y_d -> z1, states [z1, z2, xi], xi' = z1 - y_d", A, B, C,
                 design.poles, placed_gains(design.k, design.poles), specs, design.poles[:2],
                 3, details)


def check_boundary_layer(design, specs: Specs, name: str, disturbance_bound) -> LoopCheck:
    """Check a :class:`~emseat_sym.symbolic.laws_extra.BoundaryLayerDesign` in its layer.

    ``disturbance_bound`` is |d|/m_s, m/s². ``details``: ``epsilon``,
    ``disturbance_bound``, ``epsilon_above_bound``, ``phi`` (m/s), ``layer_gain`` ε/φ
    (1/s), ``reaching_pole`` −(λ + ε/φ) (1/s) and ``max_sample_period``
    1/(λ + ε/φ) (s): up to it the sampled s_{k+1} = (1 − (λ + ε/φ) T_s) s_k keeps its sign.
    """
    sat = saturation(design.surface / design.phi)
    inside = design.law.subs(sat, design.surface / design.phi)
    if inside.has(sp.Min, sp.Max):
        raise ValueError("the boundary-layer law has no sat(s/phi) term to linearize")
    states = sp.Matrix([Z[0], Z[1], XI])
    rhs = sp.Matrix([Z[1], inside, Z[0] - YD])
    A, B, C = rhs.jacobian(states), rhs.jacobian(sp.Matrix([YD])), sp.Matrix([[1, 0, 0]])
    gain = design.lam + design.epsilon / design.phi
    designed = (*design.poles, -gain)
    bound = float(disturbance_bound)
    details = {"epsilon": float(design.epsilon), "disturbance_bound": bound,
               "epsilon_above_bound": bool(float(design.epsilon) > bound),
               "phi": float(design.phi), "layer_gain": float(design.epsilon / design.phi),
               "reaching_pole": float(-gain), "max_sample_period": float(1 / gain)}
    # the surface s = c1 z1 + z2 + c0 ξ is a state feedback z2 = −c0 ξ − c1 z1 on (ξ, z1)
    loop = "y_d -> z1 inside |s| < phi, states [z1, z2, xi]"

    def judged():
        return _loop(name, loop, A, B, C, designed,
                     placed_gains((design.c0, design.c1), design.poles), specs,
                     design.poles, 3, {})
    # the loop is kept by what it is made of: ε and φ enter it only as ε/φ
    chk = kept("check_boundary_layer", (name, A, B, C, designed, design.c0, design.c1,
                                        design.poles, specs), judged)
    return dataclasses.replace(chk, details=details)


def check_lowpass_target(law, lin, tracking, specs: Specs, name: str, corner_hz) -> LoopCheck:
    """Check the low-passed target law ``law`` with its tracking design ``tracking``.

    The step is the tracking loop's (y_d → z1); ``details``: ``corner_hz``,
    ``omega_f`` (rad/s), ``lowpass_fixed_point`` (ξ at rest per unit z_c, from the
    law's update), ``target_static_gain`` (z_c → seat displacement),
    ``target_poles_agree`` (the tracking pair and −ω_f), ``target_overshoot_analytic``
    (of the exact step from z_c), ``target_bandwidth_hz``
    (−3 dB) and ``ratio`` (the law's fixed target fraction).
    """
    inputs = (name, law.v, law.xi_next, law.ratio, lin.phi, lin.A, lin.B, tracking.poles,
              tracking.k, tracking.L, specs, sp.sympify(corner_hz))
    return kept("check_lowpass_target", inputs,
                lambda: _check_lowpass_target(law, lin, tracking, specs, name, corner_hz))


def _check_lowpass_target(law, lin, tracking, specs: Specs, name: str, corner_hz) -> LoopCheck:
    control = python_control()
    z_c = SYM["z_c"]
    wf = 2 * sp.pi * sp.nsimplify(corner_hz)
    x = sp.solve(list(sp.Matrix(lin.phi) - sp.Matrix(Z[:len(lin.phi)])),
                 sorted(lin.phi.free_symbols, key=str), dict=True)[0]
    v = sp.sympify(law.v).subs(x)
    if v.has(SYM["dz_c"]):
        raise ValueError("the low-passed target law reads dz_c; its loop from z_c is not "
                         "a plain transfer")
    z = sp.Matrix(Z[:len(lin.phi)])
    xi_rate = sp.simplify((law.xi_next - XI) / TS)
    rhs = sp.Matrix([*(lin.A * z + lin.B * v), xi_rate])
    states = sp.Matrix([*z, XI])
    A, Bz = rhs.jacobian(states), rhs.jacobian(sp.Matrix([z_c]))
    C = sp.Matrix([[1] + [0] * (len(z))])
    target = control.ss(numeric_matrix(A), numeric_matrix(Bz), numeric_matrix(C), 0.0)
    fixed = sp.solve(sp.Eq(law.xi_next, XI), XI)
    tnum, tden = exact_transfer(A, Bz, C)
    t_os, _, _ = exact_step_metrics(tnum, tden, step_horizon(target, 1.0, float(wf)))
    track = tracking.closed_loop()
    gains = placed_gains(tracking.k, tracking.poles)
    tpoles = [numeric_complex(p) for p in (*tracking.poles, -wf)]
    details = {
        "corner_hz": float(corner_hz), "omega_f": float(wf),
        "lowpass_fixed_point": float(fixed[0].subs(z_c, 1)) if len(fixed) == 1 else math.nan,
        "target_static_gain": float(np.real(control.dcgain(target))),
        "target_poles_agree": _poles_agree(control.poles(target), tpoles),
        "target_overshoot_analytic": t_os,
        "target_bandwidth_hz": float(control.bandwidth(target)) / (2 * math.pi),
        "ratio": float(law.ratio),
    }
    return _loop(name, "y_d -> z1 (tracking), states [z1, z2]; z_c -> z1 through the "
                 "low-pass, states [z1, z2, xi]", *track, tracking.poles, gains, specs,
                 tracking.poles, 2, details)


def _finite(x):
    return None if x is None or not math.isfinite(x) else float(x)


def _pairs(poles):
    return [[float(complex(q).real), float(complex(q).imag)] for q in poles]


def loop_check_dict(chk: LoopCheck) -> dict:
    """The JSON form of ``chk`` (as in ``emseat derive --json``)."""
    st = chk.step
    details = {k: (_finite(v) if isinstance(v, float) else v) for k, v in chk.details.items()}
    return {
        "name": chk.name, "loop": chk.loop, "order": chk.order,
        "controllability_rank": chk.controllability_rank,
        "observability_rank": chk.observability_rank,
        "poles": _pairs(chk.poles), "closed_loop_poles": _pairs(chk.closed_loop_poles),
        "poles_agree": chk.poles_agree, "k": list(chk.k), "place_k": list(chk.place_k),
        "acker_k": list(chk.acker_k), "gains_agree": chk.gains_agree,
        "overshoot": st.overshoot, "peak_time": _finite(st.peak_time),
        "overshoot_analytic": _finite(st.overshoot_analytic),
        "peak_time_analytic": _finite(st.peak_time_analytic),
        "static_gain": st.static_gain,
        "meets_overshoot": chk.meets_overshoot, "meets_peak_time": chk.meets_peak_time,
        "meets_static_error": chk.meets_static_error, "meets_specs": chk.meets_specs,
        "details": details,
    }


def _yes(b) -> str:
    return "meets" if b else "FAILS"


def _s(x) -> str:
    return "none (no overshoot)" if x is None else f"{x:.4f} s"


def _exact(j: dict, name: str, show) -> str:
    # no exact value (repeated poles): say so rather than "no overshoot"
    return "n/a" if j["overshoot_analytic"] is None else show(j[name])


def _pct(x) -> str:
    return "n/a" if x is None else f"{100 * x:.3f} %"


def loop_check_lines(j: dict) -> list[str]:
    """Readable lines of one :func:`loop_check_dict` (for ``emseat derive``)."""
    poles = ", ".join(f"{re:.4g}{im:+.4g}j" for re, im in j["closed_loop_poles"])
    details = ", ".join(f"{k} = {v:.6g}" if isinstance(v, float) and not isinstance(v, bool)
                        else f"{k} = {v}" for k, v in j["details"].items())
    return [
        f"  {j['name']}: {j['loop']}",
        f"    rank ctrb = {j['controllability_rank']}, rank obsv = "
        f"{j['observability_rank']} (order {j['order']}); poles {poles} "
        f"(as designed: {j['poles_agree']}); gains {[float(f'{k:.6g}') for k in j['k']]}, "
        f"place/acker agree: {j['gains_agree']}",
        f"    overshoot {_pct(j['overshoot'])} (exact "
        f"{_exact(j, 'overshoot_analytic', _pct)}, {_yes(j['meets_overshoot'])}), peak time "
        f"{_s(j['peak_time'])} (exact {_exact(j, 'peak_time_analytic', _s)}, "
        f"{_yes(j['meets_peak_time'])}), static gain "
        f"{j['static_gain']:.6g} ({_yes(j['meets_static_error'])})",
        f"    {details}",
    ]
