"""Articulatory fidelity with the default coarticulation model: critical articulations,
anticipatory rounding ('too' vs 'tee'), vowel undershoot, and expressions while speaking."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from synth.articulation import coarticulation
from synth import pipeline
from synth.speech import tts
from synth.model.equilibrium import equilibrium
from synth.articulation.expressions import EXPRESSIONS, MAX_TOTAL_WEIGHT, expression_full, parse_expression
from synth.core.errors import InputError
from synth.core.landmarks import CORNER_LEFT, CORNER_RIGHT, LOWER_INNER, UPPER_INNER, X, Y
from synth.display.interior import UPPER_INCISOR_EDGE_MM
from synth.core.timeline import VOWELS

TEXTS = ("what's up doc", "how did the butcher cut the red beef", "bob bought a map",
         "mom put the baby in the boat", "bin blue at b seven please", "maybe the boats come by",
         "five very fine vans")
NORMAL_WPM = 175


@pytest.fixture(scope="module")
def scene():
    return pipeline.build_scene()


def _points(scene, timeline, times, options=pipeline.Options()):
    schedule = pipeline.control_schedule(scene, timeline, options)
    return np.array([scene.net.landmarks(X).copy()
                     for _, _, X in pipeline.model_postures(scene, timeline, schedule, times, options)])


def _run(scene, text, rate, options=pipeline.Options()):
    timeline = tts.synthesize(text, rate_wpm=rate)
    times = np.arange(0.0, timeline.duration_s, 0.01)  # 100 fps
    return timeline, times, _points(scene, timeline, times, options)


@pytest.mark.parametrize("rate", [NORMAL_WPM, 1.25 * NORMAL_WPM, 1.5 * NORMAL_WPM])
def test_every_bilabial_closes_at_100_fps(scene, rate):
    closed = []
    for text in TEXTS:
        timeline, times, P = _run(scene, text, rate)
        aperture = P[:, UPPER_INNER, Y] - P[:, LOWER_INNER, Y]
        for ph in timeline.phones:
            if ph.phoneme in ("P", "B", "M"):
                inside = (times >= ph.start_s) & (times < ph.end_s)
                closed.append((aperture[inside].min() if inside.any() else np.inf, text, ph.start_s))
    worst = max(closed)
    assert len(closed) >= 20
    assert worst[0] <= 0.3, f"no closure at {worst[2]:.2f} s in {worst[1]!r}: {worst[0]:.2f} mm"


@pytest.mark.parametrize("rate", [NORMAL_WPM, 1.5 * NORMAL_WPM])
def test_labiodentals_reach_the_upper_teeth(scene, rate):
    for text in ("five very fine vans", "have a safe flight"):
        timeline, times, P = _run(scene, text, rate)
        for ph in timeline.phones:
            if ph.phoneme in ("F", "V"):
                inside = (times >= ph.start_s) & (times < ph.end_s)
                assert P[inside, LOWER_INNER, Y].max() >= UPPER_INCISOR_EDGE_MM - 0.2, (text, ph)


def _undershoot(scene, rate):
    """Mean shortfall of the inner aperture at vowel midpoints from the vowels' targets (mm)."""
    net = scene.net
    short = []
    for text in TEXTS:
        timeline = tts.synthesize(text, rate_wpm=rate)
        mids = np.array([0.5 * (p.start_s + p.end_s) for p in timeline.phones if p.phoneme in VOWELS])
        order = np.argsort(mids)
        P = _points(scene, timeline, mids[order])
        vowels = [p for p in timeline.phones if p.phoneme in VOWELS]
        for k, i in enumerate(order):
            target = net.landmarks(equilibrium(net, scene.visemes.vector(vowels[i].phoneme)))
            short.append(abs((target[UPPER_INNER, Y] - target[LOWER_INNER, Y])
                             - (P[k, UPPER_INNER, Y] - P[k, LOWER_INNER, Y])))
    return float(np.mean(short))


def test_vowels_undershoot_more_at_fast_rates(scene):
    assert _undershoot(scene, 1.5 * NORMAL_WPM) > 1.1 * _undershoot(scene, NORMAL_WPM)


def _width_at_t(scene, word):
    timeline = tts.synthesize(word)
    t = next(p for p in timeline.phones if p.phoneme == "T")
    mid = 0.5 * (t.start_s + t.end_s)
    P = _points(scene, timeline, np.array([0.0, mid]))
    return P[-1, CORNER_RIGHT, X] - P[-1, CORNER_LEFT, X]


@pytest.mark.parametrize("rounded,spread", [("too", "tee"), ("two", "tea"), ("stew", "steep")])
def test_lips_round_on_the_t_of_too_not_tee(scene, rounded, spread):
    """The paper's example: anticipatory rounding, measured at the acoustic midpoint of T."""
    assert _width_at_t(scene, rounded) <= 0.95 * _width_at_t(scene, spread)


@pytest.fixture(scope="module")
def timelines():
    """The bilabial phrases at the normal rate and 1.5x, synthesized once for the module."""
    return {(text, rate): tts.synthesize(text, rate_wpm=rate) for text in TEXTS for rate in (NORMAL_WPM, 1.5 * NORMAL_WPM)}


@pytest.mark.parametrize("expression", [
    {"smile": 0.1}, {"smile": 0.6}, {"smile": 1.0}, {"frown": 1.0}, {"pucker": 1.0}, {"sneer": 1.0},
    {"smile": 0.4, "frown": 0.2}, {"smile": 0.5, "sneer": 0.5},
])
def test_bilabials_close_while_smiling(scene, timelines, expression):
    """Through any expression up to the joint limit: every P, B, M of the phrases, both rates."""
    opts = pipeline.Options(expression=expression)
    for (text, rate), timeline in timelines.items():
        times = np.arange(0.0, timeline.duration_s, 0.01)
        P = _points(scene, timeline, times, opts)
        aperture = P[:, UPPER_INNER, Y] - P[:, LOWER_INNER, Y]
        for ph in timeline.phones:
            if ph.phoneme in ("P", "B", "M"):
                inside = (times >= ph.start_s) & (times < ph.end_s)
                assert aperture[inside].min() <= 0.3, (text, rate, ph)


def test_the_smile_shows(scene):
    """Corners higher and wider than at rest."""
    rest = scene.net.landmarks(equilibrium(scene.net, u_full=expression_full(scene.net.controls, {"smile": 0.6})))
    assert rest[CORNER_RIGHT, Y] > 0.5 and rest[CORNER_RIGHT, X] - rest[CORNER_LEFT, X] > 50.5


def test_speaking_through_an_expression_presses_harder_and_holds_longer():
    assert coarticulation.for_expression(0.0) == coarticulation.DEFAULT
    light, full, beyond = (coarticulation.for_expression(w) for w in (0.1, 0.3, 1.0))
    base = coarticulation.DEFAULT
    assert base.bilabial_press < light.bilabial_press < full.bilabial_press == beyond.bilabial_press
    assert base.release_lead_s > light.release_lead_s > full.release_lead_s == beyond.release_lead_s == 0.0


@pytest.mark.parametrize("text,expected", [
    ("smile=0.4,frown=0.2", {"smile": 0.4, "frown": 0.2}), ("pucker", {"pucker": 1.0}), ("", {}),
])
def test_parse_expression(text, expected):
    assert parse_expression(text) == expected


@pytest.mark.parametrize("text,message", [
    ("grin=0.3", "unknown"), ("smile=2", "out of range"), ("smile=lots", "not a number"), ("smile=nan", "out of range"),
    ("smile=0.7,sneer=0.5", "sum to 1.2"),
])
def test_parse_expression_errors(text, message):
    with pytest.raises(InputError, match=message):
        parse_expression(text)


@settings(max_examples=200, deadline=None)
@given(st.dictionaries(st.sampled_from(sorted(EXPRESSIONS)), st.floats(0.0, 1.0), max_size=len(EXPRESSIONS)))
def test_parse_expression_round_trips_or_names_the_joint_limit(weights):
    text = ",".join(f"{k}={v!r}" for k, v in weights.items())
    if sum(weights.values()) <= MAX_TOTAL_WEIGHT + 1e-9:  # the tolerance check_expression allows
        assert parse_expression(text) == weights
    else:
        with pytest.raises(InputError, match="expected at most"):
            parse_expression(text)


def test_an_expression_beyond_the_joint_limit_is_refused_by_the_library(tmp_path):
    with pytest.raises(InputError, match="at most 1"):
        pipeline.say("up", output=tmp_path / "m.mp4", options=pipeline.Options(expression={"smile": 1.0, "frown": 0.5}))
    assert not (tmp_path / "m.mp4").exists()


MODELS = ("inertia", "dominance", "keyframe")


@pytest.fixture(scope="module")
def model_runs(tmp_path_factory):
    """'up' (sil AH P sil, 0.64 s) rendered at 25 fps by each coarticulation model: the run's
    result, its track's phonemes and inner apertures (mm), and the decoded video frames (grey)
    cropped to the mouth (from 10 px outside the rest corners and upper lip down to the chin)."""
    import csv

    import av

    folder = tmp_path_factory.mktemp("models")
    runs = {}
    for model in MODELS:
        out, track = folder / f"{model}.mp4", folder / f"{model}.csv"
        res = pipeline.say("up", output=out, options=pipeline.Options(coarticulation=model, fps=25, track=track,
                                                                       quality="draft"))
        rows = list(csv.DictReader(track.open()))
        aperture = np.array([float(r["upper_inner_y_mm"]) - float(r["lower_inner_y_mm"]) for r in rows])
        px = {k: round(float(v)) for k, v in rows[0].items() if k.endswith("_px")}
        box = (slice(px["upper_outer_y_px"] - 10, px["chin_y_px"]), slice(px["corner_left_x_px"] - 10,
                                                                          px["corner_right_x_px"] + 10))
        with av.open(str(out)) as c:
            frames = [f.to_ndarray(format="gray")[box].astype(float) for f in c.decode(video=0)]
        runs[model] = (res, [r["phoneme"] for r in rows], aperture, frames)
    return runs


@pytest.mark.parametrize("model", MODELS)
def test_every_model_renders_the_mouth_opening_and_closing(model_runs, model):
    """Measured apertures (mm): AH peaks at 9.0 (inertia), 5.6 (dominance), 9.0 (keyframe);
    the P's frames reach 0.0, 0.0, 0.2; frame 0 and the last frame are at rest (0.0)."""
    res, phonemes, aperture, frames = model_runs[model]
    assert res.n_frames == len(frames) == len(aperture) == int(np.ceil(res.duration_s * 25 - 1e-9)) == 17
    phonemes = np.array(phonemes)
    assert aperture[0] <= 0.3 and aperture[-1] <= 0.3
    assert aperture[phonemes == "AH"].max() >= 5.0
    assert aperture[phonemes == "P"].min() <= 0.3
    # the video shows it: the open mouth changes the picture, and the end is back at the start
    # (mean grey-level change in the mouth box, measured: 37-44 at the peak, 3.2-3.5 at the end,
    # which is the draft encoding's noise)
    peak = int(np.argmax(aperture))
    assert np.abs(frames[peak] - frames[0]).mean() > 20.0
    assert np.abs(frames[-1] - frames[0]).mean() < 6.0


def test_the_models_move_the_mouth_differently(model_runs):
    """Each model is its own trajectory (the option is not ignored): the apertures of any two
    differ by more than 2.5 mm at some frame (measured: inertia/dominance 5.0, inertia/keyframe
    3.4, dominance/keyframe 4.0)."""
    for i, a in enumerate(MODELS):
        for b in MODELS[i + 1:]:
            assert np.abs(model_runs[a][2] - model_runs[b][2]).max() > 2.5, (a, b)
