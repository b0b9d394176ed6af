"""The alternation of the dynamics identification and the key fit, cross-validated on the fitting set.

    python bench/alternate.py --workers 2                 # 2 folds of the 200 fitting utterances
    python bench/alternate.py --subset 20 --rounds 1 --search-size 2 --max-evals 3   # a smoke run
    python bench/alternate.py --dev                       # also the last round's fold-1 candidate on dev

Round 0 fits each fold's keys through the model file's dynamics; round k identifies the
dynamics with round k-1's keys held fixed (objective ``--objective``, default the four
measures and the closures), then refits the keys on them (the ablation's arm-1 budget,
synth.fitting.alternate).  Printed per round: each fold's knobs and identification objective
(its search subset), and the pooled held folds' r / RMSE per measure and closures.  Every
figure before ``--dev``'s is from the fitting set only.  Each round's keys (``.npz``) and
dynamics (``.yaml``) go to ``--out``.  With ``--dev`` the last round's fold-1 keys and dynamics
(fitted on that fold's fitting ids), round 0's fold-1 keys and the packaged table are driven
over the 40 dev utterances: dev figures, not used for any choice of the alternation.
"""
from __future__ import annotations

import argparse
import logging
import sys
import time
from dataclasses import replace
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from bench.ablation import GRID, PHONES, SPLIT, header, packaged_keys, row, subset  # noqa: E402
from synth.core.fileio import atomic_output  # noqa: E402
from synth.fitting.ablation import FitSet, drive_set  # noqa: E402
from synth.fitting.ablation import initial_keys, read_fit_data  # noqa: E402
from synth.fitting.alternate import ARM, Round, FoldData, alternate, fold_fitset, refit_keys  # noqa: E402
from synth.fitting.arms import load_keys, save_keys, score  # noqa: E402
from synth.fitting.identify import DEFAULT_KNOBS, KNOBS, OBJECTIVES, dynamics_yaml  # noqa: E402
from synth.fitting.split import folds, read_split  # noqa: E402
from synth.model.spec import DYNAMICS_SCALES, DYNAMICS_TIMES, DynamicsSpec, load_muscle_model  # noqa: E402


def knob_line(dynamics, knobs) -> str:
    merged = {**dynamics.scales, **dynamics.times_s}
    return ", ".join(f"{k} {merged[KNOBS[k][0]]:.4g}" for k in knobs)


def report_round(r: Round, knobs, out: Path, ids) -> None:
    print(f"\nround {r.index}", flush=True)
    for i, f in enumerate(r.folds):
        obj = "" if f.objective_before is None else \
            f"; objective {f.objective_before:.4f} -> {f.objective_after:.4f} mm² ({f.evaluations} evaluations)"
        print(f"  fold {i + 1}: {knob_line(f.dynamics, knobs)}{obj}")
        save_keys(out / f"round{r.index}_fold{i + 1}.npz", f.keys, ids=ids[i])
        with atomic_output(out / f"round{r.index}_fold{i + 1}_dynamics.yaml") as tmp:
            Path(tmp).write_text(dynamics_yaml(f.dynamics), encoding="utf-8")
        if f.curvature is not None:
            c = f.curvature
            print(f"  fold {i + 1} curvature (f0 {c.f0:.4f}; knob: d2f, 1 % alone, 1 % marginal, f(-h) f(+h) - f0):")
            for j, k in enumerate(c.knobs):
                prof = " ".join(f"{v - c.f0:+.4f}" for _, v in c.profiles[k])
                print(f"    {k:22s} {c.diagonal[j]:8.4f} {c.spread[k]['alone']:7.3f} {c.spread[k]['marginal']:7.3f}  {prof}")
            print("    eigenvalues " + " ".join(f"{w:.3g}" for w in c.eigenvalues) + f"; condition {c.condition:.3g}")
    print("  CV (pooled held folds): " + header())
    print("  " + row(f"round {r.index}", r.cv), flush=True)
    summary = out / "rounds.yaml"
    done = yaml.safe_load(summary.read_text()) if summary.is_file() and r.index else []
    done.append({"round": r.index, "cv": {k: list(v) for k, v in r.cv.items()},
                 "folds": [{"knobs": {k: float({**f.dynamics.scales, **f.dynamics.times_s}[KNOBS[k][0]])
                                      for k in knobs},
                            "objective_before": f.objective_before, "objective_after": f.objective_after}
                           for f in r.folds]})
    with atomic_output(summary) as tmp:
        Path(tmp).write_text(yaml.safe_dump(done, sort_keys=False), encoding="utf-8")


def read_dynamics(path: Path) -> DynamicsSpec:
    """A ``dynamics`` section as :func:`report_round` wrote it (synth.fitting.identify.dynamics_yaml)."""
    body = yaml.safe_load(path.read_text())["dynamics"]
    return DynamicsSpec(scales={n: float(body[n]) for n in DYNAMICS_SCALES},
                        times_s={n: float(body[n]) for n in DYNAMICS_TIMES}, provenance=body["provenance"])


def saved_round(out: Path, k: int, ids) -> tuple:
    """Round ``k``'s fold-1 dynamics and keys as :func:`report_round` wrote them."""
    dyn = read_dynamics(out / f"round{k}_fold1_dynamics.yaml")
    keys = load_keys(out / f"round{k}_fold1.npz", ids=ids)
    if keys is None:
        raise SystemExit(f"{out}: round {k}'s fold-1 keys are missing or were fitted on other ids")
    return dyn, keys


def dev_rows(fs, base, dev, rounds, stage, *, packaged: bool = True) -> None:
    """The packaged table (if ``packaged``) and each ``(k, (dynamics, keys))`` of ``rounds``
    driven over ``dev``."""
    print(f"\ndev ({len(dev)} utterances): " + header())
    rows = [("packaged table", (base.dynamics, packaged_keys()[0]))] if packaged else []
    for label, (dyn, keys) in rows + [(f"round {k} fold 1", dk) for k, dk in rounds]:
        stage(f"dev: {label}")
        print("  " + row(label, score(drive_set(fold_fitset(fs, base, dyn), ARM, keys, dev))), flush=True)


def fold1_rounds(fs, base, fold, dev, out: Path, dyn_path: Path, stage) -> None:
    """Fold 1 alone (a round whose other fold did not finish): round 0's keys under the model
    file's dynamics and under ``dyn_path``'s, then keys refitted on the latter; each row on the
    held fold (fitting set) and on dev."""
    dyn = read_dynamics(dyn_path)
    _, keys0 = saved_round(out, 0, fold[0])
    print("fold 1 held (fitting set) and dev: " + header())

    def rows(label, d, keys):
        for name, ids in (("held", fold[1]), ("dev", dev)):
            stage(f"{label}: {name}")
            print("  " + row(f"{label}, {name}", score(drive_set(fold_fitset(fs, base, d), ARM, keys, ids))),
                  flush=True)

    rows("round 0", base.dynamics, keys0)
    rows("identified, round-0 keys", dyn, keys0)
    stage("fold 1: first keys, then refit on the identified dynamics")
    sub = fold_fitset(replace(fs, uids=tuple(fold[0])), base, base.dynamics)
    net, k0, fits0 = initial_keys(sub, read_fit_data(sub), ARM)
    keys1 = refit_keys(FoldData(fs=sub, held=tuple(fold[1]), net=net, keys0=k0, fits0=fits0), base, dyn)
    save_keys(out / "fold1_refit.npz", keys1, ids=fold[0])
    rows("identified, refitted keys", dyn, keys1)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--subset", type=int, default=None, help="fitting utterances used (default: all 200)")
    ap.add_argument("--folds", type=int, default=2)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--search-size", type=int, default=6)
    ap.add_argument("--max-evals", type=int, default=14)
    ap.add_argument("--objective", choices=OBJECTIVES, default="measures")
    ap.add_argument("--knobs", nargs="+", default=list(DEFAULT_KNOBS), choices=list(KNOBS))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--dev", action="store_true", help="drive the last round's fold-1 candidate over dev")
    ap.add_argument("--out", type=Path, default=REPO / "build" / "alternate")
    ap.add_argument("--dev-only", type=int, nargs="+", default=None, metavar="ROUND",
                    help="only the dev rows of these finished rounds' fold-1 candidates, from the keys and dynamics "
                    "--out holds (with --dev: the packaged table's row too)")
    ap.add_argument("--fold1-dynamics", type=Path, default=None, metavar="YAML",
                    help="score fold 1 only: its held fold and dev driven by round 0's fold-1 keys under the model "
                    "file's dynamics and under this dynamics section, then by keys refitted on it")
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(name)s %(message)s",
                        filename=str(args.out / "log.txt"))
    logging.getLogger("synth.model.equilibrium").setLevel(logging.ERROR)
    split = read_split(SPLIT)
    fitting = subset(split.fitting, args.subset)
    _, shifts = packaged_keys()
    base = load_muscle_model()
    fs = FitSet(grid_dir=str(GRID), phones_dir=str(PHONES), uids=fitting, shifts_s=shifts, workers=args.workers)
    fold_ids = folds(fitting, args.folds)
    t0 = time.perf_counter()

    def stage(name):
        print(f"[{time.perf_counter() - t0:6.0f} s] {name}", flush=True)

    if args.fold1_dynamics is not None:
        fold1_rounds(fs, base, fold_ids[0], split.heldout, args.out, args.fold1_dynamics, stage)
        return 0
    if args.dev_only is not None:
        rounds = [(k, saved_round(args.out, k, fold_ids[0][0])) for k in args.dev_only]
        dev_rows(fs, base, split.heldout, rounds, stage, packaged=args.dev)
        return 0

    print(f"fitting utterances {len(fitting)}, {args.folds} folds; objective {args.objective}; "
          f"search {args.search_size} utterances x {args.max_evals} evaluations", flush=True)
    history = alternate(fs, fold_ids, base, rounds=args.rounds, knobs=args.knobs, search_size=args.search_size,
                        max_evals=args.max_evals, objective=args.objective, stage=stage,
                        finished=lambda r: report_round(r, args.knobs, args.out, [f for f, _ in fold_ids]))
    if args.dev:
        dev_rows(fs, base, split.heldout, [(r.index, (r.folds[0].dynamics, r.folds[0].keys))
                                           for r in (history[0], history[-1])], stage)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
