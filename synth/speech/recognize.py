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
   and the seconds of speech; less than ``min_voiced_s`` is "no speech" (without text,
   so is less than ``min_voiced_s`` of recognised phones, or fewer than
   ``min_phone_rate_hz`` of them per second they cover: a tone, a buzz, a noise burst);
2. a second pass splits the stream at pauses into chunks of ``chunk_min_s``..
   ``chunk_max_s`` (:func:`synth.speech.chunking.iter_chunks`) and aligns each with its
   share of the words: the words left, in proportion to the chunk's share of the speech
   left, plus a margin, form a linear finite-state grammar anchored at the previous
   chunk's last word that may stop after any word; the words it decodes are then aligned
   at the phone level (``set_align_text``, then ``set_alignment``).  The last chunk is
   forced to take every word left.  A recording no longer than ``chunk_max_s`` is one
   chunk.

Each search runs with the normal beams, then, if it finds no path, with the wide retry
beams.  If the phone-level pass cannot follow a word-level path, the chunk is re-aligned
piece by piece between the word pass's silences.  A chunk fails when no path is found or
its acoustic score per frame is below ``min_score_per_frame``; the whole alignment fails
when most words have a phone over ``max_phone_s``.  Settings, decoder configuration and
the transcript's words are in :mod:`synth.speech.sphinx`; :class:`LiveRecognizer` (in
:mod:`synth.speech.live`) is re-exported here.

PocketSphinx is imported inside functions only, so importing the package stays cheap.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Callable, Iterable

import numpy as np

from synth.core.errors import AlignmentError, InputError
from synth.core.timeline import SILENCE, VOWELS, Phone, Timeline
from .chunking import FRAME_S, Chunk, energy_summary, frame_levels_db, iter_chunks
from .live import LiveRecognizer
from .sphinx import (ARPABET_SET, RECOGNITION_RATE_HZ, AlignmentSettings, Token, check_recognized_speech, decode,
                     decoder_config, pcm16, phone_names, transcript_words)

logger = logging.getLogger(__name__)

__all__ = ["RECOGNITION_RATE_HZ", "AlignmentSettings", "LiveRecognizer", "align_recording", "align_stream",
           "assemble", "transcript_words"]

@dataclass
class _Aligner:
    """One decoder for the alignment of a transcript, chunk after chunk.

    Attributes
    ----------
    tokens : list of Token
        The whole transcript; token ``i`` is the dictionary word ``w<i>``.
    """

    settings: AlignmentSettings
    tokens: list[Token]

    def __post_init__(self) -> None:
        self._decoders: dict[bool, object] = {}

    def _decoder(self, wide: bool):
        """The decoder with the normal (or the wide retry) beams, the transcript in its dictionary."""
        if wide not in self._decoders:
            from pocketsphinx import Decoder

            d = Decoder(decoder_config(self.settings, phone_loop=False, wide=wide))
            entries = [(f"w{i}", tok.phones) for i, tok in enumerate(self.tokens)]
            entries += [(f"w{i}({k})", alt) for i, tok in enumerate(self.tokens)
                        for k, alt in enumerate(tok.variants, start=2)]
            for j, (name, phones) in enumerate(entries):
                d.add_word(name, " ".join(phone_names(phones)), update=j == len(entries) - 1)
            self._decoders[wide] = d
        return self._decoders[wide]

    def _phones(self, d, pcm: bytes, offset_s: float) -> tuple[list[Phone], float, int]:
        """Phone-level alignment of the current hypothesis: phones, total score, frames."""
        frate = self.settings.frame_rate_hz
        d.set_alignment()
        decode(d, pcm)
        out: list[Phone] = []
        score, frames = 0.0, 0
        for word in d.get_alignment():
            name, _, alt = word.name.partition("(")
            tok = self.tokens[int(name[1:])] if name.startswith("w") and name[1:].isdigit() else None
            pron = None if tok is None else tok.variants[int(alt[:-1]) - 2] if alt else tok.phones
            for k, ph in enumerate(word):
                a, b = offset_s + ph.start / frate, offset_s + (ph.start + ph.duration) / frate
                score, frames = score + ph.score, frames + ph.duration
                if tok is None:
                    out.append(Phone(SILENCE, a, b))
                else:
                    base, stress = pron[k]
                    out.append(Phone(base, a, b, stress if base in VOWELS else None, tok.text))
        return out, score, frames

    def _search(self, d, pcm: bytes, first: int, stop: int, to_end: bool) -> list | None:
        """The word-level pass: [(token index, variant name, start frame, end frame)] or None."""
        if to_end:
            d.set_align_text(" ".join(f"w{i}" for i in range(first, stop)))
        else:
            n = stop - first
            trans = [(j, j + 1, 1.0, f"w{first + j}") for j in range(n)]
            trans += [(j, n + 1, 1.0) for j in range(1, n + 1)]
            d.add_fsg("window", d.create_fsg("window", 0, n + 1, trans))
            d.activate_search("window")
        decode(d, pcm)
        hyp = d.hyp()
        if hyp is None or not hyp.hypstr.strip():
            return None
        return [(s.word, s.start_frame, s.end_frame) for s in d.seg()]

    def _try(self, d, chunk: Chunk, pcm: bytes, first: int, stop: int, to_end: bool):
        """Word pass then phone pass on one chunk; None if the word pass finds no path.

        A prefix search (``to_end`` False) finds how many words the chunk holds; those are
        then aligned as a whole (the phone pass cannot follow a grammar's hypothesis)."""
        try:
            segs = self._search(d, pcm, first, stop, to_end)
            if segs is not None and not to_end:
                n = sum(w.startswith("w") for w, _, _ in segs)
                logger.debug("chunk %.2f-%.2f s holds words %d..%d of the window %d..%d",
                             chunk.start_s, chunk.end_s, first, first + n, first, stop)
                segs = self._search(d, pcm, first, first + n, True)
        except RuntimeError as exc:
            logger.debug("chunk %.2f-%.2f s: %s", chunk.start_s, chunk.end_s, exc)
            return None
        if segs is None:
            return None
        words = [w for w, _, _ in segs if w.startswith("w")]
        if len(chunk.samples) > self.settings.phone_pass_max_s * RECOGNITION_RATE_HZ:
            try:  # the phone pass's memory grows with frames x states: align it in pieces
                phones, score, frames = self._by_pieces(d, chunk, segs, min_piece_s=self.settings.phone_pass_max_s / 2)
            except RuntimeError as exc:
                logger.debug("chunk %.2f-%.2f s: %s", chunk.start_s, chunk.end_s, exc)
                return None
            return phones, len(words), score / max(frames, 1)
        try:
            phones, score, frames = self._phones(d, pcm, chunk.start_s)
        except RuntimeError as exc:  # the phone-level pass found no path through the states
            logger.debug("chunk %.2f-%.2f s: phone pass failed (%s); aligning it piece by piece",
                         chunk.start_s, chunk.end_s, exc)
            try:
                phones, score, frames = self._by_pieces(d, chunk, segs)
            except RuntimeError as exc2:
                logger.debug("chunk %.2f-%.2f s: %s", chunk.start_s, chunk.end_s, exc2)
                return None
        return phones, len(words), score / max(frames, 1)

    def _by_pieces(self, d, chunk: Chunk, segs: list, *, min_piece_s: float = 0.0) -> tuple[list[Phone], float, int]:
        """The phone pass piece by piece: split the chunk at the word pass's silences
        (once a piece holds ``min_piece_s``) and align each piece's words alone; a piece
        that fails gets its words' phones spread evenly over the word pass's word spans.
        Used for long chunks, and as the fallback when the whole chunk's phone pass fails.
        RuntimeError if more than half the words had to be spread."""
        frate = self.settings.frame_rate_hz
        min_piece = int(round(min_piece_s * frate))
        step = RECOGNITION_RATE_HZ // frate
        pieces: list[list] = [[]]
        cuts = [0]
        for word, a, b in segs:
            if word.startswith("w"):
                pieces[-1].append((word, a, b))
            elif word == "<sil>" and b - a >= 4 and pieces[-1] and (a + b) // 2 - cuts[-1] >= min_piece:
                cuts.append((a + b) // 2)
                pieces.append([])
        cuts.append(len(chunk.samples) // step)
        out, score, frames, spread = [], 0.0, 0, 0
        for (lo, hi), words in zip(zip(cuts, cuts[1:]), pieces):
            if not words:
                continue
            ids = [int(w.partition("(")[0][1:]) for w, _, _ in words]
            piece = Chunk(chunk.start_s + lo / frate, chunk.start_s + hi / frate, 0.0,
                          chunk.samples[lo * step: hi * step], True)
            pcm = pcm16(piece.samples)
            try:
                if self._search(d, pcm, ids[0], ids[-1] + 1, True) is None:
                    raise RuntimeError("no path")
                ph, sc, fr = self._phones(d, pcm, piece.start_s)
                out, score, frames = out + ph, score + sc, frames + fr
            except RuntimeError:
                spread += len(words)
                for (w, a, b), i in zip(words, ids):
                    out += _spread([self.tokens[i]], chunk.start_s + a / frate, chunk.start_s + (b + 1) / frate)
        if spread * 2 > sum(len(w) for w in pieces):
            raise RuntimeError(f"{spread} of {sum(len(w) for w in pieces)} words found no phone-level path")
        return out, score, frames

    def align(self, chunk: Chunk, first: int, stop: int, *, to_end: bool) -> tuple[list[Phone], int, float] | None:
        """Align words ``first..`` on a chunk: all up to ``stop`` if ``to_end``, else a prefix.

        The normal beams first; if their search finds no path, the wide retry beams.

        Returns
        -------
        (phones, words used, acoustic score per frame), or None if neither search found a path.
        """
        pcm = pcm16(chunk.samples)
        for wide in ((True,) if not to_end and self.settings.window_wide else (False, True)):
            try:
                d = self._decoder(wide)
            except RuntimeError as exc:
                raise AlignmentError(f"the decoder could not be set up for the chunk {chunk.start_s:.2f}-"
                                     f"{chunk.end_s:.2f} s: {exc}; expected PocketSphinx to accept the "
                                     "transcript's pronunciations") from exc
            result = self._try(d, chunk, pcm, first, stop, to_end)
            if result is not None:
                return result
            logger.debug("chunk %.2f-%.2f s found no path with the %s beams", chunk.start_s, chunk.end_s,
                         "retry" if wide else "normal")
        return None


def _recognized(decoder, chunk: Chunk, frate: int) -> list[Phone]:
    """Phones of an all-phone decode of a chunk (fillers and silence -> 'sil')."""
    try:
        decode(decoder, pcm16(chunk.samples))
        segs = list(decoder.seg())
    except RuntimeError as exc:
        raise AlignmentError(f"phone recognition failed on the chunk {chunk.start_s:.2f}-{chunk.end_s:.2f} s: "
                             f"{exc}; expected the phone loop to decode it") from exc
    out = []
    for seg in segs:
        a = chunk.start_s + seg.start_frame / frate
        b = chunk.start_s + (seg.end_frame + 1) / frate
        name = seg.word.upper()
        out.append(Phone(name if name in ARPABET_SET else SILENCE, a, min(b, chunk.end_s)))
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
        a = cursor if a <= cursor + 1e-9 else a  # no sliver of silence from rounding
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


def _spread(tokens: list[Token], start_s: float, end_s: float) -> list[Phone]:
    """The words' phones in equal shares of [start_s, end_s] (the partial-alignment fallback)."""
    flat = [(base, stress, tok.text) for tok in tokens for base, stress in tok.phones]
    if not flat:
        return []
    edges = np.linspace(start_s, end_s, len(flat) + 1)
    return [Phone(b, float(edges[i]), float(edges[i + 1]), s if b in VOWELS else None, w)
            for i, (b, s, w) in enumerate(flat)]


def _words_named(tokens: list[Token], limit: int = 8) -> str:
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


def unaligned_voiced(chunk: Chunk, phones: list[Phone], *, threshold_db: float) -> tuple[float, float, float]:
    """The stretch between two aligned words (or a word and the chunk's edge) holding the
    most audio above the speech threshold: its (start_s, end_s, voiced_s).

    start_s..end_s spans its first to its last voiced 10 ms frame; (0, 0, 0) if none."""
    db = chunk.levels_db
    if db is None:
        db = frame_levels_db(chunk.samples, int(round(FRAME_S * RECOGNITION_RATE_HZ)))
    covered = np.zeros(len(db) + 2, bool)  # framed with aligned edges, so every gap is bounded
    covered[0] = covered[-1] = True
    for p in phones:
        if p.word is not None:
            a = int(round((p.start_s - chunk.start_s) / FRAME_S))
            b = int(round((p.end_s - chunk.start_s) / FRAME_S))
            covered[1 + max(a, 0): 1 + max(min(b, len(db)), 0)] = True
    free = np.concatenate([[False], (db >= threshold_db), [False]]) & ~covered
    edges = np.flatnonzero(np.diff(covered.astype(np.int8)))
    best = (0.0, 0.0, 0.0)
    for lo, hi in zip(edges[0::2] + 1, edges[1::2] + 1):  # gaps: covered[lo:hi] all False
        hits = np.flatnonzero(free[lo:hi])
        if len(hits) and len(hits) * FRAME_S > best[2]:
            best = (chunk.start_s + (lo + hits[0] - 1) * FRAME_S, chunk.start_s + (lo + hits[-1]) * FRAME_S,
                    len(hits) * FRAME_S)
    return best


def _align_chunks(chunks: Iterable[Chunk], tokens: list[Token], *, voiced_s: float, total_s: float,
                  threshold_db: float, allow_partial: bool, settings: AlignmentSettings,
                  progress: Callable[[int, int], None] | None) -> list[Phone]:
    """Each chunk aligned with its share of the words (see the module docstring)."""
    aligner = _Aligner(settings, tokens)
    phones: list[Phone] = []
    failed: list[tuple[Chunk, int, int]] = []
    worst = (0.0, 0.0, 0.0)  # the largest voiced stretch outside every aligned word
    anchor, voiced_left, n = 0, voiced_s, len(tokens)
    for chunk in chunks:
        left = n - anchor
        expect = n - anchor if chunk.last else int(round(left * chunk.voiced_s / max(voiced_left, 1e-9)))
        voiced_left -= chunk.voiced_s
        if left > 0 and (chunk.last or chunk.voiced_s >= settings.min_voiced_s):
            stop = n if chunk.last else min(n, anchor + int(np.ceil(1.3 * expect)) + settings.window_margin_words)
            result = aligner.align(chunk, anchor, stop, to_end=chunk.last)
            if result is not None and result[2] < settings.min_score_per_frame:
                logger.debug("chunk %.2f-%.2f s scores %.1f per frame, below %.1f: failed", chunk.start_s,
                             chunk.end_s, result[2], settings.min_score_per_frame)
                result = None
            if result is None:
                failed.append((chunk, anchor, min(n, anchor + max(expect, 1))))
                anchor = failed[-1][2]
            else:
                phones.extend(result[0])
                anchor += result[1]
                stretch = unaligned_voiced(chunk, result[0], threshold_db=threshold_db)
                if stretch[2] > worst[2]:
                    worst = stretch
        if progress is not None:
            progress(int(round(chunk.end_s * 1000)), int(round(total_s * 1000)))
    if failed and not phones:
        raise AlignmentError(f"transcript does not fit the audio: {_words_named(tokens)!r} does not align "
                             f"to the recording ({len(failed)} chunk(s) failed, none aligned; expected a path "
                             f"scoring at least {settings.min_score_per_frame} per frame)")
    _check_durations(phones, settings)
    if worst[2] > settings.max_unaligned_voiced_s:
        message = (f"transcript does not fit the audio: {worst[2]:.2f} s of speech at {worst[0]:.2f}-{worst[1]:.2f} s "
                   f"lies outside every aligned word (expected at most {settings.max_unaligned_voiced_s} s)")
        if not allow_partial:
            raise AlignmentError(message)
        logger.warning("%s", message)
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

    try:
        decoder = Decoder(decoder_config(settings, phone_loop=True))
    except RuntimeError as exc:
        raise AlignmentError(f"the phone-loop decoder could not be set up: {exc}; expected the stock "
                             "en-us model and phone language model") from exc
    phones: list[Phone] = []
    for chunk in chunks:
        phones.extend(_recognized(decoder, chunk, settings.frame_rate_hz))
        if progress is not None:
            progress(int(round(chunk.end_s * 1000)), int(round(total_s * 1000)))
    speech = [p for p in phones if p.phoneme != SILENCE]
    check_recognized_speech(len(speech), sum(p.duration_s for p in speech), total_s=total_s, settings=settings)
    return phones


#: Share of the progress bar given to the energy pass: it decodes the audio once more but
#: runs no search, so a small share (a stated choice, not a measured cost ratio).
ENERGY_PROGRESS_SHARE = 0.1


class _Progress:
    """``progress(done_ms, total_ms)`` from fractions of the work: monotone, ends at total."""

    def __init__(self, callback: Callable[[int, int], None] | None, total_s: float | None) -> None:
        self.callback, self.done = callback, 0
        self.total = None if total_s is None else max(int(round(total_s * 1000)), 1)

    def __call__(self, fraction: float) -> None:
        if self.callback is None or self.total is None:
            return
        done = max(self.done, min(int(round(fraction * self.total)), self.total))
        self.done = done
        self.callback(done, self.total)

    def read(self, blocks: Iterable[np.ndarray], rate_hz: int) -> Iterable[np.ndarray]:
        """``blocks`` passed through, reporting the energy pass's share as they are read."""
        read = 0
        for block in blocks:
            yield block
            read += len(block)
            if self.total is not None:
                self(ENERGY_PROGRESS_SHARE * min(read / rate_hz * 1000 / self.total, 1.0))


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
        ``progress(done, total)``: ``total`` is the recording's length in ms (``duration_s``
        if given, else the stream's, known after the energy pass); the energy pass fills
        the first :data:`ENERGY_PROGRESS_SHARE` of it as blocks are read (only when
        ``duration_s`` is given), each decoded chunk the rest in proportion to its audio.
        ``done`` never decreases and ends at ``total``.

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
    tokens = transcript_words(text, variants=settings.pronunciation_variants) if text is not None else None
    bar = _Progress(progress, duration_s)
    summary = energy_summary(bar.read(blocks(), rate), rate_hz=rate, floor_percentile=settings.floor_percentile,
                             margin_db=settings.voice_margin_db, min_threshold_db=settings.min_speech_db)
    if duration_s is not None and abs(duration_s - summary.duration_s) > 0.05:
        logger.warning("stream lasts %.3f s, not the %.3f s announced", summary.duration_s, duration_s)
    if summary.voiced_s < settings.min_voiced_s:
        raise AlignmentError(
            f"no speech in the recording: {summary.voiced_s:.2f} s of {summary.duration_s:.2f} s above the speech "
            f"threshold ({summary.threshold_db:.0f} dBFS); expected at least {settings.min_voiced_s} s")
    if bar.total is None:
        bar.total = max(int(round(summary.duration_s * 1000)), 1)
    bar(ENERGY_PROGRESS_SHARE)
    chunk_progress = None if progress is None else (
        lambda done_ms, total_ms: bar(ENERGY_PROGRESS_SHARE + (1 - ENERGY_PROGRESS_SHARE) * done_ms / max(total_ms, 1)))
    chunks = iter_chunks(blocks(), rate_hz=rate, threshold_db=summary.threshold_db, min_s=settings.chunk_min_s,
                         max_s=settings.chunk_max_s, min_pause_s=settings.pause_s,
                         min_tail_voiced_s=settings.min_voiced_s)
    if tokens is None:
        phones = _recognize_chunks(chunks, total_s=summary.duration_s, settings=settings, progress=chunk_progress)
    else:
        phones = _align_chunks(chunks, tokens, voiced_s=summary.voiced_s, total_s=summary.duration_s,
                               threshold_db=summary.threshold_db, allow_partial=allow_partial, settings=settings, progress=chunk_progress)
    bar(1.0)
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

    timeline = align_stream(blocks, duration_s=len(x) / RECOGNITION_RATE_HZ, text=text,
                            allow_partial=allow_partial, settings=settings, progress=progress)
    # Resampling rounds the length to whole 16 kHz samples: end on the original's clock.
    return assemble(timeline.phones, duration_s=len(audio) / sample_rate_hz)
