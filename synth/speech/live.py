"""Incremental phone recognition, or alignment of a known text, for live audio.

:class:`LiveRecognizer` feeds 16 kHz blocks to one PocketSphinx utterance as they arrive
(``process_raw`` block by block, live cepstral mean normalisation) and reads the partial
segmentation after each block.  A phone is *final* once it ends at least
``final_margin_s`` before the audio decoded so far: the search rarely revises a segment
that far back, and a final phone is never revised (a later change to it is dropped).
:meth:`LiveRecognizer.finish` ends the utterance and returns every phone not yet final,
plus silence to the end of the audio.

Without text the search is the stock phone loop.  With text it is a linear grammar over
the transcript's phones, each added as its own one-phone dictionary word (``p<k>``), so
the partial segmentation is already at the phone level; the grammar may stop after any
phone, so a recording that ends early still yields the phones spoken.

Reading the partial segmentation walks the whole utterance, so the cost per block grows
with the utterance's length; a live session longer than several minutes should start a
new recogniser at a pause.
"""
from __future__ import annotations

import math

import numpy as np

from synth.core.errors import AlignmentError, InputError
from synth.core.timeline import SILENCE, VOWELS, Phone
from .sphinx import (ARPABET_SET, RECOGNITION_RATE_HZ, AlignmentSettings, check_recognized_speech, decoder_config,
                     pcm16, transcript_words)


class LiveRecognizer:
    """Incremental phone recognition (or alignment of a known text) for streaming.

    Parameters
    ----------
    text : str, optional
        The words being spoken, if known; None recognises phones with the phone loop.
    settings : AlignmentSettings
        Decoder options.
    final_margin_s : float
        A phone becomes final when it ends this many seconds before the audio decoded so
        far (0.3 s: about three phones of look-behind).

    Notes
    -----
    ``feed(block16k)`` returns the phones that became final since the last call;
    ``finish()`` the rest.  Both in order and contiguous from t = 0, on the recording's
    clock (seconds since the first sample fed).
    """

    def __init__(self, *, text: str | None = None, settings: AlignmentSettings = AlignmentSettings(),
                 final_margin_s: float = 0.3) -> None:
        from pocketsphinx import Decoder

        if not (math.isfinite(final_margin_s) and final_margin_s >= 0):
            raise InputError(f"final_margin_s={final_margin_s!r}; expected a non-negative number of seconds")
        self.settings, self.final_margin_s = settings, float(final_margin_s)
        cfg = decoder_config(settings, phone_loop=text is None)
        cfg["cmn"] = "live"
        self._labels: dict[str, tuple[str, int | None, str]] = {}
        try:
            self._decoder = Decoder(cfg)
            if text is not None:
                self._grammar(text)
            self._decoder.start_utt()
        except RuntimeError as exc:
            raise AlignmentError(f"the live decoder could not be set up: {exc}; expected PocketSphinx to "
                                 "accept the stock model" + ("" if text is None else " and the text's phones")) from exc
        self._samples = 0
        self._until = 0.0  # end of the last final phone (s)
        self._done = False
        self._text = text is not None
        self._speech = (0, 0.0)  # non-silence phones returned so far: count, seconds

    def _grammar(self, text: str) -> None:
        """The transcript's phones as one-phone words ``p<k>`` in a linear grammar."""
        d = self._decoder
        flat = [(base, stress, tok.text) for tok in transcript_words(text) for base, stress in tok.phones]
        for k, (base, stress, word) in enumerate(flat):
            d.add_word(f"p{k}", base, update=k == len(flat) - 1)
            self._labels[f"p{k}"] = (base, stress if base in VOWELS else None, word)
        n = len(flat)
        trans = [(k, k + 1, 1.0, f"p{k}") for k in range(n)] + [(k, n + 1, 1.0) for k in range(1, n + 1)]
        d.add_fsg("live", d.create_fsg("live", 0, n + 1, trans))
        d.activate_search("live")

    def _label(self, name: str) -> tuple[str, int | None, str | None]:
        if name in self._labels:
            return self._labels[name]
        upper = name.upper()
        return (upper, None, None) if upper in ARPABET_SET else (SILENCE, None, None)

    def _take(self, limit_s: float, segments) -> list[Phone]:
        """Segments ending by ``limit_s`` and after the last final phone, made contiguous."""
        frate = self.settings.frame_rate_hz
        out: list[Phone] = []
        for seg in segments:
            end = (seg.end_frame + 1) / frate
            if end > limit_s + 1e-9 or end <= self._until + 1e-9:
                continue
            phoneme, stress, word = self._label(seg.word)
            start = min(max(seg.start_frame / frate, self._until), end)
            if start > self._until + 1e-9:
                out.append(Phone(SILENCE, self._until, start))
            if out and out[-1].phoneme == SILENCE == phoneme:
                out[-1] = Phone(SILENCE, out[-1].start_s, end)
            else:
                out.append(Phone(phoneme, start, end, stress, word))
            self._until = end
        return out

    def feed(self, block16k: np.ndarray) -> list[Phone]:
        """Decode one block (float32 mono at 16 kHz, shape (n,)); the phones now final."""
        if self._done:
            raise InputError("LiveRecognizer.feed after finish(); expected a new recogniser")
        x = np.asarray(block16k, dtype=np.float32)
        if x.ndim != 1:
            raise InputError(f"audio block has shape {x.shape}; expected mono (n,) at {RECOGNITION_RATE_HZ} Hz")
        if not len(x):
            return []
        start_s = self._samples / RECOGNITION_RATE_HZ
        try:
            self._decoder.process_raw(pcm16(x), full_utt=False)
            self._samples += len(x)
            segs = [] if self._decoder.hyp() is None else list(self._decoder.seg())
        except RuntimeError as exc:
            raise AlignmentError(f"live decoding failed on the block {start_s:.2f}-"
                                 f"{start_s + len(x) / RECOGNITION_RATE_HZ:.2f} s: {exc}; expected PocketSphinx "
                                 "to decode it") from exc
        if not segs:
            return []
        return self._count(self._take(self._samples / RECOGNITION_RATE_HZ - self.final_margin_s, segs))

    def _count(self, phones: list[Phone]) -> list[Phone]:
        speech = [p for p in phones if p.phoneme != SILENCE]
        self._speech = (self._speech[0] + len(speech), self._speech[1] + sum(p.duration_s for p in speech))
        return phones

    def finish(self) -> list[Phone]:
        """End the utterance: every phone not yet final, then silence to the end of the audio.

        AlignmentError ("no speech") if all the phones returned cover less than
        ``settings.min_voiced_s`` (or, without text, come slower than
        ``settings.min_phone_rate_hz``), as :func:`synth.speech.recognize.align_stream`."""
        if self._done:
            return []
        self._done = True
        end_s = self._samples / RECOGNITION_RATE_HZ
        try:
            self._decoder.end_utt()
            segs = [] if self._decoder.hyp() is None else list(self._decoder.seg())
        except RuntimeError as exc:
            raise AlignmentError(f"live decoding failed at the end of the utterance 0.00-{end_s:.2f} s: {exc}; "
                                 "expected PocketSphinx to finish it") from exc
        out = self._take(math.inf, segs)
        if out and out[-1].end_s > end_s:  # the last frame may overhang the samples fed
            last = out[-1]
            out[-1] = Phone(last.phoneme, last.start_s, max(end_s, last.start_s), last.stress, last.word)
            self._until = out[-1].end_s
        if end_s > self._until + 1e-9 and out and out[-1].phoneme == SILENCE:
            out[-1] = Phone(SILENCE, out[-1].start_s, end_s)
        elif end_s > self._until + 1e-9:
            out.append(Phone(SILENCE, self._until, end_s))
        self._count(out)
        check_recognized_speech(*self._speech, total_s=end_s, settings=self.settings, rate=not self._text)
        return out
