"""Alignment of a recording to its words, and phone recognition without them (PocketSphinx).

With text, every word's pronunciation comes from the project's lexicon and G2P
(:func:`synth.speech.lexicon.pronounce` on the words of
:func:`synth.speech.text.normalize_text`, as the TTS uses them), since the visemes are
fitted on those phones.  Each word token is added to the decoder's dictionary as its own
entry ``w<index>`` with :meth:`Decoder.add_word`, in the stock en-us acoustic model's phone
set (ARPAbet without stress), so any text the TTS can say can be aligned and each aligned
phone maps back to its word and stress.  Without text, the stock phone language model
``en-us-phone.lm.bin`` drives an all-phone search.

A recording is processed as a stream (:func:`align_stream`):

1. an energy pass (:func:`synth.speech.chunking.energy_summary`) finds the speech threshold
   and the seconds of speech; less than ``min_voiced_s`` is "no speech";
2. a second pass splits the stream at pauses into chunks of ``chunk_min_s``..
   ``chunk_max_s`` (:func:`synth.speech.chunking.iter_chunks`) and aligns each with its
   share of the words: the words left, in proportion to the chunk's share of the speech
   left, plus a margin, form a linear finite-state grammar anchored at the previous
   chunk's last word that may stop after any word; the words it decodes are then aligned
   at the phone level (``set_alignment``).  The last chunk is forced to take every word
   left (``set_align_text``).  A recording no longer than ``chunk_max_s`` is one chunk.

PocketSphinx is imported inside functions only, so importing the package stays cheap.
"""
from __future__ import annotations

import logging
import os
from dataclasses import dataclass
from typing import Callable, Iterable

import numpy as np

from synth.core.errors import AlignmentError, InputError
from synth.core.timeline import ARPABET, SILENCE, VOWELS, Phone, Timeline
from .chunking import Chunk, energy_summary, iter_chunks
from .lexicon import cmudict_lookup, curated_lexicon, pronounce, split_stress
from .text import Word, normalize_text

logger = logging.getLogger(__name__)

#: Sample rate of the acoustic model, in Hz; audio is resampled to it for recognition only.
RECOGNITION_RATE_HZ = 16000

_ARPABET = frozenset(ARPABET)


@dataclass(frozen=True)
class AlignmentSettings:
    """Decoder options and failure thresholds.

    Decoder options (passed to PocketSphinx's ``Config``; see its documentation):

    Attributes
    ----------
    frame_rate_hz : int
        Analysis frames per second (``-frate``); the acoustic model is trained at 100.
    beam, word_beam, phone_beam : float
        Pruning beams of the alignment and word-grammar searches (``-beam``, ``-wbeam``,
        ``-pbeam``); PocketSphinx's defaults.
    silence_prob, filler_prob : float
        Probability of an optional silence / filler between words (``-silprob``,
        ``-fillprob``); PocketSphinx's defaults.
    recognition_beam : float
        ``-beam`` and ``-pbeam`` of the all-phone search (CMU's recommended 1e-20).
    recognition_lw : float
        Phone language-model weight (``-lw``) of the all-phone search (CMU's 2.0).
    phone_insertion_penalty : float
        ``-pip`` of the all-phone search (1.0: none).
    boundary_offset_s : float
        Added to every aligned boundary between two phones (seconds; 0: none).

    Failure thresholds:

    min_voiced_s : float
        Less speech than this (seconds of 10 ms frames above the speech threshold) is
        "no speech".  Set at 0.3 s: one short word; the shortest GRID fitting utterance
        has about 1.2 s above threshold.
    floor_percentile, voice_margin_db, min_speech_db : float
        The speech threshold: the ``floor_percentile`` percentile of frame levels (the
        noise floor) plus ``voice_margin_db``, never below ``min_speech_db`` dBFS.
        10 %, 15 dB, -60 dBFS: set on acoustic_corpus.wav and GRID fitting audio, whose
        pauses sit 20..40 dB below their vowels.
    max_phone_s : float
        An aligned phone longer than this (seconds) is implausible ...
    max_long_word_fraction : float
        ... and more than this fraction of the words having such a phone means the
        transcript does not fit (0.5: "most words").
    min_score_ratio : float
        The confidence test: the aligned acoustic log-likelihood per frame over the
        free phone loop's, both negative; a ratio above this (the alignment scores this
        many times worse) means the transcript does not fit.
    chunk_min_s, chunk_max_s : float
        Chunk length bounds for long recordings, in seconds.
    pause_s : float
        Shortest pause at which a chunk is cut, in seconds.
    window_margin_words : int
        Words beyond a chunk's expected share that its grammar may consume.
    """

    frame_rate_hz: int = 100
    beam: float = 1e-48
    word_beam: float = 7e-29
    phone_beam: float = 1e-48
    silence_prob: float = 0.005
    filler_prob: float = 1e-8
    recognition_beam: float = 1e-20
    recognition_lw: float = 2.0
    phone_insertion_penalty: float = 1.0
    boundary_offset_s: float = 0.0
    min_voiced_s: float = 0.3
    floor_percentile: float = 10.0
    voice_margin_db: float = 15.0
    min_speech_db: float = -60.0
    max_phone_s: float = 1.0
    max_long_word_fraction: float = 0.5
    min_score_ratio: float = 3.0
    chunk_min_s: float = 15.0
    chunk_max_s: float = 40.0
    pause_s: float = 0.2
    window_margin_words: int = 12

    def __post_init__(self) -> None:
        for name in ("beam", "word_beam", "phone_beam", "silence_prob", "filler_prob", "recognition_beam",
                     "recognition_lw", "phone_insertion_penalty", "max_phone_s", "chunk_min_s",
                     "chunk_max_s", "pause_s", "min_score_ratio"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and np.isfinite(value) and value > 0):
                raise InputError(f"AlignmentSettings.{name}={value!r}; expected a positive number")
        if not isinstance(self.frame_rate_hz, int) or not 50 <= self.frame_rate_hz <= 200:
            raise InputError(f"AlignmentSettings.frame_rate_hz={self.frame_rate_hz!r}; expected an integer 50..200")
        if self.chunk_min_s >= self.chunk_max_s:
            raise InputError(f"AlignmentSettings chunk_min_s={self.chunk_min_s} >= chunk_max_s={self.chunk_max_s}; "
                             "expected min < max")
        if not 0 < self.max_long_word_fraction <= 1:
            raise InputError(f"AlignmentSettings.max_long_word_fraction={self.max_long_word_fraction!r}; "
                             "expected a fraction in (0, 1]")


@dataclass(frozen=True)
class _Token:
    """One word of the transcript: its text and its ARPAbet phones with stress."""

    text: str
    phones: tuple[tuple[str, int | None], ...]


def transcript_words(text: str) -> list[_Token]:
    """The transcript's words with their pronunciations, as the TTS would say them.

    Raises
    ------
    InputError
        If the text has no words, or a word cannot be pronounced.
    """
    lexicon = curated_lexicon()

    def known(word: str) -> bool:
        return word in lexicon or cmudict_lookup(word) is not None

    out = []
    for token in normalize_text(text, is_known=known):
        if isinstance(token, Word):
            pron = pronounce(token.text, lexicon=lexicon)
            out.append(_Token(token.text, tuple(split_stress(p) for p in pron.phonemes)))
    if not out:
        raise InputError(f"transcript {text[:60]!r} has no words to align; expected at least one word")
    return out


def _config(settings: AlignmentSettings, *, phone_loop: bool):
    """A PocketSphinx Config for alignment (no dictionary, no LM) or the all-phone search."""
    from pocketsphinx import Config, get_model_path

    model = get_model_path()
    cfg = Config(hmm=os.path.join(model, "en-us", "en-us"), dict=None, lm=None, loglevel="FATAL",
                 frate=settings.frame_rate_hz)
    if phone_loop:
        cfg["allphone"] = os.path.join(model, "en-us", "en-us-phone.lm.bin")
        cfg["beam"] = cfg["pbeam"] = settings.recognition_beam
        cfg["lw"] = settings.recognition_lw
        cfg["pip"] = settings.phone_insertion_penalty
        cfg["backtrace"] = False
    else:
        cfg["beam"], cfg["wbeam"], cfg["pbeam"] = settings.beam, settings.word_beam, settings.phone_beam
        cfg["silprob"], cfg["fillprob"] = settings.silence_prob, settings.filler_prob
    return cfg


def _pcm(samples: np.ndarray) -> bytes:
    """float [-1, 1] -> 16-bit little-endian PCM bytes."""
    return (np.clip(samples, -1.0, 1.0) * 32767.0).astype("<i2").tobytes()


def _decode(decoder, pcm: bytes) -> None:
    decoder.start_utt()
    decoder.process_raw(pcm, full_utt=True)
    decoder.end_utt()


@dataclass
class _Aligner:
    """One decoder for the alignment of a transcript, chunk after chunk.

    Attributes
    ----------
    tokens : list of _Token
        The whole transcript; token ``i`` is the dictionary word ``w<i>``.
    """

    settings: AlignmentSettings
    tokens: list[_Token]

    def __post_init__(self) -> None:
        from pocketsphinx import Decoder

        self.decoder = Decoder(_config(self.settings, phone_loop=False))
        last = len(self.tokens) - 1
        for i, tok in enumerate(self.tokens):
            self.decoder.add_word(f"w{i}", " ".join(p for p, _ in tok.phones), update=i == last)

    def _phones(self, pcm: bytes, offset_s: float) -> tuple[list[Phone], float, int]:
        """Phone-level alignment of the current hypothesis: phones, total score, frames."""
        d, frate = self.decoder, self.settings.frame_rate_hz
        d.set_alignment()
        _decode(d, pcm)
        out: list[Phone] = []
        score, frames = 0.0, 0
        for word in d.get_alignment():
            tok = self.tokens[int(word.name[1:])] if word.name.startswith("w") and word.name[1:].isdigit() else None
            for k, ph in enumerate(word):
                a, b = offset_s + ph.start / frate, offset_s + (ph.start + ph.duration) / frate
                score, frames = score + ph.score, frames + ph.duration
                if tok is None:
                    out.append(Phone(SILENCE, a, b))
                else:
                    base, stress = tok.phones[k]
                    out.append(Phone(base, a, b, stress if base in VOWELS else None, tok.text))
        return out, score, frames

    def align(self, chunk: Chunk, first: int, stop: int, *, to_end: bool) -> tuple[list[Phone], int, float] | None:
        """Align words ``first..`` on a chunk: all up to ``stop`` if ``to_end``, else a prefix.

        Returns (phones, words used, score per frame), or None if the search found no path.
        """
        d = self.decoder
        pcm = _pcm(chunk.samples)
        if to_end:
            d.set_align_text(" ".join(f"w{i}" for i in range(first, stop)))
        else:
            n = stop - first
            trans = [(j, j + 1, 1.0, f"w{first + j}") for j in range(n)]
            trans += [(j, n + 1, 1.0) for j in range(1, n + 1)]
            d.set_fsg("window", d.create_fsg("window", 0, n + 1, trans))
            d.activate_search("window")
        _decode(d, pcm)
        hyp = d.hyp()
        if hyp is None or not hyp.hypstr.strip():
            return None
        used = len(hyp.hypstr.split())
        phones, score, frames = self._phones(pcm, chunk.start_s)
        return phones, used, score / max(frames, 1)


def _loop_score(settings: AlignmentSettings, decoder, pcm: bytes) -> float:
    """Acoustic score per frame of the free phone loop (the confidence test's yardstick)."""
    _decode(decoder, pcm)
    total = sum(seg.ascore for seg in decoder.seg())
    return total / max(decoder.n_frames(), 1)


def _recognized(decoder, chunk: Chunk, frate: int) -> list[Phone]:
    """Phones of an all-phone decode of a chunk (fillers and silence -> 'sil')."""
    _decode(decoder, _pcm(chunk.samples))
    out = []
    for seg in decoder.seg():
        a = chunk.start_s + seg.start_frame / frate
        b = chunk.start_s + (seg.end_frame + 1) / frate
        name = seg.word.upper()
        out.append(Phone(name if name in _ARPABET else SILENCE, a, min(b, chunk.end_s)))
    return out


def assemble(phones: Iterable[Phone], *, duration_s: float, boundary_offset_s: float = 0.0) -> Timeline:
    """A contiguous Timeline from 0 to ``duration_s``: gaps become 'sil', silences merge.

    Parameters
    ----------
    phones : iterable of Phone
        Time-ordered phones (absolute times), possibly with gaps or overlaps.
    duration_s : float
        End of the recording.
    boundary_offset_s : float
        Added to every boundary between two phones (not to 0 or the end).
    """
    rows: list[list] = []
    cursor = 0.0
    for p in phones:
        a, b = max(p.start_s, cursor), min(p.end_s, duration_s)
        if b <= a:
            continue
        if a > cursor + 1e-9:
            rows.append([SILENCE, cursor, a, None, None])
        rows.append([p.phoneme, a, b, p.stress, p.word])
        cursor = b
    if duration_s > cursor + 1e-9 or not rows:
        rows.append([SILENCE, cursor, max(duration_s, cursor), None, None])
    merged: list[list] = []
    for r in rows:
        if merged and r[0] == SILENCE and merged[-1][0] == SILENCE:
            merged[-1][2] = r[2]
        else:
            merged.append(r)
    for left, right in zip(merged, merged[1:]):
        t = min(max(left[2] + boundary_offset_s, left[1]), right[2])
        left[2] = right[1] = t
    return Timeline(tuple(Phone(*r) for r in merged if r[2] > r[1] or len(merged) == 1))


def _spread(tokens: list[_Token], start_s: float, end_s: float) -> list[Phone]:
    """The words' phones in equal shares of [start_s, end_s] (the partial-alignment fallback)."""
    flat = [(base, stress, tok.text) for tok in tokens for base, stress in tok.phones]
    if not flat:
        return []
    edges = np.linspace(start_s, end_s, len(flat) + 1)
    return [Phone(b, float(edges[i]), float(edges[i + 1]), s if b in VOWELS else None, w)
            for i, (b, s, w) in enumerate(flat)]


def _words_named(tokens: list[_Token], limit: int = 8) -> str:
    names = " ".join(t.text for t in tokens[:limit])
    return names + (f" ... ({len(tokens)} words)" if len(tokens) > limit else "")


def _check_durations(phones: list[Phone], settings: AlignmentSettings) -> None:
    """AlignmentError if most words have a phone longer than ``max_phone_s``."""
    words: dict[tuple[str, float], bool] = {}
    current = None
    for p in phones:
        if p.word is None:
            current = None
            continue
        if current is None or current[0] != p.word:
            current = (p.word, p.start_s)
            words[current] = False
        words[current] = words[current] or p.duration_s > settings.max_phone_s
    if words:
        share = sum(words.values()) / len(words)
        if share > settings.max_long_word_fraction:
            raise AlignmentError(
                f"transcript does not fit the audio: {share:.0%} of the words have a phone longer than "
                f"{settings.max_phone_s} s (expected at most {settings.max_long_word_fraction:.0%})")


def _align_chunks(chunks: Iterable[Chunk], tokens: list[_Token], *, voiced_s: float, total_s: float,
                  allow_partial: bool, settings: AlignmentSettings,
                  progress: Callable[[int, int], None] | None) -> list[Phone]:
    """Each chunk aligned with its share of the words (see the module docstring)."""
    aligner = _Aligner(settings, tokens)
    phones: list[Phone] = []
    failed: list[tuple[Chunk, int, int]] = []
    anchor, voiced_left, n = 0, voiced_s, len(tokens)
    for chunk in chunks:
        left = n - anchor
        expect = n - anchor if chunk.last else int(round(left * chunk.voiced_s / max(voiced_left, 1e-9)))
        voiced_left -= chunk.voiced_s
        if left > 0 and (chunk.last or chunk.voiced_s >= settings.min_voiced_s):
            stop = n if chunk.last else min(n, anchor + int(np.ceil(1.3 * expect)) + settings.window_margin_words)
            result = aligner.align(chunk, anchor, stop, to_end=chunk.last)
            if result is None:
                failed.append((chunk, anchor, min(n, anchor + max(expect, 1))))
                anchor = failed[-1][2]
            else:
                phones.extend(result[0])
                anchor += result[1]
        if progress is not None:
            progress(int(round(chunk.end_s * 1000)), int(round(total_s * 1000)))
    if failed and len(failed) == len(set(id(c) for c, _, _ in failed)) and not phones:
        chunk, first, stop = failed[0]
        raise AlignmentError(f"transcript does not fit the audio: no alignment of {_words_named(tokens)} "
                             f"to the recording ({len(failed)} chunk(s) failed, none aligned)")
    _check_durations(phones, settings)
    if failed:
        spans = "; ".join(f"{c.start_s:.2f}-{c.end_s:.2f} s: {_words_named(tokens[a:b])}" for c, a, b in failed)
        if not allow_partial:
            raise AlignmentError(f"partial alignment: {len(failed)} chunk(s) failed to align ({spans}); "
                                 "expected every chunk to align (allow_partial spreads their words)")
        logger.warning("partial alignment: words spread evenly over the chunks that failed: %s", spans)
        for c, a, b in failed:
            phones.extend(_spread(tokens[a:b], c.start_s, c.end_s))
        phones.sort(key=lambda p: p.start_s)
    return phones


def _recognize_chunks(chunks: Iterable[Chunk], *, total_s: float, settings: AlignmentSettings,
                      progress: Callable[[int, int], None] | None) -> list[Phone]:
    from pocketsphinx import Decoder

    decoder = Decoder(_config(settings, phone_loop=True))
    phones: list[Phone] = []
    for chunk in chunks:
        phones.extend(_recognized(decoder, chunk, settings.frame_rate_hz))
        if progress is not None:
            progress(int(round(chunk.end_s * 1000)), int(round(total_s * 1000)))
    return phones


def align_stream(blocks: Callable[[], Iterable[np.ndarray]], *, duration_s: float | None = None,
                 text: str | None = None, allow_partial: bool = False,
                 settings: AlignmentSettings = AlignmentSettings(),
                 progress: Callable[[int, int], None] | None = None) -> Timeline:
    """Align (or recognise) a recording given as a stream of blocks, with flat memory.

    Parameters
    ----------
    blocks : callable
        ``blocks()`` returns a fresh iterator of float32 mono blocks, shape (n,), at
        :data:`RECOGNITION_RATE_HZ`, of any size.  It is called twice: the energy pass,
        then the decoding pass.
    duration_s : float, optional
        The recording's length if known; only checked against the stream's.
    text : str, optional
        The transcript: forced alignment.  None: phone recognition.
    allow_partial : bool
        Spread the words of chunks that fail to align over their span (with a warning)
        instead of raising.
    settings : AlignmentSettings
        Decoder options and thresholds.
    progress : callable, optional
        ``progress(done_ms, total_ms)`` after each chunk, in milliseconds of audio.

    Returns
    -------
    Timeline
        ARPAbet phones (stress and word from the transcript; None without text) and
        ``'sil'``, contiguous from 0 to the stream's end; no audio attached.

    Raises
    ------
    AlignmentError
        No speech (less than ``settings.min_voiced_s``), a transcript that does not fit,
        or a partial alignment without ``allow_partial``.
    InputError
        A text with no pronounceable words, a malformed block.
    """
    rate = RECOGNITION_RATE_HZ
    tokens = transcript_words(text) if text is not None else None
    summary = energy_summary(blocks(), rate_hz=rate, floor_percentile=settings.floor_percentile,
                             margin_db=settings.voice_margin_db, min_threshold_db=settings.min_speech_db)
    if duration_s is not None and abs(duration_s - summary.duration_s) > 0.05:
        logger.warning("stream lasts %.3f s, not the %.3f s announced", summary.duration_s, duration_s)
    if summary.voiced_s < settings.min_voiced_s:
        raise AlignmentError(
            f"no speech in the recording: {summary.voiced_s:.2f} s of {summary.duration_s:.2f} s above the speech "
            f"threshold ({summary.threshold_db:.0f} dBFS); expected at least {settings.min_voiced_s} s")
    chunks = iter_chunks(blocks(), rate_hz=rate, threshold_db=summary.threshold_db, min_s=settings.chunk_min_s,
                         max_s=settings.chunk_max_s, min_pause_s=settings.pause_s,
                         min_tail_voiced_s=settings.min_voiced_s)
    if tokens is None:
        phones = _recognize_chunks(chunks, total_s=summary.duration_s, settings=settings, progress=progress)
    else:
        phones = _align_chunks(chunks, tokens, voiced_s=summary.voiced_s, total_s=summary.duration_s,
                               allow_partial=allow_partial, settings=settings, progress=progress)
    return assemble(phones, duration_s=summary.duration_s, boundary_offset_s=settings.boundary_offset_s)


def to_recognition_audio(audio: np.ndarray, sample_rate_hz: int) -> np.ndarray:
    """(n,) or (n, channels) float audio at any rate -> float32 mono at :data:`RECOGNITION_RATE_HZ`."""
    x = np.asarray(audio, dtype=np.float32)
    if x.ndim == 2:
        x = x.mean(axis=1)
    if x.ndim != 1:
        raise InputError(f"audio has shape {x.shape}; expected (n,) or (n, channels)")
    if not isinstance(sample_rate_hz, (int, np.integer)) or sample_rate_hz <= 0:
        raise InputError(f"sample_rate_hz={sample_rate_hz!r}; expected a positive integer")
    if not np.all(np.isfinite(x)):
        raise InputError("audio has NaN or infinite samples; expected finite floats in [-1, 1]")
    if sample_rate_hz != RECOGNITION_RATE_HZ:
        from math import gcd

        from scipy.signal import resample_poly

        g = gcd(int(sample_rate_hz), RECOGNITION_RATE_HZ)
        x = resample_poly(x, RECOGNITION_RATE_HZ // g, int(sample_rate_hz) // g).astype(np.float32)
    return x


def align_recording(audio: np.ndarray, *, sample_rate_hz: int, text: str | None = None,
                    allow_partial: bool = False, settings: AlignmentSettings = AlignmentSettings(),
                    progress: Callable[[int, int], None] | None = None) -> Timeline:
    """Align ``text`` to a recording held in memory, or recognise its phones without text.

    Parameters
    ----------
    audio : ndarray, shape (n,) or (n, channels)
        Float samples in [-1, 1] at ``sample_rate_hz`` (resampled to 16 kHz mono inside).
    sample_rate_hz : int
        Its sample rate.
    text, allow_partial, settings, progress
        As :func:`align_stream`.

    Returns
    -------
    Timeline
        As :func:`align_stream`: contiguous from 0 to the audio's duration, no audio attached.

    Raises
    ------
    AlignmentError, InputError
        As :func:`align_stream`.
    """
    x = to_recognition_audio(audio, sample_rate_hz)
    block = 10 * RECOGNITION_RATE_HZ

    def blocks():
        return (x[i:i + block] for i in range(0, len(x), block))

    return align_stream(blocks, duration_s=len(x) / RECOGNITION_RATE_HZ, text=text, allow_partial=allow_partial,
                        settings=settings, progress=progress)
