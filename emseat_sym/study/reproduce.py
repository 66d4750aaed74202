"""Stage 6 — reproduce: run the study and write its files (``emseat reproduce``).

The files are ``results.json`` (schema in :mod:`emseat_sym.study.results`), ``traces.npz``,
the figures and ``report.md``; every run finishes before anything is written.

Examples
--------
>>> from emseat_sym.params import Params
>>> check_measurable(Params())  # 1 kHz and 30 s carry every ISO 2631-1 measure
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from emseat_sym._atomic import atomic_write
from emseat_sym.errors import ParameterError
from emseat_sym.params import Params
from emseat_sym.progress import say
from emseat_sym.study.results import study_results, study_traces
from emseat_sym.study.simulate import run_study

__all__ = ["check_measurable", "reproduce"]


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
    from emseat_sym.reporting.comfort_figures import comfort_figures
    from emseat_sym.reporting.plots import save_figures, study_figures
    from emseat_sym.reporting.report import write_report_md
    from emseat_sym.reporting.text import write_results_json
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
    figs.update(comfort_figures(study, traces, results))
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
