"""python-control models of the plant and of each closed loop, in continuous time.

Three public models, each built from the symbolic model (no equation is typed twice):

* :func:`plant_system` — the 3-DOF seat–body–tire plant (Eq. 6 with the reaction force on
  the body) as a :class:`control.NonlinearIOSystem` driven by the two coil currents, the
  road and the seat disturbance; the magnet force is K i²/δ² of each magnet with the
  gaps of Eq. 10–11;
* :func:`closed_loop_system` — the plant with a :class:`~emseat_sym.symbolic.laws.ControllerLaw`
  in continuous time: the currents are static functions of the measured state (Eq. 27
  with magnet selection and saturation) and the error integral ξ is a state with
  ξ̇ = z_s − y_d;
* :func:`linearized` — a :class:`control.StateSpace` of the loop about the static
  equilibrium (:func:`linear_loop` gives the same matrices without python-control, which
  is imported only where one of its systems is made), or with ``at=`` about an
  operating point with bias currents and a static load
  (:mod:`~emseat_sym.backends.operating_point`).

Why the linearization is exact where it matters: the linearizing law asks for a force F
that is affine in the state (F = k_s (z_c − z_s) + c_s (ż_c − ż_s) − m_s v, Eq. 18, 24)
and the currents δ √(|F|/K) deliver exactly that force whichever magnet is active. In
force coordinates the loop is therefore linear as long as no current saturates, and its
Jacobian is the loop itself (the switch between the magnets at F = 0 is smooth in F,
although each current has a square-root corner there). The Jacobian is taken of the
loop in force coordinates; a switching term ε sgn(s) has no linear part and is dropped,
a saturation sat(s/φ) is replaced by its linear part s/φ inside the boundary layer.

The numeric functions are lambdified SymPy with the parameter values substituted first;
the plant's own outputs for whole traces are :mod:`~emseat_sym.backends.plant_outputs`'s.

Examples
--------
>>> from emseat_sym.params import Params
>>> sys = plant_system(Params())
>>> sys.ninputs, sys.nstates, sys.noutputs
(4, 6, 9)
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np
import sympy as sp

from emseat_sym.backends.plant_outputs import (OUTPUT_NAMES, PLANT_STATES, parameter_symbols,
                                               plant_symbolic)
from emseat_sym.cache import ContentCache
from emseat_sym.derivation import derive
from emseat_sym.errors import ParameterError
from emseat_sym.params import Params, as_params
from emseat_sym.paramspec import require_positive
from emseat_sym.runs import get_run
from emseat_sym.symbolic.laws import ControllerLaw
from emseat_sym.symbolic.symbols import I_LOWER, I_UPPER, PLANT_STATE, SYM, TS, XI

if TYPE_CHECKING:  # python-control is imported where one of its systems is made
    import control

__all__ = [
    "PLANT_INPUTS",
    "PLANT_OUTPUTS",
    "LOOP_INPUTS",
    "LOOP_STATES",
    "LOOP_OUTPUTS",
    "LINEAR_OUTPUTS",
    "plant_system",
    "closed_loop_system",
    "loop_currents",
    "LinearLoop",
    "linear_loop",
    "linearized",
    "linear_part",
    "zoh_response",
    "checked_law",
    "param_values",
    "law_in_plant_states",
    "xi_rate",
    "further_states",
    "further_rates",
    "jacobian_at",
    "plant_jacobians",
]

PLANT_INPUTS = ("i_upper", "i_lower", "z_r", "d")
"""Plant inputs: coil currents (A), road height (m), seat disturbance (N, positive down)."""

PLANT_OUTPUTS = PLANT_STATES + OUTPUT_NAMES
"""Plant outputs: the states, seat and body acceleration (m/s²) and the tire's dynamic
load k_t (z_r − z_t) (N, positive = more compression than at rest)."""

LOOP_INPUTS = ("z_r", "d")
"""Closed-loop inputs: road height (m) and seat disturbance (N)."""

LOOP_STATES = PLANT_STATES + ("xi",)
"""Closed-loop states: the plant's and the error integral ξ (m s)."""

LOOP_OUTPUTS = PLANT_OUTPUTS + ("force", "i_upper", "i_lower")
"""Closed-loop outputs: the plant's, the commanded force F (N, positive pulls the seat
down) and the two currents (A)."""

LINEAR_OUTPUTS = PLANT_OUTPUTS + ("force",)
"""Outputs of :func:`linearized` (the currents, √|F|, have no linearization at F = 0)."""

_STATE_OF_LAW = {SYM["x1"]: PLANT_STATE[0], SYM["x2"]: PLANT_STATE[1],
                 SYM["z_c"]: PLANT_STATE[2], SYM["dz_c"]: PLANT_STATE[3]}


def param_values(params: Params) -> dict:
    """SymPy symbol → value of every closed-loop parameter."""
    if not isinstance(params, Params):
        raise ParameterError(f"params = {type(params).__name__} is not allowed; pass a Params")
    values = {sym: sp.Float(params.value(name), 17)
              for name, sym in parameter_symbols().items()}
    values[TS] = sp.Float(params.sim.dt, 17)
    return values


def _lambdify(args, exprs, values, module="math"):
    return sp.lambdify(args, [sp.sympify(e).subs(values) for e in exprs], module)


def plant_system(params: Params | None = None, name: str = "plant") -> control.NonlinearIOSystem:
    """The 3-DOF plant as a continuous-time :class:`control.NonlinearIOSystem`.

    Parameters
    ----------
    params : Params, optional
        Plant parameters (default: the paper's).
    name : str
        System name.

    Returns
    -------
    control.NonlinearIOSystem
        Inputs :data:`PLANT_INPUTS`, states :data:`PLANT_STATES`, outputs
        :data:`PLANT_OUTPUTS`; states are measured from static equilibrium.
    """
    params = as_params(params)
    X, U, rhs, outs, _ = plant_symbolic()
    vals = param_values(params)
    f = _lambdify([list(X), list(U)], list(rhs), vals)
    h = _lambdify([list(X), list(U)], list(outs), vals)

    def updfcn(t, x, u, p):
        return np.array(f(x, u), dtype=float)

    def outfcn(t, x, u, p):
        return np.array(h(x, u), dtype=float)

    import control
    return control.nlsys(updfcn, outfcn, inputs=list(PLANT_INPUTS), states=list(PLANT_STATES),
                         outputs=list(PLANT_OUTPUTS), name=name)


def law_in_plant_states(expr):
    return sp.sympify(expr).subs(_STATE_OF_LAW)


def xi_rate(law: ControllerLaw):
    """ξ̇ of the law: the sampled update ξ + T_s e read as forward Euler, so e = ∂/∂T_s."""
    return sp.diff(sp.sympify(law.xi_next), TS)


def further_states(law: ControllerLaw) -> tuple:
    """The law's further states beyond ξ (an estimator's), in the loops' order."""
    return tuple(getattr(law, "states", {}))


def further_rates(law: ControllerLaw, ts: float) -> list:
    """The further states' rates, each sampled update q⁺ read as forward Euler at the
    sample time ``ts`` (s): q̇ = (q⁺ − q) / T_s; for an update q + T_s r that is r, for
    one designed at ``ts`` the loop it gives sampled at ``ts`` is the law's."""
    rates = []
    for q, e in getattr(law, "states", {}).items():
        rates.append(sp.expand((sp.sympify(e) - q) / TS).subs(TS, sp.Float(ts, 17)))
    return rates


def loop_currents(params: Params, law: ControllerLaw):
    """``f(x7) -> (i_upper, i_lower, force)`` of ``law`` at the closed-loop state."""
    vals = param_values(params)
    X = list(PLANT_STATE) + [XI] + list(further_states(law))
    exprs = [law_in_plant_states(e) for e in (law.i_upper, law.i_lower, law.force)]
    return _lambdify([X], exprs, vals)


def closed_loop_system(params: Params | None, law: ControllerLaw | str,
                       name: str | None = None) -> control.NonlinearIOSystem:
    """Plant and ``law`` as one continuous-time :class:`control.NonlinearIOSystem`.

    The currents are static functions of the measured state (no sampling, no hold); the
    error integral of an integral law is a state, ξ̇ = z_s − y_d; a law's further states
    follow :func:`further_rates` at the parameters' sample time, after ξ.

    Parameters
    ----------
    params : Params or None
        Plant and controller parameters (None: the paper's).
    law : ControllerLaw or str
        E.g. ``emseat_sym.derivation.derive(params).laws[name]``, or a run's ``name``.
    name : str, optional
        System name (default: the law's).

    Returns
    -------
    control.NonlinearIOSystem
        Inputs :data:`LOOP_INPUTS`, states :data:`LOOP_STATES`, outputs
        :data:`LOOP_OUTPUTS`.
    """
    params, law = checked_law(params, law)
    X6, U, rhs, outs, _ = plant_symbolic()
    vals = param_values(params)
    X7 = list(X6) + [XI] + list(further_states(law))
    cur = [law_in_plant_states(e) for e in (law.i_upper, law.i_lower)]
    sub_i = dict(zip((I_UPPER, I_LOWER), cur))
    z_r, d = U[2], U[3]
    rhs7 = [e.subs(sub_i) for e in rhs] + [law_in_plant_states(xi_rate(law))]
    rhs7 += [law_in_plant_states(e) for e in further_rates(law, params.sim.dt)]
    outs7 = [e.subs(sub_i) for e in outs] + [law_in_plant_states(law.force)] + cur
    f = _lambdify([X7, [z_r, d]], rhs7, vals)
    h = _lambdify([X7, [z_r, d]], outs7, vals)

    def updfcn(t, x, u, p):
        return np.array(f(x, u), dtype=float)

    def outfcn(t, x, u, p):
        return np.array(h(x, u), dtype=float)

    import control
    states = list(LOOP_STATES) + [str(q) for q in further_states(law)]
    return control.nlsys(updfcn, outfcn, inputs=list(LOOP_INPUTS), states=states,
                         outputs=list(LOOP_OUTPUTS), name=name or law.name)


def linear_part(expr):
    """``expr`` with the parts that have no linearization at the equilibrium replaced.

    ``sign(·)`` (the switching term of a reaching law) becomes 0; a saturation written
    ``Min(c, Max(−c, x))`` or ``Max(−c, Min(c, x))`` with constant bounds becomes ``x``
    (its value inside the boundary layer).
    """
    expr = sp.sympify(expr)
    expr = expr.replace(lambda e: isinstance(e, sp.sign), lambda e: sp.Integer(0))

    def is_sat(e):
        if not isinstance(e, (sp.Min, sp.Max)):
            return False
        return sum(1 for a in e.args if not a.free_symbols) >= 1 and \
            sum(1 for a in e.args if a.free_symbols) == 1

    def inner(e):
        return [a for a in e.args if a.free_symbols][0]

    while True:
        new = expr.replace(is_sat, inner)
        if new == expr:
            return expr
        expr = new


def jacobian_at(expr, wrt, values: dict, at0: dict) -> np.ndarray:
    """∂expr/∂wrt at the point ``at0`` (symbol → value; the equilibrium at rest or an
    operating point) with the parameter ``values``, as floats."""
    if wrt.shape[0] == 0:
        return np.zeros((sp.Matrix(expr).shape[0], 0))
    # one simultaneous replacement: every symbol becomes a number at once, so no
    # condition of a Piecewise is ever evaluated with symbols left in it
    M = sp.Matrix(expr).jacobian(wrt).xreplace({**values, **at0})
    return np.array(M.evalf(17).tolist(), dtype=float)


def _rest_point(further=()):
    X6, U, _, _, (_, F) = plant_symbolic()
    return {q: sp.Integer(0) for q in list(X6) + [XI, U[2], U[3], F, *further]}


@lru_cache(maxsize=16)
def plant_jacobians(values: tuple) -> tuple:
    """The plant's (A, B_F, B_w, C, D_F, D_w) at the equilibrium (see :func:`_linear_pieces`).

    The same for every law on one plant: computed once per set of parameter ``values``
    (a tuple of (symbol, value) pairs); the arrays are read-only.
    """
    X6, U, _, _, (rhs_F, F) = plant_symbolic()
    vals, at0 = dict(values), _rest_point()
    x6, w, Fm = sp.Matrix(list(X6)), sp.Matrix([U[2], U[3]]), sp.Matrix([F])
    rhs = sp.Matrix(rhs_F)
    outs = sp.Matrix(list(X6) + [rhs_F[1], rhs_F[3], SYM["k_t"] * (U[2] - X6[4])])
    pieces = tuple(jacobian_at(e, wrt, vals, at0)
                   for e in (rhs, outs) for wrt in (x6, Fm, w))
    for a in pieces:
        a.setflags(write=False)
    A, BF, Bw, C, DF, Dw = pieces
    return A, BF, Bw, C, DF, Dw


def _linear_pieces(params: Params, law: ControllerLaw):
    """Jacobians at the equilibrium: plant in force coordinates and the law's force.

    Returns the plant's (A, B_F, B_w, C, D_F, D_w) for ẋ = A x + B_F F + B_w w,
    y = C x + D_F F + D_w w with w = (z_r, d) and y = :data:`LINEAR_OUTPUTS` minus
    ``force``, and the law's (K_x, K_xi, E_x, E_xi): F = K_x x + K_xi ξ and
    ξ̇ = E_x x + E_xi ξ (all empty in ξ when the law does not integrate); ξ stands for
    the law's states, its further ones (:func:`further_rates`) after the integral.
    """
    X6 = plant_symbolic()[0]
    further = further_states(law)
    vals, at0 = param_values(params), _rest_point(further)
    force = linear_part(law_in_plant_states(law.force))
    rate = linear_part(law_in_plant_states(xi_rate(law)))
    integral = rate != 0 or force.has(XI)
    x6 = sp.Matrix(list(X6))
    xi = sp.Matrix(([XI] if integral else []) + list(further))
    plant = plant_jacobians(tuple(vals.items()))
    rates = ([rate] if integral else []) + [
        linear_part(law_in_plant_states(e)) for e in further_rates(law, params.sim.dt)]
    fm, em = sp.Matrix([force]), sp.Matrix(rates)

    def num(expr, wrt):
        return jacobian_at(expr, wrt, vals, at0)

    n_s = xi.shape[0]
    ctrl = (num(fm, x6), num(fm, xi), num(em, x6) if n_s else np.zeros((0, 6)),
            num(em, xi) if n_s else np.zeros((0, 0)))
    return plant, ctrl, integral


def _cached_linear_pieces(params: Params, law: ControllerLaw):
    """:func:`_linear_pieces`, kept on disk by content (the parameter values, the law's
    force and integral update, the package's source and SymPy's version)."""
    store = ContentCache("linearization")
    further = getattr(law, "states", {})
    key = store.key([(str(k), str(v)) for k, v in param_values(params).items()],
                    str(law.force), str(law.xi_next), sp.__version__,
                    *([params.sim.dt, [(str(q), str(e)) for q, e in further.items()]]
                      if further else []))
    hit = store.load(key)
    if isinstance(hit, tuple) and len(hit) == 3:
        return hit
    pieces = _linear_pieces(params, law)
    store.store(key, pieces)
    return pieces


@dataclass(frozen=True)
class LinearLoop:
    """A linear loop as plain matrices: x⁺ = A x + B u (or ẋ), y = C x + D u.

    Attributes
    ----------
    A, B, C, D : numpy.ndarray
    dt : float or None
        Sample period, s (None or 0: continuous time).
    inputs, states, outputs : tuple of str
    name : str
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    dt: float | None
    inputs: tuple
    states: tuple
    outputs: tuple
    name: str

    @property
    def input_labels(self) -> list:
        return list(self.inputs)

    @property
    def output_labels(self) -> list:
        return list(self.outputs)

    def isctime(self) -> bool:
        """True in continuous time (``dt`` None or 0, as python-control reads it)."""
        return not self.dt

    def statespace(self) -> control.StateSpace:
        """The same loop as a :class:`control.StateSpace`."""
        import control
        kw = {} if self.dt is None else {"dt": self.dt}
        return control.ss(self.A, self.B, self.C, self.D, inputs=list(self.inputs),
                          states=list(self.states), outputs=list(self.outputs),
                          name=self.name, **kw)


def checked_law(params: Params | None, law) -> tuple[Params, ControllerLaw]:
    """``params`` (None: the paper's) and ``law``, a ControllerLaw or the name of a run
    (``"ismc"``: the derivation's law of that run); ParameterError otherwise."""
    params = as_params(params)
    if not isinstance(params, Params):
        raise ParameterError(f"params = {type(params).__name__} is not allowed; pass a "
                             f"Params or None")
    if isinstance(law, str):
        return params, derive(params).laws[get_run(law).name]
    if not isinstance(law, ControllerLaw):
        raise ParameterError(f"law = {type(law).__name__} is not allowed; pass a "
                             f"ControllerLaw or the name of a run")
    return params, law


def linearized(params: Params | None, law: ControllerLaw | str, dt: float | None = None,
               name: str | None = None, cache: bool = False, at=None) -> control.StateSpace:
    """:func:`linear_loop` as a :class:`control.StateSpace`; with ``at`` (an
    :class:`~emseat_sym.backends.operating_point.OperatingPoint`), the loop about that
    operating point instead
    (:func:`~emseat_sym.backends.operating_point.linear_loop_at`: inputs add the
    currents ``di_upper``, ``di_lower`` with their current gains 2K i0/δ0², outputs the
    coil currents).

    Examples
    --------
    >>> from emseat_sym.backends.operating_point import operating_point
    >>> p = Params()
    >>> op = operating_point(p, i_bias=(1.0, 2.0), load=200.0)
    >>> sys = linearized(p, "ismc", at=op)
    >>> sys.input_labels, sys.nstates
    (['z_r', 'd', 'di_upper', 'di_lower'], 7)
    """
    if at is not None:
        if cache:
            raise ParameterError("cache = True is not allowed with at=; the loop at an "
                                 "operating point is not kept on disk")
        about = getattr(at, "linear_loop", None)
        if not callable(about):
            raise ParameterError(f"at = {type(at).__name__} is not allowed; pass an "
                                 "OperatingPoint (operating_point(params, ...))")
        return about(params, law, dt=dt, name=name).statespace()
    return linear_loop(params, law, dt=dt, name=name, cache=cache).statespace()


def linear_loop(params: Params | None, law: ControllerLaw | str, dt: float | None = None,
                name: str | None = None, cache: bool = False) -> LinearLoop:
    """The closed loop of ``law`` linearized about the static equilibrium.

    Built from SymPy Jacobians of the loop in force coordinates (the plant driven by the
    law's force F rather than by the currents), which is exact wherever no current
    saturates; see the module notes.

    Parameters
    ----------
    params : Params or None
    law : ControllerLaw or str
        A law, or the name of a run (``"ismc"``) for the derivation's law of that run.
    dt : float, optional
        Without it, the continuous loop (the law acting continuously). With it, the
        sampled loop exactly as the generated C runs it: the controller samples the
        state every ``dt`` s, the force (and the road and disturbance) are held over
        the step, the integral advances by forward Euler; the outputs are those at
        t_k with the input held from t_k on. This discrete model differs from the
        continuous one mostly in the seat acceleration, a small difference of two large
        forces (spring and magnet) that the hold delays by about dt/2.
    name : str, optional
    cache : bool, optional
        Keep the Jacobians on disk by content (:class:`~emseat_sym.cache.ContentCache`,
        kind ``linearization``) and load them from there when the same parameter values
        and law come again; the loaded matrices equal the computed ones.

    Returns
    -------
    LinearLoop
        States :data:`LOOP_STATES` (ξ only if the law integrates; else the six plant
        states), inputs :data:`LOOP_INPUTS`, outputs :data:`LINEAR_OUTPUTS`; python-control
        is not needed to make it (:meth:`LinearLoop.statespace` converts it).
    """
    params, law = checked_law(params, law)
    if dt is not None:
        dt = require_positive("dt", dt, " s")
    pieces = (_cached_linear_pieces if cache else _linear_pieces)(params, law)
    (A, BF, Bw, C, DF, Dw), (Kx, Kxi, Ex, Exi), integral = pieces
    nxi = Kxi.shape[1]
    if dt is None:
        Acl = np.block([[A + BF @ Kx, BF @ Kxi], [Ex, Exi]])
        Bcl = np.vstack([Bw, np.zeros((nxi, 2))])
    else:
        dt = float(dt)
        if not dt > 0:
            raise ParameterError(f"dt = {dt!r} s is not allowed; allowed (0, inf) s")
        n = A.shape[0]
        M = np.zeros((n + 3, n + 3))
        M[:n, :n] = A
        M[:n, n:n + 1] = BF
        M[:n, n + 1:] = Bw
        from scipy.linalg import expm
        E = expm(M * dt)
        Phi, GF, Gw = E[:n, :n], E[:n, n:n + 1], E[:n, n + 1:]
        Acl = np.block([[Phi + GF @ Kx, GF @ Kxi], [dt * Ex, np.eye(nxi) + dt * Exi]])
        Bcl = np.vstack([Gw, np.zeros((nxi, 2))])
    Ccl = np.vstack([np.hstack([C + DF @ Kx, DF @ Kxi]), np.hstack([Kx, Kxi])])
    Dcl = np.vstack([Dw, np.zeros((1, 2))])
    states = (LOOP_STATES if integral else PLANT_STATES) + tuple(
        str(q) for q in further_states(law))
    return LinearLoop(Acl, Bcl, Ccl, Dcl, dt, tuple(LOOP_INPUTS), tuple(states),
                      tuple(LINEAR_OUTPUTS), name or f"{law.name}_lin")


def zoh_response(system, t, inputs, x0=None, rtol: float = 1e-12, atol: float = 1e-14,
                 method: str = "DOP853"):
    """Response of a continuous ``system`` to inputs held constant between samples.

    Sampled-data inputs (a controller's currents, a road held per step) jump at every
    sample, and an adaptive solver that meets the jumps mid-step shrinks its step to
    locate each one. Here :func:`control.input_output_response` integrates each hold
    interval [t_k, t_{k+1}) on its own with the input constant, so every solver step
    is smooth and the tolerances hold.

    Parameters
    ----------
    system : control.NonlinearIOSystem
        Continuous-time.
    t : array_like, shape (N,)
        Increasing sample times, s; the last sample's input is held for one more
        interval of the same length as the one before it.
    inputs : array_like, shape (ninputs, N)
        Input k is held over [t_k, t_{k+1}).
    x0 : array_like, optional
        Initial state (default zeros).
    rtol, atol, method
        Passed to :func:`scipy.integrate.solve_ivp`.

    Returns
    -------
    states, outputs : numpy.ndarray
        Shapes (nstates, N) and (noutputs, N): the state at t_k and the output at t_k
        with input k (the value held from t_k on).
    """
    t = np.asarray(t, dtype=float)
    U = np.atleast_2d(np.asarray(inputs, dtype=float))
    if t.ndim != 1 or t.size < 2 or np.any(np.diff(t) <= 0):
        raise ParameterError("t must be an increasing 1-D array of at least 2 times")
    if U.shape != (system.ninputs, t.size):
        raise ParameterError(f"inputs has shape {U.shape}; allowed ({system.ninputs}, "
                             f"{t.size})")
    x = np.zeros(system.nstates) if x0 is None else np.asarray(x0, dtype=float)
    ends = np.append(t[1:], t[-1] + (t[-1] - t[-2]))
    X = np.empty((system.nstates, t.size))
    Y = np.empty((system.noutputs, t.size))
    kw = {"method": method, "rtol": rtol, "atol": atol}
    import control
    for k in range(t.size):
        X[:, k] = x
        Y[:, k] = system.output(t[k], x, U[:, k])
        uk = np.column_stack([U[:, k], U[:, k]])
        res = control.input_output_response(system, [t[k], ends[k]], uk, x,
                                            t_eval=[ends[k]], solve_ivp_kwargs=kw)
        x = np.asarray(res.states)[:, -1]
    return X, Y
