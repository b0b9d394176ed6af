"""The key postures a viseme fit aims at, from the phone tokens of GRID's fitting set.

Per phone token (sil skipped) the frame of extreme posture inside it (:func:`target_frame`)
gives the token's motion from its utterance's rest.  A phoneme's key is either the per-point
median of those motions (:func:`median_target`) or the key motions that best reproduce the
fitting set's whole tracks through the dominance blend (:func:`trajectory_targets`), with the
inner lips put in contact where the tracker cannot tell them from touching
(:func:`with_contact`).
"""
from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from ..articulation import coarticulation
from ..articulation.boundaries import articulatory_timeline
from ..core.landmarks import CHIN, LOWER_INNER, UPPER_INNER, X, Y, inner_aperture_mm
from ..core.timeline import SILENCE, VOWELS
from ..formats import read_timing
from .drive import run_jobs
from .split import load_utterance

#: GRID s1's tracker noise, 0.5 px (the data's README) at about 38 px per 50 mm of mouth width:
#: inner apertures this small are contact.
CONTACT_NOISE_MM = 0.5 * 50.0 / 38.0

#: Ridge of the trajectory targets towards the target-frame medians, in frames' worth of
#: squared error: small beside a phoneme's ~100 tokens of ~3 frames each, large beside a
#: phoneme GRID has a handful of.
TRAJECTORY_RIDGE = 2.0


def target_frame(points_mm: np.ndarray, rest_mm: np.ndarray, times_s: np.ndarray, valid: np.ndarray, *,
                 start_s: float, end_s: float, phoneme: str) -> int | None:
    """The frame of extreme posture inside a phone ``[start_s, end_s)``.

    For a consonant the frame of least inner aperture (its constriction: the closure of
    P, B, M, the lip-teeth contact of F, V); for a vowel the frame whose seven points are
    furthest (summed distance) from the utterance's rest.  Furthest-from-rest for
    consonants picks, in GRID's fast speech, the frame where the next vowel has already
    opened the mouth (T's median inner aperture was 8.8 mm).  A phone shorter than a frame
    interval that contains no frame time takes the valid frame nearest its midpoint, if
    within half a frame interval.

    Parameters
    ----------
    points_mm : ndarray, shape (F, 7, 2)
    rest_mm : ndarray, shape (7, 2)
    times_s : ndarray, shape (F,)
    valid : ndarray of bool, shape (F,)

    Returns
    -------
    int or None
        Frame index, or None when no valid frame falls in (or next to) the phone.
    """
    times = np.asarray(times_s, float)
    ok = np.asarray(valid, bool)
    inside = np.flatnonzero(ok & (times >= start_s) & (times < end_s))
    if inside.size == 0:
        cand = np.flatnonzero(ok)
        if cand.size == 0:
            return None
        mid = 0.5 * (start_s + end_s)
        k = int(cand[np.argmin(np.abs(times[cand] - mid))])
        step = float(np.median(np.diff(times))) if times.size > 1 else math.inf
        return k if abs(times[k] - mid) <= 0.5 * step + 1e-9 else None
    P = np.asarray(points_mm, float)[inside]
    if phoneme not in VOWELS:
        return int(inside[np.argmin(inner_aperture_mm(P))])
    dist = np.linalg.norm(P - np.asarray(rest_mm, float)[None], axis=2).sum(axis=1)
    return int(inside[np.argmax(dist)])


def choose_tokens(phones_dir: Path, ids: Sequence[str], max_tokens: int | None) -> dict[str, set[int]]:
    """Per utterance, the phone indices to use: up to ``max_tokens`` per phoneme (not sil).

    A phoneme's tokens, listed in sorted-id order, are subsampled evenly (deterministic), so
    they come from the whole fitting set: GRID's first word is fixed by the id's first letter,
    and the first tokens in id order would all share one carrier word.
    """
    where: dict[str, list[tuple[str, int]]] = {}
    for uid in ids:
        timeline = read_timing(phones_dir / f"{uid}.lab")
        for i, ph in enumerate(timeline.phones):
            if ph.phoneme != SILENCE:
                where.setdefault(ph.phoneme, []).append((uid, i))
    chosen: dict[str, set[int]] = {}
    for ph, toks in where.items():
        n = len(toks) if max_tokens is None else min(max_tokens, len(toks))
        pick = np.unique(np.linspace(0, len(toks) - 1, n).round().astype(int))
        for k in pick:
            uid, i = toks[k]
            chosen.setdefault(uid, set()).add(i)
    return chosen


def tokens_of(args) -> tuple[np.ndarray, list[tuple[str, np.ndarray]], tuple]:
    """One utterance's rest points (7, 2), its chosen tokens' motion from rest
    ``[(phoneme, target points - rest points (7, 2))]``, and its trajectory
    ``(phonemes (n_phones,), lip weights (F, n_phones), jaw weights (F, n_phones),
    motion from rest (F, 7, 2))`` over its valid frames (:func:`trajectory_targets`)."""
    grid_dir, phones_dir, uid, wanted, params, shifts_s = args
    track, timeline = load_utterance(grid_dir, phones_dir, uid)
    timeline = articulatory_timeline(timeline, shifts_s)
    rows = []
    for i, ph in enumerate(timeline.phones):
        if i not in wanted:
            continue
        k = target_frame(track.points_mm, track.rest_mm, track.times_s, track.valid,
                         start_s=ph.start_s, end_s=ph.end_s, phoneme=ph.phoneme)
        if k is not None:
            rows.append((ph.phoneme, track.points_mm[k] - track.rest_mm))
    ok = track.valid
    lips, jaw = coarticulation.dominance_weights(timeline, track.times_s[ok], params=params)
    trajectory = (tuple(p.phoneme for p in timeline.phones), lips, jaw, track.points_mm[ok] - track.rest_mm)
    return track.rest_mm, rows, trajectory


def trajectory_targets(trajectories: Sequence[tuple], phonemes: Sequence[str],
                       prior: np.ndarray, *, ridge: float = TRAJECTORY_RIDGE,
                       fixed: frozenset = coarticulation.CRITICAL) -> np.ndarray:
    """Key postures that best reproduce whole tracks through the coarticulation blend.

    With the key motions ``T`` (n_phonemes, 7, 2) from rest, the blend predicts frame ``f``
    of an utterance as ``sum_i w_fi T[phoneme_i]`` (:func:`synth.articulation.coarticulation.dominance_weights`:
    the lip weights for the six lip points, the jaw weights for the chin; sil is rest, 0).
    ``T`` minimises the squared error over every valid frame of the fitting set plus
    ``ridge * |T - prior|^2`` per phoneme (``prior``: the target-frame medians), which keeps
    rare phonemes near their tokens.  Phonemes in ``fixed`` (the critical P B M F V) keep
    their prior: their key is the constriction itself, which the schedule holds for the
    whole phone; fitted, the key would average the closure with the opening frames around
    it (P's came out 1.8 mm open).  This is the analysis-by-synthesis of section 5.3 at
    the level of a phoneme: the key vector that, blended with its neighbours, matches the
    measured motion, rather than the posture of one frame, which the neighbours have already
    pulled towards themselves (a vowel's median frame undershoots its key).

    Returns
    -------
    ndarray, shape (n_phonemes, 7, 2)
    """
    col = {p: j for j, p in enumerate(phonemes)}
    n = len(phonemes)
    lhs = {"lips": np.zeros((n, n)), "jaw": np.zeros((n, n))}
    rhs = {"lips": np.zeros((n, 14)), "jaw": np.zeros((n, 14))}
    for phones, w_lips, w_jaw, motion in trajectories:
        onehot = np.zeros((len(phones), n))
        for i, p in enumerate(phones):
            if p in col:  # sil (and any phoneme without a key) is rest: contributes 0
                onehot[i, col[p]] = 1.0
        y = motion.reshape(len(motion), 14)
        for key, w in (("lips", w_lips), ("jaw", w_jaw)):
            a = w @ onehot
            lhs[key] += a.T @ a
            rhs[key] += a.T @ y
    flat_prior = prior.reshape(n, 14)
    out = np.empty((n, 14))
    chin = np.zeros(14, bool)
    chin[[2 * CHIN + X, 2 * CHIN + Y]] = True
    ridges = np.where([p in fixed for p in phonemes], 1e12, ridge)
    for key, cols in (("lips", ~chin), ("jaw", chin)):
        sol = np.linalg.solve(lhs[key] + np.diag(ridges), rhs[key] + ridges[:, None] * flat_prior)
        out[:, cols] = sol[:, cols]
    return out.reshape(n, 7, 2)


def median_target(rest_points: np.ndarray, motions: np.ndarray) -> np.ndarray:
    """A phoneme's target points (7, 2): rest plus the per-point median motion of its tokens
    (shape (n, 7, 2)), with the inner lips put in contact (:func:`with_contact`) when the tokens'
    median inner-aperture change is within the noise."""
    return with_contact(rest_points, np.median(motions, axis=0),
                        aperture_change_mm=float(np.median(motions[:, UPPER_INNER, Y] - motions[:, LOWER_INNER, Y])))


def with_contact(rest_points: np.ndarray, motion: np.ndarray, *,
                 aperture_change_mm: float | None = None) -> np.ndarray:
    """Rest plus a key motion (7, 2), with the inner lips put in contact when the motion
    opens them by at most :data:`CONTACT_NOISE_MM` from rest (or crosses them).

    The per-point medians of closed tokens are not closed (each lip's median comes from
    different tokens: P's is 0.2 mm open where the median token is 0.09 mm), and a blended
    key may cross; lips that the tracker cannot tell from touching are touching.
    """
    target = rest_points + motion
    change = motion[UPPER_INNER, Y] - motion[LOWER_INNER, Y] if aperture_change_mm is None else aperture_change_mm
    if change <= CONTACT_NOISE_MM:
        mid = 0.5 * (target[UPPER_INNER, Y] + target[LOWER_INNER, Y])
        target[UPPER_INNER, Y] = target[LOWER_INNER, Y] = mid
    return target


def read_tokens(grid_dir: str | os.PathLike, phones_dir: str | os.PathLike, uids: Sequence[str],
                chosen: dict[str, set[int]], params: coarticulation.Params, shifts_s: dict,
                workers: int | None, progress: Callable[[int], None] | None = None) -> tuple[dict, list, list]:
    """:func:`tokens_of` every utterance of ``uids`` (its ``chosen`` phones, timed on the
    boundaries moved by ``shifts_s``, the blend's weights by ``params``), in ``workers``
    processes, ``progress(k)`` after the k-th.

    Returns
    -------
    tokens : dict of str to list of ndarray (7, 2)
        Per phoneme, its tokens' motion from their utterance's rest, in ``uids`` order.
    rests : list of ndarray (7, 2)
        Every utterance's rest points.
    trajectories : list of tuple
        Every utterance's trajectory (:func:`trajectory_targets`).
    """
    jobs = [(str(grid_dir), str(phones_dir), uid, chosen[uid], params, shifts_s) for uid in uids]
    tokens: dict[str, list[np.ndarray]] = {}
    rests = []
    trajectories = []
    for rest, rows, trajectory in run_jobs(tokens_of, jobs, workers, progress):
        rests.append(rest)
        trajectories.append(trajectory)
        for ph, motion in rows:
            tokens.setdefault(ph, []).append(motion)
    return tokens, rests, trajectories
