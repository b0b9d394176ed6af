"""End-to-end cost of `say` against the work it cannot avoid, measured in the same run.

    python bench/say_e2e.py [--repeat 3] [--no-memory]

Prints, for a text of about 30 s of speech:
- the end-to-end time of the `say` library call (default options: 30 fps, veryfast/CRF 20,
  default face), best of --repeat runs;
- the unavoidable work: espeak-ng synthesis of the same text, plus PyAV encoding (same codec
  settings, size and audio) of the same frames (x264's cost depends on the picture; the cost of
  encoding a still face is printed too);
- their ratio (goal <= 1.25) and the real-time factor (speech seconds per wall second);
- a breakdown of the rest: the dynamics alone and the renderer alone;
- peak memory (max RSS of a fresh process) for a 5-minute text next to the 30-second one.
"""
from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

PARAGRAPH = (
    "When do the boats come into town? How did the butcher cut the red beef? "
    "What's up doc? Bin blue at F two now, lay green by M seven please, place red in S one soon. "
    "The muscles around the mouth pull the lips in many directions, and the jaw opens and closes "
    "as we speak, so every sound leaves its trace on the shape of the lips. "
)


def text_for(seconds: float) -> str:
    # one paragraph is about 21 s of speech at 175 wpm (pauses included); whole words only
    words = (PARAGRAPH * (int(seconds // 21.0) + 2)).split()
    return " ".join(words[: max(8, round(len(PARAGRAPH.split()) * seconds / 21.0))])


def measure(fn):
    """One run of ``fn()``: (wall s, CPU s: user + system of this process, all its threads, output)."""
    w, c = time.perf_counter(), time.process_time()
    out = fn()
    return time.perf_counter() - w, time.process_time() - c, out


def best_of(n, fn):
    """The best wall time of ``n`` runs of ``fn()``, and the last output."""
    times = []
    for _ in range(n):
        t, _, out = measure(fn)
        times.append(t)
    return min(times), out


def rendered(scene, timeline, options, duration_s: float):
    """The frames `say` renders for ``timeline`` over ``duration_s``, held in memory (for the
    baseline only), with the wall times of the dynamics and of the renderer."""
    from synth import pipeline
    schedule = pipeline.control_schedule(scene, timeline, options)
    times = pipeline.frame_times(duration_s, fps=options.fps)
    t_dyn, states = best_of(1, lambda: [X.copy() for _, _, X in pipeline.postures(scene.net, schedule, times)])
    t_ren, frames = best_of(1, lambda: [pipeline.render_posture(scene, X) for X in states])
    return frames, t_dyn, t_ren


def encode(path, frames, options, **audio):
    """PyAV-encode ``frames`` as `say` does (``options``' fps, size and quality), with ``audio``
    (write_video's audio=/sample_rate_hz= or audio_file=)."""
    from synth import pipeline
    from synth.output import video
    preset, crf = pipeline.parse_quality(options.quality)
    return video.write_video(path, iter(frames), fps=options.fps, n_frames=len(frames), size=options.size,
                             preset=preset, crf=crf, **audio)


def peak_rss_mb(seconds: float) -> float:
    """Peak resident memory of a fresh process running `say` on ~``seconds`` of speech.

    Read from /proc/self/status VmHWM: unlike getrusage's ru_maxrss, it starts afresh at
    exec and does not inherit the parent's high-water mark."""
    code = (
        "import sys, resource, tempfile, os; sys.path.insert(0, %r)\n"
        "sys.argv=['x']; from bench.say_e2e import text_for; from synth import pipeline\n"
        "d = tempfile.mkdtemp(); pipeline.say(text_for(%r), output=os.path.join(d, 'm.mp4'))\n"
        "print([int(l.split()[1]) for l in open('/proc/self/status') if l.startswith('VmHWM')][0] / 1024)\n"
    ) % (str(REPO), seconds)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return float(out.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--no-memory", action="store_true")
    args = ap.parse_args()

    from synth import pipeline
    from synth.speech import tts
    
    text = text_for(30)
    tmp = Path(tempfile.mkdtemp())
    options = pipeline.Options()
    tts.synthesize("warm up")  # espeak start-up is not part of either side
    scene = pipeline.build_scene(options)

    t_e2e, result = best_of(args.repeat, lambda: pipeline.say(text, output=tmp / "e2e.mp4", options=options))
    n = result.n_frames
    speech_s = result.duration_s

    t_tts, timeline = best_of(args.repeat, lambda: tts.synthesize(text))
    # the encoder's cost depends on the picture: the baseline encodes the very frames `say`
    # renders, not a still face
    frames, t_dyn, t_ren = rendered(scene, timeline, options, timeline.duration_s)
    sound = dict(audio=timeline.audio, sample_rate_hz=timeline.sample_rate_hz)
    t_enc, _ = best_of(args.repeat, lambda: encode(tmp / "base.mp4", frames, options, **sound))
    still = scene.renderer.render(*_rest_render_args(scene))
    t_still, _ = best_of(1, lambda: encode(tmp / "still.mp4", [still] * n, options, **sound))
    baseline = t_tts + t_enc

    print(f"text: {len(text.split())} words, {speech_s:.1f} s of speech, {n} frames at {options.fps:g} fps, "
          f"{scene.renderer.face.width_px}x{scene.renderer.face.height_px} px")
    print(f"end to end (say):             {t_e2e:7.3f} s")
    print(f"unavoidable: espeak-ng        {t_tts:7.3f} s")
    print(f"             encode (PyAV)    {t_enc:7.3f} s   (the same frames; a still face encodes in {t_still:.3f} s)")
    print(f"             total            {baseline:7.3f} s")
    print(f"ratio end-to-end / unavoidable: {t_e2e / baseline:.2f}   (goal <= 1.25)")
    print(f"real-time factor: {speech_s / t_e2e:.1f}x faster than real time")
    print(f"breakdown: dynamics {t_dyn:.3f} s ({1e3 * t_dyn / n:.2f} ms/frame), "
          f"render {t_ren:.3f} s ({1e3 * t_ren / n:.2f} ms/frame)")
    if not args.no_memory:
        m30 = peak_rss_mb(30)
        m300 = peak_rss_mb(300)
        print(f"peak memory (max RSS): 30 s text {m30:.0f} MB, 5 min text {m300:.0f} MB "
              f"(+{m300 - m30:.0f} MB for 10x the speech)")


def _rest_render_args(scene):
    net = scene.net
    X = net.rest_positions_mm
    upper, lower = net.inner_contours(X)
    return net.lattice.points(X), upper, lower, 0.0


if __name__ == "__main__":
    main()
