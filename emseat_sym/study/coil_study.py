"""The study on the real actuator: the feasibility audit and every run on the coil plant.

* :func:`audit_study` — the ideal-current study's currents judged as coil currents
  (:func:`emseat_sym.evaluation.actuator.audit_run`): the voltage each coil would need,
  per ideal-drive run and case; :func:`paper_verdict` is the one line about the paper's
  design (the run with the printed gains, undisturbed);
* :func:`coil_study` — every run of the registry on the coil plant
  (:mod:`emseat_sym.backends.coil_loop`) under its drive at the parameters' V_bat:
  comfort, coil currents and voltages, time in voltage saturation and the energies
  (battery, copper loss, change of field energy, mechanical work; the paper's
  charge-based estimate under ``energy_J_per_h``);
* :func:`reproduce_coil` — ``emseat reproduce --plant coil``: results.json, traces.npz,
  the currents and voltage figures and report.md.

Armature contact stops a coil run with a :class:`~emseat_sym.errors.ContactError` (time
and gap), as on the ideal plant.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

import emseat_sym.runs as registry
from emseat_sym.backends.coil_loop import (OUTPUT_NAMES, STATE_NAMES, check_contact,
                                           coil_loop, coil_param_vector, coil_resistance,
                                           energy_balance, initial_state)
from emseat_sym.evaluation.actuator import verdict_sentence
from emseat_sym.params import Params
from emseat_sym.progress import say

__all__ = ["audit_study", "paper_verdict", "CoilRun", "CoilStudy",
           "build_coil_runs", "coil_study", "coil_measures", "coil_results", "coil_traces",
           "reproduce_coil", "COIL_TRACES"]

COIL_TRACES = ("z_s", "z_c", "acc", "i_upper", "i_lower", "u_upper", "u_lower", "sat_frac")
"""Signals of each coil run kept in ``traces.npz`` (m, m/s², A, V, 1)."""


def _inputs(params: Params):
    from emseat_sym.study.disturbance import disturbance_signal
    from emseat_sym.study.road import road_from_params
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
    from emseat_sym.evaluation.actuator import audit_run
    params = Params() if params is None else params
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
    from emseat_sym.cache import ContentCache
    params = Params() if params is None else params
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


@dataclass(frozen=True)
class CoilRun:
    """One run on the coil plant: outputs (rows :data:`OUTPUT_NAMES`) and its energies."""

    run: str
    case: str
    drive: str
    t: np.ndarray
    y: np.ndarray
    energy: Mapping

    def __getitem__(self, name: str) -> np.ndarray:
        return self.y[OUTPUT_NAMES.index(name)]


@dataclass(frozen=True)
class CoilStudy:
    """Every run × case on the coil plant."""

    params: Params
    results: Mapping
    engine: str
    R_ohm: float
    builds: Mapping = field(default_factory=dict)


def build_coil_runs(params: Params, derivation=None, runs=None, engine: str = "c",
                    cache_dir=None) -> dict:
    """``{run: (callable (x0, W, p, pc, pk) -> (X, Y), drive)}`` on the coil plant."""
    from emseat_sym.derivation import derive
    from emseat_sym.toolchain.codegen import ArrayCall, build_function
    d = derive(params) if derivation is None else derivation
    fns = {}
    for name in (tuple(registry.RUNS) if runs is None else runs):
        run = registry.get_run(name)
        fn = coil_loop(d.laws[name], params, run.drive).run(params.n_steps)
        if engine == "c":
            built = build_function(fn, cache_dir=cache_dir)
            fns[name] = (built.array_call(), run.drive, built.engine)
        else:
            fns[name] = (ArrayCall(fn), run.drive, "casadi_vm")
    return fns


def simulate_coil(fn, drive: str, params: Params, zr, d, run: str, case: str,
                  p=None, pk=None) -> CoilRun:
    """One coil run; raises ContactError if the armature reaches a magnet."""
    from emseat_sym.backends.closed_loop import param_vector
    p = param_vector(params) if p is None else p
    pk = coil_param_vector(params) if pk is None else pk
    x0 = initial_state(params, drive)
    _, Y = fn(x0, np.vstack([zr, d]), p, p, pk)
    Y = np.array(Y)
    t = np.arange(params.n_steps) * params.sim.dt
    check_contact(t, Y, params, run=run, case=case)
    # The last column holds the state at t_{N-1}: the balance is taken up to there.
    X_end = Y[:len(STATE_NAMES), -1]
    return CoilRun(run=run, case=case, drive=drive, t=t, y=Y,
                   energy=energy_balance(X_end, x0, params))


def coil_study(params: Params | None = None, progress: bool = False, engine: str = "c",
               cache_dir=None, derivation=None) -> CoilStudy:
    """Every run of the registry, every case, on the coil plant at the parameters' V_bat."""
    params = Params() if params is None else params
    say(progress, "building the coil-plant closed loops ...")
    fns = build_coil_runs(params, derivation, engine=engine, cache_dir=cache_dir)
    road, dist = _inputs(params)
    results = {}
    for run, (fn, drive, _) in fns.items():
        for case in registry.CASES:
            say(progress, f"  {run:12s} {case:9s} (coil plant, {drive} drive)")
            results[(run, case)] = simulate_coil(fn, drive, params, road.zr, dist[case],
                                                 run, case)
    engines = {e for _, _, e in fns.values()}
    return CoilStudy(params=params, results=results,
                     engine="c" if engines == {"c"} else "casadi_vm",
                     R_ohm=coil_resistance(params),
                     builds={r: {"engine": e, "drive": dr} for r, (_, dr, e) in fns.items()})


def coil_measures(r: CoilRun, params: Params, acc_rms_reference=None) -> dict:
    """Comfort, coil and energy measures of one coil run."""
    from emseat_sym.evaluation.metrics import measure_run
    m = measure_run(r["acc"], r["z_s"], params.control.ratio * r["z_c"], r["i_upper"],
                    r["i_lower"], params.sim.dt, params.magnet.V_bat,
                    acc_rms_reference=acc_rms_reference).to_dict()
    u = np.maximum(np.abs(r["u_upper"]), np.abs(r["u_lower"]))
    e = r.energy
    return {**m, "stroke_max": float(np.max(np.abs(r["z_s"] - r["z_c"]))),
            "drive": r.drive,
            "voltage_max_V": float(np.max(u)), "voltage_rms_V": float(np.sqrt(np.mean(u ** 2))),
            "saturation_s": float(np.sum(r["sat_frac"]) * params.sim.dt),
            "saturation_frac": float(np.mean(r["sat_frac"])),
            "E_battery_J": e["E_bat_J"], "E_resistive_J": e["E_R_J"],
            "E_field_change_J": e["dW_field_J"], "E_mechanical_J": e["E_mech_J"],
            "energy_balance_relative": e["relative"],
            "energy_J_per_h_label": "the paper's charge-based estimate V_bat x mean current"
                                    " x 1 h"}


def coil_results(study: CoilStudy) -> dict:
    """The ``results.json`` object of a coil study (runs → cases → measures)."""
    p = study.params
    runs: dict = {r: {} for r in registry.RUNS if (r, next(iter(registry.CASES))) in
                  study.results}
    for case in registry.CASES:
        ref = coil_measures(study.results[(registry.REFERENCE_RUN, case)], p)["acc_rms"]
        for run in runs:
            runs[run][case] = coil_measures(study.results[(run, case)], p, ref)
    return {"plant": "coil", "config": p.to_dict(), "runs": runs,
            "coil": {"R_ohm": study.R_ohm, "V_bat_V": p.magnet.V_bat,
                     "drive_mode": p.driver.drive, "substeps": p.driver.current_substeps},
            "meta": {"engine": study.engine, "builds": dict(study.builds)}}


def coil_traces(study: CoilStudy) -> dict:
    """``t`` and ``RUN/CASE/<signal>`` for :data:`COIL_TRACES`."""
    from emseat_sym.study.results import trace_key
    first = next(iter(study.results.values()))
    out = {"t": first.t}
    for (run, case), r in study.results.items():
        for name in COIL_TRACES:
            out[trace_key(run, case, name)] = r[name]
    return out


def reproduce_coil(params: Params | None = None, out_dir="out", progress: bool = True,
                   engine: str = "c", cache_dir=None) -> dict:
    """Run :func:`coil_study` and write results.json, traces.npz, figures and report.md.

    The folder is checked before the study runs and the set replaces the previous one
    at once, as for the ideal-current study (:mod:`emseat_sym.study.outdir`).
    """
    from emseat_sym._atomic import atomic_write
    from emseat_sym.reporting.actuator_section import coil_report_md
    from emseat_sym.reporting.coil_plots import coil_figures
    from emseat_sym.reporting.plots import save_figures
    from emseat_sym.reporting.text import write_results_json
    from emseat_sym.study.files import write_traces_npz
    from emseat_sym.study.outdir import staged_output
    from emseat_sym.study.results import new_run_id
    params = Params() if params is None else params
    with staged_output(out_dir, new_run_id(params.road.seed)) as staged:
        stage = staged.stage
        study = coil_study(params, progress=progress, engine=engine, cache_dir=cache_dir)
        results = coil_results(study)
        traces = coil_traces(study)
        figs = coil_figures(traces, i_max=params.magnet.i_max, V_bat=params.magnet.V_bat)
        write_results_json(stage / "results.json", results)
        write_traces_npz(stage / "traces.npz", traces)
        files = save_figures(figs, stage)
        atomic_write(stage / "report.md",
                     lambda fh: fh.write(coil_report_md(results, files).encode("utf-8")))
        staged.commit()
    say(progress, f"wrote {out_dir}/results.json, traces.npz, report.md and {len(files)} "
                  "figures")
    return results
