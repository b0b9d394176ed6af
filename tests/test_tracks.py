"""Tests for synth/fitting/{tracks,model_frame,rest,word_alignment}.py and the mouth measures: transforms, alignments, tracks."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from synth.core import landmarks as L
from synth.fitting import model_frame as MF
from synth.fitting import tracks as T
from synth.fitting import word_alignment as W
from synth.core.errors import DataFileError, InputError, TimingFormatError

from shared_data import GRID_DIR as GRID, needs_shared

DATA = Path(__file__).resolve().parent / "data" / "tracks"

HYP = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


# --------------------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------------------


def rot(a: float) -> np.ndarray:
    return np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])


def grid_arrays(path: Path):
    """Raw arrays of a GRID CSV: times (F,), detected (F,), lip (F,7,2), head (F,5,2)."""
    a = np.genfromtxt(path, delimiter=",", skip_header=1)
    return a[:, 1], a[:, 2], a[:, 3:17].reshape(-1, 7, 2), a[:, 17:27].reshape(-1, 5, 2)


def write_grid(path: Path, times, detected, lip, head=None, *, fmt="%.12f") -> Path:
    """Write a GRID-format track (empty cells where a value is NaN)."""
    names = list(L.POINT_NAMES) + (list(MF.HEAD_POINT_NAMES) if head is not None else [])
    cols = ["frame", "time_s", "detected"] + [f"{n}_{ax}" for n in names for ax in "xy"]
    pts = lip if head is None else np.concatenate([lip, head], axis=1)
    lines = [",".join(cols)]
    for f in range(len(times)):
        vals = ["" if not np.isfinite(v) else fmt % v for v in pts[f].ravel()]
        lines.append(",".join([str(f), "%.3f" % times[f], str(int(detected[f]))] + vals))
    path.write_text("\n".join(lines) + "\n")
    return path


def write_mm(path: Path, times, phonemes, points_mm, points_px=None, controls=None) -> Path:
    cols = ["frame", "time_s", "phoneme"]
    for n in L.POINT_NAMES:
        cols += [f"{n}_x_mm", f"{n}_y_mm", f"{n}_x_px", f"{n}_y_px"]
    controls = controls or {}
    cols += [f"u_{k}" for k in controls]
    lines = [",".join(cols)]
    for f in range(len(times)):
        row = [str(f), "%.3f" % times[f], phonemes[f]]
        for i in range(7):
            for v in (*points_mm[f, i], *(points_px[f, i] if points_px is not None else (np.nan, np.nan))):
                row.append("" if not np.isfinite(v) else "%.9f" % v)
        row += ["%.6f" % controls[k][f] for k in controls]
        lines.append(",".join(row))
    path.write_text("\r\n".join(lines) + "\r\n")
    return path


@pytest.fixture(scope="module")
def bbaf2n() -> T.LipTrack:
    return T.read_track(DATA / "bbaf2n.csv")


# --------------------------------------------------------------------------------------
# similarity transforms
# --------------------------------------------------------------------------------------


@HYP
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(3, 30),
    scale=st.floats(0.05, 20.0),
    angle=st.floats(-math.pi, math.pi),
    tx=st.floats(-200, 200),
    ty=st.floats(-200, 200),
)
def test_similarity_transform_recovers_a_known_transform(seed, n, scale, angle, tx, ty):
    rng = np.random.default_rng(seed)
    src = rng.normal(0.0, 10.0, size=(n, 2)) + rng.uniform(-50, 50, size=2)
    t = np.array([tx, ty])
    dst = MF.apply_similarity(src, scale=scale, rotation=rot(angle), translation=t)
    s_hat, r_hat, t_hat = MF.similarity_transform(src, dst)
    assert abs(s_hat - scale) < 1e-9 * max(1.0, scale)
    np.testing.assert_allclose(r_hat, rot(angle), atol=1e-9)
    np.testing.assert_allclose(t_hat, t, atol=1e-9)
    np.testing.assert_allclose(MF.apply_similarity(src, scale=s_hat, rotation=r_hat, translation=t_hat), dst, atol=1e-9)


def test_similarity_transform_weights_ignore_an_outlier():
    rng = np.random.default_rng(1)
    src = rng.normal(size=(6, 2))
    dst = MF.apply_similarity(src, scale=2.0, rotation=rot(0.3), translation=np.array([1.0, -2.0]))
    dst[5] += 40.0  # a gross outlier, weighted out
    s, r, t = MF.similarity_transform(src, dst, weights=np.array([1, 1, 1, 1, 1, 0.0]))
    assert s == pytest.approx(2.0, abs=1e-12)
    np.testing.assert_allclose(r, rot(0.3), atol=1e-12)
    unweighted = MF.similarity_transform(src, dst)
    assert abs(unweighted[0] - 2.0) > 1e-3  # the outlier does matter without the weights


def test_similarity_transform_never_reflects():
    src = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 2.0], [3.0, 1.0]])
    mirrored = src * [-1.0, 1.0]
    _, r, _ = MF.similarity_transform(src, mirrored)
    assert np.linalg.det(r) == pytest.approx(1.0)


@pytest.mark.parametrize(
    "src, dst, weights",
    [
        (np.zeros((3, 2)) + 1.0, np.ones((3, 2)), None),  # coincident src
        (np.ones((1, 2)), np.ones((1, 2)), None),  # one point
        (np.ones((3, 2)), np.ones((4, 2)), None),  # shapes differ
        (np.ones(4), np.ones(4), None),  # not (N, d)
        (np.array([[0, 0], [1, np.nan], [2, 2.0]]), np.ones((3, 2)), None),  # NaN
        (np.eye(2), np.eye(2), np.array([1.0, 0.0])),  # one non-zero weight
        (np.eye(2), np.eye(2), np.array([1.0, -1.0])),  # negative weight
        (np.eye(2), np.eye(2), np.array([1.0, 1.0, 1.0])),  # wrong length
    ],
)
def test_similarity_transform_rejects_bad_input(src, dst, weights):
    with pytest.raises(InputError):
        MF.similarity_transform(src, dst, weights=weights)


def test_apply_similarity_checks_shapes():
    with pytest.raises(InputError, match="rotation"):
        MF.apply_similarity(np.zeros((4, 2)), scale=1.0, rotation=np.eye(3), translation=np.zeros(2))


# --------------------------------------------------------------------------------------
# word alignments
# --------------------------------------------------------------------------------------


def test_alignment_seconds_and_raw_units_agree():
    secs = W.read_word_alignment(DATA / "bbaf2n.align")
    raw = W.read_word_alignment(DATA / "bbaf2n_raw.align")  # CRLF, 1/1000 frame
    assert [w for *_, w in secs] == ["sil", "bin", "blue", "at", "f", "two", "now", "sil"]
    assert [w for *_, w in raw] == [w for *_, w in secs]
    np.testing.assert_allclose([(s, e) for s, e, _ in raw], [(s, e) for s, e, _ in secs], atol=1e-12)
    assert secs[1] == (0.95, 1.18, "bin")
    assert W.speech_span_s(secs) == (0.95, 2.12)


@HYP
@given(
    durations=st.lists(st.integers(1, 3000), min_size=1, max_size=12),
    words=st.data(),
    raw=st.booleans(),
    newline=st.sampled_from(["\n", "\r\n"]),
    blank_lines=st.booleans(),
)
def test_alignment_parser_round_trip(tmp_path, durations, words, raw, newline, blank_lines):
    # Times on the 1/1000-frame grid (multiples of 40 us) so both units are exact.
    ends = np.cumsum(durations) * 250
    starts = np.concatenate([[0], ends[:-1]])
    names = words.draw(st.lists(st.from_regex(r"[a-z]{1,7}", fullmatch=True), min_size=len(ends), max_size=len(ends)))
    if raw and ends[-1] <= 1000:
        raw = False  # raw files with every value <= 1000 read as seconds (documented ambiguity)
    lines = []
    for s, e, w in zip(starts, ends, names):
        lines.append(f"{s} {e} {w}" if raw else f"{s / 25000:.5f} {e / 25000:.5f} {w}")
        if blank_lines:
            lines.append("   ")
    path = tmp_path / "x.align"
    path.write_bytes(newline.join(lines).encode() + newline.encode())
    got = W.read_word_alignment(path)
    assert [w for *_, w in got] == names
    np.testing.assert_allclose([s for s, _, _ in got], starts / 25000, atol=1e-9)
    np.testing.assert_allclose([e for _, e, _ in got], ends / 25000, atol=1e-9)


@pytest.mark.parametrize(
    "text, match",
    [
        ("", "no alignment entries"),
        ("0.0 0.5\n", "2 fields"),
        ("0.0 0.5 sil extra\n", "4 fields"),
        ("0.0 abc sil\n", "not numbers"),
        ("0.5 0.2 sil\n", "invalid"),
        ("-0.1 0.2 sil\n", "invalid"),
        ("0.0 0.5 sil\n0.3 0.9 bin\n", "starts at 0.300 s before"),
        ("0 nan sil\n", "invalid"),
    ],
)
def test_alignment_parser_rejects_bad_files(tmp_path, text, match):
    path = tmp_path / "bad.align"
    path.write_text(text)
    with pytest.raises(TimingFormatError, match=match):
        W.read_word_alignment(path)


def test_alignment_missing_file_is_an_input_error(tmp_path):
    with pytest.raises(InputError, match="cannot read word alignment"):
        W.read_word_alignment(tmp_path / "nope.align")


# --------------------------------------------------------------------------------------
# GRID pixel tracks
# --------------------------------------------------------------------------------------


def test_rest_pose_defines_the_frame(bbaf2n):
    rest = bbaf2n.rest_mm
    assert L.width_mm(rest) == pytest.approx(T.REST_WIDTH_MM, abs=1e-9)
    np.testing.assert_allclose(0.5 * (rest[L.UPPER_INNER] + rest[L.LOWER_INNER]), [0.0, 0.0], atol=1e-9)
    assert rest[L.CORNER_LEFT, L.Y] == pytest.approx(rest[L.CORNER_RIGHT, L.Y], abs=1e-9)
    # y is up and sides are image sides
    assert rest[L.CORNER_LEFT, L.X] < 0 < rest[L.CORNER_RIGHT, L.X]
    assert rest[L.UPPER_OUTER, L.Y] > 0 > rest[L.LOWER_OUTER, L.Y] > rest[L.CHIN, L.Y]
    assert bbaf2n.px_per_mm == pytest.approx(bbaf2n.rest_width_px / 50.0)
    # the per-frame median over the rest frames is close to the rest pose (lips still)
    np.testing.assert_allclose(np.median(bbaf2n.points_mm[bbaf2n.rest_frames], axis=0), rest, atol=0.5)


def test_track_shapes_and_metadata(bbaf2n):
    assert bbaf2n.format == "grid_px"
    assert bbaf2n.points_mm.shape == (75, 7, 2) and bbaf2n.valid.all()
    assert bbaf2n.point_names == L.POINT_NAMES
    assert bbaf2n.fps == 25.0
    np.testing.assert_allclose(bbaf2n.times_s, np.arange(75) / 25.0)
    assert bbaf2n.words[1] == (0.95, 1.18, "bin")  # the sibling .align was found
    assert not bbaf2n.points_mm.flags.writeable
    with pytest.raises(AttributeError):
        bbaf2n.fps = 30.0  # frozen


def test_undetected_frames_are_nan_and_never_rest():
    track = T.read_track(DATA / "bbizzn.csv", rest_from="leading")
    assert not track.valid[:12].any() and track.valid[12:].all()
    assert np.isnan(track.points_mm[:12]).all() and np.isfinite(track.points_mm[12:]).all()
    assert np.isnan(track.px_to_mm[:12]).all()
    # the leading silence (0-0.65 s, guard 0.3 s) has no valid frame: falls back to the trailing one
    assert track.rest_source == "trailing_silence"
    assert track.rest_frames.min() >= 12
    first = T.read_track(DATA / "bbizzn.csv", align=False)
    assert first.rest_source == "first_frames"
    np.testing.assert_array_equal(first.rest_frames, np.arange(12, 22))


@pytest.mark.parametrize(
    "kwargs, source, check",
    [
        ({}, "trailing_silence", lambda t: (t >= 2.12 + 0.12 - 1e-9).all()),
        ({"rest_from": "leading"}, "leading_silence", lambda t: (t < 0.95 - 0.3).all()),
        ({"rest_from": "leading", "onset_guard_s": 0.1}, "leading_silence", lambda t: (t < 0.85).all() and t.max() > 0.6),
        ({"rest_from": "both"}, "both_silences", lambda t: t.min() < 0.65 and t.max() > 2.24),
        ({"align": False}, "first_frames", lambda t: np.allclose(t, np.arange(10) / 25)),
        ({"rest_frames": 4}, "first_frames", lambda t: np.allclose(t, np.arange(4) / 25)),
        ({"rest_frames": [70, 3, 3, -1]}, "explicit", lambda t: np.allclose(t, [0.12, 2.8, 2.96])),
    ],
)
def test_rest_frame_choice(kwargs, source, check):
    track = T.read_track(DATA / "bbaf2n.csv", **kwargs)
    assert track.rest_source == source
    assert check(track.times_s[track.rest_frames])
    assert L.width_mm(track.rest_mm) == pytest.approx(50.0, abs=1e-9)


def test_alignment_given_explicitly_or_in_raw_units_is_the_same(bbaf2n):
    for align in (DATA / "bbaf2n.align", DATA / "bbaf2n_raw.align", W.read_word_alignment(DATA / "bbaf2n.align")):
        track = T.read_track(DATA / "bbaf2n.csv", align=align)
        np.testing.assert_array_equal(track.rest_frames, bbaf2n.rest_frames)
        np.testing.assert_allclose(track.points_mm, bbaf2n.points_mm, atol=1e-12)


def test_px_mm_maps_round_trip(bbaf2n):
    # px_to_mm applied to the raw pixels gives points_mm; mm_to_px inverts it
    px = bbaf2n.points_px
    homog = np.concatenate([px, np.ones(px.shape[:2] + (1,))], axis=2)
    mm = np.einsum("fij,fpj->fpi", bbaf2n.px_to_mm, homog)[..., :2]
    np.testing.assert_allclose(mm, bbaf2n.points_mm, atol=1e-9)
    np.testing.assert_allclose(bbaf2n.mm_to_px(bbaf2n.points_mm), px, atol=1e-9)
    with pytest.raises(InputError, match="shape"):
        bbaf2n.mm_to_px(bbaf2n.points_mm[:3])


def _head_motion(rng, n_frames, amount):
    """Smooth per-frame similarity (like a head moving), plus per-frame jitter."""
    t = np.linspace(0, 1, n_frames)
    angle = amount * (0.3 * np.sin(2 * np.pi * t * rng.uniform(0.5, 2)) + 0.05 * rng.normal(size=n_frames))
    scale = np.exp(amount * (0.2 * np.cos(2 * np.pi * t * rng.uniform(0.5, 2)) + 0.02 * rng.normal(size=n_frames)))
    shift = rng.uniform(-60, 60, size=2) + amount * rng.normal(0, 8, size=(n_frames, 2)).cumsum(axis=0)
    return angle, scale, shift


def _move(points, angle, scale, shift, centre=np.array([180.0, 144.0])):
    out = np.empty_like(points)
    for f in range(points.shape[0]):
        out[f] = MF.apply_similarity(points[f] - centre, scale=scale[f], rotation=rot(angle[f]), translation=centre + shift[f])
    return out


@HYP
@given(seed=st.integers(0, 2**32 - 1), amount=st.floats(0.0, 1.5), name=st.sampled_from(["bbaf2n", "bbizzn"]))
def test_normalised_track_is_invariant_to_per_frame_similarity(tmp_path, seed, amount, name):
    rng = np.random.default_rng(seed)
    times, detected, lip, head = grid_arrays(DATA / f"{name}.csv")
    angle, scale, shift = _head_motion(rng, len(times), amount)
    moved = tmp_path / f"{name}.csv"
    write_grid(moved, times, detected, _move(lip, angle, scale, shift), _move(head, angle, scale, shift))
    align = DATA / f"{name}.align"
    ref = T.read_track(DATA / f"{name}.csv", align=align)
    got = T.read_track(moved, align=align)
    np.testing.assert_array_equal(got.valid, ref.valid)
    np.testing.assert_array_equal(got.rest_frames, ref.rest_frames)
    np.testing.assert_allclose(got.points_mm, ref.points_mm, atol=1e-6, equal_nan=True)
    np.testing.assert_allclose(got.rest_mm, ref.rest_mm, atol=1e-6)
    # the residual, measured at the reference scale, is unchanged up to the reference scale ratio
    ratio = got.head_motion.reference_px.std() / ref.head_motion.reference_px.std()
    np.testing.assert_allclose(got.head_motion.residual_rms_px, ref.head_motion.residual_rms_px * ratio, atol=1e-6, equal_nan=True)


def test_rigid_mouth_on_a_moving_head_becomes_still(tmp_path):
    # Lips and head points fixed relative to each other, the whole face moving:
    # after stabilisation every frame equals the rest pose.
    rng = np.random.default_rng(7)
    _, _, lip, head = grid_arrays(DATA / "bbaf2n.csv")
    n = 40
    angle, scale, shift = _head_motion(rng, n, 1.0)
    lip_f = _move(np.repeat(lip[:1], n, axis=0), angle, scale, shift)
    head_f = _move(np.repeat(head[:1], n, axis=0), angle, scale, shift)
    path = write_grid(tmp_path / "rigid.csv", np.arange(n) / 25, np.ones(n), lip_f, head_f)
    track = T.read_track(path)
    assert track.rest_source == "first_frames"
    np.testing.assert_allclose(track.points_mm, np.broadcast_to(track.rest_mm, track.points_mm.shape), atol=1e-9)
    assert np.nanmax(track.head_motion.residual_rms_px) < 1e-9
    assert np.nanmax(track.head_motion.displacement_rms_px) > 5.0  # the head really moved
    # Without head points the same motion stays in the track.
    no_head = T.read_track(write_grid(tmp_path / "nohead.csv", np.arange(n) / 25, np.ones(n), lip_f))
    assert no_head.head_motion is None
    assert np.ptp(L.width_mm(no_head.points_mm)) > 1.0


def test_track_without_head_points_is_only_normalised(tmp_path):
    times, detected, lip, _ = grid_arrays(DATA / "bbaf2n.csv")
    track = T.read_track(write_grid(tmp_path / "lips.csv", times, detected, lip), align=DATA / "bbaf2n.align")
    rest_px = np.median(lip[track.rest_frames] * [1, -1], axis=0)
    scale = 50.0 / np.hypot(*(rest_px[L.CORNER_RIGHT] - rest_px[L.CORNER_LEFT]))
    # distances are the pixel distances times the one scale
    np.testing.assert_allclose(L.inner_aperture_mm(track.points_mm), L.inner_aperture_mm(lip) * scale, atol=1e-9)
    assert track.rest_width_px == pytest.approx(50.0 / scale)


@HYP
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(4, 40), missing=st.floats(0.0, 0.5))
def test_pixel_parser_round_trip(tmp_path, seed, n, missing):
    rng = np.random.default_rng(seed)
    lip = rng.normal(0, 3, size=(n, 7, 2)) + np.array(
        [[140, 219], [178, 218], [160, 215], [160, 228], [160, 220], [160, 221], [161, 251]], float
    )
    detected = rng.random(n) >= missing
    detected[:3] = True  # enough rest frames
    lip[~detected] = np.nan
    path = write_grid(tmp_path / "t.csv", np.arange(n) / 25, detected, lip, fmt="%.3f")
    track = T.read_track(path, rest_frames=3)
    np.testing.assert_array_equal(track.valid, detected)
    np.testing.assert_allclose(track.points_px, np.round(lip, 3), equal_nan=True)
    assert np.isfinite(track.points_mm[detected]).all() and np.isnan(track.points_mm[~detected]).all()


def test_detected_zero_wins_over_present_values(tmp_path):
    times, detected, lip, head = grid_arrays(DATA / "bbaf2n.csv")
    detected = detected.copy()
    detected[30] = 0
    track = T.read_track(write_grid(tmp_path / "d.csv", times, detected, lip, head))
    assert not track.valid[30] and np.isnan(track.points_mm[30]).all()


def _bad(tmp_path, text):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    return path


GOOD_HEADER = "frame,time_s,detected," + ",".join(f"{n}_{a}" for n in L.POINT_NAMES for a in "xy")


def good_row(frame: int) -> str:
    return ",".join([str(frame), "%.3f" % (frame / 25), "1"] + ["1.0", "2.0", "9.0", "2.0"] + ["5.0"] * 10)


GOOD_ROWS = good_row(0) + "\n" + good_row(1) + "\n"


@pytest.mark.parametrize(
    "text, error, match",
    [
        ("", DataFileError, "empty"),
        (GOOD_HEADER + "\n", DataFileError, "no frame rows"),
        ("frame,time_s,a_x,a_y\n0,0,1,2\n1,0.04,1,2\n", DataFileError, "neither"),
        (GOOD_HEADER.replace("frame,", "", 1) + "\n" + GOOD_ROWS, DataFileError, "no 'frame' column"),
        (GOOD_HEADER + "\n" + good_row(0) + "\n", DataFileError, "at least 2"),
        (GOOD_HEADER + "\n" + GOOD_ROWS + good_row(2).replace("2.0", "x", 1) + "\n", DataFileError, "not a number"),
        (GOOD_HEADER + "\n" + GOOD_ROWS + good_row(2) + ",7\n", DataFileError, "18 fields"),
        (GOOD_HEADER + "\n" + GOOD_ROWS + good_row(1) + "\n", DataFileError, "strictly increasing"),
        (GOOD_HEADER + "\n" + good_row(0).replace(",1,", ",0,", 1) + "\n" + "1,0.040,0" + "," * 14 + "\n",
         DataFileError, "no valid frame"),
        (GOOD_HEADER + "\n" + GOOD_ROWS, None, None),  # the good file itself reads
    ],
)
def test_read_track_rejects_bad_files(tmp_path, text, error, match):
    if error is None:
        assert T.read_track(_bad(tmp_path, text), align=False).valid.all()
        return
    with pytest.raises(error, match=match):
        T.read_track(_bad(tmp_path, text), align=False)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"rest_from": "middle"}, "rest_from"),
        ({"onset_guard_s": -0.1}, "onset_guard_s"),
        ({"offset_guard_s": float("nan")}, "offset_guard_s"),
        ({"rest_frames": 0}, "rest_frames=0"),
        ({"rest_frames": [75]}, "outside"),
        ({"rest_frames": "abc"}, "rest_frames"),
        ({"rest_frames": True}, "rest_frames"),
        ({"align": [(0, 1)]}, "align="),
    ],
)
def test_read_track_rejects_bad_options(kwargs, match):
    with pytest.raises(InputError, match=match):
        T.read_track(DATA / "bbaf2n.csv", **kwargs)


def test_read_track_missing_file(tmp_path):
    with pytest.raises(InputError, match="cannot read track"):
        T.read_track(tmp_path / "none.csv")
    with pytest.raises(InputError, match="does not exist"):
        T.read_track(DATA / "musclemouth_small.csv", align=True)


# --------------------------------------------------------------------------------------
# musclemouth mm tracks
# --------------------------------------------------------------------------------------


def test_musclemouth_fixture():
    track = T.read_track(DATA / "musclemouth_small.csv")
    assert track.format == "musclemouth_mm"
    np.testing.assert_array_equal(track.valid, [True, True, True, True, False, True])
    assert np.isnan(track.points_mm[4]).all()
    assert track.phonemes == ("sil", "sil", "AA", "AA", "M", "sil")
    assert list(track.controls) == ["jaw", "orbicularis"]
    np.testing.assert_allclose(track.controls["jaw"], [0, 0, 0.6, 0.8, 0, 0])
    np.testing.assert_allclose(L.inner_aperture_mm(track.points_mm[:4]), [0, 0, 7, 10.5])
    assert track.px_per_mm == pytest.approx(2.0)
    assert track.rest_width_px == pytest.approx(100.0)
    assert track.px_to_mm is None
    with pytest.raises(InputError, match="no px<->mm"):
        track.mm_to_px(track.points_mm)


def test_musclemouth_round_trip_of_a_normalised_grid_track(tmp_path, bbaf2n):
    n = bbaf2n.n_frames
    phonemes = ["sil" if t < 0.95 or t >= 2.12 else "AA" for t in bbaf2n.times_s]
    controls = {"jaw": np.linspace(0, 1, n), "lip_round": np.sin(np.arange(n))}
    path = write_mm(tmp_path / "ours.csv", bbaf2n.times_s, phonemes, bbaf2n.points_mm, bbaf2n.points_px, controls)
    track = T.read_track(path)
    np.testing.assert_allclose(track.points_mm, bbaf2n.points_mm, atol=1e-8)
    np.testing.assert_allclose(track.points_px, bbaf2n.points_px, atol=1e-8)
    assert track.phonemes == tuple(phonemes)
    np.testing.assert_allclose(track.controls["lip_round"], controls["lip_round"], atol=1e-6)
    # rest frames come from the phoneme column's trailing 'sil' run when no .align is beside it
    assert track.rest_source == "trailing_silence"
    np.testing.assert_array_equal(track.rest_frames, bbaf2n.rest_frames)
    assert track.px_per_mm == pytest.approx(bbaf2n.px_per_mm, rel=0.02)
    assert not track.controls["jaw"].flags.writeable


# --------------------------------------------------------------------------------------
# mouth measures
# --------------------------------------------------------------------------------------

POSE = np.array(
    [[-24.0, 1.0], [26.0, 3.0], [0.5, 7.0], [0.0, -12.0], [0.0, 2.0], [0.0, -4.0], [1.0, -40.0]]
)


@pytest.mark.parametrize(
    "fn, expected",
    [
        (L.inner_aperture_mm, 6.0),
        (L.outer_aperture_mm, math.hypot(0.5, 19.0)),
        (L.width_mm, math.hypot(50.0, 2.0)),
        (L.upper_lip_y_mm, 7.0),
        (L.lower_lip_y_mm, -12.0),
        (L.chin_y_mm, -40.0),
        (L.corner_y_mm, 2.0),
        (L.upper_lip_thickness_mm, 5.0),
        (L.lower_lip_thickness_mm, 8.0),
    ],
)
def test_mouth_measures_on_a_known_pose(fn, expected):
    assert fn(POSE) == pytest.approx(expected)
    stacked = np.stack([POSE, POSE + [3.0, 0.0], np.full((7, 2), np.nan)])
    out = fn(stacked)
    assert out.shape == (3,)
    assert out[0] == pytest.approx(expected) and out[1] == pytest.approx(expected) and np.isnan(out[2])
    assert L.mouth_measures(POSE)[fn.__name__] == pytest.approx(expected)


@pytest.mark.parametrize("shape", [(7,), (6, 2), (3, 7, 3), ()])
def test_mouth_measures_reject_wrong_shapes(shape):
    with pytest.raises(InputError, match=r"\(\.\.\., 7, 2\)"):
        L.inner_aperture_mm(np.zeros(shape))


@HYP
@given(angle=st.floats(-math.pi, math.pi), dx=st.floats(-100, 100), dy=st.floats(-100, 100))
def test_distance_measures_ignore_rigid_motion(angle, dx, dy):
    moved = MF.apply_similarity(POSE, scale=1.0, rotation=rot(angle), translation=np.array([dx, dy]))
    for fn in (L.inner_aperture_mm, L.outer_aperture_mm, L.width_mm):
        assert fn(moved) == pytest.approx(fn(POSE), abs=1e-9)


# --------------------------------------------------------------------------------------
# the real GRID s1 tracks
# --------------------------------------------------------------------------------------

BILABIAL_WORDS = {"bin", "blue", "place", "please", "by"}


@needs_shared("grid_s1/tracks")
def test_real_grid_tracks_are_plausible():
    files = sorted((GRID / "tracks").glob("*.csv"))[::12]  # 20 of the 240 utterances
    assert len(files) == 20
    rest_apertures, speaking, ratios = [], [], []
    for path in files:
        track = T.read_track(path)
        assert track.words is not None and track.rest_source == "trailing_silence"
        assert L.width_mm(track.rest_mm) == pytest.approx(50.0, abs=1e-9)
        assert 30.0 < track.rest_width_px < 50.0  # GRID README: median mouth width 38.4 px
        assert np.nanmedian(track.head_motion.residual_rms_px) < 1.0
        rest_apertures.append(float(L.inner_aperture_mm(track.rest_mm)))
        aperture = L.inner_aperture_mm(track.points_mm)
        t = track.times_s
        in_speech = np.zeros(track.n_frames, bool)
        for start, end, word in track.words:
            if word not in W.SILENCE_WORDS:
                in_speech |= (t >= start) & (t < end)
        median = float(np.nanmedian(aperture[in_speech & track.valid]))
        speaking.append(median)
        for start, _, word in track.words:
            near = track.valid & (np.abs(t - start) <= 0.08 + 1e-9)
            if word in BILABIAL_WORDS and near.any():
                ratios.append(aperture[near].min() / median)
    rest_apertures = np.array(rest_apertures)
    assert np.mean(rest_apertures < 1.5) >= 0.9
    # GRID README: 5.0 px of a 38.4 px mouth = 6.5 mm median speaking aperture
    assert 4.5 < np.median(speaking) < 8.5
    assert len(ratios) >= 20
    assert np.mean(np.array(ratios) < 0.2) > 0.9
