"""Shared fixtures: the derivation is computed once per session (it takes seconds)."""

import pytest


@pytest.fixture(scope="session")
def derivation():
    from emseat_sym.pipeline import derive
    return derive()


@pytest.fixture(scope="session")
def paper_params():
    from emseat_sym.params import Params
    return Params()
