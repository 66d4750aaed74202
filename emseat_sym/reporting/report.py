"""Stage 7 — report: results.json and a Markdown report of paper values beside this run's.

A results mapping has the form::

    {"config": {group: {name: value}},           # Params.to_dict()
     "road":   {"class", "speed_kmh", "noise_convention", "seed", "rms_m"},
     "runs":   {RUN: {CASE: {measure: value}}},  # RUN in RUNS, CASE in CASES
     "derive": {...},                            # optional design summary
     "meta":   {...}}                            # optional versions, engine, wall time

Every file is written atomically (a temporary file in the same directory, then
``os.replace``), so a reader never sees half a file and a failed write leaves nothing.

Examples
--------
>>> format_number(-1.85848e-5)
'-1.858e-5'
>>> format_number(0.426445)
'0.4264'
"""

from __future__ import annotations

import json
import math
import os
import re
from pathlib import Path
from types import MappingProxyType
from typing import Any, Iterable, Mapping

import numpy as np

from emseat_sym.errors import ParameterError
from emseat_sym._atomic import atomic_write

__all__ = [
    "RUNS",
    "CASES",
    "RUN_LABELS",
    "CASE_LABELS",
    "MEASURES",
    "PAPER_VALUES",
    "format_number",
    "to_jsonable",
    "write_results_json",
    "read_results_json",
    "comparison_rows",
    "figure_caption",
    "render_report_md",
    "write_report_md",
]

RUNS = ("passive", "sfc", "sfc_derived", "ismc")
"""Run names in report order: passive seat, state feedback with the paper's printed gains
(Eq. 34), state feedback with the gains the toolkit derives, integral sliding mode."""

CASES = ("clean", "disturbed")
"""Case names: without and with the pulse force on the seat (Sec. 4.2)."""

RUN_LABELS = MappingProxyType({
    "passive": "passive",
    "sfc": "state feedback (Eq. 34 gains)",
    "sfc_derived": "state feedback (derived gains)",
    "ismc": "integral sliding mode",
})
CASE_LABELS = MappingProxyType({
    "clean": "no disturbance",
    "disturbed": "with disturbance",
})

MEASURES = MappingProxyType({
    "acc_rms": ("seat acceleration RMS", "m/s²"),
    "acc_reduction_pct": ("acceleration RMS reduction vs passive", "%"),
    "acc_wk_rms": ("Wk-weighted acceleration RMS (ISO 2631-1)", "m/s²"),
    "vdv": ("vibration dose value (ISO 2631-1, Wk)", "m/s^1.75"),
    "err_mean": ("tracking error mean", "m"),
    "err_var": ("tracking error variance", "m²"),
    "i_upper_max": ("largest upper-magnet current", "A"),
    "i_lower_max": ("largest lower-magnet current", "A"),
    "energy_J_per_h": ("energy per hour (paper's estimate)", "J"),
    "mtvv": ("maximum transient vibration value (ISO 2631-1, Wk, 1 s)", "m/s²"),
    "crest_factor": ("crest factor of the Wk-weighted acceleration", "1"),
    "stroke_max": ("largest armature stroke |z_s − z_c| (Eq. 9)", "m"),
})
"""Measure key → (description, unit), in the column order of the full table."""


def _frozen(d: Mapping) -> Mapping:
    return MappingProxyType({k: _frozen(v) if isinstance(v, Mapping) else v
                             for k, v in d.items()})


# Sec. 5.1 (tracking error, acceleration RMS, reduction) and Sec. 5.2 (energy); the paper
# reports numbers only for the undisturbed case, so "disturbed" has no entry.
PAPER_VALUES = _frozen({
    "passive": {"clean": {"acc_rms": 1.438585}},
    "sfc": {"clean": {
        "acc_rms": 0.426445,
        "acc_reduction_pct": 70.4,
        "err_mean": -1.85848e-5,
        "err_var": 4.59371e-6,
        "energy_J_per_h": 174000.0,
    }},
    "ismc": {"clean": {
        "acc_rms": 0.478052,
        "acc_reduction_pct": 66.8,
        "err_mean": -1.5e-5,
        "err_var": 3.04127e-6,
        "energy_J_per_h": 176640.0,
    }},
})
"""The values the paper prints, keyed like ``results["runs"]``: RUN → CASE → measure.

Read-only. The paper's state-feedback figures use the gains it prints in Eq. 34, so they
are compared with the ``"sfc"`` run.
"""

# The order of the side-by-side table: acceleration first (the paper's headline), then
# tracking, then energy.
_COMPARISON_ORDER = (
    ("passive", "clean", "acc_rms"),
    ("sfc", "clean", "acc_rms"),
    ("sfc", "clean", "acc_reduction_pct"),
    ("ismc", "clean", "acc_rms"),
    ("ismc", "clean", "acc_reduction_pct"),
    ("sfc", "clean", "err_mean"),
    ("sfc", "clean", "err_var"),
    ("ismc", "clean", "err_mean"),
    ("ismc", "clean", "err_var"),
    ("sfc", "clean", "energy_J_per_h"),
    ("ismc", "clean", "energy_J_per_h"),
)


# --------------------------------------------------------------------------- numbers
def format_number(x: Any, sig: int = 4, strip: bool = False) -> str:
    """Format a value for a Markdown table.

    Parameters
    ----------
    x : float, int, bool, str or None
        The value. ``None`` prints as an em dash, booleans as ``yes`` / ``no``.
    sig : int, optional
        Significant figures (default 4).
    strip : bool, optional
        Drop trailing zeros of the mantissa (used to quote the paper's numbers as printed).

    Returns
    -------
    str
        Fixed notation for magnitudes in [1e-3, 1e6), scientific (``-1.858e-5``) otherwise.
        Integers in fixed range are never rounded away (``174000`` stays ``174000``).
    """
    if x is None:
        return "—"
    if isinstance(x, (bool, np.bool_)):
        return "yes" if x else "no"
    if isinstance(x, str):
        return x
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    try:
        v = float(x)
    except (TypeError, ValueError):
        return str(x)
    if math.isnan(v):
        return "NaN"
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    if v == 0.0:
        return "0"
    mag = abs(v)
    if 1e-3 <= mag < 1e6:
        decimals = max(0, sig - 1 - math.floor(math.log10(mag)))
        text = f"{v:.{decimals}f}"
        if strip and "." in text:
            text = text.rstrip("0").rstrip(".")
        return text
    mantissa, exponent = f"{v:.{sig - 1}e}".split("e")
    if strip and "." in mantissa:
        mantissa = mantissa.rstrip("0").rstrip(".")
    return f"{mantissa}e{int(exponent)}"


def _fmt_paper(x: Any) -> str:
    # The paper prints up to 7 significant figures; quote them unrounded.
    return format_number(x, sig=7, strip=True)


# --------------------------------------------------------------------------- files
def _key_path(parts: tuple) -> str:
    return "results" + "".join(f"[{p!r}]" for p in parts)


def to_jsonable(obj: Any, _where: tuple = ()) -> Any:
    """Return a copy of ``obj`` made of plain JSON types.

    NumPy scalars become Python numbers, arrays and tuples become lists, paths become
    strings.

    Parameters
    ----------
    obj : any
        Nested mappings, sequences, numbers, strings, booleans, None.

    Returns
    -------
    object
        The converted copy.

    Raises
    ------
    ParameterError
        If a number is NaN or infinite (JSON has no such values and a NaN measure means a
        run went wrong), if a mapping key is not a string, or on an unsupported type. The
        message names where in the structure the value sits.
    """
    if isinstance(obj, Mapping):
        out = {}
        for key, value in obj.items():
            if isinstance(key, np.str_):
                key = str(key)
            if not isinstance(key, str):
                raise ParameterError(
                    f"{_key_path(_where)} has key {key!r} of type {type(key).__name__}; "
                    "only string keys are allowed in results.json")
            out[key] = to_jsonable(value, _where + (key,))
        return out
    if obj is None or isinstance(obj, (bool, str)):
        return obj
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, np.str_):
        return str(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        v = float(obj)
        if not math.isfinite(v):
            raise ParameterError(
                f"{_key_path(_where)} = {v!r} is not a finite number; results.json accepts "
                "finite numbers only (a NaN measure usually means a run failed)")
        return v
    if isinstance(obj, np.ndarray):
        return [to_jsonable(v, _where + (i,)) for i, v in enumerate(obj.tolist())]
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v, _where + (i,)) for i, v in enumerate(obj)]
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    raise ParameterError(
        f"{_key_path(_where)} has a value of type {type(obj).__name__} ({obj!r}); allowed: "
        "mappings, lists, numbers, strings, booleans, None")


def write_results_json(path, results: Mapping[str, Any]) -> Path:
    """Write ``results`` as JSON, atomically, with sorted keys.

    Parameters
    ----------
    path : str or Path
        Target file; its directory is created if needed.
    results : mapping
        The study's results (see the module docstring).

    Returns
    -------
    Path
        The written file.

    Raises
    ------
    ParameterError
        If a value is NaN or infinite or not convertible (see :func:`to_jsonable`). The
        check runs before any file is opened, so nothing is left on disk.
    """
    data = to_jsonable(results)
    # sort_keys makes two runs of the same study diff line by line
    text = json.dumps(data, indent=2, sort_keys=True, ensure_ascii=False, allow_nan=False)
    payload = (text + "\n").encode("utf-8")
    return atomic_write(Path(path), lambda fh: fh.write(payload))


def read_results_json(path) -> dict[str, Any]:
    """Read a results file written by :func:`write_results_json`.

    Raises
    ------
    ParameterError
        If the file is missing or not valid JSON.
    """
    path = Path(path)
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ParameterError(f"results file {str(path)!r} does not exist") from None
    except json.JSONDecodeError as exc:
        raise ParameterError(f"results file {str(path)!r} is not valid JSON: {exc}") from None


# --------------------------------------------------------------------------- comparison
def _measure(results: Mapping, run: str, case: str, key: str):
    try:
        v = results["runs"][run][case][key]
    except (KeyError, TypeError):
        return None
    return None if v is None else float(v)


def comparison_rows(results: Mapping[str, Any]) -> list[dict[str, Any]]:
    """Pair every value the paper reports with this run's.

    Parameters
    ----------
    results : mapping
        Must hold ``results["runs"][RUN][CASE][measure]`` for the runs to compare; missing
        entries give ``None`` rather than an error, so a partial study still reports.

    Returns
    -------
    list of dict
        One row per reported value, in report order, with keys ``run``, ``case``,
        ``measure``, ``label``, ``unit``, ``paper``, ``value`` (this run), ``ratio``
        (value / paper) and ``difference`` (value − paper); ``ratio`` and ``difference``
        are ``None`` when this run has no value, ``ratio`` also when the paper's is zero.

    Examples
    --------
    >>> rows = comparison_rows({"runs": {"passive": {"clean": {"acc_rms": 0.7192925}}}})
    >>> rows[0]["measure"], rows[0]["ratio"]
    ('acc_rms', 0.5)
    """
    rows = []
    for run, case, key in _COMPARISON_ORDER:
        paper = float(PAPER_VALUES[run][case][key])
        value = _measure(results, run, case, key)
        ratio = diff = None
        if value is not None:
            diff = value - paper
            ratio = value / paper if paper != 0.0 else None
        what, unit = MEASURES[key]
        rows.append(dict(
            run=run, case=case, measure=key,
            label=f"{what}, {RUN_LABELS[run]}",
            unit=unit, paper=paper, value=value, ratio=ratio, difference=diff,
        ))
    return rows


# --------------------------------------------------------------------------- figures
_FIG_RE = re.compile(
    r"^fig(?P<num>\d+|X)_(?P<what>road|tracking|acceleration|currents|acc_psd)"
    r"(?:_(?P<run>passive|sfc_derived|sfc|ismc))?(?:_(?P<case>clean|disturbed))?$")


def figure_caption(name: str) -> str:
    """A caption for a figure file named by :func:`emseat_sym.reporting.plots.study_figures`.

    Unknown names are captioned by their stem, so any extra figure still gets a link.

    Examples
    --------
    >>> figure_caption("fig13_tracking_ismc_clean.png")
    'Seat displacement and target, integral sliding mode, no disturbance (cf. paper Fig. 13)'
    """
    stem = Path(name).stem
    m = _FIG_RE.match(stem)
    if not m:
        return stem
    run = RUN_LABELS.get(m["run"] or "", m["run"])
    case = CASE_LABELS.get(m["case"] or "", m["case"])
    what = {
        "road": "Road excitation",
        "tracking": f"Seat displacement and target, {run}",
        "acceleration": "Seat acceleration, passive and controlled",
        "currents": "Magnet currents, upper and lower, per controller",
        "acc_psd": "Seat acceleration PSD (Welch), 4–8 Hz band shaded",
    }[m["what"]]
    text = what + (f", {case}" if case else "")
    ref = " (no counterpart in the paper)" if m["num"] == "X" else f" (cf. paper Fig. {m['num']})"
    return text + ref


def _link(path, base_dir) -> str:
    p = Path(path)
    if base_dir is not None:
        base = Path(base_dir)
        # Paths from save_figures are relative to the working directory (or absolute);
        # a bare name that only exists next to the report is taken as relative to it.
        if p.is_absolute() or p.exists() or not (base / p).exists():
            p = Path(os.path.relpath(p.resolve(), base.resolve()))
    # spaces and parentheses would break a Markdown link target
    return p.as_posix().replace(" ", "%20").replace("(", "%28").replace(")", "%29")


# --------------------------------------------------------------------------- markdown
def _get(d: Any, *keys, default=None):
    for k in keys:
        if not isinstance(d, Mapping) or k not in d:
            return default
        d = d[k]
    return d


def _table(header: list[str], rows: list[list[str]], align: list[str] | None = None) -> str:
    align = align or ["l"] + ["r"] * (len(header) - 1)
    rule = ["---:" if a == "r" else ":---" for a in align]
    lines = ["| " + " | ".join(header) + " |", "| " + " | ".join(rule) + " |"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def _noise_sentence(conv: Any) -> str:
    explain = (
        "With `iso` the white noise driving the road filter has variance 1/(2 dt), which "
        "reproduces the one-sided ISO 8608 displacement PSD; with `simulink` it has "
        "variance 1/dt, what Simulink's band-limited white noise block gives for noise "
        "power 1, and the road PSD comes out doubled (road RMS × √2).")
    return f"Noise convention: `{conv}`. {explain}"


def _fmt_design(x: Any) -> str:
    # Gains such as 1206.25 must not be rounded to 4 figures: quote them like the paper's.
    return format_number(x, sig=6, strip=True)


def _fmt_pole(p: Any) -> str:
    # Poles may arrive as complex, [re, im], {"re", "im"} or already as text.
    if isinstance(p, Mapping) and "re" in p:
        p = complex(float(p["re"]), float(p.get("im", 0.0)))
    elif isinstance(p, (list, tuple)) and len(p) == 2 and all(
            isinstance(v, (int, float, np.number)) for v in p):
        p = complex(float(p[0]), float(p[1]))
    if isinstance(p, (complex, np.complexfloating)):
        if p.imag == 0:
            return _fmt_design(p.real)
        sign = "+" if p.imag > 0 else "-"
        return f"{_fmt_design(p.real)} {sign} {_fmt_design(abs(p.imag))}j"
    return _fmt_design(p)


def _fmt_seq(v: Any, item=_fmt_design) -> str:
    if isinstance(v, (list, tuple, np.ndarray)):
        # a pair [re, im] inside a list of poles is handled by the item formatter
        return "[" + ", ".join(item(x) for x in v) + "]"
    return item(v)


def _fmt_poles(v: Any) -> str:
    if isinstance(v, (list, tuple)) and len(v) == 2 and all(
            isinstance(x, (int, float, np.number)) for x in v):
        # ambiguous: two real poles or one [re, im]; two reals is the list reading
        return "[" + ", ".join(_fmt_design(x) for x in v) + "]"
    return _fmt_seq(v, _fmt_pole)


def _section_header(results: Mapping) -> list[str]:
    road = _get(results, "road", default={}) or {}
    cfg = _get(results, "config", default={}) or {}
    cls = road.get("class", _get(cfg, "road", "road_class"))
    speed = road.get("speed_kmh", _get(cfg, "road", "speed_kmh"))
    seed = road.get("seed", _get(cfg, "road", "seed"))
    conv = road.get("noise_convention", _get(cfg, "road", "noise_convention"))
    out = [
        f"# Electromagnetic active seat suspension — class {format_number(cls)} road study",
        "",
        "Paper values are set beside this run's. Study settings:",
        "",
        f"- Road: ISO 8608 class {format_number(cls)}, vehicle speed "
        f"{format_number(speed, strip=True)} km/h, white-noise seed {format_number(seed)}"
        + (f", road RMS {format_number(road['rms_m'])} m" if "rms_m" in road else "") + ".",
        f"- {_noise_sentence(conv)} The paper built its road in Simulink.",
    ]
    dt, t_end = _get(cfg, "sim", "dt"), _get(cfg, "sim", "t_end")
    if dt is not None and t_end is not None:
        out.append(f"- Integration: fixed-step RK4, dt = {format_number(dt, strip=True)} s, "
                   f"{format_number(t_end, strip=True)} s simulated.")
    ratio = _get(cfg, "control", "ratio")
    if ratio is not None:
        out.append(f"- Tracking target: y_d = {format_number(ratio, strip=True)} × z_c "
                   "(seat displacement as a fraction of body displacement); "
                   "error e = z_s − y_d.")
    return out


def _section_comparison(results: Mapping) -> list[str]:
    rows = []
    for r in comparison_rows(results):
        rows.append([
            r["label"], r["unit"], _fmt_paper(r["paper"]), format_number(r["value"]),
            format_number(r["ratio"]), format_number(r["difference"]),
        ])
    out = [
        "## Paper vs this run (no disturbance)",
        "",
        "The paper reports numbers for the undisturbed case only (Sec. 5.1, 5.2); its "
        "state-feedback numbers use the gains printed in Eq. 34, compared here with the "
        "`sfc` run. Ratio = this run / paper; difference = this run − paper.",
        "",
        _table(["Quantity", "Unit", "Paper", "This run", "Ratio", "Difference"], rows,
               ["l", "l", "r", "r", "r", "r"]),
        "",
        "The passive seat is a linear system, so its acceleration RMS scales with the road "
        "RMS: the `simulink` noise convention raises it by √2 over `iso`.",
    ]
    return out


def _ordered_runs(runs: Mapping) -> list[str]:
    known = [r for r in RUNS if r in runs]
    return known + sorted(r for r in runs if r not in RUNS)


def _section_all_measures(results: Mapping) -> list[str]:
    runs = _get(results, "runs", default={}) or {}
    if not runs:
        return ["## All measures", "", "No runs in the results."]
    header = ["Run", "Case"] + [f"{key} ({unit})" for key, (_, unit) in MEASURES.items()]
    rows = []
    for run in _ordered_runs(runs):
        cases = runs[run] or {}
        for case in [c for c in CASES if c in cases] + sorted(c for c in cases
                                                               if c not in CASES):
            m = cases[case] or {}
            rows.append([run, case] + [format_number(m.get(key)) for key in MEASURES])
    legend = "; ".join(f"`{key}` = {what}" for key, (what, _) in MEASURES.items())
    return [
        "## All measures",
        "",
        _table(header, rows, ["l", "l"] + ["r"] * len(MEASURES)),
        "",
        f"Columns: {legend}. Runs: "
        + "; ".join(f"`{r}` = {RUN_LABELS.get(r, r)}" for r in _ordered_runs(runs)) + ".",
    ]


def _section_comfort(results: Mapping) -> list[str]:
    from emseat_sym.evaluation.metrics import comfort_reactions
    runs = _get(results, "runs", default={}) or {}
    rows = []
    for run in _ordered_runs(runs):
        for case in [c for c in CASES if c in (runs[run] or {})]:
            a_w = (runs[run][case] or {}).get("acc_wk_rms")
            if a_w is None:
                continue
            rows.append([RUN_LABELS.get(run, run), CASE_LABELS.get(case, case),
                         format_number(a_w), " / ".join(comfort_reactions(a_w))])
    if not rows:
        return []
    return [
        "## Comfort (ISO 2631-1, Annex C)",
        "",
        "Likely reactions of passengers to the Wk-weighted seat acceleration a_w; the "
        "standard's bands overlap, so a value can fall in two.",
        "",
        _table(["Run", "Case", "a_w (m/s²)", "reaction"], rows, ["l", "l", "r", "l"]),
    ]


def _section_notes(results: Mapping) -> list[str]:
    cfg = _get(results, "config", default={}) or {}
    dist = _get(cfg, "disturbance", default={}) or {}
    v_bat = _get(cfg, "magnet", "V_bat")
    out = ["## Notes", ""]
    v_text = f"{format_number(v_bat, strip=True)} V" if v_bat is not None else "V_bat"
    energy = (
        f"- **Energy per hour** is the paper's estimate (Sec. 5.2): battery voltage "
        f"({v_text}) × mean total magnet current (upper + lower) × 3600 s. It counts the "
        "charge drawn from the battery, not the resistive loss in the coils (which would "
        "need the coil resistance and goes with i²).")
    if isinstance(v_bat, (int, float)) and v_bat > 0:
        amps = {run: PAPER_VALUES[run]["clean"]["energy_J_per_h"] / (v_bat * 3600.0)
                for run in ("sfc", "ismc")}
        energy += (" At this voltage the paper's energies correspond to a mean total "
                   f"current of {format_number(amps['sfc'])} A (state feedback) and "
                   f"{format_number(amps['ismc'])} A (integral sliding mode).")
    out.append(energy)
    amp, period, width = dist.get("d_amp"), dist.get("d_period"), dist.get("d_width")
    if None not in (amp, period, width):
        delay = dist.get("d_delay")
        text = (
            f"- **Disturbance** (the `disturbed` case): a rectangular pulse train of "
            f"{format_number(amp, strip=True)} N on the seat, period "
            f"{format_number(period, strip=True)} s, pulse width "
            f"{format_number(100.0 * width, strip=True)} % of the period "
            f"({format_number(width * period, strip=True)} s per pulse). A positive force "
            "pushes the seat downward.")
        if delay:
            text += f" The first pulse starts at {format_number(delay, strip=True)} s."
        out.append(text)
    else:
        out.append("- **Disturbance**: its parameters are not recorded in this results "
                   "file.")
    return out


def _section_derive(results: Mapping) -> list[str]:
    derive = _get(results, "derive")
    if not isinstance(derive, Mapping):
        return []
    cfg = _get(results, "config", default={}) or {}
    ctrl = _get(cfg, "control", default={}) or {}
    out = ["## Controller design", ""]
    os_max, tp_max = ctrl.get("overshoot_max"), ctrl.get("peak_time_max")
    if os_max is not None and tp_max is not None:
        out += [f"Specifications (Eq. 28): overshoot ≤ "
                f"{format_number(100 * os_max, strip=True)} %, "
                f"peak time ≤ {format_number(tp_max, strip=True)} s."]
        z_min, w_min = derive.get("zeta_min"), derive.get("wn_min")
        if z_min is not None and w_min is not None:
            out[-1] += (f" They require ζ ≥ {format_number(z_min)} and "
                        f"ωn ≥ {format_number(w_min)} rad/s (Eq. 29).")
        out.append("")
    designs = derive.get("designs") or []
    if designs:
        rows = []
        for d in designs:
            d = d if isinstance(d, Mapping) else {}
            ov = d.get("overshoot")
            rows.append([
                format_number(d.get("name")), _fmt_design(d.get("zeta")),
                _fmt_design(d.get("wn")), _fmt_poles(d.get("poles")),
                _fmt_seq(d.get("k")), _fmt_design(d.get("L")),
                format_number(None if ov is None else 100.0 * float(ov)),
                format_number(d.get("peak_time")), format_number(d.get("peak_time_analytic")),
                format_number(d.get("meets_specs")),
            ])
        out += ["### State feedback (Eq. 26–34)", "",
                _table(["Design", "ζ", "ωn (rad/s)", "Poles (1/s)", "K_T = [k1, k2]",
                        "L", "Overshoot (%)", "Peak time (s)", "Peak time, analytic (s)",
                        "Meets specs"], rows,
                       ["l", "r", "r", "l", "l", "r", "r", "r", "r", "l"]), "",
                "Overshoot and peak time come from a simulated step response; the analytic "
                "peak time is π / (ωn √(1 − ζ²)) (Eq. 28).", ""]
    pk1, pk2, pL = ctrl.get("paper_k1"), ctrl.get("paper_k2"), ctrl.get("paper_L")
    if None not in (pk1, pk2, pL):
        out += [f"Gains printed in the paper (Eq. 34): k1 = {_fmt_paper(pk1)}, "
                f"k2 = {_fmt_paper(pk2)}, L = {_fmt_paper(pL)}; they make s² + k2 s + k1 the "
                "characteristic polynomial of ζ = "
                f"{format_number(pk2 / (2 * math.sqrt(pk1)) if pk1 > 0 else None)} and "
                f"ωn = {format_number(math.sqrt(pk1) if pk1 > 0 else None)} rad/s.", ""]
    ismc = derive.get("ismc")
    if isinstance(ismc, Mapping):
        ov = ismc.get("overshoot")
        rows = [
            ["surface poles (1/s)", _fmt_poles(ismc.get("poles"))],
            ["c0 (1/s²)", _fmt_design(ismc.get("c0"))],
            ["c1 (1/s)", _fmt_design(ismc.get("c1"))],
            ["ε (m/s²)", _fmt_design(ismc.get("epsilon"))],
            ["λ (1/s)", _fmt_design(ismc.get("lambda"))],
            ["closed-loop poles (1/s)", _fmt_poles(ismc.get("closed_loop_poles"))],
            ["overshoot (%)", format_number(None if ov is None else 100.0 * float(ov))],
            ["peak time (s)", format_number(ismc.get("peak_time"))],
        ]
        if "meets_specs" in ismc:
            rows.append(["meets specs", format_number(ismc.get("meets_specs"))])
        out += ["### Integral sliding mode (Eq. 35–47)", "",
                _table(["Quantity", "Value"], rows), ""]
    return out[:-1] if out[-1] == "" else out


def _section_figures(figure_files: Iterable, base_dir) -> list[str]:
    files = list(figure_files or [])
    if not files:
        return []
    out = ["## Figures", ""]
    for f in files:
        caption = figure_caption(Path(f).name)
        out += [f"![{caption}]({_link(f, base_dir)})", "", f"*{caption}*", ""]
    return out[:-1]


def _section_meta(results: Mapping) -> list[str]:
    meta = _get(results, "meta")
    if not isinstance(meta, Mapping) or not meta:
        return []
    out = ["## Run information", ""]
    for key in sorted(meta):
        value = meta[key]
        if isinstance(value, Mapping):
            value = ", ".join(f"{k} {format_number(v)}" for k, v in sorted(value.items()))
        elif isinstance(value, float):
            value = format_number(value)
        out.append(f"- {key}: {value}")
    return out


def render_report_md(results: Mapping[str, Any], figure_files: Iterable = (),
                     base_dir=None) -> str:
    """Render the Markdown report of a study.

    Parameters
    ----------
    results : mapping
        The study's results (see the module docstring). Missing optional parts
        (``derive``, ``meta``, single runs) are left out rather than failing.
    figure_files : iterable of str or Path, optional
        Figure files to embed, in order; captions come from their names
        (:func:`figure_caption`).
    base_dir : str or Path, optional
        Directory the report will live in; links are made relative to it. Figure paths
        are read like :func:`emseat_sym.reporting.plots.save_figures` returns them (absolute or
        relative to the working directory); a bare name found only in ``base_dir`` is
        taken as relative to it. Without ``base_dir`` the paths are linked as given.

    Returns
    -------
    str
        The report, ending with a newline.
    """
    sections = [
        _section_header(results),
        _section_comparison(results),
        _section_all_measures(results),
        _section_comfort(results),
        _section_notes(results),
        _section_derive(results),
        _section_figures(figure_files, base_dir),
        _section_meta(results),
    ]
    return "\n\n".join("\n".join(s) for s in sections if s) + "\n"


def write_report_md(path, results: Mapping[str, Any], figure_files: Iterable = ()) -> Path:
    """Render the report and write it atomically; figure links are relative to its folder.

    Parameters
    ----------
    path : str or Path
        Target file, e.g. ``out/report.md``.
    results, figure_files
        As for :func:`render_report_md`.

    Returns
    -------
    Path
        The written file.
    """
    path = Path(path)
    text = render_report_md(results, figure_files, base_dir=path.parent)
    payload = text.encode("utf-8")
    return atomic_write(path, lambda fh: fh.write(payload))
