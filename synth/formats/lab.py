"""HTK/HTS/ESPS label files (``.lab``, ``.htk``, an HTK ``.mlf`` of one utterance): reader and
writer.

HTK: ``start end label [score ...]``.  Times are in 100 ns units when every time is written as an
integer and the largest one exceeds 1000, or when any exceeds 1e5; otherwise in seconds.  (No
speech file in seconds has integer-only stamps past 1000 s, and 1000 x 100 ns = 0.1 ms is no
utterance; 1e5 s would be 28 hours.)  HTS full-context labels (``x^x-sil+hh=iy@...``) and
triphones (``sil-hh+iy``) give their centre phone; state-level files (labels ending ``[2]`` ..
``[6]``) have consecutive states of one label merged into one phone.  An HTK master label file
(``#!MLF!#``) holding exactly one utterance is read too.  ESPS/xlabel (header, a ``#`` line,
then ``end_time colour label``) is supported; each segment starts where the previous one ended.
A ``.lab`` holding only a transcript (as MFA corpora keep next to the audio) raises
:class:`~synth.core.errors.TimingFormatError` saying so.  Labels are ARPAbet unless one holds a
non-ASCII character (then IPA).
"""
from __future__ import annotations

import logging
import math
import re

from ..core.errors import InputError
from ..core.fileio import write_text_atomic
from ..core.timeline import Timeline
from .common import GAP_SNAP_S, NUMBER, PathLike, Seg, arpabet_label, build_timeline, check_timeline
from .common import fail, parse_number, resolve_alphabet, truncate

__all__ = ["write_lab"]

logger = logging.getLogger(__name__)

NAME = "lab"
#: Default label alphabet (IPA instead when a label holds a non-ASCII character).
ALPHABET = "arpabet"
#: Extensions (lower case) that decide the format when the content does not.
SUFFIXES = (".lab", ".htk", ".mlf")

#: HTK label files count time in 100 ns units.
_HTK_UNITS_PER_S = 10_000_000
_INTEGER = re.compile(r"[-+]?\d+")

_STATE_SUFFIX = re.compile(r"(.*)\[(\d+)\]")
_FULL_CONTEXT = re.compile(r"[^-+]*-([^-+]+)\+")
_LEFT_BIPHONE = re.compile(r"[A-Za-z]\w*-([A-Za-z]\w*)")
_RIGHT_BIPHONE = re.compile(r"([A-Za-z]\w*)\+[A-Za-z]\w*")


def _centre_phone(label: str, alphabet: str) -> str:
    m = _FULL_CONTEXT.match(label)
    if m:
        return m.group(1)
    if alphabet == "arpabet":
        m = _LEFT_BIPHONE.fullmatch(label) or _RIGHT_BIPHONE.fullmatch(label)
        if m:
            return m.group(1)
    return label


def _mlf_single(lines: list[tuple[int, str]], source: str) -> list[tuple[int, str]]:
    utterances: list[list[tuple[int, str]]] = []
    current: list[tuple[int, str]] | None = None
    for n, line in lines[1:]:
        if line.startswith('"'):
            if "=>" in line:
                raise fail(source, f"line {n}", "MLF refers to another file ('=>'); expected labels inline")
            current = []
            utterances.append(current)
        elif line == ".":
            current = None
        elif current is None:
            raise fail(source, f"line {n}", f"{truncate(line)!r} is outside an utterance; expected a quoted file name first")
        else:
            current.append((n, line))
    if len(utterances) != 1:
        raise fail(source, None, f"HTK MLF holds {len(utterances)} utterances; expected exactly one")
    return utterances[0]


def parse(text: str, *, alphabet: str | None, tier: str | None, source: str) -> Timeline:
    """An HTK/HTS label file (or an ESPS one, or an MLF of one utterance) as a Timeline
    (``tier`` is unused)."""
    lines = [(n, raw.strip()) for n, raw in enumerate(text.lstrip("\ufeff").splitlines(), 1) if raw.strip()]
    if not lines:
        raise fail(source, None, "is empty; expected 'start end label' lines")
    if lines[0][1].startswith("#!MLF!#"):
        lines = _mlf_single(lines, source)
    hash_at = next((k for k, (_, line) in enumerate(lines) if line == "#"), None)
    if hash_at is not None:
        # ESPS/xlabel: the header before the "#" line holds no timing.
        return _parse_esps(lines[hash_at + 1 :], alphabet=alphabet, source=source)

    rows: list[tuple[int, str, str, str]] = []
    bad: tuple[int, str] | None = None
    for n, line in lines:
        if line == "///":  # HTK multi-level labels: keep the first level
            break
        fields = line.split()
        if len(fields) >= 2 and NUMBER.fullmatch(fields[0]) and NUMBER.fullmatch(fields[1]):
            rows.append((n, fields[0], fields[1], fields[2] if len(fields) > 2 else ""))
        elif bad is None:
            bad = (n, line)
    if not rows and bad is not None and not any(c.isdigit() for c in bad[1]):
        raise fail(
            source, f"line {bad[0]}",
            f"holds no times, only text ({truncate(bad[1])!r}); this looks like a transcript "
            "(as MFA corpora keep next to the audio), not a timing file; expected 'start end label' lines",
        )
    if bad is not None:
        raise fail(source, f"line {bad[0]}", f"{truncate(bad[1])!r} is not 'start end label'")
    if not rows:  # only a "///" line
        raise fail(source, None, "holds no 'start end label' lines")

    times = [float(t) for _, a, b, _ in rows for t in (a, b)]
    if not all(math.isfinite(t) for t in times):
        bad = next(r for r in rows if not all(math.isfinite(float(t)) for t in r[1:3]))
        raise fail(source, f"line {bad[0]}", f"times {bad[1]} {bad[2]} are not finite; expected finite numbers")
    integers = all(_INTEGER.fullmatch(t) for _, a, b, _ in rows for t in (a, b))
    largest = max(abs(t) for t in times)
    htk_units = (integers and largest > 1000) or largest > 1e5
    # Divide (not multiply by 1e-7) so that 30750000 reads as exactly 3.075.
    divisor = _HTK_UNITS_PER_S if htk_units else 1.0
    logger.debug("%s: times read in %s", source, "100 ns units" if htk_units else "seconds")

    labels = [label for _, _, _, label in rows]
    alphabet = resolve_alphabet(alphabet, ALPHABET, labels)

    # Merge consecutive states of one (full-context) label: "...[2]" .. "...[6]".
    merged: list[list] = []  # [line, start, end, base, state]
    for n, a, b, label in rows:
        start, end = float(a) / divisor, float(b) / divisor
        m = _STATE_SUFFIX.fullmatch(label)
        base, state = (m.group(1), int(m.group(2))) if m else (label, None)
        last = merged[-1] if merged else None
        if (
            state is not None and last is not None and last[4] is not None and last[3] == base
            and state > last[4] and abs(start - last[2]) <= GAP_SNAP_S
        ):
            last[2], last[4] = end, state
        else:
            merged.append([n, start, end, base, state])
    segs = [Seg(a, b, _centre_phone(base, alphabet), f"line {n}") for n, a, b, base, _ in merged]
    return build_timeline(segs, alphabet=alphabet, source=source)


def _parse_esps(body: list[tuple[int, str]], *, alphabet: str | None, source: str) -> Timeline:
    segs: list[Seg] = []
    start = 0.0
    for n, line in body:
        fields = line.split(None, 2)
        if len(fields) < 2 or not NUMBER.fullmatch(fields[0]) or not NUMBER.fullmatch(fields[1]):
            raise fail(source, f"line {n}", f"{truncate(line)!r} is not ESPS 'end_time colour label'")
        end = parse_number(fields[0], source, f"line {n}", "end time")
        label = fields[2].split(";", 1)[0].strip() if len(fields) > 2 else ""
        segs.append(Seg(start, end, label, f"line {n}"))
        start = end
    if not segs:
        raise fail(source, None, "ESPS label file has no segments after its '#' line")
    alphabet = resolve_alphabet(alphabet, ALPHABET, [s.label for s in segs])
    return build_timeline(segs, alphabet=alphabet, source=source)


def write_lab(path: PathLike, timeline: Timeline, *, units: str = "seconds") -> None:
    """Write ``timeline`` as an HTK-style ``start end label`` file.

    Parameters
    ----------
    path : str or os.PathLike
        Output file; replaced atomically.
    timeline : Timeline
        Phones to write; labels are ARPAbet with stress digits, ``sil`` for silence.
    units : {"seconds", "htk"}
        ``"seconds"`` writes 7 decimals (100 ns resolution); ``"htk"`` writes
        integers in 100 ns units (HTK's convention).  Timelines shorter than 0.1 ms
        written in HTK units read back as seconds (see the unit rule).

    Raises
    ------
    InputError
        If ``units`` is unknown.
    OutputError
        If the file cannot be written.
    """
    timeline = check_timeline(timeline)
    if units not in ("seconds", "htk"):
        raise InputError(f"units {units!r} is unknown; expected 'seconds' or 'htk'")

    def fmt(t: float) -> str:
        return str(int(round(t * _HTK_UNITS_PER_S))) if units == "htk" else f"{t:.7f}"

    lines = [f"{fmt(p.start_s)} {fmt(p.end_s)} {arpabet_label(p)}" for p in timeline.phones]
    write_text_atomic(path, "\n".join(lines) + "\n")
