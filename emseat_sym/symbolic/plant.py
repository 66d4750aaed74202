"""The plant and law interfaces: any system as named signals and symbolic equations.

A :class:`Plant` declares its states, inputs, exogenous inputs (road, disturbances) and
parameters as :class:`Quantity` entries — a name, an SI unit, a description and, for a
parameter, its value and where it comes from — and gives its right-hand side ẋ and its
named outputs as SymPy expressions of those names' symbols (:meth:`Plant.symbol`). A
:class:`Law` declares what it measures (plant signals by name), which plant inputs it
drives (an expression each), its own sampled states with their update over one sample,
its references and its tunable parameters.

Everything downstream addresses signals by name: the control-affine form for feedback
linearization (:meth:`Plant.affine`), the composed closed loop
(:func:`emseat_sym.backends.composed_loop.composed_loop`), its C, its simulation and the
embeddable C of the law (:func:`emseat_sym.embedded.any_law.law_c_source`). A new
system is one file that builds a Plant; ``examples/maglev.py`` is one.

Examples
--------
>>> import sympy as sp
>>> q = Quantity
>>> plant = Plant("spring", states=(q("x", "m"), q("v", "m/s")), inputs=(q("F", "N"),),
...               parameters=(q("m", "kg", value=2.0), q("k", "N/m", value=8.0)),
...               rhs=lambda s: [s("v"), (s("F") - s("k") * s("x")) / s("m")])
>>> plant.affine("x", "F").g.T
Matrix([[0, 1/m]])
>>> plant.values()
{'m': 2.0, 'k': 8.0}
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Mapping, Sequence

import sympy as sp

from emseat_sym.errors import ParameterError
from emseat_sym.symbolic.model import AffineSystem

__all__ = ["Quantity", "Plant", "Law", "Driver"]


@dataclass(frozen=True)
class Quantity:
    """A named signal or parameter.

    Attributes
    ----------
    name : str
        A Python identifier, unique within its plant or law.
    unit : str
        SI unit (``"1"`` for a pure number).
    description : str
    value : float or None
        A parameter's nominal value (None for a signal).
    source : str
        Where a parameter's value comes from (a paper's table, a datasheet).
    positive : bool
        Whether the symbol is known to be positive (masses, stiffnesses), which lets
        SymPy simplify; signals are real.
    """

    name: str
    unit: str
    description: str = ""
    value: float | None = None
    source: str = ""
    positive: bool = False


class Plant:
    """A continuous-time plant ẋ = F(x, u, w; θ) with named outputs y = H(x, u, w; θ).

    Parameters
    ----------
    name : str
    states, inputs : sequence of Quantity
        States x and the inputs u an actuator or a law drives.
    exogenous : sequence of Quantity
        Inputs from outside, one value per step (road height, a disturbance force).
    parameters : sequence of Quantity
        θ, each with its value.
    rhs : callable
        ``rhs(s)`` returns ẋ (one expression per state, in order), with ``s(name)`` the
        symbol of a state, input, exogenous input or parameter.
    outputs : callable, optional
        ``outputs(s)`` returns ``{name: expression}`` of signals beyond the states (an
        acceleration, a tire load).
    symbols : mapping of str to sympy.Symbol, optional
        Symbols to use for some names (a model derived elsewhere); the others are made
        from their Quantity.
    reciprocals : sequence of str, optional
        Parameters ẋ divides by (masses): a closed loop computes each one's reciprocal
        once per step, since divisions are the slowest operations of a step.
    loop_rhs : callable, optional
        ``loop_rhs(s, inv)`` returns ẋ in the form a closed loop evaluates, equal to
        ``rhs`` once ``inv(name)``, the symbol standing for 1/θ of a parameter named in
        ``reciprocals``, is 1/θ (each acceleration as its sum of forces times 1/m, say).
        Default: ``rhs`` as it is.
    """

    def __init__(self, name: str, states: Sequence[Quantity], inputs: Sequence[Quantity],
                 parameters: Sequence[Quantity] = (), rhs: Callable = None,
                 exogenous: Sequence[Quantity] = (), outputs: Callable | None = None,
                 symbols: Mapping[str, sp.Symbol] | None = None,
                 reciprocals: Sequence[str] = (), loop_rhs: Callable | None = None):
        self.name = name
        self.states = tuple(states)
        self.inputs = tuple(inputs)
        self.exogenous = tuple(exogenous)
        self.parameters = tuple(parameters)
        self._symbols = {}
        for q in self.states + self.inputs + self.exogenous + self.parameters:
            if not q.name.isidentifier() or q.name in self._symbols:
                raise ParameterError(f"plant {name!r}: signal or parameter name "
                                     f"{q.name!r} is not a new identifier")
            given = (symbols or {}).get(q.name)
            self._symbols[q.name] = given if given is not None else (
                sp.Symbol(q.name, positive=True) if q.positive else sp.Symbol(q.name,
                                                                              real=True))
        missing = [q.name for q in self.parameters if q.value is None]
        if missing:
            raise ParameterError(f"plant {name!r}: parameter {missing[0]!r} has no value")
        if rhs is None:
            raise ParameterError(f"plant {name!r} has no right-hand side")
        f = list(rhs(self.symbol))
        if len(f) != len(self.states):
            raise ParameterError(f"plant {name!r}: rhs has {len(f)} rows for "
                                 f"{len(self.states)} states")
        self.rhs = sp.Matrix(f)
        self.outputs = dict(outputs(self.symbol)) if outputs else {}
        names = {q.name for q in self.parameters}
        bad = [n for n in reciprocals if n not in names]
        if bad:
            raise ParameterError(f"plant {name!r}: reciprocal of {bad[0]!r}, which is not "
                                 "one of its parameters")
        self.reciprocals = {n: sp.Symbol(f"inv_{n}", positive=True) for n in reciprocals}
        if loop_rhs is None:
            self.loop_rhs = self.rhs
        else:
            self.loop_rhs = sp.Matrix(list(loop_rhs(self.symbol, self.reciprocals.__getitem__)))
            if self.loop_rhs.shape != self.rhs.shape:
                raise ParameterError(f"plant {name!r}: loop_rhs has {len(self.loop_rhs)} "
                                     f"rows for {len(self.states)} states")

    def __repr__(self) -> str:
        return (f"Plant({self.name!r}, states={[q.name for q in self.states]}, "
                f"inputs={[q.name for q in self.inputs]})")

    def symbol(self, name: str) -> sp.Symbol:
        """The SymPy symbol of signal or parameter ``name``."""
        try:
            return self._symbols[name]
        except KeyError:
            raise ParameterError(f"plant {self.name!r} has no signal or parameter {name!r}; "
                                 f"choose one of {', '.join(self._symbols)}") from None

    @property
    def x(self) -> sp.Matrix:
        """The state vector."""
        return sp.Matrix([self.symbol(q.name) for q in self.states])

    def values(self, overrides: Mapping[str, float] | None = None) -> dict:
        """Parameter name → value (SI), ``overrides`` applied (unknown names refused)."""
        out = {q.name: float(q.value) for q in self.parameters}
        for k, v in (overrides or {}).items():
            if k not in out:
                raise ParameterError(f"plant {self.name!r} has no parameter {k!r}; "
                                     f"choose one of {', '.join(out)}")
            out[k] = float(v)
        return out

    def signal(self, name: str) -> sp.Expr:
        """A state or a named output as an expression."""
        if name in self.outputs:
            return self.outputs[name]
        if name in {q.name for q in self.states}:
            return self.symbol(name)
        raise ParameterError(f"plant {self.name!r} has no state or output {name!r}")

    def affine(self, output: str, input: str, at: Mapping | None = None):
        """The SISO control-affine form ẋ = f(x) + g(x) u, y = h(x) for feedback
        linearization (:func:`emseat_sym.symbolic.linearize.feedback_linearize`).

        ``at`` fixes the other inputs and the exogenous ones (default 0).

        Raises
        ------
        ParameterError
            If ẋ is not affine in ``input``.
        """
        u = self.symbol(input)
        fixed = {self.symbol(q.name): (at or {}).get(q.name, 0)
                 for q in self.inputs + self.exogenous if q.name != input}
        rhs = self.rhs.subs(fixed)
        g = rhs.diff(u)
        if any(sp.simplify(e.diff(u)) != 0 for e in g):
            raise ParameterError(f"plant {self.name!r} is not affine in {input!r}")
        f = (rhs - g * u).applyfunc(sp.simplify)
        return AffineSystem(self.x, f, g.applyfunc(sp.simplify), self.signal(output), u,
                            name=f"{self.name}: {output} from {input}")


@dataclass(frozen=True)
class Law:
    """A sampled control law on a :class:`Plant`.

    Attributes
    ----------
    name : str
    drives : mapping of str to sympy.Expr
        Plant input name → its value, an expression of the measured signals' symbols,
        the law's states, references and parameters (:meth:`Plant.symbol` symbols for
        plant names).
    measures : tuple of str
        The plant states and outputs it reads.
    states : mapping of sympy.Symbol to sympy.Expr
        The law's own states and their values after one sample (an error integral).
    references : tuple of sympy.Symbol
        Per-step references (set points).
    aliases : mapping of str to sympy.Symbol
        Measured signal name → the symbol the law's expressions read it by, where that is
        not the plant's own symbol (a law derived elsewhere writes the seat's
        displacement as the paper's x1).
    parameters : mapping of sympy.Symbol to float
        Tunable values (gains) with their design values.
    limits : mapping of str to (float, float)
        The range each driven input is clipped to (a driver's supply), applied after the
        law's value is computed (and, in embeddable C, checked to be finite).
    embeddable : bool
        Whether :func:`emseat_sym.embedded.any_law.law_c_source` can print it.
    """

    name: str
    drives: Mapping
    measures: tuple = ()
    states: Mapping = field(default_factory=dict)
    references: tuple = ()
    parameters: Mapping = field(default_factory=dict)
    limits: Mapping = field(default_factory=dict)
    embeddable: bool = True
    aliases: Mapping = field(default_factory=dict)

    def check(self, plant: Plant, driver: "Driver | None" = None) -> None:
        """Raise ParameterError unless the law fits ``plant``: it drives plant inputs
        only (the ``driver``'s commands where one is between them), and reads nothing but
        what it declares."""
        inputs = ({q.name for q in plant.inputs} if driver is None
                  else {str(c) for c in driver.commands})
        bad = [n for n in self.drives if n not in inputs]
        if bad:
            what = f"an input of plant {plant.name!r}" if driver is None else \
                "a command of its driver"
            raise ParameterError(f"law {self.name!r} drives {bad[0]!r}, which is not "
                                 f"{what}; allowed {', '.join(sorted(inputs))}")
        for n, lim in self.limits.items():
            if n not in self.drives or len(lim) != 2 or not float(lim[0]) < float(lim[1]):
                raise ParameterError(f"law {self.name!r}: limits of {n!r} must be "
                                     "(lower, upper) with lower < upper, for an input it "
                                     "drives")
        bad = [n for n in self.aliases if n not in self.measures]
        if bad:
            raise ParameterError(f"law {self.name!r}: alias of {bad[0]!r}, which it does "
                                 "not measure")
        known = ({plant.symbol(n) for n in self.measures} | set(self.states)
                 | set(self.aliases.values())
                 | set(self.references) | set(self.parameters)
                 | {plant.symbol(q.name) for q in plant.parameters})
        for name, e in self.drives.items():
            free = sp.sympify(e).free_symbols - known
            if free:
                raise ParameterError(f"law {self.name!r}: the value of {name!r} reads "
                                     f"{sorted(map(str, free))}, which it does not measure")


@dataclass(frozen=True)
class Driver:
    """A fast inner loop between a sampled :class:`Law` and the plant: an actuator's
    driver (a current loop and its supply).

    Every ``1/substeps`` of a sample it reads the plant — the signals it measures, with
    the controller's copy of the parameters — and the law's commands held over the
    sample, and sets the plant's inputs it drives, each clipped to its limits; the plant
    is integrated over each substep with them held. With a driver, the law drives the
    driver's ``commands`` instead of plant inputs.

    Attributes
    ----------
    substeps : int
        Updates (and RK4 steps) per sample.
    drives : mapping of str to sympy.Expr
        Plant input name → its value: an expression of the measured signals' symbols,
        the commands, the law's states and parameters and :attr:`h`.
    commands : tuple of sympy.Symbol
        What the law sets for it, once per sample.
    measures : tuple of str
        The plant states and outputs it reads.
    aliases : mapping of str to sympy.Symbol
        Measured signal name → the symbol its expressions read it by, as for a law.
    limits : mapping of str to (sympy.Expr, sympy.Expr)
        The range of each driven input, as expressions of what it reads (a supply, or
        a bound that keeps a current unipolar); an update at a limit counts as saturated.
    h : sympy.Symbol or None
        The symbol standing for the update period dt / substeps in its expressions.
    """

    substeps: int
    drives: Mapping
    commands: tuple = ()
    measures: tuple = ()
    aliases: Mapping = field(default_factory=dict)
    limits: Mapping = field(default_factory=dict)
    h: sp.Symbol | None = None

    def check(self, plant: Plant) -> None:
        """Raise ParameterError unless the driver fits ``plant``."""
        if not isinstance(self.substeps, int) or isinstance(self.substeps, bool) \
                or self.substeps < 1:
            raise ParameterError(f"substeps = {self.substeps!r} is out of range; allowed "
                                 "[1, inf)")
        inputs = {q.name for q in plant.inputs}
        bad = [n for n in (*self.drives, *self.limits) if n not in inputs]
        if bad:
            raise ParameterError(f"driver drives {bad[0]!r}, which is not an input of "
                                 f"plant {plant.name!r}; allowed {', '.join(inputs)}")
