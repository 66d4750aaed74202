"""The 3-DOF seat–body–tire quarter car (Eq. 6) as a :class:`~emseat_sym.symbolic.plant.Plant`.

States z_s, ż_s, z_c, ż_c, z_t, ż_t (m, m/s, from the static equilibrium); input F, the
actuator's force, positive downward on the seat with its reaction on the body;
exogenous inputs the road height z_r (m) and the pulse force d on the seat (N, positive
downward). Its parameters are the closed loop's parameter vector
(:data:`~emseat_sym.params.VECTOR_NAMES`), with the units, descriptions, values and
sources of :mod:`emseat_sym.params`, and its symbols are the model's
(:func:`emseat_sym.symbolic.model.plant_rhs`), so the derivation's laws apply to it as
they are. Output ``acc`` is the seat acceleration.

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
from emseat_sym import seat_signals
from emseat_sym.seat_signals import ACCELERATION, EXOGENOUS, STATES
from emseat_sym.symbolic.plant import Plant, Quantity

__all__ = ["seat_plant"]


def seat_plant(params: Params | None = None) -> Plant:
    """The seat, body and tire with the actuator's force F as input, at ``params``."""
    from emseat_sym.symbolic.model import plant_rhs
    from emseat_sym.symbolic.symbols import I_MAX, SYM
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
        "seat", states=[Quantity(s.name, s.unit, s.description) for s in seat_signals.SEAT_STATES],
        inputs=[Quantity("F", "N", "actuator force, positive downward on the seat")],
        exogenous=[Quantity(s.name, s.unit, s.description) for s in EXOGENOUS],
        parameters=parameters, rhs=lambda s: list(rhs),
        outputs=lambda s: {ACCELERATION.name: rhs[STATES.index("dz_s")]}, symbols=symbols)
