"""Project exceptions: every user-facing failure is one of these."""

from __future__ import annotations

__all__ = [
    "EmseatError",
    "ParameterError",
    "SpecError",
    "BridgeError",
    "CodegenError",
    "CompileError",
    "ContactError",
    "registry_entry",
]


class EmseatError(Exception):
    """Base class of every error the toolkit raises on purpose."""


class ParameterError(EmseatError, ValueError):
    """A parameter value, name or override is invalid.

    The message names the parameter, the value given and what is allowed.
    """


class SpecError(ParameterError):
    """A time-domain specification (overshoot, peak time) is out of range."""


class BridgeError(EmseatError, TypeError):
    """A SymPy expression holds a construct the CasADi bridge does not translate."""


class CodegenError(EmseatError, RuntimeError):
    """Generating, writing or loading C code failed."""


class CompileError(CodegenError):
    """The C compiler rejected generated code; the message carries its stderr."""


class ContactError(EmseatError, RuntimeError):
    """The armature reached a magnet (gap at or below the minimum) during a run.

    Attributes
    ----------
    t : float
        Time of the first step at which the gap was too small, s.
    gap : float
        The gap at that step, m.
    magnet : str
        ``"upper"`` or ``"lower"``.
    run, case : str or None
        The run and case in which it happened, when known (then named in the message).
    """

    def __init__(self, t: float, gap: float, magnet: str, delta_min: float,
                 run: str | None = None, case: str | None = None):
        self.t = float(t)
        self.gap = float(gap)
        self.magnet = magnet
        self.delta_min = float(delta_min)
        self.run = run
        self.case = case
        where = f"run {run}, case {case}: " if run is not None else ""
        super().__init__(
            f"{where}armature reached the {magnet} magnet at t = {self.t:.3f} s: "
            f"gap {self.gap:.6g} m <= delta_min {self.delta_min:.6g} m"
        )


def registry_entry(registry, name, what: str):
    """``registry[name]``, or a ParameterError naming ``what``, the value and the keys
    allowed.

    Examples
    --------
    >>> registry_entry({"a": 1, "b": 2}, "c", "law")
    Traceback (most recent call last):
    ...
    emseat_sym.errors.ParameterError: law = 'c' is not allowed; choose one of a, b
    """
    try:
        return registry[name]
    except (KeyError, TypeError):
        raise ParameterError(f"{what} = {name!r} is not allowed; choose one of "
                             f"{', '.join(registry)}") from None
