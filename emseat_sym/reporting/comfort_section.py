"""The report's section on fair baselines: rankings, the paper's claims, SEAT factors,
and what the tracking-error mean measures.

:func:`comfort_ranking_section` reads only ``results["runs"]`` (the comfort keys of
:mod:`emseat_sym.study.comfort_keys` included) and finds the runs it compares through
the registry's law families, so it renders for any subset of runs.

Examples
--------
>>> comfort_ranking_section({"runs": {}})
[]
"""

from __future__ import annotations

from typing import Mapping

import emseat_sym.runs as registry
from emseat_sym.reporting.names import case_label, run_label

__all__ = ["claims", "merged_runs", "comfort_ranking_section"]


def _fmt(x, digits: int = 4) -> str:
    if x is None:
        return "–"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, str):
        return x
    return f"{x:.{digits}g}"


def _table(header, rows) -> list[str]:
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    return out + ["| " + " | ".join(r) + " |" for r in rows]


def _run(law: str, gains: str | None = None) -> str | None:
    try:
        return registry.find_run(law, gains).name
    except LookupError:
        return None


def _tuned() -> str | None:
    return next((r.name for r in registry.RUNS.values() if r.plant), None)


def _cases():
    clean = next(c.name for c in registry.CASES.values() if not c.disturbed)
    dist = next((c.name for c in registry.CASES.values() if c.disturbed), None)
    return clean, dist


def merged_runs(results: Mapping) -> dict:
    """``runs`` with the ``comfort`` keys of each run and case merged in."""
    runs = results.get("runs") or {}
    comfort = results.get("comfort") or {}
    return {r: {c: {**(m or {}), **((comfort.get(r) or {}).get(c) or {})}
                for c, m in (cases or {}).items()} for r, cases in runs.items()}


def claims(runs: Mapping) -> list[tuple[str, str, bool | None]]:
    """The paper's claims re-checked: (claim, evidence, holds), holds None if unknown."""
    clean, dist = _cases()

    def val(run, case, key="acc_wk_rms"):
        return ((runs.get(run) or {}).get(case) or {}).get(key) if run else None

    sfc, ismc = _run(registry.LAW_SFC, registry.PAPER_GAINS), _run(registry.LAW_ISMC)
    ref, tuned = registry.REFERENCE_RUN, _tuned()
    lqi, bl = _run(registry.LAW_SFC_INTEGRAL), _run(registry.LAW_ISMC_BOUNDARY)
    aw, lp = _run(registry.LAW_ISMC_ANTIWINDUP), _run(registry.LAW_SFC_LOWPASS)
    out = []

    def cmp(text, a, b, ca, cb, key="acc_wk_rms"):
        va, vb = val(a, ca, key), val(b, cb, key)
        holds = None if va is None or vb is None else va < vb
        out.append((text, f"{_fmt(va)} vs {_fmt(vb)} ({key})", holds))

    cmp("state feedback beats ISMC undisturbed", sfc, ismc, clean, clean, "acc_rms")
    cmp("ISMC beats state feedback under the disturbance", ismc, sfc, dist, dist, "acc_rms")
    for name in (sfc, ismc):
        for case in (clean, dist):
            a, b = val(name, case), val(tuned, case)
            if a is not None and b is not None:
                out.append((f"{run_label(name)} reduces a_w against the tuned passive seat "
                            f"({case_label(case)})",
                            f"{100 * (1 - a / b):.1f} % (against the paper's passive seat "
                            f"{100 * (1 - a / val(ref, case)):.1f} %)", a < b))
    cmp("an integral alone (no sliding term) rejects the disturbance as well as ISMC",
        lqi, ismc, dist, dist)
    if lqi and ismc:
        a, b = val(lqi, dist), val(ismc, dist)
        if a is not None and b is not None:
            out[-1] = (out[-1][0], out[-1][1], a <= 1.05 * b)
    va, vb = val(bl, dist), val(ismc, dist)
    out.append(("a switching gain above the disturbance bound (boundary layer) improves on "
                "the paper's ε", f"{_fmt(va)} vs {_fmt(vb)} (acc_wk_rms, disturbed)",
                None if va is None or vb is None else va < 0.99 * vb))
    va, vb = val(aw, dist, "acc_rms"), val(ismc, dist, "acc_rms")
    out.append(("anti-windup matters on this road (it acts only while a current saturates)",
                f"{_fmt(va)} vs {_fmt(vb)} (acc_rms)",
                None if va is None or vb is None else abs(va - vb) > 1e-9))
    cmp("the 0.5 z_c target is a good comfort target (a low-passed target is not better)",
        ismc, lp, clean, clean)
    return out


def comfort_ranking_section(results: Mapping) -> list[str]:
    """Markdown lines of the section (empty without the comfort keys)."""
    runs = merged_runs(results)
    clean, dist = _cases()
    have = [r for r in runs if "seat_factor_pct" in ((runs[r] or {}).get(clean) or {})]
    if not have:
        return []

    def m(run, case, key):
        return ((runs[run] or {}).get(case) or {}).get(key)

    lines = ["## Fair baselines, rankings and the paper's claims", ""]
    tuned = _tuned()
    if tuned and m(tuned, clean, "plant_overrides"):
        c_s = m(tuned, clean, "plant_overrides").get("c_s")
        lines += [f"The tuned passive seat (`{tuned}`) has c_s = {_fmt(c_s)} N s/m, the "
                  "damping that minimises the Wk-weighted seat RMS on this road (bounded "
                  "scalar search), against the paper's passive seat's "
                  f"{_fmt(results.get('config', {}).get('vehicle', {}).get('c_s'))} N s/m.",
                  ""]
    for case in (clean, dist):
        if case is None:
            continue
        order = sorted(have, key=lambda r: m(r, case, "acc_wk_rms") or float("inf"))
        by_i = sorted(have, key=lambda r: m(r, case, "i_rms") or 0.0)
        rows = [[str(k + 1), run_label(r), _fmt(m(r, case, "acc_wk_rms")),
                 _fmt(m(r, case, "seat_factor_pct"), 3), _fmt(m(r, case, "i_rms")),
                 str(by_i.index(r) + 1), _fmt(m(r, case, "travel_used")),
                 _fmt(m(r, case, "tire_load_rms")), _fmt(m(r, case, "acc_hf_rms")),
                 _fmt(m(r, case, "di_dt_max")),
                 f"{m(r, case, 'iso_method')}: {_fmt(m(r, case, 'iso_value'))}",
                 f"{_fmt(m(r, case, 'vdv_8h'))} ({m(r, case, 'health_zone')})"]
                for k, r in enumerate(order)]
        lines += [f"Ranked by Wk-weighted seat RMS, {case_label(case)} (rank by RMS current "
                  "in its own column; the SEAT factor is a_w(seat) / a_w(floor)):", "",
                  *_table(["#", "run", "a_w (m/s²)", "SEAT (%)", "i RMS (A)", "# by i",
                           "travel (m)", "tire load RMS (N)", "acc > 50 Hz (m/s²)",
                           "max di/dt (A/s)", "ISO method: value", "VDV 8 h (zone)"],
                         rows), ""]
    rows = [[c, e, {True: "holds", False: "does not hold", None: "not computed"}[h]]
            for c, e, h in claims(runs)]  # runs merged with the comfort keys
    lines += ["The paper's claims and this toolkit's stronger baselines:", "",
              *_table(["claim", "evidence", "verdict"], rows), "",
              "The target y_d = 0.5 z_c bounds what any tracking law can reach: tracking "
              "it perfectly passes half the floor's vibration to the seat, and holding the "
              "seat at half the body's low-frequency motion makes the magnets fight the "
              "spring. A target that follows the body only below the Wk band (the "
              "low-passed target) isolates far better for a little more current and "
              "travel; it uses ξ as its filter state and so has no "
              "integral against the disturbance.", ""]
    rows = [[run_label(r), case_label(c), _fmt(m(r, c, "err_mean")),
             _fmt(m(r, c, "err_mean_end_position"))]
            for r in have for c in (clean, dist)
            if c and m(r, c, "err_mean_end_position") is not None]
    lines += [
        "**The tracking-error mean is not a performance figure.** Averaging the loop "
        "z̈_s = v − d/m_s with v = L y_d − k1 z_s − k2 ż_s over the run gives "
        "mean(e) = −[Δż_s/T + k2 Δz_s/T + mean(d)/m_s] / k1, and with z_s ≈ 0.5 z_c the "
        "end-position term is ≈ −(k2/2k1)·(z_c(T) − z_c(0))/T: the mean is set by where "
        "the body happens to be when the record stops (and by the disturbance's mean), not "
        "by how well the seat tracks. For a law with the integral ξ, forward Euler makes "
        "mean(e) = (ξ(T) − ξ(0))/T exactly, and on the sliding surface ξ(T) follows the "
        "seat's end position again. The right column recomputes the mean from the end "
        "values of the traces alone:", "",
        *_table(["run", "case", "err_mean (m)", "from the end position (m)"], rows)]
    return lines
