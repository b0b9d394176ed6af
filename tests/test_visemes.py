"""The viseme table and the model's geometry: postures look right, data files validate."""
from __future__ import annotations

import numpy as np
import pytest

from synth.articulation.coarticulation import target_vectors
from synth.model.equilibrium import equilibrium
from synth.core.errors import DataFileError
from synth.core.landmarks import CORNER_LEFT, CORNER_RIGHT, LOWER_INNER, UPPER_INNER, X, Y
from synth.model.geometry import build_network
from synth.model.spec import load_muscle_model
from synth.display.interior import UPPER_INCISOR_EDGE_MM
from synth.core.timeline import Phone, Timeline
from synth.articulation.visemes import PHONEMES, load_visemes, schedule_from_timeline

REST_WIDTH_MM = 50.0


@pytest.fixture(scope="module")
def postures(net, table):
    return {p: net.landmarks(equilibrium(net, table.vector(p))) for p in PHONEMES}


def _aperture(pts):
    return pts[UPPER_INNER, Y] - pts[LOWER_INNER, Y]


def _width(pts):
    return pts[CORNER_RIGHT, X] - pts[CORNER_LEFT, X]


def test_table_covers_every_phoneme_with_provenance(table):
    assert set(table.vectors) == set(PHONEMES)
    assert all(table.meta[p]["source"] for p in PHONEMES)


@pytest.mark.parametrize("phoneme", ["P", "B", "M"])
def test_bilabials_close(postures, phoneme):
    assert _aperture(postures[phoneme]) <= 0.3


@pytest.mark.parametrize("phoneme", ["F", "V"])
def test_labiodentals_put_the_lower_lip_to_the_upper_teeth(postures, phoneme):
    lower_lip = postures[phoneme][LOWER_INNER, Y]
    assert abs(lower_lip - UPPER_INCISOR_EDGE_MM) <= 1.0
    assert _aperture(postures[phoneme]) > 0.5  # the upper lip is lifted off the teeth


# The fitted default table is checked against what GRID s1 does, not against textbook shapes.
# The speaker's median at the target frames of the fitting set (width as a fraction of rest,
# inner aperture): UW 0.956 / 4.6 mm, OW 0.969, W 0.950, IY 1.018, EY 1.040, AA 9.9 mm, AE 9.1 mm
# (fitting set, target frames of synth.fitting.targets.target_frame).
# Rounding and spreading are mild in this speaker; the fitted keys are the blend's targets that
# reproduce whole tracks (synth.fitting.targets.trajectory_targets), which for AE opens less than its
# peak frames (7.2 mm on the default rest shape), so "opens wide" is 6 mm.  The hand-set table
# keeps the textbook thresholds (test_hand_set_postures).
#
# Rounded vowels: the bounds sit 0.005 of the rest width (0.25 mm) from what the packaged table
# gives on the default model (measured: width UW 46.89 mm = 0.938 of rest, OW 48.27 = 0.965,
# W 47.85 = 0.957, IY 50.72 = 1.014, so UW is 7.7 % of rest narrower than IY, OW 4.9 %, W 5.7 %).
# Opening the jaw alone narrows the mouth too (AA 0.969, AE 0.962 of rest), so the lips'
# own rounding is the jaw-corrected ratio of the cue export (synth.output.cues.shape_features:
# width + 0.37 mm per mm of jaw): UW 0.960, W 0.957, but OW 1.005, i.e. the packaged OW's
# narrowing is all its 5.4 mm of jaw; the cue export (rounded below 0.95) calls it unrounded.
ROUNDED = [  # phoneme, width / rest at most, (IY - width) / rest at least, jaw-corrected at most
    ("UW", 0.943, 0.072, 0.965),
    ("OW", 0.970, 0.044, 1.010),
    ("W", 0.962, 0.052, 0.962),
]


@pytest.fixture(scope="module")
def rounding(net, table):
    """Jaw-corrected width ratio (synth.output.cues.shape_features) of each phoneme's posture."""
    from synth.output.cues import shape_features

    rest = net.landmarks(net.rest_positions_mm)
    out = {}
    for p in ("UW", "OW", "W", "IY"):
        X = equilibrium(net, table.vector(p))
        jaw = net.rest_positions_mm[net.jaw_body, 1] - X[net.jaw_body, 1]
        out[p] = float(shape_features(net.landmarks(X)[None], rest_points_mm=rest,
                                      jaw_mm=np.array([jaw]))["rounding_ratio"][0])
    return out


@pytest.mark.parametrize("phoneme, width_max, narrower_min, rounding_max", ROUNDED)
def test_rounded_vowels_narrow_the_mouth(postures, rounding, phoneme, width_max, narrower_min, rounding_max):
    width = _width(postures[phoneme])
    assert width <= width_max * REST_WIDTH_MM
    assert _width(postures["IY"]) - width >= narrower_min * REST_WIDTH_MM
    assert rounding[phoneme] <= rounding_max
    assert rounding[phoneme] <= rounding["IY"] - 0.05  # IY 1.067: 0.062 (OW) to 0.110 (W) above


@pytest.mark.parametrize("phoneme", ["AA", "AE"])
def test_open_vowels_open_wide(postures, phoneme):
    assert _aperture(postures[phoneme]) >= 6.0
    assert _aperture(postures[phoneme]) > 1.3 * _aperture(postures["UW"])


def test_spread_vowel_widens(postures):
    assert _width(postures["IY"]) > REST_WIDTH_MM
    assert _width(postures["EY"]) > REST_WIDTH_MM


def test_hand_set_postures(net, hand_set):
    P = {p: net.landmarks(equilibrium(net, hand_set.vector(p))) for p in ("P", "B", "M", "UW", "OW", "W", "AA", "AE", "IY")}
    assert all(_aperture(P[p]) <= 0.3 for p in ("P", "B", "M"))
    assert all(_width(P[p]) <= 0.85 * REST_WIDTH_MM for p in ("UW", "OW", "W"))
    assert all(_aperture(P[p]) >= 8.0 for p in ("AA", "AE"))
    assert _width(P["IY"]) >= 1.05 * REST_WIDTH_MM


def test_schedule_switches_at_onsets_and_hh_takes_next_vowel(table):
    tl = Timeline([Phone("sil", 0, 0.1), Phone("HH", 0.1, 0.15), Phone("AA", 0.15, 0.3), Phone("sil", 0.3, 0.5)])
    s = schedule_from_timeline(tl, table)
    assert list(s.times_s) == [0.0, 0.1, 0.15, 0.3]
    np.testing.assert_array_equal(s.at(0.12), table.vector("AA"))
    np.testing.assert_array_equal(s.at(0.05), table.vector("sil"))


def test_schedule_switches_to_given_vectors_one_per_phone(table):
    from synth.core.errors import InputError
    tl = Timeline([Phone("sil", 0, 0.1), Phone("B", 0.1, 0.2), Phone("AA", 0.2, 0.3)])
    vectors = np.stack([table.vector("sil"), table.vector("M"), table.vector("IY")])
    s = schedule_from_timeline(tl, table, vectors=vectors)
    assert list(s.times_s) == [0.0, 0.1, 0.2] and s.labels == ("sil", "B", "AA")
    np.testing.assert_array_equal(s.at(0.15), table.vector("M"))
    with pytest.raises(InputError, match=r"vectors have shape \(2, .*expected \(3, "):
        schedule_from_timeline(tl, table, vectors=vectors[:2])


@pytest.mark.parametrize("which", ["hand_set", "table"])
@pytest.mark.parametrize("segments", [4, 8, 16])
def test_geometry_is_resolution_independent(segments, which, request):
    """The same vector gives nearly the same seven points at any model resolution.

    On the hand-set table every vector is taken as it is.  On the fitted default, P is taken
    as the schedules drive it (``target_vectors``: with the bilabial press): the fitted P
    alone sits at the edge of contact at the fitting resolution (inner aperture 0.22 mm at 8
    segments, 0.0-0.48 mm at 4-16): closure is a threshold, which the press clears at every
    resolution (tests/test_resolution.py).
    """
    table = request.getfixturevalue(which)
    ref = build_network(segments=8)
    net = build_network(segments=segments)
    for ph in ("AA", "UW", "IY", "P"):
        u = table.vector(ph) if which == "hand_set" else target_vectors(Timeline((Phone(ph, 0.0, 0.1),)), table)[0]
        a = ref.landmarks(equilibrium(ref, u))
        b = net.landmarks(equilibrium(net, u))
        assert np.max(np.linalg.norm(a - b, axis=1)) < 1.5, ph


def test_rest_geometry(net):
    pts = net.landmarks(net.rest_positions_mm)
    assert _width(pts) == pytest.approx(REST_WIDTH_MM)
    assert _aperture(pts) == pytest.approx(0.0)  # the default rest pose is closed


_GOOD = None


def _model_text():
    from synth.core.data import MODEL_PACKAGE, resource_path
    return resource_path(MODEL_PACKAGE, "muscle_model.yaml").read_text()


@pytest.mark.parametrize("old,new,message", [
    ("segments: 8", "segments: 7", "must be even"),
    ("segments: 8", "segments: eight", "integer"),
    ("    length_mm: 35.0", "    length_mm: -3.0", "out of range"),
    ("    origin: skull", "    origin: nose", "not one of"),
    ("rest_width_mm: 50.0", "rest_width_mm: 50.0\nbogus_key: 1", "unknown key"),
    ("format: musclemouth-muscle-model", "format: other", "musclemouth-muscle-model"),
])
def test_model_file_errors_name_key_and_line(tmp_path, old, new, message):
    text = _model_text()
    assert old in text
    path = tmp_path / "model.yaml"
    path.write_text(text.replace(old, new, 1))
    with pytest.raises(DataFileError, match=message) as err:
        load_muscle_model(path)
    assert "line" in str(err.value)


def test_viseme_file_errors(tmp_path, net):
    from synth.core.data import VISEME_PACKAGE, resource_path
    text = resource_path(VISEME_PACKAGE, "hand_set.yaml").read_text()
    bad = tmp_path / "v.yaml"
    bad.write_text(text.replace("jaw_mm: 13.0", "jaw_mm: 99.0"))
    with pytest.raises(DataFileError, match="out of range"):
        load_visemes(net.controls, bad)
    bad.write_text(text.replace("  UW:", "  XX:"))
    with pytest.raises(DataFileError, match="XX"):
        load_visemes(net.controls, bad)
    bad.write_text(text.replace("orbicularis_oris: 0.95, mentalis", "orbicularis: 0.95, mentalis"))
    with pytest.raises(DataFileError, match="unknown control"):
        load_visemes(net.controls, bad)
