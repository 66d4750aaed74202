"""The hardware of the voice coil and of the hybrid pair: parameters with units, defaults
and sources, checked like :mod:`emseat_sym.params`' (:mod:`emseat_sym.paramspec`).

The supply (V_bat) and the current limit (i_max) are the study's (``magnet`` group of
:class:`~emseat_sym.params.Params`, 48 V and 5 A by default); what is here is the
hardware itself, given to the actuator when it is made
(``VoiceCoil(VoiceCoilDesign(B_gap=1.0))``). The defaults are a plausible build, not a
sizing: they are chosen so that the actuators give 240–380 N at 5 A and leave the seat
the travel of the registry's runs (the disturbed runs of the ideal study move the seat
by up to 86 mm against the body, the softening + skyhook law's).

Examples
--------
>>> d = VoiceCoilDesign()
>>> round(d.k_f, 2), round(d.R, 3), round(d.copper_mass, 2)
(75.4, 1.081, 1.27)
>>> h = HybridDesign()
>>> round(h.mmf, 1), round(h.R, 2)
(18000.0, 7.91)
>>> VoiceCoilDesign(L_vc=-1.0)
Traceback (most recent call last):
...
emseat_sym.errors.ParameterError: L_vc = -1.0 H is out of range; allowed (0, inf)
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from emseat_sym.params import DENSITY_CU, MU_0, RHO_CU
from emseat_sym.paramspec import check_field, number, positive

__all__ = ["VoiceCoilDesign", "HybridDesign", "NDFEB"]

NDFEB = ("sintered NdFeB, a low grade taken linear: B_r = mu0 mu_r H_c = 1.19 T "
         "(grades N35-N42 give B_r = 1.17-1.32 T, mu_r = 1.03-1.10)")
"""Where the magnet's values come from."""


class _Checked:
    """Every field checked on construction (frozen: set through object.__setattr__)."""

    def __post_init__(self):
        for f in dataclasses.fields(self):
            object.__setattr__(self, f.name, check_field(f.name, getattr(self, f.name),
                                                         f.metadata))

    def with_overrides(self, **values):
        """A copy with ``values`` replaced (each checked)."""
        return dataclasses.replace(self, **values)

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class VoiceCoilDesign(_Checked):
    """A moving coil in a magnet's radial gap: k_f = B l N, R from the wire."""

    B_gap: float = positive(0.8, "T", "flux density of the magnet's gap at the coil",
                            "assumed: NdFeB moving-coil actuators run 0.6-1.0 T in the gap")
    N_vc: float = positive(300.0, "1", "turns of the coil")
    d_vc: float = positive(0.1, "m", "mean diameter of one turn")
    wire_area_vc: float = positive(1.5e-6, "m^2", "copper cross-section of the wire")
    L_vc: float = positive(3e-3, "H", "coil inductance, taken independent of the position",
                           "assumed: a coil of this size in an iron pot, 1-5 mH")
    stroke_vc: float = positive(0.08, "m", "half stroke over which B l N holds (the coil "
                                "overhangs the gap by it)")
    clearance_vc: float = positive(1e-3, "m", "closest approach to the end of the stroke "
                                   "before a run stops as contact")

    @property
    def wire_length(self) -> float:
        """l N = π d N, m."""
        return math.pi * self.d_vc * self.N_vc

    @property
    def k_f(self) -> float:
        """Force constant B l N, N/A."""
        return self.B_gap * self.wire_length

    @property
    def R(self) -> float:
        """Winding resistance ρ_Cu l N / A_w at 20 °C, Ω."""
        return RHO_CU * self.wire_length / self.wire_area_vc

    @property
    def copper_mass(self) -> float:
        """ρ_m l N A_w, kg."""
        return DENSITY_CU * self.wire_length * self.wire_area_vc


@dataclass(frozen=True)
class HybridDesign(_Checked):
    """The magnet pair with a permanent magnet in each circuit and the two coils in
    series (:mod:`emseat_sym.symbolic.hybrid`)."""

    S_h: float = positive(0.07, "m^2", "pole area of each face (0.265 m x 0.265 m, "
                          "within a seat's footprint)")
    g_0: float = positive(0.13, "m", "air gap of each magnet at rest (the seat's travel: "
                          "the magnets' pull outgrows the spring and 5 A beyond 96 mm)")
    l_m: float = positive(0.02, "m", "length of each permanent magnet along its flux")
    H_c: float = positive(900e3, "A/m", "coercivity of the magnet's linear recoil line",
                          NDFEB)
    mu_r: float = number(1.05, "1", "recoil permeability of the magnet", lo=1.0,
                         ref=NDFEB)
    N_h: float = positive(600.0, "1", "turns of each coil")
    wire_area_h: float = positive(3e-6, "m^2", "copper cross-section of the wire")
    turn_length_h: float = positive(1.15, "m", "mean length of one turn around a "
                                    "0.265 m x 0.265 m pole")
    clearance_h: float = positive(1e-3, "m", "smallest gap before a run stops as contact")
    stiffness_margin: float = number(0.9, "1", "largest negative stiffness of the magnets "
                                     "as a share of k_s (the seat stable with the power "
                                     "off)", lo=0.0, hi=1.0, lo_open=True, hi_open=True)

    @property
    def mmf(self) -> float:
        """The magnet's MMF H_c l_m, A."""
        return self.H_c * self.l_m

    @property
    def R(self) -> float:
        """Resistance of the two coils in series, 2 ρ_Cu N l_t / A_w at 20 °C, Ω."""
        return 2 * RHO_CU * self.N_h * self.turn_length_h / self.wire_area_h

    @property
    def copper_mass(self) -> float:
        """Copper of both coils, kg."""
        return 2 * DENSITY_CU * self.N_h * self.turn_length_h * self.wire_area_h

    @property
    def mu_0(self) -> float:
        return MU_0
