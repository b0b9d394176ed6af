"""Audio arrays and files: validation, resampling, reading any audio file, writing WAV.

:func:`audio_info`
    An audio file's sample rate, channels and length (:class:`AudioInfo`).
:func:`iter_audio`
    Any audio file decoded a block at a time, at its rate or resampled, its channels or
    mixed to mono: memory flat in the file's length.
:func:`read_audio`
    Any audio file to float32 mono, whole: WAV/FLAC via soundfile, everything else
    (MP3, M4A, Ogg, MP4 soundtracks, ...) via PyAV.
:func:`resample_audio`
    Mono audio resampled by an exact rational ratio (polyphase filtering).
:func:`write_wav`
    Mono int16 PCM WAV via soundfile, written atomically
    (:func:`~synth.core.fileio.atomic_output`).

:class:`_Soundtrack` is :func:`resample_audio` computed a block at a time, of an array or of a
file as it is decoded, for :func:`iter_audio` and the video writer (:mod:`synth.output.video`),
which takes the soundtrack as it encodes it.

Error policy: a bad argument value (sample rate, audio that is not mono or not finite, a
file that does not exist or cannot be decoded) raises :class:`~synth.core.errors.InputError`;
a failure of the file system while writing raises :class:`~synth.core.errors.OutputError`.
"""
from __future__ import annotations

import functools
import itertools
import logging
import math
import numbers
import os
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path

import av
import av.error
import numpy as np
import soundfile as sf
from scipy.signal import resample_poly

from ..core.errors import InputError, OutputError
from ..core.fileio import atomic_output

__all__ = ["CHANNEL_LAYOUTS", "AudioInfo", "audio_info", "iter_audio", "read_audio", "resample_audio", "write_wav"]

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

    ``samples`` is an array of shape (n,) or (n, channels), or a :class:`_StreamedSamples`
    (a file decoded as it is read): blocks ask for input stretches in increasing order, so a
    stream needs only the stretch of the current block in memory.
    """

    #: Output samples per block: 1.4 s at 48 kHz, 256 kB.  Each block redesigns the filter: on
    #: 120 s of 22 kHz audio, blocks of 2^14 / 2^16 / 2^19 took 0.58 / 0.31 / 0.24 s against
    #: 0.13 s whole (1.5 ms a second of speech at 2^16, where say spends 700).
    _BLOCK_SAMPLES = 1 << 16

    def __init__(self, samples: "np.ndarray | _StreamedSamples", *, from_hz: int, to_hz: int):
        self.samples = samples
        self.rate_hz = to_hz
        #: () for mono, (channels,) otherwise: the shape of one sample
        self.channel_shape = tuple(samples.shape[1:])
        g = math.gcd(from_hz, to_hz)
        self.up, self.down = to_hz // g, from_hz // g
        self._n_in = samples.shape[0]
        n = self._n_in * self.up
        self.size = n // self.down + bool(n % self.down)
        # resample_poly's filter reaches 10 * max(up, down) upsampled samples either side of
        # its centre, shifted by less than `down` of padding: in input samples, with room
        self._margin = (10 * max(self.up, self.down) + 2 * self.down) // self.up + 2
        self._block = np.zeros((0, *self.channel_shape), np.float32)
        self._block_start = 0

    @property
    def channels(self) -> int:
        return self.channel_shape[0] if self.channel_shape else 1

    def take(self, start: int, stop: int) -> np.ndarray:
        """Output samples ``start:stop`` (float32, shape (stop - start, *channel_shape)), silence
        past :attr:`size`."""
        out = np.zeros((stop - start, *self.channel_shape), np.float32)
        pos = start
        while pos < min(stop, self.size):
            offset = pos - self._block_start
            if not 0 <= offset < self._block.shape[0]:
                self._load(pos)
                offset = 0
            n = min(stop, self._block_start + self._block.shape[0]) - pos
            out[pos - start: pos - start + n] = self._block[offset: offset + n]
            pos += n
        return out

    def _load(self, first: int) -> None:
        last = min(first + self._BLOCK_SAMPLES, self.size)
        if self.up == self.down:
            block = np.asarray(self.samples[first:last], np.float32)
        else:
            k0 = max(0, first * self.down // self.up - self._margin) // self.down * self.down
            k1 = min(self._n_in, -(-last * self.down // self.up) + self._margin)
            y = resample_poly(self.samples[k0:k1], self.up, self.down, axis=0).astype(np.float32, copy=False)
            j0 = k0 * self.up // self.down      # the output index of y[0]
            block = y[first - j0: last - j0]
        if block.shape[0] != last - first:   # (a wrong block would leave take() waiting for it)
            raise OutputError(f"resampling the soundtrack gave {block.shape[0]} samples for samples {first} "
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


@dataclass(frozen=True)
class AudioInfo:
    """What an audio file holds, as decoded (:func:`audio_info`).

    Attributes
    ----------
    sample_rate_hz : int
        The decoded sample rate in Hz.
    channels : int
        Channels, >= 1.
    n_samples : int
        Samples per channel, as :func:`iter_audio` yields them at the file's rate (codec
        padding past the declared duration dropped).
    layout : str
        FFmpeg's channel layout name (``"mono"``, ``"stereo"``, ``"5.1"``, ...).
    """

    sample_rate_hz: int
    channels: int
    n_samples: int
    layout: str

    @property
    def duration_s(self) -> float:
        """The duration in seconds, ``n_samples / sample_rate_hz``."""
        return self.n_samples / self.sample_rate_hz


@dataclass(frozen=True)
class _Opened:
    """A readable audio file: its header, and ``blocks()``, a fresh iterator of its float32
    samples of shape (n, channels) at ``rate_hz`` each time it is called."""

    source: Path
    rate_hz: int
    channels: int
    layout: str
    n_samples: int | None          # None: known only by decoding (PyAV)
    blocks: Callable[[], Iterator[np.ndarray]]


def audio_info(path: str | os.PathLike) -> AudioInfo:
    """The sample rate, channels and length of an audio file, without holding its samples.

    WAV and FLAC headers give the length; a compressed file (MP3, M4A, Ogg, ...) is decoded
    once to count its samples (flat memory; about 600 x real time for MP3 and AAC), since
    container durations are estimates.  The answer is cached for an unchanged file.

    Raises
    ------
    InputError
        The file does not exist, is not audio, or cannot be decoded.
    """
    source = _existing(path)
    stat = source.stat()
    return _audio_info(str(source.resolve()), stat.st_mtime_ns, stat.st_size)


@functools.lru_cache(maxsize=32)
def _audio_info(resolved: str, mtime_ns: int, size: int) -> AudioInfo:
    opened = _open(Path(resolved))
    n = opened.n_samples
    if n is None:
        n = sum(block.shape[0] for block in opened.blocks())
    return AudioInfo(opened.rate_hz, opened.channels, int(n), opened.layout)


def iter_audio(path: str | os.PathLike, *, sample_rate_hz: int | None = None, mono: bool = False,
               block_s: float = 10.0) -> Iterator[np.ndarray]:
    """Decode an audio file a block at a time: memory stays flat however long it is.

    The file is opened and checked at the call, so an unreadable file fails here, not at
    the first block.  Resampled blocks are the samples of :func:`resample_audio` of the whole
    file (computed by :class:`_Soundtrack`, exact across block boundaries), clipped to
    [-1, 1].

    Parameters
    ----------
    path : str or os.PathLike
        Any file :func:`read_audio` reads (WAV, FLAC, MP3, M4A, Ogg, ...), any rate and
        channel count.
    sample_rate_hz : int, optional
        Resample to this rate; default: the file's rate.
    mono : bool
        Average the channels to one.
    block_s : float
        Seconds per block (the last may be shorter), > 0.

    Returns
    -------
    iterator of ndarray of float32, shape (n,) if ``mono`` else (n, channels)
        The samples; their count over all blocks is ``audio_info(path).n_samples`` at the
        file's rate, ``ceil(n_samples * sample_rate_hz / rate)`` resampled.

    Raises
    ------
    InputError
        The file does not exist, is not audio, or cannot be decoded (also while iterating);
        a bad ``sample_rate_hz`` or ``block_s``.
    """
    source = _existing(path)
    target_hz = None if sample_rate_hz is None else _as_sample_rate(sample_rate_hz, "sample_rate_hz")
    if isinstance(block_s, bool) or not isinstance(block_s, numbers.Real) or not 0 < float(block_s) < math.inf:
        raise InputError(f"block_s {block_s!r} is not usable; expected a positive number of seconds")
    opened = _open(source)
    if target_hz is None or target_hz == opened.rate_hz:
        return _reblock(_mixed(opened.blocks(), mono), max(1, round(float(block_s) * opened.rate_hz)))
    track = _file_soundtrack(opened, to_hz=target_hz, mono=mono)
    return _track_blocks(track, max(1, round(float(block_s) * target_hz)))


def _file_soundtrack(opened: "_Opened | str | os.PathLike", *, to_hz: int, mono: bool = False,
                     n_samples: int | None = None) -> _Soundtrack:
    """A file's samples resampled to ``to_hz`` as a :class:`_Soundtrack` that decodes the file
    as it is taken (``opened``: an :class:`_Opened` or a path; ``n_samples``: the file's
    length if already known, from :func:`audio_info`)."""
    if not isinstance(opened, _Opened):
        opened = _open(_existing(opened))
    n = n_samples if n_samples is not None else opened.n_samples
    if n is None:
        n = audio_info(opened.source).n_samples
    shape = (n,) if mono else (n, opened.channels)
    samples = _StreamedSamples(_mixed(opened.blocks(), mono), shape=shape, source=opened.source)
    return _Soundtrack(samples, from_hz=opened.rate_hz, to_hz=to_hz)


def _track_blocks(track: _Soundtrack, n: int) -> Iterator[np.ndarray]:
    for start in range(0, track.size, n):
        yield track.take(start, min(start + n, track.size))


def _mixed(blocks: Iterator[np.ndarray], mono: bool) -> Iterator[np.ndarray]:
    return (block.mean(axis=1, dtype=np.float32) for block in blocks) if mono else blocks


def _reblock(blocks: Iterable[np.ndarray], n: int) -> Iterator[np.ndarray]:
    """``blocks`` (arrays along axis 0) regrouped into arrays of ``n`` samples, the last shorter."""
    pending: list[np.ndarray] = []
    held = 0
    for block in blocks:
        pending.append(block)
        held += block.shape[0]
        if held >= n:
            joined = np.concatenate(pending)
            cut = held // n * n
            yield from (joined[k: k + n] for k in range(0, cut, n))
            pending, held = [joined[cut:]], held - cut
    if held:
        yield np.concatenate(pending)


class _StreamedSamples:
    """A decoded stream sliced like an array, forward only, for :class:`_Soundtrack`: a slice
    may not start before the previous one did, so only the current stretch is held."""

    def __init__(self, blocks: Iterator[np.ndarray], *, shape: tuple[int, ...], source: Path):
        self._blocks = blocks
        self.shape = shape
        self._source = source
        self._buffer = np.zeros((0, *shape[1:]), np.float32)
        self._start = 0         # the sample index of _buffer[0]

    def __getitem__(self, key: slice) -> np.ndarray:
        k0, k1 = key.start or 0, min(key.stop, self.shape[0])
        if k0 < self._start:
            raise OutputError(f"the soundtrack of {str(self._source)!r} was read back to sample {k0} after "
                              f"sample {self._start}; expected increasing reads")
        parts, end = [self._buffer], self._start + self._buffer.shape[0]
        while end < k1:
            block = next(self._blocks, None)
            if block is None:
                raise InputError(f"cannot read audio {str(self._source)!r}: it decoded to {end} samples, "
                                 f"expected {self.shape[0]} (did the file change while it was read?)")
            parts.append(block)
            end += block.shape[0]
        joined = np.concatenate(parts) if len(parts) > 1 else parts[0]
        self._buffer = joined[k0 - self._start:]
        self._start = k0
        return self._buffer[: k1 - k0]


def read_audio(path: str | os.PathLike, *, sample_rate_hz: int | None = None) -> tuple[np.ndarray, int]:
    """Read an audio file as float32 mono, whole (:func:`iter_audio` reads it a block at a time).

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
    source = _existing(path)
    target_hz = None if sample_rate_hz is None else _as_sample_rate(sample_rate_hz, "sample_rate_hz")
    opened = _open(source)
    chunks = list(_mixed(opened.blocks(), True))
    samples = np.concatenate(chunks) if chunks else np.zeros(0, np.float32)
    rate = opened.rate_hz
    if target_hz is not None and target_hz != rate:
        samples = resample_audio(samples, from_hz=rate, to_hz=target_hz)
        rate = target_hz
    return np.ascontiguousarray(samples, dtype=np.float32), rate


def _existing(path: str | os.PathLike) -> Path:
    source = Path(path)
    if not source.is_file():
        raise InputError(f"cannot read audio {str(source)!r}: no such file")
    return source


#: A channel count -> FFmpeg's default layout of that many channels (of a file soundfile
#: reads, and of the AAC track, :mod:`synth.output.aac`).
CHANNEL_LAYOUTS = {1: "mono", 2: "stereo", 3: "3.0", 4: "4.0", 5: "5.0", 6: "5.1", 7: "6.1", 8: "7.1"}


def _open(source: Path) -> _Opened:
    """Open ``source`` with soundfile (WAV, FLAC) or else PyAV; InputError if neither reads it."""
    if source.suffix.lower() in _SOUNDFILE_EXTENSIONS:
        try:
            with sf.SoundFile(str(source)) as f:
                rate, channels, frames = int(f.samplerate), int(f.channels), int(f.frames)
        except (sf.LibsndfileError, RuntimeError) as exc:
            # A .wav holding e.g. MP3 data, which libsndfile refuses: try FFmpeg.
            logger.debug("soundfile cannot read %s (%s); trying PyAV", source, exc)
        else:
            return _Opened(source, rate, channels, CHANNEL_LAYOUTS.get(channels, f"{channels} channels"), frames,
                           functools.partial(_soundfile_blocks, source))
    return _open_with_av(source)


def _soundfile_blocks(source: Path) -> Iterator[np.ndarray]:
    try:
        with sf.SoundFile(str(source)) as f:
            yield from f.blocks(blocksize=1 << 16, dtype="float32", always_2d=True)
    except (sf.LibsndfileError, RuntimeError, OSError) as exc:
        raise InputError(f"cannot read audio {str(source)!r}: {exc}") from exc


def _open_with_av(source: Path) -> _Opened:
    """The first audio stream's rate and layout, from its first decoded frame."""
    try:
        with av.open(str(source)) as container:
            if not container.streams.audio:
                raise InputError(f"cannot read audio {str(source)!r}: the file has no audio stream")
            first = next(container.decode(container.streams.audio[0]), None)
    except InputError:
        raise
    except (av.error.FFmpegError, OSError, ValueError) as exc:
        raise _unreadable(source, exc) from exc
    if first is None:
        raise InputError(f"cannot read audio {str(source)!r}: its audio stream decodes to no samples")
    layout = first.layout.name
    return _Opened(source, int(first.sample_rate), len(first.layout.channels), layout, None,
                   functools.partial(_av_blocks, source, int(first.sample_rate), layout))


def _unreadable(source: Path, exc: Exception) -> InputError:
    """The error for a file FFmpeg cannot read: its reason without FFmpeg's errno and the path again."""
    reason = getattr(exc, "strerror", None) or str(exc)
    return InputError(f"cannot read audio {str(source)!r}: {reason}; "
                      "expected an audio file (WAV, FLAC, MP3, M4A, Ogg, ...)")


def _av_blocks(source: Path, rate: int, layout: str) -> Iterator[np.ndarray]:
    """Decoded (n, channels) float32 blocks of the first audio stream; samples past the declared
    duration dropped when they are few enough to be codec padding (:data:`_MAX_TAIL_PADDING_SAMPLES`)."""
    try:
        with av.open(str(source)) as container:
            stream = container.streams.audio[0]
            expected = None
            if stream.duration is not None and stream.time_base is not None:
                expected = round(stream.duration * stream.time_base * rate)
            # fltp keeps one plane per channel, so to_ndarray() is (channels, n); fixed rate and
            # layout, so a stream that changes them midway still yields one shape
            resampler = av.AudioResampler(format="fltp", layout=layout, rate=rate)
            frames = itertools.chain.from_iterable(resampler.resample(f) for f in container.decode(stream))
            converted = (f.to_ndarray().T for f in itertools.chain(frames, resampler.resample(None)))
            yield from _trim_padding(converted, expected)
    except InputError:
        raise
    except (av.error.FFmpegError, OSError, ValueError) as exc:
        raise _unreadable(source, exc) from exc


def _trim_padding(blocks: Iterator[np.ndarray], expected: int | None) -> Iterator[np.ndarray]:
    """``blocks`` cut at ``expected`` samples if what follows is at most
    :data:`_MAX_TAIL_PADDING_SAMPLES` (codec padding); whole otherwise."""
    done = 0
    tail: list[np.ndarray] = []
    for block in blocks:
        if expected is None:
            yield block
            continue
        keep = max(0, min(block.shape[0], expected - done))
        if keep:
            yield block[:keep]
            done += keep
        if keep < block.shape[0]:
            tail.append(block[keep:])
            if sum(b.shape[0] for b in tail) > _MAX_TAIL_PADDING_SAMPLES:
                yield from tail         # more than padding: the declared duration was an estimate
                tail, expected = [], None
