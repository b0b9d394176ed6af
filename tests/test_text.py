"""Tests for synth.speech.text: normalization of raw text into words and pauses."""
from __future__ import annotations

import re

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from synth.core.errors import InputError
from synth.speech.text import (
    LONG_PAUSE_S,
    SHORT_PAUSE_S,
    Pause,
    Word,
    normalize_text,
    number_to_words,
    tokens_to_text,
)


def words_of(tokens):
    return [t.text for t in tokens if isinstance(t, Word)]


@pytest.mark.parametrize(
    "text, expected",
    [
        ("What's up Doc?", "what's up doc?"),
        ("When do the boats come into town?", "when do the boats come into town?"),
        ("How did the butcher cut the red beef?", "how did the butcher cut the red beef?"),
        ("HELLO   World", "hello world"),
        ("well-known x-ray", "well known x ray"),
        ("café naïve Straße", "cafe naive strasse"),
        ("\u201cQuoted\u201d (brackets) [and] {braces}", "quoted brackets and braces"),
        ("it\u2019s", "it's"),
        ("A&B, 50% +3 = x @ home", "a and b, fifty percent plus three equals x at home"),
        ("one - two", "one, two"),
        ("one \u2014 two", "one, two"),
        ("wait...", "wait."),
        ("really?!", "really?"),
        ("no!.", "no!"),
        ("a, . b", "a. b"),
        ("...leading", "leading"),
        ("\u0436\u0443\u043a and \u65e5\u672c", "and"),
        ("\uff21\uff22\uff23", "abc"),  # full-width letters
    ],
)
def test_normalize_text(text, expected):
    assert tokens_to_text(normalize_text(text)) == expected


@pytest.mark.parametrize("mark, duration", [(",", SHORT_PAUSE_S), (";", SHORT_PAUSE_S), (":", SHORT_PAUSE_S),
                                            (".", LONG_PAUSE_S), ("!", LONG_PAUSE_S), ("?", LONG_PAUSE_S)])
def test_punctuation_becomes_pause(mark, duration):
    tokens = normalize_text(f"one{mark} two")
    assert tokens == (Word("one"), Pause(mark, duration), Word("two"))


def test_pause_durations_are_ordered():
    assert 0 < SHORT_PAUSE_S < LONG_PAUSE_S


@pytest.mark.parametrize(
    "text, expected",
    [
        ("2", "two"),
        ("42", "forty two"),
        ("100", "one hundred"),
        ("1995", "one thousand nine hundred ninety five"),
        ("2,500", "two thousand five hundred"),
        ("3.14", "three point one four"),
        ("007", "zero zero seven"),
        ("1st 2nd 3rd 4th 21st 12th 20th", "first second third fourth twenty first twelfth twentieth"),
        ("-5", "minus five"),
        ("5-4", "five, four"),  # no space: the dash stays a separator, not a minus
        ("mp3", "mp three"),
    ],
)
def test_numbers(text, expected):
    got = tokens_to_text(normalize_text(text))
    assert got.replace(",", "") == expected.replace(",", "")


@pytest.mark.parametrize(
    "n, expected",
    [
        (0, "zero"),
        (13, "thirteen"),
        (20, "twenty"),
        (99, "ninety nine"),
        (101, "one hundred one"),
        (1000000, "one million"),
        (123456789, "one hundred twenty three million four hundred fifty six thousand seven hundred eighty nine"),
        (10**15, "one zero zero zero zero zero zero zero zero zero zero zero zero zero zero zero"),
    ],
)
def test_number_to_words(n, expected):
    assert " ".join(number_to_words(n)) == expected


@pytest.mark.parametrize("bad", [-1, 1.5, True, "3"])
def test_number_to_words_rejects_non_naturals(bad):
    with pytest.raises(InputError):
        number_to_words(bad)


@pytest.mark.parametrize("word", ["what's", "don't", "it's", "i'm", "we're", "can't", "won't", "they'll"])
def test_known_contractions_stay_one_word(word):
    assert words_of(normalize_text(word)) == [word]


@pytest.mark.parametrize(
    "text, expected",
    [
        ("can't", ["can", "not"]),
        ("won't", ["will", "not"]),
        ("don't", ["do", "not"]),
        ("we're", ["we", "are"]),
        ("i'm", ["i", "am"]),
        ("they'll", ["they", "will"]),
        ("we've", ["we", "have"]),
        ("she'd", ["she", "would"]),
        ("couldn't've", ["could", "not", "have"]),
        ("it's", ["it's"]),  # 's stays: possessive or "is" cannot be told apart
    ],
)
def test_unknown_contractions_are_expanded(text, expected):
    assert words_of(normalize_text(text, is_known=lambda w: False)) == expected


@pytest.mark.parametrize("text", ["", "   \n\t", "?!.,", "\u65e5\u672c", "---", "$#^*"])
def test_nothing_to_say_raises(text):
    with pytest.raises(InputError):
        normalize_text(text)


def test_non_string_raises():
    with pytest.raises(InputError, match="str"):
        normalize_text(None)


_WORD_RE = re.compile(r"[a-z]+(?:'[a-z]+)*")


def _never_known(word: str) -> bool:
    return False


@settings(max_examples=300, deadline=None)
@given(st.text(max_size=60))
def test_never_crashes_on_arbitrary_unicode(text):
    try:
        tokens = normalize_text(text, is_known=_never_known)
    except InputError:
        return
    assert any(isinstance(t, Word) for t in tokens)
    assert not isinstance(tokens[0], Pause)
    for a, b in zip(tokens, tokens[1:]):
        assert not (isinstance(a, Pause) and isinstance(b, Pause))
    for t in tokens:
        if isinstance(t, Word):
            assert _WORD_RE.fullmatch(t.text), t
        else:
            assert t.mark in ",;:.!?" and t.duration_s in (SHORT_PAUSE_S, LONG_PAUSE_S)


_texty = st.text(
    alphabet=st.sampled_from(list("abcdefghij KLMNOP'-,.;:!?0123456789&%\u00e9\u2019\u2014 ")), max_size=60
)


@settings(max_examples=300, deadline=None)
@given(_texty)
def test_normalization_is_idempotent(text):
    try:
        tokens = normalize_text(text)
    except InputError:
        return
    assert normalize_text(tokens_to_text(tokens)) == tokens


@settings(max_examples=100, deadline=None)
@given(st.text(max_size=40))
def test_idempotent_on_arbitrary_unicode_without_lexicon(text):
    try:
        tokens = normalize_text(text, is_known=_never_known)
    except InputError:
        return
    assert normalize_text(tokens_to_text(tokens), is_known=_never_known) == tokens
