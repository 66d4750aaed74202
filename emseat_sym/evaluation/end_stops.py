"""The end stops' events in a run: hits counted, contact timed, forces and energy measured.

A hit is an entry into contact: a sample at which either stop is compressed (the
relative travel x = z_s − z_c beyond a stop's free travel) after one at which neither
was, a run that starts in contact counting one. The measures are taken on the samples
t_k = k dt, so a contact shorter than a sample between two samples is not seen (the
force and energy integrals in the loop see it: ``stop_energy_absorbed_J`` is the loop's
own integral of the dissipated power).

Examples
--------
>>> import numpy as np
>>> x = np.array([0.0, 0.02, 0.06, 0.07, 0.03, -0.07, -0.08, 0.0, 0.061])
>>> e = stop_events(x, 0.05, 0.06, dt=0.01)
>>> e["stop_hits"], round(e["stop_contact_s"], 3), round(e["stop_compression_max_m"], 3)
(3, 0.05, 0.02)
"""

from __future__ import annotations

from types import MappingProxyType

import numpy as np

__all__ = ["STOP_MEASURES", "stop_events", "stop_measures"]

STOP_MEASURES = MappingProxyType({
    "stop_hits": ("entries into contact with an end stop", "1"),
    "stop_contact_s": ("time in contact with an end stop", "s"),
    "stop_compression_max_m": ("largest compression of an end stop", "m"),
    "stop_force_max_N": ("peak end-stop force", "N"),
    "stop_energy_absorbed_J": ("energy the end stops dissipated", "J"),
    "acc_peak": ("peak seat acceleration |a_s| (end stops included)", "m/s²"),
})
"""The measures of a run on an actuator with end stops: key → (description, SI unit)."""


def stop_events(x, x_up: float, x_down: float, dt: float) -> dict:
    """Hits, time in contact and largest compression of the stops from the relative
    travel ``x`` = z_s − z_c (m) at every sample, with the free travels ``x_up`` and
    ``x_down`` (m) and the sample period ``dt`` (s)."""
    x = np.asarray(x, dtype=float)
    q = np.maximum(x - x_up, -x - x_down)
    touching = q > 0
    entries = touching & ~np.concatenate([[False], touching[:-1]])
    return {"stop_hits": int(np.count_nonzero(entries)),
            "stop_contact_s": float(np.count_nonzero(touching) * dt),
            "stop_compression_max_m": float(max(np.max(q, initial=0.0), 0.0))}


def stop_measures(x, force, acc, absorbed: float, x_up: float, x_down: float,
                  dt: float) -> dict:
    """:data:`STOP_MEASURES` of one run: the events of :func:`stop_events`, the peak of
    the stops' ``force`` (N) and of the seat acceleration ``acc`` (m/s²) and the
    dissipated energy ``absorbed`` (J)."""
    return {**stop_events(x, x_up, x_down, dt),
            "stop_force_max_N": float(np.max(np.abs(force), initial=0.0)),
            "stop_energy_absorbed_J": float(absorbed),
            "acc_peak": float(np.max(np.abs(acc), initial=0.0))}
