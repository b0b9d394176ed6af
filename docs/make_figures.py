"""Make the README's pictures (run from the repository root):

    python docs/make_figures.py

writes docs/postures.png (a viseme contact sheet: each phoneme's equilibrium posture on the
default face) docs/closure_opening.png (the P closure and the "doc" opening of
`say "what's up doc"`, frames picked from its track) and docs/smile_pair.png (a neutral and a
smiling P).
"""
from __future__ import annotations

import sys
from pathlib import Path

import cv2
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from synth import pipeline  # noqa: E402
from synth.speech import tts
from synth.core.landmarks import LOWER_INNER, UPPER_INNER, Y  # noqa: E402
from synth.model.equilibrium import equilibrium  # noqa: E402
from synth.display.sheet import contact_sheet, mouth_box_px  # noqa: E402

OUT = Path(__file__).resolve().parent
PHONEMES = ("sil", "P", "F", "TH", "T", "K", "CH", "R", "W", "IY", "EH", "AA", "AO", "OW", "UW")


def save(path: Path, rgb: np.ndarray) -> None:
    cv2.imwrite(str(path), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
    print(path)


def main() -> None:
    scene = pipeline.build_scene()
    net = scene.net
    box = mouth_box_px(scene.renderer.face.points_px, shape=scene.renderer.face.image.shape[:2])
    images = [pipeline.render_posture(scene, equilibrium(net, scene.visemes.vector(p), strict=True)) for p in PHONEMES]
    save(OUT / "postures.png", contact_sheet(images, PHONEMES, box=box, columns=5, scale=1.6))

    timeline = tts.synthesize("what's up doc")
    schedule = pipeline.control_schedule(scene, timeline)  # the default coarticulation, as say uses
    times = pipeline.frame_times(timeline.duration_s, fps=30)
    closed = _extreme_frame(net, timeline, schedule, times, "P", smallest=True)
    opened = _extreme_frame(net, timeline, schedule, times, "AA", smallest=False)
    frames = [pipeline.render_posture(scene, X) for _, _, X in (closed, opened)]
    labels = [f"P of 'up', frame {closed[1]}: {closed[0]:.2f} mm",
              f"AA of 'doc', frame {opened[1]}: {opened[0]:.1f} mm"]
    save(OUT / "closure_opening.png", contact_sheet(frames, labels, box=box, columns=2, scale=2.0))

    # a neutral P and a smiling P, as say draws them (the P of "what's up doc", with and without
    # --expression smile=1): the smile's muscles and the closure's add up as forces, and the
    # bilabial presses harder through the smile (synth.articulation.coarticulation.for_expression)
    from synth.articulation.expressions import expression_full
    smiling = {"smile": 1.0}
    pair, labels = [], []
    for expression, name in (({}, "P"), (smiling, "P, smile=1")):
        aperture, k, X = _extreme_frame(
            net, timeline, pipeline.control_schedule(scene, timeline, pipeline.Options(expression=expression)),
            times, "P", smallest=True, extra_full=expression_full(net.controls, expression))
        pair.append(pipeline.render_posture(scene, X))
        labels.append(f"{name}: lips {aperture:.1f} mm")
    save(OUT / "smile_pair.png", contact_sheet(pair, labels, box=box, columns=2, scale=2.0))


def _extreme_frame(net, timeline, schedule, times, phoneme, *, smallest, extra_full=None):
    """(inner aperture mm, frame, positions) of the most closed / open frame of a phoneme."""
    best = (np.inf if smallest else -np.inf, None, None)
    for k, t, X in pipeline.postures(net, schedule, times, extra_full=extra_full):
        if timeline.phoneme_at(t) != phoneme:
            continue
        p = net.landmarks(X)
        aperture = p[UPPER_INNER, Y] - p[LOWER_INNER, Y]
        if (aperture < best[0]) if smallest else (aperture > best[0]):
            best = (aperture, k, X.copy())
    return best


if __name__ == "__main__":
    main()
