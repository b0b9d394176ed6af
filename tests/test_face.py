"""Face loading, validation and the pixel <-> model-mm frame."""
from __future__ import annotations

import os
from pathlib import Path

import cv2
import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from synth.core.errors import DataFileError, InputError
from synth.display.face import POINT_NAMES, REST_MOUTH_WIDTH_MM, load_face

from shared_data import FACES_DIR, needs_shared

SHARED_POINTS = FACES_DIR / "grace_hopper_points.yaml"

GOOD_POINTS = {
    "corner_left": [40.0, 70.0],
    "corner_right": [90.0, 60.0],
    "upper_outer": [65.0, 58.0],
    "lower_outer": [66.0, 78.0],
    "upper_inner": [65.5, 65.0],
    "lower_inner": [65.5, 66.0],
    "chin": [67.0, 110.0],
    "nose_tip": [64.0, 35.0],
}


@pytest.fixture(scope="module")
def default_face():
    return load_face()


def write_face(tmp_path, points, *, image=True, name="face"):
    img_path = tmp_path / f"{name}.png"
    if image:
        rng = np.random.default_rng(0)
        cv2.imwrite(str(img_path), rng.integers(0, 255, size=(128, 120, 3), dtype=np.uint8))
    pts_path = tmp_path / f"{name}_points.yaml"
    pts_path.write_text(points if isinstance(points, str) else yaml.safe_dump(points))
    return img_path, pts_path


def test_default_face_loads(default_face):
    f = default_face
    assert f.image.dtype == np.uint8 and f.image.ndim == 3 and f.image.shape[2] == 3
    h, w = f.image.shape[:2]
    assert h % 2 == 0 and w % 2 == 0  # video encoders need even sizes
    assert (w, h) == (320, 384)
    assert not f.image.flags.writeable
    assert set(POINT_NAMES) <= set(f.points_px)
    assert f.name == "grace_hopper"
    # The mouth is ~70 px wide in this portrait.
    assert 1.3 < f.px_per_mm < 1.5


def test_default_face_is_rgb(default_face):
    # Lips are red: in RGB order the red channel dominates at the lip line.
    x, y = np.round(default_face.points_px["upper_outer"]).astype(int)
    r, g, b = default_face.image[y + 2, x].astype(int)
    assert r > g and r > b


@needs_shared("faces/grace_hopper_points.yaml")
def test_default_points_are_the_shared_points_shifted_by_the_crop(default_face):
    shared = yaml.safe_load(SHARED_POINTS.read_text())
    for name, (x, y) in shared.items():
        px, py = default_face.points_px[name]
        assert (px, py) == pytest.approx((x - 104, y - 8), abs=0.006)


def test_rest_frame(default_face):
    pm = default_face.points_mm()
    cl, cr = pm["corner_left"], pm["corner_right"]
    assert np.hypot(*(cr - cl)) == pytest.approx(REST_MOUTH_WIDTH_MM, abs=1e-9)
    assert cr[0] - cl[0] == pytest.approx(REST_MOUTH_WIDTH_MM, abs=1e-9)  # x axis along the corners
    assert cl[1] == pytest.approx(cr[1], abs=1e-9)
    mid = 0.5 * (pm["upper_inner"] + pm["lower_inner"])
    assert np.allclose(mid, 0.0, atol=1e-9)  # origin: mouth centre at rest
    assert pm["upper_outer"][1] > 0 > pm["lower_outer"][1] > pm["chin"][1]  # y up
    assert pm["chin"][1] == pytest.approx(-39.0, abs=3.0)


@given(st.lists(st.tuples(st.floats(-200, 200), st.floats(-200, 200)), min_size=1, max_size=20))
@settings(max_examples=100, deadline=None)
def test_mm_px_round_trip(points):
    face = load_face()
    p = np.array(points)
    assert np.allclose(face.px_to_mm(face.mm_to_px(p)), p, atol=1e-9)
    assert np.allclose(face.mm_to_px(face.px_to_mm(p)), p, atol=1e-9)


def test_frame_is_a_similarity_with_y_up(tmp_path):
    # Corners tilted: the x axis must follow corner_left -> corner_right.
    face = load_face(*write_face(tmp_path, GOOD_POINTS))
    e = face.mm_to_px([[1.0, 0.0], [0.0, 1.0]]) - face.mm_to_px([0.0, 0.0])
    d = np.subtract(GOOD_POINTS["corner_right"], GOOD_POINTS["corner_left"])
    assert np.allclose(e[0] / np.hypot(*e[0]), d / np.hypot(*d))
    assert np.hypot(*e[0]) == pytest.approx(np.hypot(*d) / 50.0)
    assert np.hypot(*e[1]) == pytest.approx(np.hypot(*d) / 50.0)
    assert e[0] @ e[1] == pytest.approx(0.0, abs=1e-12)
    # Model +y is up on screen (towards smaller image y), a right-handed frame.
    assert e[1][1] < 0
    assert e[0][0] * e[1][1] - e[0][1] * e[1][0] < 0  # in image (y-down) coordinates


def test_extra_points_are_kept(tmp_path):
    face = load_face(*write_face(tmp_path, GOOD_POINTS))
    assert face.points_px["nose_tip"] == (64.0, 35.0)


@pytest.mark.parametrize("width, height", [(640, 768), (160, 192), (400, 400), (1280, 720)])
@pytest.mark.parametrize("fit", ["contain", "cover"])
def test_scaled_keeps_the_mm_frame(default_face, width, height, fit):
    s = default_face.scaled(width, height, fit=fit)
    assert s.image.shape == (height, width, 3)
    ratio = s.px_per_mm / default_face.px_per_mm
    same_aspect = (width, height) in ((640, 768), (160, 192))
    if same_aspect:
        assert ratio == pytest.approx(width / 320)
    # Rounding the resized picture to whole pixels stretches it by < 1 px.
    tol = 1e-6 if same_aspect else 0.05
    for name in POINT_NAMES:
        assert np.allclose(s.points_mm()[name], default_face.points_mm()[name], atol=tol)


def test_scaled_contain_letterboxes_with_black(default_face):
    s = default_face.scaled(400, 300, fit="contain")  # wider than the portrait
    assert s.image[:, :5].max() == 0 and s.image[:, -5:].max() == 0
    assert s.px_per_mm == pytest.approx(default_face.px_per_mm * 300 / 384)


SCALED_BAD = [(0, 10), (10, -1), (10.5, 10), (True, 10)]


@pytest.mark.parametrize("width, height", SCALED_BAD)
def test_scaled_rejects_bad_sizes(default_face, width, height):
    with pytest.raises(InputError, match="output size"):
        default_face.scaled(width, height)


def _without(name):
    return {k: v for k, v in GOOD_POINTS.items() if k != name}


def _with(name, value):
    return {**GOOD_POINTS, name: value}


# (case id, points YAML, expected error, words the message must contain)
POINT_CASES = [
    ("missing chin", _without("chin"), DataFileError, ["'chin'", "face_points.yaml"]),
    ("missing corner", _without("corner_left"), DataFileError, ["'corner_left'", "face_points.yaml"]),
    ("non-numeric", _with("upper_inner", ["a", 3]), DataFileError, ["'upper_inner'", "['a', 3]"]),
    ("one coordinate", _with("lower_inner", [3.0]), DataFileError, ["'lower_inner'", "[x, y]"]),
    ("boolean", _with("chin", [True, 3.0]), DataFileError, ["'chin'"]),
    ("not finite", _with("chin", [float("nan"), 3.0]), DataFileError, ["'chin'", "finite"]),
    ("corners swapped", {**GOOD_POINTS, "corner_left": [90.0, 60.0], "corner_right": [40.0, 70.0]},
     DataFileError, ["corner_left", "smaller x"]),
    ("lips upside down", _with("upper_outer", [65.0, 90.0]), DataFileError, ["upper_outer", "lower_outer"]),
    ("inner lips crossed", _with("upper_inner", [65.5, 70.0]), DataFileError, ["upper_inner", "lower_inner"]),
    ("chin above lip", _with("chin", [67.0, 20.0]), DataFileError, ["chin"]),
    ("outside image", _with("chin", [67.0, 500.0]), DataFileError, ["'chin'", "outside", "face.png"]),
    ("not a mapping", "- 1\n- 2\n", DataFileError, ["face_points.yaml", "mapping"]),
    ("bad yaml", "corner_left: [1, 2\n", DataFileError, ["face_points.yaml", "YAML"]),
]


@pytest.mark.parametrize("case, points, error, words", POINT_CASES, ids=[c[0] for c in POINT_CASES])
def test_points_validation(tmp_path, case, points, error, words):
    img, pts = write_face(tmp_path, points)
    with pytest.raises(error) as info:
        load_face(img, pts)
    for w in words:
        assert w in str(info.value)


def test_missing_image_is_an_input_error_naming_it(tmp_path):
    _, pts = write_face(tmp_path, GOOD_POINTS, image=False)
    with pytest.raises(InputError, match="face.png"):
        load_face(tmp_path / "face.png", pts)


def test_non_image_file_is_an_input_error_naming_it(tmp_path):
    _, pts = write_face(tmp_path, GOOD_POINTS, image=False)
    bogus = tmp_path / "face.jpg"
    bogus.write_text("this is not a JPEG")
    with pytest.raises(InputError, match="face.jpg.*not a readable image"):
        load_face(bogus, pts)


def test_missing_points_file_is_an_input_error_naming_it(tmp_path):
    img, pts = write_face(tmp_path, GOOD_POINTS)
    os.remove(pts)
    with pytest.raises(InputError, match="face_points.yaml"):
        load_face(img)  # the default points path is <stem>_points.yaml


def test_points_without_image_is_an_input_error(tmp_path):
    _, pts = write_face(tmp_path, GOOD_POINTS, image=False)
    with pytest.raises(InputError, match="without an image"):
        load_face(None, pts)


def test_user_face_round_trip(tmp_path):
    img, pts = write_face(tmp_path, GOOD_POINTS)
    face = load_face(img)  # sibling points file found by name
    assert face.image.shape == (128, 120, 3)
    assert face.name == "face"
    d = np.subtract(GOOD_POINTS["corner_right"], GOOD_POINTS["corner_left"])
    assert face.px_per_mm == pytest.approx(np.hypot(*d) / 50.0)
