"""CasADi writes C: one or more ``casadi.Function`` into ``{name}.c`` / ``{name}.h``.

Every option of ``casadi.CodeGenerator`` that changes the bytes written is pinned in
:data:`CODEGEN_OPTIONS`, so the same functions give the same files whatever CasADi's
defaults become, and the files are moved into place atomically.

Examples
--------
>>> CODEGEN_OPTIONS["casadi_int"], CODEGEN_OPTIONS["main"]
('long long int', False)
"""

from __future__ import annotations

import errno
import hashlib
import os
import re
import shutil
import tempfile
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any

import casadi

from emseat_sym.errors import CodegenError

__all__ = ["CODEGEN_OPTIONS", "GeneratedSource", "generate_c", "sha256_hex"]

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

_C_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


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


def sha256_hex(data: bytes) -> str:
    """Hex SHA-256 of ``data``, the digest every file of the toolchain is named by.

    Examples
    --------
    >>> sha256_hex(b"")[:16]
    'e3b0c44298fc1c14'
    """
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
        for path in (staged_h, staged_c):
            _flush(path)
        source = staged_c.read_bytes()
        if not source.endswith(_C_TRAILER):
            # CasADi's writer does not report a failed write: a full disk leaves the
            # file cut short, which only the compiler's syntax errors would tell.
            raise OSError(errno.ENOSPC if _disk_full(staging) else errno.EIO,
                          "CasADi's output is cut short", str(staged_c))
        digest = sha256_hex(source)
        c_path, h_path = out / staged_c.name, out / staged_h.name
        os.replace(staged_h, h_path)
        os.replace(staged_c, c_path)
    except RuntimeError as exc:  # CasADi reports its failures as RuntimeError
        raise CodegenError(f"CasADi could not generate C for {name!r}: {exc}") from exc
    except OSError as exc:
        if exc.errno == errno.ENOSPC:
            raise CodegenError(f"cannot write generated C for {name!r} into {out}: the "
                               f"disk is full (free some space and run again)") from exc
        raise CodegenError(f"cannot write generated C for {name!r} into {out}: {exc}") from exc
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return GeneratedSource(c_path=c_path, h_path=h_path, sha256=digest)


_C_TRAILER = b'#ifdef __cplusplus\n} /* extern "C" */\n#endif\n'
"""How every C file CasADi writes ends: a file without it was cut short."""

_FULL_BYTES = 1 << 20
"""Free space below which a file cut short is put down to a full disk, bytes."""


def _flush(path: Path) -> None:
    """Force ``path`` to disk, so that a write the disk had no room for fails here."""
    with open(path, "rb+") as fh:
        os.fsync(fh.fileno())


def _disk_full(folder: Path) -> bool:
    try:
        st = os.statvfs(folder)
    except (OSError, AttributeError):   # no statvfs (Windows): say what is known
        return False
    return st.f_bavail * st.f_frsize < _FULL_BYTES
