"""When the lips part after a bilabial closure, in a sampled track, and the model's error in it.

The release of a P, B or M is the first frame after the closure at which the inner aperture
exceeds a threshold (0.5 mm): the issue's measure, taken at the video's 25 fps.  The closure is
the last frame inside the phone (its interval widened by ``margin_s`` on each side, so that a
phone shorter than a frame still has one) at which the lips are within the threshold; a token
whose lips never come within it there has no release, nor one whose lips never part again.
Taking the last closed frame rather than the first keeps a flicker of the tracker inside the
closure from counting as the release.
"""
from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from ..articulation.coarticulation import BILABIALS
from ..core.errors import InputError
from ..core.timeline import Timeline

#: Above this inner aperture (mm) the lips count as parted (the issue's measure).
RELEASE_OPEN_MM = 0.5


def release_time_s(times_s: np.ndarray, aperture_mm: np.ndarray, start_s: float, end_s: float, *,
                   open_mm: float = RELEASE_OPEN_MM, margin_s: float = 0.02) -> float:
    """The release of one closure: the first frame after its last closed frame inside the phone.

    Parameters
    ----------
    times_s : ndarray, shape (F,)
        Frame times, increasing (the valid frames of a track).
    aperture_mm : ndarray, shape (F,)
        Inner aperture at those frames.
    start_s, end_s : float
        The phone's interval.
    open_mm : float
        Lips farther apart than this are open.
    margin_s : float
        The interval is widened by this on each side (half a frame at 25 fps).

    Returns
    -------
    float
        The release frame's time (s), or NaN where the lips do not close inside the widened
        interval or do not open after it.
    """
    t, a = np.asarray(times_s, float), np.asarray(aperture_mm, float)
    if t.ndim != 1 or t.shape != a.shape:
        raise InputError(f"times {t.shape} and apertures {a.shape}; expected two arrays of the same shape (F,)")
    if t.size > 1 and np.any(np.diff(t) <= 0):
        raise InputError("frame times are not increasing; expected the frames in time order")
    inside = (t >= start_s - margin_s) & (t <= end_s + margin_s)
    closed = np.flatnonzero(inside & (a <= open_mm))
    if closed.size == 0:
        return float("nan")
    later = np.flatnonzero(a[closed[-1] + 1:] > open_mm)
    return float(t[closed[-1] + 1 + later[0]]) if later.size else float("nan")


def release_errors_ms(timeline: Timeline, times_s: np.ndarray, model_mm: np.ndarray, speaker_mm: np.ndarray, *,
                      phonemes: Iterable[str] = BILABIALS, open_mm: float = RELEASE_OPEN_MM) -> np.ndarray:
    """Model minus speaker release time (ms) of every P, B and M of an utterance.

    Parameters
    ----------
    timeline : Timeline
        The phones whose intervals are searched (the same for both tracks).
    times_s : ndarray, shape (F,)
        Frame times shared by the two tracks.
    model_mm, speaker_mm : ndarray, shape (F,)
        Inner aperture of the model and of the speaker at those frames.

    Returns
    -------
    ndarray, shape (n_tokens,)
        One entry per token in phone order; positive: the model's lips part late.  NaN where
        either track has no release (:func:`release_time_s`).
    """
    wanted = frozenset(phonemes)
    out = [1000.0 * (release_time_s(times_s, model_mm, p.start_s, p.end_s, open_mm=open_mm)
                     - release_time_s(times_s, speaker_mm, p.start_s, p.end_s, open_mm=open_mm))
           for p in timeline.phones if p.phoneme in wanted]
    return np.array(out, float)
