"""Atomic writes: which files are synced, and when."""

from __future__ import annotations

import hashlib
import json
import os

import pytest

from emseat_sym import _atomic
from emseat_sym.cache import ContentCache
from emseat_sym.study import outdir


@pytest.fixture
def synced(monkeypatch):
    """The inodes ``os.fsync`` is called on, in order (the real fsync still runs)."""
    seen: list[int] = []
    real = os.fsync

    def record(fd):
        seen.append(os.fstat(fd).st_ino)
        real(fd)
    monkeypatch.setattr(_atomic.os, "fsync", record)
    return seen


def test_a_plain_write_is_synced_before_it_replaces_the_old_file(tmp_path, synced):
    path = _atomic.atomic_write_bytes(tmp_path / "a.txt", b"new")
    assert path.read_bytes() == b"new" and len(synced) == 1
    assert _atomic.atomic_write_bytes(tmp_path / "b.txt", b"x", durable=False).exists()
    assert len(synced) == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt", "b.txt"]


def test_a_cache_entry_is_not_synced_and_a_torn_one_is_rebuilt(tmp_path, synced):
    c = ContentCache("x", root=tmp_path)
    key = c.key("k")
    assert c.store(key, list(range(1000))) and synced == []
    blob = c.path(key).read_bytes()
    c.path(key).write_bytes(blob[: len(blob) // 2])      # as a crash could leave it
    assert c.load(key) is None and not c.path(key).exists()


def test_a_staged_set_is_synced_once_when_it_is_committed(tmp_path, synced):
    out = tmp_path / "out"
    with outdir.staged_output(out, "rid") as staged:
        for name in ("a.bin", "b.bin", "c.bin"):
            _atomic.atomic_write_bytes(staged.stage / name, name.encode())
        assert synced == []                           # not one by one
        staged.commit()
    inodes = {p.stat().st_ino for p in out.iterdir()}
    assert len(inodes) == 4                           # three files and the manifest
    assert inodes <= set(synced)                      # each synced in the commit
    assert out.stat().st_ino in synced and tmp_path.stat().st_ino in synced
    # outside the block (and for any other folder) a write is synced again
    _atomic.atomic_write_bytes(tmp_path / "later.bin", b"x")
    assert os.stat(tmp_path / "later.bin").st_ino == synced[-1]
    assert _atomic._LATER == set()


def test_an_abandoned_stage_is_not_synced(tmp_path, synced):
    out = tmp_path / "out"
    with pytest.raises(RuntimeError):
        with outdir.staged_output(out, "rid") as staged:
            _atomic.atomic_write_bytes(staged.stage / "a.bin", b"a")
            raise RuntimeError("stop")
    assert synced == [] and not out.exists() and _atomic._LATER == set()


def test_settled_files_are_hashed_and_synced_before_the_commit(tmp_path, synced):
    out = tmp_path / "out"
    with outdir.staged_output(out, "rid") as staged:
        paths = [_atomic.atomic_write_bytes(staged.stage / f"{k}.bin", bytes([k]) * 70000)
                 for k in range(3)]
        staged.settle(paths)
        staged.settled()
        assert {os.stat(p).st_ino for p in paths} <= set(synced)
        _atomic.atomic_write_bytes(paths[1], b"changed after it settled")
        staged.commit()
    man = json.loads((out / outdir.MARKER).read_text())["files"]
    for name, digest in man.items():
        assert hashlib.sha256((out / name).read_bytes()).hexdigest() == digest
    assert set(man) == {"0.bin", "1.bin", "2.bin"}
