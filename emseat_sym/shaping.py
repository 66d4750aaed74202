"""The comfort problem's two linear filters as analog models, written once: the ISO 8608
road's first-order shaping filter and the ISO 2631-1 Wk weighting.

Both are needed where a road study measures (:mod:`emseat_sym.study.road` makes the road
with the shaping filter, :mod:`emseat_sym.evaluation.iso2631` weights the seat's
acceleration with Wk) and where a law is designed on them
(:mod:`emseat_sym.control.h2_synthesis` puts both into the design model as states), so
they live here, below both; the module imports nothing heavy.

* Road: dq/dt = −a q + b w(t), a = 2π n00 u, b = 2π n0 √(Gd(n0) u), driven by white
  noise of one-sided PSD 1 (:func:`road_shaping`).
* Wk (ISO 2631-1:1997, also ISO 8041): the product of four analog sections — band-limiting
  high-pass (f1, Q1) and low-pass (f2, Q2), acceleration–velocity transition (f3, f4,
  Q4) and upward step (f5, Q5, f6, Q6) — with the standard's parameters
  (:data:`WK_PARAMETERS`, :func:`wk_sections`), and the same product as one state-space
  model (:func:`wk_state_space`).

Examples
--------
>>> a, b = road_shaping(ISO_8608_GD_N0["C"], 60 / 3.6)
>>> round(a, 5), round(b, 6)
(1.15192, 0.041042)
>>> A, B, C, D = wk_state_space()
>>> A.shape, float(D[0, 0])
((8, 8), 0.0)
"""

from __future__ import annotations

import math
from types import MappingProxyType

import numpy as np

from emseat_sym.params import ROAD_CLASSES

__all__ = ["ISO_8608_GD_N0", "road_shaping", "WK_PARAMETERS", "wk_corners", "wk_sections",
           "wk_state_space"]

# Geometric-mean Gd(n0) of each class: 16e-6 m^3 for class A and four times more per
# class, i.e. the amplitude doubles from one class to the next.
ISO_8608_GD_N0 = {c: 16e-6 * 4.0 ** i for i, c in enumerate(ROAD_CLASSES)}
"""Geometric-mean displacement PSD Gd(n0) of each ISO 8608 class "A".."H", m³."""


def road_shaping(gd_n0: float, speed: float, n0: float = 0.1,
                 n00: float = 0.011) -> tuple[float, float]:
    """``(a, b)`` of the shaping filter dq/dt = −a q + b w for a road of Gd(n0) =
    ``gd_n0`` (m³) at ``speed`` u (m/s), reference and cut-off spatial frequencies
    ``n0``, ``n00`` (1/m): a = 2π n00 u (1/s), b = 2π n0 √(Gd(n0) u) (m s^-1/2). The
    arguments are not checked here (:func:`emseat_sym.study.road.filter_coefficients`
    checks them)."""
    a = 2.0 * math.pi * n00 * speed
    b = 2.0 * math.pi * n0 * math.sqrt(gd_n0 * speed)
    return a, b


WK_PARAMETERS = MappingProxyType({
    "f1": 0.4, "Q1": 1.0 / math.sqrt(2.0),    # band-limiting high-pass, Hz / 1
    "f2": 100.0, "Q2": 1.0 / math.sqrt(2.0),  # band-limiting low-pass
    "f3": 12.5, "f4": 12.5, "Q4": 0.63,       # acceleration-velocity transition
    "f5": 2.37, "Q5": 0.91,                   # upward step, numerator
    "f6": 3.35, "Q6": 0.91,                   # upward step, denominator
    "K": 1.0,                                 # gain
})
"""Wk filter parameters of ISO 2631-1:1997 (also ISO 8041): frequencies in Hz, Q's and K in 1."""


def wk_corners(p=WK_PARAMETERS) -> tuple[float, ...]:
    """The angular corner frequencies (ω1 … ω6) of the parameters ``p``, rad/s."""
    return tuple(2.0 * math.pi * p[k] for k in ("f1", "f2", "f3", "f4", "f5", "f6"))


def wk_sections(w1, w2, w3, w4, w5, w6, p=WK_PARAMETERS) -> list:
    """The analog sections ``(num, den)`` in s, highest power first, of the weighting
    with angular corners ``w1 … w6`` and the Q's and gain of ``p``: four for Wk; three
    when ``w5`` is infinite (a weighting without the upward step, as Wd), the gain then
    in the first."""
    sections = [
        ([1.0, 0.0, 0.0], [1.0, w1 / p["Q1"], w1 * w1]),
        ([0.0, 0.0, w2 * w2], [1.0, w2 / p["Q2"], w2 * w2]),
        # (1 + s/w3) / (1 + s/(Q4 w4) + s²/w4²) with the denominator made monic
        ([0.0, w4 * w4 / w3, w4 * w4], [1.0, w4 / p["Q4"], w4 * w4]),
    ]
    if math.isfinite(w5):
        sections.append(([p["K"], p["K"] * w5 / p["Q5"], p["K"] * w5 * w5],
                         [1.0, w6 / p["Q6"], w6 * w6]))
    elif p["K"] != 1.0:
        sections[0] = ([p["K"], 0.0, 0.0], sections[0][1])
    return sections


def wk_state_space(p=WK_PARAMETERS) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(A, B, C, D)`` of the analog Wk weighting (input the acceleration, output the
    weighted acceleration, m/s²): the four sections of :func:`wk_sections` in series,
    each in controllable canonical form, the band-limiting high-pass first. Eight
    states; D = 0 (the low-pass makes the product strictly proper)."""
    A = np.zeros((0, 0))
    B = np.zeros((0, 1))
    C = np.zeros((1, 0))
    D = np.ones((1, 1))
    for num, den in wk_sections(*wk_corners(p), p=p):
        a1, a2 = den[1], den[2]
        b0, b1, b2 = num
        As = np.array([[0.0, 1.0], [-a2, -a1]])
        Bs = np.array([[0.0], [1.0]])
        Cs = np.array([[b2 - b0 * a2, b1 - b0 * a1]])
        Ds = np.array([[b0]])
        # the section after the model so far: its input is the model's output
        n = A.shape[0]
        A = np.block([[A, np.zeros((n, 2))], [Bs @ C, As]])
        B = np.vstack([B, Bs @ D])
        C = np.hstack([Ds @ C, Cs])
        D = Ds @ D
    return A, B, C, D
