"""Section 4 at every posture: every mode of the linearised network is overdamped at rest and at
the equilibrium of every phoneme of the packaged table, and the dashpots the integrator
differentiates are the ones in the force."""
from __future__ import annotations

import numpy as np
import pytest

from synth.articulation.visemes import PHONEMES
from synth.core.errors import DataFileError
from synth.model import springs as sp
from synth.model.equilibrium import equilibrium
from synth.model.mechanics import mechanics
from synth.model.modes import equilibrium_damping_ratios, held_pairs, posture_damping_ratios
from synth.model.spec import load_muscle_model


def _rayleigh_bound(net) -> float:
    """sqrt(alpha beta): the smallest damping ratio C >= alpha M + beta K allows."""
    return float(np.sqrt(net.spec.node_damping_per_s * net.spec.spring_damping_s))


@pytest.mark.parametrize("phoneme", ["rest", *PHONEMES])
def test_every_viseme_equilibrium_is_overdamped(net, table, phoneme):
    """Every mode at the phoneme's equilibrium (held lip pairs as one body) has damping ratio
    >= 1, and >= sqrt(alpha beta), the bound docs/model.md states (1.10; measured 1.1001-1.1078
    over the table; 0.81-1.05 with an axial dashpot only)."""
    u = net.controls.rest() if phoneme == "rest" else table.vector(phoneme)
    zeta = equilibrium_damping_ratios(net, u)
    assert zeta.min() >= 1.0, f"{phoneme}: smallest damping ratio {zeta.min():.4f}"
    assert zeta.min() >= _rayleigh_bound(net) - 1e-9, f"{phoneme}: smallest damping ratio {zeta.min():.4f}"


def test_random_postures_keep_the_bound(net):
    """The bound is not a property of the fitted table: equilibria of random in-bounds vectors."""
    rng = np.random.default_rng(20)
    cs = net.controls
    mech = mechanics(net)
    for _ in range(6):
        u = cs.lower + rng.random(cs.size) * (cs.upper - cs.lower)
        X = equilibrium(net, u)
        zeta = posture_damping_ratios(mech, X, cs.expand(u))
        assert zeta.min() >= _rayleigh_bound(net) - 1e-9, f"smallest damping ratio {zeta.min():.4f} at u={u}"


def test_held_pairs_move_as_one(net, table):
    """At a bilabial equilibrium the held pairs are found and removed from the coordinates."""
    mech = mechanics(net)
    u = table.vector("P")
    X = equilibrium(net, u, strict=True)
    held = held_pairs(mech, X)
    assert held.any()
    zeta = posture_damping_ratios(mech, X, net.controls.expand(u))
    assert zeta.size == 2 * (2 * net.n_bodies - 2 * int(held.sum()))


@pytest.mark.parametrize("phoneme", ["AA", "P", "IY"])
def test_matrices_are_the_force_jacobians(net, table, phoneme):
    """C = -dF/dV exactly (the transverse dashpot included) and K = -dF/dX at rest velocities,
    by central differences at a prestressed equilibrium; the spring dashpots' matrix alone is
    positive semi-definite (they only dissipate; compressed springs get no negative one)."""
    mech = mechanics(net)
    u = table.vector(phoneme)
    X = equilibrium(net, u, strict=True)
    consts = mech.constants(net.controls.expand(u))
    # lips a little apart, so the one-sided contact is smooth where it is differentiated
    X = X + np.array([0.0, 0.02]) * np.isin(np.arange(net.n_bodies), net.contact_pairs[:, 0])[:, None]
    V = np.random.default_rng(4).normal(scale=50.0, size=X.shape)
    K, C = mech.matrices(X, consts)
    n = X.size
    dFdV, dFdX = np.empty((n, n)), np.empty((n, n))
    h = 1e-6
    for j in range(n):
        dv = np.zeros(n)
        dv[j] = h
        dv = dv.reshape(X.shape)
        dFdV[:, j] = (mech.forces(X, V + dv, consts) - mech.forces(X, V - dv, consts)).ravel() / (2 * h)
        dFdX[:, j] = (mech.forces(X + dv, None, consts) - mech.forces(X - dv, None, consts)).ravel() / (2 * h)
    np.testing.assert_allclose(-dFdV, C, atol=1e-6 * np.abs(C).max())
    np.testing.assert_allclose(-dFdX, K, atol=1e-6 * np.abs(K).max())
    _, C_springs = sp.spring_matrices(mech.G, X, consts)
    assert np.linalg.eigvalsh(C_springs).min() >= -1e-9 * np.abs(C_springs).max()


@pytest.mark.parametrize("value", ["-0.1", "1.5", "yes"])
def test_transverse_fraction_is_validated(tmp_path, value):
    from synth.core.data import MODEL_PACKAGE, resource_path
    text = resource_path(MODEL_PACKAGE, "muscle_model.yaml").read_text()
    old = "transverse_fraction: 1.0"
    assert old in text
    path = tmp_path / "model.yaml"
    path.write_text(text.replace(old, f"transverse_fraction: {value}", 1))
    with pytest.raises(DataFileError, match="transverse_fraction.*(out of range|finite number)"):
        load_muscle_model(path)


def _one_spring(length_mm: float, rest_mm: float, *, k: float = 1000.0, beta: float = 0.01):
    """A spring from body 0 at (length, 0) to the fixed origin, with its constants."""
    G = np.array([[1.0]])
    consts = sp.SpringConstants(stiffness=np.array([k]), rest_length_mm=np.array([rest_mm]),
                                damping_axial=np.array([beta * k]), damping_isotropic=np.zeros(1),
                                damping_transverse=np.array([beta * k]), d0=np.zeros((1, 2)))
    return G, np.array([[length_mm, 0.0]]), consts


# (length, rest length, the transverse dashpot's coefficient beta * k * max(1 - l0/l, 0))
@pytest.mark.parametrize("length,rest,c_t", [(10.0, 8.0, 0.01 * 1000.0 * 0.2), (10.0, 10.0, 0.0),
                                              (10.0, 12.5, 0.0)])
def test_one_spring_dashpot(length, rest, c_t):
    """Stretched, the dashpot damps transverse motion with beta times the geometric stiffness;
    unstretched or compressed (negative geometric stiffness) not at all, never negatively; along
    the spring it is beta k.  The matrices agree."""
    G, X, consts = _one_spring(length, rest)
    for V, expected in (([[0.0, 3.0]], [0.0, -3.0 * c_t]), ([[3.0, 0.0]], [-3.0 * 10.0, 0.0])):
        damp = sp.spring_forces(G, X, np.array(V), consts) - sp.spring_forces(G, X, None, consts)
        np.testing.assert_allclose(damp[0], expected, atol=1e-12)
        assert float(damp[0] @ np.array(V)[0]) <= 0.0  # it only dissipates
    _, C = sp.spring_matrices(G, X, consts)
    np.testing.assert_allclose(C, np.diag([10.0, c_t]), atol=1e-12)
