"""Resolution independence (docs/model.md, Resolution): the fitted table's bilabials close and
its open vowel keeps its aperture at every orbicularis resolution, not only at the one it was
fitted at (the table's ``segments``)."""
from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import pytest

from synth import pipeline
from synth.articulation import coarticulation
from synth.articulation.visemes import load_visemes
from synth.core.landmarks import LOWER_INNER, UPPER_INNER, Y
from synth.model.equilibrium import equilibrium
from synth.speech import tts

RESOLUTIONS = (4, 6, 8, 12, 16)
#: one phrase per resolution: its B of "bin" (a short closure between a silence and a close
#: vowel) was 0.75 mm open at 12 segments before the mechanics were made resolution independent
PHRASE = "bin blue at b seven please"
#: the tolerance of issue 20 on AA's inner aperture, relative to the table's fitting resolution
AA_TOLERANCE = 0.05
#: this checkout's table (an installed package may map synth.visemes_data elsewhere)
REPO_TABLE = Path(__file__).resolve().parents[1] / "visemes" / "visemes.yaml"


@pytest.fixture(scope="module")
def scenes():
    return {}


def _scene(scenes, segments):
    if segments not in scenes:
        scenes[segments] = pipeline.build_scene(pipeline.Options(segments=segments))
    return scenes[segments]


def _inner_aperture(net, u) -> float:
    L = net.landmarks(equilibrium(net, u))
    return float(L[UPPER_INNER, Y] - L[LOWER_INNER, Y])


def _pressed(scene, phoneme):
    """The bilabial's vector as the schedule presses it (coarticulation.target_vectors)."""
    names = scene.net.controls.names
    u = np.array(scene.visemes.vector(phoneme), float)
    press = [names.index(n) for n in coarticulation.DEFAULT.press_controls]
    u[press] = np.minimum(u[press] + coarticulation.DEFAULT.bilabial_press, 1.0)
    return u


@pytest.mark.parametrize("segments", RESOLUTIONS)
def test_bilabials_close_statically(scenes, segments):
    scene = _scene(scenes, segments)
    gaps = {ph: _inner_aperture(scene.net, _pressed(scene, ph)) for ph in ("P", "B", "M")}
    assert max(gaps.values()) <= 0.3, (segments, gaps)


@pytest.mark.parametrize("segments", [s for s in RESOLUTIONS if s != 8])
def test_the_open_vowel_keeps_its_aperture(scenes, segments):
    reference = _inner_aperture(_scene(scenes, 8).net, _scene(scenes, 8).visemes.vector("AA"))
    scene = _scene(scenes, segments)
    aperture = _inner_aperture(scene.net, scene.visemes.vector("AA"))
    assert abs(aperture - reference) <= AA_TOLERANCE * reference, (segments, aperture, reference)


@pytest.mark.parametrize("segments", RESOLUTIONS)
def test_bilabials_close_at_100_fps(scenes, segments):
    scene = _scene(scenes, segments)
    timeline = tts.synthesize(PHRASE)
    times = np.arange(0.0, timeline.duration_s, 0.01)
    schedule = pipeline.control_schedule(scene, timeline, pipeline.Options())
    P = np.array([scene.net.landmarks(X) for _, _, X in
                  pipeline.model_postures(scene, timeline, schedule, times, pipeline.Options())])
    aperture = P[:, UPPER_INNER, Y] - P[:, LOWER_INNER, Y]
    closures = [(ph.phoneme, round(ph.start_s, 2),
                 float(aperture[(times >= ph.start_s) & (times < ph.end_s)].min(initial=np.inf)))
                for ph in timeline.phones if ph.phoneme in ("P", "B", "M")]
    assert [c[0] for c in closures] == ["B", "B", "B", "P"]
    assert max(c[2] for c in closures) <= 0.3, (segments, closures)


def test_the_table_records_its_fitting_resolution(net):
    assert load_visemes(net.controls, REPO_TABLE).segments == net.spec.segments == 8


@pytest.mark.parametrize("value,message", [(7, "even"), (0, "out of range"), ("eight", "integer")])
def test_a_bad_fitting_resolution_is_refused(tmp_path, net, value, message):
    from synth.core.errors import DataFileError
    bad = tmp_path / "v.yaml"
    bad.write_text(REPO_TABLE.read_text().replace(
        "\nsegments: 8\n", f"\nsegments: {value}\n"))
    with pytest.raises(DataFileError, match=message):
        load_visemes(net.controls, bad)


def test_a_table_without_a_resolution_takes_the_model_default(net):
    from synth.core.data import VISEME_PACKAGE, resource_path
    hand_set = resource_path(VISEME_PACKAGE, "hand_set.yaml")
    assert load_visemes(net.controls, hand_set).segments is None
    assert load_visemes(net.controls, hand_set, model_segments=net.spec.segments).segments == 8


def test_a_resolution_mismatch_is_logged_at_info(net, caplog):
    with caplog.at_level(logging.INFO, logger="synth.articulation.visemes"):
        load_visemes(net.controls, REPO_TABLE, segments=8)
        assert not caplog.records
        load_visemes(net.controls, REPO_TABLE, segments=12)
    assert [r.levelno for r in caplog.records] == [logging.INFO]
    assert "fitted at 8 segments; driving 12" in caplog.records[0].getMessage()
