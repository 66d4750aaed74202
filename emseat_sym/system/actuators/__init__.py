"""The registry of actuators: one module per kind, one entry each.

Examples
--------
>>> list(ACTUATORS)
['ideal', 'coil']
>>> get_actuator("pwm")
Traceback (most recent call last):
...
emseat_sym.errors.ParameterError: plant = 'pwm' is not allowed; choose one of ideal, coil
"""

from __future__ import annotations

from types import MappingProxyType
from typing import Mapping

from emseat_sym.errors import ParameterError
from emseat_sym.system.actuator import Actuator
from emseat_sym.system.actuators.ideal_current import IdealCurrent
from emseat_sym.system.actuators.reluctance_coil import ReluctanceCoil

__all__ = ["ACTUATORS", "DEFAULT_ACTUATOR", "get_actuator"]

ACTUATORS: Mapping[str, Actuator] = MappingProxyType(
    {a.name: a for a in (IdealCurrent(), ReluctanceCoil())})
"""Every actuator by name, the paper's ideal current sources first."""

DEFAULT_ACTUATOR = "ideal"
"""The paper's actuator."""


def get_actuator(name) -> Actuator:
    """The actuator ``name`` (an :class:`Actuator` is returned as it is)."""
    if isinstance(name, Actuator):
        return name
    try:
        return ACTUATORS[name]
    except (KeyError, TypeError):
        raise ParameterError(f"plant = {name!r} is not allowed; choose one of "
                             f"{', '.join(ACTUATORS)}") from None
