"""Stage 6 — reproduce: run the study and write its files (``emseat reproduce``).

The files are ``results.json`` (declared in :mod:`emseat_sym.io.records`) with its
``results.schema.json``, ``measures.csv``, ``traces.npz`` and ``traces.mat``, the figures
chosen (:mod:`emseat_sym.reporting.figure_sets`: the paper's by default; PNG, PDF and/or
SVG; drawn in worker processes while the runs are measured, each file's bytes cached by
content: :mod:`emseat_sym.reporting.render`), ``report.md`` and ``report.html``, and the manifest
``emseat-output.json``. The output folder is checked before the study runs, the files
are written into a staging folder and the whole set replaces the previous one at once
(:mod:`emseat_sym.study.outdir`).
"""

from __future__ import annotations

from dataclasses import replace

from emseat_sym.evaluation.iso2631 import check_measurable
from emseat_sym.params import Params, as_params
from emseat_sym.progress import say
from emseat_sym.reporting.comfort_figures import write_bode_csv
from emseat_sym.reporting.export import save_figures
from emseat_sym.reporting.figure_sets import (DEFAULT_FIGURES, comfort_jobs, figure_plan,
                                              omitted_figures, select_figures,
                                              traced_figure_jobs)
from emseat_sym.reporting.render import figure_cache, remember_drawing, start_rendering
from emseat_sym.reporting.report import render_report_md
from emseat_sym.reporting.style import DPI_DEFAULT, check_dpi, parse_formats
from emseat_sym.study.design_reproduction import reproduction
from emseat_sym.study.ensemble import (check_ensemble, ensemble, ensemble_table_md,
                                       write_ensemble)
from emseat_sym.study.outdir import staged_output
from emseat_sym.study.results import new_run_id, study_results, study_traces
from emseat_sym.study.simulate import run_study
from emseat_sym.study.writers import StudyOutput, write_all
from emseat_sym.system.actuators import get_actuator

__all__ = ["reproduce"]


def reproduce(params: Params | None = None, out_dir="out", progress: bool = True,
              engine: str = "c", cache_dir=None, formats="png", dpi: int | None = None,
              run_id: str | None = None, plant: str = "ideal",
              seeds: int | None = None, figures=DEFAULT_FIGURES,
              design: dict | None = None, derivation=None, figure_workers=None) -> dict:
    """Run the study and write its whole file set into ``out_dir`` as one unit.

    ``out_dir`` is checked (and its staging folder created) before the study runs; every
    run finishes (or fails, e.g. on armature contact) before anything is written; the
    files are written into the staging folder, which then replaces ``out_dir``. A
    failure or interruption at any point leaves the previous set (or nothing).

    Parameters
    ----------
    params : Params, optional
        Default the paper's.
    out_dir : str or Path
        The output folder (policy in :mod:`emseat_sym.study.outdir`).
    progress : bool
        Progress lines on stderr.
    engine, cache_dir
        As for :func:`emseat_sym.study.simulate.run_study`; the figure cache
        (:func:`emseat_sym.reporting.render.figure_cache`, off with
        ``EMSEAT_FIGURE_CACHE=0``) is kept in ``cache_dir`` too.
    formats : str or sequence of str
        Figure formats, any of ``png``, ``pdf``, ``svg`` (default PNG).
    dpi : int, optional
        PNG resolution (default :data:`emseat_sym.reporting.style.DPI_DEFAULT`).
    run_id : str, optional
        Identifier of this run (default a new UUID with the seed); in
        ``results.json`` (``meta.run_id``), ``report.md`` and the manifest.
    plant : str
        The actuator every run drives (:data:`~emseat_sym.system.actuators.ACTUATORS`):
        ``ideal`` current sources (the paper's study) or ``coil``, R–L coils on the
        supply, whose runs add their voltages, saturation and energy balance. Every
        actuator writes the common file set; the Bode figures and their CSV data come
        only with an actuator whose loop python-control's linearization describes
        (:attr:`~emseat_sym.system.actuator.Actuator.linear_model`), and an actuator's
        own figures are added to it.
    seeds : int, optional
        Also run road seeds 0..seeds-1 and report every paper number over them as the
        mean with the 95 % confidence interval of the mean and the 95 % prediction
        interval of one seed (:mod:`emseat_sym.study.ensemble`): ``ensemble.json``,
        ``ensemble.md`` and a section of ``report.md``.
    figures : str or sequence of str
        Which figures to draw (:func:`~emseat_sym.reporting.figure_sets.select_figures`):
        ``paper`` (default: the paper's figures), ``all``, or figure names; the report
        names the others and how to draw them. The Bode figures' data (CSV) is written
        with them. ``results.json`` does not depend on it.
    design : dict, optional
        The claims of the design file the study runs
        (:func:`~emseat_sym.study.design_reproduction.design_claims`, with ``plant`` its
        actuator): ``results.json`` then holds them under ``design`` beside what this
        study's run of the design's law found on its seed
        (:func:`~emseat_sym.study.design_reproduction.reproduction`; with ``seeds``
        also over seeds 0..seeds-1, checked as the sizing checks it), and the report
        sets them side by side.
    derivation : Derivation, optional
        The laws the study runs, in place of :func:`~emseat_sym.derivation.derive` of
        ``params``: a design file's (:func:`~emseat_sym.study.comfort.sizing_derivation`),
        whose H2 law is the one the sizing designed for computation delay.
    figure_workers : multiprocessing context, optional
        The start method of the figure workers, e.g. the warm one
        :func:`~emseat_sym.reporting.render.prepare_drawing` started before the study
        (default :func:`~emseat_sym.limits.worker_context`: forked from this process).

    Returns
    -------
    dict
        The results object written to ``results.json``.
    """
    params = as_params(params)
    check_measurable(params)
    act = get_actuator(plant)
    if seeds is not None:
        check_ensemble(params, seeds, act)   # the seeds and their work, before the study
    formats = parse_formats(formats)
    dpi = check_dpi(DPI_DEFAULT if dpi is None else dpi)
    chosen = select_figures(figures, act)
    run_id = run_id or new_run_id(params.road.seed)
    with staged_output(out_dir, run_id) as staged:
        stage = staged.stage
        study = run_study(params, progress=progress, engine=engine, cache_dir=cache_dir,
                          actuator=act, derivation=derivation)
        traces = study_traces(study)
        say(progress, "measuring and drawing ...")
        # The figures of the traces are drawn in worker processes while the runs are
        # measured and the data files written.
        traced = traced_figure_jobs(traces, params, chosen)
        with start_rendering(traced, formats, dpi, cache=figure_cache(cache_dir),
                             context=figure_workers) as drawing:
            results = study_results(study, run_id=run_id)
            if design is not None:   # the design file's claims beside this run's
                results["design"] = reproduction(design, study, cache_dir=cache_dir,
                                                 seeds=seeds)
            # Bode figures and their data come from the loop linearized on ideal current
            # sources (an actuator without that model has none), when they are chosen.
            comfort, bode = comfort_jobs(study, traces, results, chosen)
            every = {**traced, **comfort}
            figs = {name: every[name] for name in chosen if name in every}
            drawing.add(figs)        # all drawn while the data files are written
            output = StudyOutput(results, traces)
            data = write_all(stage, output, "data")
            staged.settle(data)      # hashed and synced while the figures are drawn
            tables = write_bode_csv(stage, bode) if bode is not None else []
            files = save_figures(figs, stage, dpi=dpi, formats=formats, rendering=drawing)
            if design is None and derivation is None:   # a study of its parameters alone
                remember_drawing(figure_plan(params, act, chosen, formats, dpi), drawing)
        md = render_report_md(results, files, base_dir=stage,
                              omitted_figures=omitted_figures(figs, act))
        if seeds is not None:
            staged.settled()   # one thread again before the ensemble's workers start
            ens = ensemble(params, seeds=seeds, progress=progress, actuator=act)
            write_ensemble(stage, ens)
            md = (md.rstrip("\n") + f"\n\n## Over {len(ens.seeds)} road seeds\n\n"
                  + ensemble_table_md(ens))
        report = write_all(stage, replace(output, report_md=md), "report")
        staged.commit()
    names = [p.name for p in data + report] + (["ensemble.json", "ensemble.md"] if seeds
                                               else [])
    data_note = f" and {len(tables)} of their data (CSV)" if tables else ""
    say(progress, f"wrote {out_dir}/: {', '.join(names)}, {len(files)} figure files"
                  f"{data_note}")
    return results
