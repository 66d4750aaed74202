"""The bench result as a readable table (``emseat bench`` without ``--json``)."""

from __future__ import annotations

from emseat_sym.bench.sections_text import sections_lines
from emseat_sym.runs import BENCH_RUN, CASES, get_run

__all__ = ["bench_text"]


def _duration(s: float | None) -> str:
    if s is None:
        return "n/a"
    if s < 1.0:
        return f"{s * 1e3:.2f} ms"
    return f"{s:.2f} s"


def _target_label(key: str, target: float) -> str:
    if key == "c_median_s":
        return f"c run <= {target * 1e3:g} ms"
    if key == "python_control_over_c":
        return f"c >= {target:g}x faster than python_control"
    if key == "batch_runs_per_s":
        return f"batch >= {target:g} runs/s"
    return key


def bench_text(result: dict) -> str:
    """The result of :func:`~emseat_sym.bench.runner.run_bench` as a readable table.

    Examples
    --------
    >>> r = {"scenario": {"t_end_s": 1.0, "dt_s": 1e-3, "n_steps": 1000,
    ...                   "road_class": "C", "repeat": 1},
    ...      "engines": {"c": {"median_s": 1e-4, "ratio_to_c": 1.0, "max_dev": 0.0,
    ...                        "agrees": True}},
    ...      "batch": {"runs": 2, "seconds": 1e-3, "runs_per_s": 2000.0, "threads": 2,
    ...                "road_seconds": 1e-3},
    ...      "targets": {"c_median_s": {"target": 3e-3, "value": 1e-4, "met": True}},
    ...      "machine": {"cpu": "x", "cores": 2, "compiler_version": "cc"}}
    >>> lines = bench_text(r).splitlines()
    >>> print(lines[2])
    engine              median     x c  max |acc - c| m/s2  agrees
    >>> print(lines[3])
    c                  0.10 ms    1.00            0.00e+00  yes
    >>> print(lines[-3])
    target c run <= 3 ms                          met (0.10 ms)
    """
    sc, m = result.get("scenario"), result["machine"]
    lines = [f"emseat bench: sections {', '.join(result.get('sections', []))}"
             + (" (quick)" if result.get("quick") else "")]
    if sc is not None:
        run = get_run(sc.get("controller", BENCH_RUN))
        case = next(c for c in CASES.values() if not c.disturbed)
        lines = [f"emseat bench: {run.label}, {case.label}, {sc['t_end_s']:g} s at "
                 f"{sc['dt_s'] * 1e3:g} ms ({sc['n_steps']} steps), class-{sc['road_class']} "
                 f"road, median of {sc['repeat']}"]
    if "engines" in result:
        lines += ["", f"{'engine':15s} {'median':>10s} {'x c':>7s}  "
                      f"{'max |acc - c| m/s2':>18s}  agrees"]
    for name, e in result.get("engines", {}).items():
        dev = "n/a" if e["max_dev"] is None else f"{e['max_dev']:.2e}"
        agrees = {True: "yes", False: "NO", None: "(adaptive)"}[e.get("agrees")]
        ratio = e["ratio_to_c"]
        shown = f"{ratio:.2f}" if ratio < 10 else f"{ratio:.0f}"
        lines.append(f"{name:15s} {_duration(e['median_s']):>10s} {shown:>7s}  "
                     f"{dev:>18s}  {agrees}")
    b = result.get("batch")
    rate = "n/a" if b is None or b["runs_per_s"] is None else f"{b['runs_per_s']:.0f}"
    lines += [] if b is None else ["", f"batch: {b['runs']} runs in {_duration(b['seconds'])} = {rate} runs/s on "
                  f"{b['threads']} threads (roads generated beforehand, "
                  f"{_duration(b['road_seconds'])})"]
    if b is not None and b.get("cpu_seconds") is not None and b["seconds"] > 0:
        lines.append(f"       {b['cpu_seconds'] / b['seconds']:.2f} cores busy on average "
                     f"during the batch")
    if result.get("coil"):
        c = result["coil"]
        lines.append(f"coil plant ({c['substeps']} substeps): {_duration(c['coil_median_s'])} "
                     f"per run, {c['ratio']:.1f} x the ideal-current loop")
    if result.get("targets"):
        lines.append("")
        for key, t in result["targets"].items():
            value = t["value"]
            shown = (_duration(value) if key == "c_median_s"
                     else "n/a" if value is None else f"{value:.0f}")
            lines.append(f"target {_target_label(key, t['target']):38s} "
                         f"{'met' if t['met'] else 'MISSED'} ({shown})")
    lines += sections_lines(result)
    load, after = m.get("loadavg_1_5_15min"), m.get("loadavg_after")
    lines += ["", f"machine: {m['cpu']}, {m['cores']} cores"
                  + (f", load {load[0]:g} before the bench" if load else "")
                  + (f", {after[0]:g} after" if after else "")
                  + f"; {m.get('compiler_version')}"]
    rt = result.get("run_time")
    if rt:
        lines.append(f"bench took {rt['wall_s']:.1f} s wall, {rt['cpu_s']:.1f} s cpu in this "
                     f"process and {rt['children_cpu_s']:.1f} s in its child processes")
    return "\n".join(lines)
