"""Exports for animation tools: Rhubarb mouth cues from geometry, Oculus viseme weights."""
from __future__ import annotations

import csv
import json
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from synth.output import cues as mc
from synth.output import viseme_weights as vw
from synth import pipeline
from synth import formats
from synth.model.equilibrium import equilibrium
from synth.core.errors import InputError
from synth.core.landmarks import CHIN, CORNER_LEFT, CORNER_RIGHT, LOWER_INNER, POINT_NAMES, UPPER_INNER, X, Y
from synth.display.interior import UPPER_INCISOR_EDGE_MM
from synth.core.timeline import Phone, Timeline
from synth.articulation.visemes import PHONEME_CLASS, PHONEMES, VISEME_CLASSES, schedule_from_timeline

# Rhubarb shape -> the phoneme synth.formats' Rhubarb reader gives it (synth.formats.labels._RHUBARB_TABLE)
READER_PHONEME = {"A": "P", "B": "S", "C": "EH", "D": "AA", "E": "AO", "F": "UW", "G": "F", "H": "L", "X": "sil"}
SHAPE_OF_READER_PHONEME = {v: k for k, v in READER_PHONEME.items()}


@pytest.fixture(scope="module")
def table(hand_set):
    """The Rhubarb rule is checked on the hand-set postures, each made as its textbook shape.
    GRID s1's rounding is mild (UW 0.956 of rest width), so the fitted UW is no pucker by the
    geometric rule, which is the rule reading the speaker correctly."""
    return hand_set


@pytest.fixture(scope="module")
def rest(net):
    return net.landmarks(net.rest_positions_mm)


@pytest.fixture(scope="module")
def targets(net, table):
    """Equilibrium seven points of every phoneme's viseme, (n_phonemes, 7, 2)."""
    return {p: net.landmarks(equilibrium(net, table.vector(p))) for p in PHONEMES}


def _simulate(net, table, phones, fps):
    """Points (F, 7, 2), times (F,), schedule and timeline of an utterance given as (phoneme, dur_s)."""
    t, out = 0.0, []
    for ph, d in phones:
        out.append(Phone(ph, t, t + d))
        t += d
    tl = Timeline(out)
    sched = schedule_from_timeline(tl, table)
    times = pipeline.frame_times(tl.duration_s, fps=fps)
    X = np.array([x.copy() for _, _, x in pipeline.postures(net, sched, times)])
    return net.landmarks(X), times, sched, tl


# ---- classify_shapes -------------------------------------------------------------------------
@pytest.mark.parametrize("phoneme, shape", [
    ("P", "A"), ("B", "A"), ("M", "A"),
    ("F", "G"), ("V", "G"),
    ("UW", "F"), ("W", "F"),
    ("AA", "D"),
    ("EH", "C"), ("AH", "C"), ("AE", "C"),
    ("IY", "B"), ("S", "B"), ("T", "B"), ("K", "B"),
    ("AO", "E"), ("ER", "E"),
    ("sil", "X"),
])
def test_viseme_postures_get_their_rhubarb_shape(targets, rest, phoneme, shape):
    assert mc.classify_shapes(targets[phoneme][None], rest_points_mm=rest) == [shape]


def test_h_only_from_the_l_label_and_only_on_open_unrounded_frames(targets, rest):
    pts = np.array([targets["L"], targets["L"], targets["AA"], targets["P"]])
    assert mc.classify_shapes(pts, rest_points_mm=rest) == ["B", "B", "D", "A"]
    assert mc.classify_shapes(pts, rest_points_mm=rest, phonemes=["L", "T", "L", "L"]) == ["H", "B", "D", "A"]


def test_the_label_never_decides_anything_else(targets, rest):
    pts = np.array([targets[p] for p in ("AA", "P", "UW", "F")])
    wrong = ["P", "AA", "S", "sil"]
    assert mc.classify_shapes(pts, rest_points_mm=rest, phonemes=wrong) == mc.classify_shapes(pts, rest_points_mm=rest)


def _posture(rest, *, aperture=0.0, width_scale=1.0, upper_lift=0.0, chin_drop=0.0):
    """A synthetic posture: the rest points with the inner lips parted and the corners scaled."""
    p = rest.copy()
    p[[CORNER_LEFT, CORNER_RIGHT], X] *= width_scale
    p[UPPER_INNER, Y] += upper_lift
    p[LOWER_INNER, Y] = p[UPPER_INNER, Y] - aperture
    p[CHIN, Y] -= chin_drop
    return p


@pytest.mark.parametrize("kwargs, shape", [
    ({}, "X"),
    ({"aperture": 0.25}, "X"),                      # touching: within the contact threshold
    ({"aperture": -0.2, "width_scale": 0.95}, "A"),  # pressed, corners drawn in 1.25 mm
    ({"aperture": 0.2, "width_scale": 1.06}, "A"),   # closed but spread: not at rest
    ({"aperture": 0.5}, "B"),
    ({"aperture": 5.9, "chin_drop": 5.0}, "B"),
    ({"aperture": 6.1, "chin_drop": 6.0}, "C"),
    ({"aperture": 12.4, "chin_drop": 12.0}, "C"),
    ({"aperture": 12.6, "chin_drop": 12.0}, "D"),
    ({"aperture": 2.0, "width_scale": 0.80, "chin_drop": 2.0}, "F"),
    ({"aperture": 2.0, "width_scale": 0.90, "chin_drop": 2.0}, "E"),
    # jaw-corrected: 13 mm of jaw explains a 10 % narrower mouth, so this is an open C, not E
    ({"aperture": 11.0, "width_scale": 0.90, "chin_drop": 13.0}, "C"),
    # lower lip 0.2 mm above the upper incisor edge, upper lip lifted 0.8 mm: labiodental
    ({"aperture": 0.8 - UPPER_INCISOR_EDGE_MM - 0.2, "upper_lift": 0.8, "chin_drop": 2.5}, "G"),
    # same lower lip, upper lip not lifted (W-like): no teeth show
    ({"aperture": -UPPER_INCISOR_EDGE_MM - 0.2, "upper_lift": 0.0, "chin_drop": 2.5}, "B"),
])
def test_rule_thresholds_on_synthetic_postures(rest, kwargs, shape):
    assert mc.classify_shapes(_posture(rest, **kwargs)[None], rest_points_mm=rest) == [shape]


def test_jaw_argument_overrides_the_chin(rest):
    p = _posture(rest, aperture=4.0, width_scale=0.90)  # chin not moved
    assert mc.classify_shapes(p[None], rest_points_mm=rest) == ["E"]
    assert mc.classify_shapes(p[None], rest_points_mm=rest, jaw_mm=np.array([14.0])) == ["B"]


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(st.floats(-3, 3), min_size=14, max_size=14), st.floats(-1.0, 16.0))
def test_any_posture_gets_one_shape_and_contact_means_closed(rest, noise, aperture):
    p = _posture(rest, aperture=aperture) + np.reshape(noise, (7, 2))
    shape = mc.classify_shapes(p[None], rest_points_mm=rest)[0]
    assert shape in mc.SHAPES and shape != "H"
    closed = p[UPPER_INNER, Y] - p[LOWER_INNER, Y] <= mc.CONTACT_MM
    assert (shape in ("A", "X")) == closed


@pytest.mark.parametrize("bad, message", [
    (dict(points_mm=np.zeros((3, 6, 2))), "expected (F, 7, 2)"),
    (dict(points_mm=np.full((1, 7, 2), np.nan)), "non-finite"),
    (dict(points_mm=np.zeros((2, 7, 2)), phonemes=["L"]), "one per frame"),
    (dict(points_mm=np.zeros((2, 7, 2)), jaw_mm=np.zeros(3)), "jaw_mm"),
])
def test_classify_rejects_bad_input(rest, bad, message):
    with pytest.raises(InputError, match=message.replace("(", r"\(").replace(")", r"\)")):
        mc.classify_shapes(rest_points_mm=rest, **bad)


def test_an_utterance_closes_for_p_touches_teeth_for_f_and_opens_for_aa(net, table, rest):
    phones = [("sil", 0.1), ("F", 0.1), ("AA", 0.2), ("P", 0.1), ("UW", 0.2), ("sil", 0.3)]
    pts, times, _, tl = _simulate(net, table, phones, 30)
    shapes = np.array(mc.classify_shapes(pts, rest_points_mm=rest, phonemes=tl.phonemes_at(times)))
    for phone, shape in zip(tl.phones[1:5], "GDAF"):
        # the posture lags the label (the model's inertia: a closure from AA takes ~80 ms)
        during = (times >= phone.start_s) & (times < phone.end_s + 0.05)
        assert shape in shapes[during], (phone.phoneme, shapes.tolist())
    assert shapes[0] == "X" and shapes[-1] == "X"


# ---- shape_cues ------------------------------------------------------------------------------
def _runs(cues):
    return [(c.shape, round(c.start_s * 10), round(c.end_s * 10)) for c in cues]


@pytest.mark.parametrize("shapes, expected", [
    ("XXBBCC", [("X", 0, 2), ("B", 2, 4), ("C", 4, 6)]),
    ("BBCBB", [("B", 0, 5)]),                   # one-frame excursion and back: flicker
    ("BBCBCBB", [("B", 0, 7)]),                 # flicker a fold creates is folded too
    ("BBCDD", [("B", 0, 2), ("C", 2, 3), ("D", 3, 5)]),  # an in-between stays
    ("BBABB", [("B", 0, 2), ("A", 2, 3), ("B", 3, 5)]),  # a closure is never dropped
    ("CCGCC", [("C", 0, 2), ("G", 2, 3), ("C", 3, 5)]),  # nor a labiodental
    ("B", [("B", 0, 1)]),
])
def test_cues_are_runs_without_flicker(shapes, expected):
    # at 10 fps a frame is 0.1 s: use a minimum of 0.15 s so one frame counts as short
    assert _runs(mc.shape_cues(list(shapes), fps=10, min_cue_s=0.15)) == expected


def test_cues_cover_zero_to_duration():
    cues = mc.shape_cues(list("XBBX"), fps=30, duration_s=0.12)
    assert cues[0].start_s == 0 and cues[-1].end_s == pytest.approx(0.12)
    assert all(a.end_s == b.start_s for a, b in zip(cues, cues[1:]))
    assert all(a.shape != b.shape for a, b in zip(cues, cues[1:]))


def test_a_last_frame_shorter_than_a_millisecond_joins_the_cue_before():
    # 4 frames at 30 fps end at 0.1333 s; audio 0.4 ms longer than 3 frames leaves a sliver
    cues = mc.shape_cues(list("XBBD"), fps=30, duration_s=0.1 + 0.0004)
    assert [c.shape for c in cues] == ["X", "B"] and cues[-1].end_s == pytest.approx(0.1004)
    mc.format_cues(cues, fmt="tsv", duration_s=0.1004)  # writable


def test_min_cue_zero_keeps_every_run():
    assert len(mc.shape_cues(list("BCB"), fps=30, min_cue_s=0)) == 3
    assert len(mc.shape_cues(list("BCB"), fps=30)) == 1


@pytest.mark.parametrize("kwargs, message", [
    (dict(shapes=[], fps=30), "at least one"),
    (dict(shapes=["Q"], fps=30), "'Q' is unknown"),
    (dict(shapes=["A", "B"], fps=0), "fps 0"),
    (dict(shapes=["A", "B"], fps=10, duration_s=0.05), "ends before the last"),
    (dict(shapes=["A"], fps=10, duration_s=0.0005), "ends before the last"),
])
def test_shape_cues_rejects_bad_input(kwargs, message):
    with pytest.raises(InputError, match=message):
        mc.shape_cues(**kwargs)


# ---- cue files -------------------------------------------------------------------------------
CUES = (mc.MouthCue(0.0, 0.1, "X"), mc.MouthCue(0.1, 2 / 15, "A"), mc.MouthCue(2 / 15, 0.3, "D"),
        mc.MouthCue(0.3, 0.45, "G"), mc.MouthCue(0.45, 0.5, "X"))


def test_tsv_is_rhubarbs(tmp_path):
    path = mc.write_cues(tmp_path / "c.tsv", CUES, fps=30, duration_s=0.5)
    lines = path.read_text().splitlines()
    assert lines == ["0.000\tX", "0.100\tA", "0.133\tD", "0.300\tG", "0.450\tX", "0.500\tX"]


def test_json_is_rhubarbs(tmp_path):
    path = mc.write_cues(tmp_path / "c.json", CUES, fps=30, duration_s=0.5, source_name="C:\\av\\hi \"x\".wav")
    doc = json.loads(path.read_text())
    assert doc["metadata"] == {"soundFile": "C:\\av\\hi \"x\".wav", "duration": 0.5}
    assert [(c["start"], c["end"], c["value"]) for c in doc["mouthCues"]] == [
        (0.0, 0.1, "X"), (0.1, 0.133, "A"), (0.133, 0.3, "D"), (0.3, 0.45, "G"), (0.45, 0.5, "X")]


def test_xml_is_rhubarbs(tmp_path):
    path = mc.write_cues(tmp_path / "c.xml", CUES, fps=30, duration_s=0.5, source_name="a & b <c>.wav")
    assert path.read_text().startswith('<?xml version="1.0" encoding="utf-8"?>\n<rhubarbResult>\n')
    root = ET.parse(path).getroot()
    assert root.tag == "rhubarbResult"
    assert root.findtext("metadata/soundFile") == "a & b <c>.wav"
    assert root.findtext("metadata/duration") == "0.500"
    cues = [(float(e.get("start")), float(e.get("end")), e.text) for e in root.find("mouthCues")]
    assert cues == [(0.0, 0.1, "X"), (0.1, 0.133, "A"), (0.133, 0.3, "D"), (0.3, 0.45, "G"), (0.45, 0.5, "X")]


def test_dat_is_moho_switch_data_with_1_based_frames(tmp_path):
    path = mc.write_cues(tmp_path / "c.dat", CUES, fps=30, duration_s=0.5)
    lines = path.read_text().splitlines()
    # frame k (0-based, at k/30 s) is line number k + 1; 2/15 s is frame 4 exactly
    assert lines == ["MohoSwitch1", "1 X", "4 A", "5 D", "10 G", "14 X", "16 X"]


def test_dat_skips_cues_on_a_frame_already_written_and_bumps_the_end(tmp_path):
    cues = (mc.MouthCue(0.0, 0.01, "B"), mc.MouthCue(0.01, 0.02, "C"), mc.MouthCue(0.02, 0.5, "D"),
            mc.MouthCue(0.5, 0.51, "E"))
    text = mc.format_cues(cues, fmt="dat", duration_s=0.51, fps=10)
    # 0.0, 0.01 and 0.02 s all fall in frame 1: the first cue there wins, as in Rhubarb;
    # 0.5 and the end 0.51 s share frame 6, so the closing X moves to frame 7
    assert text.splitlines() == ["MohoSwitch1", "1 B", "6 E", "7 X"]


def test_dat_preston_blair_names(tmp_path):
    path = mc.write_cues(tmp_path / "c.dat", CUES, fps=30, duration_s=0.5, preston_blair=True)
    assert [line.split()[1] for line in path.read_text().splitlines()[1:]] == ["rest", "MBP", "AI", "FV", "rest", "rest"]


@pytest.mark.parametrize("fmt", ["rhubarb", None])  # None: the reader recognises them itself
@pytest.mark.parametrize("suffix", [".tsv", ".json"])
def test_tsv_and_json_read_back_with_the_timing_reader(tmp_path, suffix, fmt):
    path = mc.write_cues(tmp_path / f"c{suffix}", CUES, fps=30, duration_s=0.5)
    tl = formats.read_timing(path, fmt=fmt)
    assert [SHAPE_OF_READER_PHONEME[p.phoneme] for p in tl.phones] == [c.shape for c in CUES]
    np.testing.assert_allclose([p.start_s for p in tl.phones], [c.start_s for c in CUES], atol=1e-3)
    assert tl.phones[-1].end_s == pytest.approx(0.5)


@st.composite
def cue_lists(draw):
    """Contiguous cues on a millisecond grid, no two neighbours alike, 2 ms or longer."""
    n = draw(st.integers(1, 25))
    shapes = [draw(st.sampled_from(mc.SHAPES))]
    for _ in range(n - 1):
        shapes.append(draw(st.sampled_from([s for s in mc.SHAPES if s != shapes[-1]])))
    lengths = draw(st.lists(st.integers(2, 900), min_size=n, max_size=n))
    edges = np.concatenate([[0], np.cumsum(lengths)]) / 1000.0
    return tuple(mc.MouthCue(float(a), float(b), s) for a, b, s in zip(edges, edges[1:], shapes)), float(edges[-1])


@settings(max_examples=150, deadline=None)
@given(cue_lists(), st.sampled_from(["tsv", "json"]))
def test_random_cues_round_trip_through_the_rhubarb_reader(data, fmt):
    cues, duration = data
    text = mc.format_cues(cues, fmt=fmt, duration_s=duration, source_name="x.wav")
    tl = formats.parse_timing(text, fmt="rhubarb", name=f"cues.{fmt}")
    got = [(SHAPE_OF_READER_PHONEME[p.phoneme], p.start_s, p.end_s) for p in tl.phones]
    want = [(c.shape, c.start_s, c.end_s) for c in cues]
    assert [g[0] for g in got] == [w[0] for w in want]
    np.testing.assert_allclose([g[1:] for g in got], [w[1:] for w in want], atol=1e-9)


@settings(max_examples=60, deadline=None)
@given(cue_lists(), st.floats(10, 120))
def test_dat_frames_are_increasing_and_1_based(data, fps):
    cues, duration = data
    lines = mc.format_cues(cues, fmt="dat", duration_s=duration, fps=fps).splitlines()
    assert lines[0] == "MohoSwitch1"
    frames = [int(line.split()[0]) for line in lines[1:]]
    assert frames[0] == 1 and all(b > a for a, b in zip(frames, frames[1:]))
    assert lines[-1].split()[1] == "X"


@pytest.mark.parametrize("cues, duration, message", [
    ((), 1.0, "at least one"),
    ((mc.MouthCue(0.1, 0.5, "A"),), 0.5, "expected 0"),
    ((mc.MouthCue(0.0, 0.2, "A"), mc.MouthCue(0.3, 0.5, "B")), 0.5, "contiguous"),
    ((mc.MouthCue(0.0, 0.2, "A"),), 0.5, "expected the duration"),
    ((mc.MouthCue(0.0, 0.2, "A"), mc.MouthCue(0.2, 0.2004, "B"), mc.MouthCue(0.2004, 0.5, "C")), 0.5,
     "shorter than the files' time resolution"),
])
def test_bad_cues_raise_and_write_nothing(tmp_path, cues, duration, message):
    with pytest.raises(InputError, match=message):
        mc.write_cues(tmp_path / "c.tsv", cues, fps=30, duration_s=duration)
    assert list(tmp_path.iterdir()) == []


def test_unknown_cue_extension(tmp_path):
    with pytest.raises(InputError, match=r"expected one of \.tsv, \.json, \.xml, \.dat"):
        mc.write_cues(tmp_path / "c.txt", CUES, fps=30, duration_s=0.5)


def test_bad_mouth_cue():
    with pytest.raises(InputError, match="'Z' is unknown"):
        mc.MouthCue(0.0, 1.0, "Z")
    with pytest.raises(InputError, match="start < end"):
        mc.MouthCue(0.5, 0.5, "A")


def test_export_cues_end_to_end(net, table, rest, tmp_path):
    pts, times, _, tl = _simulate(net, table, [("sil", 0.1), ("P", 0.1), ("AA", 0.25), ("sil", 0.25)], 30)
    path = mc.export_cues(tmp_path / "doc.tsv", points_mm=pts, rest_points_mm=rest, fps=30,
                          duration_s=tl.duration_s, phonemes=tl.phonemes_at(times))
    lines = path.read_text().splitlines()
    shapes = [line.split("\t")[1] for line in lines]
    assert shapes[0] == "X" and "A" in shapes and "D" in shapes and shapes[-1] == "X"
    assert float(lines[-1].split("\t")[0]) == pytest.approx(tl.duration_s, abs=1e-3)


# ---- viseme weights --------------------------------------------------------------------------
def test_columns_are_mpeg4_oculus_order():
    assert vw.VISEME_COLUMNS == ("sil", "PP", "FF", "TH", "DD", "kk", "CH", "SS", "nn", "RR", "aa", "E",
                                 "ih", "oh", "ou")


@pytest.fixture(scope="module")
def sentence(net, table):
    phones = [("sil", 0.08), ("W", 0.07), ("AH", 0.1), ("T", 0.05), ("S", 0.07), ("AH", 0.12), ("P", 0.1),
              ("D", 0.03), ("AA", 0.24), ("K", 0.05), ("sil", 0.1), ("HH", 0.06), ("OW", 0.2), ("F", 0.08),
              ("IY", 0.15), ("sil", 0.2)]
    pts, times, sched, tl = _simulate(net, table, phones, 30)
    return pts, times, sched, vw.viseme_weights(net, sched, times_s=times, points_mm=pts)


def test_weights_are_a_distribution_per_frame(sentence):
    _, times, _, w = sentence
    assert w.shape == (times.size, 15)
    assert np.all(w >= 0) and np.all(w <= 1)
    np.testing.assert_allclose(w.sum(axis=1), 1.0, atol=1e-12)


def test_weights_start_and_end_at_sil(sentence):
    *_, w = sentence
    assert w[0, 0] == pytest.approx(1.0) and w[-1, 0] > 0.99


def test_superposition_prior_is_a_distribution(sentence):
    _, times, sched, _ = sentence
    prior, initial_rest = vw.superposition_weights(sched, times)
    assert np.all(prior >= 0) and np.all(initial_rest >= 0)
    np.testing.assert_allclose(prior.sum(axis=1) + initial_rest, 1.0, atol=1e-12)


def test_weights_follow_the_spoken_classes(sentence):
    _, times, sched, w = sentence
    col = {c: j for j, c in enumerate(vw.VISEME_COLUMNS)}
    # the class heard most of a long phone has the largest weight by its end
    for label, cls in (("AA", "aa"), ("OW", "oh"), ("IY", "ih"), ("P", "PP")):
        i = sched.labels.index(label)
        end = sched.times_s[i + 1]
        k = np.searchsorted(times, end) - 1
        assert np.argmax(w[k]) == col[cls], (label, dict(zip(vw.VISEME_COLUMNS, np.round(w[k], 2))))


def test_hh_goes_to_the_next_vowels_class(sentence):
    _, times, sched, w = sentence
    kk = vw.VISEME_COLUMNS.index("kk")
    i = sched.labels.index("HH")
    during = (times >= sched.times_s[i]) & (times < sched.times_s[i + 1] + 0.1)
    assert w[during, kk].max() < 0.05


def _class_rig(net, table, rest):
    """A blendshape rig of the classes' postures: weights (F, 15) -> seven points from rest (F, 7, 2)."""
    rep = np.array([(net.landmarks(equilibrium(net, table.vector(members[0]))) - rest).ravel()
                    for members in VISEME_CLASSES.values()])
    return lambda w: (np.asarray(w) @ rep).reshape(-1, 7, 2)


def test_weights_reconstruct_the_simulated_posture(net, table, rest):
    """A blendshape rig of the classes' postures, driven by the weights, follows the model to
    within docs/exports.md's 0.3 mm (median of the largest point error per frame), here for an onset
    schedule (schedule_from_timeline) of class representatives on the hand-set table."""
    # every phone is its class's representative, so the rig's shapes are the model's targets
    phones = [("sil", 0.08), ("P", 0.08), ("AA", 0.15), ("T", 0.05), ("S", 0.07), ("EH", 0.1), ("K", 0.06),
              ("AO", 0.12), ("N", 0.06), ("UW", 0.1), ("F", 0.08), ("IH", 0.1), ("R", 0.06), ("CH", 0.08),
              ("TH", 0.07), ("AA", 0.12), ("sil", 0.2)]
    pts, times, sched, _ = _simulate(net, table, phones, 30)
    rig = _class_rig(net, table, rest)

    def rig_error_mm(w):
        return np.linalg.norm(rig(w) - (pts - rest), axis=2).max(axis=1)

    err = rig_error_mm(vw.viseme_weights(net, sched, times_s=times, points_mm=pts))
    # measured: median 0.264 mm, 90th percentile 1.30 mm (largest point error per frame); with
    # the packaged (fitted) table instead the median is 0.36 mm
    assert np.median(err) <= 0.3 and np.percentile(err, 90) <= 1.4
    # timing alone (the superposition prior, 0.54 mm median) follows the posture less well
    prior, initial_rest = vw.superposition_weights(sched, times)
    w_prior = np.zeros((times.size, 15))
    w_prior[:, 0] = initial_rest
    for i, label in enumerate(sched.labels):
        w_prior[:, vw.VISEME_COLUMNS.index(PHONEME_CLASS[label])] += prior[:, i]
    assert np.median(err) < 0.75 * np.median(rig_error_mm(w_prior))


def test_says_viseme_export_drives_a_class_rig_to_the_model(tmp_path):
    """README's figure as say makes it: the weights of ``--export-visemes`` (default table and
    coarticulation), on a class rig, follow the run's own track to within 0.84 mm (median,
    measured).  The unmixing's step-response prior does not anticipate as the dominance blend
    does, hence more than the 0.3 mm of a step-driven model; unmixed onto the dominance
    schedule's 10 ms knots instead of the phones it was 2.2 mm."""
    out, track, weights = tmp_path / "d.mp4", tmp_path / "d.csv", tmp_path / "d_w.csv"
    pipeline.say("what's up doc", output=out, options=pipeline.Options(track=track, export_visemes=weights,
                                                                       quality="draft"))
    scene = pipeline.build_scene()
    rest = scene.net.landmarks(scene.net.rest_positions_mm)
    points = np.array([[[float(r[f"{p}_x_mm"]), float(r[f"{p}_y_mm"])] for p in POINT_NAMES]
                       for r in csv.DictReader(track.open())])
    w = np.array([[float(r[c]) for c in vw.VISEME_COLUMNS] for r in csv.DictReader(weights.open())])
    err = np.linalg.norm(_class_rig(scene.net, scene.visemes, rest)(w) - (points - rest), axis=2).max(axis=1)
    assert np.median(err) <= 0.9


@pytest.mark.parametrize("vowel, cls", [("AA", "aa"), ("AE", "aa"), ("IY", "ih"), ("UW", "ou"), ("AO", "oh"),
                                        ("EH", "E")])
def test_a_held_vowel_converges_to_its_class(net, table, vowel, cls):
    pts, times, sched, _ = _simulate(net, table, [("sil", 0.05), ("P", 0.08), (vowel, 0.6)], 30)
    w = vw.viseme_weights(net, sched, times_s=times, points_mm=pts)
    assert w[-1, vw.VISEME_COLUMNS.index(cls)] > 0.98


def test_transitions_are_continuous(net, table):
    """The largest frame-to-frame change shrinks with the frame interval: no jumps.

    T then S (look-alike targets) and a 30 ms D before AA are where an unregularised unmixing
    jumps between targets or takes up a newly begun segment at once.
    """
    phones = [("sil", 0.05), ("AH", 0.12), ("T", 0.045), ("S", 0.07), ("AH", 0.15), ("D", 0.03), ("AA", 0.1),
              ("UW", 0.12), ("P", 0.1), ("sil", 0.1)]
    steps = {}
    for fps in (120, 240):
        pts, times, sched, _ = _simulate(net, table, phones, fps)
        w = vw.viseme_weights(net, sched, times_s=times, points_mm=pts)
        steps[fps] = np.abs(np.diff(w, axis=0)).max()
    # measured: 0.27 at 120 fps, 0.14 at 240 fps
    assert steps[240] < 0.2
    assert steps[240] < 0.6 * steps[120]


def test_simulates_when_not_given_points(net, table):
    pts, times, sched, _ = _simulate(net, table, [("sil", 0.05), ("M", 0.1), ("AA", 0.1)], 30)
    np.testing.assert_allclose(vw.viseme_weights(net, sched, times_s=times),
                               vw.viseme_weights(net, sched, times_s=times, points_mm=pts), atol=1e-9)


def test_viseme_weights_rejects_bad_input(net, table):
    sched = schedule_from_timeline(Timeline([Phone("AA", 0.0, 0.1)]), table)
    with pytest.raises(InputError, match="one per time"):
        vw.viseme_weights(net, sched, times_s=np.array([0.0, 0.1]), points_mm=np.zeros((3, 7, 2)))
    with pytest.raises(InputError, match="non-decreasing"):
        vw.viseme_weights(net, sched, times_s=np.array([0.1, 0.0]))


def test_viseme_csv(tmp_path, sentence):
    _, times, _, w = sentence
    path = vw.write_viseme_weights(tmp_path / "v.csv", times, w)
    rows = list(csv.reader(path.open()))
    assert rows[0] == ["frame", "time_s", *vw.VISEME_COLUMNS]
    assert len(rows) == times.size + 1
    assert [int(r[0]) for r in rows[1:]] == list(range(times.size))
    np.testing.assert_allclose([float(r[1]) for r in rows[1:]], times, atol=1e-6)
    np.testing.assert_allclose(np.array([[float(v) for v in r[2:]] for r in rows[1:]]), w, atol=1e-6)


@pytest.mark.parametrize("name, times, weights, message", [
    ("v.txt", np.zeros(2), np.zeros((2, 15)), "expected .csv"),
    ("v.csv", np.zeros(2), np.zeros((2, 14)), "expected \\(F, 15\\)"),
    ("v.csv", np.zeros(1), np.full((1, 15), np.nan), "not finite"),
])
def test_viseme_csv_rejects_bad_input(tmp_path, name, times, weights, message):
    with pytest.raises(InputError, match=message):
        vw.write_viseme_weights(tmp_path / name, times, weights)
    assert list(tmp_path.iterdir()) == []


# ---- the JSON track's contour (written by synth.output.track) -----------------------------------------
def test_json_track_holds_the_full_lip_contour(tmp_path, net):
    track = tmp_path / "t.json"
    tl = Timeline([Phone("sil", 0.0, 0.05), Phone("AA", 0.05, 0.3)])
    opts = pipeline.Options(track=track, fps=10, audio=False, quality="draft")
    pipeline.animate(tl, tmp_path / "t.mp4", options=opts)
    doc = json.loads(track.read_text())
    assert set(doc["contour_names"]) == {"upper_inner", "upper_outer", "lower_inner", "lower_outer"}
    mid = net.segments // 2
    for frame in doc["frames"]:
        pts = frame["points_mm"]
        for row in doc["contour_names"]:
            c = np.array(frame["contour_mm"][row])
            assert c.shape == (net.segments + 1, 2)
            # corner to corner, through the row's midline point
            np.testing.assert_allclose(c[0], pts["corner_left"], atol=1e-5)
            np.testing.assert_allclose(c[-1], pts["corner_right"], atol=1e-5)
            np.testing.assert_allclose(c[mid], pts[row], atol=1e-5)
    assert POINT_NAMES == tuple(doc["point_names"])
    # the last frame is open on AA: the inner contours are apart at the midline
    last = doc["frames"][-1]["contour_mm"]
    assert last["upper_inner"][mid][1] - last["lower_inner"][mid][1] > 5.0


# ---- viseme weights: each frame unmixes only the segments near it ------------------------------
def test_windowed_unmixing_equals_the_one_over_every_segment(net, sentence, monkeypatch):
    """The sentence (1.75 s) is longer than the window (0.49 s): the frames at its end leave out
    the segments before 1.2 s, and get the weights they got with every segment in view."""
    pts, times, sched, windowed = sentence
    assert vw._segment_reach_s(vw.RESPONSE_RAD_S) == pytest.approx(0.486, abs=1e-3)
    monkeypatch.setattr(vw, "_segment_reach_s", lambda omega_rad_s: np.inf)
    every = vw.viseme_weights(net, sched, times_s=times, points_mm=pts)
    np.testing.assert_allclose(windowed, every, rtol=0, atol=1e-9)


def test_viseme_weights_allocate_no_frames_by_segments_array(net):
    """3000 segments (30 s of 10 ms knots, as say's schedules have) and 900 frames: the peak
    allocation stays under a quarter of one (frames x segments) float array, of which the
    dense prior and envelopes held several."""
    import tracemalloc
    from synth.core.controls import ControlSchedule

    rng = np.random.default_rng(5)
    space = net.controls
    vectors = np.array([space.rest(), space.vector(jaw_mm=8.0), space.vector(orbicularis_marginalis=0.5)])
    n_segments, fps = 3000, 30
    values = vectors[rng.integers(0, 3, n_segments)]
    labels = tuple(rng.choice(["sil", "AA", "P"], n_segments))
    sched = ControlSchedule(np.arange(n_segments) * 0.01, values, space.names, labels)
    times = np.arange(n_segments // 100 * fps) / fps
    rest = net.landmarks(net.rest_positions_mm)
    points = rest[None] + rng.normal(0.0, 0.5, (times.size, 7, 2))
    vw.viseme_weights(net, sched, times_s=times[:2], points_mm=points[:2])   # warm the model's caches
    tracemalloc.start()
    try:
        w = vw.viseme_weights(net, sched, times_s=times, points_mm=points)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert w.shape == (times.size, 15)
    assert peak < times.size * n_segments * 8 / 4, peak / 1e6
