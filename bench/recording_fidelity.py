"""Lips from a recording against real lips: the fidelity bench driven by three timings.

    python bench/recording_fidelity.py [--workers 2] [--first N] [--modes a,b,c]

The 40 dev utterances of GRID s1 (data/grid_s1/split.yaml ``heldout``) are scored exactly as
bench/fidelity.py scores its default (its ``evaluate``: the ``dominance`` model, the packaged
viseme table, the face's fixed asymmetry added; Pearson r / RMSE in mm of outer and inner
aperture, width and lower-lip height over all valid frames, and the P, B and M whose inner
aperture reaches <= 0.3 mm inside the phone), driven by

* (a) the speaker-HMM alignments (data/grid_s1/phones/<id>.lab), bench/fidelity.py's own;
* (b) PocketSphinx forced alignment of the audio (../shared/data/grid_s1/audio/<id>.flac) and its
  transcript (index.csv), :func:`synth.speech.recognize.align_recording` with ``text``;
* (c) PocketSphinx phone recognition of the audio alone (the same call without ``text``).

Only the transcript's words reach (b) and nothing but the audio reaches (c): GRID's word
alignments and its closed grammar are not used.  Every mode goes through the same packaged
viseme table, whose articulatory timing (the boundary shifts) was fitted on the speaker-HMM
alignments of the fitting set; (b) and (c) use those same shifts, not shifts refitted on
PocketSphinx's boundaries.  Also printed: the alignment's speed (audio duration / CPU time).
"""
from __future__ import annotations

import argparse
import csv
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from contextlib import nullcontext
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(REPO / "bench"))

import fidelity  # noqa: E402
from synth.articulation import coarticulation  # noqa: E402
from synth.core.errors import InputError  # noqa: E402
from synth.formats import read_timing  # noqa: E402

MODES = {"a": "speaker-HMM alignment", "b": "PocketSphinx, audio + transcript",
         "c": "PocketSphinx, audio alone"}
#: The most worker processes the bench may use (the machine is shared).
MAX_WORKERS = 2


def transcripts() -> dict[str, str]:
    """GRID s1's transcript of every utterance (index.csv), {id: words}."""
    with open(fidelity.GRID / "index.csv", newline="") as fh:
        return {row["id"]: row["transcript"] for row in csv.DictReader(fh)}


def timeline_of(job: tuple[str, str, str | None]):
    """Pool task: (id, timeline or None, error or None, CPU s, audio s) of one utterance in one mode."""
    uid, mode, text = job
    if mode == "a":
        return uid, read_timing(fidelity.PHONES / f"{uid}.lab"), None, 0.0, 0.0
    from synth.output.audio import read_audio
    from synth.speech.recognize import align_recording
    audio, rate = read_audio(fidelity.GRID / "audio" / f"{uid}.flac")
    t0 = time.process_time()
    try:
        tl = align_recording(audio, sample_rate_hz=rate, text=text if mode == "b" else None)
    except InputError as exc:  # AlignmentError (the decoder's own errors included): reported, left out
        return uid, None, f"{type(exc).__name__}: {exc}", time.process_time() - t0, audio.size / rate
    return uid, tl, None, time.process_time() - t0, audio.size / rate


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--workers", type=int, default=2, help=f"processes (at most {MAX_WORKERS})")
    ap.add_argument("--first", type=int, default=None, help="only the first N dev utterances (development)")
    ap.add_argument("--modes", default="a,b,c", help="which drives, comma-separated from a, b, c")
    args = ap.parse_args()
    if not 1 <= args.workers <= MAX_WORKERS:
        ap.error(f"--workers {args.workers}: expected 1..{MAX_WORKERS}")
    modes = [m.strip() for m in args.modes.split(",")]
    if not modes or any(m not in MODES for m in modes):
        ap.error(f"--modes {args.modes!r}: expected a comma-separated subset of {', '.join(MODES)}")
    _, dev = fidelity.split_ids()
    dev = dev[: args.first]
    words = transcripts()
    with (ProcessPoolExecutor(args.workers) if args.workers > 1 else nullcontext()) as pool:
        timelines, failed = {}, {}
        for mode in modes:
            jobs = [(uid, mode, words[uid]) for uid in dev]
            out = list(pool.map(timeline_of, jobs) if pool is not None else map(timeline_of, jobs))
            timelines[mode] = {uid: tl for uid, tl, _, _, _ in out if tl is not None}
            failed[mode] = {uid: err for uid, _, err, _, _ in out if err is not None}
            cpu, audio_s = sum(o[3] for o in out), sum(o[4] for o in out)
            if mode != "a":
                print(f"({mode}) aligned {len(timelines[mode])}/{len(dev)} at {audio_s / max(cpu, 1e-9):.1f} x "
                      f"real time (audio s / CPU s)")
            for uid, err in failed[mode].items():
                print(f"({mode}) {uid} not aligned: {err}")
        common = [uid for uid in dev if all(uid in timelines[m] for m in modes)]
        print(f"model {coarticulation.DEFAULT_MODEL}, packaged viseme table and its boundary shifts (fitted on the "
              "speaker-HMM alignments of the fitting set) in every mode")
        print(f"{'drive':36s} {'utts':>4s} " + " ".join(f"{m + ' r':>17s} {'RMSE':>6s}" for m in fidelity.MEASURES)
              + "  bilabials closed")
        for mode in modes:
            _print_row(mode, common, timelines[mode], pool)
        if len(common) < len(dev):   # each mode again on every utterance it aligned
            for mode in modes:
                if len(timelines[mode]) > len(common):
                    _print_row(mode, [u for u in dev if u in timelines[mode]], timelines[mode], pool)


def _print_row(mode: str, ids: list[str], timelines: dict, pool) -> None:
    """One line of the table: the mode's r / RMSE per measure and closures over ``ids``."""
    res = fidelity.evaluate(ids, coarticulation.DEFAULT_MODEL, pool=pool, timelines=timelines)
    row = " ".join(f"{res[m][0]:17.3f} {res[m][1]:6.2f}" for m in fidelity.MEASURES)
    c, n = res["closures"]
    print(f"({mode}) {MODES[mode]:32s} {len(ids):4d} {row}  {c}/{n}", flush=True)

if __name__ == "__main__":
    main()
