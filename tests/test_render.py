"""The display stage: texture mapping through a synthetic coupling lattice.

The real lattice comes from the muscle model; these tests build their own
(`synthetic_lattice`) with the same conventions, so the renderer is tested on
its own.
"""
from __future__ import annotations

import cv2
import numpy as np
import pytest

from synth.display.coupling import quad_signed_areas
from synth.core.errors import InputError
from synth.display.face import load_face
from synth.display.interior import mouth_interior_rgb
from synth.display.opening import opening_coverage, smooth_contour
from synth.display.render import FaceRenderer

# ----------------------------------------------------------------------------
# Synthetic lattice (model mm, y up, origin at the mouth centre at rest).
# Nine columns s = -1..1.  Upper set rings: lip line (25 s, 0) with the
# commissures at s = +-1; vermilion (30 s, 5 sqrt(1 - s^2)) ending on the
# modiolus points (+-30, 0); a fixed ring (40 s, 18 sqrt(1 - s^2)).  Lower set:
# its own lip line (same rest positions, shared commissures), vermilion
# (30 s, -9 ...), a chin ring (40 s, -39 ...) that follows the jaw, and a fixed
# ring (48 s, -55 ...).  The sets share the commissures and the lateral points
# (+-30, 0), (+-40, 0) and nothing else.
# ----------------------------------------------------------------------------
S = np.linspace(-1.0, 1.0, 9)
W = np.sqrt(1.0 - S**2)  # 0 at the commissures, 1 at the midline
UPPER_RINGS = ((25.0, 0.0), (30.0, 5.0), (40.0, 18.0))
LOWER_RINGS = ((25.0, 0.0), (30.0, -9.0), (40.0, -39.0), (48.0, -55.0))


def synthetic_lattice():
    """Rest lattice (L, 2) mm, quads (Q, 4) in A, B, C, D order, quad_set (Q,), ring indices."""
    pts: list[tuple[float, float]] = []
    shared: dict[tuple[float, float], int] = {}

    def add(x, y):
        p = (round(float(x), 12), round(float(y), 12))
        if p[1] == 0.0 and abs(p[0]) >= 25.0:  # commissures and lateral points: one per side
            if p not in shared:
                shared[p] = len(pts)
                pts.append(p)
            return shared[p]
        pts.append(p)
        return len(pts) - 1

    rings = {
        name: [np.array([add(x * s, y * w) for s, w in zip(S, W)]) for x, y in spec]
        for name, spec in (("upper", UPPER_RINGS), ("lower", LOWER_RINGS))
    }
    quads, quad_set = [], []
    for k, name in enumerate(("upper", "lower")):
        rr = rings[name]
        for r in range(len(rr) - 1):
            for i in range(len(S) - 1):
                quads.append((rr[r][i], rr[r][i + 1], rr[r + 1][i + 1], rr[r + 1][i]))
                quad_set.append(k)
    return np.array(pts), np.array(quads), np.array(quad_set), rings


def deform(rest, rings, *, upper_up_mm=0.0, lower_down_mm=0.0, corners_in_mm=0.0, shift_mm=(0.0, 0.0),
           vermilion_up_mm=None):
    """A smooth synthetic gesture; returns (lattice, inner_upper, inner_lower).

    The upper lip line rises by ``upper_up_mm`` at the midline (its vermilion
    ring by ``vermilion_up_mm``, default 60 % of that); the lower lip line, its
    vermilion and the chin ring drop by ``lower_down_mm`` (all fading to 0 at
    the commissures); the commissures move in by ``corners_in_mm`` (lip lines
    scale with them, the modiolus follows half); ``shift_mm`` translates the
    lip lines, vermilion rings and chin ring.  Fixed rings never move.
    """
    lat = rest.copy()
    up, lo = rings["upper"], rings["lower"]
    for idx, frac in ((up[0], 1.0), (lo[0], 1.0), (up[1], 0.5), (lo[1], 0.5)):
        lat[idx, 0] = rest[idx, 0] * (1.0 - frac * corners_in_mm / 25.0)
    lat[up[0], 1] += upper_up_mm * W
    lat[up[1], 1] += (0.6 * upper_up_mm if vermilion_up_mm is None else vermilion_up_mm) * W
    for idx in (lo[0], lo[1], lo[2]):
        lat[idx, 1] -= lower_down_mm * W
    moving = np.zeros(len(rest), bool)
    moving[np.concatenate([up[0], up[1], lo[0], lo[1], lo[2][1:-1]])] = True
    lat[moving] += np.asarray(shift_mm)
    return lat, lat[up[0]], lat[lo[0]]


@pytest.fixture(scope="module")
def face():
    return load_face()


@pytest.fixture(scope="module")
def lattice():
    return synthetic_lattice()


@pytest.fixture(scope="module")
def renderer(face, lattice):
    rest, quads, qset, _ = lattice
    return FaceRenderer(face, rest, quads, qset)


def test_synthetic_lattice_is_what_the_model_hands_over(lattice):
    rest, quads, qset, rings = lattice
    assert quads.shape[1] == 4 and qset.shape == (quads.shape[0],)
    up, lo = rings["upper"], rings["lower"]
    shared = np.intersect1d(quads[qset == 0], quads[qset == 1])
    # Commissures, modiolus and lateral points on each side: 6 points shared.
    assert len(shared) == 6 and np.allclose(rest[shared, 1], 0.0)
    assert np.allclose(rest[up[0]], rest[lo[0]])  # closed mouth at rest
    assert set(up[0][[0, -1]]) == set(lo[0][[0, -1]])


def test_mesh_stats(renderer):
    st = renderer.stats
    assert st.n_vertices == sum(st.n_vertices_per_set)
    assert st.n_triangles > 1000 and st.n_grid_vertices > 500
    assert st.max_roundtrip_error_px < 1e-9
    assert st.min_triangle_area_px2 > 1e-3 * st.mesh_spacing_px**2


def test_triangles_tile_each_set_exactly(renderer, face, lattice):
    rest, quads, qset, _ = lattice
    corners = face.mm_to_px(rest)[quads]
    v = renderer.vertices_px(rest)[renderer._tris]
    area = 0.5 * np.abs((v[:, 1, 0] - v[:, 0, 0]) * (v[:, 2, 1] - v[:, 0, 1])
                        - (v[:, 1, 1] - v[:, 0, 1]) * (v[:, 2, 0] - v[:, 0, 0]))
    for k in (0, 1):
        quad_area = np.abs(quad_signed_areas(corners[qset == k])).sum()
        assert area[renderer._mesh.tri_set == k].sum() == pytest.approx(quad_area, rel=1e-9)


def _distance_to_polyline(p, line):
    a, b = line[:-1], line[1:]
    ab = b - a
    t = np.clip(np.einsum("nsk,sk->ns", p[:, None] - a, ab) / np.einsum("sk,sk->s", ab, ab), 0, 1)
    return np.min(np.hypot(*(p[:, None] - a - t[..., None] * ab).transpose(2, 0, 1)), axis=1)


def test_lip_line_vertices_exist_once_per_set(renderer, face, lattice):
    rest, _, _, rings = lattice
    v = renderer.vertices_px(rest)
    lip = face.mm_to_px(rest[rings["upper"][0]])
    on = [v[(renderer._mesh.v_set == k) & (_distance_to_polyline(v, lip) < 1e-9)] for k in (0, 1)]
    # Each set has its own copy of every vertex on the closed lip line ...
    assert len(on[0]) == len(on[1]) > len(lip)
    a, b = (o[np.lexsort(o.T)] for o in on)
    assert np.allclose(a, b, atol=1e-9)
    # ... and no triangle straddles it: every triangle lies on one side.
    y_lip = np.interp(v[:, 0], lip[:, 0], lip[:, 1])
    side = np.sign(np.round(v[:, 1] - y_lip, 9))[renderer._tris]
    inner = (v[renderer._tris][..., 0] > lip[0, 0]) & (v[renderer._tris][..., 0] < lip[-1, 0])
    side = np.where(inner, side, 0)
    assert not np.any((side.max(axis=1) > 0) & (side.min(axis=1) < 0))


def test_identity_lattice_reproduces_the_face_exactly(renderer, face, lattice):
    rest, _, _, rings = lattice
    out = renderer.render(rest, rest[rings["upper"][0]], rest[rings["lower"][0]], 0.0)
    assert out.shape == face.image.shape and out.dtype == np.uint8
    assert np.array_equal(out, face.image)
    # Through the full warp path as well (a lattice equal only numerically).
    out = renderer.render(rest + 1e-12, rest[rings["upper"][0]], rest[rings["lower"][0]], 0.0)
    assert np.array_equal(out, face.image)


def test_pixels_outside_the_coupling_region_are_untouched(renderer, face, lattice):
    rest, _, _, rings = lattice
    lat, iu, il = deform(rest, rings, upper_up_mm=4, lower_down_mm=12, corners_in_mm=8)
    out = renderer.render(lat, iu, il, 12.0)
    x0, y0, x1, y1 = renderer.stats.bbox_px
    outside = np.ones(face.image.shape[:2], bool)
    outside[y0:y1, x0:x1] = ~renderer._region
    assert np.array_equal(out[outside], face.image[outside])
    assert not np.array_equal(out, face.image)


@pytest.mark.parametrize("shift_px", [(3, 2), (-2, 1), (0, -3)])
def test_translated_lattice_moves_the_texture(renderer, face, lattice, shift_px):
    rest, _, _, rings = lattice
    # A lattice shift of exactly whole pixels (the face frame is slightly rotated).
    shift_mm = face.px_to_mm(np.add(face.origin_px, shift_px)) - face.px_to_mm(face.origin_px)
    lat, iu, il = deform(rest, rings, shift_mm=shift_mm)
    out = renderer.render(lat, iu, il, 0.0)
    # Inside the lip bands every quad corner moved rigidly, so the warp there is
    # a pure translation: the mouth patch reappears shifted by shift_px.
    cx, cy = np.round(face.origin_px).astype(int)
    dx, dy = shift_px
    src = face.image[cy - 5:cy + 6, cx - 20:cx + 21].astype(int)
    dst = out[cy - 5 + dy:cy + 6 + dy, cx - 20 + dx:cx + 21 + dx].astype(int)
    assert np.abs(dst - src).max() <= 1
    # ... and is not where it was (the mouth has texture).
    assert np.abs(out[cy - 5:cy + 6, cx - 20:cx + 21].astype(int) - src).mean() > 3


GESTURES = {
    "upper lip up": dict(upper_up_mm=5.0),
    "lower lip and chin down 12": dict(lower_down_mm=12.0),
    "corners in 8": dict(corners_in_mm=8.0),
    "all together": dict(upper_up_mm=4.0, lower_down_mm=12.0, corners_in_mm=8.0),
    "lips pressed": dict(upper_up_mm=-1.0, lower_down_mm=-1.0),
}


@pytest.mark.parametrize("gesture", GESTURES.values(), ids=GESTURES.keys())
def test_cells_keep_their_orientation(renderer, lattice, gesture):
    rest, _, _, rings = lattice
    lat, _, _ = deform(rest, rings, **gesture)
    assert renderer.cell_orientations(rest).min() > 0
    assert renderer.cell_orientations(lat).min() > 0


def test_fold_over_is_detected(renderer, lattice):
    rest, _, _, rings = lattice
    # Upper vermilion ring pushed below the lip line: its quads turn inside out.
    lat, _, _ = deform(rest, rings, vermilion_up_mm=-8.0)
    assert renderer.cell_orientations(lat).min() < 0


@pytest.mark.parametrize(
    "gesture, opening",
    [
        (dict(), False),
        (dict(corners_in_mm=8.0), False),
        (dict(shift_mm=(1.0, -1.5)), False),
        (dict(upper_up_mm=-1.0, lower_down_mm=-1.0), False),  # pressed: overlap, not a gap
        (dict(upper_up_mm=0.5), True),
        (dict(upper_up_mm=4.0, lower_down_mm=12.0, corners_in_mm=8.0), True),
    ],
)
def test_no_tears_while_closed(renderer, lattice, gesture, opening):
    rest, _, _, rings = lattice
    lat, _, _ = deform(rest, rings, **gesture)
    assert (renderer.uncovered_px(lat) > 0) == opening


def _dark(px):
    px = np.asarray(px, int)
    return (px.sum(axis=-1) < 200) & (px[..., 0] > px[..., 2])  # dark and reddish


def test_open_mouth_shows_cavity_and_teeth(renderer, face, lattice):
    rest, _, _, rings = lattice
    lat, iu, il = deform(rest, rings, upper_up_mm=3.0, lower_down_mm=12.0, corners_in_mm=2.0)
    out = renderer.render(lat, iu, il, 7.0)

    def at(x_mm, y_mm):
        x, y = np.round(face.mm_to_px([x_mm, y_mm])).astype(int)
        return out[y, x].astype(int)

    assert _dark(at(0.0, -5.0))  # cavity between the teeth rows
    assert _dark(at(10.0, -4.0))
    upper_tooth = at(3.5, 0.5)  # upper central incisor, fixed to the skull
    assert upper_tooth.min() > 150
    lower_tooth = at(2.5, -10.5)  # lower incisor, top at -2.5 - jaw
    assert lower_tooth.min() > 110
    # The still face has lip there, not dark or tooth-white pixels.
    x, y = np.round(face.mm_to_px([0.0, -5.0])).astype(int)
    assert not _dark(face.image[y, x])


def test_lower_teeth_follow_the_jaw(renderer, face, lattice):
    rest, _, _, rings = lattice
    lat, iu, il = deform(rest, rings, upper_up_mm=3.0, lower_down_mm=14.0)
    x, y = np.round(face.mm_to_px([2.5, -9.0])).astype(int)
    closed_jaw = renderer.render(lat, iu, il, 0.0)[y, x]  # lower teeth (top at -2.5 mm) cover -9 mm
    open_jaw = renderer.render(lat, iu, il, 9.0)[y, x]  # teeth now start at -11.5 mm: cavity
    assert closed_jaw.min() > 110 and _dark(open_jaw)


@pytest.mark.parametrize(
    "gesture",
    [dict(), dict(corners_in_mm=8.0), dict(shift_mm=(2.0, 1.0)), dict(upper_up_mm=-1.0, lower_down_mm=-1.0)],
    ids=["rest", "corners in", "shifted", "pressed"],
)
def test_closed_mouth_shows_no_interior(renderer, face, lattice, gesture):
    rest, _, _, rings = lattice
    lat, iu, il = deform(rest, rings, **gesture)
    out = renderer.render(lat, iu, il, 5.0)  # jaw value irrelevant while the lips touch
    # The rendered frame is the warp alone: the interior layer adds nothing.
    x0, y0, x1, y1 = renderer.stats.bbox_px
    verts = renderer.vertices_px(lat)
    covered, mx, my = renderer._raster(verts)
    assert np.all(covered[renderer._region])
    warp = cv2.remap(face.image, mx, my, interpolation=cv2.INTER_LINEAR)
    region = renderer._region
    assert np.abs(out[y0:y1, x0:x1][region].astype(int) - warp[region].astype(int)).max() <= 1


# Hand-computed coverage of the opening (image px, y down): a box from x = 10
# to 20 whose top edge (upper lip) is at y = 5.25 and bottom at y = 8.75.  The
# same contours with a kink (several points, and a non-monotonic variant)
# exercise the general polygon path.
UPPER = np.array([[10.0, 5.25], [20.0, 5.25]])
LOWER = np.array([[10.0, 8.75], [20.0, 8.75]])
UPPER_GENERAL = np.array([[10.0, 5.25], [14.0, 5.25], [13.9, 5.25], [20.0, 5.25]])


@pytest.mark.parametrize("upper", [UPPER, UPPER_GENERAL], ids=["functions of x", "general polygon"])
def test_opening_coverage_is_anti_aliased_exactly(upper):
    alpha, dist = opening_coverage(upper, LOWER, 8, 3, 23, 11)
    col = alpha[:, 16 - 8]  # a column well inside
    # rows 3..10: pixel row y covers [y - 0.5, y + 0.5]
    assert np.allclose(col, [0, 0, 0.25, 1, 1, 1, 0.25, 0], atol=1e-12)
    # Left edge at x = 10 is a pixel centre: that column is half covered.
    assert alpha[6 - 3, 10 - 8] == pytest.approx(0.5)
    assert alpha[6 - 3, 9 - 8] == 0.0
    assert dist[6 - 3, 16 - 8] == pytest.approx(0.75)  # row 6 is 0.75 px below the upper lip


@pytest.mark.parametrize("general", [False, True], ids=["functions of x", "general polygon"])
def test_opening_coverage_zero_when_closed_or_crossed(general):
    line = np.array([[10.0, 6.3], [15.0, 6.1], [20.0, 6.4]])
    if general:
        line = np.insert(line, 2, [14.95, 6.1], axis=0)
    alpha, _ = opening_coverage(line, line, 8, 3, 23, 11)
    assert alpha.max() < 1e-9
    alpha, _ = opening_coverage(LOWER, UPPER, 8, 3, 23, 11)  # lips pressed past each other
    assert alpha.max() == 0.0


@pytest.mark.parametrize("steps", [2, 4, 7])
def test_smooth_contour_interpolates_the_lip_points(steps):
    x = np.linspace(-25.0, 25.0, 9)
    pts = np.stack([x, 5.0 * (1 - (x / 25.0) ** 2) ** 0.5], axis=1)
    s = smooth_contour(pts, steps=steps)
    assert s.shape == ((len(pts) - 1) * steps + 1, 2)
    assert np.allclose(s[::steps], pts)  # through every point, corners kept
    assert np.all(np.diff(s[:, 0]) > 0)  # no loops
    # Closer to the true arch than the polygon through the points.
    true_y = 5.0 * np.clip(1 - (s[:, 0] / 25.0) ** 2, 0, None) ** 0.5
    chord_y = np.interp(s[:, 0], pts[:, 0], pts[:, 1])
    assert np.abs(s[:, 1] - true_y).max() < np.abs(chord_y - true_y).max()


def test_interior_scales_with_the_face():
    # The same mm position gives the same colour at any scale.
    up = np.array([[-20.0, 0.0], [0.0, 4.0], [20.0, 0.0]])
    lw = np.array([[-20.0, 0.0], [0.0, -10.0], [20.0, 0.0]])
    x = np.array([3.5, 0.0, 2.5])
    y = np.array([0.5, -5.0, -10.5])
    a = mouth_interior_rgb(x, y, up_mm=up, lw_mm=lw, jaw_mm=7.0, px_per_mm=1.4)
    b = mouth_interior_rgb(x, y, up_mm=up, lw_mm=lw, jaw_mm=7.0, px_per_mm=5.0)
    assert np.allclose(a, b, atol=1.0)
    assert a[0].min() > 150 and a[1].sum() < 200  # tooth, cavity


@pytest.mark.parametrize("size", [(640, 768), (200, 240), (400, 300)])
def test_output_size(face, lattice, size):
    rest, quads, qset, rings = lattice
    r = FaceRenderer(face, rest, quads, qset, output_size=size)
    w, h = size
    lat, iu, il = deform(rest, rings, upper_up_mm=3.0, lower_down_mm=10.0)
    out = r.render(lat, iu, il, 6.0)
    assert out.shape == (h, w, 3)
    still = r.render(rest, rest[rings["upper"][0]], rest[rings["lower"][0]], 0.0)
    assert np.array_equal(still, face.scaled(w, h).image)
    x, y = np.round(r.face.mm_to_px([0.0, -4.0])).astype(int)
    assert _dark(out[y, x])


@pytest.mark.parametrize(
    "change, match",
    [
        (lambda a: dict(a, rest=a["rest"][:, :1]), "rest_lattice_mm"),
        (lambda a: dict(a, quads=a["quads"] + 1000), "quads index"),
        (lambda a: dict(a, quads=a["quads"].astype(float)), "integer"),
        (lambda a: dict(a, quad_set=a["quad_set"] + 2), "quad_set"),
        (lambda a: dict(a, quads=a["quads"][:, [0, 2, 1, 3]]), "not convex"),
        (lambda a: dict(a, spacing=0.0), "mesh_spacing_px"),
        (lambda a: dict(a, size=(10,)), "output_size"),
    ],
    ids=["lattice shape", "quad index", "quad dtype", "quad set", "bow-tie quad", "spacing", "size"],
)
def test_setup_validation(face, lattice, change, match):
    rest, quads, qset, _ = lattice
    a = change(dict(rest=rest, quads=quads, quad_set=qset, spacing=None, size=None))
    with pytest.raises(InputError, match=match):
        FaceRenderer(face, a["rest"], a["quads"], a["quad_set"], mesh_spacing_px=a["spacing"],
                     output_size=a["size"])


@pytest.mark.parametrize(
    "args, match",
    [
        (lambda rest, iu, il: (rest[:-1], iu, il, 0.0), "lattice_mm"),
        (lambda rest, iu, il: (np.where(rest > 10, np.nan, rest), iu, il, 0.0), "NaN"),
        (lambda rest, iu, il: (rest, iu[:1], il, 0.0), "inner_upper_mm"),
        (lambda rest, iu, il: (rest, iu, il[:, :1], 0.0), "inner_lower_mm"),
        (lambda rest, iu, il: (rest, iu, il, float("nan")), "jaw_mm"),
    ],
    ids=["lattice shape", "lattice nan", "upper contour", "lower contour", "jaw nan"],
)
def test_render_validation(renderer, lattice, args, match):
    rest, _, _, rings = lattice
    with pytest.raises(InputError, match=match):
        renderer.render(*args(rest, rest[rings["upper"][0]], rest[rings["lower"][0]]))
