"""The registry of actuators: one module per kind, one entry each.

Examples
--------
>>> list(ACTUATORS)
['ideal', 'coil', 'voice_coil', 'hybrid']
>>> get_actuator("pwm")
Traceback (most recent call last):
...
emseat_sym.errors.ParameterError: plant = 'pwm' is not allowed; choose one of ideal, coil, voice_coil, hybrid
"""

from __future__ import annotations

from types import MappingProxyType
from typing import Mapping

from emseat_sym.errors import ParameterError, registry_entry
from emseat_sym.system.actuator import Actuator
from emseat_sym.system.actuators.hybrid import HybridPair
from emseat_sym.system.actuators.ideal_current import IdealCurrent
from emseat_sym.system.actuators.reluctance_coil import ReluctanceCoil
from emseat_sym.system.actuators.voice_coil import VoiceCoil

__all__ = ["ACTUATORS", "DEFAULT_ACTUATOR", "get_actuator", "register_actuator"]

_REGISTRY: dict = {a.name: a for a in (IdealCurrent(), ReluctanceCoil(), VoiceCoil(),
                                        HybridPair())}

ACTUATORS: Mapping[str, Actuator] = MappingProxyType(_REGISTRY)
"""Every actuator by name, the paper's ideal current sources first (a read-only view;
:func:`register_actuator` adds one)."""


def register_actuator(actuator: Actuator) -> Actuator:
    """Make ``actuator`` known by its name (``--plant NAME``, ``results.json``'s
    ``plant``); a name already taken by another actuator is refused."""
    if not isinstance(actuator, Actuator) or not str(actuator.name).isidentifier():
        raise ParameterError(f"actuator {actuator!r} is not an Actuator with an "
                             "identifier for a name")
    known = _REGISTRY.get(actuator.name)
    if known is not None and known is not actuator:
        raise ParameterError(f"actuator name {actuator.name!r} is taken; choose another")
    _REGISTRY[actuator.name] = actuator
    return actuator

DEFAULT_ACTUATOR = "ideal"
"""The paper's actuator."""


def get_actuator(name) -> Actuator:
    """The actuator ``name``; an :class:`Actuator` given as it is is returned, made
    known by its name first if the name is free (:func:`register_actuator`)."""
    if isinstance(name, Actuator):
        return register_actuator(name) if name.name not in _REGISTRY else \
            _REGISTRY[name.name] if _REGISTRY[name.name] is name else name
    return registry_entry(ACTUATORS, name, "plant")
