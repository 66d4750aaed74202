"""Closed loop on the coil plant: the 3-DOF seat with both flux linkages as states.

The plant is the ideal-current plant of :mod:`emseat_sym.backends.closed_loop` (its ODE
is reused unchanged) with the coil currents no longer inputs: each magnet's flux
linkage ψ_j is a state, i_j = ψ_j / L(δ_j) = ψ_j δ_j / (2K), and ψ̇_j = u_j − R i_j, with
the coil voltages u_j the inputs, saturated by the driver
(:func:`emseat_sym.symbolic.coil.saturate_voltage`). Three drives:

``current``
    a current law of the derivation (Eq. 27) sampled every ``dt``; an inner current loop
    (:func:`emseat_sym.symbolic.coil.current_loop_voltage`, dead beat on its update
    period h = dt / M) turns the held command into voltages M times per sample;
``bias``
    the differential drive i0 ± i_c for the same required force
    (:func:`emseat_sym.symbolic.coil_control.bias_current_law`), through the same inner
    current loop;
``voltage``
    the relative-degree-3 law u_l = α + β v on the lower coil
    (:func:`emseat_sym.symbolic.coil_control.voltage_law`), evaluated every h, with the
    upper coil held at the bias flux 2K i0 / z0 by the inner loop; the body acceleration
    is the measured signal a_c.

Per substep, classic RK4 integrates the plant with the voltages held, together with the
battery energy ∫ Σ u_j i_j dt, the copper loss ∫ Σ R i_j² dt and the work of the magnet
forces on seat and body ∫ F (ż_c − ż_s) dt (F positive downward on the seat). Along the
continuous solution the field energy W = Σ ψ_j² δ_j / (4K) satisfies
Ẇ = Σ u_j i_j − Σ R i_j² − F (ż_c − ż_s) exactly, so the balance closes up to RK4's
truncation error.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi
import numpy as np
import sympy as sp

from emseat_sym.backends.casadi_bridge import to_casadi
from emseat_sym.backends.integrators import rk4_step
from emseat_sym.backends.closed_loop import casadi_gaps, closed_loop
from emseat_sym.backends.loop_io import PARAM_NAMES
from emseat_sym.backends.loop_io import STATE_NAMES as LOOP_STATES
from emseat_sym.backends.loop_io import (COIL_OUTPUT_NAMES, COIL_PARAM_NAMES,
                                         COIL_STATE_NAMES, coil_initial_state,
                                         coil_param_vector)
from emseat_sym.errors import ParameterError
from emseat_sym.params import Params
from emseat_sym.symbolic.coil_control import (PSI_MIN, bias_current_law, voltage_design,
                                              voltage_law)
from emseat_sym.symbolic.laws import ControllerLaw
from emseat_sym.seat_signals import MEASURED, STATES, signal
from emseat_sym.symbolic.symbols import COIL, I_MAX, SYM, TS, XI

__all__ = [
    "DRIVES",
    "STATE_NAMES",
    "OUTPUT_NAMES",
    "CoilLoop",
    "coil_loop",
]

DRIVES = ("current", "bias", "voltage")

STATE_NAMES, OUTPUT_NAMES = COIL_STATE_NAMES, COIL_OUTPUT_NAMES
N_STATE = len(STATE_NAMES)

COIL_MAPACCUM_BASE = 100
"""Largest unrolled loop of :meth:`CoilLoop.run` by default (the committed coil-loop C)."""


def _psyms():
    return [I_MAX if n == "i_max" else SYM[n] for n in PARAM_NAMES]


@dataclass(frozen=True)
class CoilLoop:
    """CasADi functions of one drive on the coil plant.

    Attributes
    ----------
    name, drive : str
    dt : float
        Controller sample period, s.
    substeps : int
        Inner-loop updates (and RK4 steps) per sample.
    step : casadi.Function
        ``(x12, w = [z_r; d], p, pc, pk) -> (x12_next, y)``, y as :data:`OUTPUT_NAMES`.
    """

    name: str
    drive: str
    dt: float
    substeps: int
    step: casadi.Function

    def run(self, n_steps: int, base: int = COIL_MAPACCUM_BASE) -> casadi.Function:
        """``(x0, W[2×N], p, pc, pk) -> (X_next, Y)`` over ``n_steps`` samples, unrolled in
        blocks of ``base`` steps (every base computes the same numbers)."""
        return self.step.mapaccum(f"{self.name}_coil_run", int(n_steps), [0], [0],
                                  {"base": int(base)})

    def simulate(self, params: Params, zr, d, p=None, pc=None, pk=None,
                 x0=None) -> np.ndarray:
        """Run on road ``zr`` (m) and disturbance ``d`` (N) with CasADi's VM; Y (rows as
        :data:`OUTPUT_NAMES`)."""
        from emseat_sym.backends.loop_io import param_vector
        zr, d = np.asarray(zr, float), np.asarray(d, float)
        p = param_vector(params) if p is None else np.asarray(p, float)
        pc = p if pc is None else np.asarray(pc, float)
        pk = coil_param_vector(params) if pk is None else np.asarray(pk, float)
        x0 = coil_initial_state(params, self.drive) if x0 is None else np.asarray(x0, float)
        _, Y = self.run(zr.size)(x0, np.vstack([zr, d]), p, pc, pk)
        return np.array(Y)


def _bias_commands(law: ControllerLaw, dt: float):
    """(x7, pc, i0) -> (i_upper, i_lower, xi_next) of the differential drive for law.force."""
    x7 = casadi.SX.sym("x", len(LOOP_STATES))
    pc = casadi.SX.sym("pc", len(PARAM_NAMES))
    i0 = casadi.SX.sym("i0")
    xs = casadi.vertsplit(x7)
    row = LOOP_STATES.index
    cmap = {SYM[signal(n).law_symbol]: xs[row(n)] for n in MEASURED}
    cmap.update({XI: xs[row("xi")], COIL["i0"]: i0})
    cmap.update(dict(zip(_psyms(), casadi.vertsplit(pc))))
    b = bias_current_law(law.force)
    outs = [b["i_upper"], b["i_lower"], sp.sympify(law.xi_next).subs(TS, sp.Float(dt, 17))]
    return casadi.Function("bias_commands", [x7, pc, i0], [to_casadi(e, cmap) for e in outs])


def _voltage_function(params: Params):
    """(x1, x2, ψ_l, z_c, ż_c, a_c, F_opp, R, pc) -> u_l of the relative-degree-3 law."""
    c = params.control
    design = voltage_design(c.zeta, c.wn, params.driver.coil_pole)
    u = voltage_law(design, c.ratio)
    names = ("x1", "x2", "psi", "z_c", "dz_c", "a_c", "F_opp", "R")
    args = [casadi.SX.sym(n) for n in names]
    pc = casadi.SX.sym("pc", len(PARAM_NAMES))
    syms = [SYM["x1"], SYM["x2"], COIL["psi"], SYM["z_c"], SYM["dz_c"], COIL["a_c"],
            COIL["F_opp"], COIL["R"]]
    cmap = dict(zip(syms, args))
    cmap.update(dict(zip(_psyms(), casadi.vertsplit(pc))))
    return casadi.Function("voltage_law", [*args, pc], [to_casadi(u, cmap)])


def coil_loop(law: ControllerLaw, params: Params, drive: str = "current",
              substeps: int | None = None) -> CoilLoop:
    """Build the coil-plant closed loop of ``law`` under ``drive``.

    Parameters
    ----------
    law : ControllerLaw
        A current law of the derivation (its force is used by the bias drive; the voltage
        drive uses its own relative-degree-3 law and only the name).
    params : Params
        Sample period, the voltage design's poles and ratio.
    drive : {"current", "bias", "voltage"}
    substeps : int, optional
        Default ``params.driver.current_substeps``.
    """
    if drive not in DRIVES:
        raise ParameterError(f"drive = {drive!r} is not allowed; choose one of "
                             f"{', '.join(DRIVES)}")
    dt = params.sim.dt
    M = params.driver.current_substeps if substeps is None else int(substeps)
    if M < 1:
        raise ParameterError(f"substeps = {M!r} is out of range; allowed [1, inf)")
    h = dt / M
    ideal = closed_loop(law, dt)
    ode = ideal.ode
    P = dict(zip(PARAM_NAMES, range(len(PARAM_NAMES))))

    x = casadi.SX.sym("x", N_STATE)
    w = casadi.SX.sym("w", 2)
    p = casadi.SX.sym("p", len(PARAM_NAMES))
    pc = casadi.SX.sym("pc", len(PARAM_NAMES))
    pk = casadi.SX.sym("pk", len(COIL_PARAM_NAMES))
    R, V, rec, i0 = casadi.vertsplit(pk)
    K, z0, gap = p[P["K"]], p[P["z0"]], p[P["gap_total"]]
    Kc, z0c, gapc = pc[P["K"]], pc[P["z0"]], pc[P["gap_total"]]

    n = len(STATES)
    S = {name: k for k, name in enumerate(STATE_NAMES)}

    def gaps_of(xs, z0_, gap_):
        du = casadi_gaps(xs[S["z_s"]], xs[S["z_c"]], z0_, gap_)[0]
        return du, gap_ - du

    def aug_rhs(xs, uu, ul):
        du, dd = gaps_of(xs, z0, gap)
        psi_u, psi_l = xs[S["psi_upper"]], xs[S["psi_lower"]]
        iu, il = psi_u * du / (2 * K), psi_l * dd / (2 * K)
        xd6 = ode(xs[:n], iu, il, w[0], w[1], p)
        F = (psi_l ** 2 - psi_u ** 2) / (4 * K)
        rates = {"psi_upper": uu - R * iu, "psi_lower": ul - R * il, "xi": 0,
                 "E_bat": uu * iu + ul * il, "E_R": R * (iu ** 2 + il ** 2),
                 "E_mech": F * (xs[S["dz_c"]] - xs[S["dz_s"]])}
        return casadi.vertcat(xd6, *(rates[name] for name in STATE_NAMES[n:]))

    # Outer controller, sampled at t_k with the controller's parameters.
    x7 = casadi.vertcat(*(x[S[name]] for name in LOOP_STATES))
    if drive == "current":
        cu, cl, xi_next = ideal.controller(x7, pc)
    elif drive == "bias":
        cu, cl, xi_next = _bias_commands(law, dt)(x7, pc, i0)
    else:
        vfun = _voltage_function(params)
        cu = i0  # the upper coil's bias flux carries i0 at the gap z0
        cl, xi_next = casadi.SX(0), x[S["xi"]]
    lo_sup = -V * rec  # −V_bat with recovery, 0 without

    def inner(xs, cmd_u, cmd_l):
        du, dd = gaps_of(xs, z0c, gapc)
        psi_u, psi_l = xs[S["psi_upper"]], xs[S["psi_lower"]]
        iu, il = psi_u * du / (2 * Kc), psi_l * dd / (2 * Kc)
        if drive == "voltage":
            psi_b = 2 * Kc * i0 / z0c
            uu = R * iu + (psi_b - psi_u) / h
            a_c = ode(xs[:n], iu, il, w[0], w[1], pc)[S["dz_c"]]
            ul = vfun(xs[S["z_s"]], xs[S["dz_s"]], casadi.fmax(psi_l, PSI_MIN), xs[S["z_c"]],
                      xs[S["dz_c"]], a_c, psi_u ** 2 / (4 * Kc), R, pc)
        else:
            uu = R * iu + (2 * Kc * cmd_u / du - psi_u) / h
            ul = R * il + (2 * Kc * cmd_l / dd - psi_l) / h
        out = []
        sat = 0
        for u_d, i_j, psi_j in ((uu, iu, psi_u), (ul, il, psi_l)):
            # Unipolar: no voltage may drive the flux below zero within the update.
            lo = casadi.fmax(lo_sup, casadi.fmin(R * i_j - psi_j / h, 0))
            u_s = casadi.fmin(casadi.fmax(u_d, lo), V)
            sat = casadi.fmax(sat, casadi.fabs(u_s - u_d) > 1e-9 * (1 + casadi.fabs(u_d)))
            out.append(u_s)
        return out[0], out[1], sat

    xs = x
    u_sum = [0, 0]
    sat_sum = 0
    acc0 = None
    for m in range(M):
        uu, ul, sat = inner(xs, cu, cl)
        xs, _ = rk4_step(lambda x_: aug_rhs(x_, uu, ul), xs, h)
        if m == 0:
            # Seat acceleration once the first update has moved the currents, at t_k + h:
            # the coil's counterpart of the ideal source's acceleration just after t_k.
            acc0 = aug_rhs(xs, 0, 0)[S["dz_s"]]
        u_sum = [u_sum[0] + uu / M, u_sum[1] + ul / M]
        sat_sum = sat_sum + sat / M
    x_next = casadi.vertcat(xs[:S["xi"]], xi_next, xs[S["xi"] + 1:])
    du0, dd0 = gaps_of(x, z0, gap)
    y = casadi.vertcat(x, acc0, x[S["psi_upper"]] * du0 / (2 * K),
                       x[S["psi_lower"]] * dd0 / (2 * K), u_sum[0],
                       u_sum[1], cu, cl, sat_sum)
    step = casadi.Function(f"{law.name}_{drive}_coil_step", [x, w, p, pc, pk], [x_next, y],
                           ["x", "w", "p", "pc", "pk"], ["x_next", "y"], {"cse": True})
    return CoilLoop(name=law.name, drive=drive, dt=float(dt), substeps=M, step=step)
