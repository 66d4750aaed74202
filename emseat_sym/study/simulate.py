"""Stage 6 — simulate: the paper's C-road study, single runs and batches.

A study puts every controller on one road realization, each without (``clean``) and
with (``disturbed``) the pulse force on the seat:

* ``passive`` — no current (Eq. 1);
* ``sfc`` — state feedback with the gains printed in the paper's Eq. 34, so the
  comparison with the paper's numbers is like for like;
* ``sfc_derived`` — state feedback with the gains this toolkit derives from ζ, ωn;
* ``ismc`` — integral sliding mode with the paper's c0, c1, ε, λ.

The closed loop of each runs as CasADi-generated C (or CasADi's own evaluation where no
compiler exists), and every run is checked for armature contact.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Mapping

import numpy as np

from emseat_sym._atomic import atomic_write
from emseat_sym.backends.closed_loop import OUTPUT_NAMES, closed_loop, initial_state, param_vector
from emseat_sym.toolchain.codegen import ArrayCall, build_function
from emseat_sym.errors import ContactError, ParameterError
from emseat_sym.params import Params
from emseat_sym.progress import say
from emseat_sym.derivation import Derivation, derivation_dict, derive
from emseat_sym.study.road import RoadProfile, road_from_params

__all__ = [
    "RUNS",
    "CASES",
    "disturbance_signal",
    "RunResult",
    "Simulator",
    "build_simulator",
    "check_contact",
    "Study",
    "run_study",
    "study_results",
    "study_traces",
    "check_measurable",
    "reproduce",
]

RUNS = ("passive", "sfc", "sfc_derived", "ismc")
CASES = ("clean", "disturbed")


def disturbance_signal(params: Params, t: np.ndarray) -> np.ndarray:
    """The pulse force on the seat at times ``t`` (s), N, positive downward (Sec. 4.2).

    Amplitude ``d_amp`` during the first ``d_width`` of every ``d_period``, from
    ``d_delay`` on, zero otherwise; ``t`` lies on the step grid k·dt and the edges are
    rounded to whole steps.
    """
    dp = params.disturbance
    dt = params.sim.dt
    # Whole samples, so that floating-point remainders cannot move an edge by a step:
    # 0.75 s of a 5 s period is exactly 750 samples at 1 ms.
    k = np.rint(np.asarray(t, dtype=float) / dt).astype(np.int64)
    k_delay = int(round(dp.d_delay / dt))
    k_period = max(1, int(round(dp.d_period / dt)))
    k_width = int(round(dp.d_width * dp.d_period / dt))
    on = (k >= k_delay) & (np.mod(k - k_delay, k_period) < k_width)
    return np.where(on, dp.d_amp, 0.0)


@dataclass(frozen=True)
class RunResult:
    """One run's traces, one value per step at t_k = k dt.

    Attributes
    ----------
    run, case : str
    t : numpy.ndarray
        Times, s.
    zr, d : numpy.ndarray
        Road height (m) and seat disturbance (N, positive downward).
    y : numpy.ndarray
        Outputs, rows as in :data:`emseat_sym.backends.closed_loop.OUTPUT_NAMES`.
    ratio : float
        Target y_d = ratio · z_c.
    engine : str
        ``c`` or ``casadi_vm``.
    """

    run: str
    case: str
    t: np.ndarray
    zr: np.ndarray
    d: np.ndarray
    y: np.ndarray
    ratio: float
    engine: str

    def __getitem__(self, name: str) -> np.ndarray:
        return self.y[OUTPUT_NAMES.index(name)]

    @property
    def zs(self):
        """Seat displacement, m."""
        return self["z_s"]

    @property
    def zc(self):
        """Body displacement, m."""
        return self["z_c"]

    @property
    def yd(self):
        """Target seat displacement, m."""
        return self.ratio * self["z_c"]

    @property
    def acc(self):
        """Seat acceleration, m/s²."""
        return self["acc"]


def check_contact(t, y: np.ndarray, params: Params) -> None:
    """Raise :class:`ContactError` at the first step where a gap is at or below delta_min.

    A non-finite state counts as contact too: it only arises once a gap has closed.
    """
    mg = params.magnet
    zs, zc = y[OUTPUT_NAMES.index("z_s")], y[OUTPUT_NAMES.index("z_c")]
    d_up = mg.z0 + zc - zs
    d_lo = mg.gap_total - d_up
    bad = ~np.isfinite(d_up) | (d_up <= mg.delta_min) | (d_lo <= mg.delta_min)
    if bad.any():
        k = int(np.argmax(bad))
        up, lo = float(d_up[k]), float(d_lo[k])
        magnet = "upper" if not np.isfinite(up) or up <= lo else "lower"
        raise ContactError(float(t[k]), up if magnet == "upper" else lo, magnet, mg.delta_min)


@dataclass(frozen=True)
class Simulator:
    """Compiled whole-run functions of each controller for a fixed step count.

    Attributes
    ----------
    params : Params
    derivation : Derivation
    runs : dict of str to callable
        ``(x0, W, p, pc) -> (X_next, Y)`` per controller name.
    engine : str
        ``c`` if every function is compiled C, else ``casadi_vm``.
    n_steps : int
    builds : dict of str to dict
        Per controller: ``engine``, ``source_sha256`` of the generated C and ``so_path``
        of the compiled object (None on the VM).
    """

    params: Params
    derivation: Derivation
    runs: Mapping[str, Callable]
    engine: str
    n_steps: int
    builds: Mapping[str, Mapping] = field(default_factory=dict)

    def simulate(self, run: str, zr, d, p=None, pc=None, case: str = "clean") -> RunResult:
        """Run one controller on road ``zr`` (m) with disturbance ``d`` (N).

        Raises
        ------
        ParameterError
            If ``run`` is unknown or the inputs do not have ``n_steps`` samples.
        ContactError
            If the armature reaches a magnet.
        """
        if run not in self.runs:
            raise ParameterError(f"run = {run!r} is not allowed; choose one of "
                                 f"{', '.join(self.runs)}")
        zr = np.asarray(zr, dtype=float)
        d = np.asarray(d, dtype=float)
        if zr.shape != (self.n_steps,) or d.shape != (self.n_steps,):
            raise ParameterError(f"road and disturbance must have {self.n_steps} samples; "
                                 f"got {zr.shape} and {d.shape}")
        p = param_vector(self.params) if p is None else np.asarray(p, dtype=float)
        pc = p if pc is None else np.asarray(pc, dtype=float)
        _, Y = self.runs[run](initial_state(), np.vstack([zr, d]), p, pc)
        Y = np.array(Y)
        t = np.arange(self.n_steps) * self.params.sim.dt
        check_contact(t, Y, self.params)
        return RunResult(run=run, case=case, t=t, zr=zr, d=d, y=Y,
                         ratio=float(self.params.control.ratio), engine=self.engine)


def build_simulator(params: Params | None = None, derivation: Derivation | None = None,
                    engine: str = "c", runs=RUNS, cache_dir=None) -> Simulator:
    """Generate, compile and load the whole-run function of each controller.

    Parameters
    ----------
    params : Params, optional
    derivation : Derivation, optional
        Reused if given (it must come from the same ``params``).
    engine : {"c", "casadi_vm"}
        ``c`` compiles with the system compiler (falling back to the VM with a warning if
        there is none); ``casadi_vm`` skips compilation.
    runs : sequence of str
    cache_dir : path, optional
        Where compiled objects are kept (default: the user cache).
    """
    params = Params() if params is None else params
    if engine not in ("c", "casadi_vm"):
        raise ParameterError(f"engine = {engine!r} is not allowed; choose one of c, casadi_vm")
    d = derive(params) if derivation is None else derivation
    fns, builds = {}, {}
    for name in runs:
        fn = closed_loop(d.laws[name], params.sim.dt).run(params.n_steps)
        if engine == "c":
            built = build_function(fn, cache_dir=cache_dir)
            # NumPy buffers straight into the function: no DM conversion of 30 000 columns.
            fns[name] = built.array_call()
            builds[name] = {"engine": built.engine, "source_sha256": built.source_sha256,
                            "so_path": None if built.so_path is None else str(built.so_path)}
        else:
            fns[name] = ArrayCall(fn)
            builds[name] = {"engine": "casadi_vm", "source_sha256": None, "so_path": None}
    engines = {b["engine"] for b in builds.values()}
    eng = "c" if engines == {"c"} else "casadi_vm"
    return Simulator(params=params, derivation=d, runs=fns, engine=eng,
                     n_steps=params.n_steps, builds=builds)


@dataclass(frozen=True)
class Study:
    """The paper's study: every RUN × CASE on one road.

    Attributes
    ----------
    params : Params
    derivation : Derivation
    road : RoadProfile
    results : dict of (run, case) to RunResult
    engine : str
    seconds : dict of str to float
        Wall time of the stages (derive+build, simulate).
    builds : dict of str to dict
        As :attr:`Simulator.builds`.
    """

    params: Params
    derivation: Derivation
    road: RoadProfile
    results: Mapping
    engine: str
    seconds: Mapping = field(default_factory=dict)
    builds: Mapping = field(default_factory=dict)


def run_study(params: Params | None = None, progress: bool = False, engine: str = "c",
              cache_dir=None, derivation: Derivation | None = None) -> Study:
    """Build the simulator and run every controller, clean and disturbed.

    ``derivation`` is reused if given (it must come from the same ``params``).
    """
    params = Params() if params is None else params
    t0 = time.perf_counter()
    say(progress, "deriving the controllers and generating the closed-loop C ...")
    sim = build_simulator(params, derivation=derivation, engine=engine, cache_dir=cache_dir)
    t1 = time.perf_counter()
    road = road_from_params(params)
    dist = {"clean": np.zeros(params.n_steps),
            "disturbed": disturbance_signal(params, road.t)}
    results = {}
    for run in RUNS:
        for case in CASES:
            say(progress, f"  {run:12s} {case:9s} ({sim.engine})")
            results[(run, case)] = sim.simulate(run, road.zr, dist[case], case=case)
    t2 = time.perf_counter()
    return Study(params=params, derivation=sim.derivation, road=road, results=results,
                 engine=sim.engine, seconds={"derive_and_build": t1 - t0, "simulate": t2 - t1},
                 builds=sim.builds)


def study_results(study: Study) -> dict:
    """The ``results.json`` object of a study."""
    from emseat_sym.evaluation.metrics import measure_run
    import casadi
    import control
    import sympy
    p = study.params
    runs: dict = {r: {} for r in RUNS}
    for case in CASES:
        ref = None
        for run in RUNS:
            r = study.results[(run, case)]
            m = measure_run(r.acc, r.zs, r.yd, r["i_upper"], r["i_lower"], p.sim.dt,
                            p.magnet.V_bat, acc_rms_reference=ref)
            if run == "passive":
                ref = m.acc_rms
            # The stroke uses up the armature's travel between the magnets (Eq. 9–11).
            runs[run][case] = {**m.to_dict(), "stroke_max": float(np.max(np.abs(r.zs - r.zc)))}
    road = study.road
    return {
        "config": p.to_dict(),
        "road": {"class": road.road_class, "speed_kmh": p.road.speed_kmh,
                 "noise_convention": road.noise_convention, "seed": road.seed,
                 "rms_m": float(road.rms)},
        "runs": runs,
        "derive": derivation_dict(study.derivation),
        "meta": {"engine": study.engine, "seconds": dict(study.seconds),
                 "builds": {k: dict(v) for k, v in study.builds.items()},
                 "versions": {"sympy": sympy.__version__, "casadi": casadi.__version__,
                              "control": control.__version__, "numpy": np.__version__},
                 "disturbance_direction": "positive = downward on the seat"},
    }


def study_traces(study: Study) -> dict:
    """The ``traces.npz`` arrays: ``t``, ``zr`` and ``RUN/CASE/<signal>``."""
    out = {"t": study.road.t, "zr": study.road.zr}
    for (run, case), r in study.results.items():
        key = f"{run}/{case}"
        out[f"{key}/zs"] = r.zs
        out[f"{key}/zc"] = r.zc
        out[f"{key}/zt"] = r["z_t"]
        out[f"{key}/acc"] = r.acc
        out[f"{key}/i_upper"] = r["i_upper"]
        out[f"{key}/i_lower"] = r["i_lower"]
        out[f"{key}/d"] = r.d
    return out


def check_measurable(params: Params) -> None:
    """Raise ParameterError unless a run can carry every ISO 2631-1 measure.

    The Wk weighting needs a sample rate well above its 100 Hz band limit, and MTVV a
    record of at least its 1 s window.
    """
    from emseat_sym.evaluation.metrics import WK_FS_MIN
    dt, t_end = params.sim.dt, params.sim.t_end
    if 1.0 / dt <= WK_FS_MIN:
        raise ParameterError(
            f"dt = {dt!r} s samples at {1 / dt:g} Hz, too slow for the ISO 2631-1 Wk "
            f"weighting; allowed (0, {1 / WK_FS_MIN:g}) s")
    if params.n_steps * dt < 1.0:
        raise ParameterError(
            f"t_end = {t_end!r} s is shorter than the 1 s MTVV window; allowed [1, inf) s")


def reproduce(params: Params | None = None, out_dir="out", progress: bool = True,
              engine: str = "c", cache_dir=None) -> dict:
    """Run the study and write results.json, traces.npz, the figures and report.md.

    Every run finishes (or fails, e.g. on armature contact) before anything is written;
    each file is then written atomically.

    Returns
    -------
    dict
        The results object written to ``results.json``.
    """
    from emseat_sym.reporting.plots import save_figures, study_figures
    from emseat_sym.reporting.report import write_report_md, write_results_json
    params = Params() if params is None else params
    check_measurable(params)
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ParameterError(f"--out {str(out)!r} exists and is not a folder")
    study = run_study(params, progress=progress, engine=engine, cache_dir=cache_dir)
    results = study_results(study)
    traces = study_traces(study)
    say(progress, "measuring and drawing ...")
    figs = study_figures(traces, ratio=params.control.ratio, i_max=params.magnet.i_max)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ParameterError(f"--out {str(out)!r} cannot be created: "
                             f"{exc.strerror or exc}") from None
    write_results_json(out / "results.json", results)
    atomic_write(out / "traces.npz", lambda fh: np.savez_compressed(fh, **traces))
    files = save_figures(figs, out)
    write_report_md(out / "report.md", results, files)
    say(progress, f"wrote {out}/results.json, traces.npz, report.md and {len(files)} figures")
    return results
