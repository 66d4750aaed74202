"""Tuning the softening + skyhook law on the road's spectrum (frequency domain).

While no current saturates, the ideal current sources make the force the law asks for
exactly (Eq. 27 inverts Eq. 5), so the seat under the softening + skyhook law
(:mod:`emseat_sym.control.laws.skyhook`) is a linear system from the road height: the
3-DOF car of Eq. 6 linearized about rest, the force
F = c_sky (ż_s − ξ) + c_rel (ż_s − ż_c) − k_soft (z_s − z_c) and the leaky integrator's
state ξ̇ = ω_f (ż_s − ξ). Its responses H(j 2π f) to z_r weigh the one-sided road PSD
S(f) = G(f / u) / u of the ISO 8608 shaping filter's model (:func:`~emseat_sym.study.road.model_psd`
at the speed u):

    a_w² = ∫ |W_k(f)|² |H_acc(f)|² S(f) df,    travel_rms² = ∫ |H_{z_s − z_c}(f)|² S(f) df,

with the ISO 2631-1 weighting of :func:`~emseat_sym.evaluation.iso2631.wk_magnitude`,
on a logarithmic grid of :data:`N_FREQ` points over :data:`BAND_HZ`. A passive seat is
the same system without the force.

:func:`tune_skyhook` minimises a_w over the law's three design values — the softened
natural frequency f_t and the damping ratios ζ_sky and ζ_rel — with the RMS stroke held
to the conventional seat's on the same spectrum (:func:`~emseat_sym.study.baselines.conventional_seat`):
isolation is bought with travel, so the law is judged at the travel a seat as sold
uses. A coarse grid gives the start, SLSQP the optimum. The result is kept in the
content cache under the values it reads. It is a model: the study's time-domain runs of
the law (with the sampled filter and the current limit) are the numbers reported.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import asdict, dataclass, field

import numpy as np

from emseat_sym.blas import one_blas_thread
from emseat_sym.cache import ContentCache
from emseat_sym.control.car_linear import VEHICLE, car_matrices
from emseat_sym.control.laws import skyhook as law
from emseat_sym.evaluation.iso2631 import wk_magnitude
from emseat_sym.params import Params, as_params
from emseat_sym.study.baselines import conventional_seat
from emseat_sym.study.road import model_psd

__all__ = ["BAND_HZ", "N_FREQ", "SpectralModel", "spectral_model", "SkyhookTuning",
           "tune_skyhook"]

BAND_HZ = (0.01, 200.0)
"""Frequency band of the spectral integrals, Hz (the road's and Wk's content lies
inside)."""

N_FREQ = 800
"""Points of the logarithmic frequency grid."""

@dataclass(frozen=True)
class SpectralModel:
    """The car's linear model and the road's spectrum on one frequency grid."""

    A: np.ndarray
    b_force: np.ndarray
    b_road: np.ndarray
    f: np.ndarray
    psd: np.ndarray          # one-sided road height PSD, m²/Hz
    wk2: np.ndarray          # |Wk|²
    k_s: float
    m_s: float
    _s_eye: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def _s_identity(self, n: int) -> np.ndarray:
        """j 2π f I_n on the grid (f × n × n), made once per size: every evaluation of
        the search subtracts its own A from the same array."""
        out = self._s_eye.get(n)
        if out is None:
            s = 2j * np.pi * self.f
            out = self._s_eye[n] = s[:, None, None] * np.eye(n)
        return out

    def _measures(self, A_cl: np.ndarray, b: np.ndarray, k=None) -> tuple[float, ...]:
        n = A_cl.shape[0]
        M = self._s_identity(n) - A_cl
        x = np.linalg.solve(M, np.broadcast_to(b, (self.f.size, n))[..., None])[..., 0]
        acc = x @ A_cl[1] + b[1]
        travel = x[:, 0] - x[:, 2]
        a_w = math.sqrt(np.trapezoid(self.wk2 * np.abs(acc) ** 2 * self.psd, self.f))
        tr = math.sqrt(np.trapezoid(np.abs(travel) ** 2 * self.psd, self.f))
        if k is None:
            return a_w, tr
        force = math.sqrt(np.trapezoid(np.abs(x @ k) ** 2 * self.psd, self.f))
        return a_w, tr, force

    def passive(self) -> tuple[float, float]:
        """(a_w in m/s², RMS stroke in m) of the passive seat of the model."""
        return self._measures(self.A, self.b_road)

    def skyhook(self, soft_hz: float, zeta_sky: float, zeta_rel: float,
                leak_hz: float = float(law.LEAK_HZ)) -> tuple[float, float]:
        """(a_w in m/s², RMS stroke in m) of the seat under the law with these values."""
        return self.skyhook_measures(soft_hz, zeta_sky, zeta_rel, leak_hz)[:2]

    def skyhook_measures(self, soft_hz: float, zeta_sky: float, zeta_rel: float,
                         leak_hz: float = float(law.LEAK_HZ)) -> tuple[float, float, float]:
        """(a_w in m/s², RMS stroke in m, RMS force in N) of the seat under the law."""
        g = law.skyhook_gains(self.k_s, self.m_s, soft_hz, zeta_sky, zeta_rel, leak_hz)
        n = self.A.shape[0]
        A = np.zeros((n + 1, n + 1))
        A[:n, :n] = self.A
        A[n, 1], A[n, n] = g["w_f"], -g["w_f"]
        k = np.zeros(n + 1)           # F = k · [x; ξ]
        k[1] += g["c_sky"] + g["c_rel"]
        k[n] -= g["c_sky"]
        k[3] -= g["c_rel"]
        k[0] -= g["k_soft"]
        k[2] += g["k_soft"]
        A[:n, :] += np.outer(self.b_force, k)
        b = np.append(self.b_road, 0.0)
        return self._measures(A, b, k)


def spectral_model(params: Params | None = None, n_freq: int = N_FREQ) -> SpectralModel:
    """The linear car of ``params`` (its vehicle values) on its road's spectrum."""
    p = as_params(params)
    v = p.vehicle
    A, b_f, b_r = car_matrices({n: getattr(v, n) for n in VEHICLE})
    r = p.road
    u = p.road.speed_kmh / 3.6
    f = np.logspace(math.log10(BAND_HZ[0]), math.log10(BAND_HZ[1]), int(n_freq))
    psd = model_psd(f / u, r.road_class, r.n0, r.n00) / u
    return SpectralModel(A=A, b_force=b_f, b_road=b_r, f=f, psd=psd,
                         wk2=wk_magnitude(f) ** 2, k_s=v.k_s, m_s=v.m_s)


@dataclass(frozen=True)
class SkyhookTuning:
    """The law's design values that minimise a_w at the conventional seat's travel.

    Attributes
    ----------
    soft_hz, zeta_sky, zeta_rel : float
        The optimum (Hz, 1, 1).
    a_w, travel_rms : float
        Its a_w (m/s²) and RMS stroke (m) on the spectrum.
    used_soft_hz, used_zeta_sky, used_zeta_rel : float
        The values the law carries (:mod:`emseat_sym.control.laws.skyhook`).
    used_a_w, used_travel_rms : float
        Theirs.
    conventional_a_w, conventional_travel_rms : float
        The conventional seat on the same spectrum (the travel limit).
    passive_a_w, passive_travel_rms : float
        The paper's passive seat on the same spectrum.
    leak_hz : float
    evaluations : int
        Points the search asked for, a point asked for again counted again (it is
        computed once).
    """

    soft_hz: float
    zeta_sky: float
    zeta_rel: float
    a_w: float
    travel_rms: float
    used_soft_hz: float
    used_zeta_sky: float
    used_zeta_rel: float
    used_a_w: float
    used_travel_rms: float
    conventional_a_w: float
    conventional_travel_rms: float
    passive_a_w: float
    passive_travel_rms: float
    leak_hz: float
    evaluations: int

    def to_dict(self) -> dict:
        """Plain dict for results files."""
        return asdict(self)


_BOUNDS = ((0.3, 3.0), (0.0, 4.0), (0.0, 3.0))
_GRID = ((0.6, 1.0, 1.4, 1.8, 2.2), (0.2, 0.5, 1.0, 2.0), (0.0, 0.2, 0.5, 1.0))


@one_blas_thread
def _tune(p: Params, force_limit: float | None = None) -> SkyhookTuning:
    from scipy.optimize import minimize
    model = spectral_model(p)
    conv = spectral_model(p.with_overrides(conventional_seat(p))).passive()
    limit = conv[1]
    f_lim = math.inf if force_limit is None else float(force_limit)
    count = [0]
    # SLSQP asks for the cost and each constraint at the same point: one evaluation each
    seen: dict = {}

    def measure(q):
        count[0] += 1
        key = tuple(float(v) for v in q)
        if key not in seen:
            seen[key] = model.skyhook_measures(*key)
        return seen[key]

    def cost(m):
        return m[0] if m[1] <= limit and m[2] <= f_lim else math.inf

    start = min((q for q in itertools.product(*_GRID)), key=lambda q: cost(measure(q)))
    cons = [{"type": "ineq", "fun": lambda q: 1.0 - measure(q)[1] / limit}]
    if force_limit is not None:
        cons.append({"type": "ineq", "fun": lambda q: 1.0 - measure(q)[2] / f_lim})
    res = minimize(lambda q: measure(q)[0], start, method="SLSQP", bounds=_BOUNDS,
                   constraints=cons, options={"ftol": 1e-10, "maxiter": 200})
    best = tuple(float(x) for x in res.x)
    a_w, tr = model.skyhook(*best)
    used = (float(law.SOFT_HZ), float(law.SKYHOOK_ZETA), float(law.RELATIVE_ZETA))
    ua, ut = model.skyhook(*used)
    pa, pt = model.passive()
    return SkyhookTuning(*best, a_w=a_w, travel_rms=tr, used_soft_hz=used[0],
                         used_zeta_sky=used[1], used_zeta_rel=used[2], used_a_w=ua,
                         used_travel_rms=ut, conventional_a_w=conv[0],
                         conventional_travel_rms=limit, passive_a_w=pa,
                         passive_travel_rms=pt, leak_hz=float(law.LEAK_HZ),
                         evaluations=count[0])


def tune_skyhook(params: Params | None = None,
                 force_limit: float | None = None) -> SkyhookTuning:
    """The optimum of the law's design values for ``params`` (see the module notes),
    kept in the content cache under the values it reads (vehicle, road spectrum).

    With ``force_limit`` (N) the RMS force on the spectrum is also held at or below it:
    the bound an actuator's current limit sets (:func:`emseat_sym.study.comfort.comfort_designs`).
    """
    p = as_params(params)
    r = p.road
    store = ContentCache("skyhook_tuning")
    extra = () if force_limit is None else (float(force_limit),)
    key = store.key({n: getattr(p.vehicle, n) for n in VEHICLE}, r.road_class,
                    r.speed_kmh, r.n0, r.n00, N_FREQ, BAND_HZ, *extra)
    hit = store.load(key)
    if isinstance(hit, SkyhookTuning):
        return hit
    out = _tune(p, force_limit)
    store.store(key, out)
    return out
