"""The paper's section-6 experiment on GRID s1's held-out set; writes data/grid_s1/experiment.md.

    python bench/experiment.py [--workers 2] [--max-evaluations 200] [--limit N] [--build-seconds S]
                               [--visemes FILE]

(a) per-frame dynamic fits (the paper's circles), (b) the fitted visemes switched at the phone
onsets through the dynamics (crosses), (c) the key-frame baseline without dynamics, (d) the
same visemes through the default coarticulation (dominance blend, activation rise) and the
dynamics, which is what `say` does.  RMSE
in mm of the seven points against the measured ones minus the face's rest offset
(synth.fit.rest_offset_mm), valid frames only.  ``--build-seconds`` records the viseme
build's wall time (from ``say-fit --build-visemes``) in the report.
"""
from __future__ import annotations

import argparse
import datetime
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from synth.experiment import (DEFAULT_GRID_DIR, HELDOUT_SEARCH, Split, grid_ids, heldout_experiment,  # noqa: E402
                              split_ids, summarise)
from synth.fileio import atomic_output  # noqa: E402
from synth.geometry import POINT_NAMES  # noqa: E402

OUT = REPO / "data" / "grid_s1" / "experiment.md"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--grid", default=str(DEFAULT_GRID_DIR))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--max-evaluations", type=int, default=HELDOUT_SEARCH.max_evaluations)
    ap.add_argument("--limit", type=int, default=None, help="only the first N held-out utterances")
    ap.add_argument("--build-seconds", type=float, default=None)
    ap.add_argument("--out", default=str(OUT))
    ap.add_argument("--visemes", default=None, help="viseme table for (b) and (c) (default: the packaged table)")
    args = ap.parse_args(argv)

    split = split_ids(grid_ids(args.grid))
    if args.limit:
        split = Split(split.fitting, split.heldout[:args.limit], split.rule)
    options = replace(HELDOUT_SEARCH, max_evaluations=args.max_evaluations)
    t0 = time.perf_counter()
    done = [0]

    def progress(k, n):
        done[0] = k
        print(f"  {k}/{n} utterances, {time.perf_counter() - t0:.0f} s", file=sys.stderr, flush=True)

    results = heldout_experiment(args.grid, args.visemes, split=split, options=options, workers=args.workers,
                                 progress=progress)
    wall = time.perf_counter() - t0
    s = summarise(results)
    names = {"per_frame": "(a) fitted vector every frame (circles)",
             "visemes": "(b) one fitted viseme per phoneme, dynamics (crosses)",
             "keyframes": "(c) key-frame baseline, no dynamics",
             "blended": "(d) the same visemes, default coarticulation (dominance blend), dynamics"}
    lines = ["# GRID s1: the paper's section-6 experiment on the held-out set", "",
             f"Generated {datetime.date.today().isoformat()} by `python bench/experiment.py --workers {args.workers} "
             f"--max-evaluations {args.max_evaluations}"
             + (f" --limit {args.limit}" if args.limit else "")
             + (f" --build-seconds {args.build_seconds:.0f}" if args.build_seconds else "")
             + (f" --visemes {args.visemes}" if args.visemes else "") + "`.", "",
             f"Held-out utterances: {s['utterances']} ({split.rule}; `data/grid_s1/split.yaml`), "
             f"{s['frames']} valid frames.  Targets: measured points minus the face's fixed asymmetry "
             "(`synth.fit.rest_offset_mm`), the same for every drive.  RMSE = sqrt of the mean squared "
             "Euclidean point distance (mm).", "",
             "| drive | " + " | ".join(POINT_NAMES) + " | all |",
             "|---|" + "---:|" * (len(POINT_NAMES) + 1)]
    for key, label in names.items():
        r = s[key]
        lines.append(f"| {label} | " + " | ".join(f"{x:.2f}" for x in r["per_point"]) + f" | **{r['overall']:.3f}** |")
    a, b, c, d = (s[k]["overall"] for k in ("per_frame", "visemes", "keyframes", "blended"))
    lines += ["", f"- RMSE(b) / RMSE(a) = {b / a:.2f} (goal <= 1.5): {'met' if b <= 1.5 * a else 'NOT met'}",
              f"- RMSE(d) / RMSE(a) = {d / a:.2f} (the default coarticulation; same goal): "
              f"{'met' if d <= 1.5 * a else 'NOT met'}",
              f"- RMSE(a) = {a:.3f} mm (goal <= 1.0 mm): {'met' if a <= 1.0 else 'NOT met'}",
              f"- (b) vs (c): {'(b) beats (c)' if b < c else '(c) beats (b)'} ({b:.3f} vs {c:.3f} mm)", "",
              f"Per-frame dynamic fit (a): Nelder-Mead max_evaluations={options.max_evaluations}, "
              f"restarts={options.restarts}, warm start from the previous frame, {args.workers} processes; "
              f"{s['fit_frames_per_s']:.2f} frames/s per process; experiment wall time {wall:.0f} s.", ""]
    if args.build_seconds:
        lines += [f"Viseme build (`say-fit --build-visemes ../shared/data/grid_s1 --out visemes/`): "
                  f"{args.build_seconds:.0f} s wall.", ""]
    lines += ["Figures: `say-plot --out docs/` writes docs/fig3_horizontal.png, docs/fig4_vertical.png, "
              "docs/fig5_phase.png (first held-out utterance) and docs/table3_postures.png.", ""]
    per_utt = []
    for r in results:
        from synth.experiment import rmse_mm
        row = [rmse_mm(getattr(r, k), r.measured, r.valid)[1] for k in ("per_frame", "visemes", "keyframes", "blended")]
        per_utt.append(row)
    per_utt = np.array(per_utt)
    lines += ["Per-utterance overall RMSE (mm), median [min, max]: "
              + ", ".join(f"{lab} {np.median(per_utt[:, i]):.2f} [{per_utt[:, i].min():.2f}, {per_utt[:, i].max():.2f}]"
                          for i, lab in enumerate("abcd")), ""]
    with atomic_output(args.out) as tmp:
        Path(tmp).write_text("\n".join(lines), encoding="utf-8")
    print("\n".join(lines))
    np.savez_compressed("/tmp/experiment_results.npz", **{f"{r.uid}_{k}": getattr(r, k) for r in results
                                                          for k in ("measured", "per_frame", "visemes", "keyframes", "blended",
                                                                    "valid", "times_s")})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
