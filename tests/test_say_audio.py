"""``say --audio REC [TEXT]``: a recording decoded as a stream (synth.output.audio.iter_audio), muxed
as it is (synth.output.video's audio_file: its channels, its rate where AAC allows it), and the
command end to end on GRID s1 fitting utterances (with and without text, an MP3 / M4A made here,
the failures: one line, exit code 2, nothing written)."""
from __future__ import annotations

import csv
import itertools
import tracemalloc
from pathlib import Path

import av
import numpy as np
import pytest
import soundfile as sf

import cli
from synth.core.errors import InputError
from synth.output.audio import audio_info, iter_audio, read_audio, resample_audio
from synth.output.video import aac_sample_rate_hz, video_frame_count, write_video

from shared_data import GRID_DIR, needs_shared

#: A GRID s1 fitting utterance (data/grid_s1/split.yaml) and its transcript (index.csv).
UTTERANCE, TRANSCRIPT = "bbal6n", "bin blue at l six now"
GRID_AUDIO = GRID_DIR / "audio" / f"{UTTERANCE}.flac"
#: Fast rendering: a small picture at a low frame rate.
FAST = ["--fps", "25", "--size", "128x150", "--quality", "draft", "-q"]


def stereo_tone(duration_s: float, rate: int) -> np.ndarray:
    """(n, 2): a 300 Hz tone left, the same at half amplitude and 500 Hz right."""
    t = np.arange(round(duration_s * rate)) / rate
    return np.stack([0.4 * np.sin(2 * np.pi * 300 * t), 0.2 * np.sin(2 * np.pi * 500 * t)], 1).astype(np.float32)


def encode_audio(path: Path, samples: np.ndarray, rate: int) -> Path:
    """Write (n, channels) float samples with PyAV, the codec by extension (.mp3 MP3, .m4a AAC)."""
    codec = {".mp3": "libmp3lame", ".m4a": "aac"}[path.suffix]
    layout = {1: "mono", 2: "stereo"}[samples.shape[1]]
    with av.open(str(path), "w") as container:
        stream = container.add_stream(codec, rate=rate)
        stream.layout = layout
        resampler = av.AudioResampler(format=stream.codec_context.format.name, layout=layout, rate=rate)
        for start in range(0, len(samples), 4096):
            frame = av.AudioFrame.from_ndarray(np.ascontiguousarray(samples[start:start + 4096].T), format="fltp",
                                               layout=layout)
            frame.sample_rate, frame.pts = rate, start
            for converted in resampler.resample(frame):
                container.mux(stream.encode(converted))
        for converted in resampler.resample(None):
            container.mux(stream.encode(converted))
        container.mux(stream.encode(None))
    return path


def audio_stream(path: Path) -> dict:
    """The audio stream of a video file: rate, channels, decoded seconds, RMS per channel; and the
    video stream's seconds (frames / fps)."""
    with av.open(str(path)) as c:
        info = {"has_audio": bool(c.streams.audio)}
        frames = sum(1 for _ in c.decode(video=0))
        info["video_s"] = frames / float(c.streams.video[0].average_rate)
    if info["has_audio"]:
        with av.open(str(path)) as c:
            a = c.streams.audio[0]
            info["rate"], info["channels"] = a.codec_context.sample_rate, a.codec_context.channels
            pcm = np.concatenate([f.to_ndarray() for f in c.decode(a)], axis=1)   # fltp: (channels, n)
            info["audio_s"] = pcm.shape[1] / info["rate"]
            info["rms"] = np.sqrt((pcm ** 2).mean(axis=1))
    return info


# --------------------------------------------------------------------------- #
# iter_audio / audio_info
# --------------------------------------------------------------------------- #
@pytest.fixture(scope="module")
def recordings(tmp_path_factory) -> dict[str, Path]:
    """The same 3.1 s stereo 44.1 kHz tone as WAV, MP3 and M4A."""
    folder = tmp_path_factory.mktemp("recordings")
    x = stereo_tone(3.1, 44100)
    wav = folder / "tone.wav"
    sf.write(str(wav), x, 44100, subtype="FLOAT")
    return {"wav": wav, "mp3": encode_audio(folder / "tone.mp3", x, 44100),
            "m4a": encode_audio(folder / "tone.m4a", x, 44100)}


@pytest.mark.parametrize("kind", ["wav", "mp3", "m4a"])
@pytest.mark.parametrize("block_s", [0.37, 10.0])
def test_iter_audio_is_the_whole_file_in_blocks(recordings, kind, block_s, monkeypatch):
    """Its channels at its rate, as many samples as audio_info counts, whose mean is read_audio's;
    resampled to 16 kHz mono, bit for bit read_audio resampled whole, clipped (with resampling
    blocks of 3000 samples, so that many block boundaries are crossed)."""
    from synth.output.audio import _Soundtrack
    monkeypatch.setattr(_Soundtrack, "_BLOCK_SAMPLES", 3000)
    path = recordings[kind]
    info = audio_info(path)
    assert (info.sample_rate_hz, info.channels, info.layout) == (44100, 2, "stereo")
    assert abs(info.duration_s - 3.1) < 0.06          # codec delay / padding, a frame at most
    blocks = list(iter_audio(path, block_s=block_s))
    assert all(b.shape == (round(block_s * 44100), 2) for b in blocks[:-1]) and blocks[-1].shape[1] == 2
    native = np.concatenate(blocks)
    assert native.shape == (info.n_samples, 2)
    whole, rate = read_audio(path)
    assert rate == 44100
    np.testing.assert_array_equal(native.mean(axis=1, dtype=np.float32), whole)
    mono16 = np.concatenate(list(iter_audio(path, sample_rate_hz=16000, mono=True, block_s=block_s)))
    np.testing.assert_array_equal(mono16, np.clip(resample_audio(whole, from_hz=44100, to_hz=16000), -1, 1))
    # the channels stay apart: right is half the left's amplitude
    rms = np.sqrt((native[4410:-4410] ** 2).mean(axis=0))
    assert rms[1] / rms[0] == pytest.approx(0.5, abs=0.02)


def test_iter_audio_memory_is_flat_in_length(tmp_path):
    """Decoding and resampling a 60 s stereo recording a second at a time holds a few blocks, not
    the 21 MB of its float samples."""
    x = stereo_tone(60.0, 44100)
    path = tmp_path / "long.wav"
    sf.write(str(path), x, 44100, subtype="PCM_16")
    del x
    tracemalloc.start()
    try:
        n = sum(b.shape[0] for b in iter_audio(path, sample_rate_hz=48000, block_s=1.0))
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert n == 60 * 48000
    assert peak < 6e6, f"peak {peak / 1e6:.1f} MB"


@pytest.mark.parametrize("content", [b"", b"not audio at all" * 100, b"RIFF\x00\x00\x00\x00WAVEjunk"])
@pytest.mark.parametrize("name", ["take.wav", "take.mp3"])
def test_unreadable_audio_is_an_input_error_naming_the_file(tmp_path, name, content):
    path = tmp_path / name
    path.write_bytes(content)
    for call in (lambda: audio_info(path), lambda: iter_audio(path), lambda: iter_audio(tmp_path / "none.wav")):
        with pytest.raises(InputError, match=r"cannot read audio '.*(take|none)\.(wav|mp3)'"):
            call()


def test_unreadable_audio_says_why_once_without_ffmpegs_errno(tmp_path):
    path = tmp_path / "take.wav"
    path.write_bytes(b"garbage" * 50)
    with pytest.raises(InputError) as err:
        audio_info(path)
    assert str(err.value) == (f"cannot read audio {str(path)!r}: Invalid data found when processing input; "
                              "expected an audio file (WAV, FLAC, MP3, M4A, Ogg, ...)")


@pytest.mark.parametrize("bad", [0, -1.0, float("nan"), float("inf"), "1"])
def test_iter_audio_refuses_a_bad_block_length(recordings, bad):
    with pytest.raises(InputError, match="block_s"):
        iter_audio(recordings["wav"], block_s=bad)


# --------------------------------------------------------------------------- #
# muxing a file
# --------------------------------------------------------------------------- #
@pytest.mark.parametrize("rate, expected", [(44100, 44100), (48000, 48000), (16000, 16000), (7350, 7350),
                                            (22000, 22050), (44101, 48000), (6000, 7350), (192000, 96000)])
def test_aac_rate_is_the_file_rate_or_the_nearest_aac_rate_above(rate, expected):
    assert aac_sample_rate_hz(rate) == expected


@pytest.mark.parametrize("kind", ["mp3", "m4a"])
def test_video_muxes_the_recording_with_its_channels_and_rate(recordings, tmp_path, kind):
    path = recordings[kind]
    info = audio_info(path)
    n = video_frame_count(info.duration_s, fps=25)
    out = write_video(tmp_path / "v.mp4", itertools.repeat(np.zeros((32, 32, 3), np.uint8), n), fps=25, n_frames=n,
                      audio_file=path, preset="ultrafast")
    got = audio_stream(out)
    assert (got["rate"], got["channels"]) == (44100, 2)
    assert abs(got["video_s"] - info.duration_s) <= 1 / 25
    assert abs(got["audio_s"] - got["video_s"]) <= 1024 / 44100 + 1 / 25
    assert got["rms"][1] / got["rms"][0] == pytest.approx(0.5, abs=0.03)


def test_muxing_a_long_recording_holds_a_few_blocks(tmp_path):
    """A 60 s stereo 44.1 kHz recording (21 MB as float samples) muxed at 1 fps: the soundtrack is
    decoded as it is encoded."""
    path = tmp_path / "long.wav"
    sf.write(str(path), stereo_tone(60.0, 44100), 44100, subtype="PCM_16")
    audio_info(path)
    tracemalloc.start()
    try:
        write_video(tmp_path / "v.mp4", itertools.repeat(np.zeros((16, 16, 3), np.uint8), 60), fps=1, n_frames=60,
                    audio_file=path, preset="ultrafast")
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 6e6, f"peak {peak / 1e6:.1f} MB"
    assert audio_stream(tmp_path / "v.mp4")["channels"] == 2


def test_video_muxes_an_odd_rate_at_the_nearest_aac_rate_above(tmp_path):
    """22 kHz, 3 channels: AAC has no 22000, so 22050; the three channels are kept."""
    t = np.arange(2 * 22000) / 22000
    x = np.stack([a * np.sin(2 * np.pi * 300 * t) for a in (0.4, 0.2, 0.1)], 1).astype(np.float32)
    sf.write(str(tmp_path / "odd.wav"), x, 22000)
    n = video_frame_count(2.0, fps=10)
    out = write_video(tmp_path / "v.mp4", itertools.repeat(np.zeros((32, 32, 3), np.uint8), n), fps=10, n_frames=n,
                      audio_file=tmp_path / "odd.wav", preset="ultrafast")
    got = audio_stream(out)
    assert (got["rate"], got["channels"]) == (22050, 3)
    np.testing.assert_allclose(got["rms"] / got["rms"][0], [1.0, 0.5, 0.25], atol=0.03)


# --------------------------------------------------------------------------- #
# say --audio: the command line
# --------------------------------------------------------------------------- #
def _fail_one_line(capfd, argv, tmp_path, *, match: str) -> str:
    """Run say; expect exit 2, one line on stderr containing ``match``, and no new file in tmp_path."""
    before = set(tmp_path.iterdir())
    try:
        code = cli.say_main(argv)
    except SystemExit as exc:     # a parser error
        code = exc.code
    err = capfd.readouterr().err     # the file descriptor: PocketSphinx's C log would show there
    assert code == 2, err
    assert err.count("\n") == 1 and err.startswith("say: error: "), err
    assert match in err, err
    assert set(tmp_path.iterdir()) == before
    return err


@pytest.mark.parametrize("extra, match", [
    (["--phonemes", "HH AH0 L OW1"], "--phonemes is for espeak-ng"),
    (["--rate", "200"], "--rate is for espeak-ng"),
    (["--voice", "en-gb"], "--voice is for espeak-ng"),
    (["hello", "-f", "words.txt"], "not both"),
])
def test_options_that_mean_nothing_with_a_recording_say_why(tmp_path, capfd, recordings, extra, match):
    _fail_one_line(capfd, ["--audio", str(recordings["wav"]), *extra, "-o", str(tmp_path / "o.mp4"), "-q"],
                   tmp_path, match=match)


@pytest.mark.parametrize("outputs", [["-o", "o.wav"], ["-o", "o.mp4", "--wav", "o.wav"]])
def test_the_audio_alone_means_nothing_with_a_recording(tmp_path, capfd, recordings, outputs, monkeypatch):
    monkeypatch.chdir(tmp_path)
    _fail_one_line(capfd, ["--audio", str(recordings["wav"]), "hello", *outputs, "-q"], tmp_path,
                   match="the audio alone means nothing with a recording")


def test_allow_partial_goes_with_a_recording(tmp_path, capfd):
    _fail_one_line(capfd, ["hello", "--allow-partial", "-o", str(tmp_path / "o.mp4")], tmp_path,
                   match="--allow-partial goes with --audio")


def test_an_output_that_is_the_recording_is_refused(tmp_path, capfd, recordings):
    _fail_one_line(capfd, ["--audio", str(recordings["m4a"]), "-o", str(recordings["m4a"]), "-q"],
                   recordings["m4a"].parent, match="is the recording itself")


@pytest.mark.parametrize("content", [b"", b"garbage" * 50])
def test_an_unreadable_recording_fails_in_one_line(tmp_path, capfd, content):
    (tmp_path / "take.wav").write_bytes(content)
    _fail_one_line(capfd, ["--audio", str(tmp_path / "take.wav"), "hello", "-o", str(tmp_path / "o.mp4"), "-q"],
                   tmp_path, match=f"cannot read audio '{tmp_path / 'take.wav'}'")


def test_a_silent_recording_fails_in_one_line(tmp_path, capfd):
    sf.write(str(tmp_path / "silence.wav"), np.zeros(3 * 16000, np.float32), 16000)
    for text in (["hello"], []):
        _fail_one_line(capfd, ["--audio", str(tmp_path / "silence.wav"), *text, "-o", str(tmp_path / "o.mp4"),
                                *FAST], tmp_path, match="no speech")


@needs_shared(f"grid_s1/audio/{UTTERANCE}.flac")
def test_a_transcript_that_does_not_fit_fails_in_one_line(tmp_path, capfd):
    wrong = "the quick brown fox jumps over the lazy dog and then sleeps for a very long time indeed"
    _fail_one_line(capfd, ["--audio", str(GRID_AUDIO), wrong, "-o", str(tmp_path / "o.mp4"), *FAST], tmp_path,
                   match="transcript does not fit")


def _bilabial_apertures(track: Path) -> tuple[float, float]:
    """(the smallest inner aperture over the frames heard as P, B or M; the largest over vowels), mm."""
    rows = list(csv.DictReader(track.open()))
    ap = {r["frame"]: float(r["upper_inner_y_mm"]) - float(r["lower_inner_y_mm"]) for r in rows}
    bilabial = [ap[r["frame"]] for r in rows if r["phoneme"] in ("P", "B", "M")]
    vowels = [ap[r["frame"]] for r in rows if r["phoneme"] in ("IH", "UW", "AE", "AW", "EH")]
    assert bilabial and vowels
    return min(bilabial), max(vowels)


@needs_shared(f"grid_s1/audio/{UTTERANCE}.flac")
@pytest.mark.parametrize("with_text", [True, False], ids=["aligned", "recognised"])
def test_say_audio_lip_syncs_a_grid_utterance(tmp_path, monkeypatch, with_text):
    """The video lasts as long as the recording and carries it (16 kHz mono, as recorded); a frame
    of a bilabial is closed while the vowels open; the output is named after the text, else REC."""
    monkeypatch.chdir(tmp_path)
    text = [TRANSCRIPT] if with_text else []
    assert cli.say_main(["--audio", str(GRID_AUDIO), *text, "--track", "t.csv", *FAST]) == 0
    out = tmp_path / ("bin_blue_at_l_six_now.mp4" if with_text else f"{UTTERANCE}.mp4")
    got = audio_stream(out)
    duration = audio_info(GRID_AUDIO).duration_s
    assert (got["rate"], got["channels"]) == (16000, 1)
    assert abs(got["video_s"] - duration) <= 1 / 25
    assert abs(got["audio_s"] - duration) <= 1024 / 16000 + 1 / 25
    closed, opened = _bilabial_apertures(tmp_path / "t.csv")
    assert closed <= 0.3 < 1.0 < opened


@needs_shared(f"grid_s1/audio/{UTTERANCE}.flac")
@pytest.mark.parametrize("kind", ["mp3", "m4a"])
def test_say_audio_keeps_a_stereo_44k_recording_as_it_is(tmp_path, kind):
    """The GRID take upsampled to 44.1 kHz stereo and compressed: the video carries 2 channels at
    44.1 kHz, as long as the recording; --no-audio keeps the timing and drops the sound."""
    x, rate = read_audio(GRID_AUDIO)
    up = resample_audio(x, from_hz=rate, to_hz=44100)
    rec = encode_audio(tmp_path / f"take.{kind}", np.stack([up, 0.5 * up], 1), 44100)
    duration = audio_info(rec).duration_s
    assert cli.say_main(["--audio", str(rec), TRANSCRIPT, "-o", str(tmp_path / "a.mp4"), *FAST]) == 0
    got = audio_stream(tmp_path / "a.mp4")
    assert (got["rate"], got["channels"]) == (44100, 2)
    assert abs(got["video_s"] - duration) <= 1 / 25
    assert got["rms"][1] / got["rms"][0] == pytest.approx(0.5, abs=0.03)
    if kind == "mp3":
        assert cli.say_main(["--audio", str(rec), TRANSCRIPT, "-o", str(tmp_path / "b.mp4"), "--no-audio",
                             *FAST]) == 0
        silent = audio_stream(tmp_path / "b.mp4")
        assert not silent["has_audio"] and abs(silent["video_s"] - duration) <= 1 / 25


def test_say_audio_hands_the_aligner_the_recording_at_16k_mono_and_allow_partial(tmp_path, recordings,
                                                                                  monkeypatch):
    """The wiring, the aligner replaced: blocks() gives fresh 16 kHz mono streams of the whole
    recording, the text (from -f FILE) and --allow-partial pass through, and the video lasts as
    long as the recording."""
    from synth.core.timeline import Phone, Timeline
    from synth.speech import recognize
    seen = {}

    def fake_align_stream(blocks, *, duration_s, text, allow_partial, progress):
        seen.update(text=text, allow_partial=allow_partial, duration_s=duration_s,
                    passes=[np.concatenate(list(blocks())) for _ in range(2)])
        return Timeline((Phone("sil", 0.0, 1.0), Phone("M", 1.0, 1.4), Phone("AA", 1.4, 3.1, stress=1)))

    monkeypatch.setattr(recognize, "align_stream", fake_align_stream)
    (tmp_path / "words.txt").write_text("ma\n")
    assert cli.say_main(["--audio", str(recordings["m4a"]), "-f", str(tmp_path / "words.txt"), "--allow-partial",
                         "-o", str(tmp_path / "o.mp4"), *FAST]) == 0
    whole, rate = read_audio(recordings["m4a"])
    want = np.clip(resample_audio(whole, from_hz=rate, to_hz=16000), -1, 1)
    assert seen["text"] == "ma\n" and seen["allow_partial"] is True
    assert seen["duration_s"] == audio_info(recordings["m4a"]).duration_s
    for samples in seen["passes"]:
        np.testing.assert_array_equal(samples, want)
    assert abs(audio_stream(tmp_path / "o.mp4")["video_s"] - seen["duration_s"]) <= 1 / 25


def test_one_table_of_channel_layouts_serves_reading_and_the_aac_track():
    from synth.output import aac, audio, video
    assert aac.CHANNEL_LAYOUTS is audio.CHANNEL_LAYOUTS is video.CHANNEL_LAYOUTS
    assert not hasattr(aac, "AAC_LAYOUTS")
    assert audio.CHANNEL_LAYOUTS[aac.AAC_MAX_CHANNELS] == "7.1"
