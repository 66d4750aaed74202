"""The feasibility audit: the ideal-current study's currents judged as coil currents.

* :func:`audit_study` — per ideal-drive run and case, the voltage each coil would need to
  carry the commanded current (:func:`emseat_sym.evaluation.actuator.audit_run`);
* :func:`paper_verdict` — the one line about the paper's design (the run with the
  printed gains, undisturbed), kept in the content cache.

The study on the coil actuator itself is :func:`emseat_sym.study.simulate.run_study`
with ``actuator="coil"``.
"""

from __future__ import annotations

import numpy as np

import emseat_sym.runs as registry
from emseat_sym.cache import ContentCache
from emseat_sym.evaluation.actuator import audit_run, verdict_sentence
from emseat_sym.params import Params, as_params
from emseat_sym.study.disturbance import disturbance_signal
from emseat_sym.study.road import road_from_params

__all__ = ["audit_study", "paper_verdict"]


def _inputs(params: Params):
    road = road_from_params(params)
    dist = {c.name: disturbance_signal(params, road.t) if c.disturbed
            else np.zeros(params.n_steps) for c in registry.CASES.values()}
    return road, dist


def audit_study(params: Params | None = None, runs=None, cases=None, engine: str = "c",
                cache_dir=None, derivation=None) -> dict:
    """``{run: {case: audit}}`` of the ideal-current runs (those with current).

    Parameters
    ----------
    runs : sequence of str, optional
        Default: every controlled run with the ideal current drive.
    cases : sequence of str, optional
        Default: every case.
    """
    from emseat_sym.study.simulate import build_simulator
    params = as_params(params)
    runs = [r.name for r in registry.ideal_runs() if r.controlled] if runs is None else \
        [registry.get_run(r).name for r in runs]
    cases = list(registry.CASES) if cases is None else list(cases)
    sim = build_simulator(params, derivation=derivation, engine=engine, runs=runs,
                          cache_dir=cache_dir)
    road, dist = _inputs(params)
    out: dict = {}
    for run in runs:
        out[run] = {}
        for case in cases:
            r = sim.simulate(run, road.zr, dist[case], case=case)
            out[run][case] = audit_run(r.zs, r.zc, r["i_upper"], r["i_lower"],
                                       params.sim.dt, params)
    return out


def paper_verdict(params: Params | None = None, engine: str = "c", cache_dir=None,
                  derivation=None) -> dict:
    """The audit of the paper's design (printed gains, undisturbed) and its sentence.

    It needs one simulated run; the result is kept in the content cache
    (:class:`~emseat_sym.cache.ContentCache`, keyed by every parameter and the package's
    source), so that a repeated ``emseat derive`` does not simulate again.
    """
    params = as_params(params)
    store = ContentCache("actuator_verdict")
    key = store.key(params.to_dict(), engine)
    hit = store.load(key)
    if isinstance(hit, dict):
        return hit
    run = registry.find_run(registry.LAW_SFC, registry.PAPER_GAINS).name
    case = next(iter(registry.CASES))
    a = audit_study(params, runs=[run], cases=[case], engine=engine, cache_dir=cache_dir,
                    derivation=derivation)[run][case]
    out = {"run": run, "case": case, **a, "verdict": verdict_sentence(run, a)}
    store.store(key, out)
    return out
