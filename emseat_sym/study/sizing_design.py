"""One candidate of the actuator sizing: its winding, parameters, run and score.

The pieces :mod:`emseat_sym.study.sizing` searches with, and that the axes, the check over
seeds and the files of a sizing read (:mod:`~emseat_sym.study.sizing_axes`,
:mod:`~emseat_sym.study.sizing_check`, :mod:`~emseat_sym.study.sizing_files`): the
winding that K and the copper budget give, a candidate's parameters, its run on the coil
plant scored by the Wk-weighted reduction against the passive seat, the limit that binds,
the search over a grid (:class:`SizingSearch`) and the texts of one design.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

import emseat_sym.runs as registry
from emseat_sym.backends.loop_io import MAPACCUM_BASE
from emseat_sym.errors import ContactError, ParameterError
from emseat_sym.evaluation.iso2631 import weighted
from emseat_sym.evaluation.signals import rms
from emseat_sym.params import DENSITY_CU, MU_0, Params
from emseat_sym.paramspec import shown
from emseat_sym.progress import finite_or_none, say
from emseat_sym.study.disturbance import disturbance_signal
from emseat_sym.study.road import road_from_params
from emseat_sym.study.simulate import build_simulator
from emseat_sym.toolchain.compiler import DEFAULT_CFLAGS

__all__ = ["AIM_PCT", "AIM_PASSIVE_PCT", "AIM_CONVENTIONAL_PCT", "candidate_params", "SUMMARY_KEYS", "winding_of", "check_levels", "score", "reduction_text",
           "design_text", "quick_note", "SizingSearch", "point_summary", "gap_frontier"]

AIM_PASSIVE_PCT = 60.0
"""The aim: Wk-weighted seat acceleration at least this much below the paper's passive
seat, % (mean over the road seeds of the check, clean class-C road)."""

AIM_CONVENTIONAL_PCT = 25.0
"""The aim: and at least this much below the conventional seat
(:func:`~emseat_sym.study.baselines.conventional_seat`), %."""

AIM_PCT = AIM_PASSIVE_PCT
"""The aim against the passive seat, the one the coil's tracking search scores by, %."""

_CLEAN = next(c.name for c in registry.CASES.values() if not c.disturbed)

# Simulators of this process on the coil actuator by (parameters, run, engine, cache
# folder): a second search with the same road and poles builds nothing.
_BUILT: dict = {}


def _built(params: Params, run: str, engine: str, cache_dir, actuator: str = "coil"):
    """The coil actuator's simulator of ``run`` at ``params``' structure; every candidate
    runs on it with its own vector parameters and coil inputs (``simulate(at=...)``).
    ``actuator`` ``ideal`` for the passive seat, which carries no magnets (on the coil it
    would carry the armature of the parameters' magnets)."""
    key = (params, run, engine, None if cache_dir is None else str(cache_dir), actuator)
    if key not in _BUILT:
        # a search runs each loop hundreds of times: compiled for the fastest run
        _BUILT[key] = build_simulator(params, runs=[run], engine=engine, cache_dir=cache_dir,
                                      base=MAPACCUM_BASE, flags=DEFAULT_CFLAGS,
                                      actuator=actuator)
    return _BUILT[key]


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


def check_levels(name: str, values, unit: str) -> tuple:
    """``values`` (a sequence or ``"a,b,c"``) as sorted distinct positive finite floats.

    Examples
    --------
    >>> check_levels("--supplies", "96, 48,96", "V")
    (48.0, 96.0)
    >>> check_levels("--budgets", "5,-1", "kg")
    Traceback (most recent call last):
    ...
    emseat_sym.errors.ParameterError: --budgets -1 kg is out of range; allowed (0, inf) kg
    """
    if isinstance(values, str) and not values.strip():
        raise ParameterError(f"{name} is empty; give comma-separated values in {unit}, "
                             f"or none to skip")
    if isinstance(values, str):
        items = [v.strip() for v in values.split(",")]
    elif isinstance(values, (list, tuple)):
        items = list(values)
    else:
        raise ParameterError(f"{name} {shown(values)} is not allowed; give a list of "
                             f"numbers in {unit} or comma-separated text")
    out = set()
    for item in items:
        try:
            v = float(item)
        except (TypeError, ValueError, OverflowError):
            raise ParameterError(f"{name} {shown(item)} is not a number; allowed: positive "
                                 f"numbers in {unit}, comma-separated") from None
        if not (math.isfinite(v) and v > 0):
            raise ParameterError(f"{name} {v:g} {unit} is out of range; allowed "
                                 f"(0, inf) {unit}")
        out.add(v)
    if not out:
        raise ParameterError(f"{name} is empty; give comma-separated values in {unit}")
    return tuple(sorted(out))


def candidate_params(base: Params, gap: float, K: float, i0: float, R: float,
                      pole: float, V_bat: float) -> Params:
    return base.with_overrides({
        "gap_total": 2 * gap, "z0": gap, "z0_unloaded": 1.05 * gap, "K": K,
        "resistance": "given", "R_coil": R, "i_bias": i0, "V_bat": V_bat,
        "ismc_pole_re": pole, "ismc_pole_im": 0.5 * abs(pole)})


def _evaluate(sim, cp: Params, zr, ref_wk: float, d=None, case: str = _CLEAN) -> dict:
    d = np.zeros_like(zr) if d is None else d
    gap = cp.magnet.z0
    try:
        r = sim.simulate(next(iter(sim.runs)), zr, d, case=case, at=cp)
    except ContactError as exc:
        return {"reduction_pct": None, "wk_rms": None, "binds": "gap",
                "saturation_frac": None, "at_i_max_frac": None, "stroke_max_m": None,
                "voltage_max_V": None, "current_max_A": None, "feasible": False,
                "contact_t_s": exc.t}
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
            "wk_rms": finite_or_none(wk), "binds": binds,
            "saturation_frac": finite_or_none(sat), "at_i_max_frac": finite_or_none(at_i),
            "stroke_max_m": finite_or_none(stroke), "voltage_max_V": finite_or_none(u),
            "current_max_A": finite_or_none(imax), "feasible": ok, "contact_t_s": None}


def score(row: dict) -> float:
    """A candidate's reduction, −inf where it failed (contact, a limit exceeded)."""
    return -math.inf if row["reduction_pct"] is None else row["reduction_pct"]


def reduction_text(row: dict, i_max: float | None = None) -> str:
    """A row's reduction as printed: ``"26.9 %"``, or ``"n/a"`` with why it has none.

    Examples
    --------
    >>> reduction_text({"reduction_pct": 26.940636934474107})
    '26.9 %'
    >>> reduction_text({"reduction_pct": None, "contact_t_s": 0.3125})
    'n/a (armature contact at 0.312 s)'
    >>> reduction_text({"reduction_pct": None, "contact_t_s": None, "wk_rms": 0.3,
    ...                 "voltage_max_V": 48.0, "u_max_V": 48.0, "current_max_A": 5.2}, 5.0)
    'n/a (current above i_max = 5 A)'
    """
    if row.get("reduction_pct") is not None:
        return f"{row['reduction_pct']:.1f} %"
    if row.get("contact_t_s") is not None:
        return f"n/a (armature contact at {row['contact_t_s']:.3g} s)"
    if "wk_rms" in row and row["wk_rms"] is None:
        return "n/a (acceleration not finite)"
    u, u_max = row.get("voltage_max_V"), row.get("u_max_V")
    if u is not None and u_max is not None and u > u_max * (1 + 1e-9):
        return f"n/a (voltage above the driver limit {u_max:g} V)"
    i = row.get("current_max_A")
    if i is not None and i_max is not None and i > i_max * (1 + 1e-6):
        return f"n/a (current above i_max = {i_max:g} A)"
    if row.get("binds") == "gap":
        return "n/a (armature contact)"
    return "n/a (outside the limits)"


def design_text(row: dict, V_bat: float | None = None, budget: float | None = None) -> str:
    """A design in words: gap, K, bias and pole, with the driver limit and the copper it
    uses where they are below what is available (``V_bat`` V, ``budget`` kg).

    Examples
    --------
    >>> design_text({"gap_m": 0.0375, "K": 0.014, "i_bias_A": 2.0, "pole": -40.0,
    ...              "u_max_V": 200.0, "copper_kg": 5.0}, 800.0, 20.0)
    'gap 37.5 mm, K 0.014 N m²/A², i0 2 A, pole -40, driver 200 of 800 V, 5 of 20 kg of copper'
    """
    def used(x, avail, unit):
        return f"{x:g} {unit}" if avail is None or x >= avail else f"{x:g} of {avail:g} {unit}"
    return (f"gap {1e3 * row['gap_m']:.3g} mm, K {row['K']:.3g} N m²/A², "
            f"i0 {row['i_bias_A']:.3g} A, pole {row['pole']:g}, "
            f"driver {used(row['u_max_V'], V_bat, 'V')}, "
            f"{used(row['copper_kg'], budget, 'kg')} of copper")


def quick_note(result: dict) -> str:
    """The sentence that marks a ``quick`` result as an estimate ('' otherwise)."""
    if not result.get("quick"):
        return ""
    return (f"Quick estimate (--quick: {result['t_end_s']:g} s of road, a coarse grid, "
            f"for tests); its numbers are not the study's: run without --quick for them.")


class SizingSearch:
    """What every search of one :func:`size` call shares: road, passive seat, compiled drives.

    The supply and the copper are run-time inputs of the compiled coil loop, so searches
    at other V_bat or budgets reuse the drives built here (one per pole pair).
    """

    def __init__(self, base: Params, engine: str = "c", cache_dir=None,
                 progress: bool = False):
        self.base, self.engine, self.cache_dir, self.progress = base, engine, cache_dir, progress
        self.run = next(r for r in registry.RUNS.values() if r.drive == "bias")
        self.zr = road_from_params(base).zr
        # The passive seat does not depend on the magnets.
        passive = registry.RUNS[registry.REFERENCE_RUN]
        ref = _built(base, passive.name, engine, cache_dir, "ideal").simulate(
            passive.name, self.zr, np.zeros_like(self.zr), case=_CLEAN)
        self.ref_wk = float(rms(weighted(ref["acc"], 1.0 / base.sim.dt)))
        self.fns: dict = {}
        self.seen: dict = {}
        self.roads: dict = {(base.road.seed, _CLEAN): (self.zr, np.zeros_like(self.zr),
                                                       self.ref_wk)}

    def road_case(self, seed: int, case: str):
        """``(zr, d, a_w passive)``: the road of ``seed``, the disturbance of ``case`` and
        the passive seat's Wk-weighted RMS on both (``None`` if it ends in contact)."""
        if (seed, case) not in self.roads:
            road = road_from_params(self.base.with_overrides({"seed": seed}))
            c = registry.CASES[case]
            d = disturbance_signal(self.base, road.t) if c.disturbed else np.zeros_like(road.zr)
            passive = registry.RUNS[registry.REFERENCE_RUN]
            sim = _built(self.base, passive.name, self.engine, self.cache_dir, "ideal")
            try:
                ref = sim.simulate(passive.name, road.zr, d, case=case)
                wk = float(rms(weighted(ref["acc"], 1.0 / self.base.sim.dt)))
            except ContactError:
                wk = None
            self.roads[(seed, case)] = (road.zr, d, wk)
        return self.roads[(seed, case)]

    def rerun(self, design: dict, seed: int, case: str, u_max: float | None = None) -> dict:
        """A design (a row or frontier point) on road ``seed`` in ``case``, scored against
        the passive seat on the same road and case; its driver limit is ``u_max`` (default
        the design's own ``u_max_V``). Keys as a candidate's measured ones."""
        zr, d, ref = self.road_case(seed, case)
        u = design["u_max_V"] if u_max is None else float(u_max)
        w = winding_of(design["K"], self.base, design["copper_kg"])
        sim = self.fn_of(design["pole"])
        cp = candidate_params(self.base, design["gap_m"], design["K"], design["i_bias_A"],
                               w["R_ohm"], design["pole"], u)
        res = _evaluate(sim, cp, zr, math.nan if ref is None else ref, d, case)
        if ref is None:
            res["reduction_pct"], res["feasible"] = None, False
        return res

    def fn_of(self, pole: float):
        """The simulator of the bias drive with sliding-surface poles ``pole ± |pole|/2 j``."""
        if pole not in self.fns:
            pp = self.base.with_overrides({"ismc_pole_re": pole, "ismc_pole_im": 0.5 * abs(pole)})
            self.fns[pole] = _built(pp, self.run.name, self.engine, self.cache_dir)
        return self.fns[pole]

    def evaluate(self, gap: float, K: float, i0: float, pole: float, V_bat: float,
                 budget: float, u_max: float | None = None,
                 copper: float | None = None) -> dict:
        """One candidate's row at supply ``V_bat`` and copper budget ``budget``.

        The design may use less than is available: its driver limited to ``u_max`` ≤
        V_bat and ``copper`` ≤ budget kg per magnet (default all of both). Each design
        runs once; its row names what was available (``V_bat_V``, ``budget_kg``) and
        what it uses (``u_max_V``, ``copper_kg``).
        """
        u_max = V_bat if u_max is None else min(float(u_max), V_bat)
        copper = budget if copper is None else min(float(copper), budget)
        key = (round(gap, 6), round(K, 9), round(i0, 6), pole, u_max, copper)
        if key not in self.seen:
            w = winding_of(K, self.base, copper)
            sim = self.fn_of(pole)
            cp = candidate_params(self.base, gap, K, i0, w["R_ohm"], pole, u_max)
            res = _evaluate(sim, cp, self.zr, self.ref_wk)
            self.seen[key] = {"u_max_V": u_max, "copper_kg": copper, "gap_m": gap, "K": K,
                              "N_turns": w["N_turns"], "wire_area_m2": w["wire_area_m2"],
                              "R_ohm": w["R_ohm"], "i_bias_A": i0, "pole": pole,
                              "tau_s": (2 * K / gap) / w["R_ohm"], **res}
            row = self.seen[key]
            say(self.progress, f"  {design_text(row, V_bat, budget)}: "
                               f"{reduction_text(row, self.base.magnet.i_max)} "
                               f"(binds: {res['binds']})")
        return {"V_bat_V": V_bat, "budget_kg": budget, **self.seen[key]}

    def search(self, V_bat: float, budget: float, gaps, Ks, biases, poles, rounds: int,
               seeds=(), refine=((0.8, 1.0, 1.25), (0.7, 1.0, 1.4), (0.8, 1.0, 1.2))
               ) -> list[dict]:
        """Grid × seeds, then ``rounds`` of local refinement; rows best first.

        The grid uses all of ``V_bat`` and ``budget``. ``seeds`` are designs (rows) run
        besides the grid with the driver limit and copper they use (capped at what is
        available), so a search with more supply or copper finds at least what its seeds
        reached. Each round tries the gap, K and i0 of the best row, and of the best
        that uses all of V_bat and the budget, scaled by every combination of the
        factors in ``refine`` (each with the driver limit and copper of its centre).
        """
        i_max = self.base.magnet.i_max
        rows = [self.evaluate(g, K, i0, pole, V_bat, budget)
                for g, K, i0, pole in itertools.product(gaps, Ks, biases, poles)]
        rows += [self.evaluate(s["gap_m"], s["K"], s["i_bias_A"], s["pole"], V_bat, budget,
                               s["u_max_V"], s["copper_kg"]) for s in seeds]
        for _ in range(rounds):   # local refinement around the best
            full = [r for r in rows if (r["u_max_V"], r["copper_kg"]) == (V_bat, budget)]
            centres = {id(c): c for c in (max(rows, key=score), max(full, key=score))}
            for b, (fg, fK, fi) in itertools.product(centres.values(),
                                                     itertools.product(*refine)):
                g = b["gap_m"] * fg
                if g <= 2 * self.base.magnet.delta_min:
                    continue
                rows.append(self.evaluate(g, b["K"] * fK, min(b["i_bias_A"] * fi, i_max),
                                          b["pole"], V_bat, budget, b["u_max_V"],
                                          b["copper_kg"]))
        unique = {(round(r["gap_m"], 6), round(r["K"], 9), round(r["i_bias_A"], 6), r["pole"],
                   r["u_max_V"], r["copper_kg"]): r for r in rows}
        return sorted(unique.values(), key=score, reverse=True)


SUMMARY_KEYS = ("V_bat_V", "budget_kg", "u_max_V", "copper_kg", "gap_m", "reduction_pct",
                "binds", "K", "N_turns", "R_ohm", "i_bias_A", "pole", "tau_s", "saturation_frac", "at_i_max_frac",
                "stroke_max_m", "voltage_max_V", "current_max_A")
"""The keys of one frontier point: its best design, its limits and its reduction."""


def point_summary(rows: list[dict]) -> dict:
    """One point of a frontier from its rows (best first), with how many were run."""
    return {**{k: rows[0].get(k) for k in SUMMARY_KEYS}, "n_candidates": len(rows)}


def gap_frontier(rows) -> list[dict]:
    """The best row per gap (:func:`point_summary` of each), by increasing gap."""
    per_gap: dict = {}
    for r in rows:
        per_gap.setdefault(f"{r['gap_m']:.4g}", []).append(r)
    fronts = [point_summary(sorted(rs, key=score, reverse=True)) for rs in per_gap.values()]
    return sorted(fronts, key=lambda f: f["gap_m"])
