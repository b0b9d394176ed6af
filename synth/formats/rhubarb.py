"""Rhubarb Lip Sync mouth cues: TSV and JSON.

TSV: ``time<TAB>shape``; each shape lasts until the next line; the last line only marks the end
of the recording, as Rhubarb's documentation specifies.  JSON: ``{"metadata": {...},
"mouthCues": [{"start", "end", "value"}...]}``, padded with silence to ``metadata.duration``.
Labels are Rhubarb shapes unless ``alphabet=`` says otherwise.
"""
from __future__ import annotations

from ..core.timeline import Timeline
from .common import Seg, build_timeline, fail, is_number, json_document, json_time, parse_number, truncate

NAME = "rhubarb"
#: Default label alphabet.
ALPHABET = "rhubarb"
#: Decided by content only.
SUFFIXES = ()
#: Rhubarb's shape letters (basic A-F, extended G H X), as a TSV line may write them.
SHAPES = frozenset("ABCDEFGHXabcdefghx")


def parse(text: str, *, alphabet: str | None, tier: str | None, source: str) -> Timeline:
    """Rhubarb JSON (text starting with ``{``) or TSV as a Timeline (``tier`` is unused)."""
    body = text.lstrip("\ufeff")
    alphabet = alphabet or ALPHABET
    if body.lstrip().startswith("{"):
        return _parse_json_cues(body, alphabet=alphabet, source=source)
    return _parse_tsv(body, alphabet=alphabet, source=source)


def _parse_json_cues(body: str, *, alphabet: str, source: str) -> Timeline:
    doc = json_document(body, source)
    if not isinstance(doc, dict) or not isinstance(doc.get("mouthCues"), list):
        raise fail(source, None, "is not Rhubarb JSON; expected an object with a 'mouthCues' list")
    segs = []
    for k, cue in enumerate(doc["mouthCues"]):
        where = f"mouthCues[{k}]"
        if not isinstance(cue, dict):
            raise fail(source, where, f"cue is {truncate(repr(cue))}; expected an object")
        a = json_time(cue.get("start"), source, where, "start")
        b = json_time(cue.get("end"), source, where, "end")
        value = cue.get("value")
        if not isinstance(value, str):
            raise fail(source, where, f"value is {truncate(repr(value))}; expected a shape letter A-H or X")
        segs.append(Seg(a, b, value, where))
    end_s = None
    meta = doc.get("metadata")
    if isinstance(meta, dict) and is_number(meta.get("duration")):
        end_s = json_time(meta["duration"], source, "metadata", "duration")
    return build_timeline(segs, alphabet=alphabet, source=source, end_s=end_s)


def _parse_tsv(body: str, *, alphabet: str, source: str) -> Timeline:
    rows: list[tuple[float, str, str]] = []
    for n, raw in enumerate(body.splitlines(), 1):
        line = raw.strip()
        if not line:
            continue
        fields = line.split()
        if len(fields) != 2:
            raise fail(source, f"line {n}", f"{truncate(line)!r} is not 'time<TAB>shape'")
        t_s = parse_number(fields[0], source, f"line {n}", "time")
        if rows and t_s < rows[-1][0]:
            raise fail(
                source, f"line {n}",
                f"time {fields[0]} s comes after {rows[-1][0]} s; expected lines in time order",
            )
        rows.append((t_s, fields[1], f"line {n}"))
    if not rows:
        raise fail(source, None, "is empty; expected 'time<TAB>shape' lines")
    # Each shape holds until the next line; the last line marks the end of the recording.
    segs = [
        Seg(t_s, rows[k + 1][0] if k + 1 < len(rows) else t_s, shape, where)
        for k, (t_s, shape, where) in enumerate(rows)
    ]
    return build_timeline(segs, alphabet=alphabet, source=source)
