"""The AAC soundtrack of a video: its rate, its layout, and the feeder that encodes it in step
with the frames (:func:`synth.output.video.write_video`).

A soundtrack is a mono array (TTS speech), resampled to :data:`AUDIO_RATE_HZ`, or an audio
file (a recording), decoded as it is encoded, with its channels, at its own rate where AAC
can carry it, else the nearest AAC rate above (:func:`aac_sample_rate_hz`).  Either is a
:class:`synth.output.audio._Soundtrack`, computed a block at a time, so memory stays flat
however long the video is.
"""
from __future__ import annotations

import os
from fractions import Fraction

import av
import numpy as np

from ..core.errors import InputError
from .audio import CHANNEL_LAYOUTS, _as_mono_audio, _as_sample_rate, _file_soundtrack, _Soundtrack, audio_info

__all__ = ["AAC_FRAME_SAMPLES", "AAC_MAX_CHANNELS", "AAC_RATES_HZ", "AUDIO_RATE_HZ", "AudioFeeder",
           "aac_sample_rate_hz", "samples_at_frame", "soundtrack_of"]

#: Sample rate of the AAC track of an array soundtrack.  48 kHz rather than the TTS rate
#: (22.05 kHz for espeak-ng): AAC's 1024-sample frame and 1024-sample encoder priming are
#: then only 21.3 ms each, which bounds the audio/video duration mismatch tightly.
AUDIO_RATE_HZ = 48_000
#: Samples per AAC frame (the encoder's fixed ``frame_size``).
AAC_FRAME_SAMPLES = 1024
#: The sample rates AAC can signal (ISO/IEC 14496-3's sampling-frequency table), which
#: FFmpeg's encoder accepts, highest first.
AAC_RATES_HZ = (96000, 88200, 64000, 48000, 44100, 32000, 24000, 22050, 16000, 12000, 11025, 8000, 7350)
#: The most channels FFmpeg's AAC encoder takes (7.1).
AAC_MAX_CHANNELS = 8


def aac_sample_rate_hz(sample_rate_hz: int) -> int:
    """The AAC track's rate for a recording at ``sample_rate_hz``: that rate if AAC can carry
    it (:data:`AAC_RATES_HZ`), else the nearest AAC rate above it, so that no bandwidth is
    lost (96 kHz above 96 kHz).  E.g. 44100 -> 44100, 22000 -> 22050, 100000 -> 96000."""
    rate = _as_sample_rate(sample_rate_hz, "sample_rate_hz")
    return min((r for r in AAC_RATES_HZ if r >= rate), default=AAC_RATES_HZ[0])


def soundtrack_of(audio: np.ndarray | None, *, sample_rate_hz: int | None,
                  audio_file: str | os.PathLike | None = None) -> _Soundtrack | None:
    """The checked soundtrack, to be resampled to its AAC rate as it is encoded: an array to
    :data:`AUDIO_RATE_HZ`, a file to :func:`aac_sample_rate_hz` of its rate; None without audio."""
    if audio_file is not None:
        if audio is not None:
            raise InputError("both audio and audio_file were given; expected one soundtrack")
        info = audio_info(audio_file)
        if info.channels > AAC_MAX_CHANNELS:
            raise InputError(f"audio {str(audio_file)!r} has {info.channels} channels; expected at most "
                             f"{AAC_MAX_CHANNELS} (AAC's 7.1)")
        return _file_soundtrack(audio_file, to_hz=aac_sample_rate_hz(info.sample_rate_hz),
                                n_samples=info.n_samples)
    if audio is None:
        return None
    if sample_rate_hz is None:
        raise InputError("audio was given without sample_rate_hz; expected its sample rate in Hz")
    src_hz = _as_sample_rate(sample_rate_hz, "sample_rate_hz")
    return _Soundtrack(_as_mono_audio(audio), from_hz=src_hz, to_hz=AUDIO_RATE_HZ)


class AudioFeeder:
    """Feeds the soundtrack (a :class:`_Soundtrack`) to the AAC encoder in step with the video.

    Samples past the end of the soundtrack are silence, which pads it to the video's length.
    Feeding in step keeps the muxer's interleaving queue short, and the soundtrack is
    resampled as it is fed, so memory stays flat however long the video is.
    """

    def __init__(self, container: av.container.OutputContainer, stream: av.AudioStream, soundtrack: _Soundtrack):
        self.container = container
        self.stream = stream
        self.soundtrack = soundtrack
        self.layout = CHANNEL_LAYOUTS[soundtrack.channels]
        self.written = 0

    def _chunk(self, n: int) -> np.ndarray:
        return self.soundtrack.take(self.written, self.written + n)

    def _send(self, chunk: np.ndarray) -> None:
        planes = np.ascontiguousarray(chunk.reshape(chunk.shape[0], -1).T)   # fltp: (channels, n)
        frame = av.AudioFrame.from_ndarray(planes, format="fltp", layout=self.layout)
        frame.sample_rate = self.soundtrack.rate_hz
        frame.time_base = Fraction(1, self.soundtrack.rate_hz)
        frame.pts = self.written  # sample 0 is t = 0, like video frame 0
        self.container.mux(self.stream.encode(frame))
        self.written += chunk.shape[0]

    def feed_until(self, n_samples: int) -> None:
        """Encode whole AAC frames while they end at or before sample ``n_samples``."""
        while self.written + AAC_FRAME_SAMPLES <= n_samples:
            self._send(self._chunk(AAC_FRAME_SAMPLES))

    def finish(self, n_samples: int) -> None:
        """Encode everything up to ``n_samples`` (last frame may be short) and flush."""
        self.feed_until(n_samples)
        if self.written < n_samples:
            self._send(self._chunk(n_samples - self.written))
        self.container.mux(self.stream.encode(None))


def samples_at_frame(k: int, rate: Fraction, audio_hz: int) -> int:
    """The audio sample index (at ``audio_hz``) at the start of video frame ``k`` (rounded)."""
    return round(k * audio_hz / rate)
