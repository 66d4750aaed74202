"""The actuator interface: how a registry law drives the 3-DOF seat through real hardware.

The study runs every law the same way whatever drives the seat: it asks the actuator for
the law's whole-run closed loop (a CasADi function ``(x0, W, p, pc, *inputs) -> (X, Y)``
with ``W = [z_r; d]`` per step and ``p``, ``pc`` the plant's and the controller's
parameter vectors), starts it from :meth:`Actuator.initial_state` with the run-time
inputs of :meth:`Actuator.run_inputs`, checks the outputs with
:meth:`Actuator.check_contact`, and measures them with :meth:`Actuator.measures` beside
the measures every run has. The rows of ``Y`` are named by
:attr:`Actuator.output_names`; every actuator's outputs hold the plant's six states, the
seat acceleration ``acc`` and the two magnet currents ``i_upper`` and ``i_lower``, so
comfort, tracking and current measures read the same names on any actuator (an
actuator with one bipolar winding reports its current split by the direction of its
force, :data:`~emseat_sym.seat_signals.CURRENTS`; one whose force is not K i²/δ² of
those currents also reports its force ``F_act``, which the floor acceleration is
computed from).

An actuator is stateless: one instance per kind, in
:data:`emseat_sym.system.actuators.ACTUATORS`.
"""

from __future__ import annotations

from typing import Mapping

import numpy as np

from emseat_sym.backends.loop_io import check_gaps
from emseat_sym.errors import ParameterError
from emseat_sym.params import Params
from emseat_sym.seat_signals import ACCELERATION, CURRENTS, STATES

__all__ = ["PLANT_OUTPUTS", "Actuator", "energy_terms"]

PLANT_OUTPUTS = (*STATES, ACCELERATION.name, *(c.name for c in CURRENTS))
"""Outputs every actuator's closed loop has (m, m/s, m/s², A): what the common measures,
the comfort keys and the paper's figures read."""


class Actuator:
    """One way of producing the magnet force: the interface the study runs laws through.

    Attributes
    ----------
    name : str
        Registry key, the value of ``--plant`` and of ``plant`` in ``results.json``.
    label : str
        Readable name for reports.
    output_names : tuple of str
        Rows of the closed loop's per-sample output; contains :data:`PLANT_OUTPUTS`.
    trace_units : mapping of str to str
        Outputs beyond the plant's kept in ``traces.npz``, with their SI units.
    measure_names : mapping of str to (str, str)
        The actuator's own measures of a run: key → (description, unit).
    linear_model : bool
        Whether python-control's linearized loop (the Bode figures) describes this
        actuator's closed loop.
    loop_from_law : bool
        Whether :meth:`whole_run` reads nothing of the derivation but the run's law and
        nothing of the parameters but what :meth:`recipe` and the step name: its compiled
        loop is then built from the law's form, its gains inputs
        (:meth:`~emseat_sym.derivation.Derivation.law_form`), and kept under the form's
        key, so a parameter that changes the gains finds it.
    end_stops : bool
        Whether the actuator carries an elastomer end stop before each magnet face
        (:mod:`emseat_sym.system.end_stops`), switched by the ``stops`` parameters; its
        ``results.json`` then records them in ``config`` and ``plant_info``.
    saturable : bool
        Whether the actuator's magnetic circuit carries iron that saturates
        (:mod:`emseat_sym.iron_params`, ``iron = auto`` saturating it); its
        ``results.json`` then records the ``iron`` parameters in ``config``.
    current_at_limit : str
        The current(s) that can reach i_max, as the subject of a sentence ("... sits at
        i_max"): the study's saturation warnings and the report name them so. The
        reluctance pairs have two coils ("a coil current"), an actuator with one
        winding names that winding.
    """

    name: str = ""
    label: str = ""
    output_names: tuple = ()
    trace_units: Mapping = {}
    measure_names: Mapping = {}
    linear_model: bool = False
    loop_from_law: bool = False
    end_stops: bool = False
    saturable: bool = False
    current_at_limit: str = "an actuator current"

    def runs(self) -> tuple:
        """The registry runs a study on this actuator drives (report order)."""
        raise NotImplementedError

    def check_run(self, run) -> None:
        """Raise ParameterError if registry entry ``run`` cannot drive this actuator."""
        if run.name not in {r.name for r in self.runs()}:
            raise ParameterError(
                f"run = {run.name!r} cannot drive {self.label}; choose one of "
                f"{', '.join(r.name for r in self.runs())}")

    def check_params(self, params: Params) -> None:
        """Raise ParameterError if the actuator cannot run at ``params`` (before any
        loop is built; none by default)."""

    def whole_run(self, law, run, params: Params, n_steps: int, base: int, gains=()):
        """The CasADi function of ``n_steps`` steps of ``law`` (the current law of
        registry entry ``run``), unrolled in blocks of ``base``. An actuator with
        :attr:`loop_from_law` is also given the law's form (its gains as symbols) with
        ``gains``, those symbols: the run then takes their values as its last input."""
        raise NotImplementedError

    def recipe(self, run, params: Params) -> dict:
        """What :meth:`whole_run` reads beyond the derivation, step, chunk and unrolling
        (part of the compiled loop's cache key)."""
        raise NotImplementedError

    def initial_state(self, params: Params, run) -> np.ndarray:
        """The closed loop's state at t = 0."""
        raise NotImplementedError

    def run_inputs(self, params: Params) -> tuple:
        """Run-time input vectors after ``p`` and ``pc`` (none by default)."""
        return ()

    def check_contact(self, t, Y: np.ndarray, params: Params, run: str | None = None,
                      case: str | None = None) -> None:
        """Raise ContactError at the first sample where the armature meets a magnet."""
        row = self.output_names.index
        check_gaps(t, Y[row("z_s")], Y[row("z_c")], params.magnet, run=run, case=case)

    def measures(self, Y: np.ndarray, params: Params, run) -> dict:
        """The actuator's own measures (:attr:`measure_names`) of one run's outputs."""
        return {}

    def energy(self, Y: np.ndarray, params: Params, run) -> dict:
        """The energy balance of one run's outputs, J: what the supply put in
        (``supplied_J``), what the windings turned into heat (``dissipated_J``), the change
        of the field energy stored in the magnets (``stored_change_J``) and the work of
        the magnet forces on seat and body (``mechanical_J``), from the first sample to the
        last; ``residual_J`` = supplied − dissipated − stored change − mechanical, and
        ``relative`` that over the largest term. Each term comes from its own record, so
        the residual measures how well the run's numbers fit the one magnetic model."""
        raise NotImplementedError

    def summary(self, params: Params) -> dict:
        """What ``results.json`` says of the actuator itself (its ``plant_info``)."""
        return {"label": self.label}

    def hardware(self, params: Params):
        """What the actuator is built of at ``params``
        (:class:`~emseat_sym.system.actuators.designs.Hardware`: footprint, winding,
        copper and armature), which :func:`~emseat_sym.system.workshop.workshop_checks`
        reads; None for an actuator without hardware (the ideal current sources)."""
        return None

    def loaded(self, params: Params) -> Params:
        """The parameters the actuator's loop runs with: the study's ``params`` with the
        moving armature's mass added to the seat mass m_s (and what else the hardware
        makes real); ``params`` itself for an actuator without hardware."""
        hw = self.hardware(params)
        if hw is None or hw.armature_mass_kg == 0.0:
            return params
        return params.with_overrides({"m_s": params.vehicle.m_s + hw.armature_mass_kg})

    def build_info(self, run) -> dict:
        """What ``meta.builds`` adds for ``run`` on this actuator."""
        return {}


def energy_terms(supplied: float, dissipated: float, stored: float, mechanical: float) -> dict:
    """The record of :meth:`Actuator.energy` from its four terms, J.

    Examples
    --------
    >>> e = energy_terms(10.0, 4.0, 1.0, 4.5)
    >>> e["residual_J"], e["relative"]
    (0.5, 0.05)
    """
    residual = supplied - dissipated - stored - mechanical
    scale = max(abs(supplied), abs(dissipated), abs(stored), abs(mechanical), 1e-300)
    return {"supplied_J": supplied, "dissipated_J": dissipated, "stored_change_J": stored,
            "mechanical_J": mechanical, "residual_J": residual,
            "relative": abs(residual) / scale}
