"""The plant's outputs for whole traces, from the symbolic model, without python-control.

The study needs the body acceleration and the tire load of every run, which the closed
loop does not return. They come from the same equations of motion as every other model
(:func:`~emseat_sym.symbolic.model.plant_rhs`, the magnet force K i²/δ² of Eq. 5 with the
gaps of Eq. 10–11): :func:`plant_symbolic` forms ẋ and the outputs in the coil currents
once and keeps them on disk by content (:class:`~emseat_sym.cache.ContentCache`, keyed by
the package's source and SymPy's version), and :func:`plant_outputs` evaluates them with
one NumPy function whose arguments include the parameters, so every parameter set of a
study shares it; that function's printed code is kept too, so a process that finds it
evaluates the outputs without SymPy.

Examples
--------
>>> import numpy as np
>>> from emseat_sym.params import Params
>>> out = plant_outputs(Params(), np.zeros((6, 3)), 0.0, 0.0, 0.0, 0.0)
>>> sorted(out), out["acc_c"].shape
(['acc_c', 'acc_s', 'tire_load'], (3,))
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from emseat_sym.backends.printed import printed_function
from emseat_sym.cache import ContentCache
from emseat_sym.errors import ParameterError
from emseat_sym.params import VECTOR_NAMES, Params
from emseat_sym.seat_signals import STATES
from emseat_sym.toolchain.versions import key_versions

__all__ = ["PLANT_STATES", "OUTPUT_NAMES", "plant_symbolic", "parameter_symbols", "plant_outputs",
           "plant_outputs_of_force"]

PLANT_STATES = STATES
"""Plant states: seat, body and tire displacement (m) and velocity (m/s)."""

OUTPUT_NAMES = ("acc_s", "acc_c", "tire_load")
"""What :func:`plant_outputs` returns: seat and body acceleration (m/s²) and the tire's
dynamic load k_t (z_r − z_t) (N, positive = more compression than at rest)."""


@lru_cache(maxsize=1)
def plant_symbolic():
    """ẋ and the outputs of the plant in the coil currents, symbolically.

    Returns
    -------
    X : sympy.Matrix
        :data:`PLANT_STATES`.
    U : tuple of sympy.Symbol
        ``(i_upper, i_lower, z_r, d)``.
    rhs : sympy.Matrix
        ẋ with the signed force of both magnets.
    outputs : sympy.Matrix
        The states, then :data:`OUTPUT_NAMES`.
    force_form : tuple
        ``(rhs, F)``: ẋ in the net magnet force F and that symbol.
    """
    store = ContentCache("plant_model")
    key = store.key("plant_symbolic", key_versions(("sympy",)))
    hit = store.load(key)
    if isinstance(hit, tuple) and len(hit) == 5:
        return hit
    value = _derive_plant()
    store.store(key, value)
    return value


def _derive_plant():
    import sympy as sp

    from emseat_sym.symbolic.model import gaps, plant_rhs, signed_magnet_force
    from emseat_sym.symbolic.symbols import I_LOWER, I_UPPER, SYM
    X, (z_r, F, d), rhs = plant_rhs(with_magnet=True, with_disturbance=True)
    x = dict(zip(PLANT_STATES, X))
    row = PLANT_STATES.index
    g = gaps(x["z_s"], x["z_c"])
    force = signed_magnet_force(I_UPPER, I_LOWER, g["upper"], g["lower"])
    rhs_i = rhs.subs(F, force)
    outs = list(X) + [rhs_i[row("dz_s")], rhs_i[row("dz_c")], SYM["k_t"] * (z_r - x["z_t"])]
    return X, (I_UPPER, I_LOWER, z_r, d), rhs_i, sp.Matrix(outs), (rhs, F)


def parameter_symbols() -> dict:
    """The symbol of every name of :data:`~emseat_sym.params.VECTOR_NAMES`."""
    from emseat_sym.symbolic.symbols import I_MAX, SYM
    return {name: I_MAX if name == "i_max" else SYM[name] for name in VECTOR_NAMES}


def _outputs_expressions():
    """The arguments and expressions of :data:`OUTPUT_NAMES`, and the parameter names
    among the arguments, in order."""
    import sympy as sp
    X, U, _, outs, _ = plant_symbolic()
    exprs = list(outs[len(PLANT_STATES):])
    used = set().union(*(sp.sympify(e).free_symbols for e in exprs))
    symbols = parameter_symbols()
    names = tuple(n for n, s in symbols.items() if s in used)
    return [list(X), list(U), [symbols[n] for n in names]], exprs, names


def _force_expressions():
    """As :func:`_outputs_expressions`, in the net actuator force F instead of the
    currents."""
    import sympy as sp
    X, U, _, _, (rhs, F) = plant_symbolic()
    row = PLANT_STATES.index
    z_r, d = U[2:]
    exprs = [rhs[row("dz_s")], rhs[row("dz_c")], _tire(X, z_r)]
    used = set().union(*(sp.sympify(e).free_symbols for e in exprs))
    symbols = parameter_symbols()
    names = tuple(n for n, s in symbols.items() if s in used)
    return [list(X), [F, z_r, d], [symbols[n] for n in names]], exprs, names


def _tire(X, z_r):
    """The tire's dynamic load k_t (z_r − z_t), N."""
    return parameter_symbols()["k_t"] * (z_r - X[PLANT_STATES.index("z_t")])


def _outputs_function():
    """``f(states, inputs, parameters)`` of :data:`OUTPUT_NAMES`, and the parameter names
    it takes, in order (printed once, :func:`~emseat_sym.backends.printed.printed_function`)."""
    return printed_function("plant_outputs", _outputs_expressions)


def plant_outputs(params: Params, states, i_upper, i_lower, z_r, d) -> dict:
    """The plant's outputs for whole traces (vectorized), e.g. the body acceleration.

    Parameters
    ----------
    params : Params
    states : array_like, shape (6, N)
        :data:`PLANT_STATES` rows.
    i_upper, i_lower, z_r, d : array_like, shape (N,)

    Returns
    -------
    dict of str to numpy.ndarray
        ``acc_s``, ``acc_c`` (m/s²) and ``tire_load`` (N), each of shape (N,).
    """
    if not isinstance(params, Params):
        raise ParameterError(f"params = {type(params).__name__} is not allowed; pass a Params")
    fn, names = _outputs_function()
    st = np.asarray(states, dtype=float)
    if st.ndim != 2 or st.shape[0] != len(PLANT_STATES):
        raise ParameterError(f"states has shape {st.shape}; allowed "
                             f"({len(PLANT_STATES)}, N)")
    n = st.shape[1]
    u = [np.broadcast_to(np.asarray(v, dtype=float), (n,)) for v in (i_upper, i_lower, z_r, d)]
    res = fn(list(st), u, [float(params.value(name)) for name in names])
    return {k: np.broadcast_to(np.asarray(v, dtype=float), (n,)).copy()
            for k, v in zip(OUTPUT_NAMES, res)}


def plant_outputs_of_force(params: Params, states, force, z_r, d) -> dict:
    """:func:`plant_outputs` of an actuator whose force is not K i²/δ² of two magnet
    currents: from its net force ``force`` (N, positive downward on the seat, shape (N,))."""
    if not isinstance(params, Params):
        raise ParameterError(f"params = {type(params).__name__} is not allowed; pass a Params")
    fn, names = printed_function("plant_outputs_of_force", _force_expressions)
    st = np.asarray(states, dtype=float)
    if st.ndim != 2 or st.shape[0] != len(PLANT_STATES):
        raise ParameterError(f"states has shape {st.shape}; allowed "
                             f"({len(PLANT_STATES)}, N)")
    n = st.shape[1]
    u = [np.broadcast_to(np.asarray(v, dtype=float), (n,)) for v in (force, z_r, d)]
    res = fn(list(st), u, [float(params.value(name)) for name in names])
    return {k: np.broadcast_to(np.asarray(v, dtype=float), (n,)).copy()
            for k, v in zip(OUTPUT_NAMES, res)}
