"""``say --timing``: every timing format drives the video, at the imported times."""
from __future__ import annotations

import csv
from pathlib import Path

import av
import numpy as np
import pytest

import cli
from synth import formats
from synth.output.audio import read_audio
from synth.core.timeline import VOWELS

from shared_data import ALIGNED_DIR as ALIGNED, needs_shared

REPO = Path(__file__).resolve().parents[1]
FIXTURES = REPO / "tests" / "data" / "timing"


def _say(tmp_path, args):
    out = tmp_path / "out.mp4"
    track = tmp_path / "track.csv"
    code = cli.say_main([*args, "-o", str(out), "--track", str(track), "-q"])
    assert code == 0
    return out, list(csv.DictReader(track.open()))


def _check_track_follows(timeline, rows, fps=30.0):
    """The track has one row per frame k = 0, 1, ..., sampled at k / fps, and its phoneme is the
    imported phoneme at that instant."""
    assert [int(r["frame"]) for r in rows] == list(range(len(rows)))
    assert all(abs(float(r["time_s"]) - k / fps) <= 1e-6 for k, r in enumerate(rows))
    assert [r["phoneme"] for r in rows] == [timeline.phoneme_at(k / fps) for k in range(len(rows))]


@pytest.mark.parametrize("name", sorted(p.name for p in FIXTURES.iterdir() if p.name != "README.md"))
def test_each_format_drives_the_video(tmp_path, name):
    timeline = formats.read_timing(FIXTURES / name)
    _, rows = _say(tmp_path, ["--timing", str(FIXTURES / name), "--no-audio"])
    assert len(rows) == int(np.ceil(timeline.duration_s * 30 - 1e-9))
    _check_track_follows(timeline, rows)


@needs_shared("aligned_speech")
@pytest.mark.parametrize("grid,audio", [
    ("mfa_michael.TextGrid", "mfa_michael.flac"),
    ("arctic_a0009_phone.lab", "arctic_a0009.wav"),
    ("cold_corpus.TextGrid", "cold_corpus.wav"),
])
def test_real_alignments_with_their_audio(tmp_path, grid, audio):
    timeline = formats.read_timing(ALIGNED / grid)
    out, rows = _say(tmp_path, ["--timing", str(ALIGNED / grid), "--audio", str(ALIGNED / audio)])
    _check_track_follows(timeline, rows)
    samples, rate = read_audio(ALIGNED / audio)
    with av.open(str(out)) as c:
        v, a = c.streams.video[0], c.streams.audio[0]
        dv, da = float(v.duration * v.time_base), float(a.duration * a.time_base)
    # the video lasts as long as the audio
    assert abs(dv - samples.size / rate) <= 1 / 30 + 1e-6
    assert abs(dv - da) <= 1024 / 48000 + 1 / 30
    # the mouth follows the phones, at their imported times
    ap = np.array([float(r["upper_inner_y_mm"]) - float(r["lower_inner_y_mm"]) for r in rows])
    t = np.arange(len(rows)) / 30.0
    for p in timeline.phones:
        if p.phoneme in ("P", "B", "M"):
            # closed within the phone (or the frame after it: a 30 ms phone may hold no frame).
            # Every one reaches 0.0 mm but the 30 ms M at 11.34 s of cold_corpus, 0.36 mm
            # (its closure falls between two frames).
            assert ap[(t >= p.start_s) & (t < p.end_s + 1 / 30)].min() <= 0.4, p
        elif p.phoneme in VOWELS - {"ER"} and p.duration_s >= 0.06:
            # open: every vowel of two frames or more opens 3.7 mm or more (cold_corpus's 80 ms
            # AH before a B at 14.34 s), most 6-12 mm.  Not ER, whose fitted posture has the
            # lips together (inner aperture 0.0 mm): mfa_michael's closing 160 ms ER opens 0.85.
            assert ap[(t >= p.start_s) & (t < p.end_s)].max() >= 3.0, p


def test_output_named_after_the_timing_file(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert cli.say_main(["--timing", str(FIXTURES / "hello_us1.pho"), "--no-audio", "-q"]) == 0
    assert (tmp_path / "hello_us1.mp4").exists()


@needs_shared("aligned_speech")
def test_length_mismatch_warns(tmp_path, caplog):
    with caplog.at_level("WARNING"):
        _say(tmp_path, ["--timing", str(FIXTURES / "hello_us1.pho"), "--audio", str(ALIGNED / "arctic_a0009.wav")])
    assert any("lasts" in r.getMessage() for r in caplog.records)


def test_export_timeline_round_trips(tmp_path):
    exported = tmp_path / "t.json"
    out = tmp_path / "o.mp4"
    assert cli.say_main(["up", "-o", str(out), "--export-timeline", str(exported), "--fps", "10", "-q"]) == 0
    back = formats.read_timing(exported)
    assert [p.phoneme for p in back.phones if p.phoneme != "sil"] == ["AH", "P"]


@pytest.mark.parametrize("args,message", [
    (["--timing", "missing.TextGrid"], "missing.TextGrid"),
    (["--timing", str(FIXTURES / "hello_us1.pho"), "--audio", "missing.wav"], "missing.wav"),
    # --audio without --timing lip-syncs the recording (tests/test_say_audio.py): a missing one is named
    (["--audio", "missing.wav", "hello"], "missing.wav"),
])
def test_timing_errors(tmp_path, capsys, args, message):
    code = cli.say_main([*args, "-o", str(tmp_path / "o.mp4"), "-q"])
    assert code == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "o.mp4").exists()
