"""Speaker phone HMMs (synth.fitting.phone_hmm): Viterbi optimality, training on synthetic speech, input errors."""
from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from synth.fitting import phone_hmm as H
from synth.fitting.features import mfcc
from synth.core.errors import InputError
from synth.core.timeline import Phone, Timeline

N = H.N_STATES


def true_path(lengths):
    return np.repeat(np.arange(len(lengths)), lengths)


@pytest.mark.parametrize("lengths", [(1, 1, 1), (3, 1, 4), (1, 7), (5,), (2, 2, 2, 2, 2, 9)])
def test_viterbi_recovers_a_clear_segmentation(lengths):
    S, T = len(lengths), sum(lengths)
    E = np.full((T, S), -5.0)
    E[np.arange(T), true_path(lengths)] = 0.0
    path = H.viterbi_path(E, np.full(S, np.log(0.5)), np.full(S, np.log(0.5)))
    np.testing.assert_array_equal(path, true_path(lengths))


def brute_force_best(E, stay, move):
    T, S = E.shape
    best = -np.inf
    # a path = the frames at which it moves on: S - 1 distinct frames among 1..T-1
    for moves in itertools.combinations(range(1, T), S - 1):
        s, score = 0, E[0, 0]
        for t in range(1, T):
            if t in moves:
                score += move[s]
                s += 1
            else:
                score += stay[s]
            score += E[t, s]
        best = max(best, score)
    return best


def path_score(path, E, stay, move):
    score = E[0, path[0]]
    for t in range(1, len(path)):
        score += (move if path[t] > path[t - 1] else stay)[path[t - 1]] + E[t, path[t]]
    return score


@st.composite
def hmm_cases(draw):
    S = draw(st.integers(1, 4))
    T = draw(st.integers(S, 7))
    E = draw(arrays(float, (T, S), elements=st.floats(-20, 0)))
    return S, E, draw(arrays(float, S, elements=st.floats(0.05, 0.95)))


@settings(max_examples=60, deadline=None)
@given(hmm_cases())
def test_viterbi_path_is_valid_and_optimal(case):
    S, E, p_stay = case
    stay, move = np.log(p_stay), np.log1p(-p_stay)
    path = H.viterbi_path(E, stay, move)
    assert path[0] == 0 and path[-1] == S - 1
    assert set(np.diff(path)) <= {0, 1}
    assert path_score(path, E, stay, move) == pytest.approx(brute_force_best(E, stay, move), abs=1e-9)


@pytest.mark.parametrize("E, stay, move", [
    (np.zeros((2, 3)), np.zeros(3), np.zeros(3)),           # fewer frames than states
    (np.zeros((4, 0)), np.zeros(0), np.zeros(0)),           # no state
    (np.zeros((4, 2)), np.zeros(3), np.zeros(2)),           # shapes disagree
    (np.full((4, 2), -np.inf), np.zeros(2), np.zeros(2)),   # every frame forbidden
])
def test_viterbi_rejects_impossible_input(E, stay, move):
    with pytest.raises(InputError):
        H.viterbi_path(E, stay, move)


# --------------------------------------------------------------------------------------
# training on synthetic "speech": every phoneme a Gaussian cloud of its own
# --------------------------------------------------------------------------------------
PHONEMES = ("sil", "AA", "B", "IY", "S")


def synthetic_corpus(seed, n_utterances=30, shift_s=0.035):
    """Utterances of random phone strings with known boundaries, and starting timelines whose
    boundaries are off by up to ``shift_s`` (as DTW's might be)."""
    rng = np.random.default_rng(seed)
    centres = {p: rng.normal(0.0, 3.0, 6) for p in PHONEMES}
    corpus = []
    for _ in range(n_utterances):
        seq = ["sil"]
        for _ in range(rng.integers(3, 7)):  # no phoneme twice in a row: that boundary is unobservable
            seq.append(str(rng.choice([p for p in PHONEMES[1:] if p != seq[-1]])))
        seq.append("sil")
        frames = rng.integers(8, 18, size=len(seq))
        x = np.concatenate([centres[p] + rng.normal(0.0, 1.0, (n, 6)) for p, n in zip(seq, frames)])
        edges = np.r_[0, np.cumsum(frames)] * H.HOP_S - H.HOP_S / 2
        edges[0] = 0.0
        true = Timeline(tuple(Phone(p, float(a), float(b)) for p, a, b in zip(seq, edges[:-1], edges[1:])))
        moved = edges.copy()
        moved[1:-1] += rng.uniform(-shift_s, shift_s, len(seq) - 1)
        start = Timeline(tuple(Phone(p, float(a), float(b), word=f"w{i}")
                               for i, (p, a, b) in enumerate(zip(seq, moved[:-1], moved[1:]))))
        corpus.append((x, true, start))
    return corpus


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_training_recovers_the_true_boundaries(seed):
    corpus = synthetic_corpus(seed)
    model = H.train_phone_hmm([(x, start) for x, _, start in corpus[:20]])
    assert model.phonemes == tuple(sorted(PHONEMES))
    errors, before = [], []
    for x, true, start in corpus[20:]:  # utterances the model never saw
        got = H.align_phones(model, x, start)
        assert [p.phoneme for p in got.phones] == [p.phoneme for p in true.phones]
        assert [p.word for p in got.phones] == [p.word for p in start.phones]
        assert got.phones[0].start_s == 0.0 and got.phones[-1].end_s == start.phones[-1].end_s
        assert all(a.end_s == b.start_s for a, b in zip(got.phones, got.phones[1:]))
        errors += [abs(a.start_s - b.start_s) for a, b in zip(got.phones[1:], true.phones[1:])]
        before += [abs(a.start_s - b.start_s) for a, b in zip(start.phones[1:], true.phones[1:])]
    errors = np.array(errors)
    assert np.mean(errors <= H.HOP_S + 1e-9) >= 0.95, errors
    assert errors.mean() < 0.25 * np.mean(before)


def test_band_limits_how_far_a_phone_moves():
    corpus = synthetic_corpus(3)
    model = H.train_phone_hmm([(x, start) for x, _, start in corpus], iterations=2)
    x, _, start = corpus[0]
    got = H.align_phones(model, x, start, band_s=0.02)
    for a, b in zip(got.phones, start.phones):
        assert a.start_s >= b.start_s - 0.02 - H.HOP_S and a.end_s <= b.end_s + 0.02 + H.HOP_S


def test_training_is_deterministic_and_stays_in_range():
    corpus = synthetic_corpus(4, n_utterances=8)
    a = H.train_phone_hmm([(x, s) for x, _, s in corpus], iterations=3)
    b = H.train_phone_hmm([(x, s) for x, _, s in corpus], iterations=3)
    np.testing.assert_array_equal(a.means, b.means)
    p_stay = np.exp(a.log_stay)
    assert np.all(p_stay >= H.STAY_BOUNDS[0] - 1e-12) and np.all(p_stay <= H.STAY_BOUNDS[1] + 1e-12)
    np.testing.assert_allclose(np.exp(a.log_stay) + np.exp(a.log_move), 1.0)
    assert np.all(a.variances > 0)


def test_bad_input_is_named():
    corpus = synthetic_corpus(5, n_utterances=4)
    model = H.train_phone_hmm([(x, s) for x, _, s in corpus], iterations=1)
    x, _, start = corpus[0]
    with pytest.raises(InputError, match="columns"):
        H.align_phones(model, x[:, :3], start)
    with pytest.raises(InputError, match="frames"):
        H.align_phones(model, x[:4], Timeline((Phone("sil", 0.0, 0.02), Phone("AA", 0.02, 0.04))))
    for bad in ([], [(x,)], [(x, "not a timeline")], [(np.full_like(x, np.nan), start)]):
        with pytest.raises(InputError):
            H.train_phone_hmm(bad)
    with pytest.raises(InputError):
        H.train_phone_hmm([(x, start)], iterations=-1)
    with pytest.raises(InputError):
        H.align_phones(model, x, start, band_s=-0.1)


def test_an_unseen_phoneme_is_placed_by_its_neighbours(caplog):
    corpus = synthetic_corpus(6)
    # train without one phoneme: every utterance with an S is left out
    train = [(x, s) for x, _, s in corpus if all(p.phoneme != "S" for p in s.phones)]
    model = H.train_phone_hmm(train)
    assert "S" not in model.phonemes
    x, true, start = next(c for c in corpus if any(p.phoneme == "S" for p in c[1].phones))
    with caplog.at_level("WARNING", logger="synth.fitting.phone_hmm"):
        got = H.align_phones(model, x, start)
    assert "S" in caplog.text
    i = [p.phoneme for p in got.phones].index("S")
    # its neighbours are known, so its edges are found as theirs
    assert abs(got.phones[i].start_s - true.phones[i].start_s) <= 2 * H.HOP_S
    assert abs(got.phones[i].end_s - true.phones[i].end_s) <= 2 * H.HOP_S


def test_features_are_mfccs_with_deltas_and_accelerations():
    rng = np.random.default_rng(0)
    audio = rng.normal(0, 0.1, 16000).astype(np.float32)
    f = H.features(audio, sample_rate_hz=16000)
    assert f.shape == (101, 39) and np.isfinite(f).all()
    np.testing.assert_allclose(f[:, :26], mfcc(audio, sample_rate_hz=16000, deltas=True), atol=1e-9)
    with pytest.raises(InputError, match="deltas"):
        mfcc(audio, sample_rate_hz=16000, accelerations=True)
