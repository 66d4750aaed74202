"""The cache folder is checked, and made, before any work."""

import pytest

from emseat_sym.cache import checked_cache_dir
from emseat_sym.errors import CodegenError


def test_a_cache_folder_that_cannot_be_made_is_refused_at_once(tmp_path):
    (tmp_path / "file").write_text("")
    with pytest.raises(CodegenError, match=r"cannot be created \(No such file or directory\)"):
        checked_cache_dir("/proc/no/such/cache")
    with pytest.raises(CodegenError, match="is a file, not a folder"):
        checked_cache_dir(tmp_path / "file" / "cache")


def test_a_usable_cache_folder_is_made(tmp_path):
    path = checked_cache_dir(tmp_path / "a" / "b")
    assert path.is_dir() and path == (tmp_path / "a" / "b").resolve()
