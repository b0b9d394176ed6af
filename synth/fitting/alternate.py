"""The alternation of the dynamics identification and the key fit, cross-validated (GRID s1).

The visemes and the dynamics are each fitted on the other, so the two fits alternate.  Per
fold of the fitting set (:func:`synth.fitting.split.folds`), round 0 fits the keys on the
fold's fitting ids through the model file's dynamics; round k identifies the dynamics on a
subset of the fold's fitting ids with round k-1's keys held fixed
(:class:`synth.fitting.identify.Objective`, :func:`synth.fitting.identify.coordinate_search`,
every candidate damped at rest and at every key's equilibrium), then refits the keys on those
dynamics.  After each round the held folds, each driven by its own fold's keys and dynamics,
are pooled and scored (:func:`synth.fitting.arms.score`); the alternation stops when a round
changes the cross-validated outer-aperture r by less than ``stop_r``, or after ``rounds``.

The key fit of every round is the ablation's budget for arm 1 (:mod:`synth.fitting.ablation`:
ridge least squares through the lagged dominance weights, one static vector fit per posture,
one correction round through the model's dynamics), not the full viseme build, whose boundary
probes and refinement cost 15-21 min per fit.  Its first two steps go through the equilibrium
only, which the identified knobs (masses, dashpots, activation and jaw time constants, the jaw's
frequency) do not move, so they are made once per fold; each round repeats the correction
through its own dynamics, from those first keys.
"""
from __future__ import annotations

import logging
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from contextlib import nullcontext
from dataclasses import dataclass, replace

import numpy as np

from ..core.errors import InputError
from ..model.spec import DynamicsSpec, ModelSpec, apply_dynamics
from .ablation import KEY_SEARCH, FitSet, _residuals, _vector_keys, drive_set, initial_keys, read_fit_data
from .arms import ArmKeys, Drive, score
from .build import corrected_key_fits
from .identify import DEFAULT_KNOBS, Curvature, Objective, coordinate_search, curvature, knob_values, params_for

log = logging.getLogger(__name__)

#: The issue's stop rule: a round that moves the cross-validated outer-aperture r less than this.
STOP_R = 0.002
#: The ablation's arm whose keys the alternation fits.
ARM = "dynamics"


@dataclass
class FoldRound:
    """One fold's result in one round.

    ``dynamics`` and ``keys`` (fitted on the fold's fitting ids); ``objective_before`` /
    ``objective_after``: the identification's objective (mm²) on its search subset at the
    previous round's dynamics and at these, both with the previous round's keys (None in
    round 0); ``evaluations``; ``curvature`` at the identified point (when measured).
    """

    dynamics: DynamicsSpec
    keys: ArmKeys
    objective_before: float | None = None
    objective_after: float | None = None
    evaluations: int = 0
    curvature: Curvature | None = None


@dataclass
class Round:
    """One round: ``index`` (0: the model file's dynamics), per fold a :class:`FoldRound`, and
    ``cv``: :func:`synth.fitting.arms.score` of the pooled held folds."""

    index: int
    folds: list[FoldRound]
    cv: dict


@dataclass
class FoldData:
    """One fold: its :class:`FitSet` (the fitting ids), held ids, and the first keys (the
    network they were fitted on, the keys, the vector fits), made once."""

    fs: FitSet
    held: tuple[str, ...]
    net: object
    keys0: ArmKeys
    fits0: list


def fold_fitset(fs: FitSet, base: ModelSpec, dynamics: DynamicsSpec) -> FitSet:
    """``fs`` with the model and the coarticulation's activation time constants of ``dynamics``."""
    return replace(fs, spec=apply_dynamics(base, dynamics), params=params_for(dynamics, fs.params))


def refit_keys(fold: FoldData, base: ModelSpec, dynamics: DynamicsSpec) -> ArmKeys:
    """The fold's keys through ``dynamics``: its first keys driven over its fitting ids, one
    correction round (:func:`synth.fitting.build.corrected_key_fits`), the vectors refitted."""
    fs = fold_fitset(fold.fs, base, dynamics)
    drives = drive_set(fs, ARM, fold.keys0, fs.uids)
    phonemes = list(fold.keys0.phonemes)
    fits = corrected_key_fits(fold.fits0, fold.net, phonemes, _residuals(drives), workers=fs.workers,
                              options=KEY_SEARCH)
    return _vector_keys(ARM, fold.net, phonemes, fits)


def search_subset(uids: Sequence[str], size: int) -> tuple[str, ...]:
    """Every k-th of ``uids``, ``size`` of them (the identification's search utterances)."""
    if not (isinstance(size, int) and size >= 1):
        raise InputError(f"search size {size!r}; expected an integer >= 1")
    return tuple(list(uids)[:: max(1, len(uids) // size)][:size])


def identify_on_keys(fold: FoldData, base: ModelSpec, start: DynamicsSpec, keys: ArmKeys, *, knobs: Sequence[str],
                     search_size: int, max_evals: int, objective: str, with_curvature: bool,
                     pool=None) -> FoldRound:
    """The dynamics identified on ``search_size`` of the fold's fitting ids from ``start``,
    ``keys`` held fixed; the keys are not refitted here (``keys`` is returned as they are)."""
    spec = apply_dynamics(base, start)
    table = keys.table(fold.net.controls, fold.fs.shifts_s)
    obj = Objective(fold.fs.grid_dir, fold.fs.phones_dir, search_subset(fold.fs.uids, search_size), spec, knobs,
                    pool=pool, objective=objective, table=table)
    x0 = np.log(knob_values(start, knobs))
    x, fx, evals = coordinate_search(obj, x0, np.log(obj.lo), np.log(obj.hi), max_evals=max_evals)
    curv = curvature(obj, x) if with_curvature else None
    return FoldRound(dynamics=obj.dynamics(x), keys=keys, objective_before=obj(x0), objective_after=fx,
                     evaluations=evals, curvature=curv)


def held_drives(folds: Sequence[FoldData], base: ModelSpec, results: Sequence[FoldRound]) -> list[Drive]:
    """Each fold's held ids driven by its own keys and dynamics, pooled."""
    out: list[Drive] = []
    for fold, res in zip(folds, results):
        out += drive_set(fold_fitset(fold.fs, base, res.dynamics), ARM, res.keys, fold.held)
    return out


def alternate(fs: FitSet, fold_ids: Sequence[tuple], base: ModelSpec, *, rounds: int = 3, stop_r: float = STOP_R,
              knobs: Sequence[str] = DEFAULT_KNOBS, search_size: int = 6, max_evals: int = 14,
              objective: str = "measures", curvature_folds: Sequence[int] = (0,),
              stage: Callable[[str], None] | None = None,
              finished: Callable[[Round], None] | None = None) -> list[Round]:
    """Alternate the dynamics identification and the key fit over cross-validation folds.

    Parameters
    ----------
    fs : FitSet
        Where the utterances are and the boundary shifts (its ``uids`` are not used; its
        ``spec`` and ``params`` are replaced per round).
    fold_ids : sequence of (fit ids, held ids)
        The folds (:func:`synth.fitting.split.folds`), from the fitting set only.
    base : ModelSpec
        The model whose dynamics round 0 uses and the rounds start from.
    rounds : int
        Rounds after round 0, at most.
    stop_r : float
        Stop when a round moves the cross-validated outer-aperture r by less.
    search_size, max_evals, objective, knobs
        The identification's (:class:`synth.fitting.identify.Objective`).
    curvature_folds : sequence of int
        Folds whose identified point's curvature is measured (2 evaluations per knob).
    stage, finished : callable, optional
        Called with each stage's name as it starts; with each :class:`Round` as it ends.

    Returns
    -------
    list of Round
        Round 0, then one per round run.
    """
    say = stage or (lambda name: None)
    if not (isinstance(rounds, int) and rounds >= 0) or not stop_r > 0:
        raise InputError(f"rounds = {rounds!r}, stop_r = {stop_r!r}; expected an integer >= 0 and a positive r")
    folds = []
    for i, (fit_ids, held) in enumerate(fold_ids):
        sub = fold_fitset(replace(fs, uids=tuple(fit_ids)), base, base.dynamics)
        say(f"fold {i + 1}: first keys (equilibrium) on {len(fit_ids)} utterances")
        net, keys0, fits0 = initial_keys(sub, read_fit_data(sub), ARM)
        folds.append(FoldData(fs=sub, held=tuple(held), net=net, keys0=keys0, fits0=fits0))
    results = []
    for i, fold in enumerate(folds):
        say(f"round 0, fold {i + 1}: keys through the model file's dynamics")
        results.append(FoldRound(dynamics=base.dynamics, keys=refit_keys(fold, base, base.dynamics)))
    say("round 0: drive the held folds")
    history = [Round(0, results, score(held_drives(folds, base, results)))]
    if finished is not None:
        finished(history[-1])
    with ProcessPoolExecutor(fs.workers) if fs.workers and fs.workers > 1 else nullcontext() as pool:
        for k in range(1, rounds + 1):
            results = []
            for i, (fold, prev) in enumerate(zip(folds, history[-1].folds)):
                say(f"round {k}, fold {i + 1}: identify the dynamics on round {k - 1}'s keys")
                res = identify_on_keys(fold, base, prev.dynamics, prev.keys, knobs=knobs, search_size=search_size,
                                       max_evals=max_evals, objective=objective,
                                       with_curvature=i in curvature_folds, pool=pool)
                say(f"round {k}, fold {i + 1}: refit the keys on those dynamics")
                results.append(replace(res, keys=refit_keys(fold, base, res.dynamics)))
            say(f"round {k}: drive the held folds")
            history.append(Round(k, results, score(held_drives(folds, base, results))))
            if finished is not None:
                finished(history[-1])
            change = abs(history[-1].cv["outer_aperture"][0] - history[-2].cv["outer_aperture"][0])
            if change < stop_r:
                log.info("alternate: round %d moved the CV outer r by %.4f < %g: stop", k, change, stop_r)
                break
    return history
