"""Sizing the actuator: gap, winding, bias current and poles under supply, current and copper.

A candidate is a magnet spacing (both gaps δ0 at rest, ``gap_total = 2 δ0``), a magnet
coefficient K = μ0 N² S / 4, a bias current i0 and the sliding-surface poles of the
bias-current drive. The winding follows from K and the copper budget m: with a square
pole of area S the mean turn is l_t = 4√S, the wire fills the budget
(A_w = m / (ρ_m N l_t)), and the resistance R = ρ N l_t / A_w = 64 ρ ρ_m K / (μ0 m)
depends on K and m alone (N and S only trade against each other; N is reported for the
pole area of the parameters). The time constant L/R = μ0 m / (32 δ ρ ρ_m) is then fixed
by the copper and the gap: less gap and more copper make a faster coil.

Each candidate runs the study's road (undisturbed) on the coil plant with the voltages
saturated at V_bat and the currents kept in [0, i_max] by the law, and is scored by the
Wk-weighted seat acceleration against the passive seat. :func:`size` evaluates a coarse
grid, then refines around the best candidate, and names for each candidate the limit that
binds: ``voltage`` (the driver saturates more than 1 % of the time), ``current`` (a coil
at i_max more than 1 % of the time), ``gap`` (armature contact, or the stroke using more
than 80 % of the gap), or ``none``.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

import emseat_sym.runs as registry
from emseat_sym.errors import ContactError, ParameterError
from emseat_sym.params import DENSITY_CU, MU_0, Params

__all__ = ["winding_of", "size", "sizing_text", "frontier_figure"]

_AIM_PCT = 50.0
_CLEAN = next(c.name for c in registry.CASES.values() if not c.disturbed)


def winding_of(K: float, params: Params, budget: float) -> dict:
    """Winding of a magnet with coefficient K using ``budget`` kg of copper.

    Examples
    --------
    >>> w = winding_of(12.0, Params(), 233.0)
    >>> round(w["N_turns"]), round(w["R_ohm"])
    (10000, 404)
    """
    mg, w = params.magnet, params.winding
    S = 4.0 * mg.K / (MU_0 * mg.N_turns ** 2)     # the parameters' pole area
    N = math.sqrt(4.0 * K / (MU_0 * S))
    lt = 4.0 * math.sqrt(S)
    A_w = budget / (DENSITY_CU * N * lt)
    return {"K": K, "N_turns": N, "pole_area_m2": S, "turn_length_m": lt,
            "wire_area_m2": A_w, "R_ohm": w.rho_cu * N * lt / A_w, "copper_kg": budget}


def _candidate_params(base: Params, gap: float, K: float, i0: float, R: float,
                      pole: float) -> Params:
    return base.with_overrides({
        "gap_total": 2 * gap, "z0": gap, "z0_unloaded": 1.05 * gap, "K": K,
        "resistance": "given", "R_coil": R, "i_bias": i0,
        "ismc_pole_re": pole, "ismc_pole_im": 0.5 * abs(pole)})


def _evaluate(fn, drive, cp: Params, zr, ref_wk: float) -> dict:
    from emseat_sym.backends.closed_loop import param_vector
    from emseat_sym.backends.coil_loop import coil_param_vector
    from emseat_sym.evaluation.metrics import rms, weighted
    from emseat_sym.study.coil_study import simulate_coil
    d = np.zeros_like(zr)
    gap = cp.magnet.z0
    try:
        r = simulate_coil(fn, drive, cp, zr, d, "size", _CLEAN, p=param_vector(cp),
                          pk=coil_param_vector(cp))
    except ContactError as exc:
        return {"reduction_pct": None, "wk_rms": None, "binds": "gap",
                "contact_t_s": exc.t, "feasible": False}
    wk = rms(weighted(r["acc"], 1.0 / cp.sim.dt))
    i_max = cp.magnet.i_max
    at_i = np.mean((r["i_upper"] >= i_max * (1 - 1e-6)) | (r["i_lower"] >= i_max * (1 - 1e-6)))
    sat = float(np.mean(r["sat_frac"]))
    stroke = float(np.max(np.abs(r["z_s"] - r["z_c"])))
    u = float(np.max(np.maximum(np.abs(r["u_upper"]), np.abs(r["u_lower"]))))
    imax = float(max(np.max(r["i_upper"]), np.max(r["i_lower"])))
    if stroke > 0.8 * (gap - cp.magnet.delta_min):
        binds = "gap"
    elif sat > 0.01:
        binds = "voltage"
    elif at_i > 0.01:
        binds = "current"
    else:
        binds = "none"
    ok = bool(np.isfinite(wk)) and u <= cp.magnet.V_bat * (1 + 1e-9) and imax <= i_max * (1 + 1e-6)
    return {"reduction_pct": float(100 * (1 - wk / ref_wk)) if ok else None,
            "wk_rms": float(wk), "binds": binds, "saturation_frac": sat,
            "at_i_max_frac": float(at_i), "stroke_max_m": stroke, "voltage_max_V": u,
            "current_max_A": imax, "feasible": ok}


def size(params: Params | None = None, quick: bool = False, budget: float | None = None,
         engine: str = "c", cache_dir=None, progress: bool = False) -> dict:
    """Search gap, K (turns), bias current and poles for the best Wk-weighted reduction.

    Parameters
    ----------
    params : Params, optional
        Supply ``V_bat``, limit ``i_max``, the road, and ``copper_budget``.
    quick : bool
        A 2 × 2 × 1 × 1 grid on 4 s of road with one refinement round (for tests).
    budget : float, optional
        Copper mass per magnet, kg (default ``params.winding.copper_budget``).

    Returns
    -------
    dict
        ``best`` (the candidate with the largest reduction), ``candidates`` (every
        evaluated one: gap, K, N, R, i0, pole, reduction, the binding limit),
        ``aim_pct``, ``aim_met``, ``passive_wk_rms``, ``V_bat_V``, ``i_max_A``,
        ``budget_kg`` and ``frontier`` (best reduction per gap).
    """
    from emseat_sym.derivation import derive
    from emseat_sym.evaluation.metrics import rms, weighted
    from emseat_sym.progress import say
    from emseat_sym.study.coil_study import build_coil_runs
    from emseat_sym.study.road import road_from_params
    base = Params() if params is None else params
    budget = base.winding.copper_budget if budget is None else float(budget)
    if not budget > 0:
        raise ParameterError(f"budget = {budget!r} kg is out of range; allowed (0, inf)")
    if quick:
        base = base.with_overrides({"t_end": 4.0})
    run = next(r for r in registry.RUNS.values() if r.drive == "bias")
    i_max = base.magnet.i_max
    gaps = (0.03, 0.06) if quick else (0.025, 0.035, 0.05, 0.08)
    Ks = (5e-3, 2e-2) if quick else (2e-3, 5e-3, 1e-2, 2e-2, 5e-2)
    biases = (0.5 * i_max,) if quick else (0.3 * i_max, 0.5 * i_max)
    poles = (base.control.ismc_pole_re,) if quick else (base.control.ismc_pole_re, -20.0)
    zr = road_from_params(base).zr
    # The passive seat does not depend on the magnets.
    passive = registry.RUNS[registry.REFERENCE_RUN]
    pf, pdrive, _ = build_coil_runs(base, runs=[passive.name], engine=engine,
                                    cache_dir=cache_dir)[passive.name]
    from emseat_sym.study.coil_study import simulate_coil
    ref = simulate_coil(pf, pdrive, base, zr, np.zeros_like(zr), passive.name, _CLEAN)
    ref_wk = rms(weighted(ref["acc"], 1.0 / base.sim.dt))
    fns = {}

    def fn_of(pole):
        if pole not in fns:
            pp = base.with_overrides({"ismc_pole_re": pole, "ismc_pole_im": 0.5 * abs(pole)})
            d = derive(pp)
            fns[pole] = build_coil_runs(pp, d, runs=[run.name], engine=engine,
                                        cache_dir=cache_dir)[run.name][:2]
        return fns[pole]

    seen: dict = {}

    def evaluate(gap, K, i0, pole):
        key = (round(gap, 6), round(K, 9), round(i0, 6), pole)
        if key in seen:
            return seen[key]
        w = winding_of(K, base, budget)
        fn, drive = fn_of(pole)
        cp = _candidate_params(base, gap, K, i0, w["R_ohm"], pole)
        res = _evaluate(fn, drive, cp, zr, ref_wk)
        row = {"gap_m": gap, "K": K, "N_turns": w["N_turns"], "wire_area_m2": w["wire_area_m2"],
               "R_ohm": w["R_ohm"], "copper_kg": budget, "i_bias_A": i0, "pole": pole,
               "tau_s": (2 * K / gap) / w["R_ohm"], **res}
        seen[key] = row
        say(progress, f"  gap {gap:.3f} m  K {K:.3g}  i0 {i0:.2f} A  pole {pole:g}: "
                      f"{res['reduction_pct']} % ({res['binds']})")
        return row

    for g, K, i0, pole in itertools.product(gaps, Ks, biases, poles):
        evaluate(g, K, i0, pole)

    def score(r):
        return -math.inf if r["reduction_pct"] is None else r["reduction_pct"]

    for _ in range(1 if quick else 2):   # local refinement around the best
        b = max(seen.values(), key=score)
        for fg, fK, fi in itertools.product((0.8, 1.0, 1.25), (0.7, 1.0, 1.4), (0.8, 1.0, 1.2)):
            g = b["gap_m"] * fg
            if g <= 2 * base.magnet.delta_min:
                continue
            evaluate(g, b["K"] * fK, min(b["i_bias_A"] * fi, i_max), b["pole"])
    rows = sorted(seen.values(), key=score, reverse=True)
    best = rows[0]
    frontier: dict = {}
    for r in rows:
        g = f"{r['gap_m']:.4g}"
        if g not in frontier or score(r) > score(frontier[g]):
            frontier[g] = r
    aim = best["reduction_pct"] is not None and best["reduction_pct"] >= _AIM_PCT
    return {"run": run.name, "V_bat_V": base.magnet.V_bat, "i_max_A": i_max,
            "budget_kg": budget, "t_end_s": base.sim.t_end, "passive_wk_rms": ref_wk,
            "aim_pct": _AIM_PCT, "aim_met": bool(aim), "best": best,
            "frontier": [{"gap_m": r["gap_m"], "reduction_pct": r["reduction_pct"],
                          "binds": r["binds"]}
                         for r in sorted(frontier.values(), key=lambda r: r["gap_m"])],
            "candidates": rows}


def sizing_text(result: dict) -> str:
    """The table of candidates (best first) and the verdict."""
    b = result["best"]
    head = ("gap m", "K", "N", "R ohm", "tau ms", "i0 A", "pole", "reduction %", "binds")
    rows = [(f"{r['gap_m']:.4g}", f"{r['K']:.3g}", f"{r['N_turns']:.0f}", f"{r['R_ohm']:.3g}",
             f"{1e3 * r['tau_s']:.3g}", f"{r['i_bias_A']:.3g}", f"{r['pole']:g}",
             "-" if r["reduction_pct"] is None else f"{r['reduction_pct']:.1f}", r["binds"])
            for r in result["candidates"]]
    widths = [max(len(x[k]) for x in [head, *rows]) for k in range(len(head))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(x, widths)) for x in [head, *rows]]
    red = b["reduction_pct"]
    verdict = (f"Best: {red:.1f} % Wk-weighted reduction against passive "
               f"(gap {b['gap_m']:.4g} m, K {b['K']:.3g}, i0 {b['i_bias_A']:.3g} A) at "
               f"{result['V_bat_V']:g} V / {result['i_max_A']:g} A with "
               f"{result['budget_kg']:g} kg of copper per magnet; the aim of "
               f"{result['aim_pct']:g} % is {'met' if result['aim_met'] else 'NOT met'}."
               if red is not None else "No candidate ran without armature contact.")
    front = "Frontier (best per gap): " + ", ".join(
        f"{f['gap_m']:.3g} m: {'-' if f['reduction_pct'] is None else round(f['reduction_pct'], 1)}"
        f" % ({f['binds']})" for f in result["frontier"])
    return "\n".join([*lines, "", verdict, front])


def frontier_figure(result: dict):
    """Best reduction per gap (a matplotlib Figure)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    fig = Figure(figsize=(5, 3.5))
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    f = [x for x in result["frontier"] if x["reduction_pct"] is not None]
    ax.plot([x["gap_m"] for x in f], [x["reduction_pct"] for x in f], "o-")
    ax.axhline(result["aim_pct"], color="k", ls=":")
    ax.set_xlabel("gap at rest (m)")
    ax.set_ylabel("Wk reduction vs passive (%)")
    ax.grid(True, lw=0.3)
    return fig
