"""What the timing-format modules share: one interval as a file states it (:class:`Seg`), the
timeline builder that checks, converts, gap-fills and merges those intervals, byte decoding,
number and JSON parsing with format errors that name the line, and the writers' helpers.

Internal to :mod:`synth.formats`; the public API is exported there.
"""
from __future__ import annotations

import json
import logging
import math
import os
import re
from bisect import bisect_right
from dataclasses import dataclass
from typing import Iterator, Sequence, Union

from ..core.errors import InputError, TimingFormatError
from ..core.timeline import SILENCE, VOWELS, Phone, Timeline
from .labels import label_to_phones

logger = logging.getLogger(__name__)

PathLike = Union[str, os.PathLike]

#: Gaps shorter than this are rounding in the writer, not pauses: 1 ms is 1/40 of a
#: 25 fps video frame, so no mouth movement could show in it.
GAP_SNAP_S = 1e-3
#: Overlaps up to this are float rounding (TextGrids print ~15 digits); longer ones
#: are errors.
OVERLAP_SNAP_S = 1e-6
#: Phones shorter than this are dropped (Rhubarb's end-of-recording line, empty
#: Praat intervals).
_MIN_DURATION_S = 1e-9

#: A decimal number as the text formats write it (no inf/nan, no hex).
NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


@dataclass
class Seg:
    """One labelled interval as a file states it."""

    start_s: float
    end_s: float
    label: str
    where: str  # "line 12", "phones[3]" - for error messages
    word: str | None = None
    stress: int | None = None


def fail(source: str, where: str | None, message: str) -> TimingFormatError:
    """The error for a malformed file: ``"<source>, <where>: <message>"`` (``where`` a line)."""
    return TimingFormatError(f"{source}, {where}: {message}" if where else f"{source}: {message}")


def _clean_word(word: object) -> str | None:
    if not isinstance(word, str):
        return None
    word = word.strip()
    return word or None


def build_timeline(
    segs: Sequence[Seg],
    *,
    alphabet: str,
    source: str,
    end_s: float | None = None,
    words: Sequence[tuple[float, float, str]] | None = None,
) -> Timeline:
    """Check, convert, gap-fill and merge intervals into a Timeline.

    Parameters
    ----------
    segs : sequence of Seg
        The intervals in file order; they must be in time order and must not overlap by more
        than :data:`OVERLAP_SNAP_S`.
    alphabet : str
        The labels' alphabet (one of :data:`~synth.formats.labels.ALPHABETS`).
    source : str
        Names the file in error messages.
    end_s : float, optional
        Pad silence up to this time (a TextGrid tier's xmax, a stated duration).
    words : sequence of (start_s, end_s, word), optional
        Sorted by start; each phone without a word takes the one holding its midpoint.

    Returns
    -------
    Timeline
        Gaps over :data:`GAP_SNAP_S` (and a late start) filled with silence, shorter ones
        closed; a label of several phones split equally; adjacent silences merged; phones under
        1 ns dropped.

    Raises
    ------
    TimingFormatError
        Naming the interval (``seg.where``) that is unordered, overlapping, not finite or of an
        unknown label, or when no phone has a positive duration.
    """
    rows = _phone_rows(segs, alphabet=alphabet, source=source, end_s=end_s)
    merged: list[list] = []
    for row in rows:
        if row[2] - row[1] < _MIN_DURATION_S:
            continue
        if merged and row[0] == SILENCE and merged[-1][0] == SILENCE:
            merged[-1][2] = row[2]
        else:
            merged.append(row)
    if not merged:
        raise fail(source, None, "holds no phone with a positive duration; expected at least one")

    if words:
        starts = [w[0] for w in words]
        for row in merged:
            if row[0] == SILENCE or row[4] is not None:
                continue
            mid = 0.5 * (row[1] + row[2])
            i = bisect_right(starts, mid) - 1
            if i >= 0 and words[i][0] <= mid < words[i][1]:
                row[4] = _clean_word(words[i][2])
    try:
        return Timeline(tuple(Phone(p, s, e, st, w) for p, s, e, st, w in merged))
    except InputError as exc:  # cannot happen after the checks above; keep the promise anyway
        raise fail(source, None, f"invalid timeline: {exc}") from exc


def _phone_rows(segs: Sequence[Seg], *, alphabet: str, source: str, end_s: float | None) -> list[list]:
    """[phoneme, start, end, stress, word] rows of ``segs``, checked, gap-filled and padded."""
    rows: list[list] = []
    cursor = 0.0
    prev: Seg | None = None
    for seg in segs:
        a, b = seg.start_s, seg.end_s
        _check_interval(seg, prev, cursor, source)
        try:
            phones = label_to_phones(seg.label, alphabet=alphabet)
        except TimingFormatError as exc:
            raise fail(source, seg.where, str(exc)) from exc
        if a > cursor + GAP_SNAP_S:
            rows.append([SILENCE, cursor, a, None, None])
        else:
            a = cursor
        b = max(a, b)
        n = len(phones)
        for k, (phone, stress) in enumerate(phones):
            s = a + (b - a) * k / n
            e = b if k == n - 1 else a + (b - a) * (k + 1) / n
            if phone == SILENCE:
                rows.append([SILENCE, s, e, None, None])
            else:
                if stress is None and phone in VOWELS and seg.stress is not None:
                    stress = seg.stress
                rows.append([phone, s, e, stress, _clean_word(seg.word)])
        cursor = b
        prev = seg
    if end_s is not None and math.isfinite(end_s) and end_s > cursor + GAP_SNAP_S:
        rows.append([SILENCE, cursor, end_s, None, None])
    return rows


def _check_interval(seg: Seg, prev: Seg | None, cursor: float, source: str) -> None:
    """Raise unless ``seg`` is finite, non-negative, ordered and not overlapping the previous
    one (which ends at ``cursor``)."""
    a, b = seg.start_s, seg.end_s
    if not (math.isfinite(a) and math.isfinite(b)):
        raise fail(source, seg.where, f"interval [{a}, {b}] s is not finite; expected finite times")
    if a < 0:
        raise fail(source, seg.where, f"interval starts at {a} s; expected times >= 0")
    if b < a:
        raise fail(source, seg.where, f"interval [{a}, {b}] s ends before it starts; expected start <= end")
    if prev is not None and a < prev.start_s - OVERLAP_SNAP_S:
        raise fail(
            source, seg.where,
            f"interval starts at {a} s, before the previous one ({prev.where}) at {prev.start_s} s; "
            "expected intervals in time order",
        )
    if a < cursor - OVERLAP_SNAP_S:
        raise fail(
            source, seg.where,
            f"interval [{a}, {b}] s overlaps the previous one ({prev.where if prev else 'start'}), "
            f"which ends at {cursor} s; expected non-overlapping intervals",
        )


def resolve_alphabet(alphabet: str | None, default: str, labels: Sequence[str]) -> str:
    """``alphabet`` if given, else the format's ``default``; a default of ARPAbet turns to IPA
    when some label holds a non-ASCII character (MFA's IPA models)."""
    if alphabet is not None:
        return alphabet
    if default == "arpabet" and any(not label.isascii() for label in labels):
        logger.debug("labels hold non-ASCII characters; reading them as IPA")
        return "ipa"
    return default


def parse_number(token: str, source: str, where: str, what: str) -> float:
    """``token`` as a finite float, else a format error naming ``what`` and ``where``."""
    if not NUMBER.fullmatch(token):
        raise fail(source, where, f"{what} {token!r} is not a number; expected e.g. 0.125")
    value = float(token)
    if not math.isfinite(value):
        raise fail(source, where, f"{what} {token!r} is not finite; expected a finite number")
    return value


def truncate(text: str, n: int = 60) -> str:
    """``text`` cut to ``n`` characters (with "...") for an error message."""
    return text if len(text) <= n else text[: n - 3] + "..."


# ---------------------------------------------------------------------------
# Bytes to text, JSON
# ---------------------------------------------------------------------------


def decode(data: bytes, source: str) -> str:
    """Bytes -> text: BOM first, then a UTF-16 guess from NUL bytes, UTF-8, Latin-1."""
    if data.startswith(b"\xef\xbb\xbf"):
        encoding, data = "utf-8", data[3:]
    elif data.startswith((b"\xff\xfe", b"\xfe\xff")):
        encoding = "utf-16"
    else:
        sample = data[:512]
        half = max(1, len(sample) // 2)
        even_nul = sample[0::2].count(0) / half
        odd_nul = sample[1::2].count(0) / half
        if len(sample) >= 4 and odd_nul > 0.4 and even_nul < 0.05:
            encoding = "utf-16-le"
        elif len(sample) >= 4 and even_nul > 0.4 and odd_nul < 0.05:
            encoding = "utf-16-be"
        else:
            encoding = "utf-8"
    try:
        text = data.decode(encoding)
    except UnicodeDecodeError as exc:
        if encoding != "utf-8":
            raise fail(source, None, f"is not valid {encoding.upper()} ({exc.reason} at byte {exc.start})") from exc
        # Praat writes Latin-1 when every character fits; any byte string decodes.
        text = data.decode("latin-1")
    return text.lstrip("\ufeff")


def _reject_constant(name: str) -> float:
    raise ValueError(f"{name} is not a finite number")


JSON_DECODER = json.JSONDecoder(parse_constant=_reject_constant)
_WHITESPACE = re.compile(r"[ \t\r\n]*")


def json_document(text: str, source: str) -> object:
    """One JSON document (NaN and Infinity refused), else a format error naming the line."""
    try:
        return JSON_DECODER.decode(text)
    except RecursionError as exc:
        raise fail(source, None, "JSON is nested too deeply; expected a flat document") from exc
    except ValueError as exc:
        where = f"line {exc.lineno}" if isinstance(exc, json.JSONDecodeError) else None
        raise fail(source, where, f"is not valid JSON ({exc}); expected a JSON document") from exc


def json_values(text: str, source: str) -> Iterator[tuple[object, int]]:
    """Yield the JSON values of a JSON-lines (or concatenated JSON) text, with their line."""
    pos = _WHITESPACE.match(text, 0).end()
    line, counted = 1, 0
    while pos < len(text):
        line += text.count("\n", counted, pos)  # incremental: linear in the file size
        counted = pos
        try:
            value, end = JSON_DECODER.raw_decode(text, pos)
        except RecursionError as exc:
            raise fail(source, f"line {line}", "JSON is nested too deeply") from exc
        except ValueError as exc:
            raise fail(source, f"line {line}", f"is not valid JSON ({exc}); expected one object per line") from exc
        yield value, line
        pos = _WHITESPACE.match(text, end).end()


def is_number(value: object) -> bool:
    """A JSON number (``bool`` is not one)."""
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def json_time(value: object, source: str, where: str, what: str, per_second: float = 1.0) -> float:
    """A JSON number in units of 1/``per_second`` s as finite seconds, else a format error."""
    if not is_number(value):
        raise fail(source, where, f"{what} is {truncate(repr(value))}; expected a number")
    try:
        t = float(value) / per_second  # divide: 580 ms is exactly 0.58 s
    except OverflowError as exc:
        raise fail(source, where, f"{what} {value} is too large; expected a time in range") from exc
    if not math.isfinite(t):
        raise fail(source, where, f"{what} {value} is not finite; expected a finite number")
    return t


# ---------------------------------------------------------------------------
# Writers
# ---------------------------------------------------------------------------


def check_timeline(timeline: object) -> Timeline:
    """``timeline`` if it is a Timeline, else :class:`~synth.core.errors.InputError`."""
    if not isinstance(timeline, Timeline):
        raise InputError(f"expected a Timeline to write, got a {type(timeline).__name__}")
    return timeline


def arpabet_label(phone: Phone) -> str:
    """The label the writers give ``phone``: ARPAbet with its stress digit, or ``sil``."""
    if phone.phoneme == SILENCE:
        return SILENCE
    return phone.phoneme + (str(phone.stress) if phone.stress is not None and phone.phoneme in VOWELS else "")

