"""Stage 5 — generate: write C with CasADi, compile it with the system compiler, cache, load.

The path from a ``casadi.Function`` to running machine code has four small steps, each a
public function so that callers (the CLI, the benchmark, the committed ``generated/``
sources) can stop at the one they need:

1. :func:`generate_c` — CasADi writes ``{name}.c`` / ``{name}.h`` with the pinned
   :data:`CODEGEN_OPTIONS`; the output is byte-for-byte deterministic and is moved into
   place atomically.
2. :func:`compile_shared` — the system C compiler builds a shared object whose file name
   carries a hash of everything that determines it (source, flags, compiler command and
   version), so a second build of the same thing is a cache hit and costs no compile.
3. :func:`load_external` — ``casadi.external`` opens the shared object.
4. :func:`build_function` — all of the above for one function, falling back (with one
   warning) to CasADi's own virtual machine when no C compiler is installed.

:class:`ArrayCall` evaluates any of these functions on NumPy arrays in place. Calling a
``casadi.Function`` with NumPy arguments converts every input to a ``DM`` (repeating a
parameter vector over all columns of a mapped input on the way) and every output back:
for a 30 s closed-loop run that is about 45 ms of conversions around 2.3 ms of compiled
arithmetic.

Compiled objects live in a cache directory outside the repository (``$EMSEAT_CACHE_DIR``,
else ``~/.cache/emseat_sym``); nothing here changes the working directory or uses a shell.
"""

from __future__ import annotations

import hashlib
import os
import re
import shlex
import shutil
import subprocess
import tempfile
import warnings
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any, Literal

import casadi
import numpy as np

from emseat_sym.errors import CodegenError, CompileError, ParameterError

__all__ = [
    "CODEGEN_OPTIONS",
    "DEFAULT_CFLAGS",
    "LINK_LIBS",
    "CACHE_ENV_VAR",
    "CompilerWarning",
    "GeneratedSource",
    "BuiltFunction",
    "ArrayCall",
    "default_cache_dir",
    "find_compiler",
    "generate_c",
    "compile_shared",
    "load_external",
    "build_function",
]

#: Options handed to ``casadi.CodeGenerator``. Every option that changes what is written
#: is pinned, so the same functions give the same bytes whatever CasADi's defaults become:
#:
#: ``with_header``  True — a ``.h`` declaring the API, needed to embed the code elsewhere.
#: ``with_export``  True — ``CASADI_SYMBOL_EXPORT`` on the API so the symbols stay visible
#:                  in a shared object even under ``-fvisibility=hidden``.
#: ``with_import``  False — no import decorations; we never link against a DLL.
#: ``casadi_real``  "double" — the precision of CasADi's VM, so both engines agree.
#: ``casadi_int``   "long long int" — must equal the ``casadi_int`` of the CasADi that
#:                  loads the object: ``casadi.external`` reads the sparsity arrays with it.
#: ``mex`` / ``cpp`` / ``main`` / ``with_sfunction``  False — plain C99 library code: no
#:                  MATLAB entry point, no C++ linkage games, no ``main`` (a shared object
#:                  or an embedded firmware brings its own).
#: ``with_mem``     False — the simple API ``casadi.external`` expects; the memory-object
#:                  API would also force canonical sparsity.
#: ``force_canonical`` False — compact sparsity encoding (CasADi's default, stated here).
#: ``thread_safe``  False — our functions keep no memory objects, so no mutex code and no
#:                  dependency on pthreads in an embedded build.
#: ``static_aux``   True — helpers such as ``sq``/``sign`` get internal linkage: the shared
#:                  object exports only the function API, and several generated files link
#:                  into one program without clashing.
#: ``inline_aux`` / ``unroll_args`` / ``codegen_scalars`` / ``avoid_stack``  False —
#:                  CasADi's defaults, pinned because each one rewrites the emitted body.
#: ``include_math`` True — ``sqrt``, ``pow``, ``fmin`` … come from ``math.h``.
#: ``verbose`` / ``verbose_runtime``  False — no comments that track CasADi internals, no
#:                  ``printf`` at run time.
#: ``indent``       2 — formatting is part of the bytes we hash.
#: ``infinity`` / ``nan``  C99 ``INFINITY`` / ``NAN`` from ``math.h``.
CODEGEN_OPTIONS: Mapping[str, Any] = MappingProxyType(
    {
        "with_header": True,
        "with_export": True,
        "with_import": False,
        "casadi_real": "double",
        "casadi_int": "long long int",
        "mex": False,
        "cpp": False,
        "main": False,
        "with_sfunction": False,
        "with_mem": False,
        "force_canonical": False,
        "thread_safe": False,
        "static_aux": True,
        "inline_aux": False,
        "unroll_args": False,
        "codegen_scalars": False,
        "avoid_stack": False,
        "include_math": True,
        "verbose": False,
        "verbose_runtime": False,
        "indent": 2,
        "infinity": "INFINITY",
        "nan": "NAN",
    }
)

#: Compiler flags for :func:`compile_shared`.
#:
#: ``-O3``  the generated code is straight-line arithmetic: optimising it costs little
#:          compile time and pays back over tens of thousands of RK4 steps.
#: ``-fPIC -shared``  a position-independent shared object that ``dlopen`` (through
#:          ``casadi.external``) can load.
#: ``-ffp-contract=off``  forbid fusing ``a*b + c`` into one FMA instruction (GCC's
#:          default for GNU C wherever FMA exists, e.g. aarch64 or ``-march=native``), so
#:          compiled results keep matching CasADi's VM to rounding.
#: ``-ffast-math`` is deliberately absent: it would reorder sums and break the NaN/inf
#: semantics that ``if_else`` and the contact checks rely on.
DEFAULT_CFLAGS: tuple[str, ...] = ("-O3", "-fPIC", "-shared", "-ffp-contract=off")

#: Libraries placed after the source file on the command line (linkers resolve left to
#: right, so ``-lm`` must follow the object that needs ``sqrt``/``pow``).
LINK_LIBS: tuple[str, ...] = ("-lm",)

#: Environment variable that overrides the cache directory.
CACHE_ENV_VAR = "EMSEAT_CACHE_DIR"

# Characters of the SHA-256 kept in cache file names: 64 bits make an accidental
# collision between two builds on one machine negligible and keep names readable.
_NAME_HASH_CHARS = 16

_C_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")

# The repository this package was imported from, if it is a checkout (None when
# installed); compiled objects must never land inside it.
_PACKAGE_ROOT = Path(__file__).resolve().parents[2]
_REPO_ROOT: Path | None = _PACKAGE_ROOT if (_PACKAGE_ROOT / ".git").exists() else None

Engine = Literal["c", "casadi_vm"]


class CompilerWarning(UserWarning):
    """No usable C compiler: the toolkit falls back to CasADi's own evaluation."""


@dataclass(frozen=True)
class GeneratedSource:
    """C source written by :func:`generate_c`.

    Attributes
    ----------
    c_path : pathlib.Path
        The ``.c`` file.
    h_path : pathlib.Path
        The matching ``.h`` file.
    sha256 : str
        Hex SHA-256 of the ``.c`` file's bytes.
    """

    c_path: Path
    h_path: Path
    sha256: str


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

    def array_call(self) -> "ArrayCall":
        """An :class:`ArrayCall` of :attr:`function`: NumPy in, NumPy out, no DMs."""
        return ArrayCall(self.function)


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


# --------------------------------------------------------------------------- helpers


def default_cache_dir() -> Path:
    """The directory compiled objects are cached in.

    Returns
    -------
    pathlib.Path
        ``$EMSEAT_CACHE_DIR`` if set and non-empty, else ``~/.cache/emseat_sym``. The
        directory is not created here.
    """
    env = os.environ.get(CACHE_ENV_VAR, "").strip()
    return Path(env).expanduser() if env else Path.home() / ".cache" / "emseat_sym"


def _prepare_cache_dir(cache_dir: str | os.PathLike | None) -> Path:
    path = (Path(cache_dir).expanduser() if cache_dir is not None else default_cache_dir())
    path = path.resolve()
    if _REPO_ROOT is not None and path.is_relative_to(_REPO_ROOT):
        raise CodegenError(
            f"cache directory {path} is inside the repository {_REPO_ROOT}; compiled "
            f"objects are never written there (set {CACHE_ENV_VAR} to a path outside it)"
        )
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise CodegenError(f"cannot create cache directory {path}: {exc}") from exc
    return path


def _sha256_hex(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _as_functions(functions: casadi.Function | Iterable[casadi.Function]) -> list[casadi.Function]:
    funcs = [functions] if isinstance(functions, casadi.Function) else list(functions)
    if not funcs:
        raise CodegenError("generate_c needs at least one casadi.Function")
    names = []
    for f in funcs:
        if not isinstance(f, casadi.Function):
            raise CodegenError(f"expected casadi.Function, got {type(f).__name__}")
        names.append(f.name())
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise CodegenError(f"function names must be unique in one C file, repeated: {duplicates}")
    return funcs


# --------------------------------------------------------------------------- generate


def generate_c(
    functions: casadi.Function | Sequence[casadi.Function],
    name: str,
    out_dir: str | os.PathLike,
) -> GeneratedSource:
    """Write C source and header for one or more CasADi functions.

    CasADi writes into a fresh temporary directory inside ``out_dir``; both files are
    then moved into place with ``os.replace``, so a reader never sees a half-written
    file and concurrent writers of the same name cannot interleave.

    Parameters
    ----------
    functions : casadi.Function or sequence of casadi.Function
        The functions to emit; each keeps its own name as its C entry point.
    name : str
        File stem (``{name}.c``, ``{name}.h``) and prefix of CasADi's internal symbols;
        must be a C identifier.
    out_dir : str or os.PathLike
        Destination directory, created if needed.

    Returns
    -------
    GeneratedSource
        Paths of the two files and the SHA-256 of the C source. The same functions,
        name and CasADi version always give the same bytes.

    Raises
    ------
    CodegenError
        If ``name`` is not a C identifier, the function list is empty or has repeated
        names, or CasADi or the file system fails.

    Examples
    --------
    >>> import casadi, tempfile
    >>> x = casadi.SX.sym("x")
    >>> f = casadi.Function("square", [x], [x**2])
    >>> src = generate_c(f, "demo", tempfile.mkdtemp())
    >>> src.c_path.name, src.h_path.name, len(src.sha256)
    ('demo.c', 'demo.h', 64)
    """
    if not isinstance(name, str) or not _C_IDENTIFIER.match(name):
        raise CodegenError(f"name must be a C identifier (letters, digits, _), got {name!r}")
    funcs = _as_functions(functions)
    out = Path(out_dir).expanduser().resolve()
    try:
        out.mkdir(parents=True, exist_ok=True)
        # Same file system as the destination, so os.replace is a rename, never a copy.
        staging = Path(tempfile.mkdtemp(prefix=f".{name}-", dir=out))
    except OSError as exc:
        raise CodegenError(f"cannot prepare output directory {out}: {exc}") from exc
    try:
        generator = casadi.CodeGenerator(f"{name}.c", dict(CODEGEN_OPTIONS))
        for f in funcs:
            generator.add(f)
        # The argument is a path prefix, not a directory: keep the trailing separator.
        generator.generate(str(staging) + os.sep)
        staged_c, staged_h = staging / f"{name}.c", staging / f"{name}.h"
        digest = _sha256_hex(staged_c.read_bytes())
        c_path, h_path = out / staged_c.name, out / staged_h.name
        os.replace(staged_h, h_path)
        os.replace(staged_c, c_path)
    except RuntimeError as exc:  # CasADi reports its failures as RuntimeError
        raise CodegenError(f"CasADi could not generate C for {name!r}: {exc}") from exc
    except OSError as exc:
        raise CodegenError(f"cannot write generated C for {name!r} into {out}: {exc}") from exc
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return GeneratedSource(c_path=c_path, h_path=h_path, sha256=digest)


# --------------------------------------------------------------------------- compile


def find_compiler() -> list[str] | None:
    """Locate the C compiler to use.

    Returns
    -------
    list of str or None
        ``$CC`` split like a shell would (so ``CC="ccache gcc"`` works) with its first
        word resolved to an absolute path, if set and found; else ``cc`` from ``PATH``;
        else None.

    Warns
    -----
    CompilerWarning
        If ``$CC`` is set but does not name an executable (then ``cc`` is tried), so a
        typo does not silently select another compiler.
    """
    env = os.environ.get("CC", "").strip()
    if env:
        try:
            words = shlex.split(env)
        except ValueError:
            words = []
        resolved = shutil.which(words[0]) if words else None
        if resolved:
            return [resolved, *words[1:]]
        warnings.warn(
            f"$CC={env!r} does not name an executable; looking for 'cc' on PATH instead",
            CompilerWarning,
            stacklevel=2,
        )
    resolved = shutil.which("cc")
    return [resolved] if resolved else None


# Compiler identification by (command, executable mtime, size): asking "--version" once
# per process and per installed binary keeps a cache hit free of any subprocess call,
# while an upgraded compiler (new mtime/size) is asked again.
_VERSION_CACHE: dict[tuple[Any, ...], str] = {}


def _compiler_identity(command: Sequence[str]) -> str:
    try:
        st = os.stat(command[0])
        key: tuple[Any, ...] = (tuple(command), st.st_mtime_ns, st.st_size)
    except OSError as exc:
        raise CompileError(f"C compiler {command[0]!r} is not accessible: {exc}") from exc
    if key not in _VERSION_CACHE:
        try:
            proc = subprocess.run(
                [*command, "--version"], capture_output=True, text=True, check=False
            )
        except OSError as exc:
            raise CompileError(
                f"cannot run C compiler {shlex.join(command)}: {exc}"
            ) from exc
        # A compiler that rejects --version still has a stable (if poor) identity.
        _VERSION_CACHE[key] = f"{proc.returncode}\n{proc.stdout}\n{proc.stderr}"
    return _VERSION_CACHE[key]


def _normalise_compiler(compiler: str | Sequence[str] | None) -> list[str]:
    if compiler is None:
        found = find_compiler()
        if found is None:
            raise CompileError(
                "no C compiler found: $CC is unset or invalid and 'cc' is not on PATH"
            )
        return found
    words = shlex.split(compiler) if isinstance(compiler, str) else [str(w) for w in compiler]
    if not words:
        raise CompileError("the compiler command is empty")
    resolved = shutil.which(words[0])
    if resolved is None:
        raise CompileError(f"C compiler {words[0]!r} not found or not executable")
    return [resolved, *words[1:]]


def _build_key(source: bytes, flags: Sequence[str], command: Sequence[str], identity: str) -> str:
    digest = hashlib.sha256()
    # Length-prefix every part so that moving bytes between parts changes the hash.
    for part in (source, *(s.encode() for s in (*flags, "\0", *LINK_LIBS, "\0", *command)),
                 identity.encode()):
        digest.update(len(part).to_bytes(8, "little"))
        digest.update(part)
    return digest.hexdigest()[:_NAME_HASH_CHARS]


def compile_shared(
    c_path: str | os.PathLike,
    *,
    flags: Sequence[str] = DEFAULT_CFLAGS,
    cache_dir: str | os.PathLike | None = None,
    compiler: str | Sequence[str] | None = None,
) -> Path:
    """Compile a C file into a cached shared object.

    Parameters
    ----------
    c_path : str or os.PathLike
        The C source (self-contained, as :func:`generate_c` writes it).
    flags : sequence of str, default :data:`DEFAULT_CFLAGS`
        Compiler flags; :data:`LINK_LIBS` are appended after the source.
    cache_dir : str or os.PathLike, optional
        Where shared objects are kept; :func:`default_cache_dir` if omitted. Created if
        needed; must lie outside the repository.
    compiler : str or sequence of str, optional
        The compiler command (``"gcc"``, ``["ccache", "gcc"]``);
        :func:`find_compiler` if omitted.

    Returns
    -------
    pathlib.Path
        ``{cache_dir}/{stem}-{hash}.so`` where the hash covers the source bytes, the
        flags, the compiler command and its ``--version`` output. If that file exists it
        is returned without compiling; otherwise the compiler writes a temporary file in
        the cache directory that is moved into place with ``os.replace``, so concurrent
        builds of the same source are safe.

    Raises
    ------
    CompileError
        If no compiler is found or it fails; the message holds the full command, its
        exit status and its stderr.
    CodegenError
        If the source cannot be read or the cache directory is unusable.
    """
    if isinstance(flags, (str, bytes)) or not all(isinstance(f, str) for f in flags):
        raise CodegenError(f"flags must be a sequence of str, got {flags!r}")
    source_path = Path(c_path).expanduser().resolve()
    try:
        source = source_path.read_bytes()
    except OSError as exc:
        raise CodegenError(f"cannot read C source {source_path}: {exc}") from exc
    command = _normalise_compiler(compiler)
    key = _build_key(source, flags, command, _compiler_identity(command))
    cache = _prepare_cache_dir(cache_dir)
    so_path = cache / f"{source_path.stem}-{key}.so"
    if so_path.is_file():
        return so_path

    fd, tmp_name = tempfile.mkstemp(prefix=f".{source_path.stem}-", suffix=".so.part", dir=cache)
    os.close(fd)
    tmp_path = Path(tmp_name)
    argv = [*command, *flags, str(source_path), "-o", str(tmp_path), *LINK_LIBS]
    try:
        try:
            subprocess.run(argv, check=True, capture_output=True, text=True)
        except subprocess.CalledProcessError as exc:
            raise CompileError(
                f"C compiler failed (exit status {exc.returncode}) on {source_path}\n"
                f"command: {shlex.join(argv)}\n"
                f"stderr:\n{(exc.stderr or '').rstrip() or '(empty)'}"
            ) from None
        except OSError as exc:
            raise CompileError(f"cannot run {shlex.join(argv)}: {exc}") from exc
        os.replace(tmp_path, so_path)
    finally:
        tmp_path.unlink(missing_ok=True)
    return so_path


# --------------------------------------------------------------------------- load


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
        raise CodegenError(f"cannot load function {name!r} from {path}: {exc}") from exc


# --------------------------------------------------------------------------- build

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


def _stage_source(function: casadi.Function, cache: Path) -> GeneratedSource:
    """Generate C for ``function`` into a content-addressed folder of the cache.

    Keeping the source next to the objects gives compiler errors a path that still
    exists afterwards; content addressing makes concurrent builds harmless (whoever
    wins the rename wrote the same bytes).
    """
    name = function.name()
    staging = Path(tempfile.mkdtemp(prefix=f".src-{name}-", dir=cache))
    try:
        staged = generate_c(function, name, staging)
        final_dir = cache / "src" / staged.sha256[:_NAME_HASH_CHARS]
        final_dir.parent.mkdir(parents=True, exist_ok=True)
        if not final_dir.is_dir():
            try:
                os.replace(staging, final_dir)
            except OSError:
                if not final_dir.is_dir():  # not a lost race: a real failure
                    raise
    except OSError as exc:
        raise CodegenError(f"cannot store generated C for {name!r} in {cache}: {exc}") from exc
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return GeneratedSource(
        c_path=final_dir / staged.c_path.name,
        h_path=final_dir / staged.h_path.name,
        sha256=staged.sha256,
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
        Cache for generated sources and shared objects; :func:`default_cache_dir` if
        omitted.
    flags : sequence of str, optional
        Compiler flags; :data:`DEFAULT_CFLAGS` if omitted.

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

    Examples
    --------
    >>> import casadi
    >>> x = casadi.SX.sym("x")
    >>> built = build_function(casadi.Function("twice", [x], [2 * x]))  # doctest: +SKIP
    >>> built.engine, float(built(3.0))                                  # doctest: +SKIP
    ('c', 6.0)
    """
    if not isinstance(function, casadi.Function):
        raise CodegenError(f"expected casadi.Function, got {type(function).__name__}")
    cache = _prepare_cache_dir(cache_dir)
    source = _stage_source(function, cache)
    compiler = find_compiler()
    if compiler is None:
        _warn_fallback_once()
        return BuiltFunction(function, "casadi_vm", None, source.sha256)
    so_path = compile_shared(
        source.c_path,
        flags=DEFAULT_CFLAGS if flags is None else tuple(flags),
        cache_dir=cache,
        compiler=compiler,
    )
    return BuiltFunction(load_external(function.name(), so_path), "c", so_path, source.sha256)
