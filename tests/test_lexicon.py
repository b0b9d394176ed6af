"""Tests for synth.speech.lexicon: curated data, validating loader, lookup chain, phoneme strings."""
from __future__ import annotations

import importlib.resources

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from synth.core.errors import DataFileError, InputError
from synth.speech.lexicon import (
    Lexicon,
    curated_lexicon,
    load_lexicon,
    parse_lexicon_text,
    parse_phoneme_string,
    pronounce,
    split_stress,
)
from synth.core.timeline import ARPABET, VOWELS

PAPER_WORDS = "what's up doc when do the boats come into town how did butcher cut red beef".split()
GRID_WORDS = (
    "bin lay place set blue green red white at by in with zero one two three four five six seven eight"
    " nine again now please soon"
).split()
GRID_LETTERS = [chr(c) for c in range(ord("a"), ord("z") + 1) if chr(c) != "w"]
EXTRA_WORDS = "tee too two tea stew steep ba ga da".split()

LETTER_NAMES = {
    "a": ("EY1",), "b": ("B", "IY1"), "c": ("S", "IY1"), "e": ("IY1",), "f": ("EH1", "F"),
    "h": ("EY1", "CH"), "i": ("AY1",), "m": ("EH1", "M"), "o": ("OW1",), "q": ("K", "Y", "UW1"),
    "r": ("AA1", "R"), "u": ("Y", "UW1"), "x": ("EH1", "K", "S"), "y": ("W", "AY1"), "z": ("Z", "IY1"),
}


def test_curated_lexicon_file_has_header_saying_how_it_was_made():
    text = importlib.resources.files("synth.lexicon_data").joinpath("lexicon.txt").read_text(encoding="utf-8")
    header = [line for line in text.splitlines() if line.startswith(";;;")][:3]
    assert header and "made by hand" in " ".join(header).lower()


@pytest.mark.parametrize("word", PAPER_WORDS + GRID_WORDS + GRID_LETTERS + EXTRA_WORDS)
def test_curated_lexicon_covers_required_word(word):
    assert word in curated_lexicon()
    assert pronounce(word).source == "lexicon"


@pytest.mark.parametrize("letter, expected", sorted(LETTER_NAMES.items()))
def test_letters_are_spoken_letter_names(letter, expected):
    assert curated_lexicon().lookup(letter) == expected


@pytest.mark.parametrize("word, expected", [("ba", ("B", "AA1")), ("ga", ("G", "AA1")), ("da", ("D", "AA1"))])
def test_nonsense_syllables(word, expected):
    assert pronounce(word).phonemes == expected


def test_every_curated_entry_is_arpabet_with_stress_on_vowels():
    for word, prons in curated_lexicon().entries.items():
        for pron in prons:
            for sym in pron:
                base, stress = split_stress(sym)
                assert (stress is not None) == (base in VOWELS), (word, sym)


@pytest.mark.parametrize(
    "line, fragment",
    [
        ("HELLO  HH AH0 L XX1", "'XX1'"),
        ("HELLO  HH AH L OW1", "no stress digit"),
        ("HELLO  HH1 AH0 L OW1", "consonant"),
        ("HELLO  hh ah0 l ow1", "upper-case ARPAbet"),
        ("HELLO", "no phonemes"),
        ("1HELLO  HH AH0", "headword"),
        ("UP  AH1 P\nUP  AH0 P", "listed twice"),
        ("HELLO  HH AH0 L OW4", "'OW4'"),
    ],
)
def test_bad_lexicon_lines_raise_with_file_and_line(line, fragment):
    text = ";;; header\nDOC  D AA1 K\n" + line + "\n"
    with pytest.raises(DataFileError) as info:
        parse_lexicon_text(text, source="my.dict")
    message = str(info.value)
    bad_line = 3 + line.count("\n")
    assert f"my.dict, line {bad_line}" in message
    assert fragment in message


def test_alternative_pronunciations_keep_first():
    lex = parse_lexicon_text("TOMATO  T AH0 M EY1 T OW2\nTOMATO(2)  T AH0 M AA1 T OW2\n", source="x")
    assert lex.lookup("Tomato") == ("T", "AH0", "M", "EY1", "T", "OW2")
    assert len(lex.entries["tomato"]) == 2


def test_empty_lexicon_is_an_error():
    with pytest.raises(DataFileError, match="no entries"):
        parse_lexicon_text(";;; only a comment\n", source="empty.dict")


def test_load_lexicon_from_path_and_missing_file(tmp_path):
    path = tmp_path / "user.dict"
    path.write_text(";;; mine\nDOC  D AO1 K\n", encoding="utf-8")
    lex = load_lexicon(path)
    assert lex.lookup("doc") == ("D", "AO1", "K")
    with pytest.raises(DataFileError, match="nope.dict"):
        load_lexicon(tmp_path / "nope.dict")


def test_lookup_order_curated_then_cmudict_then_espeak():
    # curated beats cmudict: cmudict's first "a" is the article AH0
    assert pronounce("A").phonemes == ("EY1",)
    hello = pronounce("hello")
    assert hello.source == "cmudict" and hello.phonemes[0] == "HH"
    made_up = pronounce("blorptastic")
    assert made_up.source == "espeak"
    assert all(split_stress(p)[0] in ARPABET for p in made_up.phonemes)
    assert made_up.phonemes[0] == "B"


def test_caller_lexicon_is_consulted_first():
    lex = Lexicon({"hello": (("HH", "EH1", "L", "OW0"),)}, source="test")
    assert pronounce("Hello", lexicon=lex).phonemes == ("HH", "EH1", "L", "OW0")
    assert pronounce("hello", lexicon=lex).source == "lexicon"


def test_cmudict_keeps_contraction_as_one_word():
    assert pronounce("what's").phonemes == ("W", "AH1", "T", "S")
    assert pronounce("don't").source == "cmudict"


@pytest.mark.parametrize("word", ["???", "", "   ", "---"])
def test_unpronounceable_word_raises_naming_it(word):
    with pytest.raises(InputError) as info:
        pronounce(word)
    assert repr(word) in str(info.value)


@pytest.mark.parametrize(
    "text, expected",
    [
        ("W AH1 T S  AH1 P  D AA1 K", (("W", "AH1", "T", "S"), ("AH1", "P"), ("D", "AA1", "K"))),
        ("w ah1 t s   ah1 p", (("W", "AH1", "T", "S"), ("AH1", "P"))),
        ("  B IH N  ", (("B", "IH", "N"),)),
        ("DH AH0\tK AE1 T", (("DH", "AH0"), ("K", "AE1", "T"))),
        ("hh aw2", (("HH", "AW2"),)),
    ],
)
def test_parse_phoneme_string(text, expected):
    assert parse_phoneme_string(text) == expected


@pytest.mark.parametrize(
    "text, symbol, position",
    [
        ("W AH1 XX", "'XX'", "character 6"),
        ("W AH4 T", "'AH4'", "character 2"),
        ("T1 AH0", "'T1'", "character 0"),
        ("D AA1 K  W,AH1", "'W,AH1'", "character 9"),
    ],
)
def test_parse_phoneme_string_names_bad_symbol_and_position(text, symbol, position):
    with pytest.raises(InputError) as info:
        parse_phoneme_string(text)
    assert symbol in str(info.value) and position in str(info.value)


@pytest.mark.parametrize("text", ["", "   ", None, 42])
def test_parse_phoneme_string_rejects_empty_or_non_string(text):
    with pytest.raises(InputError):
        parse_phoneme_string(text)


_symbol = st.sampled_from(ARPABET).flatmap(
    lambda b: st.sampled_from([b, b + "0", b + "1", b + "2"] if b in VOWELS else [b])
)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.lists(_symbol, min_size=1, max_size=6), min_size=1, max_size=6), st.booleans())
def test_parse_phoneme_string_round_trips(words, lower):
    text = "  ".join(" ".join(w) for w in words)
    parsed = parse_phoneme_string(text.lower() if lower else text)
    assert parsed == tuple(tuple(w) for w in words)


@settings(max_examples=300, deadline=None)
@given(st.text(max_size=30))
def test_parse_phoneme_string_never_crashes(text):
    try:
        words = parse_phoneme_string(text)
    except InputError:
        return
    assert words and all(w for w in words)
