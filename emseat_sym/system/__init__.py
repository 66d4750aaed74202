"""The physical system behind small interfaces: the actuators that drive the seat.

An :class:`~emseat_sym.system.actuator.Actuator` is everything the study needs to know
about how forces reach the plant: the closed loop it builds for a law, its initial
state, its run-time inputs, its contact check, what it measures and which signals it
adds to the traces. The study, the sweep, the ensemble and the sizing take an actuator
by name (:data:`~emseat_sym.system.actuators.ACTUATORS`) and run every registry law
through it the same way; a new actuator is one new module in ``actuators/`` and one
registry entry.

Examples
--------
>>> from emseat_sym.system import get_actuator
>>> get_actuator("ideal").label
'ideal current sources'
>>> sorted(ACTUATORS)
['coil', 'hybrid', 'ideal', 'voice_coil']
"""

from emseat_sym.system.actuator import Actuator
from emseat_sym.system.actuators import ACTUATORS, get_actuator, register_actuator

__all__ = ["Actuator", "ACTUATORS", "get_actuator", "register_actuator"]
