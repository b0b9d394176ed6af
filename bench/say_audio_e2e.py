"""End-to-end cost of `say --audio` against the work it cannot avoid, measured in the same run.

    python bench/say_audio_e2e.py [--repeat 3] [--quick]

Two recordings: about 30 s of GRID s1 (the first 10 'fitting' utterances of
data/grid_s1/split.yaml, concatenated into a temporary WAV, never in the repository, with their
transcripts from index.csv), and ../shared/data/aligned_speech/acoustic_corpus.wav with its .lab
transcript (``--quick``: the first 3 GRID utterances only, one run).  Each is run with its text
(alignment) and without (phone recognition).  Alternating, best of ``--repeat``:

- end to end: the library call :func:`synth.pipeline.say_recording` with default options (30 fps,
  veryfast / CRF 20, default face);
- the unavoidable work: decoding the recording to 16 kHz mono (``iter_audio``), aligning or
  recognising those samples (:func:`synth.speech.recognize.align_recording`: this mode cannot
  skip the aligner), and PyAV encoding of the very frames `say` renders (same codec settings
  and size, the recording muxed), as bench/say_e2e.py does it.

Printed: wall and CPU time (user + system of this process, all threads: x264's included) of each
part, the ratios end to end / unavoidable (wall and CPU), the real-time factor (audio seconds per
end-to-end second), a breakdown of the rest (building the scene, the dynamics, the renderer: one
run each, wall) and the load average before and after.  The machine is shared: wall time
includes waiting, CPU time less so.
"""
from __future__ import annotations

import argparse
import csv
import os
import sys
import tempfile
from pathlib import Path

import numpy as np
import soundfile as sf
import yaml

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from bench.say_e2e import encode, measure, rendered  # noqa: E402

DATA = REPO.parent / "shared" / "data"
GRID = DATA / "grid_s1"
CORPUS = DATA / "aligned_speech" / "acoustic_corpus"


def grid_recording(folder: Path, n_utterances: int) -> tuple[Path, str]:
    """The first ``n_utterances`` GRID s1 fitting utterances concatenated into ``folder``/grid.wav,
    and their transcripts joined."""
    ids = yaml.safe_load((REPO / "data" / "grid_s1" / "split.yaml").read_text())["fitting"][:n_utterances]
    with open(GRID / "index.csv", newline="") as fh:
        words = {row["id"]: row["transcript"] for row in csv.DictReader(fh)}
    parts = [sf.read(str(GRID / "audio" / f"{uid}.flac"), dtype="float32") for uid in ids]
    rates = {rate for _, rate in parts}
    if len(rates) != 1:
        raise SystemExit(f"GRID utterances {ids} have rates {sorted(rates)}; expected one rate")
    wav = folder / "grid.wav"
    sf.write(str(wav), np.concatenate([a for a, _ in parts]), rates.pop(), subtype="PCM_16")
    return wav, " ".join(words[uid] for uid in ids)


def unavoidable(rec: Path, text: str | None, frames, options, out: Path) -> dict[str, tuple[float, float]]:
    """One run of the unavoidable work: {'decode'|'align'|'encode': (wall s, CPU s)}."""
    from synth.output.audio import iter_audio
    from synth.speech import recognize
    rate = recognize.RECOGNITION_RATE_HZ
    w_dec, c_dec, samples = measure(lambda: np.concatenate(list(iter_audio(rec, sample_rate_hz=rate, mono=True))))
    w_ali, c_ali, _ = measure(lambda: recognize.align_recording(samples, sample_rate_hz=rate, text=text))
    w_enc, c_enc, _ = measure(lambda: encode(out, frames, options, audio_file=rec))
    return {"decode": (w_dec, c_dec), "align": (w_ali, c_ali), "encode": (w_enc, c_enc)}


def bench(name: str, rec: Path, text: str | None, *, repeat: int, tmp: Path) -> None:
    from synth import pipeline
    from synth.output.audio import audio_info
    options = pipeline.Options()
    t_scene, _, scene = measure(lambda: pipeline.build_scene(options))
    duration_s = audio_info(rec).duration_s
    timeline = pipeline.align_file(rec, text=text)  # warm-up; the baseline renders its frames
    frames, t_dyn, t_ren = rendered(scene, timeline, options, duration_s)
    best: dict[str, list[float]] = {}
    for _ in range(repeat):  # alternating, so that a change of load falls on both sides
        w, c, result = measure(lambda: pipeline.say_recording(rec, text=text, output=tmp / "e2e.mp4",
                                                              options=options))
        parts = {"end to end": (w, c), **unavoidable(rec, text, frames, options, tmp / "base.mp4")}
        for key, (w, c) in parts.items():
            old = best.get(key, [float("inf")] * 2)
            best[key] = [min(old[0], w), min(old[1], c)]
    if result.n_frames != len(frames):
        raise SystemExit(f"say_recording wrote {result.n_frames} frames, the baseline {len(frames)}")
    base = [sum(best[k][i] for k in ("decode", "align", "encode")) for i in (0, 1)]
    e2e = best["end to end"]
    mode = "with text (alignment)" if text else "no text (recognition)"
    print(f"{name}, {mode}: {duration_s:.1f} s of audio, {len(frames)} frames at {options.fps:g} fps")
    print(f"  end to end (say_recording)  wall {e2e[0]:7.3f} s   CPU {e2e[1]:7.3f} s")
    for key, label in (("decode", "decode (16 kHz mono)"), ("align", "align / recognise"), ("encode", "encode (PyAV)")):
        print(f"  unavoidable: {label:21s}wall {best[key][0]:7.3f} s   CPU {best[key][1]:7.3f} s")
    print(f"  unavoidable: total              wall {base[0]:7.3f} s   CPU {base[1]:7.3f} s")
    print(f"  ratio end to end / unavoidable: wall {e2e[0] / base[0]:.2f}   CPU {e2e[1] / base[1]:.2f}")
    print(f"  real-time factor: {duration_s / e2e[0]:.1f}x (wall), {duration_s / e2e[1]:.1f}x (CPU); "
          f"alignment alone {duration_s / best['align'][1]:.1f}x (CPU)")
    print(f"  the rest (wall, one run each): scene {t_scene:.3f} s, dynamics {t_dyn:.3f} s "
          f"({1e3 * t_dyn / len(frames):.2f} ms/frame), render {t_ren:.3f} s ({1e3 * t_ren / len(frames):.2f} ms/frame)")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="runs of each side, alternating; the best is kept")
    ap.add_argument("--quick", action="store_true", help="3 GRID utterances only, one run")
    args = ap.parse_args(argv)
    import pocketsphinx  # noqa: F401  (its import is a cold-start cost, not part of either side)
    repeat = 1 if args.quick else args.repeat
    print("load average before: %.2f %.2f %.2f" % os.getloadavg())
    with tempfile.TemporaryDirectory() as folder:
        tmp = Path(folder)
        grid_wav, grid_text = grid_recording(tmp, 3 if args.quick else 10)
        recordings = [("GRID s1 x%d" % (3 if args.quick else 10), grid_wav, grid_text)]
        if not args.quick:
            recordings.append(("acoustic_corpus", CORPUS.with_suffix(".wav"),
                               CORPUS.with_suffix(".lab").read_text().strip()))
        for name, rec, text in recordings:
            for t in (text, None):
                bench(name, rec, t, repeat=repeat, tmp=tmp)
    print("load average after: %.2f %.2f %.2f" % os.getloadavg())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
