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
           "require_positive", "shown", "FieldInfo"]

SHOWN_CHARS = 40
"""Longest text of a value that a message quotes; a longer one is cut (``…``)."""


def shown(value: Any) -> str:
    """A value as a message quotes it: its ``repr``, a huge whole number in powers of
    ten, anything longer than :data:`SHOWN_CHARS` characters cut short.

    A typo such as 300 zeros, or a file's nested arrays, then gives one readable line.

    Examples
    --------
    >>> shown(80.0), shown("C"), shown(10 ** 300), shown(-10 ** 400)
    ('80.0', "'C'", '1e+300', '-1e+400')
    >>> shown([[[[1]]]] * 20)
    '[[[[1]]], [[[1]]], [[[1]]], [[[1]]], [[…'
    """
    if isinstance(value, numbers.Integral) and not isinstance(value, bool) \
            and abs(int(value)) >= 10 ** 16:
        digits = str(abs(int(value)))
        mantissa = f"{digits[0]}.{digits[1:6]}".rstrip("0").rstrip(".")
        return f"{'-' if value < 0 else ''}{mantissa}e+{len(digits) - 1}"
    text = repr(value)
    return text if len(text) <= SHOWN_CHARS else text[:SHOWN_CHARS - 1] + "…"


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
    """Return ``value`` converted to the field's kind, or raise ParameterError.

    Any real number is accepted (NumPy's too); a whole number too large for a float is
    refused as not finite, not with an ``OverflowError``.
    """
    kind = md["kind"]
    if kind is str:
        if not isinstance(value, str) or value not in md["choices"]:
            raise ParameterError(f"{name} = {shown(value)} is not allowed; choose one of "
                                 f"{', '.join(md['choices'])}")
        return value
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ParameterError(f"{name} = {shown(value)} is not a number")
    unit = f" {md['unit']}" if md["unit"] not in ("", "1") else ""
    allowed = interval_text(md)
    if isinstance(value, numbers.Integral):
        value = int(value)
        if kind is int and md["hi"] is None and abs(value) >= 2 ** 63:
            # beyond the int64 that results files store
            raise ParameterError(f"{name} = {shown(value)}{unit} is out of range; "
                                 f"allowed {allowed}, below 2^63")
    try:
        finite = math.isfinite(value)
    except OverflowError:                            # a whole number beyond any float
        finite = False
    if not finite:
        raise ParameterError(f"{name} = {shown(value)}{unit} is not finite; allowed {allowed}")
    if kind is int:
        if not float(value).is_integer():
            raise ParameterError(f"{name} = {shown(value)} must be a whole number")
        value = int(value)
    else:
        value = float(value)
    lo, hi = md["lo"], md["hi"]
    if (lo is not None and (value < lo or (md["lo_open"] and value == lo))) or \
            (hi is not None and (value > hi or (md["hi_open"] and value == hi))):
        raise ParameterError(f"{name} = {shown(value)}{unit} is out of range; "
                             f"allowed {allowed}")
    return value


def require_positive(name: str, value, unit: str = "", hi: float | None = None) -> float:
    """``value`` as a float if it is a finite number > 0 (and <= ``hi``), else
    ParameterError naming it.

    ``unit`` is appended to the allowed range in the message (e.g. ``" Hz"``).

    Examples
    --------
    >>> require_positive("--dask-timeout", float("nan"), " s", hi=86400.0)
    Traceback (most recent call last):
    ...
    emseat_sym.errors.ParameterError: --dask-timeout = nan is out of range; allowed (0, 86400] s
    """
    allowed = f"(0, {'inf)' if hi is None else f'{hi:g}]'}{unit}"
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ParameterError(f"{name} = {shown(value)} is not a number; allowed {allowed}")
    try:
        number = float(value)
    except OverflowError:                    # a whole number beyond any float
        raise ParameterError(f"{name} = {shown(value)} is out of range; "
                             f"allowed {allowed}") from None
    if not (math.isfinite(number) and number > 0.0 and (hi is None or number <= hi)):
        raise ParameterError(f"{name} = {shown(number)} is out of range; allowed {allowed}")
    return number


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
