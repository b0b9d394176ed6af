"""Shared fixtures: the default muscle model, its (packaged, fitted) viseme table and the
hand-set table; and the check of the ``shared_data`` marker (tests/shared_data.py)."""
from __future__ import annotations

import pytest

import shared_data

from synth.model.geometry import build_network
from synth.articulation.visemes import load_visemes


@pytest.fixture(scope="session")
def net():
    return build_network()


@pytest.fixture(scope="session")
def table(net):
    return load_visemes(net.controls)


@pytest.fixture(scope="session")
def hand_set(net):
    from synth.core.data import VISEME_PACKAGE, resource_path
    return load_visemes(net.controls, resource_path(VISEME_PACKAGE, "hand_set.yaml"))


def pytest_configure(config):
    config.addinivalue_line("markers", f"{shared_data.MARKER}(*paths): the test needs these files of "
                            "../shared/data; skipped without them, failed without them where CI is set")


@pytest.hookimpl(tryfirst=True)  # before the fixtures: no module fixture is built for nothing
def pytest_runtest_setup(item):
    shared_data.check(item)
