"""Phoneme-level alignment of word-aligned speech (the GRID corpus).

GRID ships word alignments (``start end word``, with ``sil``/``sp``); the mouth
model wants phonemes.  Two ways to split each word interval into its phonemes
(the pronunciation comes from :func:`synth.speech.lexicon.pronounce`):

:func:`split_words_proportional`
    Each word's interval is cut in proportion to espeak-ng's durations for the
    phonemes of that word spoken on its own.  No audio is looked at.
:func:`align_words_dtw`
    espeak-ng speaks the whole utterance (same pronunciations, rate matched to
    the recording); MFCCs of both signals (:func:`mfcc`) are compared frame by
    frame, and inside every word interval (plus a small margin) espeak-ng's
    frames are warped onto the recording with dynamic time warping
    (:func:`dtw_path`).  espeak-ng's phone boundaries are carried through the
    warping path onto the recording's clock, then clipped to the word interval
    with a minimum phone duration (:data:`DEFAULT_MIN_PHONE_S`).

Both keep every word's phones contiguous and exactly inside the word's
interval, so the GRID word boundaries are never moved.  A third method needs a
corpus of the speaker and so exists only for whole folders: ``"hmm"`` trains
the speaker's own phone HMMs on the DTW alignments and re-segments with them
(:mod:`synth.fitting.phone_hmm`; phones may then move up to 200 ms, across word
boundaries too).  :func:`write_grid_alignments` writes one ``.lab`` file per
utterance of a GRID folder, by default with ``"hmm"``.

Features (:func:`mfcc`)
-----------------------
Pre-emphasis 0.97; 25 ms periodic Hann frames every 10 ms, frame ``k`` centred at
``k * 10 ms`` (the signal is zero-padded by half a frame at both ends); power
spectrum (FFT of the next power of two); 40 triangular filters on the HTK mel
scale between 50 Hz and min(8 kHz, Nyquist); log energies floored 80 dB below
the utterance's loudest band energy (espeak-ng's digital silence would
otherwise give -inf, and a floor relative to the peak treats a noisy recording
and a clean synthesis alike); orthonormal DCT-II keeping c0..c12; optionally
delta coefficients (regression over +-2 frames); cepstral mean and variance
normalisation per utterance.  espeak-ng's 22.05 kHz audio is analysed at its
own rate with the same filters in Hz and the same window and hop in seconds as
the 16 kHz recording (no resampling needed: see :func:`align_words_dtw`).

DTW (:func:`dtw_path`)
----------------------
Local cost: Euclidean distance between feature vectors.  Step pattern
"symmetric2" of Sakoe & Chiba (1978): steps (1,0) and (0,1) weight 1, (1,1)
weight 2, so every path has the same total weight n + m and no slope is
favoured.  No local slope constraint (P = 0): espeak-ng's stop closures and
GRID's can differ in length several-fold, which a slope limit of 1/2..2 cannot
follow.  Instead a Sakoe-Chiba band keeps the path within ``band`` frames of the
straight line joining the corners (the proportional split), which stops the
path from collapsing a whole phone onto one frame.  Ends are fixed: the first
and last frames of both segments are matched.
"""
from __future__ import annotations

import csv
import functools
import logging
import math
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..core.data import SHARED_DATA_DIR
from ..core.errors import InputError, SpeechEngineError, TimingFormatError
from ..speech.lexicon import Lexicon, pronounce, split_stress
from ..core.timeline import SILENCE, VOWELS, Phone, Timeline
from .tracks import SILENCE_WORDS

logger = logging.getLogger(__name__)

__all__ = [
    "DEFAULT_GRID_DIR",
    "SILENCE_WORDS",
    "DEFAULT_MIN_PHONE_S",
    "DEFAULT_MARGIN_S",
    "DEFAULT_BAND_S",
    "METHODS",
    "GridUtterance",
    "read_grid_index",
    "word_pronunciations",
    "split_words_proportional",
    "mfcc",
    "dtw_path",
    "align_words_dtw",
    "align_grid_utterance",
    "write_grid_alignments",
]

Progress = Callable[[int, int], None]
WordInterval = tuple[float, float, str]

#: The shared GRID speaker-1 data folder, next to the repository.
DEFAULT_GRID_DIR = SHARED_DATA_DIR / "grid_s1"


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
#: Analysis settings of :func:`mfcc` used by :func:`align_words_dtw`.
_HOP_S = 0.010
#: The mel filterbank stops at 8 kHz: GRID audio is 16 kHz.
_FMAX_HZ = 8000.0
#: Bounds of espeak-ng's rate when matching the recording's speaking rate.
_RATE_BOUNDS_WPM = (80.0, 449.0)

METHODS = ("proportional", "dtw", "hmm")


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
    :func:`write_grid_alignments` runs every utterance in a fresh process.

    Parameters
    ----------
    words : sequence of (start_s, end_s, word)
        A word alignment in seconds, time-ordered (:func:`synth.fitting.tracks.read_word_alignment`).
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
# Features
# --------------------------------------------------------------------------------------


def _hz_to_mel(f_hz):
    return 2595.0 * np.log10(1.0 + np.asarray(f_hz, float) / 700.0)


def _mel_to_hz(m):
    return 700.0 * (10.0 ** (np.asarray(m, float) / 2595.0) - 1.0)


@functools.lru_cache(maxsize=16)
def _mel_filterbank(sample_rate_hz: int, n_fft: int, n_mels: int, fmin_hz: float, fmax_hz: float) -> np.ndarray:
    """Triangular HTK-mel filters, shape (n_mels, n_fft // 2 + 1), peak 1."""
    freqs = np.arange(n_fft // 2 + 1) * sample_rate_hz / n_fft
    edges = _mel_to_hz(np.linspace(_hz_to_mel(fmin_hz), _hz_to_mel(fmax_hz), n_mels + 2))
    lo, mid, hi = edges[:-2, None], edges[1:-1, None], edges[2:, None]
    rising = (freqs[None, :] - lo) / (mid - lo)
    falling = (hi - freqs[None, :]) / (hi - mid)
    fb = np.clip(np.minimum(rising, falling), 0.0, None)
    fb.setflags(write=False)
    return fb


@functools.lru_cache(maxsize=16)
def _dct_matrix(n_in: int, n_out: int) -> np.ndarray:
    """Orthonormal DCT-II rows 0..n_out-1, shape (n_out, n_in)."""
    k = np.arange(n_out)[:, None]
    n = np.arange(n_in)[None, :]
    m = np.sqrt(2.0 / n_in) * np.cos(np.pi * k * (2 * n + 1) / (2 * n_in))
    m[0] /= np.sqrt(2.0)
    m.setflags(write=False)
    return m


def _deltas(x: np.ndarray, width: int = 2) -> np.ndarray:
    """Regression deltas over +-width frames (edges repeated), shape like ``x``."""
    n = x.shape[0]
    padded = np.pad(x, ((width, width), (0, 0)), mode="edge")
    num = sum(k * (padded[width + k : width + k + n] - padded[width - k : width - k + n]) for k in range(1, width + 1))
    return num / (2.0 * sum(k * k for k in range(1, width + 1)))


def _cmvn(x: np.ndarray, stats_rows: slice | None) -> np.ndarray:
    ref = x if stats_rows is None else x[stats_rows]
    if ref.shape[0] == 0:
        ref = x
    mu = ref.mean(axis=0)
    sd = ref.std(axis=0)
    return (x - mu) / np.where(sd > 1e-8, sd, 1.0)


def mfcc(
    audio: np.ndarray,
    *,
    sample_rate_hz: int,
    n_mfcc: int = 13,
    n_mels: int = 40,
    frame_s: float = 0.025,
    hop_s: float = _HOP_S,
    fmin_hz: float = 50.0,
    fmax_hz: float | None = None,
    preemphasis: float = 0.97,
    floor_db: float = 80.0,
    deltas: bool = False,
    accelerations: bool = False,
    cmvn: bool = True,
    cmvn_span_s: tuple[float, float] | None = None,
) -> np.ndarray:
    """Mel-frequency cepstral coefficients, frame ``k`` centred at ``k * hop_s``.

    Parameters
    ----------
    audio : ndarray, shape (n_samples,)
        Mono samples.
    sample_rate_hz : int
        Their rate.
    n_mfcc : int
        Cepstral coefficients kept, c0 (log energy) included.
    n_mels : int
        Mel bands.
    frame_s, hop_s : float
        Hann window length and frame step in seconds.
    fmin_hz, fmax_hz : float
        Filterbank range; ``fmax_hz`` defaults to min(8 kHz, Nyquist).
    preemphasis : float
        Coefficient of ``y[n] = x[n] - a x[n-1]`` (0 disables it).
    floor_db : float
        Band energies are floored this many dB below the loudest band energy
        of the utterance (keeps digital silence finite).
    deltas : bool
        Append regression deltas (+-2 frames): ``2 * n_mfcc`` columns.
    accelerations : bool
        Also append the deltas of the deltas (needs ``deltas``): ``3 * n_mfcc`` columns.
    cmvn : bool
        Normalise every column to zero mean, unit variance.
    cmvn_span_s : (start_s, end_s), optional
        Take the CMVN statistics from the frames in this span only (e.g. the
        speech, so the amount of leading silence does not shift them); default
        all frames.

    Returns
    -------
    ndarray of float, shape (n_frames, n_mfcc), (n_frames, 2 * n_mfcc) or (n_frames, 3 * n_mfcc)
        ``n_frames = 1 + n_samples // hop``, hop in samples.  All finite.

    Raises
    ------
    InputError
        Bad audio (not 1-D, non-finite, empty) or settings.
    """
    x = np.asarray(audio, dtype=np.float64)
    if x.ndim != 1 or x.size == 0 or not np.isfinite(x).all():
        raise InputError(f"mfcc needs finite mono audio of shape (n_samples,), got shape {x.shape}")
    if not isinstance(sample_rate_hz, (int, np.integer)) or sample_rate_hz <= 0:
        raise InputError(f"sample_rate_hz={sample_rate_hz!r}; expected a positive integer")
    nyquist = sample_rate_hz / 2.0
    fmax = min(_FMAX_HZ, nyquist) if fmax_hz is None else float(fmax_hz)
    win = int(round(frame_s * sample_rate_hz))
    hop = int(round(hop_s * sample_rate_hz))
    if hop < 1 or win < 2:
        raise InputError(f"frame_s={frame_s}, hop_s={hop_s} give {win}/{hop} samples; expected >= 2 and >= 1")
    if not (0 <= fmin_hz < fmax <= nyquist):
        raise InputError(f"filterbank range [{fmin_hz}, {fmax}] Hz; expected 0 <= fmin < fmax <= {nyquist} Hz")
    if not (1 <= n_mfcc <= n_mels):
        raise InputError(f"n_mfcc={n_mfcc}, n_mels={n_mels}; expected 1 <= n_mfcc <= n_mels")
    if not 0.0 <= preemphasis < 1.0:
        raise InputError(f"preemphasis={preemphasis}; expected 0 <= a < 1")
    if accelerations and not deltas:
        raise InputError("accelerations=True needs deltas=True (they are the deltas' deltas)")
    if preemphasis:
        x = np.concatenate([x[:1], x[1:] - preemphasis * x[:-1]])
    n_frames = 1 + x.size // hop
    pad = win // 2
    padded = np.pad(x, (pad, pad + win))
    idx = np.arange(win)[None, :] + hop * np.arange(n_frames)[:, None]
    # Periodic Hann: the standard analysis window (sums to a constant at 50 % overlap).
    window = 0.5 - 0.5 * np.cos(2.0 * np.pi * np.arange(win) / win)
    n_fft = 1 << (win - 1).bit_length()
    power = np.abs(np.fft.rfft(padded[idx] * window, n=n_fft, axis=1)) ** 2
    bands = power @ _mel_filterbank(int(sample_rate_hz), n_fft, n_mels, float(fmin_hz), float(fmax)).T
    peak = float(bands.max())
    floor = peak * 10.0 ** (-floor_db / 10.0) if peak > 0 else 1e-30
    ceps = np.log(np.maximum(bands, floor)) @ _dct_matrix(n_mels, n_mfcc).T
    if deltas:
        d = _deltas(ceps)
        ceps = np.hstack([ceps, d, _deltas(d)] if accelerations else [ceps, d])
    if cmvn:
        rows = None
        if cmvn_span_s is not None:
            a = max(0, int(math.ceil(cmvn_span_s[0] / hop_s)))
            b = min(n_frames, int(math.floor(cmvn_span_s[1] / hop_s)) + 1)
            rows = slice(a, b)
        ceps = _cmvn(ceps, rows)
    return ceps


# --------------------------------------------------------------------------------------
# DTW
# --------------------------------------------------------------------------------------


def dtw_path(cost: np.ndarray, *, band: int | None = None) -> np.ndarray:
    """Minimum-cost monotone warping path through a local cost matrix.

    Step pattern "symmetric2" (Sakoe & Chiba 1978): from (i-1, j) and (i, j-1)
    at weight 1, from (i-1, j-1) at weight 2; no slope constraint.  The path
    runs from (0, 0) to (n-1, m-1).

    Parameters
    ----------
    cost : ndarray, shape (n, m)
        Non-negative local distances between frame i of one sequence and frame
        j of the other.
    band : int, optional
        Sakoe-Chiba band: only cells within ``band`` frames (counted along the
        longer axis) of the straight line from (0, 0) to (n-1, m-1) are
        allowed.  For a non-square matrix it is widened if needed to the
        slope of that line (rounded up), so a path always exists.  None: no
        band.

    Returns
    -------
    ndarray of int, shape (L, 2)
        The path's (i, j) pairs in order; both columns non-decreasing, each
        step (0,1), (1,0) or (1,1).

    Raises
    ------
    InputError
        If ``cost`` is not a finite 2-D array with both sizes >= 1, or ``band`` < 0.
    """
    c = np.asarray(cost, dtype=float)
    if c.ndim != 2 or 0 in c.shape or not np.isfinite(c).all():
        raise InputError(f"dtw_path needs a finite (n, m) cost matrix with n, m >= 1; got shape {c.shape}")
    n, m = c.shape
    allowed = np.ones((n, m), dtype=bool)
    if band is not None:
        if band < 0:
            raise InputError(f"band={band}; expected a number of frames >= 0 or None")
        if n > 1 and m > 1:
            i = np.arange(n)[:, None] / (n - 1)
            j = np.arange(m)[None, :] / (m - 1)
            long_axis = max(n, m) - 1
            short_axis = min(n, m) - 1
            # One step along the short axis moves the line by long/short frames on
            # the long axis; a band narrower than that would cut the path.  A
            # square matrix has the plain diagonal as a path, so any band works.
            needed = 0 if n == m else math.ceil(long_axis / short_axis)
            radius = max(float(band), needed)
            allowed = np.abs(i - j) * long_axis <= radius + 1e-9
    inf = np.inf
    acc = np.full((n, m), inf)
    # 0 = diagonal, 1 = from (i-1, j), 2 = from (i, j-1)
    step = np.zeros((n, m), dtype=np.int8)
    row_cost = np.where(allowed[0], c[0], inf)
    acc[0] = np.cumsum(row_cost)
    acc[0, 0] = c[0, 0]
    step[0, 1:] = 2
    for i in range(1, n):
        ci = np.where(allowed[i], c[i], inf)
        vert = acc[i - 1] + ci
        diag = np.full(m, inf)
        diag[1:] = acc[i - 1, :-1] + 2.0 * ci[1:]
        a = np.minimum(vert, diag)
        choice = np.where(diag <= vert, 0, 1).astype(np.int8)
        # Horizontal moves: acc[i, j] = min_k<=j (a[k] + sum_{k<l<=j} c[i, l]),
        # a running minimum over a cumulative sum (no Python loop over j).
        finite = np.where(np.isfinite(ci), ci, 0.0)
        csum = np.cumsum(finite)
        best = np.minimum.accumulate(a - csum) + csum
        best = np.where(np.isfinite(ci), best, inf)
        horiz = np.full(m, inf)
        horiz[1:] = best[:-1] + ci[1:]
        use_h = horiz < a
        acc[i] = np.where(use_h, horiz, a)
        step[i] = np.where(use_h, 2, choice)
    if not np.isfinite(acc[-1, -1]):  # pragma: no cover - the band widening prevents it
        raise InputError(f"dtw_path: no path through the {n}x{m} cost matrix within band {band}")
    path = [(n - 1, m - 1)]
    i, j = n - 1, m - 1
    while i > 0 or j > 0:
        s = step[i, j]
        if i == 0:
            j -= 1
        elif j == 0:
            i -= 1
        elif s == 0:
            i, j = i - 1, j - 1
        elif s == 1:
            i -= 1
        else:
            j -= 1
        path.append((i, j))
    return np.array(path[::-1], dtype=int)


# --------------------------------------------------------------------------------------
# DTW alignment
# --------------------------------------------------------------------------------------


def _euclidean(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Pairwise Euclidean distances, shape (len(a), len(b))."""
    d2 = (a * a).sum(1)[:, None] + (b * b).sum(1)[None, :] - 2.0 * a @ b.T
    return np.sqrt(np.maximum(d2, 0.0))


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


def _speech_span(rows: list[WordInterval]) -> tuple[float, float] | None:
    spoken = [(s, e) for s, e, w in rows if not _is_silence(w)]
    if not spoken:
        return None
    return spoken[0][0], spoken[-1][1]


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

    1. espeak-ng speaks all the words of the alignment as one clause with the
       lexicon's pronunciations (so it has coarticulated context), at a rate
       making its speech as long as the recording's (``match_rate``).
    2. Both signals get :func:`mfcc` features (with deltas if ``deltas``),
       each at its own sample rate with the same filterbank in Hz, each
       normalised (CMVN) with statistics over its own speech span only.
    3. For every word, espeak-ng's frames of that word and the recording's
       frames of the word interval, each extended by ``margin_s``, are aligned
       by :func:`dtw_path` (band ``band_s``).
    4. Every inner phone boundary of espeak-ng's word is mapped through the
       path (each espeak-ng frame goes to the mean time of the recording's
       frames matched to it; linear in between), then clipped into the word
       interval with phones at least ``min_phone_s`` long.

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

    Notes
    -----
    espeak-ng carries pitch-flutter state from one synthesis to the next (a
    function-static counter in its wave generator that no API resets), so
    the result depends slightly on what this process synthesised before: on
    GRID s1, running the utterances after other speech moved 1.8 % of the
    boundaries by more than 10 ms.  For reproducible files use
    :func:`write_grid_alignments`, which aligns each utterance in a fresh
    process.

    On GRID s1 (``bench/align_check.py --sweep``) deltas and rate matching
    are close calls: without deltas 75.5 % of P/B/M closures fall within
    40 ms of the phone (74.2 % with) at the same vowel/consonant aperture AUC
    (0.700 / 0.701) but a smaller gain over chance in putting the word's
    aperture peak in its vowel (21.8 against 22.7 points); without rate
    matching 73.9 % and AUC 0.694.  The defaults keep both.
    """
    rows = _check_words(words)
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
    prons = word_pronunciations(rows, lexicon=lexicon)
    spoken_idx = [k for k, p in enumerate(prons) if p is not None]
    if not spoken_idx:
        return Timeline(_assemble(rows, [None] * len(rows)), x, int(sample_rate_hz))
    span = _speech_span(rows)
    speech_s = sum(rows[k][1] - rows[k][0] for k in spoken_idx)
    ref, ref_phones, rate = _espeak_reference(
        [prons[k] for k in spoken_idx], voice=voice, speech_s=speech_s, match_rate=match_rate
    )
    logger.debug("espeak-ng reference at %.0f wpm: %.3f s", rate, ref.duration_s)
    ref_span = (ref_phones[0].start_s, ref_phones[-1].end_s)
    # Both analyses use the same filterbank in Hz (50 Hz .. 8 kHz) and the same
    # window and hop in seconds, so espeak-ng's 22.05 kHz audio needs no
    # resampling: a different FFT size only scales all band energies alike,
    # which moves c0 alone, and CMVN removes that.
    fmax = min(_FMAX_HZ, sample_rate_hz / 2.0, ref.sample_rate_hz / 2.0)
    f_rec = mfcc(x, sample_rate_hz=int(sample_rate_hz), fmax_hz=fmax, deltas=deltas, cmvn_span_s=span)
    f_ref = mfcc(ref.audio, sample_rate_hz=int(ref.sample_rate_hz), fmax_hz=fmax, deltas=deltas, cmvn_span_s=ref_span)
    band = None if band_s is None else max(2, int(round(band_s / _HOP_S)))

    per_word: list[list[Phone] | None] = [None] * len(rows)
    cursor = 0
    for k in spoken_idx:
        s, e, w = rows[k]
        pron = prons[k]
        mine = ref_phones[cursor : cursor + len(pron)]
        cursor += len(pron)
        if len(pron) == 1:
            per_word[k] = _phones_in(s, [], e, pron, w)
            continue
        a_ref = max(0, int(round((mine[0].start_s - margin_s) / _HOP_S)))
        b_ref = min(f_ref.shape[0] - 1, int(round((mine[-1].end_s + margin_s) / _HOP_S)))
        a_rec = max(0, int(round((s - margin_s) / _HOP_S)))
        b_rec = min(f_rec.shape[0] - 1, int(round((e + margin_s) / _HOP_S)))
        inner_ref = np.array([p.start_s for p in mine[1:]])
        if b_ref <= a_ref or b_rec <= a_rec:
            bounds = s + (inner_ref - mine[0].start_s) / max(mine[-1].end_s - mine[0].start_s, 1e-9) * (e - s)
        else:
            cost = _euclidean(f_ref[a_ref : b_ref + 1], f_rec[a_rec : b_rec + 1])
            path = dtw_path(cost, band=band)
            # Mean recording frame matched to each espeak-ng frame (monotone in i).
            counts = np.bincount(path[:, 0])
            mean_j = np.bincount(path[:, 0], weights=path[:, 1]) / counts
            t_ref = (a_ref + np.arange(counts.size)) * _HOP_S
            t_rec = (a_rec + mean_j) * _HOP_S
            bounds = np.interp(inner_ref, t_ref, t_rec)
        bounds = _constrain(np.asarray(bounds, float), s, e, min_phone_s)
        per_word[k] = _phones_in(s, list(bounds), e, pron, w)
    return Timeline(_assemble(rows, per_word), x, int(sample_rate_hz))


# --------------------------------------------------------------------------------------
# GRID folders
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class GridUtterance:
    """One row of a GRID folder's ``index.csv``.

    Attributes
    ----------
    id : str
        Utterance id, e.g. ``"bbaf2n"``.
    frames : int
        Video frames.
    duration_s : float
        Video duration.
    transcript : str
        The six words.
    """

    id: str
    frames: int
    duration_s: float
    transcript: str


def read_grid_index(grid_dir: str | os.PathLike = DEFAULT_GRID_DIR) -> tuple[GridUtterance, ...]:
    """Read ``<grid_dir>/index.csv`` (``id,frames,duration_s,transcript``).

    Returns
    -------
    tuple of GridUtterance
        In file order.

    Raises
    ------
    InputError
        If the file cannot be read.
    TimingFormatError
        If a row is malformed.
    """
    path = Path(grid_dir) / "index.csv"
    try:
        with path.open(newline="", encoding="utf-8-sig") as fh:
            rows = list(csv.DictReader(fh))
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise InputError(f"cannot read GRID index {str(path)!r}: {exc}") from exc
    out = []
    for n, row in enumerate(rows, start=2):
        try:
            out.append(GridUtterance(row["id"].strip(), int(row["frames"]), float(row["duration_s"]), row["transcript"].strip()))
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            raise TimingFormatError(
                f"{path}:{n}: row {row!r} is not 'id,frames,duration_s,transcript'"
            ) from exc
    if not out:
        raise TimingFormatError(f"{path}: no utterances; expected rows 'id,frames,duration_s,transcript'")
    return tuple(out)


def align_grid_utterance(
    grid_dir: str | os.PathLike, utterance_id: str, *, method: str = "dtw", **options
) -> Timeline:
    """Phone timeline of one GRID utterance (``tracks/<id>.align``, ``audio/<id>.flac``).

    Parameters
    ----------
    grid_dir : path-like
        A GRID folder (see :data:`DEFAULT_GRID_DIR`).
    utterance_id : str
    method : {"dtw", "proportional"}
    **options
        Passed to :func:`align_words_dtw` or :func:`split_words_proportional`.

    Returns
    -------
    Timeline
    """
    from ..output.audio import read_audio
    from .tracks import read_word_alignment

    if method not in ("dtw", "proportional"):
        hint = " (the HMMs are trained on a corpus: use write_grid_alignments)" if method == "hmm" else ""
        raise InputError(f"method={method!r}; expected 'dtw' or 'proportional'{hint}")
    grid = Path(grid_dir)
    words = read_word_alignment(grid / "tracks" / f"{utterance_id}.align")
    if method == "proportional":
        return split_words_proportional(words, **options)
    audio, sr = read_audio(grid / "audio" / f"{utterance_id}.flac")
    return align_words_dtw(words, audio, sr, **options)


def _without_stress(timeline: Timeline) -> Timeline:
    return Timeline(tuple(Phone(p.phoneme, p.start_s, p.end_s, None, p.word) for p in timeline.phones))


def _align_in_worker(task) -> Timeline:
    """Pool task: one utterance in a fresh interpreter (see write_grid_alignments).

    The parent reads the files, so a child imports only this module, the
    lexicon and espeak-ng (not PyAV/scipy.signal of ``synth.output.audio``).
    """
    method, words, audio, sample_rate_hz = task
    if method == "proportional":
        timeline = split_words_proportional(words)
    else:
        timeline = align_words_dtw(words, audio, sample_rate_hz)
    return _without_stress(timeline)


def write_grid_alignments(
    grid_dir: str | os.PathLike,
    out_dir: str | os.PathLike,
    *,
    method: str = "hmm",
    train_ids: Sequence[str] | None = None,
    progress: Progress | None = None,
    workers: int | None = None,
) -> list[Path]:
    """Write ``<out_dir>/<id>.lab`` for every utterance of ``<grid_dir>/index.csv``.

    Each file holds ``start end PHONE`` lines in seconds (7 decimals), ARPAbet
    without stress or ``sil``, contiguous from 0 s to the end of the word
    alignment (:func:`synth.formats.write_lab`: temp file + ``os.replace``).

    ``"hmm"`` (the default) runs the ``"dtw"`` alignment of every utterance,
    trains the speaker's phone HMMs on the ``train_ids`` utterances starting
    from it (:func:`synth.fitting.phone_hmm.train_phone_hmm`) and re-segments every
    utterance with them (:func:`synth.fitting.phone_hmm.align_phones`).

    Determinism: espeak-ng's wave generator keeps state from one synthesis to
    the next (a function-static pitch-flutter counter that no API call
    resets), so in one process the espeak-ng reference of an utterance
    depends on everything synthesised before it; on GRID s1 that moved 1.8 %
    of the DTW boundaries by more than 10 ms.  Every utterance is therefore
    aligned in a fresh interpreter (``multiprocessing`` "spawn" pool, one
    task per child), which makes each DTW file a function of its own inputs
    only: the same bytes whatever else was written or synthesised, in any
    order.  The HMMs are a function of the training utterances' DTW
    alignments and audio, so an ``"hmm"`` file is the same for the same
    ``train_ids``.

    Parameters
    ----------
    grid_dir : path-like
        Folder with ``index.csv``, ``tracks/<id>.align`` and (for ``"dtw"``
        and ``"hmm"``) ``audio/<id>.flac``.
    out_dir : path-like
        Created if missing.
    method : {"hmm", "dtw", "proportional"}
    train_ids : sequence of str, optional
        ``"hmm"`` only: the utterances the HMMs are trained on (default: all
        of them).  The experiment passes its fitting set, so the held-out
        utterances' alignments come from models that never heard them.
    progress : callable, optional
        Called as ``progress(done, total)``: after each utterance (twice per
        utterance for ``"hmm"``, plus once per training round).
    workers : int, optional
        Worker processes (default: the number of CPUs, at most 4).

    Returns
    -------
    list of Path
        The files written, in index order.

    Raises
    ------
    InputError
        Bad method, worker count or training ids, unreadable inputs.
    OutputError
        If a file cannot be written (files already written stay complete).
    """
    import multiprocessing

    from ..core.errors import OutputError
    from ..formats import write_lab

    if method not in METHODS:
        raise InputError(f"method={method!r}; expected one of {', '.join(METHODS)}")
    if train_ids is not None and method != "hmm":
        raise InputError(f"train_ids go with method='hmm'; method={method!r} learns nothing")
    if workers is None:
        workers = max(1, min(4, os.cpu_count() or 1))
    if not isinstance(workers, int) or isinstance(workers, bool) or workers < 1:
        raise InputError(f"workers={workers!r}; expected a positive integer")
    grid = Path(grid_dir).resolve()
    utterances = read_grid_index(grid)
    ids = [u.id for u in utterances]
    if train_ids is not None:
        unknown = sorted(set(train_ids) - set(ids))
        if unknown:
            raise InputError(f"train_ids {unknown[:5]!r} are not utterances of {str(grid / 'index.csv')!r}; "
                             "expected a subset of its ids")
        if not train_ids:
            raise InputError(f"train_ids is empty; the HMMs need at least one of the {len(ids)} utterances of "
                             f"{str(grid / 'index.csv')!r} to learn from")
    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"cannot create output folder {str(out)!r}: {exc.strerror or exc}") from exc
    from ..output.audio import read_audio
    from .tracks import read_word_alignment

    base = "dtw" if method == "hmm" else method
    audio: dict[str, tuple[np.ndarray, int]] = {}

    def tasks():
        # A generator: the pool reads ahead only as far as it has work.
        for utt in utterances:
            words = read_word_alignment(grid / "tracks" / f"{utt.id}.align")
            if base == "dtw":
                samples, sr = read_audio(grid / "audio" / f"{utt.id}.flac")
                if method == "hmm":
                    audio[utt.id] = (samples, sr)
            else:
                samples, sr = None, None
            yield base, words, samples, sr

    n = len(utterances)
    from . import phone_hmm  # (it builds on this module's mfcc)

    total = n if method != "hmm" else 2 * n + phone_hmm.DEFAULT_ITERATIONS
    timelines: list[Timeline] = []
    written: list[Path] = []
    context = multiprocessing.get_context("spawn")
    with context.Pool(processes=min(workers, n), maxtasksperchild=1) as pool:
        # imap keeps index order; each task runs in a new child (maxtasksperchild=1).
        for k, (utt, timeline) in enumerate(zip(utterances, pool.imap(_align_in_worker, tasks())), start=1):
            if method == "hmm":
                timelines.append(timeline)
            else:
                written.append(_write_one(out, utt.id, timeline, write_lab))
            if progress is not None:
                progress(k, total)
    if method != "hmm":
        return written
    feats = {uid: phone_hmm.features(samples, sample_rate_hz=sr) for uid, (samples, sr) in audio.items()}
    train = set(ids if train_ids is None else train_ids)
    model = phone_hmm.train_phone_hmm(
        [(feats[uid], tl) for uid, tl in zip(ids, timelines) if uid in train],
        progress=None if progress is None else (lambda done, _: progress(n + done, total)))
    logger.info("phone HMMs trained on %d utterances", len(train))
    for k, (uid, tl) in enumerate(zip(ids, timelines), start=1):
        written.append(_write_one(out, uid, phone_hmm.align_phones(model, feats[uid], tl), write_lab))
        if progress is not None:
            progress(n + phone_hmm.DEFAULT_ITERATIONS + k, total)
    return written


def _write_one(out: Path, uid: str, timeline: Timeline, write_lab) -> Path:
    target = out / f"{uid}.lab"
    write_lab(target, timeline)
    logger.debug("wrote %s (%d phones)", target, len(timeline.phones))
    return target
