"""Ideal current sources: each magnet carries the current the law commands (the paper's).

The force is K i²/δ² of the commanded currents at the gaps of Eq. 10–11 (Eq. 5, 7); the
closed loop is :func:`emseat_sym.backends.closed_loop.closed_loop`. Every registry run
with the ``current`` drive runs on it.

Examples
--------
>>> from emseat_sym.params import Params
>>> a = IdealCurrent()
>>> a.initial_state(Params(), None).tolist()
[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
>>> a.output_names[-3:]
('acc', 'i_upper', 'i_lower')
"""

from __future__ import annotations

import numpy as np

import emseat_sym.runs as registry
from emseat_sym.backends.loop_io import OUTPUT_NAMES, gap_values, initial_state
from emseat_sym.errors import ParameterError
from emseat_sym.params import Params
from emseat_sym.system.actuator import Actuator, energy_terms

__all__ = ["IdealCurrent"]


class IdealCurrent(Actuator):
    """Both magnets fed by ideal current sources: the currents are the law's."""

    name = "ideal"
    label = "ideal current sources"
    current_at_limit = "a coil current"   # one of the two
    output_names = OUTPUT_NAMES
    linear_model = True
    loop_from_law = True       # closed_loop(law, dt)

    def runs(self) -> tuple:
        return registry.ideal_runs()

    def whole_run(self, law, run, params: Params, n_steps: int, base: int, gains=()):
        from emseat_sym.backends.closed_loop import closed_loop
        return closed_loop(law, params.sim.dt, gains=gains).run(n_steps, base)

    def recipe(self, run, params: Params) -> dict:
        return {"closed_loop_run": run.name}

    def check_params(self, params: Params) -> None:
        """The paper's sources carry no end stops: ``end_stops = on`` is refused."""
        if params.stops.end_stops == "on":
            raise ParameterError(
                "end_stops = 'on' is not allowed on the ideal current sources (the "
                "paper's model, with its armature-contact check); allowed auto or off, "
                "or a hardware plant (coil, voice_coil, hybrid) for the stops")

    def initial_state(self, params: Params, run) -> np.ndarray:
        return initial_state()

    def energy(self, Y, params: Params, run) -> dict:
        """The sources hold each magnet's current i over a sample while its gap δ moves,
        and step it at the next sample. The field stores W = K i²/δ (the circuit's
        ψ = 2K i/δ, Eq. 5, 7); at a step the source supplies K (i₊² − i₋²)/δ, all of it
        stored; over a sample it supplies ∫ i dψ = 2K i² Δ(1/δ), half stored and half
        the work of the force K i²/δ² (no winding resistance: nothing dissipated). The
        supplied and stored terms are those closed forms; the mechanical term is the
        forces' power F (ż_c − ż_s) integrated by the trapezoidal rule over the samples
        (F positive downward on the seat), so the residual is its quadrature error."""
        row = self.output_names.index
        mg = params.magnet
        du, dd = gap_values(Y[row("z_s")], Y[row("z_c")], mg.z0, mg.gap_total)
        supplied = stored = 0.0
        forces = []
        for i, delta in ((Y[row("i_upper")], du), (Y[row("i_lower")], dd)):
            held, inv = i[:-1] ** 2, 1.0 / delta
            steps = mg.K * (i[1:-1] ** 2 - i[:-2] ** 2) * inv[1:-1]
            moved = mg.K * held * np.diff(inv)
            supplied += float(np.sum(steps) + 2.0 * np.sum(moved))
            stored += float(mg.K * held[-1] * inv[-1] - mg.K * held[0] * inv[0])
            # the held current's force at both ends of each sample
            forces.append((mg.K * held * inv[:-1] ** 2, mg.K * held * inv[1:] ** 2))
        (fu0, fu1), (fl0, fl1) = forces
        v = Y[row("dz_c")] - Y[row("dz_s")]
        power0, power1 = (fl0 - fu0) * v[:-1], (fl1 - fu1) * v[1:]
        mechanical = float(np.sum(power0 + power1) * params.sim.dt / 2.0)
        return energy_terms(supplied, 0.0, stored, mechanical)
