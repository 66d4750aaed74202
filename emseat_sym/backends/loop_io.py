"""What goes in and out of the closed loop: the layout of its vectors, and contact checks.

The compiled closed loop (:mod:`emseat_sym.backends.closed_loop`) takes a state, per-step
inputs and two parameter vectors and returns one output row per signal; this module
names their entries and checks the outputs for armature contact, without SymPy or
CasADi, so that a process running loops it finds compiled imports neither.

Examples
--------
>>> STATE_NAMES[:2], output_row("z_c")
(('z_s', 'dz_s'), 2)
"""

from __future__ import annotations

import numpy as np

from emseat_sym.backends.printed import printed_function
from emseat_sym.params import VECTOR_NAMES, Params

__all__ = ["PARAM_NAMES", "STATE_NAMES", "OUTPUT_NAMES", "N_STATE", "N_PARAM",
           "param_vector", "output_row", "initial_state", "gap_values", "check_gaps",
           "coil_resistance"]

PARAM_NAMES = VECTOR_NAMES
"""Layout of the parameter vectors ``p`` (plant) and ``pc`` (controller), SI units: the
parameters marked ``vector`` in :mod:`emseat_sym.params`."""

STATE_NAMES = ("z_s", "dz_s", "z_c", "dz_c", "z_t", "dz_t", "xi")
"""Closed-loop state: the plant's six and the controller's error integral (m s)."""

OUTPUT_NAMES = STATE_NAMES + ("acc", "i_upper", "i_lower")
"""Rows of the per-sample output: state at t_k, seat acceleration (m/s²), currents (A)."""

N_STATE = len(STATE_NAMES)
N_PARAM = len(PARAM_NAMES)


def param_vector(params: Params) -> np.ndarray:
    """The :data:`PARAM_NAMES` values of ``params`` as a float vector."""
    return np.array(params.vector(PARAM_NAMES))


def output_row(name: str) -> int:
    """Row of signal ``name`` in the per-sample output (:data:`OUTPUT_NAMES`).

    Examples
    --------
    >>> output_row("acc"), output_row("i_lower")
    (7, 9)
    """
    try:
        return OUTPUT_NAMES.index(name)
    except ValueError:
        from emseat_sym.errors import ParameterError
        raise ParameterError(f"signal {name!r} is not an output; choose one of "
                             f"{', '.join(OUTPUT_NAMES)}") from None


def _gap_expressions():
    from emseat_sym.symbolic.model import SYM, gaps
    g = gaps(SYM["x1"], SYM["z_c"])
    args = [SYM["x1"], SYM["z_c"], SYM["z0"], SYM["gap_total"]]
    return args, [g["upper"], g["lower"]], None


def gap_values(z_s, z_c, z0: float, gap_total: float) -> tuple[np.ndarray, np.ndarray]:
    """The gaps (δ_u, δ_d) of Eq. 10–11 in m, for arrays of seat and body displacement.

    Evaluated from the symbolic model's :func:`~emseat_sym.symbolic.model.gaps`, so the
    numbers and the derivation share one formula (printed once,
    :func:`~emseat_sym.backends.printed.printed_function`).

    Examples
    --------
    >>> [round(float(v), 12) for v in gap_values(0.01, 0.0, 0.2, 0.4)]
    [0.19, 0.21]
    """
    gaps, _ = printed_function("gaps", _gap_expressions)
    up, lo = gaps(np.asarray(z_s, dtype=float), np.asarray(z_c, dtype=float), float(z0),
                  float(gap_total))
    return np.asarray(up, dtype=float), np.asarray(lo, dtype=float)


def check_gaps(t, z_s, z_c, magnet, also_bad=None, run: str | None = None,
               case: str | None = None) -> None:
    """Raise :class:`~emseat_sym.errors.ContactError` at the first sample where a gap is
    at or below ``magnet.delta_min`` (or where ``also_bad`` is true).

    ``magnet`` holds ``z0``, ``gap_total`` and ``delta_min`` (a
    :class:`~emseat_sym.params.Params`' ``magnet`` group). A non-finite gap counts as
    contact: it only arises once a gap has closed. The error names the magnet whose gap
    is the smaller (the upper one when the gap is not finite), and the run and case
    when given.

    Examples
    --------
    >>> from emseat_sym.params import Params
    >>> check_gaps([0.0, 1e-3], [0.0, 0.01], [0.0, 0.0], Params().magnet)  # 0.2 and 0.19 m
    """
    from emseat_sym.errors import ContactError
    d_up, d_lo = gap_values(z_s, z_c, magnet.z0, magnet.gap_total)
    bad = ~np.isfinite(d_up) | (d_up <= magnet.delta_min) | (d_lo <= magnet.delta_min)
    if also_bad is not None:
        bad = bad | np.asarray(also_bad, dtype=bool)
    if bad.any():
        k = int(np.argmax(bad))
        up, lo = float(d_up[k]), float(d_lo[k])
        which = "upper" if not np.isfinite(up) or up <= lo else "lower"
        raise ContactError(float(np.asarray(t)[k]), up if which == "upper" else lo, which,
                           magnet.delta_min, run=run, case=case)


def initial_state() -> np.ndarray:
    """The run starts at static equilibrium, at rest, with an empty integral."""
    return np.zeros(N_STATE)


def coil_resistance(params: Params) -> float:
    """R of one coil, Ω: ``R_coil`` as given or ρ_Cu N l_t / A_w from the wire (the first
    entry of the coil loop's parameters, :mod:`emseat_sym.backends.coil_loop`)."""
    w = params.winding
    if w.resistance == "given":
        return float(w.R_coil)
    return w.rho_cu * params.magnet.N_turns * w.turn_length / w.wire_area
