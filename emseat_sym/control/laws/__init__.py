"""The law families of the seat's registry runs: one module each, one entry each.

A :class:`~emseat_sym.control.laws.base.LawFamily` designs what it needs from the
parameters, turns a design into the sampled current law of a run
(:class:`~emseat_sym.symbolic.laws.ControllerLaw`), has python-control check designs that
:func:`emseat_sym.verify.verify` does not cover, and says what it measures, what it
drives and whether the embeddable C carries it. :attr:`emseat_sym.runs.Run.law` names a
family of :data:`LAWS`; the derivation asks the family, never a chain of cases.

Examples
--------
>>> list(LAWS)[:5]
['passive', 'sfc', 'ismc', 'sfc_integral', 'ismc_boundary']
>>> list(LAWS)[5:]
['ismc_antiwindup', 'sfc_lowpass', 'skyhook_soft', 'h2_lqg']
>>> [f.name for f in LAWS.values() if f.embeddable]
['passive', 'sfc', 'ismc']
>>> LAWS["sfc_lowpass"].measures
('z_s', 'dz_s', 'z_c', 'dz_c')
"""

from __future__ import annotations

from types import MappingProxyType
from typing import Mapping

from emseat_sym.control.laws.base import LawFamily
from emseat_sym.control.laws.h2 import H2
from emseat_sym.control.laws.ismc import ISMC
from emseat_sym.control.laws.ismc_antiwindup import ISMC_ANTIWINDUP
from emseat_sym.control.laws.ismc_boundary import ISMC_BOUNDARY
from emseat_sym.control.laws.passive import PASSIVE
from emseat_sym.control.laws.sfc import SFC
from emseat_sym.control.laws.sfc_integral import SFC_INTEGRAL
from emseat_sym.control.laws.sfc_lowpass import SFC_LOWPASS
from emseat_sym.control.laws.skyhook import SKYHOOK
from emseat_sym.errors import registry_entry

__all__ = ["LawFamily", "LAWS", "get_law"]

LAWS: Mapping[str, LawFamily] = MappingProxyType({f.name: f for f in (
    PASSIVE, SFC, ISMC, SFC_INTEGRAL, ISMC_BOUNDARY, ISMC_ANTIWINDUP, SFC_LOWPASS, SKYHOOK, H2)})
"""Every law family by :attr:`~emseat_sym.runs.Run.law` name."""


def get_law(name: str) -> LawFamily:
    """The law family ``name``, or a ParameterError naming the allowed ones."""
    return registry_entry(LAWS, name, "law")
