"""Articulatory timing: where the lips' phone boundaries lie relative to the acoustic ones.

An acoustic alignment (the TTS engine's phoneme events, a ``--timing`` file, the GRID HMM
alignments) places each boundary where the *sound* changes.  The lips do not change there:
they close for the P of "place" well before its burst, the only thing an aligner can hear of
it, and they stay in the shape of a final N after the voicing has stopped.  A fitted viseme
table therefore carries, per pair of viseme classes (left phone's class, right phone's
class), the mean offset of the lips' boundary from the acoustic one on its fitting set
(:func:`synth.fitting.boundary_shifts.fit_boundary_shifts`); the coarticulation stage moves every
boundary by it before it builds the schedule (:func:`articulatory_timeline`).  A table
without shifts (the hand-set one) leaves the timeline as it is.

This generalises the design card's articulatory lead (one lead per control group,
:class:`synth.articulation.coarticulation.Params`) to one lead per kind of transition, which is what
the GRID s1 tracks show: on the fitting set the lips lead the acoustic onset of a P after
silence by 0.11 s, but lag the acoustic end of a final N by 0.07 s.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace

import numpy as np

from ..core.errors import InputError
from ..core.timeline import Timeline
from .visemes import PHONEME_CLASS

#: A boundary may move at most this share of either neighbouring phone's duration, so every
#: phone keeps at least ``1 - 2 * MAX_SHIFT_FRACTION`` of its acoustic duration and the
#: phones stay in order whatever the rate.  On the GRID s1 held-out set, with least-squares
#: keys per phoneme and no muscle model (bench/ceiling.py), the outer-aperture r was
#: 0.843 / 0.845 / 0.847 / 0.850 with shares of 0.3 / 0.4 / 0.5 / unlimited: 0.45 keeps a
#: tenth of every phone (a bilabial's hold needs one) at nearly the full gain.
MAX_SHIFT_FRACTION = 0.45


def boundary_class(phoneme: str) -> str:
    """The class a boundary's side is keyed by: the MPEG-4 viseme class (``sil`` for
    silence); a phoneme without a class (HH) stands for itself."""
    return PHONEME_CLASS.get(phoneme, phoneme)


def boundary_keys(timeline: Timeline) -> list[tuple[str, str]]:
    """(left class, right class) of every inner boundary, in order (n_phones - 1 of them)."""
    phones = timeline.phones
    return [(boundary_class(a.phoneme), boundary_class(b.phoneme)) for a, b in zip(phones[:-1], phones[1:])]


def boundary_shifts(timeline: Timeline, shifts_s: Mapping[tuple[str, str], float]) -> np.ndarray:
    """The shift of every inner boundary of ``timeline`` (seconds, + later), before capping.

    Returns
    -------
    ndarray, shape (n_phones - 1,)
        ``shifts_s`` of (left class, right class); 0 for a pair it does not have.
    """
    return np.array([shifts_s.get(key, 0.0) for key in boundary_keys(timeline)], float)


def articulatory_timeline(timeline: Timeline, shifts_s: Mapping[tuple[str, str], float], *,
                          max_fraction: float = MAX_SHIFT_FRACTION) -> Timeline:
    """The timeline with every inner boundary moved to where the lips change.

    Parameters
    ----------
    timeline : Timeline
        Acoustic phone timing.
    shifts_s : mapping of (str, str) -> float
        Shift per (left class, right class) (:func:`boundary_class`), seconds, + later: a
        viseme table's ``boundary_shifts_s``.  Empty (the hand-set table's) returns
        ``timeline`` itself.
    max_fraction : float
        Cap on each shift as a share of the phone it moves into (0 <= ... < 0.5).

    Returns
    -------
    Timeline
        Same phones, words and audio; the first onset and the last end are unchanged, and
        every phone keeps at least ``1 - 2 * max_fraction`` of its duration.
    """
    if not 0.0 <= max_fraction < 0.5:
        raise InputError(f"max_fraction = {max_fraction!r}; expected 0 <= max_fraction < 0.5 "
                         "(each phone must keep part of its duration)")
    phones = timeline.phones
    if not shifts_s or len(phones) < 2:
        return timeline
    starts = np.array([p.start_s for p in phones])
    ends = np.array([p.end_s for p in phones])
    dur = ends - starts
    # a shift moves into the right phone when positive, into the left one when negative
    shift = np.clip(boundary_shifts(timeline, shifts_s), -max_fraction * dur[:-1], max_fraction * dur[1:])
    inner = ends[:-1] + shift
    new_starts = np.concatenate([starts[:1], inner])
    new_ends = np.concatenate([inner, ends[-1:]])
    # the boundary of phones that do not touch (a gap in an imported timing) moves both sides
    gap = starts[1:] - ends[:-1]
    new_starts[1:] += gap
    new_starts = np.maximum.accumulate(new_starts)  # overlapping imported phones stay in order
    moved = tuple(replace(p, start_s=float(s), end_s=float(max(e, s)))
                  for p, s, e in zip(phones, new_starts, new_ends))
    return replace(timeline, phones=moved)


def with_boundaries(timeline: Timeline, bounds_s: np.ndarray) -> Timeline:
    """The timeline's phones on new boundaries (shape (n_phones + 1,): first onset, inner
    boundaries, last end), contiguous."""
    b = np.asarray(bounds_s, float)
    if b.shape != (len(timeline.phones) + 1,):
        raise InputError(f"{b.shape[0] if b.ndim == 1 else b.shape} boundaries for {len(timeline.phones)} phones; "
                         "expected one more than the phones")
    return replace(timeline, phones=tuple(replace(p, start_s=float(b[i]), end_s=float(b[i + 1]))
                                          for i, p in enumerate(timeline.phones)))
