"""Which of a study's figures are drawn: the paper's (the default), all, or those named.

A study can draw more figures than the paper has: the tracking of every further law, the
acceleration spectra, the Bode figures, the comfort trade-off and an actuator's own. The
*paper's* figures are those the registry (:mod:`emseat_sym.runs`: each run's and case's
``paper_figures``, and the road's :data:`~emseat_sym.reporting.names.ROAD_FIGURE`) gives
a paper figure number, ``fig<n>_...`` (:func:`~emseat_sym.reporting.names.is_paper_figure`);
the others are ``figX_...``. A selection is ``paper``, ``all`` or figure names separated
by commas (with or without ``.png``; ``paper`` and ``all`` may be among them), checked
against the names a study on the chosen actuator draws (:func:`study_figure_names`)
before any work, so that a mistyped name costs nothing.

Examples
--------
>>> names = study_figure_names("ideal")
>>> names[0], len(select_figures("paper")), len(select_figures("all")) == len(names)
('fig10_road.png', 8, True)
>>> select_figures("figX_comfort_tradeoff,fig10_road.png")
('fig10_road.png', 'figX_comfort_tradeoff.png')
>>> select_figures("fig99")
Traceback (most recent call last):
...
emseat_sym.errors.ParameterError: figure 'fig99' is not one of this study's; choose paper, ...
"""

from __future__ import annotations

from types import MappingProxyType
from typing import Mapping, Sequence

from emseat_sym.errors import ParameterError
from emseat_sym.reporting.coil_plots import actuator_figure_jobs
from emseat_sym.reporting.comfort_figures import (bode_data, bode_figure_names,
                                                  comfort_figure_jobs, comfort_figure_names)
from emseat_sym.reporting.names import actuator_figure_names, is_paper_figure
from emseat_sym.reporting.plots import study_figure_jobs, study_figure_names as _traced_names
from emseat_sym.reporting.render import drawn_before, figure_cache, prepare_drawing
from emseat_sym.reporting.style import DPI_DEFAULT, check_dpi, parse_formats
from emseat_sym.system.actuators import get_actuator

__all__ = ["FIGURE_SETS", "DEFAULT_FIGURES", "study_figure_names", "select_figures",
           "traced_figure_jobs", "comfort_jobs", "omitted_figures", "figure_plan",
           "prepare_study_drawing"]

FIGURE_SETS: Mapping[str, str] = MappingProxyType({
    "paper": "the paper's figures (fig<n>_...: Figs. 10, 12-18 drawn again)",
    "all": "every figure of the study",
})
"""The named selections, and what each draws."""

DEFAULT_FIGURES = "paper"
"""The selection of ``emseat reproduce`` without ``--figures``."""


def _actuator(plant):
    return get_actuator(plant) if isinstance(plant, str) else plant


def study_figure_names(plant="ideal") -> tuple[str, ...]:
    """Every figure file name a study on ``plant`` (a name of
    :data:`~emseat_sym.system.actuators.ACTUATORS` or an actuator) draws, in report
    order: the traces' figures, the comfort figures, the actuator's own."""
    act = _actuator(plant)
    return (_traced_names(r.name for r in act.runs()) + comfort_figure_names(act.linear_model)
            + actuator_figure_names(act))


def select_figures(figures: str | Sequence[str] | None = DEFAULT_FIGURES,
                   plant="ideal") -> tuple[str, ...]:
    """The file names of the selection ``figures`` (None: :data:`DEFAULT_FIGURES`), in
    report order.

    Raises
    ------
    ParameterError
        On a name that is neither a set of :data:`FIGURE_SETS` nor a figure of the
        study (the message lists the allowed names), or a selection naming nothing.
    """
    names = study_figure_names(plant)
    items = DEFAULT_FIGURES if figures is None else figures
    items = items.split(",") if isinstance(items, str) else list(items)
    items = [str(item).strip() for item in items if str(item).strip()]
    by_stem = {name[: -len(".png")]: name for name in names}
    allowed = (f"choose {', '.join(FIGURE_SETS)} or names (comma-separated) of: "
               + ", ".join(by_stem))
    if not items:
        raise ParameterError(f"figures = {figures!r} names no figure; {allowed}")
    chosen = set()
    for item in items:
        if item == "all":
            chosen.update(names)
        elif item == "paper":
            chosen.update(n for n in names if is_paper_figure(n))
        else:
            stem = item[: -len(".png")] if item.endswith(".png") else item
            if stem not in by_stem:
                raise ParameterError(f"figure {item!r} is not one of this study's; {allowed}")
            chosen.add(by_stem[stem])
    return tuple(n for n in names if n in chosen)


def traced_figure_jobs(traces: Mapping, params, names: Sequence[str]) -> dict:
    """The jobs of ``names`` (from :func:`select_figures`) drawn from the traces alone:
    the study's figures and the actuator's own, in report order."""
    jobs = {**study_figure_jobs(traces, ratio=params.control.ratio,
                                i_max=params.magnet.i_max),
            **actuator_figure_jobs(traces, params)}
    return {name: jobs[name] for name in names if name in jobs}


def comfort_jobs(study, traces: Mapping, results: Mapping, names: Sequence[str]
                 ) -> tuple[dict, object]:
    """The comfort figures' jobs of ``names`` and the Bode data they draw.

    The Bode data (the loop linearized with python-control and the H1 estimates) is
    computed only when a Bode figure is chosen, else None. Returns ``(jobs, bode data
    or None)``.
    """
    act = get_actuator(study.actuator)
    wanted = set(names)
    if not wanted & set(comfort_figure_names(act.linear_model)):
        return {}, None
    with_bode = act.linear_model and bool(wanted & set(bode_figure_names()))
    bode = bode_data(study, traces) if with_bode else None
    jobs = comfort_figure_jobs(study, traces, results, bode=bode, with_bode=with_bode)
    return {name: jobs[name] for name in names if name in jobs}, bode


def omitted_figures(drawn: Sequence[str], plant="ideal") -> list[str]:
    """The figure names of a study on ``plant`` not in ``drawn``, in report order."""
    drawn = set(drawn)
    return [n for n in study_figure_names(plant) if n not in drawn]


def figure_plan(params, plant, figures: Sequence[str], formats="png", dpi=None) -> tuple:
    """What the figure files of a study are made from, before its runs: its parameters,
    actuator, figure names, formats and resolution (default
    :data:`~emseat_sym.reporting.style.DPI_DEFAULT`); the ``plan`` of
    :func:`~emseat_sym.reporting.render.remember_drawing`."""
    dpi = check_dpi(DPI_DEFAULT if dpi is None else dpi)
    return ("study", params.to_dict(), _actuator(plant).name, list(figures),
            list(parse_formats(formats)), dpi)


def prepare_study_drawing(params, plant, figures: Sequence[str], formats="png", dpi=None,
                          cache_dir=None):
    """:func:`~emseat_sym.reporting.render.prepare_drawing` for the study about to run,
    unless its last run drew every file now in the figure cache (a repeat draws nothing,
    and the drawing server would only take a core). Returns its context or None."""
    if drawn_before(figure_plan(params, plant, figures, formats, dpi), figure_cache(cache_dir)):
        return None
    return prepare_drawing(figures=len(figures))
