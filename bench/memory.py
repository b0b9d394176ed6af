"""Peak memory and time per second of speech of `say`, from 30 s to 20 min, against a streaming baseline.

    python bench/memory.py [--lengths 30,300,1200] [--size WxH] [--kinds say,baseline]

For each length (seconds of speech: the paragraph of bench/say_e2e.py repeated, whole words)
and each kind, one fresh child process runs:

- ``say``: ``synth.pipeline.say`` with default options (30 fps, veryfast / CRF 20, the
  default face; ``--size`` scales the output), writing an .mp4 with its audio;
- ``baseline``: the work that streams and cannot be avoided: espeak-ng synthesis of the same
  text (``synth.speech.tts.synthesize``), then PyAV encoding (``synth.output.video.write_video``: same codec
  settings, size and audio) of as many frames as ``say`` writes, each a constant grey frame
  made when the encoder asks for it, so no frame is ever held.  (x264 codes a constant picture
  faster than a moving face: the baseline's time is a floor.)

Printed per run: peak memory (``ru_maxrss`` of the child, from ``os.wait4``: the interpreter
and the imports, about 145 MB, included), and wall and CPU time (user + system, all threads:
x264 encodes in threads) per second of speech, measured in the child around the work only
(after the imports and an espeak-ng warm-up).  Then the ratios: peak(5 min) / peak(30 s)
(goal <= 1.3), time per second(20 min) / time per second(30 s) (goal <= 1.1), ours / the
baseline.  The load average before and after each run is printed: the figures are only as
good as the machine is quiet.

A 20-minute ``say`` at the default size takes about half an hour of CPU; ``--lengths 30,300``
and ``--size 160x192`` make a cheap run.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
KINDS = ("say", "baseline")
GOAL_PEAK_RATIO = 1.3
GOAL_TIME_RATIO = 1.1


def _child(kind: str, seconds: float, size: tuple[int, int] | None) -> dict:
    """One measured run, in this (fresh) process; the parent reads its peak memory."""
    import resource

    sys.path.insert(0, str(REPO))
    from bench.say_e2e import text_for
    from synth.output import video
    from synth import pipeline
    from synth.speech import tts

    text = text_for(seconds)
    tts.synthesize("warm up")           # espeak-ng's start-up is part of neither side
    out = Path(tempfile.mkdtemp()) / f"{kind}.mp4"

    def cpu_s() -> float:
        r = resource.getrusage(resource.RUSAGE_SELF)
        return r.ru_utime + r.ru_stime

    wall0, cpu0 = time.perf_counter(), cpu_s()
    if kind == "say":
        result = pipeline.say(text, output=out, options=pipeline.Options(size=size))
        speech_s, n_frames = result.duration_s, result.n_frames
    else:
        import numpy as np
        from synth.display.face import load_face

        timeline = tts.synthesize(text)
        speech_s = timeline.audio.size / timeline.sample_rate_hz
        n_frames = pipeline.frame_times(speech_s, fps=30.0).size
        if size is None:
            face = load_face(None, None)
            size = (face.width_px // 2 * 2, face.height_px // 2 * 2)
        width, height = size

        def frames():
            for _ in range(n_frames):
                yield np.full((height, width, 3), 128, np.uint8)

        video.write_video(out, frames(), fps=30.0, n_frames=n_frames, audio=timeline.audio,
                          sample_rate_hz=timeline.sample_rate_hz, size=size, preset="veryfast", crf=20)
    wall, cpu = time.perf_counter() - wall0, cpu_s() - cpu0
    out.unlink()
    return {"speech_s": speech_s, "frames": n_frames, "wall_s": wall, "cpu_s": cpu}


def measure(kind: str, seconds: float, size: tuple[int, int] | None) -> dict:
    """Run one child; add its peak memory (MiB) and the load averages around it."""
    load0 = os.getloadavg()[0]
    cmd = [sys.executable, str(Path(__file__).resolve()), "--child", kind, "--lengths", str(seconds)]
    if size:
        cmd += ["--size", f"{size[0]}x{size[1]}"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True)
    output = proc.stdout.read()
    _, status, usage = os.wait4(proc.pid, 0)
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode != 0:
        raise SystemExit(f"{kind} at {seconds} s failed with exit code {proc.returncode}")
    row = json.loads(output.strip().splitlines()[-1])
    row.update(kind=kind, length_s=seconds, peak_mib=usage.ru_maxrss / 1024, load=(load0, os.getloadavg()[0]))
    return row


def _size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"size {text!r} is not WxH (e.g. 320x384)") from exc
    if w <= 0 or h <= 0 or w % 2 or h % 2:
        raise argparse.ArgumentTypeError(f"size {text!r}: expected even positive width and height")
    return w, h


def _print_ratios(rows: list[dict]) -> None:
    by = {(r["kind"], r["length_s"]): r for r in rows}
    lengths = sorted({r["length_s"] for r in rows})
    short = lengths[0]
    print(f"ratios against {short:g} s (goals: peak at 300 s <= {GOAL_PEAK_RATIO}x, "
          f"time per speech second at 1200 s <= {GOAL_TIME_RATIO}x):")
    for kind in KINDS:
        for length in lengths[1:]:
            if (kind, short) in by and (kind, length) in by:
                a, b = by[kind, length], by[kind, short]
                wall, cpu = ((a[k] / a["speech_s"]) / (b[k] / b["speech_s"]) for k in ("wall_s", "cpu_s"))
                print(f"  {kind:8s} {length:6g} s: peak x{a['peak_mib'] / b['peak_mib']:.2f}, "
                      f"wall per speech second x{wall:.2f}, CPU per speech second x{cpu:.2f}")
    print("say against the baseline:")
    for length in lengths:
        if ("say", length) in by and ("baseline", length) in by:
            a, b = by["say", length], by["baseline", length]
            print(f"  {length:6g} s: peak x{a['peak_mib'] / b['peak_mib']:.2f} "
                  f"({a['peak_mib'] - b['peak_mib']:+.0f} MiB), wall x{a['wall_s'] / b['wall_s']:.2f}, "
                  f"CPU x{a['cpu_s'] / b['cpu_s']:.2f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--lengths", default="30,300,1200",
                    help="seconds of speech, comma-separated (default 30,300,1200)")
    ap.add_argument("--size", type=_size, default=None, help="output WxH in pixels (default: the face's)")
    ap.add_argument("--kinds", default=",".join(KINDS), help="say, baseline or both (default)")
    ap.add_argument("--child", choices=KINDS, help=argparse.SUPPRESS)
    args = ap.parse_args()
    lengths = [float(v) for v in args.lengths.split(",") if v.strip()]
    if args.child:
        print(json.dumps(_child(args.child, lengths[0], args.size)))
        return
    kinds = [k.strip() for k in args.kinds.split(",") if k.strip()]
    unknown = set(kinds) - set(KINDS)
    if unknown or not lengths:
        raise SystemExit(f"--kinds {args.kinds!r} / --lengths {args.lengths!r}: expected kinds among "
                         f"{', '.join(KINDS)} and at least one length")
    print(f"{'kind':8s} {'length':>7s} {'speech':>8s} {'frames':>7s} {'peak MiB':>9s} "
          f"{'wall/s':>7s} {'CPU/s':>7s} {'load before/after':>18s}", flush=True)
    rows = []
    for seconds in lengths:
        for kind in kinds:
            r = measure(kind, seconds, args.size)
            rows.append(r)
            print(f"{kind:8s} {seconds:7g} {r['speech_s']:8.1f} {r['frames']:7d} {r['peak_mib']:9.0f} "
                  f"{r['wall_s'] / r['speech_s']:7.3f} {r['cpu_s'] / r['speech_s']:7.3f} "
                  f"{r['load'][0]:9.2f}/{r['load'][1]:.2f}", flush=True)
    _print_ratios(rows)


if __name__ == "__main__":
    main()
