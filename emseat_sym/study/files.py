"""The study's data files besides ``results.json``: traces (NumPy and MATLAB), measures as
CSV, and the results schema. Each file is written atomically.

Both trace files are stored without compression: a study's traces are 35 MB of doubles
that deflate by only about 30 %, at about a second of zlib per file, on every run.

``traces.mat`` (MATLAB 5 format, column vectors) holds ``t`` and ``zr`` and one struct
per run with one struct per case whose fields are the signals, plus a ``units`` struct
of the same shape; with the study's results also the actuator's name ``plant`` and what
it says of itself (``plant_info``: numbers and words), the parameters ``params``
(``params_units``) and the designs' gains ``gains`` (``gains_units``) of
:mod:`emseat_sym.study.matfile`, the actuator's own designs among them::

    >> load traces.mat
    >> plot(t, sfc.disturbed.acc, t, ismc.disturbed.acc); ylabel(units.acc)
    >> params.m_s, gains.derived.k1, gains.ismc.lam

``measures.csv`` has one row per run and case and one column per measure of
:data:`emseat_sym.io.records.MEASURES`, the unit in brackets in the header
(``acc_rms [m/s^2]``); numbers are written with full precision (they read back equal).

Examples
--------
>>> matlab_name("sfc_derived")
'sfc_derived'
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Mapping

import numpy as np

import emseat_sym.runs as registry
from emseat_sym._atomic import atomic_write, atomic_write_bytes
from emseat_sym.io.records import measure_columns, trace_unit
from emseat_sym.io.tables import csv_bytes, csv_unit
from emseat_sym.study.matfile import gains_struct, matlab_name, params_struct, write_mat
from emseat_sym.study.schema import results_schema
from emseat_sym.system.actuators import DEFAULT_ACTUATOR

__all__ = ["mat_traces", "write_traces_npz",
           "write_traces_mat", "measures_rows", "write_measures_csv", "write_schema"]

_RESERVED = {"t", "zr", "units", "plant", "plant_info", "params", "params_units", "gains",
             "gains_units"}


def mat_traces(traces: Mapping[str, np.ndarray], results: Mapping | None = None) -> dict:
    """The ``traces.mat`` variables: ``t``, ``zr``, ``RUN.CASE.<signal>``, ``units``, and
    with ``results`` (the ``results.json`` object) ``plant``, ``plant_info``, ``params``,
    ``params_units``, ``gains`` and ``gains_units``.

    Every array of ``traces`` (keys ``t``, ``zr`` and ``RUN/CASE/<signal>``) appears
    exactly once, unchanged.
    """
    out: dict = {}
    units: dict = {}
    for key, value in traces.items():
        parts = key.split("/")
        if len(parts) == 1:
            out[matlab_name(key)] = np.asarray(value)
            units[key] = trace_unit(key)
            continue
        run, case, signal = (matlab_name(p) for p in parts)
        if run in _RESERVED:
            raise ValueError(f"run {run!r} clashes with a top-level name of traces.mat")
        out.setdefault(run, {}).setdefault(case, {})[signal] = np.asarray(value)
        units[signal] = trace_unit(signal)
    out["units"] = units
    if results is not None:
        out["plant"] = str(results.get("plant", DEFAULT_ACTUATOR))
        out["params"], out["params_units"] = params_struct(results["config"])
        info = results.get("plant_info") or {}
        out["plant_info"] = {matlab_name(k): v for k, v in info.items()
                             if isinstance(v, (str, int, float))}
        out["gains"], out["gains_units"] = gains_struct(results.get("derive") or {},
                                                        info.get("designs"))
    return out


def write_traces_npz(path, traces: Mapping[str, np.ndarray]) -> Path:
    """``traces.npz``, keys as :func:`emseat_sym.study.results.study_traces`."""
    return atomic_write(path, lambda fh: np.savez(fh, **traces))


def write_traces_mat(path, traces: Mapping[str, np.ndarray],
                     results: Mapping | None = None) -> Path:
    """``traces.mat``: :func:`mat_traces` in MATLAB 5 format, column vectors."""
    return write_mat(path, mat_traces(traces, results))


def measures_rows(results: Mapping) -> tuple[list[str], list[list]]:
    """Header and rows of ``measures.csv``: ``run``, ``case``, then every measure."""
    columns = measure_columns(results.get("plant", DEFAULT_ACTUATOR))
    header = ["run", "case"] + [f"{k} [{csv_unit(u)}]" for k, (_, u) in columns.items()]
    rows = []
    runs = results["runs"]
    order = [r for r in registry.RUNS if r in runs] + sorted(
        r for r in runs if r not in registry.RUNS)
    for run in order:
        for case in [c for c in registry.CASES if c in runs[run]]:
            m = runs[run][case]
            rows.append([run, case] + [m.get(k) for k in columns])
    return header, rows


def write_measures_csv(path, results: Mapping) -> Path:
    """``measures.csv`` of a results mapping (numbers as ``repr``, empty where missing)."""
    header, rows = measures_rows(results)
    cells = [[("" if v is None else repr(float(v))) if i >= 2 else v
              for i, v in enumerate(row)] for row in rows]
    return atomic_write_bytes(path, csv_bytes(header, cells))


def write_schema(path) -> Path:
    """``results.schema.json`` (:func:`emseat_sym.study.schema.results_schema`)."""
    text = json.dumps(results_schema(), indent=2, ensure_ascii=False) + "\n"
    return atomic_write_bytes(path, text.encode("utf-8"))
