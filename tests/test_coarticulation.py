"""Coarticulation schedules: the dominance weights, the critical holds and the activation rise."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from synth.articulation import coarticulation as co
from synth.core.controls import JAW, ControlSchedule, activation_rise
from synth.core.errors import InputError
from synth.core.landmarks import CHIN
from synth.fitting.targets import trajectory_targets
from synth.core.timeline import Phone, Timeline

NAMES = ("mentalis", "orbicularis_marginalis", JAW)


def _timeline(*phones):
    t, out = 0.0, []
    for ph, d in phones:
        out.append(Phone(ph, t, t + d))
        t += d
    return Timeline(out)


def test_dominance_weights_are_a_partition_and_critical_phones_own_their_window():
    tl = _timeline(("sil", 0.1), ("AA", 0.15), ("M", 0.07), ("F", 0.08), ("AO", 0.2), ("sil", 0.1))
    t = np.arange(0.0, tl.duration_s, 0.005)
    p = co.DEFAULT
    for w, lead in zip(co.dominance_weights(tl, t, params=p), (p.lips_lead_s, p.jaw_lead_s)):
        np.testing.assert_allclose(w.sum(axis=1), 1.0)
        m, f = tl.phones[2], tl.phones[3]
        # M owns from its onset less the extra lead and the group lead until its release
        own_m = (t >= m.start_s - p.bilabial_extra_lead_s - lead) & (t < m.end_s - co.release_s(m, p))
        assert np.all(w[own_m, 2] == 1.0)
        # F, right after M, waits for M's release instead of taking the lips 50 ms early
        own_f = (t >= m.end_s - co.release_s(m, p)) & (t < f.end_s - co.release_s(f, p))
        assert np.all(w[own_f, 3] == 1.0)


@pytest.mark.parametrize("duration_s, lead_s, share, expected_s", [
    (0.14, 0.06, 0.5, 0.06),   # a long closure: the full lead
    (0.08, 0.06, 0.5, 0.04),   # capped at half the phone
    (0.02, 0.06, 0.5, 0.01),   # a fast-rate closure keeps half its interval
    (0.02, 0.01, 0.5, 0.01),
    (0.05, 0.06, 0.0, 0.00),   # share 0: released at the end
])
def test_release_lead_is_capped_by_a_share_of_the_phone(duration_s, lead_s, share, expected_s):
    params = co.Params(release_lead_s=lead_s, release_share=share)
    assert co.release_s(Phone("P", 1.0, 1.0 + duration_s), params) == pytest.approx(expected_s)


def test_lingual_consonants_take_the_rounding_of_the_next_vowel():
    """The t of "too" is blended towards the UW: its own lip dominance is low."""
    tl = _timeline(("sil", 0.1), ("T", 0.08), ("UW", 0.25), ("sil", 0.1))
    t_mid = np.array([0.14])
    lips, _ = co.dominance_weights(tl, t_mid)
    assert lips[0, 2] > lips[0, 1]



def test_bilabial_press_acts_only_while_the_bilabial_owns_the_lips():
    """The press (params.bilabial_press) closes the P; blended into the vowels' share around
    it, it would close them too.  Inside P's hold the schedule is P's pressed vector, outside
    it the dominance blend of the plain vectors."""
    from synth.articulation.visemes import VisemeTable

    vectors = {"sil": np.zeros(3), "EH": np.array([0.1, 0.05, 8.0]), "P": np.array([0.2, 0.4, 5.0])}
    table = VisemeTable(names=NAMES, vectors=vectors)
    tl = _timeline(("sil", 0.1), ("EH", 0.12), ("P", 0.08), ("EH", 0.12), ("sil", 0.1))
    p = co.DEFAULT
    sched = co.dominance_schedule(tl, table, params=p)
    lips, jaw = co.dominance_weights(tl, sched.times_s, params=p)
    plain = np.array([vectors[ph.phoneme] for ph in tl.phones])
    own = co.critical_holds(tl, sched.times_s, lead_s=p.lips_lead_s, params=p)
    assert own[:, 2].any() and not own[:, [0, 1, 3, 4]].any()
    held = own[:, 2]
    marg = NAMES.index("orbicularis_marginalis")
    np.testing.assert_allclose(sched.values[held, marg], min(0.4 + p.bilabial_press, 1.0))
    np.testing.assert_allclose(sched.values[~held, marg], (lips @ plain)[~held, marg])
    # the press touches only its controls: the others and the jaw are the plain blend
    np.testing.assert_allclose(sched.values[:, 0], (lips @ plain)[:, 0])
    np.testing.assert_allclose(sched.values[:, 2], (jaw @ plain)[:, 2])
    # next to the hold the vowel's share is not pressed: less than the P's own plain value
    assert 0.05 < sched.values[~held, marg].max() < 0.4


@pytest.mark.parametrize("rise_s, jaw_rise_s", [(0.03, 0.0), (0.03, 0.01), (0.05, 0.02)])
def test_activation_rise_is_a_first_order_lag_of_the_muscles(rise_s, jaw_rise_s):
    u0, u1 = np.array([0.0, 0.0, 0.0]), np.array([1.0, 0.5, 8.0])
    out = activation_rise(ControlSchedule.step(u0, u1, 0.1, NAMES), rise_s=rise_s, jaw_rise_s=jaw_rise_s,
                          sample_s=0.002)
    for t in (0.1 + rise_s / 2, 0.1 + rise_s, 0.1 + 3 * rise_s):
        expected = 1.0 - np.exp(-(t - 0.1) / rise_s)
        # the interval mean around t is within one sample's change of the exact lag
        assert abs(out.at(t)[0] - expected) <= 0.002 / rise_s
        assert abs(out.at(t)[1] - 0.5 * expected) <= 0.001 / rise_s
    jaw = out.at(0.1 + 1e-9)[2]
    assert jaw == 8.0 if jaw_rise_s == 0 else 0.0 < jaw < 8.0
    np.testing.assert_allclose(out.values[-1], u1)            # settles on the last command
    assert np.all(out.values[out.times_s < 0.1] == 0.0)        # nothing moves before the switch


def test_activation_rise_starts_from_the_given_activations_and_rejects_bad_input():
    s = ControlSchedule.constant(np.zeros(3), NAMES)
    out = activation_rise(s, rise_s=0.03, initial=np.array([1.0, 1.0, 4.0]))
    assert out.values[0, 0] > 0.8 and out.values[0, 2] == 0.0
    assert activation_rise(s, rise_s=0.0) is s
    with pytest.raises(InputError, match="rise_s"):
        activation_rise(s, rise_s=-0.01)
    with pytest.raises(InputError, match="initial"):
        activation_rise(s, rise_s=0.03, initial=np.zeros(2))


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_trajectory_targets_recover_the_keys_that_made_the_tracks(seed):
    rng = np.random.default_rng(seed)
    phonemes = ["AA", "IY", "P", "T", "UW"]
    keys = rng.normal(0, 3, (len(phonemes), 7, 2))
    trajectories = []
    for _ in range(12):
        seq = ["sil"] + list(rng.choice(phonemes, 5)) + ["sil"]
        tl = _timeline(*[(p, float(rng.uniform(0.05, 0.2))) for p in seq])
        t = np.arange(0.0, tl.duration_s, 0.04)
        lips, jaw = co.dominance_weights(tl, t)
        K = np.array([keys[phonemes.index(p)] if p != "sil" else np.zeros((7, 2)) for p in seq])
        motion = np.einsum("fi,ijk->fjk", lips, K)
        motion[:, CHIN] = np.einsum("fi,ik->fk", jaw, K[:, CHIN])
        trajectories.append((tuple(seq), lips, jaw, motion))
    p = phonemes.index("P")
    prior = keys + 1.0                    # wrong everywhere but at the fixed P
    prior[p] = keys[p]
    got = trajectory_targets(trajectories, phonemes, prior, ridge=1e-9, fixed=frozenset({"P"}))
    np.testing.assert_allclose(got, keys, atol=1e-5)
    # a fixed phoneme keeps its prior whatever the tracks say
    prior[p] = keys[p] + 2.0
    got = trajectory_targets(trajectories, phonemes, prior, ridge=1e-9, fixed=frozenset({"P"}))
    # (exactly, but for rounding: the fixed key comes back through a least-squares solve)
    np.testing.assert_allclose(got[p], prior[p], rtol=1e-7, atol=1e-9)


# ---- the banded blend against the dense one -------------------------------------------------
def _dense_holds(tl, t, lead_s, p):
    """The dense reference of critical_holds (the code before the band): (F, n_phones) bool."""
    own = np.zeros((t.size, len(tl.phones)), bool)
    for i, ph in enumerate(tl.phones):
        if ph.phoneme in co.CRITICAL:
            on = ph.start_s - p.bilabial_extra_lead_s - lead_s
            if i > 0 and tl.phones[i - 1].phoneme in co.CRITICAL:
                on = max(on, tl.phones[i - 1].end_s - co.release_s(tl.phones[i - 1], p))
            window = (t >= on) & (t < ph.end_s - co.release_s(ph, p))
            own[window] = False
            own[window, i] = True
    return own


def _dense_weights(tl, times, p):
    """The dense reference of dominance_weights: every phone at every time, (F, n_phones)."""
    t = np.asarray(times, float)[:, None] - p.response_lag_s
    centres = np.array([0.5 * (ph.start_s + ph.end_s) for ph in tl.phones])[None, :]
    groups = [co.phoneme_group(ph.phoneme) for ph in tl.phones]
    out = []
    for lead_s, alpha in ((p.lips_lead_s, p.alpha_lips), (p.jaw_lead_s, p.alpha_jaw)):
        tau = t + lead_s - centres
        rate = np.where(tau < 0, p.theta_anticipatory_per_s, p.theta_carryover_per_s)
        d = np.array([alpha[g] for g in groups])[None, :] * np.exp(-rate * np.abs(tau) ** p.exponent)
        w = d / np.maximum(d.sum(axis=1, keepdims=True), 1e-300)
        own = _dense_holds(tl, t[:, 0], lead_s, p)
        held = own.any(axis=1)
        w[held] = own[held].astype(float)
        out.append(w)
    return out


def _random_timeline(rng, n_phones, *, long_pause_s=0.0):
    """Connected speech (20-300 ms phones, pauses up to 0.7 s), optionally one long pause."""
    inventory = ["sil", "AA", "P", "B", "M", "F", "V", "T", "UW", "IY", "S", "HH", "OW", "K", "N", "L"]
    phones = [(str(rng.choice(inventory)), float(rng.uniform(0.02, 0.3))) for _ in range(n_phones)]
    phones = [(ph, d if ph != "sil" else float(rng.uniform(0.05, 0.7))) for ph, d in phones]
    if long_pause_s:
        phones.insert(n_phones // 2, ("sil", long_pause_s))
    return _timeline(("sil", 0.1), *phones, ("sil", 0.1))


@settings(max_examples=12, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n_phones=st.integers(2, 120),
       long_pause_s=st.sampled_from([0.0, 3.0, 12.0]), lag_s=st.sampled_from([0.0, 0.03]))
def test_banded_weights_and_schedule_equal_the_dense_blend(seed, n_phones, long_pause_s, lag_s):
    """Up to 30 s with pauses of 3 and 12 s, where every dominance is tiny and the band widens."""
    from synth.articulation.visemes import VisemeTable, phone_vectors

    rng = np.random.default_rng(seed)
    tl = _random_timeline(rng, n_phones, long_pause_s=long_pause_s)
    p = co.Params(response_lag_s=lag_s)
    t = np.sort(rng.uniform(-0.5, tl.duration_s + 0.5, 1500))
    for got, want in zip(co.dominance_weights(tl, t, params=p), _dense_weights(tl, t, p)):
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(co.critical_holds(tl, t, lead_s=p.lips_lead_s, params=p),
                                  _dense_holds(tl, t, p.lips_lead_s, p))
    # the schedule: plain blend, and the press while a bilabial owns the lips
    phonemes = sorted({ph.phoneme for ph in tl.phones} | {"sil"})
    vectors = {ph: rng.uniform(0, [1, 1, 12]) for ph in phonemes}
    table = VisemeTable(names=NAMES, vectors=vectors)
    sched = co.dominance_schedule(tl, table, params=p)
    lips, jaw = _dense_weights(tl, sched.times_s, p)
    plain = phone_vectors(tl, table)                     # (HH takes the next vowel's vector)
    want = np.where(np.array(NAMES) == JAW, jaw @ plain, lips @ plain)
    bilabial = [i for i, ph in enumerate(tl.phones) if ph.phoneme in co.BILABIALS]
    pressing = _dense_holds(tl, sched.times_s, p.lips_lead_s, p)[:, bilabial].any(axis=1)
    pressed = lips[pressing] @ co.target_vectors(tl, table, params=p)
    want[pressing, :2] = pressed[:, :2]
    np.testing.assert_allclose(sched.values, want, rtol=0, atol=1e-9)


def test_the_band_is_narrow_where_the_utterance_is_long():
    """Long enough that the band must leave phones out: it does, and each row still sums to 1."""
    tl = _random_timeline(np.random.default_rng(7), 400)
    t = np.arange(0.0, tl.duration_s, 0.01)
    for band in co.dominance_band(tl, t):
        assert band.weights.shape == band.columns.shape == (t.size, band.weights.shape[1])
        assert band.weights.shape[1] < len(tl.phones) / 3
        np.testing.assert_allclose(band.weights.sum(axis=1), 1.0)


def test_no_weight_array_spans_all_samples_and_all_phones():
    """The schedule of 1500 phones (about 130 s) never allocates a (samples x phones) array:
    its peak allocation (tracemalloc: numpy reports its buffers) stays under a quarter of one
    such float matrix.  The dense blend held several of them (158 MB each here)."""
    import tracemalloc
    from synth.articulation.visemes import VisemeTable

    rng = np.random.default_rng(11)
    tl = _random_timeline(rng, 1500)
    table = VisemeTable(names=NAMES, vectors={ph: rng.uniform(0, [1, 1, 12]) for ph in
                                              {p.phoneme for p in tl.phones} | {"sil"}})
    n_samples = np.arange(0.0, tl.duration_s + co.DEFAULT.sample_s, co.DEFAULT.sample_s).size
    dense_bytes = n_samples * len(tl.phones) * 8
    tracemalloc.start()
    try:
        sched = co.dominance_schedule(tl, table)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert sched.values.shape == (n_samples, len(NAMES))
    assert peak < dense_bytes / 4, (peak / 1e6, dense_bytes / 1e6)


def test_without_the_hold_critical_phones_are_only_dominant():
    """``Params(critical_hold=False)`` (bench/closure_aids.py's "no hold"): inside M's window
    the weights are the plain dominance blend, so the vowels keep a share; with the hold the
    M owns the lips there.  The press still acts over the window, weighted by M's share."""
    from synth.articulation.visemes import VisemeTable

    tl = _timeline(("sil", 0.1), ("AA", 0.15), ("M", 0.07), ("AO", 0.2), ("sil", 0.1))
    t = np.arange(0.0, tl.duration_s, 0.005)
    p = co.DEFAULT
    m = tl.phones[2]
    own = (t >= m.start_s - p.bilabial_extra_lead_s - p.lips_lead_s) & (t < m.end_s - co.release_s(m, p))
    held, _ = co.dominance_weights(tl, t, params=p)
    free, _ = co.dominance_weights(tl, t, params=co.Params(critical_hold=False))
    assert np.all(held[own, 2] == 1.0)
    assert free[own, 2].max() < 0.99 and free[own][:, [1, 3]].sum(axis=1).min() > 0.01
    np.testing.assert_allclose(free[~own], held[~own], atol=1e-12)
    vectors = {"sil": np.zeros(3), "AA": np.array([0.1, 0.05, 8.0]), "AO": np.array([0.3, 0.05, 6.0]),
               "M": np.array([0.2, 0.4, 5.0])}
    table = VisemeTable(names=NAMES, vectors=vectors)
    p_free = co.Params(critical_hold=False)
    sched = co.dominance_schedule(tl, table, params=p_free)
    lips, _ = co.dominance_weights(tl, sched.times_s, params=p_free)
    plain = np.array([vectors[ph.phoneme] for ph in tl.phones])
    window = co.critical_holds(tl, sched.times_s, lead_s=p.lips_lead_s, params=p_free)[:, 2]
    marg = NAMES.index("orbicularis_marginalis")
    np.testing.assert_allclose(sched.values[window, marg],
                               (lips @ plain)[window, marg] + p.bilabial_press * lips[window, 2])
    # inertia: the vowel after M takes the lips at its own lead, not at M's release
    ins = co.inertia_schedule(tl, table, params=p_free)
    assert ins.times_s.min() >= 0 and np.any(np.isclose(ins.times_s, tl.phones[3].start_s - p.lips_lead_s))
