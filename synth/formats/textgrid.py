"""Praat TextGrid: the reader (long, short and chronological text forms) and the writer.

Reading
-------
Long ("normal") and short text forms, and the chronological text form; UTF-8 with or without
BOM, UTF-16 with BOM (Praat writes it when a label is not Latin-1), UTF-16 without BOM (guessed
from NUL bytes) and Latin-1 (:func:`synth.formats.common.decode`).  The phone tier is ``tier=NAME`` if
given, else the interval tier named ``phones`` (then, case-insensitively, ``phone``,
``phonemes``, ``phoneme``, ``segments``, or MFA's multi-speaker ``"<speaker> - phones"``), else
the only interval tier; otherwise the error lists the tier names.  A ``words`` tier (or
``"<speaker> - words"``) fills :attr:`Phone.word` by the word interval holding each phone's
midpoint.  Point tiers are skipped.  The timeline is padded with silence to the tier's
``xmax``.  Binary TextGrids are refused.  Labels are ARPAbet unless one holds a non-ASCII
character (then IPA).

The tokenizer reads Praat-style: only strings, numbers and ``<flags>`` count, so the keys,
``=`` signs and brackets of the long form are ignored and both forms read alike.  ``""`` inside
a string is an escaped quote; ``!`` starts a comment.
"""
from __future__ import annotations

import re
from bisect import bisect_right
from dataclasses import dataclass

from ..core.fileio import write_text_atomic
from ..core.timeline import SILENCE, Timeline
from .common import OVERLAP_SNAP_S, PathLike, Seg, arpabet_label, build_timeline, check_timeline, fail
from .common import parse_number, resolve_alphabet, truncate

__all__ = ["write_textgrid"]

NAME = "textgrid"
#: Default label alphabet (IPA instead when a label holds a non-ASCII character).
ALPHABET = "arpabet"
#: Extensions (lower case) that decide the format when the content does not.
SUFFIXES = (".textgrid",)

_PRAAT_TOKEN = re.compile(
    r'''"(?P<str>(?:[^"]|"")*)"            # string; "" is an escaped quote
      | (?P<idx>\[[^\]\n]*\])             # long-form index: [1], []
      | <(?P<flag>[A-Za-z]+)>              # <exists>, <absent>
      | (?P<num>[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)(?![\w.])
      | (?P<word>[A-Za-z_]\w*)             # long-form keys: xmin, class, ...
      | (?P<cmt>![^\n]*)                   # comment to end of line
      | (?P<other>\S)''',
    re.X,
)


@dataclass
class _Tier:
    name: str
    kind: str  # "interval" or "point"
    xmin: float
    xmax: float
    intervals: list[tuple[float, float, str, int]]  # (xmin, xmax, text, line)


class _PraatTokens:
    """The string/number/flag tokens of a Praat text file, Praat-style: anything
    else (keys, ``=``, brackets) is ignored, so long and short forms read alike."""

    def __init__(self, text: str, source: str) -> None:
        self.source = source
        self._newlines = [m.start() for m in re.finditer("\n", text)]
        self.tokens: list[tuple[str, object, int]] = []
        for m in _PRAAT_TOKEN.finditer(text):
            kind = m.lastgroup
            if kind == "str":
                self.tokens.append(("str", m.group("str").replace('""', '"'), m.start()))
            elif kind == "num":
                self.tokens.append(("num", m.group("num"), m.start()))
            elif kind == "flag":
                self.tokens.append(("flag", m.group("flag"), m.start()))
        self.i = 0

    def line(self, pos: int) -> int:
        return bisect_right(self._newlines, pos - 1) + 1

    def where(self) -> str:
        if self.i < len(self.tokens):
            return f"line {self.line(self.tokens[self.i][2])}"
        return "end of file"

    def remaining(self) -> int:
        return len(self.tokens) - self.i

    def peek(self) -> str | None:
        return self.tokens[self.i][0] if self.i < len(self.tokens) else None

    def take(self, kind: str, what: str) -> tuple[object, int]:
        if self.i >= len(self.tokens):
            raise fail(self.source, "end of file", f"TextGrid ends early; expected {what}")
        tkind, value, pos = self.tokens[self.i]
        if tkind != kind:
            shown = f'"{value}"' if tkind == "str" else f"<{value}>" if tkind == "flag" else str(value)
            raise fail(self.source, f"line {self.line(pos)}", f"found {truncate(shown)}; expected {what}")
        self.i += 1
        return value, self.line(pos)

    def number(self, what: str) -> float:
        value, line = self.take("num", what)
        return parse_number(str(value), self.source, f"line {line}", what)

    def count(self, what: str, per_item: int) -> int:
        value, line = self.take("num", what)
        x = parse_number(str(value), self.source, f"line {line}", what)
        if x < 0 or x != int(x):
            raise fail(self.source, f"line {line}", f"{what} is {value}; expected a whole number >= 0")
        n = int(x)
        if n * per_item > self.remaining():
            raise fail(
                self.source, f"line {line}",
                f"{what} is {n}, but only {self.remaining()} values follow; expected {n * per_item} or more",
            )
        return n

    def string(self, what: str) -> str:
        value, _ = self.take("str", what)
        return str(value)


def _parse_textgrid_tiers(text: str, source: str) -> tuple[list[_Tier], float]:
    body = text.lstrip("\ufeff")  # keep leading blank lines: error messages count lines
    if body.lstrip().startswith("ooBinaryFile"):
        raise fail(source, None, "is a binary TextGrid; expected a text TextGrid (Praat: Save as text file)")
    toks = _PraatTokens(body, source)
    first = toks.string('the file type ("ooTextFile")')
    if first == "Praat chronological TextGrid text file":
        return _parse_chronological(toks, source)
    if not first.startswith("ooTextFile"):
        raise fail(source, "line 1", f'file type is "{truncate(first)}"; expected "ooTextFile"')
    cls = toks.string('the object class ("TextGrid")')
    if cls.strip() != "TextGrid":
        raise fail(source, "line 2", f'Praat file holds a "{truncate(cls)}" object; expected a "TextGrid"')
    toks.number("the TextGrid xmin")
    grid_xmax = toks.number("the TextGrid xmax")
    n_tiers = 0
    if toks.peek() == "flag":
        flag, line = toks.take("flag", "<exists>")
        if flag not in ("exists", "absent"):
            raise fail(source, f"line {line}", f"flag <{flag}> is unknown; expected <exists> or <absent>")
        if flag == "exists":
            n_tiers = toks.count("the number of tiers", 5)
    else:
        n_tiers = toks.count("the number of tiers", 5)
    tiers = []
    for _ in range(n_tiers):
        where = toks.where()
        cls = toks.string('a tier class ("IntervalTier" or "TextTier")')
        name = toks.string("the tier name")
        txmin = toks.number(f"the xmin of tier {name!r}")
        txmax = toks.number(f"the xmax of tier {name!r}")
        if cls == "IntervalTier":
            n = toks.count(f"the interval count of tier {name!r}", 3)
            items = []
            for k in range(n):
                what = f"interval {k + 1} of tier {name!r}"
                line = toks.line(toks.tokens[toks.i][2])
                a = toks.number(f"the xmin of {what}")
                b = toks.number(f"the xmax of {what}")
                items.append((a, b, toks.string(f"the text of {what}"), line))
            tiers.append(_Tier(name, "interval", txmin, txmax, items))
        elif cls in ("TextTier", "PointTier"):
            n = toks.count(f"the point count of tier {name!r}", 2)
            for k in range(n):
                toks.number(f"the time of point {k + 1} of tier {name!r}")
                toks.string(f"the mark of point {k + 1} of tier {name!r}")
            tiers.append(_Tier(name, "point", txmin, txmax, []))
        else:
            raise fail(source, where, f'tier class "{truncate(cls)}" is unknown; expected "IntervalTier" or "TextTier"')
    return tiers, grid_xmax


def _parse_chronological(toks: _PraatTokens, source: str) -> tuple[list[_Tier], float]:
    toks.number("the TextGrid xmin")
    grid_xmax = toks.number("the TextGrid xmax")
    n_tiers = toks.count("the number of tiers", 4)
    tiers = []
    for _ in range(n_tiers):
        where = toks.where()
        cls = toks.string('a tier class ("IntervalTier" or "TextTier")')
        name = toks.string("the tier name")
        txmin, txmax = toks.number("the tier xmin"), toks.number("the tier xmax")
        if cls not in ("IntervalTier", "TextTier", "PointTier"):
            raise fail(source, where, f'tier class "{truncate(cls)}" is unknown; expected "IntervalTier" or "TextTier"')
        tiers.append(_Tier(name, "interval" if cls == "IntervalTier" else "point", txmin, txmax, []))
    while toks.remaining():
        value, line = toks.take("num", "a tier number")
        k = parse_number(str(value), source, f"line {line}", "tier number")
        if k != int(k) or not 1 <= k <= len(tiers):
            raise fail(source, f"line {line}", f"tier number {value} is out of range; expected 1..{len(tiers)}")
        tier = tiers[int(k) - 1]
        if tier.kind == "interval":
            a = toks.number("an interval xmin")
            b = toks.number("an interval xmax")
            tier.intervals.append((a, b, toks.string("the interval text"), line))
        else:
            toks.number("a point time")
            toks.string("the point mark")
    return tiers, grid_xmax


_PHONE_TIER_NAMES = ("phone", "phones", "phonemes", "phoneme", "segments")


def _choose_tiers(tiers: list[_Tier], tier: str | None, source: str) -> tuple[_Tier, _Tier | None]:
    names = ", ".join(repr(t.name) for t in tiers) or "none"
    intervals = [t for t in tiers if t.kind == "interval"]
    chosen: _Tier | None = None
    if tier is not None:
        match = [t for t in tiers if t.name == tier] or [
            t for t in tiers if t.name.strip().lower() == tier.strip().lower()
        ]
        if not match:
            raise fail(source, None, f"has no tier named {tier!r}; its tiers are {names}")
        if match[0].kind != "interval":
            raise fail(source, None, f"tier {tier!r} is a point tier; expected an interval tier")
        chosen = match[0]
    else:
        rules = (
            lambda n: n == "phones",
            lambda n: n.strip().lower() in _PHONE_TIER_NAMES,
            lambda n: n.strip().lower().endswith(" - phones"),
        )
        for rule in rules:
            match = [t for t in intervals if rule(t.name)]
            if len(match) > 1:
                raise fail(
                    source, None,
                    f"has several phone tiers ({', '.join(repr(t.name) for t in match)}); pass tier=NAME",
                )
            if match:
                chosen = match[0]
                break
        if chosen is None:
            if len(intervals) == 1:
                chosen = intervals[0]
            elif not intervals:
                raise fail(source, None, f"has no interval tier (tiers: {names}); expected a phone tier")
            else:
                raise fail(
                    source, None,
                    f"has no 'phones' tier and {len(intervals)} interval tiers ({names}); pass tier=NAME",
                )
    name = chosen.name.strip().lower()
    word_names = {"words", "word"}
    if name.endswith(" - phones"):
        word_names = {name[: -len("phones")] + "words"}
    words = [t for t in intervals if t is not chosen and t.name.strip().lower() in word_names]
    return chosen, (words[0] if words else None)


def parse(text: str, *, alphabet: str | None, tier: str | None, source: str) -> Timeline:
    """A TextGrid's phone tier (``tier`` or the one found by name) as a Timeline.

    Parameters
    ----------
    text : str
        The decoded file.
    alphabet : str or None
        Label alphabet; None: ARPAbet, or IPA when a label is not ASCII.
    tier : str or None
        Name of the phone tier.
    source : str
        Names the file in error messages.
    """
    tiers, _ = _parse_textgrid_tiers(text, source)
    return _timeline_from_tiers(tiers, alphabet=alphabet, tier=tier, source=source)


def _timeline_from_tiers(tiers: list[_Tier], *, alphabet: str | None, tier: str | None, source: str) -> Timeline:
    """The phone tier (with the words tier, if any) of parsed ``tiers`` as a Timeline.

    Apart from :func:`parse`, bench/textgrid_libraries.py feeds it the tiers other TextGrid
    readers return, to compare what they would make of a file.
    """
    phones, words = _choose_tiers(tiers, tier, source)
    segs = [Seg(a, b, label, f"line {line} (tier {phones.name!r})") for a, b, label, line in phones.intervals]
    word_list = None
    if words is not None:
        word_list = [(a, b, label) for a, b, label, _ in words.intervals if label.strip()]
        word_list.sort(key=lambda w: w[0])
    return build_timeline(
        segs, alphabet=resolve_alphabet(alphabet, ALPHABET, [s.label for s in segs]),
        source=source, end_s=phones.xmax, words=word_list,
    )


def _praat_string(text: str) -> str:
    return '"' + text.replace('"', '""') + '"'


def write_textgrid(path: PathLike, timeline: Timeline) -> None:
    """Write ``timeline`` as a long-form UTF-8 Praat TextGrid.

    Tiers: ``words`` (when any phone has a word; consecutive phones with the same
    word form one interval, so a word said twice in a row without a pause comes
    out as one interval) and ``phones`` (ARPAbet with stress digits; silence is
    an empty interval, Praat's convention).

    Raises
    ------
    OutputError
        If the file cannot be written.
    """
    timeline = check_timeline(timeline)
    phones = timeline.phones
    t0, t1 = min(0.0, phones[0].start_s), phones[-1].end_s
    phone_items = [(p.start_s, p.end_s, "" if p.phoneme == SILENCE else arpabet_label(p)) for p in phones]
    word_items: list[list] = []
    for p in phones:
        word = p.word if p.phoneme != SILENCE else None
        word = word or ""
        if word_items and word_items[-1][2] == word and abs(word_items[-1][1] - p.start_s) < OVERLAP_SNAP_S:
            word_items[-1][1] = p.end_s
        else:
            word_items.append([p.start_s, p.end_s, word])
    tiers = [("phones", phone_items)]
    if any(item[2] for item in word_items):
        tiers.insert(0, ("words", [tuple(item) for item in word_items]))
    out = [
        'File type = "ooTextFile"', 'Object class = "TextGrid"', "",
        f"xmin = {t0!r}", f"xmax = {t1!r}", "tiers? <exists>", f"size = {len(tiers)}", "item []:",
    ]
    for k, (name, items) in enumerate(tiers, 1):
        filled: list[tuple[float, float, str]] = []
        cursor = t0
        for a, b, label in items:  # Praat tiers are contiguous: fill gaps with empty intervals
            a = max(a, cursor)
            if a > cursor:
                filled.append((cursor, a, ""))
            if b > a:
                filled.append((a, b, label))
                cursor = b
        out += [
            f"    item [{k}]:", '        class = "IntervalTier"', f"        name = {_praat_string(name)}",
            f"        xmin = {t0!r}", f"        xmax = {t1!r}", f"        intervals: size = {len(filled)}",
        ]
        for j, (a, b, label) in enumerate(filled, 1):
            out += [
                f"        intervals [{j}]:", f"            xmin = {float(a)!r}", f"            xmax = {float(b)!r}",
                f"            text = {_praat_string(label)}",
            ]
    write_text_atomic(path, "\n".join(out) + "\n")

