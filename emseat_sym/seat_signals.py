"""The seat plant's signals by name: the one place that says what the 3-DOF seat–body–tire
quarter car (Eq. 6) holds, in which order, and in which units.

Everything downstream looks a signal up here by name — the symbolic model's state vector
(:data:`emseat_sym.symbolic.symbols.PLANT_STATE`), the seat as a
:class:`~emseat_sym.symbolic.plant.Plant` (:mod:`emseat_sym.symbolic.seat`), the
closed loops' vector layouts (:mod:`emseat_sym.backends.loop_io`) and their outputs —
so the state order is written once. The module imports nothing heavy: a process that
only runs compiled loops reads it without SymPy.

Each signal carries the name of the symbol the derivation's laws read it by: the paper
writes the seat's displacement and velocity as x1 and x2 (Eq. 12).

Examples
--------
>>> STATES
('z_s', 'dz_s', 'z_c', 'dz_c', 'z_t', 'dz_t')
>>> signal("dz_c").unit, signal("z_s").law_symbol
('m/s', 'x1')
>>> position(("z_s", "dz_s", "xi"), "xi")
2
"""

from __future__ import annotations

from typing import NamedTuple

from emseat_sym.errors import ParameterError

__all__ = ["Signal", "SEAT_STATES", "STATES", "MEASURED", "EXOGENOUS", "LAW_STATE",
           "ACCELERATION", "CURRENTS", "ACTUATOR_FORCE", "END_STOPS", "signal", "position"]


class Signal(NamedTuple):
    """One named signal: SI unit, description and the symbol the laws read it by."""

    name: str
    unit: str
    description: str
    law_symbol: str


SEAT_STATES = (
    Signal("z_s", "m", "seat displacement", "x1"),
    Signal("dz_s", "m/s", "seat velocity", "x2"),
    Signal("z_c", "m", "body displacement", "z_c"),
    Signal("dz_c", "m/s", "body velocity", "dz_c"),
    Signal("z_t", "m", "tire displacement", "z_t"),
    Signal("dz_t", "m/s", "tire velocity", "dz_t"),
)
"""The plant's states in the order of Eq. 6, each from the static equilibrium."""

STATES = tuple(s.name for s in SEAT_STATES)
"""Names of :data:`SEAT_STATES`."""

MEASURED = ("z_s", "dz_s", "z_c", "dz_c")
"""The states a current law samples: the seat's and the body's motion (the embeddable
controller's measurement struct); the tire's are not measured."""

EXOGENOUS = (
    Signal("z_r", "m", "road height", "z_r"),
    Signal("d", "N", "pulse force on the seat, positive downward", "d"),
)
"""Inputs from outside, one value per step."""

LAW_STATE = Signal("xi", "m s", "error integral of the tracking law (Eq. 36)", "xi")
"""The controller's own state, sampled with the plant."""

ACCELERATION = Signal("acc", "m/s^2", "seat acceleration", "acc")
"""What comfort is measured on."""

CURRENTS = (Signal("i_upper", "A", "current of the magnet that pulls the seat up", "i_u"),
            Signal("i_lower", "A", "current of the magnet that pulls the seat down", "i_l"))
"""The two magnet currents. An actuator with one winding whose current takes either sign
(a voice coil, a magnet pair wound in series) reports it split by the direction of its
force: ``i_lower`` = max(i, 0), ``i_upper`` = max(−i, 0)."""

ACTUATOR_FORCE = Signal("F_act", "N", "actuator force on the seat, positive downward "
                        "(its reaction on the body)", "F")
"""The force of an actuator that is not K i²/δ² of the two magnet currents (Eq. 5), where
it reports it: what the floor acceleration is computed from."""

END_STOPS = (Signal("E_stop", "J", "energy the end stops dissipated so far", "E_stop"),
             Signal("F_stop", "N", "end stops' force on the seat, positive downward (its "
                    "reaction on the body)", "F_stop"),
             Signal("W_stop", "J", "elastic energy of the end stops", "W_stop"))
"""An actuator's end stops (:mod:`emseat_sym.symbolic.end_stops`), where it has them:
the state that integrates the energy they dissipate, their force and their stored
energy."""

_ALL = {s.name: s for s in (*SEAT_STATES, *EXOGENOUS, LAW_STATE, ACCELERATION, *CURRENTS)}


def signal(name: str) -> Signal:
    """The signal called ``name``."""
    try:
        return _ALL[name]
    except KeyError:
        raise ParameterError(f"signal = {name!r} is not allowed; choose one of "
                             f"{', '.join(_ALL)}") from None


def position(names, name: str) -> int:
    """Where ``name`` sits in the layout ``names`` (a tuple of signal names)."""
    try:
        return tuple(names).index(name)
    except ValueError:
        raise ParameterError(f"signal {name!r} is not in the layout; it holds "
                             f"{', '.join(names)}") from None
