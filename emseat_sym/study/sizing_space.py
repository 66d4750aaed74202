"""What each actuator type lets the sizing change: its design axes, ranges and laws.

One :class:`DesignSpace` per actuator type (:data:`SPACES`), each giving

* its **axes** — the geometry the search varies, each with its levels (and the fewer
  levels of a quick search);
* its **laws** — the registry runs tried on it (the comfort laws ``skyhook`` and
  ``h2_lqg`` and the paper's tracking law the actuator drives);
* :meth:`DesignSpace.candidate` — a point of the axes as the actuator (with its hardware)
  and the parameters it runs at, and the copper it uses.

The search (:mod:`emseat_sym.study.sizing_types`) reads nothing else about a type: a new
type is one more entry here.

The three spaces:

``coil``
    The reluctance pair with R–L coils: the gap at rest δ0, the magnet coefficient K and
    the copper per magnet m; the winding follows from K and m
    (:func:`~emseat_sym.study.sizing_design.winding_of`), the bias current is half of
    i_max. Copper: both magnets, 2 m.
``voice_coil``
    The moving coil (:class:`~emseat_sym.system.actuators.designs.VoiceCoilDesign`): its
    turns N and wire cross-section A_w at the default gap field and turn diameter. The
    inductance scales with N² from the default design's (same coil former and pot).
``hybrid``
    The permanent-magnet-biased pair (:class:`~emseat_sym.system.actuators.designs.HybridDesign`):
    turns N_h, wire cross-section and the gap at rest g_0. A point whose magnets take
    ``stiffness_margin`` × k_s or more is refused by the actuator (not stable with the
    power off) and reported as bound by that limit.

Examples
--------
>>> from emseat_sym.params import Params
>>> sp = SPACES["voice_coil"]
>>> [a.name for a in sp.axes]
['N_vc', 'wire_area_vc']
>>> act, p, copper = sp.candidate({"N_vc": 150.0, "wire_area_vc": 1.5e-6}, Params())
>>> round(act.design.L_vc, 5), round(copper, 3)
(0.00075, 0.633)
>>> len(SPACES["hybrid"].grid(quick=True))
2
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Callable, Mapping

import emseat_sym.runs as registry
from emseat_sym.errors import ParameterError
from emseat_sym.params import Params
from emseat_sym.study.sizing_design import candidate_params, winding_of
from emseat_sym.system.actuators import get_actuator
from emseat_sym.system.actuators.designs import HybridDesign, VoiceCoilDesign
from emseat_sym.system.actuators.hybrid import HybridPair
from emseat_sym.system.actuators.voice_coil import VoiceCoil

__all__ = ["Axis", "DesignSpace", "SPACES", "COMFORT_LAWS", "check_types", "check_laws"]

COMFORT_LAWS = registry.COMFORT_RUNS
"""The comfort laws every space tries (registry runs)."""


@dataclass(frozen=True)
class Axis:
    """One design value the search varies: its levels, and the quick search's."""

    name: str
    unit: str
    description: str
    levels: tuple
    quick: tuple


@dataclass(frozen=True)
class DesignSpace:
    """An actuator type's axes and laws, and how a point of its axes becomes hardware.

    ``make(values, base)`` returns ``(actuator, params, copper_kg)``: the actuator to run
    (a registry name or an instance with its own hardware), the parameters it runs at and
    its copper mass (kg, all windings).
    """

    actuator: str
    axes: tuple
    laws: tuple
    quick_laws: tuple
    make: Callable

    def grid(self, quick: bool = False) -> list[dict]:
        """Every point of the axes (the quick levels with ``quick``), as name → value."""
        levels = [a.quick if quick else a.levels for a in self.axes]
        return [dict(zip((a.name for a in self.axes), p)) for p in itertools.product(*levels)]

    def candidate(self, values: Mapping, base: Params):
        """``(actuator, params, copper_kg)`` of the point ``values`` (every axis named)."""
        missing = [a.name for a in self.axes if a.name not in values]
        if missing:
            raise ParameterError(f"{self.actuator} design lacks {', '.join(missing)}; "
                                 f"give every one of {', '.join(a.name for a in self.axes)}")
        return self.make({a.name: float(values[a.name]) for a in self.axes}, base)


def _coil(v: dict, base: Params):
    w = winding_of(v["K"], base, v["copper_kg"])
    i0 = 0.5 * base.magnet.i_max
    p = candidate_params(base, v["gap_m"], v["K"], i0, w["R_ohm"], base.control.ismc_pole_re,
                         base.magnet.V_bat)
    return get_actuator("coil"), p, 2.0 * v["copper_kg"]


_VC = VoiceCoilDesign()


def _voice_coil(v: dict, base: Params):
    d = _VC.with_overrides(N_vc=v["N_vc"], wire_area_vc=v["wire_area_vc"],
                           L_vc=_VC.L_vc * (v["N_vc"] / _VC.N_vc) ** 2)
    return VoiceCoil(d), base, d.copper_mass


_HY = HybridDesign()


def _hybrid(v: dict, base: Params):
    d = _HY.with_overrides(N_h=v["N_h"], wire_area_h=v["wire_area_h"], g_0=v["g_0"])
    return HybridPair(d), base, d.copper_mass


SPACES: Mapping[str, DesignSpace] = {s.actuator: s for s in (
    DesignSpace("coil", (
        Axis("gap_m", "m", "gap of each magnet at rest", (0.02, 0.035, 0.05), (0.035,)),
        Axis("K", "N m^2/A^2", "magnet coefficient mu0 N^2 S / 4", (5e-3, 1e-2, 2e-2),
             (1e-2,)),
        Axis("copper_kg", "kg", "copper per magnet", (2.5, 5.0, 10.0), (2.5, 5.0))),
        laws=(*COMFORT_LAWS, registry.COIL_TRACKING_RUN), quick_laws=COMFORT_LAWS[-1:],
        make=_coil),
    DesignSpace("voice_coil", (
        Axis("N_vc", "1", "turns of the coil", (150.0, 225.0, 300.0, 450.0), (150.0, 300.0)),
        Axis("wire_area_vc", "m^2", "copper cross-section of the wire",
             (0.75e-6, 1.5e-6, 3e-6), (1.5e-6,))),
        laws=(*COMFORT_LAWS, registry.TRACKING_RUN), quick_laws=COMFORT_LAWS[-1:],
        make=_voice_coil),
    DesignSpace("hybrid", (
        Axis("N_h", "1", "turns of each coil", (300.0, 600.0, 900.0), (300.0, 600.0)),
        Axis("wire_area_h", "m^2", "copper cross-section of the wire",
             (1.5e-6, 3e-6, 6e-6), (3e-6,)),
        Axis("g_0", "m", "gap of each magnet at rest", (0.11, 0.13, 0.15), (0.13,))),
        laws=(*COMFORT_LAWS, registry.TRACKING_RUN), quick_laws=COMFORT_LAWS[-1:],
        make=_hybrid),
)}
"""Every actuator type the sizing searches, by actuator name."""


def _names(name: str, text, allowed) -> tuple:
    items = [x.strip() for x in text.split(",")] if isinstance(text, str) else list(text)
    bad = [x for x in items if x not in allowed]
    if bad or not items:
        raise ParameterError(f"{name} {','.join(map(str, bad)) or repr(text)} is not "
                             f"allowed; choose from {', '.join(allowed)}, comma-separated")
    return tuple(dict.fromkeys(items))


def check_types(text) -> tuple:
    """Actuator type names (a sequence or ``"a,b"``), each a key of :data:`SPACES`."""
    return _names("--types", text, tuple(SPACES))


def check_laws(text, types) -> tuple:
    """Law run names (a sequence or ``"a,b"``) each at least one of ``types`` tries."""
    allowed = tuple(dict.fromkeys(r for t in types for r in SPACES[t].laws))
    return _names("--laws", text, allowed)
