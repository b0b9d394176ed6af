"""Phoneme-level alignment of word-aligned speech (the GRID corpus).

GRID ships word alignments (``start end word``, with ``sil``/``sp``;
:mod:`synth.fitting.word_alignment`); the mouth model wants phonemes.  Two ways to split
each word interval into its phonemes (the pronunciation comes from
:func:`synth.speech.lexicon.pronounce`):

:func:`split_words_proportional`
    Each word's interval is cut in proportion to espeak-ng's durations for the
    phonemes of that word spoken on its own.  No audio is looked at.
:func:`align_words_dtw`
    espeak-ng speaks the whole utterance (same pronunciations, rate matched to
    the recording); MFCCs of both signals (:func:`synth.fitting.features.mfcc`) are
    compared frame by frame, and inside every word interval (plus a small margin)
    espeak-ng's frames are warped onto the recording with dynamic time warping
    (:func:`synth.fitting.dtw.dtw_path`).  espeak-ng's phone boundaries are carried
    through the warping path onto the recording's clock, then clipped to the word
    interval with a minimum phone duration (:data:`DEFAULT_MIN_PHONE_S`).

Both keep every word's phones contiguous and exactly inside the word's
interval, so the GRID word boundaries are never moved.  A third method needs a
corpus of the speaker and so exists only for whole folders: ``"hmm"`` trains
the speaker's own phone HMMs on the DTW alignments and re-segments with them
(:mod:`synth.fitting.phone_hmm`; phones may then move up to 200 ms, across word
boundaries too).  :func:`synth.fitting.grid.write_grid_alignments` writes one ``.lab``
file per utterance of a GRID folder, by default with ``"hmm"``.

The DTW alignment, step by step
-------------------------------
1. espeak-ng speaks all the words of the alignment as one clause with the
   lexicon's pronunciations (so it has coarticulated context), at a rate
   making its speech as long as the recording's (``match_rate``).
2. Both signals get :func:`~synth.fitting.features.mfcc` features (with deltas if
   ``deltas``), each at its own sample rate with the same filterbank in Hz, each
   normalised (CMVN) with statistics over its own speech span only.
3. For every word, espeak-ng's frames of that word and the recording's
   frames of the word interval, each extended by ``margin_s``, are aligned
   by :func:`~synth.fitting.dtw.dtw_path` (band ``band_s``).
4. Every inner phone boundary of espeak-ng's word is mapped through the
   path (each espeak-ng frame goes to the mean time of the recording's
   frames matched to it; linear in between), then clipped into the word
   interval with phones at least ``min_phone_s`` long.

espeak-ng carries pitch-flutter state from one synthesis to the next (a
function-static counter in its wave generator that no API resets), so
the result depends slightly on what this process synthesised before: on
GRID s1, running the utterances after other speech moved 1.8 % of the
boundaries by more than 10 ms.  For reproducible files use
:func:`synth.fitting.grid.write_grid_alignments`, which aligns each utterance in a
fresh process.

On GRID s1 (``bench/align_check.py --sweep``) deltas and rate matching
are close calls: without deltas 75.5 % of P/B/M closures fall within
40 ms of the phone (74.2 % with) at the same vowel/consonant aperture AUC
(0.700 / 0.701) but a smaller gain over chance in putting the word's
aperture peak in its vowel (21.8 against 22.7 points); without rate
matching 73.9 % and AUC 0.694.  The defaults keep both.
"""
from __future__ import annotations

import functools
import logging
import math
import os
from collections.abc import Callable, Sequence

import numpy as np

from ..core.errors import InputError, SpeechEngineError
from ..core.timeline import SILENCE, VOWELS, Phone, Timeline
from ..speech.lexicon import Lexicon, pronounce, split_stress
from .dtw import dtw_path, euclidean_cost
from .features import DEFAULT_FMAX_HZ, DEFAULT_HOP_S, mfcc
from .word_alignment import SILENCE_WORDS, speech_span_s

logger = logging.getLogger(__name__)

__all__ = [
    "DEFAULT_MIN_PHONE_S",
    "DEFAULT_MARGIN_S",
    "DEFAULT_BAND_S",
    "word_pronunciations",
    "split_words_proportional",
    "align_words_dtw",
]

WordInterval = tuple[float, float, str]

#: Shortest phone :func:`align_words_dtw` produces: one MFCC hop (10 ms), the
#: resolution of the warping path.  Words shorter than n_phones x this are
#: split equally.
DEFAULT_MIN_PHONE_S = 0.010
#: Context each side of a word interval given to the DTW (both signals), so
#: the word's first and last phones are matched against their neighbours too.
#: Chosen on GRID s1 with ``bench/align_check.py --sweep`` (318 P/B/M tokens:
#: closure frame within 40 ms of the phone / vowel-vs-consonant aperture
#: AUC): 0 ms 73.3 % / 0.703, 30 ms 74.2 % / 0.701, 50 ms 74.5 % / 0.697.
#: The differences are a few tokens; 30 ms is the middle ground.
DEFAULT_MARGIN_S = 0.030
#: Sakoe-Chiba band radius in seconds (converted to 10 ms frames, at least 2).
#: Same sweep: 20 ms (the minimum) 72.3 % / 0.685, 30 ms 73.9 % / 0.688,
#: 60 ms 74.2 % / 0.701, 100 ms 73.6 % / 0.703, no band 73.6 % / 0.698 (and
#: no band loses 1 of the 9 bilabials that are not word-initial).
DEFAULT_BAND_S = 0.060

#: espeak-ng durations below this are raised to it before the proportional
#: split, so a phoneme espeak-ng rendered with no length still gets a share.
_MIN_ESPEAK_PHONE_S = 0.010
#: Bounds of espeak-ng's rate when matching the recording's speaking rate.
_RATE_BOUNDS_WPM = (80.0, 449.0)


# --------------------------------------------------------------------------------------
# Input checking and pronunciations
# --------------------------------------------------------------------------------------


def _check_words(words: Sequence[WordInterval]) -> list[WordInterval]:
    try:
        rows = [(float(s), float(e), str(w)) for s, e, w in words]
    except (TypeError, ValueError) as exc:
        raise InputError(f"words must be (start_s, end_s, word) triples; got {words!r}") from exc
    if not rows:
        raise InputError("words is empty; expected at least one (start_s, end_s, word)")
    prev_end = 0.0
    for k, (s, e, w) in enumerate(rows):
        if not (math.isfinite(s) and math.isfinite(e)) or s < 0 or e < s:
            raise InputError(f"word {k} {w!r} has interval [{s}, {e}] s; expected finite 0 <= start <= end")
        if s < prev_end - 1e-9:
            raise InputError(
                f"word {k} {w!r} starts at {s} s, before the previous word ends ({prev_end} s); expected time order"
            )
        if not w.strip():
            raise InputError(f"word {k} at [{s}, {e}] s has an empty label; expected a word, 'sil' or 'sp'")
        prev_end = e
    return rows


def _is_silence(word: str) -> bool:
    return word.lower() in SILENCE_WORDS


def word_pronunciations(
    words: Sequence[WordInterval], *, lexicon: "Lexicon | str | os.PathLike | None" = None
) -> list[tuple[tuple[str, int | None], ...] | None]:
    """Pronunciation of each word of an alignment, split into (phoneme, stress).

    Parameters
    ----------
    words : sequence of (start_s, end_s, word)
    lexicon : Lexicon, path or None
        Passed to :func:`synth.speech.lexicon.pronounce`.

    Returns
    -------
    list
        Per word: None for ``sil``/``sp``, else a tuple of ``(ARPAbet, stress)``
        (stress None for consonants).

    Raises
    ------
    InputError
        If a word cannot be pronounced.
    """
    out: list[tuple[tuple[str, int | None], ...] | None] = []
    for _, _, w in words:
        if _is_silence(w):
            out.append(None)
        else:
            out.append(tuple(split_stress(p) for p in pronounce(w, lexicon=lexicon).phonemes))
    return out


@functools.lru_cache(maxsize=4096)
def _espeak_word_durations(pron: tuple[str, ...], voice: str) -> tuple[float, ...]:
    # Deferred import: tts loads espeak-ng lazily; this module must import without it.
    from ..speech.tts import word_phone_durations

    return tuple(word_phone_durations([list(pron)], voice=voice)[0])


def _phones_in(
    start_s: float, bounds_s: Sequence[float], end_s: float, pron, word: str
) -> list[Phone]:
    edges = [start_s, *bounds_s, end_s]
    return [
        Phone(ph, float(edges[k]), float(edges[k + 1]), st if ph in VOWELS else None, word)
        for k, (ph, st) in enumerate(pron)
    ]


def _assemble(words: list[WordInterval], per_word: list[list[Phone] | None]) -> list[Phone]:
    """Join per-word phones, turning sil/sp and gaps into merged ``sil`` phones."""
    phones: list[Phone] = []

    def add_silence(a: float, b: float) -> None:
        if b <= a:
            return
        if phones and phones[-1].phoneme == SILENCE and abs(phones[-1].end_s - a) < 1e-9:
            phones[-1] = Phone(SILENCE, phones[-1].start_s, b)
        else:
            phones.append(Phone(SILENCE, a, b))

    cursor = 0.0
    for (s, e, _), ph in zip(words, per_word):
        add_silence(cursor, s)
        if ph is None:
            add_silence(s, e)
        else:
            phones.extend(ph)
        cursor = max(cursor, e)
    if not phones:
        phones.append(Phone(SILENCE, words[0][0], words[-1][1]))
    return phones


# --------------------------------------------------------------------------------------
# Proportional split
# --------------------------------------------------------------------------------------


def split_words_proportional(
    words: Sequence[WordInterval],
    *,
    lexicon: "Lexicon | str | os.PathLike | None" = None,
    voice: str = "en-us",
    phone_durations: Callable[[tuple[str, ...]], Sequence[float]] | None = None,
) -> Timeline:
    """Split each word interval into its phonemes in proportion to espeak-ng's durations.

    For each word, espeak-ng speaks the word's phonemes on their own
    (:func:`synth.speech.tts.word_phone_durations`, cached per pronunciation and
    process); the word's interval is then cut so that every phone gets the
    same fraction of it as in espeak-ng's rendition.  Durations below 10 ms
    (espeak-ng renders some phonemes with none) are first raised to 10 ms,
    so every phone gets a share.

    espeak-ng ends phones on pitch-cycle boundaries and its pitch flutter runs
    on from one synthesis to the next, so a word's durations can differ by
    about one pitch period (~8 ms) with what the process synthesised before;
    :func:`synth.fitting.grid.write_grid_alignments` runs every utterance in a fresh process.

    Parameters
    ----------
    words : sequence of (start_s, end_s, word)
        A word alignment in seconds, time-ordered (:func:`synth.fitting.word_alignment.read_word_alignment`).
        ``sil`` and ``sp`` (any case) mark silence.
    lexicon : Lexicon, path or None
        Pronunciation source, see :func:`synth.speech.lexicon.pronounce`.
    voice : str
        espeak-ng voice for the reference durations.
    phone_durations : callable, optional
        ``phone_durations(arpabet_with_stress) -> durations_s``, one per
        phoneme, to use instead of espeak-ng (e.g. a duration table).

    Returns
    -------
    Timeline
        Contiguous phones from 0 s (or the first word's start) to the last
        word's end; ``sil`` for ``sil``/``sp`` words and for gaps (adjacent
        silences merged); each word's phones cover exactly its interval and
        carry the word and the lexicon's stress.  ``audio`` is None.

    Raises
    ------
    InputError
        A malformed alignment or an unpronounceable word.
    SpeechEngineError
        If espeak-ng fails.
    """
    rows = _check_words(words)
    prons = word_pronunciations(rows, lexicon=lexicon)
    per_word: list[list[Phone] | None] = []
    for (s, e, w), pron in zip(rows, prons):
        if pron is None:
            per_word.append(None)
            continue
        symbols = tuple(p if st is None else f"{p}{st}" for p, st in pron)
        if phone_durations is None:
            raw = _espeak_word_durations(symbols, voice)
        else:
            raw = phone_durations(symbols)
        try:
            raw = np.asarray(raw, dtype=float)
        except (TypeError, ValueError) as exc:
            raise InputError(f"phone_durations gave {raw!r} for {w!r}; expected {len(pron)} numbers") from exc
        if raw.shape != (len(pron),) or not np.isfinite(raw).all() or (raw < 0).any():
            raise InputError(
                f"phone_durations gave {raw.tolist()!r} for {w!r} ({' '.join(symbols)});"
                f" expected {len(pron)} finite durations >= 0 s"
            )
        dur = np.maximum(raw, _MIN_ESPEAK_PHONE_S)
        frac = np.cumsum(dur)[:-1] / dur.sum()
        per_word.append(_phones_in(s, list(s + frac * (e - s)), e, pron, w))
    return Timeline(_assemble(rows, per_word))


# --------------------------------------------------------------------------------------
# DTW alignment
# --------------------------------------------------------------------------------------


def _constrain(bounds: np.ndarray, start_s: float, end_s: float, min_s: float) -> np.ndarray:
    """Clip inner boundaries into the word and keep every phone >= min_s long.

    Words too short for that get equal phones.
    """
    k = bounds.size
    n = k + 1
    d = min(min_s, (end_s - start_s) / n)
    lo = start_s + d * np.arange(1, n)
    hi = end_s - d * np.arange(n - 1, 0, -1)
    b = np.clip(np.sort(bounds), lo, hi)
    for q in range(1, k):
        b[q] = max(b[q], b[q - 1] + d)
    return b


def _espeak_reference(prons, *, voice: str, speech_s: float, match_rate: bool):
    from ..speech.espeak import RATE_NORMAL_WPM
    from ..speech.tts import synthesize

    words = [[p + ("" if s is None else str(s)) for p, s in pron] for pron in prons]
    rate = float(RATE_NORMAL_WPM)
    timeline = synthesize(phonemes=words, voice=voice, rate_wpm=rate)
    if match_rate:
        spoken = [p for p in timeline.phones if p.phoneme != SILENCE]
        own_s = spoken[-1].end_s - spoken[0].start_s
        if own_s > 0 and speech_s > 0:
            # espeak-ng's duration is close to inversely proportional to its rate.
            rate = float(np.clip(RATE_NORMAL_WPM * own_s / speech_s, *_RATE_BOUNDS_WPM))
            timeline = synthesize(phonemes=words, voice=voice, rate_wpm=rate)
    spoken = [p for p in timeline.phones if p.phoneme != SILENCE]
    n_expected = sum(len(w) for w in words)
    if len(spoken) != n_expected:
        raise SpeechEngineError(
            f"espeak-ng timeline has {len(spoken)} phones for the {n_expected} planned ({' | '.join(map(' '.join, words))})"
        )
    return timeline, spoken, rate


def align_words_dtw(
    words: Sequence[WordInterval],
    audio: np.ndarray,
    sample_rate_hz: int,
    *,
    lexicon: "Lexicon | str | os.PathLike | None" = None,
    voice: str = "en-us",
    margin_s: float = DEFAULT_MARGIN_S,
    band_s: float | None = DEFAULT_BAND_S,
    min_phone_s: float = DEFAULT_MIN_PHONE_S,
    deltas: bool = True,
    match_rate: bool = True,
) -> Timeline:
    """Phone boundaries inside each word by DTW against espeak-ng's rendition.

    The method, its non-determinism across syntheses and the choice of the defaults
    are in the module notes.

    Parameters
    ----------
    words : sequence of (start_s, end_s, word)
        Word alignment in seconds on the clock of ``audio`` (``sil``/``sp``
        for silence).
    audio : ndarray, shape (n_samples,)
        The recording, mono.
    sample_rate_hz : int
        Its sample rate.
    lexicon, voice
        Pronunciations and espeak-ng voice.
    margin_s : float
        Context each side of a word given to the DTW, >= 0.
    band_s : float or None
        Sakoe-Chiba band radius in seconds (None: unconstrained).
    min_phone_s : float
        Shortest phone, > 0 (shorter words get equal phones).
    deltas : bool
        Use delta features as well.
    match_rate : bool
        Match espeak-ng's speaking rate to the recording.

    Returns
    -------
    Timeline
        As :func:`split_words_proportional` (same phones, same word intervals),
        with ``audio`` the recording.

    Raises
    ------
    InputError
        Bad alignment, audio or options; an unpronounceable word.
    SpeechEngineError
        If espeak-ng fails.
    """
    rows = _check_words(words)
    x = _check_dtw_input(audio, sample_rate_hz, margin_s=margin_s, band_s=band_s, min_phone_s=min_phone_s)
    prons = word_pronunciations(rows, lexicon=lexicon)
    spoken_idx = [k for k, p in enumerate(prons) if p is not None]
    if not spoken_idx:
        return Timeline(_assemble(rows, [None] * len(rows)), x, int(sample_rate_hz))
    speech_s = sum(rows[k][1] - rows[k][0] for k in spoken_idx)
    ref, ref_phones, rate = _espeak_reference(
        [prons[k] for k in spoken_idx], voice=voice, speech_s=speech_s, match_rate=match_rate
    )
    logger.debug("espeak-ng reference at %.0f wpm: %.3f s", rate, ref.duration_s)
    f_rec, f_ref = _features_of_both(x, int(sample_rate_hz), ref, ref_phones, span=speech_span_s(rows), deltas=deltas)
    band = None if band_s is None else max(2, int(round(band_s / DEFAULT_HOP_S)))

    per_word: list[list[Phone] | None] = [None] * len(rows)
    cursor = 0
    for k in spoken_idx:
        mine = ref_phones[cursor : cursor + len(prons[k])]
        cursor += len(prons[k])
        per_word[k] = _word_phones(rows[k], prons[k], mine, f_ref, f_rec, margin_s=margin_s, band=band,
                                   min_phone_s=min_phone_s)
    return Timeline(_assemble(rows, per_word), x, int(sample_rate_hz))


def _check_dtw_input(audio, sample_rate_hz, *, margin_s: float, band_s: float | None, min_phone_s: float) -> np.ndarray:
    """:func:`align_words_dtw`'s audio as float32 samples, shape (n_samples,), its options checked."""
    x = np.asarray(audio, dtype=np.float32)
    if x.ndim != 1 or x.size == 0 or not np.isfinite(x).all():
        raise InputError(f"audio must be finite mono samples of shape (n_samples,), got shape {x.shape}")
    if not isinstance(sample_rate_hz, (int, np.integer)) or sample_rate_hz <= 0:
        raise InputError(f"sample_rate_hz={sample_rate_hz!r}; expected a positive integer")
    for name, value in (("margin_s", margin_s), ("min_phone_s", min_phone_s)):
        if not (math.isfinite(value) and value >= 0):
            raise InputError(f"{name}={value!r}; expected a finite number of seconds >= 0")
    if min_phone_s <= 0:
        raise InputError(f"min_phone_s={min_phone_s!r}; expected > 0 s")
    if band_s is not None and not (math.isfinite(band_s) and band_s >= 0):
        raise InputError(f"band_s={band_s!r}; expected a finite number of seconds >= 0 or None")
    return x


def _features_of_both(x: np.ndarray, sample_rate_hz: int, ref: Timeline, ref_phones: list[Phone], *,
                      span: tuple[float, float] | None, deltas: bool) -> tuple[np.ndarray, np.ndarray]:
    """MFCCs of the recording and of espeak-ng's reference, each normalised over its own speech."""
    ref_span = (ref_phones[0].start_s, ref_phones[-1].end_s)
    # Both analyses use the same filterbank in Hz (50 Hz .. 8 kHz) and the same
    # window and hop in seconds, so espeak-ng's 22.05 kHz audio needs no
    # resampling: a different FFT size only scales all band energies alike,
    # which moves c0 alone, and CMVN removes that.
    fmax = min(DEFAULT_FMAX_HZ, sample_rate_hz / 2.0, ref.sample_rate_hz / 2.0)
    f_rec = mfcc(x, sample_rate_hz=sample_rate_hz, fmax_hz=fmax, deltas=deltas, cmvn_span_s=span)
    f_ref = mfcc(ref.audio, sample_rate_hz=int(ref.sample_rate_hz), fmax_hz=fmax, deltas=deltas, cmvn_span_s=ref_span)
    return f_rec, f_ref


def _word_phones(row: WordInterval, pron, mine: list[Phone], f_ref: np.ndarray, f_rec: np.ndarray, *,
                 margin_s: float, band: int | None, min_phone_s: float) -> list[Phone]:
    """One word's phones: espeak-ng's phones ``mine`` of it warped onto the recording's interval ``row``."""
    s, e, w = row
    if len(pron) == 1:
        return _phones_in(s, [], e, pron, w)
    a_ref = max(0, int(round((mine[0].start_s - margin_s) / DEFAULT_HOP_S)))
    b_ref = min(f_ref.shape[0] - 1, int(round((mine[-1].end_s + margin_s) / DEFAULT_HOP_S)))
    a_rec = max(0, int(round((s - margin_s) / DEFAULT_HOP_S)))
    b_rec = min(f_rec.shape[0] - 1, int(round((e + margin_s) / DEFAULT_HOP_S)))
    inner_ref = np.array([p.start_s for p in mine[1:]])
    if b_ref <= a_ref or b_rec <= a_rec:
        bounds = s + (inner_ref - mine[0].start_s) / max(mine[-1].end_s - mine[0].start_s, 1e-9) * (e - s)
    else:
        bounds = _warp_times(inner_ref, f_ref[a_ref : b_ref + 1], f_rec[a_rec : b_rec + 1],
                             a_ref=a_ref, a_rec=a_rec, band=band)
    bounds = _constrain(np.asarray(bounds, float), s, e, min_phone_s)
    return _phones_in(s, list(bounds), e, pron, w)


def _warp_times(times_ref: np.ndarray, f_ref: np.ndarray, f_rec: np.ndarray, *, a_ref: int, a_rec: int,
                band: int | None) -> np.ndarray:
    """Times on espeak-ng's clock carried through the DTW path of two feature segments.

    The segments start at frames ``a_ref`` and ``a_rec`` of their signals.
    """
    cost = euclidean_cost(f_ref, f_rec)
    path = dtw_path(cost, band=band)
    # Mean recording frame matched to each espeak-ng frame (monotone in i).
    counts = np.bincount(path[:, 0])
    mean_j = np.bincount(path[:, 0], weights=path[:, 1]) / counts
    t_ref = (a_ref + np.arange(counts.size)) * DEFAULT_HOP_S
    t_rec = (a_rec + mean_j) * DEFAULT_HOP_S
    return np.interp(times_ref, t_ref, t_rec)
