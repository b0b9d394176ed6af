"""What the physics adds: the ablation's arms driven from the same timelines, each with its own fitted keys.

    python bench/ablation.py                  # fit (or read the cached keys), print the dev table
    python bench/ablation.py --subset 20      # develop: 20 fitting and 20 dev utterances
    python bench/ablation.py --folds 5        # also 5-fold cross-validation over the fitting set
    python bench/ablation.py --refit          # ignore the cached keys
    python bench/ablation.py --experiment-rmse   # also bench/experiment.py's measure for (b) (c) (d)
    python bench/ablation.py --no-dev --fold-from-cache build/ablation/fit100
                                              # 2 folds: the cached keys' ids, and the rest

The arms (synth/fitting/arms.py): 1 ``dynamics`` (the dominance schedule through the model's
dynamics, as ``say`` runs it), 2 ``equilibrium`` (the quasi-static equilibrium of the same
schedule at every sample), 3 ``lagged`` (2 through a first-order lag, its time constants
fitted), 4 ``postures`` (the dominance blend of key postures, no muscle model), 5 ``inertia``
(vectors switched at the onsets, the dynamics only).  Every arm is timed by the packaged
table's boundary shifts and fitted on the fitting set (data/grid_s1/split.yaml) by the same
procedure and budget (synth/fitting/ablation.py); the extra row ``dynamics, packaged`` is arm 1
with the packaged table (visemes/visemes.yaml, which had a bigger budget).  Scored on the dev
set (the split's ``heldout``) as bench/fidelity.py scores: r and RMSE (mm) per measure over
the valid 25 fps frames, and the bilabials closed (inner aperture <= 0.3 mm on some 100 fps
sample inside every P B M).  Arm 6 ``keyframe`` is bench/experiment.py's key-frame baseline
(c) with keys of its own.  ``--experiment-rmse`` also prints, on the dev set, the section-6
experiment's measure (synth.fitting.experiment.rmse_mm: the seven points' RMSE in mm) of its
drives (b) ``inertia``, (c) ``keyframe`` and (d) ``dynamics``, each with its own keys and with
the packaged table.  Each stage prints its CPU (this process and its workers) and
wall time.

``--fold-from-cache DIR`` makes the cross-validation two folds of the fitting set: the ids
the keys in DIR were fitted on (read, not refitted) and the other fitting ids (keys fitted by
the same procedure and cached in ``--fold-cache``).
"""
from __future__ import annotations

import argparse
import logging
import os
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from synth.articulation.visemes import PHONEMES, load_visemes  # noqa: E402
from synth.fitting.ablation import FitSet, cross_validated, drive_set, fit_arms  # noqa: E402
from synth.fitting.arms import ARMS, MEASURES, ArmKeys, keys_ids, load_keys, save_keys, score  # noqa: E402
from synth.fitting.experiment import rmse_mm  # noqa: E402
from synth.fitting.split import partition_folds, read_split  # noqa: E402
from synth.model.geometry import build_network  # noqa: E402

GRID = REPO.parent / "shared" / "data" / "grid_s1"
PHONES = REPO / "data" / "grid_s1" / "phones"
SPLIT = REPO / "data" / "grid_s1" / "split.yaml"
#: bench/experiment.py's drives (b), (c), (d) as ablation arms.
EXPERIMENT_ARMS = {"inertia": "(b) switched visemes, dynamics", "keyframe": "(c) key-frame baseline",
                   "dynamics": "(d) dominance blend, dynamics"}
LABELS = {"keyframe": "6 keyframe (no dynamics)", "dynamics": "1 dynamics", "equilibrium": "2 equilibrium", "lagged": "3 eq. + lag",
          "postures": "4 postures", "inertia": "5 inertia", "lagged_postures": "4' postures, blend 41 ms late",
          "packaged": "1 dynamics, packaged table"}


class Stages:
    """Prints each stage's CPU (this process and its finished workers) and wall time."""

    def __init__(self):
        self.name, self.t0 = None, None

    @staticmethod
    def _now():
        t = os.times()
        return t.user + t.system + t.children_user + t.children_system, time.perf_counter()

    def __call__(self, name: str | None) -> None:
        if self.name is not None:
            cpu, wall = (a - b for a, b in zip(self._now(), self.t0))
            print(f"  [{self.name}: CPU {cpu:.0f} s, wall {wall:.0f} s]", flush=True)
        self.name, self.t0 = name, self._now()


def subset(ids, n):
    """``n`` ids spread evenly over the sorted list (GRID's first word follows the id's letter)."""
    if n is None or n >= len(ids):
        return tuple(ids)
    return tuple(ids[int(i)] for i in np.linspace(0, len(ids) - 1, n).round())


def keys_for(fs: FitSet, arms, cache: Path, refit: bool, stage) -> dict:
    """Every arm's keys: read from the cache (fitted on the same ids), else fitted and cached."""
    cache.mkdir(parents=True, exist_ok=True)
    keys = {} if refit else {a: load_keys(cache / f"{a}.npz", ids=fs.uids) for a in arms}
    missing = [a for a in arms if keys.get(a) is None]
    if missing:
        keys.update(fit_arms(fs, missing, stage=stage,
                             fitted=lambda k: save_keys(cache / f"{k.arm}.npz", k, ids=fs.uids)))
    return keys


def cached_folds(fitting, arms, cached: Path, other: Path, refit: bool):
    """Two folds of ``fitting``: the ids the keys in ``cached`` were fitted on, and the rest
    (keys in ``other``); ``(fold ids, fit)`` for :func:`cross_validated`."""
    recorded = {keys_ids(p) for p in (cached / f"{a}.npz" for a in arms) if p.is_file()}
    if len(recorded) != 1:
        raise SystemExit(f"{cached}: {len(recorded)} different fitting sets among the arms' keys; expected one")
    first = recorded.pop()
    rest = tuple(u for u in fitting if u not in set(first))

    def fit(sub, arms, *, stage):
        return keys_for(sub, arms, cached if set(sub.uids) == set(first) else other, refit, stage)

    return partition_folds(fitting, [rest, first]), fit


def packaged_keys() -> tuple[ArmKeys, dict]:
    table = load_visemes(build_network().controls)
    phonemes = tuple(p for p in PHONEMES if p in table.vectors)
    return (ArmKeys(arm="dynamics", phonemes=phonemes, vectors=np.array([table.vectors[p] for p in phonemes]),
                    names=table.names), table.boundary_shifts_s)


def row(label: str, res: dict) -> str:
    cells = " ".join(f"{res[m][0]:7.3f} {res[m][1]:5.2f}" for m in MEASURES)
    c, n = res["closures"]
    return f"{label:30s} {cells}   {c:3d}/{n}"


def header() -> str:
    return f"{'arm':30s} " + " ".join(f"{m[:13]:>13s}" for m in MEASURES) + "   bilabials"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--subset", type=int, default=None, help="fitting and dev utterances used (default: all)")
    ap.add_argument("--fit-subset", type=int, default=None, help="fitting utterances used (default: --subset)")
    ap.add_argument("--folds", type=int, default=0, help="K-fold cross-validation over the fitting set (0: off)")
    ap.add_argument("--workers", type=int, default=2, help="processes")
    ap.add_argument("--cache", type=Path, default=REPO / "build" / "ablation", help="folder of the fitted keys")
    ap.add_argument("--fold-from-cache", type=Path, default=None,
                    help="2-fold cross-validation: the ids of the keys in this folder, and the rest")
    ap.add_argument("--fold-cache", type=Path, default=REPO / "build" / "ablation" / "fitB",
                    help="folder of the other fold's keys (with --fold-from-cache)")
    ap.add_argument("--no-dev", action="store_true", help="leave out the dev table")
    ap.add_argument("--refit", action="store_true", help="fit every arm again")
    ap.add_argument("--arms", nargs="+", default=list(ARMS), choices=ARMS)
    ap.add_argument("--no-packaged", action="store_true", help="leave out the packaged table's row")
    ap.add_argument("--experiment-rmse", action="store_true",
                    help="also the seven-point RMSE (mm) of bench/experiment.py's (b) (c) (d), own keys and packaged")
    args = ap.parse_args()
    if args.experiment_rmse:
        args.arms = list(dict.fromkeys(args.arms + list(EXPERIMENT_ARMS)))
    logging.getLogger("synth.model.equilibrium").setLevel(logging.ERROR)
    split = read_split(SPLIT)
    fitting = subset(split.fitting, args.fit_subset or args.subset)
    dev = subset(split.heldout, args.subset)
    packaged, shifts = packaged_keys()
    fs = FitSet(grid_dir=str(GRID), phones_dir=str(PHONES), uids=fitting, shifts_s=shifts, workers=args.workers)
    stage = Stages()
    t_all = time.perf_counter()
    print(f"fitting utterances: {len(fitting)}; dev utterances: {len(dev)}; arms: {' '.join(args.arms)}", flush=True)
    keys = {} if args.no_dev else keys_for(fs, args.arms, args.cache / f"fit{len(fitting)}", args.refit, stage)
    results, drives = {}, {}
    for arm in [] if args.no_dev else args.arms + ([] if args.no_packaged else ["packaged"]):
        stage(f"dev: {arm}")
        k = packaged if arm == "packaged" else keys[arm]
        drives[arm] = drive_set(fs, k.arm, k, dev)
        results[arm] = score(drives[arm])
        print("  " + row(LABELS[arm], results[arm]), flush=True)
    rmse = {}
    if args.experiment_rmse and not args.no_dev:  # a dev-set measure
        for arm in EXPERIMENT_ARMS:
            stage(f"dev: {arm}, packaged table")
            own = drives[arm]
            pack = drives["packaged"] if arm == "dynamics" and "packaged" in drives else \
                drive_set(fs, arm, replace(packaged, arm=arm), dev)
            rmse[arm] = tuple(rmse_mm(np.concatenate([d.synthesized for d in ds]),
                                      np.concatenate([d.measured for d in ds]))[1] for ds in (own, pack))
    cv = {}
    if args.fold_from_cache is not None:
        fold_ids, fit = cached_folds(fitting, args.arms, args.fold_from_cache, args.fold_cache, args.refit)
        args.folds = len(fold_ids)
        held = cross_validated(fs, args.folds, args.arms, stage=stage, fold_ids=fold_ids, fit=fit)
        cv = {arm: score(d) for arm, d in held.items()}
    elif args.folds:
        held = cross_validated(fs, args.folds, args.arms, stage=stage)
        cv = {arm: score(d) for arm, d in held.items()}
    stage(None)
    lag = keys.get("lagged")
    if lag is not None:
        print("lag time constants (fitted): " + ", ".join(f"{g} {1000 * v:.0f} ms" for g, v in lag.lag_s.items()))
    if results:
        print(f"\ndev set ({len(dev)} utterances; keys fitted on {len(fitting)}): r and RMSE (mm)")
        print(header())
        for arm, res in results.items():
            print(row(LABELS[arm], res))
    if cv:
        print(f"\n{args.folds}-fold cross-validation over the {len(fitting)} fitting utterances (pooled held folds)")
        print(header())
        for arm, res in cv.items():
            print(row(LABELS[arm], res))
    if rmse:
        print(f"\nbench/experiment.py's measure on the dev set: seven-point RMSE (mm), own keys (fitted on "
              f"{len(fitting)}) / packaged table")
        for arm, label in EXPERIMENT_ARMS.items():
            print(f"{label:34s} {rmse[arm][0]:6.3f} {rmse[arm][1]:6.3f}")
    print(f"\ntotal wall time {time.perf_counter() - t_all:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
