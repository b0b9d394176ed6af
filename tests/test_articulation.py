"""Articulatory timing: boundary shifts per viseme-class pair, applied and fitted."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from synth.articulation import coarticulation as co
from synth.articulation.boundaries import MAX_SHIFT_FRACTION, articulatory_timeline, boundary_class, boundary_keys
from synth.core.errors import DataFileError, InputError
from synth.fitting.boundary_shifts import blend_lip_measures, fit_boundary_shifts
from synth.model.geometry import build_network
from synth.core.timeline import Phone, Timeline
from synth.articulation.visemes import BOUNDARY_CLASSES, load_visemes


def _timeline(*phones, t0=0.0):
    t, out = t0, []
    for ph, d in phones:
        out.append(Phone(ph, t, t + d))
        t += d
    return Timeline(out)


def _bounds(tl):
    return np.array([p.start_s for p in tl.phones] + [tl.phones[-1].end_s])


def test_no_shifts_is_the_identity():
    tl = _timeline(("sil", 0.2), ("P", 0.1), ("AA", 0.2))
    assert articulatory_timeline(tl, {}) is tl


@pytest.mark.parametrize("shift, moved_to", [
    (-0.05, 0.45),                         # the lips close 50 ms before the acoustic onset
    (0.03, 0.53),                          # ... or after it
    (-0.30, 0.5 - MAX_SHIFT_FRACTION * 0.5),  # capped by the left phone's duration
    (0.30, 0.5 + MAX_SHIFT_FRACTION * 0.1),   # capped by the right phone's duration
])
def test_a_boundary_moves_by_its_class_pairs_shift(shift, moved_to):
    tl = _timeline(("sil", 0.5), ("B", 0.1), ("AA", 0.2))   # B is class PP
    out = articulatory_timeline(tl, {("sil", "PP"): shift})
    np.testing.assert_allclose(_bounds(out), [0.0, moved_to, 0.6, 0.8], atol=1e-12)
    assert [p.phoneme for p in out.phones] == ["sil", "B", "AA"]


def test_classes_key_the_boundaries():
    tl = _timeline(("sil", 0.1), ("HH", 0.05), ("UW", 0.1), ("M", 0.1), ("sil", 0.1))
    assert boundary_keys(tl) == [("sil", "HH"), ("HH", "ou"), ("ou", "PP"), ("PP", "sil")]
    assert boundary_class("sil") == "sil" and boundary_class("HH") in BOUNDARY_CLASSES


def test_max_fraction_must_leave_every_phone_some_duration():
    tl = _timeline(("sil", 0.1), ("P", 0.1))
    with pytest.raises(InputError, match="max_fraction"):
        articulatory_timeline(tl, {("sil", "PP"): -0.01}, max_fraction=0.5)


PHONEMES = ("sil", "P", "AA", "T", "UW", "S", "IY", "HH", "F")
CLASSES = sorted({boundary_class(p) for p in PHONEMES})


@settings(max_examples=200, deadline=None, derandomize=True)
@given(st.lists(st.tuples(st.sampled_from(PHONEMES), st.floats(0.0, 0.3)), min_size=1, max_size=12),
       st.dictionaries(st.tuples(st.sampled_from(CLASSES), st.sampled_from(CLASSES)), st.floats(-0.25, 0.25)),
       st.floats(0.0, 0.49), st.floats(0.0, 5.0))
def test_shifted_timelines_keep_order_ends_and_a_share_of_every_phone(phones, shifts, fraction, t0):
    tl = _timeline(*phones, t0=t0)
    out = articulatory_timeline(tl, shifts, max_fraction=fraction)
    assert [p.phoneme for p in out.phones] == [p.phoneme for p in tl.phones]
    b0, b = _bounds(tl), _bounds(out)
    assert b[0] == b0[0] and b[-1] == b0[-1]
    assert np.all(np.diff(b) >= (1 - 2 * fraction) * np.diff(b0) - 1e-9)
    starts = np.array([p.start_s for p in out.phones])
    ends = np.array([p.end_s for p in out.phones])
    np.testing.assert_allclose(starts[1:], ends[:-1], atol=1e-12)  # still contiguous


def test_fit_recovers_known_lip_timing():
    """Lips that close 60 ms before every acoustic sil->P boundary and 40 ms after every
    AA->M one: the fit finds both, and leaves the boundaries without a true shift alone.

    Only boundaries the blend can see are identifiable: the dominance weights follow the
    phones' centres, and a phone with little dominance (an S over the lips) lets its
    neighbours' boundaries trade places, so the sequence here has none."""
    rng = np.random.default_rng(7)
    truth = {("sil", "PP"): -0.06, ("aa", "PP"): 0.04}
    keys_true = {"sil": (0.0, 0.0), "P": (0.0, 1.0), "M": (0.0, 1.0), "AA": (12.0, -8.0), "IY": (6.0, -3.0)}
    col = {p: j for j, p in enumerate(sorted(keys_true))}
    keys = np.array([keys_true[p] for p in sorted(keys_true)])
    # the synthetic speaker's blend, fixed here rather than following the defaults
    params = replace(co.DEFAULT, bilabial_extra_lead_s=0.0, release_lead_s=0.01)
    data = []
    for _ in range(30):
        seq = [("sil", 0.3)]
        for _ in range(3):
            seq += [("P", rng.uniform(0.06, 0.12)), ("AA", rng.uniform(0.12, 0.2)), ("M", rng.uniform(0.09, 0.12)),
                    ("IY", rng.uniform(0.1, 0.16)), ("sil", rng.uniform(0.2, 0.3))]
        acoustic = _timeline(*seq)
        lips = articulatory_timeline(acoustic, truth)
        t = np.arange(0.0, acoustic.duration_s, 0.04)
        measured = blend_lip_measures(lips, t, keys, col, params) + rng.normal(0.0, 0.05, (t.size, 2))
        data.append((t, measured, acoustic))
    shifts, tokens = fit_boundary_shifts(data, params=params, shrink_tokens=0)
    assert tokens[("sil", "PP")] == 90 and tokens[("aa", "PP")] == 90
    for key, want in truth.items():
        assert shifts[key] == pytest.approx(want, abs=0.012), key
    for key in (("PP", "aa"), ("PP", "ih"), ("ih", "sil")):
        assert abs(shifts[key]) < 0.012, key


def test_the_fitted_table_times_the_lips_and_the_schedule_follows():
    net = build_network()
    table = load_visemes(net.controls)
    assert table.boundary_shifts_s[("sil", "PP")] < -0.05  # the lips close before a P's burst
    tl = _timeline(("sil", 0.5), ("P", 0.1), ("AA", 0.25), ("sil", 0.3))
    marg = table.names.index("orbicularis_marginalis")

    def closing_s(t):
        s = co.control_schedule(tl, t)
        return s.times_s[np.argmax(s.values[:, marg] > 0.5 * s.values[:, marg].max())]

    assert closing_s(table) < closing_s(replace(table, boundary_shifts_s={})) - 0.04


@pytest.mark.parametrize("pairs, message", [
    ({"sil XX": {"shift_s": 0.01}}, "'LEFT RIGHT'"),
    ({"sil": {"shift_s": 0.01}}, "'LEFT RIGHT'"),
    ({"sil PP": {"shift_s": 0.9}}, "out of range"),
    ({"sil PP": {"shift_s": 0.01, "tokens": 0}}, "out of range"),
    ({"sil PP": {"lead": 0.01}}, "unknown key"),
])
def test_boundary_shift_file_errors(tmp_path, pairs, message):
    import yaml
    from synth.core.data import VISEME_PACKAGE, resource_path
    doc = yaml.safe_load(resource_path(VISEME_PACKAGE, "hand_set.yaml").read_text())
    doc["boundary_shifts"] = {"method": "test", "pairs": pairs}
    bad = tmp_path / "v.yaml"
    bad.write_text(yaml.safe_dump(doc))
    with pytest.raises(DataFileError, match=message):
        load_visemes(build_network().controls, bad)
