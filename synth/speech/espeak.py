"""The espeak-ng engine, driven through ctypes, and its phoneme alphabet in ARPAbet.

espeak-ng (from ``espeakng_loader``) is loaded and initialized lazily, on the first
call that needs it, once per process; every call into it holds one process-wide
lock, so the functions here are thread-safe (calls are serialized).  The front end
that plans the phonemes and times them is :mod:`synth.speech.tts`.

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
en-us rules produce ("card" -> ``k'A@d``); the front end splits the merged event
between the vowel and the R.  Mnemonics are separated by ``|``, espeak-ng's
separator, so ``t`` + ``S`` (T SH) is not read as ``tS`` (CH).

The context-free reverse table :data:`ESPEAK_TO_ARPABET` (used for espeak-ng's
own grapheme-to-phoneme output, :func:`espeak_g2p`) maps every planned mnemonic
back to its ARPAbet, except that the merged r-coloured vowels of EY R, IY R,
OW R, UW R, AY R map to their nearest CMUdict spelling (EH R, IH R, AO R, UH R,
AY ER).

Voices and limits
-----------------
Any English espeak-ng voice is accepted (:func:`english_voices`; variants such as
``en-us+f3`` too); the table is made for en-us and each voice is checked once for
the mnemonics it uses.  ``rate_wpm`` 450 is spoken at 449: at exactly 450 espeak-ng
1.52 switches to its "sonic" time-stretcher and its event stamps stop matching the
audio.  espeak-ng's pitch flutter keeps running between calls, so synthesizing the
same input twice gives the same phones, words and stress but boundaries that can
differ, usually by < 1 ms, occasionally by one ~10 ms frame of a long vowel.
"""
from __future__ import annotations

import ctypes
import logging
import os
import threading
from dataclasses import dataclass

import numpy as np

from ..core.errors import InputError, SpeechEngineError
from ..core.timeline import VOWELS

logger = logging.getLogger(__name__)

__all__ = [
    "RATE_MIN_WPM",
    "RATE_MAX_WPM",
    "RATE_NORMAL_WPM",
    "VOWEL_TO_ESPEAK",
    "CONSONANT_TO_ESPEAK",
    "R_COLOURED_TO_ESPEAK",
    "R_AFTER_OTHER_VOWEL",
    "ESPEAK_TO_ARPABET",
    "EspeakEvent",
    "RawSynthesis",
    "check_rate_wpm",
    "select_voice",
    "strip_stress_mark",
    "espeak_to_arpabet",
    "espeak_g2p",
    "synthesize_raw",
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
            if "s" not in [strip_stress_mark(e.name or "")[0] for e in raw.phoneme_events]:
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


def select_voice(voice: str) -> None:
    """Select ``voice`` (checked once per process); InputError if unknown, not English or lacking a table mnemonic."""
    with _LOCK:
        _engine().select_voice(voice)


def strip_stress_mark(name: str) -> tuple[str, int]:
    """An event's mnemonic without its marks, and the stress they give (1 for ``'``, 2 for ``,``, else 0)."""
    stress = 0
    while name and (name[0] in _STRESS_MARKS or name[0] in _IGNORED_MARKS):
        stress = _STRESS_MARKS.get(name[0], stress)
        name = name[1:]
    return name, stress


# --- espeak-ng mnemonics -> ARPAbet ----------------------------------------------
def espeak_to_arpabet(phonemes: str) -> tuple[tuple[str, ...], ...]:
    """ARPAbet (with stress) for espeak-ng mnemonics.

    Parameters
    ----------
    phonemes : str
        Words separated by spaces, mnemonics by ``|`` (the format of
        :func:`synth.speech.tts.arpabet_to_espeak` and of ``espeak_TextToPhonemes`` with ``|`` as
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
            token, stress = strip_stress_mark(token)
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
            following = strip_stress_mark(tokens[token_index + 1])[0] if token_index + 1 < len(tokens) else ""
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
def check_rate_wpm(rate_wpm) -> int:
    """espeak-ng's integer rate for ``rate_wpm``; InputError unless a number in 80..450 words per minute."""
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
    rate = check_rate_wpm(rate_wpm)
    with _LOCK:
        engine = _engine()
        engine.select_voice(voice)
        return engine.synth(text, flags=_PHONEMES | (_ENDPAUSE if end_pause else 0), rate_wpm=rate)
