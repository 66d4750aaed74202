"""Parameter metadata: field constructors with unit, description, source and range, and the
checks a value must pass.

Examples
--------
>>> import dataclasses
>>> @dataclasses.dataclass(frozen=True)
... class Demo:
...     m: float = positive(80.0, "kg", "a mass", "Table 1")
>>> md = dataclasses.fields(Demo)[0].metadata
>>> md["unit"], md["ref"], interval_text(md)
('kg', 'Table 1', '(0, inf)')
>>> check_field("m", -1.0, md)
Traceback (most recent call last):
...
emseat_sym.errors.ParameterError: m = -1.0 kg is out of range; allowed (0, inf)
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field
from typing import Any, Mapping

from emseat_sym.errors import ParameterError

__all__ = ["number", "positive", "choice", "interval_text", "check_field",
           "require_positive", "FieldInfo"]


def number(default, unit: str, doc: str, lo=None, hi=None, lo_open=False, hi_open=False,
         kind=float, ref: str = "", vector: bool = False):
    """A numeric field with unit, description, source and allowed interval in its metadata.

    ``ref`` names where the value comes from in the paper; ``vector`` marks the plant
    and controller parameters that the compiled closed loop takes as its vectors ``p``
    and ``pc`` (:data:`VECTOR_NAMES`, in declaration order).
    """
    return field(default=default, metadata=dict(
        unit=unit, doc=doc, lo=lo, hi=hi, lo_open=lo_open, hi_open=hi_open, kind=kind,
        ref=ref, vector=vector))


def positive(default, unit, doc, ref: str = "", vector: bool = False):
    return number(default, unit, doc, lo=0.0, lo_open=True, ref=ref, vector=vector)


def choice(default, doc, choices, ref: str = ""):
    return field(default=default, metadata=dict(unit="", doc=doc, choices=choices, kind=str,
                                                ref=ref, vector=False))


def interval_text(md) -> str:
    lo, hi = md["lo"], md["hi"]
    left = "(" if md["lo_open"] else "["
    right = ")" if md["hi_open"] else "]"
    lo_s = "-inf" if lo is None else f"{lo:g}"
    hi_s = "inf" if hi is None else f"{hi:g}"
    if lo is None:
        left = "("
    if hi is None:
        right = ")"
    return f"{left}{lo_s}, {hi_s}{right}"


def check_field(name: str, value: Any, md: Mapping[str, Any]) -> Any:
    """Return ``value`` converted to the field's kind, or raise ParameterError."""
    kind = md["kind"]
    if kind is str:
        if not isinstance(value, str) or value not in md["choices"]:
            raise ParameterError(
                f"{name} = {value!r} is not allowed; choose one of {', '.join(md['choices'])}")
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(f"{name} = {value!r} is not a number")
    unit = f" {md['unit']}" if md["unit"] not in ("", "1") else ""
    allowed = interval_text(md)
    if not math.isfinite(value):
        raise ParameterError(f"{name} = {value!r}{unit} is not finite; allowed {allowed}")
    if kind is int:
        if not isinstance(value, int) and not float(value).is_integer():
            raise ParameterError(f"{name} = {value!r} must be a whole number")
        value = int(value)
    else:
        value = float(value)
    lo, hi = md["lo"], md["hi"]
    if lo is not None and (value < lo or (md["lo_open"] and value == lo)):
        raise ParameterError(f"{name} = {value!r}{unit} is out of range; allowed {allowed}")
    if hi is not None and (value > hi or (md["hi_open"] and value == hi)):
        raise ParameterError(f"{name} = {value!r}{unit} is out of range; allowed {allowed}")
    return value


def require_positive(name: str, value, unit: str = "") -> float:
    """``value`` as a float if it is a finite number > 0, else ParameterError naming it.

    ``unit`` is appended to the allowed range in the message (e.g. ``" Hz"``).
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ParameterError(f"{name} = {value!r} is not a number; allowed (0, inf){unit}")
    value = float(value)
    if not (math.isfinite(value) and value > 0.0):
        raise ParameterError(f"{name} = {value!r} is out of range; allowed (0, inf){unit}")
    return value


@dataclass(frozen=True)
class FieldInfo:
    """What the metadata says of one parameter.

    Attributes
    ----------
    name, group : str
    default : float, int or str
    unit : str
        SI unit; ``1`` or empty for a pure number.
    doc : str
        Short description.
    ref : str
        Where the value comes from in the paper (empty if it does not).
    allowed : str
        The allowed interval (``(0, inf)``) or the choices.
    vector : bool
        Whether the value is part of the closed loop's parameter vectors.
    """

    name: str
    group: str
    default: Any
    unit: str
    doc: str
    ref: str
    allowed: str
    vector: bool
