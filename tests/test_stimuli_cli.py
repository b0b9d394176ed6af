"""The say-stimuli command: one library call, one-line errors, exit codes."""
from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import pytest

import cli
from synth.stimuli.runner import run


def test_bad_spec_is_one_line_exit_2(tmp_path, capsys):
    spec = tmp_path / "x.yaml"
    spec.write_text("seed: 1\nitems:\n  - {id: ba, text: ba}\nconditions:\n  - noise: [none]\n    snr_db: [0]\n")
    assert cli.stimuli_main([str(spec), "-o", str(tmp_path / "out"), "-q"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "line" in err[0] and "snr_db" in err[0]
    assert not (tmp_path / "out").exists()


def test_merge_needs_a_folder(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.stimuli_main(["merge"])
    assert exc.value.code == 2


def test_shards_jobs_merge_and_resume_from_the_command_line(tmp_path, capsys):
    """What the help promises, done: --shard K/N runs its part and says to merge, --jobs runs
    workers (and refuses a count out of range), merge joins the parts, and a rerun resumes."""
    import csv

    import pytest

    spec = tmp_path / "x.yaml"
    spec.write_text("seed: 3\nrender: {fps: 10, size: [160, 192], quality: draft, a_video: black}\n"
                    "items: [{id: ba, text: ba}, {id: da, text: da}]\nconditions: {modality: [a]}\n")
    out = tmp_path / "out"

    def say_stimuli(*argv):
        code = cli.stimuli_main([*argv, "-q"])
        std = capsys.readouterr()
        return code, std.out, std.err

    code, text, _ = say_stimuli(str(spec), "-o", str(out), "--shard", "1/2")
    assert code == 0 and text.startswith("1 stimuli made, 0 already done")
    assert f"(shard 1/2: run `say-stimuli merge {out}` when all shards are done)" in text
    assert not (out / "manifest.csv").exists()
    code, text, _ = say_stimuli(str(spec), "-o", str(out), "--shard", "2/2", "--jobs", "2")
    assert code == 0 and text.startswith("1 stimuli made, 0 already done")
    code, text, _ = say_stimuli("merge", str(out))
    assert code == 0 and text.startswith("merged manifest: ")
    with open(out / "manifest.csv", newline="") as fh:
        assert sorted(r["item"] for r in csv.DictReader(fh)) == ["ba", "da"]
    code, text, _ = say_stimuli(str(spec), "-o", str(out))
    assert code == 0 and text.startswith("0 stimuli made, 2 already done, 0 no longer in the spec removed")
    with pytest.raises(SystemExit) as exc:
        say_stimuli(str(spec), "-o", str(out), "--jobs", "65")
    assert exc.value.code == 2 and "jobs" in capsys.readouterr().err


# ---- paths read back from disk stay inside the output folder (issue 18, items 1 and 5) -------
# black frames, 32x32 px at 5 fps and two syllables keep the two runs below near 10 s
TINY = ("render: {fps: 5, size: [32, 32], quality: draft, a_video: black}\n"
        "items: [{id: ba, text: ba}, {id: ga, text: ga}]\nconditions: {modality: [a]}\n"
        "lists: {participants: 2}\n")


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """A finished folder (``whole``) and a finished but unmerged shard 1/1 (``sharded``)."""
    tmp = tmp_path_factory.mktemp("tiny")
    spec = tmp / "spec.yaml"
    spec.write_text(TINY)
    run(spec, tmp / "whole")
    (tmp / "sharded").mkdir()
    shutil.copytree(tmp / "whole" / ".cache", tmp / "sharded" / ".cache")  # no second synthesis
    run(spec, tmp / "sharded", shard="1/1")
    return tmp


def _snapshot(top: Path) -> dict:
    """Every entry under ``top`` (symlinks not followed) with its size and mtime."""
    out = {}
    for folder, dirs, files in os.walk(top):
        for name in dirs + files:
            st = os.lstat(Path(folder) / name)
            out[str(Path(folder, name).relative_to(top))] = (st.st_size, st.st_mtime_ns)
    return out


def _edit(path: Path, change) -> None:
    data = json.loads(path.read_text())
    change(data)
    path.write_text(json.dumps(data))


def _ga_row(data: dict) -> dict:
    return next(r for r in data["stimuli"] if r["item"] == "ga")


def _escape(kind: str, tmp: Path, out: Path, *, folder: bool) -> str:
    """A path that leads out of ``out`` to ``tmp/elsewhere`` (holding ``victim.wav``)."""
    elsewhere = tmp / "elsewhere"
    elsewhere.mkdir()
    (elsewhere / "victim.wav").write_bytes(b"the user's own file")
    leaf = "" if folder else "/victim.wav"
    if kind == "absolute":
        return f"{elsewhere}{leaf}"
    if kind == "dotdot":
        return f"../elsewhere{leaf}"
    if kind == "symlinked folder":
        (out / "link").symlink_to(elsewhere, target_is_directory=True)
        return f"link{leaf}"
    (out / "stimuli" / "link.wav").symlink_to(elsewhere / "victim.wav")  # "symlinked file"
    return "stimuli/link.wav"


def _one_error_line(capsys, *words) -> str:
    cap = capsys.readouterr()
    err = cap.err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("say-stimuli: error: "), cap.err
    assert "Traceback" not in cap.err and all(w in err[0] for w in words), (words, err[0])
    return err[0]


@pytest.mark.parametrize("field", ["video", "wav"])
@pytest.mark.parametrize("kind", ["absolute", "dotdot", "symlinked folder", "symlinked file"])
def test_rerun_never_deletes_what_an_edited_manifest_names_outside(tiny, tmp_path, capsys, kind, field):
    # the scenario: a manifest row edited to name a file elsewhere, its item dropped
    # from the spec, rerun: the old code unlinked that file as "no longer in the spec"
    out = tmp_path / "out"
    shutil.copytree(tiny / "whole", out, symlinks=True)
    bad = _escape(kind, tmp_path, out, folder=False)
    ga_id = _ga_row(json.loads((out / "manifest.json").read_text()))["id"]
    _edit(out / "manifest.json", lambda d: _ga_row(d).update({field: bad}))
    spec = tmp_path / "spec.yaml"
    spec.write_text(TINY.replace(", {id: ga, text: ga}", ""))
    before = _snapshot(tmp_path)
    code = cli.stimuli_main([str(spec), "-o", str(out), "-q"])
    assert (tmp_path / "elsewhere" / "victim.wav").read_bytes() == b"the user's own file"
    assert _snapshot(tmp_path) == before  # nothing deleted or written, inside or out (plan.json too)
    assert code == 2
    _one_error_line(capsys, "manifest.json", ga_id, field, repr(bad), "not inside the output folder")


@pytest.mark.parametrize("kind", ["absolute", "dotdot", "symlinked folder", "symlinked file"])
def test_merge_refuses_a_shard_row_outside(tiny, tmp_path, capsys, kind):
    # merge would carry the row into manifest.json, whose rows a later run deletes
    out = tmp_path / "out"
    shutil.copytree(tiny / "sharded", out, symlinks=True)
    bad = _escape(kind, tmp_path, out, folder=False)
    _edit(out / "shards" / "manifest-1-of-1.json", lambda d: _ga_row(d).update(wav=bad))
    before = _snapshot(tmp_path)
    code = cli.stimuli_main(["merge", str(out)])
    assert _snapshot(tmp_path) == before  # no manifest.json carrying the row, no lists
    assert code == 2
    _one_error_line(capsys, "manifest-1-of-1.json", "row 1", repr(bad), "not inside the output folder")


@pytest.mark.parametrize("kind", ["absolute", "dotdot", "symlinked folder"])
def test_merge_refuses_a_stored_lists_dir_outside(tiny, tmp_path, capsys, kind):
    # the old merge wrote participant_*.csv wherever plan.json's lists_dir pointed
    out = tmp_path / "out"
    shutil.copytree(tiny / "sharded", out, symlinks=True)
    bad = _escape(kind, tmp_path, out, folder=True)
    _edit(out / "plan.json", lambda d: d.update(lists_dir=bad))
    before = _snapshot(tmp_path)
    code = cli.stimuli_main(["merge", str(out)])
    assert _snapshot(tmp_path) == before  # no participant_*.csv anywhere
    assert code == 2
    _one_error_line(capsys, "plan.json", "lists_dir", repr(bad), "not inside the output folder")


SHARD = "shards/manifest-1-of-1.json"


def _drop_block(d):
    del d["stimuli"][1]["block"]


def _loop_row(p: Path) -> None:
    (p.parent / "loop").symlink_to("loop")  # a symlink loop: resolving it raises, not returns
    _edit(p, lambda d: _ga_row(d).update(video="shards/loop/x.mp4"))


# id: (file to spoil, how, words the one line must hold)
BAD_MERGE_INPUTS = {
    "plan-truncated": ("plan.json", lambda p: p.write_text('{"ids": ["a", '), ["unreadable"]),
    "plan-a-list": ("plan.json", lambda p: p.write_text("[1, 2]"), ["JSON list"]),
    "plan-not-utf8": ("plan.json", lambda p: p.write_bytes(b"\xff\xfe"), ["unreadable"]),
    "plan-no-participants": ("plan.json", lambda p: _edit(p, lambda d: d.pop("participants")), ["participants"]),
    "plan-participants-str": ("plan.json", lambda p: _edit(p, lambda d: d.update(participants="two")),
                              ["participants", "'two'"]),
    "plan-ids-str": ("plan.json", lambda p: _edit(p, lambda d: d.update(ids="ba")), ["ids"]),
    "shard-truncated": (SHARD, lambda p: p.write_text(p.read_text()[:200]), ["unreadable"]),
    "shard-stimuli-int": (SHARD, lambda p: _edit(p, lambda d: d.update(stimuli=3)), ["no list of stimuli"]),
    "shard-row-no-block": (SHARD, lambda p: _edit(p, _drop_block), ["row 1", "'block'"]),
    "shard-row-a-str": (SHARD, lambda p: _edit(p, lambda d: d["stimuli"].append("x")), ["row 2", "no id"]),
    "shard-video-int": (SHARD, lambda p: _edit(p, lambda d: _ga_row(d).update(video=7)), ["row 1", "video", "7"]),
    "shard-video-nul": (SHARD, lambda p: _edit(p, lambda d: _ga_row(d).update(video="a\0b")),
                        ["row 1", "cannot be resolved"]),
    "shard-video-loop": (SHARD, _loop_row, ["row 1", "cannot be resolved"]),
    # an id read back is quoted: a newline in it must not split the one line
    "shard-id-newline": (SHARD, lambda p: _edit(p, lambda d: _ga_row(d).update(id="ga\nx", video="/")),
                         ["row 1", "'ga\\nx'", "not inside the output folder"]),
    "shard-video-the-folder": (SHARD, lambda p: _edit(p, lambda d: _ga_row(d).update(video=".")),
                               ["row 1", "not inside the output folder"]),
    "manifest-truncated": ("manifest.json", lambda p: p.write_text("{"), ["unreadable"]),
}


@pytest.mark.parametrize("name, spoil, words", BAD_MERGE_INPUTS.values(), ids=BAD_MERGE_INPUTS.keys())
def test_merge_bad_input_is_one_line_exit_2(tiny, tmp_path, capsys, name, spoil, words):
    out = tmp_path / "out"
    shutil.copytree(tiny / "sharded", out, symlinks=True)
    spoil(out / name)
    before = _snapshot(tmp_path)
    assert cli.stimuli_main(["merge", str(out)]) == 2
    _one_error_line(capsys, Path(name).name, *words)
    assert _snapshot(tmp_path) == before


def test_rerun_with_a_manifest_row_missing_a_field_is_one_line_exit_2(tiny, tmp_path, capsys):
    out = tmp_path / "out"
    shutil.copytree(tiny / "whole", out, symlinks=True)
    _edit(out / "manifest.json", _drop_block)
    spec = tmp_path / "spec.yaml"
    spec.write_text(TINY)
    before = _snapshot(tmp_path)
    assert cli.stimuli_main([str(spec), "-o", str(out), "-q"]) == 2
    _one_error_line(capsys, "manifest.json", "row 1", "'block'")
    assert _snapshot(tmp_path) == before


def _drop_recording(d):
    for row in d["stimuli"]:
        del row["recording"]


def test_a_manifest_from_before_the_recording_column_still_reruns(tiny, tmp_path, capsys):
    # a row written before a field was added reads with the value it meant then
    out = tmp_path / "out"
    shutil.copytree(tiny / "whole", out, symlinks=True)
    _edit(out / "manifest.json", _drop_recording)
    spec = tmp_path / "spec.yaml"
    spec.write_text(TINY)
    assert cli.stimuli_main([str(spec), "-o", str(out), "-q"]) == 0
    from synth.stimuli.manifest import read_manifest
    _, rows = read_manifest(out / "manifest.json", out)
    assert rows and all(row["recording"] == "" for row in rows.values())


def test_untouched_folders_still_rerun_and_merge(tiny, tmp_path, capsys):
    # the checks refuse only what leads out: a folder as written reruns and merges
    out = tmp_path / "out"
    shutil.copytree(tiny / "sharded", out, symlinks=True)
    assert cli.stimuli_main(["merge", str(out)]) == 0
    assert sorted(p.name for p in (out / "lists").iterdir()) == ["participant_1.csv", "participant_2.csv"]
    spec = tmp_path / "spec.yaml"
    spec.write_text(TINY.replace(", {id: ga, text: ga}", ""))
    assert cli.stimuli_main([str(spec), "-o", str(out), "-q"]) == 0
    assert "1 no longer in the spec removed" in capsys.readouterr().out
    assert len(list((out / "stimuli").glob("ga_*"))) == 0
