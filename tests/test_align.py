"""Tests for synth/fitting/{align,features,dtw,grid}.py: proportional split, MFCC, DTW, GRID phone alignments."""
from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from synth.fitting import align as A
from synth.fitting import dtw as D
from synth.fitting import features as F
from synth.fitting import grid as G
from synth.core.errors import InputError
from synth.speech.lexicon import pronounce, split_stress
from synth.core.timeline import SILENCE, VOWELS
from synth.formats import read_timing
from synth.fitting.word_alignment import SILENCE_WORDS, read_word_alignment
from synth.speech.tts import word_phone_durations

from shared_data import GRID_DIR as GRID, needs_shared

PHONES = Path(__file__).resolve().parents[1] / "data" / "grid_s1" / "phones"  # the default: speaker HMMs
PHONES_DTW = PHONES.parent / "phones_dtw"  # their starting point
needs_grid = needs_shared("grid_s1/index.csv", "grid_s1/tracks", "grid_s1/audio")
needs_phones = pytest.mark.skipif(not (PHONES.is_dir() and PHONES_DTW.is_dir()),
                                  reason="data/grid_s1/phones{,_dtw} have not been generated")


def pron(word: str) -> list[tuple[str, int | None]]:
    return [split_stress(p) for p in pronounce(word).phonemes]


def expected_phonemes(words) -> list[str]:
    """The phone labels a timeline of ``words`` must have (silences merged)."""
    out: list[str] = []
    cursor = 0.0
    for s, e, w in words:
        if s > cursor + 1e-9 and (not out or out[-1] != SILENCE):
            out.append(SILENCE)
        if w.lower() in SILENCE_WORDS:
            if e > s and (not out or out[-1] != SILENCE):
                out.append(SILENCE)
        else:
            out += [p for p, _ in pron(w)]
        cursor = e
    return out


def check_word_timeline(timeline, words, *, min_phone_s: float = 0.0) -> None:
    """Contiguous from 0, every word's phones exactly cover its interval, in lexicon order."""
    phones = timeline.phones
    assert phones[0].start_s == pytest.approx(0.0, abs=1e-12)
    for a, b in zip(phones, phones[1:]):
        assert b.start_s == pytest.approx(a.end_s, abs=1e-9)
    assert phones[-1].end_s == pytest.approx(words[-1][1], abs=1e-9)
    assert [p.phoneme for p in phones] == expected_phonemes(words)
    for s, e, w in words:
        if w.lower() in SILENCE_WORDS:
            continue
        mine = [p for p in phones if p.word == w and p.start_s >= s - 1e-9 and p.end_s <= e + 1e-9]
        assert [(p.phoneme, p.stress) for p in mine] == [(b, st if b in VOWELS else None) for b, st in pron(w)]
        assert mine[0].start_s == pytest.approx(s, abs=1e-9)
        assert mine[-1].end_s == pytest.approx(e, abs=1e-9)
        for p in mine:
            assert p.duration_s >= min(min_phone_s, (e - s) / len(mine)) - 1e-9
    for p in phones:
        if p.phoneme == SILENCE:
            assert p.word is None and p.stress is None


# --------------------------------------------------------------------------------------
# proportional split
# --------------------------------------------------------------------------------------

PROPORTIONAL_CASES = [
    # GRID-like: silence, words, silence.
    [(0.0, 0.95, "sil"), (0.95, 1.18, "bin"), (1.18, 1.36, "blue"), (1.36, 2.98, "sil")],
    # No leading silence label (a gap from 0), an sp pause, upper-case SIL.
    [(0.2, 0.5, "place"), (0.5, 0.6, "sp"), (0.6, 0.9, "seven"), (0.9, 1.4, "SIL")],
    # One-phoneme word, a gap between words, multi-vowel word, seven-phoneme letter.
    [(0.0, 0.1, "a"), (0.15, 0.5, "again"), (0.5, 0.62, "w")],
    # sil followed by sp: one merged silence.
    [(0.0, 0.3, "sil"), (0.3, 0.4, "sp"), (0.4, 0.7, "now")],
]


@pytest.mark.parametrize("words", PROPORTIONAL_CASES)
def test_proportional_split_covers_each_word(words):
    tl = A.split_words_proportional(words)
    check_word_timeline(tl, words)
    assert tl.audio is None
    labels = [p.phoneme for p in tl.phones]
    assert all(not (a == b == SILENCE) for a, b in zip(labels, labels[1:]))


#: A duration table standing in for espeak-ng: 10 ms per character of the symbol,
#: 25 ms more for a stressed vowel, 0 for "T" (which the 10 ms floor must catch).
def table_durations(symbols):
    return [0.0 if s == "T" else 0.01 * len(s) + (0.025 if s[-1] == "1" else 0.0) for s in symbols]


@pytest.mark.parametrize("words", PROPORTIONAL_CASES + [[(0.0, 0.4, "set"), (0.4, 0.55, "at")]])
def test_proportional_durations_are_proportional(words):
    tl = A.split_words_proportional(words, phone_durations=table_durations)
    check_word_timeline(tl, words)
    for s, e, w in words:
        if w.lower() in SILENCE_WORDS:
            continue
        mine = [p for p in tl.phones if p.word == w and p.start_s >= s - 1e-9 and p.end_s <= e + 1e-9]
        want = np.maximum(table_durations(pronounce(w).phonemes), 0.010)
        np.testing.assert_allclose([p.duration_s for p in mine], want / want.sum() * (e - s), rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("word, start_s, end_s", [("bin", 0.95, 1.18), ("seven", 0.3, 0.71), ("please", 1.0, 1.12)])
def test_proportional_durations_follow_espeak(word, start_s, end_s):
    tl = A.split_words_proportional([(start_s, end_s, word)])
    mine = [p for p in tl.phones if p.phoneme != SILENCE]
    ours = np.array([p.duration_s for p in mine]) / (end_s - start_s)
    ref = np.maximum(np.array(word_phone_durations([pronounce(word).phonemes])[0]), 0.010)
    # espeak-ng ends phones on pitch cycles and its flutter state runs on between
    # calls, so a phone may move by about one pitch period (< 12 ms) between calls.
    np.testing.assert_allclose(ours, ref / ref.sum(), atol=0.012 / ref.sum())


@pytest.mark.parametrize("bad", [lambda s: [0.1], lambda s: [float("nan")] * len(s), lambda s: [-0.1] * len(s), lambda s: "x"])
def test_proportional_rejects_bad_duration_tables(bad):
    with pytest.raises(InputError):
        A.split_words_proportional([(0.0, 0.3, "bin")], phone_durations=bad)


@pytest.mark.parametrize(
    "words",
    [
        [],
        [(0.5, 0.2, "bin")],
        [(0.0, 0.5, "bin"), (0.4, 0.8, "blue")],
        [(0.0, float("nan"), "bin")],
        [(-0.1, 0.2, "bin")],
        [(0.0, "soon", "bin")],
        [(0.0, 0.2, "  ")],
        [(0.0, 0.2)],
    ],
)
def test_proportional_rejects_bad_alignments(words):
    with pytest.raises(InputError):
        A.split_words_proportional(words)


def test_only_silence_gives_one_sil():
    tl = A.split_words_proportional([(0.0, 1.0, "sil"), (1.0, 1.5, "sp")])
    assert [(p.phoneme, p.start_s, p.end_s) for p in tl.phones] == [(SILENCE, 0.0, 1.5)]


# --------------------------------------------------------------------------------------
# MFCC
# --------------------------------------------------------------------------------------


def tone_then_noise(sr: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    t = np.arange(sr // 2) / sr
    tone = 0.3 * np.sin(2 * np.pi * 440.0 * t)
    noise = 0.1 * rng.standard_normal(sr // 2)
    return np.concatenate([tone, noise]).astype(np.float32)


@pytest.mark.parametrize("sr, deltas, width", [(16000, False, 13), (16000, True, 26), (22050, False, 13), (8000, True, 26)])
def test_mfcc_shape_finite_and_normalised(sr, deltas, width):
    x = tone_then_noise(sr)
    x[sr // 4 : sr // 4 + sr // 10] = 0.0  # digital silence must stay finite
    f = F.mfcc(x, sample_rate_hz=sr, deltas=deltas)
    hop = round(0.010 * sr)
    assert f.shape == (1 + x.size // hop, width)
    assert np.isfinite(f).all()
    np.testing.assert_allclose(f.mean(axis=0), 0.0, atol=1e-9)
    np.testing.assert_allclose(f.std(axis=0), 1.0, atol=1e-6)


def test_mfcc_separates_tone_from_noise():
    sr = 16000
    f = F.mfcc(tone_then_noise(sr), sample_rate_hz=sr)
    tone, noise = f[5:45], f[55:95]  # away from the junction at frame 50
    between = np.linalg.norm(tone.mean(0) - noise.mean(0))
    within = max(np.linalg.norm(tone - tone.mean(0), axis=1).mean(), np.linalg.norm(noise - noise.mean(0), axis=1).mean())
    assert between > 3 * within


def test_mfcc_is_gain_invariant_after_cmvn():
    x = tone_then_noise(16000, seed=3)
    # float32 input: 3 * x is rounded, hence the 1e-4 tolerance.
    np.testing.assert_allclose(F.mfcc(3.0 * x, sample_rate_hz=16000), F.mfcc(x, sample_rate_hz=16000), atol=1e-4)


def test_mfcc_same_features_at_22050_and_16000():
    # align_words_dtw compares espeak-ng's 22.05 kHz audio with 16 kHz speech
    # without resampling; the same sound must give the same features.
    def chord(sr):
        t = np.arange(int(0.8 * sr)) / sr
        env = 0.5 + 0.5 * np.sin(2 * np.pi * 3.0 * t)
        return (env * np.sin(2 * np.pi * 500 * t) + (1 - env) * np.sin(2 * np.pi * 2500 * t)
                + 0.3 * np.sin(2 * np.pi * 1200 * t)).astype(np.float32)

    a = F.mfcc(chord(16000), sample_rate_hz=16000, fmax_hz=8000.0)
    b = F.mfcc(chord(22050), sample_rate_hz=22050, fmax_hz=8000.0)
    n = min(len(a), len(b))
    assert np.corrcoef(a[3 : n - 3].ravel(), b[3 : n - 3].ravel())[0, 1] > 0.97


def test_mfcc_cmvn_span_uses_only_those_frames():
    x = tone_then_noise(16000)
    f = F.mfcc(x, sample_rate_hz=16000, cmvn_span_s=(0.1, 0.4))
    np.testing.assert_allclose(f[10:41].mean(axis=0), 0.0, atol=1e-9)
    assert np.abs(f.mean(axis=0)).max() > 0.1


@pytest.mark.parametrize(
    "audio, sr",
    [(np.zeros((10, 2)), 16000), (np.zeros(0), 16000), (np.array([0.0, np.nan] * 400), 16000), (np.zeros(1600), 0)],
)
def test_mfcc_rejects_bad_input(audio, sr):
    with pytest.raises(InputError):
        F.mfcc(audio, sample_rate_hz=sr)


# --------------------------------------------------------------------------------------
# DTW
# --------------------------------------------------------------------------------------


def pairwise(a, b):
    return np.sqrt(((a[:, None, :] - b[None, :, :]) ** 2).sum(-1))


def random_stretch(rng, n_base: int) -> np.ndarray:
    """Non-decreasing indices covering 0..n_base-1, each repeated 1-3 times."""
    return np.repeat(np.arange(n_base), rng.integers(1, 4, size=n_base))


@pytest.mark.parametrize("seed", range(5))
@pytest.mark.parametrize("band", [None, 8])
def test_dtw_recovers_a_known_warp(seed, band):
    rng = np.random.default_rng(seed)
    base = rng.standard_normal((25, 4))
    ia, ib = random_stretch(rng, 25), random_stretch(rng, 25)
    x, y = base[ia], base[ib]
    path = D.dtw_path(pairwise(x, y), band=None if band is None else max(band, abs(len(ia) - len(ib))))
    # Every matched pair is the same base frame: the path is the true warp.
    assert all(ia[i] == ib[j] for i, j in path)
    assert {int(ia[i]) for i, _ in path} == set(range(25))


def naive_dtw_cost(c: np.ndarray) -> float:
    n, m = c.shape
    d = np.full((n, m), np.inf)
    for i in range(n):
        for j in range(m):
            if i == j == 0:
                d[i, j] = c[0, 0]
                continue
            best = np.inf
            if i > 0:
                best = min(best, d[i - 1, j] + c[i, j])
            if j > 0:
                best = min(best, d[i, j - 1] + c[i, j])
            if i > 0 and j > 0:
                best = min(best, d[i - 1, j - 1] + 2 * c[i, j])
            d[i, j] = best
    return d[-1, -1]


def path_cost(c: np.ndarray, path: np.ndarray) -> float:
    total = c[0, 0]
    for (i0, j0), (i1, j1) in zip(path, path[1:]):
        total += (2.0 if (i1 - i0, j1 - j0) == (1, 1) else 1.0) * c[i1, j1]
    return total


@settings(max_examples=60, deadline=None)
@given(arrays(np.float64, st.tuples(st.integers(1, 7), st.integers(1, 7)), elements=st.floats(0, 10)))
def test_dtw_path_is_valid_and_optimal(cost):
    path = D.dtw_path(cost)
    assert tuple(path[0]) == (0, 0)
    assert tuple(path[-1]) == (cost.shape[0] - 1, cost.shape[1] - 1)
    steps = {tuple(s) for s in np.diff(path, axis=0)}
    assert steps <= {(0, 1), (1, 0), (1, 1)}
    assert path_cost(cost, path) == pytest.approx(naive_dtw_cost(cost), rel=1e-9, abs=1e-9)


@pytest.mark.parametrize("n, m, band", [(20, 20, 0), (20, 30, 2), (30, 12, 1), (15, 15, 3)])
def test_dtw_band_keeps_path_near_diagonal(n, m, band):
    rng = np.random.default_rng(n * m + band)
    path = D.dtw_path(rng.random((n, m)), band=band)
    long_axis, short_axis = max(n, m) - 1, min(n, m) - 1
    radius = max(band, 0 if n == m else math.ceil(long_axis / short_axis))
    off = np.abs(path[:, 0] / (n - 1) - path[:, 1] / (m - 1)) * long_axis
    assert off.max() <= radius + 1e-9
    if n == m and band == 0:
        assert (path[:, 0] == path[:, 1]).all()


@pytest.mark.parametrize("cost, band", [(np.zeros(5), None), (np.zeros((0, 3)), None), (np.full((2, 2), np.nan), None), (np.zeros((3, 3)), -1)])
def test_dtw_rejects_bad_input(cost, band):
    with pytest.raises(InputError):
        D.dtw_path(cost, band=band)


# --------------------------------------------------------------------------------------
# real GRID data
# --------------------------------------------------------------------------------------


@needs_grid
def test_dtw_alignment_of_a_grid_utterance():
    from synth.output.audio import read_audio

    words = read_word_alignment(GRID / "tracks" / "bbaf2n.align")
    audio, sr = read_audio(GRID / "audio" / "bbaf2n.flac")
    tl = A.align_words_dtw(words, audio, sr)
    check_word_timeline(tl, words, min_phone_s=A.DEFAULT_MIN_PHONE_S)
    assert [p.phoneme for p in tl.phones] == (
        "sil B IH N B L UW AE T EH F T UW N AW sil".split()
    )
    assert tl.sample_rate_hz == sr and tl.audio.shape == audio.shape
    # The audio moved at least one boundary away from the proportional split.
    prop = A.split_words_proportional(words)
    assert max(abs(a.end_s - b.end_s) for a, b in zip(tl.phones, prop.phones)) > 0.01


def test_dtw_alignment_rejects_bad_options():
    words = [(0.0, 0.3, "bin")]
    audio = np.zeros(8000, np.float32)
    for kwargs in (dict(margin_s=-0.1), dict(min_phone_s=0.0), dict(band_s=float("inf"))):
        with pytest.raises(InputError):
            A.align_words_dtw(words, audio, 16000, **kwargs)
    with pytest.raises(InputError):
        A.align_words_dtw(words, np.zeros((10, 2)), 16000)


def test_write_grid_alignments_rejects_bad_options(tmp_path):
    with pytest.raises(InputError):
        G.write_grid_alignments(tmp_path, tmp_path / "out", method="viterbi")
    with pytest.raises(InputError):
        G.write_grid_alignments(tmp_path, tmp_path / "out", workers=0)
    with pytest.raises(InputError, match="train_ids"):
        G.write_grid_alignments(tmp_path, tmp_path / "out", method="dtw", train_ids=["bbaf2n"])
    (tmp_path / "index.csv").write_text("id,frames,duration_s,transcript\nbbaf2n,75,3.0,bin blue at f two now\n")
    for bad in (["nope"], []):
        with pytest.raises(InputError, match="train_ids"):
            G.write_grid_alignments(tmp_path, tmp_path / "out", train_ids=bad)
    with pytest.raises(InputError, match="write_grid_alignments"):
        G.align_grid_utterance(tmp_path, "bbaf2n", method="hmm")


@needs_grid
@needs_phones
def test_generated_lab_files_round_trip_and_match_the_alignments():
    utterances = G.read_grid_index(GRID)
    files = sorted(PHONES_DTW.glob("*.lab"))
    assert [f.stem for f in files] == sorted(u.id for u in utterances)
    for f in files:
        words = read_word_alignment(GRID / "tracks" / f"{f.stem}.align")
        tl = read_timing(f)
        assert [p.phoneme for p in tl.phones] == expected_phonemes(words)
        assert tl.phones[0].start_s == 0.0 and tl.phones[-1].end_s == pytest.approx(words[-1][1], abs=1e-7)
        bounds = {round(p.end_s, 6) for p in tl.phones}
        assert {round(e, 6) for _, e, _ in words} <= bounds  # word boundaries kept
        assert all(p.stress is None for p in tl.phones)
        assert min(p.duration_s for p in tl.phones) >= A.DEFAULT_MIN_PHONE_S - 1e-6
    readme = (PHONES_DTW / "README.md").read_text()
    assert "write_grid_alignments" in readme and "Cooke" in readme


@needs_grid
@needs_phones
def test_hmm_lab_files_keep_the_phones_and_stay_near_their_dtw_start():
    from synth.fitting.phone_hmm import DEFAULT_BAND_S, HOP_S, N_STATES

    files = sorted(PHONES.glob("*.lab"))
    assert [f.stem for f in files] == sorted(u.id for u in G.read_grid_index(GRID))
    moved = []
    for f in files:
        tl, start = read_timing(f), read_timing(PHONES_DTW / f.name)
        assert [p.phoneme for p in tl.phones] == [p.phoneme for p in start.phones]
        assert tl.phones[0].start_s == 0.0 and tl.phones[-1].end_s == pytest.approx(start.phones[-1].end_s, abs=1e-7)
        assert all(a.end_s == pytest.approx(b.start_s, abs=1e-7) for a, b in zip(tl.phones, tl.phones[1:]))
        assert min(p.duration_s for p in tl.phones[1:-1]) >= N_STATES * HOP_S - 1e-6
        for a, b in zip(tl.phones, start.phones):
            assert a.start_s >= b.start_s - DEFAULT_BAND_S - HOP_S and a.end_s <= b.end_s + DEFAULT_BAND_S + HOP_S
            moved.append(abs(a.start_s - b.start_s))
    assert 0.005 < np.median(moved) < 0.05  # the HMMs moved the boundaries, by tens of ms
    readme = (PHONES / "README.md").read_text()
    assert "say-fit --write-alignments" in readme and "Cooke" in readme


@needs_grid
@needs_phones
def test_regenerating_two_utterances_gives_the_committed_bytes(tmp_path):
    grid = tmp_path / "grid"
    grid.mkdir()
    lines = (GRID / "index.csv").read_text().splitlines()
    (grid / "index.csv").write_text("\n".join([lines[0], lines[7], lines[200]]) + "\n")
    os.symlink(GRID / "tracks", grid / "tracks")
    os.symlink(GRID / "audio", grid / "audio")
    seen = []
    paths = G.write_grid_alignments(grid, tmp_path / "out", method="dtw",
                                    progress=lambda done, total: seen.append((done, total)))
    assert seen == [(1, 2), (2, 2)]
    assert [p.name for p in paths] == [lines[7].split(",")[0] + ".lab", lines[200].split(",")[0] + ".lab"]
    for p in paths:
        assert p.read_bytes() == (PHONES_DTW / p.name).read_bytes()
    assert not [q for q in (tmp_path / "out").iterdir() if q.suffix != ".lab"]  # no temp files left
    # the HMMs, trained on these two only: same phones, moved boundaries, every step reported
    from synth.fitting.phone_hmm import DEFAULT_ITERATIONS

    seen.clear()
    paths = G.write_grid_alignments(grid, tmp_path / "hmm", progress=lambda done, total: seen.append((done, total)))
    total = 4 + DEFAULT_ITERATIONS
    assert seen == [(k, total) for k in range(1, total + 1)]
    for p in paths:
        tl, start = read_timing(p), read_timing(PHONES_DTW / p.name)
        assert [q.phoneme for q in tl.phones] == [q.phoneme for q in start.phones]
        assert any(abs(a.start_s - b.start_s) > 0.005 for a, b in zip(tl.phones, start.phones))
