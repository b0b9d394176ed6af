"""Tests for synth/experiment.py (viseme build, section-6 experiment) and the say-fit CLI."""
from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest
import yaml

import cli
from synth.errors import InputError
from synth.experiment import (
    BORROWED, DEFAULT_GRID_DIR, DEFAULT_PHONES_DIR, Split, build_visemes, grid_ids, keyframe_baseline, read_split, rmse_mm,
    heldout_experiment, split_ids, target_frame, write_split,
)
from synth.geometry import POINT_NAMES, build_network
from synth.timing import read_timing
from synth.tracks import inner_aperture_mm
from synth.visemes import PHONEMES, load_visemes

HAVE_GRID = (DEFAULT_GRID_DIR / "index.csv").is_file()
needs_grid = pytest.mark.skipif(not HAVE_GRID, reason=f"GRID s1 not found at {DEFAULT_GRID_DIR}")
UP, LO = POINT_NAMES.index("upper_inner"), POINT_NAMES.index("lower_inner")


# ---- split ---------------------------------------------------------------------------------
@pytest.mark.parametrize("n, every", [(240, 6), (7, 2), (1, 3)])
def test_split_is_deterministic_disjoint_and_covers(n, every):
    rng = np.random.default_rng(n)
    ids = [f"u{i:03d}" for i in range(n)]
    shuffled = list(rng.permutation(ids))
    a, b = split_ids(ids, every=every), split_ids(shuffled, every=every)
    assert a == b
    assert not set(a.fitting) & set(a.heldout)
    assert sorted(a.fitting + a.heldout) == sorted(ids)
    assert len(a.heldout) == -(-n // every)


def test_split_rejects_duplicates():
    with pytest.raises(InputError, match="duplicates"):
        split_ids(["a", "b", "a"])


def test_split_round_trips(tmp_path):
    s = split_ids([f"x{i}" for i in range(30)])
    write_split(tmp_path / "split.yaml", s)
    assert read_split(tmp_path / "split.yaml") == s


@needs_grid
def test_grid_split_is_200_40_and_matches_the_recorded_file():
    s = split_ids(grid_ids(DEFAULT_GRID_DIR))
    assert (len(s.fitting), len(s.heldout)) == (200, 40)
    recorded = Path(__file__).resolve().parents[1] / "data" / "grid_s1" / "split.yaml"
    if recorded.is_file():
        assert read_split(recorded) == s


# ---- target frames -------------------------------------------------------------------------
def _toy_track(F=10):
    rest = np.zeros((7, 2))
    rest[:, 0] = np.arange(7)
    pts = np.repeat(rest[None], F, axis=0).copy()
    times = np.arange(F) * 0.04
    return rest, pts, times


@pytest.mark.parametrize("phoneme, expected", [("AA", 6), ("P", 3), ("S", 3)])
def test_target_frame_extreme_or_closure(phoneme, expected):
    rest, pts, times = _toy_track()
    pts[3, LO, 1] = pts[3, UP, 1] - 0.0     # frame 3: lips touching (least aperture)
    pts[:, LO, 1] -= 2.0                   # lips apart everywhere else
    pts[3, LO, 1] += 2.0
    pts[6, :, 1] -= 5.0                    # frame 6: furthest from rest
    valid = np.ones(10, bool)
    k = target_frame(pts, rest, times, valid, start_s=0.1, end_s=0.3, phoneme=phoneme)
    assert k == expected
    if phoneme == "P":
        assert inner_aperture_mm(pts[k:k + 1])[0] == inner_aperture_mm(pts[2:8]).min()


def test_target_frame_skips_invalid_and_handles_short_phones():
    rest, pts, times = _toy_track()
    pts[6, :, 1] -= 5.0
    valid = np.ones(10, bool)
    valid[6] = False
    assert target_frame(pts, rest, times, valid, start_s=0.1, end_s=0.3, phoneme="AA") != 6
    # a 10 ms phone between frames 2 and 3 takes the nearest frame
    assert target_frame(pts, rest, times, valid, start_s=0.085, end_s=0.095, phoneme="T") == 2
    assert target_frame(pts, rest, times, np.zeros(10, bool), start_s=0.1, end_s=0.3, phoneme="T") is None


# ---- baseline and RMSE ---------------------------------------------------------------------
def test_keyframe_baseline_interpolates_and_holds():
    mids = np.array([0.1, 0.3])
    keys = np.zeros((2, 7, 2))
    keys[1] += 4.0
    out = keyframe_baseline(mids, keys, np.array([0.0, 0.1, 0.2, 0.3, 0.5]))
    np.testing.assert_allclose(out[:, 0, 0], [0.0, 0.0, 2.0, 4.0, 4.0])
    assert out.shape == (5, 7, 2)
    with pytest.raises(InputError, match="strictly increasing"):
        keyframe_baseline(np.array([0.2, 0.2]), keys, np.array([0.0]))


def test_rmse_is_root_mean_square_point_distance():
    rng = np.random.default_rng(3)
    B = rng.normal(size=(20, 7, 2))
    A = B.copy()
    A[:, :, 0] += 3.0
    A[:, :, 1] += 4.0                 # every point 5 mm off
    per, overall = rmse_mm(A, B)
    np.testing.assert_allclose(per, 5.0)
    assert overall == pytest.approx(5.0)
    A[0] += 100.0                     # invalid frames are excluded
    valid = np.ones(20, bool)
    valid[0] = False
    assert rmse_mm(A, B, valid)[1] == pytest.approx(5.0)
    with pytest.raises(InputError):
        rmse_mm(A[:, :6], B)


def test_reused_per_frame_fits_must_cover_the_held_out_set(tmp_path):
    # (a) taken from an earlier run (bench/experiment.py --reuse-fits) must name every utterance
    with pytest.raises(InputError, match="lack 1 held-out utterances"):
        heldout_experiment(tmp_path, None, split=Split(("f",), ("h1", "h2")), workers=1,
                           reuse={"h1": (np.zeros((3, 7, 2)), 0.0, 0)})


# ---- build on a tiny subset ----------------------------------------------------------------
@needs_grid
def test_build_visemes_on_two_utterances_writes_a_loadable_table(tmp_path):
    s = split_ids(grid_ids(DEFAULT_GRID_DIR))
    out = tmp_path / "visemes.yaml"
    doc = build_visemes(DEFAULT_GRID_DIR, out, split=Split(s.fitting[:2], s.heldout[:1]), workers=1,
                        max_tokens=2, command="test")
    table = load_visemes(build_network().controls, out)
    assert set(table.vectors) == set(PHONEMES)
    raw = yaml.safe_load(out.read_text())
    assert raw["generated_by"] == "test" and raw["generated_on"]
    assert raw["alignments"] == "data/grid_s1/phones"  # which phone times the keys were fitted on
    fitted = [p for p, m in table.meta.items() if m["source"] == "fitted: GRID s1 fitting set"]
    assert fitted and all(table.meta[p]["tokens"] >= 1 and table.meta[p]["residual_mm"] >= 0 for p in fitted)
    assert all(table.meta[p]["tokens"] <= 2 for p in fitted)
    for ph in BORROWED:
        assert table.meta[ph]["source"] != "fitted: GRID s1 fitting set"
    np.testing.assert_array_equal(table.vector("sil"), 0.0)
    assert doc["visemes"].keys() == raw["visemes"].keys()
    # the articulatory timing fitted on the same two utterances, one entry per boundary pair seen
    pairs = raw["boundary_shifts"]["pairs"]
    assert pairs and table.boundary_shifts_s.keys() == {tuple(k.split()) for k in pairs}
    n_boundaries = sum(len(read_timing(DEFAULT_PHONES_DIR / f"{u}.lab").phones) - 1 for u in s.fitting[:2])
    assert sum(e["tokens"] for e in pairs.values()) == n_boundaries



@needs_grid
def test_synthesis_corrections_lower_the_models_error_where_they_were_fitted(tmp_path, monkeypatch):
    """Analysis by synthesis of the keys and of the boundary shifts: the model driven by the
    corrected table misses the fitting utterances' points by less than driven by the
    uncorrected one; the corrected shifts alone lower its error (same vectors, the corrections
    taken back out); the critical phonemes keep their vectors."""
    from synth import coarticulation as co
    from synth import experiment
    from synth.experiment import _model_residual, lagged_params

    # two utterances see each class pair once or twice: let every pair be corrected
    monkeypatch.setattr(experiment, "SHIFT_CORRECTION_MIN_TOKENS", 1)
    s = split_ids(grid_ids(DEFAULT_GRID_DIR))
    split = Split(s.fitting[:2], s.heldout[:1])
    tables, docs = {}, {}
    for on in (False, True):
        out = tmp_path / f"v{on}.yaml"
        docs[on] = build_visemes(DEFAULT_GRID_DIR, out, split=split, workers=1, max_tokens=2, command="test",
                                 synthesis_correction=on, shift_correction=on)
        assert ("synthesis_correction" in docs[on]["fit"]) == on
        assert ("model_correction" in docs[on]["boundary_shifts"]) == on
        tables[on] = load_visemes(build_network().controls, out)

    def sse(table, shifts):
        total = 0.0
        for uid in split.fitting:
            *_, error = _model_residual((str(DEFAULT_GRID_DIR), str(DEFAULT_PHONES_DIR), uid, table.names,
                                         table.vectors, shifts, co.DEFAULT, lagged_params(), None))
            total += float(np.sum(error ** 2))
        return total

    assert sse(tables[True], tables[True].boundary_shifts_s) < sse(tables[False], tables[False].boundary_shifts_s)
    pairs = docs[True]["boundary_shifts"]["pairs"]
    moved = {tuple(k.split()): e["model_correction_s"] for k, e in pairs.items() if e["model_correction_s"]}
    assert moved  # some pair moved, or the comparison below tests nothing
    uncorrected = {k: v - moved.get(k, 0.0) for k, v in tables[True].boundary_shifts_s.items()}
    assert sse(tables[True], tables[True].boundary_shifts_s) < sse(tables[True], uncorrected)
    for p in co.CRITICAL:
        np.testing.assert_array_equal(tables[True].vector(p), tables[False].vector(p))

# ---- CLI -----------------------------------------------------------------------------------
def test_say_fit_recovers_a_synthesized_track(tmp_path, capsys):
    from synth.pipeline import Options, say
    track = tmp_path / "t.csv"
    # (a .wav output writes no track: pipeline.animate returns before rendering)
    say(phonemes="P AA", output=tmp_path / "a.mp4",
        options=Options(track=track, fps=10, size=(160, 120), quality="draft", audio=False))
    out = tmp_path / "fit.csv"
    assert cli.fit_main([str(track), "-o", str(out), "-q"]) == 0
    msg = capsys.readouterr().out
    assert "mean residual" in msg
    with open(out, newline="") as fh:
        rows = list(csv.DictReader(fh))
    res = np.array([float(r["residual_mm"]) for r in rows if r["residual_mm"]])
    assert res.size >= 3
    # The model's own postures, but mid-transition (with velocities) and read back with the rest
    # pose taken from the track's last frames, which at 10 fps have not fully settled: 0.3 mm
    # median in this setup, against 0.8 mm on real GRID frames.
    assert np.median(res) < 0.5


@pytest.mark.parametrize("argv, message", [
    (["missing.csv", "-o", "x.csv"], "say-fit: error:"),
    (["--build-visemes", "/nonexistent/grid", "--out", "x"], "say-fit: error:"),
])
def test_say_fit_errors_are_one_line_exit_2(tmp_path, capsys, argv, message):
    assert cli.fit_main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(message) and "\n" not in err


@needs_grid
@pytest.mark.parametrize("method", ["hmm", "dtw"])
def test_say_fit_writes_alignments(tmp_path, capsys, method):
    import os
    grid = tmp_path / "grid"
    grid.mkdir()
    lines = (DEFAULT_GRID_DIR / "index.csv").read_text().splitlines()
    (grid / "index.csv").write_text("\n".join([lines[0], *lines[1:4]]) + "\n")
    for sub in ("tracks", "audio"):
        os.symlink(DEFAULT_GRID_DIR / sub, grid / sub)
    out = tmp_path / "phones"
    assert cli.fit_main(["--write-alignments", str(grid), "--out", str(out), "--method", method, "-q"]) == 0
    assert "3 alignments" in capsys.readouterr().out
    assert sorted(p.stem for p in out.glob("*.lab")) == sorted(ln.split(",")[0] for ln in lines[1:4])


def test_say_fit_rejects_an_unknown_alignment_method(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.fit_main(["--write-alignments", "grid", "--out", "x", "--method", "viterbi"])
    assert exc.value.code == 2 and "hmm" in capsys.readouterr().err


def test_say_fit_needs_exactly_one_mode(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.fit_main(["--out", "x"])
    assert exc.value.code == 2


def test_median_target_puts_lips_in_contact_only_within_tracker_noise():
    from synth.experiment import CONTACT_NOISE_MM, _median_target
    rest = np.zeros((7, 2))
    rng = np.random.default_rng(5)
    closed = rng.normal(0.0, 0.05, size=(9, 7, 2))
    closed[:, 4, 1] += 0.1          # upper lip a little above the lower: tracker noise
    target = _median_target(rest, closed)
    assert target[4, 1] == target[5, 1]
    np.testing.assert_allclose(target[[0, 1, 2, 3, 6]], np.median(closed, axis=0)[[0, 1, 2, 3, 6]])
    apart = closed.copy()
    apart[:, 4, 1] += 2 * CONTACT_NOISE_MM
    target = _median_target(rest, apart)
    assert target[4, 1] - target[5, 1] > CONTACT_NOISE_MM
