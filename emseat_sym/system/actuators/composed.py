"""An actuator written as physics, composed with the seat and a registry law.

A subclass of :class:`ComposedActuator` declares its own states, inputs and parameters
(:class:`~emseat_sym.symbolic.plant.Quantity`) and four expressions — the force it puts on
the seat, its states' derivatives, how the law's required force becomes its commands,
and the two currents the common measures read — and nothing else: its closed loop is
the 3-DOF seat (:func:`~emseat_sym.symbolic.seat.seat_plant`) with the force input
replaced by the actuator's force and its states appended, driven by the registry law's
required force (:attr:`~emseat_sym.symbolic.laws.ControllerLaw.force`, Eq. 24:
F = k_s (z_c − z_s) + c_s (ż_c − ż_s) − m_s v) and composed by
:func:`~emseat_sym.backends.composed_loop.composed_loop` with the shared RK4. A new kind
of actuator is one file with one subclass, passed to the study by instance or made
known by name with :func:`~emseat_sym.system.actuators.register_actuator`.

Two parts are optional:

* **a driver** — with :attr:`ComposedActuator.command_quantities` the law sets those
  commands once per sample (a current, say) and :meth:`ComposedActuator.drive` turns
  them into the plant's inputs at every one of ``current_substeps`` updates per sample
  (:class:`~emseat_sym.symbolic.plant.Driver`: an inner current loop on its supply, the
  update period the symbol ``s("h")``), each clipped to :meth:`ComposedActuator.drive_limits`;
  without it the law sets the inputs once per sample, clipped to :attr:`limits`;
* **an energy balance** — with :meth:`ComposedActuator.powers` and
  :meth:`ComposedActuator.stored_energy` the plant also integrates the supplied power,
  the dissipated power and the work of the force on seat and body
  ∫ F (ż_c − ż_s) dt (states ``E_bat``, ``E_R``, ``E_mech``) and reports the stored
  energy ``W_field`` at every sample, so that :meth:`Actuator.energy` compares them: the
  balance closes up to RK4's truncation when the force, the circuit and the stored
  energy come from one model.

Every composed loop also reports the force it applies, ``F_act`` (N, positive downward
on the seat), from which the study's floor acceleration is computed.

An actuator with ``end_stops = True`` (the voice coil's and the hybrid pair's) carries an
elastomer stop before each of its faces (:mod:`emseat_sym.system.end_stops`): the seat's
plant gets their force, the state ``E_stop`` and the outputs ``F_stop`` and ``W_stop``
(:func:`~emseat_sym.symbolic.seat.driven_seat`), their parameters follow the actuator's
in its run-time input, and a run reports their hits, contact time, peak force, absorbed
energy and the peak seat acceleration; the ``stops`` parameters switch them and set
them (``end_stops = off`` runs the same loop with a stop that exerts no force).

The compiled loop takes the seat's parameter vectors ``p`` and ``pc`` as every
actuator's does, and the actuator's parameters as its one run-time input (their values
from :meth:`ComposedActuator.values`), so that parameters change without a rebuild.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

import emseat_sym.runs as registry
from emseat_sym.backends.loop_io import check_gaps
from emseat_sym.control.laws.h2 import delivered_states
from emseat_sym.params import VECTOR_NAMES, Params
from emseat_sym.evaluation.end_stops import STOP_MEASURES
from emseat_sym.seat_signals import ACTUATOR_FORCE, END_STOPS, LAW_STATE, STATES
from emseat_sym.system.actuator import Actuator, energy_terms
from emseat_sym.system.end_stops import (STOP_FORCE, STOP_LOSS, STOP_STORED, contact_gap,
                                         run_stop_measures, stop_summary, stop_vector,
                                         stops_on)
from emseat_sym.system.workshop import copper_rise_measure

__all__ = ["ComposedActuator", "FORCE", "ENERGY_STATES", "STORED", "ENERGY_MEASURES"]

FORCE = ACTUATOR_FORCE.name
"""Output: the force the actuator applies, N, positive downward on the seat."""

ENERGY_STATES = ("E_bat", "E_R", "E_mech")
"""States of a balanced actuator: supplied energy, dissipated energy and the work of its
force on seat and body so far, J."""

STORED = "W_field"
"""Output of a balanced actuator: its stored (field) energy at the sample, J."""

ENERGY_MEASURES = {
    "voltage_max_V": ("largest coil voltage |u|", "V"),
    "voltage_rms_V": ("RMS of the larger coil voltage", "V"),
    "saturation_s": ("time with a coil voltage in saturation", "s"),
    "saturation_frac": ("share of the run with a coil voltage in saturation", "1"),
    "E_battery_J": ("battery energy ∫ Σ u i dt", "J"),
    "E_resistive_J": ("copper loss ∫ Σ R i² dt", "J"),
    "E_field_change_J": ("change of the magnets' field energy", "J"),
    "E_mechanical_J": ("work of the magnet forces on seat and body", "J"),
    "energy_balance_relative": (
        "energy balance residual over its largest term (RK4 truncation)", "1"),
    "copper_rise_K": ("steady copper temperature rise at the run's mean copper loss "
                      "(one-node model; absent when the loss has no steady state)", "K"),
}
"""The measures of an actuator with a driver and an energy balance (those of the coil)."""


class ComposedActuator(Actuator):
    """Base class of an actuator declared by its equations (see the module docstring).

    Attributes
    ----------
    states, inputs, parameters : tuple of Quantity
        The actuator's own; parameters carry their values (SI). States, inputs and
        commands may also be :class:`~emseat_sym.seat_signals.Signal` entries (name,
        unit, description), which need no SymPy to read: a built-in actuator's names and
        units are read on paths that build no loop.
    limits : mapping of str to (float, float)
        The range each input is clipped to when the law drives the inputs itself.
    command_quantities : tuple of Quantity
        The commands the law sets for the driver (empty: no driver).
    end_stops : bool
        Whether the actuator carries an end stop before each face (switched and set by
        the ``stops`` parameters).
    source_keyed : bool
        Whether the actuator's equations are the package's own source, which every
        compiled loop's key covers already; an actuator written elsewhere (False) puts
        its equations' text into the key (:meth:`recipe`).
    """

    states: tuple = ()
    inputs: tuple = ()
    parameters: tuple = ()
    limits: dict = {}
    command_quantities: tuple = ()
    source_keyed: bool = False
    end_stops: bool = False

    # ---- what a subclass writes: expressions of s(name), the symbols of the seat's
    # states and parameters and of the actuator's states, inputs, commands and parameters
    def force(self, s):
        """The force on the seat, positive downward (its reaction on the body), N."""
        raise NotImplementedError

    def rhs(self, s) -> list:
        """The derivatives of :attr:`states`, in order."""
        raise NotImplementedError

    def commands(self, s, force) -> dict:
        """Input (or, with a driver, command) name → value that makes the actuator deliver
        ``force`` (the law's required force, N); may read the actuator's states and the
        seat's motion."""
        raise NotImplementedError

    def currents(self, s) -> tuple:
        """``(i_upper, i_lower)``: the currents that pull the seat up and down, A."""
        raise NotImplementedError

    def delivered_force(self, s, force):
        """The force the actuator makes of the law's required ``force`` once its command
        is clipped (the current limit), told to a law's estimator in place of the
        magnets' (:func:`~emseat_sym.control.laws.h2.delivered_states`); None: the law's
        states as they are."""
        return None

    def drive(self, s) -> dict:
        """With a driver: input name → its value at an update, from the commands, the
        states and ``s("h")``, the update period."""
        return {}

    def drive_limits(self, s) -> dict:
        """With a driver: input name → (lower, upper) expressions (the supply)."""
        return {}

    def powers(self, s):
        """``(supplied, dissipated)`` power, W, for the energy balance (None: no balance)."""
        return None

    def stored_energy(self, s):
        """The stored energy as a function of the states, J; its change over a run is the
        supplied energy less the dissipated energy and the force's work."""
        return None

    def rest(self, params: Params) -> dict:
        """State name → value at t = 0 where it is not 0."""
        return {}

    def travel(self, params: Params):
        """``(rest_gap, total_gap, smallest_gap)`` in m, the armature's travel its contact
        check uses (default: the magnets' of ``params``)."""
        mg = params.magnet
        return mg.z0, mg.gap_total, mg.delta_min

    def check_params(self, params: Params) -> None:
        """Raise ParameterError if the actuator cannot run at ``params``."""

    # ---- the Actuator interface, built from the above
    @property
    def balanced(self) -> bool:
        """Whether the actuator declares an energy balance."""
        return type(self).powers is not ComposedActuator.powers

    def runs(self) -> tuple:
        return registry.ideal_runs()

    def values(self, params: Params | None = None) -> dict:
        """The actuator's parameter values by name (override to read ``params``)."""
        return {q.name: float(q.value) for q in self.parameters}

    @property
    def parameter_names(self) -> tuple:
        """The names of :attr:`parameters`, in the order of the loop's run-time input."""
        return tuple(q.name for q in self.parameters)

    def _energy_states(self) -> tuple:
        return (ENERGY_STATES if self.balanced else ()) + \
            ((STOP_LOSS,) if self.end_stops else ())

    @property
    def output_names(self) -> tuple:
        head = (*STATES, *(q.name for q in self.states), *self._energy_states(),
                LAW_STATE.name)
        return head + self._loop_outputs()

    def _loop_outputs(self) -> tuple:
        stored = (STORED,) if self.balanced else ()
        inputs = tuple(q.name for q in self.inputs)
        if self.end_stops:
            inputs += (STOP_FORCE, STOP_STORED)
        if not self.command_quantities:
            return (*inputs, "acc", "i_upper", "i_lower", FORCE, *stored)
        return (*inputs, *(q.name for q in self.command_quantities), "sat_frac", "acc",
                "i_upper", "i_lower", FORCE, *stored)

    @property
    def trace_units(self) -> dict:
        out = {q.name: q.unit for q in self.states + self.inputs + self.command_quantities}
        if self.command_quantities:
            out["sat_frac"] = "1"
        if self.end_stops:
            out.update({q.name: q.unit for q in END_STOPS})
        return {**out, FORCE: "N"}

    @property
    def measure_names(self) -> dict:
        own = dict(ENERGY_MEASURES) if self.balanced and self.command_quantities else {}
        return {**own, **(STOP_MEASURES if self.end_stops else {})}

    def stops_on(self, params: Params) -> bool:
        """Whether the end stops act in a run at ``params``."""
        return stops_on(params, self.end_stops)

    def stops_summary(self, params: Params) -> dict:
        """The end stops in ``plant_info`` (:func:`~emseat_sym.system.end_stops.stop_summary`)."""
        return stop_summary(params, self.travel(params), self.stops_on(params))

    def _symbols(self) -> dict:
        import sympy as sp
        own = {q.name: (sp.Symbol(q.name, positive=True) if getattr(q, "positive", False)
                        else sp.Symbol(q.name, real=True))
               for q in self.states + self.inputs + self.parameters
               + self.command_quantities}
        own["h"] = sp.Symbol("h_update", positive=True)
        return own

    def plant(self, params: Params | None = None):
        """The seat with this actuator's force and states: one composed Plant."""
        from emseat_sym.symbolic.plant import Quantity
        from emseat_sym.symbolic.seat import driven_seat, seat_plant
        seat = seat_plant(params)
        own = self._symbols()

        def s(name):
            return own[name] if name in own else seat.symbol(name)

        def declared(q):
            return q if isinstance(q, Quantity) else Quantity(q.name, q.unit, q.description)

        force = self.force(s)
        i_up, i_lo = self.currents(s)
        states, rhs = tuple(declared(q) for q in self.states), list(self.rhs(s))
        outputs = {"i_upper": i_up, "i_lower": i_lo, FORCE: force}
        if self.balanced:
            supplied, dissipated = self.powers(s)
            states += tuple(Quantity(n, "J", d) for n, d in zip(ENERGY_STATES, (
                "supplied energy so far", "dissipated energy so far",
                "work of the actuator force so far")))
            rhs += [supplied, dissipated, force * (s("dz_c") - s("dz_s"))]
            outputs[STORED] = self.stored_energy(s)
        stops = None
        if self.end_stops:
            stops = dict(zip(("k_stop", "c_stop", "x_stop_up", "x_stop_down"),
                             stop_vector(params or Params(), self.travel(params or Params()),
                                         True)))
        return driven_seat(seat, f"seat_{self.name}", force,
                           tuple(declared(q) for q in self.inputs), states=states,
                           parameters=self.parameters, rhs=rhs, outputs=outputs,
                           symbols={q.name: own[q.name] for q in
                                    self.states + self.inputs + self.parameters},
                           end_stops=stops)

    def _lookup(self, plant):
        """``s(name)`` on the composed plant, the commands and ``h`` included."""
        own = self._symbols()
        extra = {n: own[n] for n in (*(q.name for q in self.command_quantities), "h")}
        return lambda name: extra[name] if name in extra else plant.symbol(name)

    def composed(self, law, params: Params):
        """The composed loop of the current law ``law`` (a ControllerLaw) on this
        actuator."""
        import sympy as sp

        from emseat_sym.backends.composed_loop import composed_loop
        from emseat_sym.symbolic.plant import Driver, Law
        from emseat_sym.symbolic.symbols import SYM, TS, XI
        plant = self.plant(params)
        s = self._lookup(plant)
        dt = params.sim.dt
        # the derivation's laws read the seat as x1, x2 (Eq. 12)
        seat_names = {SYM["x1"]: s("z_s"), SYM["x2"]: s("dz_s"), TS: sp.Float(dt, 17)}
        force = sp.sympify(law.force).subs(seat_names)
        xi_next = sp.sympify(law.xi_next).subs(seat_names)
        delivered = self.delivered_force(s, law.force)
        states = (getattr(law, "states", {}) if delivered is None
                  else delivered_states(law, delivered))
        further = {q: sp.sympify(e).subs(seat_names) for q, e in states.items()}
        measures = (*STATES, *(q.name for q in self.states))
        reported = ("i_upper", "i_lower", FORCE) + ((STORED,) if self.balanced else ()) \
            + ((STOP_FORCE, STOP_STORED) if self.end_stops else ())
        if not self.command_quantities:
            ctrl = Law(law.name, drives=self.commands(s, force), measures=measures,
                       states={XI: xi_next, **further}, limits=dict(self.limits))
            return composed_loop(plant, ctrl, dt, reported=("acc", *reported),
                                 outputs=self._loop_outputs(), internal=tuple(further))
        ctrl = Law(law.name, drives=self.commands(s, force), measures=measures,
                   states={XI: xi_next, **further})
        driver = Driver(substeps=int(params.driver.current_substeps), drives=self.drive(s),
                        commands=tuple(s(q.name) for q in self.command_quantities),
                        measures=measures, limits=self.drive_limits(s), h=s("h"))
        return composed_loop(plant, ctrl, dt, reported=reported, reported_after=("acc",),
                             driver=driver, outputs=self._loop_outputs(),
                             name=f"{law.name}_{self.name}", internal=tuple(further))

    def whole_run(self, law, run, params: Params, n_steps: int, base: int):
        import casadi
        self.check_params(params)
        loop = self.composed(law, params)
        inner = loop.run(n_steps, base)
        n_a = len(self.parameters) + (4 if self.end_stops else 0)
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
        self.check_params(params)
        out = {"composed_run": run.name, "actuator": self.name}
        if self.command_quantities:
            out["substeps"] = params.driver.current_substeps
        if not self.source_keyed:
            out["equations"] = _equations_key(self, params)
        return out

    def initial_state(self, params: Params, run) -> np.ndarray:
        names = self.output_names[:len(STATES) + len(self.states)
                                  + len(self._energy_states()) + 1]
        x = np.zeros(len(names))
        for name, value in self.rest(params).items():
            x[names.index(name)] = value
        return x

    def run_inputs(self, params: Params) -> tuple:
        v = self.values(params)
        stops = stop_vector(params, self.travel(params), self.stops_on(params)) \
            if self.end_stops else []
        return (np.array([v[n] for n in self.parameter_names] + stops),)

    def check_contact(self, t, Y, params: Params, run=None, case=None) -> None:
        row = self.output_names.index
        rest, total, smallest = self.travel(params)
        if self.end_stops:
            smallest = contact_gap(params, smallest, self.stops_on(params))
        limits = SimpleNamespace(z0=rest, gap_total=total, delta_min=smallest)
        bad = ~np.all(np.isfinite(Y[[row(q.name) for q in self.states]]), axis=0) \
            if self.states else None
        check_gaps(t, Y[row("z_s")], Y[row("z_c")], limits, also_bad=bad, run=run,
                   case=case)

    def measures(self, Y, params: Params, run) -> dict:
        stops = run_stop_measures(Y, self.output_names, params, self.travel(params)) \
            if self.end_stops and self.stops_on(params) else {}
        if not (self.balanced and self.command_quantities):
            return stops
        row = self.output_names.index
        u = np.max(np.abs(Y[[row(q.name) for q in self.inputs]]), axis=0)
        e = self.energy(Y, params, run)
        return {"voltage_max_V": float(np.max(u)),
                "voltage_rms_V": float(np.sqrt(np.mean(u ** 2))),
                "saturation_s": float(np.sum(Y[row("sat_frac")]) * params.sim.dt),
                "saturation_frac": float(np.mean(Y[row("sat_frac")])),
                "E_battery_J": e["supplied_J"], "E_resistive_J": e["dissipated_J"],
                "E_field_change_J": e["stored_change_J"],
                "E_mechanical_J": e["mechanical_J"],
                "energy_balance_relative": e["relative"],
                **copper_rise_measure(self, params, e["dissipated_J"]),
                **stops}

    def energy(self, Y, params: Params, run) -> dict:
        """From the loop's own integrals of the supplied and dissipated power and of the
        force's work, against the stored energy at the first and the last sample."""
        if not self.balanced:
            raise NotImplementedError(f"{self.label} declares no energy balance")
        row = self.output_names.index
        terms = [float(Y[row(n), -1] - Y[row(n), 0]) for n in (*ENERGY_STATES, STORED)]
        supplied, dissipated, mechanical, stored = terms
        out = energy_terms(supplied, dissipated, stored, mechanical)
        if self.end_stops:
            # the stops' part of the motion's balance: what they took from seat and
            # body went into their heat and their elastic energy
            loss, kept = (float(Y[row(n), -1] - Y[row(n), 0]) for n in (STOP_LOSS,
                                                                         STOP_STORED))
            out.update(stop_dissipated_J=loss, stop_stored_change_J=kept,
                       stop_work_J=-(loss + kept))
        return out

    def summary(self, params: Params) -> dict:
        return {"label": self.label, **{f"{k}": v for k, v in self.values(params).items()}}


def _equations_key(act: ComposedActuator, params: Params) -> str:
    """The actuator's equations as text: a changed force, driver or circuit is a new
    loop (part of the compiled loop's cache key)."""
    import sympy as sp
    plant = act.plant(params)
    F = sp.Symbol("F_required", real=True)
    s = act._lookup(plant)
    cmd = act.commands(s, F)
    drive = act.drive(s)
    return sp.srepr((plant.rhs, [plant.outputs[k] for k in sorted(plant.outputs)],
                     sorted((k, cmd[k]) for k in cmd), sorted((k, drive[k]) for k in drive),
                     sorted(act.limits.items()),
                     [q.name for q in act.states + act.inputs + act.parameters
                      + act.command_quantities]))
