"""The report's section on the seats an active seat must beat, from ``baselines`` of
``results.json`` (:class:`~emseat_sym.io.records.Baselines`).

It names the conventional seat and the softening + skyhook law with their values, puts
the paper's passive seat, the Wk-optimal damper, the conventional seat and the law side
by side (a_w, its reduction against the paper's passive seat and against the
conventional seat, RMS stroke, SEAT factor against the coupled and against the rigid-seat
floor, ISO 2631-1 comfort reaction), and states where the comfort bounds come from.
"""

from __future__ import annotations

from typing import Mapping

import emseat_sym.runs as registry
from emseat_sym.reporting.comfort_section import merged_runs
from emseat_sym.reporting.names import case_label, run_label

__all__ = ["baselines_section"]


def _fmt(x, digits: int = 4) -> str:
    return "–" if x is None else f"{x:.{digits}g}"


def _pct(a, b) -> str:
    return "–" if a is None or not b else f"{100.0 * (1.0 - a / b):.1f}"


def _shown() -> list[str]:
    """The passive runs (the paper's and the baselines) and the softening + skyhook law."""
    return [r.name for r in registry.RUNS.values()
            if r.law in (registry.LAW_PASSIVE, registry.LAW_SKYHOOK)]


def _conventional() -> str | None:
    """The run on the conventional seat (its plant overrides say so)."""
    return next((r.name for r in registry.RUNS.values()
                 if registry.CONVENTIONAL in r.plant.values()), None)


def baselines_section(results: Mapping) -> list[str]:
    """Markdown lines of the section (empty without ``baselines``)."""
    b = results.get("baselines") or {}
    if not b:
        return []
    runs = merged_runs(results)
    conv, sky = b.get("conventional_seat") or {}, b.get("skyhook_law") or {}
    conv_run, sky_run = _conventional(), registry.find_run(registry.LAW_SKYHOOK).name
    lines = ["## Seats an active seat must beat", ""]
    if conv:
        lines += [f"The conventional seat (`{conv_run}`) is a levelled suspension seat at "
                  f"f_n = {_fmt(conv.get('f_n_hz'), 3)} Hz with ζ = {_fmt(conv.get('zeta'), 3)} "
                  f"on the seat mass: k_s = {_fmt(conv.get('k_s'))} N/m, c_s = "
                  f"{_fmt(conv.get('c_s'))} N s/m (its static deflection "
                  f"{_fmt(conv.get('static_deflection_levelled_m'), 3)} m is taken by the "
                  "levelling).", ""]
    if sky:
        lines += [
            f"The softening + skyhook law (`{sky_run}`) reads a seat accelerometer (leaky "
            f"integral, corner {_fmt(sky.get('leak_hz'), 3)} Hz) and the relative "
            "displacement with its rate, and asks the magnets for "
            "F = c_sky ŵ_s + c_rel (ż_s − ż_c) − k_soft (z_s − z_c) (downward on the "
            f"seat) through Eq. 27: k_soft = {_fmt(sky.get('k_soft'))} N/m (the seat "
            f"softened to {_fmt(sky.get('used_soft_hz'), 3)} Hz), c_sky = "
            f"{_fmt(sky.get('c_sky'))} N s/m (ζ = {_fmt(sky.get('used_zeta_sky'), 3)}), "
            f"c_rel = {_fmt(sky.get('c_rel'))} N s/m (ζ = {_fmt(sky.get('used_zeta_rel'), 3)}). "
            "The values minimise the Wk-weighted RMS on the road's ISO 8608 spectrum with "
            "the RMS stroke held to the conventional seat's: on that spectrum a_w = "
            f"{_fmt(sky.get('used_a_w'))} m/s² against the conventional seat's "
            f"{_fmt(sky.get('conventional_a_w'))} and the paper's passive seat's "
            f"{_fmt(sky.get('passive_a_w'))} (the optimum for this study's parameters: "
            f"{_fmt(sky.get('soft_hz'), 3)} Hz, ζ_sky = {_fmt(sky.get('zeta_sky'), 3)}, "
            f"ζ_rel = {_fmt(sky.get('zeta_rel'), 3)}, a_w = {_fmt(sky.get('a_w'))} m/s²).",
            ""]
    floor = b.get("rigid_floor_a_w")
    seat_rigid = b.get("seat_factor_rigid_pct") or {}
    travel = b.get("travel_rms") or {}
    zones = b.get("comfort_zones") or {}
    reactions = zones.get("reactions") or {}
    ref = registry.REFERENCE_RUN
    for case in registry.CASES:
        names = [r for r in _shown() if case in (runs.get(r) or {})]
        if not names:
            continue

        def m(run, key):
            return ((runs.get(run) or {}).get(case) or {}).get(key)

        a_ref, a_conv = m(ref, "acc_wk_rms"), m(conv_run, "acc_wk_rms")
        rows = [[run_label(r), _fmt(m(r, "acc_wk_rms")), _pct(m(r, "acc_wk_rms"), a_ref),
                 _pct(m(r, "acc_wk_rms"), a_conv), _fmt((travel.get(r) or {}).get(case)),
                 _fmt(m(r, "travel_used")), _fmt(m(r, "seat_factor_pct"), 3),
                 _fmt((seat_rigid.get(r) or {}).get(case), 3),
                 " / ".join((reactions.get(r) or {}).get(case) or []) or "–"]
                for r in names]
        lines += [f"{case_label(case).capitalize()}:", "",
                  "| run | a_w (m/s²) | below passive (%) | below conventional (%) | "
                  "stroke RMS (m) | stroke max (m) | SEAT, coupled floor (%) | "
                  "SEAT, rigid-seat floor (%) | ISO 2631-1 reaction |",
                  "|---|---|---|---|---|---|---|---|---|",
                  *("| " + " | ".join(r) + " |" for r in rows), ""]
    if floor is not None:
        lines += [f"The rigid-seat floor is the body's acceleration with the seat and "
                  f"occupant bolted to it, a_w = {_fmt(floor)} m/s² on this road; a SEAT "
                  "factor above 100 % against it means the seat amplifies what the car "
                  "would give without it.", ""]
    if zones.get("bounds"):
        bands = "; ".join(f"{_fmt(lo, 3)}–{_fmt(hi, 3) if hi is not None else '∞'}: {what}"
                          for lo, hi, what in zones["bounds"])
        lines += [f"ISO 2631-1 comfort reactions (a_w in m/s²): {bands}. Source: "
                  f"{zones.get('source', '–')}.", ""]
    return lines[:-1] if lines and lines[-1] == "" else lines
