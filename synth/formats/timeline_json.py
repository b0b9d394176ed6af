"""This project's own timeline JSON (``"musclemouth-timeline"``, version 1): reader and writer.

Schema
------
A UTF-8 JSON object::

    {
      "format": "musclemouth-timeline",   # required, exactly this string
      "version": 1,                       # required, integer; only 1 exists
      "duration_s": 1.23,                 # optional; the reader pads silence up to it
      "phones": [                         # required, time-ordered, non-empty
        {"phoneme": "HH",                 # required: ARPAbet without stress, or "sil"
         "start_s": 0.0, "end_s": 0.08,   # required: seconds, start_s <= end_s
         "stress": null,                  # optional: 0, 1, 2 (vowels) or null
         "word": "hello"},                # optional: string or null
        ...
      ]
    }

Readers ignore keys they do not know.  ``phoneme`` is read with the chosen alphabet (ARPAbet by
default, which also accepts stress digits; IPA when a label holds a non-ASCII character).
"""
from __future__ import annotations

import json

from ..core.fileio import write_text_atomic
from ..core.timeline import Timeline
from .common import PathLike, Seg, build_timeline, check_timeline, fail, json_document, json_time
from .common import resolve_alphabet, truncate

__all__ = ["JSON_FORMAT_NAME", "JSON_VERSION", "write_timeline_json"]

NAME = "json"
#: Default label alphabet (IPA instead when a label holds a non-ASCII character).
ALPHABET = "arpabet"
#: Decided by content only.
SUFFIXES = ()

JSON_FORMAT_NAME = "musclemouth-timeline"
JSON_VERSION = 1


def parse(text: str, *, alphabet: str | None, tier: str | None, source: str) -> Timeline:
    """A musclemouth-timeline document as a Timeline (``tier`` is unused)."""
    doc = json_document(text.lstrip("\ufeff"), source)
    if not isinstance(doc, dict):
        raise fail(source, None, f"holds a JSON {type(doc).__name__}; expected a {JSON_FORMAT_NAME} object")
    if doc.get("format") != JSON_FORMAT_NAME:
        raise fail(source, None, f"format is {truncate(repr(doc.get('format')))}; expected {JSON_FORMAT_NAME!r}")
    version = doc.get("version")
    if not isinstance(version, int) or isinstance(version, bool) or version != JSON_VERSION:
        raise fail(source, None, f"version is {truncate(repr(version))}; expected {JSON_VERSION}")
    phones = doc.get("phones")
    if not isinstance(phones, list):
        raise fail(source, None, f"'phones' is {truncate(repr(phones))}; expected a list")
    segs = []
    for k, item in enumerate(phones):
        where = f"phones[{k}]"
        if not isinstance(item, dict):
            raise fail(source, where, f"is {truncate(repr(item))}; expected an object")
        label = item.get("phoneme")
        if not isinstance(label, str):
            raise fail(source, where, f"phoneme is {truncate(repr(label))}; expected a string")
        a = json_time(item.get("start_s"), source, where, "start_s")
        b = json_time(item.get("end_s"), source, where, "end_s")
        stress = item.get("stress")
        if stress is not None and (not isinstance(stress, int) or isinstance(stress, bool) or stress not in (0, 1, 2)):
            raise fail(source, where, f"stress is {truncate(repr(stress))}; expected 0, 1, 2 or null")
        word = item.get("word")
        if word is not None and not isinstance(word, str):
            raise fail(source, where, f"word is {truncate(repr(word))}; expected a string or null")
        segs.append(Seg(a, b, label, where, word=word, stress=stress))
    end_s = None
    if doc.get("duration_s") is not None:
        end_s = json_time(doc.get("duration_s"), source, "duration_s", "duration_s")
    alphabet = resolve_alphabet(alphabet, ALPHABET, [s.label for s in segs])
    return build_timeline(segs, alphabet=alphabet, source=source, end_s=end_s)


def write_timeline_json(path: PathLike, timeline: Timeline) -> None:
    """Write ``timeline``'s phones as musclemouth-timeline JSON (schema in the module docstring).

    Parameters
    ----------
    path : str or os.PathLike
        Output file; replaced atomically.
    timeline : Timeline
        The phones to write (audio is not stored).

    Raises
    ------
    OutputError
        If the file cannot be written (no partial file is left behind).
    """
    timeline = check_timeline(timeline)

    def dump(value: object) -> str:
        return json.dumps(value, ensure_ascii=False, allow_nan=False)

    phones = ",\n".join(
        "    " + dump({
            "phoneme": p.phoneme, "start_s": float(p.start_s), "end_s": float(p.end_s),
            "stress": None if p.stress is None else int(p.stress), "word": p.word,
        })
        for p in timeline.phones
    )
    text = (
        "{\n"
        f'  "format": {dump(JSON_FORMAT_NAME)},\n'
        f'  "version": {JSON_VERSION},\n'
        f'  "duration_s": {dump(float(timeline.phones[-1].end_s))},\n'
        f'  "phones": [\n{phones}\n  ]\n'
        "}\n"
    )
    write_text_atomic(path, text)

