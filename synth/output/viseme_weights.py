"""MPEG-4 / Oculus viseme weights per frame, for blendshape rigs.

Per frame, 15 non-negative weights summing to 1 over the MPEG-4 / Oculus classes ``sil, PP, FF,
TH, DD, kk, CH, SS, nn, RR, aa, E, ih, oh, ou`` (:data:`VISEME_COLUMNS`): :func:`viseme_weights`,
written by :func:`write_viseme_weights`; :func:`export_visemes` does both.  They come from the
phoneme timeline through the model's dynamics: each frame's simulated posture is unmixed into
the target postures of the phonemes the dynamics are chasing.

Viseme weights (:func:`viseme_weights`)
---------------------------------------
Each frame's simulated posture (the seven points' displacement from rest) is written as a
non-negative blend, summing to one, of the target postures (equilibria) of the schedule
segments the dynamics are still chasing, plus rest for ``sil``.  Each segment's weight goes to
its phoneme's class.  Why this and not the simpler choices:

* Decomposing onto the 14 class postures alone is not unique: the symmetric seven points
  carry about seven independent numbers, fewer than the classes, so a non-negative
  least-squares fit picks one of many equally good blends and can swap between them frame to
  frame.  Restricting the blend to the few segments being spoken makes it well posed, and
  using each segment's own target (not its class representative) makes a held AE weigh 1 on
  ``aa`` rather than blend AA with rest.
* Blending by timing alone (the linear superposition of one step response,
  :func:`superposition_weights`) ignores that the lips move faster than the jaw (P reaches
  half-way in 14 ms, AA in 32 ms) and the lip contact; unmixing the posture halves the misfit.
  The timing is kept as a weak prior that separates look-alike targets (T then S).
"""
from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
from scipy.optimize import lsq_linear
from scipy.special import lambertw

from ..articulation.visemes import PHONEME_CLASS, VISEME_CLASSES, VisemeTable, load_visemes
from ..core.controls import ControlSchedule
from ..core.errors import InputError
from ..core.fileio import write_text_atomic
from ..core.landmarks import POINT_NAMES
from ..model.dynamics import simulate
from ..model.equilibrium import equilibrium
from ..model.geometry import Network
from .checks import frame_points, positive

#: Viseme weight file extensions.
VISEME_EXTENSIONS = (".csv",)
#: Columns of the viseme weights, in MPEG-4 / Oculus order.
VISEME_COLUMNS = tuple(VISEME_CLASSES)

#: Natural frequency of the critically damped response ``1 - exp(-w t) (1 + w t)`` fitted
#: (RMS error 0.013) to the default model's mean normalised step response from rest to the 14
#: class representatives (t50 26 ms, t90 66 ms, simulated with the implicit integrator).
RESPONSE_RAD_S = 64.0
#: How strongly the unmixing is pulled towards the linear superposition of that response (mm
#: of posture misfit per unit of weight).  Weak against postures of 5-20 mm, strong enough to
#: split two similar targets (T then S) by timing: at 1 mm the weights' largest frame-to-frame
#: change halves when the frame rate doubles from 120 to 240 fps (continuous); at 0.3 mm and
#: below it shrinks by only 15-35 % (the split jumps between the look-alikes).
PRIOR_WEIGHT_MM = 1.0
#: Weight of the sum-to-one row of the unmixing (fully constrained least squares); the result
#: is normalised exactly afterwards.
_SUM_ROW_WEIGHT = 100.0
#: The weight envelopes (:func:`_weight_envelopes`) use responses this much faster and slower
#: than :data:`RESPONSE_RAD_S`: 128 and 32 rad/s, around the fastest (P, t50 14 ms, about
#: 120 rad/s) and slowest (K, t50 32 ms, about 52 rad/s) class responses of the default model,
#: so they only cut what the model could not do.
_ENVELOPE_SPEEDUP = 2.0
#: Segments whose envelope is below this are left out of a frame's unmixing.
_CANDIDATE_MIN_BOUND = 1e-4
#: A segment that ended this long before a frame is left out of the frame's unmixing only when
#: its prior weight there is below this (:func:`_segment_reach_s`): negligible against the
#: 1e-9 to which the unmixing is reproduced (tests/test_exports.py).
_PRIOR_NEGLIGIBLE = 1e-12


def step_response(tau_s: np.ndarray, *, omega_rad_s: float = RESPONSE_RAD_S) -> np.ndarray:
    """Normalised step response ``1 - exp(-w t)(1 + w t)`` (0 for ``t <= 0``), same shape as ``tau_s``."""
    tau = np.maximum(np.asarray(tau_s, dtype=float), 0.0)
    wt = omega_rad_s * tau
    return 1.0 - np.exp(-wt) * (1.0 + wt)


def superposition_weights(schedule: ControlSchedule, times_s: np.ndarray, *,
                          omega_rad_s: float = RESPONSE_RAD_S) -> tuple[np.ndarray, np.ndarray]:
    """How much of each schedule segment's target a linear model would show at each time.

    With one step response ``g``, a model starting at rest at ``schedule.times_s[0]`` shows
    ``sum_i w_i T_i`` with ``w_i(t) = g(t - t_i) - g(t - t_{i+1})``: non-negative (``g`` is
    monotone: every mode of the network is at least critically damped), summing to one with
    the initial rest, continuous in time.

    Dense, for short schedules; :func:`viseme_weights` evaluates each frame's row over the
    segments near it only (:func:`_segment_reach_s`).

    Returns
    -------
    weights : ndarray, shape (F, n_segments)
    initial_rest : ndarray, shape (F,)
        The share of the rest posture the simulation starts from, ``1 - g(t - t_0)``.
    """
    times = np.asarray(times_s, dtype=float)
    starts, ends = _segment_bounds(schedule)
    W = _superposition(times, starts, ends, omega_rad_s=omega_rad_s)
    return W, 1.0 - step_response(times - starts[0], omega_rad_s=omega_rad_s)


def _segment_bounds(schedule: ControlSchedule) -> tuple[np.ndarray, np.ndarray]:
    """Start and end of every schedule segment, (n_segments,) each; the last ends at inf."""
    return schedule.times_s, np.append(schedule.times_s[1:], np.inf)


def _superposition(times_s: np.ndarray, starts: np.ndarray, ends: np.ndarray, *,
                   omega_rad_s: float) -> np.ndarray:
    """``g(t - start) - g(t - end)`` for these segments, (F, n) (:func:`superposition_weights`)."""
    t = np.asarray(times_s, float)[:, None]
    return (step_response(t - starts[None, :], omega_rad_s=omega_rad_s)
            - step_response(t - ends[None, :], omega_rad_s=omega_rad_s))


def _segment_reach_s(omega_rad_s: float) -> float:
    """How long after its end a segment can still matter to a frame's unmixing (s).

    A segment that ended ``tau`` ago has prior weight at most ``1 - g(tau) = exp(-w tau)(1 + w
    tau)``, and the prior weights of all the segments before it sum to at most that too (their
    weights telescope to ``g(t - t_0) - g(tau)``); its envelope is at most ``1 - g_slow(tau)``.
    So past the larger of the times where the first falls below :data:`_PRIOR_NEGLIGIBLE` and
    the second below :data:`_CANDIDATE_MIN_BOUND` (then it is no candidate), it changes
    nothing.  ``(1 + x) exp(-x) = eps`` solves as ``x = -1 - W_{-1}(-eps / e)`` (Lambert W):
    0.49 s at the default 64 rad/s.  Segments that start after the frame have weight 0.
    """
    def solve(eps: float, omega: float) -> float:
        return float(-1.0 - lambertw(-eps / math.e, -1).real) / omega

    return max(solve(_PRIOR_NEGLIGIBLE, omega_rad_s),
               solve(_CANDIDATE_MIN_BOUND, omega_rad_s / _ENVELOPE_SPEEDUP))


def viseme_weights(net: Network, schedule: ControlSchedule, *, times_s: np.ndarray,
                   points_mm: np.ndarray | None = None, table: VisemeTable | None = None,
                   prior_weight_mm: float = PRIOR_WEIGHT_MM, omega_rad_s: float = RESPONSE_RAD_S,
                   integrator: str = "implicit") -> np.ndarray:
    """MPEG-4 / Oculus viseme weights of every frame, from the schedule through the dynamics.

    Each frame's simulated posture (seven points, displacement from rest: 14 numbers) is
    unmixed into the *target postures* (equilibria) of the schedule segments the dynamics are
    still chasing, plus rest (``sil``): non-negative weights summing to one (fully constrained
    least squares, :func:`scipy.optimize.lsq_linear` with a sum-to-one row), pulled by
    ``prior_weight_mm`` towards :func:`superposition_weights` and each segment's weight capped
    by an envelope of faster and slower responses (:func:`_weight_envelopes`), so segments
    enter and leave without jumps.  The timing prior decides between targets that look alike,
    the posture decides how far each has got (it halves the median misfit of the timing alone:
    0.27 against 0.54 mm on a sentence of class representatives).  A
    segment's weight goes to its phoneme's class (:data:`~synth.articulation.visemes.PHONEME_CLASS`); a
    phoneme without one (HH, which takes the next vowel's vector) goes to the class of a
    neighbouring segment with the same vector, else to the class whose representative
    (first-listed phoneme in ``table``) has the nearest target.

    Parameters
    ----------
    net : Network
    schedule : ControlSchedule
        The control schedule (``schedule_from_timeline``) that drove the simulation; its labels
        are the phonemes.
    times_s : ndarray, shape (F,)
        Frame instants, non-decreasing.
    points_mm : ndarray, shape (F, 7, 2), optional
        The simulated seven points at ``times_s``; default: simulated here.
    table : VisemeTable, optional
        For class representatives (HH only); default: the packaged table, loaded if needed.
    prior_weight_mm, omega_rad_s : float
        See :data:`PRIOR_WEIGHT_MM`, :data:`RESPONSE_RAD_S`.
    integrator : str
        For the simulation when ``points_mm`` is not given.

    Returns
    -------
    ndarray, shape (F, 15)
        Columns :data:`VISEME_COLUMNS`; every row in [0, 1] summing to 1.
    """
    times = _frame_times(times_s)
    if tuple(schedule.names) != tuple(net.controls.names):
        raise InputError(f"schedule controls {schedule.names} do not match the model's {net.controls.names}")
    prior_weight_mm = positive(prior_weight_mm, "prior_weight_mm")
    omega_rad_s = positive(omega_rad_s, "omega_rad_s")
    rest = net.landmarks(net.rest_positions_mm)
    x = _frame_displacements(net, schedule, times, points_mm=points_mm, rest=rest, integrator=integrator)
    targets = _segment_targets(net, schedule, rest)
    classes = _segment_classes(net, schedule, targets, table, rest)
    return _unmix_frames(x, times, schedule, targets, classes, prior_weight_mm=prior_weight_mm,
                         omega_rad_s=omega_rad_s)


def _frame_times(times_s: np.ndarray) -> np.ndarray:
    """``times_s`` as float frame instants, shape (F,), F >= 1, finite and non-decreasing."""
    times = np.asarray(times_s, dtype=float)
    if times.ndim != 1 or times.size == 0 or not np.all(np.isfinite(times)) or np.any(np.diff(times) < 0):
        raise InputError(f"times_s has shape {times.shape} or is not finite and non-decreasing; "
                         "expected (F,) frame instants in order")
    return times


def _frame_displacements(net: Network, schedule: ControlSchedule, times: np.ndarray, *,
                         points_mm: np.ndarray | None, rest: np.ndarray, integrator: str) -> np.ndarray:
    """The seven points' displacement from rest per frame, (F, 14): given, or simulated here."""
    if points_mm is None:
        points = net.landmarks(simulate(net, schedule, times, integrator=integrator).positions_mm)
    else:
        points = frame_points(points_mm)
        if points.shape[0] != times.size:
            raise InputError(f"points_mm has {points.shape[0]} frames for {times.size} times; expected one per time")
    return (points - rest[None]).reshape(times.size, -1)


def _unmix_frames(x: np.ndarray, times: np.ndarray, schedule: ControlSchedule, targets: np.ndarray,
                  classes: list[str], *, prior_weight_mm: float, omega_rad_s: float) -> np.ndarray:
    """Unmix every frame's displacement ``x`` (F, 14) into its candidate segments; the (F, 15) weights."""
    col = {c: j for j, c in enumerate(VISEME_COLUMNS)}
    is_rest = np.array([c == "sil" for c in classes])
    starts, ends = _segment_bounds(schedule)
    initial_rest = 1.0 - step_response(times - starts[0], omega_rad_s=omega_rad_s)
    # each frame sees the segments from _segment_reach_s before it up to its instant: the
    # dense (frames x segments) prior and envelopes of a 5-minute text took gigabytes
    first = np.searchsorted(ends, times - _segment_reach_s(omega_rad_s), side="right")
    last = np.searchsorted(starts, times, side="right")
    out = np.zeros((times.size, len(VISEME_COLUMNS)))
    for k in range(times.size):
        seg = slice(first[k], last[k])
        tk = times[k: k + 1]
        prior = _superposition(tk, starts[seg], ends[seg], omega_rad_s=omega_rad_s)[0]
        upper = _weight_envelopes(tk, starts[seg], ends[seg], omega_rad_s=omega_rad_s)[0]
        near = np.flatnonzero((upper > _CANDIDATE_MIN_BOUND) & ~is_rest[seg])
        cand = first[k] + near
        n = cand.size
        rest_prior = initial_rest[k] + prior[is_rest[seg]].sum()
        w = _unmix(x[k], targets[cand], prior=np.append(prior[near], rest_prior),
                   upper=np.append(upper[near], 1.0), prior_weight_mm=prior_weight_mm)
        for i, wi in zip(cand, w[:n]):
            out[k, col[classes[i]]] += wi
        out[k, col["sil"]] += w[n]
    return np.clip(out, 0.0, 1.0)


def _unmix(x: np.ndarray, targets: np.ndarray, *, prior: np.ndarray, upper: np.ndarray,
           prior_weight_mm: float) -> np.ndarray:
    """One frame's weights over ``n`` candidate targets and rest, (n + 1,), summing to 1.

    ``x`` (m,) is the frame's displacement, ``targets`` (n, m) the candidates' target
    displacements; ``prior`` and ``upper`` (n + 1,) the prior weights and the envelopes, rest last.
    """
    m, n = x.shape[0], targets.shape[0]
    # columns: the candidates' targets, then rest (zero displacement); rows: the posture,
    # the pull towards the prior, the sum-to-one row
    A = np.zeros((m + n + 2, n + 1))
    A[:m, :n] = targets.T
    A[m: m + n + 1, :] = prior_weight_mm * np.eye(n + 1)
    A[-1, :] = _SUM_ROW_WEIGHT
    b = np.concatenate([x, prior_weight_mm * prior, [_SUM_ROW_WEIGHT]])
    w = lsq_linear(A, b, bounds=(np.zeros(n + 1), upper), method="bvls").x
    w = np.maximum(w, 0.0)
    total = w.sum()
    if total <= 0:  # cannot happen with the sum row; keep the promise of rows summing to 1
        w, total = np.append(np.zeros(n), 1.0), 1.0
    w /= total
    return w


def _weight_envelopes(times_s: np.ndarray, starts: np.ndarray, ends: np.ndarray, *,
                      omega_rad_s: float) -> np.ndarray:
    """Largest weight each of these segments may take at each time, (F, n).

    ``min(g_fast(t - t_i), 1 - g_slow(t - t_{i+1}))``: a target cannot show faster than the
    fast response brings it in, nor linger longer than the slow one lets its successor take
    over.  Both are continuous and 0 at the ends, so a segment enters and leaves the unmixing
    without a jump.
    """
    t = np.asarray(times_s, float)[:, None]
    rise = step_response(t - starts[None, :], omega_rad_s=_ENVELOPE_SPEEDUP * omega_rad_s)
    fall = 1.0 - step_response(np.where(np.isfinite(ends[None, :]), t - ends[None, :], -1.0),
                               omega_rad_s=omega_rad_s / _ENVELOPE_SPEEDUP)
    return np.minimum(rise, fall)


def _segment_targets(net: Network, schedule: ControlSchedule, rest: np.ndarray) -> np.ndarray:
    """Equilibrium displacement of the seven points for every segment, (n_segments, 14)."""
    cache: dict[bytes, np.ndarray] = {}
    out = np.empty((schedule.values.shape[0], 2 * len(POINT_NAMES)))
    for i, u in enumerate(schedule.values):
        key = np.ascontiguousarray(u).tobytes()
        if key not in cache:
            # a cue's class target: an unconverged posture (logged with its vector) can at worst
            # change one cue's class, so it warns rather than fails the export
            cache[key] = (net.landmarks(equilibrium(net, u, strict=False)) - rest).ravel()
        out[i] = cache[key]
    return out


def _segment_classes(net: Network, schedule: ControlSchedule, targets: np.ndarray,
                     table: VisemeTable | None, rest: np.ndarray) -> list[str]:
    labels = schedule.labels
    classes: list[str | None] = [PHONEME_CLASS.get(lab) for lab in labels]
    reps = None
    for i, c in enumerate(classes):
        if c is not None:
            continue
        for j in (i + 1, i - 1):  # HH carries the next vowel's vector
            if 0 <= j < len(labels) and PHONEME_CLASS.get(labels[j]) and np.array_equal(
                    schedule.values[j], schedule.values[i]):
                classes[i] = PHONEME_CLASS[labels[j]]
                break
        if classes[i] is None:
            if reps is None:
                reps = _class_representatives(net, table, rest)
            names = list(reps)
            dist = [float(np.linalg.norm(reps[n] - targets[i])) for n in names]
            classes[i] = names[int(np.argmin(dist))]
    return classes  # type: ignore[return-value]


def _class_representatives(net: Network, table: VisemeTable | None, rest: np.ndarray) -> dict[str, np.ndarray]:
    if table is None:
        table = load_visemes(net.controls)
    return {c: (net.landmarks(equilibrium(net, table.vector(members[0]), strict=False)) - rest).ravel()
            for c, members in VISEME_CLASSES.items()}


def write_viseme_weights(path: str | os.PathLike, times_s: np.ndarray, weights: np.ndarray) -> Path:
    """Write viseme weights as CSV ``frame,time_s,sil,PP,...,ou``, atomically.

    Parameters
    ----------
    path : str or os.PathLike
        A ``.csv`` file.
    times_s : ndarray, shape (F,)
        Frame instants; ``frame`` is the 0-based row index.
    weights : ndarray, shape (F, 15)
        Columns :data:`VISEME_COLUMNS`.
    """
    path = Path(path)
    if path.suffix.lower() not in VISEME_EXTENSIONS:
        raise InputError(f"viseme file {str(path)!r} has extension {path.suffix or '(none)'!r}; expected .csv")
    times = np.asarray(times_s, dtype=float)
    w = np.asarray(weights, dtype=float)
    if times.ndim != 1 or w.shape != (times.size, len(VISEME_COLUMNS)):
        raise InputError(f"viseme weights have shape {w.shape} for times {times.shape}; "
                         f"expected (F, {len(VISEME_COLUMNS)}) and (F,)")
    if not (np.all(np.isfinite(w)) and np.all(np.isfinite(times))):
        raise InputError("viseme weights or times are not finite; expected finite numbers")
    lines = [",".join(("frame", "time_s") + VISEME_COLUMNS)]
    lines += [f"{k},{t:.6f}," + ",".join(f"{v:.6f}" for v in row) for k, (t, row) in enumerate(zip(times, w))]
    write_text_atomic(path, "\n".join(lines) + "\n")
    return path


def export_visemes(path: str | os.PathLike, net: Network, schedule: ControlSchedule, *, times_s: np.ndarray,
                   points_mm: np.ndarray, table: VisemeTable | None = None) -> Path:
    """:func:`viseme_weights` then :func:`write_viseme_weights`: the ``--export-visemes`` output."""
    weights = viseme_weights(net, schedule, times_s=times_s, points_mm=points_mm, table=table)
    return write_viseme_weights(path, times_s, weights)
