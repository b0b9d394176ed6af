"""The TTS front end: text or ARPAbet to speech and its phoneme timeline.

Route
-----
The phonemes the video shows must be the phonemes the audio says, so espeak-ng is
never left to guess a pronunciation on its own: every word is looked up first
(:func:`synth.speech.lexicon.pronounce`), its ARPAbet is converted to espeak-ng's en-us
phoneme mnemonics (:func:`arpabet_to_espeak`, with the tables of
:mod:`synth.speech.espeak`) and spoken through espeak-ng's ``[[...]]`` phoneme
input.  espeak-ng reports one ``espeakEVENT_PHONEME`` per phoneme it renders; those
events are aligned back onto the planned mnemonics and each planned ARPAbet phoneme
gets the interval [onset, next onset) of its event.  A post-vocalic R merged into an
r-coloured vowel shares that vowel's event, split at :data:`R_VOWEL_FRACTION`.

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

Voices, rate limits and thread safety are those of :mod:`synth.speech.espeak`.
"""
from __future__ import annotations

import logging
import os
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..core.errors import InputError, SpeechEngineError
from ..core.timeline import SILENCE, VOWELS, Phone, Timeline
from .espeak import (CONSONANT_TO_ESPEAK, ESPEAK_TO_ARPABET, R_AFTER_OTHER_VOWEL, R_COLOURED_TO_ESPEAK, RATE_NORMAL_WPM,
                     VOWEL_TO_ESPEAK, EspeakEvent, RawSynthesis, check_rate_wpm, select_voice, strip_stress_mark,
                     synthesize_raw)
from .lexicon import Lexicon, cmudict_lookup, parse_phoneme_string, pronounce, resolve_lexicon, split_stress
from .text import Pause, Word, normalize_text

logger = logging.getLogger(__name__)

__all__ = [
    "R_VOWEL_FRACTION",
    "LIQUID_FRACTION",
    "ALLOPHONES",
    "arpabet_to_espeak",
    "synthesize",
    "word_phone_durations",
]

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



# --- events back to the plan ----------------------------------------------------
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



def _clause_segments(raw: RawSynthesis, plan: list[_PlanItem], flat: list[_FlatPhone]) -> list[list]:
    """Phone intervals of one clause, in samples.

    Returns rows ``[flat index or SILENCE, start, end, stress espeak-ng gave, ARPAbet
    heard instead or None]``, contiguous from 0 to ``len(raw.audio)``.
    """
    events = list(raw.phoneme_events)
    onsets = _onsets(raw, events)
    n = len(raw.audio)
    ends = onsets[1:] + [n]
    names = [strip_stress_mark(e.name or "") for e in events]
    owner, realized = _event_owners(names, plan)
    segments = _plan_segments(names, onsets, ends, owner, plan, n_samples=n)
    segments = _with_unrendered(segments, plan)
    phones = _plan_phones(segments, plan, flat, realized)
    _lengthen_zero_length_liquids(phones, flat, min_len=int(_LIQUID_MIN_S * raw.sample_rate_hz))
    return phones


def _event_owners(names: list[tuple[str, int]], plan: list[_PlanItem]) -> tuple[dict[int, int], dict[int, str]]:
    """``owner`` (event index -> plan index, by minimum-edit alignment; an extra event joins
    the planned phoneme next to it) and ``realized`` (plan index -> mnemonic espeak-ng reported)."""
    is_pause = [nm.startswith("_") or not nm for nm, _ in names]
    speech = [k for k in range(len(names)) if not is_pause[k]]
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
        elif k + 1 < len(names) and (k + 1) in owner:
            owner[k] = owner[k + 1]
    if edits:
        logger.info("espeak-ng events differ from the plan: %s", " ".join(edits))
    return owner, realized


def _plan_segments(names: list[tuple[str, int]], onsets: list[int], ends: list[int], owner: dict[int, int],
                   plan: list[_PlanItem], *, n_samples: int) -> list[list]:
    """Segments ``[("plan", plan index) or SILENCE, start, end, stress]`` in time order."""
    segments: list[list] = []
    if not onsets or onsets[0] > 0:
        segments.append([SILENCE, 0, onsets[0] if onsets else n_samples, None])
    for k in range(len(onsets)):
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
    return segments


def _with_unrendered(segments: list[list], plan: list[_PlanItem]) -> list[list]:
    """``segments`` plus the planned phonemes espeak-ng did not render, zero length where they belong."""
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
    return out


def _plan_phones(segments: list[list], plan: list[_PlanItem], flat: list[_FlatPhone], realized: dict[int, str]) -> list[list]:
    """Expand plan items into ARPAbet phones ``[flat index or SILENCE, start, end, stress, heard]``."""
    phones: list[list] = []
    for label, start, end, stress in segments:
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
    return phones


def _lengthen_zero_length_liquids(phones: list[list], flat: list[_FlatPhone], *, min_len: int) -> None:
    """Zero-length liquids take a share of the vowel (or liquid) before them (in place)."""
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
        raw = synthesize_raw(espeak_input, voice=voice, rate_wpm=rate, end_pause=last)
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
    rate = check_rate_wpm(rate_wpm)
    select_voice(voice)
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
