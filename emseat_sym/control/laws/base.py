"""The law-family interface (:class:`LawFamily`)."""

from __future__ import annotations

from dataclasses import dataclass

from emseat_sym.seat_signals import MEASURED
from emseat_sym.seat_signals import CURRENTS as _CURRENT_SIGNALS

__all__ = ["SEAT_MEASURES", "CURRENTS", "LawFamily"]

SEAT_MEASURES = MEASURED
"""What the paper's laws measure: seat and body displacement and velocity (m, m/s)."""

CURRENTS = tuple(c.name for c in _CURRENT_SIGNALS)
"""What a current law drives: the two magnets' currents (A)."""


@dataclass(frozen=True)
class LawFamily:
    """One family of seat laws.

    Attributes
    ----------
    name : str
        The :attr:`~emseat_sym.runs.Run.law` key.
    description : str
    measures : tuple of str
        The plant signals the law reads.
    drives : tuple of str
        The actuator inputs it commands (on the ideal current sources; the coil
        actuator's drives turn them into voltages).
    embeddable : bool
        Whether the embeddable controller C carries it.
    """

    name: str
    description: str
    measures: tuple = SEAT_MEASURES
    drives: tuple = CURRENTS
    embeddable: bool = False

    def designs(self, params) -> dict:
        """The designs this family brings, by :attr:`~emseat_sym.runs.Run.design` key
        (those :func:`emseat_sym.derivation.derive` makes for every family are not
        repeated here)."""
        return {}

    def current_law(self, run, designs, ratio, lin):
        """The sampled current law of registry entry ``run`` from ``designs``."""
        from emseat_sym.symbolic.laws import controller_law
        return controller_law(run.name, designs[run.design].law, ratio, lin,
                              integral=run.integral)

    def check(self, run, params, designs, laws, lin, specs):
        """python-control's verdict on ``run``'s design where
        :func:`emseat_sym.verify.verify` does not give one (None otherwise)."""
        return None
