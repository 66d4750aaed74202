"""Stage 5 — closed loop: plant + sampled current law as CasADi functions, and a NumPy twin.

One step of ``dt`` seconds works as a digital controller on a continuous plant would:

1. the controller samples the state x_k and computes both coil currents from the derived
   law (Eq. 27 with magnet selection and saturation) and the next integral state
   ξ_{k+1} = ξ_k + dt (z_s − y_d) (forward Euler);
2. the currents, the road height z_r,k and the seat disturbance d_k are held over the step
   while classic RK4 integrates the full 3-DOF plant (Eq. 6 with the reaction force on
   the body).

The step's per-sample outputs are the state at t_k, the seat acceleration at t_k and the
two currents, so that every trace lines up with t_k = k dt. The whole run is the step
folded over N samples with ``mapaccum``.

Plant and controller parameters are separate inputs with the same layout
(:data:`PARAM_NAMES`), so a controller tuned for one occupant can drive a plant with
another. This module and :mod:`casadi_bridge` are where SymPy becomes CasADi; the NumPy
functions over whole traces are printed once (:mod:`emseat_sym.backends.printed`).

The CasADi graph evaluates each acceleration as (sum of forces) times the reciprocal of
its mass, the reciprocal computed once per step, instead of the solved form's one
division per term (25 per right-hand side, about 90 per step after CSE): divisions are
the slowest operations on the step's critical path. The NumPy twin keeps the solved
form, so the two paths also differ in how they group the arithmetic and agree only to
rounding (about 1e-12 relative over a 30 s run).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache

import casadi
import numpy as np
import sympy as sp

from emseat_sym.backends.casadi_bridge import to_casadi
from emseat_sym.backends.composed_loop import composed_loop, fold_steps
from emseat_sym.backends.integrators import rk4_step
from emseat_sym.backends.loop_io import (MAPACCUM_BASE, N_PARAM, N_STATE, OUTPUT_NAMES,
                                         PARAM_NAMES, STATE_NAMES)
from emseat_sym.seat_signals import ACCELERATION, CURRENTS, MEASURED, STATES
from emseat_sym.symbolic.laws import ControllerLaw
from emseat_sym.symbolic.model import gaps, signed_magnet_force
from emseat_sym.symbolic.plant import Law, Quantity
from emseat_sym.symbolic.seat import LAW_ALIASES, driven_seat, seat_plant
from emseat_sym.symbolic.symbols import I_LOWER, I_MAX, I_UPPER, SYM, TS, XI

__all__ = [
    "casadi_gaps",
    "law_states",
    "ideal_plant",
    "ClosedLoop",
    "closed_loop",
    "NumpyClosedLoop",
    "numpy_closed_loop",
    "numpy_run",
]


def casadi_gaps(z_s, z_c, z0, gap_total):
    """The gaps (δ_u, δ_d) of Eq. 10–11 as CasADi expressions of CasADi arguments.

    Built from the symbolic model's :func:`~emseat_sym.symbolic.model.gaps` through the
    SymPy → CasADi bridge, the same formula as :func:`gap_values`.
    """
    g = gaps()
    where = {SYM["x1"]: z_s, SYM["z_c"]: z_c, SYM["z0"]: z0, SYM["gap_total"]: gap_total}
    return to_casadi(g["upper"], where), to_casadi(g["lower"], where)


def _param_symbols(suffix: str = ""):
    if not suffix:
        return [I_MAX if n == "i_max" else SYM[n] for n in PARAM_NAMES]
    return [sp.Symbol(f"{n}{suffix}", positive=True) for n in PARAM_NAMES]


_CONTROLLER_ROWS = tuple(STATE_NAMES.index(n) for n in (*MEASURED, "xi"))
"""Rows of the closed-loop state the sampled law reads: the measured states, its integral."""


def _controller_symbols() -> list:
    """The symbols the derivation's laws read the measured states and ξ by, in the order
    of :data:`_CONTROLLER_ROWS`."""
    return [LAW_ALIASES[n] for n in MEASURED] + [XI]


def _sampled(expr, ts):
    """``expr`` with T_s = ``ts``; an expression without T_s as it is (SymPy's ``subs``
    rebuilds and re-evaluates every Piecewise it passes, whether T_s is in it or not:
    tens of milliseconds for one current of a law)."""
    e = sp.sympify(expr)
    return e.subs(TS, ts) if TS in e.free_symbols else e


def law_states(law: ControllerLaw, ts) -> dict:
    """The law's further states (beyond ξ) and their next values with T_s = ``ts``, in
    the order the loops carry them after every other state."""
    return {q: _sampled(e, ts) for q, e in getattr(law, "states", {}).items()}


@lru_cache(maxsize=1)
def ideal_plant():
    """The seat driven by ideal current sources: inputs the two magnet currents, the force
    K i²/δ² of both magnets at the gaps of Eq. 10–11 (Eq. 5, 7), outputs the seat
    acceleration and the currents. Its parameter values are the defaults; a loop takes
    its parameters as run-time vectors."""
    seat = seat_plant()
    s = seat.symbol
    g = gaps(s("z_s"), s("z_c"))
    force = signed_magnet_force(I_UPPER, I_LOWER, g["upper"], g["lower"])
    up, lo = CURRENTS
    return driven_seat(seat, "seat_ideal", force,
                       inputs=[Quantity(c.name, c.unit, c.description) for c in CURRENTS],
                       outputs={up.name: I_UPPER, lo.name: I_LOWER},
                       symbols={up.name: I_UPPER, lo.name: I_LOWER})


def _plant_exprs():
    """ẋ of the plant in its solved form, with the magnet force written in currents and
    gaps: ``(X, (i_upper, i_lower, z_r, d), rhs)``."""
    plant = ideal_plant()
    return plant.x, (I_UPPER, I_LOWER, plant.symbol("z_r"), plant.symbol("d")), plant.rhs


@dataclass(frozen=True)
class ClosedLoop:
    """CasADi functions of one controller's closed loop.

    Attributes
    ----------
    name : str
        The law's name (``passive``, ``sfc``, ``sfc_derived``, ``ismc``).
    dt : float
        Step and sample period, s.
    ode : casadi.Function
        ``(x6, i_upper, i_lower, z_r, d, p) -> ẋ6``: the plant's right-hand side.
    controller : casadi.Function
        ``(x7, pc) -> (i_upper, i_lower, xi_next)``: the sampled current law.
    step : casadi.Function
        ``(x7, w = [z_r; d], p, pc) -> (x7_next, y)`` with y as in :data:`OUTPUT_NAMES`.
    n_gains : int
        The law's gains that are inputs of the loop (``closed_loop(..., gains=)``): the
        last entries of ``pc`` in :attr:`step` and :attr:`controller`, the input ``g``
        of :meth:`run`.
    """

    name: str
    dt: float
    ode: casadi.Function
    controller: casadi.Function
    step: casadi.Function
    n_gains: int = 0

    def run(self, n_steps: int, base: int = MAPACCUM_BASE) -> casadi.Function:
        """The whole run: ``(x0, W[2×N], p, pc) -> (X_next[7×N], Y[10×N])``, and with
        gains as inputs ``(x0, W, p, pc, g)``, ``g`` their values (:attr:`n_gains`).

        ``p`` and ``pc`` (the 12 plant values) are mapped inputs (12×N); a 12-vector is
        repeated over the columns, by CasADi in a call with DMs or by
        :class:`~emseat_sym.toolchain.arraycall.ArrayCall`; ``g`` is read once.
        The loop is unrolled in blocks of ``base`` steps (default :data:`MAPACCUM_BASE`);
        every base computes the same numbers, a smaller one gives smaller C that compiles
        faster and runs a little slower.
        """
        if not self.n_gains:
            return fold_steps(self.step, f"{self.name}_run", n_steps, base)
        x, w, p = (casadi.SX.sym(n, self.step.size1_in(k)) for k, n in enumerate("xwp"))
        pc, g = casadi.SX.sym("pc", N_PARAM), casadi.SX.sym("g", self.n_gains)
        held = casadi.Function(f"{self.name}_gstep", [x, w, p, pc, g],
                               self.step(x, w, p, casadi.vertcat(pc, g)),
                               ["x", "w", "p", "pc", "g"], ["x_next", "y"], {"cse": True})
        return fold_steps(held, f"{self.name}_run", n_steps, base, held=(4,))


def closed_loop(law: ControllerLaw, dt: float, cse: bool = True,
                measures=None, gains=()) -> ClosedLoop:
    """Build the CasADi closed loop of ``law`` with step ``dt`` (s).

    The loop is :func:`~emseat_sym.backends.composed_loop.composed_loop` of
    :func:`ideal_plant` and the sampled law: the law's two currents drive the plant's
    inputs, its error integral is the law's state, and it reads the seat as the
    derivation writes it (x1, x2).

    Parameters
    ----------
    law : ControllerLaw
        From :func:`emseat_sym.symbolic.design.controller_law` (or the passive law).
    dt : float
        Fixed RK4 step = controller sample period, s.
    cse : bool
        Let CasADi eliminate common subexpressions in the step.
    measures : MeasureLayer, optional
        Run statistics carried in the state after its seven entries
        (:func:`~emseat_sym.backends.measure_layer.seat_measure_layer`); the step's ``y``
        and :attr:`ClosedLoop.controller` are those of the loop without it.
    gains : sequence of sympy.Symbol
        Symbols of ``law`` that stay inputs of the loop: ``pc`` holds
        :data:`PARAM_NAMES` and then their values, in this order. A law with its gains
        as symbols (:attr:`~emseat_sym.parametric.Structure.laws`) so gives one loop for
        every value of them, compiled once. Its arithmetic rounds what the law with the
        values put in has folded exactly (a product of two gains), so the two loops
        agree to rounding, not bit for bit.
    """
    ts = sp.Float(dt, 17)
    gains = tuple(gains)
    up, lo = (c.name for c in CURRENTS)
    further = law_states(law, ts)
    sampled = Law(law.name,
                  drives={up: _sampled(law.i_upper, ts), lo: _sampled(law.i_lower, ts)},
                  measures=MEASURED, states={XI: _sampled(law.xi_next, ts),
                                             **further},
                  aliases=LAW_ALIASES, parameters=dict.fromkeys(gains, 0.0))
    loop = composed_loop(ideal_plant(), sampled, dt, cse=cse, reported=(ACCELERATION.name,),
                         outputs=OUTPUT_NAMES[N_STATE:], name=law.name,
                         measures=measures, internal=tuple(further))
    opts = {"cse": bool(cse)}
    x6 = casadi.SX.sym("x", len(STATES))
    iu, il, zr, dd = (casadi.SX.sym(n) for n in ("i_upper", "i_lower", "z_r", "d"))
    p = casadi.SX.sym("p", N_PARAM)
    ode = casadi.Function(f"{law.name}_ode", [x6, iu, il, zr, dd, p],
                          [loop.rhs(x6, casadi.vertcat(iu, il), casadi.vertcat(zr, dd), p)],
                          ["x", "i_upper", "i_lower", "z_r", "d", "p"], ["xdot"], opts)
    x7 = casadi.SX.sym("x", N_STATE + len(further))
    pc = casadi.SX.sym("pc", N_PARAM + len(gains))
    x_in = x7 if measures is None else casadi.vertcat(
        x7, casadi.SX.zeros(len(loop.state_names) - x7.numel()))
    controller = casadi.Function(f"{law.name}_controller", [x7, pc],
                                 list(loop.controller(x_in, casadi.SX.zeros(2), pc)),
                                 ["x", "pc"], ["i_upper", "i_lower", "xi_next",
                                               *(f"{q}_next" for q in further)], opts)
    return ClosedLoop(name=law.name, dt=float(dt), ode=ode, controller=controller,
                      step=loop.step, n_gains=len(gains))


@dataclass(frozen=True)
class NumpyClosedLoop:
    """The closed loop of one law as plain Python callables over lambdified SymPy.

    The independent path (no CasADi) that checks the generated code, and the model the
    NumPy, SciPy and python-control engines of :mod:`emseat_sym.bench.engines` run. It
    evaluates the plant in the solved form of :func:`emseat_sym.symbolic.model.plant_rhs`.

    Attributes
    ----------
    name : str
        The law's name.
    dt : float
        Step and sample period, s.
    ode : callable
        ``(x6, i_upper, i_lower, z_r, d, p) -> list of 6 float``: the plant's ẋ, with
        ``p`` a sequence of floats in the :data:`PARAM_NAMES` layout.
    controller : callable
        ``([z_s, dz_s, z_c, dz_c, xi], pc) -> (i_upper, i_lower, xi_next)``.
    """

    name: str
    dt: float
    ode: Callable
    controller: Callable
    further: int = 0

    @staticmethod
    def measured(x, further: int = 0) -> list:
        """What :attr:`controller` reads of the closed-loop state ``x``
        (:data:`~emseat_sym.backends.loop_io.STATE_NAMES`, then the law's ``further``
        states), in its argument order."""
        return [x[k] for k in _CONTROLLER_ROWS] + [x[N_STATE + k] for k in range(further)]

    def step(self, x, z_r: float, d: float, p, pc) -> tuple[np.ndarray, np.ndarray]:
        """One step from t_k: ``(x7_next, y10)`` exactly as :attr:`ClosedLoop.step`.

        ``p`` and ``pc`` are sequences of floats (convert once, outside a loop).
        """
        x = np.asarray(x, dtype=float)
        cu, cl, xi_next, *further = self.controller(self.measured(x, self.further), pc)
        n = len(STATES)
        xp_next, a = rk4_step(lambda xs: np.array(self.ode(xs, cu, cl, z_r, d, p)), x[:n],
                              self.dt)
        x_next = np.concatenate([xp_next, [float(xi_next)], np.asarray(further, float)])
        y = np.concatenate([x[:N_STATE], [a[STATES.index("dz_s")], cu, cl]])
        return x_next, y

    def run(self, zr, d, p, pc=None, x0=None) -> np.ndarray:
        """The whole run; see :func:`numpy_run`."""
        zr = np.asarray(zr, dtype=float)
        d = np.asarray(d, dtype=float)
        p = [float(v) for v in p]
        pc = p if pc is None else [float(v) for v in pc]
        x = np.zeros(N_STATE + self.further) if x0 is None else np.array(x0, dtype=float)
        n = zr.size
        Y = np.empty((len(OUTPUT_NAMES), n))
        for k in range(n):
            x, Y[:, k] = self.step(x, zr[k], d[k], p, pc)
        return Y


def numpy_closed_loop(law: ControllerLaw, dt: float) -> NumpyClosedLoop:
    """Lambdify the plant and the sampled law of ``law`` for a step of ``dt`` (s).

    Examples
    --------
    >>> from emseat_sym.backends.loop_io import initial_state, param_vector
    >>> from emseat_sym.params import Params
    >>> from emseat_sym.runs import REFERENCE_RUN
    >>> from emseat_sym.symbolic.laws import passive_law
    >>> nl = numpy_closed_loop(passive_law(REFERENCE_RUN), 1e-3)
    >>> x_next, y = nl.step(initial_state(), 0.0, 0.0, list(param_vector(Params())),
    ...                     list(param_vector(Params())))
    >>> x_next.shape, y.shape
    ((7,), (10,))
    """
    X6, (i_u, i_l, z_r, dsym), rhs = _plant_exprs()
    psyms = _param_symbols()
    ode = sp.lambdify([list(X6), i_u, i_l, z_r, dsym, psyms], list(rhs), "math")
    further = law_states(law, dt)
    ins = _controller_symbols() + list(further)
    outs = [sp.sympify(e).subs(TS, dt) for e in (law.i_upper, law.i_lower, law.xi_next)]
    ctrl = sp.lambdify([ins, psyms], outs + list(further.values()), "math")
    return NumpyClosedLoop(name=law.name, dt=float(dt), ode=ode, controller=ctrl,
                           further=len(further))


def numpy_run(law: ControllerLaw, dt: float, zr, d, p, pc=None, x0=None) -> np.ndarray:
    """The same closed loop as a plain NumPy RK4 loop over lambdified SymPy expressions.

    An independent path (no CasADi) used to check the generated code.

    Parameters
    ----------
    law : ControllerLaw
    dt : float
        Step, s.
    zr, d : array_like
        Road height (m) and seat disturbance (N), one value per step, held.
    p, pc : array_like
        Plant and controller parameters (:data:`PARAM_NAMES`); ``pc`` defaults to ``p``.
    x0 : array_like, optional
        Initial state (:data:`STATE_NAMES`), default zeros.

    Returns
    -------
    numpy.ndarray
        Y, shape (10, N): rows as in :data:`OUTPUT_NAMES`.
    """
    return numpy_closed_loop(law, dt).run(zr, d, p, pc, x0)
