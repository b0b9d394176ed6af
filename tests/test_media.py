"""Tests of synth.output.audio and synth.output.video: every file written is decoded again and checked."""
from __future__ import annotations

import itertools
import os
import subprocess
import sys
import textwrap
import tracemalloc
from fractions import Fraction
from pathlib import Path

import av
import cv2
import numpy as np
import pytest
import soundfile as sf
from hypothesis import given, settings
from hypothesis import strategies as st

from synth.core.errors import InputError, OutputError
from synth.core.fileio import atomic_output
from synth.output.audio import read_audio, resample_audio, write_wav
from synth.output.video import (
    AAC_FRAME_SAMPLES,
    AUDIO_RATE_HZ,
    video_frame_count,
    write_png_frames,
    write_video,
)

ESPEAK_RATE_HZ = 22050


# --------------------------------------------------------------------------- #
# helpers
# --------------------------------------------------------------------------- #
def ramp_frames(n: int, height: int, width: int):
    """Frame k is uniformly grey at level 10 + 7k (mod 230): its index is readable after decoding."""
    for k in range(n):
        yield np.full((height, width, 3), 10 + (7 * k) % 230, np.uint8)


def tone(duration_s: float, *, sample_rate_hz: int = ESPEAK_RATE_HZ, freq_hz: float = 440.0, amp: float = 0.3):
    t = np.arange(round(duration_s * sample_rate_hz)) / sample_rate_hz
    return (amp * np.sin(2 * np.pi * freq_hz * t)).astype(np.float32)


def probe(path: Path) -> dict:
    """Decode every stream of ``path`` and summarise it."""
    info: dict = {}
    with av.open(str(path)) as c:
        v = c.streams.video[0]
        info["video_codec"] = v.codec_context.name
        info["pix_fmt"] = v.codec_context.pix_fmt
        info["size"] = (v.width, v.height)
        info["fps"] = v.average_rate
        # MP4/MOV store per-stream durations, Matroska does not.
        info["video_meta_s"] = None if v.duration is None else float(v.duration * v.time_base)
        if c.streams.audio:
            a = c.streams.audio[0]
            info["audio_codec"] = a.codec_context.name
            info["audio_rate"] = a.codec_context.sample_rate
            info["audio_channels"] = a.codec_context.channels
            info["audio_meta_s"] = None if a.duration is None else float(a.duration * a.time_base)
    with av.open(str(path)) as c:
        frames = list(c.decode(video=0))
        info["n_frames"] = len(frames)
        info["first_video_time"] = frames[0].time
        info["levels"] = [float(f.to_ndarray(format="gray").mean()) for f in frames]
    with av.open(str(path)) as c:
        if c.streams.audio:
            aframes = list(c.decode(audio=0))
            info["first_audio_time"] = aframes[0].time
            info["audio_decoded_samples"] = sum(f.samples for f in aframes)
    return info


def listing(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir())


# --------------------------------------------------------------------------- #
# write_video: streams, timing, sizes
# --------------------------------------------------------------------------- #
@pytest.mark.parametrize("fps", [24, 30, 60])
@pytest.mark.parametrize(
    "frame_hw, size, expected_wh",
    [
        ((240, 320), None, (320, 240)),  # even: kept
        ((241, 321), None, (320, 240)),  # odd: cropped by one pixel
        ((241, 321), (160, 120), (160, 120)),  # shrunk with INTER_AREA
        ((120, 160), (320, 240), (320, 240)),  # enlarged
    ],
)
def test_video_streams_and_durations(tmp_path, fps, frame_hw, size, expected_wh):
    audio = tone(0.37)
    n = video_frame_count(audio.size / ESPEAK_RATE_HZ, fps=fps)
    out = write_video(
        tmp_path / "clip.mp4", ramp_frames(n, *frame_hw), fps=fps, n_frames=n,
        audio=audio, sample_rate_hz=ESPEAK_RATE_HZ, size=size,
    )
    info = probe(out)
    assert info["video_codec"] == "h264" and info["audio_codec"] == "aac"
    assert info["pix_fmt"] == "yuv420p"
    assert info["size"] == expected_wh
    assert info["fps"] == fps
    assert info["n_frames"] == n
    assert (info["audio_rate"], info["audio_channels"]) == (AUDIO_RATE_HZ, 1)
    assert info["first_video_time"] == 0 and info["first_audio_time"] == 0
    tolerance_s = AAC_FRAME_SAMPLES / AUDIO_RATE_HZ + 1 / fps
    video_s = n / fps
    assert info["video_meta_s"] == pytest.approx(video_s, abs=1e-3)
    assert abs(info["audio_meta_s"] - video_s) <= tolerance_s
    assert abs(info["audio_decoded_samples"] / AUDIO_RATE_HZ - video_s) <= tolerance_s
    # Frames come out in order, none dropped or repeated.
    expected_levels = [10 + (7 * k) % 230 for k in range(n)]
    np.testing.assert_allclose(info["levels"], expected_levels, atol=3)


@pytest.mark.parametrize("fps", [Fraction(30000, 1001), 30000 / 1001, 12.5])
def test_fractional_fps_is_exact(tmp_path, fps):
    out = write_video(tmp_path / "ntsc.mkv", ramp_frames(12, 64, 64), fps=fps)
    info = probe(out)
    assert info["fps"] == Fraction(fps).limit_denominator(1001)
    assert info["n_frames"] == 12


@pytest.mark.parametrize("ext", [".mp4", ".mov", ".mkv", ".MP4"])
def test_containers(tmp_path, ext):
    out = write_video(tmp_path / f"c{ext}", ramp_frames(5, 32, 48), fps=25, audio=tone(0.2), sample_rate_hz=16000)
    info = probe(out)
    assert (info["video_codec"], info["audio_codec"], info["n_frames"]) == ("h264", "aac", 5)


def test_short_audio_is_padded_to_video_length(tmp_path):
    fps = 30
    audio = tone(0.2, amp=0.5)
    out = write_video(tmp_path / "pad.mp4", ramp_frames(30, 32, 32), fps=fps, audio=audio, sample_rate_hz=ESPEAK_RATE_HZ)
    info = probe(out)
    assert abs(info["audio_meta_s"] - 1.0) <= AAC_FRAME_SAMPLES / AUDIO_RATE_HZ + 1 / fps
    decoded, rate = read_audio(out)
    assert rate == AUDIO_RATE_HZ
    assert np.sqrt(np.mean(decoded[: int(0.15 * rate)] ** 2)) > 0.25  # the tone (rms 0.35)
    assert np.max(np.abs(decoded[int(0.3 * rate) :])) < 0.01  # then silence


def test_audio_starts_at_t0_and_stays_in_sync(tmp_path):
    # Silence, then a 1 kHz burst from exactly 0.25 s: AAC's encoder priming
    # must be compensated, or the onset would come 21 ms late.
    sr = ESPEAK_RATE_HZ
    audio = np.zeros(sr // 2, np.float32)
    onset = sr // 4
    audio[onset:] = tone(1.0, sample_rate_hz=sr, freq_hz=1000, amp=0.8)[: audio.size - onset]
    out = write_video(tmp_path / "sync.mp4", ramp_frames(15, 32, 32), fps=30, audio=audio, sample_rate_hz=sr)
    decoded, rate = read_audio(out)
    envelope = np.abs(decoded)
    first_loud = int(np.argmax(envelope > 0.4))
    assert abs(first_loud / rate - 0.25) < 0.002
    # The tone itself survives AAC: strongest spectral bin at 1 kHz.
    burst = decoded[int(0.27 * rate) : int(0.47 * rate)]
    spectrum = np.abs(np.fft.rfft(burst * np.hanning(burst.size)))
    assert np.fft.rfftfreq(burst.size, 1 / rate)[np.argmax(spectrum)] == pytest.approx(1000, abs=10)


def test_colours_survive_encoding(tmp_path):
    # Saturated primaries shift by ~20 levels if the stream's colour matrix tag
    # disagrees with the matrix used to convert, so this checks both.
    colours = [(255, 0, 0), (0, 255, 0), (0, 0, 255), (255, 255, 255), (200, 150, 100), (30, 60, 200), (0, 0, 0)]
    frame = np.zeros((64, 16 * len(colours), 3), np.uint8)
    for i, colour in enumerate(colours):
        frame[:, 16 * i : 16 * (i + 1)] = colour
    out = write_video(tmp_path / "colour.mp4", itertools.repeat(frame, 3), fps=24, crf=10)
    with av.open(str(out)) as c:
        decoded = next(c.decode(video=0)).to_ndarray(format="rgb24")
    for i, colour in enumerate(colours):
        np.testing.assert_allclose(decoded[32, 16 * i + 8], colour, atol=6, err_msg=f"colour {colour}")


def test_constant_frame_and_progress(tmp_path):
    face = np.random.default_rng(3).integers(0, 256, (60, 50, 3), dtype=np.uint8)
    calls = []
    out = write_video(
        tmp_path / "still.mp4", itertools.repeat(face, 20), fps=24, n_frames=20,
        progress=lambda done, total: calls.append((done, total)),
    )
    assert calls == [(k, 20) for k in range(1, 21)]
    assert probe(out)["n_frames"] == 20


def test_progress_total_is_none_without_n_frames(tmp_path):
    calls = []
    write_video(tmp_path / "p.mp4", ramp_frames(3, 16, 16), fps=10, progress=lambda d, t: calls.append((d, t)))
    assert calls == [(1, None), (2, None), (3, None)]


def test_generator_may_reuse_one_buffer(tmp_path):
    buffer = np.zeros((32, 32, 3), np.uint8)

    def frames():
        for k in range(8):
            buffer[:] = 20 + 25 * k
            yield buffer

    info = probe(write_video(tmp_path / "reuse.mp4", frames(), fps=8))
    np.testing.assert_allclose(info["levels"], [20 + 25 * k for k in range(8)], atol=3)


def test_strided_frames_are_accepted(tmp_path):
    big = np.random.default_rng(0).integers(0, 256, (64, 96, 3), dtype=np.uint8)
    frames = (big[::2, ::3] for _ in range(3))  # non-contiguous (32, 32, 3) views
    assert probe(write_video(tmp_path / "s.mp4", frames, fps=10))["size"] == (32, 32)


# --------------------------------------------------------------------------- #
# write_video: errors
# --------------------------------------------------------------------------- #
@pytest.mark.parametrize("fps", [0, 0.5, 241, -30, float("nan"), float("inf"), "30", True, None])
def test_bad_fps(tmp_path, fps):
    with pytest.raises(InputError, match=r"fps .*expected 1 to 240"):
        write_video(tmp_path / "x.mp4", ramp_frames(2, 16, 16), fps=fps)
    assert listing(tmp_path) == []


@pytest.mark.parametrize("name", ["x.avi", "x.gif", "x", "x.mp4.part"])
def test_bad_extension(tmp_path, name):
    with pytest.raises(InputError, match=r"expected one of \.mp4, \.mov, \.mkv"):
        write_video(tmp_path / name, ramp_frames(2, 16, 16), fps=10)
    assert listing(tmp_path) == []


def test_missing_folder(tmp_path):
    with pytest.raises(OutputError, match="does not exist"):
        write_video(tmp_path / "no" / "such" / "x.mp4", ramp_frames(2, 16, 16), fps=10)


def test_folder_as_target(tmp_path):
    (tmp_path / "d.mp4").mkdir()
    with pytest.raises(OutputError, match="is a folder"):
        write_video(tmp_path / "d.mp4", ramp_frames(2, 16, 16), fps=10)


@pytest.mark.parametrize("size", [(321, 240), (320, 241), (0, 0), (320,), "320x240", (320.0, 240)])
def test_bad_size(tmp_path, size):
    with pytest.raises(InputError, match="size"):
        write_video(tmp_path / "x.mp4", ramp_frames(2, 16, 16), fps=10, size=size)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"preset": "warp"}, "preset 'warp'"),
        ({"crf": 52}, "crf 52"),
        ({"crf": -1}, "crf -1"),
        ({"n_frames": 0}, "n_frames 0"),
        ({"audio": np.zeros(10, np.float32)}, "sample_rate_hz"),
        ({"audio": np.zeros((10, 2), np.float32), "sample_rate_hz": 8000}, r"shape \(10, 2\)"),
        ({"audio": np.array([0.0, np.nan]), "sample_rate_hz": 8000}, "NaN"),
        ({"audio": np.zeros(10), "sample_rate_hz": 0}, "sample_rate_hz 0"),
        ({"audio": np.zeros(10), "sample_rate_hz": 22050.5}, "sample_rate_hz 22050.5"),
    ],
)
def test_bad_options(tmp_path, kwargs, match):
    with pytest.raises(InputError, match=match):
        write_video(tmp_path / "x.mp4", ramp_frames(2, 16, 16), fps=10, **kwargs)
    assert listing(tmp_path) == []


@pytest.mark.parametrize(
    "frames, match",
    [
        ([], "no frames"),
        ([np.zeros((16, 16, 3), np.float32)], r"frame 0 has dtype float32"),
        ([np.zeros((16, 16), np.uint8)], r"frame 0 .*shape \(16, 16\)"),
        ([np.zeros((16, 16, 4), np.uint8)], r"expected uint8 RGB"),
        ([np.zeros((1, 16, 3), np.uint8)], "at least 2 x 2"),
        ([np.zeros((16, 16, 3), np.uint8), np.zeros((16, 18, 3), np.uint8)], r"frame 1 has shape \(16, 18, 3\)"),
        ([np.zeros((16, 16, 3), np.uint8), "frame"], "frame 1 is a str"),
    ],
)
def test_bad_frames(tmp_path, frames, match):
    with pytest.raises(InputError, match=match):
        write_video(tmp_path / "x.mp4", iter(frames), fps=10)
    assert listing(tmp_path) == []


@pytest.mark.parametrize("n_given, n_declared", [(3, 5), (6, 5)])
def test_frame_count_must_match_n_frames(tmp_path, n_given, n_declared):
    with pytest.raises(InputError, match=f"n_frames={n_declared}"):
        write_video(tmp_path / "x.mp4", ramp_frames(n_given, 16, 16), fps=10, n_frames=n_declared)
    assert listing(tmp_path) == []


# --------------------------------------------------------------------------- #
# atomic output
# --------------------------------------------------------------------------- #
class Boom(Exception):
    pass


@pytest.mark.parametrize("exc_type", [Boom, KeyboardInterrupt])
@pytest.mark.parametrize("existing", [False, True])
def test_failing_generator_leaves_no_trace(tmp_path, exc_type, existing):
    target = tmp_path / "whats_up_doc.mp4"
    if existing:
        target.write_bytes(b"previous video")

    def frames():
        yield from ramp_frames(10, 32, 32)
        raise exc_type("renderer failed at frame 10")

    with pytest.raises(exc_type, match="frame 10"):
        write_video(target, frames(), fps=24, audio=tone(1.0), sample_rate_hz=ESPEAK_RATE_HZ)
    assert listing(tmp_path) == (["whats_up_doc.mp4"] if existing else [])
    if existing:
        assert target.read_bytes() == b"previous video"


def test_successful_write_replaces_existing_file(tmp_path):
    target = tmp_path / "v.mp4"
    target.write_bytes(b"old")
    write_video(target, ramp_frames(4, 16, 16), fps=10)
    assert listing(tmp_path) == ["v.mp4"]
    assert probe(target)["n_frames"] == 4


def test_atomic_output_temp_name_and_cleanup(tmp_path):
    target = tmp_path / "whats_up_doc.mp4"
    with atomic_output(target) as tmp:
        assert tmp.parent == tmp_path
        assert tmp.name.startswith(".whats_up_doc.mp4.tmp-") and tmp.suffix == ".mp4"
        assert tmp.exists() and not target.exists()
        tmp.write_bytes(b"data")
    assert listing(tmp_path) == ["whats_up_doc.mp4"]
    assert target.read_bytes() == b"data"
    with atomic_output(target, suffix=".bin") as tmp:
        assert tmp.suffix == ".bin"
        tmp.write_bytes(b"new")
    assert target.read_bytes() == b"new"


def test_atomic_output_file_mode_follows_umask(tmp_path):
    old = os.umask(0o027)
    try:
        with atomic_output(tmp_path / "f.wav") as tmp:
            tmp.write_bytes(b"x")
    finally:
        os.umask(old)
    assert (tmp_path / "f.wav").stat().st_mode & 0o777 == 0o640


def test_atomic_output_missing_folder(tmp_path):
    with pytest.raises(OutputError, match="folder .*does not exist"):
        with atomic_output(tmp_path / "nope" / "f.wav"):
            pass


# --------------------------------------------------------------------------- #
# memory
# --------------------------------------------------------------------------- #
def _python_peak_bytes(tmp_path: Path, n: int, *, with_audio: bool) -> int:
    audio = tone(n / 30) if with_audio else None
    tracemalloc.start()
    try:
        # Each frame is a fresh 230 kB array: keeping them would show up here.
        write_video(tmp_path / f"m{n}.mp4", ramp_frames(n, 240, 320), fps=30, preset="ultrafast",
                    audio=audio, sample_rate_hz=ESPEAK_RATE_HZ)
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


@pytest.mark.parametrize(
    "with_audio, allowed_growth_bytes",
    [
        # Measured: no growth (0.7 MB peak either way).  1.5 MB is ~6 frames.
        (False, 1.5e6),
        # The soundtrack is resampled a block at a time as it is encoded
        # (audio._Soundtrack): resampled whole, 18 s more of it and its clipped
        # copy at 48 kHz were 7 MB.  540 retained frames would add 124 MB.
        (True, 1.5e6),
    ],
)
def test_python_memory_does_not_grow_with_frame_count(tmp_path, with_audio, allowed_growth_bytes):
    small = _python_peak_bytes(tmp_path, 60, with_audio=with_audio)
    large = _python_peak_bytes(tmp_path, 600, with_audio=with_audio)
    assert large - small < allowed_growth_bytes, (small, large)


_RSS_SCRIPT = textwrap.dedent(
    """
    import resource, sys
    import numpy as np
    from synth.output.video import write_video
    n = int(sys.argv[2])
    frames = (np.full((240, 320, 3), k % 256, np.uint8) for k in range(n))
    write_video(sys.argv[1], frames, fps=30, preset="ultrafast")
    print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)  # KiB on Linux
    """
)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="ru_maxrss is in KiB only on Linux")
def test_peak_rss_does_not_grow_with_frame_count(tmp_path):
    def peak_kib(n: int) -> int:
        result = subprocess.run(
            [sys.executable, "-c", _RSS_SCRIPT, str(tmp_path / f"r{n}.mp4"), str(n)],
            capture_output=True, text=True, check=True, timeout=120,
        )
        return int(result.stdout.strip().splitlines()[-1])

    growth_mib = (peak_kib(600) - peak_kib(60)) / 1024
    # Keeping the 540 extra frames as RGB or YUV would cost 62-124 MiB.
    assert growth_mib < 24, growth_mib


# --------------------------------------------------------------------------- #
# WAV and audio reading
# --------------------------------------------------------------------------- #
def test_wav_round_trip(tmp_path):
    rng = np.random.default_rng(7)
    audio = rng.uniform(-1, 1, 5000).astype(np.float32)
    audio[:2] = (1.7, -3.0)  # clipped to full scale
    out = write_wav(tmp_path / "a.wav", audio, ESPEAK_RATE_HZ)
    meta = sf.info(str(out))
    assert (meta.subtype, meta.channels, meta.samplerate, meta.frames) == ("PCM_16", 1, ESPEAK_RATE_HZ, 5000)
    back, rate = read_audio(out)
    assert rate == ESPEAK_RATE_HZ and back.dtype == np.float32 and back.shape == (5000,)
    expected = np.clip(audio, -1, 1)
    np.testing.assert_allclose(back, expected, atol=1.5 / 32768)
    assert listing(tmp_path) == ["a.wav"]


@pytest.mark.parametrize(
    "name, audio, rate, match, error",
    [
        ("a.mp3", np.zeros(10), 8000, "expected '.wav'", InputError),
        ("a.wav", np.zeros((10, 2)), 8000, "shape", InputError),
        ("a.wav", np.zeros(10), -1, "sample_rate_hz -1", InputError),
        ("no/such/a.wav", np.zeros(10), 8000, "does not exist", OutputError),
    ],
)
def test_write_wav_errors(tmp_path, name, audio, rate, match, error):
    with pytest.raises(error, match=match):
        write_wav(tmp_path / name, audio, rate)


@pytest.mark.parametrize("ext, fmt", [(".wav", "WAV"), (".flac", "FLAC"), (".ogg", "OGG")])
def test_read_audio_downmixes_to_mono(tmp_path, ext, fmt):
    # Left = tone, right = silence: the mono mix is half the tone.
    left = tone(0.5, sample_rate_hz=44100, amp=0.8)
    stereo = np.stack([left, np.zeros_like(left)], axis=1)
    path = tmp_path / f"s{ext}"
    sf.write(str(path), stereo, 44100, format=fmt)
    mono, rate = read_audio(path)
    assert rate == 44100 and mono.ndim == 1
    assert abs(mono.size - left.size) <= 2048  # Vorbis may pad a little
    rms = np.sqrt(np.mean(mono[1000:-3000] ** 2))
    assert rms == pytest.approx(0.4 / np.sqrt(2), rel=0.05)


@pytest.mark.parametrize("target_hz", [16000, 48000, 22050])
def test_read_audio_resamples(tmp_path, target_hz):
    src = tone(0.4, sample_rate_hz=ESPEAK_RATE_HZ, freq_hz=300)
    write_wav(tmp_path / "a.wav", src, ESPEAK_RATE_HZ)
    audio, rate = read_audio(tmp_path / "a.wav", sample_rate_hz=target_hz)
    assert rate == target_hz
    assert audio.size == -(-src.size * target_hz // ESPEAK_RATE_HZ)
    spectrum = np.abs(np.fft.rfft(audio))
    assert np.fft.rfftfreq(audio.size, 1 / target_hz)[np.argmax(spectrum)] == pytest.approx(300, abs=3)


def test_read_audio_from_video_soundtrack_has_exact_length(tmp_path):
    audio = tone(0.5)
    n = video_frame_count(0.5, fps=25)
    out = write_video(tmp_path / "v.mp4", ramp_frames(n, 16, 16), fps=25, audio=audio, sample_rate_hz=ESPEAK_RATE_HZ)
    back, rate = read_audio(out, sample_rate_hz=ESPEAK_RATE_HZ)
    assert rate == ESPEAK_RATE_HZ
    # Padded to the video's 13 / 25 s, and AAC's last-frame padding is dropped.
    assert back.size == pytest.approx(n / 25 * ESPEAK_RATE_HZ, abs=2)
    assert np.max(np.abs(back[audio.size + 300 :])) < 0.01
    # Sample-aligned: a one-sample shift of this tone would leave a residual
    # of 12% of its rms; AAC's own error is far below that.
    core = slice(1024, audio.size - 1024)
    residual = np.sqrt(np.mean((back[core] - audio[core]) ** 2)) / np.sqrt(np.mean(audio[core] ** 2))
    assert residual < 0.05


def test_read_audio_errors(tmp_path):
    with pytest.raises(InputError, match="no_such.wav.*no such file"):
        read_audio(tmp_path / "no_such.wav")
    garbage = tmp_path / "noise.mp3"
    garbage.write_bytes(np.random.default_rng(1).integers(0, 256, 4000, dtype=np.uint8).tobytes())
    with pytest.raises(InputError, match="noise.mp3"):
        read_audio(garbage)
    fake_wav = tmp_path / "text.wav"
    fake_wav.write_text("not audio at all\n" * 20)
    with pytest.raises(InputError, match="text.wav"):
        read_audio(fake_wav)
    silent_video = write_video(tmp_path / "silent.mp4", ramp_frames(2, 16, 16), fps=10)
    with pytest.raises(InputError, match="silent.mp4.*no audio stream"):
        read_audio(silent_video)
    with pytest.raises(InputError, match="sample_rate_hz 0"):
        read_audio(silent_video, sample_rate_hz=0)


# --------------------------------------------------------------------------- #
# PNG frames
# --------------------------------------------------------------------------- #
def test_png_frames_round_trip(tmp_path):
    rng = np.random.default_rng(5)
    frames = [rng.integers(0, 256, (9, 13, 3), dtype=np.uint8) for _ in range(3)]
    folder = tmp_path / "frames" / "deep"
    assert write_png_frames(folder, iter(frames), start=7) == 3
    assert listing(folder) == ["frame_000007.png", "frame_000008.png", "frame_000009.png"]
    for k, frame in enumerate(frames):
        back = cv2.cvtColor(cv2.imread(str(folder / f"frame_{7 + k:06d}.png")), cv2.COLOR_BGR2RGB)
        np.testing.assert_array_equal(back, frame)  # PNG is lossless, channels not swapped


def test_png_frames_failure_keeps_finished_files_only(tmp_path):
    def frames():
        yield np.zeros((4, 4, 3), np.uint8)
        yield np.zeros((4, 4), np.uint8)

    with pytest.raises(InputError, match="frame 1"):
        write_png_frames(tmp_path, frames())
    assert listing(tmp_path) == ["frame_000000.png"]


@pytest.mark.parametrize("start", [-1, 1.5, True])
def test_png_frames_bad_start(tmp_path, start):
    with pytest.raises(InputError, match="start"):
        write_png_frames(tmp_path, [np.zeros((4, 4, 3), np.uint8)], start=start)


def test_png_frames_folder_is_a_file(tmp_path):
    (tmp_path / "f").write_text("x")
    with pytest.raises(OutputError, match="cannot create folder"):
        write_png_frames(tmp_path / "f", [np.zeros((4, 4, 3), np.uint8)])


# --------------------------------------------------------------------------- #
# pure helpers (properties)
# --------------------------------------------------------------------------- #
@settings(max_examples=200, deadline=None)
@given(
    duration_s=st.floats(min_value=0.001, max_value=600, allow_nan=False),
    fps=st.sampled_from([1, 12, 24, 25, 30, 50, 60, 240, Fraction(30000, 1001), Fraction(24000, 1001)]),
)
def test_video_frame_count_covers_duration(duration_s, fps):
    n = video_frame_count(duration_s, fps=fps)
    assert n / fps >= duration_s - 1e-9  # the picture lasts at least as long as the sound
    assert (n - 1) / fps < duration_s  # and no frame is wasted


@settings(max_examples=50, deadline=None)
@given(
    n=st.integers(min_value=0, max_value=3000),
    rates=st.sampled_from([(22050, 48000), (44100, 48000), (48000, 16000), (16000, 16000), (8000, 11025)]),
)
def test_resample_audio_length(n, rates):
    src, dst = rates
    out = resample_audio(np.zeros(n, np.float32), from_hz=src, to_hz=dst)
    assert out.dtype == np.float32
    assert out.size == -(-n * dst // src)


@pytest.mark.parametrize("from_hz", [22050, 16000, 44100, 48000, 11025])
@pytest.mark.parametrize("n, block", [(0, 1000), (7, 1000), (30011, 1000), (30011, 4096), (200003, 1 << 19)])
def test_soundtrack_resampled_in_blocks_is_the_whole_signal_resampled(from_hz, n, block, monkeypatch):
    """Read in random chunk sizes across block boundaries: every sample is the one of
    resample_audio of the whole signal, clipped, bit for bit, and silence after its end."""
    from synth.output.audio import _Soundtrack

    rng = np.random.default_rng(n + from_hz)
    x = rng.normal(0.0, 0.6, n).astype(np.float32)      # some samples beyond [-1, 1]
    want = np.clip(resample_audio(x, from_hz=from_hz, to_hz=48000), -1.0, 1.0)
    monkeypatch.setattr(_Soundtrack, "_BLOCK_SAMPLES", block)
    track = _Soundtrack(x, from_hz=from_hz, to_hz=48000)
    assert track.size == want.size
    chunks, pos = [], 0
    while pos < want.size + 2500:
        step = int(rng.integers(1, 2500))
        chunks.append(track.take(pos, pos + step))
        pos += step
    got = np.concatenate(chunks)
    np.testing.assert_array_equal(got[: want.size], want)
    assert not got[want.size:].any()


def test_odd_frame_is_cropped_not_scaled(tmp_path):
    # A red last column and bottom row must vanish entirely: scaling 65x33 to
    # 64x32 would smear them into the picture's edge.
    frame = np.full((33, 65, 3), 128, np.uint8)
    frame[-1, :] = frame[:, -1] = (255, 0, 0)
    frame[:8, :8] = (0, 0, 255)  # a blue corner, kept in place by a crop
    out = write_video(tmp_path / "odd.mp4", itertools.repeat(frame, 2), fps=10, crf=0)
    with av.open(str(out)) as c:
        decoded = next(c.decode(video=0)).to_ndarray(format="rgb24").astype(int)
    assert decoded.shape == (32, 64, 3)
    np.testing.assert_allclose(decoded[12:, 12:], 128, atol=4)  # includes the last row and column
    np.testing.assert_allclose(decoded[2:6, 2:6], np.broadcast_to((0, 0, 255), (4, 4, 3)), atol=8)


def test_long_audio_is_kept_whole_and_warned_about(tmp_path, caplog):
    with caplog.at_level("WARNING", logger="synth.output.video"):
        out = write_video(tmp_path / "long.mp4", ramp_frames(6, 16, 16), fps=30, audio=tone(1.0),
                          sample_rate_hz=ESPEAK_RATE_HZ)
    assert "audio lasts 1.000 s but the video only 0.200 s" in caplog.text
    info = probe(out)
    assert info["n_frames"] == 6
    assert info["audio_meta_s"] == pytest.approx(1.0, abs=1e-3)
