"""The equilibrium solver and the contact steps after it report what they did not do: no
tolerance is loosened, no unconverged state returned and no separation skipped silently
(issue 18, item 4)."""
from __future__ import annotations

import ast
import logging
import re
from pathlib import Path

import numpy as np
import pytest

from synth.core.controls import ControlSchedule
from synth.model.dynamics import Simulator
from synth.model.equilibrium import LOOSE_FACTOR, _newton, equilibrium
from synth.model.mechanics import mechanics
from synth.core.errors import InputError, ModelError

ROOT = Path(__file__).resolve().parents[1]
TOL = 1e-6  # equilibrium's default tol_force (mm of equivalent displacement)

#: Speech vectors (as fractions of each control's range) whose held-contact re-solve does not
#: settle, found by sampling: near rest, the corner pairs 0 and 6 are held and both pull apart
#: (1 of 1712 near-rest vectors); with risorius and depressor anguli oris at 1, pairs 2 and 4
#: pull apart while held and cross once released, for ever (2 of 1500 drawn as
#: tests/test_contact.py draws).
UNSETTLED = {
    "all_pull_apart": ([0.0133, 0.0, 0.0006, 0.0, 0.0099, 0.0, 0.0, 0.0, 0.0265, 0.0, 0.0008 / 16],
                       r"in round 1 every held pair \(lip pairs \[0, 6\] of 7\) pulls apart"),
    "cycling": ([0.0, 0.1, 1.0, 1.0, 1e-05, 1.0, 0.39398763727386954, 0.9999999, 0.0, 0.0, 0.0],
                r"after 9 rounds the held set was still changing \(lip pairs \[2, 4\] of 7 joining or leaving it\)"),
}

def _scale(net) -> float:
    return float(np.max(net.springs.stiffness[net.springs.kind == "anchor"]))


def _messages(caplog, logger: str, level=logging.WARNING) -> list[str]:
    return [r.getMessage() for r in caplog.records if r.name == logger and r.levelno >= level]


def _held_balance(net, X, u) -> float:
    """Largest force (mm of equivalent displacement) once each held lip pair counts as one
    body (its two nodes' forces summed: the constraint's reaction cancels)."""
    F = mechanics(net).static_forces(X, net.controls.expand(u))
    up, lo = net.contact_pairs[:, 0], net.contact_pairs[:, 1]
    held = np.all(np.abs(X[up] - X[lo]) < 1e-12, axis=1)
    F[up[held]] += F[lo[held]]
    F[lo[held]] = 0.0
    return float(np.max(np.abs(F))) / _scale(net)


# P and W hold lip pairs (the re-solve runs), AA and sil do not
@pytest.mark.parametrize("phoneme", ["AA", "P", "W", "sil"])
def test_converged_solves_say_nothing_and_do_not_depend_on_strict(net, table, caplog, phoneme):
    u = table.vector(phoneme)
    with caplog.at_level(logging.DEBUG, logger="synth"):
        lax = equilibrium(net, u, strict=False)
        strict = equilibrium(net, u, strict=True)  # converged: it does not raise
    assert caplog.records == []
    np.testing.assert_array_equal(lax, strict)
    np.testing.assert_array_equal(equilibrium(net, u), lax)
    # and it is a solution: the held re-solve meets 1e-6 on its reduced forces; after the
    # contour separation's moves of hundredths of a mm (W) up to 1e-5 (as in test_dynamics)
    assert _held_balance(net, strict, u) < 10 * TOL


# AA from rest: residual 1.5e-4 mm after 4 Newton steps (inside the loose window 1e-6 .. 1e-3),
# 3.7e-2 mm after 3 (outside it); 4.3e-9 mm at convergence (5 steps).
@pytest.mark.parametrize("max_iter,strict,outcome", [
    (4, None, "warn"),      # the default accepts the loose window, and says so
    (4, False, "warn"),
    (4, True, "raise"),
    (3, False, "raise"),    # beyond the loose window: raises whatever strict is
    (3, True, "raise"),
])
def test_newton_that_does_not_converge_warns_or_raises(net, table, caplog, max_iter, strict, outcome):
    kw = {} if strict is None else {"strict": strict}
    u = table.vector("AA")
    with caplog.at_level(logging.WARNING, logger="synth"):
        if outcome == "raise":
            with pytest.raises(ModelError, match=rf"did not converge in {max_iter} Newton steps: residual "
                                                 rf"[0-9.e-]+ mm .*tolerance 1e-06 mm"):
                equilibrium(net, u, max_iter=max_iter, **kw)
            assert _messages(caplog, "synth.model.equilibrium") == []
            return
        X = equilibrium(net, u, max_iter=max_iter, **kw)
    (msg,) = _messages(caplog, "synth.model.equilibrium")
    assert "did not converge in 4 Newton steps" in msg and "tolerance 1e-06 mm" in msg
    residual = float(msg.split("residual ")[1].split(" mm")[0])
    assert TOL <= residual < LOOSE_FACTOR * TOL
    assert "u_full=[" in msg  # names the vector
    # the state is Newton's after 4 steps (then the held re-solve): near the converged one
    assert np.max(np.abs(X - equilibrium(net, u))) < 1e-2


def _penalty_solution(net, u):
    """The penalty solution (lips overlapping by force / k_contact), before the re-solve."""
    mech = mechanics(net)
    consts = mech.constants(net.controls.expand(u))
    X, residual = _newton(mech, net.rest_positions_mm.copy(), consts, TOL, _scale(net), 60)
    assert residual < TOL
    return X


@pytest.mark.parametrize("strict", [False, True])
def test_held_contact_resolve_out_of_steps_warns_or_raises(net, table, caplog, strict):
    """Started at P's penalty solution, Newton has converged at step 0; one step of the
    held-contact re-solve leaves 1.4e-3 mm (it needs 2)."""
    u = table.vector("P")
    start = _penalty_solution(net, u)
    expected = (r"held-contact re-solve did not converge: residual [0-9.e-]+ mm, tolerance 1e-06 mm; "
                r"1 of 1 Newton steps in round 1")
    with caplog.at_level(logging.WARNING, logger="synth"):
        if strict:
            with pytest.raises(ModelError, match=expected):
                equilibrium(net, u, start=start, max_iter=1, strict=True)
            return
        X = equilibrium(net, u, start=start, max_iter=1, strict=False)
    (msg,) = _messages(caplog, "synth.model.equilibrium")
    assert re.search(expected, msg), msg
    assert float(msg.split("residual ")[1].split(" mm")[0]) > TOL
    # with the steps it needs, the same start converges silently
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="synth"):
        equilibrium(net, u, start=start, max_iter=2, strict=True)
    assert caplog.records == []
    assert np.max(np.abs(X - equilibrium(net, u))) < 0.1


@pytest.mark.parametrize("strict", [None, True])
@pytest.mark.parametrize("case", sorted(UNSETTLED))
def test_unsettled_held_set_warns_or_raises_naming_the_pairs(net, caplog, case, strict):
    unit, expected = UNSETTLED[case]
    cs = net.controls
    u = cs.lower + np.array(unit) * (cs.upper - cs.lower)
    with caplog.at_level(logging.WARNING, logger="synth"):
        if strict:
            with pytest.raises(ModelError, match=expected):
                equilibrium(net, u, strict=True)
            return
        equilibrium(net, u)  # the default warns
    (msg,) = _messages(caplog, "synth.model.equilibrium")
    assert re.search(expected, msg), msg
    assert "held-contact re-solve did not converge" in msg and "u_full=[" in msg


@pytest.mark.parametrize("kw,bad", [
    ({"tol_force": 0.0}, "tol_force 0.0"),
    ({"tol_force": -1e-6}, "tol_force -1e-06"),
    ({"tol_force": float("nan")}, "tol_force nan"),
    ({"max_iter": -1}, "max_iter -1"),
    ({"max_iter": 1.5}, "max_iter 1.5"),
    ({"max_iter": True}, "max_iter True"),
])
def test_bad_solver_settings_are_input_errors(net, kw, bad):
    with pytest.raises(InputError, match=bad):
        equilibrium(net, net.controls.rest(), **kw)


# --------------------------------------------------------------------------------------------
# The contour separation after the solve and after every dynamics sub-step
# --------------------------------------------------------------------------------------------
def _folded(net, row: str) -> np.ndarray:
    """Rest, with the middle node of one inner contour pushed 0.5 mm past its right
    neighbour (the contour folds back), and a lower-lip node pushed 0.2 mm above the upper
    lip between two pairs (which the separation would pull back)."""
    X = net.rest_positions_mm.copy()
    nodes = net.rows[row]
    X[nodes[4], 0] = X[nodes[5], 0] + 0.5
    X[net.rows["lower_inner"][2], 1] += 0.2
    return X


@pytest.mark.parametrize("row", ["upper_inner", "lower_inner"])
def test_folded_contour_skips_the_separation_with_a_warning(net, caplog, row):
    mech = mechanics(net)
    X = _folded(net, row)
    before = X.copy()
    with caplog.at_level(logging.WARNING, logger="synth"):
        folded = mech.separate_contours(X)
    nodes = net.rows[row]
    assert f"{row} folds back at 1 of its 8 segments, first between nodes {nodes[4]} " in folded
    assert f"and {nodes[5]} " in folded
    (msg,) = _messages(caplog, "synth.model.mechanics")
    assert folded in msg and "may cross" in msg
    np.testing.assert_array_equal(X, before)  # nothing moved


def test_unfolded_contours_are_separated_silently(net, caplog):
    """The control case: the same crossing without the fold is separated, without a word."""
    mech = mechanics(net)
    X = net.rest_positions_mm.copy()
    node = net.rows["lower_inner"][2]
    X[node, 1] += 0.2
    with caplog.at_level(logging.DEBUG, logger="synth"):
        assert mech.separate_contours(X) == ""
    assert caplog.records == []
    assert X[node, 1] == pytest.approx(net.rest_positions_mm[net.rows["upper_inner"][2], 1])


def test_simulator_warns_once_per_run_when_the_contours_fold(net, caplog):
    """The fold lasts 3 sub-steps from this start; the simulator warns once with the time
    (separate_contours logs each at debug level)."""
    sim = Simulator(net, ControlSchedule.constant(net.controls.rest(), net.controls.names))
    sim.X = _folded(net, "upper_inner")
    with caplog.at_level(logging.DEBUG, logger="synth"):
        sim.advance_to(0.05)
    skipped = [m for m in _messages(caplog, "synth.model.mechanics", logging.DEBUG) if "separation skipped" in m]
    assert len(skipped) >= 2
    assert _messages(caplog, "synth.model.mechanics") == []  # none at warning level
    (msg,) = _messages(caplog, "synth.model.dynamics")
    assert msg.startswith("near t = 0.0000 s the lip contours fold (upper_inner folds back")
    # a new run warns again
    caplog.clear()
    sim = Simulator(net, ControlSchedule.constant(net.controls.rest(), net.controls.names))
    sim.X = _folded(net, "lower_inner")
    with caplog.at_level(logging.WARNING, logger="synth"):
        sim.advance_to(0.01)
    assert len(_messages(caplog, "synth.model.dynamics")) == 1


# --------------------------------------------------------------------------------------------
# Every caller chooses
# --------------------------------------------------------------------------------------------
def _callers() -> list[Path]:
    paths = [*sorted((ROOT / "synth").rglob("*.py")), *sorted((ROOT / "bench").glob("*.py")),
             *sorted((ROOT / "examples").glob("*.py")), ROOT / "docs" / "make_figures.py", ROOT / "cli.py"]
    return [p for p in paths if p.exists()]


def test_every_library_caller_of_equilibrium_passes_strict():
    """The library, the benches, the examples, the figures and the CLI say at every call what
    an unconverged equilibrium does there: ``strict=True`` (raise) or ``strict=False`` (warn)."""
    calls, missing = 0, []
    for path in _callers():
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Call):
                f = node.func
                name = f.id if isinstance(f, ast.Name) else f.attr if isinstance(f, ast.Attribute) else None
                if name == "equilibrium":
                    calls += 1
                    if "strict" not in {k.arg for k in node.keywords}:
                        missing.append(f"{path.relative_to(ROOT)}:{node.lineno}")
    assert calls >= 12  # the audit sees the calls (13 today)
    assert missing == []
