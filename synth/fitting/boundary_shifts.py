"""The lips' boundary offsets from the acoustic phone boundaries, per pair of viseme classes.

The viseme build times its tokens on articulatory boundaries
(:func:`synth.articulation.boundaries.articulatory_timeline`), and the table records the shifts
that make them.  They are fitted in two stages:

* through the dominance blend alone (:func:`fit_boundary_shifts`): per-phoneme keys of two lip
  measures (:func:`lip_measures`) fitted by least squares, every fitting utterance's boundaries
  moved to fit its own lips (:func:`lip_fitted_boundaries`), and each class pair's mean move
  kept;
* through the model itself (:func:`corrected_shifts`, after the build's synthesis correction of
  the vectors): each pair moves by the probe that lowers the model's own error near its
  boundaries most.
"""
from __future__ import annotations

import os
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from ..articulation import coarticulation
from ..articulation.boundaries import articulatory_timeline, boundary_keys, with_boundaries
from ..articulation.visemes import MAX_BOUNDARY_SHIFT_S
from ..core.landmarks import LOWER_OUTER, UPPER_OUTER, Y
from ..core.timeline import Timeline
from .drive import RESPONSE_LAG_S, Progress, run_jobs, utterance_drive
from .split import load_utterance

#: Moves tried per boundary by :func:`lip_fitted_boundaries` (seconds).  Finer steps or a third
#: sweep moved the held-out outer-aperture r of bench/ceiling.py by under 0.001.
BOUNDARY_STEPS_S = (-0.08, -0.06, -0.04, -0.02, -0.01, 0.01, 0.02, 0.04, 0.06, 0.08)
#: A class pair's shift is its tokens' summed offset over (tokens + this): pairs seen once or
#: twice, whose offset is mostly the tracker's noise, shrink towards no shift.  0 / 2 / 5 / 20
#: gave a held-out r of 0.849 / 0.848 / 0.847 / 0.841 (bench/ceiling.py, unlimited shares).
BOUNDARY_SHRINK_TOKENS = 2
#: Rounds of :func:`fit_boundary_shifts`: keys refitted on the moved boundaries, boundaries
#: fitted again from there.
BOUNDARY_ROUNDS = 2
#: Moves of a boundary that the build's shift correction tries through the model
#: (:func:`_boundary_probes`), and its rounds: each round can move a pair by one probe.  A
#: second round (about 12 more minutes of build) raised the held-out outer-aperture r by
#: 0.0006 in a scratch run, so there is one.
SHIFT_PROBES_S = (-0.04, -0.02, 0.02, 0.04)
SHIFT_CORRECTION_ROUNDS = 1
#: Pairs seen less often keep the blend's shift: a move that lowers the error of a few
#: boundaries is mostly fitting those tokens' noise.
SHIFT_CORRECTION_MIN_TOKENS = 5
#: A probe moves a boundary by at most this share of the phone it moves into.
PROBE_MAX_FRACTION = 0.35
#: Shorter phones than this are not made by :func:`lip_fitted_boundaries` (seconds).
MIN_PHONE_S = 0.01


# --------------------------------------------------------------------------------------------
# Fit through the blend
# --------------------------------------------------------------------------------------------
def lip_measures(points_mm: np.ndarray) -> np.ndarray:
    """Outer aperture and lower-lip height (mm) of lip points.

    Parameters
    ----------
    points_mm : ndarray, shape (..., 7, 2)

    Returns
    -------
    ndarray, shape (..., 2)
        ``upper_outer y - lower_outer y`` and ``lower_outer y``: the two measures of the
        fidelity goals (bench/fidelity.py), the first following the lip blend, the second
        the jaw's.
    """
    P = np.asarray(points_mm, float)
    return np.stack([P[..., UPPER_OUTER, Y] - P[..., LOWER_OUTER, Y], P[..., LOWER_OUTER, Y]], axis=-1)


def phone_onehot(timeline: Timeline, col: dict) -> np.ndarray:
    """(n_phones, len(col)): row i is 1 in column ``col[phoneme of phone i]``."""
    P = np.zeros((len(timeline.phones), len(col)))
    for i, p in enumerate(timeline.phones):
        P[i, col[p.phoneme]] = 1.0
    return P


def blend_lip_measures(timeline: Timeline, times_s: np.ndarray, keys: np.ndarray, col: dict,
                       params: coarticulation.Params) -> np.ndarray:
    """Lip measures (F, 2) blended from per-phoneme keys (n_phonemes, 2; row ``col[phoneme]``):
    the outer aperture through the lip weights, the lower-lip height through the jaw weights
    (:func:`synth.articulation.coarticulation.dominance_weights`)."""
    lips, jaw = coarticulation.dominance_weights(timeline, times_s, params=params)
    P = phone_onehot(timeline, col)
    return np.stack([lips @ P @ keys[:, 0], jaw @ P @ keys[:, 1]], axis=1)


def lip_measure_keys(utterances: Sequence[tuple], col: dict, params: coarticulation.Params) -> np.ndarray:
    """Per-phoneme keys (n_phonemes, 2) of the lip measures: least squares through the blend
    (:func:`blend_lip_measures`) over ``utterances``, (times_s, measured (F, 2), Timeline)."""
    keys = np.empty((len(col), 2))
    for k in range(2):
        A = np.concatenate([coarticulation.dominance_weights(tl, t, params=params)[k] @ phone_onehot(tl, col)
                            for t, _, tl in utterances])
        y = np.concatenate([m[:, k] for _, m, _ in utterances])
        keys[:, k] = np.linalg.lstsq(A, y, rcond=None)[0]
    return keys


def lip_fitted_boundaries(times_s: np.ndarray, measured: np.ndarray, timeline: Timeline, keys: np.ndarray,
                          col: dict, *, params, steps_s: Sequence[float] = BOUNDARY_STEPS_S,
                          sweeps: int = 2) -> np.ndarray:
    """The phone boundaries that best explain one utterance's measured lips.

    Coordinate descent from the timeline's boundaries: each inner boundary in turn takes the
    move of ``steps_s`` that lowers the squared error of the blended keys
    (:func:`blend_lip_measures`) to ``measured`` most, ``sweeps`` times over.

    Parameters
    ----------
    times_s : ndarray, shape (F,)
    measured : ndarray, shape (F, 2)
        :func:`lip_measures` of the utterance's valid frames.
    timeline : Timeline
        Contiguous phones (an alignment).
    keys : ndarray, shape (n_phonemes, 2)
    col : dict of str -> int
        Row of ``keys`` of each phoneme.

    Returns
    -------
    ndarray, shape (n_phones + 1,)
        Boundaries (seconds): the first onset, the inner boundaries, the last end.
    """
    def err(b):
        predicted = blend_lip_measures(with_boundaries(timeline, b), times_s, keys, col, params)
        return float(((predicted - measured) ** 2).sum())

    b = np.array([p.start_s for p in timeline.phones] + [timeline.phones[-1].end_s])
    best = err(b)
    for _ in range(sweeps):
        for i in range(1, b.size - 1):
            for step in steps_s:
                c = b.copy()
                c[i] += step
                if c[i] - c[i - 1] < MIN_PHONE_S or c[i + 1] - c[i] < MIN_PHONE_S:
                    continue
                e = err(c)
                if e < best:
                    best, b = e, c
    return b


def _lip_fit_job(args) -> np.ndarray:
    t, m, timeline, keys, col, params = args
    return lip_fitted_boundaries(t, m, timeline, keys, col, params=params)


def fit_boundary_shifts(utterances: Sequence[tuple], *, params: coarticulation.Params,
                        shrink_tokens: float = BOUNDARY_SHRINK_TOKENS, rounds: int = BOUNDARY_ROUNDS,
                        pool: ProcessPoolExecutor | None = None,
                        progress: Progress | None = None) -> tuple[dict, dict]:
    """The lips' boundary offset from the acoustic one, per pair of viseme classes.

    Per-phoneme keys of the lip measures are fitted by least squares through the blend
    (:func:`lip_measure_keys`, no muscle model); every utterance's boundaries are then moved to
    fit its own measured lips (:func:`lip_fitted_boundaries`).  Each (left class, right
    class) pair (:func:`synth.articulation.boundaries.boundary_class`) gets its tokens' mean move,
    shrunk towards 0 by ``shrink_tokens``.  One utterance's fitted boundaries also fit its
    noise; the mean over a pair's tokens keeps what is systematic.

    Parameters
    ----------
    utterances : sequence of (times_s (F,), measured (F, 2), Timeline)
        Valid frames and :func:`lip_measures` of the fitting set, with the acoustic alignments.
    params : coarticulation.Params
        The blend (already delayed by the model's response lag, as the build uses it).
    shrink_tokens, rounds
        :data:`BOUNDARY_SHRINK_TOKENS`, :data:`BOUNDARY_ROUNDS`.
    pool : ProcessPoolExecutor, optional
        Fits the utterances' boundaries in parallel.

    Returns
    -------
    shifts_s, tokens : dict of (str, str) -> float, dict of (str, str) -> int
    """
    col = {p: j for j, p in enumerate(sorted({ph.phoneme for _, _, tl in utterances for ph in tl.phones}))}
    shifts: dict[tuple[str, str], float] = {}
    for r in range(rounds):
        timed = [(t, m, articulatory_timeline(tl, shifts)) for t, m, tl in utterances]
        keys = lip_measure_keys(timed, col, params)
        moves: dict[tuple[str, str], list[float]] = {}
        jobs = [(t, m, moved, keys, col, params) for t, m, moved in timed]
        fitted_bounds = pool.map(_lip_fit_job, jobs) if pool is not None else map(_lip_fit_job, jobs)
        for n, ((_, _, tl), b) in enumerate(zip(utterances, fitted_bounds)):
            for key, start, fitted in zip(boundary_keys(tl), [p.start_s for p in tl.phones[1:]], b[1:-1]):
                moves.setdefault(key, []).append(float(fitted - start))
            if progress is not None:
                progress(r * len(utterances) + n + 1, rounds * len(utterances))
        shifts = {key: float(np.sum(v) / (len(v) + shrink_tokens)) for key, v in sorted(moves.items())}
    return shifts, {key: len(v) for key, v in sorted(moves.items())}


def grid_boundary_shifts(grid_dir: str | os.PathLike, phones_dir: str | os.PathLike, uids: Sequence[str], *,
                         params: coarticulation.Params, workers: int | None,
                         progress: Progress | None = None) -> tuple[dict, dict]:
    """:func:`fit_boundary_shifts` over GRID utterances ``uids``: their valid frames' lip
    measures with their acoustic alignments, fitted in ``workers`` processes (1 or None: in this
    one).  Returns ``(shifts_s, tokens)`` as :func:`fit_boundary_shifts`."""
    timed = []
    for uid in uids:
        track, timeline = load_utterance(grid_dir, phones_dir, uid)
        ok = track.valid
        timed.append((track.times_s[ok], lip_measures(track.points_mm[ok]), timeline))
    if workers is not None and workers > 1:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            return fit_boundary_shifts(timed, params=params, pool=pool, progress=progress)
    return fit_boundary_shifts(timed, params=params, progress=progress)


# --------------------------------------------------------------------------------------------
# Correction through the model
# --------------------------------------------------------------------------------------------


def _boundary_probes(args) -> list[tuple[tuple[str, str], float, float]]:
    """How the model's error near each boundary of one utterance changes when the boundary
    moves: ``[((left class, right class), move_s, change of the squared error)]``.

    The model is driven by ``vectors`` through the default coarticulation (as ``say`` drives
    it).  Each move in ``moves_s`` is tried on every other boundary at once (the even ones,
    then the odd ones; at most :data:`PROBE_MAX_FRACTION` of the phone it moves into), so
    the boundaries tried together are a phone apart.  A boundary's change is the squared
    error of the lip measures (:func:`lip_measures`) summed over the two phones it separates
    (from the start of the one before it to the end of the one after it, as aligned),
    ``RESPONSE_LAG_S`` later, as the lips show them: the two phones whose durations and
    centres the move changes.  Boundaries of the same parity have disjoint windows.

    Windows from the centre of the phone before to the centre of the phone after, which miss
    half of what a move changes, corrected the table less well: on every third fitting
    utterance (bench/fidelity.py's outer-aperture r, dominance; 0.860 before the correction)
    0.866 with those windows on the aligned phones and 0.861 on the articulatory ones, against
    0.868 with the two phones (0.867 articulatory).
    """
    grid_dir, phones_dir, uid, names, vectors, shifts_s, params, moves_s, spec = args
    track, timeline, drive = utterance_drive(grid_dir, phones_dir, uid, names, vectors, shifts_s, params, spec)
    measured = lip_measures(track.points_mm[track.valid])
    times = track.times_s[track.valid]

    def sq_error(tl: Timeline) -> np.ndarray:
        return ((lip_measures(drive(tl)) - measured) ** 2).sum(axis=1)

    base = sq_error(timeline)
    bounds = np.array([timeline.phones[0].start_s] + [p.end_s for p in timeline.phones])
    durations = np.diff(bounds)
    keys = boundary_keys(timeline)
    out = []
    for move in moves_s:
        for parity in (0, 1):
            inner = range(parity, len(keys), 2)
            b = bounds.copy()
            for k in inner:
                room = PROBE_MAX_FRACTION * (durations[k + 1] if move > 0 else durations[k])
                b[k + 1] += float(np.clip(move, -room, room))
            change = sq_error(with_boundaries(timeline, b)) - base
            for k in inner:
                near = (times >= bounds[k] + RESPONSE_LAG_S) & (times < bounds[k + 2] + RESPONSE_LAG_S)
                out.append((keys[k], float(move), float(change[near].sum())))
    return out


def corrected_shifts(shifts_s: dict, vectors: dict, names: tuple, run: dict) -> tuple[dict, dict]:
    """The boundary shifts after analysis by synthesis
    (:func:`synth.fitting.build.build_visemes`'s ``shift_correction``):
    :data:`SHIFT_CORRECTION_ROUNDS` rounds of :func:`_boundary_probes` over the fitting
    utterances ``run["uids"]``; each class pair seen at least
    :data:`SHIFT_CORRECTION_MIN_TOKENS` times moves by the probe (or none) that lowers the
    model's summed error near its boundaries most.

    Returns
    -------
    shifts_s, corrections_s : dict of (str, str) -> float
        The corrected shifts, and what each round added in total.
    """
    shifts = dict(shifts_s)
    corrections = {key: 0.0 for key in shifts}
    done = 0
    for _ in range(SHIFT_CORRECTION_ROUNDS):
        jobs = [(str(run["grid_dir"]), str(run["phones_dir"]), uid, names, vectors, shifts, run["params"],
                 SHIFT_PROBES_S, run["spec"]) for uid in run["uids"]]
        change: dict[tuple[str, str], dict[float, float]] = {}
        seen: dict[tuple[str, str], int] = {}
        report = None if run["progress"] is None else (lambda k, start=done: run["progress"](start + k))
        for rows in run_jobs(_boundary_probes, jobs, run["workers"], report):
            for key, move, delta in rows:
                change.setdefault(key, {}).setdefault(move, 0.0)
                change[key][move] += delta
                if move == SHIFT_PROBES_S[0]:
                    seen[key] = seen.get(key, 0) + 1
        done += len(jobs)
        for key, by_move in change.items():
            if seen.get(key, 0) < SHIFT_CORRECTION_MIN_TOKENS:
                continue
            move, delta = min(by_move.items(), key=lambda kv: kv[1])
            if delta < 0.0:
                new = float(np.clip(shifts.get(key, 0.0) + move, -MAX_BOUNDARY_SHIFT_S, MAX_BOUNDARY_SHIFT_S))
                corrections[key] = corrections.get(key, 0.0) + new - shifts.get(key, 0.0)
                shifts[key] = new
    return shifts, corrections
