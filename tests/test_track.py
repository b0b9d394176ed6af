"""The posture track's writers: json.dumps' text written a frame at a time, in constant memory."""
from __future__ import annotations

import json
import tracemalloc

import numpy as np
import pytest

from synth.core.landmarks import POINT_NAMES
from synth.output.track import CONTOUR_ROWS, TrackRecorder

CONTROLS = ("risorius", "orbicularis_marginalis", "jaw_mm")


def _recorder(n_frames: int, *, with_contour: bool, seed: int = 0, controls: bool = True) -> TrackRecorder:
    rng = np.random.default_rng(seed)
    rec = TrackRecorder(30.0, CONTROLS, with_contour=with_contour)
    for k in range(n_frames):
        mm = rng.normal(0.0, 5.0, (len(POINT_NAMES), 2))
        rec.add(frame=k, time_s=k / 30.0, phoneme=str(rng.choice(["sil", "AA", "P"])), points_mm=mm,
                points_px=100.0 + 4.0 * mm, controls=rng.uniform(0.0, 1.0, len(CONTROLS)) if controls else None,
                contour_mm={row: rng.normal(0.0, 5.0, (11, 2)) for row in CONTOUR_ROWS})
    return rec


@pytest.mark.parametrize("n_frames", [0, 1, 3])
@pytest.mark.parametrize("with_contour", [False, True])
def test_json_track_is_json_dumps_indent_1_of_the_frames(n_frames, with_contour, tmp_path):
    rec = _recorder(n_frames, with_contour=with_contour)
    text = rec.to_json()
    doc = json.loads(text)
    # the streamed text is exactly json.dumps(document, indent=1) (floats round-trip)
    assert text == json.dumps(doc, indent=1)
    assert [f["frame"] for f in doc["frames"]] == list(range(n_frames))
    for i, frame in enumerate(doc["frames"]):
        np.testing.assert_allclose([frame["points_mm"][p] for p in POINT_NAMES], rec.points_mm[i], atol=1e-6)
        np.testing.assert_allclose([frame["controls"][c] for c in CONTROLS], rec.controls[i], atol=1e-6)
        assert ("contour_mm" in frame) == with_contour
    assert doc["contour_names"] == (list(CONTOUR_ROWS) if with_contour and n_frames else [])
    rec.write(tmp_path / "t.json")
    assert (tmp_path / "t.json").read_text(encoding="utf-8") == text


def test_a_track_without_controls_streams_null_and_empty_columns(tmp_path):
    """The keyframe model's track: JSON "controls": null, CSV u_ columns empty."""
    rec = _recorder(2, with_contour=False, controls=False)
    text = rec.to_json()
    doc = json.loads(text)
    assert text == json.dumps(doc, indent=1)
    assert [f["controls"] for f in doc["frames"]] == [None, None]
    rec.write(tmp_path / "t.csv")
    rows = (tmp_path / "t.csv").read_text(encoding="utf-8").splitlines()[1:]
    assert all(row.endswith("," * len(CONTROLS)) for row in rows)


def test_csv_track_file_is_to_csv(tmp_path):
    rec = _recorder(4, with_contour=False)
    rec.write(tmp_path / "t.csv")
    text = (tmp_path / "t.csv").read_text(encoding="utf-8")
    assert text == rec.to_csv()
    lines = text.splitlines()
    assert lines[0].split(",") == rec.header() and len(lines) == 5


def test_writing_a_json_track_takes_constant_memory(tmp_path):
    """300 frames: the writer's allocations (tracemalloc) stay under 1 MB, one frame's worth and
    the buffers.  Building the whole JSON document first took 28 KB a frame (8 MB here, 1 GB
    for 20 minutes at 30 fps)."""
    n = 300
    rec = _recorder(n, with_contour=True)
    tracemalloc.start()
    try:
        base = tracemalloc.get_traced_memory()[0]
        rec.write(tmp_path / "t.json")
        peak = tracemalloc.get_traced_memory()[1] - base
    finally:
        tracemalloc.stop()
    assert peak < 2**20, peak / 1e6
