"""The rest frames of a lip track: the frames whose median pose fixes the model frame.

With a word alignment the rest frames come from a silence before or after the speech, away
from its onset and offset (the lips prepare before speaking and settle after it); without
one, from the first valid frames.  :func:`choose_rest_frames` logs a fallback from one
source to the next as a warning.
"""
from __future__ import annotations

import logging
import math
import os
from collections.abc import Sequence

import numpy as np

from ..core.errors import DataFileError, InputError
from .word_alignment import speech_span_s

logger = logging.getLogger(__name__)

__all__ = [
    "DEFAULT_REST_FRAME_COUNT",
    "MIN_REST_FRAMES",
    "DEFAULT_ONSET_GUARD_S",
    "DEFAULT_OFFSET_GUARD_S",
    "REST_SOURCES",
    "check_rest_options",
    "choose_rest_frames",
    "words_from_phonemes",
]

#: Default number of leading valid frames used as rest when no alignment is known.
#: 10 frames = 0.4 s at 25 fps; GRID s1's shortest leading silence is 0.37 s.
DEFAULT_REST_FRAME_COUNT = 10
#: Fewest rest frames accepted from a silence before falling back to another source.
#: Three frames make the per-point median reject one outlier frame.
MIN_REST_FRAMES = 3
#: Leading-silence frames this close before the speech onset are not rest.
#: Tuned on GRID s1 (240 utterances): the median inner aperture rises from
#: 0.2 mm to ~3.5-3.9 mm 160-200 ms before the acoustic onset (breath and
#: preparatory opening) and the lips are still in the onset closure at 0-120 ms,
#: so only frames at least 300 ms before the onset look like rest.
DEFAULT_ONSET_GUARD_S = 0.30
#: Trailing-silence frames this close after the speech offset are not rest.
#: Tuned on GRID s1: the median inner aperture is 0.22 mm at the offset and
#: settles to 0.15 mm (90th percentile 0.30 mm) 80 ms later; 120 ms adds a frame
#: of margin at 25 fps.
DEFAULT_OFFSET_GUARD_S = 0.12
#: Where the rest frames may come from when a word alignment is known.
REST_SOURCES = ("trailing", "leading", "both")


def check_rest_options(*, rest_from: str, onset_guard_s: float, offset_guard_s: float) -> None:
    """Raise InputError unless ``rest_from`` is one of :data:`REST_SOURCES` and both guards are >= 0 s."""
    if rest_from not in REST_SOURCES:
        raise InputError(f"rest_from={rest_from!r}; expected one of {', '.join(REST_SOURCES)}")
    for name, value in (("onset_guard_s", onset_guard_s), ("offset_guard_s", offset_guard_s)):
        if not (math.isfinite(value) and value >= 0):
            raise InputError(f"{name}={value!r}; expected a finite number of seconds >= 0")


def choose_rest_frames(
    path: str | os.PathLike,
    times_s: np.ndarray,
    valid: np.ndarray,
    *,
    words: Sequence[tuple[float, float, str]] | None,
    rest_frames: int | Sequence[int] | None,
    rest_from: str,
    onset_guard_s: float,
    offset_guard_s: float,
) -> tuple[np.ndarray, str]:
    """The rest frames of a track and where they came from.

    Parameters
    ----------
    path : path-like
        The track (for messages).
    times_s : ndarray, shape (F,)
    valid : ndarray of bool, shape (F,)
    words : sequence of (start_s, end_s, word), or None
        The word alignment, if known.
    rest_frames, rest_from, onset_guard_s, offset_guard_s
        As for :func:`synth.fitting.tracks.read_track`.

    Returns
    -------
    rows : ndarray of int, shape (R,)
        Valid rows, ascending.
    source : str
        ``"explicit"``, ``"trailing_silence"``, ``"leading_silence"``, ``"both_silences"``
        or ``"first_frames"``.

    Raises
    ------
    DataFileError
        If no frame is valid.
    InputError
        If ``rest_frames`` is malformed or names no valid frame.
    """
    valid_idx = np.flatnonzero(valid)
    if valid_idx.size == 0:
        raise DataFileError(f"track {str(path)!r} has no valid frame; expected at least one with all points")
    if rest_frames is not None and not isinstance(rest_frames, (bool, np.bool_)):
        return _explicit_rest_frames(path, times_s, valid, valid_idx, rest_frames)
    if rest_frames is not None:
        raise InputError(f"rest_frames={rest_frames!r}; expected an int or a sequence of row indices")
    span = speech_span_s(words) if words else None
    if span is not None:
        onset_s, offset_s = span
        eps = 1e-6  # frame times are rounded to 1 ms
        lead = np.flatnonzero(valid & (times_s < onset_s - onset_guard_s - eps))
        trail = np.flatnonzero(valid & (times_s >= offset_s + offset_guard_s - eps))
        order = {
            "trailing": [(trail, "trailing_silence"), (lead, "leading_silence")],
            "leading": [(lead, "leading_silence"), (trail, "trailing_silence")],
            "both": [(np.union1d(lead, trail), "both_silences")],
        }[rest_from]
        for idx, label in order:
            if idx.size >= MIN_REST_FRAMES:
                if label != order[0][1]:
                    logger.warning("%s: too few valid %s frames; rest taken from the %s", path, order[0][1], label)
                return idx, label
        logger.warning("%s: fewer than %d valid silent frames; rest = first %d valid frames",
                       path, MIN_REST_FRAMES, DEFAULT_REST_FRAME_COUNT)
    return valid_idx[:DEFAULT_REST_FRAME_COUNT], "first_frames"


def _explicit_rest_frames(path, times_s: np.ndarray, valid: np.ndarray, valid_idx: np.ndarray,
                          rest_frames) -> tuple[np.ndarray, str]:
    """Rest frames given as a count of first valid frames or as row indices."""
    if isinstance(rest_frames, (int, np.integer)):
        if rest_frames < 1:
            raise InputError(f"rest_frames={rest_frames}; expected a count >= 1 or a sequence of frame rows")
        return valid_idx[: int(rest_frames)], "first_frames"
    try:
        idx = np.asarray(rest_frames, dtype=int).ravel()
    except (TypeError, ValueError) as exc:
        raise InputError(f"rest_frames={rest_frames!r}; expected an int or a sequence of row indices") from exc
    n = len(times_s)
    if idx.size and (idx.min() < -n or idx.max() >= n):
        raise InputError(f"rest_frames has rows outside 0..{n - 1}: {idx.tolist()}")
    idx = np.unique(idx % n)
    idx = idx[valid[idx]]
    if idx.size == 0:
        raise InputError(f"rest_frames {np.asarray(rest_frames).tolist()} has no valid frame of {path}")
    return idx, "explicit"


def words_from_phonemes(times_s: np.ndarray, phonemes: Sequence[str], *, fps: float) -> tuple[tuple[float, float, str], ...]:
    """A stand-in alignment from per-frame phonemes (F,): one (start_s, end_s, label) per run of equal ones."""
    words = []
    start = 0
    for i in range(1, len(phonemes) + 1):
        if i == len(phonemes) or phonemes[i] != phonemes[start]:
            end_s = times_s[i] if i < len(phonemes) else times_s[-1] + 1.0 / fps
            label = phonemes[start] if phonemes[start] else "sil"
            words.append((float(times_s[start]), float(end_s), label))
            start = i
    return tuple(words)
