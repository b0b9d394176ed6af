"""Cost and fidelity against the model's resolution (orbicularis segments per band).

    python bench/segments.py                   # 4, 6, 8, 12, 16 segments, the dev set
    python bench/segments.py --segments 4 8    # other resolutions
    python bench/segments.py --cost-only       # the cost column alone (seconds, not minutes)
    python bench/segments.py --dev-subset 10   # the fidelity on the first 10 dev utterances

The paper's network has O(n) nodes and O(n^2) stiffness-matrix entries for n segments per band;
its implicit integrator forms and inverts that matrix whenever the lip contact set changes and
multiplies by it every sub-step.  For each resolution this prints

* the cost per video frame of the dynamics alone (``simulate`` of the default schedule at 25 fps
  on the first ``--cost-utterances`` dev utterances, run in this process one resolution after
  the other, so the ratios against 8 segments share one machine state), CPU and wall;
* the dev fidelity of the default model (bench/fidelity.py's measures: Pearson r and RMSE of
  outer and inner aperture, width and lower-lip height, and the bilabials closed at 100 fps),
  driven by the packaged table, fitted at its own resolution (visemes.yaml ``segments``).

The dev set is the 40 GRID s1 utterances of the split's ``heldout`` list (a development set:
it was used for choices, docs/fidelity.md).  BLAS is pinned to one thread unless the
environment sets it: the matrices are at most 126 x 126, where threads only add overhead, and
on a shared machine an oversubscribed BLAS made 16 segments twelve times slower.
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from bench.fidelity import GRID, MEASURES, PHONES, evaluate, split_ids  # noqa: E402
from synth.articulation import coarticulation  # noqa: E402
from synth.articulation.visemes import load_visemes  # noqa: E402
from synth.fitting.fit import network_for_track  # noqa: E402
from synth.fitting.tracks import read_track  # noqa: E402
from synth.formats import read_timing  # noqa: E402
from synth.model.dynamics import simulate  # noqa: E402

RESOLUTIONS = (4, 6, 8, 12, 16)
REFERENCE = 8
FPS = 25.0


def dynamics_cost(ids: list[str], segments: int) -> tuple[float, float, int]:
    """CPU and wall seconds of ``simulate`` alone over these utterances at 25 fps, and the frames."""
    cpu = wall = 0.0
    frames = 0
    for uid in ids:
        track = read_track(GRID / "tracks" / f"{uid}.csv")
        timeline = read_timing(PHONES / f"{uid}.lab")
        net = network_for_track(track.rest_mm, segments=segments)
        schedule = coarticulation.control_schedule(timeline, load_visemes(net.controls))
        times = np.arange(0.0, timeline.duration_s, 1.0 / FPS)
        c0, w0 = time.process_time(), time.perf_counter()
        simulate(net, schedule, times)
        cpu += time.process_time() - c0
        wall += time.perf_counter() - w0
        frames += times.size
    return cpu, wall, frames


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--segments", type=int, nargs="+", default=list(RESOLUTIONS))
    ap.add_argument("--cost-utterances", type=int, default=5, help="dev utterances timed per resolution")
    ap.add_argument("--cost-only", action="store_true", help="skip the dev fidelity")
    ap.add_argument("--dev-subset", type=int, default=None, help="fidelity on the first N dev utterances only")
    ap.add_argument("--workers", type=int, default=2, help="processes for the fidelity runs")
    args = ap.parse_args()
    resolutions = sorted(set(args.segments) | {REFERENCE})
    _, dev = split_ids()
    # the first resolution also warms the caches (imports, lexicon, BLAS) before any timing
    dynamics_cost(dev[:1], resolutions[0])
    cost = {n: dynamics_cost(dev[: args.cost_utterances], n) for n in resolutions}
    ref_cpu, ref_wall, _ = cost[REFERENCE]
    ids = dev[: args.dev_subset] if args.dev_subset else dev
    print(f"dev utterances: {len(ids)} of {len(dev)}; cost on the first {args.cost_utterances} at {FPS:g} fps; "
          f"BLAS threads {os.environ['OPENBLAS_NUM_THREADS']}; model {coarticulation.DEFAULT_MODEL}")
    head = f"{'segments':>8s} {'ms/frame':>9s} {'cpu x8':>7s} {'wall x8':>7s}"
    if not args.cost_only:
        head += " " + " ".join(f"{m + ' r':>17s} {'RMSE':>5s}" for m in MEASURES) + "  closed"
    print(head, flush=True)
    from concurrent.futures import ProcessPoolExecutor
    from contextlib import nullcontext
    with ProcessPoolExecutor(args.workers) if not args.cost_only else nullcontext() as pool:
        for n in resolutions:
            cpu, wall, frames = cost[n]
            row = f"{n:8d} {1e3 * cpu / frames:9.1f} {cpu / ref_cpu:7.2f} {wall / ref_wall:7.2f}"
            if not args.cost_only:
                res = evaluate(ids, coarticulation.DEFAULT_MODEL, pool=pool, segments=n)
                row += " " + " ".join(f"{res[m][0]:17.3f} {res[m][1]:5.2f}" for m in MEASURES)
                row += f"  {res['closures'][0]}/{res['closures'][1]}"
            print(row, flush=True)


if __name__ == "__main__":
    main()
