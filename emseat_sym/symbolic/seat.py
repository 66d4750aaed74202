"""The 3-DOF seat–body–tire quarter car (Eq. 6) as a :class:`~emseat_sym.symbolic.plant.Plant`.

States z_s, ż_s, z_c, ż_c, z_t, ż_t (m, m/s, from the static equilibrium); input F, the
actuator's force, positive downward on the seat with its reaction on the body;
exogenous inputs the road height z_r (m) and the pulse force d on the seat (N, positive
downward). Its parameters are the closed loop's parameter vector
(:data:`~emseat_sym.params.VECTOR_NAMES`), with the units, descriptions, values and
sources of :mod:`emseat_sym.params`, and its symbols are the model's
(:func:`emseat_sym.symbolic.model.plant_rhs`), so the derivation's laws apply to it as
they are. Output ``acc`` is the seat acceleration.

A closed loop evaluates ẋ in its loop form (:attr:`~emseat_sym.symbolic.plant.Plant.loop_rhs`):
each acceleration as the sum of the forces on its mass times 1/m, each spring and damper
force collected into one product k (z_a − z_b) as the physics writes it, rather than the
solved form's k z_a/m − k z_b/m with its division per term (25 per right-hand side).

Examples
--------
>>> p = seat_plant()
>>> [q.name for q in p.states]
['z_s', 'dz_s', 'z_c', 'dz_c', 'z_t', 'dz_t']
>>> p.values()["k_s"], [q.unit for q in p.parameters][:3]
(35000.0, ['kg', 'kg', 'kg'])
"""

from __future__ import annotations

from emseat_sym.params import VECTOR_NAMES, Params, as_params, field_info
import sympy as sp

from emseat_sym import seat_signals
from emseat_sym.seat_signals import ACCELERATION, EXOGENOUS, STATES
from emseat_sym.symbolic.end_stops import STOP_PARAMETERS, seat_stops
from emseat_sym.symbolic.model import plant_rhs
from emseat_sym.symbolic.plant import Plant, Quantity
from emseat_sym.symbolic.symbols import I_MAX, SYM

MASSES = ("m_s", "m_c", "m_t")
"""The seat's, the body's and the tire's mass: what its accelerations divide by."""

_SPRINGS_DAMPERS = ("k_s", "c_s", "k_c", "c_c", "k_t")

LAW_ALIASES = {n: SYM[seat_signals.signal(n).law_symbol] for n in seat_signals.MEASURED}
"""The symbols the derivation's laws read the measured states by (the seat as the
paper's x1, x2, Eq. 12): a sampled law's :attr:`~emseat_sym.symbolic.plant.Law.aliases`."""

__all__ = ["MASSES", "LAW_ALIASES", "STOP_LOSS", "STOP_FORCE", "STOP_STORED", "seat_plant",
           "driven_seat"]

STOP_LOSS, STOP_FORCE, STOP_STORED = (q.name for q in seat_signals.END_STOPS)
"""The end stops' state (energy dissipated so far, J) and outputs (their force on the
seat, N, positive downward; their elastic energy, J), when a driven seat has them."""


def seat_plant(params: Params | None = None) -> Plant:
    """The seat, body and tire with the actuator's force F as input, at ``params``."""
    params = as_params(params)
    X, (z_r, F, d), rhs = plant_rhs(with_magnet=True, with_disturbance=True)
    values = dict(zip(VECTOR_NAMES, params.vector(VECTOR_NAMES)))
    psyms = {n: (I_MAX if n == "i_max" else SYM[n]) for n in VECTOR_NAMES}
    parameters = []
    for n in VECTOR_NAMES:
        fi = field_info(n)
        parameters.append(Quantity(n, fi.unit, fi.doc, values[n], fi.ref, positive=True))
    symbols = {**{str(s): s for s in X}, "z_r": z_r, "F": F, "d": d, **psyms}
    return Plant(
        "seat",
        states=[Quantity(s.name, s.unit, s.description) for s in seat_signals.SEAT_STATES],
        inputs=[Quantity("F", "N", "actuator force, positive downward on the seat")],
        exogenous=[Quantity(s.name, s.unit, s.description) for s in EXOGENOUS],
        parameters=parameters, rhs=lambda s: list(rhs), reciprocals=MASSES,
        loop_rhs=lambda s, inv: _grouped(rhs, s, inv),
        outputs=lambda s: {ACCELERATION.name: rhs[STATES.index("dz_s")]}, symbols=symbols)


def driven_seat(seat: Plant, name: str, force, inputs, states=(), parameters=(),
                rhs=(), outputs=None, symbols=None, end_stops=None) -> Plant:
    """The seat with its force F replaced by an actuator's ``force``.

    ``force`` is an expression of the seat's symbols and the actuator's; the actuator's
    ``states`` (with their derivatives ``rhs``), ``inputs`` and ``parameters``
    (:class:`~emseat_sym.symbolic.plant.Quantity` entries) follow the seat's, its
    ``outputs`` (name → expression) join ``acc``, and ``symbols`` names the symbols of
    the actuator's names. ẋ and its loop form both take the force.

    ``end_stops`` (the values of :data:`~emseat_sym.symbolic.end_stops.STOP_PARAMETERS`
    by name, or None for none) adds the two end stops between seat and body
    (:func:`~emseat_sym.symbolic.end_stops.seat_stops`): their force joins the
    actuator's in the motion (not in ``force``), their parameters follow the actuator's,
    a state ``E_stop`` (J) integrates the energy they dissipate after the actuator's
    states, and the outputs ``F_stop`` (N, the seat's sign convention) and ``W_stop``
    (J, their elastic energy) report them.
    """
    F = seat.symbol("F")
    own = dict(symbols or {})
    states, parameters, rhs = tuple(states), tuple(parameters), list(rhs)
    outputs = dict(outputs or {})
    total = force
    if end_stops is not None:
        stop_syms = {n: sp.Symbol(n, real=True) for n, _, _ in STOP_PARAMETERS}
        stops = seat_stops(seat.symbol("z_s") - seat.symbol("z_c"),
                           seat.symbol("dz_s") - seat.symbol("dz_c"),
                           *(stop_syms[n] for n, _, _ in STOP_PARAMETERS))
        total = force + stops["force"]
        parameters += tuple(Quantity(n, unit, doc, float(end_stops[n]))
                            for n, unit, doc in STOP_PARAMETERS)
        loss = seat_signals.END_STOPS[0]
        states += (Quantity(loss.name, loss.unit, loss.description),)
        rhs.append(stops["loss"])
        outputs.update({STOP_FORCE: stops["force"], STOP_STORED: stops["stored"]})
        own.update(stop_syms)
    seat_rhs = list(seat.rhs.subs(F, total))
    loop = list(seat.loop_rhs.subs(F, total))
    acc = seat.outputs[ACCELERATION.name].subs(F, total)
    names = {q.name: seat.symbol(q.name) for q in seat.states + seat.exogenous
             + seat.parameters}
    return Plant(name, states=seat.states + states, inputs=inputs,
                 exogenous=seat.exogenous, parameters=seat.parameters + parameters,
                 rhs=lambda _: seat_rhs + rhs,
                 outputs=lambda _: {ACCELERATION.name: acc, **outputs},
                 symbols={**names, **own}, reciprocals=tuple(seat.reciprocals),
                 loop_rhs=lambda _s, _inv: loop + rhs)


def _grouped(rhs: sp.Matrix, s, inv) -> list:
    """ẋ with each acceleration written (sum of forces) · (1/m).

    A row that is not a sum of terms over a single mass stays as it is. Multiplying term
    by term cancels m in each term without expanding anything else.
    """
    masses = [s(n) for n in MASSES]
    rows = list(rhs)
    for k, row in enumerate(rows):
        present = [m for m in masses if row.has(m)]
        if len(present) != 1:
            continue
        m = present[0]
        forces = sp.Add(*[term * m for term in sp.Add.make_args(row)])
        if not forces.has(m):
            forces = sp.collect(forces, [s(n) for n in _SPRINGS_DAMPERS])
            rows[k] = forces * inv(m.name)
    return rows
