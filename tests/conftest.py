"""Shared fixtures: the derivation is computed once per session (it takes seconds)."""

import pytest


@pytest.fixture(scope="session")
def derivation():
    from emseat_sym.derivation import derive
    return derive()


@pytest.fixture(scope="session")
def paper_params():
    from emseat_sym.params import Params
    return Params()


@pytest.fixture(scope="session", autouse=True)
def _private_compile_cache(tmp_path_factory):
    """Compiled objects of the test session go to a temporary cache, not the user's."""
    import os
    old = os.environ.get("EMSEAT_CACHE_DIR")
    os.environ["EMSEAT_CACHE_DIR"] = str(tmp_path_factory.mktemp("emseat_cache"))
    yield
    if old is None:
        os.environ.pop("EMSEAT_CACHE_DIR", None)
    else:
        os.environ["EMSEAT_CACHE_DIR"] = old


@pytest.fixture(scope="session")
def paper_study():
    """The paper's full study (8 runs of 30 s), computed once."""
    from emseat_sym.study.simulate import run_study
    return run_study()
