"""Throughput of `say-stimuli` against the work it cannot avoid, measured in the same run.

    python bench/stimuli.py [--n 200] [--jobs 2] [--fps 30] [--size 160x192] [--quality default]

Generates ``--n`` audiovisual stimuli of about two seconds each (``n/4`` sentences x four
SNRs of white noise) into a temporary folder with ``--jobs`` workers and prints:
- stimuli per second and seconds of stimulus per wall second;
- the baseline: espeak-ng synthesis plus PyAV encoding of the same number of frames of a
  still face (same size, fps, codec settings, with audio), per second of speech, measured
  here on a sample of the sentences, one process;
- the ratio (wall time x jobs) / (baseline x seconds of stimuli), i.e. the cost per core
  relative to the unavoidable work (1.0 would be free animation, noise and bookkeeping).

``--size`` default is the face image's own 320x384; pass e.g. ``--size 160x192`` for the
small-size figure.
"""
from __future__ import annotations

import argparse
import itertools
import json
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

SUBJECTS = ["The red boat", "A cold wind", "My old friend", "The tall man", "Her small dog",
            "The new train", "A young girl", "The brown horse", "His green car", "The black cat"]
VERBS = ["came into", "moved past", "turned near", "stopped by", "waited at"]
PLACES = ["the harbour", "the station"]


def sentences(n: int) -> list[str]:
    return [f"{s} {v} {p}." for s, v, p in itertools.islice(itertools.product(SUBJECTS, VERBS, PLACES), n)]


def spec_text(n_sentences: int, *, fps: float, size, quality: str) -> str:
    items = "\n".join(f'  - {{id: s{i:03d}, text: "{t}"}}' for i, t in enumerate(sentences(n_sentences)))
    size_line = f", size: [{size[0]}, {size[1]}]" if size else ""
    return (f"seed: 1\nrender: {{fps: {fps}, quality: {quality}{size_line}}}\nitems:\n{items}\n"
            "conditions:\n  - modality: [av]\n    noise: [white]\n    snr_db: [-6, -3, 0, 3]\n")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=200)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--fps", type=float, default=30.0)
    ap.add_argument("--size", default=None, help="WxH, e.g. 160x192 (default: the face's size)")
    ap.add_argument("--quality", default="default")
    ap.add_argument("--baseline-sample", type=int, default=8)
    args = ap.parse_args()
    size = tuple(int(v) for v in args.size.split("x")) if args.size else None

    from synth.output import video
    from synth import pipeline
    from synth.speech import tts
    from synth.stimuli.runner import run

    tmp = Path(tempfile.mkdtemp())
    spec = tmp / "bench.yaml"
    spec.write_text(spec_text(max(1, args.n // 4), fps=args.fps, size=size, quality=args.quality))
    t0 = time.perf_counter()
    report = run(spec, tmp / "out", jobs=args.jobs)
    wall = time.perf_counter() - t0
    rows = json.loads((tmp / "out" / "manifest.json").read_text())["stimuli"]
    stim_s = sum(r["duration_s"] for r in rows)

    # baseline, one process: espeak-ng + encoding of a still face, same frames and settings
    options = pipeline.Options(fps=args.fps, size=size, quality=args.quality)
    preset, crf = pipeline.parse_quality(args.quality)
    scene = pipeline.build_scene(options)
    still = pipeline.render_posture(scene, scene.net.rest_positions_mm)
    tts.synthesize("warm up")
    base_t = base_s = 0.0
    for text in sentences(args.baseline_sample):
        t = time.perf_counter()
        tl = tts.synthesize(text)
        dur = tl.audio.size / tl.sample_rate_hz
        n = video.video_frame_count(dur, fps=args.fps)
        video.write_video(tmp / "base.mp4", itertools.repeat(still, n), fps=args.fps, n_frames=n, audio=tl.audio,
                          sample_rate_hz=tl.sample_rate_hz, preset=preset, crf=crf)
        base_t += time.perf_counter() - t
        base_s += dur
    per_s = base_t / base_s
    h, w = still.shape[:2]
    print(f"{report.generated} AV stimuli, {stim_s / len(rows):.2f} s each on average, {w}x{h} px, "
          f"{args.fps:g} fps, quality {args.quality}, jobs={args.jobs}")
    print(f"wall time:                  {wall:7.2f} s  ({len(rows) / wall:.2f} stimuli/s, "
          f"{stim_s / wall:.2f} s of stimulus per s)")
    print(f"baseline (espeak + encode): {per_s * 1e3:7.1f} ms per second of speech (one process)")
    print(f"ratio (wall x jobs) / (baseline x stimulus seconds): {wall * args.jobs / (per_s * stim_s):.2f}")


if __name__ == "__main__":
    main()
