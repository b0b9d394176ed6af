"""Stimulus generation: validation, levels, McGurk alignment, lists, reproducibility,
resumability after a real kill, changed specs, shards."""
from __future__ import annotations

import csv
import hashlib
import json
import signal
import subprocess
import sys
import textwrap
import time
from collections import Counter
from pathlib import Path

import av
import numpy as np
import pytest
import soundfile as sf
from hypothesis import given, settings, strategies as st

from synth.stimuli import audio as sa
from synth.core.errors import DataFileError, InputError, OutputError
from synth.stimuli.manifest import merge
from synth.stimuli.runner import run
from synth.stimuli.spec import parse_spec
from synth.stimuli.lists import latin_square_lists, order_without_repeats
from synth.core.timeline import Phone, Timeline

REPO = Path(__file__).resolve().parents[1]

BASE = textwrap.dedent("""\
    seed: 11
    render: {fps: 10, size: [160, 192], quality: draft}
    items:
      - {id: ba, text: ba}
      - {id: ga, text: ga}
      - {id: da, text: da}
    conditions:
      - name: cong
        modality: [av, a, v]
      - name: mcg
        pairs: [{audio: ba, video: ga}]
      - name: noisy
        items: [ba]
        noise: [white, speech-shaped, babble]
        snr_db: [0]
        babble_talkers: 2
    lists: {participants: 4}
    """)


def _write(tmp: Path, text: str, name: str = "spec.yaml") -> Path:
    p = tmp / name
    p.write_text(text)
    return p


def _rows(out: Path) -> dict[str, dict]:
    with open(out / "manifest.csv", newline="") as fh:
        return {r["id"]: r for r in csv.DictReader(fh)}


def _decoded_frames(path: Path) -> list[np.ndarray]:
    with av.open(str(path)) as c:
        return [f.to_ndarray(format="rgb24") for f in c.decode(video=0)]


@pytest.fixture(scope="module")
def base_runs(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("stim")
    spec = _write(tmp, BASE)
    calls = []
    r1 = run(spec, tmp / "one", jobs=2, progress=lambda d, t: calls.append((d, t)))
    r2 = run(spec, tmp / "two", jobs=1)
    return tmp, spec, r1, r2, calls


# ---- validation ------------------------------------------------------------------------------
BAD_SPECS = [
    # (patch applied to BASE, expected line, expected key, words in the message)
    (("lists: {participants: 4}", "lists: {participants: 4}\nbogus: 1"), 18, "bogus", "unknown key"),
    (("    babble_talkers: 2", "    babble_talkers: 2\n    loudness: 3"), 17, "conditions.2.loudness", "unknown key"),
    (("  - name: mcg\n", "  - name: mcg\n    snr_db: [3]\n"), 11, "conditions.1.snr_db", "no noise"),
    (("- {id: da, text: da}", "- {id: da, text: da}\n  - {id: ah, text: ah}"), 12,
     "conditions.1.pairs.0.video", "no consonant"),
    (("- {id: ga, text: ga}", "- {id: ../ga, text: ga}"), 5, "items.1.id", "file name"),
    (("lists:", "output: {video_dir: ../../elsewhere}\nlists:"), 17, "output.video_dir", "leave the output"),
    (("    snr_db: [0]\n", ""), 14, "conditions.2.noise", "without snr_db"),
    (("modality: [av, a, v]", "modality: [av, x]"), 9, "conditions.0.modality", "not one of"),
    (("modality: [av, a, v]", "modality: [av, a, v]\n    variants: [{expression: {smile: 0.8, sneer: 0.5}}]"),
     10, "conditions.0.variants.0.expression", "sum to 1.3"),
]


@pytest.mark.parametrize("patch, line, key, words", BAD_SPECS)
def test_invalid_spec_names_line_and_key_and_writes_nothing(tmp_path, patch, line, key, words):
    old, new = patch
    text = BASE.replace(old, new)
    if "ah, text" in new:
        text = text.replace("pairs: [{audio: ba, video: ga}]", "pairs: [{audio: ba, video: ah}]")
    assert text != BASE
    spec = _write(tmp_path, text)
    with pytest.raises(DataFileError) as err:
        run(spec, tmp_path / "out")
    msg = str(err.value)
    assert f"line {line}, key {key}" in msg and words in msg, msg
    assert not (tmp_path / "out").exists()


def test_phoneme_items_and_bad_phonemes():
    ok = parse_spec(BASE.replace("{id: da, text: da}", "{id: da, phonemes: \"D AA1\"}"))
    assert ok.items["da"].phonemes == "D AA1"
    with pytest.raises(DataFileError, match=r"line 6, key items.2.phonemes"):
        parse_spec(BASE.replace("{id: da, text: da}", "{id: da, phonemes: \"D QQ1\"}"))


def test_carrier_phrase_applied_and_id_stable():
    spec = parse_spec(BASE.replace("items:", 'carrier: "Now say ___ again"\nitems:', 1))
    assert spec.items["ba"].text == "Now say ba again" and spec.items["ba"].target == "ba"
    # the carrier changes the speech, hence every id's hash, but not the readable stem
    plain = parse_spec(BASE)
    assert [s.stem for s in spec.stimuli] == [s.stem for s in plain.stimuli]
    assert not {s.id for s in spec.stimuli} & {s.id for s in plain.stimuli}


# ---- signal processing -----------------------------------------------------------------------
@pytest.mark.parametrize("snr_db", [-10.0, 0.0, 6.5])
@pytest.mark.parametrize("kind", ["white", "speech-shaped", "babble"])
def test_mix_at_snr_over_speech_span(kind, snr_db):
    rng = np.random.default_rng(5)
    sr = 22050
    speech = np.zeros(sr)
    speech[5000:15000] = np.sin(np.arange(10000) * 0.07) * 0.3
    span = slice(5000, 15000)
    f, psd = sa.long_term_spectrum([speech[span]], sample_rate_hz=sr)
    noise = {"white": lambda: sa.white_noise(sr, rng=rng),
             "speech-shaped": lambda: sa.shaped_noise(sr, freqs_hz=f, psd=psd, sample_rate_hz=sr, rng=rng),
             "babble": lambda: sa.babble(sr, talkers=[rng.standard_normal(3000), speech[span]], rng=rng)}[kind]()
    mixed = sa.mix_at_snr(speech, noise, span=span, snr_db=snr_db, ramp_s=0.01, sample_rate_hz=sr)
    n = mixed - speech
    assert sa.dbfs(speech[span]) - sa.dbfs(n[span]) == pytest.approx(snr_db, abs=1e-6)
    assert abs(n[0]) < 1e-3 * np.max(np.abs(n)) and abs(n[-1]) < 1e-3 * np.max(np.abs(n))  # ramps
    assert np.all(n[300:-300] != 0)  # the noise covers the whole stimulus


def test_speech_shaped_noise_follows_spectrum():
    rng = np.random.default_rng(1)
    sr = 22050
    low = np.convolve(rng.standard_normal(sr * 2), np.ones(20) / 20, mode="same")  # low-pass "speech"
    f, psd = sa.long_term_spectrum([low], sample_rate_hz=sr)
    x = sa.shaped_noise(sr * 2, freqs_hz=f, psd=psd, sample_rate_hz=sr, rng=rng)
    f2, psd2 = sa.long_term_spectrum([x], sample_rate_hz=sr)
    band = lambda p, lo, hi: p[(f >= lo) & (f < hi)].mean()
    assert band(psd2, 0, 500) / band(psd2, 3000, 5000) == pytest.approx(band(psd, 0, 500) / band(psd, 3000, 5000),
                                                                         rel=0.3)


@pytest.mark.parametrize("peak, limit, expect_gain", [(0.5, -1.0, 0.0), (2.0, -1.0, -1.0 - 20 * np.log10(2.0))])
def test_limit_peak_scales_down_only(peak, limit, expect_gain):
    x = np.array([0.0, peak, -0.1])
    y, gain = sa.limit_peak(x, peak_dbfs_max=limit)
    assert gain == pytest.approx(expect_gain)
    assert sa.peak_dbfs(y) <= limit + 1e-9


def _tl(phones):
    t, out = 0.0, []
    for ph, d in phones:
        out.append(Phone(ph, t, t + d))
        t += d
    return Timeline(tuple(out))


@pytest.mark.parametrize("a, v", [
    ([("sil", .05), ("B", .05), ("AA", .3), ("sil", .2)], [("sil", .05), ("G", .03), ("AA", .3), ("sil", .2)]),
    ([("sil", .2), ("D", .05), ("AA", .3)], [("sil", .02), ("B", .08), ("AA", .25), ("sil", .3)]),
])
def test_mcgurk_shift_aligns_releases(a, v):
    ta, tv = _tl(a), _tl(v)
    shift = sa.consonant_release_s(ta) - sa.consonant_release_s(tv)
    dur = ta.duration_s
    moved = sa.shift_timeline(tv, shift_s=shift, duration_s=dur)
    assert sa.consonant_release_s(moved) == pytest.approx(sa.consonant_release_s(ta))
    assert moved.phones[0].start_s == 0 and moved.phones[-1].end_s == pytest.approx(dur)


def test_no_consonant_has_no_release():
    assert sa.consonant_release_s(_tl([("sil", .1), ("AA", .3)])) is None


# ---- lists -----------------------------------------------------------------------------------
@settings(max_examples=60, deadline=None)
@given(st.lists(st.sampled_from("abcde"), min_size=1, max_size=30), st.integers(0, 2**32 - 1))
def test_order_without_repeats(keys, seed):
    n_max = max(Counter(keys).values())
    feasible = n_max <= len(keys) - n_max + 1
    rng = np.random.default_rng(seed)
    if not feasible:
        with pytest.raises(InputError):
            order_without_repeats(keys, rng=rng)
        return
    order = order_without_repeats(keys, rng=rng)
    assert sorted(order) == list(range(len(keys)))
    assert all(keys[i] != keys[j] for i, j in zip(order, order[1:]))
    assert order == order_without_repeats(keys, rng=np.random.default_rng(seed))


@pytest.mark.parametrize("n_items, n_conds", [(6, 3), (10, 6), (4, 4)])
def test_latin_square(n_items, n_conds):
    cells = [("b", f"i{i}", f"c{c}") for i in range(n_items) for c in range(n_conds)]
    cells += [("mcgurk", "x+y", "av"), ("mcgurk", "y+x", "av")]  # a one-condition block joins every list
    lists = latin_square_lists(cells)
    assert len(lists) == n_conds
    seen = Counter()
    for members in lists:
        assert sorted(cells[k][1] for k in members) == sorted([f"i{i}" for i in range(n_items)] + ["x+y", "y+x"])
        seen.update(cells[k] for k in members if cells[k][0] == "b")
    assert set(seen) == set(cells[:-2]) and set(seen.values()) == {1}
    per_list = [Counter(cells[k][2] for k in m if cells[k][0] == "b") for m in lists]
    assert all(max(c.values()) - min(c.values()) <= 1 for c in per_list)  # balanced


# ---- generated sets --------------------------------------------------------------------------
def test_manifest_rows_files_and_levels(base_runs):
    tmp, spec, r1, _, calls = base_runs
    out = tmp / "one"
    rows = _rows(out)
    assert r1.complete and r1.generated == r1.planned == len(rows) == 13
    assert calls[0] == (0, 13) and calls[-1] == (13, 13) and [d for d, _ in calls] == list(range(14))
    for r in rows.values():
        assert (out / r["video"]).is_file()
        frames = _decoded_frames(out / r["video"])
        assert len(frames) == int(r["n_frames"]) and frames[0].shape == (192, 160, 3)
        with av.open(str(out / r["video"])) as c:
            assert bool(c.streams.audio) == (r["modality"] != "v")
        if r["modality"] == "v":
            assert r["wav"] == "" and r["audio_sha256"] == ""
            continue
        pcm, sr = sf.read(out / r["wav"], dtype="int16")
        assert hashlib.sha256(pcm.tobytes()).hexdigest() == r["audio_sha256"]
        x = pcm / 32768.0
        span = sa.span_samples(float(r["speech_onset_s"]), float(r["speech_offset_s"]), sample_rate_hz=sr,
                               n_samples=x.size)
        assert sa.peak_dbfs(x) <= -1.0 + 0.01
        if r["noise"] == "none":
            assert sa.dbfs(x[span]) == pytest.approx(-25.0, abs=0.05)
    # SNR over the speech segment: the noisy WAV minus the quiet one is the noise
    quiet = next(r for r in rows.values() if r["item"] == "ba" and r["modality"] == "av" and r["noise"] == "none")
    q, sr = sf.read(out / quiet["wav"])
    span = sa.span_samples(float(quiet["speech_onset_s"]), float(quiet["speech_offset_s"]), sample_rate_hz=sr,
                           n_samples=q.size)
    for kind in ("white", "speech-shaped", "babble"):
        r = next(r for r in rows.values() if r["noise"] == kind)
        y, _ = sf.read(out / r["wav"])
        assert sa.dbfs(q[span]) - sa.dbfs((y - q)[span]) == pytest.approx(0.0, abs=0.1)
    assert next(r for r in rows.values() if r["noise"] == "babble")["babble_items"] in ("da ga", "ga da")
    # a still face in "a": every frame the same; the McGurk row is shifted by the release difference
    a_row = next(r for r in rows.values() if r["modality"] == "a")
    from synth.pipeline import Options, build_scene, render_posture
    scene = build_scene(Options(size=(160, 192)))
    still = np.ascontiguousarray(render_posture(scene, scene.net.rest_positions_mm))
    assert hashlib.sha256(still.tobytes() * int(a_row["n_frames"])).hexdigest() == a_row["frames_sha256"]
    fr = _decoded_frames(out / a_row["video"])
    assert all(np.abs(still.astype(int) - f).mean() < 6.0 for f in fr)  # equal up to draft-quality coding
    assert len({r["frames_sha256"] for r in rows.values() if r["modality"] == "a"}) == 1
    mc = next(r for r in rows.values() if r["item"] == "ba+ga")
    assert float(mc["mcgurk_shift_s"]) != 0 and mc["audio_sha256"] == quiet["audio_sha256"]
    # trial lists: every participant file, no item twice in a row
    for p in range(1, 5):
        with open(out / "lists" / f"participant_{p}.csv", newline="") as fh:
            trials = list(csv.DictReader(fh))
        assert trials and all(a["item"] != b["item"] for a, b in zip(trials, trials[1:]))


def test_reproducible_samples_frames_and_bytes(base_runs):
    tmp, *_ = base_runs
    one, two = _rows(tmp / "one"), _rows(tmp / "two")
    assert one == two  # jobs=2 and jobs=1: same ids, levels, audio and frame hashes
    # the frame hashes tell the pictures apart: one per spoken item (av and v and all noise
    # levels of an item share their frames), one for the McGurk video, one still face
    assert len({r["frames_sha256"] for r in one.values()}) == 5
    for item in ("ba", "ga", "da"):
        assert len({r["frames_sha256"] for r in one.values() if r["item"] == item and r["modality"] != "a"}) == 1
    for r in one.values():
        assert np.array_equal(sf.read(tmp / "one" / r["video"].replace(".mp4", ".wav"), dtype="int16")[0],
                              sf.read(tmp / "two" / r["video"].replace(".mp4", ".wav"), dtype="int16")[0]) \
            if r["wav"] else True
        f1, f2 = _decoded_frames(tmp / "one" / r["video"]), _decoded_frames(tmp / "two" / r["video"])
        assert all(np.array_equal(a, b) for a, b in zip(f1, f2)) and len(f1) == len(f2)
        # x264 and the AAC encoder are deterministic for the same input and settings, and the
        # mp4 muxer writes no creation time unless asked, so even the bytes agree
        assert (tmp / "one" / r["video"]).read_bytes() == (tmp / "two" / r["video"]).read_bytes()


def test_cached_speech_equals_a_fresh_process(base_runs):
    tmp, *_ = base_runs
    code = ("import hashlib; from synth.speech import tts; tts.synthesize('da'); "
            "print(hashlib.sha256(tts.synthesize('ba').audio.tobytes()).hexdigest(), "
            "hashlib.sha256(tts.synthesize(phonemes='B AA1').audio.tobytes()).hexdigest()); ")
    fresh = subprocess.run([sys.executable, "-c", "import hashlib; from synth.speech import tts; "
                            "print(hashlib.sha256(tts.synthesize('ba').audio.tobytes()).hexdigest())"],
                           capture_output=True, text=True, check=True, cwd=REPO).stdout.split()[0]
    cached = set()
    for f in (tmp / "one" / ".cache" / "speech").glob("*.npz"):
        with np.load(f) as z:
            cached.add(hashlib.sha256(z["audio"].tobytes()).hexdigest())
    assert fresh in cached
    # and why the fresh process is needed: after other speech, the same text sounds different
    after = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                           cwd=REPO).stdout.split()[0]
    assert after != fresh


def test_rerun_reuses_everything(base_runs):
    tmp, spec, *_ = base_runs
    before = {p: p.stat().st_mtime_ns for p in (tmp / "one" / "stimuli").iterdir()}
    r = run(spec, tmp / "one", jobs=1)
    assert (r.generated, r.reused, r.removed, r.complete) == (0, 13, 0, True)
    assert before == {p: p.stat().st_mtime_ns for p in (tmp / "one" / "stimuli").iterdir()}


def test_changed_spec_regenerates_exactly_the_changed(base_runs, tmp_path):
    tmp, spec, *_ = base_runs
    out = tmp_path / "out"
    import shutil
    shutil.copytree(tmp / "one", out)
    changed = _write(tmp_path, BASE.replace("snr_db: [0]", "snr_db: [-3]"))
    r = run(changed, out, jobs=1)
    assert (r.generated, r.removed, r.reused) == (3, 3, 10)
    rows = _rows(out)
    assert {r["snr_db"] for r in rows.values() if r["noise"] != "none"} == {"-3.0"}
    assert len(list((out / "stimuli").glob("*.mp4"))) == 13  # the old noisy files are gone


def test_shards_merge_to_the_unsharded_manifest(base_runs, tmp_path):
    tmp, spec, *_ = base_runs
    out = tmp_path / "sharded"
    r1 = run(spec, out, jobs=1, shard=(1, 2))
    with pytest.raises(OutputError, match=r"planned stimuli are missing"):
        merge(out)
    r2 = run(spec, out, jobs=2, shard="2/2")
    assert r1.in_shard + r2.in_shard == 13 and not r1.complete
    merge(out)
    assert _rows(out) == _rows(tmp / "one")
    assert sorted(p.name for p in (out / "lists").iterdir()) == sorted(p.name for p in (tmp / "one" / "lists").iterdir())


KILL_SPEC = textwrap.dedent("""\
    seed: 5
    render: {fps: 10, size: [160, 192], quality: draft}
    items:
      - {id: s1, text: "the boat came in"}
      - {id: s2, text: "a cold wind blew"}
    conditions:
      - modality: [av, a]
        noise: [none, white]
        snr_db: [0]
    """)


@pytest.fixture(scope="module")
def kill_clean(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("kill")
    spec = _write(tmp, KILL_SPEC)
    report = run(spec, tmp / "clean", jobs=1)
    assert report.generated == 8
    return spec, _rows(tmp / "clean")


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM, signal.SIGINT])
def test_killed_run_resumes_and_loses_nothing(tmp_path, kill_clean, sig):
    spec, clean_rows = kill_clean
    out = tmp_path / "out"
    code = f"from synth.stimuli.runner import run; run({str(spec)!r}, {str(out)!r}, jobs=1)"
    # A shell starts background jobs with SIGINT ignored, and Python then installs no handler
    # for it: the child would finish the run (seen with `.ci/run &`).  Give it the default back.
    proc = subprocess.Popen([sys.executable, "-c", code], cwd=REPO, stderr=subprocess.DEVNULL,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.monotonic() + 60
    n_before = 0
    while time.monotonic() < deadline and proc.poll() is None:
        try:
            n_before = len(json.loads((out / "manifest.json").read_text())["stimuli"])
        except (OSError, ValueError):
            n_before = 0
        if n_before >= 2:
            break
        time.sleep(0.02)
    assert proc.poll() is None, "the run finished before it could be killed"
    proc.send_signal(sig)
    proc.wait(timeout=30)
    rows = json.loads((out / "manifest.json").read_text())["stimuli"]
    assert 2 <= len(rows) < 8
    for r in rows:  # nothing listed is truncated
        assert len(_decoded_frames(out / r["video"])) == r["n_frames"]
        pcm, _ = sf.read(out / r["wav"], dtype="int16")
        assert hashlib.sha256(pcm.tobytes()).hexdigest() == r["audio_sha256"]
    rep = run(spec, out, jobs=1)
    assert rep.complete and rep.reused == len(rows) and rep.generated == 8 - len(rows)
    assert not list((out / "stimuli").glob(".*tmp*"))
    assert _rows(out) == clean_rows  # nothing lost, nothing different


@settings(max_examples=25, deadline=None)
@given(st.lists(st.sampled_from(["av", "a", "v"]), min_size=1, max_size=3, unique=True),
       st.lists(st.sampled_from(["none", "white", "speech-shaped", "babble"]), min_size=1, max_size=4, unique=True),
       st.one_of(st.none(), st.lists(st.integers(-20, 20), min_size=1, max_size=3, unique=True)),
       st.integers(1, 3))
def test_crossing_counts_or_located_error(modalities, noises, snrs, reps):
    block = f"    modality: {modalities}\n    noise: {noises}\n    repetitions: {reps}\n    babble_talkers: 2\n"
    if snrs is not None:
        block += f"    snr_db: {snrs}\n"
    text = ("items:\n  - {id: ba, text: ba}\n  - {id: ga, text: ga}\n  - {id: da, text: da}\n"
            "conditions:\n  - name: b\n" + block)
    real = [n for n in noises if n != "none"]
    if (snrs is not None and not real) or (snrs is None and real):
        with pytest.raises(DataFileError, match=r"line \d+, key conditions\.0\.(snr_db|noise)"):
            parse_spec(text)
        return
    spec = parse_spec(text)
    levels = ("none" in noises) + len(real) * len(snrs or [])
    expect = sum(("none" in noises) if m == "v" else levels for m in modalities) * 3 * reps
    assert len(spec.stimuli) == expect
    assert len({s.id for s in spec.stimuli}) == expect  # ids are unique
    assert all(s.id.startswith(s.stem + "_") for s in spec.stimuli)


def test_audio_only_black_frames_and_silent_video(tmp_path):
    spec = _write(tmp_path, "render: {fps: 10, size: [160, 192], a_video: black}\n"
                            "items: [{id: ba, text: ba}]\nconditions: {modality: [a, v]}\n")
    report = run(spec, tmp_path / "out")
    assert report.generated == 2
    rows = {r["modality"]: r for r in _rows(tmp_path / "out").values()}
    frames = _decoded_frames(tmp_path / "out" / rows["a"]["video"])
    assert max(int(f.max()) for f in frames) <= 20  # black (limited-range coding)
    assert rows["v"]["wav"] == "" and not (tmp_path / "out" / rows["v"]["video"].replace(".mp4", ".wav")).exists()


def test_loud_mix_is_scaled_down_with_a_warning_keeping_the_snr(tmp_path, caplog):
    spec = _write(tmp_path, "render: {fps: 10, size: [160, 192]}\nlevels: {speech_dbfs: -6}\n"
                            "items: [{id: ba, text: ba}]\n"
                            "conditions: {modality: [a], noise: [none, white], snr_db: [-10]}\n")
    with caplog.at_level("WARNING", logger="synth.stimuli.stimulus"):
        report = run(spec, tmp_path / "out")
    assert report.scaled >= 1 and "scaled down" in caplog.text
    rows = {r["noise"]: r for r in _rows(tmp_path / "out").values()}
    loud = rows["white"]
    assert float(loud["gain_db"]) < 0 and float(loud["peak_dbfs"]) <= -1.0 + 1e-6
    y, sr = sf.read(tmp_path / "out" / loud["wav"])
    q, _ = sf.read(tmp_path / "out" / rows["none"]["wav"])
    span = sa.span_samples(float(loud["speech_onset_s"]), float(loud["speech_offset_s"]), sample_rate_hz=sr,
                           n_samples=y.size)
    g = 10 ** (float(loud["gain_db"]) / 20)
    speech = q * g * 10 ** (float(rows["none"]["gain_db"] or 0) / -20)
    assert sa.dbfs(speech[span]) - sa.dbfs((y - speech)[span]) == pytest.approx(-10.0, abs=0.15)


def test_the_forkserver_preload_loads_the_lexicon_and_the_pool_tasks():
    """The forkserver imports its preload by name and skips one that fails to import, so a wrong
    name would only make every worker load the lexicon again, silently."""
    code = ("import importlib, sys\n"
            "from synth.stimuli.speech_cache import FORKSERVER_PRELOAD\n"
            "from synth.speech import lexicon\n"
            "assert lexicon._CURATED is None and lexicon._CMUDICT is None\n"
            "importlib.import_module(FORKSERVER_PRELOAD)\n"
            "assert lexicon._CURATED is not None and lexicon._CMUDICT is not None\n"
            "assert {'synth.stimuli.speech_cache', 'synth.stimuli.stimulus'} <= set(sys.modules)\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO)
    assert done.returncode == 0, done.stderr
