"""Amazon Polly speech marks: JSON objects, one per line (also accepted: a JSON array of them, or
several on one line).

``viseme`` marks give the phones, each lasting until the next viseme mark; the last lasts
:data:`POLLY_LAST_MARK_S`.  ``word`` marks give :attr:`Phone.word` (the word whose mark is the
latest at or before the viseme).  Polly's ``start``/``end`` fields are byte offsets into the
input text, not times, so they are ignored.  Labels are Polly visemes unless ``alphabet=`` says
otherwise.
"""
from __future__ import annotations

from bisect import bisect_right

from ..core.timeline import Timeline
from .common import OVERLAP_SNAP_S, Seg, build_timeline, fail, json_document, json_time, json_values, truncate

__all__ = ["POLLY_LAST_MARK_S"]

NAME = "polly"
#: Default label alphabet.
ALPHABET = "polly"
#: Decided by content only.
SUFFIXES = ()

#: Duration given to the last Polly viseme, which has no successor to end it.
#: Polly's own "Mary had a little lamb" example has visemes 40-110 ms apart; 100 ms
#: is a typical phone and the mark is usually the closing "sil" anyway.
POLLY_LAST_MARK_S = 0.100


def parse(text: str, *, alphabet: str | None, tier: str | None, source: str) -> Timeline:
    """Polly speech marks' visemes as a Timeline, with the words (``tier`` is unused)."""
    body = text.lstrip("\ufeff")
    if body.lstrip().startswith("["):
        doc = json_document(body, source)
        if not isinstance(doc, list):
            raise fail(source, None, "is not a list of speech marks")
        marks = [(m, f"mark {k + 1}") for k, m in enumerate(doc)]
    else:
        marks = [(value, f"line {line}") for value, line in json_values(body, source)]
    visemes: list[tuple[float, str, str]] = []
    words: list[tuple[float, str]] = []
    for mark, where in marks:
        if not isinstance(mark, dict):
            raise fail(source, where, f"speech mark is {truncate(repr(mark))}; expected a JSON object")
        kind = mark.get("type")
        if not isinstance(kind, str):
            raise fail(source, where, f"speech mark type is {truncate(repr(kind))}; expected a string")
        if kind not in ("viseme", "word"):
            continue
        t_s = json_time(mark.get("time"), source, where, "mark time (ms)", 1000.0)
        value = mark.get("value")
        if not isinstance(value, str):
            raise fail(source, where, f"{kind} mark value is {truncate(repr(value))}; expected a string")
        if kind == "viseme":
            if visemes and t_s < visemes[-1][0]:
                raise fail(
                    source, where,
                    f"viseme at {t_s * 1e3:g} ms comes after one at {visemes[-1][0] * 1e3:g} ms; "
                    "expected marks in time order",
                )
            visemes.append((t_s, value, where))
        else:
            if words and t_s < words[-1][0]:
                raise fail(source, where, f"word mark at {t_s * 1e3:g} ms is out of time order")
            words.append((t_s, value))
    if not visemes:
        raise fail(source, None, "holds no viseme marks; expected Polly speech marks of type 'viseme'")
    word_times = [w[0] for w in words]
    segs = []
    for k, (t_s, value, where) in enumerate(visemes):
        end = visemes[k + 1][0] if k + 1 < len(visemes) else t_s + POLLY_LAST_MARK_S
        i = bisect_right(word_times, t_s + OVERLAP_SNAP_S) - 1
        segs.append(Seg(t_s, end, value, where, word=words[i][1] if i >= 0 else None))
    return build_timeline(segs, alphabet=alphabet or ALPHABET, source=source)

