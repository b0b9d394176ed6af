"""synth.core.landmarks: the seven points' names and indices, and the mouth measures."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import array_shapes, arrays

from synth.core import landmarks as L
from synth.core.errors import InputError

#: A hand-built posture (model mm, y up): corners 50 mm apart at y = 1, the inner lips 4 mm
#: apart (3 mm across, so the opening is not a bare y difference), the outer lips 14 mm apart.
HAND = np.array([
    [-25.0, 1.0],    # corner_left
    [25.0, 1.0],     # corner_right
    [0.0, 6.0],      # upper_outer
    [0.0, -8.0],     # lower_outer
    [3.0, 1.0],      # upper_inner
    [0.0, -3.0],     # lower_inner: 3 mm across and 4 mm down from upper_inner
    [0.0, -30.0],    # chin
])

#: Every measure of HAND, worked by hand.
EXPECTED = {
    "inner_aperture_mm": 5.0,          # hypot(3, 4)
    "outer_aperture_mm": 14.0,
    "width_mm": 50.0,
    "upper_lip_y_mm": 6.0,
    "lower_lip_y_mm": -8.0,
    "chin_y_mm": -30.0,
    "corner_y_mm": 1.0,
    "upper_lip_thickness_mm": 5.0,     # 6 - 1
    "lower_lip_thickness_mm": 5.0,     # -3 - (-8)
}

POSTURES = arrays(np.float64, array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=4).map(lambda s: (*s, 7, 2)),
                  elements=st.floats(-100.0, 100.0))


def test_named_indices_are_the_positions_in_point_names():
    named = (L.CORNER_LEFT, L.CORNER_RIGHT, L.UPPER_OUTER, L.LOWER_OUTER, L.UPPER_INNER, L.LOWER_INNER, L.CHIN)
    assert named == tuple(range(len(L.POINT_NAMES))) == tuple(L.INDEX.values())
    for name in L.POINT_NAMES:
        assert getattr(L, name.upper()) == L.INDEX[name] == L.POINT_NAMES.index(name)
    assert (L.X, L.Y) == (0, 1)
    assert HAND[L.UPPER_OUTER, L.Y] == 6.0 and HAND[L.CORNER_LEFT, L.X] == -25.0


def test_the_index_table_is_read_only():
    with pytest.raises(TypeError):
        L.INDEX["chin"] = 0


@pytest.mark.parametrize("name, expected", sorted(EXPECTED.items()))
def test_measures_of_a_hand_built_posture(name, expected):
    assert L.MOUTH_MEASURES[name](HAND) == pytest.approx(expected, abs=1e-12)


def test_all_measures_at_once():
    got = L.mouth_measures(HAND)
    assert list(got) == list(L.MOUTH_MEASURES) and set(got) == set(EXPECTED)
    for name, value in got.items():
        assert value == pytest.approx(EXPECTED[name], abs=1e-12), name


def test_a_nan_point_gives_nan_only_where_it_is_used():
    p = HAND.copy()
    p[L.CHIN] = np.nan
    got = L.mouth_measures(p)
    assert np.isnan(got["chin_y_mm"])
    assert all(np.isfinite(v) for k, v in got.items() if k != "chin_y_mm")


@settings(max_examples=60, deadline=None)
@given(POSTURES, st.sampled_from(L.POINT_NAMES), st.sampled_from(L.POINT_NAMES))
def test_point_distance_is_symmetric_non_negative_and_shaped(points, a, b):
    d = L.point_distance(points, a, b)
    assert d.shape == points.shape[:-2]
    np.testing.assert_array_equal(d, L.point_distance(points, b, a))
    assert np.all(d >= 0.0)
    if a == b:
        assert np.all(d == 0.0)


@settings(max_examples=40, deadline=None)
@given(POSTURES, st.floats(-50.0, 50.0), st.floats(-50.0, 50.0))
def test_every_measure_maps_postures_to_their_leading_shape(points, dx, dy):
    shifted = points + np.array([dx, dy])
    for name, fn in L.MOUTH_MEASURES.items():
        value = fn(points)
        assert np.shape(value) == points.shape[:-2], name
        if name.endswith("aperture_mm") or name in ("width_mm", "upper_lip_thickness_mm", "lower_lip_thickness_mm"):
            # distances and thicknesses do not move with the face
            np.testing.assert_allclose(fn(shifted), value, atol=1e-9, err_msg=name)


def test_a_list_of_points_is_accepted():
    assert L.width_mm(HAND.tolist()) == pytest.approx(50.0)


@pytest.mark.parametrize("shape", [(), (7,), (14,), (6, 2), (7, 3), (2, 7), (3, 8, 2), (7, 2, 1)])
@pytest.mark.parametrize("fn", [
    L.mouth_measures, *L.MOUTH_MEASURES.values(), lambda p: L.point_distance(p, "chin", "corner_left"),
])
def test_a_bad_shape_is_an_input_error_naming_it(shape, fn):
    with pytest.raises(InputError, match=rf"shape \({', '.join(map(str, shape))},?\); expected \(\.\.\., 7, 2\)"):
        fn(np.zeros(shape))


def test_the_measure_table_names_its_functions():
    for name, fn in L.MOUTH_MEASURES.items():
        assert fn.__name__ == name
    assert len(set(L.MOUTH_MEASURES.values())) == len(L.MOUTH_MEASURES)


@pytest.mark.parametrize("a,b", [("nose", "chin"), ("chin", "Chin")])
def test_point_distance_names_an_unknown_point(a, b):
    bad = a if a not in L.POINT_NAMES else b
    with pytest.raises(InputError, match=rf"unknown lip point '{bad}'; expected one of corner_left"):
        L.point_distance(np.zeros((7, 2)), a, b)
