"""The bench's whole-process, lane and goal sections as text (after the engine table).

Examples
--------
>>> r = {"derive": {"uncached": {"median_s": 3.0, "cpu_median_s": 2.8, "n": 1},
...                 "cached": {"median_s": 0.6, "cpu_median_s": 0.5, "n": 1},
...                 "speedup": 5.0},
...      "goals": {"derive_cached_s": {"label": "cached emseat derive", "target": 0.8,
...                "value": 0.6, "unit": "s", "at_most": True, "met": True,
...                "cpu_value": 0.5, "met_cpu": True}}}
>>> print("\\n".join(sections_lines(r)))
<BLANKLINE>
whole process (wall median / cpu median, n runs)
  emseat derive      uncached    3.00 s / 2.80 s (1)   cached  600.0 ms / 500.0 ms (1)   x 5.00
<BLANKLINE>
goals
  cached emseat derive                     <= 0.8 s         met     (600.0 ms; from cpu time 500.0 ms: met)
"""

from __future__ import annotations

from emseat_sym.bench.lanes_bench import lanes_bench_text

__all__ = ["sections_lines"]


def _sec(x: float) -> str:
    return f"{x * 1e3:.1f} ms" if x < 1.0 else f"{x:.2f} s"


def _t(s: dict) -> str:
    cpu = s.get("cpu_median_s")
    return (f"{_sec(s['median_s']):>9s}" + (f" / {_sec(cpu)}" if cpu is not None else "")
            + f" ({s['n']})")


def _ratio(x) -> str:
    return "n/a" if x is None else f"x {x:.2f}"


def _value(v, unit: str) -> str:
    if v is None:
        return "not measured"
    if unit == "s":
        return _sec(v)
    return f"{v:.0f} {unit}" if unit == "runs/s" else f"{v:.2f}{unit}"


def sections_lines(result: dict) -> list[str]:
    """Lines for the ``import``, ``derive``, ``study``, ``lanes`` and ``goals`` parts."""
    lines = []
    imp, der, stu = result.get("import"), result.get("derive"), result.get("study")
    if imp or der or stu:
        lines += ["", "whole process (wall median / cpu median, n runs)"]
    if imp:
        lines.append(f"  import emseat_sym  {_t(imp)}   (whole process "
                     f"{_sec(imp['process']['median_s'])}, bare python "
                     f"{_sec(imp['bare_interpreter']['median_s'])})")
    if der:
        lines.append(f"  emseat derive      uncached {_t(der['uncached'])}   cached "
                     f"{_t(der['cached'])}   {_ratio(der['speedup'])}")
    if stu:
        lines.append(f"  emseat reproduce   cold     {_t(stu['cold'])}   warm   "
                     f"{_t(stu['warm'])}   {_ratio(stu['speedup'])}")
    lanes = result.get("lanes")
    if lanes:
        devs = [e["max_dev_acc_rms"] for e in lanes["lanes"]]
        lines += ["", lanes_bench_text(lanes),
                  f"every lane setting against the threaded map on the same "
                  f"{lanes['threaded_map']['runs']} scenarios: max |acc_rms diff| "
                  f"{max(devs):.1e} m/s2"]
    sw = result.get("sweep")
    if sw:
        lines += ["", f"sweep: {sw.get('runs')} runs, local {sw.get('local_runs_per_s', 0):.0f} "
                      f"runs/s (efficiency {sw.get('local_efficiency', 0):.2f} of "
                      f"{sw.get('cores')} cores), Dask {_ratio(sw.get('dask_vs_local'))} "
                      f"of local, max |diff| {sw.get('max_abs_diff')}"]
        if sw.get("dask_cpu_s") is not None:
            lines += [
                f"  CPU per run in the workers: local "
                f"{1e3 * sw['local_worker_cpu_per_run_s']:.1f} ms, Dask "
                f"{1e3 * sw['dask_worker_cpu_per_run_s']:.1f} ms; whole sweep: local "
                f"{sw['local_cpu_s']:.1f} s, Dask {sw['dask_cpu_s']:.1f} s (client and "
                f"scheduler {100 * sw['dask_scheduler_share']:.1f} %), Dask "
                f"{_ratio(sw['dask_vs_local_cpu'])} of local from CPU time",
                f"  counted for both: worker imports and simulator builds; not counted: "
                f"the cluster's start-up ({sw['dask_startup_s']:.1f} s)"]
    goals = result.get("goals")
    if goals:
        lines += ["", "goals"]
        for g in goals.values():
            sign = "<=" if g["at_most"] else ">="
            verdict = {True: "met", False: "MISSED", None: "-"}[g["met"]]
            target = f"{sign} {g['target']:g} {g['unit']}"
            note = (", not judged: not the default 30 s scenario"
                    if g["met"] is None and g["value"] is not None else "")
            if g.get("cpu_value") is not None and g["met"] is not None:
                cpu_verdict = {True: "met", False: "missed"}[g["met_cpu"]]
                note += f"; from cpu time {_value(g['cpu_value'], g['unit'])}: {cpu_verdict}"
            lines.append(f"  {g['label']:40s} {target:16s} {verdict:7s} "
                         f"({_value(g['value'], g['unit'])}{note})")
    return lines
