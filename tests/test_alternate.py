"""Tests for the identification's measures-and-closure objective (synth.fitting.identify) and
the alternation of the identification with the key fit (synth.fitting.alternate)."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from synth.articulation.visemes import VisemeTable, load_visemes
from synth.core.errors import InputError
from synth.core.landmarks import LOWER_INNER, UPPER_INNER, Y
from synth.core.timeline import Phone, Timeline
from synth.fitting import alternate as alt
from synth.fitting import identify
from synth.fitting.arms import ArmKeys
from synth.fitting.identify import CLOSURE_WEIGHT, Objective, closure_excess
from synth.fitting.split import DEFAULT_PHONES_DIR, grid_ids, split_ids
from synth.model.geometry import build_network
from synth.model.spec import DynamicsSpec, load_muscle_model

from shared_data import GRID_DIR, needs_shared


def test_closure_excess_measures_each_bilabial_beyond_contact():
    """Per P, B, M: its least inner aperture on the grid inside it, beyond 0.3 mm (0 if closed)."""
    tl = Timeline([Phone("sil", 0.0, 0.1), Phone("P", 0.1, 0.2), Phone("AA", 0.2, 0.3), Phone("B", 0.3, 0.4),
                   Phone("sil", 0.4, 0.5)])
    grid = np.arange(0.0, 0.5001, 0.01)
    points = np.zeros((grid.size, 7, 2))
    aperture = np.full(grid.size, 8.0)
    aperture[(grid >= 0.1) & (grid < 0.2)] = np.linspace(2.0, 0.1, 10)   # P closes
    aperture[(grid >= 0.3) & (grid < 0.4)] = np.linspace(3.0, 1.3, 10)   # B stays 1.3 mm open
    points[:, UPPER_INNER, Y] = aperture / 2
    points[:, LOWER_INNER, Y] = -aperture / 2
    assert closure_excess(tl, grid, points) == pytest.approx([0.0, 1.0])


@needs_shared("grid_s1/index.csv", "grid_s1/tracks")
def test_measures_objective_sees_the_four_measures_and_the_closures():
    """On a fitting utterance with bilabials: the ``measures`` residuals hold the ``lips``
    objective's (the model sampled on the 100 fps grid gives the same frames), width and
    inner aperture; the packaged table closes them (no closure term), and a table whose P, B,
    M are AA's pays for each bilabial left open."""
    base = load_muscle_model()
    net = build_network(base)
    table = load_visemes(net.controls)
    uid = next(u for u in split_ids(grid_ids(GRID_DIR)).fitting if u.startswith("b"))  # "bin ...": a B
    x = np.log([1.0])
    lips = Objective(GRID_DIR, DEFAULT_PHONES_DIR, [uid], base, ("mass_scale",), table=table).parts(x)[0]
    meas = Objective(GRID_DIR, DEFAULT_PHONES_DIR, [uid], base, ("mass_scale",), table=table,
                     objective="measures").parts(x)[0]
    assert set(meas) == {"outer_aperture", "inner_aperture", "width", "lower_lip_y", "closure"}
    for name in lips:
        np.testing.assert_allclose(meas[name], lips[name], atol=1e-3)
    assert meas["closure"].size >= 1 and np.all(meas["closure"] == 0)
    open_lips = VisemeTable(names=table.names, boundary_shifts_s=table.boundary_shifts_s,
                            vectors={**table.vectors, **{p: table.vectors["AA"] for p in ("P", "B", "M")}})
    opened = Objective(GRID_DIR, DEFAULT_PHONES_DIR, [uid], base, ("mass_scale",), table=open_lips,
                       objective="measures").parts(x)[0]["closure"]
    assert np.all(opened > np.sqrt(CLOSURE_WEIGHT) * 1.0)  # each more than 1 mm open


def test_the_objective_names_a_bad_objective():
    with pytest.raises(InputError, match="'seven'"):
        Objective("unused", "unused", (), load_muscle_model(), ("mass_scale",), objective="seven")


def test_a_key_equilibrium_underdamped_makes_a_candidate_infeasible(monkeypatch):
    """Feasibility takes every key's equilibrium as well as the rest shape."""
    def objective():
        return Objective("unused", "unused", (), load_muscle_model(), ("mass_scale",))

    assert objective().feasible(np.log([1.0]))
    monkeypatch.setattr(identify, "keys_damping_ratio", lambda spec, vectors: 0.9)
    assert not objective().feasible(np.log([1.0]))


def _fake_alternation(monkeypatch, cv_outer):
    """The alternation with its fits replaced: each round's identification adds 1 to the mass
    and records the keys and dynamics it was given; the CV outer r follows ``cv_outer``."""
    calls, rounds = [], iter(cv_outer)
    monkeypatch.setattr(alt, "read_fit_data", lambda fs: None)
    monkeypatch.setattr(alt, "initial_keys", lambda fs, data, arm: ("net", ArmKeys(arm, ("AA",)), []))
    monkeypatch.setattr(alt, "refit_keys", lambda fold, base, dyn: ArmKeys("dynamics", (f"m{dyn.scales['mass_scale']:g}",)))

    def identify_on_keys(fold, base, start, keys, **kw):
        calls.append((keys.phonemes[0], start.scales["mass_scale"]))
        dyn = DynamicsSpec(scales={**start.scales, "mass_scale": start.scales["mass_scale"] + 1})
        return alt.FoldRound(dynamics=dyn, keys=keys, objective_before=2.0, objective_after=1.0)

    monkeypatch.setattr(alt, "identify_on_keys", identify_on_keys)
    monkeypatch.setattr(alt, "held_drives", lambda folds, base, results: None)
    monkeypatch.setattr(alt, "score", lambda drives: {"outer_aperture": (next(rounds), 1.0)})
    fs = alt.FitSet(grid_dir="g", phones_dir="p", uids=(), shifts_s={}, workers=1)
    base = replace(load_muscle_model(), dynamics=DynamicsSpec())
    return calls, alt.alternate(fs, [(("a",), ("b",))], base, rounds=3)


def test_each_round_identifies_on_the_previous_rounds_keys_and_stops_when_r_settles(monkeypatch):
    calls, history = _fake_alternation(monkeypatch, [0.80, 0.83, 0.8315, 0.9])
    # round 1 starts from round 0's keys (fitted through mass 1), round 2 from round 1's (mass 2)
    assert calls == [("m1", 1.0), ("m2", 2.0)]
    assert [r.index for r in history] == [0, 1, 2]  # round 2 moved r by 0.0015 < 0.002: stop
    assert history[-1].folds[0].keys.phonemes == ("m3",)


def test_the_alternation_stops_after_its_rounds(monkeypatch):
    calls, history = _fake_alternation(monkeypatch, [0.80, 0.81, 0.82, 0.83, 0.84])
    assert len(calls) == 3 and [r.index for r in history] == [0, 1, 2, 3]
