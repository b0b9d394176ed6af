"""MBROLA .pho: ``phoneme duration_ms [position_% pitch_Hz]...`` per line.

``;`` starts a comment; ``;; T=ratio`` scales the durations that follow (MBROLA's time-ratio
command); a line holding only ``#`` is MBROLA's flush command and has no duration.  Pitch points
are checked but not kept (the timeline has no pitch).  Labels are SAMPA (MBROLA's us1/en1
symbols) unless ``alphabet=`` says otherwise.
"""
from __future__ import annotations

import re

from ..core.timeline import Timeline
from .common import Seg, build_timeline, fail, parse_number, truncate

NAME = "pho"
#: Default label alphabet.
ALPHABET = "sampa"
#: Extensions (lower case) that decide the format when the content does not.
SUFFIXES = (".pho",)

_PHO_TIME_RATIO = re.compile(r";;\s*T\s*=\s*(\S+)")


def parse(text: str, *, alphabet: str | None, tier: str | None, source: str) -> Timeline:
    """A .pho file's phonemes, laid end to end from 0 s (``tier`` is unused)."""
    t_s, ratio = 0.0, 1.0
    segs: list[Seg] = []
    for n, raw in enumerate(text.splitlines(), 1):
        line = raw.strip()
        if line.startswith(";"):
            m = _PHO_TIME_RATIO.match(line)
            if m:
                ratio = parse_number(m.group(1), source, f"line {n}", "time ratio T=")
                if ratio <= 0:
                    raise fail(source, f"line {n}", f"time ratio T={m.group(1)}; expected a positive number")
            continue
        line = line.split(";", 1)[0].strip()
        if not line or line == "#":
            continue
        fields = line.split()
        if len(fields) < 2:
            raise fail(
                source, f"line {n}",
                f"{truncate(line)!r} has no duration; expected 'phoneme duration_ms [position_% pitch_Hz]...'",
            )
        duration_ms = parse_number(fields[1], source, f"line {n}", "duration")
        if duration_ms < 0:
            raise fail(source, f"line {n}", f"duration {fields[1]} ms is negative; expected >= 0")
        pitch = fields[2:]
        if len(pitch) % 2:
            raise fail(
                source, f"line {n}",
                f"pitch points {' '.join(pitch)!r} are not (position_%, pitch_Hz) pairs; expected an even count",
            )
        for k in range(0, len(pitch), 2):
            parse_number(pitch[k], source, f"line {n}", "pitch-point position")
            parse_number(pitch[k + 1], source, f"line {n}", "pitch-point frequency")
        d_s = duration_ms / 1000.0 * ratio
        segs.append(Seg(t_s, t_s + d_s, fields[0], f"line {n}"))
        t_s += d_s
    if not segs:
        raise fail(source, None, "holds no phoneme lines; expected 'phoneme duration_ms ...' lines")
    return build_timeline(segs, alphabet=alphabet or ALPHABET, source=source)

