"""The identified dynamics: the model file's ``dynamics`` section, the asymmetric activation
filter, and the identification's search recovering the model's own parameters."""
from __future__ import annotations

import math
import re

import numpy as np
import pytest

from synth.articulation import coarticulation as co
from synth.articulation.visemes import load_visemes
from synth.core.controls import JAW, ControlSchedule, activation_rise, packaged_activation_times
from synth.core.data import MODEL_PACKAGE, resource_path
from synth.core.errors import DataFileError
from synth.core.landmarks import LOWER_OUTER, UPPER_OUTER, Y
from synth.core.timeline import Phone, Timeline
from synth.fitting.identify import (
    coordinate_search, knob_bounds, knob_values, params_for, with_knobs, write_dynamics,
)
from synth.model.dynamics import simulate
from synth.model.geometry import build_network
from synth.model.spec import DynamicsSpec, apply_dynamics, load_muscle_model


def _model_text() -> str:
    return resource_path(MODEL_PACKAGE, "muscle_model.yaml").read_text(encoding="utf-8")


@pytest.mark.parametrize("key,new,message", [
    ("  mass_scale", "  mass_scale: 0.0", r"mass_scale.*out of range; expected 0.01 to 100"),
    ("  node_damping_scale", "  node_damping_scale: -2", r"node_damping_scale.*out of range"),
    ("  jaw_frequency_scale", "  jaw_frequency_scale: 20.0", r"jaw_frequency_scale.*expected 0.1 to 10"),
    ("  activation_fall_s", "  activation_fall_s: 0.9", r"activation_fall_s.*expected 0.0 to 0.5"),
    ("  jaw_rise_s", "  jaw_rise_s: fast", r"jaw_rise_s.*expected a finite number"),
    ("  mass_scale", "  mass_scale: 1.0\n  mass_per_mm: 2", r"unknown key 'mass_per_mm'"),
    ("    score", "    score: -1", r"score.*out of range"),
    ("    objective", "    objectives: x", r"unknown key 'objectives'"),
    ("    data", "    data: 3", r"data.*expected a string"),
])
def test_dynamics_section_errors_name_the_value_and_the_range(tmp_path, key, new, message):
    text = _model_text().split("\ndynamics:")
    section, n = re.subn(rf"^{key}:.*(\n      .*)*$", new.replace("\\", "\\\\"), text[1], count=1, flags=re.M)
    assert n == 1
    path = tmp_path / "model.yaml"
    path.write_text(text[0] + "\ndynamics:" + section)
    with pytest.raises(DataFileError, match=message) as err:
        load_muscle_model(path)
    assert "line" in str(err.value)


def test_dynamics_section_needs_its_provenance(tmp_path):
    text = _model_text()
    head, prov = text.split("  provenance:\n")
    path = tmp_path / "model.yaml"
    path.write_text(head)
    with pytest.raises(DataFileError, match="provenance"):
        load_muscle_model(path)


def test_the_model_files_section_is_what_the_code_runs(tmp_path):
    """coarticulation.DEFAULT runs the packaged section's activation time constants, each
    in its place; another file's are read as written."""
    d = load_muscle_model().dynamics
    assert params_for(d) == co.DEFAULT
    assert packaged_activation_times() == d.times_s
    path = tmp_path / "model.yaml"
    path.write_text(re.sub(r"^  activation_fall_s: .*$", "  activation_fall_s: 0.07", _model_text(), flags=re.M))
    assert packaged_activation_times(path)["activation_fall_s"] == 0.07
    assert load_muscle_model(path).dynamics.times_s["activation_fall_s"] == 0.07


def test_apply_dynamics_scales_the_mechanics_and_composes():
    base = apply_dynamics(load_muscle_model(), DynamicsSpec())  # the hand-set mechanics
    twice = with_knobs(base.dynamics, ("mass_scale", "damping_scale", "tissue_stiffness_scale"), (2.0, 3.0, 0.5))
    s = apply_dynamics(base, twice)
    assert s.density_g_per_mm == pytest.approx(2 * base.density_g_per_mm)
    # the dashpots' coefficient (rate x mass) follows the damping scale alone
    assert s.node_damping_per_s * s.density_g_per_mm == pytest.approx(3 * base.node_damping_per_s * base.density_g_per_mm)
    assert s.spring_damping_s == pytest.approx(3 * base.spring_damping_s)
    assert s.row_rigidity == pytest.approx(0.5 * base.row_rigidity)
    assert s.rung_rigidity_per_mm == pytest.approx(0.5 * base.rung_rigidity_per_mm)
    assert s.brace_rigidity_per_mm == pytest.approx(0.5 * base.brace_rigidity_per_mm)
    # every tissue spring of the network built from it is half as stiff (the muscles' are not)
    k0, k1 = (build_network(spec=x).springs.stiffness for x in (base, s))
    tissue = np.isin(build_network(spec=base).springs.kind, ("row", "rung", "brace", "anchor"))
    assert np.allclose(k1[tissue], 0.5 * k0[tissue])
    assert s.muscles[0].stiffness == base.muscles[0].stiffness
    back = apply_dynamics(s, base.dynamics)
    assert back.density_g_per_mm == pytest.approx(base.density_g_per_mm)
    assert back.node_damping_per_s == pytest.approx(base.node_damping_per_s)


@pytest.mark.parametrize("rise_s, fall_s", [(0.02, 0.06), (0.05, 0.015)])
def test_activation_rises_and_falls_with_their_own_time_constants(rise_s, fall_s):
    names = ("mentalis", JAW)
    up = ControlSchedule(np.array([0.0, 0.1, 0.5]), np.array([[0.0, 0.0], [1.0, 8.0], [0.0, 0.0]]), names)
    out = activation_rise(up, rise_s=rise_s, fall_s=fall_s, jaw_rise_s=0.01, jaw_fall_s=0.04, sample_s=0.0005)
    # 63 % of the step at one time constant, up and down (the interval means lag ~ sample_s / 2)
    assert out.at(0.1 + rise_s)[0] == pytest.approx(1 - math.exp(-1), abs=0.02)
    assert out.at(0.5 + fall_s)[0] == pytest.approx(math.exp(-1), abs=0.02)
    assert out.at(0.1 + 0.01)[1] == pytest.approx(8 * (1 - math.exp(-1)), abs=0.2)
    assert out.at(0.5 + 0.04)[1] == pytest.approx(8 * math.exp(-1), abs=0.2)
    # one time constant alone keeps the symmetric lag
    same = activation_rise(up, rise_s=rise_s, sample_s=0.0005)
    assert same.at(0.5 + rise_s)[0] == pytest.approx(math.exp(-1), abs=0.02)


def _phrase() -> Timeline:
    t, out = 0.0, []
    for ph, d in (("sil", 0.05), ("AA", 0.14), ("P", 0.08), ("IY", 0.1), ("sil", 0.08)):
        out.append(Phone(ph, t, t + d))
        t += d
    return Timeline(out)


def test_the_search_recovers_the_models_own_dynamics():
    """A trajectory of the model itself (4 segments, 25 fps), with the damping 1.7 times the
    hand-set one and a slow relaxation (activation fall 50 ms), is found again from the
    hand-set start (1, 30 ms), in the identification's log-parameters, within 10 %."""
    base = apply_dynamics(load_muscle_model(), DynamicsSpec())  # the hand-set mechanics
    net0 = build_network(base, segments=4)
    table = load_visemes(net0.controls)
    tl = _phrase()
    times = np.arange(0.0, tl.duration_s, 0.04)
    knobs = ("damping_scale", "activation_fall_s")

    def lips(values):
        dyn = with_knobs(base.dynamics, knobs, values)
        net = build_network(apply_dynamics(base, dyn), segments=4)
        schedule = co.control_schedule(tl, table, params=params_for(dyn))
        P = net.landmarks(simulate(net, schedule, times).positions_mm)
        return np.stack([P[:, UPPER_OUTER, Y] - P[:, LOWER_OUTER, Y], P[:, LOWER_OUTER, Y]])

    truth = np.array([1.7, 0.05])
    target = lips(truth)
    lo, hi = knob_bounds(knobs)
    x, fx, _ = coordinate_search(lambda x: float(np.mean((lips(np.exp(x)) - target) ** 2)),
                                 np.log(knob_values(base.dynamics, knobs)), np.log(lo), np.log(hi),
                                 max_evals=30, min_step=math.log(2) / 8)
    assert np.exp(x) == pytest.approx(truth, rel=0.1)
    assert fx < 1e-3


def test_write_dynamics_replaces_the_section_atomically(tmp_path):
    path = tmp_path / "model.yaml"
    path.write_text(_model_text())
    new = DynamicsSpec(scales={**DynamicsSpec().scales, "mass_scale": 2.5},
                       times_s={**DynamicsSpec().times_s, "activation_fall_s": 0.07},
                       provenance={"command": "say-fit --identify-dynamics G --out model.yaml", "data": "d",
                                   "objective": "o", "score": 3.2})
    write_dynamics(path, new)
    got = load_muscle_model(path).dynamics
    assert got == new
    assert path.read_text().count("\ndynamics:") == 1
    assert path.read_text().endswith("score: 3.2\n")
    before = path.read_text()
    bad = DynamicsSpec(scales={**DynamicsSpec().scales, "mass_scale": 500.0}, provenance=new.provenance)
    with pytest.raises(DataFileError, match="mass_scale"):
        write_dynamics(path, bad)
    assert path.read_text() == before
    assert [p.name for p in tmp_path.iterdir()] == ["model.yaml"]
