"""A measures layer: the statistics of a run accumulated in the closed loop's own state.

A run's measures are sums, extremes and filters over its samples, so they can be carried
forward by the step itself instead of being computed from stored traces. A
:class:`MeasureLayer` given to :func:`~emseat_sym.backends.composed_loop.composed_loop`
adds its states after the loop's; at each sample t_k the step reads the signals the
trace would hold there (the state at t_k, the driven currents, the seat acceleration)
and updates:

* the frequency-weighted seat acceleration a_w, by the weighting's second-order
  sections in transposed direct form II (the recursion of :func:`scipy.signal.sosfilt`,
  starting from rest, operation for operation);
* the sums of acc², a_w², a_w⁴ (the fourth-power dose), of the tracking error
  e = z_s − ratio z_c and e², of i_upper + i_lower, i_upper² and i_lower²;
* the largest |acc|, |a_w|, |i_upper|, |i_lower| and suspension travel |z_s − z_c|;
* the smallest magnet gap, and the first sample at which a gap is at or below δ_min or
  not a number (the contact check of :func:`~emseat_sym.backends.loop_io.check_gaps`);
* MTVV's running RMS over a window of ``window`` samples (1 s), by blocks: the squares
  of a_w are summed in ``blocks`` blocks of ``window / blocks`` samples, a shift register
  of the last ``blocks`` block sums gives the window's sum at every block boundary, and
  the largest of those is kept. At a boundary this is exactly the rectangular (linear
  integration) running mean square of ISO 2631-1 Eq. 4 that
  :func:`~emseat_sym.evaluation.iso2631.mtvv` evaluates at every sample; between
  boundaries it is not looked at, so the in-loop MTVV can only be lower, by at most
  what the running RMS changes between two boundaries. On the study's runs (every law,
  clean and disturbed, at 1 kHz) 10 ms blocks (:data:`MTVV_BLOCKS`) gave at most
  0.07 % less than every-sample evaluation, 50 ms blocks 0.6 %, 100 ms 0.6 %; the
  blocks cost little, as the step is bound by its chain of dependent operations, not
  by their number. An exponential running RMS (ISO 8041's, one state) would be cheaper
  still but is a different measure: with τ = 1 s it gave 3–22 % less than the linear
  one on the same runs.

Two entries are constants carried unchanged (the tracking ratio and δ_min), so that
each run of a batch can have its own without a new input. :meth:`MeasureLayer.finish`
turns the final states into the measures (NumPy, no CasADi).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import cached_property

import casadi
import numpy as np

from emseat_sym.errors import ParameterError

__all__ = ["MTVV_BLOCKS", "mtvv_blocks", "MeasureLayer", "seat_measure_layer",
           "LAYER_MEASURES"]

MTVV_BLOCKS = 100
"""Blocks per MTVV window the layer aims for (10 ms blocks for a 1 s window: 10 samples
each at 1 kHz)."""

_SUMS = ("sum_acc2", "sum_aw2", "sum_aw4", "sum_e", "sum_e2", "sum_i", "sum_iu2", "sum_il2")
_PEAKS = ("max_acc", "max_aw", "max_iu", "max_il", "max_travel")

LAYER_MEASURES: Mapping[str, str] = {
    "acc_rms": "m/s²", "acc_peak": "m/s²", "acc_wk_rms": "m/s²", "acc_wk_peak": "m/s²",
    "vdv": "m/s^1.75", "mtvv": "m/s²", "crest_factor": "1", "err_mean": "m",
    "err_var": "m²", "i_mean_sum": "A", "i_upper_max": "A", "i_lower_max": "A",
    "i_upper_rms": "A", "i_lower_rms": "A", "stroke_max": "m", "min_gap": "m",
    "contact_k": "1"}
"""What :meth:`MeasureLayer.finish` returns, with units: ``i_mean_sum`` is
mean(i_upper + i_lower), ``contact_k`` the first contact sample (inf without one)."""


def mtvv_blocks(window: int, target: int = MTVV_BLOCKS) -> int:
    """The divisor of ``window`` in [20, 200] nearest ``target`` (the MTVV blocks).

    Raises
    ------
    ParameterError
        If ``window`` has no divisor there (the in-loop MTVV needs whole blocks).

    Examples
    --------
    >>> mtvv_blocks(1000), mtvv_blocks(2000), mtvv_blocks(500), mtvv_blocks(1024)
    (100, 100, 100, 128)
    """
    found = [b for b in range(20, 201) if window % b == 0]
    if not found:
        raise ParameterError(f"an MTVV window of {window} samples has no divisor in "
                             "20 .. 200; the in-loop MTVV needs whole blocks")
    return min(found, key=lambda b: (abs(b - target), b))


@dataclass(frozen=True)
class MeasureLayer:
    """The accumulators of one run, as extra states of a loop (see the module notes).

    Attributes
    ----------
    sos : tuple of 6-tuples
        The weighting's second-order sections ``(b0, b1, b2, 1, a1, a2)``.
    window : int
        MTVV window, samples (τ fs).
    blocks : int
        Blocks per window (a divisor of ``window``).
    gaps : callable
        ``read -> (δ_u, δ_d)``: the magnet gaps from the signals ``read(name)`` gives.
    acc, z_s, z_c, currents : str
        Names of the signals the layer reads (loop states, driven inputs or outputs).
    """

    sos: tuple
    window: int
    blocks: int
    gaps: Callable
    acc: str = "acc"
    z_s: str = "z_s"
    z_c: str = "z_c"
    currents: tuple = ("i_upper", "i_lower")

    def __post_init__(self):
        if self.window < 1 or self.blocks < 1 or self.window % self.blocks:
            raise ParameterError(f"blocks = {self.blocks!r} must divide window = "
                                 f"{self.window!r} (both whole numbers >= 1)")
        for row in self.sos:
            if len(row) != 6 or row[3] != 1.0:
                raise ParameterError("sos rows must be (b0, b1, b2, 1, a1, a2)")

    @cached_property
    def state_names(self) -> tuple[str, ...]:
        """The layer's states, in the order they follow the loop's."""
        wk = tuple(f"wk{j}_{i}" for j in range(len(self.sos)) for i in (0, 1))
        return (("ratio", "delta_min", "k") + wk + _SUMS + _PEAKS
                + ("min_gap", "contact_k", "mtvv_partial", "mtvv_phase", "mtvv_window",
                   "mtvv_max") + tuple(f"mtvv_b{j}" for j in range(self.blocks)))

    def initial(self, ratio: float, delta_min: float) -> np.ndarray:
        """The layer's state at t = 0: empty sums, no extremes seen, the two constants."""
        s = dict.fromkeys(self.state_names, 0.0)
        s.update(ratio=float(ratio), delta_min=float(delta_min), min_gap=math.inf,
                 contact_k=math.inf)
        return np.array(list(s.values()))

    def update(self, s, read: Callable) -> list:
        """The layer's next states from its states ``s`` (a list of SX) at sample t_k,
        with ``read(name)`` the value of a signal at t_k."""
        st = dict(zip(self.state_names, s))
        acc, zs, zc = read(self.acc), read(self.z_s), read(self.z_c)
        iu, il = (read(n) for n in self.currents)
        nxt = dict(st)
        x = acc
        for j, (b0, b1, b2, _, a1, a2) in enumerate(self.sos):
            z0, z1 = st[f"wk{j}_0"], st[f"wk{j}_1"]
            y = b0 * x + z0
            nxt[f"wk{j}_0"] = b1 * x - a1 * y + z1
            nxt[f"wk{j}_1"] = b2 * x - a2 * y
            x = y
        aw = x
        aw2 = aw * aw
        e = zs - st["ratio"] * zc
        adds = {"sum_acc2": acc * acc, "sum_aw2": aw2, "sum_aw4": aw2 * aw2, "sum_e": e,
                "sum_e2": e * e, "sum_i": iu + il, "sum_iu2": iu * iu, "sum_il2": il * il}
        nxt.update({n: st[n] + v for n, v in adds.items()})
        peaks = {"max_acc": acc, "max_aw": aw, "max_iu": iu, "max_il": il,
                 "max_travel": zs - zc}
        nxt.update({n: casadi.fmax(st[n], casadi.fabs(v)) for n, v in peaks.items()})
        du, dl = self.gaps(read)
        nxt["min_gap"] = casadi.fmin(st["min_gap"], casadi.fmin(du, dl))
        dmin = st["delta_min"]
        # not (both gaps above δ_min): a NaN gap counts as contact
        bad = casadi.logic_not(casadi.logic_and(du > dmin, dl > dmin))
        k = st["k"]
        nxt["contact_k"] = casadi.fmin(st["contact_k"], casadi.if_else(bad, k, math.inf))
        nxt["k"] = k + 1.0
        # MTVV: the block in progress, the last `blocks` block sums, the window's sum
        cur = st["mtvv_partial"] + aw2
        end = st["mtvv_phase"] == float(self.window // self.blocks - 1)
        blocks = [st[f"mtvv_b{j}"] for j in range(self.blocks)]
        window = casadi.if_else(end, (st["mtvv_window"] - blocks[-1]) + cur,
                                st["mtvv_window"])
        shifted = [cur] + blocks[:-1]
        nxt.update({f"mtvv_b{j}": casadi.if_else(end, shifted[j], blocks[j])
                    for j in range(self.blocks)})
        nxt["mtvv_partial"] = casadi.if_else(end, 0.0, cur)
        nxt["mtvv_phase"] = casadi.if_else(end, 0.0, st["mtvv_phase"] + 1.0)
        nxt["mtvv_window"] = window
        full = casadi.logic_and(end, k >= float(self.window - 1))
        nxt["mtvv_max"] = casadi.if_else(full, casadi.fmax(st["mtvv_max"], window),
                                         st["mtvv_max"])
        return [nxt[n] for n in self.state_names]

    def finish(self, S, n_steps: int, dt: float) -> dict[str, np.ndarray]:
        """The measures of :data:`LAYER_MEASURES` from final layer states ``S``
        (rows :attr:`state_names`, one column per run) after ``n_steps`` samples."""
        S = np.asarray(S, dtype=float)
        s = dict(zip(self.state_names, S.reshape(len(self.state_names), -1)))
        n, fs = float(n_steps), 1.0 / float(dt)
        aw_rms = np.sqrt(s["sum_aw2"] / n)
        mean_e = s["sum_e"] / n
        with np.errstate(divide="ignore", invalid="ignore"):
            crest = np.where(aw_rms > 0, s["max_aw"] / aw_rms, 0.0)
        return {
            "acc_rms": np.sqrt(s["sum_acc2"] / n), "acc_peak": s["max_acc"],
            "acc_wk_rms": aw_rms, "acc_wk_peak": s["max_aw"],
            "vdv": (s["sum_aw4"] / fs) ** 0.25,
            "mtvv": np.sqrt(np.maximum(s["mtvv_max"], 0.0) / self.window),
            "crest_factor": crest, "err_mean": mean_e,
            "err_var": np.maximum(s["sum_e2"] / n - mean_e * mean_e, 0.0),
            "i_mean_sum": s["sum_i"] / n, "i_upper_max": s["max_iu"],
            "i_lower_max": s["max_il"], "i_upper_rms": np.sqrt(s["sum_iu2"] / n),
            "i_lower_rms": np.sqrt(s["sum_il2"] / n), "stroke_max": s["max_travel"],
            "min_gap": s["min_gap"], "contact_k": s["contact_k"]}


def seat_measure_layer(sos, dt: float, tau: float = 1.0) -> MeasureLayer:
    """The layer of the seat's loops (:data:`~emseat_sym.backends.loop_io.OUTPUT_NAMES`):
    weighting ``sos`` (e.g. :func:`~emseat_sym.evaluation.wk_filter.weighting_sos` at
    1/``dt``), MTVV over ``tau`` seconds, gaps of Eq. 10–11 from the plant's z0 and
    gap_total."""
    window = int(round(float(tau) / float(dt)))
    return MeasureLayer(
        sos=tuple(tuple(float(v) for v in row) for row in np.asarray(sos, dtype=float)),
        window=window, blocks=mtvv_blocks(window),
        gaps=_seat_gaps)


def _seat_gaps(read):
    """(δ_u, δ_d) of Eq. 10–11 from the signals ``read`` gives; the symbolic model loads
    only when a loop is built, not when a compiled one runs."""
    from emseat_sym.backends.closed_loop import casadi_gaps
    return casadi_gaps(read("z_s"), read("z_c"), read("z0"), read("gap_total"))
