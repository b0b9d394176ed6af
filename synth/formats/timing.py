"""Read phone timelines written by other TTS engines and aligners.

``say --timing FILE`` drives the mouth from any of these files instead of from
espeak-ng's own timing.  Every reader returns the project's frozen
:class:`~synth.core.timeline.Timeline` (phones only, ``audio=None``) whose phonemes are
ARPAbet without stress digits, or ``"sil"``.

Public API
----------
``read_timing(path, *, fmt=None, alphabet=None, tier=None) -> Timeline``
    Read a file; ``fmt`` overrides format detection, ``alphabet`` the format's
    default label alphabet, ``tier`` picks a TextGrid tier.
``parse_timing(data, *, fmt=None, alphabet=None, tier=None, name="<data>")``
    The same for text or bytes already in memory.
``detect_format(path_or_text) -> str``
    One of :data:`FORMATS`.
``to_arpabet(label, *, alphabet) -> str`` and ``label_to_phones(label, *, alphabet)``
    Convert one label.
``write_timeline_json(path, timeline)``, ``write_textgrid(path, timeline)``,
``write_lab(path, timeline, *, units="seconds")``
    Writers (atomic: temp file in the same folder, then ``os.replace``).

Formats
-------
``"textgrid"``
    Praat TextGrid, long ("normal") and short text forms, and the chronological
    text form; UTF-8 with or without BOM, UTF-16 with BOM (Praat writes it when a
    label is not Latin-1), UTF-16 without BOM (guessed from NUL bytes) and
    Latin-1.  The phone tier is ``tier=NAME`` if given, else the interval tier
    named ``phones`` (then, case-insensitively, ``phone``, ``phonemes``,
    ``phoneme``, ``segments``, or MFA's multi-speaker ``"<speaker> - phones"``),
    else the only interval tier; otherwise the error lists the tier names.  A
    ``words`` tier (or ``"<speaker> - words"``) fills :attr:`Phone.word` by the
    word interval holding each phone's midpoint.  Point tiers are skipped.  The
    timeline is padded with silence to the tier's ``xmax``.  Binary TextGrids are
    refused.
``"pho"``
    MBROLA: ``phoneme duration_ms [position_% pitch_Hz]...`` per line; ``;``
    starts a comment; ``;; T=ratio`` scales the durations that follow (MBROLA's
    time-ratio command); a line holding only ``#`` is MBROLA's flush command and
    has no duration.  Pitch points are checked but not kept (the timeline has no
    pitch).
``"lab"``
    HTK/ESPS label files.  HTK: ``start end label [score ...]``.  Times are in
    100 ns units when every time is written as an integer and the largest one
    exceeds 1000, or when any exceeds 1e5; otherwise in seconds.  (No speech file
    in seconds has integer-only stamps past 1000 s, and 1000 x 100 ns = 0.1 ms
    is no utterance; 1e5 s would be 28 hours.)  HTS full-context labels
    (``x^x-sil+hh=iy@...``) and triphones (``sil-hh+iy``) give their centre
    phone; state-level files (labels ending ``[2]`` .. ``[6]``) have consecutive
    states of one label merged into one phone.  An HTK master label file
    (``#!MLF!#``) holding exactly one utterance is read too.  ESPS/xlabel
    (header, a ``#`` line, then ``end_time colour label``) is supported; each
    segment starts where the previous one ended.  A ``.lab`` holding only a
    transcript (as MFA corpora keep next to the audio) raises
    :class:`~synth.core.errors.TimingFormatError` saying so.
``"polly"``
    Amazon Polly speech marks: JSON objects, one per line (also accepted: a
    JSON array of them, or several on one line).  ``viseme`` marks give the
    phones, each lasting until the next viseme mark; the last lasts
    :data:`POLLY_LAST_MARK_S`.  ``word`` marks give :attr:`Phone.word` (the word
    whose mark is the latest at or before the viseme).  Polly's ``start``/``end``
    fields are byte offsets into the input text, not times, so they are ignored.
``"rhubarb"``
    Rhubarb Lip Sync TSV (``time<TAB>shape``; each shape lasts until the next
    line; the last line only marks the end of the recording, as Rhubarb's
    documentation specifies) and JSON (``{"metadata": {...}, "mouthCues":
    [{"start", "end", "value"}...]}``, padded with silence to
    ``metadata.duration``).
``"json"``
    This project's own timeline JSON (schema below).

Format detection (:func:`detect_format`)
----------------------------------------
Content first, extension second.  Content rules, in order:

1. ``File type = "ooTextFile"`` / ``"ooBinaryFile"`` or the chronological
   header -> ``textgrid``.
2. Text starting with ``{`` or ``[``: an object with ``mouthCues`` ->
   ``rhubarb``; an object with ``"format": "musclemouth-timeline"`` or a
   ``phones`` list -> ``json``; objects (one per line, or an array) with ``time``
   and ``type`` -> ``polly``.
3. Line by line (blank and ``;`` comment lines ignored): ``#!MLF!#`` first, or an
   ESPS ``#`` line followed by ``time colour label`` lines -> ``lab``; otherwise
   when every line is ``number shape`` with a shape in A-H/X -> ``rhubarb``;
   every line starts with two numbers -> ``lab``; every line is ``name number
   [number number]...`` -> ``pho``.

When the content is inconclusive the extension decides: ``.TextGrid`` ->
textgrid, ``.pho`` -> pho, ``.lab``/``.htk``/``.mlf`` -> lab.  ``.json``,
``.marks``, ``.jsonl``, ``.txt`` and ``.tsv`` are decided by content only.

Alphabets (:data:`ALPHABETS`)
-----------------------------
Defaults: ARPAbet for TextGrid, .lab and JSON (but IPA when some label of the
file holds a non-ASCII character, as MFA's IPA models write ``ɑ``, ``ɹ``,
``ʃ``); SAMPA for .pho (MBROLA us1/en1 symbols); Polly visemes for Polly;
Rhubarb shapes for Rhubarb.  ``alphabet=`` overrides any of these.

* ``arpabet``: the 39 CMUdict phonemes, any case, optional stress digit 0-2
  (kept as :attr:`Phone.stress` on vowels), several phones separated by
  spaces; plus TIMIT/Festival extras: ``ax ax-h axh``->AH, ``axr``->ER,
  ``ix``->IH, ``ux``->UW, ``dx``->T, ``nx``->N, ``el``->AH L, ``em``->AH M,
  ``en``->AH N, ``eng``->NG, ``hv``->HH, ``q``->T, stop closures
  ``bcl dcl gcl pcl tcl kcl``->B D G P T K, ``pau h# epi``->sil.
* ``ipa``: :data:`_IPA_TABLE`.  Labels are NFC-normalised and read greedily,
  longest symbol first, so ``tʃ``/``t͡ʃ``/``ʧ`` are CH, ``aɪ``/``aj`` AY and
  ``aɪɚ`` AY ER.  Stress marks ``ˈ ˌ '`` set the stress of the next vowel;
  length marks, tie bars, combining diacritics (syllabic, dental, nasal...)
  and modifier letters (``ʰ ʲ ʷ``) are dropped, so MFA's ``tʲ`` is T and
  ``ɫ`` is L.
* ``sampa``: :data:`_SAMPA_TABLE` (SAMPA/X-SAMPA as MBROLA's us1 and en1 use
  it).  Mind the clashes with ARPAbet: ``S T D Z N`` are SH TH DH ZH NG here.
  ``"`` and ``%`` are primary and secondary stress; ``:`` length marks,
  ``=`` syllabic marks and X-SAMPA ``_x`` diacritics are dropped.
* ``espeak``: :data:`_ESPEAK_TABLE`, espeak-ng's en-us phoneme mnemonics
  (``a#``, ``0``, ``3:``, ``aI``, ``tS``, ``A@`` -> AA R, ``aI3`` -> AY ER...);
  ``'`` and ``,`` are primary and secondary stress.
* ``polly``: :data:`_POLLY_TABLE`, one representative phoneme per Polly viseme:
  p->P t->T S->SH T->TH f->F k->K i->IY r->R s->S u->UW @->AH a->AA e->EY
  E->EH o->OW O->AO l->L sil->sil.  Polly's en-US table puts eɪ (face) in
  ``e`` and ɛ (dress) with ɝ (nurse) in ``E``, hence EY and EH; ``l`` is its
  own viseme there.
* ``rhubarb``: :data:`_RHUBARB_TABLE`, one representative phoneme per shape
  (any case): A->P B->S C->EH D->AA E->AO F->UW G->F H->L X->sil.

A label that maps to several phones has its interval split equally among them.
``sil sp spn pau _ # h# <sil> <sp> <eps>`` (any case), runs of ``_`` and empty
labels are silence, in every alphabet.  An unknown label raises
:class:`~synth.core.errors.TimingFormatError` naming the label and its line.

Intervals, gaps and errors
--------------------------
Intervals must be in time order and must not overlap (overlaps under
:data:`_OVERLAP_SNAP_S`, i.e. float rounding, are snapped).  A gap longer than
:data:`_GAP_SNAP_S` is filled with silence; shorter gaps are closed.  A timeline
that starts after 0 s gets leading silence from 0 s.  Adjacent silences merge;
zero-length phones are dropped.  Any malformed input raises
:class:`~synth.core.errors.TimingFormatError` (a file that cannot be read raises
:class:`~synth.core.errors.InputError`).

Timeline JSON schema (``"musclemouth-timeline"``, version 1)
------------------------------------------------------------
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

Readers ignore keys they do not know.  ``phoneme`` is read with the chosen
alphabet (ARPAbet by default, which also accepts stress digits).
"""
from __future__ import annotations

import json
import logging
import math
import os
import re
import unicodedata
from bisect import bisect_right
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator, Sequence, Union

from ..core.fileio import write_text_atomic
from ..core.errors import InputError, SynthError, TimingFormatError
from ..core.timeline import ARPABET, SILENCE, VOWELS, Phone, Timeline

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

logger = logging.getLogger(__name__)

PathLike = Union[str, os.PathLike]

#: Format names accepted by ``fmt=`` and returned by :func:`detect_format`.
FORMATS = ("textgrid", "pho", "lab", "polly", "rhubarb", "json")
#: Label alphabets accepted by ``alphabet=``.
ALPHABETS = ("arpabet", "ipa", "sampa", "espeak", "polly", "rhubarb")
#: The alphabet each format's labels are read in unless ``alphabet=`` says otherwise.
DEFAULT_ALPHABET = {
    "textgrid": "arpabet",
    "pho": "sampa",
    "lab": "arpabet",
    "json": "arpabet",
    "polly": "polly",
    "rhubarb": "rhubarb",
}
JSON_FORMAT_NAME = "musclemouth-timeline"
JSON_VERSION = 1

#: Duration given to the last Polly viseme, which has no successor to end it.
#: Polly's own "Mary had a little lamb" example has visemes 40-110 ms apart; 100 ms
#: is a typical phone and the mark is usually the closing "sil" anyway.
POLLY_LAST_MARK_S = 0.100

#: Gaps shorter than this are rounding in the writer, not pauses: 1 ms is 1/40 of a
#: 25 fps video frame, so no mouth movement could show in it.
_GAP_SNAP_S = 1e-3
#: Overlaps up to this are float rounding (TextGrids print ~15 digits); longer ones
#: are errors.
_OVERLAP_SNAP_S = 1e-6
#: Phones shorter than this are dropped (Rhubarb's end-of-recording line, empty
#: Praat intervals).
_MIN_DURATION_S = 1e-9
#: HTK label files count time in 100 ns units.
_HTK_UNITS_PER_S = 10_000_000
#: Refuse larger files: an hour of speech is ~40 000 phones, well under 5 MB in
#: any of these formats.
_MAX_FILE_BYTES = 64 * 1024 * 1024

_EXTENSIONS = {
    ".textgrid": "textgrid",
    ".pho": "pho",
    ".lab": "lab",
    ".htk": "lab",
    ".mlf": "lab",
}

_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
_INTEGER = re.compile(r"[-+]?\d+")

_SILENCE_LABELS = frozenset(
    ("", "sil", "sp", "spn", "pau", "_", "#", "h#", "<sil>", "<sp>", "<eps>")
)
_UNDERSCORES = re.compile(r"_+[:!]*")

# ---------------------------------------------------------------------------
# Alphabet tables.  Values are ARPAbet phones (space-separated when one symbol
# stands for several); "sil" is silence.
# ---------------------------------------------------------------------------

_ARPABET_EXTRA = {
    "AX": "AH", "AXH": "AH", "AX-H": "AH", "AXR": "ER", "IX": "IH", "UX": "UW",
    "DX": "T", "NX": "N", "EL": "AH L", "EM": "AH M", "EN": "AH N", "ENG": "NG",
    "HV": "HH", "Q": "T",
    "BCL": "B", "DCL": "D", "GCL": "G", "PCL": "P", "TCL": "T", "KCL": "K",
    "PAU": "sil", "H#": "sil", "EPI": "sil", "SIL": "sil", "SP": "sil", "SPN": "sil",
}

#: IPA symbols (after dropping diacritics, length marks and modifier letters).
#: Covers General American and RP English as MFA, espeak-ng and Polly write it,
#: plus near neighbours mapped to the closest English phoneme by mouth shape
#: (e.g. the trill r -> R, the rounded front vowel y -> UW).
_IPA_TABLE = {
    # vowels
    "i": "IY", "ɪ": "IH", "ᵻ": "IH", "ɨ": "IH", "e": "EY", "ɛ": "EH", "æ": "AE",
    "a": "AA", "ɑ": "AA", "ɒ": "AA", "ɐ": "AH", "ʌ": "AH", "ə": "AH", "ɘ": "AH",
    "ɜ": "ER", "ɝ": "ER", "ɚ": "ER", "ɜ˞": "ER", "ə˞": "ER", "ɔ": "AO", "o": "OW",
    "ʊ": "UH", "u": "UW", "ʉ": "UW", "ɯ": "UW", "ɵ": "UH", "y": "UW", "ʏ": "UH",
    "ø": "OW", "œ": "EH",
    # diphthongs (IPA and MFA's glide spellings)
    "aɪ": "AY", "aj": "AY", "ai": "AY", "ɑɪ": "AY", "aʊ": "AW", "aw": "AW", "au": "AW",
    "eɪ": "EY", "ej": "EY", "ei": "EY", "oʊ": "OW", "ow": "OW", "ou": "OW",
    "əʊ": "OW", "əw": "OW", "ɔɪ": "OY", "ɔj": "OY", "oɪ": "OY", "oj": "OY", "ɔi": "OY",
    # consonants
    "p": "P", "b": "B", "t": "T", "d": "D", "k": "K", "g": "G", "ɡ": "G",
    "f": "F", "v": "V", "θ": "TH", "ð": "DH", "s": "S", "z": "Z", "ʃ": "SH",
    "ʒ": "ZH", "h": "HH", "ɦ": "HH", "ç": "HH", "x": "K", "χ": "K", "ɣ": "G",
    "m": "M", "ɱ": "M", "n": "N", "ɲ": "N", "ŋ": "NG", "l": "L", "ɫ": "L",
    "ɬ": "L", "ʎ": "L", "ɹ": "R", "r": "R", "ɻ": "R", "ʁ": "R", "ʀ": "R",
    "ɾ": "T", "w": "W", "ʍ": "W", "j": "Y", "ʝ": "Y", "c": "K", "ɟ": "G",
    "ʔ": "T", "β": "B", "ɸ": "F", "ʋ": "V", "ɕ": "SH", "ʑ": "ZH", "ʂ": "SH",
    "ʐ": "ZH",
    # affricates
    "tʃ": "CH", "ʧ": "CH", "dʒ": "JH", "ʤ": "JH",
}

#: SAMPA / X-SAMPA symbols as MBROLA's English voices (us1, en1) use them.
_SAMPA_TABLE = {
    # consonants
    "p": "P", "b": "B", "t": "T", "d": "D", "k": "K", "g": "G", "f": "F", "v": "V",
    "T": "TH", "D": "DH", "s": "S", "z": "Z", "S": "SH", "Z": "ZH", "h": "HH",
    "x": "K", "C": "HH", "m": "M", "n": "N", "N": "NG", "l": "L", "5": "L",
    "r": "R", "r\\": "R", "R": "R", "w": "W", "W": "W", "j": "Y", "4": "T",
    "?": "T", "tS": "CH", "dZ": "JH",
    # syllabic consonants (the "=" is SAMPA's syllabicity mark)
    "r=": "ER", "l=": "L", "n=": "N", "m=": "M",
    # vowels
    "i": "IY", "I": "IH", "1": "IH", "e": "EH", "E": "EH", "{": "AE", "a": "AA",
    "A": "AA", "Q": "AA", "V": "AH", "@": "AH", "6": "AH", "3": "ER", "3`": "ER",
    "@`": "ER", "O": "AO", "o": "OW", "U": "UH", "u": "UW", "}": "UW",
    # diphthongs
    "eI": "EY", "aI": "AY", "OI": "OY", "@U": "OW", "oU": "OW", "aU": "AW",
    "I@": "IH AH", "e@": "EH AH", "E@": "EH AH", "U@": "UH AH",
}

#: espeak-ng phoneme mnemonics, en-us (en-gb extras included where they do not
#: clash).  Collected from espeak-ng's en-us phoneme output for ~6000 CMUdict
#: words; the r-coloured vowels of en-us carry their r (A@ = "car" = AA R).
_ESPEAK_TABLE = {
    # consonants
    "p": "P", "b": "B", "t": "T", "d": "D", "k": "K", "g": "G", "f": "F", "v": "V",
    "T": "TH", "D": "DH", "s": "S", "z": "Z", "S": "SH", "Z": "ZH", "h": "HH",
    "m": "M", "n": "N", "N": "NG", "l": "L", "r": "R", "w": "W", "j": "Y",
    "tS": "CH", "dZ": "JH", "x": "K", "C": "HH", "?": "T", "W": "W", "l/": "L",
    "t#": "T", "t2": "T", "d#": "D", "z#": "Z", "r-": "R", "n-": "N", "m-": "M",
    "l-": "L",
    # vowels
    "a": "AE", "aa": "AE", "a#": "AH", "A": "AA", "A:": "AA", "A@": "AA R",
    "0": "AA", "O": "AO", "O:": "AO", "O2": "AO", "O@": "AO R", "o@": "AO R",
    "o": "OW", "oU": "OW", "@U": "OW", "OI": "OY", "U": "UH", "u": "UW", "u:": "UW",
    "U@": "UH R", "V": "AH", "@": "AH", "@2": "AH", "@5": "AH", "@-": "AH",
    "@L": "AH L", "3": "ER", "3:": "ER", "E": "EH", "e": "EH", "e@": "EH R",
    "eI": "EY", "i": "IY", "i:": "IY", "I": "IH", "I2": "IH", "I#": "IH",
    "i@": "IY AH", "i@3": "IH R", "aI": "AY", "aI@": "AY AH", "aI3": "AY ER",
    "aU": "AW", "aU@": "AW AH",
}

#: Amazon Polly visemes (en-US table of the Polly developer guide) -> a
#: representative ARPAbet phoneme.  Polly groups e.g. p/b/m as "p", t/d/n as
#: "t", k/g/h/ng as "k", ɛ/ɝ as "E", eɪ as "e".
_POLLY_TABLE = {
    "p": "P", "t": "T", "S": "SH", "T": "TH", "f": "F", "k": "K", "i": "IY",
    "r": "R", "s": "S", "u": "UW", "@": "AH", "a": "AA", "e": "EY", "E": "EH",
    "o": "OW", "O": "AO", "l": "L", "sil": "sil",
}

#: Rhubarb Lip Sync mouth shapes -> a representative ARPAbet phoneme, after the
#: shape descriptions in Rhubarb's README: A closed lips (P B M), B slightly open
#: with clenched teeth (most consonants: K S T, also EE), C open (EH, AE),
#: D wide open (AA), E slightly rounded (AO, ER), F puckered (UW, OW, W),
#: G upper teeth on lower lip (F, V), H tongue raised (long L), X idle.
_RHUBARB_TABLE = {
    "A": "P", "B": "S", "C": "EH", "D": "AA", "E": "AO", "F": "UW", "G": "F",
    "H": "L", "X": "sil",
}


def _expand(table: dict[str, str]) -> dict[str, tuple[str, ...]]:
    return {key: tuple(value.split()) for key, value in table.items()}


@dataclass(frozen=True)
class _LabelSet:
    """How to read labels of one alphabet."""

    table: dict[str, tuple[str, ...]]
    stress_marks: dict[str, int]
    skip: frozenset[str]
    skip_categories: frozenset[str] = frozenset()  # removed before matching (IPA diacritics)
    whole_label: bool = False  # look the label up as one symbol (visemes, shapes)
    casefold: bool = False
    xsampa_diacritics: bool = False  # "_x" after a symbol is a diacritic
    max_len: int = 0  # longest key, filled in below

    def __post_init__(self) -> None:
        object.__setattr__(self, "max_len", max(len(k) for k in self.table))


_LABEL_SETS = {
    "ipa": _LabelSet(
        _expand(_IPA_TABLE),
        {"ˈ": 1, "ˌ": 2, "'": 1},
        frozenset(".-|‖‿˞:ˑ"),
        frozenset(("Mn", "Me", "Lm")),
    ),
    "sampa": _LabelSet(
        _expand(_SAMPA_TABLE), {'"': 1, "%": 2, "'": 1}, frozenset(":=.-"), xsampa_diacritics=True
    ),
    "espeak": _LabelSet(_expand(_ESPEAK_TABLE), {"'": 1, ",": 2}, frozenset(":;%=|-")),
    "polly": _LabelSet(_expand(_POLLY_TABLE), {}, frozenset(), whole_label=True),
    "rhubarb": _LabelSet(
        {k.lower(): v for k, v in _expand(_RHUBARB_TABLE).items()}, {}, frozenset(),
        whole_label=True, casefold=True,
    ),
}
_ARPABET_SET = frozenset(ARPABET)
_ARPABET_EXTRA_EXPANDED = _expand(_ARPABET_EXTRA)


def _check_alphabet(alphabet: str | None, *, allow_none: bool) -> None:
    if alphabet is None and allow_none:
        return
    if alphabet not in ALPHABETS:
        raise InputError(f"alphabet {alphabet!r} is unknown; expected one of {', '.join(ALPHABETS)}")


def _is_silence(label: str) -> bool:
    s = label.strip()
    return s.lower() in _SILENCE_LABELS or _UNDERSCORES.fullmatch(s) is not None


def _arpabet_phones(label: str) -> list[tuple[str, int | None]]:
    out: list[tuple[str, int | None]] = []
    for token in label.split():
        symbol, stress = token.upper(), None
        if len(symbol) > 1 and symbol[-1] in "012":
            symbol, stress = symbol[:-1], int(symbol[-1])
        if symbol in _ARPABET_SET:
            phones: tuple[str, ...] = (symbol,)
        elif symbol in _ARPABET_EXTRA_EXPANDED:
            phones = _ARPABET_EXTRA_EXPANDED[symbol]
        else:
            raise TimingFormatError(
                f"label {label!r}: {token!r} is not ARPAbet; expected one of {', '.join(ARPABET)} "
                "(any case, optional stress digit 0-2), a TIMIT extra such as AX or DX, or a silence label"
            )
        for phone in phones:
            out.append((phone, stress if phone in VOWELS else None))
            if phone in VOWELS:
                stress = None
    return out


def _symbol_phones(label: str, alphabet: str) -> list[tuple[str, int | None]]:
    spec = _LABEL_SETS[alphabet]
    text = unicodedata.normalize("NFC", label.strip())
    if spec.skip_categories:
        # Tie bars, combining diacritics and modifier letters sit inside or after
        # symbols (t͡ʃ, tʲ, n̩); drop them first so the longest match sees "tʃ".
        text = "".join(
            c for c in text
            if c in spec.stress_marks or unicodedata.category(c) not in spec.skip_categories
        )
    if spec.casefold:
        text = text.lower()
    if spec.whole_label:
        phones = spec.table.get(text)
        if phones is None:
            raise TimingFormatError(
                f"label {label!r} is not a {alphabet} symbol; expected one of {', '.join(sorted(spec.table))}"
            )
        return [(p, None) for p in phones]
    out: list[tuple[str, int | None]] = []
    pending: int | None = None
    i, n, longest = 0, len(text), spec.max_len
    while i < n:
        ch = text[i]
        if ch in spec.stress_marks:
            pending = spec.stress_marks[ch]
            i += 1
            continue
        phones = None
        for size in range(min(longest, n - i), 0, -1):
            phones = spec.table.get(text[i : i + size])
            if phones is not None:
                break
        if phones is None:
            if spec.xsampa_diacritics and ch == "_" and i + 1 < n:
                i += 2
                continue
            if ch.isspace() or ch in spec.skip:
                i += 1
                continue
            raise TimingFormatError(
                f"label {label!r}: symbol {ch!r} (U+{ord(ch):04X}) at position {i} is not in the "
                f"{alphabet} table; expected symbols such as {', '.join(list(spec.table)[:12])}"
            )
        for phone in phones:
            stress = None
            if phone in VOWELS and pending is not None:
                stress, pending = pending, None
            out.append((phone, stress))
        i += size
    return out


def label_to_phones(label: str, *, alphabet: str) -> tuple[tuple[str, int | None], ...]:
    """Convert one label to ARPAbet phones with their stress.

    Parameters
    ----------
    label : str
        One label as the file writes it, e.g. ``"AH0"``, ``"tʃ"``, ``"aI3"``.
    alphabet : str
        One of :data:`ALPHABETS`.

    Returns
    -------
    tuple of (str, int or None)
        ``(phoneme, stress)`` pairs, ``phoneme`` in :data:`~synth.core.timeline.ARPABET`
        or ``"sil"``; several when the symbol stands for several phones
        (``"aI3"`` -> AY, ER).  Stress is 0/1/2 for vowels when the label marks
        it, else None.

    Raises
    ------
    TimingFormatError
        If the label holds a symbol the alphabet does not know.
    InputError
        If ``alphabet`` is not one of :data:`ALPHABETS`.
    """
    _check_alphabet(alphabet, allow_none=False)
    if not isinstance(label, str):
        raise TimingFormatError(f"label {label!r} is a {type(label).__name__}; expected a string")
    if _is_silence(label):
        return ((SILENCE, None),)
    if alphabet == "arpabet":
        phones = _arpabet_phones(label)
    else:
        phones = _symbol_phones(label, alphabet)
    if not phones:
        raise TimingFormatError(f"label {label!r} holds no {alphabet} phone; expected at least one symbol")
    return tuple(phones)


def to_arpabet(label: str, *, alphabet: str) -> str:
    """Convert one label to ARPAbet without stress (or ``"sil"``).

    Parameters
    ----------
    label : str
        One label, e.g. ``"ɑ"`` (IPA), ``"tS"`` (SAMPA), ``"AA1"`` (ARPAbet).
    alphabet : str
        One of :data:`ALPHABETS`.

    Returns
    -------
    str
        One phoneme (``"AA"``), ``"sil"``, or, when the symbol stands for several
        phones, their space-separated sequence (``"AY ER"`` for espeak's
        ``aI3``).  Adjacent silences collapse to one ``"sil"``.

    Raises
    ------
    TimingFormatError
        If the label holds an unknown symbol.
    """
    out: list[str] = []
    for phone, _ in label_to_phones(label, alphabet=alphabet):
        if not (phone == SILENCE and out and out[-1] == SILENCE):
            out.append(phone)
    return " ".join(out)


# ---------------------------------------------------------------------------
# Shared timeline building
# ---------------------------------------------------------------------------


@dataclass
class _Seg:
    """One labelled interval as a file states it."""

    start_s: float
    end_s: float
    label: str
    where: str  # "line 12", "phones[3]" - for error messages
    word: str | None = None
    stress: int | None = None


def _fail(source: str, where: str | None, message: str) -> TimingFormatError:
    return TimingFormatError(f"{source}, {where}: {message}" if where else f"{source}: {message}")


def _clean_word(word: object) -> str | None:
    if not isinstance(word, str):
        return None
    word = word.strip()
    return word or None


def _build_timeline(
    segs: Sequence[_Seg],
    *,
    alphabet: str,
    source: str,
    end_s: float | None = None,
    words: Sequence[tuple[float, float, str]] | None = None,
) -> Timeline:
    """Check, convert, gap-fill and merge intervals into a Timeline."""
    rows: list[list] = []  # [phoneme, start, end, stress, word]
    cursor = 0.0
    prev: _Seg | None = None
    for seg in segs:
        a, b = seg.start_s, seg.end_s
        if not (math.isfinite(a) and math.isfinite(b)):
            raise _fail(source, seg.where, f"interval [{a}, {b}] s is not finite; expected finite times")
        if a < 0:
            raise _fail(source, seg.where, f"interval starts at {a} s; expected times >= 0")
        if b < a:
            raise _fail(source, seg.where, f"interval [{a}, {b}] s ends before it starts; expected start <= end")
        if prev is not None and a < prev.start_s - _OVERLAP_SNAP_S:
            raise _fail(
                source, seg.where,
                f"interval starts at {a} s, before the previous one ({prev.where}) at {prev.start_s} s; "
                "expected intervals in time order",
            )
        if a < cursor - _OVERLAP_SNAP_S:
            raise _fail(
                source, seg.where,
                f"interval [{a}, {b}] s overlaps the previous one ({prev.where if prev else 'start'}), "
                f"which ends at {cursor} s; expected non-overlapping intervals",
            )
        try:
            phones = label_to_phones(seg.label, alphabet=alphabet)
        except TimingFormatError as exc:
            raise _fail(source, seg.where, str(exc)) from exc
        if a > cursor + _GAP_SNAP_S:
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
    if end_s is not None and math.isfinite(end_s) and end_s > cursor + _GAP_SNAP_S:
        rows.append([SILENCE, cursor, end_s, None, None])

    merged: list[list] = []
    for row in rows:
        if row[2] - row[1] < _MIN_DURATION_S:
            continue
        if merged and row[0] == SILENCE and merged[-1][0] == SILENCE:
            merged[-1][2] = row[2]
        else:
            merged.append(row)
    if not merged:
        raise _fail(source, None, "holds no phone with a positive duration; expected at least one")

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
        raise _fail(source, None, f"invalid timeline: {exc}") from exc


def _resolve_alphabet(alphabet: str | None, fmt: str, labels: Sequence[str]) -> str:
    if alphabet is not None:
        return alphabet
    default = DEFAULT_ALPHABET[fmt]
    if default == "arpabet" and any(not label.isascii() for label in labels):
        logger.debug("labels hold non-ASCII characters; reading them as IPA")
        return "ipa"
    return default


def _number(token: str, source: str, where: str, what: str) -> float:
    if not _NUMBER.fullmatch(token):
        raise _fail(source, where, f"{what} {token!r} is not a number; expected e.g. 0.125")
    value = float(token)
    if not math.isfinite(value):
        raise _fail(source, where, f"{what} {token!r} is not finite; expected a finite number")
    return value


def _truncate(text: str, n: int = 60) -> str:
    return text if len(text) <= n else text[: n - 3] + "..."


# ---------------------------------------------------------------------------
# Praat TextGrid
# ---------------------------------------------------------------------------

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
            raise _fail(self.source, "end of file", f"TextGrid ends early; expected {what}")
        tkind, value, pos = self.tokens[self.i]
        if tkind != kind:
            shown = f'"{value}"' if tkind == "str" else f"<{value}>" if tkind == "flag" else str(value)
            raise _fail(self.source, f"line {self.line(pos)}", f"found {_truncate(shown)}; expected {what}")
        self.i += 1
        return value, self.line(pos)

    def number(self, what: str) -> float:
        value, line = self.take("num", what)
        return _number(str(value), self.source, f"line {line}", what)

    def count(self, what: str, per_item: int) -> int:
        value, line = self.take("num", what)
        x = _number(str(value), self.source, f"line {line}", what)
        if x < 0 or x != int(x):
            raise _fail(self.source, f"line {line}", f"{what} is {value}; expected a whole number >= 0")
        n = int(x)
        if n * per_item > self.remaining():
            raise _fail(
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
        raise _fail(source, None, "is a binary TextGrid; expected a text TextGrid (Praat: Save as text file)")
    toks = _PraatTokens(body, source)
    first = toks.string('the file type ("ooTextFile")')
    if first == "Praat chronological TextGrid text file":
        return _parse_chronological(toks, source)
    if not first.startswith("ooTextFile"):
        raise _fail(source, "line 1", f'file type is "{_truncate(first)}"; expected "ooTextFile"')
    cls = toks.string('the object class ("TextGrid")')
    if cls.strip() != "TextGrid":
        raise _fail(source, "line 2", f'Praat file holds a "{_truncate(cls)}" object; expected a "TextGrid"')
    toks.number("the TextGrid xmin")
    grid_xmax = toks.number("the TextGrid xmax")
    n_tiers = 0
    if toks.peek() == "flag":
        flag, line = toks.take("flag", "<exists>")
        if flag not in ("exists", "absent"):
            raise _fail(source, f"line {line}", f"flag <{flag}> is unknown; expected <exists> or <absent>")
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
            raise _fail(source, where, f'tier class "{_truncate(cls)}" is unknown; expected "IntervalTier" or "TextTier"')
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
            raise _fail(source, where, f'tier class "{_truncate(cls)}" is unknown; expected "IntervalTier" or "TextTier"')
        tiers.append(_Tier(name, "interval" if cls == "IntervalTier" else "point", txmin, txmax, []))
    while toks.remaining():
        value, line = toks.take("num", "a tier number")
        k = _number(str(value), source, f"line {line}", "tier number")
        if k != int(k) or not 1 <= k <= len(tiers):
            raise _fail(source, f"line {line}", f"tier number {value} is out of range; expected 1..{len(tiers)}")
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
            raise _fail(source, None, f"has no tier named {tier!r}; its tiers are {names}")
        if match[0].kind != "interval":
            raise _fail(source, None, f"tier {tier!r} is a point tier; expected an interval tier")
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
                raise _fail(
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
                raise _fail(source, None, f"has no interval tier (tiers: {names}); expected a phone tier")
            else:
                raise _fail(
                    source, None,
                    f"has no 'phones' tier and {len(intervals)} interval tiers ({names}); pass tier=NAME",
                )
    name = chosen.name.strip().lower()
    word_names = {"words", "word"}
    if name.endswith(" - phones"):
        word_names = {name[: -len("phones")] + "words"}
    words = [t for t in intervals if t is not chosen and t.name.strip().lower() in word_names]
    return chosen, (words[0] if words else None)


def _parse_textgrid(text: str, *, alphabet: str | None, tier: str | None, source: str) -> Timeline:
    tiers, _ = _parse_textgrid_tiers(text, source)
    phones, words = _choose_tiers(tiers, tier, source)
    segs = [_Seg(a, b, label, f"line {line} (tier {phones.name!r})") for a, b, label, line in phones.intervals]
    word_list = None
    if words is not None:
        word_list = [(a, b, label) for a, b, label, _ in words.intervals if label.strip()]
        word_list.sort(key=lambda w: w[0])
    return _build_timeline(
        segs, alphabet=_resolve_alphabet(alphabet, "textgrid", [s.label for s in segs]),
        source=source, end_s=phones.xmax, words=word_list,
    )


# ---------------------------------------------------------------------------
# MBROLA .pho
# ---------------------------------------------------------------------------

_PHO_TIME_RATIO = re.compile(r";;\s*T\s*=\s*(\S+)")


def _parse_pho(text: str, *, alphabet: str | None, tier: str | None, source: str) -> Timeline:
    t_s, ratio = 0.0, 1.0
    segs: list[_Seg] = []
    for n, raw in enumerate(text.splitlines(), 1):
        line = raw.strip()
        if line.startswith(";"):
            m = _PHO_TIME_RATIO.match(line)
            if m:
                ratio = _number(m.group(1), source, f"line {n}", "time ratio T=")
                if ratio <= 0:
                    raise _fail(source, f"line {n}", f"time ratio T={m.group(1)}; expected a positive number")
            continue
        line = line.split(";", 1)[0].strip()
        if not line or line == "#":
            continue
        fields = line.split()
        if len(fields) < 2:
            raise _fail(
                source, f"line {n}",
                f"{_truncate(line)!r} has no duration; expected 'phoneme duration_ms [position_% pitch_Hz]...'",
            )
        duration_ms = _number(fields[1], source, f"line {n}", "duration")
        if duration_ms < 0:
            raise _fail(source, f"line {n}", f"duration {fields[1]} ms is negative; expected >= 0")
        pitch = fields[2:]
        if len(pitch) % 2:
            raise _fail(
                source, f"line {n}",
                f"pitch points {' '.join(pitch)!r} are not (position_%, pitch_Hz) pairs; expected an even count",
            )
        for k in range(0, len(pitch), 2):
            _number(pitch[k], source, f"line {n}", "pitch-point position")
            _number(pitch[k + 1], source, f"line {n}", "pitch-point frequency")
        d_s = duration_ms / 1000.0 * ratio
        segs.append(_Seg(t_s, t_s + d_s, fields[0], f"line {n}"))
        t_s += d_s
    if not segs:
        raise _fail(source, None, "holds no phoneme lines; expected 'phoneme duration_ms ...' lines")
    return _build_timeline(segs, alphabet=alphabet or DEFAULT_ALPHABET["pho"], source=source)


# ---------------------------------------------------------------------------
# HTK / HTS / ESPS .lab
# ---------------------------------------------------------------------------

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
                raise _fail(source, f"line {n}", "MLF refers to another file ('=>'); expected labels inline")
            current = []
            utterances.append(current)
        elif line == ".":
            current = None
        elif current is None:
            raise _fail(source, f"line {n}", f"{_truncate(line)!r} is outside an utterance; expected a quoted file name first")
        else:
            current.append((n, line))
    if len(utterances) != 1:
        raise _fail(source, None, f"HTK MLF holds {len(utterances)} utterances; expected exactly one")
    return utterances[0]


def _parse_lab(text: str, *, alphabet: str | None, tier: str | None, source: str) -> Timeline:
    lines = [(n, raw.strip()) for n, raw in enumerate(text.lstrip("\ufeff").splitlines(), 1) if raw.strip()]
    if not lines:
        raise _fail(source, None, "is empty; expected 'start end label' lines")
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
        if len(fields) >= 2 and _NUMBER.fullmatch(fields[0]) and _NUMBER.fullmatch(fields[1]):
            rows.append((n, fields[0], fields[1], fields[2] if len(fields) > 2 else ""))
        elif bad is None:
            bad = (n, line)
    if not rows and bad is not None and not any(c.isdigit() for c in bad[1]):
        raise _fail(
            source, f"line {bad[0]}",
            f"holds no times, only text ({_truncate(bad[1])!r}); this looks like a transcript "
            "(as MFA corpora keep next to the audio), not a timing file; expected 'start end label' lines",
        )
    if bad is not None:
        raise _fail(source, f"line {bad[0]}", f"{_truncate(bad[1])!r} is not 'start end label'")
    if not rows:  # only a "///" line
        raise _fail(source, None, "holds no 'start end label' lines")

    times = [float(t) for _, a, b, _ in rows for t in (a, b)]
    if not all(math.isfinite(t) for t in times):
        bad = next(r for r in rows if not all(math.isfinite(float(t)) for t in r[1:3]))
        raise _fail(source, f"line {bad[0]}", f"times {bad[1]} {bad[2]} are not finite; expected finite numbers")
    integers = all(_INTEGER.fullmatch(t) for _, a, b, _ in rows for t in (a, b))
    largest = max(abs(t) for t in times)
    htk_units = (integers and largest > 1000) or largest > 1e5
    # Divide (not multiply by 1e-7) so that 30750000 reads as exactly 3.075.
    divisor = _HTK_UNITS_PER_S if htk_units else 1.0
    logger.debug("%s: times read in %s", source, "100 ns units" if htk_units else "seconds")

    labels = [label for _, _, _, label in rows]
    alphabet = _resolve_alphabet(alphabet, "lab", labels)

    # Merge consecutive states of one (full-context) label: "...[2]" .. "...[6]".
    merged: list[list] = []  # [line, start, end, base, state]
    for n, a, b, label in rows:
        start, end = float(a) / divisor, float(b) / divisor
        m = _STATE_SUFFIX.fullmatch(label)
        base, state = (m.group(1), int(m.group(2))) if m else (label, None)
        last = merged[-1] if merged else None
        if (
            state is not None and last is not None and last[4] is not None and last[3] == base
            and state > last[4] and abs(start - last[2]) <= _GAP_SNAP_S
        ):
            last[2], last[4] = end, state
        else:
            merged.append([n, start, end, base, state])
    segs = [_Seg(a, b, _centre_phone(base, alphabet), f"line {n}") for n, a, b, base, _ in merged]
    return _build_timeline(segs, alphabet=alphabet, source=source)


def _parse_esps(body: list[tuple[int, str]], *, alphabet: str | None, source: str) -> Timeline:
    segs: list[_Seg] = []
    start = 0.0
    for n, line in body:
        fields = line.split(None, 2)
        if len(fields) < 2 or not _NUMBER.fullmatch(fields[0]) or not _NUMBER.fullmatch(fields[1]):
            raise _fail(source, f"line {n}", f"{_truncate(line)!r} is not ESPS 'end_time colour label'")
        end = _number(fields[0], source, f"line {n}", "end time")
        label = fields[2].split(";", 1)[0].strip() if len(fields) > 2 else ""
        segs.append(_Seg(start, end, label, f"line {n}"))
        start = end
    if not segs:
        raise _fail(source, None, "ESPS label file has no segments after its '#' line")
    alphabet = _resolve_alphabet(alphabet, "lab", [s.label for s in segs])
    return _build_timeline(segs, alphabet=alphabet, source=source)


# ---------------------------------------------------------------------------
# JSON-based formats: Polly speech marks, Rhubarb JSON, our own timeline
# ---------------------------------------------------------------------------


def _reject_constant(name: str) -> float:
    raise ValueError(f"{name} is not a finite number")


_JSON_DECODER = json.JSONDecoder(parse_constant=_reject_constant)
_WHITESPACE = re.compile(r"[ \t\r\n]*")


def _json_document(text: str, source: str) -> object:
    try:
        return _JSON_DECODER.decode(text)
    except RecursionError as exc:
        raise _fail(source, None, "JSON is nested too deeply; expected a flat document") from exc
    except ValueError as exc:
        where = f"line {exc.lineno}" if isinstance(exc, json.JSONDecodeError) else None
        raise _fail(source, where, f"is not valid JSON ({exc}); expected a JSON document") from exc


def _json_values(text: str, source: str) -> Iterator[tuple[object, int]]:
    """Yield the JSON values of a JSON-lines (or concatenated JSON) text, with their line."""
    pos = _WHITESPACE.match(text, 0).end()
    line, counted = 1, 0
    while pos < len(text):
        line += text.count("\n", counted, pos)  # incremental: linear in the file size
        counted = pos
        try:
            value, end = _JSON_DECODER.raw_decode(text, pos)
        except RecursionError as exc:
            raise _fail(source, f"line {line}", "JSON is nested too deeply") from exc
        except ValueError as exc:
            raise _fail(source, f"line {line}", f"is not valid JSON ({exc}); expected one object per line") from exc
        yield value, line
        pos = _WHITESPACE.match(text, end).end()


def _is_number(value: object) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _json_time(value: object, source: str, where: str, what: str, per_second: float = 1.0) -> float:
    if not _is_number(value):
        raise _fail(source, where, f"{what} is {_truncate(repr(value))}; expected a number")
    try:
        t = float(value) / per_second  # divide: 580 ms is exactly 0.58 s
    except OverflowError as exc:
        raise _fail(source, where, f"{what} {value} is too large; expected a time in range") from exc
    if not math.isfinite(t):
        raise _fail(source, where, f"{what} {value} is not finite; expected a finite number")
    return t


def _parse_polly(text: str, *, alphabet: str | None, tier: str | None, source: str) -> Timeline:
    body = text.lstrip("\ufeff")
    if body.lstrip().startswith("["):
        doc = _json_document(body, source)
        if not isinstance(doc, list):
            raise _fail(source, None, "is not a list of speech marks")
        marks = [(m, f"mark {k + 1}") for k, m in enumerate(doc)]
    else:
        marks = [(value, f"line {line}") for value, line in _json_values(body, source)]
    visemes: list[tuple[float, str, str]] = []
    words: list[tuple[float, str]] = []
    for mark, where in marks:
        if not isinstance(mark, dict):
            raise _fail(source, where, f"speech mark is {_truncate(repr(mark))}; expected a JSON object")
        kind = mark.get("type")
        if not isinstance(kind, str):
            raise _fail(source, where, f"speech mark type is {_truncate(repr(kind))}; expected a string")
        if kind not in ("viseme", "word"):
            continue
        t_s = _json_time(mark.get("time"), source, where, "mark time (ms)", 1000.0)
        value = mark.get("value")
        if not isinstance(value, str):
            raise _fail(source, where, f"{kind} mark value is {_truncate(repr(value))}; expected a string")
        if kind == "viseme":
            if visemes and t_s < visemes[-1][0]:
                raise _fail(
                    source, where,
                    f"viseme at {t_s * 1e3:g} ms comes after one at {visemes[-1][0] * 1e3:g} ms; "
                    "expected marks in time order",
                )
            visemes.append((t_s, value, where))
        else:
            if words and t_s < words[-1][0]:
                raise _fail(source, where, f"word mark at {t_s * 1e3:g} ms is out of time order")
            words.append((t_s, value))
    if not visemes:
        raise _fail(source, None, "holds no viseme marks; expected Polly speech marks of type 'viseme'")
    word_times = [w[0] for w in words]
    segs = []
    for k, (t_s, value, where) in enumerate(visemes):
        end = visemes[k + 1][0] if k + 1 < len(visemes) else t_s + POLLY_LAST_MARK_S
        i = bisect_right(word_times, t_s + _OVERLAP_SNAP_S) - 1
        segs.append(_Seg(t_s, end, value, where, word=words[i][1] if i >= 0 else None))
    return _build_timeline(segs, alphabet=alphabet or DEFAULT_ALPHABET["polly"], source=source)


def _parse_rhubarb(text: str, *, alphabet: str | None, tier: str | None, source: str) -> Timeline:
    body = text.lstrip("\ufeff")
    alphabet = alphabet or DEFAULT_ALPHABET["rhubarb"]
    if body.lstrip().startswith("{"):
        doc = _json_document(body, source)
        if not isinstance(doc, dict) or not isinstance(doc.get("mouthCues"), list):
            raise _fail(source, None, "is not Rhubarb JSON; expected an object with a 'mouthCues' list")
        segs = []
        for k, cue in enumerate(doc["mouthCues"]):
            where = f"mouthCues[{k}]"
            if not isinstance(cue, dict):
                raise _fail(source, where, f"cue is {_truncate(repr(cue))}; expected an object")
            a = _json_time(cue.get("start"), source, where, "start")
            b = _json_time(cue.get("end"), source, where, "end")
            value = cue.get("value")
            if not isinstance(value, str):
                raise _fail(source, where, f"value is {_truncate(repr(value))}; expected a shape letter A-H or X")
            segs.append(_Seg(a, b, value, where))
        end_s = None
        meta = doc.get("metadata")
        if isinstance(meta, dict) and _is_number(meta.get("duration")):
            end_s = _json_time(meta["duration"], source, "metadata", "duration")
        return _build_timeline(segs, alphabet=alphabet, source=source, end_s=end_s)
    rows: list[tuple[float, str, str]] = []
    for n, raw in enumerate(body.splitlines(), 1):
        line = raw.strip()
        if not line:
            continue
        fields = line.split()
        if len(fields) != 2:
            raise _fail(source, f"line {n}", f"{_truncate(line)!r} is not 'time<TAB>shape'")
        t_s = _number(fields[0], source, f"line {n}", "time")
        if rows and t_s < rows[-1][0]:
            raise _fail(
                source, f"line {n}",
                f"time {fields[0]} s comes after {rows[-1][0]} s; expected lines in time order",
            )
        rows.append((t_s, fields[1], f"line {n}"))
    if not rows:
        raise _fail(source, None, "is empty; expected 'time<TAB>shape' lines")
    # Each shape holds until the next line; the last line marks the end of the recording.
    segs = [
        _Seg(t_s, rows[k + 1][0] if k + 1 < len(rows) else t_s, shape, where)
        for k, (t_s, shape, where) in enumerate(rows)
    ]
    return _build_timeline(segs, alphabet=alphabet, source=source)


def _parse_json(text: str, *, alphabet: str | None, tier: str | None, source: str) -> Timeline:
    doc = _json_document(text.lstrip("\ufeff"), source)
    if not isinstance(doc, dict):
        raise _fail(source, None, f"holds a JSON {type(doc).__name__}; expected a {JSON_FORMAT_NAME} object")
    if doc.get("format") != JSON_FORMAT_NAME:
        raise _fail(source, None, f"format is {_truncate(repr(doc.get('format')))}; expected {JSON_FORMAT_NAME!r}")
    version = doc.get("version")
    if not isinstance(version, int) or isinstance(version, bool) or version != JSON_VERSION:
        raise _fail(source, None, f"version is {_truncate(repr(version))}; expected {JSON_VERSION}")
    phones = doc.get("phones")
    if not isinstance(phones, list):
        raise _fail(source, None, f"'phones' is {_truncate(repr(phones))}; expected a list")
    segs = []
    for k, item in enumerate(phones):
        where = f"phones[{k}]"
        if not isinstance(item, dict):
            raise _fail(source, where, f"is {_truncate(repr(item))}; expected an object")
        label = item.get("phoneme")
        if not isinstance(label, str):
            raise _fail(source, where, f"phoneme is {_truncate(repr(label))}; expected a string")
        a = _json_time(item.get("start_s"), source, where, "start_s")
        b = _json_time(item.get("end_s"), source, where, "end_s")
        stress = item.get("stress")
        if stress is not None and (not isinstance(stress, int) or isinstance(stress, bool) or stress not in (0, 1, 2)):
            raise _fail(source, where, f"stress is {_truncate(repr(stress))}; expected 0, 1, 2 or null")
        word = item.get("word")
        if word is not None and not isinstance(word, str):
            raise _fail(source, where, f"word is {_truncate(repr(word))}; expected a string or null")
        segs.append(_Seg(a, b, label, where, word=word, stress=stress))
    end_s = None
    if doc.get("duration_s") is not None:
        end_s = _json_time(doc.get("duration_s"), source, "duration_s", "duration_s")
    alphabet = _resolve_alphabet(alphabet, "json", [s.label for s in segs])
    return _build_timeline(segs, alphabet=alphabet, source=source, end_s=end_s)


_PARSERS = {
    "textgrid": _parse_textgrid,
    "pho": _parse_pho,
    "lab": _parse_lab,
    "polly": _parse_polly,
    "rhubarb": _parse_rhubarb,
    "json": _parse_json,
}

# ---------------------------------------------------------------------------
# Decoding and detection
# ---------------------------------------------------------------------------


def _decode(data: bytes, source: str) -> str:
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
            raise _fail(source, None, f"is not valid {encoding.upper()} ({exc.reason} at byte {exc.start})") from exc
        # Praat writes Latin-1 when every character fits; any byte string decodes.
        text = data.decode("latin-1")
    return text.lstrip("\ufeff")


_SHAPES = frozenset("ABCDEFGHXabcdefghx")


def _line_kind(line: str) -> str | None:
    fields = line.split()
    if len(fields) < 2:
        return None
    first, second = bool(_NUMBER.fullmatch(fields[0])), bool(_NUMBER.fullmatch(fields[1]))
    if len(fields) == 2 and first and fields[1] in _SHAPES:
        return "rhubarb"
    if first and second:
        return "lab"
    if not first and second and all(_NUMBER.fullmatch(f) for f in fields[2:]):
        return "pho"
    return None


def _json_kind(doc: object) -> str | None:
    if isinstance(doc, dict):
        if "mouthCues" in doc:
            return "rhubarb"
        if doc.get("format") == JSON_FORMAT_NAME or isinstance(doc.get("phones"), list):
            return "json"
        if "time" in doc and "type" in doc:
            return "polly"
    if isinstance(doc, list) and doc and isinstance(doc[0], dict) and "time" in doc[0] and "type" in doc[0]:
        return "polly"
    return None


def _sniff(text: str) -> str | None:
    """Format from content alone, or None when the content is inconclusive."""
    body = text.lstrip("\ufeff \t\r\n")
    head = body[:400]
    if re.match(r'File\s+type\s*=\s*"oo(?:Text|Binary)File', head) or head.startswith(
        ('"Praat chronological TextGrid text file"', "ooBinaryFile")
    ):
        return "textgrid"
    if body[:1] in ("{", "["):
        try:
            return _json_kind(_JSON_DECODER.decode(body))
        except (ValueError, RecursionError):
            pass
        first_line = body.split("\n", 1)[0]
        try:
            return _json_kind(_JSON_DECODER.decode(first_line))
        except (ValueError, RecursionError):
            return None
    lines = [ln.strip() for ln in body.splitlines()]
    lines = [ln for ln in lines if ln and not ln.startswith(";")]
    if not lines:
        return None
    if lines[0].startswith("#!MLF!#"):
        return "lab"
    if "#" in lines:
        after = lines[lines.index("#") + 1 :][:50]
        if after and all(_line_kind(ln) == "lab" for ln in after):
            return "lab"
    kinds = {_line_kind(ln) for ln in lines[:200] if ln != "#"}
    if len(kinds) == 1:
        return kinds.pop()
    return None


def _detect(text: str, suffix: str, source: str) -> str:
    found = _sniff(text)
    if found is not None:
        return found
    by_extension = _EXTENSIONS.get(suffix.lower())
    if by_extension is not None:
        return by_extension
    raise _fail(
        source, None,
        f"cannot tell its timing format from its content or extension {suffix or '(none)'!r}; "
        f"expected one of {', '.join(FORMATS)} (pass fmt=)",
    )


def _read_bytes(path: PathLike) -> bytes:
    p = Path(path)
    try:
        size = p.stat().st_size
        if size > _MAX_FILE_BYTES:
            raise InputError(f"timing file {p} is {size} bytes; expected at most {_MAX_FILE_BYTES} bytes")
        return p.read_bytes()
    except FileNotFoundError as exc:
        raise InputError(f"timing file {p} does not exist; expected a readable file") from exc
    except IsADirectoryError as exc:
        raise InputError(f"timing path {p} is a folder; expected a file") from exc
    except OSError as exc:
        raise InputError(f"cannot read timing file {p}: {exc.strerror or exc}") from exc


_LOOKS_LIKE_PATH = re.compile(r"[^\n\r\t]*\.[A-Za-z][A-Za-z0-9]{0,9}")


def detect_format(path_or_text: PathLike | str | bytes) -> str:
    """Tell the format of a timing file (by content, then by extension).

    Parameters
    ----------
    path_or_text : str, os.PathLike or bytes
        A path (``os.PathLike``, or a ``str`` that names an existing file or has
        no line break and ends in a file extension), else the file's text
        (``str``) or raw bytes.

    Returns
    -------
    str
        One of :data:`FORMATS`.

    Raises
    ------
    TimingFormatError
        If neither content nor extension tells the format.
    InputError
        If a path cannot be read.
    """
    if isinstance(path_or_text, (bytes, bytearray)):
        return _detect(_decode(bytes(path_or_text), "<bytes>"), "", "<bytes>")
    if isinstance(path_or_text, os.PathLike) or (
        isinstance(path_or_text, str)
        and "\x00" not in path_or_text
        and len(path_or_text) < 4096
        and (os.path.isfile(path_or_text) or _LOOKS_LIKE_PATH.fullmatch(path_or_text))
    ):
        p = Path(path_or_text)
        return _detect(_decode(_read_bytes(p), str(p)), p.suffix, str(p))
    if not isinstance(path_or_text, str):
        raise InputError(f"detect_format got a {type(path_or_text).__name__}; expected a path, text or bytes")
    return _detect(path_or_text, "", "<text>")


def _check_options(fmt: str | None, alphabet: str | None) -> None:
    if fmt is not None and fmt not in FORMATS:
        raise InputError(f"timing format {fmt!r} is unknown; expected one of {', '.join(FORMATS)}")
    _check_alphabet(alphabet, allow_none=True)


def _parse(text: str, *, fmt: str | None, alphabet: str | None, tier: str | None, suffix: str, source: str) -> Timeline:
    fmt = fmt or _detect(text, suffix, source)
    if tier is not None and fmt != "textgrid":
        raise InputError(f"tier={tier!r} only applies to TextGrid files; {source} is read as {fmt}")
    try:
        timeline = _PARSERS[fmt](text, alphabet=alphabet, tier=tier, source=source)
    except SynthError:
        raise
    except (ValueError, TypeError, KeyError, IndexError, AttributeError, OverflowError, RecursionError) as exc:
        # A parser bug must still surface as a format error, never as a crash
        # mid-render; the words "internal error" let tests catch such bugs.
        logger.debug("internal error parsing %s as %s", source, fmt, exc_info=True)
        raise _fail(source, None, f"cannot be read as {fmt} (internal error: {type(exc).__name__}: {exc})") from exc
    logger.debug("%s: read %d phones (%s), %.3f s", source, len(timeline.phones), fmt, timeline.duration_s)
    return timeline


def read_timing(
    path: PathLike, *, fmt: str | None = None, alphabet: str | None = None, tier: str | None = None
) -> Timeline:
    """Read an external phone timeline.

    Parameters
    ----------
    path : str or os.PathLike
        The timing file.
    fmt : str, optional
        One of :data:`FORMATS`; default: :func:`detect_format`.
    alphabet : str, optional
        One of :data:`ALPHABETS`; default: the format's (:data:`DEFAULT_ALPHABET`,
        with IPA for TextGrid/lab/JSON labels holding non-ASCII characters).
    tier : str, optional
        TextGrid tier holding the phones (default: ``phones`` or the only
        interval tier).

    Returns
    -------
    Timeline
        Contiguous phones from t = 0 (ARPAbet without stress, or ``"sil"``),
        ``audio=None``.

    Raises
    ------
    TimingFormatError
        If the file cannot be parsed (garbage, unknown label, overlapping or
        unsorted intervals, ...); the message names the line.
    InputError
        If the file cannot be read, or ``fmt``/``alphabet``/``tier`` are invalid.
    """
    _check_options(fmt, alphabet)
    p = Path(path)
    return _parse(_decode(_read_bytes(p), str(p)), fmt=fmt, alphabet=alphabet, tier=tier, suffix=p.suffix, source=str(p))


def parse_timing(
    data: str | bytes,
    *,
    fmt: str | None = None,
    alphabet: str | None = None,
    tier: str | None = None,
    name: str = "<data>",
) -> Timeline:
    """Parse a timing file's content already in memory (see :func:`read_timing`).

    Parameters
    ----------
    data : str or bytes
        The file's text, or its raw bytes (decoded as :func:`read_timing` does).
    fmt, alphabet, tier
        As for :func:`read_timing`.
    name : str
        Used in error messages; its extension (if any) helps detection.
    """
    _check_options(fmt, alphabet)
    if isinstance(data, (bytes, bytearray)):
        text = _decode(bytes(data), name)
    elif isinstance(data, str):
        text = data.lstrip("\ufeff")
    else:
        raise InputError(f"parse_timing got a {type(data).__name__}; expected str or bytes")
    return _parse(text, fmt=fmt, alphabet=alphabet, tier=tier, suffix=Path(name).suffix, source=name)


# ---------------------------------------------------------------------------
# Writers
# ---------------------------------------------------------------------------


def _atomic_write_text(path: PathLike, text: str) -> None:
    """Write ``text`` (UTF-8) atomically (see :mod:`synth.core.fileio`)."""
    write_text_atomic(path, text)


def _check_timeline(timeline: object) -> Timeline:
    if not isinstance(timeline, Timeline):
        raise InputError(f"expected a Timeline to write, got a {type(timeline).__name__}")
    return timeline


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
    timeline = _check_timeline(timeline)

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
    _atomic_write_text(path, text)


def _arpabet_label(phone: Phone) -> str:
    if phone.phoneme == SILENCE:
        return SILENCE
    return phone.phoneme + (str(phone.stress) if phone.stress is not None and phone.phoneme in VOWELS else "")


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
    timeline = _check_timeline(timeline)
    phones = timeline.phones
    t0, t1 = min(0.0, phones[0].start_s), phones[-1].end_s
    phone_items = [(p.start_s, p.end_s, "" if p.phoneme == SILENCE else _arpabet_label(p)) for p in phones]
    word_items: list[list] = []
    for p in phones:
        word = p.word if p.phoneme != SILENCE else None
        word = word or ""
        if word_items and word_items[-1][2] == word and abs(word_items[-1][1] - p.start_s) < _OVERLAP_SNAP_S:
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
    _atomic_write_text(path, "\n".join(out) + "\n")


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
    timeline = _check_timeline(timeline)
    if units not in ("seconds", "htk"):
        raise InputError(f"units {units!r} is unknown; expected 'seconds' or 'htk'")

    def fmt(t: float) -> str:
        return str(int(round(t * _HTK_UNITS_PER_S))) if units == "htk" else f"{t:.7f}"

    lines = [f"{fmt(p.start_s)} {fmt(p.end_s)} {_arpabet_label(p)}" for p in timeline.phones]
    _atomic_write_text(path, "\n".join(lines) + "\n")
