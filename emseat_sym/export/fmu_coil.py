"""The coil's closed loop as an FMU: ``emseat export fmu --actuator coil``.

The seat on its two R–L coils under a registry run's drive (``current``: the law behind
the inner current loop; ``bias``: i0 ± i_c; ``voltage``: the relative-degree-3 law) is
one CasADi step of :func:`emseat_sym.backends.coil_loop.coil_loop`,
``(x, w = [z_r; d], p, pc, pk) -> (x_next, y)``, the step the study's coil runs are
made of. The FMU compiles CasADi's C of that step, with the gaps after it for the
armature-contact check, and declares:

- **states** (outputs with start values, :data:`~emseat_sym.backends.loop_io.COIL_STATE_NAMES`):
  the seat's six, both flux linkages, the error integral and the energies so far, starting
  where the study's run starts (:func:`~emseat_sym.backends.loop_io.coil_initial_state`);
- **computed outputs**, the rest of the loop's per-sample output
  (:data:`~emseat_sym.backends.loop_io.COIL_OUTPUT_NAMES`: acceleration, currents, the
  voltages averaged over the sample, current commands, saturated share), evaluated at
  the state and the inputs set last; each declares the inputs it depends on;
- **inputs** ``z_r``, ``d``, held over each sample;
- **parameters**, all tunable with their SI units: the plant's vector ``p`` by name, the
  controller's copy ``pc`` as ``controller.<name>``, the coil's ``pk`` (``R``,
  ``V_bat``, ``recovery``, ``i0``) and ``delta_min``; ``dt`` is fixed.

Every entry is placed by its name in the loop's vectors, never by position. The C core
is that of every FMU (``fmu_c/``, its ``loop`` part).

Examples
--------
>>> COIL_WHATS
('closed-loop',)
>>> "sfc_voltage" in COIL_FMU_RUNS and "ismc_bias" in COIL_FMU_RUNS
True
>>> signal_info("psi_upper")
('V s', 'flux linkage of the upper coil, psi = 2 K i / delta_u')
"""

from __future__ import annotations

from emseat_sym.errors import CodegenError

__all__ = ["COIL_WHATS", "COIL_FMU_RUNS", "coil_fmu_spec", "loop_functions",
           "signal_info"]

COIL_WHATS = ("closed-loop",)
"""What the coil's FMU holds (its plant and its drives alone are not exported)."""


def _coil_fmu_runs() -> tuple[str, ...]:
    from emseat_sym.runs import RUNS
    return tuple(r.name for r in RUNS.values() if not r.plant)


COIL_FMU_RUNS = _coil_fmu_runs()
"""The runs ``--run`` accepts with ``--actuator coil``: every registry run on the nominal
plant (a run that finds its own plant at study time, ``passive_tuned``, is not one
loop)."""

_SIGNALS = {
    "psi_upper": ("V s", "flux linkage of the upper coil, psi = 2 K i / delta_u"),
    "psi_lower": ("V s", "flux linkage of the lower coil, psi = 2 K i / delta_d"),
    "E_bat": ("J", "battery energy so far, integral of u_upper i_upper + u_lower i_lower"),
    "E_R": ("J", "copper loss so far, integral of R (i_upper^2 + i_lower^2)"),
    "E_mech": ("J", "work of the magnet forces on seat and body so far, integral of "
                    "F (dz_c - dz_s)"),
    "acc": ("m/s^2", "seat acceleration after the sample's first inner current-loop "
                     "update (at t + dt/M)"),
    "i_upper": ("A", "current of the upper coil, psi_upper delta_u / (2 K)"),
    "i_lower": ("A", "current of the lower coil, psi_lower delta_d / (2 K)"),
    "u_upper": ("V", "voltage of the upper coil, mean over the sample"),
    "u_lower": ("V", "voltage of the lower coil, mean over the sample"),
    "i_upper_cmd": ("A", "current command of the upper coil (the voltage drive: the bias "
                         "flux's current)"),
    "i_lower_cmd": ("A", "current command of the lower coil"),
    "sat_frac": ("1", "share of the sample's substeps with a coil voltage cut by the "
                      "driver"),
}

_COIL_PARAMS = {
    "R": ("ohm", "coil resistance (the winding's, or R_coil)"),
    "V_bat": ("V", "supply of the driver: u <= V_bat (Sec. 5.2)"),
    "recovery": ("1", "1: energy recovery, u >= -V_bat while i > 0; 0: freewheeling, "
                      "u >= 0"),
    "i0": ("A", "bias current of the differential drive and the voltage drive's upper "
                "coil"),
}


def signal_info(name: str) -> tuple[str, str]:
    """``(unit, description)`` of a coil-loop state or output."""
    from emseat_sym.seat_signals import signal
    if name in _SIGNALS:
        return _SIGNALS[name]
    try:
        s = signal(name)
    except Exception:
        raise CodegenError(f"the coil loop's signal {name!r} has no unit here; declare "
                           f"it in emseat_sym.export.fmu_coil") from None
    return s.unit, s.description


def loop_functions(law, params, drive: str):
    """The coil loop's step for the FMU, ``(x, w, p, pc, pk) -> (x_next, y, gaps)`` with
    y the computed outputs in the order returned (by name) and the gaps (δ_u, δ_d) after
    the step; and per computed output the names of the inputs it depends on."""
    import casadi
    from emseat_sym.backends.closed_loop import casadi_gaps
    from emseat_sym.backends.coil_loop import coil_loop
    from emseat_sym.backends.loop_io import (COIL_OUTPUT_NAMES, COIL_PARAM_NAMES,
                                             COIL_STATE_NAMES, PARAM_NAMES)
    from emseat_sym.seat_signals import EXOGENOUS
    step = coil_loop(law, params, drive).step
    x = casadi.SX.sym("x", len(COIL_STATE_NAMES))
    w = casadi.SX.sym("w", len(EXOGENOUS))
    p = casadi.SX.sym("p", len(PARAM_NAMES))
    pc = casadi.SX.sym("pc", len(PARAM_NAMES))
    pk = casadi.SX.sym("pk", len(COIL_PARAM_NAMES))
    x_next, y = step(x, w, p, pc, pk)
    computed = tuple(n for n in COIL_OUTPUT_NAMES if n not in COIL_STATE_NAMES)
    rows = [y[COIL_OUTPUT_NAMES.index(n)] for n in computed]
    s = COIL_STATE_NAMES.index
    gaps = casadi_gaps(x_next[s("z_s")], x_next[s("z_c")], p[PARAM_NAMES.index("z0")],
                       p[PARAM_NAMES.index("gap_total")])
    fn = casadi.Function("emseat_fmu_loop_step", [x, w, p, pc, pk],
                         [x_next, casadi.vertcat(*rows), casadi.vertcat(*gaps)],
                         ["x", "w", "p", "pc", "pk"], ["x_next", "y", "gaps"], {"cse": True})
    depends = {n: tuple(e.name for j, e in enumerate(EXOGENOUS)
                        if casadi.depends_on(row, w[j]))
               for n, row in zip(computed, rows)}
    return fn, computed, depends


def coil_fmu_spec(what: str, run_name: str, derivation, params, fmi: str = "2"):
    """The :class:`~emseat_sym.export.fmu_xml.FmuSpec` of the coil's closed loop of run
    ``run_name`` (``what`` must be ``closed-loop``)."""
    from emseat_sym.backends.loop_io import (COIL_PARAM_NAMES, COIL_STATE_NAMES,
                                             PARAM_NAMES, coil_initial_state,
                                             coil_param_vector)
    from emseat_sym.export.fmu_xml import FmuSpec, Variable, check_names
    from emseat_sym.params import field_info
    from emseat_sym.runs import get_run
    from emseat_sym.seat_signals import EXOGENOUS
    if what not in COIL_WHATS:
        raise CodegenError(f"the coil's {what} is not exported as an FMU")
    run = get_run(run_name)
    fn, computed, depends = loop_functions(derivation.laws[run.name], params, run.drive)
    dt = field_info("dt")
    V = [Variable("dt", "parameter", "fixed", dt.unit,
                  f"{dt.doc}; every communication step is a whole multiple of it "
                  f"({dt.ref})", params.sim.dt, "DT")]
    x0 = coil_initial_state(params, run.drive)
    for k, name in enumerate(COIL_STATE_NAMES):
        unit, doc = signal_info(name)
        V.append(Variable(name, "output", "discrete" if name == "xi" else "continuous",
                          unit, doc, float(x0[k]), "X" if k == 0 else ""))
    V += [Variable(e.name, "input", "continuous", e.unit, e.description, 0.0,
                   e.name.upper()) for e in EXOGENOUS]
    for k, name in enumerate(computed):
        unit, doc = signal_info(name)
        V.append(Variable(name, "output", "continuous", unit, doc, None,
                          "Y" if k == 0 else "", depends=depends[name]))
    values = params.vector(PARAM_NAMES)
    for prefix, role, who in (("", "P", "plant"), ("controller.", "PC", "controller")):
        for k, name in enumerate(PARAM_NAMES):
            f = field_info(name)
            V.append(Variable(prefix + name, "parameter", "tunable", f.unit,
                              f"{who}: {f.doc}" + (f" ({f.ref})" if f.ref else ""),
                              float(values[k]), role if k == 0 else ""))
    pk = coil_param_vector(params)
    for k, name in enumerate(COIL_PARAM_NAMES):
        unit, doc = _COIL_PARAMS[name]
        V.append(Variable(name, "parameter", "tunable", unit, f"coil: {doc}", float(pk[k]),
                          "PK" if k == 0 else ""))
    contact = field_info("delta_min")
    V.append(Variable("delta_min", "parameter", "tunable", contact.unit,
                      f"{contact.doc}: a step that ends with a gap at or below it is an "
                      f"error", float(params.magnet.delta_min), "DELTA_MIN"))
    if fmi == "3":
        V.append(Variable("time", "independent", "continuous", "s", "simulation time", None,
                          "TIME"))
    check_names(V)
    model_id = f"emseat_{run.name}_coil_closed_loop" + ("_fmi3" if fmi == "3" else "")
    text = (f"{run.label}: the seat on two R-L coils at V_bat ({run.drive} drive, "
            f"{params.driver.current_substeps} RK4 substeps per sample)")
    return FmuSpec(model_id, f"emseat_sym closed-loop coil FMU - {text}", tuple(V),
                   plant=False, controller=False, integral=False, loop_functions=(fn,),
                   loop=(len(COIL_STATE_NAMES), len(computed)))
