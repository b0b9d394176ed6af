"""Alignment and phone recognition of recordings (synth.speech.recognize) with real PocketSphinx.

Data: ../shared/data/aligned_speech/acoustic_corpus (MFA reference TextGrid) and GRID s1
fitting-set utterances (never the dev set).
"""
from __future__ import annotations

import difflib
import functools
import subprocess
import sys

import numpy as np
import pytest
import soundfile as sf

from shared_data import ALIGNED_DIR, GRID_DIR, REPO, needs_shared
from synth.core.errors import AlignmentError, InputError
from synth.core.timeline import ARPABET
from synth.speech import recognize
from synth.speech.recognize import AlignmentSettings, align_recording, align_stream

ACOUSTIC = "aligned_speech/acoustic_corpus.wav"
#: GRID s1 fitting-set utterances (data/grid_s1/split.yaml), none from the dev set.
GRID_IDS = ("bbal6n", "bgah1s")


@functools.lru_cache(maxsize=None)
def acoustic():
    x, sr = sf.read(ALIGNED_DIR / "acoustic_corpus.wav", dtype="float32")
    return x, sr, (ALIGNED_DIR / "acoustic_corpus.lab").read_text()


@functools.lru_cache(maxsize=None)
def acoustic_aligned():
    x, sr, text = acoustic()
    return align_recording(x, sample_rate_hz=sr, text=text)


def grid(utt: str):
    import csv

    with open(GRID_DIR / "index.csv") as f:
        text = {row["id"]: row["transcript"] for row in csv.DictReader(f)}[utt]
    x, sr = sf.read(GRID_DIR / "audio" / f"{utt}.flac", dtype="float32")
    return x, sr, text


def onset_errors(tl, ref):
    """|onset difference| of the phones paired by aligning the two label sequences (s)."""
    a = [p for p in tl.phones if p.phoneme != "sil"]
    r = [p for p in ref.phones if p.phoneme != "sil"]
    sm = difflib.SequenceMatcher(a=[p.phoneme for p in a], b=[p.phoneme for p in r], autojunk=False)
    return np.array([abs(a[m.a + k].start_s - r[m.b + k].start_s)
                     for m in sm.get_matching_blocks() for k in range(m.size)])


def check_contiguous(tl, duration_s):
    assert tl.phones[0].start_s == 0.0
    assert tl.phones[-1].end_s == pytest.approx(duration_s, abs=1e-6)
    for a, b in zip(tl.phones, tl.phones[1:]):
        assert a.end_s == pytest.approx(b.start_s, abs=1e-9)


@needs_shared(ACOUSTIC, "aligned_speech/acoustic_corpus.TextGrid")
def test_forced_alignment_matches_the_reference_onsets():
    from synth.formats.registry import read_timing

    x, sr, text = acoustic()
    tl = acoustic_aligned()
    check_contiguous(tl, len(x) / sr)
    err = onset_errors(tl, read_timing(ALIGNED_DIR / "acoustic_corpus.TextGrid"))
    assert len(err) > 150
    assert np.median(err) < 0.03
    assert (err < 0.04).mean() > 0.85


def collapse(labels):
    """Labels with consecutive repeats merged (a word's phones share its label)."""
    return [w for i, w in enumerate(labels) if i == 0 or labels[i - 1] != w]


@needs_shared(ACOUSTIC)
def test_forced_alignment_keeps_the_words_in_order_with_stress():
    x, sr, text = acoustic()
    tl = acoustic_aligned()
    words = [t.text for t in recognize.transcript_words(text)]
    assert collapse([p.word for p in tl.phones if p.word is not None]) == collapse(words)
    assert any(p.stress == 1 for p in tl.phones)
    assert all(p.stress is None for p in tl.phones if p.phoneme in ("sil", "B", "T"))


@needs_shared(*(f"grid_s1/audio/{u}.flac" for u in GRID_IDS), "grid_s1/index.csv")
@pytest.mark.parametrize("utt", GRID_IDS)
def test_grid_fitting_utterance_aligns_with_its_bilabials(utt):
    x, sr, text = grid(utt)
    tl = align_recording(x, sample_rate_hz=sr, text=text)
    check_contiguous(tl, len(x) / sr)
    labels = [p.phoneme for p in tl.phones]
    assert set(labels) <= set(ARPABET) | {"sil"}
    expected = [b for t in recognize.transcript_words(text) for b, _ in t.phones]
    assert [p for p in labels if p != "sil"] == expected
    assert any(p.phoneme in ("B", "M", "P") and p.duration_s >= 0.02 for p in tl.phones)


@needs_shared(ACOUSTIC)
def test_phone_recognition_without_text():
    x, sr, _ = acoustic()
    tl = align_recording(x[: 10 * sr], sample_rate_hz=sr)
    check_contiguous(tl, 10.0)
    speech = [p for p in tl.phones if p.phoneme != "sil"]
    assert len(speech) > 40
    assert all(p.word is None for p in tl.phones)
    assert {"B", "M", "P"} & {p.phoneme for p in speech}


def test_silence_is_no_speech():
    with pytest.raises(AlignmentError, match="no speech"):
        align_recording(np.zeros(16000 * 2, np.float32), sample_rate_hz=16000, text="hello world")


def test_steady_noise_is_no_speech():
    rng = np.random.default_rng(0)
    with pytest.raises(AlignmentError, match="no speech"):
        align_recording(0.1 * rng.standard_normal(16000 * 3).astype(np.float32), sample_rate_hz=16000)
