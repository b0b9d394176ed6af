"""Text normalization: raw text -> words and pauses.

:func:`normalize_text` turns arbitrary Unicode text into a tuple of :class:`Word`
and :class:`Pause` tokens:

* **Case** is folded (``"What's"`` -> ``"what's"``); accents are stripped
  (``"café"`` -> ``"cafe"``); letters with no Latin equivalent (Cyrillic, CJK, ...)
  are dropped with a log message, because the ARPAbet front end cannot say them.
* **Punctuation** becomes pauses.  ``, ; :`` and a free-standing dash are a short
  pause of :data:`SHORT_PAUSE_S`; ``. ! ?`` (and ``…``) a long pause of
  :data:`LONG_PAUSE_S`.  Runs of punctuation merge into one pause (the longer one;
  ``?`` wins over ``!`` over ``.`` so the question intonation survives ``?!``).
  Pauses at the very start are dropped.  The durations are for 175 wpm; the
  synthesizer scales them with the speaking rate.
* **Contractions** (``what's``, ``don't``, ``it's``, ``I'm``, ``we're``, ``can't``)
  stay one word when the lexicon or cmudict knows them (cmudict knows all of
  these), otherwise they are expanded (``can't`` -> ``can not``, ``X'll`` ->
  ``X will``, ``X're`` -> ``X are``, ``X've`` -> ``X have``, ``X'm`` -> ``X am``,
  ``X'd`` -> ``X would``, ``X n't`` -> ``X not``).  An unknown ``X's`` stays one
  word (possessive or "is" cannot be told apart; espeak-ng's rules say it right).
* **Numbers** are read as cardinals: ``2`` -> ``two``, ``42`` -> ``forty two``,
  ``1995`` -> ``one thousand nine hundred ninety five`` (years are *not* read as
  "nineteen ninety five": a cardinal is never wrong, just formal).  ``1,000`` is
  one number, ``3.14`` -> ``three point one four``, ``1st`` -> ``first``,
  ``-5`` -> ``minus five``; numbers with a leading zero or above 10**15 are read
  digit by digit.
* **Hyphens** inside words split them (``well-known`` -> ``well known``).
* **Symbols**: ``&`` ``%`` ``+`` ``=`` ``@`` are read as words; every other
  symbol separates words and is otherwise ignored.

Chosen pause durations (at 175 wpm): short 0.25 s, long 0.5 s.  Why: espeak-ng's
own clause pauses at 175 wpm measure about 0.15 s at a comma and 0.30 s at a
sentence end, which in a talking-head video looks rushed -- the mouth barely
leaves the last phoneme.  0.25 s / 0.5 s sit inside the usual range of pauses in
read English (roughly 0.2-0.4 s at clause breaks, 0.4-0.8 s between sentences)
and give the face time to begin relaxing at a comma and to reach rest at a full
stop.
"""
from __future__ import annotations

import logging
import re
import unicodedata
from dataclasses import dataclass
from typing import Callable, Iterable, Union

from ..core.errors import InputError
from .lexicon import is_known_word

logger = logging.getLogger(__name__)

__all__ = [
    "SHORT_PAUSE_S",
    "LONG_PAUSE_S",
    "Word",
    "Pause",
    "Token",
    "normalize_text",
    "tokens_to_text",
    "number_to_words",
]

#: Pause for ``, ; :`` and dashes, in seconds at 175 wpm (see module docstring).
SHORT_PAUSE_S = 0.25
#: Pause for ``. ! ?``, in seconds at 175 wpm (see module docstring).
LONG_PAUSE_S = 0.5

_SHORT_MARKS = ",;:"
_LONG_MARKS = ".!?"
# Among merged long marks the one that changes intonation most wins.
_MARK_PRIORITY = {"?": 5, "!": 4, ".": 3, ";": 2, ":": 1, ",": 0}


@dataclass(frozen=True)
class Word:
    """One word to pronounce: lower case ASCII letters and inner apostrophes."""

    text: str


@dataclass(frozen=True)
class Pause:
    """A pause from punctuation.

    Attributes
    ----------
    mark : str
        The punctuation that caused it, one of ``, ; : . ! ?`` (a dash becomes ``,``).
    duration_s : float
        Length at 175 wpm, in seconds.
    """

    mark: str
    duration_s: float


#: A normalized token.
Token = Union[Word, Pause]

_ONES = (
    "zero one two three four five six seven eight nine ten eleven twelve thirteen fourteen fifteen"
    " sixteen seventeen eighteen nineteen"
).split()
_TENS = "_ _ twenty thirty forty fifty sixty seventy eighty ninety".split()
_SCALES = ((10**12, "trillion"), (10**9, "billion"), (10**6, "million"), (10**3, "thousand"))
_ORDINAL_WORDS = {
    "one": "first", "two": "second", "three": "third", "five": "fifth", "eight": "eighth",
    "nine": "ninth", "twelve": "twelfth",
}
# Above this, cardinal names stop being helpful: read digit by digit.
_MAX_CARDINAL = 10**15 - 1


def _below_thousand(n: int) -> list[str]:
    words: list[str] = []
    if n >= 100:
        words += [_ONES[n // 100], "hundred"]
        n %= 100
    if n >= 20:
        words.append(_TENS[n // 10])
        n %= 10
        if n:
            words.append(_ONES[n])
    elif n or not words:
        words.append(_ONES[n])
    return words


def number_to_words(n: int, *, ordinal: bool = False) -> tuple[str, ...]:
    """English words for a non-negative integer.

    Parameters
    ----------
    n : int
        0 <= n < 10**15 is read as a cardinal (``42`` -> ``forty two``); larger
        numbers digit by digit.
    ordinal : bool
        Read as an ordinal (``42`` -> ``forty second``).

    Returns
    -------
    tuple of str
    """
    if isinstance(n, bool) or not isinstance(n, int) or n < 0:
        raise InputError(f"number {n!r} must be a non-negative int")
    if n > _MAX_CARDINAL:
        words = [_ONES[int(d)] for d in str(n)]
    elif n == 0:
        words = ["zero"]
    else:
        words = []
        rest = n
        for scale, name in _SCALES:
            if rest >= scale:
                words += _below_thousand(rest // scale) + [name]
                rest %= scale
        if rest:
            words += _below_thousand(rest)
    if ordinal:
        last = words[-1]
        if last in _ORDINAL_WORDS:
            last = _ORDINAL_WORDS[last]
        elif last.endswith("y"):
            last = last[:-1] + "ieth"
        else:
            last = last + "th"
        words[-1] = last
    return tuple(words)


_CONTRACTION_WORDS = {
    "can't": ("can", "not"),
    "won't": ("will", "not"),
    "shan't": ("shall", "not"),
    "ain't": ("is", "not"),
    "let's": ("let", "us"),
    "y'all": ("you", "all"),
}
_CONTRACTION_SUFFIXES = (
    ("n't", "not"),
    ("'re", "are"),
    ("'ve", "have"),
    ("'ll", "will"),
    ("'m", "am"),
    ("'d", "would"),
)

_SYMBOL_WORDS = {"&": "and", "%": "percent", "+": "plus", "=": "equals", "@": "at"}
_DASHES = "\u2010\u2011\u2012\u2013\u2014\u2015\u2212-"
_APOSTROPHES = "\u2019\u2018\u02bc\u0060\u00b4\u2032"

_TOKEN_RE = re.compile(
    r"""
    (?P<number>(?:(?<![0-9A-Za-z])-)?(?:[0-9]{1,3}(?:,[0-9]{3})+(?![0-9])|[0-9]+)(?:\.[0-9]+)?
        (?:(?:st|nd|rd|th)(?![A-Za-z]))?)
    | (?P<word>[^\W\d_]+(?:'[^\W\d_]+)*)
    | (?P<punct>[,;:.!?]|(?<=\s)[\u2010-\u2015\u2212-]+(?=\s|$)|^[\u2010-\u2015\u2212-]+(?=\s))
    | (?P<symbol>[&%+=@])
    """,
    re.VERBOSE,
)


def _fold_word(raw: str) -> str:
    """Lower-case ASCII spelling of a word; characters with no ASCII letter are dropped."""
    folded = unicodedata.normalize("NFKD", raw.casefold())
    kept = "".join(c for c in folded if ("a" <= c <= "z") or c == "'")
    kept = re.sub(r"'+", "'", kept).strip("'")
    if kept != raw.casefold():
        logger.debug("word %r folded to %r", raw, kept)
    return kept


def _expand_contraction(word: str, is_known: Callable[[str], bool]) -> tuple[str, ...]:
    if "'" not in word or is_known(word):
        return (word,)
    if word in _CONTRACTION_WORDS:
        return _CONTRACTION_WORDS[word]
    for suffix, expansion in _CONTRACTION_SUFFIXES:
        if word.endswith(suffix) and len(word) > len(suffix):
            stem = word[: -len(suffix)]
            return _expand_contraction(stem, is_known) + (expansion,)
    return (word,)


def _number_words(token: str) -> list[str]:
    words: list[str] = []
    if token.startswith("-"):
        words.append("minus")
        token = token[1:]
    ordinal = False
    if token[-2:] in ("st", "nd", "rd", "th"):
        ordinal = True
        token = token[:-2]
    integer, _, fraction = token.partition(".")
    integer = integer.replace(",", "")
    if len(integer) > 1 and integer.startswith("0"):
        words += [_ONES[int(d)] for d in integer]
    else:
        words += number_to_words(int(integer), ordinal=ordinal and not fraction)
    if fraction:
        words.append("point")
        words += [_ONES[int(d)] for d in fraction]
    return words


def normalize_text(text: str, *, is_known: Callable[[str], bool] | None = None) -> tuple[Word | Pause, ...]:
    """Normalize text into words and pauses.

    Parameters
    ----------
    text : str
        Any Unicode text.
    is_known : callable, optional
        ``is_known(word) -> bool``: whether a contraction such as ``"what's"`` can be
        pronounced as one word.  Default: the curated lexicon or cmudict has it.

    Returns
    -------
    tuple of Word and Pause
        At least one :class:`Word`; never two pauses in a row; never a leading pause.

    Raises
    ------
    InputError
        If ``text`` is not a string, is blank, or contains nothing speakable.
    """
    if not isinstance(text, str):
        raise InputError(f"text must be a str, got {type(text).__name__}")
    if not text.strip():
        raise InputError(f"text {text!r} is empty; expected at least one word")
    known = is_known if is_known is not None else is_known_word
    prepared = unicodedata.normalize("NFKC", text)
    for ch in _APOSTROPHES:
        prepared = prepared.replace(ch, "'")
    # Hyphens joining words split them: after this, any remaining dash is free-standing
    # (a clause break) or a minus sign in front of a number.
    prepared = re.sub(r"(?<=[^\W_])[\u2010-\u2015\u2212-]+(?=[^\W\d_])", " ", prepared)

    tokens: list[Word | Pause] = []

    def add_pause(mark: str) -> None:
        duration = LONG_PAUSE_S if mark in _LONG_MARKS else SHORT_PAUSE_S
        if not tokens:
            return  # a leading pause: the synthesizer adds espeak-ng's own lead-in
        if isinstance(tokens[-1], Pause):
            prev = tokens[-1]
            best = max((prev.mark, mark), key=lambda m: (m in _LONG_MARKS, _MARK_PRIORITY[m]))
            tokens[-1] = Pause(best, max(prev.duration_s, duration))
        else:
            tokens.append(Pause(mark, duration))

    for match in _TOKEN_RE.finditer(prepared):
        kind = match.lastgroup
        value = match.group(0)
        if kind == "number":
            tokens.extend(Word(w) for w in _number_words(value))
        elif kind == "word":
            folded = _fold_word(value)
            if not folded:
                logger.info("dropped %r: no letters the English front end can say", value)
                continue
            tokens.extend(Word(w) for w in _expand_contraction(folded, known))
        elif kind == "punct":
            add_pause(value if value in _SHORT_MARKS + _LONG_MARKS else ",")
        else:
            tokens.append(Word(_SYMBOL_WORDS[value]))
    if not any(isinstance(t, Word) for t in tokens):
        raise InputError(f"text {text!r} contains no speakable words; expected English words or numbers")
    return tuple(tokens)


def tokens_to_text(tokens: Iterable[Word | Pause]) -> str:
    """Canonical text for tokens: ``normalize_text(tokens_to_text(t)) == t`` for normalized ``t``."""
    parts: list[str] = []
    for token in tokens:
        if isinstance(token, Pause):
            if parts:
                parts[-1] += token.mark
            else:
                parts.append(token.mark)
        elif isinstance(token, Word):
            parts.append(token.text)
        else:
            raise InputError(f"token {token!r} is neither Word nor Pause")
    return " ".join(parts)
