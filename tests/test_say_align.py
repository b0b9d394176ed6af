"""``say-align REC (TEXT | -f FILE) -o OUT``: the alignment of a recording as a TextGrid (words and
phones tiers), an HTK .lab (``start end PHONE``, seconds) or our JSON timeline, each read back by
``say --timing``; and its failures (one line, exit code 2, nothing written)."""
from __future__ import annotations

import re

import pytest

import cli
from synth import formats
from synth.core.timeline import SILENCE
from synth.pipeline import align_file, write_alignment

from shared_data import GRID_DIR, needs_shared

UTTERANCE, TRANSCRIPT = "bbal6n", "bin blue at l six now"   # a GRID s1 fitting utterance
GRID_AUDIO = GRID_DIR / "audio" / f"{UTTERANCE}.flac"
pytestmark = needs_shared(f"grid_s1/audio/{UTTERANCE}.flac")


@pytest.fixture(scope="module")
def aligned():
    return align_file(GRID_AUDIO, text=TRANSCRIPT)


@pytest.mark.parametrize("name", ["a.TextGrid", "a.lab", "a.json"])
def test_each_alignment_file_reads_back_as_the_alignment(tmp_path, aligned, name):
    path = write_alignment(aligned, tmp_path / name)
    assert formats.detect_format(path.read_text()) == {".TextGrid": "textgrid", ".lab": "lab", ".json": "json"}[
        path.suffix]       # the content, not only the name
    back = formats.read_timing(path)
    assert [p.phoneme for p in back.phones] == [p.phoneme for p in aligned.phones]
    for a, b in zip(back.phones, aligned.phones):
        assert a.start_s == pytest.approx(b.start_s, abs=1e-6) and a.end_s == pytest.approx(b.end_s, abs=1e-6)
        assert a.stress == b.stress
    if name != "a.lab":     # a .lab holds no words
        assert [p.word for p in back.phones] == [p.word for p in aligned.phones]


def test_the_textgrid_has_a_words_and_a_phones_tier(tmp_path, aligned):
    text = write_alignment(aligned, tmp_path / "a.TextGrid").read_text()
    assert re.findall(r'name = "(\w+)"', text) == ["words", "phones"]
    words = [w for w in re.findall(r'text = "([^"]*)"', text.split('name = "phones"')[0]) if w]
    assert words == TRANSCRIPT.split()


def test_the_lab_is_start_end_phone_in_seconds(tmp_path, aligned):
    lines = write_alignment(aligned, tmp_path / "a.lab").read_text().splitlines()
    assert len(lines) == len(aligned.phones)
    for line, phone in zip(lines, aligned.phones):
        start, end, label = line.split()
        assert float(start) == pytest.approx(phone.start_s, abs=1e-7)
        assert float(end) == pytest.approx(phone.end_s, abs=1e-7)
        assert re.sub(r"\d$", "", label) == phone.phoneme
    assert aligned.phones[0].phoneme == SILENCE and float(lines[0].split()[0]) == 0.0


def test_write_alignment_refuses_another_extension(tmp_path, aligned):
    from synth.core.errors import InputError
    with pytest.raises(InputError, match="a.txt"):
        write_alignment(aligned, tmp_path / "a.txt")
    assert not list(tmp_path.iterdir())


def test_say_align_writes_what_say_timing_animates(tmp_path, capsys, aligned):
    """The command's file (TEXT from -f FILE) is the library's alignment, and say --timing OUT
    --audio REC animates it."""
    (tmp_path / "words.txt").write_text(TRANSCRIPT + "\n")
    out = tmp_path / "take.TextGrid"
    assert cli.align_main([str(GRID_AUDIO), "-f", str(tmp_path / "words.txt"), "-o", str(out), "-q"]) == 0
    assert capsys.readouterr().out.strip() == str(out)
    back = formats.read_timing(out)
    assert [(p.phoneme, round(p.start_s, 6), p.word) for p in back.phones] == [
        (p.phoneme, round(p.start_s, 6), p.word) for p in aligned.phones]
    video = tmp_path / "take.mp4"
    assert cli.say_main(["--timing", str(out), "--audio", str(GRID_AUDIO), "-o", str(video), "--fps", "10",
                         "--size", "64x76", "--quality", "draft", "-q"]) == 0
    assert video.stat().st_size > 0


@pytest.mark.parametrize("argv, match", [
    ([str(GRID_AUDIO), "-o", "a.lab"], "exactly one of TEXT or -f FILE"),
    ([str(GRID_AUDIO), TRANSCRIPT, "-f", "w.txt", "-o", "a.lab"], "exactly one of TEXT or -f FILE"),
    ([str(GRID_AUDIO), TRANSCRIPT, "-o", "a.txt"], "a.txt"),
    ([str(GRID_AUDIO), TRANSCRIPT, "-o", "no/such/folder/a.lab"], "does not exist"),
    (["missing.wav", TRANSCRIPT, "-o", "a.lab"], "missing.wav"),
    ([str(GRID_AUDIO), "the quick brown fox jumps over the lazy dog and sleeps for a very long time indeed",
      "-o", "a.lab"], "transcript does not fit"),
])
def test_say_align_failures_are_one_line_and_write_nothing(tmp_path, capfd, monkeypatch, argv, match):
    monkeypatch.chdir(tmp_path)
    try:
        code = cli.align_main([*argv, "-q"])
    except SystemExit as exc:
        code = exc.code
    err = capfd.readouterr().err
    assert code == 2, err
    assert err.count("\n") == 1 and err.startswith("say-align: error: ") and match in err, err
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("main", [cli.align_main, cli.say_main], ids=["say-align", "say"])
def test_help_gives_the_aligners_thresholds(capsys, main):
    from synth.speech.recognize import AlignmentSettings
    with pytest.raises(SystemExit) as exc:
        main(["--help"])
    assert exc.value.code == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "<" not in text.replace("<=", "")
    assert f"{AlignmentSettings.min_voiced_s:g} s of speech" in text
    assert f"a phone over {AlignmentSettings.max_phone_s:g} s" in text
