"""The closed loop of any :class:`~emseat_sym.symbolic.plant.Plant` and sampled
:class:`~emseat_sym.symbolic.plant.Law`, as CasADi functions.

One step of ``dt`` seconds works as a digital controller on a continuous plant:

1. the law samples the plant at t_k — its states and the outputs it measures, evaluated
   with the controller's copy of the plant parameters — and computes the inputs it
   drives and its own states' next values;
2. the inputs, the exogenous inputs and nothing else are held over the step while RK4
   (:func:`~emseat_sym.backends.integrators.rk4_step`) integrates the plant with the
   plant's own parameters.

Vectors are laid out by name: the state is the plant's states then the law's, ``w`` the
plant's exogenous inputs then the law's references, ``p`` the plant parameters, ``pc``
the plant parameters as the controller knows them then the law's parameters, and the
output ``y`` holds the state at t_k and the driven inputs. The whole run is the step
folded with ``mapaccum``; :meth:`ComposedLoop.simulate` compiles it with the system C
compiler (cached by content, :func:`~emseat_sym.toolchain.build.build_function`).

Examples
--------
>>> import sympy as sp
>>> from emseat_sym.symbolic.plant import Law, Plant, Quantity as Q
>>> plant = Plant("cart", states=(Q("x", "m"), Q("v", "m/s")), inputs=(Q("F", "N"),),
...               parameters=(Q("m", "kg", value=1.0, positive=True),),
...               rhs=lambda s: [s("v"), s("F") / s("m")])
>>> x, v, m = (plant.symbol(n) for n in ("x", "v", "m"))
>>> law = Law("pd", drives={"F": m * (-4 * x - 4 * v)}, measures=("x", "v"))
>>> loop = composed_loop(plant, law, 1e-3)
>>> loop.output_names
('x', 'v', 'F')
>>> out = loop.simulate(np.zeros((0, 2000)), x0=[0.01, 0.0], engine="casadi_vm")
>>> t = 1.999                     # the last sample; a double pole at s = -2:
>>> bool(abs(out["x"][-1] - 0.01 * np.exp(-2 * t) * (1 + 2 * t)) < 2e-6)
True
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import casadi
import numpy as np
import sympy as sp

from emseat_sym.backends.casadi_bridge import to_casadi
from emseat_sym.backends.integrators import rk4_step
from emseat_sym.errors import ParameterError
from emseat_sym.toolchain.arraycall import ArrayCall
from emseat_sym.toolchain.build import build_function
if TYPE_CHECKING:
    from emseat_sym.backends.measure_layer import MeasureLayer
    from emseat_sym.symbolic.plant import Driver, Law, Plant

__all__ = ["ComposedLoop", "composed_loop", "plant_function", "fold_steps"]


def _chained(step: casadi.Function, name: str, chain: list,
             held: tuple = ()) -> casadi.Function:
    """The functions of ``chain`` called one after another, each one's first output the
    next one's first input, their other inputs and outputs side by side (the graph
    CasADi's ``mapaccum`` builds over a chain, node for node); the inputs of ``held``
    (indices) are one input that every call reads as it is."""
    if len(chain) == 1:
        return chain[0]
    n_in, n_out = step.n_in(), step.n_out()
    arg = step.mx_in()
    given = [[arg[0]]] + [[arg[i]] if i in held else [] for i in range(1, n_in)]
    made = [[] for _ in range(n_out)]
    for f in chain:
        for i in range(1, n_in):
            if i in held:
                continue
            arg[i] = casadi.MX.sym(f"{step.name_in(i)}_{i}", f.sparsity_in(i))
            given[i].append(arg[i])
        res = f.call(arg)
        for i in range(n_out):
            made[i].append(res[i])
        # the next call starts from the last column of a nested call's states
        cols_out, cols_in = f.size2_out(0), step.size2_in(0)
        arg[0] = (casadi.horzsplit(res[0], [0, cols_out - cols_in, cols_out])[-1]
                  if cols_out > cols_in else res[0])
    return casadi.Function(name, [casadi.horzcat(*g) for g in given],
                           [casadi.horzcat(*m) for m in made], step.name_in(),
                           step.name_out(), {})


def fold_steps(step: casadi.Function, name: str, n_steps: int, base: int,
               held=()) -> casadi.Function:
    """``step.mapaccum(name, n_steps, [0], [0], {"base": base})``, the same function and
    the same C, built without CasADi's one level too many.

    CasADi writes ``n_steps`` in digits of ``base``: a digit d at place k calls d times the
    block of base^k steps, each block ``base`` calls of the one below. After the leading
    digit its loop still builds the next block, base^(k+1) steps that nothing calls (for
    30 000 steps in base 10, a block of 100 000): most of the time of a study's loop. Here
    the blocks stop at the leading digit and the chain is joined the way CasADi joins it.

    The inputs ``held`` (indices) are not mapped: the whole run takes each once, and every
    step reads it as it is (a law's gains, :meth:`~emseat_sym.backends.closed_loop.ClosedLoop.run`);
    mapped, hundreds of them would be copied into every column of the run.
    """
    n, base = int(n_steps), int(base)
    if n < 1 or base < 2:
        raise ParameterError(f"n_steps = {n_steps!r}, base = {base!r} are out of range; "
                             "allowed n_steps >= 1 and base >= 2")
    held = tuple(int(i) for i in held)
    chain, block, left = [], step, n
    while True:
        digit = left % base
        chain += [block] * digit
        left //= base
        if left == 0:
            break
        # base calls of the block below, one after another (CasADi's own chain, base -1)
        block = (_chained(step, f"{block.name()}_acc{base}", [block] * base, held) if held
                 else block.mapaccum(f"{block.name()}_acc{base}", base, 1, {"base": -1}))
    return _chained(step, name, chain, held)


@dataclass(frozen=True)
class ComposedLoop:
    """CasADi functions of one plant and law, and the names of their vectors' entries.

    Attributes
    ----------
    plant : Plant
    law : Law
    dt : float
        Step and sample period, s.
    state_names, input_names, param_names, control_names, output_names : tuple of str
        Entries of x, w, p, pc and y.
    step : casadi.Function
        ``(x, w, p, pc) -> (x_next, y)``.
    rhs : casadi.Function
        ``(x_plant, u, w, p) -> ẋ_plant``: the plant's loop form, u its inputs in order.
    controller : casadi.Function
        ``(x, w, pc) -> (u_driven..., law_next...)``: the sampled law at t_k.
    driver : casadi.Function or None
        With a driver, ``(x, w, pc, c) -> (driven inputs..., sat)``: one of its updates
        at the loop state ``x`` with the law's commands ``c`` (``sat`` 1 with an input at
        a limit), the expressions every update of :attr:`step` is made of.
    measures : MeasureLayer or None
        The run statistics carried in the state after the loop's own entries
        (:mod:`emseat_sym.backends.measure_layer`); ``state_names`` ends with its
        states, ``y`` holds the loop's states only.
    """

    plant: "Plant"
    law: "Law"
    dt: float
    state_names: tuple
    input_names: tuple
    param_names: tuple
    control_names: tuple
    output_names: tuple
    step: casadi.Function
    rhs: casadi.Function
    controller: casadi.Function
    driver: casadi.Function | None = None
    measures: "MeasureLayer | None" = None

    def run(self, n_steps: int, base: int = 100) -> casadi.Function:
        """``(x0, W[n_w × N], p, pc) -> (X_next, Y)`` over ``n_steps`` samples."""
        return fold_steps(self.step, f"{self.step.name()}_run", n_steps, base)

    def p(self, overrides=None) -> np.ndarray:
        """The plant's parameter vector (its values, ``overrides`` by name)."""
        v = self.plant.values(overrides)
        return np.array([v[n] for n in self.param_names])

    def pc(self, overrides=None) -> np.ndarray:
        """The controller's vector: the plant's values as it knows them, then the law's
        parameters; ``overrides`` by name."""
        plant_part = {n: v for n, v in (overrides or {}).items() if n in self.param_names}
        own = {str(k): float(v) for k, v in self.law.parameters.items()}
        for n, v in (overrides or {}).items():
            if n not in self.param_names:
                if n not in own:
                    raise ParameterError(f"{n!r} is not a parameter of plant "
                                         f"{self.plant.name!r} or law {self.law.name!r}")
                own[n] = float(v)
        return np.concatenate([self.p(plant_part), [own[str(k)] for k in self.law.parameters]])

    def simulate(self, W, x0=None, p=None, pc=None, engine: str = "c",
                 cache_dir=None) -> dict:
        """Run over the columns of ``W`` (rows :attr:`input_names`); name → trace.

        ``engine`` ``c`` compiles the run with the system compiler (CasADi's VM where
        none is found), ``casadi_vm`` evaluates it in CasADi.
        """
        W = np.atleast_2d(np.asarray(W, dtype=float))
        if W.shape[0] != len(self.input_names):
            raise ParameterError(f"W has {W.shape[0]} rows; the loop takes "
                                 f"{len(self.input_names)} ({', '.join(self.input_names)})")
        n = W.shape[1]
        x0 = np.zeros(len(self.state_names)) if x0 is None else np.asarray(x0, float)
        p = self.p() if p is None else np.asarray(p, float)
        pc = self.pc() if pc is None else np.asarray(pc, float)
        fn = self.run(n)
        if engine == "c":
            call = build_function(fn, cache_dir=cache_dir).array_call()
        elif engine == "casadi_vm":
            call = ArrayCall(fn)
        else:
            raise ParameterError(f"engine = {engine!r} is not allowed; choose one of "
                                 "c, casadi_vm")
        _, Y = call(x0, W if W.size else np.zeros((0, n)), p, pc)
        Y = np.asarray(Y)
        return {name: Y[k] for k, name in enumerate(self.output_names)}


def composed_loop(plant: "Plant", law: "Law", dt: float, cse: bool = True,
                  reported=(), outputs=None, name: str | None = None,
                  driver: "Driver | None" = None, reported_after=(),
                  measures: "MeasureLayer | None" = None,
                  internal=()) -> ComposedLoop:
    """Build the closed loop of ``law`` on ``plant`` with sample period and RK4 step
    ``dt`` (s).

    ``reported`` names plant outputs (:attr:`Plant.outputs`) to add to ``y``, evaluated
    at t_k with the inputs the law has just set (an acceleration at the sample); an
    output that is a row of ẋ is read from the loop form's ẋ, the first RK4 stage.
    ``outputs`` orders the entries of ``y`` after the state (the driven inputs and
    ``reported``; default the driven inputs, then ``reported``). ``name`` names the
    functions (default ``{plant}_{law}``). The plant's ẋ is evaluated in its loop form
    (:attr:`Plant.loop_rhs`), each reciprocal of :attr:`Plant.reciprocals` computed once
    per step.

    With a ``driver`` (:class:`~emseat_sym.symbolic.plant.Driver`) the law sets its
    commands once per sample, and the driver sets the plant's inputs at each of its
    ``substeps`` updates, RK4 integrating the plant over each with them held. ``y`` may
    then also name the driven inputs averaged over the sample, the commands,
    ``sat_frac`` (the share of the updates with an input at a limit) and the outputs of
    ``reported_after``, evaluated once the first update has been integrated (an
    acceleration the update's inputs have already moved).

    ``measures`` (a :class:`~emseat_sym.backends.measure_layer.MeasureLayer`) adds its
    accumulators to the state after the plant's and the law's; it reads at t_k the
    loop's states, the entries of ``y`` and the plant parameters by name.
    ``internal`` names law states (symbols of :attr:`Law.states`) that the state carries
    but ``y`` leaves out (an estimator's, which would otherwise move the rows after
    them); ``y`` then holds the other states, in order, then the entries above.

    Raises
    ------
    ParameterError
        If the law drives something that is not a plant input or reads something it
        does not measure (:meth:`~emseat_sym.symbolic.plant.Law.check`), or a measured
        output depends on the inputs (no algebraic loop at the sampling instant).
    """
    law.check(plant, driver)
    if driver is not None:
        driver.check(plant)
    dt = float(dt)
    if not dt > 0:
        raise ParameterError(f"dt = {dt!r} s is out of range; allowed (0, inf) s")
    sym = plant.symbol
    sn = tuple(q.name for q in plant.states)
    law_states = tuple(law.states)
    state_names = sn + tuple(str(s) for s in law_states)
    input_names = tuple(q.name for q in plant.exogenous) + tuple(str(r) for r in
                                                                 law.references)
    param_names = tuple(q.name for q in plant.parameters)
    control_names = param_names + tuple(str(k) for k in law.parameters)
    drives = tuple(law.drives)
    available = drives + tuple(reported) + tuple(reported_after)
    if driver is not None:
        available += tuple(driver.drives) + ("sat_frac",)
    order = drives + tuple(reported) if outputs is None else tuple(outputs)
    if sorted(set(order)) != sorted(order) or not set(order) <= set(available):
        raise ParameterError(f"outputs = {order!r} must name each of its entries once, "
                             f"from {', '.join(available)}")
    name = f"{plant.name}_{law.name}" if name is None else str(name)
    input_syms = [sym(q.name) for q in plant.inputs]
    for measured_name in law.measures:
        e = plant.signal(measured_name)
        if any(e.has(u) for u in input_syms):
            raise ParameterError(f"law {law.name!r} measures {measured_name!r}, which "
                                 "depends on "
                                 "the plant's inputs; measure states or outputs of them")
    opts = {"cse": bool(cse)}

    n_layer = 0 if measures is None else len(measures.state_names)
    x = casadi.SX.sym("x", len(state_names) + n_layer)
    w = casadi.SX.sym("w", len(input_names))
    p = casadi.SX.sym("p", len(param_names))
    pc = casadi.SX.sym("pc", len(control_names))
    xs, ws, ps, pcs = (casadi.vertsplit(v) if v.numel() else [] for v in (x, w, p, pc))
    n_exo = len(plant.exogenous)

    # The controller at t_k, with the controller's parameters.
    cmap = {sym(n): xs[k] for k, n in enumerate(sn)}
    cmap.update({s: xs[len(sn) + k] for k, s in enumerate(law_states)})
    cmap.update({s: xs[sn.index(n)] for n, s in law.aliases.items() if n in sn})
    cmap.update({r: ws[n_exo + k] for k, r in enumerate(law.references)})
    cmap.update({sym(n): pcs[k] for k, n in enumerate(param_names)})
    cmap.update({s: pcs[len(param_names) + k] for k, s in enumerate(law.parameters)})
    measured = {sym(n): plant.signal(n) for n in law.measures if n not in sn}
    cmap.update({s: to_casadi(e, cmap) for s, e in measured.items()})
    u_vals = [to_casadi(sp.sympify(law.drives[n]), cmap) for n in drives]
    u_vals = [casadi.fmin(casadi.fmax(u_, law.limits[n][0]), law.limits[n][1])
              if n in law.limits else u_ for n, u_ in zip(drives, u_vals)]
    held = {n: v for n, v in zip(drives, u_vals)}
    law_next = [to_casadi(sp.sympify(e), cmap) for e in law.states.values()]

    # The plant over the step, with its own parameters and the inputs held.
    xp = casadi.SX.sym("xp", len(sn))
    u = casadi.SX.sym("u", len(plant.inputs))
    pmap = _plant_map(plant, xp, u, w, p)
    f = casadi.Function(f"{name}_rhs", [xp, u, w, p], [to_casadi(plant.loop_rhs, pmap)],
                        ["x", "u", "w", "p"], ["xdot"], opts)
    controller = casadi.Function(f"{name}_controller", [x, w, pc], [*u_vals, *law_next],
                                 ["x", "w", "pc"], [*drives, *(str(s) for s in law_states)],
                                 opts)
    u_held = casadi.vertcat(*[held.get(q.name, 0.0) for q in plant.inputs])
    values = dict(zip(drives, u_vals))
    if driver is None:
        xp_next, _ = rk4_step(lambda v: f(v, u_held, w, p), x[:len(sn)], dt)
        after = None
    else:
        xp_next, after, u_held, inner = _driven(plant, driver, f, x, w, p, cmap, held, dt)
        values.update(inner)
    x_next = casadi.vertcat(xp_next, *law_next)

    def outputs_at(names, state, inputs):
        """Plant outputs ``names`` at ``state`` with ``inputs``; one that is a row of ẋ
        read from the loop form's ẋ there."""
        where = dict(pmap)
        where.update({sym(n): v for n, v in zip(sn, casadi.vertsplit(state))})
        where.update({sym(q.name): v for q, v in zip(plant.inputs, casadi.vertsplit(inputs))})
        xdot = f(state, inputs, w, p)
        out = {}
        for n in names:
            row = next((k for k, e in enumerate(plant.rhs) if e == plant.outputs[n]), None)
            out[n] = xdot[row] if row is not None else to_casadi(plant.outputs[n], where)
        return out

    values.update(outputs_at(reported, x[:len(sn)], u_held))
    if reported_after:
        if after is None:
            raise ParameterError("reported_after needs a driver: without one the step "
                                 "has no first update")
        values.update(outputs_at(reported_after, after,
                                 casadi.SX.zeros(len(plant.inputs))))
    hidden = {str(s_) for s_ in internal}
    if not hidden <= {str(s_) for s_ in law_states}:
        raise ParameterError(f"internal = {sorted(hidden)} must name states of law "
                             f"{law.name!r}")
    shown = tuple(n for n in state_names if n not in hidden)
    rows = [xs[state_names.index(n)] for n in shown] if hidden else [x[:len(state_names)]]
    y = casadi.vertcat(*rows, *(values[n] for n in order))
    loop_states = state_names
    if measures is not None:
        def read(n):
            if n in loop_states:
                return xs[loop_states.index(n)]
            return values[n] if n in values else ps[param_names.index(n)]
        x_next = casadi.vertcat(x_next, *measures.update(xs[len(loop_states):], read))
        state_names = state_names + tuple(measures.state_names)
    step = casadi.Function(f"{name}_step", [x, w, p, pc], [x_next, y],
                           ["x", "w", "p", "pc"], ["x_next", "y"], opts)
    return ComposedLoop(plant=plant, law=law, dt=dt, state_names=state_names,
                        input_names=input_names, param_names=param_names,
                        control_names=control_names,
                        output_names=shown + order, step=step, rhs=f,
                        controller=controller, measures=measures,
                        driver=None if driver is None else _driver_function(
                            plant, driver, x, w, pc, cmap, dt, name, opts))


def _plant_map(plant, xp, u, w, p) -> dict:
    """The plant's symbols → the entries of its vectors (states, inputs, exogenous
    inputs, parameters), and each reciprocal of :attr:`Plant.reciprocals` as one node."""
    sym = plant.symbol
    split = (lambda v: casadi.vertsplit(v) if v.numel() else [])
    pmap = {sym(q.name): v for q, v in zip(plant.parameters, split(p))}
    pmap.update({sym(q.name): v for q, v in zip(plant.exogenous, split(w))})
    pmap.update({sym(q.name): v for q, v in zip(plant.inputs, split(u))})
    pmap.update({sym(q.name): v for q, v in zip(plant.states, split(xp))})
    pmap.update({s: _reciprocal(pmap[sym(n)]) for n, s in plant.reciprocals.items()})
    return pmap


def plant_function(plant: "Plant", name: str, outputs=(), cse: bool = True
                   ) -> casadi.Function:
    """``(x, u, w, p) -> (xdot, *outputs)`` of ``plant`` alone: ẋ in its loop form and
    the named :attr:`Plant.outputs`, with x, u, w, p its states, inputs, exogenous inputs
    and parameters in declaration order (no law: for a model exported on its own)."""
    v = [casadi.SX.sym(k, len(q)) for k, q in
         (("x", plant.states), ("u", plant.inputs), ("w", plant.exogenous),
          ("p", plant.parameters))]
    pmap = _plant_map(plant, *v)
    return casadi.Function(name, v, [to_casadi(plant.loop_rhs, pmap),
                                     *(to_casadi(plant.outputs[n], pmap) for n in outputs)],
                           ["x", "u", "w", "p"], ["xdot", *outputs], {"cse": bool(cse)})


def _driven(plant, driver, f, x, w, p, cmap, held, dt):
    """The plant over one sample under ``driver``: its state at the end and after the
    first update, the inputs of the first update, and the averaged inputs and the
    saturated share by output name."""
    sn = tuple(q.name for q in plant.states)
    m_sub = int(driver.substeps)
    h = dt / m_sub
    base = _driver_base(driver, cmap, [held[str(c)] for c in driver.commands], h)
    xs = x[:len(sn)]
    sums = {n: 0.0 for n in driver.drives}
    sat_sum = 0.0
    after = first = None
    for k in range(m_sub):
        now, sat = _update(plant, driver, base, xs)
        u_now = casadi.vertcat(*[now.get(q.name, 0.0) for q in plant.inputs])
        xs, _ = rk4_step(lambda v: f(v, u_now, w, p), xs, h)
        if k == 0:
            after, first = xs, u_now
        sums = {n: sums[n] + now[n] / m_sub for n in sums}
        sat_sum = sat_sum + sat / m_sub
    return xs, after, first, {**sums, "sat_frac": sat_sum}


def _driver_base(driver, cmap, commands, h) -> dict:
    """What stays over a sample for ``driver``: the controller's map, the commands and
    its update period h."""
    base = dict(cmap)
    base.update(dict(zip(driver.commands, commands)))
    if driver.h is not None:
        base[driver.h] = h
    return base


def _driver_function(plant, driver, x, w, pc, cmap, dt, name, opts):
    """``(x, w, pc, c) -> (driven inputs..., sat)``: one update of ``driver`` at the
    loop state ``x`` with the commands ``c``, as :func:`_driven` makes each of its
    updates (the driver's C on its own, between a plant and a sampled law)."""
    c = casadi.SX.sym("c", len(driver.commands))
    base = _driver_base(driver, cmap, casadi.vertsplit(c) if c.numel() else [],
                        dt / int(driver.substeps))
    now, sat = _update(plant, driver, base, x[:len(plant.states)])
    return casadi.Function(f"{name}_driver", [x, w, pc, c],
                           [*(now[n] for n in driver.drives), sat],
                           ["x", "w", "pc", "c"], [*driver.drives, "sat"], opts)


def _update(plant, driver, base, xs):
    """One update of ``driver`` at the plant state ``xs``: the inputs it drives by name,
    each within its limits, and 1 if one of them is at a limit (else 0). ``base`` maps
    the symbols that stay over the sample (the controller's parameters, the law's states,
    the commands, h); the plant's states and what the driver measures come from ``xs``."""
    sym = plant.symbol
    sn = tuple(q.name for q in plant.states)
    dmap = dict(base)
    parts = casadi.vertsplit(xs)
    dmap.update({sym(n): parts[j] for j, n in enumerate(sn)})
    dmap.update({s: parts[sn.index(n)] for n, s in driver.aliases.items() if n in sn})
    dmap.update({driver.aliases.get(n) or sym(n): to_casadi(plant.signal(n), dmap)
                 for n in driver.measures if n not in sn})
    sat = 0.0
    now = {}
    for n, e in driver.drives.items():
        demand = to_casadi(sp.sympify(e), dmap)
        value = demand
        if n in driver.limits:
            lo, hi = (to_casadi(sp.sympify(b), dmap) for b in driver.limits[n])
            value = casadi.fmin(casadi.fmax(demand, lo), hi)
            sat = casadi.fmax(sat, casadi.fabs(value - demand)
                              > 1e-9 * (1 + casadi.fabs(demand)))
        now[n] = value
    return now, sat


def _reciprocal(m):
    """1/m as a node that CasADi keeps, so CSE evaluates it once per step.

    CasADi rewrites ``x * (1/m)`` back into ``x / m``; ``2 / (2 m)`` is the same double
    (doubling is exact and the division correctly rounded), and CasADi leaves the
    product with it alone.
    """
    return 2.0 / (2.0 * m)
