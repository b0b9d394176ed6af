"""The ablation's arms (synth.fitting.arms) and their fit (synth.fitting.ablation): small and fast."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from synth.articulation import coarticulation as co
from synth.articulation.boundaries import articulatory_timeline
from synth.articulation.visemes import load_visemes
from synth.core.errors import InputError
from synth.core.landmarks import LOWER_INNER, LOWER_OUTER, UPPER_INNER, UPPER_OUTER, Y
from synth.core.timeline import Phone, Timeline
from synth.fitting import ablation
from synth.fitting.ablation import FitSet, cross_validated, fit_lag
from synth.fitting.arms import (ArmKeys, Drive, arm_points, arm_timeline, blend_postures, first_order_lag,
                                lag_points, load_keys, response_weights, sample_grid, save_keys, score, switched_weights)
from synth.fitting.drive import RESPONSE_LAG_S
from synth.fitting.split import folds, partition_folds
from synth.fitting.targets import trajectory_targets
from synth.model.equilibrium import equilibrium
from synth.model.geometry import build_network


def timeline(*spec: tuple[str, float]) -> Timeline:
    out, t = [], 0.0
    for ph, d in spec:
        out.append(Phone(ph, t, t + d))
        t += d
    return Timeline(out)


def test_postures_lsq_recovers_known_keys():
    """Arm 4's least squares, through its own weights, recovers the keys that made the motion."""
    rng = np.random.default_rng(0)
    phonemes = ["AA", "IY", "UW", "S"]
    keys = rng.normal(0, 3, (4, 7, 2))
    trajectories = []
    for k in range(6):
        order = rng.permutation(phonemes)
        tl = timeline(("sil", 0.2), *((p, 0.08 + 0.04 * ((k + j) % 3)) for j, p in enumerate(order)), ("sil", 0.2))
        t = np.arange(0.0, tl.duration_s, 0.04)
        phones, lips, jaw = response_weights("postures", tl, t, phonemes)
        trajectories.append((phones, lips, jaw, blend_postures(phones, lips, jaw, phonemes, keys)))
    got = trajectory_targets(trajectories, phonemes, np.zeros_like(keys), ridge=1e-9)
    np.testing.assert_allclose(got, keys, atol=1e-6)


def test_keyframe_weights_reproduce_keyframe_positions():
    """The keyframe arm's linear weights, blended with known postures, are keyframe_positions
    of those postures (rest 0 at both ends, HH taking the next vowel's key), and its least
    squares recovers the postures; the arm runs on the acoustic timeline."""
    rng = np.random.default_rng(3)
    phonemes = ["AA", "IY", "UW", "S"]
    keys = rng.normal(0, 3, (4, 7, 2))
    col = {p: j for j, p in enumerate(phonemes)}
    trajectories = []
    for k in range(5):
        order = list(rng.permutation(phonemes))
        tl = timeline(("sil", 0.15), ("HH", 0.07), *((p, 0.08 + 0.03 * ((k + j) % 3)) for j, p in enumerate(order)),
                      ("sil", 0.2))
        t = np.arange(0.0, tl.duration_s, 0.01)
        phones, lips, jaw = response_weights("keyframe", tl, t, phonemes)
        assert phones[1] == (order[0] if order[0] in ("AA", "IY", "UW") else "HH")
        per_phone = np.array([keys[col[p]] if p in col else np.zeros((7, 2)) for p in phones])
        want = co.keyframe_positions(tl, per_phone, t, np.zeros((7, 2)))
        got = blend_postures(phones, lips, jaw, phonemes, keys)
        np.testing.assert_allclose(got, want, atol=1e-12)
        trajectories.append((phones, lips, jaw, got))
    np.testing.assert_allclose(trajectory_targets(trajectories, phonemes, np.zeros_like(keys), ridge=1e-9), keys,
                               atol=1e-6)
    assert arm_timeline("keyframe", tl, {"AA": 0.05}) is tl
    assert arm_timeline("dynamics", tl, {"AA": 0.05}) is not tl


def test_first_order_lag_is_exact():
    """A ramp through the lag trails it by tau once settled; a constant stays put."""
    t = np.arange(0.0, 1.0, 0.01)
    x = np.where(t > 0.1, t - 0.1, 0.0)[:, None]
    y = first_order_lag(t, x, 0.05)
    np.testing.assert_allclose(y[-1], x[-1] - 0.05, atol=1e-9)
    np.testing.assert_allclose(first_order_lag(t, np.full((t.size, 2), 3.0), 0.05), 3.0)
    np.testing.assert_array_equal(first_order_lag(t, x, 0.0), x)


def test_lag_fit_recovers_a_known_time_constant():
    rng = np.random.default_rng(1)
    grid = np.arange(0.0, 2.0, 0.01)
    frames = np.arange(0, grid.size, 4)
    drives = []
    for _ in range(3):
        steps = np.repeat(rng.normal(0, 4, (10, 7, 2)), grid.size // 10, axis=0)
        truth = lag_points(grid, steps, {"lower_lip_y": 0.06, "outer_aperture": 0.03,
                                         "inner_aperture": 0.1, "width": 0.0})
        drives.append(Drive(measured=truth[frames], synthesized=steps[frames], weights=(), closures=[],
                            grid_s=grid, frames=frames, grid_points=steps))
    lag = fit_lag(drives)
    assert lag == pytest.approx({"lower_lip_y": 0.06, "outer_aperture": 0.03, "inner_aperture": 0.1, "width": 0.0})


def test_switched_weights_follow_the_inertia_schedule():
    """Each phoneme's weight is 1 from its onset less the lead (critical: the extra lead too)."""
    tl = timeline(("sil", 0.3), ("AA", 0.2), ("P", 0.1), ("sil", 0.3))
    t = np.arange(0.0, tl.duration_s, 0.005)
    lips, jaw = switched_weights(tl, t, ["AA", "P"])
    on_aa = t[np.argmax(lips[:, 0] > 0.5)]
    on_p = t[np.argmax(lips[:, 1] > 0.5)]
    assert on_aa == pytest.approx(0.3 - co.DEFAULT.lips_lead_s, abs=0.006)
    assert on_p == pytest.approx(0.5 - co.DEFAULT.lips_lead_s - co.DEFAULT.bilabial_extra_lead_s, abs=0.006)
    assert set(np.unique(lips.sum(axis=1))) <= {0.0, 1.0}
    phones, lag_lips, _ = response_weights("inertia", tl, t, ["AA", "P"])
    assert phones == ("AA", "P")
    assert t[np.argmax(lag_lips[:, 0] > 0.5)] == pytest.approx(on_aa + RESPONSE_LAG_S, abs=0.006)


@pytest.fixture(scope="module")
def two_phones():
    net = build_network()
    table = load_visemes(net.controls)
    phonemes = ("AA", "P")
    keys = ArmKeys(arm="dynamics", phonemes=phonemes, vectors=np.array([table.vectors[p] for p in phonemes]),
                   names=table.names)
    tl = timeline(("sil", 0.2), ("AA", 0.3), ("P", 0.3))
    grid, _ = sample_grid(tl.duration_s, np.arange(0.0, tl.duration_s, 0.04))
    return net, table, keys, tl, grid


def test_each_arm_on_two_phones(two_phones):
    """Equilibrium: AA's equilibrium late in AA, P closed in P; lag 0 is the equilibrium, a lag
    trails it; dynamics settle on the equilibrium and trail it just after the switch; inertia
    is at rest before AA's switch; postures are rest plus the key where the key owns the lips."""
    net, _, keys, tl, grid = two_phones
    rest = net.landmarks(net.rest_positions_mm)
    eq = arm_points("equilibrium", keys, net, tl, grid, shifts_s={})
    k_aa = np.flatnonzero(grid >= 0.35)[0]
    schedule = co.control_schedule(tl, keys.table(net.controls, {}))
    np.testing.assert_allclose(eq[k_aa], net.landmarks(equilibrium(net, schedule.at(grid[k_aa]))), atol=1e-3)
    assert eq[k_aa, UPPER_OUTER, Y] - eq[k_aa, LOWER_OUTER, Y] > 10.0  # AA's open mouth
    held = grid >= 0.6
    assert np.all(eq[held, UPPER_INNER, Y] - eq[held, LOWER_INNER, Y] <= 0.3)  # P closes
    slow = arm_points("lagged", ArmKeys(**{**keys.__dict__, "lag_s": {"outer_aperture": 0.08}}), net, tl, grid,
                      shifts_s={})
    np.testing.assert_allclose(slow, lag_points(grid, eq, {"outer_aperture": 0.08}))
    assert np.abs(slow[:, UPPER_OUTER] - eq[:, UPPER_OUTER]).max() > 0.03  # the upper lip trails
    np.testing.assert_allclose(slow[:, LOWER_OUTER], eq[:, LOWER_OUTER])
    dyn = arm_points("dynamics", keys, net, tl, grid, shifts_s={})
    np.testing.assert_allclose(dyn[-1], eq[-1], atol=0.2)  # settled in the held P
    moved_eq = np.abs(eq - rest).max(axis=(1, 2))
    k_early = np.flatnonzero(moved_eq > 1.0)[0]  # the equilibrium jumps, the dynamics trail
    assert np.abs(dyn[k_early] - rest).max() < 0.8 * moved_eq[k_early]
    inert = arm_points("inertia", keys, net, tl, grid, shifts_s={})
    np.testing.assert_allclose(inert[grid < 0.2 - co.DEFAULT.lips_lead_s - 0.01] - rest[None], 0.0, atol=1e-6)
    postures = ArmKeys(arm="postures", phonemes=keys.phonemes, postures=np.stack([eq[k_aa] - rest, eq[-1] - rest]))
    pts = arm_points("postures", postures, net, tl, grid, shifts_s={})
    k_p = np.flatnonzero(grid >= 0.7)[0]  # P owns the lips (a critical hold)
    np.testing.assert_allclose(pts[k_p], eq[-1], atol=1e-9)
    shifts = two_phones[1].boundary_shifts_s  # the packaged timing: keyframe ignores it
    assert abs(articulatory_timeline(tl, shifts).phones[1].end_s - tl.phones[1].end_s) > 0.01
    kf = arm_points("keyframe", replace(keys, arm="keyframe"), net, tl, grid, shifts_s=shifts)
    k_mid = np.flatnonzero(grid >= 0.35)[0]  # AA's midpoint: its equilibrium, half-way to P's after
    np.testing.assert_allclose(kf[k_mid], net.landmarks(equilibrium(net, keys.vectors[0])), atol=1e-3)
    k_q = np.flatnonzero(grid >= 0.5 - 1e-9)[0]
    np.testing.assert_allclose(kf[k_q], 0.5 * (kf[k_mid] + net.landmarks(equilibrium(net, keys.vectors[1]))),
                               atol=1e-3)


def test_keys_round_trip(tmp_path):
    keys = ArmKeys(arm="lagged", phonemes=("AA",), vectors=np.ones((1, 3)), lag_s={"width": 0.02},
                   names=("a", "b", "c"))
    save_keys(tmp_path / "k.npz", keys, ids=["x", "y"])
    back = load_keys(tmp_path / "k.npz", ids=["x", "y"])
    assert back.arm == "lagged" and back.phonemes == ("AA",) and back.lag_s == {"width": 0.02}
    np.testing.assert_array_equal(back.vectors, keys.vectors)
    assert load_keys(tmp_path / "k.npz", ids=["x"]) is None


def test_folds_hold_out_each_id_once():
    ids = [f"u{i:02d}" for i in range(11)]
    out = folds(ids, 3)
    held = [u for _, h in out for u in h]
    assert sorted(held) == sorted(ids)
    for fit, h in out:
        assert not set(fit) & set(h) and len(fit) + len(h) == len(ids)
    with pytest.raises(InputError, match="k = 1"):
        folds(ids, 1)



def test_partition_folds_reuse_a_given_fold():
    ids = [f"u{i:02d}" for i in range(9)]
    first = ids[::3]  # a fold fitted before, on these ids
    rest = [u for u in ids if u not in first]
    out = partition_folds(ids, [rest, first])
    assert out == [(tuple(first), tuple(rest)), (tuple(rest), tuple(first))]
    with pytest.raises(InputError, match="held out in folds 1 and 2"):
        partition_folds(ids, [rest, first + [rest[0]]])
    with pytest.raises(InputError, match="miss 1 of its ids"):
        partition_folds(ids, [rest[1:], first])
    with pytest.raises(InputError, match="1 ids outside"):
        partition_folds(ids, [rest, first + ["zz"]])


def test_cross_validated_drives_each_held_fold_with_the_other_folds_keys(monkeypatch):
    driven = []
    monkeypatch.setattr(ablation, "drive_set", lambda fs, arm, keys, uids: driven.extend(
        (arm, keys, u) for u in uids) or list(uids))
    fs = FitSet(grid_dir="", phones_dir="", uids=tuple(f"u{i}" for i in range(6)), shifts_s={})
    fold_ids = partition_folds(fs.uids, [("u0", "u1"), ("u2", "u3", "u4", "u5")])
    out = cross_validated(fs, 0, ("dynamics", "inertia"), fold_ids=fold_ids,
                          fit=lambda sub, arms, stage: {a: frozenset(sub.uids) for a in arms})
    assert out["dynamics"] == out["inertia"] == ["u0", "u1", "u2", "u3", "u4", "u5"]
    for arm, keys, u in driven:
        assert u not in keys and keys | {u} <= set(fs.uids)  # fitted on the rest, never on u
    assert len(driven) == 12


def test_score_pools_frames_and_counts_closures():
    rng = np.random.default_rng(2)
    measured = rng.normal(0, 3, (50, 7, 2))
    drives = [Drive(measured=measured[:20], synthesized=measured[:20] + 1.0, weights=(), closures=[True, False],
                    grid_s=np.zeros(1), frames=np.zeros(0, int)),
              Drive(measured=measured[20:], synthesized=measured[20:] + 1.0, weights=(), closures=[True],
                    grid_s=np.zeros(1), frames=np.zeros(0, int))]
    out = score(drives)
    assert out["closures"] == (2, 3)
    assert out["outer_aperture"][0] == pytest.approx(1.0)  # a constant offset of every point: r 1 ...
    assert out["outer_aperture"][1] == pytest.approx(0.0, abs=1e-12)  # ... and no aperture error
    assert out["lower_lip_y"][1] == pytest.approx(1.0)  # the lower lip's height is off by 1 mm
