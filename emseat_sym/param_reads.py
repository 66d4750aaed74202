"""A read-only view of :class:`~emseat_sym.params.Params` that notes what is read.

:func:`record_reads` runs a function on the view and returns, with its result, the
``group.field`` names of every parameter the function read. Reading a field of a group
(``p.control.zeta``) notes that field; anything else — a property or method of the
parameter set (``p.speed``, ``p.value(...)``, ``p.to_dict()``) or of a group — may read
any value, so it notes every field it could reach. The set is therefore never smaller
than what was read, which is what a content key built from it needs.

Examples
--------
>>> from emseat_sym.params import Params
>>> value, reads = record_reads(lambda p: p.control.zeta * p.vehicle.m_s, Params())
>>> value, sorted(reads)
(60.0, ['control.zeta', 'vehicle.m_s'])
>>> value, reads = record_reads(lambda p: p.speed, Params())
>>> 'road.speed_kmh' in reads and 'control.zeta' in reads
True
"""

from __future__ import annotations

import dataclasses
from typing import Any, Callable

__all__ = ["parameter_names", "record_reads", "read_values", "underlying"]


def parameter_names(params) -> frozenset[str]:
    """Every ``group.field`` name of ``params``."""
    return frozenset(f"{g.name}.{f.name}" for g in dataclasses.fields(params)
                     for f in dataclasses.fields(getattr(params, g.name)))


class _GroupView:
    """One group of the parameters; reading a field notes it."""

    __slots__ = ("_group", "_name", "_fields", "_reads")

    def __init__(self, group, name: str, reads: set):
        object.__setattr__(self, "_group", group)
        object.__setattr__(self, "_name", name)
        object.__setattr__(self, "_fields", {f.name for f in dataclasses.fields(group)})
        object.__setattr__(self, "_reads", reads)

    def __getattr__(self, name: str) -> Any:
        value = getattr(self._group, name)
        if name in self._fields:
            self._reads.add(f"{self._name}.{name}")
        else:       # a method or property of the group: any of its fields
            self._reads.update(f"{self._name}.{f}" for f in self._fields)
        return value

    def __setattr__(self, name, value):
        raise AttributeError(f"the parameters are read-only ({self._name}.{name})")


class _ParamsView:
    """The parameter set; its groups are :class:`_GroupView`, anything else reads all."""

    __slots__ = ("_params", "_groups", "_reads")

    def __init__(self, params, reads: set):
        object.__setattr__(self, "_params", params)
        object.__setattr__(self, "_groups", {g.name for g in dataclasses.fields(params)})
        object.__setattr__(self, "_reads", reads)

    def __getattr__(self, name: str) -> Any:
        value = getattr(self._params, name)
        if name in self._groups:
            return _GroupView(value, name, self._reads)
        self._reads.update(parameter_names(self._params))
        return value

    def __setattr__(self, name, value):
        raise AttributeError(f"the parameters are read-only ({name})")


def record_reads(fn: Callable, params) -> tuple[Any, frozenset[str]]:
    """``fn(view)`` on a recording view of ``params``, and the names it read.

    The result is returned as ``fn`` made it: if it keeps the view (a ``params`` field),
    the caller replaces it with ``params``.
    """
    reads: set = set()
    result = fn(_ParamsView(params, reads))
    return result, frozenset(reads)


def read_values(params, names) -> dict:
    """``{name: value}`` of the ``group.field`` names, read through ``params`` (so that a
    recording view notes each of them), in sorted order."""
    out = {}
    for name in sorted(names):
        group, field = name.split(".", 1)
        out[name] = getattr(getattr(params, group), field)
    return out


def underlying(params):
    """The parameter set behind a recording view; ``params`` itself if it is none."""
    return params._params if isinstance(params, _ParamsView) else params
