"""NumPy arrays in and out of a ``casadi.Function`` through its buffer interface.

Calling a ``casadi.Function`` with NumPy arguments converts every input to a ``DM``
(repeating a parameter vector over all columns of a mapped input on the way) and every
output back: for a 30 s closed-loop run that is about 45 ms of conversions around 2.3 ms
of compiled arithmetic. :class:`ArrayCall` binds preallocated arrays once and skips all
of that.
"""

from __future__ import annotations

from typing import Any

import casadi
import numpy as np

from emseat_sym.errors import CodegenError, ParameterError

__all__ = ["ArrayCall"]


class ArrayCall:
    """Evaluate a dense ``casadi.Function`` on NumPy arrays through its buffer interface.

    Inputs and outputs live in preallocated column-major arrays bound once to
    ``casadi.Function.buffer()``; a call copies the arguments in, runs the function
    (compiled C for a ``casadi.external``, CasADi's VM otherwise) and hands the outputs
    back, with no ``DM`` in between.

    Parameters
    ----------
    function : casadi.Function
        Every input and output must be dense.

    Raises
    ------
    CodegenError
        If ``function`` is not a ``casadi.Function`` or has a sparse input or output;
        on a call, if the function reports a failure.
    ParameterError
        On a call with the wrong number of arguments or an argument of a shape that
        fits none of the rules below.

    Notes
    -----
    An argument may have the input's shape, be a 1-D array of as many values (for a
    vector or a single row/column), or be one column to repeat over all columns (as a
    call with DMs repeats it, e.g. a 12-vector of parameters for a mapped 12×N input).
    A repeated column is written out again only when it differs from the one written
    last (a 12-vector over 30 000 columns is 2.9 MB of stores per call otherwise).
    One instance holds one set of buffers: share it between threads only with a lock.

    Examples
    --------
    >>> import casadi, numpy as np
    >>> x = casadi.SX.sym("x", 2)
    >>> call = ArrayCall(casadi.Function("f", [x], [3 * x]).map(4))
    >>> call(np.array([1.0, 2.0]))[0]
    array([[3., 3., 3., 3.],
           [6., 6., 6., 6.]])
    """

    def __init__(self, function: casadi.Function):
        if not isinstance(function, casadi.Function):
            raise CodegenError(f"expected casadi.Function, got {type(function).__name__}")
        for kind, count, sparsity, name in (
            ("input", function.n_in(), function.sparsity_in, function.name_in),
            ("output", function.n_out(), function.sparsity_out, function.name_out),
        ):
            for i in range(count):
                if not sparsity(i).is_dense():
                    raise CodegenError(
                        f"ArrayCall needs dense inputs and outputs; {kind} {name(i)!r} "
                        f"of {function.name()!r} is sparse")
        self.function = function
        self._buffer, self._eval = function.buffer()
        # Flat C-contiguous storage (what the buffer protocol hands CasADi) seen as
        # column-major 2-D arrays (what CasADi's nonzeros are).
        self._in = [self._bind(self._buffer.set_arg, i, function.size_in(i))
                    for i in range(function.n_in())]
        self._out = [self._bind(self._buffer.set_res, i, function.size_out(i))
                     for i in range(function.n_out())]
        # Per input, the column last repeated over it (None: contents written otherwise).
        self._repeated: list[np.ndarray | None] = [None] * len(self._in)

    @staticmethod
    def _bind(setter, i: int, shape: tuple[int, int]) -> np.ndarray:
        flat = np.zeros(max(shape[0] * shape[1], 1))
        setter(i, memoryview(flat))
        return flat[: shape[0] * shape[1]].reshape(shape, order="F")

    @property
    def inputs(self) -> list[np.ndarray]:
        """The bound input arrays (write into them and call :meth:`evaluate`)."""
        self._repeated = [None] * len(self._in)  # the caller may now write anything
        return self._in

    @property
    def outputs(self) -> list[np.ndarray]:
        """The bound output arrays, overwritten by every evaluation."""
        return self._out

    def evaluate(self) -> None:
        """Run the function on the current contents of :attr:`inputs`."""
        self._eval()
        status = self._buffer.ret()
        if status != 0:
            raise CodegenError(f"{self.function.name()!r} returned status {status}")

    def __call__(self, *args: Any, copy: bool = True) -> tuple[np.ndarray, ...]:
        """Evaluate on ``args`` (one array per input).

        Parameters
        ----------
        *args : array_like
            The inputs, see the class notes for accepted shapes.
        copy : bool, default True
            Return fresh arrays; with False the bound :attr:`outputs` themselves, which
            the next call overwrites.

        Returns
        -------
        tuple of numpy.ndarray
            One 2-D array per output, shaped like ``function.size_out(i)``.
        """
        if len(args) != len(self._in):
            raise ParameterError(f"{self.function.name()!r} takes {len(self._in)} inputs, "
                               f"got {len(args)}")
        for i, (dst, value) in enumerate(zip(self._in, args)):
            self._fill(i, dst, value)
        self.evaluate()
        return tuple(o.copy(order="F") if copy else o for o in self._out)

    def _fill(self, i: int, dst: np.ndarray, value: Any) -> None:
        a = np.asarray(value, dtype=float)
        rows, cols = dst.shape
        if a.shape == dst.shape:
            dst[...] = a
            self._repeated[i] = None
        elif a.size == rows * cols and (a.ndim <= 1 or 1 in dst.shape):
            dst[...] = a.reshape(dst.shape, order="F")
            self._repeated[i] = None
        elif a.size == rows and a.ndim <= 2 and (a.ndim < 2 or a.shape[1] == 1):
            column = a.reshape(rows)
            last = self._repeated[i]
            # Compare bits, not values: -0.0 and NaN payloads must be written as given.
            if last is None or last.tobytes() != column.tobytes():
                dst[...] = column[:, None]
                self._repeated[i] = column.copy()
        else:
            raise ParameterError(
                f"input {self.function.name_in(i)!r} of {self.function.name()!r} is "
                f"{rows}x{cols}; got an array of shape {a.shape}")
