"""Tests for synth/fitting (the GRID split, the viseme build and its refinement, the section-6 experiment) and
the say-fit CLI."""
from __future__ import annotations

import csv
import re
from pathlib import Path

import numpy as np
import pytest
import yaml

import cli
from synth.core.errors import InputError
from synth.fitting.build import BORROWED, build_visemes
from synth.fitting.experiment import heldout_experiment, keyframe_baseline, rmse_mm
from synth.fitting.split import DEFAULT_PHONES_DIR, Split, grid_ids, read_split, split_ids, write_split
from synth.fitting.targets import target_frame
from synth.model.geometry import build_network
from synth.formats import read_timing
from synth.core.landmarks import (
    CHIN, CORNER_LEFT, CORNER_RIGHT, LOWER_INNER, LOWER_OUTER, UPPER_INNER, UPPER_OUTER, X, Y, inner_aperture_mm,
)
from synth.articulation.visemes import PHONEMES, load_visemes

from shared_data import GRID_DIR, needs_shared

needs_grid = needs_shared("grid_s1/index.csv", "grid_s1/tracks")
REPO_TABLE = Path(__file__).resolve().parents[1] / "visemes" / "visemes.yaml"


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
    s = split_ids(grid_ids(GRID_DIR))
    assert (len(s.fitting), len(s.heldout)) == (200, 40)
    recorded = Path(__file__).resolve().parents[1] / "data" / "grid_s1" / "split.yaml"
    if recorded.is_file():
        assert read_split(recorded) == s


# ---- target frames -------------------------------------------------------------------------
def _toy_track(F=10):
    rest = np.zeros((7, 2))
    rest[:, X] = np.arange(7)
    pts = np.repeat(rest[None], F, axis=0).copy()
    times = np.arange(F) * 0.04
    return rest, pts, times


@pytest.mark.parametrize("phoneme, expected", [("AA", 6), ("P", 3), ("S", 3)])
def test_target_frame_extreme_or_closure(phoneme, expected):
    rest, pts, times = _toy_track()
    pts[3, LOWER_INNER, Y] = pts[3, UPPER_INNER, Y] - 0.0   # frame 3: lips touching (least aperture)
    pts[:, LOWER_INNER, Y] -= 2.0                           # lips apart everywhere else
    pts[3, LOWER_INNER, Y] += 2.0
    pts[6, :, Y] -= 5.0                                     # frame 6: furthest from rest
    valid = np.ones(10, bool)
    k = target_frame(pts, rest, times, valid, start_s=0.1, end_s=0.3, phoneme=phoneme)
    assert k == expected
    if phoneme == "P":
        assert inner_aperture_mm(pts[k:k + 1])[0] == inner_aperture_mm(pts[2:8]).min()


def test_target_frame_skips_invalid_and_handles_short_phones():
    rest, pts, times = _toy_track()
    pts[6, :, Y] -= 5.0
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
    np.testing.assert_allclose(out[:, CORNER_LEFT, X], [0.0, 0.0, 2.0, 4.0, 4.0])
    assert out.shape == (5, 7, 2)
    with pytest.raises(InputError, match="strictly increasing"):
        keyframe_baseline(np.array([0.2, 0.2]), keys, np.array([0.0]))


def test_rmse_is_root_mean_square_point_distance():
    rng = np.random.default_rng(3)
    B = rng.normal(size=(20, 7, 2))
    A = B.copy()
    A[:, :, X] += 3.0
    A[:, :, Y] += 4.0                 # every point 5 mm off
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
    s = split_ids(grid_ids(GRID_DIR))
    out = tmp_path / "visemes.yaml"
    doc = build_visemes(GRID_DIR, out, split=Split(s.fitting[:2], s.heldout[:1]), workers=1,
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
    from synth.articulation import coarticulation as co
    from synth.fitting import boundary_shifts
    from synth.fitting.drive import lagged_params, model_residual

    # two utterances see each class pair once or twice: let every pair be corrected
    monkeypatch.setattr(boundary_shifts, "SHIFT_CORRECTION_MIN_TOKENS", 1)
    s = split_ids(grid_ids(GRID_DIR))
    split = Split(s.fitting[:2], s.heldout[:1])
    tables, docs = {}, {}
    for on in (False, True):
        out = tmp_path / f"v{on}.yaml"
        docs[on] = build_visemes(GRID_DIR, out, split=split, workers=1, max_tokens=2, command="test",
                                 synthesis_correction=on, shift_correction=on)
        assert ("synthesis_correction" in docs[on]["fit"]) == on
        assert ("model_correction" in docs[on]["boundary_shifts"]) == on
        tables[on] = load_visemes(build_network().controls, out)

    def sse(table, shifts):
        total = 0.0
        for uid in split.fitting:
            *_, error = model_residual((str(GRID_DIR), str(DEFAULT_PHONES_DIR), uid, table.names,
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


# ---- refinement in control space ------------------------------------------------------------
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_bounded_step_is_least_squares_within_its_bounds(seed):
    from scipy.optimize import lsq_linear
    from synth.fitting.refine import _bounded_step
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(60, 8)) * rng.uniform(0.1, 10.0, 8)  # badly scaled columns
    r = rng.normal(size=60)
    free = _bounded_step(A.T @ A, A.T @ r, np.full(8, -np.inf), np.full(8, np.inf), damping=0.0)
    np.testing.assert_allclose(free, np.linalg.lstsq(A, r, rcond=None)[0], rtol=1e-5, atol=1e-7)
    lo, hi = -0.2 * np.abs(free), 0.5 * np.abs(free)
    got = _bounded_step(A.T @ A, A.T @ r, lo, hi, damping=0.0)
    want = lsq_linear(A, r, bounds=(lo, hi), tol=1e-12).x
    assert np.all(got >= lo) and np.all(got <= hi)
    np.testing.assert_allclose(got, want, atol=1e-5 * np.abs(free).max())
    # damping shortens the step and keeps it a descent direction
    damped = _bounded_step(A.T @ A, A.T @ r, np.full(8, -np.inf), np.full(8, np.inf), damping=1.0)
    assert np.linalg.norm(damped) < np.linalg.norm(free) and damped @ (A.T @ r) > 0
    # the prior is a ridge: least squares with sqrt(prior) I appended to A (and zeros to r)
    prior = rng.uniform(0.0, 50.0, 8)
    ridged = _bounded_step(A.T @ A, A.T @ r, lo, hi, damping=0.0, prior=prior)
    want = lsq_linear(np.vstack([A, np.diag(np.sqrt(prior))]), np.r_[r, np.zeros(8)], bounds=(lo, hi), tol=1e-12).x
    np.testing.assert_allclose(ridged, want, atol=1e-5 * np.abs(free).max())


@pytest.mark.parametrize("kwargs, message", [
    ({"every": 0}, "every = 0; expected an integer >= 1"),
    ({"every": 1.5}, "every = 1.5; expected an integer >= 1"),
    ({"prior": -1.0}, "prior = -1.0; expected a finite number >= 0"),
    ({"prior": float("nan")}, "prior = nan; expected a finite number >= 0"),
    ({"prior": True}, "prior = True; expected a finite number >= 0"),
    ({"every": True}, "every = True; expected an integer >= 1"),
])
def test_refinement_rejects_bad_settings_before_any_work(tmp_path, kwargs, message):
    from synth.fitting.refine import refine_visemes
    with pytest.raises(InputError, match=re.escape(message)):
        refine_visemes(tmp_path, REPO_TABLE, tmp_path / "out.yaml", **kwargs)
    assert not (tmp_path / "out.yaml").exists()


def test_objective_rows_are_the_points_then_the_weighted_lip_measures():
    from synth.fitting.boundary_shifts import lip_measures
    from synth.fitting.refine import _objective_rows
    P = np.random.default_rng(3).normal(size=(5, 7, 2))
    got = P.reshape(5, 14) @ _objective_rows(2.0).T
    np.testing.assert_allclose(got[:, :14], P.reshape(5, 14))
    np.testing.assert_allclose(got[:, 14:], np.sqrt(2.0) * lip_measures(P))


@needs_grid
def test_refinement_lowers_the_models_error_where_it_was_fitted(tmp_path, capsys):
    """One Gauss-Newton step in control space from the packaged table, on two fitting
    utterances (through the CLI): the model driven by the refined table misses their points
    and lip measures by less; P B M F V and sil keep their vectors; every vector stays in
    bounds; the table records the step and both commands."""
    from synth.articulation import coarticulation as co
    from synth.fitting.drive import lagged_params, model_residual
    from synth.fitting.refine import REFINE_EVERY, REFINE_MEASURE_WEIGHT, _objective_rows
    from synth.articulation.visemes import load_visemes
    s = split_ids(grid_ids(GRID_DIR))
    uids = s.fitting[:2]
    grid = tmp_path / "grid"
    (grid / "tracks").mkdir(parents=True)
    lines = (GRID_DIR / "index.csv").read_text().splitlines()
    (grid / "index.csv").write_text("\n".join([lines[0], *[ln for ln in lines[1:] if ln.split(",")[0] in uids]]) + "\n")
    for uid in uids:
        for ext in (".csv", ".align"):
            if (GRID_DIR / "tracks" / f"{uid}{ext}").exists():
                (grid / "tracks" / f"{uid}{ext}").symlink_to(GRID_DIR / "tracks" / f"{uid}{ext}")
    out = tmp_path / "refined.yaml"
    assert cli.fit_main(["--refine-visemes", str(REPO_TABLE), "--grid", str(grid), "--out", str(out), "--workers", "1",
                         "-q"]) == 0
    assert "control-space step" in capsys.readouterr().out
    refined_on = split_ids(grid_ids(grid)).fitting[::REFINE_EVERY]  # as refine_visemes splits that index
    assert refined_on
    controls = build_network().controls
    before, after = load_visemes(controls, REPO_TABLE), load_visemes(controls, out)
    raw = yaml.safe_load(out.read_text())
    assert raw["generated_by"].endswith(f"&& say-fit --refine-visemes {REPO_TABLE} --grid {grid} --out {out} "
                                        "--workers 1 -q")
    assert "Gauss-Newton" in raw["fit"]["control_refinement"]
    rows = _objective_rows(REFINE_MEASURE_WEIGHT)

    def error(table):
        total = 0.0
        for uid in refined_on:
            *_, miss = model_residual((str(GRID_DIR), str(DEFAULT_PHONES_DIR), uid, table.names,
                                        table.vectors, table.boundary_shifts_s, co.DEFAULT, lagged_params(), None))
            total += float(np.sum((miss.reshape(-1, 14) @ rows.T) ** 2))
        return total

    assert error(after) < 0.97 * error(before)
    for p in co.CRITICAL | {"sil"}:
        np.testing.assert_array_equal(after.vector(p), before.vector(p))
    assert any(not np.array_equal(after.vector(p), before.vector(p)) for p in ("AA", "IY", "UW", "T"))
    for p in PHONEMES:
        assert np.all(after.vector(p) >= controls.lower) and np.all(after.vector(p) <= controls.upper)


# ---- CLI -----------------------------------------------------------------------------------
def test_say_fit_recovers_a_synthesized_track(tmp_path, capsys):
    from synth.pipeline import Options, say
    track = tmp_path / "t.csv"
    # (a .wav output takes no track: it is refused before any work)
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
    (["--refine-visemes", "/nonexistent/visemes.yaml", "--out", "x"], "say-fit: error: cannot read data file"),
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
    lines = (GRID_DIR / "index.csv").read_text().splitlines()
    (grid / "index.csv").write_text("\n".join([lines[0], *lines[1:4]]) + "\n")
    for sub in ("tracks", "audio"):
        os.symlink(GRID_DIR / sub, grid / sub)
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
    from synth.fitting.targets import CONTACT_NOISE_MM, median_target
    rest = np.zeros((7, 2))
    rng = np.random.default_rng(5)
    closed = rng.normal(0.0, 0.05, size=(9, 7, 2))
    closed[:, UPPER_INNER, Y] += 0.1    # upper lip a little above the lower: tracker noise
    target = median_target(rest, closed)
    assert target[UPPER_INNER, Y] == target[LOWER_INNER, Y]
    others = [CORNER_LEFT, CORNER_RIGHT, UPPER_OUTER, LOWER_OUTER, CHIN]
    np.testing.assert_allclose(target[others], np.median(closed, axis=0)[others])
    apart = closed.copy()
    apart[:, UPPER_INNER, Y] += 2 * CONTACT_NOISE_MM
    target = median_target(rest, apart)
    assert target[UPPER_INNER, Y] - target[LOWER_INNER, Y] > CONTACT_NOISE_MM
