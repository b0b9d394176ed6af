"""PocketSphinx's side of the recogniser: settings, decoder configuration, the transcript's words.

Shared by :mod:`synth.speech.recognize` (alignment of whole recordings) and
:mod:`synth.speech.live` (incremental recognition).  PocketSphinx is imported inside
functions only, so importing this module stays cheap.
"""
from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from synth.core.errors import AlignmentError, InputError
from synth.core.timeline import ARPABET
from .lexicon import cmudict_lookup, cmudict_pronunciations, curated_lexicon, pronounce, split_stress
from .text import Word, normalize_text

#: Sample rate of the acoustic model, in Hz; audio is resampled to it for recognition only.
RECOGNITION_RATE_HZ = 16000

ARPABET_SET = frozenset(ARPABET)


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
    retry_beam : float
        ``-beam``, ``-wbeam`` and ``-pbeam`` of a second search when the first finds no
        path.  1e-80: the widest power of ten tried (1e-48..1e-100) that the default
        beams failed and this aligned cold_corpus.wav (noisy, a speaker with a cold)
        with its transcript; it costs about 2.5 times the default beams there.
    recognition_beam : float
        ``-beam`` and ``-pbeam`` of the all-phone search (CMU's recommended 1e-20).
    recognition_lw : float
        Phone language-model weight (``-lw``) of the all-phone search (CMU's 2.0).
    phone_insertion_penalty : float
        ``-pip`` of the all-phone search (1.0: none).
    pronunciation_variants : bool
        Let the aligner choose CMUdict's other pronunciations of a word besides the
        project's (the phones then come from the variant chosen).  True: without them no
        beam up to 1e-100 aligned cold_corpus.wav to its transcript; with them 1e-80 does.
    boundary_offset_s : float
        Added to every aligned boundary between two phones (seconds; 0: none).

    Failure thresholds:

    min_voiced_s : float
        Less speech than this (seconds of 10 ms frames above the speech threshold) is
        "no speech".  0.3 s, about one short word: the 200 GRID s1 fitting utterances
        have 1.89..2.9 s above the threshold (median 2.16), acoustic_corpus 16.4 s,
        cold_corpus 15.3 s; digital silence, dither and steady white noise have 0.
        Without text, the phones the phone loop recognises (non-silence) must also
        cover this much.
    min_phone_rate_hz : float
        Without text, recognised phones per second of recognised (non-silence) phones
        below this is "no speech": the phone loop covers a tone, a buzz or a noise burst
        with a few long phones.  5.0: 8.4..14.9 (median 11.3) on the 200 GRID s1
        fitting utterances, 8.9 acoustic_corpus, 9.2 cold_corpus; a 1 s 100 Hz square wave
        and a 0.5 s white-noise burst (in 0.5 s of silence each side) 2.2 and 2.1.
    floor_percentile, voice_margin_db, min_speech_db : float
        The speech threshold: the ``floor_percentile`` percentile of frame levels (the
        noise floor) plus ``voice_margin_db``, never below ``min_speech_db`` dBFS.
        10 %, 6 dB, -60 dBFS: in acoustic_corpus.wav the median 10 ms frame of the
        reference alignment's silences is only 6 dB below that of its phones (cold_corpus
        0.9 dB; GRID fitting utterances against the speaker-HMM phones median 18 dB,
        -0.4..24.6), so a wider margin loses most speech.
    max_phone_s : float
        An aligned phone longer than this (seconds) is implausible ... (1.0 s: the
        longest non-silence phone aligned with the right transcript is 0.78 s over the
        200 GRID fitting utterances, 0.56 s in acoustic_corpus, 0.57 s in cold_corpus)
    max_long_word_fraction : float
        ... and more than this fraction of the words having such a phone means the
        transcript does not fit (0.5: "most words").
    max_unaligned_voiced_s : float
        A transcript does not fit when a stretch between two aligned words (or a word and
        the chunk's edge) holds more than this many seconds above the speech threshold.
        2.0 s: right transcripts leave at most 1.00 s in one GRID s1 fitting utterance
        (median 0.54 over the 200; GRID's closing "silences" hold non-speech sounds as
        loud as speech), 0.95 s in acoustic_corpus and cold_corpus (pauses within 6 dB of
        the speech), and 1.43 s between two of 40 fitting utterances played back to back.
        So only gross misfits fail, such as an utterance's worth of speech with no words:
        even at 1.1 s only 3.5 %, 35 %, 31 % and 0.5 % of the fitting utterances fail with
        their last 1, 2, 3 or first word dropped.
    min_score_per_frame : float
        The confidence test: a chunk whose phone-level alignment scores less than this
        per 10 ms frame (PocketSphinx's acoustic score, as ``get_alignment`` reports it)
        has failed.  -32: every right transcript scores above -26 (the 200 GRID s1
        fitting utterances -18.6..-5.4, acoustic_corpus -17.5, cold_corpus -25.3); of
        those utterances with another fitting utterance's transcript (same grammar and
        vocabulary: the hardest mismatch), 3.5 % find no path and 18 % more score below
        -32; an unrelated English sentence finds no path on any of 50.  (A free phone
        loop's score as the yardstick did not separate them better across the corpora.)
    chunk_min_s, chunk_max_s : float
        Chunk length bounds for long recordings, in seconds.  15..40 s: a chunk of
        16 kHz float32 is at most 2.6 MB and the decoder's own state grows with it; the
        MFA recordings (26.7 s, 25.7 s) align whole, and split into 4..8 s chunks their
        phone onsets move by a median of 10 ms (tests/test_recognize.py).
    pause_s : float
        Shortest pause at which a chunk is cut, in seconds.
    phone_pass_max_s : float
        A chunk longer than this (seconds) gets its phone-level pass in pieces of at
        least half this, cut at the word pass's pauses: that pass's memory grows with
        frames times states (23 MB for a 39 s chunk of 78 GRID words in one piece).  30 s:
        the MFA recordings (26.7 s, 25.7 s) keep their whole-chunk phone pass; pieces from
        12 s cost 5 points of their onsets within 20 ms.
    window_margin_words : int
        Words beyond 1.3 times a chunk's expected share that its grammar may consume.
    window_wide : bool
        Run a chunk's prefix search with the retry beams directly: with the normal
        beams it stopped early in cold_corpus.wav split into 4..8 s chunks, starving the
        later chunks of words.
    """

    frame_rate_hz: int = 100
    beam: float = 1e-48
    word_beam: float = 7e-29
    phone_beam: float = 1e-48
    silence_prob: float = 0.005
    filler_prob: float = 1e-8
    retry_beam: float = 1e-80
    recognition_beam: float = 1e-20
    recognition_lw: float = 2.0
    phone_insertion_penalty: float = 1.0
    pronunciation_variants: bool = True
    boundary_offset_s: float = 0.0
    min_voiced_s: float = 0.3
    min_phone_rate_hz: float = 5.0
    floor_percentile: float = 10.0
    voice_margin_db: float = 6.0
    min_speech_db: float = -60.0
    max_phone_s: float = 1.0
    max_long_word_fraction: float = 0.5
    max_unaligned_voiced_s: float = 2.0
    min_score_per_frame: float = -32.0
    chunk_min_s: float = 15.0
    chunk_max_s: float = 40.0
    pause_s: float = 0.2
    phone_pass_max_s: float = 30.0
    window_margin_words: int = 12
    window_wide: bool = True

    def __post_init__(self) -> None:
        for name in ("beam", "word_beam", "phone_beam", "retry_beam", "silence_prob", "filler_prob", "recognition_beam",
                     "recognition_lw", "phone_insertion_penalty", "max_phone_s", "max_unaligned_voiced_s", "chunk_min_s",
                     "chunk_max_s", "pause_s", "phone_pass_max_s", "min_phone_rate_hz"):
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


def check_recognized_speech(n_phones: int, voiced_s: float, *, total_s: float, settings: AlignmentSettings,
                            rate: bool = True) -> None:
    """AlignmentError ("no speech") if the recognised non-silence phones (``n_phones``
    covering ``voiced_s`` seconds of ``total_s``) cover less than ``min_voiced_s``, or
    (with ``rate``) come slower than ``min_phone_rate_hz`` per second they cover."""
    if voiced_s < settings.min_voiced_s:
        raise AlignmentError(f"no speech in the recording: the phone loop recognised {voiced_s:.2f} s of phones "
                             f"in {total_s:.2f} s; expected at least {settings.min_voiced_s} s")
    per_s = n_phones / voiced_s if voiced_s > 0 else 0.0
    if rate and per_s < settings.min_phone_rate_hz:
        raise AlignmentError(f"no speech in the recording: the phone loop recognised {n_phones} phones over "
                             f"{voiced_s:.2f} s ({per_s:.1f} per second); expected speech's at least "
                             f"{settings.min_phone_rate_hz} per second")


@dataclass(frozen=True)
class Token:
    """One word of the transcript: its text, its ARPAbet phones with stress, and the
    other pronunciations the aligner may choose (CMUdict's variants)."""

    text: str
    phones: tuple[tuple[str, int | None], ...]
    variants: tuple[tuple[tuple[str, int | None], ...], ...] = ()


def phone_names(phones) -> tuple[str, ...]:
    return tuple(p for p, _ in phones)


def transcript_words(text: str, *, variants: bool = False) -> list[Token]:
    """The transcript's words with their pronunciations, as the TTS would say them.

    Parameters
    ----------
    text : str
        The transcript (normalized by :func:`synth.speech.text.normalize_text`).
    variants : bool
        Also give each word CMUdict's other pronunciations (those that differ from the
        project's in their phones).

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
            phones = tuple(split_stress(p) for p in pron.phonemes)
            alts: list = []
            for alt in cmudict_pronunciations(token.text) if variants else ():
                alt_phones = tuple(split_stress(p) for p in alt)
                if phone_names(alt_phones) not in {phone_names(phones)} | {phone_names(a) for a in alts}:
                    alts.append(alt_phones)
            out.append(Token(token.text, phones, tuple(alts)))
    if not out:
        raise InputError(f"transcript {text[:60]!r} has no words to align; expected at least one word")
    return out


def decoder_config(settings: AlignmentSettings, *, phone_loop: bool, wide: bool = False):
    """A PocketSphinx Config for alignment (no dictionary, no LM; ``wide``: the retry beams)
    or the all-phone search."""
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
        if wide:
            cfg["beam"] = cfg["wbeam"] = cfg["pbeam"] = settings.retry_beam
        cfg["silprob"], cfg["fillprob"] = settings.silence_prob, settings.filler_prob
        # The lattice best-path rescoring (on by default) leaves hypotheses that the
        # phone-level pass cannot follow ("Alignment failed in frame ..."): 3 of the 200
        # GRID fitting utterances and cold_corpus.wav with their own transcripts.
        cfg["bestpath"] = False
    return cfg


def pcm16(samples: np.ndarray) -> bytes:
    """float [-1, 1] -> 16-bit little-endian PCM bytes."""
    return (np.clip(samples, -1.0, 1.0) * 32767.0).astype("<i2").tobytes()


def decode(decoder, pcm: bytes) -> None:
    decoder.start_utt()
    decoder.process_raw(pcm, full_utt=True)
    decoder.end_utt()
