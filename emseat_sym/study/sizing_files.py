"""The files of ``emseat size --out``: tables, frontiers, figures and ``sizing.md``.

- ``sizing.json``: the whole result of :func:`emseat_sym.study.sizing.size`;
- ``sizing_candidates.csv``: every candidate evaluated (the search at the supply and
  budget first, then those of the other points of the axes), one column per key, the unit
  in brackets in the header (``gap_m [m]``); numbers in full precision, so the table
  reads back equal to ``candidates`` followed by ``axis_candidates`` of the JSON;
- ``sizing_frontier.csv``: the frontiers, one row per point: ``axis`` is ``gap`` (best
  per gap at the supply and budget), ``supply``, ``budget`` or ``combined``;
- ``sizing_frontier_gap.png`` and ``sizing_frontier_supply.png``
  (:mod:`emseat_sym.reporting.sizing_plots`);
- ``sizing.md``: the verdict in words, the frontier tables and the robustness of the
  frontier designs over road seeds and cases;
- ``sizing.mat`` (MATLAB, :func:`sizing_mat`): the two tables as structs of columns
  (``candidates``, ``frontier``), their ``units``, the search's scalars (``summary``)
  and the parameters (``params``, ``params_units``).

Every file is written atomically into the staging folder that
:func:`emseat_sym.study.sizing.size` swaps in as one unit.

Examples
--------
>>> candidate_header()[:3]
['search', 'V_bat_V [V]', 'budget_kg [kg]']
>>> parse_cell("1.5"), parse_cell(""), parse_cell("true"), parse_cell("voltage")
(1.5, None, True, 'voltage')
"""

from __future__ import annotations

from pathlib import Path

from emseat_sym._atomic import atomic_write_bytes
from emseat_sym.io.tables import csv_bytes
from emseat_sym.reporting.export import save_figures
from emseat_sym.reporting.sizing_plots import sizing_figures
from emseat_sym.reporting.text import write_results_json
from emseat_sym.study.matfile import params_struct, table_struct, write_mat
from emseat_sym.study.sizing_check import robustness_md
from emseat_sym.study.sizing_design import SUMMARY_KEYS

__all__ = ["CANDIDATE_COLUMNS", "FRONTIER_AXES", "candidate_header", "candidate_rows",
           "frontier_header", "frontier_rows", "parse_cell", "sizing_md", "sizing_mat",
           "write_sizing"]

CANDIDATE_COLUMNS = {
    "V_bat_V": "V", "budget_kg": "kg", "u_max_V": "V", "copper_kg": "kg", "gap_m": "m",
    "K": "N m^2/A^2", "N_turns": "1", "wire_area_m2": "m^2", "R_ohm": "ohm", "i_bias_A": "A", "pole": "1/s", "tau_s": "s",
    "reduction_pct": "%", "wk_rms": "m/s^2", "binds": "", "saturation_frac": "1",
    "at_i_max_frac": "1", "stroke_max_m": "m", "voltage_max_V": "V", "current_max_A": "A",
    "feasible": "", "contact_t_s": "s"}
"""Column → unit of ``sizing_candidates.csv`` (empty: a word, no unit)."""

FRONTIER_AXES = (("gap", "frontier"), ("supply", "supply_frontier"),
                 ("budget", "budget_frontier"), ("combined", "combined"))
"""``axis`` of ``sizing_frontier.csv`` → the key of the result it comes from."""

_FRONTIER_UNITS = {**CANDIDATE_COLUMNS, "n_candidates": "1"}


def _head(name: str, unit: str) -> str:
    return f"{name} [{unit}]" if unit else name


def candidate_header() -> list[str]:
    """``search`` (``main`` or ``axes``), then every candidate column with its unit."""
    return ["search"] + [_head(k, u) for k, u in CANDIDATE_COLUMNS.items()]


def candidate_rows(result: dict) -> list[list]:
    """The rows of ``sizing_candidates.csv`` as values (None where there is none)."""
    rows = [("main", r) for r in result["candidates"]]
    rows += [("axes", r) for r in result.get("axis_candidates", [])]
    return [[search] + [r.get(k) for k in CANDIDATE_COLUMNS] for search, r in rows]


def frontier_header() -> list[str]:
    """``axis``, then the keys of a frontier point with their units."""
    keys = (*SUMMARY_KEYS, "n_candidates")
    return ["axis"] + [_head(k, _FRONTIER_UNITS[k]) for k in keys]


def frontier_rows(result: dict) -> list[list]:
    """The rows of ``sizing_frontier.csv``: every point of every frontier."""
    keys = (*SUMMARY_KEYS, "n_candidates")
    out = []
    for axis, key in FRONTIER_AXES:
        points = result.get(key) or []
        for f in [points] if isinstance(points, dict) else points:
            out.append([axis] + [f.get(k) for k in keys])
    return out


def _cell(v) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(float(v))
    return str(v)


def parse_cell(text: str):
    """A CSV cell back as a value: float, None (empty), bool (true/false) or the word."""
    if text == "":
        return None
    if text in ("true", "false"):
        return text == "true"
    try:
        return float(text)
    except ValueError:
        return text


def _csv(header, rows) -> bytes:
    return csv_bytes(header, [[_cell(v) for v in row] for row in rows])


def _pct(x) -> str:
    return "contact" if x is None else f"{x:.1f}"


_DESIGN = (("gap (mm)", lambda f: f"{1e3 * f['gap_m']:.3g}"),
           ("K (N m²/A²)", lambda f: f"{f['K']:.3g}"),
           ("turns", lambda f: f"{f['N_turns']:.0f}"),
           ("R (Ω)", lambda f: f"{f['R_ohm']:.3g}"),
           ("i0 (A)", lambda f: f"{f['i_bias_A']:.3g}"),
           ("pole (1/s)", lambda f: f"{f['pole']:g}"),
           ("driver limit (V)", lambda f: f"{f['u_max_V']:g}"),
           ("copper used (kg)", lambda f: f"{f['copper_kg']:g}"),
           ("max voltage (V)", lambda f: f"{f['voltage_max_V']:.3g}"),
           ("max current (A)", lambda f: f"{f['current_max_A']:.3g}"))


def _table(points, first: str, key: str, unit: str) -> list[str]:
    cols = [(h, fmt) for h, fmt in _DESIGN if not (first == "gap" and h == "gap (mm)")]
    lines = [f"| {first} | best reduction (%) | binds | " + " | ".join(h for h, _ in cols) + " |",
             "| ---: | ---: | --- |" + " ---: |" * len(cols)]
    for f in points:
        cells = ["-"] * len(cols) if f["reduction_pct"] is None else [fmt(f) for _, fmt in cols]
        lines.append(f"| {f[key]:g} {unit} | {_pct(f['reduction_pct'])} | {f['binds']} | "
                     + " | ".join(cells) + " |")
    return lines


def sizing_md(result: dict, figures) -> str:
    """``sizing.md``: the verdict in words, the frontiers as tables, the figures."""
    w = result.get("what_it_takes") or {}
    road = ("4 s of road (`--quick`: a coarse search, for tests)" if result.get("quick")
            else f"{result['t_end_s']:g} s of the study's road")
    lines = ["# Actuator sizing", "",
             f"The bias-current drive on the coil plant, {road}, scored by the ISO 2631-1 "
             f"Wk-weighted seat acceleration against the passive seat "
             f"(a_w = {result['passive_wk_rms']:.3g} m/s²); the aim is a "
             f"{result['aim_pct']:g} % reduction. Current limit {result['i_max_A']:g} A.", "",
             "## Verdict", "", w.get("verdict", ""), "",
             f"## Against the gap ({result['V_bat_V']:g} V, {result['budget_kg']:g} kg)", "",
             *_table([{**f, "gap_mm": 1e3 * f["gap_m"]} for f in result["frontier"]],
                     "gap", "gap_mm", "mm"), ""]
    for key, first, col, unit, held in (
            ("supply_frontier", "supply", "V_bat_V", "V", f"{result['budget_kg']:g} kg"),
            ("budget_frontier", "copper", "budget_kg", "kg", f"{result['V_bat_V']:g} V")):
        if len(result.get(key) or []) > 1:
            lines += [f"## Against the {first} (at {held})", "",
                      *_table(result[key], first, col, unit), ""]
    c = result.get("combined")
    if c is not None:
        lines += [f"## Both: {c['V_bat_V']:g} V and {c['budget_kg']:g} kg", "",
                  *_table([c], "supply", "V_bat_V", "V"), ""]
    lines += robustness_md(result)
    lines += ["The binding limit: `voltage`, the driver saturates more than 1 % of the "
              "time; `current`, a coil is at i_max more than 1 % of the time; `gap`, "
              "armature contact or a stroke above 80 % of the gap; `none`, no limit binds "
              "and the drive's own dynamics set the reduction. A design may use less than "
              "is available (a driver limited below V_bat, less copper than the budget): "
              "more supply or copper can only add designs. Every candidate is in "
              "`sizing_candidates.csv`, every frontier point in `sizing_frontier.csv`.", ""]
    lines += [f"![{Path(f).stem}]({Path(f).name})" for f in figures]
    return "\n".join(lines) + "\n"


_SUMMARY_UNITS = {"aim_pct": "%", "passive_wk_rms": "m/s^2", "V_bat_V": "V", "i_max_A": "A",
                  "budget_kg": "kg", "t_end_s": "s"}


def sizing_mat(result: dict, config: dict | None = None) -> dict:
    """The ``sizing.mat`` variables: ``candidates`` and ``frontier`` (one field per
    column of ``sizing_candidates.csv`` and ``sizing_frontier.csv``, the rows in the same
    order; ``search``, ``axis`` and ``binds`` as cell arrays of char, flags as 0/1, a
    missing value as NaN), ``units`` (per column), ``summary`` (the search's numbers and
    flags) and, given the parameters' nested dict (``Params.to_dict()``), ``params`` and
    ``params_units``::

        >> s = load('sizing.mat');
        >> gap = strcmp(s.frontier.axis, 'gap');
        >> plot(s.frontier.gap_m(gap), s.frontier.reduction_pct(gap))
    """
    keys = (*SUMMARY_KEYS, "n_candidates")
    out = {"candidates": table_struct(["search", *CANDIDATE_COLUMNS], candidate_rows(result)),
           "frontier": table_struct(["axis", *keys], frontier_rows(result)),
           "units": {**{k: u or "" for k, u in CANDIDATE_COLUMNS.items()},
                     **{k: _FRONTIER_UNITS[k] or "" for k in keys}}}
    out["summary"] = {k: float(result[k]) for k in (*_SUMMARY_UNITS, "aim_met", "quick")
                      if isinstance(result.get(k), (int, float))}
    out["units"].update(_SUMMARY_UNITS)
    if config is not None:
        out["params"], out["params_units"] = params_struct(config)
    return out


def write_sizing(folder, result: dict, formats=("png",), dpi: int = 150,
                 params=None) -> list[Path]:
    """Write every file of the list above into ``folder`` (``sizing.mat`` with
    ``params`` inside, when they are given); returns their paths."""
    folder = Path(folder)
    files = [write_results_json(folder / "sizing.json", result),
             atomic_write_bytes(folder / "sizing_candidates.csv",
                                _csv(candidate_header(), candidate_rows(result))),
             atomic_write_bytes(folder / "sizing_frontier.csv",
                                _csv(frontier_header(), frontier_rows(result)))]
    figures = save_figures(sizing_figures(result), folder, dpi=dpi, formats=formats)
    md = sizing_md(result, [f for f in figures if f.suffix == ".png"] or figures)
    files += figures + [atomic_write_bytes(folder / "sizing.md", md.encode("utf-8"))]
    config = None if params is None else params.to_dict()
    files.append(write_mat(folder / "sizing.mat", sizing_mat(result, config)))
    return files
