"""Video output: H.264/AAC files through PyAV, and PNG frame sequences.

:func:`write_video`
    Streams RGB frames to H.264 (libx264, yuv420p, BT.709 tagged) with optional
    AAC audio in an MP4, MOV or MKV container: a mono array (TTS speech) at 48 kHz, or an
    audio file (a recording) streamed from the file with its channels, at its rate where AAC
    allows it (:func:`aac_sample_rate_hz`).
:func:`write_png_frames`
    One PNG per frame (``frame_000000.png``, ...), for inspection or external tools.
:func:`video_frame_count`
    The number of frames that covers a soundtrack.

Every writer goes through :func:`~synth.core.fileio.atomic_output`: the data goes to a
hidden temporary file in the destination folder that is ``os.replace``-d over the target
only once it is complete, so a crash, an exception raised by a frame generator, or Ctrl-C
never leaves a half-written file (and never clobbers an existing one).  This protects
against the process failing, not against power loss (no ``fsync``).

Frame rate and size
-------------------
A frame rate (``fps``) is 1 to 240 frames per second.  A Fraction is used exactly
(``Fraction(30000, 1001)``); a float is turned into the nearest fraction with a denominator
up to 1001, so ``29.97002997`` means 30000/1001 and ``29.97`` means 2997/100.

The video keeps the frames' size by default, except that an odd width or height is cropped
by one pixel (the last column or the bottom row), because yuv420p needs even dimensions.
An explicit ``size`` (both even) scales frames of another size with :func:`cv2.resize`
(INTER_AREA when neither axis grows, else INTER_LINEAR).

Timing
------
Video frame ``k`` is shown at ``k / fps`` s for ``1 / fps`` s, and audio sample ``i``
plays at ``i / rate`` s (``rate``: :data:`AUDIO_RATE_HZ` for an array, the file's AAC rate
for a file); both streams start at t = 0.  The soundtrack is never
trimmed.  If it is shorter than the video it is padded with silence to the video's length;
making the video at least as long as the sound is the caller's job (pass
``video_frame_count(len(audio) / sample_rate_hz, fps=fps)`` frames).  Then the two stream
durations differ by less than one AAC frame plus one video frame.  A soundtrack longer
than the video by more than one frame is kept whole and logged as a warning (players hold
the last picture).  The soundtrack is resampled (an array to 48 kHz, a file only when its
rate is not an AAC rate) and, for a file, decoded as it is fed to the encoder
(:class:`synth.output.audio._Soundtrack`), so memory stays flat however long the video is.

Error policy: a bad argument value (fps, size, frame shape, file extension, audio) raises
:class:`~synth.core.errors.InputError`; a failure of the file system or the encoder while
writing raises :class:`~synth.core.errors.OutputError`.  Exceptions raised by the caller's
own frame iterator propagate unchanged (after the temporary file is removed).
"""
from __future__ import annotations

import contextlib
import itertools
import logging
import math
import numbers
import os
from collections.abc import Callable, Iterable, Iterator
from fractions import Fraction
from pathlib import Path

import av
import av.error
import cv2
import numpy as np
from av.video.reformatter import ColorPrimaries, ColorRange, Colorspace, ColorTrc

from ..core.errors import InputError, OutputError
from ..core.fileio import atomic_output
from .aac import (AAC_FRAME_SAMPLES, AAC_MAX_CHANNELS, AAC_RATES_HZ, AUDIO_RATE_HZ, AudioFeeder,
                  aac_sample_rate_hz, samples_at_frame, soundtrack_of)
from .audio import CHANNEL_LAYOUTS, _Soundtrack

__all__ = [
    "AUDIO_RATE_HZ",
    "AAC_FRAME_SAMPLES",
    "AAC_RATES_HZ",
    "MAX_FPS",
    "MIN_FPS",
    "VIDEO_EXTENSIONS",
    "X264_PRESETS",
    "aac_sample_rate_hz",
    "video_frame_count",
    "write_png_frames",
    "write_video",
]

logger = logging.getLogger(__name__)

#: Accepted frame-rate range in frames per second (inclusive).
MIN_FPS = 1
MAX_FPS = 240
#: Video file extensions (lower case) and the FFmpeg muxer used for each.
VIDEO_EXTENSIONS = {".mp4": "mp4", ".mov": "mov", ".mkv": "matroska"}
#: libx264's speed presets, fastest first.
X264_PRESETS = (
    "ultrafast", "superfast", "veryfast", "faster", "fast",
    "medium", "slow", "slower", "veryslow", "placebo",
)

Progress = Callable[[int, "int | None"], None]


# --------------------------------------------------------------------------- #
# Argument checks
# --------------------------------------------------------------------------- #
def _as_fps(fps: object) -> Fraction:
    """``fps`` as an exact Fraction in [MIN_FPS, MAX_FPS]."""
    if isinstance(fps, bool) or not isinstance(fps, numbers.Real):
        raise InputError(f"fps {fps!r} is not a number; expected {MIN_FPS} to {MAX_FPS} frames per second")
    if isinstance(fps, (int, numbers.Rational)):
        rate = Fraction(fps)
    else:
        value = float(fps)
        if not math.isfinite(value):
            raise InputError(f"fps {fps!r} is not finite; expected {MIN_FPS} to {MAX_FPS} frames per second")
        # A float such as 29.97002997 means the NTSC rate 30000/1001: the
        # closest fraction with a denominator up to 1001 recovers it exactly.
        rate = Fraction(value).limit_denominator(1001)
    if not MIN_FPS <= rate <= MAX_FPS:
        raise InputError(f"fps {fps!r} is out of range; expected {MIN_FPS} to {MAX_FPS} frames per second")
    return rate


def _check_frame(frame: object, index: int, expected_shape: tuple[int, ...] | None) -> np.ndarray:
    if not isinstance(frame, np.ndarray):
        raise InputError(f"frame {index} is a {type(frame).__name__}; expected a uint8 ndarray of shape (H, W, 3)")
    if frame.dtype != np.uint8 or frame.ndim != 3 or frame.shape[2] != 3:
        raise InputError(
            f"frame {index} has dtype {frame.dtype} and shape {frame.shape}; expected uint8 RGB of shape (H, W, 3)"
        )
    if expected_shape is not None and frame.shape != expected_shape:
        raise InputError(
            f"frame {index} has shape {frame.shape}; expected {expected_shape} like frame 0 "
            "(all frames of a video must have one size)"
        )
    if frame.shape[0] < 2 or frame.shape[1] < 2:
        raise InputError(f"frame {index} has shape {frame.shape}; expected at least 2 x 2 pixels")
    return frame


def _check_size(size: object) -> tuple[int, int]:
    try:
        width, height = size  # type: ignore[misc]
    except (TypeError, ValueError) as exc:
        raise InputError(f"size {size!r} is not a pair; expected (width, height) in pixels") from exc
    for value in (width, height):
        if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 2 or value % 2:
            raise InputError(
                f"size {size!r} is not usable; expected (width, height) as even whole numbers of pixels >= 2 "
                "(yuv420p halves both axes for colour)"
            )
    return int(width), int(height)


def _check_video_path(path: str | os.PathLike) -> tuple[Path, str]:
    target = Path(path)
    ext = target.suffix.lower()
    if ext not in VIDEO_EXTENSIONS:
        raise InputError(
            f"video file {str(target)!r} has extension {ext or '(none)'!r}; expected one of "
            f"{', '.join(VIDEO_EXTENSIONS)}"
        )
    return target, VIDEO_EXTENSIONS[ext]


def video_frame_count(duration_s: float, *, fps: float | Fraction) -> int:
    """Frames needed to cover ``duration_s`` at ``fps``: ``ceil(duration_s * fps)``, at least 1.

    Pass this many frames to :func:`write_video` so the picture lasts as long
    as the sound.  A product within 1e-9 of a whole number is not rounded up,
    so float noise in ``duration_s`` does not add a frame.
    """
    rate = _as_fps(fps)
    if not math.isfinite(duration_s) or duration_s < 0:
        raise InputError(f"duration_s {duration_s!r} is not usable; expected a finite number of seconds >= 0")
    return max(1, math.ceil(duration_s * float(rate) - 1e-9))



# --------------------------------------------------------------------------- #
# Video
# --------------------------------------------------------------------------- #
def write_video(
    path: str | os.PathLike,
    frames: Iterable[np.ndarray],
    *,
    fps: float | Fraction,
    n_frames: int | None = None,
    audio: np.ndarray | None = None,
    sample_rate_hz: int | None = None,
    audio_file: str | os.PathLike | None = None,
    size: tuple[int, int] | None = None,
    preset: str = "veryfast",
    crf: float = 20,
    progress: Progress | None = None,
) -> Path:
    """Encode RGB frames (and optional mono audio, or an audio file) to an H.264/AAC video file.

    Frames are pulled from ``frames`` one at a time and encoded at once, so
    memory does not grow with the number of frames: pass a generator.  Each
    frame is copied on conversion, so a generator may reuse one buffer, and a
    constant frame (``itertools.repeat(face, n)``) works.  Both streams start
    at t = 0; the soundtrack is never trimmed (see the module's Timing notes).

    Parameters
    ----------
    path : str or os.PathLike
        Output file, ``.mp4``, ``.mov`` or ``.mkv``.  Written atomically; an
        existing file is replaced.
    frames : iterable of ndarray of uint8, shape (H, W, 3)
        RGB frames, all of one shape, at least one.
    fps : int, float or fractions.Fraction
        Frame rate, 1 to 240 frames per second (a float is read as a fraction:
        see the module's notes).
    n_frames : int, optional
        The number of frames ``frames`` will yield.  Used as the ``total`` of
        ``progress``, and checked: yielding fewer or more is an InputError.
    audio : ndarray of float, shape (n_samples,), optional
        Mono soundtrack in [-1, 1] (clipped) at ``sample_rate_hz`` (required with it; any
        rate, e.g. espeak-ng's 22050), encoded as AAC at 48 kHz.
    audio_file : str or os.PathLike, optional
        Instead: an audio file (:func:`~synth.output.audio.iter_audio`) decoded as it is
        encoded, its channels (at most 8) at :func:`aac_sample_rate_hz` of its rate.
    size : (int, int), optional
        Output ``(width, height)`` in pixels, both even; frames of another size
        are scaled.  Default: the frames' size, an odd side cropped by one pixel.
    preset : str
        libx264 speed preset, ``"ultrafast"`` ... ``"placebo"``.
    crf : float
        libx264 constant rate factor, 0 (lossless) to 51.  The default 20 is
        inside x264's usual near-transparent range (about 18-23); a 15 s
        512x600 synthetic talking face came out at about 150 kB.
    progress : callable, optional
        ``progress(done, n_frames)`` after each frame is encoded (n_frames may be None).

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    InputError
        Bad ``fps``, ``size``, ``preset``, ``crf``, extension, audio or frame
        (wrong dtype, shape, or a size that changes), no frames, or a frame
        count that does not match ``n_frames``.
    OutputError
        The folder does not exist or is not writable, or encoding fails.
    """
    target, container_format = _check_video_path(path)
    rate = _as_fps(fps)
    out_size = None if size is None else _check_size(size)
    _check_encoder_options(preset=preset, crf=crf, n_frames=n_frames)
    soundtrack = soundtrack_of(audio, sample_rate_hz=sample_rate_hz, audio_file=audio_file)
    with atomic_output(target) as tmp:
        done, width, height = _encode_file(
            tmp, target, container_format, frames, rate=rate, out_size=out_size, soundtrack=soundtrack,
            preset=preset, crf=crf, n_frames=n_frames, progress=progress,
        )
    audio_note = "" if soundtrack is None else f", {soundtrack.size / soundtrack.rate_hz:.3f} s of audio"
    logger.debug("wrote %s: %d frames of %dx%d at %s fps%s", target, done, width, height, rate, audio_note)
    return target


def _check_encoder_options(*, preset: str, crf: float, n_frames: int | None) -> None:
    if preset not in X264_PRESETS:
        raise InputError(f"preset {preset!r} is not a libx264 preset; expected one of {', '.join(X264_PRESETS)}")
    if isinstance(crf, bool) or not isinstance(crf, numbers.Real) or not 0 <= float(crf) <= 51:
        raise InputError(f"crf {crf!r} is not usable; expected a number from 0 (lossless) to 51")
    if n_frames is not None and (
        isinstance(n_frames, bool) or not isinstance(n_frames, numbers.Integral) or n_frames < 1
    ):
        raise InputError(f"n_frames {n_frames!r} is not usable; expected a whole number >= 1 or None")


def _encode_file(
    tmp: Path,
    target: Path,
    container_format: str,
    frames: Iterable[np.ndarray],
    *,
    rate: Fraction,
    out_size: tuple[int, int] | None,
    soundtrack: _Soundtrack | None,
    preset: str,
    crf: float,
    n_frames: int | None,
    progress: Progress | None,
) -> tuple[int, int, int]:
    """Open ``tmp`` (the staged ``target``) as a container and encode into it.

    Returns the frame count and the output width and height.  The container is closed
    whatever happens; an exception while encoding propagates after the close.
    """
    iterator = iter(frames)
    first = next(iterator, None)
    if first is None:
        raise InputError(f"no frames were given for {str(target)!r}; expected at least one")
    first = _check_frame(first, 0, None)
    in_h, in_w = first.shape[:2]
    width, height = out_size if out_size is not None else (in_w // 2 * 2, in_h // 2 * 2)
    try:
        container = av.open(
            str(tmp),
            mode="w",
            format=container_format,
            # faststart moves the index to the front so browsers can play
            # the file while it downloads; it costs one extra pass on close.
            options={"movflags": "+faststart"} if container_format in ("mp4", "mov") else {},
        )
    except (av.error.FFmpegError, OSError) as exc:
        raise OutputError(f"cannot open {str(target)!r} for writing: {exc}") from exc
    try:
        done = _encode_streams(
            container,
            itertools.chain([first], iterator),
            rate=rate,
            width=width,
            height=height,
            scale=out_size is not None and out_size != (in_w, in_h),
            soundtrack=soundtrack,
            preset=preset,
            crf=crf,
            n_frames=n_frames,
            progress=progress,
        )
    except BaseException:
        with contextlib.suppress(Exception):
            container.close()
        raise
    try:
        container.close()
    except (av.error.FFmpegError, OSError) as exc:
        raise OutputError(f"cannot finish writing {str(target)!r}: {exc}") from exc
    return done, width, height


def _encode_streams(
    container: av.container.OutputContainer,
    frames: Iterator[np.ndarray],
    *,
    rate: Fraction,
    width: int,
    height: int,
    scale: bool,
    soundtrack: _Soundtrack | None,
    preset: str,
    crf: float,
    n_frames: int | None,
    progress: Progress | None,
) -> int:
    """Add the streams, encode every frame and the soundtrack; return the frame count."""
    video, feeder = _add_streams(container, rate=rate, width=width, height=height, preset=preset, crf=crf,
                                 soundtrack=soundtrack)
    done = _encode_frames(container, video, feeder, frames, rate=rate, width=width, height=height, scale=scale,
                          n_frames=n_frames, progress=progress)
    if n_frames is not None and done != n_frames:
        raise InputError(f"frames yielded {done} frames; expected n_frames={n_frames}")
    _flush_streams(container, video, feeder, done=done, rate=rate)
    return done


def _add_streams(
    container: av.container.OutputContainer,
    *,
    rate: Fraction,
    width: int,
    height: int,
    preset: str,
    crf: float,
    soundtrack: _Soundtrack | None,
) -> tuple[av.VideoStream, AudioFeeder | None]:
    """The H.264 stream, tagged BT.709, and the AAC stream's feeder (None without a soundtrack)."""
    try:
        video = container.add_stream("libx264", rate=rate)
        video.width = width
        video.height = height
        video.pix_fmt = "yuv420p"
        video.options = {"preset": preset, "crf": f"{float(crf):g}"}
        # Tag the stream as BT.709 limited range, and convert with that matrix
        # (_encode_frames), so decoders reproduce the RGB we were given; untagged
        # streams get BT.601 or BT.709 depending on the player's guess.
        cc = video.codec_context
        cc.colorspace = Colorspace.ITU709
        cc.color_range = ColorRange.MPEG
        cc.color_primaries = ColorPrimaries.BT709
        cc.color_trc = ColorTrc.BT709
        feeder = None
        if soundtrack is not None:
            audio_stream = container.add_stream("aac", rate=soundtrack.rate_hz)
            audio_stream.layout = CHANNEL_LAYOUTS[soundtrack.channels]
            audio_stream.format = "fltp"
            feeder = AudioFeeder(container, audio_stream, soundtrack)
    except (av.error.FFmpegError, OSError, ValueError) as exc:
        raise OutputError(f"cannot set up the H.264/AAC encoders: {exc}") from exc
    return video, feeder


def _encode_frames(
    container: av.container.OutputContainer,
    video: av.VideoStream,
    feeder: AudioFeeder | None,
    frames: Iterator[np.ndarray],
    *,
    rate: Fraction,
    width: int,
    height: int,
    scale: bool,
    n_frames: int | None,
    progress: Progress | None,
) -> int:
    """Encode every frame, the soundtrack in step with it; return the frame count."""
    first_shape: tuple[int, ...] | None = None
    done = 0
    for index, frame in enumerate(frames):
        if n_frames is not None and index >= n_frames:
            raise InputError(f"frames yielded more than n_frames={n_frames}; expected exactly {n_frames}")
        frame = _check_frame(frame, index, first_shape)
        first_shape = frame.shape
        rgb = _fit_frame(frame, width, height, scale=scale)
        vframe = av.VideoFrame.from_ndarray(rgb, format="rgb24")
        vframe = vframe.reformat(format="yuv420p", dst_colorspace=Colorspace.ITU709)
        vframe.pts = index  # in units of 1/fps: frame k is shown at k/fps
        try:
            container.mux(video.encode(vframe))
            if feeder is not None:
                feeder.feed_until(samples_at_frame(index + 1, rate, feeder.soundtrack.rate_hz))
        except (av.error.FFmpegError, OSError) as exc:
            raise OutputError(f"encoding frame {index} failed: {exc}") from exc
        done = index + 1
        if progress is not None:
            progress(done, n_frames)
    return done


def _flush_streams(container: av.container.OutputContainer, video: av.VideoStream, feeder: AudioFeeder | None,
                   *, done: int, rate: Fraction) -> None:
    """Flush the video encoder, then the soundtrack (padded to the video's length, never trimmed)."""
    try:
        container.mux(video.encode(None))
        if feeder is not None:
            soundtrack = feeder.soundtrack
            video_samples = samples_at_frame(done, rate, soundtrack.rate_hz)
            if soundtrack.size > video_samples + soundtrack.rate_hz / rate:
                logger.warning(
                    "audio lasts %.3f s but the video only %.3f s (%d frames at %s fps); "
                    "the audio is kept whole, so the picture freezes at the end",
                    soundtrack.size / soundtrack.rate_hz, done / rate, done, rate,
                )
            feeder.finish(max(video_samples, soundtrack.size))
    except (av.error.FFmpegError, OSError) as exc:
        raise OutputError(f"flushing the encoders failed: {exc}") from exc


def _fit_frame(frame: np.ndarray, width: int, height: int, *, scale: bool) -> np.ndarray:
    """Scale (``scale``) or crop an (H, W, 3) frame to (height, width, 3), C-contiguous."""
    if not scale:
        # The default size: an odd frame loses its last column / bottom row
        # rather than being resampled, which would blur every pixel.
        return np.ascontiguousarray(frame[:height, :width])
    h, w = frame.shape[:2]
    interpolation = cv2.INTER_AREA if width <= w and height <= h else cv2.INTER_LINEAR
    return cv2.resize(frame, (width, height), interpolation=interpolation)


# --------------------------------------------------------------------------- #
# PNG frames
# --------------------------------------------------------------------------- #
def write_png_frames(
    directory: str | os.PathLike,
    frames: Iterable[np.ndarray],
    *,
    start: int = 0,
    progress: Progress | None = None,
) -> int:
    """Write each RGB frame as ``frame_NNNNNN.png`` in ``directory``.

    Files are numbered from ``start`` (``frame_000000.png``, ...); each is
    written atomically, and existing files of the same names are replaced.
    The folder is created (with parents) if needed.  Frames are pulled one at
    a time, so memory does not grow with their number.

    Parameters
    ----------
    directory : str or os.PathLike
        Destination folder.
    frames : iterable of ndarray of uint8, shape (H, W, 3)
        RGB frames (any size; sizes may differ).
    start : int
        Number of the first file, >= 0.
    progress : callable, optional
        Called as ``progress(done, None)`` after each file.

    Returns
    -------
    int
        The number of files written.

    Raises
    ------
    InputError
        A frame is not uint8 (H, W, 3), or ``start`` is not a whole number >= 0.
    OutputError
        The folder cannot be created or a file cannot be written.
    """
    if isinstance(start, bool) or not isinstance(start, numbers.Integral) or start < 0:
        raise InputError(f"start {start!r} is not usable; expected a whole number >= 0")
    folder = Path(directory)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"cannot create folder {str(folder)!r} for PNG frames: {exc}") from exc
    done = 0
    for index, frame in enumerate(frames):
        frame = _check_frame(frame, index, None)
        target = folder / f"frame_{start + index:06d}.png"
        bgr = cv2.cvtColor(frame, cv2.COLOR_RGB2BGR)
        with atomic_output(target) as tmp:
            try:
                ok = cv2.imwrite(str(tmp), bgr)
            except cv2.error as exc:
                raise OutputError(f"cannot write PNG {str(target)!r}: {exc}") from exc
            if not ok:
                raise OutputError(f"cannot write PNG {str(target)!r}: OpenCV's encoder reported failure")
        done = index + 1
        if progress is not None:
            progress(done, None)
    return done
