"""Phone-label alphabets: one label of a timing file -> ARPAbet phones with their stress.

Every timing reader passes its labels through :func:`label_to_phones`; :func:`to_arpabet` is the
same conversion for one label, without stress.

Alphabets (:data:`ALPHABETS`)
-----------------------------
Each format has a default (``DEFAULT_ALPHABET`` in :mod:`synth.formats`): ARPAbet for TextGrid,
.lab and JSON (but IPA when some label of the file holds a non-ASCII character, as MFA's IPA
models write ``ɑ``, ``ɹ``, ``ʃ``); SAMPA for .pho (MBROLA us1/en1 symbols); Polly visemes for
Polly; Rhubarb shapes for Rhubarb.  ``alphabet=`` overrides any of these.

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

``sil sp spn pau _ # h# <sil> <sp> <eps>`` (any case), runs of ``_`` and empty labels are
silence, in every alphabet.  An unknown label raises :class:`~synth.core.errors.TimingFormatError`
naming the label.
"""
from __future__ import annotations

import re
import unicodedata
from dataclasses import dataclass

from ..core.errors import InputError, TimingFormatError
from ..core.timeline import ARPABET, SILENCE, VOWELS

__all__ = ["ALPHABETS", "check_alphabet", "label_to_phones", "to_arpabet"]

#: Label alphabets accepted by ``alphabet=``.
ALPHABETS = ("arpabet", "ipa", "sampa", "espeak", "polly", "rhubarb")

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


def check_alphabet(alphabet: str | None, *, allow_none: bool) -> None:
    """Raise :class:`~synth.core.errors.InputError` unless ``alphabet`` is one of
    :data:`ALPHABETS` (or None, when ``allow_none``)."""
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
    check_alphabet(alphabet, allow_none=False)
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

