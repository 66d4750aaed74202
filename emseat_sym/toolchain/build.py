"""From a ``casadi.Function`` to running machine code in one call, with the VM as fallback.

:func:`build_function` generates the C into the cache, compiles it (or finds the object
a previous build left), and loads it with :func:`load_external`; without a C compiler it
warns once and hands back the function itself, evaluated by CasADi's virtual machine.

Examples
--------
>>> import casadi, tempfile, warnings
>>> x = casadi.SX.sym("x")
>>> with warnings.catch_warnings():
...     warnings.simplefilter("ignore", CompilerWarning)
...     built = build_function(casadi.Function("twice", [x], [2 * x]),
...                            cache_dir=tempfile.mkdtemp())
>>> built.engine in ("c", "casadi_vm"), float(built(3.0))
(True, 6.0)
"""

from __future__ import annotations

import os
import threading
import warnings
from collections.abc import Iterable, Sequence
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import casadi

from emseat_sym.errors import CodegenError, ParameterError
from emseat_sym.limits import raise_pending, result_of, usable_cores
from emseat_sym.toolchain.arraycall import ArrayCall
from emseat_sym.toolchain.cache import prepare_cache_dir, stage_source
from emseat_sym.toolchain.compiler import (DEFAULT_CFLAGS, compile_shared, compiler_identity,
                                           find_compiler)
from emseat_sym.toolchain.generate import GeneratedSource
from emseat_sym.toolchain.objects import CompilerWarning, warn_once
from emseat_sym.toolchain.subproc import relayed, stop_tools

__all__ = ["Engine", "BuiltFunction", "load_external", "build_function", "build_functions"]

Engine = Literal["c", "casadi_vm"]


@dataclass(frozen=True)
class BuiltFunction:
    """A CasADi function ready to evaluate, and how it is evaluated.

    Attributes
    ----------
    function : casadi.Function
        The function to call: a ``casadi.external`` wrapper of compiled C when
        ``engine == "c"``, the original function when ``engine == "casadi_vm"``.
    engine : {"c", "casadi_vm"}
        Which engine evaluates ``function``.
    so_path : pathlib.Path or None
        The shared object loaded, or None on the VM fallback.
    source_sha256 : str
        Hex SHA-256 of the generated C source (computed on both engines, so a results
        file can name the exact code either way).
    """

    function: casadi.Function
    engine: Engine
    so_path: Path | None
    source_sha256: str

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        """Evaluate :attr:`function` (same calling conventions as ``casadi.Function``)."""
        return self.function(*args, **kwargs)

    def array_call(self) -> ArrayCall:
        """An :class:`~emseat_sym.toolchain.arraycall.ArrayCall` of :attr:`function`."""
        return ArrayCall(self.function)


def load_external(name: str, so_path: str | os.PathLike) -> casadi.Function:
    """Load a compiled CasADi function from a shared object.

    Parameters
    ----------
    name : str
        The function's name, i.e. its C entry point in the object.
    so_path : str or os.PathLike
        The shared object (an absolute path is passed on, so CasADi does not search its
        plugin directories for it).

    Returns
    -------
    casadi.Function
        A ``casadi.external`` function with the original inputs, outputs and names.

    Raises
    ------
    CodegenError
        If the file is missing or does not provide ``name``.
    """
    path = Path(so_path).expanduser().resolve()
    if not path.is_file():
        raise CodegenError(f"shared object {path} does not exist")
    try:
        return casadi.external(name, str(path))
    except RuntimeError as exc:
        raise CodegenError(f"cannot load function {name!r} from {path}: "
                           f"{_load_failure(str(exc), path)}") from exc


def _load_failure(text: str, path: Path) -> str:
    """The loader's reason out of CasADi's message, which lists every folder it searched
    (twenty lines for a file that is not a shared object): the reason given for the path
    itself, else the message's first line that names something, cut short."""
    rows = [row.strip() for row in text.splitlines() if row.strip()]
    for row in rows:
        if row.startswith(f"Error code: {path}:"):
            return relayed(row[len("Error code: "):], lines=1, chars=500)
    named = [row for row in rows if "Assertion" not in row] or rows or ["no reason given"]
    return relayed(named[0], lines=1, chars=500)


_fallback_warned = False  # the VM fallback is announced once per process, not per build


def _warn_fallback_once() -> None:
    global _fallback_warned
    if _fallback_warned:
        return
    _fallback_warned = True
    warnings.warn(
        "no C compiler found via $CC or cc; falling back to CasADi's own evaluation "
        "(same results, slower). Install a C compiler or set $CC to compile.",
        CompilerWarning,
        stacklevel=3,
    )


def build_function(
    function: casadi.Function,
    *,
    cache_dir: str | os.PathLike | None = None,
    flags: Sequence[str] | None = None,
) -> BuiltFunction:
    """Generate, compile (or reuse) and load C for one CasADi function.

    Parameters
    ----------
    function : casadi.Function
        The function; its name becomes the C entry point and file stem.
    cache_dir : str or os.PathLike, optional
        Cache for generated sources and shared objects;
        :func:`~emseat_sym.cache.default_cache_dir` if omitted.
    flags : sequence of str, optional
        Compiler flags; :data:`~emseat_sym.toolchain.compiler.DEFAULT_CFLAGS` if omitted.

    Returns
    -------
    BuiltFunction
        ``engine="c"`` with the loaded external function, or ``engine="casadi_vm"`` with
        ``function`` itself when no C compiler exists.

    Raises
    ------
    CompileError
        If a compiler exists but rejects the code: a broken toolchain is reported, never
        hidden behind the slower fallback.
    CodegenError
        If generating, storing or loading fails.

    Warns
    -----
    CompilerWarning
        Once per process, when no compiler is found and the VM is used instead.
    """
    _check_function(function)
    cache = prepare_cache_dir(cache_dir)
    source = stage_source(function, cache)
    compiler = find_compiler()
    if compiler is None:
        _warn_fallback_once()
        return BuiltFunction(function, "casadi_vm", None, source.sha256)
    options = _options(flags, cache, compiler)
    return _load(function, source, compile_shared(source.c_path, **options), options)


def build_functions(
    functions: Iterable[casadi.Function],
    *,
    cache_dir: str | os.PathLike | None = None,
    flags: Sequence[str] | None = None,
    workers: int | None = None,
) -> list[BuiltFunction]:
    """:func:`build_function` for several functions, compiled side by side.

    The C of each function is generated here, in order, and its compile handed to a pool
    of at most ``workers`` threads, each waiting on one compiler process; ``functions``
    may be a generator, so that building the next function overlaps the compiles of the
    ones before it. The objects are those :func:`build_function` would build one after
    another (the same sources, flags and cache names; each moved into place atomically,
    each compile under its own time limit), loaded in the order given.

    Parameters
    ----------
    functions : iterable of casadi.Function
    cache_dir, flags
        As for :func:`build_function`.
    workers : int, optional
        Compiles at once (>= 1); default :func:`usable_cores`.

    Returns
    -------
    list of BuiltFunction
        One per function, in order.

    Raises
    ------
    CompileError, CodegenError
        As :func:`build_function`; the first failure in the given order is raised once
        every compile has stopped. On any exception (an interrupt too) the compiles
        still running are killed and those not started are dropped.
    """
    if workers is None:
        workers = usable_cores()
    elif isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ParameterError(f"workers = {workers!r} is out of range; allowed 1, 2, ...")
    cache = prepare_cache_dir(cache_dir)
    compiler = find_compiler()
    if compiler is None:
        built = []
        for function in functions:
            _check_function(function)
            built.append(BuiltFunction(function, "casadi_vm", None,
                                       stage_source(function, cache).sha256))
        if built:
            _warn_fallback_once()
        return built
    compiler_identity(compiler)  # asked once, here, rather than by the first workers at once
    options = _options(flags, cache, compiler)
    threads: set[int] = set()
    pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="emseat-cc",
                              initializer=lambda: threads.add(threading.get_ident()))
    staged: list[tuple[casadi.Function, GeneratedSource, Future]] = []
    try:
        for function in functions:
            raise_pending()  # an interruption swallowed while the function was built
            _check_function(function)
            source = stage_source(function, cache)
            staged.append((function, source,
                           pool.submit(compile_shared, source.c_path, **options)))
        return [_load(function, source, result_of(future), options)
                for function, source, future in staged]
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        stop_tools(threads)
        raise
    finally:
        pool.shutdown(wait=True)


def _check_function(function) -> None:
    if not isinstance(function, casadi.Function):
        raise CodegenError(f"expected casadi.Function, got {type(function).__name__}")


def _options(flags, cache: Path, compiler: list[str]) -> dict:
    return dict(flags=DEFAULT_CFLAGS if flags is None else tuple(flags), cache_dir=cache,
                compiler=compiler)


def _load(function: casadi.Function, source: GeneratedSource, so_path: Path,
          options: dict) -> BuiltFunction:
    """Load the compiled ``function``; an object that does not load is rebuilt once."""
    try:
        loaded = load_external(function.name(), so_path)
    except CodegenError as exc:
        # An object that matches its digest but does not load (written by a broken
        # toolchain, or its digest lost with it): build it once more, then give up.
        warn_once(str(so_path), f"cached object {so_path} cannot be loaded; rebuilding it "
                                f"({str(exc).splitlines()[0][:120]})")
        so_path = compile_shared(source.c_path, rebuild=True, **options)
        loaded = load_external(function.name(), so_path)
    return BuiltFunction(loaded, "c", so_path, source.sha256)
