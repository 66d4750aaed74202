"""A content-keyed cache of Python results on disk, with integrity checks.

Entries are pickles whose file names are the SHA-256 of what determines them (inputs,
the package's own source, tool versions), so a changed input or a new release of the
code never reads a stale entry. Each file starts with the SHA-256 of its payload: a
truncated or corrupt entry is detected, removed and rebuilt. A cache folder that cannot
be written is used as it is (reads still work, writes are skipped).

SymPy expressions are written so that loading rebuilds each sum, product, power,
relation, ``Min``/``Max``, ``Piecewise`` and function application from its stored
arguments without evaluating it again (they were stored in their evaluated form):
SymPy's own pickles re-run the simplifications of every constructor, which made
loading the derivation cost more than a second.

Examples
--------
>>> import tempfile
>>> c = ContentCache("demo", root=tempfile.mkdtemp())
>>> key = c.key({"zeta": 0.75}, "v1")
>>> c.load(key) is None
True
>>> c.store(key, {"k": [1600, 60]})
True
>>> c.load(key)
{'k': [1600, 60]}
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import pickle
import sys
from functools import lru_cache
from pathlib import Path
from typing import Any

from emseat_sym._atomic import atomic_write_bytes
from emseat_sym.errors import CodegenError

__all__ = ["CACHE_ENV_VAR", "REPO_ROOT", "default_cache_dir", "checked_cache_dir",
           "package_source_hash", "array_digest", "ContentCache", "memoized"]

CACHE_ENV_VAR = "EMSEAT_CACHE_DIR"
"""Environment variable naming the cache folder."""

_PACKAGE = Path(__file__).resolve().parent


#: The repository this package was imported from, if it is a checkout (None when
#: installed); nothing is cached inside it.
REPO_ROOT: Path | None = _PACKAGE.parent if (_PACKAGE.parent / ".git").exists() else None


def default_cache_dir() -> Path:
    """``$EMSEAT_CACHE_DIR`` if set and non-empty, else ``~/.cache/emseat_sym`` (not created)."""
    env = os.environ.get(CACHE_ENV_VAR, "").strip()
    return Path(env).expanduser() if env else Path.home() / ".cache" / "emseat_sym"


def checked_cache_dir(cache_dir=None) -> Path:
    """``cache_dir`` (or :func:`default_cache_dir`) resolved, if a cache may live there.

    Checked before anything is written or computed: a command would otherwise find
    out only at its first compile, after the derivation had been cached.

    Raises
    ------
    CodegenError
        If the folder lies inside the repository, or it or a folder above it is a file,
        or it cannot be created or written.
    """
    path = (Path(cache_dir).expanduser() if cache_dir is not None
            else default_cache_dir()).resolve()
    if REPO_ROOT is not None and path.is_relative_to(REPO_ROOT):
        raise CodegenError(
            f"cache directory {path} is inside the repository {REPO_ROOT}; compiled "
            f"objects are never written there (set {CACHE_ENV_VAR} to a path outside it)")
    for folder in (path, *path.parents):
        if folder.exists():
            if not folder.is_dir():
                raise CodegenError(f"cache directory {path} cannot be used: {folder} is "
                                   f"a file, not a folder (set {CACHE_ENV_VAR} to a folder)")
            break
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise CodegenError(f"cache directory {path} cannot be created "
                           f"({exc.strerror or type(exc).__name__}); set {CACHE_ENV_VAR} "
                           f"to a folder this user can write") from None
    if not os.access(path, os.W_OK | os.X_OK):
        raise CodegenError(f"cache directory {path} is not writable by this user; set "
                           f"{CACHE_ENV_VAR} to a folder this user can write")
    return path


@lru_cache(maxsize=1)
def package_source_hash() -> str:
    """SHA-256 over every Python source file of the package (path and content)."""
    h = hashlib.sha256()
    for path in sorted(_PACKAGE.rglob("*.py")):
        h.update(path.relative_to(_PACKAGE).as_posix().encode())
        h.update(b"\0")
        h.update(path.read_bytes())
    return h.hexdigest()


def array_digest(*arrays) -> str:
    """SHA-256 over the dtype, shape and bytes of each array, in order: a key part that
    names large numeric data by its content.

    Examples
    --------
    >>> import numpy as np
    >>> a = array_digest(np.zeros(3))
    >>> a == array_digest(np.zeros(3)), a == array_digest(np.zeros((3, 1)))
    (True, False)
    """
    import numpy as np
    h = hashlib.sha256()
    for a in arrays:
        a = np.ascontiguousarray(a)
        h.update(f"{a.dtype.str}{a.shape}".encode())
        h.update(memoryview(a).cast("B"))
    return h.hexdigest()


def memoized(kind: str, parts, compute, root=None):
    """``compute()``, kept in :class:`ContentCache` ``kind`` under the key of ``parts``.

    ``parts`` must determine the result (with the package's source, which every key
    covers); None for ``parts`` computes without the cache. A stored value is returned
    as it was stored, so it equals the computed one.
    """
    if parts is None:
        return compute()
    store = ContentCache(kind, root=root)
    key = store.key(*parts)
    hit = store.load(key)
    if hit is not None:
        return hit
    value = compute()
    store.store(key, value)
    return value


class ContentCache:
    """Pickled results in ``root/kind/``, keyed by content.

    Parameters
    ----------
    kind : str
        Sub-folder, one per kind of result (``derivation``, ...).
    root : path, optional
        Cache folder (default :func:`default_cache_dir`).
    """

    _MAGIC = b"emseat-cache-1\n"

    def __init__(self, kind: str, root=None):
        base = Path(root).expanduser() if root is not None else checked_cache_dir()
        self.folder = base / kind

    @staticmethod
    def key(*parts: Any) -> str:
        """SHA-256 of the JSON of ``parts`` (keys sorted) and the package's source."""
        text = json.dumps(parts, sort_keys=True, default=repr)
        return hashlib.sha256((package_source_hash() + text).encode()).hexdigest()

    def path(self, key: str) -> Path:
        """File of entry ``key``."""
        return self.folder / f"{key}.pickle"

    def load(self, key: str) -> Any | None:
        """The entry, or None when it is missing, unreadable or corrupt (then removed)."""
        path = self.path(key)
        try:
            blob = path.read_bytes()
        except OSError:
            return None
        head = len(self._MAGIC) + 64 + 1
        digest = blob[len(self._MAGIC):head - 1].decode("ascii", "replace")
        payload = blob[head:]
        if (not blob.startswith(self._MAGIC)
                or hashlib.sha256(payload).hexdigest() != digest):
            self._discard(path)
            return None
        try:
            return pickle.loads(payload)
        except Exception:   # an entry of an incompatible library version
            self._discard(path)
            return None

    def store(self, key: str, value: Any) -> bool:
        """Write the entry atomically; False (and nothing written) if the folder is read-only."""
        buffer = io.BytesIO()
        _Pickler(buffer, protocol=pickle.HIGHEST_PROTOCOL).dump(value)
        payload = buffer.getvalue()
        blob = self._MAGIC + hashlib.sha256(payload).hexdigest().encode() + b"\n" + payload
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
            # no fsync: a torn entry fails its digest on load and is rebuilt
            atomic_write_bytes(self.path(key), blob, durable=False)
        except OSError:
            return False
        return True

    @staticmethod
    def _discard(path: Path) -> None:
        try:
            path.unlink()
        except OSError:
            pass


@lru_cache(maxsize=1)
def _sympy_kinds() -> tuple:
    """The SymPy classes stored by their arguments, and the applied undefined functions
    (classes made at run time, left to SymPy's own pickling)."""
    import sympy as sp
    from sympy.core.function import AppliedUndef
    from sympy.core.relational import Relational
    from sympy.functions.elementary.miscellaneous import MinMaxBase
    return (sp.Add, sp.Mul, sp.Pow, MinMaxBase, Relational, sp.Function), AppliedUndef


class _Pickler(pickle.Pickler):
    """A pickler that stores evaluated SymPy expressions by class and arguments."""

    def reducer_override(self, obj):
        if "sympy" not in sys.modules:
            return NotImplemented
        stored, undefined = _sympy_kinds()
        if isinstance(obj, stored) and not isinstance(obj, undefined) and obj.args:
            return _rebuild_unevaluated, (type(obj), obj.args)
        return NotImplemented


def _rebuild_unevaluated(cls, args):
    """``cls(*args, evaluate=False)``: the stored, already evaluated form as it was.

    (The keyword rather than SymPy's global ``evaluate(False)``: switching that clears
    SymPy's caches, and the keyword is part of the constructors' cache keys.)
    """
    return cls(*args, evaluate=False)
