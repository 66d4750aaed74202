"""The actuator's part of report.md: the feasibility verdict of commanded currents, or
what a study on a real actuator measured of it (voltages, saturation, energy balance).

Examples
--------
>>> actuator_section({})
[]
>>> lines = actuator_section({"actuator": {"paper": {"verdict": "It is not."}}})
>>> lines[0], lines[-1]
('## The actuator as a coil', 'It is not.')
>>> r = {"plant": "coil", "plant_info": {"label": "R-L coils", "R_ohm": 404.0,
...      "V_bat_V": 48.0, "drive_mode": "recovery", "substeps": 10},
...      "runs": {"passive": {"clean": {"voltage_max_V": 0.0}}}}
>>> actuator_section(r)[0]
'## The actuator: R-L coils'
"""

from __future__ import annotations

from typing import Mapping

from emseat_sym.io.records import actuator_measures
from emseat_sym.reporting.names import case_label, run_label
from emseat_sym.reporting.text import format_number

__all__ = ["actuator_section"]


def actuator_section(results: Mapping) -> list[str]:
    """Lines of the report's actuator section (empty when the results say nothing of it)."""
    info = results.get("plant_info") or {}
    if results.get("plant", "ideal") != "ideal" and info:
        return _measured_section(results, info)
    paper = (results.get("actuator") or {}).get("paper")
    if not paper:
        return []
    return ["## The actuator as a coil", "", paper["verdict"]]


def _one_winding(info: Mapping) -> list[str]:
    """What the report says of an actuator with one bipolar winding (the voice coil, the
    hybrid pair): its force at the current limit and the stiffness its magnets add."""
    if "negative_stiffness_N_per_m" not in info:
        return []
    text = (f"Its one winding is driven from {info['V_bat']:g} V through an inner current "
            f"loop ({info['substeps']} updates per sample) and gives "
            f"{info['force_at_i_max_N']:.4g} N at i_max = {info['i_max_A']:g} A "
            f"({info['voltage_at_i_max_V']:.3g} V of it resistive; "
            f"{info['copper_mass_kg']:.3g} kg of copper). ")
    k = info["negative_stiffness_N_per_m"]
    if k == 0:
        text += "Its force does not depend on the position: it adds no stiffness. "
    else:
        text += (f"Its magnets add a negative stiffness of {k:.4g} N/m "
                 f"({100 * info['negative_stiffness_share_of_k_s']:.1f} % of k_s): with the "
                 f"power off the seat stands on {info['power_off_stiffness_N_per_m']:.4g} "
                 f"N/m, {info['f_power_off_Hz']:.3g} Hz instead of "
                 f"{info['f_seat_Hz']:.3g} Hz on a fixed floor. ")
    text += ("Its current is reported split by the direction of its force (i_lower for "
             "i > 0, i_upper for i < 0), so `energy_J_per_h` is the paper's charge-based "
             "estimate V_bat x mean |i| x 1 h; the battery energy below is the integral of "
             "u i over the run.")
    return [text, ""]


def _end_stops(info: Mapping) -> list[str]:
    """What the report says of the actuator's end stops, when they are on."""
    st = info.get("end_stops") or {}
    if not st:
        return []
    if not st.get("on"):
        return ["The end stops are off in this study (`end_stops = off`).", ""]
    return [(f"An elastomer end stop sits before each face ({st['model']} contact, "
             f"k = {st['k_stop_N_per_m']:.4g} N/m, c = {st['c_stop_N_s_per_m2']:.4g} "
             f"N s/m²): the seat meets it {1e3 * st['free_travel_up_m']:.3g} mm above and "
             f"{1e3 * st['free_travel_down_m']:.3g} mm below rest, and a run stops as "
             f"contact only with a stop fully compressed (gap "
             f"{1e3 * st['contact_gap_m']:.3g} mm). A hit is counted, not the end of the "
             "run: the tables below give each run's hits, time in contact, peak stop "
             "force, absorbed energy and peak seat acceleration."), ""]


def _ok(ok) -> str:
    return "not evaluated" if ok is None else ("yes" if ok else "**no**")


def _workshop(info: Mapping) -> list[str]:
    """The checks a workshop makes of the design, and the copper's rise in each run."""
    checks = info.get("workshop")
    if not checks:
        return []
    lines = ["### What a workshop would check", "",
             (f"The moving armature ({info['armature_mass_kg']:.4g} kg) rides on the "
              f"seat: the runs take m_s = {info['m_s_with_armature_kg']:.5g} kg. "
              if info.get("armature_on_seat", True) else
              f"The moving armature would weigh {info['armature_mass_kg']:.4g} kg; the "
              f"runs keep the paper's seat (m_s = {info['m_s_with_armature_kg']:.5g} kg). ")
             + f"The design's "
             f"copper is {info['copper_mass_kg']:.4g} kg; binding limit: "
             f"{info['binding_limit']}.", "",
             "| check | value | bound | unit | passes | how |", "|---|---|---|---|---|---|"]
    for c in checks:
        lines.append(f"| {c['name']} | {format_number(c['value'])} | "
                     f"{format_number(c['bound'])} | {c['unit']} | {_ok(c['ok'])} | "
                     f"{c['source']} |")
    by_run = info.get("workshop_runs") or {}
    rows = [(run, case, {c["name"]: c for c in v["checks"]}, v["binding_limit"])
            for run, cases in by_run.items() for case, v in cases.items()]
    if rows:
        lines += ["", "With each run's copper loss (one-node winding, its hot resistance "
                  "on the supply):", "",
                  "| run | case | temperature rise (K) | supply at i_max, hot (V) | "
                  "binding limit |", "|---|---|---|---|---|"]
        for run, case, c, binding in rows:
            rise, supply = c.get("temperature_rise", {}), c.get("supply_i_max", {})
            lines.append(f"| {run_label(run)} | {case_label(case)} | "
                         f"{format_number(rise.get('value'))} | "
                         f"{format_number(supply.get('value'))} | {binding} |")
    return lines + [""]


def _measured_section(results: Mapping, info: Mapping) -> list[str]:
    lines = [f"## The actuator: {info.get('label', results['plant'])}", ""]
    design = info.get("design")
    if isinstance(design, Mapping) and design:
        lines += ["Its hardware: " + ", ".join(
            f"{k} = {format_number(v) if isinstance(v, (int, float)) else v}"
            for k, v in design.items() if not isinstance(v, Mapping)) + ".", ""]
    if "R_ohm" in info:
        lines += [f"Each magnet is an R-L coil (R = {info['R_ohm']:.4g} ohm) on a "
                  f"{info['V_bat_V']:g} V supply ({info['drive_mode']} driver, "
                  f"{info['substeps']} inner current-loop updates per sample). "
                  "`energy_J_per_h` in the tables above is the paper's charge-based "
                  "estimate (V_bat x mean current x 1 h); the battery energy below is "
                  "the integral of u i over the run.", ""]
    lines += _one_winding(info) + _end_stops(info)
    lines += _workshop(info)
    runs = results["runs"]
    measures = actuator_measures()
    keys = [k for k in measures
            if any(k in m for cases in runs.values() for m in cases.values())]
    if not keys:
        return lines
    cases = list(next(iter(runs.values())))
    for case in cases:
        lines += [f"### {case_label(case)}", "",
                  "| run | " + " | ".join(f"{measures[k][0]} ({measures[k][1]})"
                                         for k in keys) + " |",
                  "|---|" + "---|" * len(keys)]
        for run, by_case in runs.items():
            m = by_case.get(case, {})
            lines.append(f"| {run_label(run)} | "
                         + " | ".join(format_number(m.get(k)) for k in keys) + " |")
        lines.append("")
    return lines[:-1]
