"""Bilinear coupling (paper Appendix II): forward map, inverse, point location."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from synth.display.coupling import (
    bilinear_forward,
    bilinear_inverse,
    bilinear_weights,
    locate,
    quad_corner_turns,
    quad_signed_areas,
)
from synth.core.errors import InputError

UNIT = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])

coord = st.floats(-100.0, 100.0, allow_nan=False, allow_infinity=False)
unit = st.floats(0.0, 1.0, allow_nan=False, allow_infinity=False)


@st.composite
def convex_quads(draw):
    """Convex quads A, B, C, D (either winding) with no near-flat corners."""
    cx, cy = draw(coord), draw(coord)
    scale = draw(st.floats(0.01, 50.0))
    angles = sorted(draw(st.lists(st.floats(0.0, 2 * np.pi), min_size=4, max_size=4)))
    radii = draw(st.lists(st.floats(0.3, 1.0), min_size=4, max_size=4))
    q = np.array([[cx + scale * r * np.cos(a), cy + scale * r * np.sin(a)] for a, r in zip(angles, radii)])
    if draw(st.booleans()):
        q = q[::-1].copy()
    turns = quad_corner_turns(q)
    area = quad_signed_areas(q)
    # Convex with every corner turning by a clear margin (relative to the size),
    # so the inverse is well conditioned everywhere inside.
    assume(np.all(turns * np.sign(area) > 0.05 * abs(area)))
    return q


@given(convex_quads(), unit, unit)
@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
def test_inverse_then_forward_round_trips_in_convex_quads(q, u, v):
    s = bilinear_forward(q, np.array([u, v]))
    uv = bilinear_inverse(s[None], q[None])[0]
    assert np.all((uv >= 0.0) & (uv <= 1.0))
    size = np.ptp(q, axis=0).max()
    assert np.allclose(bilinear_forward(q, uv), s, atol=1e-9 * max(size, 1.0), rtol=0)
    assert np.allclose(uv, [u, v], atol=1e-7)


@st.composite
def parallelograms(draw):
    a = np.array([draw(coord), draw(coord)])
    p = np.array([draw(st.floats(-30, 30)), draw(st.floats(-30, 30))])
    rectangle = draw(st.booleans())
    if rectangle:
        t = draw(st.floats(0.1, 3.0)) * (1 if draw(st.booleans()) else -1)
        q = np.array([-p[1], p[0]]) * t  # perpendicular side: a rectangle
    else:
        q = np.array([draw(st.floats(-30, 30)), draw(st.floats(-30, 30))])
    cross = p[0] * q[1] - p[1] * q[0]
    assume(abs(cross) > 0.1 * (np.hypot(*p) * np.hypot(*q)) and np.hypot(*p) > 0.1 and np.hypot(*q) > 0.1)
    return np.array([a, a + p, a + p + q, a + q])


@given(parallelograms(), unit, unit)
@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
def test_parallelograms_and_rectangles_zero_leading_coefficient(q, u, v):
    # C - D - B + A = 0: the paper's quadratic degenerates to a linear equation.
    s = bilinear_forward(q, np.array([u, v]))
    uv = bilinear_inverse(s[None], q[None])[0]
    assert np.all((uv >= 0.0) & (uv <= 1.0))
    assert np.allclose(uv, [u, v], atol=1e-9)


@given(convex_quads(), st.sampled_from(["u0", "u1", "v0", "v1"]), unit)
@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
def test_points_on_edges(q, edge, t):
    uv_true = {"u0": (0.0, t), "u1": (1.0, t), "v0": (t, 0.0), "v1": (t, 1.0)}[edge]
    s = bilinear_forward(q, np.array(uv_true))
    uv = bilinear_inverse(s[None], q[None])[0]
    assert np.all((uv >= 0.0) & (uv <= 1.0))
    assert np.allclose(uv, uv_true, atol=1e-7)


@given(convex_quads())
@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
def test_corners_map_to_unit_square_corners(q):
    uv = bilinear_inverse(q, np.broadcast_to(q, (4, 4, 2)))
    assert np.allclose(uv, UNIT, atol=1e-9)


# Hand-computed cases: (corners A, B, C, D), point, expected (u, v).
CASES = [
    ("unit square centre", UNIT, (0.5, 0.5), (0.5, 0.5)),
    ("unit square point", UNIT, (0.25, 0.75), (0.25, 0.75)),
    # Trapezoid: at v = 1/2, alpha = (4u, 0), beta = (1 + 2u, 2), S = (3u + 1/2, 1).
    ("trapezoid centre", [[0, 0], [4, 0], [3, 2], [1, 2]], (2.0, 1.0), (0.5, 0.5)),
    ("trapezoid off-centre", [[0, 0], [4, 0], [3, 2], [1, 2]], (1.0, 1.0), (1 / 6, 0.5)),
    # General quad: uv = (1/2, 1/2) gives alpha = (1, 0), beta = (3/2, 2), S = (5/4, 1).
    ("general quad", [[0, 0], [2, 0], [3, 3], [0, 1]], (1.25, 1.0), (0.5, 0.5)),
    # Rotated square: B - A = (0, 1), so the x form of the u formula has a zero
    # denominator and the y form must be used.
    ("zero x denominator", [[0, 0], [0, 1], [-1, 1], [-1, 0]], (-0.25, 0.5), (0.5, 0.25)),
    # Collapsed edge C = D (a triangle): every u maps to the apex at v = 1.
    ("triangle interior", [[0, 0], [2, 0], [1, 2], [1, 2]], (1.0, 1.0), (0.5, 0.5)),
    ("triangle apex", [[0, 0], [2, 0], [1, 2], [1, 2]], (1.0, 2.0), (0.5, 1.0)),
    ("edge AB", [[0, 0], [4, 0], [3, 2], [1, 2]], (3.0, 0.0), (0.75, 0.0)),
    ("corner C", [[0, 0], [2, 0], [3, 3], [0, 1]], (3.0, 3.0), (1.0, 1.0)),
    ("outside", UNIT, (2.0, -1.0), (2.0, -1.0)),
]


@pytest.mark.parametrize("name, corners, point, expected", CASES, ids=[c[0] for c in CASES])
def test_hand_computed_cases(name, corners, point, expected):
    q = np.asarray(corners, dtype=float)
    uv = bilinear_inverse(np.array([point], float), q[None])[0]
    assert np.allclose(uv, expected, atol=1e-12)


# Forward map by hand: (corners A, B, C, D), (u, v), expected S.  The paper's order: u runs
# along A->B (and D->C), v from the AB edge to the DC edge:
# alpha = A + u (B - A), beta = D + u (C - D), S = alpha + v (beta - alpha).
FORWARD_CASES = [
    # A=(1,2) B=(5,2.5) C=(6,7) D=(0.5,6), u=0.3, v=0.8:
    # alpha = (1,2) + 0.3 (4,0.5) = (2.2, 2.15); beta = (0.5,6) + 0.3 (5.5,1) = (2.15, 6.3);
    # S = (2.2, 2.15) + 0.8 (-0.05, 4.15) = (2.16, 5.47).
    ("general, u != v", [[1, 2], [5, 2.5], [6, 7], [0.5, 6]], (0.3, 0.8), (2.16, 5.47)),
    # The same quad with u and v swapped: alpha = (1,2) + 0.8 (4,0.5) = (4.2, 2.4);
    # beta = (0.5,6) + 0.8 (5.5,1) = (4.9, 6.8); S = (4.2, 2.4) + 0.3 (0.7, 4.4) = (4.41, 3.72).
    ("general, swapped", [[1, 2], [5, 2.5], [6, 7], [0.5, 6]], (0.8, 0.3), (4.41, 3.72)),
    # A=(0,0) B=(2,0) C=(3,3) D=(0,1), u=0.25, v=0.5: alpha = (0.5, 0);
    # beta = (0,1) + 0.25 (3,2) = (0.75, 1.5); S = (0.5, 0) + 0.5 (0.25, 1.5) = (0.625, 0.75).
    ("kite", [[0, 0], [2, 0], [3, 3], [0, 1]], (0.25, 0.5), (0.625, 0.75)),
    # Corners: (0,0) -> A, (1,0) -> B, (1,1) -> C, (0,1) -> D.
    ("corner A", [[1, 2], [5, 2.5], [6, 7], [0.5, 6]], (0.0, 0.0), (1.0, 2.0)),
    ("corner B", [[1, 2], [5, 2.5], [6, 7], [0.5, 6]], (1.0, 0.0), (5.0, 2.5)),
    ("corner C", [[1, 2], [5, 2.5], [6, 7], [0.5, 6]], (1.0, 1.0), (6.0, 7.0)),
    ("corner D", [[1, 2], [5, 2.5], [6, 7], [0.5, 6]], (0.0, 1.0), (0.5, 6.0)),
    # Triangle C = D = (1,2), u=0, v=0.5: alpha = (0,0), beta = (1,2), S = (0.5, 1).
    ("triangle", [[0, 0], [2, 0], [1, 2], [1, 2]], (0.0, 0.5), (0.5, 1.0)),
    # Outside the unit square the map extrapolates (the inverse returns such uv, CASES'
    # "outside"): rectangle 4 x 2, S = (4u, 2v) = (6, -1) at u=1.5, v=-0.5.
    ("extrapolated", [[0, 0], [4, 0], [4, 2], [0, 2]], (1.5, -0.5), (6.0, -1.0)),
]


@pytest.mark.parametrize("name, corners, uv, expected", FORWARD_CASES, ids=[c[0] for c in FORWARD_CASES])
def test_forward_matches_hand_computed_points(name, corners, uv, expected):
    s = bilinear_forward(np.asarray(corners, float), np.asarray(uv, float))
    assert s.shape == (2,)
    np.testing.assert_allclose(s, expected, rtol=0, atol=1e-12)


def test_forward_broadcasts_and_weights_agree():
    rng = np.random.default_rng(3)
    q = rng.normal(size=(5, 4, 2))
    uv = rng.random((7, 5, 2))
    s = bilinear_forward(q, uv)
    assert s.shape == (7, 5, 2)
    w = bilinear_weights(uv)
    assert np.allclose(w.sum(axis=-1), 1.0)
    assert np.allclose(np.einsum("...k,...kd->...d", w, np.broadcast_to(q, (7, 5, 4, 2))), s)


def test_inverse_is_vectorised_over_many_quads():
    rng = np.random.default_rng(7)
    n = 2000
    base = UNIT * 10.0
    q = base + rng.uniform(-2.0, 2.0, size=(n, 4, 2))  # random convex-ish quads
    area = quad_signed_areas(q)
    ok = np.all(quad_corner_turns(q) * np.sign(area)[:, None] > 0, axis=1)
    q = q[ok]
    uv = rng.random((q.shape[0], 2))
    s = bilinear_forward(q, uv)
    back = bilinear_inverse(s, q)
    assert np.abs(back - uv).max() < 1e-9


def test_locate_assigns_enclosing_quads_and_breaks_ties_by_lowest_index():
    # A 3 x 2 block of unit squares, in scrambled order.
    quads = np.array([UNIT + (i, j) for j in range(2) for i in range(3)])[[4, 0, 5, 2, 1, 3]]
    pts = np.array([
        [0.5, 0.5],   # inside one square
        [1.0, 0.5],   # on an edge shared by two squares
        [1.0, 1.0],   # a corner shared by four squares
        [2.9, 1.9],   # inside the last square
        [3.5, 0.5],   # outside everything
    ])
    idx, uv = locate(pts, quads)
    containing = [
        [k for k in range(6) if np.all((p >= quads[k, 0] - 1e-12) & (p <= quads[k, 2] + 1e-12))] for p in pts
    ]
    assert idx[0] == containing[0][0]
    assert idx[1] == min(containing[1]) and len(containing[1]) == 2
    assert idx[2] == min(containing[2]) and len(containing[2]) == 4
    assert idx[3] == containing[3][0]
    assert idx[4] == -1 and np.all(np.isnan(uv[4]))
    ok = idx >= 0
    assert np.allclose(bilinear_forward(quads[idx[ok]], uv[ok]), pts[ok], atol=1e-12)
    assert np.all((uv[ok] >= 0) & (uv[ok] <= 1))


def test_locate_many_points_in_a_warped_grid():
    rng = np.random.default_rng(11)
    gx, gy = np.meshgrid(np.arange(6.0), np.arange(5.0))
    nodes = np.stack([gx, gy], -1) + rng.uniform(-0.2, 0.2, size=(5, 6, 2))
    quads = np.array([
        [nodes[j, i], nodes[j, i + 1], nodes[j + 1, i + 1], nodes[j + 1, i]] for j in range(4) for i in range(5)
    ])
    pts = rng.uniform([0.3, 0.3], [4.7, 3.7], size=(3000, 2))
    idx, uv = locate(pts, quads)
    assert np.all(idx >= 0)
    assert np.abs(bilinear_forward(quads[idx], uv) - pts).max() < 1e-9


@pytest.mark.parametrize(
    "call",
    [
        lambda: bilinear_forward(np.zeros((3, 2)), np.zeros(2)),
        lambda: bilinear_forward(UNIT, np.zeros(3)),
        lambda: bilinear_inverse(np.zeros((2, 2)), np.zeros((3, 4, 2))),
        lambda: bilinear_inverse(np.zeros(2), UNIT[None]),
        lambda: locate(np.zeros((2, 3)), UNIT[None]),
        lambda: locate(np.zeros((2, 2)), UNIT),
    ],
    ids=["forward corners", "forward uv", "inverse count", "inverse points", "locate points", "locate quads"],
)
def test_bad_shapes_raise_input_error(call):
    with pytest.raises(InputError, match="shape"):
        call()
