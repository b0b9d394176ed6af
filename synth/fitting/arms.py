"""The ablation's arms: six ways of turning one key per phoneme into lip motion, each fitted alike.

Every arm drives an utterance from the same timeline and the same articulatory timing (the
boundary shifts of a viseme table, :func:`synth.articulation.boundaries.articulatory_timeline`):

``dynamics``
    the dominance schedule through the model's dynamics, as ``say`` runs it
    (:func:`synth.model.dynamics.simulate`);
``equilibrium``
    the quasi-static equilibrium of the same schedule at every sample
    (:func:`synth.model.equilibrium.equilibrium`, warm-started from the previous sample);
``lagged``
    that equilibrium passed through a first-order lag, one time constant per lip point,
    grouped by the measure the point makes (:data:`LAG_GROUPS`, :func:`fit_lag`);
``postures``
    the dominance blend of key postures, no muscle model: ``rest + sum_k w_k(t) key_k``;
``inertia``
    the vectors switched at the onsets (``control_schedule(model="inertia")``), the dynamics
    doing the rest;
``keyframe``
    the key-frame baseline of bench/experiment.py (c): each phone's vector's equilibrium at its
    midpoint, linearly interpolated, no dynamics
    (:func:`synth.articulation.coarticulation.keyframe_positions`), on the *acoustic* timeline
    as bench/fidelity.py's ``keyframe`` runs it (:func:`arm_timeline`).

Each arm's keys are fitted on the fitting set by the same procedure (:func:`fit_arms`):

1. key postures by ridge least squares through the arm's own linear response
   (:func:`response_weights`; :func:`synth.fitting.build.speaker_targets`): the dominance
   weights lagged by :data:`synth.fitting.drive.RESPONSE_LAG_S` for the three arms driven by
   the dominance schedule, the plain dominance weights for ``postures``, the inertia
   schedule's switched indicators lagged by the same delay for ``inertia``, and the
   interpolation's hat weights between the phone midpoints for ``keyframe``
   (:func:`keyframe_weights`);
2. for the vector arms one vector per key posture, fitted statically through the equilibrium
   (:func:`synth.fitting.build.fit_keys`, P B M F V as in the build);
3. ``lagged`` only: its lag fitted to the fitting set (:func:`fit_lag`);
4. one round of analysis by synthesis through the arm's own forward model
   (:func:`drive_utterance`): a per-phoneme correction of the key postures fitted to the
   residual through the arm's weights, the vectors refitted
   (:func:`synth.fitting.build.corrected_key_fits`; for ``postures`` the posture itself moves);
   ``lagged`` then refits its lag on its final keys.
"""
from __future__ import annotations

import logging
import os
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
from scipy.signal import lfilter, lfilter_zi

from ..articulation import coarticulation
from ..articulation.boundaries import articulatory_timeline
from ..articulation.visemes import PHONEMES, VisemeTable, phone_vectors
from ..core.errors import DataFileError, InputError, OutputError
from ..core.fileio import atomic_output
from ..core.landmarks import (CHIN, CORNER_LEFT, CORNER_RIGHT, LOWER_INNER, LOWER_OUTER, UPPER_INNER, UPPER_OUTER,
                              inner_aperture_mm, lower_lip_y_mm, outer_aperture_mm, width_mm)
from ..core.timeline import VOWELS, Timeline
from ..model.dynamics import simulate
from ..model.equilibrium import equilibrium
from .drive import RESPONSE_LAG_S, lagged_params
from .fit import network_for_track, rest_offset_mm
from .split import load_utterance

log = logging.getLogger(__name__)

ARMS = ("dynamics", "equilibrium", "lagged", "postures", "inertia", "lagged_postures", "keyframe")
#: The arms whose keys are postures (no muscle model): ``lagged_postures`` is ``postures``
#: with the blend as late as the dominance arms' response (an extra row: the blend that
#: bench/ceiling.py finds best for the measured lips).
POSTURE_ARMS = ("postures", "lagged_postures")
#: The arms whose keys are input vectors of the muscle model.
VECTOR_ARMS = ("dynamics", "equilibrium", "lagged", "inertia", "keyframe")
#: The arms whose linear response is the dominance blend lagged by RESPONSE_LAG_S: their
#: first two steps are the same fit, made once.
LAGGED_DOMINANCE_ARMS = ("dynamics", "equilibrium", "lagged")

#: The four measures the ablation scores, as functions of the points (..., 7, 2).
MEASURES = {"outer_aperture": outer_aperture_mm, "inner_aperture": inner_aperture_mm,
            "width": width_mm, "lower_lip_y": lower_lip_y_mm}

#: The lag's groups: each measure's time constant applies to the points that make it, and is
#: fitted on that measure (in this order: the outer aperture's, given the lower lip's).
LAG_GROUPS = {"lower_lip_y": (LOWER_OUTER, CHIN), "outer_aperture": (UPPER_OUTER,),
              "inner_aperture": (UPPER_INNER, LOWER_INNER), "width": (CORNER_LEFT, CORNER_RIGHT)}
#: The lag's time constants searched (s): 0 (no lag) to 200 ms, beyond the lips' 50-150 ms.
LAG_GRID_S = tuple(np.round(np.arange(0.0, 0.2001, 0.005), 3))

#: The arms' common time grid (s): the dominance schedule's sample, and the 100 fps of the
#: closure check.
GRID_STEP_S = 0.01
#: A bilabial closes when its inner aperture falls to this (mm) on some 100 fps sample inside it.
CLOSED_MM = 0.3


@dataclass(frozen=True)
class ArmKeys:
    """One arm's fitted keys.

    Attributes
    ----------
    arm : str
        One of :data:`ARMS`.
    phonemes : tuple of str
        The fitted phonemes (others are rest).
    vectors : ndarray, shape (n_phonemes, n_controls), or None
        The vector arms' keys.
    postures : ndarray, shape (n_phonemes, 7, 2), or None
        ``postures``' keys: motion from rest.
    lag_s : dict of str to float
        ``lagged``'s time constant per :data:`LAG_GROUPS` group (s); empty for the others.
    names : tuple of str
        The control names of ``vectors``.
    """

    arm: str
    phonemes: tuple[str, ...]
    vectors: np.ndarray | None = None
    postures: np.ndarray | None = None
    lag_s: dict = field(default_factory=dict)
    names: tuple[str, ...] = ()

    def table(self, controls, shifts_s: dict) -> VisemeTable:
        """The vectors as a viseme table (every phoneme: the fitted ones, rest for the others)."""
        vectors = {p: controls.rest() for p in PHONEMES}
        vectors.update({p: np.asarray(v, float) for p, v in zip(self.phonemes, self.vectors)})
        return VisemeTable(names=tuple(controls.names), vectors=vectors, boundary_shifts_s=shifts_s)


def save_keys(path: str | os.PathLike, keys: ArmKeys, *, ids: Sequence[str]) -> None:
    """Write an arm's keys as ``.npz`` (with the fitting ids they came from), atomically."""
    arrays = {"arm": np.array(keys.arm), "phonemes": np.array(keys.phonemes), "ids": np.array(list(ids)),
              "names": np.array(keys.names), "lag_groups": np.array(list(keys.lag_s)),
              "lag_s": np.array(list(keys.lag_s.values()), float)}
    if keys.vectors is not None:
        arrays["vectors"] = keys.vectors
    if keys.postures is not None:
        arrays["postures"] = keys.postures
    try:
        with atomic_output(path) as tmp:
            with open(tmp, "wb") as fh:
                np.savez(fh, **arrays)
    except OSError as exc:
        raise OutputError(f"cannot write arm keys {str(path)!r}: {exc}") from exc


def load_keys(path: str | os.PathLike, *, ids: Sequence[str] | None = None) -> ArmKeys | None:
    """Read :func:`save_keys`'s file; None when it is missing or was fitted on other ids than ``ids``."""
    path = Path(path)
    if not path.is_file():
        return None
    try:
        with np.load(path) as z:
            if ids is not None and list(z["ids"]) != list(ids):
                return None
            lag = dict(zip((str(g) for g in z["lag_groups"]), (float(v) for v in z["lag_s"])))
            return ArmKeys(arm=str(z["arm"]), phonemes=tuple(str(p) for p in z["phonemes"]),
                           vectors=z["vectors"] if "vectors" in z else None,
                           postures=z["postures"] if "postures" in z else None,
                           lag_s=lag, names=tuple(str(n) for n in z["names"]))
    except (OSError, KeyError, ValueError) as exc:
        raise DataFileError(f"cannot read arm keys {str(path)!r}: {exc}; expected a file of save_keys") from exc


def keys_ids(path: str | os.PathLike) -> tuple[str, ...]:
    """The fitting ids recorded in :func:`save_keys`'s file."""
    try:
        with np.load(Path(path)) as z:
            return tuple(str(u) for u in z["ids"])
    except (OSError, KeyError, ValueError) as exc:
        raise DataFileError(f"cannot read the ids of arm keys {str(path)!r}: {exc}; expected a file of save_keys") from exc


def check_arm(arm: str) -> str:
    """``arm`` if it is one of :data:`ARMS`, else InputError."""
    if arm not in ARMS:
        raise InputError(f"arm {arm!r} is unknown; expected one of {', '.join(ARMS)}")
    return arm


def sample_grid(duration_s: float, frame_times_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The arms' time grid: every :data:`GRID_STEP_S` from 0 to past the last frame and the
    timeline's end, and the grid index of each frame time (frames must lie on the grid).

    Returns
    -------
    grid : ndarray, shape (G,)
    frames : ndarray of int, shape (F,)
    """
    frame_times_s = np.asarray(frame_times_s, float)
    end = max(float(duration_s), float(frame_times_s.max()) if frame_times_s.size else 0.0)
    grid = np.arange(0, int(np.ceil(end / GRID_STEP_S + 1e-9)) + 1) * GRID_STEP_S
    frames = np.rint(frame_times_s / GRID_STEP_S).astype(int)
    if np.any(np.abs(grid[frames] - frame_times_s) > 1e-6):
        raise InputError(f"frame times are not multiples of {GRID_STEP_S} s; expected video frames on the grid")
    return grid, frames


def first_order_lag(times_s: np.ndarray, values: np.ndarray, tau_s: float) -> np.ndarray:
    """``values`` (G, ...) on the uniform grid ``times_s`` through ``tau dy/dt = x - y``, from
    rest at the first sample, exact for input linear between samples (tau 0: unchanged)."""
    values = np.asarray(values, float)
    if tau_s <= 0:
        return values.copy()
    dt = float(times_s[1] - times_s[0])
    e = np.exp(-dt / tau_s)
    c = tau_s / dt * (1.0 - e)
    b, a = np.array([1.0 - c, c - e]), np.array([1.0, -e])
    zi = lfilter_zi(b, a).reshape((1,) + (1,) * (values.ndim - 1)) * values[:1]
    return lfilter(b, a, values, axis=0, zi=zi)[0]


def lag_points(times_s: np.ndarray, points: np.ndarray, lag_s: dict) -> np.ndarray:
    """Points (G, 7, 2) with each :data:`LAG_GROUPS` group's points through its lag."""
    out = np.array(points, float)
    for group, idx in LAG_GROUPS.items():
        tau = float(lag_s.get(group, 0.0))
        if tau > 0:
            out[:, list(idx)] = first_order_lag(times_s, out[:, list(idx)], tau)
    return out


def onehot_table(phonemes: Sequence[str]) -> VisemeTable:
    """A table whose 'controls' are the phonemes: each phoneme's vector its indicator, sil zero.
    Switched by a schedule, its values are the schedule's weight per phoneme."""
    names = tuple(phonemes)
    eye = np.eye(len(names))
    vectors = {p: np.zeros(len(names)) for p in PHONEMES}
    vectors.update({p: eye[j] for j, p in enumerate(names)})
    return VisemeTable(names=names, vectors=vectors)


def switched_weights(moved: Timeline, times_s: np.ndarray, phonemes: Sequence[str], *,
                     params: coarticulation.Params = coarticulation.DEFAULT) -> tuple[np.ndarray, np.ndarray]:
    """The inertia schedule's weights (:func:`synth.articulation.coarticulation.inertia_schedule`
    of :func:`onehot_table`): per phoneme of ``phonemes``, 1 while its vector is switched on
    (lips; the jaw with its own lead), at ``times_s`` on the (already moved) timeline.

    Returns
    -------
    lips, jaw : ndarray, shape (F, n_phonemes)
    """
    table = onehot_table(phonemes)
    out = []
    for lead in (params.lips_lead_s, params.jaw_lead_s):
        sched = coarticulation.inertia_schedule(moved, table, params=replace(params, lips_lead_s=lead))
        idx = np.clip(np.searchsorted(sched.times_s, times_s, side="right") - 1, 0, None)
        out.append(np.asarray(sched.values)[idx])
    return out[0], out[1]


def arm_timeline(arm: str, timeline: Timeline, shifts_s: dict) -> Timeline:
    """The timeline ``arm`` is driven on: the acoustic one for ``keyframe`` (as
    bench/fidelity.py's keyframe runs, :func:`synth.articulation.coarticulation.keyframe_positions`),
    the acoustic one moved by ``shifts_s`` for the others."""
    return timeline if check_arm(arm) == "keyframe" else articulatory_timeline(timeline, shifts_s)


def keyframe_weights(timeline: Timeline, times_s: np.ndarray) -> tuple[tuple, np.ndarray]:
    """The key-frame interpolation's linear weights: ``(columns' phonemes, W (F, n_phones))`` with
    ``keyframe_positions(timeline, K, times_s, 0) == W @ K`` for any per-phone keys ``K``
    (hat weights between the phone midpoints; rest, 0, before the first and after the last).
    An HH column carries the next vowel's phoneme, as :func:`synth.articulation.visemes.phone_vectors`
    gives it that vowel's vector."""
    n = len(timeline.phones)
    W = coarticulation.keyframe_positions(timeline, np.eye(n)[:, :, None], np.asarray(times_s, float),
                                          np.zeros((n, 1)))[:, :, 0]
    phones = [ph.phoneme for ph in timeline.phones]
    for i, p in enumerate(phones):
        if p == "HH" and i + 1 < n and phones[i + 1] in VOWELS:
            phones[i] = phones[i + 1]
    return tuple(phones), W


def response_weights(arm: str, moved: Timeline, times_s: np.ndarray, phonemes: Sequence[str], *,
                     params: coarticulation.Params = coarticulation.DEFAULT) -> tuple[tuple, np.ndarray, np.ndarray]:
    """The arm's linear response: ``(columns' phonemes, lip weights (F, n), jaw weights (F, n))``
    through which a key shows in its lips at ``times_s`` (on the arm's timeline, :func:`arm_timeline`).

    The dominance arms see the blend :data:`RESPONSE_LAG_S` late (the model's step response
    reaches half its change then), ``postures`` the plain blend, ``inertia`` its switched
    indicators the same delay late, ``keyframe`` its interpolation (lips and jaw alike).
    """
    check_arm(arm)
    times_s = np.asarray(times_s, float)
    if arm == "inertia":
        lips, jaw = switched_weights(moved, times_s - RESPONSE_LAG_S, phonemes, params=params)
        return tuple(phonemes), lips, jaw
    if arm == "keyframe":
        phones, W = keyframe_weights(moved, times_s)
        return phones, W, W
    p = params if arm == "postures" else lagged_params(params)  # lagged_postures: as the dominance arms
    lips, jaw = coarticulation.dominance_weights(moved, times_s, params=p)
    return tuple(ph.phoneme for ph in moved.phones), lips, jaw


def blend_postures(phones: Sequence[str], lips: np.ndarray, jaw: np.ndarray, phonemes: Sequence[str],
                   postures: np.ndarray) -> np.ndarray:
    """``sum_k w_k key_k`` (F, 7, 2): lip weights for the six lip points, jaw weights for the
    chin (as :func:`synth.fitting.targets.trajectory_targets` fits them); sil and phonemes
    without a key are rest (0)."""
    col = {p: j for j, p in enumerate(phonemes)}
    onehot = np.zeros((len(phones), len(phonemes)))
    for i, p in enumerate(phones):
        if p in col:
            onehot[i, col[p]] = 1.0
    flat = np.asarray(postures, float).reshape(len(phonemes), 14)
    out = (lips @ onehot @ flat).reshape(-1, 7, 2)
    out[:, CHIN] = (jaw @ onehot @ flat).reshape(-1, 7, 2)[:, CHIN]
    return out


def equilibrium_track(net, schedule, times_s: np.ndarray) -> np.ndarray:
    """Body positions (G, n_bodies, 2): the equilibrium of the controls in force at every time,
    each warm-started from the previous one."""
    idx = np.clip(np.searchsorted(schedule.times_s, times_s, side="right") - 1, 0, None)
    out = np.empty((len(times_s), net.n_bodies, 2))
    pos = None
    for k, i in enumerate(idx):
        # best effort, as the keyframe baseline: a loosely converged sample is logged and kept
        pos = equilibrium(net, schedule.values[i], start=pos, strict=False)
        out[k] = pos
    return out


def keyframe_track(net, timeline: Timeline, table: VisemeTable, times_s: np.ndarray) -> np.ndarray:
    """Body positions (G, n_bodies, 2) of the key-frame baseline: each phone's vector's
    equilibrium (once per distinct vector) at its midpoint, interpolated."""
    cache: dict[bytes, np.ndarray] = {}
    targets = []
    for v in phone_vectors(timeline, table):
        b = np.asarray(v).tobytes()
        if b not in cache:
            cache[b] = equilibrium(net, v, strict=False)
        targets.append(cache[b])
    return coarticulation.keyframe_positions(timeline, np.array(targets), times_s, net.rest_positions_mm)


def arm_points(arm: str, keys: ArmKeys, net, timeline: Timeline, grid_s: np.ndarray, *, shifts_s: dict,
               params: coarticulation.Params = coarticulation.DEFAULT) -> np.ndarray:
    """The arm's forward model: the model's seven points (G, 7, 2) at ``grid_s`` (uniform,
    from 0), for the acoustic ``timeline`` moved by ``shifts_s``, from ``keys``."""
    if arm in POSTURE_ARMS:
        moved = arm_timeline(arm, timeline, shifts_s)
        phones, lips, jaw = response_weights(arm, moved, grid_s, keys.phonemes, params=params)
        return net.landmarks(net.rest_positions_mm)[None] + blend_postures(phones, lips, jaw, keys.phonemes,
                                                                            keys.postures)
    table = keys.table(net.controls, shifts_s)
    if check_arm(arm) == "keyframe":
        return net.landmarks(keyframe_track(net, timeline, table, grid_s))
    model = "inertia" if arm == "inertia" else "dominance"
    schedule = coarticulation.control_schedule(timeline, table, model=model, params=params)
    if arm in ("dynamics", "inertia"):
        return net.landmarks(simulate(net, schedule, grid_s).positions_mm)
    points = net.landmarks(equilibrium_track(net, schedule, grid_s))
    return lag_points(grid_s, points, keys.lag_s) if arm == "lagged" else points


@dataclass
class Drive:
    """One utterance driven by one arm.

    Attributes
    ----------
    measured, synthesized : ndarray, shape (F, 7, 2)
        The speaker's points and the arm's (plus the face's fixed asymmetry) at the valid frames.
    weights : tuple
        ``(phones, lips (F, n), jaw (F, n))``: the arm's response weights at those frames.
    closures : list of bool
        Per P, B, M: whether the inner aperture (model points) is <= :data:`CLOSED_MM` on
        some 100 fps sample inside it.
    grid_s : ndarray, shape (G,)
    grid_points : ndarray, shape (G, 7, 2) or None
        The arm's points on the grid (plus the asymmetry), when asked for (the lag's fit).
    frames : ndarray of int, shape (F,)
        Each valid frame's grid index.
    """

    measured: np.ndarray
    synthesized: np.ndarray
    weights: tuple
    closures: list
    grid_s: np.ndarray
    frames: np.ndarray
    grid_points: np.ndarray | None = None


def drive_utterance(args) -> Drive:
    """Drive one utterance: ``args = (arm, keys, grid_dir, phones_dir, uid, shifts_s, params,
    spec, keep_grid)``; the model for the utterance's rest shape (:func:`arm_points`)."""
    arm, keys, grid_dir, phones_dir, uid, shifts_s, params, spec, keep_grid = args
    track, timeline = load_utterance(grid_dir, phones_dir, uid)
    net = network_for_track(track.rest_mm, spec=spec)
    ok = track.valid
    grid, frames = sample_grid(timeline.duration_s, track.times_s[ok])
    P = arm_points(arm, keys, net, timeline, grid, shifts_s=shifts_s, params=params)
    offset = rest_offset_mm(net, track.rest_mm)
    moved = arm_timeline(arm, timeline, shifts_s)
    weights = response_weights(arm, moved, track.times_s[ok], keys.phonemes, params=params)
    ap = inner_aperture_mm(P)
    closures = []
    for ph in timeline.phones:
        if ph.phoneme in coarticulation.BILABIALS:
            inside = (grid >= ph.start_s) & (grid < ph.end_s)
            closures.append(bool(inside.any() and ap[inside].min() <= CLOSED_MM))
    return Drive(measured=track.points_mm[ok], synthesized=P[frames] + offset, weights=weights, closures=closures,
                 grid_s=grid, frames=frames, grid_points=P + offset if keep_grid else None)


def score(drives: Sequence[Drive]) -> dict:
    """Pooled Pearson r and RMSE (mm) per :data:`MEASURES` over every valid frame, and
    ``closures``: (closed, bilabial tokens)."""
    meas = np.concatenate([d.measured for d in drives])
    syn = np.concatenate([d.synthesized for d in drives])
    out = {}
    for name, fn in MEASURES.items():
        a, b = fn(meas), fn(syn)
        out[name] = (float(np.corrcoef(a, b)[0, 1]), float(np.sqrt(np.mean((a - b) ** 2))))
    flags = [c for d in drives for c in d.closures]
    out["closures"] = (int(sum(flags)), len(flags))
    return out
