"""Feasibility audit: the coil voltage an ideal-current run would need (Eq. 4, 7).

A run with ideal current sources says nothing about the voltage behind its currents.
With the coil model of :mod:`emseat_sym.symbolic.coil`, ψ_j = L(δ_j) i_j with
L(δ) = 2K/δ, and u_j = R i_j + dψ_j/dt. Over each sample interval [t_k, t_{k+1}] of the
traces the flux change splits exactly into

* an inductive part L̄ Δi / dt (L̄ the mean of L at both ends),
* a motional part ī (ΔL/Δδ) Δδ / dt (ī the mean current; ΔL/Δδ = −2K/(δ_k δ_{k+1}) is the
  secant of dL/dδ = −2K/δ², so that the two parts add up to Δψ/dt without remainder),
* and a resistive part R ī,

so :func:`required_voltages` equals R ī + Δ(L i)/dt to rounding, the independent check
:func:`flux_difference_voltages` computes. :func:`audit_run` condenses them into the
numbers a supply must meet: median, 99th percentile and maximum of the larger coil
voltage, the fraction of intervals above V_bat, the field energy Σ ½ L i² and a verdict.
"""

from __future__ import annotations

from typing import Mapping

import numpy as np

import emseat_sym.runs as registry
from emseat_sym.backends.loop_io import coil_resistance, gap_values
from emseat_sym.params import Params

__all__ = ["required_voltages", "flux_difference_voltages", "audit_run", "AUDIT_KEYS",
           "verdict_sentence", "actuator_summary"]

AUDIT_KEYS = ("voltage_p50_V", "voltage_p99_V", "voltage_max_V", "frac_above_V_bat",
              "feasible")
"""The keys of each run's audit in ``results.json`` (``actuator.runs``)."""


def _gaps(z_s, z_c, params: Params):
    mg = params.magnet
    return gap_values(z_s, z_c, mg.z0, mg.gap_total)


def required_voltages(z_s, z_c, i_upper, i_lower, dt: float, params: Params,
                      R: float | None = None) -> dict:
    """Inductive, motional and resistive voltage of each coil per sample interval, V.

    Parameters
    ----------
    z_s, z_c : array_like
        Seat and body displacement at t_k, m.
    i_upper, i_lower : array_like
        Currents held over [t_k, t_{k+1}) by the ideal source, A.
    dt : float
        Sample period, s.
    params : Params
    R : float, optional
        Coil resistance, Ω (default from the winding, see
        :func:`emseat_sym.backends.loop_io.coil_resistance`).

    Returns
    -------
    dict
        ``{"upper": {...}, "lower": {...}}`` with arrays ``inductive``, ``motional``,
        ``resistive`` and ``total`` (length N − 1) and ``field_energy`` ½ L i² (length N).
    """
    if R is None:
        R = coil_resistance(params)
    K = params.magnet.K
    du, dd = _gaps(z_s, z_c, params)
    out = {}
    for name, delta, i in (("upper", du, i_upper), ("lower", dd, i_lower)):
        i = np.asarray(i, dtype=float)
        L = 2 * K / delta
        L_mid = 0.5 * (L[1:] + L[:-1])
        i_mid = 0.5 * (i[1:] + i[:-1])
        slope = -2 * K / (delta[1:] * delta[:-1])
        inductive = L_mid * np.diff(i) / dt
        motional = i_mid * slope * np.diff(delta) / dt
        resistive = R * i_mid
        out[name] = {"inductive": inductive, "motional": motional, "resistive": resistive,
                     "total": inductive + motional + resistive,
                     "field_energy": 0.5 * L * i ** 2}
    return out


def flux_difference_voltages(z_s, z_c, i_upper, i_lower, dt: float, params: Params,
                             R: float) -> dict:
    """The check: u = R ī + (ψ_{k+1} − ψ_k)/dt with ψ = L(δ) i straight from the traces, V."""
    K = params.magnet.K
    du, dd = _gaps(z_s, z_c, params)
    out = {}
    for name, delta, i in (("upper", du, i_upper), ("lower", dd, i_lower)):
        i = np.asarray(i, dtype=float)
        psi = 2 * K * i / delta
        out[name] = R * 0.5 * (i[1:] + i[:-1]) + np.diff(psi) / dt
    return out


def audit_run(z_s, z_c, i_upper, i_lower, dt: float, params: Params,
              R: float | None = None) -> dict:
    """Per-run summary of what the coils and their supply would have to deliver.

    Returns
    -------
    dict
        ``voltage_p50_V``, ``voltage_p99_V``, ``voltage_max_V`` (of the larger |u| of the
        two coils per interval), ``frac_above_V_bat``, the same statistics of each part
        (``inductive_p50_V`` …), ``field_energy_max_J``, ``field_energy_mean_J``,
        ``current_max_A``, ``R_ohm``, ``V_bat_V`` and ``feasible`` (every interval within
        V_bat and every current within i_max).
    """
    if R is None:
        R = coil_resistance(params)
    v = required_voltages(z_s, z_c, i_upper, i_lower, dt, params, R)
    V_bat, i_max = params.magnet.V_bat, params.magnet.i_max
    worst = np.maximum(np.abs(v["upper"]["total"]), np.abs(v["lower"]["total"]))
    W = v["upper"]["field_energy"] + v["lower"]["field_energy"]
    i_peak = float(max(np.max(np.abs(i_upper)), np.max(np.abs(i_lower))))
    res = {
        "voltage_p50_V": float(np.median(worst)),
        "voltage_p99_V": float(np.percentile(worst, 99)),
        "voltage_max_V": float(np.max(worst)),
        "frac_above_V_bat": float(np.mean(worst > V_bat)),
    }
    for part in ("inductive", "motional", "resistive"):
        mag = np.maximum(np.abs(v["upper"][part]), np.abs(v["lower"][part]))
        res[f"{part}_p50_V"] = float(np.median(mag))
        res[f"{part}_p99_V"] = float(np.percentile(mag, 99))
    res.update({
        "field_energy_max_J": float(np.max(W)),
        "field_energy_mean_J": float(np.mean(W)),
        "current_max_A": i_peak,
        "R_ohm": float(R),
        "V_bat_V": float(V_bat),
        "feasible": bool(res["voltage_max_V"] <= V_bat and i_peak <= i_max * (1 + 1e-12)),
    })
    return res


def verdict_sentence(run: str, audit: Mapping) -> str:
    """One sentence on whether a coil on the parameters' supply can carry ``run``'s currents."""
    label = registry.get_run(run).label
    word = "feasible" if audit["feasible"] else "not feasible"
    return (f"The {label} design is {word} on a {audit['V_bat_V']:g} V supply: following "
            f"its currents needs a median coil voltage of {audit['voltage_p50_V']:.0f} V "
            f"(99th percentile {audit['voltage_p99_V']:.0f} V, peak "
            f"{audit['voltage_max_V']:.0f} V), above the supply "
            f"{100 * audit['frac_above_V_bat']:.0f} % of the time, with up to "
            f"{audit['field_energy_max_J']:.0f} J in the magnetic field.")


def actuator_summary(study) -> dict:
    """The audit of an ideal-current study's own traces: ``{"runs": …, "paper": …}``.

    ``runs`` holds :data:`AUDIT_KEYS` per audited run and case; ``paper`` the full audit
    of the paper's design (undisturbed) with its ``verdict`` sentence.
    """
    p = study.params
    paper = registry.find_run(registry.LAW_SFC, registry.PAPER_GAINS).name
    first = next(iter(registry.CASES))
    runs: dict = {}
    out: dict = {"runs": runs}
    for r in registry.ideal_runs():
        for case in registry.CASES:
            res = study.results.get((r.name, case))
            if res is None or not r.controlled:
                continue
            a = audit_run(res.zs, res.zc, res["i_upper"], res["i_lower"], p.sim.dt, p)
            runs.setdefault(r.name, {})[case] = {k: a[k] for k in AUDIT_KEYS}
            if r.name == paper and case == first:
                out["paper"] = {"run": paper, "case": case, **a,
                                "verdict": verdict_sentence(paper, a)}
    return out
