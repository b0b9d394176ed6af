"""The stream's timeline -> control schedule rule, and its rebuild as phones arrive.

Each phone's viseme vector is switched on at its onset
(:func:`synth.articulation.visemes.schedule_from_timeline`), P, B and M pressing as ``say``'s
do (:func:`synth.articulation.coarticulation.target_vectors`).  When phones arrive, only a
window around the new ones is re-converted and spliced onto the earlier schedule
(:func:`rebuilt_schedule`); :func:`first_difference_s` says from when the controls changed.
"""
from __future__ import annotations

import bisect
import inspect
import math
from typing import Callable, Sequence

import numpy as np

from ..articulation import coarticulation
from ..articulation.visemes import VisemeTable, schedule_from_timeline
from ..core.controls import ControlSchedule
from ..core.timeline import SILENCE, Phone, Timeline

#: Rebuilding the schedule for newly arrived phones re-converts only the phones from this long
#: before the first new one (s), then splices.  Exact as long as the timeline -> schedule rule
#: looks no further than this around a phone (the packaged rule: one phone ahead, none back).
SCHEDULE_CONTEXT_S = 5.0
#: Below this many phones the whole timeline is re-converted (as cheap as a splice, ~1 us a phone).
SPLICE_MIN_PHONES = 64


def default_lead_s() -> float:
    """The lead :func:`schedule_from_timeline` uses when not given one (0 if it has none)."""
    try:
        default = inspect.signature(schedule_from_timeline).parameters["lead_s"].default
    except (KeyError, TypeError, ValueError):
        return 0.0
    return float(default) if isinstance(default, (int, float)) else 0.0


def first_difference_s(a: ControlSchedule, b: ControlSchedule) -> float:
    """The earliest instant at which two schedules' controls (or switch times) differ (inf if never)."""
    n = min(a.times_s.size, b.times_s.size)
    differ = (a.times_s[:n] != b.times_s[:n]) | np.any(a.values[:n] != b.values[:n], axis=1)
    bad = np.flatnonzero(differ)
    if bad.size:
        i = int(bad[0])
        return float(min(a.times_s[i], b.times_s[i]))
    if a.times_s.size != b.times_s.size:
        return float((a if a.times_s.size > n else b).times_s[n])
    return math.inf


def stream_schedule(phones: Sequence[Phone], table: VisemeTable, *, press, lead_s: float | None) -> ControlSchedule:
    """The control schedule of ``phones`` by the stream's rule.

    Parameters
    ----------
    phones : sequence of Phone
        In time order; none gives silence from t = 0.
    table : VisemeTable
    press : object
        The bilabials' press (:func:`synth.articulation.coarticulation.for_expression`).
    lead_s : float or None
        Passed to :func:`schedule_from_timeline`; None: its default.
    """
    if not phones:
        # what schedule_from_timeline gives before the first phone: silence from t = 0
        rest = table.vector(SILENCE)
        return ControlSchedule(np.array([0.0]), rest[None, :], table.names, (SILENCE,))
    kwargs = {} if lead_s is None else {"lead_s": lead_s}
    timeline = Timeline(tuple(phones))
    vectors = coarticulation.target_vectors(timeline, table, params=press)
    return schedule_from_timeline(timeline, table, vectors=vectors, **kwargs)


def rebuilt_schedule(old: ControlSchedule, phones: Sequence[Phone], starts: Sequence[float], first_new: int, *,
                     lookahead_s: float, convert: Callable[[Sequence[Phone]], ControlSchedule]) -> ControlSchedule:
    """The schedule of all ``phones``, re-converting only a window around the new ones.

    Parameters
    ----------
    old : ControlSchedule
        The schedule of ``phones[:first_new]``.
    phones : sequence of Phone
        Every phone so far; ``phones[first_new:]`` are new.
    starts : sequence of float
        Their start times (s), for bisection.
    first_new : int
    lookahead_s : float
        The Animator's look-ahead bound (s).
    convert : callable
        ``convert(phones) -> ControlSchedule``, the stream's rule with the Animator's table.
    """
    if first_new == 0 or len(phones) < SPLICE_MIN_PHONES:
        return convert(phones)
    # controls before t_keep cannot depend on the new phones (they start after
    # t_keep + lookahead_s + SCHEDULE_CONTEXT_S), and the window gives the rule
    # SCHEDULE_CONTEXT_S of context before t_keep
    t_keep = phones[first_new].start_s - lookahead_s - SCHEDULE_CONTEXT_S
    j0 = bisect.bisect_left(starts, t_keep - SCHEDULE_CONTEXT_S)
    if j0 <= 0 or t_keep <= 0.0:
        return convert(phones)
    window = convert(phones[j0:])
    i_old = int(np.searchsorted(old.times_s, t_keep, side="left"))
    i_new = int(np.searchsorted(window.times_s, t_keep, side="left"))
    return ControlSchedule(np.concatenate([old.times_s[:i_old], window.times_s[i_new:]]),
                           np.concatenate([old.values[:i_old], window.values[i_new:]]),
                           old.names, old.labels[:i_old] + window.labels[i_new:])
