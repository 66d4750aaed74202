"""The ``mcu`` section of ``emseat bench``: the single-precision controller, on the host
and on the emulated Cortex-M4F.

For the paper's state-feedback run (the gains printed in Eq. 34) and its integral
sliding-mode run (:data:`PIL_RUNS`), on the study's road (seed of ``params``, no
disturbance):

1. the study's closed loop (the compiled CasADi run, double) gives the measured states
   of every sample;
2. those states go to the controller compiled for this machine in double and in float
   (:func:`~emseat_sym.export.mcu.host_build`): the largest current error of float;
3. the float controller closes the loop itself: the plant integrated in double (the
   closed loop's RK4 step, compiled), the controller called through ``ctypes`` with the
   state rounded to float each sample; seat acceleration RMS and Wk-weighted RMS
   against the double loop's;
4. the same states go to ``pil.elf`` in QEMU (``mps2-an386``, ``-icount shift=0``): its
   currents and statuses against the host's float ones, bit for bit, and the
   instructions of each control call (SysTick ticks × 40), with the time they take at
   :data:`~emseat_sym.export.mcu.CPU_HZ` (one instruction per cycle) against the
   sample period;
5. the sizes of the cross-compiled controller and program (``arm-none-eabi-size``).

The coils' two drives (:func:`coil_pil_runs`: the sliding mode through the bias-current
drive, the voltage law) go through steps 1, 2 and 4 as well, on the states of the
study's coil runs (the coil loop, the same road): the bias drive's currents once per
sample dt, the voltage law's coil voltages once per driver update h = dt/M (fed the
samples' states, both flux linkages and the body acceleration the driver reads), each
call's instructions against its own period.

Steps 4 and 5 need ``arm-none-eabi-gcc`` and ``qemu-system-arm``; without them the
section says so (``pil`` None) and reports the rest.
"""

from __future__ import annotations

import ctypes
import tempfile
from pathlib import Path

import numpy as np

from emseat_sym.backends.integrators import rk4_step
from emseat_sym.backends.loop_io import (N_PARAM, coil_param_vector, initial_state,
                                         param_vector)
from emseat_sym.derivation import derive
from emseat_sym.errors import CodegenError, ParameterError
from emseat_sym.evaluation.iso2631 import weighted
from emseat_sym.evaluation.signals import rms
from emseat_sym.export.mcu import (ARM_CC, COIL_MEAS_ORDER, CPU_HZ, C_FLAGS,
                                   INSNS_PER_TICK, LAW_CODES, MACHINE, MEAS_ORDER, QEMU,
                                   VOLTAGE_LAW, host_build, run_pil, tool, write_mcu)
from emseat_sym.params import Params, as_params
from emseat_sym.progress import say
from emseat_sym.runs import (CASES, DERIVED_GAINS, DRIVE_BIAS, DRIVE_CURRENT, DRIVE_VOLTAGE,
                             LAW_ISMC, LAW_SFC, PAPER_GAINS, RUNS)
from emseat_sym.study.road import road_from_params
from emseat_sym.toolchain.compiler import compile_shared

__all__ = ["PIL_RUNS", "REL_FLOOR", "pil_runs", "coil_pil_runs", "mcu_section",
           "mcu_lines"]

PIL_RUNS = ((LAW_SFC, PAPER_GAINS), (LAW_ISMC, DERIVED_GAINS))
"""(law family, gain source) of the runs the section takes: the paper's two controllers."""

REL_FLOOR = 1e-2
"""Currents below this fraction of i_max are left out of the relative error (their
absolute error is reported with the rest): near F = 0 the force is a difference of
terms some 10^4 times larger, which float resolves to about 1e-7 of those terms."""


# EMSEAT_ERROR_MASK of the controller's status (emseat_controller.h.in).
_ERROR_MASK = 0x1F0


def pil_runs() -> tuple:
    """The registry runs of :data:`PIL_RUNS` (current drive)."""
    return tuple(next(r for r in RUNS.values() if r.law == law and r.gains == gains
                      and r.drive == DRIVE_CURRENT) for law, gains in PIL_RUNS)


def coil_pil_runs() -> tuple:
    """The registry runs on the coils' own drives (bias current, voltage), each with the
    key of its C function (``emseat_<key>_control``, a law of
    :data:`~emseat_sym.export.mcu.LAW_CODES`)."""
    runs = tuple((r, f"{r.law}_{r.drive}") for r in RUNS.values()
                 if r.drive in (DRIVE_BIAS, DRIVE_VOLTAGE) and not r.plant)
    unknown = [key for _, key in runs if key not in LAW_CODES]
    if unknown:
        raise CodegenError(f"the PIL program has no code for the coil law {unknown[0]!r}")
    return runs


def _body_acceleration(params: Params, res) -> np.ndarray:
    """The body acceleration a_c the voltage law measures, at each sample of a coil run
    (the coil plant's ``acc_c`` at its states, the study's parameters)."""
    import casadi
    from emseat_sym.backends.coil_loop import coil_plant
    from emseat_sym.backends.composed_loop import plant_function
    plant = coil_plant()
    f = plant_function(plant, "emseat_mcu_acc_c", outputs=("acc_c",))
    X = np.vstack([res[q.name] for q in plant.states])
    p = np.concatenate([param_vector(params), coil_param_vector(params)])
    n = X.shape[1]
    out = f.map(n)(X, casadi.DM.zeros(len(plant.inputs), n),
                   casadi.DM.zeros(len(plant.exogenous), n), p)
    return np.asarray(out[1]).ravel()


def _coil_blocks(params: Params, d, road, dist, case, values) -> list:
    """Per coil run: ``(run, key, period, scale, blocks)``, the blocks of ``states.bin``
    of the study's coil run (the bias drive: on the loop's integral, then its own), the
    call period (dt, or the voltage law's h) and the output scale of relative errors."""
    from emseat_sym.embedded.coil_lift import param_defaults
    from emseat_sym.study.simulate import build_simulator
    runs = coil_pil_runs()
    sim = build_simulator(params, d, runs=[r.name for r, _ in runs], actuator="coil")
    out = []
    for r, key in runs:
        res = sim.simulate(r.name, road.zr, dist, case=case)
        values[r.name] = param_defaults(d, r.gains)
        states = np.column_stack([res[n] for n in MEAS_ORDER])
        if key == VOLTAGE_LAW:
            h = params.sim.dt / params.driver.current_substeps
            acc_c = _body_acceleration(params, res)
            states = np.column_stack([states, *(res[n] for n in COIL_MEAS_ORDER[:2]),
                                      acc_c])
            out.append((r, key, h, values[r.name]["V_bat"],
                        [(key, h, values[r.name], states, False)]))
        else:
            out.append((r, key, params.sim.dt, values[r.name]["i_max"],
                        [(key, params.sim.dt, values[r.name], states, given)
                         for given in (True, False)]))
    return out


def _float_library(folder: Path):
    """The float controller as a shared library of this machine, and its structs."""
    from emseat_sym.embedded.fields import MEAS_FIELDS, PARAM_FIELDS
    so = compile_shared(folder / "controller" / "emseat_controller.c",
                        flags=(*C_FLAGS, "-fPIC", "-shared"), cache_dir=folder / "build")
    lib = ctypes.CDLL(str(so))

    class CParams(ctypes.Structure):
        _fields_ = [(f.name, ctypes.c_float) for f in PARAM_FIELDS]

    class CMeas(ctypes.Structure):
        _fields_ = [(f.name, ctypes.c_float) for f in MEAS_FIELDS]

    flt, ptr = ctypes.c_float, ctypes.POINTER
    lib.emseat_sfc_control.restype = ctypes.c_uint
    lib.emseat_sfc_control.argtypes = [ptr(CParams), ptr(CMeas), ptr(flt), ptr(flt), ptr(flt)]
    lib.emseat_ismc_control.restype = ctypes.c_uint
    lib.emseat_ismc_control.argtypes = [ptr(CParams), ptr(CMeas), flt, ptr(flt), ptr(flt),
                                        ptr(flt), ptr(flt)]
    return lib, CParams, CMeas


def _plant_step(law, params: Params):
    """``(x6, i_upper, i_lower, [z_r; d], p) -> (x6_next, seat acceleration)``: the
    closed loop's RK4 step with the currents held, compiled."""
    import casadi
    from emseat_sym.backends.closed_loop import closed_loop
    from emseat_sym.toolchain.build import build_function
    dt = params.sim.dt
    ode = closed_loop(law, dt).ode
    x = casadi.SX.sym("x", 6)
    iu, il = casadi.SX.sym("iu"), casadi.SX.sym("il")
    w, p = casadi.SX.sym("w", 2), casadi.SX.sym("p", N_PARAM)
    x_next, k1 = rk4_step(lambda xs: ode(xs, iu, il, w[0], w[1], p), x, dt)
    fn = casadi.Function(f"{law.name}_plant_step", [x, iu, il, w, p], [x_next, k1[1]])
    return build_function(fn).array_call()


def _float_loop(lib, CParams, CMeas, run, values, law, params: Params, zr, d) -> np.ndarray:
    """Seat acceleration of the closed loop with the float controller in it."""
    step = _plant_step(law, params)
    p = param_vector(params)
    cp = CParams(**values)
    x = np.asarray(initial_state(), dtype=float)[:6].copy()
    flt = ctypes.c_float
    xi, iu, il = flt(0.0), flt(0.0), flt(0.0)
    dt = flt(params.sim.dt)
    ismc = run.law == LAW_ISMC
    acc = np.empty(len(zr))
    for k in range(len(zr)):
        m = CMeas(x[0], x[1], x[2], x[3])
        if ismc:
            status = lib.emseat_ismc_control(cp, m, dt, ctypes.byref(xi), None,
                                             ctypes.byref(iu), ctypes.byref(il))
        else:
            status = lib.emseat_sfc_control(cp, m, None, ctypes.byref(iu), ctypes.byref(il))
        if status & _ERROR_MASK:
            raise CodegenError(f"{run.name}: the float controller reported error status "
                               f"{status:#x} at sample {k} of the closed loop")
        x_next, a = step(x, iu.value, il.value, np.array([zr[k], d[k]]), p)
        acc[k] = float(np.asarray(a).ravel()[0])
        x = np.asarray(x_next, dtype=float).ravel().copy()
    return acc


def _comfort(acc, dt: float) -> dict:
    return {"acc_rms": rms(acc), "acc_wk_rms": rms(weighted(acc, 1.0 / dt))}


def _current_error(rec_d, rec_f, i_max: float) -> dict:
    """Float against double of both outputs (currents; the voltage law's voltages, in V,
    with its supply as ``i_max``): relative where the double one is at least
    :data:`REL_FLOOR` of it in magnitude."""
    out = {}
    for key in ("i_upper", "i_lower"):
        a = rec_d[key].astype(float)
        b = rec_f[key].astype(float)
        on = np.abs(a) >= REL_FLOOR * i_max
        out[key] = {"max_abs_A": float(np.max(np.abs(b - a))),
                    "max_rel": float(np.max(np.abs(b[on] - a[on]) / np.abs(a[on])))
                    if on.any() else 0.0, "samples_rel": int(on.sum())}
    return {"max_abs_A": max(v["max_abs_A"] for v in out.values()),
            "max_rel": max(v["max_rel"] for v in out.values()),
            "rel_floor_A": REL_FLOOR * i_max, "currents": out}


def _pil(rec_q, rec_f, dt: float) -> dict:
    """QEMU's records against the host's (both blocks of a run: given and own
    integral), bit for bit; the instruction counts of the calls with their own integral."""
    q, f = np.concatenate(rec_q), np.concatenate(rec_f)
    same = np.ones(len(f), dtype=bool)
    for key in ("i_upper", "i_lower", "status"):
        same &= q[key].view(np.uint32) == f[key].view(np.uint32)
    insns = rec_q[-1]["ticks"].astype(float) * INSNS_PER_TICK
    return {"bit_identical": bool(same.all()), "mismatches": int((~same).sum()),
            "insns_mean": float(insns.mean()), "insns_max": float(insns.max()),
            "insns_p99": float(np.percentile(insns, 99)),
            "us_mean_at_cpu_hz": float(insns.mean() / CPU_HZ * 1e6),
            "us_max_at_cpu_hz": float(insns.max() / CPU_HZ * 1e6),
            "period_fraction_max": float(insns.max() / CPU_HZ / dt)}


def _exported_build(folder: Path, params: Params):
    """The build report of an exported folder, checked to hold ``params``' controller."""
    import json
    try:
        manifest = json.loads((folder / "manifest.json").read_text())
    except (OSError, ValueError) as exc:
        raise ParameterError(f"folder = {str(folder)!r} is not written by emseat export "
                             f"mcu: {exc}") from exc
    if manifest.get("parameters") != json.loads(json.dumps(params.to_dict())):
        raise ParameterError(f"folder = {str(folder)!r} holds the controller of other "
                             f"parameters; export it again")
    return manifest.get("build")


def mcu_section(params: Params | None = None, progress: bool = False,
                closed_loop: bool = True, folder=None, coil_drives: bool = True) -> dict:
    """Float against double on the study's states, in the loop and in QEMU.

    ``folder``: a folder ``emseat export mcu`` wrote for the same parameters, used as it
    is (else one is written and built in a temporary folder).

    Returns
    -------
    dict
        ``runs``: per run ``samples``, ``current_error`` (``max_abs_A``, ``max_rel`` over
        currents of at least ``rel_floor_A``), ``comfort`` (``acc_rms`` and
        ``acc_wk_rms``: ``double``, ``single``, ``rel_diff``; absent without
        ``closed_loop``) and ``pil`` (``bit_identical``, ``mismatches``, instructions per
        call ``insns_mean``/``insns_p99``/``insns_max``, the microseconds they take at
        ``cpu_hz`` and the largest fraction of the sample period; None without the
        tools); ``coil_runs`` (with ``coil_drives``): per coil run ``law``, ``drive``,
        ``samples``, ``period_s`` (its call period), ``outputs`` (``currents`` or
        ``voltages``), ``error`` (float against double as ``current_error``, in A or V,
        relative from :data:`REL_FLOOR` of i_max or V_bat) and ``pil`` (as above, the
        period fraction of its own period); ``build``
        (:func:`~emseat_sym.export.mcu.cross_build`, or None);
        ``machine``, ``cpu_hz``, ``sample_period_s``, ``insns_per_tick``.
    """
    from emseat_sym.embedded.coil_lift import param_defaults
    from emseat_sym.embedded.cprinter import controller_source
    from emseat_sym.study.simulate import build_simulator
    params = as_params(params)
    dt = params.sim.dt
    runs = pil_runs()
    say(progress, "  mcu: the double closed loops of the study ...")
    d = derive(params)
    sim = build_simulator(params, d, runs=[r.name for r in runs])
    road = road_from_params(params)
    dist = np.zeros(params.n_steps)
    case = next(iter(CASES))
    results = {r.name: sim.simulate(r.name, road.zr, dist, case=case) for r in runs}
    tools = tool(ARM_CC) is not None and tool(QEMU) is not None
    out: dict = {"machine": MACHINE, "cpu_hz": CPU_HZ, "sample_period_s": dt,
                 "insns_per_tick": INSNS_PER_TICK, "road_seed": params.road.seed,
                 "case": case, "runs": {}, "coil_runs": {}}
    with tempfile.TemporaryDirectory(prefix="emseat-mcu-") as tmp:
        tmp = Path(tmp)
        if folder is None:
            folder = tmp / "mcu"
            say(progress, "  mcu: the float controller and its PIL program ...")
            _, out["build"] = write_mcu(folder, params, derivation=d, build=tools)
        else:
            folder = Path(folder)
            out["build"] = _exported_build(folder, params)
        double = tmp / "double"
        double.mkdir()
        for name, text in controller_source(d).items():
            if "/" not in name:
                (double / name).write_text(text)
        exe_f = host_build(folder, precision="single")
        exe_d = host_build(folder, controller=double, precision="double",
                           out=tmp / "pil_host_double")
        blocks = []
        values = {}
        for r in runs:
            values[r.name] = param_defaults(d, r.gains)
            res = results[r.name]
            states = np.column_stack([res[n] for n in MEAS_ORDER])
            blocks.append((r.law, dt, values[r.name], states, False))
        # The law on the loop's own integral (one evaluation's rounding), then each
        # controller advancing its own integral from 0 (the float sum drifts).
        given = [(*b[:4], True) for b in blocks]
        coil = []
        if coil_drives:
            say(progress, "  mcu: the study's coil runs ...")
            coil = _coil_blocks(params, d, road, dist, case, values)
        every = given + blocks + [b for *_, bs in coil for b in bs]
        rec_d = run_pil(exe_d, every, tmp / "host_double", "double")
        rec_f = run_pil(exe_f, every, tmp / "host_single", "single")
        rec_q = None
        if tools and (folder / "build" / "pil.elf").is_file():
            say(progress, f"  mcu: {folder.name}/build/pil.elf in QEMU ({MACHINE}) ...")
            rec_q = run_pil(folder / "build" / "pil.elf", every, tmp / "qemu", "single")
        at = len(given) + len(blocks)
        for r, key, period, scale, bs in coil:
            part = slice(at, at + len(bs))
            at += len(bs)
            out["coil_runs"][r.name] = {
                "law": key, "drive": r.drive, "samples": len(bs[0][3]),
                "period_s": period,
                "outputs": "voltages" if key == VOLTAGE_LAW else "currents",
                "error": _current_error(rec_d[part][0], rec_f[part][0], scale),
                "pil": None if rec_q is None else _pil(rec_q[part], rec_f[part], period)}
        lib = _float_library(folder) if closed_loop else None
        for k, r in enumerate(runs):
            i_max = values[r.name]["i_max"]
            n = len(runs)
            entry = {"law": r.law, "gains": r.gains, "samples": len(blocks[k][3]),
                     "current_error": _current_error(rec_d[k], rec_f[k], i_max),
                     "current_error_own_integral": _current_error(rec_d[n + k],
                                                                  rec_f[n + k], i_max),
                     "pil": None if rec_q is None else _pil(
                         rec_q[k:2 * n:n], rec_f[k:2 * n:n], dt)}
            if closed_loop:
                say(progress, f"  mcu: {r.name} with the float controller in the loop ...")
                acc_f = _float_loop(*lib, r, values[r.name], d.laws[r.name], params,
                                    road.zr, dist)
                ref, got = _comfort(results[r.name].acc, dt), _comfort(acc_f, dt)
                entry["comfort"] = {key: {"double": ref[key], "single": got[key],
                                          "rel_diff": got[key] / ref[key] - 1.0}
                                    for key in ref}
            out["runs"][r.name] = entry
    return out


def mcu_lines(section: dict) -> list:
    """The ``mcu`` section as text lines.

    Examples
    --------
    >>> row = {"current_error": {"max_abs_A": 7e-6, "max_rel": 2e-5, "rel_floor_A": 0.05},
    ...        "current_error_own_integral": {"max_abs_A": 7e-6, "max_rel": 2e-5},
    ...        "comfort": {"acc_rms": {"rel_diff": -3e-8}, "acc_wk_rms": {"rel_diff": -3e-8}},
    ...        "pil": {"bit_identical": True, "mismatches": 0, "insns_mean": 385.1,
    ...                "insns_max": 400.0, "us_mean_at_cpu_hz": 2.29,
    ...                "period_fraction_max": 0.0024}}
    >>> s = {"machine": "mps2-an386", "cpu_hz": 168e6, "sample_period_s": 1e-3,
    ...      "road_seed": 0, "case": "clean", "runs": {"sfc": row}, "build": None}
    >>> print("\\n".join(mcu_lines(s)[2:4]))
      run       max |di| A  max rel   own xi: |di| A, rel   acc_rms  a_w      QEMU = host  insns/call (max)  us at 168 MHz  of 1 ms
      sfc       7.0e-06     2.0e-05   7.0e-06  2.0e-05      -3.0e-08 -3.0e-08 yes          385 (400)         2.29           0.24 %
    """
    mhz = section["cpu_hz"] / 1e6
    period = section["sample_period_s"] * 1e3
    any_run = next(iter(section["runs"].values()))
    lines = [f"mcu: the controller in float against double on the study's states (road "
             f"seed {section['road_seed']}, {section['case']}); relative currents from "
             f"{any_run['current_error']['rel_floor_A']:g} A; comfort: float loop / "
             f"double loop - 1; QEMU {section['machine']} -icount shift=0",
             "  (max |di|, max rel: the law on the double loop's integral; own xi: each "
             "controller integrating its own)",
             f"  {'run':9s} {'max |di| A':11s} {'max rel':9s} {'own xi: |di| A, rel':21s} "
             f"{'acc_rms':8s} {'a_w':8s} {'QEMU = host':12s} {'insns/call (max)':17s} "
             f"{f'us at {mhz:g} MHz':14s} of {period:g} ms"]
    for name, r in section["runs"].items():
        ce, own = r["current_error"], r["current_error_own_integral"]
        comfort = r.get("comfort") or {}
        cells = [f"{ce['max_abs_A']:<11.1e}", f"{ce['max_rel']:<9.1e}",
                 f"{own['max_abs_A']:<8.1e} {own['max_rel']:<12.1e}"]
        cells += [f"{comfort[k]['rel_diff']:<8.1e}" if k in comfort else f"{'-':8s}"
                  for k in ("acc_rms", "acc_wk_rms")]
        pil = r.get("pil")
        cells += _pil_cells(pil)
        lines.append(f"  {name:9s} " + " ".join(cells))
    lines += _coil_lines(section, mhz)
    b = section.get("build")
    if b:
        c, i = b["controller"], b["image"]
        stack = ", ".join(f"{k} {v} B" for k, v in b["stack"].items()
                          if k.endswith("_control"))
        lines.append(f"  arm-none-eabi-size: controller flash {c['flash']} B, RAM "
                     f"{c['ram']} B static (stack {stack}); PIL image flash {i['flash']} B, "
                     f"RAM {i['ram']} B")
    return lines


def _pil_cells(pil: dict | None) -> list:
    """The processor-in-the-loop cells of one row of :func:`mcu_lines`."""
    if pil is None:
        return ["not run (no arm-none-eabi-gcc or qemu-system-arm)"]
    same = "yes" if pil["bit_identical"] else f"NO ({pil['mismatches']})"
    insns = f"{pil['insns_mean']:.0f} ({pil['insns_max']:.0f})"
    return [f"{same:12s}", f"{insns:17s}", f"{pil['us_mean_at_cpu_hz']:<14.2f}",
            f"{100 * pil['period_fraction_max']:.2f} %"]


def _coil_lines(section: dict, mhz: float) -> list:
    """The coil drives' rows of :func:`mcu_lines` (none without ``coil_runs``)."""
    coil = section.get("coil_runs") or {}
    if not coil:
        return []
    lines = ["  coil drives, on the study's coil states (A for currents, V for voltages; "
             "each call against its own period):",
             f"  {'run':12s} {'outputs':9s} {'period':8s} {'max |d|':9s} {'max rel':9s} "
             f"{'QEMU = host':12s} {'insns/call (max)':17s} {f'us at {mhz:g} MHz':14s} "
             f"of period"]
    for name, r in coil.items():
        e, pil = r["error"], r.get("pil")
        cells = [f"{r['outputs']:9s}", f"{1e3 * r['period_s']:g} ms".ljust(8),
                 f"{e['max_abs_A']:<9.1e}", f"{e['max_rel']:<9.1e}"]
        cells += _pil_cells(pil)
        lines.append(f"  {name:12s} " + " ".join(cells))
    return lines
