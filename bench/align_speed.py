"""Speed of recording alignment (with text) and phone recognition (no text).

    python bench/align_speed.py [--grid-n 20] [--repeat 2]

``synth.speech.recognize.align_recording`` on the two MFA corpora, the ARCTIC utterance and the
first ``--grid-n`` GRID s1 utterances (audio already in memory; the decoder set-up is counted).
Speed = audio duration / CPU time of this process (``time.process_time``), the best of
``--repeat`` runs; wall time beside it (the machine is shared, so wall time includes waiting).
Goal (issue 22): alignment >= 10 x real time.  A run that raises AlignmentError is timed too and
marked.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bench.align_refs import GRID, decoder_option, patch_decoder, references  # noqa: E402


def timed(audio, sr, text, repeat: int) -> tuple[float, float, str]:
    from synth.core.errors import AlignmentError
    from synth.speech.recognize import align_recording

    best_cpu, best_wall, note = float("inf"), float("inf"), ""
    for _ in range(repeat):
        c0, w0 = time.process_time(), time.perf_counter()
        try:
            align_recording(audio, sample_rate_hz=sr, text=text)
        except AlignmentError:
            note = "  (AlignmentError)"
        best_cpu = min(best_cpu, time.process_time() - c0)
        best_wall = min(best_wall, time.perf_counter() - w0)
    return best_cpu, best_wall, note


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grid-n", type=int, default=20)
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--decoder", action="append", default=[], type=decoder_option, metavar="KEY=VALUE",
                    help="extra PocketSphinx option for ours' alignment decoder (e.g. bestpath=no, topn=8)")
    args = ap.parse_args(argv)
    patch_decoder(dict(args.decoder))
    from synth.fitting.grid import read_grid_index
    from synth.output.audio import read_audio

    items = [(r.name, r.audio, r.sample_rate_hz, r.text) for r in references()]
    grid = []
    for utt in read_grid_index(GRID)[: args.grid_n]:
        audio, sr = read_audio(GRID / "audio" / f"{utt.id}.flac")
        grid.append((utt.id, audio, sr, utt.transcript))
    for mode in ("alignment", "recognition"):
        total = [0.0, 0.0, 0.0]
        for name, audio, sr, text in items + [("GRID s1 x%d" % len(grid), None, None, None)]:
            if audio is None:  # the GRID utterances, summed
                runs = [timed(a, s, t if mode == "alignment" else None, args.repeat) + (len(a) / s,)
                        for _, a, s, t in grid]
                cpu, wall, dur, note = sum(r[0] for r in runs), sum(r[1] for r in runs), sum(r[3] for r in runs), ""
            else:
                cpu, wall, note = timed(audio, sr, text if mode == "alignment" else None, args.repeat)
                dur = len(audio) / sr
            total = [total[0] + dur, total[1] + cpu, total[2] + wall]
            print(f"{mode:11s} {name:18s} audio {dur:6.1f} s  CPU {cpu:6.2f} s ({dur / cpu:5.1f} x real time)"
                  f"  wall {wall:6.2f} s ({dur / wall:5.1f} x){note}")
        print(f"{mode:11s} {'all':18s} audio {total[0]:6.1f} s  CPU {total[1]:6.2f} s "
              f"({total[0] / total[1]:5.1f} x real time)  wall {total[2]:6.2f} s ({total[0] / total[2]:5.1f} x)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
