"""Fidelity of the synthesized lips against real lips (GRID s1), per coarticulation model.

    python bench/fidelity.py                 # the table on the held-out set
    python bench/fidelity.py --fit-params    # also grid-search the inertia leads and the
                                             # dominance rates on the fitting set
    python bench/fidelity.py --visemes FILE  # another viseme table (default: the packaged one)

Each held-out utterance is driven from its phone-level alignment (data/grid_s1/phones/<id>.lab,
the same timing `say --timing` replays), with the model's rest shape fitted to the speaker's
rest frames, and sampled at the video's 25 fps.  Synthesized and measured tracks are compared
after the same normalisation (model mm, rest width 50 mm; the model's points shifted by the face's
fixed asymmetry, synth.fitting.fit.rest_offset_mm, as in bench/experiment.py) on four measures: outer aperture
(upper_outer - lower_outer), inner aperture (upper_inner - lower_inner), mouth width (corner to
corner) and lower-lip height (lower_outer y).  Printed: Pearson r and RMSE (mm) per measure and
model, pooled over all valid frames, and the share of bilabial tokens whose lips close
(inner aperture <= 0.3 mm on some 100 fps sample inside the phone).
"""
from __future__ import annotations

import argparse
import functools
import itertools
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import yaml

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from synth.articulation import coarticulation  # noqa: E402
from synth.articulation.coarticulation import BILABIALS  # noqa: E402
from synth.core.landmarks import (  # noqa: E402
    CORNER_LEFT, CORNER_RIGHT, LOWER_INNER, LOWER_OUTER, UPPER_INNER, UPPER_OUTER, X, Y,
)
from synth.model.dynamics import simulate  # noqa: E402
from synth.model.equilibrium import equilibrium  # noqa: E402
from synth.fitting.fit import network_for_track, rest_offset_mm  # noqa: E402
from synth.formats import read_timing  # noqa: E402
from synth.fitting.tracks import read_track  # noqa: E402
from synth.articulation.visemes import load_visemes, phone_vectors  # noqa: E402

GRID = REPO.parent / "shared" / "data" / "grid_s1"
PHONES = REPO / "data" / "grid_s1" / "phones"
SPLIT = REPO / "data" / "grid_s1" / "split.yaml"
MEASURES = ("outer_aperture", "inner_aperture", "width", "lower_lip_y")


def measures(P: np.ndarray) -> dict[str, np.ndarray]:
    return {"outer_aperture": P[..., UPPER_OUTER, Y] - P[..., LOWER_OUTER, Y],
            "inner_aperture": P[..., UPPER_INNER, Y] - P[..., LOWER_INNER, Y],
            "width": P[..., CORNER_RIGHT, X] - P[..., CORNER_LEFT, X], "lower_lip_y": P[..., LOWER_OUTER, Y]}


def split_ids() -> tuple[list[str], list[str]]:
    if SPLIT.exists():
        doc = yaml.safe_load(SPLIT.read_text())
        return list(doc["fitting"]), list(doc["heldout"])
    ids = sorted(p.stem for p in PHONES.glob("*.lab"))
    held = ids[::6]
    return [i for i in ids if i not in held], held


def synthesize(uid: str, model: str, params=coarticulation.DEFAULT, *, fps: float | None = None,
               visemes: str | None = None, segments: int | None = None, timeline=None):
    """(track, synthesized points (F, 7, 2), the face's rest offset (7, 2), timeline, times (F,)).

    ``timeline`` drives the lips instead of the speaker-HMM alignment (bench/recording_fidelity.py).

    The model is symmetric and the face is not: measured points are compared with the
    synthesized points plus the offset; the model's own closure with the points alone.
    """
    track = read_track(GRID / "tracks" / f"{uid}.csv")
    timeline = read_timing(PHONES / f"{uid}.lab") if timeline is None else timeline
    net = network_for_track(track.rest_mm, segments=segments)
    table = load_visemes(net.controls, visemes)
    times = track.times_s if fps is None else np.arange(0.0, timeline.duration_s, 1.0 / fps)
    if model == "keyframe":
        targets = np.array([equilibrium(net, v, strict=True) for v in phone_vectors(timeline, table)])
        X = coarticulation.keyframe_positions(timeline, targets, times, net.rest_positions_mm)
    else:
        schedule = coarticulation.control_schedule(timeline, table, model=model, params=params)
        X = simulate(net, schedule, times).positions_mm
    return track, net.landmarks(X), rest_offset_mm(net, track.rest_mm), timeline, times


def _one(uid, model, params, visemes, segments=None, timelines=None):
    """Measured and synthesized measures of one utterance, and its bilabial closures."""
    given = None if timelines is None else timelines[uid]
    track, P, offset, timeline, _ = synthesize(uid, model, params, visemes=visemes, segments=segments,
                                               timeline=given)
    ok = track.valid
    closures = []
    if any(p.phoneme in BILABIALS for p in timeline.phones):
        _, P100, _, _, t100 = synthesize(uid, model, params, fps=100.0, visemes=visemes, segments=segments,
                                         timeline=given)
        ap = measures(P100)["inner_aperture"]
        for ph in timeline.phones:
            if ph.phoneme in BILABIALS:
                inside = (t100 >= ph.start_s) & (t100 < ph.end_s)
                closures.append(bool(inside.any() and ap[inside].min() <= 0.3))
    return measures(track.points_mm[ok]), measures(P[ok] + offset), closures


def evaluate(ids, model, params=coarticulation.DEFAULT, *, visemes=None, pool=None, segments=None,
             timelines=None):
    """Pooled r and RMSE per measure, and closures; ``timelines`` {id: Timeline} replaces the
    speaker-HMM alignments."""
    meas, synth = {m: [] for m in MEASURES}, {m: [] for m in MEASURES}
    closures = []
    run = functools.partial(_one, model=model, params=params, visemes=visemes, segments=segments,
                            timelines=timelines)
    for a, b, c in (pool.map(run, ids) if pool is not None else map(run, ids)):
        for m in MEASURES:
            meas[m].append(a[m]); synth[m].append(b[m])
        closures += c
    out = {}
    for m in MEASURES:
        x, y = np.concatenate(meas[m]), np.concatenate(synth[m])
        out[m] = (float(np.corrcoef(x, y)[0, 1]), float(np.sqrt(np.mean((x - y) ** 2))))
    out["closures"] = (sum(closures), len(closures))
    return out


def score(result) -> float:
    """One number to rank parameter settings: mean r of outer aperture and lower-lip height."""
    return 0.5 * (result["outer_aperture"][0] + result["lower_lip_y"][0])


def fit_params(ids, *, visemes=None, pool=None):
    best = {}
    t0 = time.perf_counter()
    base = coarticulation.DEFAULT
    grid = [replace(base, lips_lead_s=a, jaw_lead_s=b) for a, b in itertools.product((0.0, 0.04, 0.08), (0.0, 0.04, 0.08))]
    best["inertia"] = max(((score(evaluate(ids, "inertia", p, visemes=visemes, pool=pool)), p) for p in grid), key=lambda x: x[0])
    grid = [replace(best["inertia"][1], theta_anticipatory_per_s=a, theta_carryover_per_s=c)
            for a, c in itertools.product((8.0, 14.0, 24.0), (12.0, 20.0, 32.0))]
    best["dominance"] = max(((score(evaluate(ids, "dominance", p, visemes=visemes, pool=pool)), p) for p in grid), key=lambda x: x[0])
    for model, (s, p) in best.items():
        print(f"best {model}: score {s:.3f}  lips_lead {p.lips_lead_s:.3f} s, jaw_lead {p.jaw_lead_s:.3f} s, "
              f"theta_ant {p.theta_anticipatory_per_s:g}/s, theta_car {p.theta_carryover_per_s:g}/s")
    print(f"(parameter search on {len(ids)} fitting utterances took {time.perf_counter() - t0:.0f} s)")
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fit-params", action="store_true")
    ap.add_argument("--fit-subset", type=int, default=50, help="fitting utterances used by --fit-params")
    ap.add_argument("--visemes", default=None, help="viseme table YAML (default: the packaged table)")
    ap.add_argument("--workers", type=int, default=2, help="processes (utterances run in parallel)")
    args = ap.parse_args()
    fitting, held = split_ids()
    params = {m: coarticulation.DEFAULT for m in coarticulation.MODELS}
    from concurrent.futures import ProcessPoolExecutor
    from contextlib import nullcontext
    # The pool is shut down before the interpreter exits: left to atexit, its wake-up pipe
    # may already be closed, and Python prints an ignored OSError traceback.
    with (ProcessPoolExecutor(args.workers) if args.workers > 1 else nullcontext()) as pool:
        if args.fit_params:
            best = fit_params(fitting[: args.fit_subset], visemes=args.visemes, pool=pool)
            params.update({m: p for m, (_, p) in best.items()})
        print(f"held-out utterances: {len(held)}; visemes: {args.visemes or 'packaged default'}")
        print(f"{'model':10s} " + " ".join(f"{m + ' r':>17s} {'RMSE':>6s}" for m in MEASURES) + "  bilabials closed")
        for model in coarticulation.MODELS:
            t0 = time.perf_counter()
            res = evaluate(held, model, params[model], visemes=args.visemes, pool=pool)
            row = " ".join(f"{res[m][0]:17.3f} {res[m][1]:6.2f}" for m in MEASURES)
            c, n = res["closures"]
            print(f"{model:10s} {row}  {c}/{n}   ({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
