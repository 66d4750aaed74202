"""The bench's whole-process, lane and goal sections as text (after the engine table).

The whole-process timings are one table, each command's variants side by side: derive
uncached and cached, reproduce cold, warm and warm without the figure cache, reproduce
after a study (again, with a changed parameter, with a new seed) and on a fresh cache
(and again), each with its ratio to the row it is compared with. The goals follow,
each judged on its raw value (the verdict) and, where the bench measured this machine's
speed, also on the value scaled to the machine the goals were written on.

Examples
--------
>>> r = {"derive": {"uncached": {"median_s": 3.0, "cpu_median_s": 2.8, "n": 1},
...                 "cached": {"median_s": 0.6, "cpu_median_s": 0.5, "n": 1},
...                 "speedup": 5.0},
...      "machine_speed": {"c_run_s": 5.1e-3, "reference_s": [2.4e-3, 2.7e-3],
...                        "slowdown": 2.0, "source": "engines"},
...      "goals": {"derive_cached_s": {"label": "cached emseat derive", "target": 0.8,
...                "value": 0.6, "unit": "s", "at_most": True, "met": True,
...                "cpu_value": 0.5, "met_cpu": True, "scaled_value": 0.3,
...                "met_scaled": True}}}
>>> print("\\n".join(sections_lines(r)))
<BLANKLINE>
whole process                               wall median   cpu median  runs
  emseat derive, uncached                        3.00 s       2.80 s     1
  emseat derive, cached                        600.0 ms     500.0 ms     1  uncached / cached x 5.00
<BLANKLINE>
machine speed: the compiled 30 s run takes 5.10 ms here (engines section), 2.4-2.7 ms where the goals were written: x 2.00 slower
<BLANKLINE>
goals (the verdict is the raw value; scaled: as the goals' machine would see it, by the speed above)
  cached emseat derive                     <= 0.8 s         met     (600.0 ms; from cpu time 500.0 ms: met; scaled 300.0 ms: met)
"""

from __future__ import annotations

from emseat_sym.bench.lanes_bench import lanes_bench_text
from emseat_sym.bench.mcu_bench import mcu_lines

__all__ = ["sections_lines"]


def _sec(x: float) -> str:
    return f"{x * 1e3:.1f} ms" if x < 1.0 else f"{x:.2f} s"


def _ratio(x) -> str:
    return "n/a" if x is None else f"x {x:.2f}"


def _value(v, unit: str) -> str:
    if v is None:
        return "not measured"
    if unit == "s":
        return _sec(v)
    return f"{v:.0f} {unit}" if unit == "runs/s" else f"{v:.2f}{unit}"


def _row(label: str, s: dict | None, note: str = "") -> list[str]:
    if not s:
        return []
    cpu = s.get("cpu_median_s")
    cells = (f"  {label:40s} {_sec(s['median_s']):>12s} "
             f"{'-' if cpu is None else _sec(cpu):>12s} {s['n']:>5d}")
    return [cells + (f"  {note}" if note else "")]


def _process_lines(result: dict) -> list[str]:
    imp, der, stu = result.get("import"), result.get("derive"), result.get("study")
    what, cold, gen = result.get("whatif"), result.get("cold"), result.get("codegen")
    tune = result.get("retune")
    chg = (der or {}).get("changed")
    if not (imp or der or stu or what or cold or gen or tune):
        return []
    lines = ["", f"{'whole process':42s} {'wall median':>12s} {'cpu median':>12s}  runs"]
    if imp:
        lines += _row("import emseat_sym", {**imp, "cpu_median_s": None},
                      f"(whole process {_sec(imp['process']['median_s'])}, bare python "
                      f"{_sec(imp['bare_interpreter']['median_s'])})")
    if der:
        lines += _row("emseat derive, uncached", der["uncached"])
        lines += _row("emseat derive, cached", der["cached"],
                      f"uncached / cached {_ratio(der['speedup'])}")
    if chg:
        lines += _row("emseat derive, first on an empty cache", chg["first"])
        lines += _row("emseat derive, then a new m_s", chg["plant"])
        lines += _row("emseat derive, then a new zeta", chg["design"])
    if stu:
        lines += _row("emseat reproduce, cold", stu["cold"])
        lines += _row("emseat reproduce, warm", stu["warm"],
                      f"cold / warm {_ratio(stu['speedup'])}")
        lines += _row("emseat reproduce, warm, no figure cache",
                      stu.get("warm_no_figure_cache"),
                      f"without / with figure cache {_ratio(stu.get('figure_cache_speedup'))}")
    if what:
        lines += _row("emseat reproduce after a study, again", what["repeat"])
        lines += _row("  one parameter changed", what["parameter"],
                      f"/ again {_ratio(what['parameter_over_repeat'])}")
        lines += _row("  a new road seed", what["seed"],
                      f"/ again {_ratio(what['seed_over_repeat'])}")
    if cold:
        lines += _row("emseat reproduce, fresh cache", cold["fresh"])
        lines += _row("emseat reproduce, fresh cache, again", cold["repeat"],
                      f"fresh / again {_ratio(cold['fresh_over_repeat'])}")
    if tune:
        lines += _row(f"emseat sweep --retune, {tune['points']} new points",
                      tune["new_points"])
        lines += _row("  the same sweep again", tune["repeat"],
                      f"new / again {_ratio(tune['new_over_repeat'])}")
    if gen:
        lines += _row("emseat codegen after a derive", gen["codegen"])
    return lines


def _speed_lines(speed: dict | None) -> list[str]:
    if not speed:
        return []
    low, high = speed["reference_s"]
    where = "engines section" if speed["source"] == "engines" else "a probe of it"
    pace = (f"x {speed['slowdown']:.2f} slower" if speed["slowdown"] >= 1
            else f"x {1 / speed['slowdown']:.2f} faster")
    return ["", f"machine speed: the compiled 30 s run takes {speed['c_run_s'] * 1e3:.2f} ms "
                f"here ({where}), {low * 1e3:g}-{high * 1e3:g} ms where the goals were "
                f"written: {pace}"]


def _goal_line(g: dict) -> str:
    sign = "<=" if g["at_most"] else ">="
    verdict = {True: "met", False: "MISSED", None: "-"}[g["met"]]
    target = f"{sign} {g['target']:g} {g['unit']}"
    note = (", not judged: not the default 30 s scenario"
            if g["met"] is None and g["value"] is not None else "")
    word = {True: "met", False: "missed"}
    if g.get("cpu_value") is not None and g["met"] is not None:
        note += f"; from cpu time {_value(g['cpu_value'], g['unit'])}: {word[g['met_cpu']]}"
    if g.get("scaled_value") is not None and g.get("met_scaled") is not None:
        note += f"; scaled {_value(g['scaled_value'], g['unit'])}: {word[g['met_scaled']]}"
    return (f"  {g['label']:40s} {target:16s} {verdict:7s} "
            f"({_value(g['value'], g['unit'])}{note})")


def sections_lines(result: dict) -> list[str]:
    """Lines for the ``import``, ``derive``, ``study``, ``lanes``, ``sweep``, ``mcu``,
    machine speed and ``goals`` parts."""
    lines = _process_lines(result)
    lanes = result.get("lanes")
    if lanes:
        devs = [e["max_dev_acc_rms"] for e in lanes["lanes"]]
        lines += ["", lanes_bench_text(lanes),
                  f"every lane setting against the threaded map on the same "
                  f"{lanes['threaded_map']['runs']} scenarios: max |acc_rms diff| "
                  f"{max(devs):.1e} m/s2"]
    sw = result.get("sweep")
    if sw:
        lines += ["", f"sweep: {sw.get('runs')} runs, measures in the "
                      f"{sw.get('measured_in', 'traces')}, local "
                      f"{sw.get('local_runs_per_s', 0):.0f} "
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
                f"  counted for both: the workers' start (local: "
                f"{sw.get('local_start_method', '?')}; Dask: spawned) and loading the "
                f"compiled loops; not counted: the cluster's start-up "
                f"({sw['dask_startup_s']:.1f} s) and deriving and compiling loops the "
                f"cache did not hold ({sw.get('build_seconds', 0.0):.1f} s)",
                f"  single run here: {1e3 * sw['single_run_s']:.2f} ms "
                f"({1e3 * sw['single_run_cpu_s']:.2f} ms CPU)"]
    if result.get("mcu"):
        lines += ["", *mcu_lines(result["mcu"])]
    speed = result.get("machine_speed")
    lines += _speed_lines(speed)
    goals = result.get("goals")
    if goals:
        lines += ["", "goals" + (" (the verdict is the raw value; scaled: as the goals' "
                                 "machine would see it, by the speed above)" if speed else "")]
        lines += [_goal_line(g) for g in goals.values()]
    return lines
