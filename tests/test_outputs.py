"""A run's outputs land together or not at all (synth.core.fileio.StagedOutputs, synth.pipeline).

Every test leaves old files in place first and checks, after a failure injected late, that
each keeps its old content, that no new output appeared and that no temporary file is left.
"""
from __future__ import annotations

import os
import signal
from pathlib import Path

import pytest

import cli
from synth.output import video
from synth.core.errors import OutputError, SynthError
from synth.core.fileio import StagedOutputs
from synth.pipeline import Options, say

PHONEMES = "HH AH0 L OW1  P AA1 P"

#: option -> file name of every output of one run (the frames folder is checked as a folder)
EXTRAS = {"wav": "talk.wav", "track": "talk.csv", "export_cues": "talk.tsv", "export_visemes": "talk_v.csv",
          "export_timeline": "talk.json", "frames_dir": "frames"}
OUTPUT = "talk.mp4"


def _old_outputs(folder: Path) -> dict[str, bytes]:
    """Put an old version of every output in ``folder``; return name -> old content."""
    old = {}
    for name in (OUTPUT, *EXTRAS.values()):
        if name == "frames":
            (folder / name).mkdir()
            (folder / name / "frame_000000.png").write_bytes(b"old frame")
            old["frames/frame_000000.png"] = b"old frame"
        else:
            (folder / name).write_bytes(f"old {name}".encode())
            old[name] = f"old {name}".encode()
    return old


def _listing(folder: Path) -> set[str]:
    return {str(p.relative_to(folder)) for p in folder.rglob("*")}


def _run(folder: Path, **overrides) -> None:
    options = Options(size=(96, 112), quality="draft", force=True,
                      **{k: folder / v for k, v in EXTRAS.items()}, **overrides)
    say(phonemes=PHONEMES, output=folder / OUTPUT, options=options)


def _assert_untouched(folder: Path, old: dict[str, bytes]) -> None:
    assert _listing(folder) == set(old) | {"frames"}, "a new or temporary file was left behind"
    for name, content in old.items():
        assert (folder / name).read_bytes() == content, f"{name} lost its old content"


# ---- the staging primitive -------------------------------------------------------------------
def test_commit_moves_every_output_into_place_and_replaces_folders_whole(tmp_path):
    (tmp_path / "a.txt").write_text("old a")
    (tmp_path / "dir").mkdir()
    (tmp_path / "dir" / "stale.png").write_text("stale")
    with StagedOutputs() as out:
        out.file(tmp_path / "a.txt").write_text("new a")
        out.file(tmp_path / "b.txt").write_text("new b")
        (out.folder(tmp_path / "dir", replace=True) / "fresh.png").write_text("fresh")
    assert (tmp_path / "a.txt").read_text() == "new a" and (tmp_path / "b.txt").read_text() == "new b"
    assert _listing(tmp_path) == {"a.txt", "b.txt", "dir", "dir/fresh.png"}  # no stale PNG, no temporary


@pytest.mark.parametrize("error", [RuntimeError("encoder failed"), KeyboardInterrupt()])
def test_an_error_before_the_commit_discards_everything(tmp_path, error):
    (tmp_path / "a.txt").write_text("old a")
    with pytest.raises(type(error)):
        with StagedOutputs() as out:
            out.file(tmp_path / "a.txt").write_text("new a")
            out.folder(tmp_path / "dir")
            raise error
    assert _listing(tmp_path) == {"a.txt"} and (tmp_path / "a.txt").read_text() == "old a"


@pytest.mark.parametrize("failing", [0, 1, 2])
def test_a_rename_failing_in_the_commit_rolls_every_output_back(tmp_path, monkeypatch, failing):
    names = ["a.txt", "b.txt", "dir"]
    (tmp_path / "a.txt").write_text("old a")
    (tmp_path / "dir").mkdir()
    (tmp_path / "dir" / "old.png").write_text("old png")
    out = StagedOutputs()
    out.file(tmp_path / "a.txt").write_text("new a")
    out.file(tmp_path / "b.txt").write_text("new b")
    (out.folder(tmp_path / "dir", replace=True) / "new.png").write_text("new png")
    real_replace = os.replace

    def replace(src, dst):
        if Path(dst) == tmp_path / names[failing] and ".tmp-" in Path(src).name:
            raise PermissionError(13, "injected", str(dst))
        real_replace(src, dst)

    monkeypatch.setattr(os, "replace", replace)
    with pytest.raises(OutputError, match="left as it was"):
        out.commit()
    monkeypatch.undo()
    assert _listing(tmp_path) == {"a.txt", "dir", "dir/old.png"}
    assert (tmp_path / "a.txt").read_text() == "old a" and (tmp_path / "dir" / "old.png").read_text() == "old png"


def _kill_during_renames(monkeypatch) -> None:
    """Send a Ctrl-C (SIGINT) to this process during the first rename of the commit."""
    real_replace = os.replace
    sent = []

    def replace(src, dst):
        if not sent:
            sent.append(True)
            os.kill(os.getpid(), signal.SIGINT)
        real_replace(src, dst)

    monkeypatch.setattr(os, "replace", replace)


def _stage_over_old_files(tmp_path) -> StagedOutputs:
    for name in ("a.txt", "b.txt"):
        (tmp_path / name).write_text(f"old {name}")
    out = StagedOutputs()
    for name in ("a.txt", "b.txt"):
        out.file(tmp_path / name).write_text("new")
    return out


def test_ctrl_c_during_the_commit_is_held_then_every_old_output_is_put_back(tmp_path, monkeypatch):
    out = _stage_over_old_files(tmp_path)
    _kill_during_renames(monkeypatch)
    with pytest.raises(KeyboardInterrupt):
        out.commit()
    monkeypatch.undo()
    assert _listing(tmp_path) == {"a.txt", "b.txt"}  # no temporary and no old file moved aside is left
    assert [(tmp_path / n).read_text() for n in ("a.txt", "b.txt")] == ["old a.txt", "old b.txt"]


def test_where_sigint_is_ignored_the_commit_completes(tmp_path, monkeypatch):
    out = _stage_over_old_files(tmp_path)
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        _kill_during_renames(monkeypatch)
        out.commit()
    finally:
        signal.signal(signal.SIGINT, previous)
    assert _listing(tmp_path) == {"a.txt", "b.txt"}
    assert [(tmp_path / n).read_text() for n in ("a.txt", "b.txt")] == ["new", "new"]


def test_ctrl_c_before_the_commit_holds_sigint_leaves_no_temporary(tmp_path, monkeypatch):
    from synth.core import fileio

    def interrupted(self):
        raise KeyboardInterrupt  # as if Ctrl-C came between the body's end and the hold

    monkeypatch.setattr(fileio._SigintHeld, "__enter__", interrupted)
    (tmp_path / "a.txt").write_text("old")
    with pytest.raises(KeyboardInterrupt):
        with StagedOutputs() as out:
            out.file(tmp_path / "a.txt").write_text("new")
            (out.folder(tmp_path / "dir") / "f.png").write_text("png")
    assert _listing(tmp_path) == {"a.txt"} and (tmp_path / "a.txt").read_text() == "old"


def test_long_names_stage_and_commit(tmp_path):
    name = "x" * 240 + ".csv"  # a temporary of a temporary must still fit in a file name
    with StagedOutputs() as out:
        out.file(tmp_path / name).write_text("new")
    assert _listing(tmp_path) == {name}


def test_a_non_empty_folder_needs_replace(tmp_path):
    (tmp_path / "dir").mkdir()
    (tmp_path / "dir" / "mine.txt").write_text("mine")
    with pytest.raises(OutputError, match="not empty"):
        StagedOutputs().folder(tmp_path / "dir")
    (tmp_path / "empty").mkdir()
    StagedOutputs().folder(tmp_path / "empty").rmdir()  # an empty folder may be replaced


# ---- a whole run ----------------------------------------------------------------------------------
def test_a_run_replaces_every_output(tmp_path):
    old = _old_outputs(tmp_path)
    _run(tmp_path)
    for name in old:
        assert (tmp_path / name).read_bytes() != old[name], f"{name} was not replaced"
    frames = sorted(p.name for p in (tmp_path / "frames").iterdir())
    assert frames[0] == "frame_000000.png" and len(frames) > 10
    assert not [p for p in tmp_path.rglob(".*")], "a temporary file was left behind"


def _fail_after(monkeypatch, n_frames: int, error: BaseException) -> None:
    """Make the encoder fail on frame ``n_frames`` (after the PNGs of the earlier frames)."""
    real = video._fit_frame
    count = [0]

    def fit(*args, **kwargs):
        count[0] += 1
        if count[0] > n_frames:
            raise error
        return real(*args, **kwargs)

    monkeypatch.setattr(video, "_fit_frame", fit)


@pytest.mark.parametrize("error", [OutputError("injected encoder failure"), KeyboardInterrupt()],
                         ids=["encoder-fails", "ctrl-c"])
def test_a_late_failure_leaves_every_old_output_as_it_was(tmp_path, monkeypatch, error):
    old = _old_outputs(tmp_path)
    _fail_after(monkeypatch, 8, error)
    with pytest.raises(type(error)):
        _run(tmp_path)
    _assert_untouched(tmp_path, old)


def test_a_failure_after_the_track_and_cues_are_staged_leaves_every_old_output(tmp_path, monkeypatch):
    from synth.output import viseme_weights
    old = _old_outputs(tmp_path)

    def fail(path, *args, **kwargs):
        raise OutputError("injected failure in the last export")

    monkeypatch.setattr(viseme_weights, "export_visemes", fail)
    with pytest.raises(OutputError, match="last export"):
        _run(tmp_path)
    _assert_untouched(tmp_path, old)


@pytest.mark.parametrize("failing", [OUTPUT, *EXTRAS.values()])
def test_a_rename_failing_leaves_every_old_output_as_it_was(tmp_path, monkeypatch, failing):
    old = _old_outputs(tmp_path)
    real_replace = os.replace

    def replace(src, dst):
        if Path(dst) == tmp_path / failing and ".tmp-" in Path(src).name:
            raise PermissionError(13, "injected", str(dst))
        real_replace(src, dst)

    monkeypatch.setattr(os, "replace", replace)
    with pytest.raises(OutputError):
        _run(tmp_path)
    monkeypatch.undo()
    _assert_untouched(tmp_path, old)


def test_a_late_failure_leaves_no_new_output(tmp_path, monkeypatch):
    _fail_after(monkeypatch, 8, OutputError("injected encoder failure"))
    with pytest.raises(SynthError):
        _run(tmp_path)
    assert _listing(tmp_path) == set()


# ---- preconditions before any work --------------------------------------------------------------
def test_wav_without_audio_is_refused_before_the_video_is_written(tmp_path, capsys):
    lab = tmp_path / "x.lab"
    lab.write_text("0.0 0.1 sil\n0.1 0.3 P\n0.3 0.5 AA\n0.5 0.6 sil\n")
    code = cli.say_main(["--timing", str(lab), "--wav", str(tmp_path / "out.wav"), "-o", str(tmp_path / "out.mp4")])
    assert code == 2 and "--audio" in capsys.readouterr().err
    assert _listing(tmp_path) == {"x.lab"}


@pytest.mark.parametrize("argv, message", [
    (["hi", "--frames", "{dir}"], "not empty"),
    (["hi", "-o", "{tmp}/hi.wav", "--track", "{tmp}/t.csv"], "need a video output"),
    (["hi", "--size", "16x16"], "at least 40x48"),
    (["hi", "--track", "{tmp}/t.csv", "--export-visemes", "{tmp}/t.csv"], "name the same file"),
    (["hi", "-o", "{tmp}/hi.wav", "--wav", "{tmp}/hi.wav"], "name the same file"),
    (["hi", "--frames", "{dir}", "--force", "-o", "{dir}/hi.mp4"], "would hold"),
    (["hi", "--frames", ".", "--force"], "would hold"),
    (["hi", "--frames", "{tmp}", "--force", "-o", "{tmp}/../hi_outside.mp4"], "would hold"),
    (["hi", "--force"], "--force goes with --frames"),
])
def test_preconditions_fail_before_any_work(tmp_path, capsys, monkeypatch, argv, message):
    (tmp_path / "frames").mkdir()
    (tmp_path / "frames" / "mine.png").write_bytes(b"mine")
    monkeypatch.chdir(tmp_path)
    import synth.speech.tts
    monkeypatch.setattr(synth.speech.tts, "synthesize", lambda *a, **k: pytest.fail("the speech was synthesized"))
    argv = [a.format(dir=tmp_path / "frames", tmp=tmp_path) for a in argv]
    try:
        code = cli.say_main(argv)
    except SystemExit as exc:  # the parser's own errors
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1, err
    assert _listing(tmp_path) == {"frames", "frames/mine.png"}
