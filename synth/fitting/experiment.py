"""The paper's section-6 experiment on GRID s1's held-out set.

Waters & Frisbie (1995) section 6 compare measured lip points with the model driven two
ways: a fitted input vector every frame (their circles) and one key vector per phoneme
(their crosses).  :func:`heldout_experiment` runs, on every held-out utterance
(:func:`synth.fitting.split.split_ids`) and with the fitted viseme table
(:mod:`synth.fitting.build`), the RMSE of

(a) per-frame dynamic fits,
(b) the fitted visemes switched at the phone onsets and simulated,
(c) a key-frame baseline without dynamics (each phone's equilibrium posture at its midpoint,
    linearly interpolated: :func:`keyframe_baseline`),
(d) the same visemes through the default coarticulation (dominance blend, activation rise),
    as ``say`` drives the model.

All comparisons are made against the measured points minus the face's fixed asymmetry
(:func:`synth.fitting.fit.rest_offset_mm`), the same for every drive: the symmetric model cannot
show the asymmetry, which alone costs 0.35-0.5 mm of mean point distance at rest.
"""
from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..articulation import coarticulation
from ..articulation.visemes import load_visemes, phone_vectors, schedule_from_timeline
from ..core.errors import InputError
from ..core.landmarks import POINT_NAMES
from ..model.dynamics import simulate
from ..model.equilibrium import equilibrium
from .drive import Progress, run_jobs
from .dynamic import fit_dynamic
from .fit import network_for_track, rest_offset_mm
from .search import SearchOptions
from .split import DEFAULT_PHONES_DIR, Split, grid_ids, load_utterance, split_ids

#: The held-out dynamic fits (the paper's circles) are 3000 frames; the default search
#: (about 300 evaluations, 1.1 s per frame) would take an hour on 2 cores.  200 evaluations
#: without restart, warm-started from the previous frame: the fit is budget-bound there, not
#: converged.  On bbaf2n's first 40 frames the point RMSE was 0.804 / 0.716 mm with 80 / 200
#: evaluations (60 frames: 0.875 / 0.793 mm with 80 / 150); 80 gave 1.097 mm over the whole
#: held-out set.  No pull towards rest (regularisation 0) was worse at both budgets (0.852 /
#: 0.746 mm): the ridge also steers the simplex along the flat directions.
HELDOUT_SEARCH = SearchOptions(max_evaluations=200, restarts=0)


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
    grid_dir, phones_dir, uid, viseme_path, options, reused = args
    track, timeline = load_utterance(grid_dir, phones_dir, uid)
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
            cache[b] = net.landmarks(equilibrium(net, v, strict=False))  # warn, as the build does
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
    report = None if progress is None else (lambda k: progress(k, len(jobs)))
    return run_jobs(run_utterance, jobs, workers, report)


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
