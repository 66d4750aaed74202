"""State feedback through the linearizing current law (Eq. 26, 27, 34); its designs (the
derived and the printed gains) are checked by :func:`emseat_sym.verify.verify`."""

from emseat_sym.control.laws.base import LawFamily
from emseat_sym.runs import LAW_SFC

__all__ = ["SFC"]

SFC = LawFamily(LAW_SFC, "state feedback through the linearizing current law (Eq. 26, 27)",
                embeddable=True)
