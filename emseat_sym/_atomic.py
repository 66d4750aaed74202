"""Atomic file writes shared by every stage that puts files on disk."""

from __future__ import annotations

import os
import uuid
from pathlib import Path
from typing import Any, Callable

__all__ = ["atomic_write", "atomic_write_bytes"]


def atomic_write(path, write: Callable[[Any], None]) -> Path:
    """Write ``path`` through ``write(binary_file)`` via a sibling temp file and os.replace.

    A reader sees the old file or the whole new one, never a part. The temp name is
    unique per process and call, so concurrent writers never share it; it is opened with
    ``"xb"`` (not mkstemp) so the final file gets the usual umask permissions rather than
    0600. On any failure the temp file is removed and the old file is left as it was.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{uuid.uuid4().hex[:8]}.tmp")
    try:
        with open(tmp, "xb") as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            tmp.unlink()
        except FileNotFoundError:
            pass
        raise
    return path


def atomic_write_bytes(path, data: bytes) -> Path:
    """:func:`atomic_write` of a bytes payload."""
    return atomic_write(path, lambda fh: fh.write(data))
