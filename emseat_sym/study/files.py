"""The study's data files besides ``results.json``: traces (NumPy and MATLAB), measures as
CSV, and the results schema. Each file is written atomically.

Both trace files are stored without compression: a study's traces are 35 MB of doubles
that deflate by only about 30 %, at about a second of zlib per file, on every run.

``traces.mat`` (MATLAB 5 format, column vectors) holds ``t`` and ``zr`` and
one struct per run with one struct per case whose fields are the signals, plus a
``units`` struct of the same shape::

    >> load traces.mat
    >> plot(t, sfc.disturbed.acc, t, ismc.disturbed.acc); ylabel(units.acc)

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
import re
from pathlib import Path
from typing import Mapping

import numpy as np

import emseat_sym.runs as registry
from emseat_sym._atomic import atomic_write, atomic_write_bytes
from emseat_sym.io.records import measure_columns, trace_unit
from emseat_sym.io.tables import csv_bytes, csv_unit
from emseat_sym.system.actuators import DEFAULT_ACTUATOR

__all__ = ["matlab_name", "mat_traces", "write_traces_npz",
           "write_traces_mat", "measures_rows", "write_measures_csv", "write_schema"]

_MATLAB_RE = re.compile(r"^[A-Za-z][A-Za-z0-9_]{0,62}$")
_RESERVED = {"t", "zr", "units"}


def matlab_name(name: str) -> str:
    """``name`` if it is a valid MATLAB variable or field name, else ValueError."""
    if not _MATLAB_RE.match(name):
        raise ValueError(f"{name!r} is not a valid MATLAB name (a letter, then up to 62 "
                         "letters, digits or '_')")
    return name


def mat_traces(traces: Mapping[str, np.ndarray]) -> dict:
    """The ``traces.mat`` variables: ``t``, ``zr``, ``RUN.CASE.<signal>``, ``units``.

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
    return out


def write_traces_npz(path, traces: Mapping[str, np.ndarray]) -> Path:
    """``traces.npz``, keys as :func:`emseat_sym.study.results.study_traces`."""
    return atomic_write(path, lambda fh: np.savez(fh, **traces))


def write_traces_mat(path, traces: Mapping[str, np.ndarray]) -> Path:
    """``traces.mat``: :func:`mat_traces` in MATLAB 5 format, column vectors."""
    from scipy.io import savemat
    variables = mat_traces(traces)
    return atomic_write(path, lambda fh: savemat(fh, variables, oned_as="column"))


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
    from emseat_sym.study.schema import results_schema
    text = json.dumps(results_schema(), indent=2, ensure_ascii=False) + "\n"
    return atomic_write_bytes(path, text.encode("utf-8"))
