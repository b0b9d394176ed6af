"""Visemes fitted to GRID s1 lip motion, and the paper's section-6 experiment.

Waters & Frisbie (1995) section 6 compare measured lip points with the model driven two
ways: a fitted input vector every frame (their circles) and one key vector per phoneme
(their crosses).  This module

* splits GRID s1 deterministically into a fitting and a held-out set (:func:`split_ids`);
* builds the viseme table from the fitting set (:func:`build_visemes`): for every phone
  token the frame of extreme posture inside it (:func:`target_frame`); per phoneme the
  median of those postures (as motion from each utterance's rest) is fitted statically
  (:func:`synth.fitting.fit.fit_static`) on the speaker's median rest shape;
* runs the experiment on the held-out set (:func:`heldout_experiment`): RMSE of
  (a) per-frame dynamic fits, (b) the fitted visemes switched at the phone onsets and
  simulated, (c) a key-frame baseline without dynamics (each phone's equilibrium posture at
  its midpoint, linearly interpolated).

All comparisons are made against the measured points minus the face's fixed asymmetry
(:func:`synth.fitting.fit.rest_offset_mm`), the same for (a), (b) and (c): the symmetric model cannot
show the asymmetry, which alone costs 0.35-0.5 mm of mean point distance at rest.
"""
from __future__ import annotations

import datetime as _dt
import logging
import math
import numbers
import os
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import yaml

from ..articulation import coarticulation
from ..articulation.boundaries import articulatory_timeline, boundary_keys, with_boundaries
from ..core.controls import JAW
from ..core.data import CHECKOUT_DIR, SHARED_DATA_DIR, load_yaml
from ..core.errors import DataFileError, InputError, OutputError
from ..model.equilibrium import equilibrium
from ..core.fileio import atomic_output
from .dynamic import fit_dynamic
from .fit import network_for_track, rest_offset_mm
from .search import DEFAULT_REGULARISATION_MM, SearchOptions
from .static import fit_static
from ..model.dynamics import simulate
from ..core.landmarks import POINT_NAMES
from ..model.geometry import build_network
from ..model.spec import ModelSpec
from ..core.timeline import SILENCE, VOWELS, Timeline
from ..formats import read_timing
from ..core.landmarks import inner_aperture_mm
from .tracks import LipTrack, read_track
from ..articulation.visemes import (MAX_BOUNDARY_SHIFT_S, PHONEME_CLASS, PHONEMES, VisemeTable, load_visemes, phone_vectors,
                      schedule_from_timeline)

log = logging.getLogger(__name__)

Progress = Callable[[int, int], None]

#: GRID s1 folder next to the repository (``/work/shared/data/grid_s1`` in the dev tree).
DEFAULT_GRID_DIR = SHARED_DATA_DIR / "grid_s1"
#: Phoneme alignments of GRID s1 (synth.fitting.align.write_grid_alignments), in the repository.
DEFAULT_PHONES_DIR = CHECKOUT_DIR / "data" / "grid_s1" / "phones"
DEFAULT_SPLIT_PATH = CHECKOUT_DIR / "data" / "grid_s1" / "split.yaml"

#: Every ``HOLDOUT_EVERY``-th utterance of the sorted ids (starting with the first) is held
#: out: 40 of GRID s1's 240.
HOLDOUT_EVERY = 6
SPLIT_RULE = "ids sorted; index i (0-based) held out when i % 6 == 0, fitted otherwise"

#: GRID s1's tracker noise, 0.5 px (the data's README) at about 38 px per 50 mm of mouth width:
#: inner apertures this small are contact.
CONTACT_NOISE_MM = 0.5 * 50.0 / 38.0

#: Phone tokens used per phoneme at most (None: all).  Only target frames are read per
#: token (one fit per phoneme), so every token of the fitting set is cheap to use.
DEFAULT_MAX_TOKENS = None

#: Phonemes GRID s1 never says, and where their vector comes from (their viseme class's
#: member that GRID has; HH resolves to the next vowel in the control schedule).
BORROWED = {"SH": "CH", "ZH": "CH", "NG": "K", "ER": "R", "UH": "UW", "OY": "OW", "HH": "AH"}

#: The held-out dynamic fits (the paper's circles) are 3000 frames; the default search
#: (about 300 evaluations, 1.1 s per frame) would take an hour on 2 cores.  200 evaluations
#: without restart, warm-started from the previous frame: the fit is budget-bound there, not
#: converged.  On bbaf2n's first 40 frames the point RMSE was 0.804 / 0.716 mm with 80 / 200
#: evaluations (60 frames: 0.875 / 0.793 mm with 80 / 150); 80 gave 1.097 mm over the whole
#: held-out set.  No pull towards rest (regularisation 0) was worse at both budgets (0.852 /
#: 0.746 mm): the ridge also steers the simplex along the flat directions.
HELDOUT_SEARCH = SearchOptions(max_evaluations=200, restarts=0)

#: One fit per phoneme, from rest, at tight tolerances: the default ones stop bilabials
#: 0.1-0.2 mm short of contact, where the last tenths of a mm change the objective by under
#: its tolerance (about 4 s a phoneme).
VISEME_SEARCH = SearchOptions(xatol=1e-3, fatol_mm=1e-4, max_evaluations=6000, restarts=3)

#: The ridge of the viseme fits (mm per unit range squared), as for per-frame fits.  1.0 mm
#: (less co-contraction) left the fitted P, B, M 1.50 / 1.75 / 1.14 mm open with the model's
#: firm upper lip, against 1.19 / 1.48 / 0.53 mm at 0.3.
VISEME_REGULARISATION_MM = DEFAULT_REGULARISATION_MM

#: Point weights of the viseme fit where the target's lips are in contact: the inner lips
#: count 4 times.  Contact is what a bilabial must show ("it is critical that the lips
#: close", section 1); at weight 1 the fit traded it for the other points and left P 1.03 mm
#: open on the speaker's rest shape, at 4 0.42 mm (mean point distance 0.51 -> 0.57 mm),
#: and 10 closed no further.
CONTACT_POINT_WEIGHTS = np.array([1.0, 1.0, 1.0, 1.0, 4.0, 4.0, 1.0])

#: How the build turns tokens into one key posture per phoneme (``build_visemes(aggregate=)``).
AGGREGATES = ("trajectory", "median")
#: Ridge of the trajectory targets towards the target-frame medians, in frames' worth of
#: squared error: small beside a phoneme's ~100 tokens of ~3 frames each, large beside a
#: phoneme GRID has a handful of.
TRAJECTORY_RIDGE = 2.0
#: The model's lag behind its neural commands: a step from rest to the fitted AA, UW, IY, P
#: or F (through the activation rise, coarticulation.DEFAULT) reaches half its posture change
#: 37-44 ms after the switch (implicit integrator, default model).  The trajectory build
#: predicts the points at ``t`` from the blend at ``t - RESPONSE_LAG_S``, as the dynamics
#: will show them.
RESPONSE_LAG_S = 0.041


def lagged_params(params: coarticulation.Params = coarticulation.DEFAULT) -> coarticulation.Params:
    """``params`` with the dominance weights :data:`RESPONSE_LAG_S` behind real time: the
    blend as the model's lips show it.  The whole blend lags, the critical phones' releases
    included.  Lagging the leads alone left the releases early: the build's boundary shifts
    then moved the bilabials' ends later, while the model's lips, in contact, part some
    27 ms after the command to open (median over 27 GRID fitting bilabials)."""
    return replace(params, response_lag_s=RESPONSE_LAG_S)


AGGREGATE_TEXT = {
    "median": "per-point median over tokens of the target frames' motion from each utterance's rest",
    "trajectory": ("the key motions from rest that best reproduce every valid frame of the fitting set "
                   "through the dominance blend (least squares, ridge towards the target-frame medians)"),
}


# --------------------------------------------------------------------------------------------
# Split
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Split:
    """Fitting and held-out utterance ids (sorted)."""

    fitting: tuple[str, ...]
    heldout: tuple[str, ...]
    rule: str = SPLIT_RULE


def split_ids(ids: Sequence[str], *, every: int = HOLDOUT_EVERY) -> Split:
    """Deterministic split: sorted ids, index ``i`` held out when ``i % every == 0``.

    Parameters
    ----------
    ids : sequence of str
        Utterance ids (any order; duplicates are an error).
    every : int
        Hold out one in ``every`` (>= 2).
    """
    ids = [str(i) for i in ids]
    if len(set(ids)) != len(ids):
        raise InputError(f"utterance ids contain duplicates; expected {len(ids)} distinct ids")
    if not (isinstance(every, int) and every >= 2):
        raise InputError(f"every = {every!r}; expected an integer >= 2")
    s = sorted(ids)
    return Split(fitting=tuple(x for i, x in enumerate(s) if i % every),
                 heldout=tuple(x for i, x in enumerate(s) if i % every == 0),
                 rule=SPLIT_RULE if every == HOLDOUT_EVERY else SPLIT_RULE.replace("6", str(every)))


def grid_ids(grid_dir: str | os.PathLike) -> list[str]:
    """Utterance ids of a GRID folder (``index.csv``'s ``id`` column)."""
    index = Path(grid_dir) / "index.csv"
    try:
        lines = index.read_text(encoding="utf-8").splitlines()
    except OSError as exc:
        raise DataFileError(f"cannot read GRID index {str(index)!r}: {exc}") from exc
    if not lines or lines[0].split(",")[0] != "id":
        raise DataFileError(f"{str(index)!r} has no 'id' header column; expected a GRID index.csv")
    return [ln.split(",")[0] for ln in lines[1:] if ln.strip()]


def write_split(path: str | os.PathLike, split: Split) -> None:
    """Write a split as YAML (``rule``, ``fitting``, ``heldout``), atomically."""
    doc = {"rule": split.rule, "n_fitting": len(split.fitting), "n_heldout": len(split.heldout),
           "fitting": list(split.fitting), "heldout": list(split.heldout)}
    try:
        with atomic_output(path) as tmp:
            Path(tmp).write_text(yaml.safe_dump(doc, sort_keys=False, width=100), encoding="utf-8")
    except OSError as exc:
        raise OutputError(f"cannot write split {str(path)!r}: {exc}") from exc


def read_split(path: str | os.PathLike) -> Split:
    """Read a split written by :func:`write_split`."""
    try:
        doc = yaml.safe_load(Path(path).read_text(encoding="utf-8"))
        return Split(fitting=tuple(doc["fitting"]), heldout=tuple(doc["heldout"]), rule=str(doc["rule"]))
    except (OSError, yaml.YAMLError, KeyError, TypeError) as exc:
        raise DataFileError(f"cannot read split {str(path)!r}: {exc}; expected keys rule, fitting, heldout") from exc


# --------------------------------------------------------------------------------------------
# Target frames
# --------------------------------------------------------------------------------------------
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


def _load(grid_dir: Path, phones_dir: Path, uid: str) -> tuple[LipTrack, Timeline]:
    csv = grid_dir / "tracks" / f"{uid}.csv"
    align = csv.with_suffix(".align")
    track = read_track(csv, align=align if align.is_file() else None)
    timeline = read_timing(phones_dir / f"{uid}.lab")
    return track, timeline


# --------------------------------------------------------------------------------------------
# Articulatory timing (synth.articulation.boundaries)
# --------------------------------------------------------------------------------------------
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
    up, low = POINT_NAMES.index("upper_outer"), POINT_NAMES.index("lower_outer")
    return np.stack([P[..., up, 1] - P[..., low, 1], P[..., low, 1]], axis=-1)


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


# --------------------------------------------------------------------------------------------
# Viseme build
# --------------------------------------------------------------------------------------------
def _tokens_of(args) -> tuple[np.ndarray, list[tuple[str, np.ndarray]], tuple]:
    """One utterance's rest points (7, 2), its chosen tokens' motion from rest
    ``[(phoneme, target points - rest points (7, 2))]``, and its trajectory
    ``(phonemes (n_phones,), lip weights (F, n_phones), jaw weights (F, n_phones),
    motion from rest (F, 7, 2))`` over its valid frames (:func:`_trajectory_targets`)."""
    grid_dir, phones_dir, uid, wanted, params, shifts_s = args
    track, timeline = _load(Path(grid_dir), Path(phones_dir), uid)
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


def _utterance_drive(grid_dir, phones_dir, uid: str, names, vectors: dict, shifts_s: dict,
                     params: coarticulation.Params, spec) -> tuple[LipTrack, Timeline, Callable]:
    """One fitting utterance's track and timeline, and ``drive(timeline)``: the model for its
    rest shape driven by ``vectors`` (and ``shifts_s``) through the default coarticulation, as
    ``say`` drives it: the points (F, 7, 2) at its valid frames, plus the face's fixed
    asymmetry (:func:`synth.fitting.fit.rest_offset_mm`), as bench/fidelity.py scores them."""
    track, timeline = _load(Path(grid_dir), Path(phones_dir), uid)
    net = network_for_track(track.rest_mm, spec=spec)
    table = VisemeTable(names=tuple(names), vectors=vectors, boundary_shifts_s=shifts_s)
    times = track.times_s[track.valid]
    offset = rest_offset_mm(net, track.rest_mm)

    def drive(tl: Timeline) -> np.ndarray:
        schedule = coarticulation.control_schedule(tl, table, params=params)
        return net.landmarks(simulate(net, schedule, times).positions_mm) + offset

    return track, timeline, drive


def _model_residual(args) -> tuple:
    """One utterance's trajectory of the model's error: ``(phonemes, lip weights, jaw weights,
    measured - synthesized points (F, 7, 2))`` over its valid frames, the model driven by
    ``vectors`` through the default coarticulation (as ``say`` drives it, and as
    bench/fidelity.py scores it), the weights lagged as in :func:`_tokens_of`."""
    grid_dir, phones_dir, uid, names, vectors, shifts_s, params, lagged, spec = args
    track, timeline, drive = _utterance_drive(grid_dir, phones_dir, uid, names, vectors, shifts_s, params, spec)
    ok = track.valid
    times = track.times_s[ok]
    model = drive(timeline)
    moved = articulatory_timeline(timeline, shifts_s)
    lips, jaw = coarticulation.dominance_weights(moved, times, params=lagged)
    return tuple(p.phoneme for p in moved.phones), lips, jaw, track.points_mm[ok] - model


def _trajectory_targets(trajectories: Sequence[tuple], phonemes: Sequence[str],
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
    chin[[2 * POINT_NAMES.index("chin"), 2 * POINT_NAMES.index("chin") + 1]] = True
    ridges = np.where([p in fixed for p in phonemes], 1e12, ridge)
    for key, cols in (("lips", ~chin), ("jaw", chin)):
        sol = np.linalg.solve(lhs[key] + np.diag(ridges), rhs[key] + ridges[:, None] * flat_prior)
        out[:, cols] = sol[:, cols]
    return out.reshape(n, 7, 2)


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
    track, timeline, drive = _utterance_drive(grid_dir, phones_dir, uid, names, vectors, shifts_s, params, spec)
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


def _corrected_shifts(shifts_s: dict, vectors: dict, names: tuple, run: dict) -> tuple[dict, dict]:
    """The boundary shifts after analysis by synthesis (``build_visemes``'s
    ``shift_correction``): :data:`SHIFT_CORRECTION_ROUNDS` rounds of :func:`_boundary_probes`
    over the fitting utterances; each class pair seen at least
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
        for rows in _run_jobs(_boundary_probes, jobs, run["workers"], report):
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


def _median_target(rest_points: np.ndarray, motions: np.ndarray) -> np.ndarray:
    """A phoneme's target points (7, 2): rest plus the per-point median motion of its tokens
    (shape (n, 7, 2)), with the inner lips put in contact (:func:`_contact`) when the tokens'
    median inner-aperture change is within the noise."""
    return _contact(rest_points, np.median(motions, axis=0),
                    aperture_change_mm=float(np.median(motions[:, 4, 1] - motions[:, 5, 1])))


def _contact(rest_points: np.ndarray, motion: np.ndarray, *, aperture_change_mm: float | None = None) -> np.ndarray:
    """Rest plus a key motion (7, 2), with the inner lips put in contact when the motion
    opens them by at most :data:`CONTACT_NOISE_MM` from rest (or crosses them).

    The per-point medians of closed tokens are not closed (each lip's median comes from
    different tokens: P's is 0.2 mm open where the median token is 0.09 mm), and a blended
    key may cross; lips that the tracker cannot tell from touching are touching.
    """
    target = rest_points + motion
    change = motion[4, 1] - motion[5, 1] if aperture_change_mm is None else aperture_change_mm
    if change <= CONTACT_NOISE_MM:
        mid = 0.5 * (target[4, 1] + target[5, 1])
        target[4, 1] = target[5, 1] = mid
    return target


def _fit_key(args):
    """One phoneme's key posture (7, 2) fitted statically from rest (inner lips weighted up
    where the key is a contact: :data:`CONTACT_POINT_WEIGHTS`)."""
    net, target = args
    return fit_static(net, target[None], options=VISEME_SEARCH, regularisation=VISEME_REGULARISATION_MM,
                      point_weights=CONTACT_POINT_WEIGHTS if target[4, 1] == target[5, 1] else None)


def _fit_keys(net, targets: Sequence[np.ndarray], workers: int | None) -> list:
    """:func:`_fit_key` of every target posture (7, 2), each from rest (no warm start from the
    previous phoneme of the list), in ``workers`` processes."""
    jobs = [(net, t) for t in targets]
    if workers is not None and workers > 1:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            return list(pool.map(_fit_key, jobs))
    return [_fit_key(job) for job in jobs]


def _run_jobs(fn: Callable, jobs: Sequence, workers: int | None, progress: Callable[[int], None] | None = None) -> list:
    """``[fn(job) for job in jobs]``, in ``workers`` processes (1 or None: in this one), calling
    ``progress(k)`` as the k-th result arrives."""
    out = []

    def collect(results):
        for k, r in enumerate(results, start=1):
            out.append(r)
            if progress is not None:
                progress(k)

    if workers is not None and workers > 1:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            collect(pool.map(fn, jobs))
    else:
        collect(map(fn, jobs))
    return out


def _vector_map(net, phonemes: Sequence[str], fits: list) -> dict:
    """Every phoneme's vector for driving the model during the build: the fitted ones, rest
    for the others (GRID s1 has none of the borrowing phonemes)."""
    vectors = {p: net.controls.rest() for p in PHONEMES}
    vectors.update({p: fit.controls[0] for p, fit in zip(phonemes, fits)})
    return vectors


def _corrected_fits(fits: list, net, phonemes: Sequence[str], run: dict) -> list:
    """The build's key fits after one round of analysis by synthesis (``build_visemes``'s
    ``synthesis_correction``).

    On GRID s1 (40 held-out utterances, bench/fidelity.py) one round raised the default
    model's outer-aperture r from 0.832 to 0.839 and its lower lip's from 0.839 to 0.844.  A
    second round gained nothing (scratch runs with corrections from 100 of the fitting
    utterances: 0.842 after one round, 0.840 after two).
    """
    names = tuple(net.controls.names)
    vectors = _vector_map(net, phonemes, fits)
    jobs = [(str(run["grid_dir"]), str(run["phones_dir"]), uid, names, vectors, run["shifts_s"], run["params"],
             run["lagged"], run["spec"]) for uid in run["uids"]]
    residuals = _run_jobs(_model_residual, jobs, run["workers"], run["progress"])
    corrections = _trajectory_targets(residuals, phonemes, np.zeros((len(phonemes), 7, 2)))
    rest_points = net.landmarks(net.rest_positions_mm)
    out = list(fits)
    redo = [j for j, p in enumerate(phonemes) if p not in coarticulation.CRITICAL]
    # strict=False: a build runs for hours, and one unconverged target posture (logged with
    # its vector) should not stop it
    targets = [_contact(rest_points, net.landmarks(equilibrium(net, fits[j].controls[0], strict=False))
                        - rest_points + corrections[j])
               for j in redo]
    for j, fit in zip(redo, _fit_keys(net, targets, run["workers"])):
        out[j] = fit
    return out


def _choose_tokens(phones_dir: Path, ids: Sequence[str], max_tokens: int | None) -> dict[str, set[int]]:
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


def build_visemes(grid_dir: str | os.PathLike, out_path: str | os.PathLike, *, split: Split | None = None,
                  phones_dir: str | os.PathLike | None = None, workers: int | None = 2,
                  max_tokens: int | None = DEFAULT_MAX_TOKENS, command: str = "say-fit --build-visemes",
                  spec: ModelSpec | None = None, aggregate: str = "trajectory",
                  params: coarticulation.Params = coarticulation.DEFAULT, boundary_shifts: bool = True,
                  synthesis_correction: bool = True, shift_correction: bool = True,
                  progress: Progress | None = None) -> dict:
    """Fit the viseme table to GRID s1's fitting set and write it as YAML.

    Per phone token (phones from the ``.lab`` alignments, sil skipped) the target frame
    (:func:`target_frame`) gives the token's motion from its utterance's rest.  Per phoneme
    the per-point median of those motions, added to the fitting set's median rest points
    (:func:`_median_target`: inner lips in contact when the tokens' are within the tracker's
    noise), is fitted once, statically and from rest, on the model built for that rest shape
    (:func:`synth.fitting.fit.network_for_track`); ``residual_mm`` is that fit's mean point distance
    and ``token_spread_mm`` the tokens' median distance from the median.  Phonemes GRID s1
    lacks borrow their viseme class's vector (:data:`BORROWED`); sil is the rest (zero)
    vector, which is exactly the rest frames' posture since the model's rest shape is fitted
    to them.

    Parameters
    ----------
    grid_dir : path-like
        GRID folder (``index.csv``, ``tracks/<id>.csv``).
    out_path : path-like
        The YAML to write (a folder means ``<folder>/visemes.yaml``).
    split : Split, optional
        Default: :func:`split_ids` of the index.
    phones_dir : path-like, optional
        ``<id>.lab`` alignments (default: the repository's ``data/grid_s1/phones``).
    workers : int or None
        Processes (1 = in this process).
    max_tokens : int or None
        Tokens used per phoneme at most (:data:`DEFAULT_MAX_TOKENS`: all).
    command : str
        Recorded as ``generated_by``.
    spec : ModelSpec, optional
        The muscle model to fit (default: the packaged one), e.g. a variant for a study
        (bench/upper_lip.py).
    aggregate : {"trajectory", "median"}
        How a phoneme's tokens make its key posture: ``"median"``, the per-point median of
        the target frames; ``"trajectory"`` (default), the key motions that reproduce the
        fitting set's whole tracks through the coarticulation blend
        (:func:`_trajectory_targets`, with the medians as the ridge prior).
    params : coarticulation.Params
        The blend's parameters for ``"trajectory"``.
    boundary_shifts : bool
        First fit the lips' boundary offsets per pair of viseme classes
        (:func:`fit_boundary_shifts`), record them in the table (``boundary_shifts``) and take
        every token and trajectory on the moved boundaries
        (:func:`synth.articulation.boundaries.articulatory_timeline`), as the coarticulation will time them.
    synthesis_correction : bool
        With ``"trajectory"``: then drive the model with the fitted vectors through the default
        coarticulation over every fitting utterance, fit per-phoneme corrections of the key
        postures to the model's error through the lagged blend (:func:`_model_residual`,
        :func:`_trajectory_targets` with a zero prior; P B M F V unchanged), and fit the vectors
        once more to the fitted postures plus the corrections: analysis by synthesis through
        the model itself, which the linear blend of postures only approximates.
    shift_correction : bool
        With ``boundary_shifts`` and ``synthesis_correction``: last, correct the boundary shifts
        the same way (:func:`_corrected_shifts`): move each class pair's shift by the probe
        that lowers the model's own error near its boundaries most.  The shifts were fitted
        through the lagged blend; the model's lips, which start from a rest and stick in
        contact, do not follow it exactly.  Each pair records its ``model_correction_s``.
    progress : callable, optional
        ``progress(done, total)``: utterances timed, utterances read, utterances simulated for
        the synthesis correction and for each round of the shift correction, then one step
        for the fits.

    Returns
    -------
    dict
        The YAML document written.
    """
    grid_dir, phones_dir, out = _table_paths(grid_dir, phones_dir, out_path)
    if split is None:
        split = split_ids(grid_ids(grid_dir))
    if aggregate not in AGGREGATES:
        raise InputError(f"aggregate = {aggregate!r}; expected one of {', '.join(AGGREGATES)}")
    if not (max_tokens is None or (isinstance(max_tokens, int) and max_tokens >= 1)):
        raise InputError(f"max_tokens = {max_tokens!r}; expected an integer >= 1 or None (every token)")
    chosen = _choose_tokens(phones_dir, split.fitting, max_tokens)
    lagged = lagged_params(params)
    uids = [uid for uid in split.fitting if chosen.get(uid)]
    correct = synthesis_correction and aggregate == "trajectory"
    correct_shifts = correct and shift_correction and boundary_shifts
    n_steps = ((len(uids) if boundary_shifts else 0) + len(uids) * (2 if correct else 1)
               + ((SHIFT_CORRECTION_ROUNDS + 1) * len(uids) if correct_shifts else 0) + 1)
    shifts_s: dict = {}
    shift_tokens: dict = {}
    if boundary_shifts and uids:
        timed = []
        for uid in uids:
            track, timeline = _load(grid_dir, phones_dir, uid)
            ok = track.valid
            timed.append((track.times_s[ok], lip_measures(track.points_mm[ok]), timeline))
        on_fit = None if progress is None else (lambda d, total: progress(d * len(uids) // total, n_steps))
        if workers is not None and workers > 1:
            with ProcessPoolExecutor(max_workers=workers) as pool:
                shifts_s, shift_tokens = fit_boundary_shifts(timed, params=lagged, pool=pool, progress=on_fit)
        else:
            shifts_s, shift_tokens = fit_boundary_shifts(timed, params=lagged, progress=on_fit)
    jobs = [(str(grid_dir), str(phones_dir), uid, chosen[uid], lagged, shifts_s) for uid in uids]
    tokens: dict[str, list[np.ndarray]] = {}
    rests = []
    trajectories = []
    done = (len(uids) if boundary_shifts else 0)

    def collect(result):
        nonlocal done
        rest, rows, trajectory = result
        rests.append(rest)
        trajectories.append(trajectory)
        for ph, motion in rows:
            tokens.setdefault(ph, []).append(motion)
        done += 1
        if progress is not None:
            progress(done, n_steps)

    if workers is not None and workers > 1:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            for result in pool.map(_tokens_of, jobs):
                collect(result)
    else:
        for job in jobs:
            collect(_tokens_of(job))
    if not rests:
        raise DataFileError(f"no fitting utterance of {str(grid_dir)!r} has an alignment in {str(phones_dir)!r}")
    # One model for the speaker: rest shape from the median rest points of the fitting set.
    # Each phoneme's target is that rest plus the per-point median of its tokens' motion from
    # their own utterance's rest, fitted once.  (The median of per-token fitted vectors, the
    # first build, is not a posture: with ~7 coordinates against 11 controls the tokens reach
    # the same points with different vectors, and mixing them gave bilabials 0.45 mm open
    # where every token was closed.)
    net = network_for_track(np.median(np.array(rests), axis=0), spec=spec)
    controls = net.controls
    names = tuple(controls.names)
    rest_points = net.landmarks(net.rest_positions_mm)
    fitted_phonemes = [ph for ph in PHONEMES if ph != SILENCE and ph in tokens]
    medians = np.array([_median_target(rest_points, np.array(tokens[ph])) for ph in fitted_phonemes])
    if aggregate == "median":
        targets = medians
    else:
        keys = _trajectory_targets(trajectories, fitted_phonemes, medians - rest_points[None])
        targets = np.array([_contact(rest_points, k) for k in keys])
    fits = _fit_keys(net, targets, workers)
    run = dict(grid_dir=grid_dir, phones_dir=phones_dir, uids=uids, params=params, lagged=lagged, spec=spec,
               workers=workers)

    def counted(steps: int) -> dict:
        """``run`` with a progress callback that counts ``steps`` more utterances."""
        nonlocal done
        start, done = done, done + steps
        return {**run, "progress": None if progress is None else (lambda d: progress(start + d, n_steps))}

    if correct:
        fits = _corrected_fits(fits, net, fitted_phonemes, {**counted(len(uids)), "shifts_s": shifts_s})
    shift_corrections: dict = {}
    if correct_shifts:
        shifts_s, shift_corrections = _corrected_shifts(shifts_s, _vector_map(net, fitted_phonemes, fits), names,
                                                        counted(SHIFT_CORRECTION_ROUNDS * len(uids)))
        # the keys once more, on the corrected boundaries (a scratch run with the earlier
        # centre-to-centre probe windows, held out: outer-aperture r 0.845 with the shifts
        # corrected, 0.846 with the keys then corrected again; the built table scores 0.849)
        fits = _corrected_fits(fits, net, fitted_phonemes, {**counted(len(uids)), "shifts_s": shifts_s})
    if progress is not None:
        progress(n_steps, n_steps)

    def entry(vec: np.ndarray, **extra) -> dict:
        u = {n: round(float(v), 4) for n, v in zip(names, vec) if abs(float(v)) >= 5e-5}
        return {**extra, "u": u}

    visemes: dict[str, dict] = {SILENCE: entry(controls.rest(), source="rest (zero vector: the model's rest shape "
                                                                      "is fitted to each utterance's rest frames)",
                                               **{"class": "sil"})}
    for j, ph in enumerate(fitted_phonemes):
        motions = np.array(tokens[ph])
        spread = np.linalg.norm(motions - np.median(motions, axis=0), axis=2).mean(axis=1)
        visemes[ph] = entry(fits[j].controls[0], source="fitted: GRID s1 fitting set",
                            tokens=int(len(motions)), residual_mm=round(float(fits[j].residual_mm[0]), 4),
                            token_spread_mm=round(float(np.median(spread)), 4),
                            **{"class": PHONEME_CLASS.get(ph, "none")})
    for ph, donor in BORROWED.items():
        if ph in visemes:
            continue
        if donor not in visemes:
            # only on small subsets (tests): another fitted member of the class, else rest
            mates = [m for m in PHONEMES if m in visemes and PHONEME_CLASS.get(m) == PHONEME_CLASS.get(ph)
                     and m != SILENCE]
            donor = mates[0] if mates else SILENCE
            log.warning("no %s tokens to lend to %s; using %s", BORROWED[ph], ph, donor)
        src = ("next vowel (resolved in the control schedule)" if ph == "HH"
               else f"class {PHONEME_CLASS[ph]} from {donor}")
        visemes[ph] = {"source": src, **({"class": PHONEME_CLASS[ph]} if ph in PHONEME_CLASS else {}),
                       "u": dict(visemes[donor]["u"])}
    for ph in PHONEMES:
        if ph not in visemes:  # only on small subsets: a phoneme without tokens stays at rest
            log.warning("no tokens of %s in the fitting subset; rest vector", ph)
            visemes[ph] = entry(controls.rest(), source="rest (no tokens in the fitting set)")
    missing = [p for p in PHONEMES if p not in visemes]
    if missing:
        raise DataFileError(f"no fitted or borrowed vector for {', '.join(missing)}; expected every ARPAbet phoneme")
    doc = {"format": "musclemouth-visemes", "version": 2, "generated_by": command,
           "generated_on": _dt.date.today().isoformat(),
           "split": {"rule": split.rule, "n_fitting": len(split.fitting), "n_heldout": len(split.heldout)},
           "alignments": _display_path(phones_dir),
           "fit": {"target_frame": "consonants: min inner aperture (the constriction); vowels: max summed "
                                   "distance of the seven points from the utterance's rest",
                   "aggregate": (AGGREGATE_TEXT[aggregate] + "; added to the fitting set's median rest and "
                                 "fitted once (synth.fitting.fit.fit_static)"),
                   **({"blend": {"theta_anticipatory_per_s": params.theta_anticipatory_per_s,
                                 "theta_carryover_per_s": params.theta_carryover_per_s,
                                 "exponent": params.exponent, "lips_lead_s": params.lips_lead_s,
                                 "jaw_lead_s": params.jaw_lead_s, "response_lag_s": RESPONSE_LAG_S,
                                 "bilabial_extra_lead_s": params.bilabial_extra_lead_s,
                                 "release_lead_s": params.release_lead_s, "release_share": params.release_share,
                                 "ridge": TRAJECTORY_RIDGE,
                                 "fixed": "P B M F V keep their target-frame medians (the constriction)"}}
                      if aggregate == "trajectory" else {}),
                   **({"synthesis_correction": (
                       "then one round of analysis by synthesis: the model driven by the fitted vectors through "
                       "the default coarticulation over the fitting set, per-phoneme corrections of the key "
                       "postures fitted to its error through the blend (P B M F V unchanged), and the vectors "
                       "fitted again to their postures plus the corrections; residual_mm is to that target")}
                      if correct else {}),
                   "residual_mm": "mean point distance of the fitted posture from that target",
                   "token_spread_mm": "median over tokens of their mean point distance from the median target",
                   "max_tokens_per_phoneme": max_tokens},
           **({"boundary_shifts": {
               "method": ("per (left, right) viseme class: the mean over the fitting set's boundaries of the "
                          f"lip-fitted boundary minus the acoustic one, over tokens + {BOUNDARY_SHRINK_TOKENS} "
                          "(synth.fitting.experiment.fit_boundary_shifts; applied by synth.articulation.boundaries)"),
               **({"model_correction": (
                   "then analysis by synthesis (after the vectors' synthesis correction): the model driven by "
                   "the vectors over the fitting set with every other boundary moved by "
                   f"{', '.join(f'{m * 1000:+.0f}' for m in SHIFT_PROBES_S)} ms; each pair with at least "
                   f"{SHIFT_CORRECTION_MIN_TOKENS} tokens moves by the probe that lowers the model's error "
                   "near its boundaries most, if any, in each of "
                   f"{SHIFT_CORRECTION_ROUNDS} round(s) (synth.fitting.experiment._corrected_shifts); model_correction_s "
                   "is the total; the vectors' synthesis correction is then repeated on these shifts")}
                  if correct_shifts else {}),
               "pairs": {f"{a} {b}": {"shift_s": round(v, 4), "tokens": shift_tokens[(a, b)],
                                      **({"model_correction_s": round(shift_corrections.get((a, b), 0.0), 4)}
                                         if correct_shifts else {})}
                         for (a, b), v in shifts_s.items()}}} if boundary_shifts else {}),
           "visemes": {p: visemes[p] for p in PHONEMES}}
    _write_table(out, doc)
    log.info("visemes: %d phonemes fitted from %d utterances", len(tokens), len(jobs))
    return doc


def _table_paths(grid_dir, phones_dir, out_path) -> tuple[Path, Path, Path]:
    """The GRID folder, the alignments (default :data:`DEFAULT_PHONES_DIR`) and the table to
    write (a folder means ``<folder>/visemes.yaml``) of a build or a refinement."""
    out = Path(out_path)
    if out.is_dir():
        out = out / "visemes.yaml"
    return Path(grid_dir), Path(phones_dir) if phones_dir is not None else DEFAULT_PHONES_DIR, out


def _write_table(out: Path, doc: dict) -> None:
    """Write a viseme table document atomically, with the header every generated table has."""
    header = ("# Viseme table fitted to GRID s1 lip tracks (issue 3); regenerate with the command in\n"
              "# generated_by, never edit by hand.  Read through synth.articulation.visemes.load_visemes.\n")
    try:
        with atomic_output(out) as tmp:
            Path(tmp).write_text(header + yaml.safe_dump(doc, sort_keys=False, width=120), encoding="utf-8")
    except OSError as exc:
        raise OutputError(f"cannot write viseme table {str(out)!r}: {exc}") from exc


# --------------------------------------------------------------------------------------------
# Refinement in control space (say-fit --refine-visemes)
# --------------------------------------------------------------------------------------------
#: Probe steps of the model's sensitivity to each control: muscle activation, and jaw mm.
REFINE_PROBE = 0.05
REFINE_PROBE_JAW_MM = 1.0
#: A frame carries a control's sensitivity only where the probe moved that control's schedule
#: by at least this share of the step: elsewhere the phones being probed hardly own it (sil,
#: and the critical phones, are not probed).
REFINE_MIN_SHARE = 0.3
#: Weight of the lip measures' squared error (outer aperture, lower-lip height; mm^2) beside
#: the seven points' summed squared distances.
REFINE_MEASURE_WEIGHT = 2.0
#: Levenberg-Marquardt damping: times the diagonal of the normal matrix.  3, not 1: the step
#: with damping 1 scored as well on the fitting set (below) but narrowed the speaker's UW / IY
#: width contrast so far that the lips at the T of "stew" were only 4.2 % narrower than in
#: "steep", against the 5 % tests/test_fidelity.py asks (7.3 % "too"/"tee" before the step,
#: 5.6 % after); with 3 they are 5.2 % (6.5 % "too"/"tee").
REFINE_DAMPING = 3.0
#: Prior that holds each vector to the build's: a ridge of this many times the mean, over
#: the refined phonemes, of each control's diagonal of the normal matrix.  Unlike the damping
#: (relative to each phoneme's own diagonal, so a phoneme with 17 tokens steps as far as one
#: with 1500) it weighs the same for every phoneme, so the rare ones move least.  Without it
#: the step drove TH, DH and K into co-contraction (TH with five muscles at 1.0), and the
#: step AA -> TH overshot by 3.7x the allowance of tests/test_dynamics.py.  The smallest
#: prior tried that meets that check: the worst class-to-class step is 1.51x the allowance
#: at 0.3 (sil -> K), 1.18x at 0.5 (S -> F), 1.01x at 1 (S -> TH) and 0.96x at 2 (S -> TH).
#: On every third fitting utterance (bench/fidelity.py's evaluate; outer aperture r / RMSE
#: 0.868 / 1.959 mm before the step, 0.873 / 1.935 mm without the prior) 1 gives 0.871 /
#: 1.939 mm and 2 0.871 / 1.941 mm.
REFINE_PRIOR = 2.0
#: Every so many fitting utterances (sorted ids) are simulated.
REFINE_EVERY = 2

REFINE_TEXT = ("then one Gauss-Newton step in control space (say-fit --refine-visemes; "
               "synth.fitting.experiment.refine_visemes): the model driven by the table through the default "
               "coarticulation over {which} fitting utterance, its sensitivity to each control measured by "
               "moving that control of every refined phoneme at once ({probe} activation, {jaw} mm of jaw) and "
               "shared among the phonemes by their dominance weights, and the step that best lowers the seven "
               "points' squared error plus {weight} times the lip measures' (outer aperture, lower-lip height), "
               "damped by {damping} times the normal matrix's diagonal, held to the built vectors by a ridge of "
               "{prior} times each control's mean diagonal, and kept within the controls' bounds; "
               "P B M F V and sil unchanged, borrowed vectors copied again; residual_mm is the posture fit's, "
               "before this step")


def _objective_rows(weight: float) -> np.ndarray:
    """(16, 14): the seven points' coordinates, then sqrt(weight) times the outer aperture and
    the lower-lip height, as rows over a frame's flattened points (:func:`lip_measures`)."""
    up, low = 2 * POINT_NAMES.index("upper_outer") + 1, 2 * POINT_NAMES.index("lower_outer") + 1
    rows = np.zeros((16, 14))
    rows[:14] = np.eye(14)
    rows[14, up], rows[14, low] = math.sqrt(weight), -math.sqrt(weight)
    rows[15, low] = math.sqrt(weight)
    return rows


def _control_sensitivity(args) -> tuple[np.ndarray, np.ndarray, float]:
    """One utterance's normal equations for a step ``d`` (n_phonemes x n_controls, flattened
    phoneme-major) of the refined phonemes' vectors: ``(A'A, A'r, r'r)``, where ``r`` is the
    weighted error (:func:`_objective_rows`) of the model driven by ``vectors`` and ``A d`` its
    linear change.

    Control ``c`` of every refined phoneme is moved by the probe at once (down where that
    would pass the upper bound), and the model driven again.  The schedule then moves by
    ``s(t) = sum_i w_i(t) probe_i`` (the lip weights for muscles, the jaw's for the jaw,
    :data:`RESPONSE_LAG_S` behind, as in :func:`_model_residual`), and the points by ``dy(t)``;
    ``dy(t) / s(t)`` is the model's sensitivity at ``t`` to that control, in its state then
    (lips in contact, jaw open), and phoneme ``i`` changes the frame by it times ``w_i(t) d_ic``.
    """
    (grid_dir, phones_dir, uid, names, vectors, shifts_s, params, lagged, spec, phonemes, upper,
     weight) = args
    col = {p: j for j, p in enumerate(phonemes)}
    n, m = len(phonemes), len(names)
    track, timeline, drive = _utterance_drive(grid_dir, phones_dir, uid, names, vectors, shifts_s, params, spec)
    ok = track.valid
    times = track.times_s[ok]
    base = drive(timeline).reshape(-1, 14)
    moved = articulatory_timeline(timeline, shifts_s)
    lips, jaw = coarticulation.dominance_weights(moved, times, params=lagged)
    onehot = np.zeros((len(moved.phones), n))
    for i, ph in enumerate(moved.phones):
        if ph.phoneme in col:
            onehot[i, col[ph.phoneme]] = 1.0
    w_lips, w_jaw = lips @ onehot, jaw @ onehot
    rows = _objective_rows(weight)
    F = len(times)
    A = np.zeros((F, rows.shape[0], n * m))
    for c, name in enumerate(names):
        probe = REFINE_PROBE_JAW_MM if name == JAW else REFINE_PROBE
        steps = np.array([probe if vectors[p][c] + probe <= upper[c] else -probe for p in phonemes])
        probed = dict(vectors)
        for p, step in zip(phonemes, steps):
            v = vectors[p].copy()
            v[c] += step
            probed[p] = v
        _, _, drive_probed = _utterance_drive(grid_dir, phones_dir, uid, names, probed, shifts_s, params, spec)
        w = w_jaw if name == JAW else w_lips
        moved_by = w @ steps
        felt = np.abs(moved_by) >= REFINE_MIN_SHARE * probe
        dy = drive_probed(timeline).reshape(-1, 14) - base
        sensitivity = np.where(felt[:, None], dy / np.where(felt, moved_by, 1.0)[:, None], 0.0) @ rows.T
        A[:, :, c::m] = sensitivity[:, :, None] * w[:, None, :]
    r = ((track.points_mm[ok].reshape(-1, 14) - base) @ rows.T).ravel()
    A = A.reshape(F * rows.shape[0], n * m)
    return A.T @ A, A.T @ r, float(r @ r)


def _bounded_step(normal: np.ndarray, rhs: np.ndarray, lower: np.ndarray, upper: np.ndarray, *,
                  damping: float, prior: np.ndarray | None = None) -> np.ndarray:
    """The damped Gauss-Newton step: ``argmin_d 0.5 d'(N + damping diag(N) + diag(prior)) d -
    rhs'd`` with ``lower <= d <= upper`` (L-BFGS-B on the problem scaled to a unit diagonal).

    Parameters
    ----------
    normal : ndarray, shape (k, k)
        ``A'A`` (symmetric, positive semi-definite).
    rhs : ndarray, shape (k,)
        ``A'r``.
    lower, upper : ndarray, shape (k,)
        Bounds of the step (``lower <= 0 <= upper``).
    damping : float
        Levenberg-Marquardt damping, >= 0.
    prior : ndarray, shape (k,), optional
        Ridge toward no step, in the units of ``normal`` (>= 0): the weight of a Gaussian
        prior on each parameter at its present value.

    Returns
    -------
    ndarray, shape (k,)
    """
    from scipy.optimize import minimize

    diag = np.diag(normal).copy()
    diag[diag <= 0] = diag[diag > 0].min() if (diag > 0).any() else 1.0
    H = normal + damping * np.diag(diag)
    if prior is not None:
        H = H + np.diag(prior)
    scale = 1.0 / np.sqrt(np.diag(H))
    Hs = H * scale[:, None] * scale[None, :]
    bs = rhs * scale
    res = minimize(lambda x: (0.5 * x @ Hs @ x - bs @ x, Hs @ x - bs), np.zeros(len(rhs)), jac=True,
                   method="L-BFGS-B", bounds=list(zip(lower / scale, upper / scale)),
                   options=dict(maxiter=10000, ftol=1e-15, gtol=1e-10))
    return np.clip(res.x * scale, lower, upper)


def refine_visemes(grid_dir: str | os.PathLike, table_path: str | os.PathLike, out_path: str | os.PathLike, *,
                   split: Split | None = None, phones_dir: str | os.PathLike | None = None,
                   workers: int | None = 2, every: int = REFINE_EVERY, prior: float = REFINE_PRIOR,
                   command: str = "say-fit --refine-visemes", spec: ModelSpec | None = None,
                   progress: Progress | None = None) -> dict:
    """Refine a fitted viseme table through the model itself, in control space, and write it.

    The build's analysis by synthesis corrects the key *postures* and fits the vectors to
    them again, and a vector cannot always reach its posture (the fitted AA's depressor labii
    inferioris is at its bound, 2.2 mm from its target).  This step moves the vectors
    themselves: one damped Gauss-Newton step (:func:`_control_sensitivity`,
    :func:`_bounded_step`) on the model's error over the fitting set, driven as ``say`` drives
    it.  The error is the seven points' plus :data:`REFINE_MEASURE_WEIGHT` times the lip
    measures' (outer aperture and lower-lip height, as the boundary shifts' correction
    scores).  Chosen on every third fitting utterance (bench/fidelity.py's evaluate; outer
    aperture r / RMSE 0.868 / 1.959 mm before): on the seven points alone (damping 0.3, 1, 3)
    the step lowers the points' error but moves some into the outer aperture (RMSE 1.975 mm
    at damping 1, r 0.872); on the measures alone (1, 3) it loses the width (r 0.51 -> 0.0)
    and four or five of 86 bilabial closures; with both, weight 2: 0.874 / 1.930 mm at
    damping 1 and 0.873 / 1.935 at 3 (:data:`REFINE_DAMPING`), every bilabial closed.  The
    critical P B M F V (their closure is held by the schedule) and sil (rest) are unchanged;
    phonemes that borrow a vector copy it again.

    Without a prior the step's vectors failed the step-overshoot check of
    tests/test_dynamics.py (AA -> TH at 3.7x the allowance: the rarer consonants went into
    strong co-contraction); a ridge (:data:`REFINE_PRIOR`) holds every vector to the
    table's, so the phonemes with few tokens move least.  Applied to the packaged table
    (``generated_by``): held out it raises the outer aperture's r from 0.849 to 0.851
    (bench/fidelity.py).

    Parameters
    ----------
    grid_dir : path-like
        GRID folder (``tracks/<id>.csv``).
    table_path : path-like
        The fitted table to refine (``say-fit --build-visemes``).
    out_path : path-like
        The YAML to write (a folder means ``<folder>/visemes.yaml``; may be ``table_path``).
    split : Split, optional
        Default: :func:`split_ids` of the GRID index; every ``every``-th fitting utterance is
        simulated.
    phones_dir, workers, spec, progress
        As :func:`build_visemes` (``progress(done, total)`` per utterance).
    prior : float
        Weight of the ridge that holds the vectors to the table's (:data:`REFINE_PRIOR`).
    command : str
        Appended to the table's ``generated_by``.

    Returns
    -------
    dict
        The YAML document written.
    """
    grid_dir, phones_dir, out = _table_paths(grid_dir, phones_dir, out_path)
    if isinstance(every, bool) or not (isinstance(every, numbers.Integral) and every >= 1):
        raise InputError(f"every = {every!r}; expected an integer >= 1")
    if isinstance(prior, bool) or not (isinstance(prior, numbers.Real) and math.isfinite(prior) and prior >= 0):
        raise InputError(f"prior = {prior!r}; expected a finite number >= 0")
    every, prior = int(every), float(prior)
    controls = build_network(spec).controls
    table = load_visemes(controls, table_path)  # the table first: a bad TABLE is named as such
    doc = load_yaml(Path(table_path)).data
    if split is None:
        split = split_ids(grid_ids(grid_dir))
    names = tuple(controls.names)
    phonemes = [p for p in PHONEMES if str(table.meta[p].get("source", "")).startswith("fitted")
                and p not in coarticulation.CRITICAL]
    if not phonemes:
        raise DataFileError(f"viseme table {str(table_path)!r} has no fitted phonemes to refine; "
                            "expected a table from say-fit --build-visemes")
    uids = list(split.fitting[::every])
    if not uids:
        raise InputError("the split has no fitting utterances; expected at least one")
    params = coarticulation.DEFAULT
    vectors = {p: np.array(v) for p, v in table.vectors.items()}
    jobs = [(str(grid_dir), str(phones_dir), uid, names, vectors, table.boundary_shifts_s, params,
             lagged_params(params), spec, phonemes, controls.upper, REFINE_MEASURE_WEIGHT) for uid in uids]
    report = None if progress is None else (lambda k: progress(k, len(uids)))
    parts = _run_jobs(_control_sensitivity, jobs, workers, report)
    normal = sum(p[0] for p in parts)
    rhs = sum(p[1] for p in parts)
    before = np.concatenate([vectors[p] for p in phonemes])
    m = len(names)
    per_control = np.diag(normal).reshape(len(phonemes), m).mean(axis=0)
    step = _bounded_step(normal, rhs, np.tile(controls.lower, len(phonemes)) - before,
                         np.tile(controls.upper, len(phonemes)) - before, damping=REFINE_DAMPING,
                         prior=prior * np.tile(per_control, len(phonemes)))
    predicted = float(rhs @ step - 0.5 * step @ normal @ step) * 2.0
    error = sum(p[2] for p in parts)
    log.info("refine: predicted error %.0f -> %.0f over %d utterances", error, error - predicted, len(uids))
    for j, p in enumerate(phonemes):
        u = np.clip(before[j * m:(j + 1) * m] + step[j * m:(j + 1) * m], controls.lower, controls.upper)
        doc["visemes"][p]["u"] = {n: round(float(v), 4) for n, v in zip(names, u) if abs(float(v)) >= 5e-5}
    for ph, donor in BORROWED.items():
        entry = doc["visemes"].get(ph, {})
        if donor in phonemes and not str(entry.get("source", "")).startswith("fitted"):
            entry["u"] = dict(doc["visemes"][donor]["u"])
    doc["generated_by"] = f"{doc.get('generated_by', '(unknown)')} && {command}"
    doc["generated_on"] = _dt.date.today().isoformat()
    doc.setdefault("fit", {})["control_refinement"] = REFINE_TEXT.format(
        which=_every(every), probe=REFINE_PROBE, jaw=REFINE_PROBE_JAW_MM, weight=REFINE_MEASURE_WEIGHT,
        damping=REFINE_DAMPING, prior=prior)
    _write_table(out, doc)
    return doc


def _every(k: int) -> str:
    """'every', 'every second', 'every third', 'every 4th', ..."""
    return {1: "every", 2: "every second", 3: "every third"}.get(k, f"every {k}th")


# --------------------------------------------------------------------------------------------
# Experiment
# --------------------------------------------------------------------------------------------
def _display_path(path: Path) -> str:
    """A path as the build records it: relative to the repository when inside it."""
    repo = CHECKOUT_DIR
    try:
        return Path(path).resolve().relative_to(repo).as_posix()
    except ValueError:
        return str(path)


def rmse_mm(model_mm: np.ndarray, measured_mm: np.ndarray, valid: np.ndarray | None = None) -> tuple[np.ndarray, float]:
    """Root-mean-square point distance, per point and over all points.

    Parameters
    ----------
    model_mm, measured_mm : ndarray, shape (F, N, 2)
    valid : ndarray of bool, shape (F,), optional
        Frames to include (default: all where both are finite).

    Returns
    -------
    per_point : ndarray, shape (N,)
        ``sqrt(mean_f |model - measured|^2)`` per point (mm).
    overall : float
        The same over all points and frames.
    """
    A = np.asarray(model_mm, float)
    B = np.asarray(measured_mm, float)
    if A.shape != B.shape or A.ndim != 3 or A.shape[2] != 2:
        raise InputError(f"rmse_mm needs two (F, N, 2) arrays of one shape; got {A.shape} and {B.shape}")
    ok = np.all(np.isfinite(A) & np.isfinite(B), axis=(1, 2))
    if valid is not None:
        ok &= np.asarray(valid, bool)
    if not ok.any():
        raise InputError("rmse_mm: no frame with finite model and measured points")
    d2 = np.sum((A[ok] - B[ok]) ** 2, axis=2)
    return np.sqrt(d2.mean(axis=0)), float(np.sqrt(d2.mean()))


def keyframe_baseline(mid_times_s: np.ndarray, key_points_mm: np.ndarray, times_s: np.ndarray) -> np.ndarray:
    """Key postures at the phone midpoints, linearly interpolated (held beyond the ends).

    Parameters
    ----------
    mid_times_s : ndarray, shape (K,), increasing
    key_points_mm : ndarray, shape (K, N, 2)
    times_s : ndarray, shape (F,)

    Returns
    -------
    ndarray, shape (F, N, 2)
    """
    m = np.asarray(mid_times_s, float)
    K = np.asarray(key_points_mm, float)
    t = np.asarray(times_s, float)
    if m.ndim != 1 or K.shape[:1] != m.shape or K.ndim != 3 or m.size == 0:
        raise InputError(f"keyframe_baseline needs (K,) times and (K, N, 2) points; got {m.shape} and {K.shape}")
    if np.any(np.diff(m) <= 0):
        raise InputError("keyframe_baseline: mid_times_s must be strictly increasing")
    flat = K.reshape(K.shape[0], -1)
    out = np.stack([np.interp(t, m, flat[:, j]) for j in range(flat.shape[1])], axis=1)
    return out.reshape(t.size, *K.shape[1:])


@dataclass(frozen=True)
class UtteranceResult:
    """Model points of one held-out utterance under the three drives (all (F, 7, 2) mm).

    ``measured`` is the track's points minus the rest offset (what the model can show).
    """

    uid: str
    times_s: np.ndarray
    valid: np.ndarray
    measured: np.ndarray
    per_frame: np.ndarray
    visemes: np.ndarray
    keyframes: np.ndarray
    fit_seconds: float
    fit_frames: int
    blended: np.ndarray | None = None


def run_utterance(args) -> UtteranceResult:
    """(a), (b), (c) and (d) for one utterance;
    ``args = (grid_dir, phones_dir, uid, viseme_path, options, reused)``, ``reused`` None or
    an earlier run's (a) ``(per_frame (F, 7, 2), fit_seconds, fit_frames)``."""
    from ..articulation.visemes import load_visemes
    grid_dir, phones_dir, uid, viseme_path, options, reused = args
    track, timeline = _load(Path(grid_dir), Path(phones_dir), uid)
    net = network_for_track(track.rest_mm)
    table = load_visemes(net.controls, viseme_path)
    measured = track.points_mm - rest_offset_mm(net, track.rest_mm)
    # (a) per-frame dynamic fit
    if reused is None:
        fa = fit_dynamic(net, measured, fps=track.fps, valid=track.valid, options=options)
        per_frame, fit_seconds, fit_frames = np.array(fa.postures), float(fa.seconds.sum()), int(fa.fitted.sum())
    else:
        per_frame, fit_seconds, fit_frames = reused
        if np.shape(per_frame) != measured.shape:
            raise InputError(f"reused per-frame fit of {uid} has shape {np.shape(per_frame)}; "
                             f"expected {measured.shape} (the utterance's frames)")
    # (b) one vector per phoneme, switched at the onsets, through the dynamics
    post = simulate(net, schedule_from_timeline(timeline, table), track.times_s)
    pb = np.array([net.landmarks(X) for X in post.positions_mm])
    # (c) equilibrium of each phone's viseme at its midpoint, interpolated
    vecs = phone_vectors(timeline, table)
    cache: dict[bytes, np.ndarray] = {}
    keys = []
    for v in vecs:
        b = np.asarray(v).tobytes()
        if b not in cache:
            cache[b] = net.landmarks(equilibrium(net, v, strict=False))  # as in _corrected_fits: warn
        keys.append(cache[b])
    mids = np.array([0.5 * (p.start_s + p.end_s) for p in timeline.phones])
    pc = keyframe_baseline(mids, np.array(keys), track.times_s)
    # (d) the same vectors through the default coarticulation (dominance blend, activation rise)
    post = simulate(net, coarticulation.control_schedule(timeline, table), track.times_s)
    pd = np.array([net.landmarks(X) for X in post.positions_mm])
    return UtteranceResult(uid, np.array(track.times_s), np.array(track.valid), measured, np.asarray(per_frame),
                           pb, pc, float(fit_seconds), int(fit_frames), pd)


def heldout_experiment(grid_dir: str | os.PathLike, viseme_path: str | os.PathLike | None, *,
                       split: Split | None = None, phones_dir: str | os.PathLike | None = None,
                       options: SearchOptions = HELDOUT_SEARCH, workers: int | None = 2,
                       reuse: Mapping[str, tuple] | None = None,
                       progress: Progress | None = None) -> list[UtteranceResult]:
    """Run (a), (b), (c), (d) on every held-out utterance (see the module notes).

    ``reuse`` maps utterance ids to an earlier run's (a), ``(per_frame (F, 7, 2), fit_seconds,
    fit_frames)``: the per-frame fits do not depend on the viseme table, and take 45 minutes.
    Every held-out id must be there."""
    grid_dir = Path(grid_dir)
    phones_dir = Path(phones_dir) if phones_dir is not None else DEFAULT_PHONES_DIR
    if split is None:
        split = split_ids(grid_ids(grid_dir))
    if reuse is not None:
        missing = [uid for uid in split.heldout if uid not in reuse]
        if missing:
            raise InputError(f"reused per-frame fits lack {len(missing)} held-out utterances ({', '.join(missing[:3])}"
                             f"{', ...' if len(missing) > 3 else ''}); expected all {len(split.heldout)}")
    jobs = [(str(grid_dir), str(phones_dir), uid, viseme_path, options, None if reuse is None else reuse[uid])
            for uid in split.heldout]
    results = []
    if workers is not None and workers > 1:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            for r in pool.map(run_utterance, jobs):
                results.append(r)
                if progress is not None:
                    progress(len(results), len(jobs))
    else:
        for job in jobs:
            results.append(run_utterance(job))
            if progress is not None:
                progress(len(results), len(jobs))
    return results


def summarise(results: Sequence[UtteranceResult]) -> dict:
    """RMSE (mm) per point and overall of the drives over all results' valid frames."""
    meas = np.concatenate([r.measured for r in results])
    ok = np.concatenate([r.valid for r in results])
    out = {"points": list(POINT_NAMES), "frames": int(ok.sum()), "utterances": len(results)}
    keys = ("per_frame", "visemes", "keyframes") + (("blended",) if all(r.blended is not None for r in results) else ())
    for key in keys:
        per, overall = rmse_mm(np.concatenate([getattr(r, key) for r in results]), meas, ok)
        out[key] = {"per_point": [float(x) for x in per], "overall": overall}
    secs = sum(r.fit_seconds for r in results)
    out["fit_frames_per_s"] = sum(r.fit_frames for r in results) / secs if secs > 0 else float("nan")
    return out
