"""Lip contact: the lips never interpenetrate, under any control vector within bounds."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from synth import pipeline
from synth.core.controls import ControlSchedule
from synth.core.landmarks import LOWER_INNER, UPPER_INNER, Y
from synth.model.dynamics import Simulator
from synth.model.equilibrium import equilibrium


@pytest.fixture(scope="module")
def scene():
    return pipeline.build_scene()


def _crossing_mm(net, X) -> float:
    """Most negative (inner upper - inner lower) height along the shared x range (mm)."""
    up, lo = net.inner_contours(X)
    xs = np.linspace(max(up[0, 0], lo[0, 0]), min(up[-1, 0], lo[-1, 0]), 200)
    return float(np.min(np.interp(xs, up[:, 0], up[:, 1]) - np.interp(xs, lo[:, 0], lo[:, 1])))


def _unit_vectors(size):
    return st.lists(st.one_of(st.just(0.0), st.just(1.0), st.floats(0.0, 1.0)), min_size=size, max_size=size)


def _check(scene, X):
    net = scene.net
    assert np.all(np.isfinite(X))
    assert _crossing_mm(net, X) >= -1e-9
    assert np.all(scene.renderer.cell_orientations(net.lattice.points(X)) > 0)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_speech_vectors_never_cross_or_fold(scene, data):
    cs = scene.net.controls
    unit = np.array(data.draw(_unit_vectors(cs.size)))
    u = cs.lower + unit * (cs.upper - cs.lower)
    _check(scene, equilibrium(scene.net, u))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_asymmetric_vectors_never_cross_or_fold(scene, data):
    cs = scene.net.controls
    full = np.array(data.draw(_unit_vectors(cs.full_size)))
    full[-1] *= cs.upper[-1]  # jaw in mm
    _check(scene, equilibrium(scene.net, u_full=full))


def test_joint_limit_scales_an_overactive_side(scene):
    from synth.core.controls import MAX_SIDE_ACTIVATION
    cs = scene.net.controls
    full = np.ones(cs.full_size)
    limited = cs.limit_full(full)
    left = np.array([n.endswith("_left") for n in cs.full_names[:-1]])
    assert limited[:-1][left].sum() == pytest.approx(MAX_SIDE_ACTIVATION)
    assert limited[:-1][~left].sum() == pytest.approx(MAX_SIDE_ACTIVATION)
    speech = cs.expand(scene.visemes.vector("AA"))
    np.testing.assert_array_equal(cs.limit_full(speech), speech)


def test_closing_harder_flattens_instead_of_crossing(scene):
    """Pressing the lips harder spreads the contact along the lip instead of crossing.

    With the jaw 0.5 mm open the lips start apart, so the contact is not saturated (at rest
    all seven interior inner-lip node pairs already touch, at any mentalis).  Raising the
    lower lip with the mentalis (orbicularis oris 0.4) first closes the midline, then the
    contact spreads outwards, one node pair each side at a time.  Measured touching pairs
    (mentalis 0.0-1.0 in steps of 0.1): 0 0 3 3 3 3 5 5 5 5 5; the presses below sit inside
    those plateaus."""
    net, cs = scene.net, scene.net.controls
    touching = []
    for press in (0.05, 0.35, 0.8):
        X = equilibrium(net, cs.vector(jaw_mm=0.5, mentalis=press, orbicularis_oris=0.4))
        up, lo = net.inner_contours(X)
        held = np.abs(up[1:-1, 1] - lo[1:-1, 1]) < 1e-9
        touching.append(int(held.sum()))
        assert _crossing_mm(net, X) >= -1e-9
        if held.any():  # one run of touching pairs, centred on the midline
            idx = np.flatnonzero(held)
            assert np.all(np.diff(idx) == 1) and idx[0] + idx[-1] == held.size - 1
    assert touching == [0, 3, 5]


@pytest.mark.parametrize("start,end", [("AA", "P"), ("IY", "B"), ("UW", "M")])
def test_dynamic_closure_never_crosses(scene, start, end):
    net = scene.net
    sim = Simulator(net, ControlSchedule.constant(scene.visemes.vector(end), net.controls.names))
    sim.X = equilibrium(net, scene.visemes.vector(start))
    for t in np.linspace(0, 0.3, 121):
        sim.advance_to(t)
        assert _crossing_mm(net, sim.X) >= -1e-9


# ---- pars marginalis: closing the lips against an open jaw ----------------------------------
@pytest.mark.parametrize("jaw_mm", [2.0, 4.0])
def test_marginalis_closes_the_lips_against_an_open_jaw(net, jaw_mm):
    """GRID s1 closes P B M with the jaw 3-4 mm open: relaxed, the lips part with the jaw;
    with the marginal orbicularis contracted they meet and are held at contact, never crossed."""
    cs = net.controls
    open_X = equilibrium(net, cs.vector(jaw_mm=jaw_mm))
    shut_X = equilibrium(net, cs.vector(jaw_mm=jaw_mm, orbicularis_marginalis=0.8))
    aperture = lambda X: float(np.diff(net.landmarks(X)[[LOWER_INNER, UPPER_INNER], Y])[0])  # noqa: E731
    assert aperture(open_X) > 0.5 * jaw_mm
    assert -1e-9 <= aperture(shut_X) <= 0.05
    assert _crossing_mm(net, shut_X) >= -1e-6
    # closing harder keeps the contact (no crossing) and moves the upper lip further down
    harder = equilibrium(net, cs.vector(jaw_mm=jaw_mm, orbicularis_marginalis=1.0))
    assert _crossing_mm(net, harder) >= -1e-6
    assert net.landmarks(harder)[UPPER_INNER, Y] <= net.landmarks(shut_X)[UPPER_INNER, Y] + 1e-9


def test_marginalis_narrows_a_wide_opening_monotonically(net):
    """At the widest jaw (16 mm) more marginalis narrows the lips step by step until they
    touch, and then holds them at contact."""
    cs = net.controls
    apertures = [float(np.diff(net.landmarks(equilibrium(net, cs.vector(jaw_mm=16.0, orbicularis_marginalis=u)))
                               [[LOWER_INNER, UPPER_INNER], Y])[0]) for u in (0.0, 0.25, 0.5, 0.75, 1.0)]
    assert all(b < a for a, b in zip(apertures[:-1], apertures[1:-1]))
    assert apertures[-2] > 0.0 and abs(apertures[-1]) <= 1e-6


def test_marginalis_alone_leaves_the_rest_pose_at_rest_but_pressed(net):
    """At rest the lips already touch: the marginalis only presses them, nothing moves apart."""
    X = equilibrium(net, net.controls.vector(orbicularis_marginalis=0.5))
    assert _crossing_mm(net, X) >= -1e-6
    L = net.landmarks(X)
    assert abs(L[UPPER_INNER, Y] - L[LOWER_INNER, Y]) <= 1e-6
