"""Tests for synth/fitting/{fit,search,static,dynamic}.py: the per-frame Nelder-Mead parameter determination (section 5.3)."""
from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

import synth.fitting.static as static_module
from synth.core.controls import ControlSchedule
from synth.model.dynamics import Simulator, State, simulate
from synth.model.equilibrium import equilibrium
from synth.core.errors import InputError, OutputError
from synth.core.landmarks import CHIN, CORNER_LEFT, CORNER_RIGHT, LOWER_INNER, LOWER_OUTER, X, Y
from synth.fitting.dynamic import fit_dynamic
from synth.fitting.fit import FitResult, network_for_track, rest_offset_mm, write_fit_csv
from synth.fitting.search import PRECISE_SEARCH, SearchOptions
from synth.fitting.static import fit_static
from synth.fitting.tracks import read_track

from shared_data import GRID_DIR, needs_shared


DATA = Path(__file__).resolve().parent / "data" / "tracks"
#: A cheap search for tests that check bookkeeping, not accuracy.
QUICK = SearchOptions(xatol=0.1, fatol_mm=0.01, restarts=0, max_evaluations=150)
#: Cheaper still for the dynamic fit, whose evaluations (one-frame simulations) cost 10x more.
TINY = SearchOptions(xatol=0.1, fatol_mm=0.01, restarts=0, max_evaluations=40)


def random_vector(net, seed: int) -> np.ndarray:
    """An in-bounds vector with about 30 % of the controls at rest (as in speech)."""
    rng = np.random.default_rng(seed)
    u = rng.uniform(net.controls.lower, net.controls.upper)
    u[rng.random(u.size) < 0.3] = 0.0
    return u


def point_errors(result: FitResult, target: np.ndarray) -> np.ndarray:
    return np.linalg.norm(result.postures - target, axis=-1)


def effort(net, u: np.ndarray) -> float:
    z = (u - net.controls.rest()) / (net.controls.upper - net.controls.lower)
    return float(z @ z)


# --------------------------------------------------------------------------------------------
# static fit: recovery, bounds, regularisation
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("source", ["seed0", "seed1", "AA", "UW"])
def test_static_fit_recovers_a_synthesized_posture(net, table, source):
    u_true = random_vector(net, int(source[4:])) if source.startswith("seed") else table.vector(source)
    target = net.landmarks(equilibrium(net, u_true))
    r = fit_static(net, target[None], regularisation=0.0, options=PRECISE_SEARCH)
    assert point_errors(r, target[None]).max() < 0.05
    assert r.residual_mm[0] < 0.05
    assert r.residual_frac[0] == pytest.approx(r.residual_mm[0] / 50.0)
    # the reported posture is the equilibrium of the reported vector
    assert np.allclose(net.landmarks(equilibrium(net, r.controls[0])), r.postures[0], atol=1e-4)


def test_every_tried_vector_is_within_bounds(net, monkeypatch):
    """Unreachable targets (mouth 80 mm wide, chin 30 mm below its range) push the search to
    the bounds; no vector it tries, nor the result, leaves them."""
    seen = []
    real = static_module.equilibrium

    def spy(net_, u=None, **kw):
        seen.append(np.array(u, float))
        return real(net_, u, **kw)

    monkeypatch.setattr(static_module, "equilibrium", spy)
    target = net.landmarks(net.rest_positions_mm).copy()
    target[CORNER_LEFT, X], target[CORNER_RIGHT, X] = -40.0, 40.0
    target[[LOWER_OUTER, LOWER_INNER, CHIN], Y] -= 30.0
    r = fit_static(net, np.stack([target, target]), regularisation=0.0)
    tried = np.array(seen)
    lo, hi = net.controls.lower, net.controls.upper
    assert len(tried) > 100
    assert np.all(tried >= lo) and np.all(tried <= hi)
    assert np.all(r.controls >= lo) and np.all(r.controls <= hi)
    jaw = net.controls.index("jaw_mm")
    assert r.controls[:, jaw].min() > 0.95 * hi[jaw]  # the chin target is out of reach: jaw wide open


def test_regularisation_towards_rest_lowers_effort_at_little_cost(net):
    """From an exact but effortful solution, the ridge moves along the flat directions towards
    rest: effort drops, the fit stays within a small distance; without it the search stays."""
    u_true = random_vector(net, 7)
    target = net.landmarks(equilibrium(net, u_true))[None]
    off = fit_static(net, target, regularisation=0.0, x0=u_true)
    on = fit_static(net, target, regularisation=1.0, x0=u_true)
    assert off.residual_mm[0] < 1e-3
    assert effort(net, on.controls[0]) < 0.7 * effort(net, u_true)
    assert on.residual_mm[0] >= off.residual_mm[0]
    assert on.residual_mm[0] < 0.1  # a full-range control costs 1 mm of total distance: 0.14 mm mean
    assert on.objective[0] < off.objective[0] + 1.0 * effort(net, u_true)


def test_regularisation_towards_previous_keeps_the_previous_vector(net):
    """With ``towards="previous"`` an exact solution equal to the reference is kept."""
    u_true = random_vector(net, 7)
    target = net.landmarks(equilibrium(net, u_true))[None]
    prev = fit_static(net, target, regularisation=1.0, towards="previous", x0=u_true)
    rest = fit_static(net, target, regularisation=1.0, towards="rest", x0=u_true)
    span = net.controls.upper - net.controls.lower
    assert np.max(np.abs(prev.controls[0] - u_true) / span) < 0.02
    assert np.max(np.abs(rest.controls[0] - u_true) / span) > 0.1


def test_registered_rest_pose_fits_exactly():
    track = read_track(DATA / "bbaf2n.csv")
    net = network_for_track(track.rest_mm)
    off = rest_offset_mm(net, track.rest_mm)
    assert np.abs(off).max() > 0.5  # the face's own asymmetry, which the model cannot show
    r = fit_static(net, (track.rest_mm - off)[None])
    assert r.residual_mm[0] < 1e-3
    assert np.allclose(r.controls[0], net.controls.rest())


#: The fit figure of docs/fitting.md: `python bench/fit_speed.py --frames 25 --regs 0.3` (static rows), the
#: mean residual over three GRID s1 tracks.  Measured per track (mm): bbaf2n 0.688, lbid2n 0.830,
#: pgid4n 0.849; mean 0.789, which README gives as 0.80.
README_FIT_TRACKS = {"bbaf2n": 0.688, "lbid2n": 0.830, "pgid4n": 0.849}


@needs_shared(*(f"grid_s1/tracks/{name}.csv" for name in README_FIT_TRACKS))
def test_real_tracks_fit_to_readmes_mean_residual():
    """docs/fitting.md: "mean residual 0.80 mm ... on three real tracks", measured as README's command
    does (first 25 frames of each, static, default regularisation and search).  This is the
    cheapest faithful measurement: the frames warm-start from each other, so fewer or other
    frames are a different quantity; it costs 75 static fits (about 20 s at README's 4.1
    frames/s)."""
    residuals = {}
    for name in README_FIT_TRACKS:
        track = read_track(GRID_DIR / "tracks" / f"{name}.csv")
        net = network_for_track(track.rest_mm)
        r = fit_static(net, track.points_mm[:25], valid=track.valid[:25])
        assert r.fitted.all()
        residuals[name] = r.mean_residual_mm
    assert residuals == pytest.approx(README_FIT_TRACKS, abs=0.03)
    assert np.mean(list(residuals.values())) <= 0.805  # README's 0.80, to its rounding


# --------------------------------------------------------------------------------------------
# invalid frames, progress, validation
# --------------------------------------------------------------------------------------------
def _four_frames(net, table):
    t = np.stack([net.landmarks(equilibrium(net, table.vector(p))) for p in ("AA", "AA", "UW", "UW")])
    t[1] = np.nan
    return t


@pytest.mark.parametrize("mode", ["static", "dynamic"])
def test_invalid_frames_stay_nan(net, table, mode):
    target = _four_frames(net, table)
    valid = np.array([True, False, True, False])  # frame 1 is NaN, frame 3 finite but not valid
    calls = []
    kw = dict(valid=valid, options=QUICK if mode == "static" else TINY, progress=lambda d, n: calls.append((d, n)))
    r = fit_static(net, target, **kw) if mode == "static" else fit_dynamic(net, target, fps=25.0, **kw)
    assert r.fitted.tolist() == [True, False, True, False]
    for name in ("controls", "residual_mm", "residual_frac", "postures", "positions_mm", "objective"):
        arr = getattr(r, name)
        assert np.all(np.isnan(arr[[1, 3]])), name
        assert np.all(np.isfinite(arr[[0, 2]])), name
    assert r.n_evaluations[[1, 3]].tolist() == [0, 0] and np.all(r.n_evaluations[[0, 2]] > 0)
    assert calls[-1] == (4, 4) and [d for d, _ in calls] == sorted(d for d, _ in calls)


def test_dynamic_carries_the_state_across_an_invalid_frame(net, table):
    """Frame 2 is fitted from the state after holding frame 0's vector over frame 1: a fit
    with frame 1 present ends elsewhere (the carried state is not the frame-1 fit's)."""
    target = _four_frames(net, table)[:3]
    gap = fit_dynamic(net, target, fps=25.0, options=TINY)
    target_full = target.copy()
    target_full[1] = target[2]
    full = fit_dynamic(net, target_full, fps=25.0, options=TINY)
    assert np.isfinite(gap.controls[2]).all()
    assert not np.allclose(gap.positions_mm[2], full.positions_mm[2], atol=1e-3)


def test_dynamic_holds_the_last_fitted_vector_over_an_invalid_frame(net, table):
    """Frame 2's posture is frame 0's state driven one interval by frame 0's vector (the gap),
    then one by frame 2's: replayed step by step, the simulation lands on the fitted positions."""
    target = _four_frames(net, table)[:3]
    r = fit_dynamic(net, target, fps=25.0, options=TINY)
    dt = 1.0 / 25.0
    schedule = ControlSchedule.constant(net.controls.rest(), net.controls.names)
    state = State(0.0, r.positions_mm[0].copy(), np.zeros((net.n_bodies, 2)))
    for u in (r.controls[0], r.controls[2]):
        sim = Simulator(net, schedule, state=state)
        sim.step(net.controls.expand(u), dt)
        state = State(state.time_s + dt, sim.X, sim.V)
    np.testing.assert_allclose(state.positions_mm, r.positions_mm[2], atol=1e-9)


def test_no_valid_frames_gives_all_nan(net):
    r = fit_dynamic(net, np.full((3, 7, 2), np.nan), fps=25.0)
    assert not r.fitted.any() and np.isnan(r.mean_residual_mm)


@pytest.mark.parametrize("call, fragment", [
    (lambda n: fit_static(n, np.zeros((3, 6, 2))), "(3, 6, 2)"),
    (lambda n: fit_static(n, np.zeros((7, 2))), "(7, 2)"),
    (lambda n: fit_static(n, np.full((2, 7, 2), np.nan), valid=[True, False]), "frame 0"),
    (lambda n: fit_static(n, np.zeros((2, 7, 2)), valid=[True]), "(1,)"),
    (lambda n: fit_static(n, np.zeros((1, 7, 2)), regularisation=-1.0), "-1.0"),
    (lambda n: fit_static(n, np.zeros((1, 7, 2)), towards="next"), "'next'"),
    (lambda n: fit_static(n, np.zeros((1, 7, 2)), x0=np.full(n.controls.size, 2.0)), "2.0"),
    (lambda n: fit_static(n, np.zeros((1, 7, 2)), options={"xatol": 1}), "dict"),
    (lambda n: fit_dynamic(n, np.zeros((1, 7, 2)), fps=0.0), "fps = 0.0"),
    (lambda n: fit_dynamic(n, np.zeros((1, 7, 2)), fps=25.0, integrator="rk4"), "'rk4'"),
    (lambda n: fit_dynamic(n, np.zeros((1, 7, 2)), fps=25.0,
                           initial_state=State(0.0, np.zeros((3, 2)), np.zeros((3, 2)))), "(3, 2)"),
    (lambda n: SearchOptions(initial_step=0.0), "initial_step"),
    (lambda n: SearchOptions(max_evaluations=5), "max_evaluations"),
    (lambda n: SearchOptions(smoothing_mm=-0.1), "smoothing_mm"),
])
def test_bad_input_raises_input_error_naming_the_value(net, call, fragment):
    with pytest.raises(InputError) as err:
        call(net)
    assert fragment in str(err.value)


def test_fit_result_is_read_only(net):
    r = fit_static(net, net.landmarks(net.rest_positions_mm)[None], options=QUICK)
    with pytest.raises(ValueError):
        r.controls[0, 0] = 1.0
    with pytest.raises(AttributeError):
        r.mode = "dynamic"


# --------------------------------------------------------------------------------------------
# dynamic fit
# --------------------------------------------------------------------------------------------
def test_dynamic_fit_recovers_a_simulated_track(net, table):
    """A track simulated from a known schedule (a new vector at every frame, on the way from
    rest to AA) is matched by the dynamic fit, which starts from the same state."""
    fps = 25.0
    dt = 1.0 / fps
    u0, u1 = table.vector("sil"), table.vector("AA")
    vectors = np.array([u0 + (k + 1) / 4.0 * (u1 - u0) for k in range(2)])
    X0 = equilibrium(net, u0)
    start = State(0.0, X0, np.zeros_like(X0))
    sched = ControlSchedule(np.arange(2) * dt, vectors, net.controls.names)
    sim = simulate(net, sched, np.arange(3) * dt, state=start)
    target = net.landmarks(sim.positions_mm[1:])
    r = fit_dynamic(net, target, fps=fps, initial_state=start, x0=u0, regularisation=0.0)
    assert point_errors(r, target).max() < 0.05
    assert r.mode == "dynamic"
    # the frames are not the equilibria of their vectors (the lips lag), so this is dynamics
    moving = net.landmarks(equilibrium(net, vectors[0]))
    assert np.linalg.norm(target[0] - moving, axis=-1).max() > 0.2


# --------------------------------------------------------------------------------------------
# CSV output
# --------------------------------------------------------------------------------------------
def test_write_fit_csv_round_trips(net, table, tmp_path):
    target = _four_frames(net, table)[:3]
    r = fit_static(net, target, options=QUICK)
    times = np.array([0.0, 0.04, 0.08])
    path = tmp_path / "fit.csv"
    write_fit_csv(path, r, times, net.controls.names)
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["frame", "time_s", *(f"u_{n}" for n in net.controls.names), "residual_mm", "residual_frac"]
    assert len(rows) == 4
    assert rows[2][2:] == [""] * (net.controls.size + 2)  # the NaN frame
    back = np.array([[float(c) for c in row[2:-2]] for row in (rows[1], rows[3])])
    assert np.allclose(back, r.controls[[0, 2]], rtol=1e-5, atol=1e-6)
    assert float(rows[3][-2]) == pytest.approx(r.residual_mm[2], abs=1e-6)
    assert [p.name for p in tmp_path.iterdir()] == ["fit.csv"]  # no temporary file left


def test_write_fit_csv_errors(net, tmp_path):
    r = fit_static(net, net.landmarks(net.rest_positions_mm)[None], options=QUICK)
    with pytest.raises(InputError, match=r"\(2,\)"):
        write_fit_csv(tmp_path / "a.csv", r, np.zeros(2), net.controls.names)
    with pytest.raises(InputError, match="3 control names"):
        write_fit_csv(tmp_path / "a.csv", r, np.zeros(1), ("a", "b", "c"))
    with pytest.raises(OutputError, match="does not exist"):
        write_fit_csv(tmp_path / "missing" / "a.csv", r, np.zeros(1), net.controls.names)
    assert list(tmp_path.iterdir()) == []
