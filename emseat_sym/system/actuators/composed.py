"""An actuator written as physics, composed with the seat and a registry law.

A subclass of :class:`ComposedActuator` declares its own states, inputs and parameters
(:class:`~emseat_sym.symbolic.plant.Quantity`) and four expressions — the force it puts on
the seat, its states' derivatives, how the law's required force becomes its inputs
(its driver), and the two currents the common measures read — and nothing else: its
closed loop is the 3-DOF seat (:func:`~emseat_sym.symbolic.seat.seat_plant`) with
the force input replaced by the actuator's force and its states appended, driven by the
registry law's required force (:attr:`~emseat_sym.symbolic.laws.ControllerLaw.force`,
Eq. 24: F = k_s (z_c − z_s) + c_s (ż_c − ż_s) − m_s v) and composed by
:func:`~emseat_sym.backends.composed_loop.composed_loop` with the shared RK4. A new kind
of actuator is one file with one subclass, passed to the study by instance or made
known by name with :func:`~emseat_sym.system.actuators.register_actuator`.

The compiled loop takes the seat's parameter vectors ``p`` and ``pc`` as every
actuator's does, and the actuator's parameters as its one run-time input (their values
from :meth:`ComposedActuator.values`), so that parameters change without a rebuild.
"""

from __future__ import annotations

import numpy as np
import sympy as sp

import emseat_sym.runs as registry
from emseat_sym.params import VECTOR_NAMES, Params
from emseat_sym.seat_signals import LAW_STATE, STATES
from emseat_sym.symbolic.plant import Law
from emseat_sym.symbolic.seat import driven_seat, seat_plant
from emseat_sym.symbolic.symbols import SYM, TS, XI
from emseat_sym.system.actuator import Actuator

__all__ = ["ComposedActuator"]


class ComposedActuator(Actuator):
    """Base class of an actuator declared by its equations (see the module docstring).

    Attributes
    ----------
    states, inputs, parameters : tuple of Quantity
        The actuator's own; parameters carry their values (SI).
    limits : mapping of str to (float, float)
        The range each input is clipped to (the driver's supply).
    """

    states: tuple = ()
    inputs: tuple = ()
    parameters: tuple = ()
    limits: dict = {}

    # ---- what a subclass writes: expressions of s(name), the symbols of the seat's
    # states and parameters and of the actuator's states, inputs and parameters
    def force(self, s) -> sp.Expr:
        """The force on the seat, positive downward (its reaction on the body), N."""
        raise NotImplementedError

    def rhs(self, s) -> list:
        """The derivatives of :attr:`states`, in order."""
        raise NotImplementedError

    def commands(self, s, force: sp.Expr) -> dict:
        """Input name → value that makes the actuator deliver ``force`` (the law's
        required force, N); may read the actuator's states and the seat's motion."""
        raise NotImplementedError

    def currents(self, s) -> tuple:
        """``(i_upper, i_lower)``: the currents that pull the seat up and down, A."""
        raise NotImplementedError

    # ---- the Actuator interface, built from the above
    def runs(self) -> tuple:
        return registry.ideal_runs()

    def values(self, params: Params | None = None) -> dict:
        """The actuator's parameter values by name (override to read ``params``)."""
        return {q.name: float(q.value) for q in self.parameters}

    @property
    def output_names(self) -> tuple:
        return (*STATES, *(q.name for q in self.states), LAW_STATE.name,
                *(q.name for q in self.inputs), "acc", "i_upper", "i_lower")

    @property
    def trace_units(self) -> dict:
        return {q.name: q.unit for q in self.states + self.inputs}

    def plant(self, params: Params | None = None):
        """The seat with this actuator's force and states: one composed Plant."""
        seat = seat_plant(params)
        own = {q.name: (sp.Symbol(q.name, positive=True) if q.positive
                        else sp.Symbol(q.name, real=True))
               for q in self.states + self.inputs + self.parameters}

        def s(name):
            return own[name] if name in own else seat.symbol(name)

        i_up, i_lo = self.currents(s)
        return driven_seat(seat, f"seat_{self.name}", self.force(s), self.inputs,
                           states=self.states, parameters=self.parameters, rhs=self.rhs(s),
                           outputs={"i_upper": i_up, "i_lower": i_lo}, symbols=own)

    def composed(self, law, params: Params):
        """The composed loop of the current law ``law`` (a ControllerLaw) on this
        actuator."""
        from emseat_sym.backends.composed_loop import composed_loop
        plant = self.plant(params)
        s = plant.symbol
        dt = params.sim.dt
        # the derivation's laws read the seat as x1, x2 (Eq. 12)
        seat_names = {SYM["x1"]: s("z_s"), SYM["x2"]: s("dz_s"), TS: sp.Float(dt, 17)}
        force = sp.sympify(law.force).subs(seat_names)
        xi_next = sp.sympify(law.xi_next).subs(seat_names)
        further = {q: sp.sympify(e).subs(seat_names)
                   for q, e in getattr(law, "states", {}).items()}
        measures = (*STATES, *(q.name for q in self.states))
        ctrl = Law(law.name, drives=self.commands(s, force), measures=measures,
                   states={XI: xi_next, **further}, limits=dict(self.limits))
        return composed_loop(plant, ctrl, dt, reported=("acc", "i_upper", "i_lower"),
                             internal=tuple(further))

    def whole_run(self, law, run, params: Params, n_steps: int, base: int):
        import casadi
        loop = self.composed(law, params)
        inner = loop.run(n_steps, base)
        n_a = len(self.parameters)
        x0 = casadi.MX.sym("x0", len(loop.state_names))
        W = casadi.MX.sym("W", len(loop.input_names), n_steps)
        p = casadi.MX.sym("p", len(VECTOR_NAMES), n_steps)
        pc = casadi.MX.sym("pc", len(VECTOR_NAMES), n_steps)
        pa = casadi.MX.sym("pa", n_a, n_steps)
        X, Y = inner(x0, W, casadi.vertcat(p, pa), casadi.vertcat(pc, pa))
        # rows in output_names order: states, the driven inputs, acc, currents
        return casadi.Function(f"{run.name}_{self.name}_run", [x0, W, p, pc, pa], [X, Y],
                               ["x0", "W", "p", "pc", "pa"], ["X", "Y"])

    def recipe(self, run, params: Params) -> dict:
        return {"composed_run": run.name, "actuator": self.name,
                "equations": _equations_key(self, params)}

    def initial_state(self, params: Params, run) -> np.ndarray:
        return np.zeros(len(STATES) + len(self.states) + 1)

    def run_inputs(self, params: Params) -> tuple:
        v = self.values(params)
        return (np.array([v[q.name] for q in self.parameters]),)

    def summary(self, params: Params) -> dict:
        return {"label": self.label, **{f"{k}": v for k, v in self.values(params).items()}}




def _equations_key(act: ComposedActuator, params: Params) -> str:
    """The actuator's equations as text: a changed force, driver or circuit is a new
    loop (part of the compiled loop's cache key)."""
    plant = act.plant(params)
    F = sp.Symbol("F_required", real=True)
    cmd = act.commands(plant.symbol, F)
    return sp.srepr((plant.rhs, [plant.outputs[k] for k in sorted(plant.outputs)],
                     sorted((k, cmd[k]) for k in cmd), sorted(act.limits.items()),
                     [q.name for q in act.states + act.inputs + act.parameters]))
