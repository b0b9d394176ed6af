"""GRID word alignments: ``start end word`` per line, with ``sil``/``sp`` for silence.

The phone aligners (:mod:`synth.fitting.align`) split each word of such an alignment into its
phonemes; the track reader (:mod:`synth.fitting.tracks`) takes its rest frames from the
silences before and after the speech.
"""
from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path

from ..core.errors import InputError, TimingFormatError

__all__ = ["SILENCE_WORDS", "read_word_alignment", "speech_span_s"]

#: Word labels that are not speech in GRID-style alignments.
SILENCE_WORDS = frozenset(("sil", "sp"))
#: Raw GRID alignments count time in 1/1000 of a 25 fps video frame.
_RAW_UNITS_PER_S = 25_000.0
#: Any value above this marks a file in raw units: no seconds-based alignment of
#: one short utterance reaches 1000 s (16.7 min), and raw GRID values reach 74 500.
_RAW_UNIT_THRESHOLD = 1000.0


def read_word_alignment(path: str | os.PathLike) -> list[tuple[float, float, str]]:
    """Read a GRID word alignment, ``start end word`` per line.

    Accepts LF or CRLF line ends and blank lines.  Two time units are
    recognised per file: seconds (the converted ``tracks/<id>.align``) and the
    original corpus's 1/1000 video frame (integers such as ``23750 29500 bin``).
    If any value in the file exceeds 1000, the whole file is taken as raw units
    and divided by 25 000 (1000 x 25 fps).

    Parameters
    ----------
    path : path-like

    Returns
    -------
    list of (start_s, end_s, word)
        In file order; ``sil`` and ``sp`` entries are kept.

    Raises
    ------
    InputError
        If the file cannot be read.
    TimingFormatError
        If a line is not ``number number word``, an interval is reversed or
        negative, intervals go back in time, or the file has no entries.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read word alignment {str(path)!r}: {exc}") from exc
    rows: list[tuple[float, float, str, int]] = []
    for lineno, line in enumerate(text.splitlines(), start=1):
        parts = line.split()
        if not parts:
            continue
        if len(parts) != 3:
            raise TimingFormatError(
                f"{path}:{lineno}: {line.strip()!r} has {len(parts)} fields; expected 'start end word'"
            )
        try:
            start, end = float(parts[0]), float(parts[1])
        except ValueError as exc:
            raise TimingFormatError(f"{path}:{lineno}: times {parts[0]!r} {parts[1]!r} are not numbers") from exc
        if not (math.isfinite(start) and math.isfinite(end)) or start < 0 or end < start:
            raise TimingFormatError(
                f"{path}:{lineno}: interval [{parts[0]}, {parts[1]}] is invalid; expected 0 <= start <= end"
            )
        rows.append((start, end, parts[2], lineno))
    if not rows:
        raise TimingFormatError(f"{path}: no alignment entries; expected lines 'start end word'")
    divisor = _RAW_UNITS_PER_S if max(r[1] for r in rows) > _RAW_UNIT_THRESHOLD else 1.0
    # Tolerance for overlaps: half a raw unit, i.e. rounding of 3-decimal seconds.
    tol_s = 0.5 / _RAW_UNITS_PER_S
    out: list[tuple[float, float, str]] = []
    for start, end, word, lineno in rows:
        start_s, end_s = start / divisor, end / divisor
        if out and start_s < out[-1][1] - tol_s:
            raise TimingFormatError(
                f"{path}:{lineno}: {word!r} starts at {start_s:.3f} s before the previous entry ends "
                f"({out[-1][1]:.3f} s); expected time-ordered intervals"
            )
        out.append((start_s, end_s, word))
    return out


def speech_span_s(words: Sequence[tuple[float, float, str]]) -> tuple[float, float] | None:
    """Onset and offset of speech in a word alignment.

    Parameters
    ----------
    words : sequence of (start_s, end_s, word)

    Returns
    -------
    (onset_s, offset_s) or None
        Start of the first and end of the last word that is not in
        :data:`SILENCE_WORDS`; None if there is no such word.
    """
    spoken = [(s, e) for s, e, w in words if w.lower() not in SILENCE_WORDS]
    if not spoken:
        return None
    return spoken[0][0], spoken[-1][1]

