"""Physics invariants of the mass-spring model (Appendix I) and its integrators."""
from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from synth.core.controls import ControlSchedule
from synth.model.dynamics import (
    Simulator, damping_ratios, euler_stability_bound_s, implicit_substep_s, modal_damping_ratios, simulate,
    worst_step_overshoot,
)
from synth.model.mechanics import mechanics
from synth.articulation.coarticulation import DEFAULT
from synth.model.equilibrium import equilibrium
from synth.articulation.visemes import VISEME_CLASSES


def _run(net, schedule, times, **kw):
    return simulate(net, schedule, times, **kw).positions_mm


@pytest.mark.parametrize("integrator", ["implicit", "euler"])
def test_rest_pose_stays_at_rest(net, integrator):
    sched = ControlSchedule.constant(net.controls.rest(), net.controls.names)
    X = _run(net, sched, np.linspace(0, 1.0, 11), integrator=integrator)
    assert np.max(np.abs(X - net.rest_positions_mm)) < 1e-9


def test_rest_forces_vanish(net):
    mech = mechanics(net)
    F = mech.static_forces(net.rest_positions_mm, mech.rest_full())
    assert np.max(np.abs(F)) < 1e-8


def test_energy_decays_under_damping(net, table):
    """Released from a strained posture, total mechanical energy never increases."""
    mech = mechanics(net)
    X0 = equilibrium(net, table.vector("AA"))
    rest_full = mech.rest_full()
    sim = Simulator(net, ControlSchedule.constant(net.controls.rest(), net.controls.names),
                    state=None)
    sim.X = X0.copy()
    energies = []
    for t in np.linspace(0.0, 0.6, 121):
        sim.advance_to(t)
        energies.append(mech.energy(sim.X, rest_full) + mech.kinetic_energy(sim.V))
    e = np.array(energies)
    assert e[0] > 0
    assert np.all(np.diff(e) <= 1e-9 * e[0])
    assert e[-1] < 1e-3 * e[0]


# Two uncoupled oscillators (m, k, c) per case: the ratio is c / (2 sqrt(k m)), under- or
# overdamped, whatever the frequency; a coupled pair with proportional damping (C = 0.3 K):
# modes at omega^2 = 1 and 3, ratios 0.3 omega / 2.
@pytest.mark.parametrize("m,K,C,expected", [
    ([1.0, 2.0], np.diag([4.0, 50.0]), np.diag([2.0, 30.0]), [0.5, 1.5]),
    ([1.0, 1.0], np.diag([100.0, 1.0]), np.diag([60.0, 0.2]), [0.1, 3.0]),
    ([1.0, 1.0], np.array([[2.0, -1.0], [-1.0, 2.0]]), 0.3 * np.array([[2.0, -1.0], [-1.0, 2.0]]),
     [0.15, 0.15 * np.sqrt(3.0)]),
])
def test_damping_ratios_of_known_oscillators(m, K, C, expected):
    zeta = damping_ratios(K, C, np.array(m))
    assert zeta.shape == (4,)
    # each mode twice (a complex pair, or the two real roots of one overdamped mode), by frequency
    np.testing.assert_allclose(zeta, np.repeat(expected, 2), rtol=1e-9)


#: The smallest damping ratio of the rest network's modes: 1.1017 measured (a mode at about
#: 95 rad/s, on the default network of commit b924875); 1 % less damping everywhere gives 1.091.
#: docs/model.md's claim (every mode overdamped) needs 1.0; the bound holds today's margin.
MIN_REST_DAMPING_RATIO = 1.10


def test_all_modes_overdamped(net):
    """Section 4: the skin does not oscillate; every rest mode's damping ratio is at least
    ``MIN_REST_DAMPING_RATIO`` (> 1: overdamped, with the measured margin)."""
    zeta = modal_damping_ratios(mechanics(net))
    assert zeta.shape == (4 * net.n_bodies,)
    assert zeta.min() >= MIN_REST_DAMPING_RATIO, f"smallest damping ratio {zeta.min():.4f}"


def test_halving_dt_converges(net, table):
    cs = net.controls
    sched = ControlSchedule.step(table.vector("sil"), table.vector("AA"), 0.01, cs.names)
    times = np.linspace(0, 0.2, 21)
    h0 = implicit_substep_s(mechanics(net))
    results = []
    for k in range(5):
        sim = Simulator(net, sched, max_substep_s=h0 / 2**k)
        out = []
        for t in times:
            sim.advance_to(t)
            out.append(sim.X.copy())
        results.append(np.array(out))
    ref = results[-1]
    errors = [np.max(np.abs(r - ref)) for r in results[:-1]]
    assert all(a > b for a, b in zip(errors, errors[1:]))
    # at least first order overall (the contact release at the start is not smooth, so the
    # local rate varies): three halvings cut the error at least eightfold
    assert errors[3] <= errors[0] / 8


def _radau(net, u_from, u_to, times):
    mech = mechanics(net)
    cs = net.controls
    X0 = equilibrium(net, u_from)
    consts = mech.constants(cs.expand(u_to))
    m = net.masses_g

    def rhs(_t, y):
        X = y[: y.size // 2].reshape(-1, 2)
        V = y[y.size // 2:].reshape(-1, 2)
        return np.concatenate([V.ravel(), (mech.forces(X, V, consts) / m[:, None]).ravel()])

    y0 = np.concatenate([X0.ravel(), np.zeros(X0.size)])
    sol = solve_ivp(rhs, (times[0], times[-1]), y0, method="Radau", t_eval=times, rtol=1e-9, atol=1e-9)
    assert sol.success
    return X0, sol.y[: y0.size // 2].T.reshape(len(times), -1, 2)


# The original steps on the hand-set table, and the same on the fitted default except AA -> W:
# the fitted W presses its lips together at the corners, and the Radau reference integrates the
# smooth forces only, not the contact constraint.
@pytest.mark.parametrize("which,start,end", [
    *[("hand_set", a, b) for a, b in [("sil", "AA"), ("sil", "UW"), ("sil", "IY"), ("AA", "W"), ("IY", "OW")]],
    *[("table", a, b) for a, b in [("sil", "AA"), ("sil", "UW"), ("sil", "IY"), ("AA", "UW"), ("IY", "OW")]],
])
def test_default_integrator_matches_radau(net, request, which, start, end):
    table = request.getfixturevalue(which)
    times = np.linspace(0.0, 0.3, 61)
    X0, ref = _radau(net, table.vector(start), table.vector(end), times)
    sched = ControlSchedule.constant(table.vector(end), net.controls.names)
    sim = Simulator(net, sched)
    sim.X = X0.copy()
    out = []
    for t in times:
        sim.advance_to(t)
        out.append(sim.X.copy())
    displacement = np.max(np.linalg.norm(ref[-1] - X0, axis=1))
    err = np.max(np.linalg.norm(np.array(out) - ref, axis=2))
    assert err <= 0.01 * displacement, f"error {err:.4f} mm vs displacement {displacement:.2f} mm"


def test_paper_euler_is_stable_at_its_bound_and_agrees(net, table):
    mech = mechanics(net)
    bound = euler_stability_bound_s(mech)
    assert 1e-5 < bound < implicit_substep_s(mech)
    sched = ControlSchedule.step(table.vector("sil"), table.vector("AA"), 0.0, net.controls.names)
    times = np.linspace(0, 0.3, 31)
    a = _run(net, sched, times, integrator="euler")
    b = _run(net, sched, times, integrator="implicit")
    assert np.all(np.isfinite(a))
    assert np.max(np.abs(a - b)) < 0.05 * np.max(np.abs(b[-1] - net.rest_positions_mm))


def _held_pairs(net, X, u):
    """Lip pairs (P,) bool held by the contact constraint: their springs press them together,
    so each node alone carries an unbalanced spring force (the constraint's reaction)."""
    F = mechanics(net).static_forces(X, net.controls.expand(u))
    scale = np.max(net.springs.stiffness[net.springs.kind == "anchor"])
    return np.abs(F[net.contact_pairs[:, 0]]).max(axis=1) / scale > 1e-5


# Held-contact tolerance: 0.05 mm on the hand-set table (as written); 0.1 mm on the fitted one,
# whose W presses harder (66 um measured).
@pytest.mark.parametrize("which,held_tol", [("hand_set", 0.05), ("table", 0.1)])
@pytest.mark.parametrize("phoneme", ["AA", "UW", "IY", "P", "F", "W", "sil"])
def test_equilibrium_agrees_with_long_time_stepping(net, request, which, held_tol, phoneme):
    table = request.getfixturevalue(which)
    u = table.vector(phoneme)
    X_eq = equilibrium(net, u)
    X_dyn = _run(net, ControlSchedule.constant(u, net.controls.names), np.array([0.0, 2.0]))[-1]
    # 1 um without contact.  With lips pressed together (P; W at its corners) the equilibrium
    # holds the contact exactly while the time-stepped state is re-joined by the projection
    # after every sub-step, and keeps the ~20 um that the paired nodes slide apart within a
    # sub-step (0.03 px on the face); up to 66 um for the fitted W, whose marginalis
    # (15000 per mm at 0.34) presses harder than the hand-set table's closures do
    tol = held_tol if _held_pairs(net, X_eq, u).any() else 1e-3
    assert np.max(np.linalg.norm(X_eq - X_dyn, axis=1)) < tol


def test_equilibrium_is_a_force_balance(net, table):
    mech = mechanics(net)
    rng = np.random.default_rng(7)
    cs = net.controls
    for _ in range(10):
        u = cs.lower + rng.random(cs.size) * (cs.upper - cs.lower) * 0.7
        # Without the marginal orbicularis: it draws the lips to within tenths of a mm, where
        # the contour separation (a geometric step after the solve, synth.model.mechanics) moves
        # nodes between the sampled pairs off the balance.  Its postures are checked for
        # contact in tests/test_contact.py.
        u[cs.index("orbicularis_marginalis")] = 0.0
        X = equilibrium(net, u)
        F = mech.static_forces(X, cs.expand(u))
        # a held lip pair is one body under the contact constraint: its two nodes' forces
        # balance each other (the reaction), not each on its own
        held = _held_pairs(net, X, u)
        upper, lower = net.contact_pairs[held, 0], net.contact_pairs[held, 1]
        np.testing.assert_allclose(X[upper], X[lower], atol=1e-9)
        F[upper] += F[lower]
        F[lower] = 0.0
        # the residual, divided by the stiffest anchor, is an equivalent displacement in mm
        scale = np.max(net.springs.stiffness[net.springs.kind == "anchor"])
        assert np.max(np.abs(F)) / scale < 1e-5


def _class_representatives():
    return [members[0] for members in VISEME_CLASSES.values()]


# Both tables meet the allowance.  The fitted table's worst step is S -> TH at 0.96x (table
# of 2026-12-18, refined: synth.fitting.refine.REFINE_PRIOR; 0.85x before the refinement).
# The builds with the bilabial release at 10 ms (and releases not lagged in the build) missed it:
# IH -> S passed by 1.16-1.18x, and the bound was 1.25x; a muscle time constant of
# 25 / 30 / 35 ms gave 1.22 / 1.16 / 1.13x there.
@pytest.mark.parametrize("which, bound", [("hand_set", 1.0), ("table", 1.0)])
def test_no_overshoot_between_visemes(net, request, which, bound):
    """Section 4 / issue: on a step between any two visemes no node passes its final
    position by more than max(0.3 mm, 5 % of its step).  One phoneme per viseme class.
    The step is one of neural commands, which the muscles follow with the schedules'
    activation rise (coarticulation.DEFAULT.activation_rise_s, jaw_rise_s)."""
    table = request.getfixturevalue(which)
    vectors = {p: table.vector(p) for p in _class_representatives()}
    worst = worst_step_overshoot(net, vectors, rise_s=DEFAULT.activation_rise_s, jaw_rise_s=DEFAULT.jaw_rise_s)
    assert worst[0] <= bound, f"overshoot {worst[0]:.2f} x the allowance on the step {worst[1]}"
