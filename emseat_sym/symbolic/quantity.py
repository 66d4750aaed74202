"""A named signal or parameter of a plant, a law or an actuator, without SymPy.

Declarations are read on paths that never build a loop (an actuator's output names and
units on a warm study), so they live apart from :mod:`emseat_sym.symbolic.plant`, which
re-exports :class:`Quantity`.

Examples
--------
>>> Quantity("m", "kg", value=2.0, positive=True).unit
'kg'
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Quantity"]


@dataclass(frozen=True)
class Quantity:
    """A named signal or parameter.

    Attributes
    ----------
    name : str
        A Python identifier, unique within its plant or law.
    unit : str
        SI unit (``"1"`` for a pure number).
    description : str
    value : float or None
        A parameter's nominal value (None for a signal).
    source : str
        Where a parameter's value comes from (a paper's table, a datasheet).
    positive : bool
        Whether the symbol is known to be positive (masses, stiffnesses), which lets
        SymPy simplify; signals are real.
    """

    name: str
    unit: str
    description: str = ""
    value: float | None = None
    source: str = ""
    positive: bool = False
