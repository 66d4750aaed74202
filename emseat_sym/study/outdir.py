"""The output folder of ``emseat reproduce``, replaced as one unit.

A study's files are written into a staging folder beside ``--out`` (same parent, so the
same file system) and then swapped in: the old folder is renamed away, the staging
folder renamed into place, the old one deleted. A reader, a failed run or an interrupted
one therefore finds the previous complete set, the new complete set, or (for a first
run) nothing; never a mix. Runs into one folder at the same time each stage separately;
their swaps are serialised by a lock on the parent folder, and the last one wins.

Policy for what is already there (checked before any work):

- ``--out ""``, an existing file, the current folder or one that contains it, and the
  file-system root are refused.
- A folder written by emseat carries :data:`MARKER` (a manifest of its files, the run id
  and a SHA-256 per file). Files in it that are not in the manifest were put there by
  someone else: they are carried into the new set unchanged (hard links where possible).
- A folder without the marker is accepted if it is empty or holds plain files and
  emseat's own folders only (they are carried over likewise): folders that carry the
  marker themselves (``emseat sweep`` writes into ``out/sweep`` by default) or a
  manifest named in ``own_manifests``, and the kept chunks of an interrupted sweep
  (:data:`PARTS_DIR`). One that holds any other sub-folder is refused, so that pointing
  ``--out`` at a project or home folder can never move it.
- The parent must be creatable and writable, and an existing folder writable: the
  staging folder is created (and removed again on failure) before the study starts.

Examples
--------
>>> check_out_path("")
Traceback (most recent call last):
...
emseat_sym.errors.ParameterError: --out is empty; give a folder name such as out
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import shutil
import signal
import stat
import threading
import uuid
from pathlib import Path
from typing import Iterator

from emseat_sym._atomic import sync_file, sync_folder, sync_later, sync_tree
from emseat_sym.errors import ParameterError

__all__ = ["MARKER", "PARTS_DIR", "check_out_path", "StagedOutput", "staged_output"]

MARKER = "emseat-output.json"
"""The manifest that marks a folder as written by emseat (file names, run id, SHA-256)."""

PARTS_DIR = ".sweep-parts"
"""The folder inside a sweep's ``--out`` that keeps finished chunks until it completes."""

_STAGE, _OLD = "stage", "old"


def _sibling(out: Path, kind: str) -> Path:
    return out.with_name(f".{out.name}.emseat-{kind}-{os.getpid()}-{uuid.uuid4().hex[:8]}")


def check_out_path(out, own_manifests: tuple[str, ...] = ()) -> Path:
    """``--out`` as an absolute path, or ParameterError under the policy above.

    ``own_manifests`` names files (besides :data:`MARKER`) whose presence marks a folder
    as written by the caller, such as the manifest of ``emseat codegen``.
    """
    if not isinstance(out, (str, os.PathLike)):
        raise ParameterError(f"out = {type(out).__name__} is not allowed; give a folder "
                             f"path (text or a Path)")
    text = os.fspath(out)
    if isinstance(text, bytes):
        raise ParameterError("out is given as bytes; give a folder path as text or a Path")
    if text.strip() == "":
        raise ParameterError("--out is empty; give a folder name such as out")
    path = Path(os.path.abspath(text))
    if path.is_symlink():
        path = path.resolve()
    cwd = Path.cwd().resolve()
    if path == Path(path.anchor) or path.resolve() == cwd or path.resolve() in cwd.parents:
        raise ParameterError(f"--out {text!r} is the current folder, one that contains it "
                             "or the root; give a folder of its own such as out")
    try:
        _check_existing(path, text, own_manifests)
    except (FileNotFoundError, NotADirectoryError):
        pass  # absent or swapped away this instant (fine), or below a file (open() says)
    return path


def _emseats(folder: Path, own_manifests: tuple[str, ...]) -> bool:
    """Whether ``folder`` carries the marker or one of ``own_manifests``."""
    return any((folder / name).is_file() for name in (MARKER, *own_manifests))


def _check_existing(path: Path, text: str, own_manifests: tuple[str, ...] = ()) -> None:
    if not stat.S_ISDIR(os.stat(path).st_mode):
        raise ParameterError(f"--out {text!r} exists and is not a folder")
    if not _emseats(path, own_manifests):
        sub = sorted(p.name for p in path.iterdir() if p.is_dir() and not p.is_symlink()
                     and p.name != PARTS_DIR and not _emseats(p, ()))
        if sub:
            raise ParameterError(
                f"--out {text!r} holds folders ({', '.join(sub[:3])}) and was not "
                f"written by emseat (no {MARKER}); choose a new or empty folder")
    if not os.access(path, os.W_OK | os.X_OK):
        if not os.path.lexists(path) or os.access(path, os.W_OK | os.X_OK):
            # another run swapped the folder away (and perhaps the next set in) between
            # the checks: absent is fine, and so is a writable replacement
            raise FileNotFoundError(path)
        raise ParameterError(f"--out {text!r} is not writable")


def _remove_stale(out: Path) -> None:
    """Remove staging folders of runs whose process is gone; restore an orphaned old set."""
    prefix = f".{out.name}.emseat-"
    for p in out.parent.iterdir():    # not a glob: the name may hold * ? [ ]
        if not p.name.startswith(prefix):
            continue
        try:
            kind, pid = p.name[len(prefix):].split("-")[:2]
            os.kill(int(pid), 0)
            continue  # its process still runs
        except ProcessLookupError:
            pass
        except (ValueError, PermissionError, OSError):
            continue
        if kind == _OLD and not out.exists():
            with contextlib.suppress(OSError):
                os.rename(p, out)  # an interrupted swap: the previous set comes back
                continue
        shutil.rmtree(p, ignore_errors=True)


@contextlib.contextmanager
def _parent_lock(parent: Path) -> Iterator[None]:
    try:
        import fcntl
    except ImportError:  # pragma: no cover - no flock here; the swap retries instead
        yield
        return
    fd = os.open(parent, os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)  # releases the lock


def _carry(src: Path, dst: Path) -> None:
    """Put ``src`` at ``dst`` unchanged: a hard link (a copy where links fail)."""
    if src.is_symlink():
        os.symlink(os.readlink(src), dst)
    elif src.is_dir():
        shutil.copytree(src, dst, symlinks=True, copy_function=_link_or_copy)
    else:
        _link_or_copy(src, dst)


def _link_or_copy(src, dst) -> None:
    try:
        os.link(src, dst)
    except OSError:
        shutil.copy2(src, dst)


def _stamp(st: os.stat_result) -> tuple:
    """What tells a file apart from the one it was: a new file (a replaced one is) has
    another inode, a changed one another size or modification time."""
    return st.st_ino, st.st_size, st.st_mtime_ns


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


class StagedOutput:
    """A staging folder for one run's files and the swap that publishes them.

    Use :func:`staged_output`; write every file into :attr:`stage`, then :meth:`commit`.
    """

    def __init__(self, out: Path, run_id: str, own_manifests: tuple[str, ...] = ()):
        self.out = out
        self.run_id = run_id
        self.own_manifests = tuple(own_manifests)
        self.stage = _sibling(out, _STAGE)
        self._made: list[Path] = []  # parents this run created, removed on failure
        self._settling: threading.Thread | None = None
        self._settled: dict[str, tuple] = {}   # name → (file's stat, SHA-256), synced

    def open(self) -> None:
        """Create the staging folder (and missing parents): the writability check."""
        missing = [p for p in [self.out.parent, *self.out.parent.parents] if not p.exists()]
        try:
            for p in reversed(missing):
                p.mkdir()
                self._made.append(p)
            _remove_stale(self.out)
            self.stage.mkdir()
            probe = self.stage / ".probe"
            probe.write_bytes(b"")
            probe.unlink()
        except OSError as exc:
            self.discard()
            raise ParameterError(f"--out {str(self.out)!r} cannot be written: "
                                 f"{exc.strerror or exc}") from None

    def _known(self) -> set[str]:
        """The names an earlier run's manifest in ``out`` lists (the top-level ones)."""
        known: set[str] = set()
        for name in (MARKER, *self.own_manifests):
            try:
                listed = json.loads((self.out / name).read_text())["files"]
                known |= {Path(rel).parts[0] for rel in listed}
            except (OSError, ValueError, KeyError, TypeError, IndexError):
                continue
        return known

    def settle(self, paths) -> None:
        """Hash and sync ``paths`` (files of the stage that are written and final) in a
        background thread, while the caller works on: hashing large blocks and syncing
        release the interpreter. :meth:`commit` takes their digests from it (a file
        changed since is hashed again) and finds them on the disk already."""
        self.settled()
        paths = [Path(p) for p in paths]

        def run():
            for path in paths:
                try:
                    st = path.stat()
                    digest = _sha256(path)
                    sync_file(path)
                except OSError:     # the commit hashes and syncs it, and says why not
                    continue
                self._settled[path.name] = (_stamp(st), digest)
        self._settling = threading.Thread(target=run, name="emseat-settle", daemon=True)
        self._settling.start()

    def settled(self) -> None:
        """Wait for :meth:`settle`'s thread (before work that starts worker processes,
        which are forked only from a process that runs one thread)."""
        if self._settling is not None:
            self._settling.join()
            self._settling = None

    def _digest(self, name: str) -> str:
        st = os.stat(self.stage / name)
        kept = self._settled.get(name)
        if kept is not None and kept[0] == _stamp(st):
            return kept[1]
        return _sha256(self.stage / name)

    def discard(self) -> None:
        """Remove the staging folder and any parent this run created."""
        self.settled()
        shutil.rmtree(self.stage, ignore_errors=True)
        for p in reversed(self._made):
            with contextlib.suppress(OSError):
                p.rmdir()
        self._made = []

    def commit(self) -> Path:
        """Write the manifest, carry foreign files over and swap the set into place.

        A stage that holds one of its own manifests (``own_manifests``) gets no
        :data:`MARKER`: that manifest lists its files.
        """
        self.settled()
        files = sorted(p.name for p in self.stage.iterdir())
        if not any(name in files for name in self.own_manifests):
            manifest = {"run_id": self.run_id, "files": {n: self._digest(n)
                                                         for n in files}}
            (self.stage / MARKER).write_text(json.dumps(manifest, indent=2) + "\n")
        old = _sibling(self.out, _OLD)
        with _parent_lock(self.out.parent):
            if self.out.is_dir():
                mine = set(files) | {MARKER}
                known = self._known()
                for p in self.out.iterdir():
                    if p.name not in mine and p.name not in known:
                        _carry(p, self.stage / p.name)
            sync_tree(self.stage)   # every file of the set on the disk, in one go
            if self.out.is_dir():
                os.rename(self.out, old)
            try:
                os.rename(self.stage, self.out)
            except BaseException:
                with contextlib.suppress(OSError):
                    os.rename(old, self.out)
                raise
            with contextlib.suppress(OSError):   # and the swap itself
                sync_folder(self.out.parent)
        self._made = []
        shutil.rmtree(old, ignore_errors=True)
        return self.out


def _raise_on_sigterm(signum, frame):
    raise SystemExit(128 + signum)


@contextlib.contextmanager
def staged_output(out, run_id: str, own_manifests: tuple[str, ...] = ()
                  ) -> Iterator[StagedOutput]:
    """Check ``out``, create its staging folder, and remove it unless committed.

    ``own_manifests``: see :func:`check_out_path` and :meth:`StagedOutput.commit`.
    While the block runs in the main thread, SIGTERM (if it has no handler of its own)
    unwinds like an exception, so an interrupted run cleans up as a failed one does.
    """
    staged = StagedOutput(check_out_path(out, own_manifests), run_id, own_manifests)
    staged.open()
    restore = None
    if threading.current_thread() is threading.main_thread() and \
            signal.getsignal(signal.SIGTERM) in (signal.SIG_DFL, None):
        restore = signal.signal(signal.SIGTERM, _raise_on_sigterm)
    try:
        with sync_later(staged.stage):   # synced as a whole on commit
            yield staged
    finally:
        if staged.stage.exists():  # not committed: failed, interrupted or abandoned
            staged.discard()
        if restore is not None:
            signal.signal(signal.SIGTERM, restore)
