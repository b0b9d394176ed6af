"""examples/stream_recording.py: a recording recognised as if live, its phones streamed into the
Animator, postures printed as examples/stream_stdin.py prints them."""
from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import soundfile as sf

from synth.core.landmarks import POINT_NAMES
from synth.core.timeline import Timeline
from synth.output import video
from synth.stream.animator import Animator
from tests.scripts import load_script
from tests.shared_data import GRID_DIR, needs_shared

REPO = Path(__file__).resolve().parents[1]
EXAMPLE = REPO / "examples" / "stream_recording.py"
#: A fitting-set utterance (data/grid_s1/split.yaml): "bin blue at l six now".
UTTERANCE = "bbal6n"
FPS = 25


@pytest.fixture(scope="module")
def example():
    return load_script(EXAMPLE)


@pytest.fixture(scope="module")
def clip(tmp_path_factory) -> Path:
    """The first 1.4 s of the utterance ("bin blue ..."), at 16 kHz mono."""
    audio, rate = sf.read(str(GRID_DIR / "audio" / f"{UTTERANCE}.flac"), dtype="float32")
    path = tmp_path_factory.mktemp("rec") / "clip.wav"
    sf.write(str(path), audio[: int(1.4 * rate)], rate)
    return path


def _recognised(example, clip: Path) -> Timeline:
    """The phones the recogniser gives for the clip's blocks, as one timeline."""
    from synth.speech.recognize import RECOGNITION_RATE_HZ, LiveRecognizer
    rec = LiveRecognizer()
    phones = []
    for block, _ in example.live_blocks(clip, block_s=0.1, rate_hz=RECOGNITION_RATE_HZ, fast=True):
        phones += rec.feed(block)
    return Timeline(phones + rec.finish())


@needs_shared(f"grid_s1/audio/{UTTERANCE}.flac")
def test_the_recording_example_streams_the_batch_postures(example, clip):
    run = subprocess.run([sys.executable, str(EXAMPLE), str(clip), "--fast", "--fps", str(FPS)],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    rows = [json.loads(line) for line in run.stdout.splitlines()]
    timeline = _recognised(example, clip)
    n = video.video_frame_count(timeline.duration_s, fps=FPS)
    assert [r["time_s"] for r in rows] == [k / FPS for k in range(n)] and all(r["final"] for r in rows)
    # streamed with the look-ahead, the postures are those of the whole recognised timeline
    ref = Animator(timeline, grid_hz=FPS)
    for r in rows:
        p = ref.posture_at(r["time_s"])
        assert r["points_mm"] == {name: [float(x), float(y)] for name, (x, y) in zip(POINT_NAMES, p.points_mm)}
        assert r["phoneme"] == p.phoneme
    heard = {r["phoneme"] for r in rows}
    assert heard & {"B", "P", "M"} and heard - {"sil"}, heard     # "bin blue": a bilabial is heard
    aperture = [r["points_mm"]["upper_inner"][1] - r["points_mm"]["lower_inner"][1] for r in rows]
    assert max(aperture) - min(aperture) > 2.0                      # and the mouth moves


@needs_shared(f"grid_s1/audio/{UTTERANCE}.flac")
def test_blocks_arrive_at_the_recordings_pace_unless_fast(example, clip):
    duration_s = sf.info(str(clip)).frames / sf.info(str(clip)).samplerate
    for fast in (False, True):
        start = time.monotonic()
        arrivals = [(time.monotonic() - start, heard) for _, heard in
                    example.live_blocks(clip, block_s=0.2, rate_hz=16000, fast=fast)]
        assert arrivals[-1][1] == pytest.approx(duration_s, abs=1e-3)
        if fast:
            assert time.monotonic() - start < 0.5 * duration_s
        else:   # a block no earlier than its end on the recording's clock
            assert all(t >= heard - 0.01 for t, heard in arrivals)


def test_the_recording_example_reports_an_unreadable_file(example, tmp_path, capsys):
    bad = tmp_path / "take.wav"
    bad.write_text("not audio")
    assert example.main([str(bad), "--fast"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("stream_recording: error:") and "take.wav" in err, err


def test_the_recording_example_reports_no_speech(example, tmp_path, capsys):
    silent = tmp_path / "silent.wav"
    sf.write(str(silent), np.zeros(3 * 16000, np.float32), 16000)
    assert example.main([str(silent), "--fast"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("stream_recording: error: no speech") and err.count("\n") == 1, err
