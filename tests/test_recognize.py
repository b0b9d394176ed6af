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


@needs_shared("grid_s1/audio/bbal6n.flac", "grid_s1/index.csv")
def test_unrelated_transcript_does_not_fit():
    x, sr, _ = grid("bbal6n")
    with pytest.raises(AlignmentError, match="does not fit"):
        align_recording(x, sample_rate_hz=sr, text="the quick brown fox jumps over the lazy dog")


@needs_shared(ACOUSTIC, "grid_s1/index.csv")
def test_transcript_of_another_recording_does_not_fit():
    x, sr, _ = acoustic()
    with pytest.raises(AlignmentError, match="does not fit"):
        align_recording(x[: 8 * sr], sample_rate_hz=sr, text=grid("bbal6n")[2])


SMALL_CHUNKS = AlignmentSettings(chunk_min_s=2.0, chunk_max_s=4.0)


def two_utterances():
    """GRID utterance bbal6n, then bgah1s (fitting set), as one 16 kHz recording (6 s)."""
    a, sr, ta = grid("bbal6n")
    b, _, tb = grid("bgah1s")
    return np.concatenate([a, b]), sr, ta, tb


@needs_shared("grid_s1/audio/bbal6n.flac", "grid_s1/audio/bgah1s.flac", "grid_s1/index.csv")
def test_partial_alignment_is_an_error_unless_allowed(caplog):
    x, sr, ta, tb = two_utterances()
    wrong = "the quick brown fox jumps over the lazy dog"
    with pytest.raises(AlignmentError, match=r"partial alignment: 1 chunk\(s\).*quick brown fox"):
        align_recording(x, sample_rate_hz=sr, text=f"{ta} {wrong}", settings=SMALL_CHUNKS)
    with caplog.at_level("WARNING", logger="synth.speech.recognize"):
        tl = align_recording(x, sample_rate_hz=sr, text=f"{ta} {wrong}", settings=SMALL_CHUNKS, allow_partial=True)
    assert "quick brown fox" in caplog.text
    check_contiguous(tl, len(x) / sr)
    assert collapse([p.word for p in tl.phones if p.word]) == collapse(ta.split() + wrong.split())
    fox = [p for p in tl.phones if p.word == "fox"]
    assert fox and fox[0].start_s >= 2.9  # spread over the second utterance's chunk


@needs_shared("grid_s1/audio/bbal6n.flac", "grid_s1/audio/bgah1s.flac", "grid_s1/index.csv")
def test_chunks_take_their_share_of_the_words():
    x, sr, ta, tb = two_utterances()
    done = []
    tl = align_recording(x, sample_rate_hz=sr, text=f"{ta} {tb}", settings=SMALL_CHUNKS,
                         progress=lambda d, t: done.append((d, t)))
    assert len(done) >= 2 and done[-1][0] == done[-1][1] == int(round(len(x) / sr * 1000))
    first_b = next(p for p in tl.phones if p.word == tb.split()[0] and p.start_s > 2.0)
    assert 2.9 <= first_b.start_s <= 4.0
    assert collapse([p.word for p in tl.phones if p.word]) == collapse((ta + " " + tb).split())


@needs_shared(ACOUSTIC)
def test_chunked_alignment_matches_the_whole():
    x, sr, text = acoustic()
    chunked = align_recording(x, sample_rate_hz=sr, text=text,
                              settings=AlignmentSettings(chunk_min_s=4.0, chunk_max_s=8.0))
    err = onset_errors(chunked, acoustic_aligned())
    assert len(err) > 190
    assert np.median(err) <= 0.011 and (err < 0.04).mean() > 0.9


def test_pocketsphinx_is_not_imported_by_the_pipeline():
    code = "import sys, synth.pipeline, synth.speech.recognize; print('pocketsphinx' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO, check=True)
    assert out.stdout.strip() == "False"


@needs_shared("grid_s1/audio/bbal6n.flac", "grid_s1/index.csv")
def test_stream_memory_is_flat_in_length():
    import tracemalloc

    x, sr, text = grid("bbal6n")
    settings = AlignmentSettings(chunk_min_s=3.0, chunk_max_s=6.0)

    def peak(repeats):
        def blocks():  # the recording is never held whole: one utterance, played `repeats` times
            for _ in range(repeats):
                for i in range(0, len(x), 4000):
                    yield x[i:i + 4000]

        tracemalloc.start()
        tl = align_stream(blocks, text=" ".join([text] * repeats), settings=settings)
        size, top = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        assert tl.duration_s == pytest.approx(repeats * len(x) / sr)
        return top - size  # peak working memory beyond the result

    recognize.transcript_words(text, variants=True)  # loads cmudict outside the measurement
    short, long = peak(5), peak(20)  # 15 s, 1 min
    # Holding the recording whole would add 4 bytes per sample: 2.9 MB more for the longer one.
    assert long < 1.2 * short + 100_000, (short, long)
