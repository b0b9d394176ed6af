"""Read phone timelines written by other TTS engines and aligners, and write our own.

``say --timing FILE`` drives the mouth from any of these files instead of from
espeak-ng's own timing.  Every reader returns the project's frozen
:class:`~synth.core.timeline.Timeline` (phones only, ``audio=None``) whose phonemes are
ARPAbet without stress digits, or ``"sil"``.  Importing this package loads only the standard
library and :mod:`synth.core` (NumPy).

Public API
----------
``read_timing(path, *, fmt=None, alphabet=None, tier=None) -> Timeline``
    Read a file; ``fmt`` overrides format detection, ``alphabet`` the format's
    default label alphabet, ``tier`` picks a TextGrid tier.
``parse_timing(data, *, fmt=None, alphabet=None, tier=None, name="<data>")``
    The same for text or bytes already in memory.
``detect_format(path_or_text) -> str``
    One of :data:`FORMATS` (rules in :mod:`synth.formats.registry`).
``to_arpabet(label, *, alphabet) -> str`` and ``label_to_phones(label, *, alphabet)``
    Convert one label (alphabets in :mod:`synth.formats.labels`).
``write_timeline_json(path, timeline)``, ``write_textgrid(path, timeline)``,
``write_lab(path, timeline, *, units="seconds")``
    Writers (atomic: temp file in the same folder, then ``os.replace``).

Formats, one module each
------------------------
``"textgrid"`` (:mod:`~synth.formats.textgrid`)
    Praat TextGrid, long, short and chronological text forms.
``"pho"`` (:mod:`~synth.formats.pho`)
    MBROLA ``phoneme duration_ms [position_% pitch_Hz]...``.
``"lab"`` (:mod:`~synth.formats.lab`)
    HTK/HTS label files (seconds or 100 ns units, full-context, state-level, one-utterance
    MLF) and ESPS/xlabel.
``"polly"`` (:mod:`~synth.formats.polly`)
    Amazon Polly speech marks (JSON lines).
``"rhubarb"`` (:mod:`~synth.formats.rhubarb`)
    Rhubarb Lip Sync TSV and JSON.
``"json"`` (:mod:`~synth.formats.timeline_json`)
    This project's own timeline JSON (schema there).

Intervals, gaps and errors
--------------------------
Intervals must be in time order and must not overlap (overlaps under
:data:`~synth.formats.common.OVERLAP_SNAP_S`, i.e. float rounding, are snapped).  A gap longer
than :data:`~synth.formats.common.GAP_SNAP_S` is filled with silence; shorter gaps are closed.
A timeline that starts after 0 s gets leading silence from 0 s.  Adjacent silences merge;
zero-length phones are dropped.  A label that maps to several phones has its interval split
equally among them.  An unknown label raises :class:`~synth.core.errors.TimingFormatError`
naming the label and its line.  Any malformed input raises
:class:`~synth.core.errors.TimingFormatError` (a file that cannot be read raises
:class:`~synth.core.errors.InputError`).
"""
from __future__ import annotations

from .labels import ALPHABETS, label_to_phones, to_arpabet
from .lab import write_lab
from .polly import POLLY_LAST_MARK_S
from .registry import DEFAULT_ALPHABET, FORMATS, detect_format, parse_timing, read_timing
from .textgrid import write_textgrid
from .timeline_json import JSON_FORMAT_NAME, JSON_VERSION, write_timeline_json

__all__ = [
    "ALPHABETS",
    "DEFAULT_ALPHABET",
    "FORMATS",
    "JSON_FORMAT_NAME",
    "JSON_VERSION",
    "POLLY_LAST_MARK_S",
    "detect_format",
    "label_to_phones",
    "parse_timing",
    "read_timing",
    "to_arpabet",
    "write_lab",
    "write_textgrid",
    "write_timeline_json",
]
