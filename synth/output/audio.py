"""Audio arrays and files: validation, resampling, reading any audio file, writing WAV.

:func:`read_audio`
    Any audio file to float32 mono: WAV/FLAC via soundfile, everything else
    (MP3, M4A, MP4 soundtracks, ...) via PyAV.
:func:`resample_audio`
    Mono audio resampled by an exact rational ratio (polyphase filtering).
:func:`write_wav`
    Mono int16 PCM WAV via soundfile, written atomically
    (:func:`~synth.core.fileio.atomic_output`).

:class:`_Soundtrack` is :func:`resample_audio` computed a block at a time, for the video
writer (:mod:`synth.output.video`), which takes the soundtrack as it encodes it.

Error policy: a bad argument value (sample rate, audio that is not mono or not finite, a
file that does not exist or cannot be decoded) raises :class:`~synth.core.errors.InputError`;
a failure of the file system while writing raises :class:`~synth.core.errors.OutputError`.
"""
from __future__ import annotations

import logging
import math
import numbers
import os
from pathlib import Path

import av
import av.error
import numpy as np
import soundfile as sf
from scipy.signal import resample_poly

from ..core.errors import InputError, OutputError
from ..core.fileio import atomic_output

__all__ = ["read_audio", "resample_audio", "write_wav"]

logger = logging.getLogger(__name__)

# Extensions read through soundfile (libsndfile); everything else goes to PyAV.
_SOUNDFILE_EXTENSIONS = frozenset((".wav", ".flac"))
# When a decoder returns more samples than the container's declared duration,
# up to this many are trailing codec padding (AAC pads its last frame to 1024
# samples, MP3 to 1152) and are dropped; a larger excess means the declared
# duration is only an estimate, and the decoded samples win.
_MAX_TAIL_PADDING_SAMPLES = 2304


# --------------------------------------------------------------------------- #
# Validation
# --------------------------------------------------------------------------- #
def _as_sample_rate(sample_rate_hz: object, what: str) -> int:
    if (
        isinstance(sample_rate_hz, bool)
        or not isinstance(sample_rate_hz, numbers.Integral)
        or int(sample_rate_hz) <= 0
    ):
        raise InputError(f"{what} {sample_rate_hz!r} is not usable; expected a positive whole number of Hz")
    return int(sample_rate_hz)


def _as_mono_audio(audio: object, what: str = "audio") -> np.ndarray:
    """``audio`` as a finite float32 array of shape (n_samples,)."""
    try:
        arr = np.asarray(audio, dtype=np.float32)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{what} of type {type(audio).__name__} is not numeric; expected a float array") from exc
    if arr.ndim != 1:
        raise InputError(f"{what} has shape {arr.shape}; expected mono samples of shape (n_samples,)")
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{what} contains NaN or infinite samples; expected finite values in [-1, 1]")
    return arr


# --------------------------------------------------------------------------- #
# Resampling
# --------------------------------------------------------------------------- #
def resample_audio(audio: np.ndarray, *, from_hz: int, to_hz: int) -> np.ndarray:
    """Resample mono audio by the exact rational ratio ``to_hz / from_hz``.

    Polyphase filtering (:func:`scipy.signal.resample_poly`) with up/down
    factors reduced by their gcd, e.g. 22050 -> 48000 Hz is up 320, down 147.

    Parameters
    ----------
    audio : ndarray, shape (n_samples,)
        Mono samples.
    from_hz, to_hz : int
        Source and target sample rates in Hz.

    Returns
    -------
    ndarray of float32, shape (ceil(n_samples * to_hz / from_hz),)
        The resampled audio (a copy even when the rates are equal).  It is not
        clipped: the filter may overshoot [-1, 1] slightly near full scale.
    """
    samples = _as_mono_audio(audio)
    src = _as_sample_rate(from_hz, "from_hz")
    dst = _as_sample_rate(to_hz, "to_hz")
    if src == dst:
        return samples.copy()
    if samples.size == 0:
        return np.zeros(0, np.float32)
    g = math.gcd(src, dst)
    return resample_poly(samples, dst // g, src // g).astype(np.float32, copy=False)


class _Soundtrack:
    """:func:`resample_audio` of a whole soundtrack, clipped to [-1, 1], computed a block at a
    time as the encoder takes it: resampled whole, a 20-minute soundtrack at 48 kHz and its
    clipped copy held 460 MB.

    Each block is ``resample_poly`` of an input stretch that starts on a multiple of the
    down factor (so its output grid is the whole signal's) and reaches :attr:`_margin` input
    samples past the filter's half-length on both sides (so no output of the block misses an
    input the whole signal's has), then trimmed: the samples are those of the whole-signal
    resampling (tests/test_media.py).
    """

    #: Output samples per block: 1.4 s at 48 kHz, 256 kB.  Each block redesigns the filter: on
    #: 120 s of 22 kHz audio, blocks of 2^14 / 2^16 / 2^19 took 0.58 / 0.31 / 0.24 s against
    #: 0.13 s whole (1.5 ms a second of speech at 2^16, where say spends 700).
    _BLOCK_SAMPLES = 1 << 16

    def __init__(self, samples: np.ndarray, *, from_hz: int, to_hz: int):
        self.samples = samples
        g = math.gcd(from_hz, to_hz)
        self.up, self.down = to_hz // g, from_hz // g
        n = samples.size * self.up
        self.size = n // self.down + bool(n % self.down)
        # resample_poly's filter reaches 10 * max(up, down) upsampled samples either side of
        # its centre, shifted by less than `down` of padding: in input samples, with room
        self._margin = (10 * max(self.up, self.down) + 2 * self.down) // self.up + 2
        self._block = np.zeros(0, np.float32)
        self._block_start = 0

    def take(self, start: int, stop: int) -> np.ndarray:
        """Output samples ``start:stop`` (float32), silence past :attr:`size`."""
        out = np.zeros(stop - start, np.float32)
        pos = start
        while pos < min(stop, self.size):
            offset = pos - self._block_start
            if not 0 <= offset < self._block.size:
                self._load(pos)
                offset = 0
            n = min(stop, self._block_start + self._block.size) - pos
            out[pos - start: pos - start + n] = self._block[offset: offset + n]
            pos += n
        return out

    def _load(self, first: int) -> None:
        last = min(first + self._BLOCK_SAMPLES, self.size)
        if self.up == self.down:
            block = self.samples[first:last].astype(np.float32)
        else:
            k0 = max(0, first * self.down // self.up - self._margin) // self.down * self.down
            k1 = min(self.samples.size, -(-last * self.down // self.up) + self._margin)
            y = resample_poly(self.samples[k0:k1], self.up, self.down).astype(np.float32, copy=False)
            j0 = k0 * self.up // self.down      # the output index of y[0]
            block = y[first - j0: last - j0]
        if block.size != last - first:   # (a wrong block would leave take() waiting for it)
            raise OutputError(f"resampling the soundtrack gave {block.size} samples for samples {first} "
                              f"to {last}; expected {last - first}")
        self._block = np.clip(block, -1.0, 1.0)
        self._block_start = first


# --------------------------------------------------------------------------- #
# Files
# --------------------------------------------------------------------------- #
def write_wav(path: str | os.PathLike, audio: np.ndarray, sample_rate_hz: int) -> Path:
    """Write mono audio as a 16-bit PCM WAV file, atomically.

    Parameters
    ----------
    path : str or os.PathLike
        Output file; must end in ``.wav``.  An existing file is replaced.
    audio : ndarray of float, shape (n_samples,)
        Samples in [-1, 1]; values outside are clipped.
    sample_rate_hz : int
        Sample rate in Hz.

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    InputError
        Not a ``.wav`` name, audio not mono/finite, or a bad sample rate.
    OutputError
        The file cannot be written.
    """
    target = Path(path)
    if target.suffix.lower() != ".wav":
        raise InputError(f"WAV file {str(target)!r} has extension {target.suffix or '(none)'!r}; expected '.wav'")
    samples = np.clip(_as_mono_audio(audio), -1.0, 1.0)
    rate = _as_sample_rate(sample_rate_hz, "sample_rate_hz")
    with atomic_output(target) as tmp:
        try:
            sf.write(str(tmp), samples, rate, subtype="PCM_16", format="WAV")
        except (sf.LibsndfileError, RuntimeError, OSError) as exc:
            raise OutputError(f"cannot write WAV file {str(target)!r}: {exc}") from exc
    return target


def read_audio(path: str | os.PathLike, *, sample_rate_hz: int | None = None) -> tuple[np.ndarray, int]:
    """Read an audio file as float32 mono.

    WAV and FLAC are read with soundfile; anything else (MP3, M4A/AAC, Ogg,
    the soundtrack of an MP4, ...) is decoded with PyAV, taking the first
    audio stream.  Several channels are averaged to mono.  Samples a decoder
    adds past the container's declared duration (AAC/MP3 last-frame padding)
    are dropped.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    sample_rate_hz : int, optional
        Resample to this rate (:func:`resample_audio`); default: keep the
        file's rate.

    Returns
    -------
    audio : ndarray of float32, shape (n_samples,)
        Mono samples, nominally in [-1, 1].
    sample_rate_hz : int
        Their sample rate in Hz.

    Raises
    ------
    InputError
        The file does not exist, is not audio, or cannot be decoded; or a bad
        ``sample_rate_hz``.
    """
    source = Path(path)
    target_hz = None if sample_rate_hz is None else _as_sample_rate(sample_rate_hz, "sample_rate_hz")
    if not source.is_file():
        raise InputError(f"cannot read audio {str(source)!r}: no such file")
    samples = rate = None
    if source.suffix.lower() in _SOUNDFILE_EXTENSIONS:
        try:
            data, rate = sf.read(str(source), dtype="float32", always_2d=True)
            samples = data.mean(axis=1, dtype=np.float32)
        except (sf.LibsndfileError, RuntimeError) as exc:
            # A .wav holding e.g. MP3 data, which libsndfile refuses: try FFmpeg.
            logger.debug("soundfile cannot read %s (%s); trying PyAV", source, exc)
    if samples is None:
        samples, rate = _decode_audio_with_av(source)
    rate = int(rate)
    if target_hz is not None and target_hz != rate:
        samples = resample_audio(samples, from_hz=rate, to_hz=target_hz)
        rate = target_hz
    return np.ascontiguousarray(samples, dtype=np.float32), rate


def _decode_audio_with_av(source: Path) -> tuple[np.ndarray, int]:
    try:
        with av.open(str(source)) as container:
            if not container.streams.audio:
                raise InputError(f"cannot read audio {str(source)!r}: the file has no audio stream")
            stream = container.streams.audio[0]
            # fltp keeps one plane per channel, so to_ndarray() is (channels, n).
            resampler = av.AudioResampler(format="fltp")
            chunks: list[np.ndarray] = []
            rate = None
            for frame in container.decode(stream):
                for converted in resampler.resample(frame):
                    rate = converted.sample_rate
                    chunks.append(converted.to_ndarray().mean(axis=0, dtype=np.float32))
            for converted in resampler.resample(None):
                chunks.append(converted.to_ndarray().mean(axis=0, dtype=np.float32))
            declared = None
            if stream.duration is not None and stream.time_base is not None:
                declared = stream.duration * stream.time_base
    except InputError:
        raise
    except (av.error.FFmpegError, OSError, ValueError) as exc:
        raise InputError(f"cannot read audio {str(source)!r}: {exc}") from exc
    if rate is None:
        raise InputError(f"cannot read audio {str(source)!r}: its audio stream decodes to no samples")
    samples = np.concatenate(chunks) if chunks else np.zeros(0, np.float32)
    if declared is not None:
        expected = round(declared * rate)
        if 0 < samples.size - expected <= _MAX_TAIL_PADDING_SAMPLES:
            samples = samples[:expected]
    return samples, int(rate)
