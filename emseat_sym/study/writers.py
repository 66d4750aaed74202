"""The files a study writes, one registry entry each.

A :class:`Writer` names one file of a study's output folder and writes it from what the
study produced (:class:`StudyOutput`). :func:`~emseat_sym.study.reproduce.reproduce`
writes the ``data`` writers before the figures are drawn and the ``report`` writers
after (the report embeds the figures), every one into the staging folder that becomes the
output folder as one set. A new output format is one :func:`register_writer` call; its
file lands in the staged set and in the manifest like the others.

Examples
--------
>>> list(WRITERS)  # doctest: +NORMALIZE_WHITESPACE
['results.json', 'results.schema.json', 'measures.csv', 'traces.npz', 'traces.mat',
 'report.md', 'report.html']
>>> [w.name for w in writers("report")]
['report.md', 'report.html']
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any, Callable, Mapping

from emseat_sym._atomic import atomic_write_bytes
from emseat_sym.errors import ParameterError
from emseat_sym.reporting.html import write_report_html
from emseat_sym.reporting.text import write_results_json
from emseat_sym.study.files import (write_measures_csv, write_schema, write_traces_mat,
                                    write_traces_npz)

__all__ = ["StudyOutput", "Writer", "WRITERS", "register_writer", "writers", "write_all"]

STAGES = ("data", "report")
"""When a writer runs: ``data`` before the figures, ``report`` after them."""


@dataclass(frozen=True)
class StudyOutput:
    """What a study produced, as the writers read it.

    Attributes
    ----------
    results : mapping
        The ``results.json`` object (:class:`~emseat_sym.io.records.Results`).
    traces : mapping of str to numpy.ndarray
        ``t``, ``zr`` and ``RUN/CASE/SIGNAL`` traces
        (:func:`~emseat_sym.study.results.study_traces`).
    report_md : str, optional
        The Markdown report, once the figures are drawn (the ``report`` writers read it).
    """

    results: Mapping
    traces: Mapping
    report_md: str | None = None


@dataclass(frozen=True)
class Writer:
    """One file of a study's output folder.

    Attributes
    ----------
    name : str
        File name in the output folder.
    description : str
    write : callable
        ``write(path, output)`` writes the file at ``path`` (atomically) from a
        :class:`StudyOutput`.
    stage : {"data", "report"}
    """

    name: str
    description: str
    write: Callable[[Path, StudyOutput], Any]
    stage: str = "data"


def _results_json(path, out: StudyOutput):
    return write_results_json(path, out.results)


def _schema(path, out: StudyOutput):
    return write_schema(path)


def _measures_csv(path, out: StudyOutput):
    return write_measures_csv(path, out.results)


def _traces_npz(path, out: StudyOutput):
    return write_traces_npz(path, out.traces)


def _traces_mat(path, out: StudyOutput):
    return write_traces_mat(path, out.traces, out.results)


def _report_md(path, out: StudyOutput):
    return atomic_write_bytes(path, out.report_md.encode("utf-8"))


def _report_html(path, out: StudyOutput):
    return write_report_html(path, out.report_md)


_REGISTRY: dict[str, Writer] = {w.name: w for w in (
    Writer("results.json", "every measure, design and verdict of the study", _results_json),
    Writer("results.schema.json", "the JSON Schema of results.json", _schema),
    Writer("measures.csv", "one row per run and case, units in the header", _measures_csv),
    Writer("traces.npz", "every run's traces (NumPy)", _traces_npz),
    Writer("traces.mat", "every run's traces as MATLAB structs, with their units, the "
           "parameters and the gains",
           _traces_mat),
    Writer("report.md", "the report, figures linked", _report_md, stage="report"),
    Writer("report.html", "the report in one file, figures embedded", _report_html,
           stage="report"),
)}

WRITERS: Mapping[str, Writer] = MappingProxyType(_REGISTRY)
"""Every study writer by file name, in the order they write (a read-only view;
:func:`register_writer` adds one)."""


def register_writer(writer: Writer) -> Writer:
    """Make ``writer`` part of every study's output; ParameterError if its file name is
    taken or its stage unknown."""
    if not isinstance(writer, Writer):
        raise ParameterError(f"writer = {writer!r} is not allowed; give a Writer")
    if writer.stage not in STAGES:
        raise ParameterError(f"stage = {writer.stage!r} is not allowed; choose one of "
                             f"{', '.join(STAGES)}")
    if writer.name in _REGISTRY:
        raise ParameterError(f"a writer of {writer.name!r} is already registered")
    _REGISTRY[writer.name] = writer
    return writer


def writers(stage: str) -> tuple[Writer, ...]:
    """The writers of ``stage``, in registry order."""
    return tuple(w for w in _REGISTRY.values() if w.stage == stage)


def write_all(folder, output: StudyOutput, stage: str) -> list[Path]:
    """Write every ``stage`` writer's file into ``folder``; the paths written."""
    folder = Path(folder)
    for w in writers(stage):
        w.write(folder / w.name, output)
    return [folder / w.name for w in writers(stage)]
