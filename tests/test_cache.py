"""The content-keyed cache and the cached derivation."""

import os
import stat

import pytest

from emseat_sym.cache import ContentCache
from emseat_sym.derivation import derivation_dict, derive
from emseat_sym.params import Params


def test_cached_derivation_equals_the_derived_one(tmp_path, monkeypatch):
    monkeypatch.setenv("EMSEAT_CACHE_DIR", str(tmp_path))
    fresh = derive(cache=False)
    first = derive()                    # derives and stores
    files = list((tmp_path / "derivation").glob("*.pickle"))
    assert len(files) == 1
    second = derive()                   # loads
    assert derivation_dict(second) == derivation_dict(fresh) == derivation_dict(first)
    assert second.laws["ismc"].i_lower == fresh.laws["ismc"].i_lower
    # another controller parameter is another entry; the rest of Params is not part of it
    derive(Params().with_overrides({"zeta": 0.8}))
    derive(Params().with_overrides({"seed": 7}))
    assert len(list((tmp_path / "derivation").glob("*.pickle"))) == 2


def test_loaded_derivation_carries_the_callers_params(tmp_path, monkeypatch):
    monkeypatch.setenv("EMSEAT_CACHE_DIR", str(tmp_path))
    derive()
    p = Params().with_overrides({"m_s": 70.0})
    assert derive(p).params is p


def test_a_corrupt_entry_is_rebuilt(tmp_path):
    c = ContentCache("x", root=tmp_path)
    key = c.key("a")
    c.store(key, [1, 2, 3])
    path = c.path(key)
    path.write_bytes(path.read_bytes()[:-3])          # truncated
    assert c.load(key) is None and not path.exists()
    path.write_bytes(b"not a cache entry at all")
    assert c.load(key) is None
    c.store(key, [1, 2, 3])
    assert c.load(key) == [1, 2, 3]


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_a_read_only_cache_is_used_as_it_is(tmp_path):
    c = ContentCache("x", root=tmp_path)
    key = c.key("b")
    c.store(key, "kept")
    c.folder.chmod(stat.S_IRUSR | stat.S_IXUSR)
    try:
        assert c.load(key) == "kept"
        assert c.store(c.key("other"), 1) is False
    finally:
        c.folder.chmod(stat.S_IRWXU)


def test_a_read_only_cache_is_used_as_it_is_even_as_root(tmp_path, monkeypatch):
    c = ContentCache("x", root=tmp_path)
    key = c.key("b")
    c.store(key, "kept")

    def refuse(*args, **kwargs):
        raise PermissionError(13, "Read-only file system")
    monkeypatch.setattr("emseat_sym.cache.atomic_write_bytes", refuse)
    assert c.load(key) == "kept"
    assert c.store(c.key("other"), 1) is False
