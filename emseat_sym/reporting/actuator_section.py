"""The actuator's part of report.md: the feasibility verdict, and the coil study's report.

Examples
--------
>>> actuator_section({})
[]
>>> lines = actuator_section({"actuator": {"paper": {"verdict": "It is not."}}})
>>> lines[0], lines[-1]
('## The actuator as a coil', 'It is not.')
"""

from __future__ import annotations

from typing import Mapping, Sequence

from emseat_sym.reporting.names import run_label

__all__ = ["actuator_section", "coil_report_md"]


def actuator_section(results: Mapping) -> list[str]:
    """Lines of the report's actuator section (empty when the results carry no audit)."""
    act = results.get("actuator") or {}
    paper = act.get("paper")
    if not paper:
        return []
    return ["## The actuator as a coil", "", paper["verdict"]]


def coil_report_md(results: Mapping, figure_files: Sequence = ()) -> str:
    """report.md of ``emseat reproduce --plant coil``."""
    c = results["coil"]
    lines = ["# The study on the coil plant", "",
             f"Each magnet is an R-L coil (R = {c['R_ohm']:.4g} ohm) on a {c['V_bat_V']:g} V "
             f"supply ({c['drive_mode']} driver, {c['substeps']} inner updates per sample).",
             "The paper's energy figure (`energy_J_per_h`) is its charge-based estimate, "
             "V_bat x mean current x 1 h; the battery energy below is the integral of u i.",
             ""]
    for case, _ in next(iter(results["runs"].values())).items():
        lines += [f"## {case}", "",
                  "| run | drive | acc RMS (m/s^2) | Wk RMS (m/s^2) | reduction (%) | "
                  "max voltage (V) | saturated (s) | battery (J) | copper loss (J) | "
                  "field change (J) | mechanical (J) | paper estimate (J/h) |",
                  "|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for run, cases in results["runs"].items():
            m = cases[case]
            lines.append(
                f"| {run_label(run)} | {m['drive']} | {m['acc_rms']:.4g} | "
                f"{m['acc_wk_rms']:.4g} | {m['acc_reduction_pct']:.1f} | "
                f"{m['voltage_max_V']:.4g} | {m['saturation_s']:.3g} | "
                f"{m['E_battery_J']:.4g} | {m['E_resistive_J']:.4g} | "
                f"{m['E_field_change_J']:.3g} | {m['E_mechanical_J']:.3g} | "
                f"{m['energy_J_per_h']:.4g} |")
        lines.append("")
    if figure_files:
        lines += ["## Figures", ""] + [f"![{p.name}]({p.name})" for p in figure_files]
    return "\n".join(lines) + "\n"
