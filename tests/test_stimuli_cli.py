"""The say-stimuli command: one library call, one-line errors, exit codes."""
from __future__ import annotations

import cli


def test_bad_spec_is_one_line_exit_2(tmp_path, capsys):
    spec = tmp_path / "x.yaml"
    spec.write_text("seed: 1\nitems:\n  - {id: ba, text: ba}\nconditions:\n  - noise: [none]\n    snr_db: [0]\n")
    assert cli.stimuli_main([str(spec), "-o", str(tmp_path / "out"), "-q"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "line" in err[0] and "snr_db" in err[0]
    assert not (tmp_path / "out").exists()


def test_merge_needs_a_folder(capsys):
    import pytest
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
