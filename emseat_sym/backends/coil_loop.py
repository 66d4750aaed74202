"""Closed loop on the coil plant: the 3-DOF seat with both flux linkages as states.

The plant (:func:`coil_plant`) is the seat driven by the two magnets as R–L coils, from
the one magnetic circuit of :mod:`emseat_sym.symbolic.coil`: each magnet's flux linkage
ψ_j is a state, its current i_j = ψ_j / L(δ_j) = ψ_j δ_j / (2K), its force ψ_j² / (4K),
and ψ̇_j = u_j − R i_j with the coil voltages u_j the inputs. Three more states integrate
the battery energy ∫ Σ u_j i_j dt, the copper loss ∫ Σ R i_j² dt and the work of the
magnet forces on seat and body ∫ F (ż_c − ż_s) dt (F positive downward on the seat).
Along the continuous solution the field energy W = Σ ψ_j² δ_j / (4K) satisfies
Ẇ = Σ u_j i_j − Σ R i_j² − F (ż_c − ż_s) exactly, so the balance closes up to RK4's
truncation error.

Each drive is a sampled law and a driver (:class:`~emseat_sym.symbolic.plant.Driver`),
composed by :func:`~emseat_sym.backends.composed_loop.composed_loop`: the law sets the
current commands once per sample, the driver sets the voltages M times per sample (its
update period h = dt / M), each saturated by the supply and kept from driving a current
negative (:func:`~emseat_sym.symbolic.coil.driver_voltage`'s bounds).

``current``
    a current law of the derivation (Eq. 27); the driver is an inner current loop,
    dead beat on h (:func:`~emseat_sym.symbolic.coil.current_loop_voltage`);
``bias``
    the differential drive i0 ± i_c for the same required force
    (:func:`~emseat_sym.symbolic.coil_control.bias_current_law`), through the same loop;
``voltage``
    the relative-degree-3 law u_l = α + β v on the lower coil
    (:func:`~emseat_sym.symbolic.coil_control.voltage_law`), evaluated at every update,
    with the upper coil held at the bias flux 2K i0 / z0 by the current loop; the body
    acceleration is its measured signal a_c.

The law and the driver read the plant with the controller's copy of the parameters.

``coil_loop(..., end_stops=True)`` builds the same loop on the seat with an elastomer stop
before each magnet face (:func:`~emseat_sym.symbolic.seat.driven_seat`'s stops): its
state is :data:`~emseat_sym.backends.loop_io.COIL_STOP_STATE_NAMES`, its outputs
:data:`~emseat_sym.backends.loop_io.COIL_STOP_OUTPUT_NAMES`, and ``pk`` carries the stops'
parameters after the coil's (:data:`~emseat_sym.symbolic.end_stops.STOP_PARAMETERS`).
Without them (the default) the loop is the one ``generated/`` holds.

``coil_loop(..., iron=True)`` builds it on the magnets' saturating iron
(:func:`~emseat_sym.symbolic.coil.current_from_flux` with the iron's MMF): ``pk`` then
carries :data:`~emseat_sym.backends.loop_io.IRON_PARAM_NAMES` after the coil's (before
the stops'), and each current loop aims at :func:`~emseat_sym.symbolic.coil.flux_target`'s
Newton step instead of L(δ) i_cmd. The force of a flux is unchanged; an iron path of 0
runs the same loop with the paper's ideal iron. The voltage drive's relative-degree-3
law keeps its model of ideal iron (the controller's model); the plant and the upper
coil's holding loop carry the iron.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import lru_cache

import casadi
import numpy as np
import sympy as sp

from emseat_sym.backends.closed_loop import law_states
from emseat_sym.backends.composed_loop import composed_loop, fold_steps
from emseat_sym.backends.loop_io import (COIL_OUTPUT_NAMES, COIL_PARAM_NAMES,
                                         COIL_STATE_NAMES, COIL_STOP_OUTPUT_NAMES,
                                         COIL_STOP_STATE_NAMES, IRON_PARAM_NAMES,
                                         PARAM_NAMES,
                                         coil_initial_state, coil_param_vector,
                                         param_vector)
from emseat_sym.errors import ParameterError
from emseat_sym.params import MU_0, Params
from emseat_sym.seat_signals import ACCELERATION, CURRENTS, END_STOPS, MEASURED
from emseat_sym.symbolic.coil import (current_from_flux, current_loop_voltage, flux_linkage,
                                      force_from_flux)
from emseat_sym.symbolic.coil_control import (PSI_MIN, bias_current_law, voltage_design,
                                              voltage_law)
from emseat_sym.symbolic.end_stops import STOP_PARAMETERS
from emseat_sym.symbolic.iron import IRON
from emseat_sym.symbolic.laws import ControllerLaw
from emseat_sym.symbolic.minmax import max_of, min_of
from emseat_sym.symbolic.model import gaps
from emseat_sym.symbolic.plant import Driver, Law, Quantity
from emseat_sym.symbolic.seat import LAW_ALIASES, driven_seat, seat_plant
from emseat_sym.symbolic.symbols import COIL, SYM, TS, XI

__all__ = [
    "DRIVES",
    "STATE_NAMES",
    "OUTPUT_NAMES",
    "CoilLoop",
    "coil_plant",
    "coil_loop",
]

DRIVES = ("current", "bias", "voltage")

STATE_NAMES, OUTPUT_NAMES = COIL_STATE_NAMES, COIL_OUTPUT_NAMES
N_STATE = len(STATE_NAMES)

COIL_MAPACCUM_BASE = 50
"""Largest unrolled loop of :meth:`CoilLoop.run` by default (the committed coil-loop C).

The coil step is about 14 times the ideal loop's; CasADi unrolls 50 of them in 0.3 s and
100 in 4 s, and the compiled runs are equally fast and give the same numbers."""

_COMMANDS = tuple(sp.Symbol(f"{c.name}_cmd", nonnegative=True) for c in CURRENTS)
"""The current commands the sampled law sets for the driver (A)."""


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
        ``(x, w = [z_r; d], p, pc, pk) -> (x_next, y)``: x as :data:`STATE_NAMES`, y as
        :data:`OUTPUT_NAMES`, pk the coil's :data:`~emseat_sym.backends.loop_io.COIL_PARAM_NAMES`.
    law : casadi.Function
        ``(x, w, pc, pk) -> (i_upper_cmd, i_lower_cmd, xi)``: the sampled law at t_k, its
        commands and the error integral's next value, as the step evaluates it.
    driver : casadi.Function
        ``(x, w, pc, pk, c) -> (u_upper, u_lower, sat)``: one update of the driver at the
        state x with the commands c = [i_upper_cmd; i_lower_cmd] held (sat 1 with a
        voltage at a limit), as each of the step's M updates evaluates it.
    """

    name: str
    drive: str
    dt: float
    substeps: int
    step: casadi.Function
    law: casadi.Function | None = None
    driver: casadi.Function | None = None

    def run(self, n_steps: int, base: int = COIL_MAPACCUM_BASE) -> casadi.Function:
        """``(x0, W[2×N], p, pc, pk) -> (X_next, Y)`` over ``n_steps`` samples, unrolled in
        blocks of ``base`` steps (every base computes the same numbers)."""
        return fold_steps(self.step, f"{self.name}_coil_run", n_steps, base)

    def simulate(self, params: Params, zr, d, p=None, pc=None, pk=None,
                 x0=None) -> np.ndarray:
        """Run on road ``zr`` (m) and disturbance ``d`` (N) with CasADi's VM; Y (rows as
        :data:`OUTPUT_NAMES`)."""
        zr, d = np.asarray(zr, float), np.asarray(d, float)
        p = param_vector(params) if p is None else np.asarray(p, float)
        pc = p if pc is None else np.asarray(pc, float)
        pk = coil_param_vector(params) if pk is None else np.asarray(pk, float)
        x0 = coil_initial_state(params, self.drive) if x0 is None else np.asarray(x0, float)
        _, Y = self.run(zr.size)(x0, np.vstack([zr, d]), p, pc, pk)
        return np.array(Y)


_COIL_SYMBOLS = {"psi_upper": COIL["psi_u"], "psi_lower": COIL["psi_l"],
                 "u_upper": COIL["u_u"], "u_lower": COIL["u_l"], "R": COIL["R"],
                 "V_bat": COIL["V_bat"], "recovery": COIL["recovery"], "i0": COIL["i0"]}

_IRON_SYMBOLS = {"N_turns": SYM["N"], "l_fe": IRON["l_fe"], "B_knee": IRON["B_k"],
                 "B_ref": IRON["B_ref"], "H_ref": IRON["H_ref"]}
_IRON_UNITS = {"N_turns": ("1", "turns of each coil"),
               "l_fe": ("m", "iron path of each magnet's circuit (0: ideal iron)"),
               "B_knee": ("T", "knee of the iron's B-H curve"),
               "B_ref": ("T", "flux density of the curve's reference point"),
               "H_ref": ("A/m", "field strength of the iron at B_ref")}


def _numeric(expr):
    """``expr`` with μ0 as its number (the iron's flux density B = μ0 N ψ / (4K))."""
    return sp.sympify(expr).xreplace({SYM["mu_0"]: sp.Float(MU_0, 17)})


def _current(psi, delta, iron: bool):
    """The coil's current i(ψ, δ), with the saturating iron's MMF when ``iron``."""
    return _numeric(current_from_flux(psi, delta, iron))


@lru_cache(maxsize=4)
def coil_plant(end_stops: bool = False, iron: bool = False):
    """The seat driven by both magnets as R–L coils (see the module notes).

    States: the seat's, ``psi_upper``, ``psi_lower`` (V s), ``E_bat``, ``E_R``, ``E_mech``
    (J); inputs ``u_upper``, ``u_lower`` (V); parameters the seat's and the coil's
    :data:`~emseat_sym.backends.loop_io.COIL_PARAM_NAMES`; outputs ``acc``, the currents
    and the body acceleration ``acc_c``. Its parameter values are the defaults; a loop
    takes its parameters as run-time vectors. With ``end_stops`` the seat has its two
    end stops (their default values: no stiffness, no damping, the free travels of the
    default gaps). With ``iron`` the magnets' iron saturates: the currents carry its MMF,
    the parameters :data:`~emseat_sym.backends.loop_io.IRON_PARAM_NAMES` follow the
    coil's (their values the defaults, the iron path 0).
    """
    seat = seat_plant()
    s = seat.symbol
    g = gaps(s("z_s"), s("z_c"))
    psi_u, psi_l, u_u, u_l, R = (_COIL_SYMBOLS[n] for n in
                                 ("psi_upper", "psi_lower", "u_upper", "u_lower", "R"))
    i_u, i_l = _current(psi_u, g["upper"], iron), _current(psi_l, g["lower"], iron)
    force = force_from_flux(psi_l) - force_from_flux(psi_u)
    rates = [u_u - R * i_u, u_l - R * i_l,
             u_u * i_u + u_l * i_l, R * (i_u ** 2 + i_l ** 2),
             force * (s("dz_c") - s("dz_s"))]
    defaults = dict(zip(COIL_PARAM_NAMES, coil_param_vector(Params())))
    units = {"R": ("ohm", "resistance of each coil"), "V_bat": ("V", "supply voltage"),
             "recovery": ("1", "1 if the driver applies down to -V_bat, else 0"),
             "i0": ("A", "bias current")}
    parameters = [Quantity(n, *units[n], value=float(defaults[n]), positive=n == "R")
                  for n in COIL_PARAM_NAMES]
    symbols = dict(_COIL_SYMBOLS)
    if iron:
        fe = Params().iron
        values = dict(zip(IRON_PARAM_NAMES, (Params().magnet.N_turns, 0.0, fe.B_knee,
                                             fe.B_ref, fe.H_ref)))
        parameters += [Quantity(n, *_IRON_UNITS[n], value=float(values[n]))
                       for n in IRON_PARAM_NAMES]
        symbols.update(_IRON_SYMBOLS)
    up, lo = (c.name for c in CURRENTS)
    stops = None
    if end_stops:
        mg = Params().magnet
        reach = mg.delta_min + Params().stops.stop_clearance
        stops = dict(zip((n for n, _, _ in STOP_PARAMETERS),
                         (0.0, 0.0, mg.z0 - reach, mg.gap_total - mg.z0 - reach)))
    acc_c = seat.rhs[[q.name for q in seat.states].index("dz_c")].subs(s("F"), force)
    plant = driven_seat(
        seat, "seat_coil", force,
        inputs=[Quantity("u_upper", "V", "upper coil voltage"),
                Quantity("u_lower", "V", "lower coil voltage")],
        states=[Quantity("psi_upper", "V s", "upper coil flux linkage"),
                Quantity("psi_lower", "V s", "lower coil flux linkage"),
                Quantity("E_bat", "J", "battery energy so far"),
                Quantity("E_R", "J", "copper loss so far"),
                Quantity("E_mech", "J", "work of the magnet forces so far")],
        parameters=parameters,
        rhs=rates, outputs={up: i_u, lo: i_l, "acc_c": acc_c},
        symbols=symbols, end_stops=stops)
    if end_stops:
        # the measured body acceleration feels the stops' reaction too
        total = force + plant.outputs[END_STOPS[1].name]
        plant.outputs["acc_c"] = seat.rhs[[q.name for q in seat.states].index(
            "dz_c")].subs(s("F"), total)
    return plant


def _current_driver(plant, substeps: int, voltage_lower=None, iron: bool = False) -> Driver:
    """The inner loop: each coil's current brought to its command in one update (dead
    beat; with saturating ``iron`` one Newton step of the current toward it), its
    voltage within the supply and never driving the current negative; with
    ``voltage_lower`` the lower coil's voltage is that expression instead."""
    s = plant.symbol
    g = gaps(s("z_s"), s("z_c"))
    R, V, rec, h = COIL["R"], COIL["V_bat"], COIL["recovery"], COIL["h"]
    drives, limits = {}, {}
    for n, cmd, delta in (("upper", _COMMANDS[0], g["upper"]),
                          ("lower", _COMMANDS[1], g["lower"])):
        psi = s(f"psi_{n}")
        drives[f"u_{n}"] = _numeric(current_loop_voltage(cmd, psi, delta, R, 1 / h, iron))
        floor = max_of(-rec * V, min_of(R * _current(psi, delta, iron) - psi / h, 0))
        limits[f"u_{n}"] = (floor, V)
    if voltage_lower is not None:
        drives["u_lower"] = voltage_lower
    return Driver(substeps=int(substeps), drives=drives, commands=_COMMANDS,
                  measures=(*MEASURED, "psi_upper", "psi_lower", "acc_c"),
                  aliases={**LAW_ALIASES, "acc_c": COIL["a_c"]}, limits=limits, h=h)


@lru_cache(maxsize=8)
def _dead_beat_driver(substeps: int, iron: bool = False) -> Driver:
    """The inner loop of :func:`_current_driver` on :func:`coil_plant`, built once per
    number of updates and iron (the current and bias drives of every law share it)."""
    return _current_driver(coil_plant(False, iron), substeps, iron=iron)


def _drive(law: ControllerLaw, params: Params, drive: str, plant, substeps: int,
           iron: bool = False):
    """The sampled law and the driver of ``drive``."""
    ts = sp.Float(params.sim.dt, 17)
    xi_next = sp.sympify(law.xi_next).subs(TS, ts)
    if drive == "current":
        cmds = (law.i_upper, law.i_lower)
        driver = _dead_beat_driver(substeps, iron)
    elif drive == "bias":
        b = bias_current_law(law.force)
        cmds = (b["i_upper"], b["i_lower"])
        driver = _dead_beat_driver(substeps, iron)
    else:
        c = params.control
        design = voltage_design(c.zeta, c.wn, params.driver.coil_pole)
        s = plant.symbol
        u = voltage_law(design, c.ratio).subs({COIL["psi"]: sp.Max(s("psi_lower"), PSI_MIN),
                                               COIL["F_opp"]: force_from_flux(s("psi_upper"))})
        cmds, xi_next = (COIL["i0"], sp.Integer(0)), XI
        driver = _current_driver(plant, substeps, voltage_lower=u, iron=iron)
        # the upper coil's command is the bias flux's current at the gap z0
        z0 = plant.symbol("z0")
        held = flux_linkage(COIL["i0"], z0)
        psi = s("psi_upper")
        drives = dict(driver.drives)
        delta_u = gaps(s("z_s"), s("z_c"))["upper"]
        drives["u_upper"] = (COIL["R"] * _current(psi, delta_u, iron)
                             + (held - psi) / COIL["h"])
        driver = replace(driver, drives=drives)
    further = law_states(law, ts) if drive != "voltage" else {}
    sampled = Law(law.name, drives={str(c): sp.sympify(e).subs(TS, ts)
                                    for c, e in zip(_COMMANDS, cmds)},
                  measures=MEASURED, states={XI: xi_next, **further}, aliases=LAW_ALIASES)
    return sampled, driver


def coil_loop(law: ControllerLaw, params: Params, drive: str = "current",
              substeps: int | None = None, end_stops: bool = False,
              iron: bool = False) -> CoilLoop:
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
    end_stops : bool
        Whether the seat has its end stops (see the module notes).
    iron : bool
        Whether the magnets' iron saturates (see the module notes).
    """
    if drive not in DRIVES:
        raise ParameterError(f"drive = {drive!r} is not allowed; choose one of "
                             f"{', '.join(DRIVES)}")
    M = params.driver.current_substeps if substeps is None else int(substeps)
    if M < 1:
        raise ParameterError(f"substeps = {M!r} is out of range; allowed [1, inf)")
    plant = coil_plant(bool(end_stops), bool(iron))
    sampled, driver = _drive(law, params, drive, plant, M, bool(iron))
    further = tuple(sampled.states)[1:]
    states, outputs, n_pk, tag = STATE_NAMES, OUTPUT_NAMES[N_STATE:], len(COIL_PARAM_NAMES), ""
    reported = tuple(c.name for c in CURRENTS)
    if iron:
        n_pk += len(IRON_PARAM_NAMES)
    iron_tag = "_iron" if iron else ""
    if end_stops:
        states, tag = COIL_STOP_STATE_NAMES, "_stops"
        outputs = COIL_STOP_OUTPUT_NAMES[len(states):]
        n_pk += len(STOP_PARAMETERS)
        reported += tuple(q.name for q in END_STOPS[1:])
    loop = composed_loop(plant, sampled, params.sim.dt, reported=reported,
                         reported_after=(ACCELERATION.name,), driver=driver,
                         outputs=outputs, name=f"{law.name}_{drive}_coil{tag}{iron_tag}",
                         internal=further)
    x = casadi.SX.sym("x", len(states) + len(further))
    w = casadi.SX.sym("w", 2)
    p = casadi.SX.sym("p", len(PARAM_NAMES))
    pc = casadi.SX.sym("pc", len(PARAM_NAMES))
    pk = casadi.SX.sym("pk", n_pk)
    if loop.state_names[:len(states)] != states:
        raise ParameterError(f"the coil loop's state {loop.state_names} is not the layout "
                             f"{states}")
    x_next, y = loop.step(x, w, casadi.vertcat(p, pk), casadi.vertcat(pc, pk))
    drive_tag = f"{law.name}_{drive}_coil{tag}{iron_tag}"
    step = casadi.Function(f"{drive_tag}_step", [x, w, p, pc, pk], [x_next, y],
                           ["x", "w", "p", "pc", "pk"], ["x_next", "y"], {"cse": True})
    pck = casadi.vertcat(pc, pk)
    sampled_fn = casadi.Function(f"{drive_tag}_law", [x, w, pc, pk],
                                 loop.controller(x, w, pck), ["x", "w", "pc", "pk"],
                                 loop.controller.name_out(), {"cse": True})
    c = casadi.SX.sym("c", len(driver.commands))
    driver_fn = casadi.Function(f"{drive_tag}_driver", [x, w, pc, pk, c],
                                loop.driver(x, w, pck, c), ["x", "w", "pc", "pk", "c"],
                                loop.driver.name_out(), {"cse": True})
    return CoilLoop(name=law.name, drive=drive, dt=float(params.sim.dt), substeps=M,
                    step=step, law=sampled_fn, driver=driver_fn)
