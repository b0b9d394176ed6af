"""The ablation's fit: every arm of :mod:`synth.fitting.arms` gets its own keys by one procedure.

:func:`fit_arms` runs the procedure of :mod:`synth.fitting.arms` (the module notes) on a
:class:`FitSet`; :func:`drive_set` drives a set of utterances with one arm's keys and
:func:`cross_validated` scores every arm by K-fold cross-validation over the fitting set
(keys fitted on K-1 folds, the held fold driven, the drives pooled).

The budget is the same for every arm: one ridge least-squares fit of key postures through
the arm's linear response, one static vector fit per posture (vector arms), one round of
analysis by synthesis through the arm's own forward model.  The lag of ``lagged`` is fitted
on its keys before and after that round.
"""
from __future__ import annotations

import logging
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..articulation import coarticulation
from ..articulation.visemes import PHONEMES
from ..core.timeline import SILENCE
from ..model.spec import ModelSpec
from .arms import (ARMS, LAG_GRID_S, LAG_GROUPS, LAGGED_DOMINANCE_ARMS, MEASURES, POSTURE_ARMS, ArmKeys, Drive,
                   arm_timeline, check_arm, drive_utterance, lag_points, response_weights)
from .build import VISEME_SEARCH, corrected_key_fits, fit_keys, speaker_targets
from .drive import lagged_params, run_jobs
from .search import SearchOptions
from .split import folds, load_utterance
from .targets import choose_tokens, read_tokens, trajectory_targets, with_contact

log = logging.getLogger(__name__)

#: The vector fits of every non-critical key (first fits and refits alike, every vector arm):
#: the per-frame search's tolerances, from rest.  The build's :data:`VISEME_SEARCH` costs
#: about 4 times as much per key (6 keys of 6 fitting utterances: 193 s of CPU for 25 keys);
#: P B M F V keep it, since the looser search stops their lips 0.1-0.2 mm short of contact.
KEY_SEARCH = SearchOptions(max_evaluations=2000)

#: ``stage(name)``: called as each stage of a fit starts (the bench times them).
Stage = Callable[[str], None]


@dataclass(frozen=True)
class FitSet:
    """Where and how the arms are fitted and driven.

    Attributes
    ----------
    grid_dir, phones_dir : str
        GRID folder and ``<id>.lab`` alignments.
    uids : tuple of str
        The fitting utterances.
    shifts_s : dict
        The boundary shifts every arm is timed by.
    params : coarticulation.Params
    spec : ModelSpec or None
    workers : int or None
    """

    grid_dir: str
    phones_dir: str
    uids: tuple[str, ...]
    shifts_s: dict
    params: coarticulation.Params = coarticulation.DEFAULT
    spec: ModelSpec | None = None
    workers: int | None = 2


def drive_set(fs: FitSet, arm: str, keys: ArmKeys, uids: Sequence[str], *, keep_grid: bool = False,
              progress: Callable[[int], None] | None = None) -> list[Drive]:
    """:func:`synth.fitting.arms.drive_utterance` of every utterance of ``uids`` with ``arm``'s keys."""
    jobs = [(check_arm(arm), keys, fs.grid_dir, fs.phones_dir, uid, fs.shifts_s, fs.params, fs.spec, keep_grid)
            for uid in uids]
    return run_jobs(drive_utterance, jobs, fs.workers, progress)


def fit_lag(drives: Sequence[Drive]) -> dict[str, float]:
    """The lag's time constants (s) per :data:`synth.fitting.arms.LAG_GROUPS` group, each the
    one of :data:`synth.fitting.arms.LAG_GRID_S` with the least squared error of its measure
    over the drives' valid frames (groups in order, each given the ones before).

    Parameters
    ----------
    drives : sequence of Drive
        Drives of the unlagged arm with ``grid_points`` kept.
    """
    lag = {g: 0.0 for g in LAG_GROUPS}
    for group in LAG_GROUPS:
        fn = MEASURES[group]
        target = np.concatenate([fn(d.measured) for d in drives])
        errors = []
        for tau in LAG_GRID_S:
            trial = {**lag, group: float(tau)}
            pred = np.concatenate([fn(lag_points(d.grid_s, d.grid_points, trial)[d.frames]) for d in drives])
            errors.append(float(np.sum((pred - target) ** 2)))
        lag[group] = float(LAG_GRID_S[int(np.argmin(errors))])
    return lag


def lagged_drives(drives: Sequence[Drive], lag_s: dict) -> list[Drive]:
    """Drives of the equilibrium (grid points kept) as the ``lagged`` arm shows them."""
    out = []
    for d in drives:
        P = lag_points(d.grid_s, d.grid_points, lag_s)
        out.append(replace(d, synthesized=P[d.frames], grid_points=P))
    return out


@dataclass
class _Data:
    """The fitting set read once: tokens, rests and per utterance (acoustic timeline, valid
    frame times, motion from rest)."""

    tokens: dict
    rests: list
    utterances: list
    phonemes: list


def read_fit_data(fs: FitSet) -> _Data:
    """Read the fitting set's tokens (target frames, on the moved boundaries) and trajectories."""
    chosen = choose_tokens(Path(fs.phones_dir), fs.uids, None)
    uids = [u for u in fs.uids if chosen.get(u)]
    tokens, rests, _ = read_tokens(fs.grid_dir, fs.phones_dir, uids, chosen, lagged_params(fs.params),
                                   fs.shifts_s, fs.workers)
    utterances = []
    for uid in uids:
        track, timeline = load_utterance(fs.grid_dir, fs.phones_dir, uid)
        ok = track.valid
        utterances.append((timeline, track.times_s[ok],
                           track.points_mm[ok] - track.rest_mm))
    phonemes = [ph for ph in PHONEMES if ph != SILENCE and ph in tokens]
    return _Data(tokens=tokens, rests=rests, utterances=utterances, phonemes=phonemes)


def initial_keys(fs: FitSet, data: _Data, arm: str, memo: dict | None = None) -> tuple:
    """Steps 1-2 for ``arm``: ``(net, ArmKeys, fits)`` (fits None for ``postures``).

    ``memo`` (target points' bytes -> fit) skips targets fitted already: P B M F V keep their
    target-frame medians in every arm (:func:`synth.fitting.targets.trajectory_targets`), so
    their vectors are fitted once for all the vector arms.
    """
    trajectories = [response_weights(arm, arm_timeline(arm, timeline, fs.shifts_s), t, data.phonemes,
                                     params=fs.params) + (motion,)
                    for timeline, t, motion in data.utterances]
    net, phonemes, targets = speaker_targets(data.rests, data.tokens, trajectories, spec=fs.spec)
    rest_points = net.landmarks(net.rest_positions_mm)
    if arm in POSTURE_ARMS:
        return net, ArmKeys(arm=arm, phonemes=tuple(phonemes), postures=targets - rest_points[None]), None
    memo = {} if memo is None else memo
    todo = [j for j, t in enumerate(targets) if t.tobytes() not in memo]
    options = [VISEME_SEARCH if phonemes[j] in coarticulation.CRITICAL else KEY_SEARCH for j in todo]
    for j, fit in zip(todo, fit_keys(net, [targets[j] for j in todo], fs.workers, options)):
        memo[targets[j].tobytes()] = fit
    fits = [memo[t.tobytes()] for t in targets]
    return net, _vector_keys(arm, net, phonemes, fits), fits


def _vector_keys(arm: str, net, phonemes, fits, lag_s: dict | None = None) -> ArmKeys:
    return ArmKeys(arm=arm, phonemes=tuple(phonemes), vectors=np.array([f.controls[0] for f in fits]),
                   lag_s=dict(lag_s or {}), names=tuple(net.controls.names))


def _residuals(drives: Sequence[Drive]) -> list[tuple]:
    return [d.weights + (d.measured - d.synthesized,) for d in drives]


def corrected_postures(keys: ArmKeys, net, residuals: Sequence[tuple]) -> ArmKeys:
    """``postures``' keys after one round of analysis by synthesis: each non-critical key moved
    by its correction (zero-prior ridge), inner lips in contact where the key is one."""
    phonemes = list(keys.phonemes)
    corrections = trajectory_targets(residuals, phonemes, np.zeros((len(phonemes), 7, 2)))
    rest_points = net.landmarks(net.rest_positions_mm)
    out = np.array(keys.postures, float)
    for j, p in enumerate(phonemes):
        if p not in coarticulation.CRITICAL:
            out[j] = with_contact(rest_points, out[j] + corrections[j]) - rest_points
    return replace(keys, postures=out)


def fit_arms(fs: FitSet, arms: Sequence[str] = ARMS, *, stage: Stage | None = None,
             fitted: Callable[[ArmKeys], None] | None = None) -> dict[str, ArmKeys]:
    """Every arm's keys fitted on ``fs.uids`` by the same procedure (module notes).

    Parameters
    ----------
    fs : FitSet
    arms : sequence of str
        Arms to fit (:data:`synth.fitting.arms.ARMS`).
    stage : callable, optional
        Called with each stage's name as it starts.
    fitted : callable, optional
        Called with each arm's keys as they are fitted (to cache them).

    Returns
    -------
    dict of str to ArmKeys
    """
    say = stage or (lambda name: None)
    for arm in arms:
        check_arm(arm)
    say("read the fitting set")
    data = read_fit_data(fs)
    base, eq_drives, out, memo = {}, None, {}, {}
    for arm in arms:
        kind = "lagged dominance" if arm in LAGGED_DOMINANCE_ARMS else arm
        if kind not in base:
            say(f"{kind}: key postures and vectors")
            base[kind] = initial_keys(fs, data, arm, memo)
        net, keys, fits = base[kind]
        keys = replace(keys, arm=arm)
        if arm in ("equilibrium", "lagged"):
            if eq_drives is None:
                say("equilibrium of the first keys over the fitting set")
                eq_drives = drive_set(fs, "equilibrium", replace(keys, arm="equilibrium"), fs.uids, keep_grid=True)
            drives = eq_drives
            if arm == "lagged":
                keys = replace(keys, lag_s=fit_lag(eq_drives))
                drives = lagged_drives(eq_drives, keys.lag_s)
        else:
            say(f"{arm}: drive the fitting set")
            drives = drive_set(fs, arm, keys, fs.uids)
        say(f"{arm}: correction")
        if arm in POSTURE_ARMS:
            out[arm] = corrected_postures(keys, net, _residuals(drives))
            if fitted is not None:
                fitted(out[arm])
            continue
        fits_c = corrected_key_fits(fits, net, list(keys.phonemes), _residuals(drives), workers=fs.workers,
                                    options=KEY_SEARCH)
        keys = _vector_keys(arm, net, keys.phonemes, fits_c, keys.lag_s)
        if arm == "lagged":
            say("lagged: refit the lag on its final keys")
            final = drive_set(fs, "equilibrium", replace(keys, arm="equilibrium"), fs.uids, keep_grid=True)
            keys = replace(keys, lag_s=fit_lag(final))
        out[arm] = keys
        if fitted is not None:
            fitted(keys)
    return out


def cross_validated(fs: FitSet, k: int, arms: Sequence[str] = ARMS, *, stage: Stage | None = None,
                    fold_ids: Sequence[tuple] | None = None,
                    fit: Callable[..., dict[str, ArmKeys]] | None = None) -> dict[str, list[Drive]]:
    """K-fold cross-validation over ``fs.uids`` (:func:`synth.fitting.split.folds`): per fold
    every arm fitted on the other folds (:func:`fit_arms`) and driven over the held fold.

    Parameters
    ----------
    fs : FitSet
    k : int
        Folds (ignored when ``fold_ids`` is given).
    arms : sequence of str
    stage : callable, optional
        Called with each stage's name as it starts.
    fold_ids : sequence of (fit ids, held ids), optional
        The folds, in place of ``folds(fs.uids, k)`` (for example
        :func:`synth.fitting.split.partition_folds` of a fold fitted before).
    fit : callable, optional
        ``fit(fitset, arms, stage=...)`` -> keys per arm, in place of :func:`fit_arms` (for
        example one that reads keys cached for the fold's fitting ids).

    Returns
    -------
    dict of str to list of Drive
        Per arm, the held folds' drives, pooled (score with :func:`synth.fitting.arms.score`).
    """
    say = stage or (lambda name: None)
    fit = fit or fit_arms
    fold_ids = list(folds(fs.uids, k) if fold_ids is None else fold_ids)
    n = len(fold_ids)
    out: dict[str, list[Drive]] = {a: [] for a in arms}
    for i, (fit_ids, held_ids) in enumerate(fold_ids):
        sub = replace(fs, uids=tuple(fit_ids))
        keys = fit(sub, arms, stage=lambda name, i=i: say(f"fold {i + 1}/{n}: {name}"))
        for arm in arms:
            say(f"fold {i + 1}/{n}: {arm}: drive the held fold")
            out[arm] += drive_set(sub, arm, keys[arm], held_ids)
    return out
