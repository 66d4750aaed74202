"""Integral sliding mode through the linearizing current law (Eq. 36–47, 27); its design
is checked by :func:`emseat_sym.verify.verify`."""

from emseat_sym.control.laws.base import LawFamily
from emseat_sym.runs import LAW_ISMC

__all__ = ["ISMC"]

ISMC = LawFamily(LAW_ISMC, "integral sliding mode through the linearizing current law "
                 "(Eq. 47, 27)", embeddable=True)
