"""bench/long_recording.py builds its long recording from GRID s1, in the folder it is given."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import soundfile as sf

from tests.scripts import load_script
from tests.shared_data import GRID_DIR, needs_shared

REPO = Path(__file__).resolve().parents[1]


def _bench():
    return load_script(REPO / "bench" / "long_recording.py")


@needs_shared("grid_s1/index.csv", "grid_s1/audio")
def test_the_long_recording_is_the_utterances_in_order_repeated(tmp_path):
    bench = _bench()
    wav, txt, duration_s = bench.build(tmp_path, n_utterances=3, repeat=2)
    assert wav.parent == tmp_path == txt.parent
    first = bench.utterances()[:3]
    parts = [sf.read(str(GRID_DIR / "audio" / f"{uid}.flac"), dtype="float32")[0] for uid, _ in first]
    built, rate = sf.read(str(wav), dtype="float32")
    assert rate == bench.RATE_HZ and duration_s == built.size / rate
    np.testing.assert_allclose(built, np.concatenate(parts * 2), atol=1 / 32768)
    assert txt.read_text(encoding="utf-8").splitlines() == [words for _, words in first] * 2
