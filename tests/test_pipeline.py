"""End to end: ``say "what's up doc"`` through the library and the command line."""
from __future__ import annotations

import csv
import dataclasses
import subprocess
import sys
from pathlib import Path

import av
import numpy as np
import pytest
import yaml

import cli
from synth import pipeline
from synth.core.landmarks import POINT_NAMES
from synth.articulation.visemes import PHONEMES

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def doc_run(tmp_path_factory):
    """One real run of the README's command, with a track and frames."""
    folder = tmp_path_factory.mktemp("doc")
    track = folder / "whats_up_doc.csv"
    code = cli.say_main(["what's up doc", "-o", str(folder / "whats_up_doc.mp4"), "--track", str(track), "-q"])
    assert code == 0
    rows = list(csv.DictReader(track.open()))
    return folder / "whats_up_doc.mp4", rows


def _aperture(row):
    return float(row["upper_inner_y_mm"]) - float(row["lower_inner_y_mm"])


def test_video_streams(doc_run):
    video, _ = doc_run
    with av.open(str(video)) as c:
        v, a = c.streams.video[0], c.streams.audio[0]
        assert v.codec_context.name == "h264" and v.codec_context.pix_fmt == "yuv420p"
        assert v.average_rate == 30
        assert a.codec_context.name == "aac" and a.rate == 48000
        assert v.start_time == 0 and a.start_time == 0
        dv = float(v.duration * v.time_base)
        da = float(a.duration * a.time_base)
        assert abs(dv - da) <= 1024 / 48000 + 1 / 30


def test_track_has_one_row_per_frame(doc_run):
    video, rows = doc_run
    with av.open(str(video)) as c:
        n = sum(1 for _ in c.decode(video=0))
    assert len(rows) == n
    assert [int(r["frame"]) for r in rows] == list(range(n))
    assert all(abs(float(r["time_s"]) - int(r["frame"]) / 30) < 1e-6 for r in rows)
    header = list(rows[0])
    for p in POINT_NAMES:
        for suffix in ("x_mm", "y_mm", "x_px", "y_px"):
            assert f"{p}_{suffix}" in header
    assert "u_risorius" in header and "u_jaw_mm" in header


def test_lips_close_on_p_and_open_on_doc(doc_run):
    _, rows = doc_run
    p_rows = [r for r in rows if r["phoneme"] == "P"]
    aa_rows = [r for r in rows if r["phoneme"] == "AA"]
    assert p_rows and aa_rows
    assert min(_aperture(r) for r in p_rows) <= 0.5
    assert max(_aperture(r) for r in aa_rows) >= 8.0


def test_track_pixels_follow_the_face(doc_run):
    _, rows = doc_run
    r = rows[0]
    width_px = float(r["corner_right_x_px"]) - float(r["corner_left_x_px"])
    face = yaml.safe_load((REPO / "synth" / "model_data" / "grace_hopper_points.yaml").read_text())
    expected = float(np.hypot(*np.subtract(face["corner_right"], face["corner_left"])))
    assert abs(width_px - expected) < 0.5


@pytest.mark.parametrize("text,expected", [
    ("what's up doc", "whats_up_doc.mp4"), ("Hello, World!", "hello_world.mp4"), ("???", "speech.mp4"),
])
def test_default_output_name(text, expected):
    assert pipeline.default_output_name(text) == expected


def _run_cli(args, cwd):
    return subprocess.run([sys.executable, str(REPO / "cli.py"), *args], cwd=cwd, capture_output=True,
                          text=True, timeout=120)


@pytest.mark.parametrize("args,message", [
    (["", "-q"], "empty"),
    (["   ", "-q"], "empty"),
    (["-f", "missing.txt"], "cannot read text file"),
    (["hello", "-o", "out.avi"], "extension"),
    (["hello", "-o", "nowhere/out.mp4"], "does not exist"),
    (["hello", "--fps", "0"], "out of range"),
    (["hello", "--fps", "fast"], "not a number"),
    (["hello", "--rate", "5"], "out of range"),
    (["hello", "--size", "641x480"], "even"),
    (["hello", "--quality", "superb"], "quality"),
    (["hello", "--face", "notaface.jpg", "--face-points", "points.yaml"], "not a readable image"),
    (["hello", "--face", "face.jpg", "--face-points", "missing_point.yaml"], "upper_inner"),
    (["hello", "--voice", "klingon"], "klingon"),
    (["\u2603\u2603"], "speakable"),
    (["hello", "--track", "t.txt"], "extension"),
    (["hello", "--size", "16x16"], "expected at least 40x48"),
    (["hello", "--size", "38x46"], "expected at least 40x48"),
    (["hello", "--timing-format", "lab"], "--timing FILE"),
    (["hello", "--tier", "phones"], "--timing FILE"),
    (["hello", "--alphabet", "ipa"], "--timing FILE"),
    (["hello", "--frames", "full"], "not empty"),
    (["hello", "-o", "hello.wav", "--frames", "new"], "need a video output"),
    (["--timing", "t.lab", "--wav", "t.wav"], "no audio"),
    (["--timing", "t.lab", "-o", "t.wav"], "no audio"),
])
def test_bad_input_is_one_line_exit_2_and_writes_nothing(tmp_path, args, message):
    (tmp_path / "notaface.jpg").write_text("not an image")
    import cv2
    cv2.imwrite(str(tmp_path / "face.jpg"), np.full((64, 64, 3), 128, np.uint8))
    points = {"corner_left": [10, 40], "corner_right": [50, 40], "upper_outer": [30, 35], "lower_outer": [30, 46],
              "lower_inner": [30, 40], "chin": [30, 60]}
    (tmp_path / "missing_point.yaml").write_text(yaml.safe_dump(points))
    (tmp_path / "points.yaml").write_text(yaml.safe_dump({**points, "upper_inner": [30, 40]}))
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "mine.png").write_bytes(b"mine")
    (tmp_path / "t.lab").write_text("0.0 0.1 sil\n0.1 0.3 P\n0.3 0.5 AA\n")
    before = set(tmp_path.rglob("*"))
    proc = _run_cli(args, tmp_path)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr
    assert message in lines[0]
    assert set(tmp_path.rglob("*")) == before


# (say's arguments, what the run animates: Options fields, and "words", "phones", "output")
OPTION_CASES = [
    (["hi"], {"words": ["hi"], "output": "hi.mp4"}),  # every Options field at its default
    (["hi", "--rate", "230"], {"rate_wpm": 230.0}),
    (["hi", "--voice", "en-gb"], {"voice": "en-gb"}),
    (["--phonemes", "HH AY1"], {"phones": ["HH", "AY"], "output": "hh_ay1.mp4"}),
    (["-f", "words.txt"], {"words": ["hi", "there"], "output": "words.mp4"}),
    (["hi", "--fps", "24"], {"fps": 24.0}),
    (["hi", "--no-audio"], {"audio": False}),
    (["hi", "--wav", "hi.wav"], {"wav": "hi.wav"}),
    (["hi", "--frames", "frames"], {"frames_dir": "frames"}),
    (["hi", "--track", "hi.json"], {"track": "hi.json"}),
    (["hi", "--size", "320x240"], {"size": (320, 240)}),
    (["hi", "--quality", "high"], {"quality": "high"}),
    (["hi", "--face", "face.jpg", "--face-points", "face.yaml"], {"face_image": "face.jpg", "face_points": "face.yaml"}),
    (["hi", "-o", "elsewhere.mp4"], {"output": "elsewhere.mp4"}),
]


@pytest.mark.parametrize("argv, expected", OPTION_CASES, ids=[" ".join(a) for a, _ in OPTION_CASES])
def test_each_option_reaches_the_animation(tmp_path, monkeypatch, argv, expected):
    """Every option of say lands in the run as what it says, and nothing else changes:
    ``animate`` (what every say run calls once its timeline is made) is replaced by a spy."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "words.txt").write_text("hi there\n")
    import shutil  # a real face (the packaged one), since the face is read before any work
    shutil.copy(REPO / "synth" / "model_data" / "grace_hopper.jpg", tmp_path / "face.jpg")
    shutil.copy(REPO / "synth" / "model_data" / "grace_hopper_points.yaml", tmp_path / "face.yaml")
    seen = []

    def spy(timeline, output, *, options=pipeline.Options(), scene=None, progress=None):
        seen.append((timeline, output, options))
        return pipeline.Result(Path(output), timeline.duration_s, 0, timeline)

    monkeypatch.setattr(pipeline, "animate", spy)
    assert cli.say_main([*argv, "-q"]) == 0
    (timeline, output, options), = seen
    fields = {k: v for k, v in expected.items() if k not in ("words", "phones", "output")}
    assert options == dataclasses.replace(pipeline.Options(), **fields)
    assert str(output) == expected.get("output", "hi.mp4")
    if "words" in expected:
        assert list(dict.fromkeys(p.word for p in timeline.phones if p.word)) == expected["words"]
    if "phones" in expected:
        assert [p.phoneme for p in timeline.phones if p.phoneme != "sil"] == expected["phones"]


def test_output_options_shape_what_is_written(tmp_path):
    """One real run: the size, frame rate, --no-audio, --wav, --frames and --track all show in
    the files (the frame count, the streams, the PNGs and the track agree)."""
    out, wav, frames, track = tmp_path / "o.mp4", tmp_path / "o.wav", tmp_path / "frames", tmp_path / "o.csv"
    assert cli.say_main(["up", "-o", str(out), "--fps", "10", "--size", "160x120", "--no-audio", "--wav", str(wav),
                         "--frames", str(frames), "--track", str(track), "--quality", "draft", "-q"]) == 0
    with av.open(str(out)) as c:
        assert not c.streams.audio
        v = c.streams.video[0]
        assert (v.codec_context.width, v.codec_context.height) == (160, 120) and v.average_rate == 10
        n = sum(1 for _ in c.decode(video=0))
    pngs = sorted(frames.glob("*.png"))
    assert [p.name for p in pngs] == [f"frame_{k:06d}.png" for k in range(n)]
    import cv2
    assert cv2.imread(str(pngs[0])).shape == (120, 160, 3)
    rows = list(csv.DictReader(track.open()))
    assert [int(r["frame"]) for r in rows] == list(range(n))
    import soundfile as sf
    info = sf.info(str(wav))
    assert abs(info.frames / info.samplerate - n / 10) < 1 / 10  # the frames cover the audio


def test_phoneme_input_and_wav_output(tmp_path):
    out = tmp_path / "doc.wav"
    res = pipeline.say(phonemes="W AH1 T S  AH1 P  D AA1 K", output=out)
    assert out.exists() and res.duration_s > 0.5
    assert [p.phoneme for p in res.timeline.phones if p.phoneme != "sil"] == \
        ["W", "AH", "T", "S", "AH", "P", "D", "AA", "K"]


def test_existing_output_is_replaced(tmp_path):
    out = tmp_path / "x.mp4"
    out.write_bytes(b"old")
    pipeline.say("up", output=out, options=pipeline.Options(fps=10))
    assert out.read_bytes()[:3] != b"old" and out.stat().st_size > 1000


def test_every_viseme_keeps_cells_oriented():
    """No fold-over: every deformed surface cell keeps its orientation at every viseme."""
    from synth.model.equilibrium import equilibrium

    scene = pipeline.build_scene()
    net = scene.net
    for ph in PHONEMES:
        X = equilibrium(net, scene.visemes.vector(ph))
        signs = scene.renderer.cell_orientations(net.lattice.points(X))
        assert np.all(signs > 0), f"{ph}: {np.sum(signs <= 0)} cells folded"


def test_exports_from_say(tmp_path):
    """The cues say what the mouth does when it does it: the P's closure is Rhubarb's A, held
    within a frame of the P, the open vowels are open shapes at their middles (AA wide open,
    D; the first AH open, C), and the silences are idle (X)."""
    from synth import formats

    cues, weights, phones = tmp_path / "doc.tsv", tmp_path / "doc.csv", tmp_path / "doc.json"
    code = cli.say_main(["what's up doc", "-o", str(tmp_path / "doc.mp4"), "--export-cues", str(cues),
                         "--export-visemes", str(weights), "--export-timeline", str(phones), "-q"])
    assert code == 0
    starts, shapes = zip(*((float(t), shape) for t, shape in (line.split("\t") for line in cues.read_text().split("\n")
                                                                if line)))
    spoken = formats.read_timing(phones).phones
    assert starts[0] == 0.0 and starts[-1] == pytest.approx(spoken[-1].end_s, abs=1e-3)

    def shape_at(t):
        return shapes[int(np.searchsorted(starts, t, side="right")) - 1]

    def middle(phoneme, nth=0):
        p = [p for p in spoken if p.phoneme == phoneme][nth]
        return (p.start_s + p.end_s) / 2

    frame = 1 / 30
    p = next(p for p in spoken if p.phoneme == "P")
    closed = [k for k, shape in enumerate(shapes) if shape == "A"]
    assert len(closed) == 1  # one closure, the P's: measured 0.533-0.633 s for the P's 0.528-0.637 s
    k = closed[0]
    assert p.start_s - 1e-3 <= starts[k] <= p.start_s + frame and p.end_s - frame <= starts[k + 1] <= p.end_s + frame
    assert shape_at(middle("AA")) == "D" and shape_at(middle("AH")) == "C"
    assert shape_at(0.0) == "X" and shape_at(spoken[-1].end_s - frame) == "X"
    # The whole sequence as measured, so that any change in what the cues say shows here: the
    # second AH ("up", 150 ms before the P) stays B (under 6 mm open), the W never looks puckered
    # (F) between silence and AH, and the K is entered from AA's C.
    assert shapes[:-1] == tuple("XBCBABCDCBX")
    back = formats.read_timing(cues, fmt="rhubarb")
    assert back.phones[0].start_s == 0.0
    rows = list(csv.DictReader(weights.open()))
    assert list(rows[0])[:3] == ["frame", "time_s", "sil"]
    for r in rows:
        assert abs(sum(float(v) for k, v in r.items() if k not in ("frame", "time_s")) - 1.0) < 1e-5  # 6 decimals


# ---- the track's u_* columns are the input in force ------------------------------------------
def _track_rows(tmp_path, **options):
    from synth.pipeline import Options, say
    track = tmp_path / "t.csv"
    say(phonemes="AA1 AA1 AA1 AA1 AA1", output=tmp_path / "t.mp4",
        options=Options(track=track, fps=20, size=(96, 112), quality="draft", audio=False, **options))
    with open(track, newline="") as fh:
        return list(csv.DictReader(fh))


def test_track_records_the_expression_in_force(tmp_path):
    from synth.core.controls import MAX_SIDE_ACTIVATION
    from synth.model.equilibrium import equilibrium
    from synth.articulation.expressions import EXPRESSIONS
    from synth.core.landmarks import POINT_NAMES
    from synth.pipeline import build_scene
    net = build_scene().net  # the model fitted to the default face, as say uses
    plain, smile = _track_rows(tmp_path), _track_rows(tmp_path, expression={"smile": 0.8})
    mid = int(0.4 * len(plain))  # inside the held AA, where the controls are steady and the lips settled
    u = np.array([float(smile[mid][f"u_{c}"]) for c in net.controls.names])
    for muscle in EXPRESSIONS["smile"]:
        assert u[net.controls.index(muscle)] > float(plain[mid][f"u_{muscle}"]) + 0.1, muscle
    left = np.array([n.endswith("_left") for n in net.controls.full_names[:-1]])
    assert net.controls.expand(u)[:-1][left].sum() <= MAX_SIDE_ACTIVATION + 1e-5  # the joint limit
    # the recorded vector is what holds the lips there: its equilibrium is the tracked posture
    tracked = np.array([[float(smile[mid][f"{p}_{a}_mm"]) for a in "xy"] for p in POINT_NAMES])
    held = net.landmarks(equilibrium(net, u_full=net.controls.expand(u)))
    # (measured: 0.12 mm apart; the speech controls alone hold the corner 2.7 mm lower)
    np.testing.assert_allclose(held, tracked, atol=0.2)


def test_track_applies_the_joint_limit():
    from synth.core.controls import MAX_SIDE_ACTIVATION
    from synth.model.geometry import build_network
    controls = build_network().controls
    u = controls.in_force(controls.expand(controls.upper), None)
    left = np.array([n.endswith("_left") for n in controls.full_names[:-1]])
    assert u[:-1][left].sum() == pytest.approx(MAX_SIDE_ACTIVATION)
    reduced = controls.reduce(u)
    np.testing.assert_allclose(controls.expand(reduced), u, atol=1e-12)  # symmetric: reduce inverts expand


def test_keyframe_track_leaves_the_controls_empty(tmp_path):
    rows = _track_rows(tmp_path, coarticulation="keyframe")
    u_columns = [c for c in rows[0] if c.startswith("u_")]
    assert u_columns and all(row[c] == "" for row in rows for c in u_columns)
    assert all(row["upper_inner_y_mm"] != "" for row in rows)
