"""Speech and the phoneme timeline, from espeak-ng driven through ctypes.

Route
-----
The phonemes the video shows must be the phonemes the audio says, so espeak-ng is
never left to guess a pronunciation on its own: every word is looked up first
(:func:`synth.speech.lexicon.pronounce`), its ARPAbet is converted to espeak-ng's en-us
phoneme mnemonics (:func:`arpabet_to_espeak`) and spoken through espeak-ng's
``[[...]]`` phoneme input.  espeak-ng reports one ``espeakEVENT_PHONEME`` per
phoneme it renders; those events are aligned back onto the planned mnemonics and
each planned ARPAbet phoneme gets the interval [onset, next onset) of its event.

ARPAbet -> espeak-ng (en-us) table
----------------------------------
Vowels (stressed / unstressed form)::

    AA A:   AE a    AH V/@   AO O:   AW aU   AY aI   EH E    ER 3:/3
    EY eI   IH I    IY i:/i  OW oU   OY OI   UH U    UW u:

Consonants::

    B b  CH tS  D d  DH D  F f  G g  HH h  JH dZ  K k  L l  M m  N n  NG N
    P p  R r  S s  SH S  T t  TH T  V v  W w  Y j  Z z  ZH Z

Stress 1 -> ``'`` before the vowel, 2 -> ``,``, 0 -> no mark (and the reduced
form for AH, ER, IY).  A vowel given without a stress digit gets its full form and
no mark, and espeak-ng's own stress assignment is reported back.

Post-vocalic R (an R after a vowel and not followed by a vowel of the same word)
is *merged* into espeak-ng's r-coloured vowel: AA R -> ``A@``, AO R / OW R ->
``o@``, EH R / EY R -> ``e@``, IH R / IY R -> ``i@3``, UH R / UW R -> ``U@``,
AY R -> ``aI3``, ER R / AH R -> ``3:`` (``3`` unstressed); after AE, AW, OY the
R becomes ``3`` (a separate r-coloured schwa).  Reason: espeak-ng renders a
plain ``r`` in that position with zero duration (measured: ``[[b'A:r]]`` gives
``r`` 0 ms) and the audio is non-rhotic; the r-coloured vowels are what its own
en-us rules produce ("card" -> ``k'A@d``).  The merged event is split between the
vowel and the R at :data:`R_VOWEL_FRACTION`.  Mnemonics are separated by ``|``,
espeak-ng's separator, so ``t`` + ``S`` (T SH) is not read as ``tS`` (CH).

Events back to ARPAbet
----------------------
For every phoneme of the table, in six contexts each, and for every word of the
curated lexicon, espeak-ng's events correspond one to one with the plan (tested).
Elsewhere espeak-ng applies its own context rules to phoneme input, so the event
sequence is aligned with the plan by minimum edit distance, where the allophones
of :data:`ALLOPHONES` count as matches (``t`` -> ``t#`` flap, ``n`` -> ``N``
before k/g, word-final unstressed ``I`` -> ``i``, ``@`` -> ``3`` before r, a
stressed schwa in a one-word utterance).  Every planned phoneme appears in the
timeline exactly once and in order:

* an extra event (espeak-ng's hiatus glide ``;`` between vowels, a linking
  ``r-`` after ER before a vowel) is absorbed by the planned phoneme before it;
* a planned phoneme without an event gets zero duration (espeak-ng said nothing);
* pause events (``_``, ``_:``, also the pauses espeak-ng inserts into very long
  clauses) become ``sil``;
* where espeak-ng said a *different* phoneme the phone is relabelled with what was
  said, so the video follows the audio: ``n`` -> ``N`` becomes NG, a word-final
  ``I`` -> ``i`` becomes IY, and an accent's substitutions (en-029 says ``d``
  for DH, non-rhotic voices ``@`` for ER) become D and AH.  Not relabelled:
  ``@`` -> ``3`` before r (anticipation of the R that follows) and flaps;
* word-final L (or R) before a pause is reported with zero duration although
  the vowel before it is lengthened by the liquid; such a liquid takes
  :data:`LIQUID_FRACTION` of the preceding vowel's (or liquid's) interval.

Stress comes from the lexicon; for vowels given without a digit, from espeak-ng's
stress marks in the events.

The context-free reverse table :data:`ESPEAK_TO_ARPABET` (used for espeak-ng's
own grapheme-to-phoneme output, :func:`espeak_g2p`) maps every planned mnemonic
back to its ARPAbet, except that the merged r-coloured vowels of EY R, IY R,
OW R, UW R, AY R map to their nearest CMUdict spelling (EH R, IH R, AO R, UH R,
AY ER).

Timing and pauses
-----------------
Phoneme onsets are the events' ``sample`` field (the absolute output sample
count espeak-ng stamps on each event); ``audio_position`` (ms) is the fallback
if the two disagree.  The text is spoken clause by clause; between clauses the
pause of :mod:`synth.speech.text` (0.25 s after ``, ; :``, 0.5 s after ``. ! ?`` at
175 wpm, scaled by 175/``rate_wpm``) is inserted as digital silence.  Each clause
ends with its punctuation outside the brackets so espeak-ng applies the right
intonation (question rise for ``?``).  The leading silence is espeak-ng's
``_:`` pause phoneme (about 55 ms at 175 wpm) and the trailing silence is
espeak-ng's end-of-sentence pause (``espeakENDPAUSE``, about 0.3 s at 175 wpm).

Voices and limits
-----------------
Any English espeak-ng voice is accepted (:func:`english_voices`; variants such as
``en-us+f3`` too); the table is made for en-us and each voice is checked once for
the mnemonics it uses.  ``rate_wpm`` 450 is spoken at 449: at exactly 450 espeak-ng
1.52 switches to its "sonic" time-stretcher and its event stamps stop matching the
audio.  espeak-ng's pitch flutter keeps running between calls, so synthesizing the
same input twice gives the same phones, words and stress but boundaries that can
differ, usually by < 1 ms, occasionally by one ~10 ms frame of a long vowel.

espeak-ng is initialized lazily, once per process; every call into it holds one
process-wide lock, so the functions here are thread-safe (calls are serialized).
"""
from __future__ import annotations

import ctypes
import logging
import os
import threading
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..core.errors import InputError, SpeechEngineError
from .lexicon import Lexicon, cmudict_lookup, parse_phoneme_string, pronounce, resolve_lexicon, split_stress
from .text import Pause, Word, normalize_text
from ..core.timeline import SILENCE, VOWELS, Phone, Timeline

logger = logging.getLogger(__name__)

__all__ = [
    "RATE_MIN_WPM",
    "RATE_MAX_WPM",
    "RATE_NORMAL_WPM",
    "VOWEL_TO_ESPEAK",
    "CONSONANT_TO_ESPEAK",
    "R_COLOURED_TO_ESPEAK",
    "ESPEAK_TO_ARPABET",
    "ALLOPHONES",
    "EspeakEvent",
    "RawSynthesis",
    "arpabet_to_espeak",
    "espeak_to_arpabet",
    "espeak_g2p",
    "synthesize_raw",
    "synthesize",
    "word_phone_durations",
    "english_voices",
    "sample_rate_hz",
]

# --- espeak-ng API constants (speak_lib.h, API revision 12) -----------------------
_AUDIO_OUTPUT_SYNCHRONOUS = 2
_INITIALIZE_PHONEME_EVENTS = 0x0001
_CHARS_UTF8 = 1
_PHONEMES = 0x100
_ENDPAUSE = 0x1000
_POS_CHARACTER = 1
_RATE_PARAMETER = 1  # espeakRATE
_EVENT_NAMES = {
    1: "word", 2: "sentence", 3: "mark", 4: "play", 5: "end", 6: "msg_terminated",
    7: "phoneme", 8: "samplerate",
}
_EVENT_PHONEME = 7
# Audio buffer per callback.  Event positions are exact whatever this is; 100 ms
# keeps the number of Python callbacks low (30 s of speech = 300 calls).
_BUFFER_MS = 100

#: espeak-ng's rate limits (espeakRATE_MINIMUM / _MAXIMUM / _NORMAL), words per minute.
RATE_MIN_WPM = 80
RATE_MAX_WPM = 450
RATE_NORMAL_WPM = 175
# At exactly 450 wpm espeak-ng 1.52 hands the audio to its "sonic" time-stretcher and
# the event stamps stop matching the audio (measured: out of order, and 235 samples
# past the end of a 0.59 s utterance).  449 wpm is the fastest rate with exact
# stamps, so 450 is spoken at 449 (0.2 % slower).
_RATE_MAX_RELIABLE_WPM = 449

# --- alphabet tables ------------------------------------------------------------
#: ARPAbet vowel -> (stressed form, unstressed form) in espeak-ng en-us mnemonics.
VOWEL_TO_ESPEAK = {
    "AA": ("A:", "A:"), "AE": ("a", "a"), "AH": ("V", "@"), "AO": ("O:", "O:"),
    "AW": ("aU", "aU"), "AY": ("aI", "aI"), "EH": ("E", "E"), "ER": ("3:", "3"),
    "EY": ("eI", "eI"), "IH": ("I", "I"), "IY": ("i:", "i"), "OW": ("oU", "oU"),
    "OY": ("OI", "OI"), "UH": ("U", "U"), "UW": ("u:", "u:"),
}
#: ARPAbet consonant -> espeak-ng mnemonic.
CONSONANT_TO_ESPEAK = {
    "B": "b", "CH": "tS", "D": "d", "DH": "D", "F": "f", "G": "g", "HH": "h", "JH": "dZ",
    "K": "k", "L": "l", "M": "m", "N": "n", "NG": "N", "P": "p", "R": "r", "S": "s",
    "SH": "S", "T": "t", "TH": "T", "V": "v", "W": "w", "Y": "j", "Z": "z", "ZH": "Z",
}
#: vowel + post-vocalic R -> one r-coloured espeak-ng vowel (stressed, unstressed).
R_COLOURED_TO_ESPEAK = {
    "AA": ("A@", "A@"), "AO": ("o@", "o@"), "OW": ("o@", "o@"), "EH": ("e@", "e@"),
    "EY": ("e@", "e@"), "IH": ("i@3", "i@3"), "IY": ("i@3", "i@3"), "UH": ("U@", "U@"),
    "UW": ("U@", "U@"), "AY": ("aI3", "aI3"), "ER": ("3:", "3"), "AH": ("3:", "3"),
}
#: R after a vowel with no r-coloured form (AE, AW, OY) is spoken as this mnemonic.
R_AFTER_OTHER_VOWEL = "3"

#: Share of a merged r-coloured vowel's interval given to the vowel (the rest is R).
#: Tuned against espeak-ng 1.52 en-us at 175 wpm: an r-coloured vowel is 4-50 %
#: longer than the plain vowel (A@ 317 ms vs A: 277 ms, U@ 299 vs U 194), and its
#: formants glide to the r target over the second part; 0.7 puts the R at the glide.
R_VOWEL_FRACTION = 0.7
#: Share of the preceding vowel's interval given to a zero-length final L/R.
#: Measured on espeak-ng 1.52 en-us at 175 wpm: a pre-pausal vowel + l is 13-35 %
#: (mean about 20 %) longer than the vowel alone (b'A:l 317 ms vs b'A: 277 ms,
#: b'i:l 298 vs 233, b'eIl 334 vs 268).
LIQUID_FRACTION = 0.2
# A liquid event shorter than this is treated as "zero length" (espeak-ng reports 0).
_LIQUID_MIN_S = 0.005

#: espeak-ng mnemonic -> ARPAbet (context free).  Covers everything espeak-ng's en-us
#: rules produced for 20 000 random CMUdict words, plus the planned mnemonics.
ESPEAK_TO_ARPABET: dict[str, tuple[str, ...]] = {
    # vowels
    "A:": ("AA",), "0": ("AA",), "a": ("AE",), "aa": ("AE",), "V": ("AH",), "@": ("AH",),
    "@2": ("AH",), "@5": ("AH",), "@-": ("AH",), "a#": ("AH",), "O:": ("AO",), "O2": ("AO",),
    "O": ("AO",), "aU": ("AW",), "aI": ("AY",), "E": ("EH",), "e": ("EH",), "E:": ("EH",),
    "3:": ("ER",), "3": ("ER",), "eI": ("EY",), "I": ("IH",), "I2": ("IH",), "I#": ("IH",),
    "i:": ("IY",), "i": ("IY",), "oU": ("OW",), "o": ("OW",), "OI": ("OY",), "U": ("UH",),
    "u:": ("UW",), "u": ("UW",), "a:": ("AA",),
    # r-coloured and other two-phoneme vowels
    "A@": ("AA", "R"), "o@": ("AO", "R"), "O@": ("AO", "R"), "e@": ("EH", "R"),
    "i@3": ("IH", "R"), "U@": ("UH", "R"), "aI3": ("AY", "ER"), "i@": ("IY", "AH"),
    "aI@": ("AY", "AH"), "aU@": ("AW", "AH"), "@L": ("AH", "L"), "n-": ("AH", "N"),
    # consonants
    "b": ("B",), "tS": ("CH",), "d": ("D",), "D": ("DH",), "f": ("F",), "g": ("G",),
    "h": ("HH",), "dZ": ("JH",), "k": ("K",), "x": ("K",), "l": ("L",), "l#": ("L",),
    "m": ("M",), "n": ("N",), "N": ("NG",), "p": ("P",), "r": ("R",), "r-": ("R",),
    "s": ("S",), "S": ("SH",), "t": ("T",), "t#": ("T",), "t2": ("T",), "?": ("T",),
    "T": ("TH",), "v": ("V",), "w": ("W",), "j": ("Y",), "z": ("Z",), "Z": ("ZH",),
    # espeak-ng's hiatus glide between vowels: no ARPAbet phoneme of its own
    ";": (),
}

#: Realized event mnemonic -> planned mnemonics it is an allophone of (espeak-ng's
#: own context rules applied to phoneme input).
ALLOPHONES: dict[str, frozenset[str]] = {
    k: frozenset(v)
    for k, v in {
        "t#": {"t", "d"}, "?": {"t"}, "t2": {"t"}, "d#": {"d"}, "i": {"i:", "I"}, "I2": {"I"},
        "I#": {"I"}, "@2": {"@", "V"}, "@5": {"@", "V"}, "a#": {"@", "V"}, "r-": {"r"},
        "l#": {"l"}, "n-": {"n"}, "0": {"A:"}, "O2": {"O:"}, "O": {"O:"}, "aa": {"a"},
        "u": {"u:"}, "3": {"3:", "@"}, "3:": {"3"}, "@": {"V"}, "V": {"@"}, "i:": {"i"},
        "I": {"i"}, "A:": {"0"}, "N": {"n"}, "O@": {"o@"}, "o@": {"O@"}, "i@": {"i@3"}, "i@3": {"i@"},
    }.items()
}
#: Allophones that are a different ARPAbet phoneme, so the timeline shows what was said:
#: n assimilated to [N] before k/g, and word-final unstressed I tensed to the happy
#: vowel i (CMUdict's IY0).  Not relabelled: the r-coloured schwa espeak-ng makes of
#: @ before an r ("the red"), which is anticipation of the R that follows anyway.
_RELABELLED_ALLOPHONES = {("N", "n"): "NG", ("i", "I"): "IY"}
_LIQUIDS = frozenset(("L", "R"))
_SONORANTS = VOWELS | _LIQUIDS
_STRESS_MARKS = {"'": 1, ",": 2}
_IGNORED_MARKS = "%=~"


# --- ctypes binding -------------------------------------------------------------
class _EventId(ctypes.Union):
    _fields_ = [("number", ctypes.c_int), ("name", ctypes.c_char_p), ("string", ctypes.c_char * 8)]


class _Event(ctypes.Structure):
    _fields_ = [
        ("type", ctypes.c_int),
        ("unique_identifier", ctypes.c_uint),
        ("text_position", ctypes.c_int),
        ("length", ctypes.c_int),
        ("audio_position", ctypes.c_int),
        ("sample", ctypes.c_int),
        ("user_data", ctypes.c_void_p),
        ("id", _EventId),
    ]


class _Voice(ctypes.Structure):
    _fields_ = [
        ("name", ctypes.c_char_p),
        ("languages", ctypes.c_char_p),
        ("identifier", ctypes.c_char_p),
        ("gender", ctypes.c_ubyte),
        ("age", ctypes.c_ubyte),
        ("variant", ctypes.c_ubyte),
        ("xx1", ctypes.c_ubyte),
        ("score", ctypes.c_int),
        ("spare", ctypes.c_void_p),
    ]


_SynthCallback = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.POINTER(ctypes.c_short), ctypes.c_int, ctypes.POINTER(_Event))


@dataclass(frozen=True)
class EspeakEvent:
    """One espeak-ng synthesis event.

    Attributes
    ----------
    kind : str
        ``"phoneme"``, ``"word"``, ``"sentence"``, ``"end"``, ``"msg_terminated"``, ...
    sample : int
        Output sample index at which the event occurs.
    audio_position_ms : int
        espeak-ng's own millisecond position.
    text_position : int
        Character position in the input (1-based, espeak-ng's convention).
    name : str or None
        Phoneme mnemonic with its stress mark (``"'V"``) for phoneme events.
    number : int or None
        Word/sentence number for word and sentence events.
    """

    kind: str
    sample: int
    audio_position_ms: int
    text_position: int
    name: str | None = None
    number: int | None = None


@dataclass(frozen=True)
class RawSynthesis:
    """espeak-ng's output for one input string.

    Attributes
    ----------
    audio : ndarray of int16, shape (n_samples,)
    events : tuple of EspeakEvent
    sample_rate_hz : int
    """

    audio: np.ndarray
    events: tuple[EspeakEvent, ...]
    sample_rate_hz: int

    @property
    def phoneme_events(self) -> tuple[EspeakEvent, ...]:
        return tuple(e for e in self.events if e.kind == "phoneme")


class _Engine:
    """The process-wide espeak-ng instance.  Every call must hold :data:`_LOCK`."""

    def __init__(self) -> None:
        try:
            import espeakng_loader
        except ImportError as exc:
            raise SpeechEngineError("espeakng_loader is not installed; pip install espeakng-loader") from exc
        lib_path = espeakng_loader.get_library_path()
        data_path = espeakng_loader.get_data_path()
        try:
            lib = ctypes.CDLL(lib_path)
        except OSError as exc:
            raise SpeechEngineError(f"cannot load espeak-ng library {lib_path!r}: {exc}") from exc
        lib.espeak_Initialize.argtypes = [ctypes.c_int, ctypes.c_int, ctypes.c_char_p, ctypes.c_int]
        lib.espeak_Initialize.restype = ctypes.c_int
        lib.espeak_SetSynthCallback.argtypes = [_SynthCallback]
        lib.espeak_SetSynthCallback.restype = None
        lib.espeak_Synth.argtypes = [
            ctypes.c_void_p, ctypes.c_size_t, ctypes.c_uint, ctypes.c_int, ctypes.c_uint, ctypes.c_uint,
            ctypes.POINTER(ctypes.c_uint), ctypes.c_void_p,
        ]
        lib.espeak_Synth.restype = ctypes.c_int
        lib.espeak_Synchronize.restype = ctypes.c_int
        lib.espeak_SetVoiceByName.argtypes = [ctypes.c_char_p]
        lib.espeak_SetVoiceByName.restype = ctypes.c_int
        lib.espeak_GetCurrentVoice.restype = ctypes.POINTER(_Voice)
        lib.espeak_ListVoices.argtypes = [ctypes.c_void_p]
        lib.espeak_ListVoices.restype = ctypes.POINTER(ctypes.POINTER(_Voice))
        lib.espeak_SetParameter.argtypes = [ctypes.c_int, ctypes.c_int, ctypes.c_int]
        lib.espeak_SetParameter.restype = ctypes.c_int
        lib.espeak_TextToPhonemes.argtypes = [ctypes.POINTER(ctypes.c_void_p), ctypes.c_int, ctypes.c_int]
        lib.espeak_TextToPhonemes.restype = ctypes.c_char_p
        rate = lib.espeak_Initialize(
            _AUDIO_OUTPUT_SYNCHRONOUS, _BUFFER_MS, os.fsencode(data_path), _INITIALIZE_PHONEME_EVENTS
        )
        if rate <= 0:
            raise SpeechEngineError(f"espeak_Initialize failed (returned {rate}) with data path {data_path!r}")
        self.lib = lib
        self.sample_rate_hz = int(rate)
        self._chunks: list[bytes] = []
        self._events: list[EspeakEvent] = []
        self._callback_error: BaseException | None = None
        self._callback = _SynthCallback(self._on_synth)  # kept alive: espeak-ng holds the pointer
        lib.espeak_SetSynthCallback(self._callback)
        self.voice: str | None = None
        # espeak-ng needs a voice before any synthesis or TextToPhonemes call
        # (without one, espeak_TextToPhonemes dereferences a null translator).
        if lib.espeak_SetVoiceByName(b"en-us") != 0:
            raise SpeechEngineError(f"espeak-ng data at {data_path!r} has no 'en-us' voice")
        self.voice = "en-us"
        self.checked_voices: set[str] = set()
        logger.debug("espeak-ng initialized from %s: %d Hz", lib_path, rate)

    def _on_synth(self, wav, n_samples, events) -> int:
        try:
            if n_samples > 0 and wav:
                self._chunks.append(ctypes.string_at(wav, n_samples * 2))
            i = 0
            while events and events[i].type != 0:
                ev = events[i]
                kind = _EVENT_NAMES.get(ev.type, f"type{ev.type}")
                name = number = None
                if ev.type == _EVENT_PHONEME:
                    name = bytes(ev.id.string).split(b"\0", 1)[0].decode("utf-8", "replace")
                elif ev.type in (1, 2, 5, 6, 8):
                    number = int(ev.id.number)
                self._events.append(
                    EspeakEvent(kind, int(ev.sample), int(ev.audio_position), int(ev.text_position), name, number)
                )
                i += 1
        except BaseException as exc:  # never let an exception cross the C boundary
            self._callback_error = exc
            return 1
        return 0

    def voices(self) -> list[tuple[str, str, str]]:
        """(name, language, identifier) of every installed voice."""
        out = []
        table = self.lib.espeak_ListVoices(None)
        i = 0
        while table[i]:
            v = table[i].contents
            langs = v.languages or b""
            out.append(
                (
                    (v.name or b"").decode("utf-8", "replace"),
                    langs[1:].decode("utf-8", "replace"),
                    (v.identifier or b"").decode("utf-8", "replace"),
                )
            )
            i += 1
        return out

    def _set_voice(self, voice: str) -> bool:
        """Select ``voice`` by name, language or identifier (plus ``+variant``)."""
        if self.lib.espeak_SetVoiceByName(voice.encode("utf-8")) == 0:
            return True
        # espeak_SetVoiceByName matches file names, which differ from some languages
        # ("en-gb" lives in the file "gmw/en"): resolve through the voice list.
        base, plus, variant = voice.partition("+")
        for name, language, identifier in self.voices():
            if base.lower() in (language.lower(), name.lower(), identifier.lower()):
                return self.lib.espeak_SetVoiceByName((identifier + plus + variant).encode("utf-8")) == 0
        return False

    def select_voice(self, voice: str) -> None:
        if voice == self.voice:
            return
        if not isinstance(voice, str) or not voice.strip() or "\0" in voice:
            raise InputError(f"voice {voice!r} must be a non-empty string such as 'en-us'")
        if not self._set_voice(voice):
            self._restore_voice()
            raise InputError(f"unknown espeak-ng voice {voice!r}; expected one of {', '.join(english_voices())}")
        current = self.lib.espeak_GetCurrentVoice()
        language = (current.contents.languages or b"  ")[1:].decode("utf-8", "replace") if current else ""
        if not language.startswith("en"):
            self._restore_voice()
            raise InputError(
                f"voice {voice!r} speaks {language!r}; the ARPAbet tables need an English voice,"
                f" one of {', '.join(english_voices())}"
            )
        if voice not in self.checked_voices:
            missing = self._missing_mnemonics()
            if missing:
                self._restore_voice()
                raise InputError(
                    f"voice {voice!r} lacks the espeak-ng phonemes {' '.join(missing)} that the ARPAbet"
                    f" table uses; expected one of {', '.join(english_voices())}"
                )
            self.checked_voices.add(voice)
        self.voice = voice

    def _restore_voice(self) -> None:
        previous = self.voice or "en-us"
        self.voice = None
        if self._set_voice(previous):
            self.voice = previous

    def _missing_mnemonics(self) -> list[str]:
        """Table mnemonics the current voice does not know.

        espeak-ng silently drops an unknown mnemonic *and the rest of its word*, so each
        mnemonic is spoken in a word that ends in a sentinel ``s``; a lost sentinel means
        an unknown mnemonic.  Accent rules that merely realize a mnemonic differently
        (en-gb ``aI3`` -> ``aI@``, h-dropping) are not failures: the alignment copes.
        """
        vowels = {m for pair in (*VOWEL_TO_ESPEAK.values(), *R_COLOURED_TO_ESPEAK.values()) for m in pair}
        vowels.add(R_AFTER_OTHER_VOWEL)
        words = [f"'{m}|s" for m in sorted(vowels)]
        words += [f"'A:|{m}|s" for m in sorted(set(CONSONANT_TO_ESPEAK.values()))]
        missing = []
        for word in words:
            raw = self.synth(f"[[{word}]]", flags=_PHONEMES, rate_wpm=RATE_NORMAL_WPM)
            if "s" not in [_strip_mark(e.name or "")[0] for e in raw.phoneme_events]:
                missing.append(word.split("|")[-2].lstrip("'"))
        return missing

    def synth(self, text: str, *, flags: int, rate_wpm: int) -> RawSynthesis:
        self.lib.espeak_SetParameter(_RATE_PARAMETER, min(int(rate_wpm), _RATE_MAX_RELIABLE_WPM), 0)
        self._chunks, self._events, self._callback_error = [], [], None
        data = text.encode("utf-8") + b"\0"
        buf = ctypes.create_string_buffer(data, len(data))
        status = self.lib.espeak_Synth(buf, len(data), 0, _POS_CHARACTER, 0, flags | _CHARS_UTF8, None, None)
        if status != 0:
            raise SpeechEngineError(f"espeak_Synth returned {status} for {text[:80]!r}")
        status = self.lib.espeak_Synchronize()
        if self._callback_error is not None:
            raise SpeechEngineError(f"espeak-ng callback failed: {self._callback_error}") from self._callback_error
        if status != 0:
            raise SpeechEngineError(f"espeak_Synchronize returned {status}")
        audio = np.frombuffer(b"".join(self._chunks), dtype=np.int16).copy()
        events = tuple(self._events)
        self._chunks, self._events = [], []
        return RawSynthesis(audio, events, self.sample_rate_hz)

    def text_to_phonemes(self, text: str) -> str:
        data = text.encode("utf-8") + b"\0"
        buf = ctypes.create_string_buffer(data, len(data))
        ptr = ctypes.c_void_p(ctypes.addressof(buf))
        # phonememode: bits 8-23 hold the separator between phonemes ('|').
        mode = ord("|") << 8
        parts = []
        for _ in range(10_000):  # one clause per call; bounded in case of a library bug
            if not ptr.value:
                break
            result = self.lib.espeak_TextToPhonemes(ctypes.byref(ptr), _CHARS_UTF8, mode)
            if result:
                parts.append(result.decode("utf-8", "replace"))
        return " ".join(p.strip() for p in parts if p.strip())


_LOCK = threading.RLock()
_ENGINE: _Engine | None = None


def _engine() -> _Engine:
    global _ENGINE
    if _ENGINE is None:
        _ENGINE = _Engine()
    return _ENGINE


def sample_rate_hz() -> int:
    """espeak-ng's output sample rate (initializes espeak-ng if needed)."""
    with _LOCK:
        return _engine().sample_rate_hz


def english_voices() -> tuple[str, ...]:
    """Languages of the installed English espeak-ng voices (valid ``voice=`` values), sorted."""
    with _LOCK:
        return tuple(sorted({lang for _, lang, _ in _engine().voices() if lang.startswith("en")}))


# --- planning: ARPAbet -> espeak-ng ---------------------------------------------
@dataclass(frozen=True)
class _PlanItem:
    mnemonic: str  # without stress mark
    mark: str  # "'", "," or ""
    phones: tuple[int, ...]  # indices into the flat phone list


@dataclass(frozen=True)
class _FlatPhone:
    base: str
    stress: int | None
    word: str
    word_index: int


def _validated_words(words: Sequence[Sequence[str]]) -> list[list[tuple[str, int | None]]]:
    out = []
    for w, word in enumerate(words):
        if isinstance(word, str):
            word = word.split()
        if len(word) == 0:
            raise InputError(f"word {w + 1} has no phonemes; expected at least one ARPAbet symbol")
        parsed = []
        for k, sym in enumerate(word):
            if not isinstance(sym, str):
                raise InputError(f"phoneme {k + 1} of word {w + 1} is {sym!r}; expected an ARPAbet string")
            try:
                parsed.append(split_stress(sym))
            except InputError as exc:
                raise InputError(f"word {w + 1}, phoneme {k + 1}: {exc}") from exc
        out.append(parsed)
    return out


def _plan_word(phones: list[tuple[str, int | None]], offset: int) -> list[_PlanItem]:
    items: list[_PlanItem] = []
    i = 0
    while i < len(phones):
        base, stress = phones[i]
        mark = "'" if stress == 1 else "," if stress == 2 else ""
        if base in VOWELS:
            reduced = stress == 0
            nxt = phones[i + 1][0] if i + 1 < len(phones) else None
            after = phones[i + 2][0] if i + 2 < len(phones) else None
            if nxt == "R" and (after is None or after not in VOWELS):
                if base in R_COLOURED_TO_ESPEAK:
                    mnemonic = R_COLOURED_TO_ESPEAK[base][1 if reduced else 0]
                    items.append(_PlanItem(mnemonic, mark, (offset + i, offset + i + 1)))
                else:
                    items.append(_PlanItem(VOWEL_TO_ESPEAK[base][1 if reduced else 0], mark, (offset + i,)))
                    items.append(_PlanItem(R_AFTER_OTHER_VOWEL, "", (offset + i + 1,)))
                i += 2
                continue
            items.append(_PlanItem(VOWEL_TO_ESPEAK[base][1 if reduced else 0], mark, (offset + i,)))
        else:
            items.append(_PlanItem(CONSONANT_TO_ESPEAK[base], "", (offset + i,)))
        i += 1
    return items


def _plan(words: list[list[tuple[str, int | None]]]) -> tuple[list[_PlanItem], str]:
    items: list[_PlanItem] = []
    spelled = []
    offset = 0
    for phones in words:
        word_items = _plan_word(phones, offset)
        spelled.append("|".join(it.mark + it.mnemonic for it in word_items))
        items += word_items
        offset += len(phones)
    return items, " ".join(spelled)


def arpabet_to_espeak(words: Sequence[Sequence[str]] | str) -> str:
    """espeak-ng en-us phoneme input (the text inside ``[[...]]``) for ARPAbet words.

    Parameters
    ----------
    words : sequence of sequence of str, or str
        ARPAbet words (stress digits optional), or a phoneme string as accepted by
        :func:`synth.speech.lexicon.parse_phoneme_string`.

    Returns
    -------
    str
        Words separated by spaces, mnemonics by ``|``, stress marks before vowels:
        ``arpabet_to_espeak("W AH1 T S  AH1 P")`` -> ``"w|'V|t|s 'V|p"``.
    """
    if isinstance(words, str):
        words = parse_phoneme_string(words)
    return _plan(_validated_words(words))[1]


def espeak_to_arpabet(phonemes: str) -> tuple[tuple[str, ...], ...]:
    """ARPAbet (with stress) for espeak-ng mnemonics.

    Parameters
    ----------
    phonemes : str
        Words separated by spaces, mnemonics by ``|`` (the format of
        :func:`arpabet_to_espeak` and of ``espeak_TextToPhonemes`` with ``|`` as
        separator).  Pause mnemonics (``_``, ``_:``) are skipped.

    Returns
    -------
    tuple of tuple of str
        One tuple per word that has phonemes.  Vowels get stress 1 after ``'``,
        2 after ``,``, else 0.

    Raises
    ------
    InputError
        For a mnemonic with no ARPAbet equivalent (named).
    """
    out: list[tuple[str, ...]] = []
    for word in phonemes.split():
        arpa: list[str] = []
        tokens = word.split("|")
        for token_index, token in enumerate(tokens):
            stress = 0
            while token and (token[0] in _STRESS_MARKS or token[0] in _IGNORED_MARKS):
                stress = _STRESS_MARKS.get(token[0], stress)
                token = token[1:]
            if not token or token.startswith("_"):
                continue
            if token not in ESPEAK_TO_ARPABET:
                raise InputError(
                    f"espeak-ng phoneme {token!r} (in {phonemes!r}) has no ARPAbet equivalent;"
                    f" known: {' '.join(sorted(ESPEAK_TO_ARPABET))}"
                )
            if token == "r-" and arpa and arpa[-1] in ("R", "ER", "ER0", "ER1", "ER2"):
                continue  # linking r after an r-coloured vowel: already there
            bases = ESPEAK_TO_ARPABET[token]
            following = _strip_mark(tokens[token_index + 1])[0] if token_index + 1 < len(tokens) else ""
            if token == "i@" and following in ("r", "r-"):
                bases = ("IH",)  # the NEAR vowel before r: "zero" z'i@roU = Z IH1 R OW0
            for k, base in enumerate(bases):
                # In two-vowel mnemonics (aI3, i@) only the first vowel carries the stress.
                arpa.append(f"{base}{stress if k == 0 else 0}" if base in VOWELS else base)
        if arpa:
            out.append(tuple(arpa))
    return tuple(out)


def espeak_g2p(word: str, *, voice: str = "en-us") -> tuple[str, ...]:
    """espeak-ng's own pronunciation of ``word``, as ARPAbet with stress.

    Raises
    ------
    InputError
        If espeak-ng produces no phonemes, or one with no ARPAbet equivalent.
    """
    if not isinstance(word, str) or not word.strip() or "\0" in word:
        raise InputError(f"word {word!r} is empty; expected at least one letter")
    with _LOCK:
        engine = _engine()
        engine.select_voice(voice)
        spelled = engine.text_to_phonemes(word)
    words = espeak_to_arpabet(spelled)
    flat = tuple(p for w in words for p in w)
    if not flat:
        raise InputError(f"espeak-ng has no pronunciation for word {word!r} (phonemes {spelled!r})")
    logger.debug("espeak-ng g2p %r -> %r -> %s", word, spelled, " ".join(flat))
    return flat


# --- running espeak-ng ----------------------------------------------------------
def _check_rate(rate_wpm) -> int:
    if isinstance(rate_wpm, bool) or not isinstance(rate_wpm, (int, float, np.integer, np.floating)):
        raise InputError(f"rate_wpm {rate_wpm!r} must be a number in {RATE_MIN_WPM}..{RATE_MAX_WPM} words per minute")
    if not (np.isfinite(rate_wpm) and RATE_MIN_WPM <= rate_wpm <= RATE_MAX_WPM):
        raise InputError(f"rate_wpm {rate_wpm!r} is outside espeak-ng's range {RATE_MIN_WPM}..{RATE_MAX_WPM} words per minute")
    return int(round(float(rate_wpm)))


def synthesize_raw(
    text: str, *, voice: str = "en-us", rate_wpm: float = RATE_NORMAL_WPM, end_pause: bool = False
) -> RawSynthesis:
    """Run espeak-ng on ``text`` (``[[...]]`` phoneme input allowed) and return audio and events.

    Parameters
    ----------
    text : str
        Text for espeak-ng; phoneme mnemonics inside ``[[ ]]``.
    voice : str
        An English espeak-ng voice (:func:`english_voices`).
    rate_wpm : float
        Speaking rate, 80..450 words per minute.
    end_pause : bool
        Let espeak-ng append its end-of-sentence pause.

    Returns
    -------
    RawSynthesis
    """
    if not isinstance(text, str) or "\0" in text:
        raise InputError(f"text {text!r} must be a str without NUL characters")
    rate = _check_rate(rate_wpm)
    with _LOCK:
        engine = _engine()
        engine.select_voice(voice)
        return engine.synth(text, flags=_PHONEMES | (_ENDPAUSE if end_pause else 0), rate_wpm=rate)


def _onsets(raw: RawSynthesis, events: Sequence[EspeakEvent]) -> list[int]:
    """Sample onsets of events, monotone and inside the audio."""
    n = len(raw.audio)
    stamps = [e.sample for e in events]
    if stamps != sorted(stamps) or (stamps and stamps[-1] > n):
        logger.warning("espeak-ng event stamps are out of order or past the audio end (%d samples); clamped", n)
    tolerance = raw.sample_rate_hz // 1000 + 2  # the ms field is truncated to whole ms
    out = []
    last = 0
    for ev in events:
        from_ms = ev.audio_position_ms * raw.sample_rate_hz // 1000
        onset = ev.sample if abs(ev.sample - from_ms) <= tolerance else from_ms
        onset = min(max(onset, last), n)
        out.append(onset)
        last = onset
    return out


def _same_phoneme(realized: str, planned: str) -> bool:
    return realized == planned or planned in ALLOPHONES.get(realized, ())


def _align(realized: list[str], planned: list[str]) -> list[tuple[int | None, int | None]]:
    """Minimum-edit alignment: pairs (event index or None, plan index or None) in order."""
    n, m = len(realized), len(planned)
    if n == m and all(_same_phoneme(r, p) for r, p in zip(realized, planned)):
        return [(i, i) for i in range(n)]
    cost = np.zeros((n + 1, m + 1), dtype=np.int32)
    cost[:, 0] = np.arange(n + 1)
    cost[0, :] = np.arange(m + 1)
    for i in range(1, n + 1):
        r = realized[i - 1]
        row, prev = cost[i], cost[i - 1]
        for j in range(1, m + 1):
            sub = prev[j - 1] + (0 if _same_phoneme(r, planned[j - 1]) else 1)
            row[j] = min(sub, prev[j] + 1, row[j - 1] + 1)
    pairs = []
    i, j = n, m
    while i > 0 or j > 0:
        if i > 0 and j > 0 and cost[i, j] == cost[i - 1, j - 1] + (0 if _same_phoneme(realized[i - 1], planned[j - 1]) else 1):
            pairs.append((i - 1, j - 1))
            i, j = i - 1, j - 1
        elif i > 0 and cost[i, j] == cost[i - 1, j] + 1:
            pairs.append((i - 1, None))
            i -= 1
        else:
            pairs.append((None, j - 1))
            j -= 1
    return pairs[::-1]


def _strip_mark(name: str) -> tuple[str, int]:
    stress = 0
    while name and (name[0] in _STRESS_MARKS or name[0] in _IGNORED_MARKS):
        stress = _STRESS_MARKS.get(name[0], stress)
        name = name[1:]
    return name, stress


def _clause_segments(raw: RawSynthesis, plan: list[_PlanItem], flat: list[_FlatPhone]) -> list[list]:
    """Phone intervals of one clause, in samples.

    Returns rows ``[flat index or SILENCE, start, end, stress espeak-ng gave, ARPAbet
    heard instead or None]``, contiguous from 0 to ``len(raw.audio)``.
    """
    events = list(raw.phoneme_events)
    onsets = _onsets(raw, events)
    n = len(raw.audio)
    ends = onsets[1:] + [n]
    names = [_strip_mark(e.name or "") for e in events]
    is_pause = [nm.startswith("_") or not nm for nm, _ in names]
    speech = [k for k in range(len(events)) if not is_pause[k]]
    pairs = _align([names[k][0] for k in speech], [it.mnemonic for it in plan])

    owner: dict[int, int] = {}  # event index -> plan index
    realized: dict[int, str] = {}  # plan index -> mnemonic espeak-ng reported for it
    edits = []
    for ei, pj in pairs:
        if ei is not None and pj is not None:
            owner[speech[ei]] = pj
            realized[pj] = names[speech[ei]][0]
            if not _same_phoneme(names[speech[ei]][0], plan[pj].mnemonic):
                edits.append(f"{plan[pj].mnemonic}->{names[speech[ei]][0]}")
        elif ei is not None:
            edits.append(f"+{names[speech[ei]][0]}")
        else:
            edits.append(f"-{plan[pj].mnemonic}")
    # Extra events join the planned phoneme next to them (not across a pause).
    for ei, pj in pairs:
        if ei is None or pj is not None:
            continue
        k = speech[ei]
        if k - 1 >= 0 and (k - 1) in owner:
            owner[k] = owner[k - 1]
        elif k + 1 < len(events) and (k + 1) in owner:
            owner[k] = owner[k + 1]
    if edits:
        logger.info("espeak-ng events differ from the plan: %s", " ".join(edits))

    # Plan-level segments in time order.
    segments: list[list] = []
    if not events or onsets[0] > 0:
        segments.append([SILENCE, 0, onsets[0] if events else n, None])
    for k, ev in enumerate(events):
        if k in owner:
            label = ("plan", owner[k])
        else:
            label = SILENCE
        stress = names[k][1]
        if segments and segments[-1][0] == label:
            segments[-1][2] = ends[k]
        else:
            segments.append([label, onsets[k], ends[k], stress])
    if plan and not any(seg[0] != SILENCE for seg in segments):
        raise SpeechEngineError(
            f"espeak-ng rendered no phonemes for {len(plan)} planned ones"
            f" ({' '.join(it.mnemonic for it in plan)})"
        )
    # Planned phonemes espeak-ng did not render get zero length where they belong.
    out: list[list] = []
    expected = 0
    for seg in segments:
        if seg[0] != SILENCE:
            j = seg[0][1]
            out += [[("plan", q), seg[1], seg[1], 0] for q in range(expected, j)]
            expected = j + 1
        out.append(seg)
    if expected < len(plan):
        last = max(k for k, seg in enumerate(out) if seg[0] != SILENCE)
        at = out[last][2]
        out[last + 1 : last + 1] = [[("plan", q), at, at, 0] for q in range(expected, len(plan))]

    # Expand plan items into ARPAbet phones.
    phones: list[list] = []
    for label, start, end, stress in out:
        if label == SILENCE:
            if end > start:
                if phones and phones[-1][0] == SILENCE:
                    phones[-1][2] = end
                else:
                    phones.append([SILENCE, start, end, None, None])
            continue
        item = plan[label[1]]
        if len(item.phones) == 1:
            heard = _heard_as(realized.get(label[1]), item.mnemonic, flat[item.phones[0]].base)
            phones.append([item.phones[0], start, end, stress, heard])
        else:
            split = start + int(round(R_VOWEL_FRACTION * (end - start)))
            phones.append([item.phones[0], start, split, stress, None])
            phones.append([item.phones[1], split, end, 0, None])
    # Zero-length liquids take a share of the vowel (or liquid) before them.
    min_len = int(_LIQUID_MIN_S * raw.sample_rate_hz)
    for k in range(1, len(phones)):
        cur, prev = phones[k], phones[k - 1]
        if cur[0] == SILENCE or prev[0] == SILENCE:
            continue
        if (
            flat[cur[0]].base in _LIQUIDS
            and cur[2] - cur[1] < min_len
            and flat[prev[0]].base in _SONORANTS
            and flat[cur[0]].word_index == flat[prev[0]].word_index
        ):
            new_start = prev[2] - int(round(LIQUID_FRACTION * (prev[2] - prev[1])))
            prev[2] = new_start
            cur[1] = new_start
    return phones


def _heard_as(realized: str | None, planned: str, base: str) -> str | None:
    """ARPAbet of what espeak-ng said instead of ``base``, or None if it said ``base``."""
    if realized is None or realized == planned:
        return None
    if planned in ALLOPHONES.get(realized, ()):
        heard = _RELABELLED_ALLOPHONES.get((realized, planned))
    else:
        mapped = ESPEAK_TO_ARPABET.get(realized, ())
        heard = mapped[0] if len(mapped) == 1 else None
    return heard if heard is not None and heard != base else None


def _clause_input(plan_text: str, mark: str, *, lead_in: bool) -> str:
    # "_:" is espeak-ng's short pause phoneme: it gives the utterance a lead-in silence.
    return "[[" + ("_: " if lead_in else "") + plan_text + "]]" + mark


def _synthesize_clauses(
    clauses: list[tuple[list[str], list[list[tuple[str, int | None]]], str, float]],
    *,
    voice: str,
    rate: int,
) -> Timeline:
    audio_parts: list[np.ndarray] = []
    timeline: list[list] = []  # [phoneme, start, end, stress, word]
    offset = 0
    sr = None
    for c, (labels, words, mark, pause_s) in enumerate(clauses):
        last = c == len(clauses) - 1
        flat = [_FlatPhone(b, s, labels[w], w) for w, phones in enumerate(words) for b, s in phones]
        plan, plan_text = _plan(words)
        espeak_input = _clause_input(plan_text, mark, lead_in=(c == 0))
        with _LOCK:
            engine = _engine()
            engine.select_voice(voice)
            raw = engine.synth(espeak_input, flags=_PHONEMES | (_ENDPAUSE if last else 0), rate_wpm=rate)
        sr = raw.sample_rate_hz
        if not any(e.kind in ("end", "msg_terminated") for e in raw.events):
            logger.warning("espeak-ng sent no END event for %r; the audio may be truncated", espeak_input)
        n_words = sum(e.kind == "word" for e in raw.events)
        if n_words != len(words) + (c == 0):
            logger.debug("espeak-ng reported %d words for %d planned", n_words, len(words) + (c == 0))
        logger.debug("espeak-ng input %r: %d samples, %d phoneme events", espeak_input, len(raw.audio), len(raw.phoneme_events))
        for idx, start, end, stress, heard in _clause_segments(raw, plan, flat):
            if idx == SILENCE:
                row = [SILENCE, start + offset, end + offset, None, None]
            else:
                ph = flat[idx]
                base = heard or ph.base
                if base not in VOWELS:
                    st = None
                elif ph.base in VOWELS and ph.stress is not None:
                    st = ph.stress
                else:
                    st = stress
                row = [base, start + offset, end + offset, st, ph.word]
            if row[0] == SILENCE and timeline and timeline[-1][0] == SILENCE:
                timeline[-1][2] = row[2]
            else:
                timeline.append(row)
        audio_parts.append(raw.audio)
        offset += len(raw.audio)
        if not last and pause_s > 0:
            gap = int(round(pause_s * sr))
            audio_parts.append(np.zeros(gap, dtype=np.int16))
            if timeline and timeline[-1][0] == SILENCE:
                timeline[-1][2] = offset + gap
            else:
                timeline.append([SILENCE, offset, offset + gap, None, None])
            offset += gap
    audio = np.concatenate(audio_parts).astype(np.float32) / 32768.0
    timeline[-1][2] = max(timeline[-1][2], len(audio))
    phones = tuple(Phone(p, s / sr, e / sr, st, w) for p, s, e, st, w in timeline)
    return Timeline(phones, audio, sr)


def _text_clauses(text: str, lexicon: Lexicon, voice: str):
    def known(word: str) -> bool:
        return word in lexicon or cmudict_lookup(word) is not None

    tokens = normalize_text(text, is_known=known)
    clauses = []
    labels: list[str] = []
    words: list[list[tuple[str, int | None]]] = []
    for token in tokens:
        if isinstance(token, Word):
            pron = pronounce(token.text, lexicon=lexicon, voice=voice)
            labels.append(token.text)
            words.append([split_stress(p) for p in pron.phonemes])
        elif isinstance(token, Pause) and words:
            clauses.append((labels, words, "," if token.mark in ",;:" else token.mark, token.duration_s))
            labels, words = [], []
        elif isinstance(token, Pause) and clauses:
            # Two pauses in a row cannot come from normalize_text; keep the longer.
            labels0, words0, mark0, pause0 = clauses[-1]
            clauses[-1] = (labels0, words0, mark0, max(pause0, token.duration_s))
    if words:
        clauses.append((labels, words, ".", 0.0))
    return clauses


def synthesize(
    text: str | None = None,
    *,
    phonemes: str | Sequence[Sequence[str]] | None = None,
    voice: str = "en-us",
    rate_wpm: float = RATE_NORMAL_WPM,
    lexicon: "Lexicon | str | os.PathLike | None" = None,
) -> Timeline:
    """Speak text or ARPAbet with espeak-ng and time every phoneme.

    Parameters
    ----------
    text : str, optional
        Text to speak (normalized by :func:`synth.speech.text.normalize_text`).
    phonemes : str or sequence of sequence of str, optional
        ARPAbet instead of text: a phoneme string (``"W AH1 T S  AH1 P"``, see
        :func:`synth.speech.lexicon.parse_phoneme_string`) or words of symbols.  Spoken as
        one clause.  Exactly one of ``text`` and ``phonemes`` must be given.
    voice : str
        English espeak-ng voice (:func:`english_voices`), default ``"en-us"``.
    rate_wpm : float
        Speaking rate in words per minute, espeak-ng's range 80..450.  Pauses
        between clauses scale with 175 / ``rate_wpm``.
    lexicon : Lexicon, path or None
        Consulted before cmudict; None is the packaged curated lexicon.

    Returns
    -------
    Timeline
        Contiguous phones from 0 s to the end of the audio: ``sil`` first and last
        and at every clause break; every word phoneme exactly once, in order, with
        the word it belongs to (for phoneme input: the word's ARPAbet spelling).
        ``audio`` is float32 mono in [-1, 1], shape (n_samples,), at
        ``sample_rate_hz`` (espeak-ng's 22050 Hz).

    Raises
    ------
    InputError
        Both or neither input, blank text, an unpronounceable word, a bad phoneme,
        ``rate_wpm`` out of range, or an unknown / non-English voice.
    SpeechEngineError
        If espeak-ng cannot be loaded or fails.
    """
    if (text is None) == (phonemes is None):
        raise InputError("give exactly one of text= or phonemes=, got " + ("both" if text is not None else "neither"))
    rate = _check_rate(rate_wpm)
    with _LOCK:
        _engine().select_voice(voice)
    if text is not None:
        if not isinstance(text, str):
            raise InputError(f"text must be a str, got {type(text).__name__}")
        clauses = _text_clauses(text, resolve_lexicon(lexicon), voice)
    else:
        words = parse_phoneme_string(phonemes) if isinstance(phonemes, str) else list(phonemes)
        if not words:
            raise InputError("phonemes= is empty; expected at least one word")
        parsed = _validated_words(words)
        labels = [" ".join(w.split()) if isinstance(w, str) else " ".join(w) for w in words]
        clauses = [(labels, parsed, ".", 0.0)]
    scale = RATE_NORMAL_WPM / rate
    clauses = [(lab, w, mark, pause * scale) for lab, w, mark, pause in clauses]
    return _synthesize_clauses(clauses, voice=voice, rate=rate)


def word_phone_durations(
    words: Sequence[Sequence[str]], *, voice: str = "en-us", rate_wpm: float = RATE_NORMAL_WPM
) -> list[list[float]]:
    """espeak-ng's duration of every phoneme of a word sequence.

    Speaks the words as one clause (``synthesize(phonemes=words)``) and returns,
    per word, the duration of each of its phonemes in seconds -- the same
    numbers as the non-``sil`` phones of that Timeline, regrouped by word.  Meant
    for splitting a word-level alignment (GRID) into phonemes proportionally.

    Parameters
    ----------
    words : sequence of sequence of str
        ARPAbet words, stress digits optional, e.g. ``[["B", "IH1", "N"], ["B", "L", "UW1"]]``.

    Returns
    -------
    list of list of float
        Same shape as ``words``; durations >= 0 (0 only where espeak-ng rendered
        nothing for a phoneme).
    """
    words = [list(w.split()) if isinstance(w, str) else list(w) for w in words]
    timeline = synthesize(phonemes=words, voice=voice, rate_wpm=rate_wpm)
    durations = [p.duration_s for p in timeline.phones if p.phoneme != SILENCE]
    out = []
    k = 0
    for w in words:
        out.append(durations[k : k + len(w)])
        k += len(w)
    if k != len(durations):
        raise SpeechEngineError(f"timeline has {len(durations)} phones for {k} input phonemes")
    return out
