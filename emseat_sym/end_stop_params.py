"""The elastomer end stops' parameters: one stop before each magnet face.

The ``stops`` group of :class:`~emseat_sym.params.Params`. Each stop is a pad of
elastomer on the face an actuator's armature would meet at its smallest gap (the
contact check's δ_min, ``delta_min`` for the coils, ``clearance_vc`` and ``clearance_h``
for the voice coil and the hybrid pair). The armature meets the pad at the gap
δ_min + ``stop_clearance`` and compresses it by q = δ_min + ``stop_clearance`` − δ; the pad
is fully compressed at q = ``stop_thickness``, which with the default thickness equal to
the clearance is the gap δ_min: magnet contact means the stop fully compressed, and a
run stops as contact only there. A thinner pad on a rigid spacer (thickness below the
clearance) bottoms out at the gap δ_min + clearance − thickness, which is then the
contact.

The pad's force is a Hunt–Crossley contact, linear in the compression (n = 1):
f = max(q, 0) · max(k_stop + c_stop q̇, 0), never pulling, its damping acting only while
compressed (:mod:`emseat_sym.symbolic.end_stops`).

``end_stops`` switches them: ``auto`` (the default) puts them on the hardware
actuators (``coil``, ``voice_coil``, ``hybrid``) and leaves the paper's ideal current
sources without them (the paper's model and its contact check); ``on`` and ``off`` force
either on the hardware actuators (the ideal sources carry none).

Examples
--------
>>> s = EndStops()
>>> s.k_stop, s.stop_clearance == s.stop_thickness
(200000.0, True)
>>> EndStops(stop_thickness=0.02)
Traceback (most recent call last):
...
emseat_sym.errors.ParameterError: stop_thickness = 0.02 m is thicker than stop_clearance = 0.01 m; allowed (0, stop_clearance]: the pad sits in front of the magnet face
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from emseat_sym.errors import ParameterError
from emseat_sym.paramspec import check_field, choice, number, positive

__all__ = ["EndStops", "STOP_SWITCHES"]

STOP_SWITCHES = ("auto", "on", "off")

_ELASTOMER = ("assumed: polyurethane bump stops of seat and cab suspensions, "
              "1e5-1e6 N/m over their first 10-20 mm")
_HUNT_CROSSLEY = ("Hunt & Crossley (1975): c = 3 k (1 - e) / (2 v) for a coefficient of "
                  "restitution e at the impact speed v; 3e5 gives e = 0.5 at 0.5 m/s")


@dataclass(frozen=True)
class EndStops:
    """One elastomer stop before each magnet face (see the module notes)."""

    end_stops: str = choice("auto", "'auto': on the coil, voice_coil and hybrid "
                            "actuators, off on the ideal current sources; 'on'; 'off'",
                            STOP_SWITCHES)
    k_stop: float = positive(2e5, "N/m", "stiffness of each end stop", _ELASTOMER)
    c_stop: float = number(3e5, "N s/m^2", "Hunt-Crossley damping of each end stop: "
                           "the damping force c q dq/dt grows with the compression q",
                           lo=0.0, ref=_HUNT_CROSSLEY)
    stop_clearance: float = positive(0.01, "m", "gap ahead of each magnet face (the "
                                     "smallest gap) at which the armature meets its stop",
                                     _ELASTOMER)
    stop_thickness: float = positive(0.01, "m", "free thickness of each stop's pad: fully "
                                     "compressed at the gap delta_min + clearance - "
                                     "thickness, the run's contact", _ELASTOMER)

    def __post_init__(self):
        for f in dataclasses.fields(self):
            object.__setattr__(self, f.name, check_field(f.name, getattr(self, f.name),
                                                         f.metadata))
        if not self.stop_thickness <= self.stop_clearance:
            raise ParameterError(
                f"stop_thickness = {self.stop_thickness!r} m is thicker than "
                f"stop_clearance = {self.stop_clearance!r} m; allowed (0, stop_clearance]:"
                f" the pad sits in front of the magnet face")
