"""The plant at an operating point: bias currents and a static load, and the loop about it.

About the static equilibrium with no current (:func:`~emseat_sym.backends.control_systems.linear_loop`)
a magnet's force K i²/δ² has no current gain: ∂F/∂i = 2K i/δ² is 0 at i = 0. With bias
currents the gain is 2K i0/δ0² and the magnets add a negative spring
∂F/∂(z_s − z_c); a static load on the seat (N, positive downward like the disturbance d)
moves the equilibrium and with it the gaps.

:func:`operating_point` solves the plant's equations of motion (Eq. 6 with the force law
of Eq. 5 and the gaps of Eq. 10–11, :func:`~emseat_sym.backends.plant_outputs.plant_symbolic`)
for that equilibrium: at rest the equations in the net magnet force F are linear in the
displacements, so SymPy solves them for the displacements in terms of F and the load, and
the one remaining equation, F = K i_l²/δ_d(F)² − K i_u²/δ_u(F)², is solved for F with
SciPy (every root inside the gap bracketed, the one nearest the equilibrium without
magnet force kept: a held current has an unstable equilibrium near each magnet face).

:func:`linear_loop_at` linearizes a run's loop about it. Its inputs are the road and the
disturbance (deviations from the operating point's 0 and the load) and ``di_upper``,
``di_lower``, currents added to the drive's commands (A), whose gains are the magnets'
current gains; its outputs add the two coil currents (deviations from the bias) to
:data:`~emseat_sym.backends.control_systems.LINEAR_OUTPUTS`. How the currents follow
the law:

* a law that drives no current (``passive``) leaves them at the bias: the plant with
  held currents, the magnets' negative spring included;
* every other law's force is delivered about the bias by the differential drive:
  i_lower = i0_l + i_c and i_upper = i0_u − i_c, with i_c solved from the force law at
  the measured gap, so that the magnets give the law's force F_law(x) − F_law(x_op)
  exactly (a magnet without bias current takes no control current: its gain is 0 and
  its driver is unipolar). The law's Jacobian is taken as in
  :func:`~emseat_sym.backends.control_systems.linear_loop` (its switching term dropped,
  a saturation inside its layer).

In continuous time the drive therefore cancels the negative spring and the loop's state
matrix is the one at rest; sampled (``dt``), the currents are held over the step while
the gap moves, and the negative spring acts between the samples.

Examples
--------
>>> from emseat_sym.params import Params
>>> op = operating_point(Params())          # 2.5 A in both coils, no load: centred
>>> op.gaps, [round(g, 6) for g in op.current_gain]     # 2 K i0 / delta0^2 = 1500 N/A
((0.2, 0.2), [-1500.0, 1500.0])
>>> op = operating_point(Params(), i_bias=(1.0, 1.5), load=150.0)
>>> round(1e3 * op.gaps[1], 2), round(op.force, 1), op.stable
(178.49, 603.0, True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import sympy as sp

from emseat_sym.backends.control_systems import (LINEAR_OUTPUTS, LOOP_INPUTS, LOOP_STATES,
                                                 LinearLoop, checked_law, jacobian_at,
                                                 law_in_plant_states, linear_part,
                                                 param_values, plant_jacobians, xi_rate)
from emseat_sym.backends.plant_outputs import PLANT_STATES, plant_symbolic
from emseat_sym.errors import ParameterError
from emseat_sym.params import Params, as_params
from emseat_sym.paramspec import require_positive
from emseat_sym.symbolic.model import gaps, signed_magnet_force
from emseat_sym.symbolic.symbols import I_LOWER, I_UPPER, XI

__all__ = ["OP_INPUTS", "OP_OUTPUTS", "OperatingPoint", "operating_point", "linear_loop_at"]

OP_INPUTS = LOOP_INPUTS + ("di_upper", "di_lower")
"""Inputs of the loop at an operating point: road (m), disturbance (N) and the currents
added to the drive's commands (A)."""

OP_OUTPUTS = LINEAR_OUTPUTS + ("i_upper", "i_lower")
"""Outputs of the loop at an operating point: those of the loop at rest (``force`` the
magnets' net force, N) and the coil currents, A; all deviations from the point."""


@dataclass(frozen=True)
class OperatingPoint:
    """An equilibrium of the plant with held currents and a static load on the seat.

    Attributes
    ----------
    states : tuple of float
        :data:`~emseat_sym.backends.plant_outputs.PLANT_STATES` at the equilibrium
        (m, m/s; measured from the static equilibrium without current or load).
    i_upper, i_lower : float
        Bias currents, A.
    load : float
        Static force on the seat, N (positive downward).
    force : float
        Net magnet force there, N (positive pulls the seat down).
    gaps : tuple of float
        (δ_u, δ_d), m.
    current_gain : tuple of float
        (∂F/∂i_upper, ∂F/∂i_lower) = (−2K i_u/δ_u², 2K i_l/δ_d²), N/A (the Jacobian of
        the force law there).
    stroke_stiffness : float
        ∂F/∂(z_s − z_c) = −2K (i_l²/δ_d³ + i_u²/δ_u³), N/m: the magnets pull the
        armature toward the nearer face, a negative spring beside k_s.
    stable : bool
        Whether the plant with these currents held is asymptotically stable there.
    """

    states: tuple
    i_upper: float
    i_lower: float
    load: float
    force: float
    gaps: tuple
    current_gain: tuple
    stroke_stiffness: float
    stable: bool

    def linear_loop(self, params: Params | None, law, dt: float | None = None,
                    name: str | None = None) -> LinearLoop:
        """The loop of ``law`` linearized about this point (:func:`linear_loop_at`)."""
        return linear_loop_at(params, law, self, dt=dt, name=name)

    @property
    def inputs(self) -> tuple:
        """The plant's inputs there, ``(i_upper, i_lower, z_r, d)``
        (:data:`~emseat_sym.backends.control_systems.PLANT_INPUTS`)."""
        return (self.i_upper, self.i_lower, 0.0, self.load)


def _number(name: str, value, unit: str, lo: float | None = None, hi: float | None = None
            ) -> float:
    ok = isinstance(value, (int, float, np.floating, np.integer)) and not isinstance(value, bool)
    v = float(value) if ok else math.nan
    if not (math.isfinite(v) and (lo is None or v >= lo) and (hi is None or v <= hi)):
        allowed = f"[{lo:g}, {hi:g}]" if lo is not None else "(-inf, inf)"
        raise ParameterError(f"{name} = {value!r} {unit} is out of range; allowed {allowed}"
                             f" {unit}")
    return v


def _bias(params: Params, i_bias) -> tuple[float, float]:
    if i_bias is None:
        i_bias = params.driver.i_bias
    pair = tuple(i_bias) if isinstance(i_bias, (tuple, list)) else (i_bias, i_bias)
    if len(pair) != 2:
        raise ParameterError(f"i_bias = {i_bias!r} is not allowed; give one current or "
                             f"(i_upper, i_lower), A")
    i_max = params.magnet.i_max
    return tuple(_number(n, v, "A", 0.0, i_max) for n, v in zip(("i_upper", "i_lower"), pair))


@lru_cache(maxsize=1)
def _rest_in_force():
    """The displacements at rest as affine functions of the magnet force F and the load d
    (SymPy), from the plant's equations in force coordinates with z_r = 0."""
    X, U, _, _, (rhs_F, F) = plant_symbolic()
    d, z_r = U[3], U[2]
    pos = [X[0], X[2], X[4]]
    rest = {X[1]: 0, X[3]: 0, X[5]: 0, z_r: 0}
    eqs = [sp.sympify(e).subs(rest) for e in (rhs_F[1], rhs_F[3], rhs_F[5])]
    (sol,) = sp.linsolve(eqs, pos)
    return dict(zip(pos, sol)), F, d


def operating_point(params: Params | None = None, i_bias=None, load: float = 0.0
                    ) -> OperatingPoint:
    """The plant's equilibrium with the currents held at ``i_bias`` and ``load`` on the seat.

    Parameters
    ----------
    params : Params, optional
        Default the paper's.
    i_bias : float or (float, float), optional
        (i_upper, i_lower), or one current for both, in [0, i_max] A (default
        ``params.driver.i_bias`` in both).
    load : float
        Static force on the seat, N, positive downward (as the disturbance d).

    Returns
    -------
    OperatingPoint
        ParameterError if no equilibrium keeps both gaps above ``delta_min``.
    """
    params = as_params(params)
    if not isinstance(params, Params):
        raise ParameterError(f"params = {type(params).__name__} is not allowed; pass a "
                             f"Params or None")
    iu, il = _bias(params, i_bias)
    load = _number("load", load, "N")
    pos, F, d = _rest_in_force()
    vals = param_values(params)
    X = plant_symbolic()[0]
    g = gaps(pos[X[0]], pos[X[2]])
    # the rest equations in F alone: F = the magnets' force at the gaps F itself sets
    exprs = [pos[X[0]], pos[X[2]], pos[X[4]], g["upper"],
             F - signed_magnet_force(sp.Float(iu, 17), sp.Float(il, 17), g["upper"],
                                     g["lower"])]
    fn = sp.lambdify([F, d], [sp.sympify(e).xreplace(vals) for e in exprs])
    mg = params.magnet

    def residual(f):
        return fn(f, load)[4]

    # δ_u is affine in F: the forces that keep the armature between the faces
    du0, du1 = fn(0.0, load)[3], fn(1.0, load)[3]
    ends = sorted(((0.0 - du0) / (du1 - du0), (mg.gap_total - du0) / (du1 - du0)))
    grid = np.linspace(ends[0], ends[1], 4003)[1:-1]
    r = np.array([residual(f) for f in grid])
    from scipy.optimize import brentq
    roots = [brentq(residual, grid[k], grid[k + 1], xtol=1e-12, maxiter=200)
             for k in np.flatnonzero(np.sign(r[:-1]) * np.sign(r[1:]) <= 0)]
    roots = [f for f in roots
             if min(fn(f, load)[3], mg.gap_total - fn(f, load)[3]) > mg.delta_min]
    if not roots:
        raise ParameterError(f"i_bias = ({iu:g}, {il:g}) A with load = {load:g} N pull the "
                             f"armature onto a magnet; allowed: currents and a load with "
                             f"an equilibrium whose gaps exceed delta_min = {mg.delta_min:g} m")
    f0 = min(roots, key=abs)       # nearest the equilibrium without magnet force, F = 0
    zs, zc, zt, du, _ = (float(v) for v in fn(f0, load))
    states = (zs, 0.0, zc, 0.0, zt, 0.0)
    A, _, kx, gi = _plant_at(params, states, (iu, il), load)
    return OperatingPoint(states=states, i_upper=iu, i_lower=il, load=load, force=float(f0),
                          gaps=(du, mg.gap_total - du), current_gain=tuple(gi[0].tolist()),
                          stroke_stiffness=float(kx[0, 0]),
                          stable=bool(np.all(np.linalg.eigvals(A).real < 0)))


def _at(states, currents, load) -> dict:
    X, U = plant_symbolic()[:2]
    at = {q: sp.Float(v, 17) for q, v in zip(list(X), states)}
    at.update({U[0]: sp.Float(currents[0], 17), U[1]: sp.Float(currents[1], 17),
               U[2]: sp.Integer(0), U[3]: sp.Float(load, 17), XI: sp.Integer(0)})
    return at


def _plant_at(params: Params, states, currents, load):
    """The current-driven plant's Jacobians at a point: A (held currents), B_i, and the
    magnet force's ∂F/∂x (1 × 6) and ∂F/∂i (1 × 2)."""
    X, U, rhs, _, _ = plant_symbolic()
    vals, at = param_values(params), _at(states, currents, load)
    g = gaps(X[0], X[2])
    force = sp.Matrix([signed_magnet_force(I_UPPER, I_LOWER, g["upper"], g["lower"])])
    x6, i2 = sp.Matrix(list(X)), sp.Matrix([U[0], U[1]])
    return (jacobian_at(sp.Matrix(rhs), x6, vals, at),
            jacobian_at(sp.Matrix(rhs), i2, vals, at),
            jacobian_at(force, x6, vals, at), jacobian_at(force, i2, vals, at))


def linear_loop_at(params: Params | None, law, at: OperatingPoint, dt: float | None = None,
                   name: str | None = None) -> LinearLoop:
    """The loop of ``law`` (a ControllerLaw or a run's name) linearized about ``at``.

    Inputs :data:`OP_INPUTS`, states :data:`~emseat_sym.backends.control_systems.LOOP_STATES`
    (ξ only if the law integrates), outputs :data:`OP_OUTPUTS`, all deviations from the
    operating point; ``dt`` as for
    :func:`~emseat_sym.backends.control_systems.linear_loop` (the drive's currents held
    over the step). See the module notes for the drive.
    """
    params, law = checked_law(params, law)
    if not isinstance(at, OperatingPoint):
        raise ParameterError(f"at = {type(at).__name__} is not allowed; pass an "
                             f"OperatingPoint (operating_point(params, i_bias=, load=))")
    X6 = plant_symbolic()[0]
    vals = param_values(params)
    A, BF, Bw, C, DF, Dw = plant_jacobians(tuple(vals.items()))
    _, _, kx, gi = _plant_at(params, at.states, (at.i_upper, at.i_lower), at.load)
    rest = _at(at.states, (at.i_upper, at.i_lower), at.load)
    force = linear_part(law_in_plant_states(law.force))
    rate = linear_part(law_in_plant_states(xi_rate(law)))
    integral = rate != 0 or force.has(XI)
    x6, xi = sp.Matrix(list(X6)), sp.Matrix([XI] if integral else [])
    fm = sp.Matrix([force])
    Kx, Kxi = (jacobian_at(fm, w, vals, rest) for w in (x6, xi))
    if integral:
        em = sp.Matrix([rate])
        Ex, Exi = (jacobian_at(em, w, vals, rest) for w in (x6, xi))
    else:
        Ex, Exi = np.zeros((0, 6)), np.zeros((0, 0))
    nxi = Kxi.shape[1]
    drives = not (sp.sympify(law.i_upper) == 0 and sp.sympify(law.i_lower) == 0)
    share = np.array([-(at.i_upper > 0), at.i_lower > 0], dtype=float)   # ∂i/∂i_c
    kc = float((gi @ share)[0])
    if drives and not kc > 0:
        raise ParameterError("i_bias = (0, 0) A gives the drive no current gain; allowed: "
                             "an operating point with a bias current above 0 A")
    # u = the magnets' force from the held current increments: F − F0 = kx x + u
    Lx = (np.hstack([Kx - kx, Kxi]) if drives else np.zeros((1, 6 + nxi)))
    Ap = A + BF @ kx
    if dt is None:
        Acl = np.block([[Ap, np.zeros((6, nxi))], [Ex, Exi]])
        Acl[:6] += BF @ Lx
        Bcl = np.block([[Bw, BF @ gi], [np.zeros((nxi, 4))]])
    else:
        from scipy.linalg import expm
        dt = require_positive("dt", dt, " s")
        M = np.zeros((9, 9))
        M[:6, :6], M[:6, 6:7], M[:6, 7:] = Ap, BF, Bw
        E = expm(M * dt)
        Phi, GF, Gw = E[:6, :6], E[:6, 6:7], E[:6, 7:]
        Acl = np.block([[Phi + GF @ Lx[:, :6], GF @ Lx[:, 6:]],
                        [dt * Ex, np.eye(nxi) + dt * Exi]])
        Bcl = np.block([[Gw, GF @ gi], [np.zeros((nxi, 4))]])
    Fx = np.hstack([kx, np.zeros((1, nxi))]) + Lx          # F − F0 = Fx x̃ + gi δi
    Cp = np.hstack([C, np.zeros((C.shape[0], nxi))]) + DF @ Fx
    Dp = np.hstack([Dw, DF @ gi])
    ic = (Lx / kc) if drives else np.zeros_like(Lx)        # the control current i_c
    Ci = np.vstack([share[0] * ic, share[1] * ic])
    Ccl = np.vstack([Cp, Fx, Ci])
    Dcl = np.vstack([Dp, np.hstack([np.zeros((1, 2)), gi]),
                     np.hstack([np.zeros((2, 2)), np.eye(2)])])
    states = LOOP_STATES if integral else PLANT_STATES
    return LinearLoop(Acl, Bcl, Ccl, Dcl, dt, tuple(OP_INPUTS), tuple(states),
                      tuple(OP_OUTPUTS), name or f"{law.name}_op")
