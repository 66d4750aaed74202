"""Tuning and checking the H2 / LQG comfort law on its linear model.

While no current saturates, the ideal current sources make the force the law asks for
exactly (Eq. 27 inverts Eq. 5), so the seat under the law
(:mod:`emseat_sym.control.laws.h2`) is the linear sampled loop of
:func:`~emseat_sym.control.h2_synthesis.loop_matrices`: the car, the road's shaping
filter and the Wk weighting discretized at the sample time, and the law's Kalman filter
and gain. On the road's white noise its RMS outputs come from the discrete Lyapunov
equation (python-control's ``dlyap``): a_w² is the squared H2 norm from the noise to
the Wk-weighted seat acceleration times the noise's PSD.

:func:`tune_h2` finds the stroke weight ρ_t at which the loop's RMS stroke equals the
conventional seat's (:func:`~emseat_sym.study.baselines.conventional_seat`) on the same
model, by Brent's method on log ρ_t (the stroke falls as ρ_t grows), and gives the
verdict on the weight the law carries: the closed loop's spectral radius (below 1:
stable), its a_w, stroke and force against the paper's passive seat and the conventional
seat, and the frontier of a_w against stroke over :data:`FRONTIER_WEIGHTS`. The result is
kept in the content cache under the values it reads. It is a model: the study's
time-domain runs of the law (with the current limit and the magnets' force) are the
numbers reported.

A controller on a microcontroller reads, computes and writes within a sample, so its
force comes up to one sample late. The family's own design crosses over near 180 Hz at
dt = 1 ms and tolerates about 0.64 ms of delay, so its linear loop is unstable when the
force comes one sample late. :func:`delay_weights` gives the design values a seat to be
built runs (the sizing's, :func:`~emseat_sym.study.comfort.delay_derivation`): the
family's weights with the frequency-shaped force weight ρ_h at the corner
:data:`FORCE_HF_HZ` (the force above it costs ρ_h F_h², F_h = s/(s + ω_h) F), ρ_h the
smallest at which the law's delay margin on its design model reaches
:data:`DELAY_MARGIN_SAMPLES` samples (Brent's method on log ρ_h, rounded up to three
digits). The shaped weight rolls the law off above f_h and leaves the comfort band below
it nearly as it was: a larger force weight ρ_F reaches the same margin only by giving
up most of the comfort (:func:`delay_frontier` gives both, with the linear loop's a_w
with the force one sample late).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace

from emseat_sym.cache import ContentCache
from emseat_sym.control import h2_synthesis as syn
from emseat_sym.control.car_linear import VEHICLE
from emseat_sym.control.delay_margin import delay_margin, late_loop_measures
from emseat_sym.control.laws import h2 as law
from emseat_sym.params import Params, as_params
from emseat_sym.runs import CONVENTIONAL_RUN, REFERENCE_RUN
from emseat_sym.study.baselines import conventional_seat

__all__ = ["FRONTIER_WEIGHTS", "H2Tuning", "tune_h2", "loop_at", "weights_within",
           "FORCE_HF_HZ", "DELAY_MARGIN_SAMPLES", "law_delay_margin", "delay_weights",
           "delay_frontier"]

FRONTIER_WEIGHTS = (100.0, 300.0, 1000.0, 3000.0, 10000.0, 30000.0)
"""Stroke weights ρ_t of the frontier, (m/s²)²/m²."""

_BRACKET = (1.0, 1e6)
_FORCE_DECADES = 6.0
"""Decades above the law's own force weight that :func:`weights_within` searches."""


@dataclass(frozen=True)
class H2Tuning:
    """The stroke weight that holds the conventional seat's travel, and the verdict.

    Attributes
    ----------
    travel_weight : float
        ρ_t at the conventional seat's RMS stroke, (m/s²)²/m².
    used_travel_weight : float
        The ρ_t the law carries (:data:`~emseat_sym.control.laws.h2.TRAVEL_WEIGHT`).
    spectral_radius : float
        Largest |eigenvalue| of the law's sampled linear loop, 1 (< 1: stable).
    a_w, travel_rms, force_rms : float
        The law's RMS Wk-weighted seat acceleration (m/s²), stroke (m) and force (N).
    passive_a_w, passive_travel_rms : float
        The paper's passive seat on the same model.
    conventional_a_w, conventional_travel_rms : float
        The conventional seat on the same model (the travel limit).
    reduction_vs_passive_pct, reduction_vs_conventional_pct : float
        100 (1 − a_w / a_w of the seat compared with).
    frontier : tuple of (float, float, float, float)
        (ρ_t, a_w, RMS stroke, RMS force) over :data:`FRONTIER_WEIGHTS`.
    force_weight, velocity_noise, stroke_noise, force_noise, leak_hz : float
        The law's other design values.
    evaluations : int
        Syntheses the search needed.
    """

    travel_weight: float
    used_travel_weight: float
    spectral_radius: float
    a_w: float
    travel_rms: float
    force_rms: float
    passive_a_w: float
    passive_travel_rms: float
    conventional_a_w: float
    conventional_travel_rms: float
    reduction_vs_passive_pct: float
    reduction_vs_conventional_pct: float
    frontier: tuple
    force_weight: float
    velocity_noise: float
    stroke_noise: float
    force_noise: float
    leak_hz: float
    evaluations: int

    def to_dict(self) -> dict:
        """Plain dict for results files (the frontier as a list of rows)."""
        out = asdict(self)
        out["frontier"] = [list(row) for row in self.frontier]
        return out


def loop_at(params: Params, travel_weight: float,
            estimated: syn.Estimator | None = None) -> syn.LoopMeasures:
    """The linear loop's measures of the law with stroke weight ``travel_weight``
    (``estimated``: the law's :func:`~emseat_sym.control.h2_synthesis.estimator` at
    ``params``, which no stroke weight changes, computed once for a search)."""
    weights = replace(law.WEIGHTS, travel=float(travel_weight))
    return syn.closed_loop_measures(syn.synthesize(params, weights, estimated))


def _tune(p: Params) -> H2Tuning:
    from scipy.optimize import brentq
    leak = law.WEIGHTS.leak_hz
    passive = syn.passive_measures(p, leak)
    conv = syn.passive_measures(p.with_overrides(conventional_seat(p)), leak)
    est = syn.estimator(p, law.WEIGHTS)     # the same filter for every stroke weight
    count = [0]

    def excess(log_w):
        count[0] += 1
        return math.log(loop_at(p, 10.0 ** log_w, est).travel_rms / conv.travel_rms)

    lo, hi = (math.log10(b) for b in _BRACKET)
    best = 10.0 ** brentq(excess, lo, hi, xtol=1e-6)
    used = loop_at(p, law.TRAVEL_WEIGHT, est)
    frontier = []
    for w in FRONTIER_WEIGHTS:
        m = loop_at(p, w, est)
        frontier.append((w, m.a_w, m.travel_rms, m.force_rms))
    wt = law.WEIGHTS
    return H2Tuning(
        travel_weight=best, used_travel_weight=float(law.TRAVEL_WEIGHT),
        spectral_radius=used.spectral_radius, a_w=used.a_w, travel_rms=used.travel_rms,
        force_rms=used.force_rms, passive_a_w=passive.a_w,
        passive_travel_rms=passive.travel_rms, conventional_a_w=conv.a_w,
        conventional_travel_rms=conv.travel_rms,
        reduction_vs_passive_pct=100.0 * (1.0 - used.a_w / passive.a_w),
        reduction_vs_conventional_pct=100.0 * (1.0 - used.a_w / conv.a_w),
        frontier=tuple(frontier), force_weight=wt.force, velocity_noise=wt.velocity_noise,
        stroke_noise=wt.stroke_noise, force_noise=wt.force_noise, leak_hz=wt.leak_hz,
        evaluations=count[0])


def tune_h2(params: Params | None = None) -> H2Tuning:
    """The stroke weight and the verdict for ``params`` (see the module notes), kept in
    the content cache under the values it reads (vehicle, road spectrum, sample time)."""
    p = as_params(params)
    r = p.road
    store = ContentCache("h2_tuning")
    key = store.key({n: getattr(p.vehicle, n) for n in VEHICLE}, r.road_class,
                    r.speed_kmh, r.n0, r.n00, p.sim.dt, asdict(law.WEIGHTS),
                    FRONTIER_WEIGHTS)
    hit = store.load(key)
    if isinstance(hit, H2Tuning):
        return hit
    out = _tune(p)
    store.store(key, out)
    return out


def _travel_weight_at(p: Params, force_weight: float, travel_rms: float,
                      est: syn.Estimator) -> float:
    """ρ_t at which the loop with force weight ``force_weight`` strokes ``travel_rms``."""
    from scipy.optimize import brentq

    def excess(log_w):
        m = syn.closed_loop_measures(syn.synthesize(p, replace(
            law.WEIGHTS, travel=10.0 ** log_w, force=force_weight), est))
        return math.log(m.travel_rms / travel_rms)

    lo, hi = (math.log10(b) for b in _BRACKET)
    if excess(lo) <= 0.0:
        return _BRACKET[0]
    return 10.0 ** brentq(excess, lo, hi, xtol=1e-3)


def _weights_within(p: Params, force_limit: float) -> law.H2Weights:
    from scipy.optimize import brentq
    leak = law.WEIGHTS.leak_hz
    conv = syn.passive_measures(p.with_overrides(conventional_seat(p)), leak).travel_rms
    est = syn.estimator(p, law.WEIGHTS)     # no force or stroke weight changes the filter

    def at(log_f):
        wf = 10.0 ** log_f
        wt = _travel_weight_at(p, wf, conv, est)
        m = syn.closed_loop_measures(syn.synthesize(p, replace(law.WEIGHTS, travel=wt,
                                                                force=wf), est))
        return wt, m

    def excess(log_f):
        return math.log(at(log_f)[1].force_rms / force_limit)

    lo = math.log10(law.FORCE_WEIGHT)
    hi = lo + _FORCE_DECADES
    # a bound the loop cannot meet within the decades: the heaviest force weight tried
    log_f = hi if excess(hi) > 0.0 else brentq(excess, lo, hi, xtol=1e-3)
    wf = float(f"{10.0 ** log_f:.3g}")
    wt = float(f"{at(math.log10(wf))[0]:.3g}")
    return replace(law.WEIGHTS, travel=wt, force=wf)


def weights_within(params: Params | None, force_limit: float) -> law.H2Weights:
    """The law's design values for an actuator whose current limit holds the force to
    ``force_limit`` (N, an RMS the design keeps to): :data:`~emseat_sym.control.laws.h2.WEIGHTS`
    where its linear loop's RMS force is within it; else the force weight ρ_F at which
    the RMS force equals ``force_limit`` (at most six decades above the law's own), each ρ_F with the stroke weight that holds the
    conventional seat's RMS stroke (both rounded to three digits, Brent's method on
    their logarithms). Kept in the content cache under the values it reads."""
    p = as_params(params)
    if loop_at(p, law.TRAVEL_WEIGHT).force_rms <= float(force_limit):
        return law.WEIGHTS
    return _cached_weights("h2_weights_within", p, (float(force_limit),),
                           lambda: _weights_within(p, float(force_limit)))


def _cached_weights(store_name: str, p: Params, extra: tuple, compute) -> law.H2Weights:
    """``compute()``'s design values, kept in the content cache under the values the
    design model reads (the car, the road's spectrum, the sample time, the family's
    own weights) and ``extra``."""
    r = p.road
    store = ContentCache(store_name)
    key = store.key({n: getattr(p.vehicle, n) for n in VEHICLE}, r.road_class,
                    r.speed_kmh, r.n0, r.n00, p.sim.dt, asdict(law.WEIGHTS), *extra)
    hit = store.load(key)
    if isinstance(hit, law.H2Weights):
        return hit
    out = compute()
    store.store(key, out)
    return out


FORCE_HF_HZ = 20.0
"""Corner f_h of the frequency-shaped force weight, Hz: above the band where the seat's
Wk-weighted acceleration has most of its power (0.5–20 Hz on the study's road)."""

DELAY_MARGIN_SAMPLES = 2.0
"""The delay margin :func:`delay_weights` holds the law to, in samples: one sample of
computation delay and one more for what the linear model leaves out (the armature on the
seat, the current loop's lag, the clipped force)."""

_HF_DECADES = (-9.0, -3.0)
"""log10 of the bracket of ρ_h that :func:`delay_weights` searches, (m/s²)²/N²."""

_INPUTS = ("dz_s", "dz_c", "stroke", "F_applied")


def law_state_space(design: syn.H2Design) -> dict:
    """The sampled law of ``design`` as the state space a design file holds (its
    ``state_space`` keys :func:`~emseat_sym.control.delay_margin.delay_margin` reads)."""
    A, B, C, D = syn.law_matrices(design)
    return {"dt_s": design.dt, "A": A, "B": B, "C": C, "D": D,
            "inputs": [{"name": n} for n in _INPUTS]}


def law_delay_margin(params: Params, weights, estimated: syn.Estimator | None = None) -> dict:
    """The delay margin (:func:`~emseat_sym.control.delay_margin.delay_margin`) of the
    law of ``weights`` on the car of ``params`` it is designed for (``estimated``: its
    filter, as :func:`~emseat_sym.control.h2_synthesis.synthesize` takes it)."""
    return delay_margin(law_state_space(syn.synthesize(params, weights, estimated)), params)


def _delay_weights(p: Params, samples: float) -> law.H2Weights:
    from scipy.optimize import brentq
    target = samples * p.sim.dt
    base = replace(law.WEIGHTS, force_hf_hz=FORCE_HF_HZ)
    est = syn.estimator(p, base)            # the shaped weight leaves the filter as it is

    def excess(log_h):
        m = law_delay_margin(p, replace(base, force_hf=10.0 ** log_h), est)
        return math.log(max(m["delay_margin_s"], 1e-12) / target)

    lo, hi = _HF_DECADES
    if excess(lo) >= 0.0:
        return replace(base, force_hf=10.0 ** lo)
    if excess(hi) < 0.0:
        return replace(base, force_hf=10.0 ** hi)   # the heaviest weight tried
    x = 10.0 ** brentq(excess, lo, hi, xtol=1e-4)
    # three digits, rounded up so that the margin stays at or above the target
    e = math.floor(math.log10(x)) - 2
    return replace(base, force_hf=math.ceil(x / 10.0 ** e) * 10.0 ** e)


def delay_weights(params: Params | None = None,
                  samples: float = DELAY_MARGIN_SAMPLES) -> law.H2Weights:
    """The family's design values with the frequency-shaped force weight that gives the
    law a delay margin of ``samples`` samples on its design model (see the module
    notes), kept in the content cache under the values it reads."""
    p = as_params(params)
    return _cached_weights("h2_delay_weights", p, (FORCE_HF_HZ, float(samples), _HF_DECADES),
                           lambda: _delay_weights(p, float(samples)))


def delay_frontier(params: Params | None = None, loaded: Params | None = None,
                   shaped=(1e-7, 1e-6, 1e-5, 1e-4), force=(1e-6, 1e-5, 1e-4)) -> list:
    """What tolerating delay costs, on the linear loop: per design, its delay margin,
    whether it is stable one sample late, and its a_w (m/s²) with the force on time and
    one sample late, against the paper's passive seat and the conventional seat of
    ``params``. The designs: the family's own, the frequency-shaped force weight ρ_h of
    ``shaped`` (at :data:`FORCE_HF_HZ`) and the force weight ρ_F of ``force``. The laws
    are designed on ``params``; the loop runs on ``loaded`` (default ``params``: the
    parameters an actuator runs with, the armature on the seat)."""
    p = as_params(params)
    lp = p if loaded is None else loaded
    leak = law.WEIGHTS.leak_hz
    passive = syn.passive_measures(p, leak).a_w
    conv = syn.passive_measures(p.with_overrides(conventional_seat(p)), leak).a_w
    designs = [("own", law.WEIGHTS)]
    designs += [("force_hf", replace(law.WEIGHTS, force_hf=h, force_hf_hz=FORCE_HF_HZ))
                for h in shaped]
    designs += [("force", replace(law.WEIGHTS, force=f)) for f in force]
    est = syn.estimator(p, law.WEIGHTS)     # no design here changes the filter
    rows = []
    for kind, w in designs:
        ss = law_state_space(syn.synthesize(p, w, est))
        m = delay_margin(ss, lp)
        on_time, late = (late_loop_measures(ss, lp, k, leak) for k in (0, 1))
        rows.append({"weight": kind, "force_weight": w.force, "force_hf": w.force_hf,
                     "force_hf_hz": w.force_hf_hz, "delay_margin_s": m["delay_margin_s"],
                     "crossover_Hz": m["crossover_Hz"],
                     "one_sample_late_stable": m["one_sample_late_stable"],
                     "a_w": on_time["a_w"], "a_w_one_sample_late": late["a_w"],
                     "travel_rms": on_time["travel_rms"], "force_rms": on_time["force_rms"],
                     **{f"reduction_{b}_pct{s}": 100.0 * (1.0 - a / ref)
                        for b, ref in ((REFERENCE_RUN, passive), (CONVENTIONAL_RUN, conv))
                        for s, a in (("", on_time["a_w"]),
                                     ("_one_sample_late", late["a_w"]))}})
    return rows
