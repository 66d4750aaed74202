"""The passive seat: no current (Eq. 1)."""

from emseat_sym.control.laws.base import LawFamily
from emseat_sym.runs import LAW_PASSIVE

__all__ = ["PASSIVE"]


class _Passive(LawFamily):
    def current_law(self, run, designs, ratio, lin):
        from emseat_sym.symbolic.laws import passive_law
        return passive_law(run.name)


PASSIVE = _Passive(LAW_PASSIVE, "no current (Eq. 1)", measures=(), embeddable=True)
