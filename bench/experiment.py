"""The paper's section-6 experiment on GRID s1's held-out set; writes data/grid_s1/experiment.md.

    python bench/experiment.py [--workers 2] [--max-evaluations 200] [--limit N] [--build-seconds S]
                               [--visemes FILE] [--fits FILE.npz] [--reuse-fits]

(a) per-frame dynamic fits (the paper's circles), (b) the fitted visemes switched at the phone
onsets through the dynamics (crosses), (c) the key-frame baseline without dynamics, (d) the
same visemes through the default coarticulation (dominance blend, activation rise) and the
dynamics, which is what `say` does.  RMSE
in mm of the seven points against the measured ones minus the face's rest offset
(synth.fitting.fit.rest_offset_mm), valid frames only.  ``--build-seconds`` records the viseme
build's wall time (from ``say-fit --build-visemes``) in the report.

Every run saves the drives' points to ``--fits`` (default /tmp/experiment_results.npz).  The
per-frame fits (a) do not depend on the viseme table and take about 45 minutes on 2 cores;
``--reuse-fits`` takes them from that file (same held-out set and evaluation budget, checked)
and recomputes (b), (c) and (d) only, in about a minute, for a rebuilt table.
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

from synth.fitting.experiment import HELDOUT_SEARCH, heldout_experiment, summarise  # noqa: E402
from synth.fitting.grid import DEFAULT_GRID_DIR  # noqa: E402
from synth.fitting.split import Split, grid_ids, split_ids  # noqa: E402
from synth.core.fileio import atomic_output  # noqa: E402
from synth.core.landmarks import POINT_NAMES

OUT = REPO / "data" / "grid_s1" / "experiment.md"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--grid", default=str(DEFAULT_GRID_DIR))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--max-evaluations", type=int, default=HELDOUT_SEARCH.max_evaluations)
    ap.add_argument("--limit", type=int, default=None, help="only the first N held-out utterances")
    ap.add_argument("--build-seconds", type=float, default=None)
    ap.add_argument("--out", default=str(OUT))
    ap.add_argument("--visemes", default=None, help="viseme table for (b), (c), (d) (default: the packaged table)")
    ap.add_argument("--fits", default="/tmp/experiment_results.npz", help="where the drives' points are saved")
    ap.add_argument("--reuse-fits", action="store_true", help="take (a) from --fits instead of fitting again")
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

    reuse = load_fits(args.fits, args.max_evaluations) if args.reuse_fits else None
    results = heldout_experiment(args.grid, args.visemes, split=split, options=options, workers=args.workers,
                                 reuse=reuse, progress=progress)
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
             + (f" --visemes {args.visemes}" if args.visemes else "")
             + (" --reuse-fits" if args.reuse_fits else "") + "`"
             + (f" ((a) reused from {args.fits}: {reuse_note(args.fits)})" if args.reuse_fits else "") + ".", "",
             f"Held-out utterances: {s['utterances']} ({split.rule}; `data/grid_s1/split.yaml`), "
             f"{s['frames']} valid frames.  Targets: measured points minus the face's fixed asymmetry "
             "(`synth.fitting.fit.rest_offset_mm`), the same for every drive.  RMSE = sqrt of the mean squared "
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
              f"{fps_text(s['fit_frames_per_s'])} frames/s per process; experiment wall time {wall:.0f} s"
              + (" (without (a))" if args.reuse_fits else "") + ".", ""]
    if args.build_seconds:
        lines += [f"Viseme build (`say-fit --build-visemes ../shared/data/grid_s1 --out visemes/`): "
                  f"{args.build_seconds:.0f} s wall.", ""]
    lines += ["Figures: `say-plot --out docs/` writes docs/fig3_horizontal.png, docs/fig4_vertical.png, "
              "docs/fig5_phase.png (first held-out utterance) and docs/table3_postures.png.", ""]
    per_utt = []
    for r in results:
        from synth.fitting.experiment import rmse_mm
        row = [rmse_mm(getattr(r, k), r.measured, r.valid)[1] for k in ("per_frame", "visemes", "keyframes", "blended")]
        per_utt.append(row)
    per_utt = np.array(per_utt)
    lines += ["Per-utterance overall RMSE (mm), median [min, max]: "
              + ", ".join(f"{lab} {np.median(per_utt[:, i]):.2f} [{per_utt[:, i].min():.2f}, {per_utt[:, i].max():.2f}]"
                          for i, lab in enumerate("abcd")), ""]
    with atomic_output(args.out) as tmp:
        Path(tmp).write_text("\n".join(lines), encoding="utf-8")
    print("\n".join(lines))
    arrays = {f"{r.uid}_{k}": getattr(r, k) for r in results
              for k in ("measured", "per_frame", "visemes", "keyframes", "blended", "valid", "times_s",
                        "fit_seconds", "fit_frames")}
    arrays["max_evaluations"] = np.array(args.max_evaluations)
    arrays["generated_on"] = np.array(reuse_note(args.fits) if args.reuse_fits else datetime.date.today().isoformat())
    with atomic_output(args.fits) as tmp:
        with open(tmp, "wb") as fh:
            np.savez_compressed(fh, **arrays)
    return 0


def fps_text(fps: float) -> str:
    return "n/a (reused fits without timings)" if not np.isfinite(fps) else f"{fps:.2f}"


def load_fits(path: str, max_evaluations: int) -> dict:
    """An earlier run's (a) per utterance: ``{uid: (per_frame, fit_seconds, fit_frames)}``."""
    try:
        z = np.load(path)
    except OSError as exc:
        raise SystemExit(f"cannot read the per-frame fits {path!r}: {exc}; run without --reuse-fits first") from exc
    if "max_evaluations" in z.files and int(z["max_evaluations"]) != max_evaluations:
        raise SystemExit(f"{path!r} was fitted with max_evaluations={int(z['max_evaluations'])}; "
                         f"expected {max_evaluations} (pass --max-evaluations to match)")
    out = {}
    for key in z.files:
        if key.endswith("_per_frame"):
            uid = key[: -len("_per_frame")]
            secs = float(z[f"{uid}_fit_seconds"]) if f"{uid}_fit_seconds" in z.files else float("nan")
            frames = int(z[f"{uid}_fit_frames"]) if f"{uid}_fit_frames" in z.files else 0
            out[uid] = (z[key], secs, frames)
    return out


def reuse_note(path: str) -> str:
    """When the reused fits were made (the file's own record, else its modification date)."""
    try:
        z = np.load(path)
        if "generated_on" in z.files:
            return str(z["generated_on"])
    except OSError:
        return "unknown"
    return "fitted " + datetime.date.fromtimestamp(Path(path).stat().st_mtime).isoformat()


if __name__ == "__main__":
    raise SystemExit(main())
