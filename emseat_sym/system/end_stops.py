"""The end stops on an actuator: whether they are on, where they sit, what a run reports.

An actuator that carries end stops (``end_stops = True`` on the class) builds its plant
with :func:`~emseat_sym.symbolic.seat.driven_seat`'s stops, whose run-time parameters
(:data:`~emseat_sym.symbolic.end_stops.STOP_PARAMETERS`) come from :func:`stop_vector`:
the stiffness and damping of the ``stops`` parameters and the free travels from the
actuator's own travel (its rest gap, the distance between its faces and its smallest
gap, :meth:`~emseat_sym.system.actuators.composed.ComposedActuator.travel`). Switched
off (``end_stops = off``), the same loop runs with a stop of no stiffness and no
damping: its force is exactly zero and the run is the one without stops.

With the stops on, a run stops as contact only where a stop is fully compressed
(:func:`contact_gap`); with the default pad (as thick as its clearance) that is the
actuator's smallest gap, its contact check without stops.

Examples
--------
>>> from emseat_sym.params import Params
>>> p = Params()
>>> [round(v, 3) for v in stop_vector(p, (0.08, 0.16, 1e-3), True)]
[200000.0, 300000.0, 0.069, 0.069]
>>> stop_vector(p, (0.08, 0.16, 1e-3), False)[:2], contact_gap(p, 1e-3, True)
([0.0, 0.0], 0.001)
"""

from __future__ import annotations

from emseat_sym.errors import ParameterError
from emseat_sym.evaluation.end_stops import stop_measures
from emseat_sym.params import Params
from emseat_sym.seat_signals import END_STOPS

STOP_LOSS, STOP_FORCE, STOP_STORED = (q.name for q in END_STOPS)
"""The stops' state and outputs by name (:data:`~emseat_sym.seat_signals.END_STOPS`)."""

__all__ = ["STOP_LOSS", "STOP_FORCE", "STOP_STORED", "stops_on", "free_travels",
           "stop_vector", "contact_gap", "stop_summary", "run_stop_measures"]


def stops_on(params: Params, carries: bool) -> bool:
    """Whether the stops act in a run at ``params`` on an actuator that ``carries``
    them (``end_stops = True``: the coil, the voice coil, the hybrid pair): ``auto``
    and ``on`` switch them on, ``off`` off."""
    return bool(carries) and params.stops.end_stops != "off"


def free_travels(params: Params, travel) -> tuple:
    """``(x_up, x_down)``: the relative travel z_s − z_c (m) to the upper stop and
    z_c − z_s to the lower, from ``travel`` = (rest gap, distance between the faces,
    smallest gap) of the actuator."""
    rest, total, smallest = (float(v) for v in travel)
    reach = smallest + params.stops.stop_clearance
    up, down = rest - reach, total - rest - reach
    if not min(up, down) > 0:
        raise ParameterError(
            f"stop_clearance = {params.stops.stop_clearance!r} m leaves no free travel "
            f"before a stop (rest gaps {rest:g} m and {total - rest:g} m, smallest gap "
            f"{smallest:g} m); allowed (0, {min(rest, total - rest) - smallest:g}) m, or "
            f"end_stops = off")
    return up, down


def stop_vector(params: Params, travel, on: bool) -> list:
    """The stops' run-time parameters (k_stop, c_stop, x_stop_up, x_stop_down); with
    ``on`` false a stop of no stiffness and no damping, which exerts no force."""
    s = params.stops
    up, down = free_travels(params, travel)
    return [s.k_stop if on else 0.0, s.c_stop if on else 0.0, up, down]


def contact_gap(params: Params, smallest: float, on: bool) -> float:
    """The gap (m) at or below which a run stops as contact: the actuator's smallest gap
    without stops, the gap of a fully compressed stop with them."""
    s = params.stops
    return float(smallest) + (s.stop_clearance - s.stop_thickness if on else 0.0)


def stop_summary(params: Params, travel, on: bool) -> dict:
    """The stops in ``plant_info``: on or off, their parameters and free travels."""
    s = params.stops
    up, down = free_travels(params, travel)
    out = {"on": bool(on), "switch": s.end_stops, "model": "Hunt-Crossley, linear"}
    if on:
        out.update(k_stop_N_per_m=s.k_stop, c_stop_N_s_per_m2=s.c_stop,
                   clearance_m=s.stop_clearance, thickness_m=s.stop_thickness,
                   free_travel_up_m=up, free_travel_down_m=down,
                   contact_gap_m=contact_gap(params, travel[2], True))
    return out


def run_stop_measures(Y, names, params: Params, travel) -> dict:
    """The stops' measures of one run's outputs ``Y`` (rows ``names``)."""
    row = names.index
    up, down = free_travels(params, travel)
    return stop_measures(Y[row("z_s")] - Y[row("z_c")], Y[row(STOP_FORCE)], Y[row("acc")],
                         Y[row(STOP_LOSS), -1] - Y[row(STOP_LOSS), 0], up, down,
                         params.sim.dt)
