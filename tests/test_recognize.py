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
from synth.core.timeline import ARPABET, Phone, Timeline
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
def test_speech_left_outside_every_word_does_not_fit(caplog):
    x, sr, ta, tb = two_utterances()  # one chunk (6 s), the second utterance has no words
    with pytest.raises(AlignmentError, match=r"\d\.\d\d s of speech at \d\.\d+-5\.\d+ s lies outside every aligned word "
                                             r"\(expected at most 2\.0 s\)"):
        align_recording(x, sample_rate_hz=sr, text=ta)
    with caplog.at_level("WARNING", logger="synth.speech.recognize"):
        tl = align_recording(x, sample_rate_hz=sr, text=ta, allow_partial=True)
    assert "outside every aligned word" in caplog.text
    assert collapse([p.word for p in tl.phones if p.word]) == ta.split()
    align_recording(x, sample_rate_hz=sr, text=f"{ta} {tb}")  # both transcripts: it fits


def test_unaligned_voiced_is_the_gap_with_most_speech():
    rate = 16000
    t = np.arange(4 * rate) / rate
    x = np.where((t % 1.0) < 0.6, 0.3 * np.sin(2 * np.pi * 200 * t), 0.0).astype(np.float32)  # 0.6 s on, 0.4 off
    chunk = recognize.Chunk(10.0, 14.0, 2.4, x, True)
    word = [Phone("AH", 10.0, 10.6, 0, "a"), Phone("sil", 10.6, 12.0), Phone("AH", 13.0, 13.3, 0, "b")]
    start, end, voiced = recognize.unaligned_voiced(chunk, word, threshold_db=-40.0)
    assert (start, end, voiced) == pytest.approx((11.0, 12.6, 1.2))  # 11.0-11.6 and 12.0-12.6, not 13.3-13.6
    assert recognize.unaligned_voiced(chunk, word[:1], threshold_db=-40.0)[2] == pytest.approx(1.8)  # to the edge


@needs_shared("grid_s1/audio/bbal6n.flac", "grid_s1/audio/bgah1s.flac", "grid_s1/index.csv")
def test_long_chunks_get_their_phone_pass_in_pieces(monkeypatch):
    x, sr, ta, tb = two_utterances()  # one 6 s chunk
    whole = align_recording(x, sample_rate_hz=sr, text=f"{ta} {tb}")
    spans = []
    phones = recognize._Aligner._phones

    def spy(self, d, pcm, offset_s):
        spans.append(len(pcm) / 2 / sr)
        return phones(self, d, pcm, offset_s)

    monkeypatch.setattr(recognize._Aligner, "_phones", spy)
    pieces = align_recording(x, sample_rate_hz=sr, text=f"{ta} {tb}", settings=AlignmentSettings(phone_pass_max_s=4.0))
    assert len(spans) >= 2 and max(spans) < 5.0 and min(spans) >= 2.0, spans  # pieces of at least 2 s, none whole
    assert [p.word for p in pieces.phones] == [p.word for p in whole.phones]
    assert np.median(onset_errors(pieces, whole)) < 0.02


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
        def blocks():  # fresh arrays, as a file reader yields: one utterance, `repeats` times
            for _ in range(repeats):
                for i in range(0, len(x), 4000):
                    yield x[i:i + 4000].copy()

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


def feed_live(recognizer, x, block=1600):
    """Feed 0.1 s blocks; the phones and, for each, how far behind the audio fed it became final."""
    phones, lags = [], []
    for i in range(0, len(x), block):
        new = recognizer.feed(x[i:i + block])
        phones += new
        lags += [min(i + block, len(x)) / 16000 - p.end_s for p in new]
    return phones + recognizer.finish(), lags


@needs_shared(ACOUSTIC)
def test_live_alignment_of_a_known_text_matches_the_batch_alignment():
    x, sr, text = acoustic()
    phones, lags = feed_live(recognize.LiveRecognizer(text=text, final_margin_s=0.3), x)
    tl = Timeline(tuple(phones))
    check_contiguous(tl, len(x) / sr)
    assert len(lags) > 0.9 * len(phones) and min(lags) >= 0.3 - 1e-9
    err = onset_errors(tl, acoustic_aligned())
    assert len(err) > 190 and np.median(err) < 0.03


@needs_shared(ACOUSTIC)
def test_live_phone_recognition_is_incremental():
    x, sr, _ = acoustic()
    x = x[: 8 * sr]
    phones, lags = feed_live(recognize.LiveRecognizer(final_margin_s=0.5), x)
    check_contiguous(Timeline(tuple(phones)), 8.0)
    assert phones[-1].end_s == pytest.approx(8.0)
    assert len(lags) > 20 and min(lags) >= 0.5 - 1e-9
    assert {p.phoneme for p in phones} - {"sil"} <= set(ARPABET)


from hypothesis import given, settings as hsettings, strategies as st  # noqa: E402

from synth.speech.chunking import energy_summary, iter_chunks  # noqa: E402


def bursts(seed, seconds):
    """Speech-like bursts (0.3..1.5 s of noise at -20 dBFS) between pauses (0.05..0.6 s)."""
    rng = np.random.default_rng(seed)
    out, n = [], int(seconds * 16000)
    while sum(map(len, out)) < n:
        out.append(0.1 * rng.standard_normal(int(rng.uniform(0.3, 1.5) * 16000)).astype(np.float32))
        out.append(0.001 * rng.standard_normal(int(rng.uniform(0.05, 0.6) * 16000)).astype(np.float32))
    return np.concatenate(out)[:n]


@hsettings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), seconds=st.floats(0.5, 20.0), block=st.integers(100, 40_000))
def test_chunks_cover_the_stream_in_order_within_their_bounds(seed, seconds, block):
    x = bursts(seed, seconds)
    summary = energy_summary((x[i:i + block] for i in range(0, len(x), block)), rate_hz=16000,
                             floor_percentile=10.0, margin_db=6.0, min_threshold_db=-60.0)
    assert summary.duration_s == pytest.approx(len(x) / 16000)
    chunks = list(iter_chunks((x[i:i + block] for i in range(0, len(x), block)), rate_hz=16000,
                              threshold_db=summary.threshold_db, min_s=2.0, max_s=5.0, min_pause_s=0.2,
                              min_tail_voiced_s=0.3))
    assert np.array_equal(np.concatenate([c.samples for c in chunks]), x)
    assert [c.last for c in chunks] == [False] * (len(chunks) - 1) + [True]
    assert chunks[0].start_s == 0.0 and chunks[-1].end_s == pytest.approx(len(x) / 16000)
    for a, b in zip(chunks, chunks[1:]):
        assert a.end_s == b.start_s
    for c in chunks[:-1]:
        assert 2.0 - 1e-9 <= c.end_s - c.start_s <= 5.0 + 1e-9
    assert sum(c.voiced_s for c in chunks) == pytest.approx(summary.voiced_s, abs=0.02)


@given(st.lists(st.tuples(st.sampled_from(["AA", "B", "sil", "M"]), st.floats(-1.0, 12.0), st.floats(0.0, 2.0)),
                max_size=30),
       st.floats(0.1, 12.0), st.floats(-0.05, 0.05))
def test_assemble_is_contiguous_from_zero_to_the_end(rows, duration, offset):
    phones = sorted((Phone(p, max(a, 0.0), max(a, 0.0) + d) for p, a, d in rows), key=lambda p: p.start_s)
    tl = recognize.assemble(phones, duration_s=duration, boundary_offset_s=offset)
    check_contiguous(tl, duration)
    assert all(p.end_s > p.start_s for p in tl.phones) or len(tl.phones) == 1
    assert not any(a.phoneme == b.phoneme == "sil" for a, b in zip(tl.phones, tl.phones[1:]))


def test_most_words_with_an_overlong_phone_do_not_fit():
    ok = [Phone("B", 0.0, 0.1, None, "bin"), Phone("IH", 0.1, 1.3, 1, "bin"), Phone("sil", 1.3, 3.0),
          Phone("N", 3.0, 3.1, None, "now"), Phone("AW", 3.1, 3.3, 1, "now")]
    recognize._check_durations(ok, AlignmentSettings())  # one word of two: not most
    bad = ok[:3] + [Phone("N", 3.0, 4.2, None, "now"), Phone("AW", 4.2, 4.3, 1, "now")]
    with pytest.raises(AlignmentError, match=r"100% of the words have a phone longer than 1.0 s"):
        recognize._check_durations(bad, AlignmentSettings())


def test_settings_are_validated():
    with pytest.raises(InputError, match="beam"):
        AlignmentSettings(beam=0.0)
    with pytest.raises(InputError, match="chunk_min_s"):
        AlignmentSettings(chunk_min_s=50.0, chunk_max_s=40.0)


@needs_shared("grid_s1/audio/bbal6n.flac", "grid_s1/index.csv")
def test_any_rate_and_channel_count_is_resampled_for_recognition_only():
    from scipy.signal import resample_poly

    x, sr, text = grid("bbal6n")
    stereo = np.stack([resample_poly(x, 441, 160), 0.5 * resample_poly(x, 441, 160)], axis=1)
    tl = align_recording(stereo, sample_rate_hz=44100, text=text)
    check_contiguous(tl, len(stereo) / 44100)
    err = onset_errors(tl, align_recording(x, sample_rate_hz=sr, text=text))
    assert len(err) == sum(len(t.phones) for t in recognize.transcript_words(text))
    assert np.median(err) <= 0.01
    with pytest.raises(InputError, match="sample_rate_hz"):
        align_recording(x, sample_rate_hz=0, text=text)


def _failing_decoder(monkeypatch, method: str):
    """pocketsphinx.Decoder with ``method`` raising PocketSphinx's RuntimeError."""
    import pocketsphinx

    def fail(self, *args, **kwargs):
        raise RuntimeError(f"{method} failed")

    monkeypatch.setattr(pocketsphinx, "Decoder", type("Failing", (pocketsphinx.Decoder,), {method: fail}))


def _tone_burst(seconds: float = 2.0) -> np.ndarray:
    t = np.arange(int(seconds * 16000)) / 16000
    x = 0.3 * np.sin(2 * np.pi * 150 * t) * (np.sin(2 * np.pi * 2 * t) > 0)
    return x.astype(np.float32)


@pytest.mark.parametrize("method, text", [("decode", None), ("seg", None), ("add_word", "hello world")])
def test_decoder_runtime_errors_are_alignment_errors(monkeypatch, method, text):
    if method == "decode":
        monkeypatch.setattr(recognize, "decode", lambda d, pcm: (_ for _ in ()).throw(RuntimeError("no path")))
    else:
        _failing_decoder(monkeypatch, method)
    with pytest.raises(AlignmentError, match=r"0\.00-2\.00 s") as info:
        align_recording(_tone_burst(), sample_rate_hz=16000, text=text)
    assert isinstance(info.value.__cause__, RuntimeError)


@pytest.mark.parametrize("method, span", [("process_raw", r"block 0\.00-0\.10 s"), ("end_utt", r"0\.00-0\.10 s"),
                                          ("add_word", "set up")])
def test_live_runtime_errors_are_alignment_errors(monkeypatch, method, span):
    _failing_decoder(monkeypatch, method)
    with pytest.raises(AlignmentError, match=span) as info:
        rec = recognize.LiveRecognizer(text="hello world")
        rec.feed(_tone_burst(0.1))
        rec.finish()
    assert isinstance(info.value.__cause__, RuntimeError)


def _padded(x: np.ndarray) -> np.ndarray:
    """``x`` between 0.5 s of silence (so the energy pass finds it louder than the floor)."""
    z = np.zeros(8000, np.float32)
    return np.concatenate([z, x.astype(np.float32), z])


@pytest.mark.parametrize("name", ["square", "noise burst", "tone"])
def test_recognition_of_a_non_speech_sound_is_no_speech(name):
    rng = np.random.default_rng(0)
    t = np.arange(16000) / 16000
    x = {"square": 0.3 * np.sign(np.sin(2 * np.pi * 100 * t)), "noise burst": 0.3 * rng.standard_normal(8000),
         "tone": 0.3 * np.sin(2 * np.pi * 440 * t)}[name]
    with pytest.raises(AlignmentError, match="no speech.*phone loop recognised"):
        align_recording(_padded(x), sample_rate_hz=16000)


def test_too_little_recognised_speech_is_no_speech():
    from synth.speech.sphinx import check_recognized_speech

    quick = [Phone(p, 0.05 * k, 0.05 * (k + 1)) for k, p in enumerate(("B", "AA", "T", "S"))]  # 20 per s, 0.2 s
    with pytest.raises(AlignmentError, match=r"recognised 0\.20 s of phones.*at least 0\.3 s"):
        check_recognized_speech(len(quick), 0.2, total_s=1.0, settings=AlignmentSettings())
    check_recognized_speech(2 * len(quick), 0.4, total_s=1.0, settings=AlignmentSettings(min_voiced_s=0.35))


@pytest.mark.parametrize("text", [None, "hello world"])
def test_live_recognition_of_silence_is_no_speech(text):
    rec = recognize.LiveRecognizer(text=text)
    for _ in range(30):
        rec.feed(np.zeros(1600, np.float32))
    with pytest.raises(AlignmentError, match=r"no speech.*expected at least 0\.3 s"):
        rec.finish()


@needs_shared("grid_s1/audio/bbal6n.flac", "grid_s1/index.csv")
def test_progress_covers_the_energy_pass_and_reaches_the_total():
    x, sr, _ = grid("bbal6n")
    x = recognize.to_recognition_audio(x, sr)
    block = 4000
    reads, done = [], []

    def blocks():
        def gen():
            for i in range(0, len(x), block):
                reads.append(len(done))  # reports seen before this block was read
                yield x[i:i + block]
        return gen()

    align_stream(blocks, duration_s=len(x) / 16000, progress=lambda d, t: done.append((d, t)))
    total = int(round(len(x) / 16000 * 1000))
    assert {t for _, t in done} == {total} and done[-1][0] == total
    assert all(a <= b for (a, _), (b, _) in zip(done, done[1:]))
    n = -(-len(x) // block)
    energy = done[:reads[n]]  # the reports made while the energy pass read its blocks
    assert len(energy) >= n and 0 < energy[-1][0] == round(recognize.ENERGY_PROGRESS_SHARE * total)
