"""Shared fixtures: the default muscle model, its (packaged, fitted) viseme table and the
hand-set table."""
from __future__ import annotations

import pytest

from synth.geometry import build_network
from synth.visemes import load_visemes


@pytest.fixture(scope="session")
def net():
    return build_network()


@pytest.fixture(scope="session")
def table(net):
    return load_visemes(net.controls)


@pytest.fixture(scope="session")
def hand_set(net):
    from synth.data import VISEME_PACKAGE, resource_path
    return load_visemes(net.controls, resource_path(VISEME_PACKAGE, "hand_set.yaml"))
