"""Atomic file writes shared by every stage that puts files on disk.

A written file reaches the disk (``fsync``) before it replaces the old one, unless it
needs not: a file whose reader checks it (the content cache's entries carry their
SHA-256, and a torn one is rebuilt) is written with ``durable=False``, and the files of
a folder that is published as a whole (a staging folder, :func:`sync_later`) are synced
together, by :func:`sync_tree`, just before it is.
"""

from __future__ import annotations

import contextlib
import os
import uuid
from pathlib import Path
from typing import Any, Callable, Iterator

__all__ = ["atomic_write", "atomic_write_bytes", "sync_later", "sync_file", "sync_tree",
           "sync_folder"]

_LATER: set[Path] = set()   # folders whose files are synced as a whole


def _synced_later(path: Path) -> bool:
    return bool(_LATER) and any(path.is_relative_to(folder) for folder in tuple(_LATER))


def atomic_write(path, write: Callable[[Any], None], durable: bool = True) -> Path:
    """Write ``path`` through ``write(binary_file)`` via a sibling temp file and os.replace.

    A reader sees the old file or the whole new one, never a part. The temp name is
    unique per process and call, so concurrent writers never share it; it is opened with
    ``"xb"`` (not mkstemp) so the final file gets the usual umask permissions rather than
    0600. On any failure the temp file is removed and the old file is left as it was.
    With ``durable`` (the default) the data are on the disk before the file is replaced,
    here or, inside a folder given to :func:`sync_later`, when that folder is synced.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{uuid.uuid4().hex[:8]}.tmp")
    try:
        with open(tmp, "xb") as fh:
            write(fh)
            fh.flush()
            if durable and not _synced_later(path):
                os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            tmp.unlink()
        except FileNotFoundError:
            pass
        raise
    return path


def atomic_write_bytes(path, data: bytes, durable: bool = True) -> Path:
    """:func:`atomic_write` of a bytes payload."""
    return atomic_write(path, lambda fh: fh.write(data), durable=durable)


@contextlib.contextmanager
def sync_later(folder) -> Iterator[Path]:
    """A block in which the files written into ``folder`` (by :func:`atomic_write`) are
    not synced one by one: the caller syncs the folder as a whole (:func:`sync_tree`)."""
    folder = Path(os.path.abspath(folder))
    _LATER.add(folder)
    try:
        yield folder
    finally:
        _LATER.discard(folder)


def _fsync(path: Path, flags: int) -> None:
    fd = os.open(path, flags)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def sync_file(path) -> None:
    """Put the file ``path`` on the disk (its data; its name is its folder's)."""
    _fsync(Path(path), os.O_RDONLY)


def sync_tree(folder) -> None:
    """Put every file under ``folder`` on the disk, and the folders' entries of them.

    Files that are hard links of files outside (carried in unchanged) are synced as
    well; that costs nothing when they already are.
    """
    folders = []
    for root, dirs, files in os.walk(folder):
        folders.append(root)
        for name in files:
            path = Path(root, name)
            if not path.is_symlink():
                sync_file(path)
    for root in reversed(folders):
        sync_folder(root)


def sync_folder(folder) -> None:
    """Put ``folder``'s entries (the names in it, a rename into or out of it) on the disk."""
    _fsync(Path(folder), os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
