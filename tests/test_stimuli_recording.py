"""Stimulus items that animate a recording (``recording:``): validation, cache keys, and a run
on a real GRID s1 utterance of the fitting set, aligned and recognised through the same library
call as ``say --audio``."""
from __future__ import annotations

import csv
import json
import shutil
import textwrap
from pathlib import Path

import numpy as np
import pytest

from synth.core.errors import DataFileError
from synth.stimuli.spec import load_spec, parse_spec, speech_key
from tests.shared_data import GRID_DIR, needs_shared

#: A fitting-set utterance (data/grid_s1/split.yaml), its transcript from index.csv.
UTTERANCE = "bbal6n"
TRANSCRIPT = "bin blue at l six now"


def _spec(items: str, conditions: str = "modality: [av]") -> str:
    return ("seed: 3\nrender: {fps: 10, size: [96, 112], quality: draft}\nitems:\n"
            + textwrap.indent(items, "  ") + f"\nconditions:\n  - name: rec\n    {conditions}\n")


def _take(folder: Path, name: str = "take.flac") -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    return Path(shutil.copy(GRID_DIR / "audio" / f"{UTTERANCE}.flac", folder / name))


@needs_shared(f"grid_s1/audio/{UTTERANCE}.flac")
def test_relative_recording_resolves_against_the_spec_folder(tmp_path, monkeypatch):
    _take(tmp_path / "takes")
    spec_path = tmp_path / "spec.yaml"
    spec_path.write_text(_spec(f'- {{id: x, recording: takes/take.flac, text: "{TRANSCRIPT}"}}\n'
                               '- {id: y, recording: takes/take.flac}'))
    monkeypatch.chdir(tmp_path / "takes")  # not the spec's folder: the path must not follow the cwd
    spec = load_spec(spec_path)
    x, y = spec.items["x"], spec.items["y"]
    assert x.recording == str((tmp_path / "takes" / "take.flac").resolve()) == y.recording
    assert x.text == TRANSCRIPT and y.text is None and x.phonemes is None


BAD_ITEMS = [
    # (items, key, words in the message)
    ('- {id: x, recording: missing.wav, text: "hi"}', "items.0.recording", "'missing.wav' is not a file"),
    ('- {id: x, recording: take.flac, phonemes: "HH AY1"}', "items.0.phonemes", "not 'phonemes'"),
    ('- {id: x, recording: take.flac, text: "hi", carrier: "say ___ now"}', "items.0.carrier", "carrier"),
    ('- {id: x, recording: take.flac, text: "  "}', "items.0.text", "non-blank"),
    ('- {id: x, recording: 3}', "items.0.recording", "3"),
    ('- {id: x, recording: notaudio.txt}', "items.0.recording", "'notaudio.txt'"),
]


@needs_shared(f"grid_s1/audio/{UTTERANCE}.flac")
@pytest.mark.parametrize("items, key, words", BAD_ITEMS)
def test_bad_recording_items_name_the_key_and_value(tmp_path, items, key, words):
    _take(tmp_path)
    (tmp_path / "notaudio.txt").write_text("not audio\n")
    with pytest.raises(DataFileError) as err:
        parse_spec(_spec(items), base_dir=tmp_path)
    msg = str(err.value)
    assert f"key {key}" in msg and words in msg, msg


@needs_shared(f"grid_s1/audio/{UTTERANCE}.flac")
def test_cache_key_follows_the_recording_bytes_and_text_not_the_rate(tmp_path):
    take = _take(tmp_path)

    def key(text: str | None, rate: float = 175.0) -> str:
        t = f', text: "{text}"' if text else ""
        item = parse_spec(_spec(f"- {{id: x, recording: take.flac{t}}}"), base_dir=tmp_path).items["x"]
        return speech_key(item, voice="en-us", rate_wpm=rate)

    k = key(TRANSCRIPT)
    assert key(TRANSCRIPT, rate=250.0) == k  # a recording has its own rate
    assert key(None) != k and key("bin blue") != k
    take.write_bytes(take.read_bytes() + b"\0")  # an edited take (flac ignores trailing bytes)
    assert key(TRANSCRIPT) != k


@needs_shared(f"grid_s1/audio/{UTTERANCE}.flac", "grid_s1/index.csv")
def test_recording_items_are_animated_with_their_own_audio(tmp_path):
    from synth.output.audio import audio_info, read_audio
    from synth.pipeline import align_file
    from synth.stimuli.runner import run
    from synth.stimuli.speech_cache import load_speech
    take = _take(tmp_path)
    spec_path = tmp_path / "spec.yaml"
    spec_path.write_text(_spec(f'- {{id: x, recording: take.flac, text: "{TRANSCRIPT}"}}\n'
                               '- {id: y, recording: take.flac}'))
    report = run(spec_path, tmp_path / "out")
    assert report.complete and report.generated == 2
    spec = load_spec(spec_path)
    for iid, text in (("x", TRANSCRIPT), ("y", None)):
        cached = load_speech(tmp_path / "out", speech_key(spec.items[iid], voice="en-us", rate_wpm=175.0))
        # the same phones as the library call say --audio makes, and the take's own samples
        assert cached.phones == align_file(take, text=text).phones
        audio, rate = read_audio(take, sample_rate_hz=cached.sample_rate_hz)
        np.testing.assert_array_equal(cached.audio, audio)
    words = {p.word for p in load_speech(tmp_path / "out", speech_key(spec.items["x"], voice="en-us",
                                                                          rate_wpm=175.0)).phones} - {None}
    assert {w.lower() for w in words} == set(TRANSCRIPT.split())
    with open(tmp_path / "out" / "manifest.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    # the transcript, or "" when the phones were recognised; the recording as the spec wrote it
    assert sorted((r["text"], r["recording"]) for r in rows) == [("", "take.flac"), (TRANSCRIPT, "take.flac")]
    json_rows = json.loads((tmp_path / "out" / "manifest.json").read_text())["stimuli"]
    assert sorted((r["text"], r["recording"]) for r in json_rows) == [("", "take.flac"), (TRANSCRIPT, "take.flac")]
    duration_s = audio_info(take).n_samples / audio_info(take).sample_rate_hz
    for r in rows:
        assert abs(float(r["duration_s"]) - duration_s) < 1e-3, r  # as long as the take


@needs_shared(f"grid_s1/audio/{UTTERANCE}.flac")
def test_cache_key_follows_the_aligner_settings_and_version(tmp_path, monkeypatch):
    import dataclasses
    import importlib.metadata
    from synth.speech import sphinx
    from synth.stimuli import spec as spec_mod
    _take(tmp_path)
    item = parse_spec(_spec(f'- {{id: x, recording: take.flac, text: "{TRANSCRIPT}"}}'),
                      base_dir=tmp_path).items["x"]

    def key() -> str:
        spec_mod._aligner_key.cache_clear()
        return speech_key(item, voice="en-us", rate_wpm=175.0)

    k = key()
    real_version = importlib.metadata.version
    monkeypatch.setattr(importlib.metadata, "version",
                        lambda name: "0.0.1" if name == "pocketsphinx" else real_version(name))
    assert key() != k  # another PocketSphinx
    monkeypatch.undo()
    assert key() == k
    wider = dataclasses.make_dataclass("AlignmentSettings", [("beam", float, 1e-60)],
                                       bases=(sphinx.AlignmentSettings,), frozen=True)
    monkeypatch.setattr(sphinx, "AlignmentSettings", wider)
    assert key() != k  # another beam
    monkeypatch.undo()
    spec_mod._aligner_key.cache_clear()


def test_file_sha_reads_in_blocks(tmp_path, monkeypatch):
    import hashlib
    from synth.stimuli.spec import _file_sha
    f = tmp_path / "take.wav"
    f.write_bytes(bytes(range(256)) * 4099)
    digest = hashlib.sha256(f.read_bytes()).hexdigest()
    monkeypatch.setattr(Path, "read_bytes", lambda self: pytest.fail("read the whole file into memory"))
    assert _file_sha(str(f)) == digest
    assert _file_sha(None) is None
