"""Hookean springs with dashpots, and lip contact, as vectorised array functions.

Eq. (1) of Waters & Frisbie: a spring of stiffness ``k`` and rest length ``l0`` between
ends at ``p_a`` and ``p_b`` pulls end ``a`` with

    f_a = -k (|p_a - p_b| - l0) e,   e = (p_a - p_b) / |p_a - p_b|,

and end ``b`` with ``-f_a`` (so an extended spring contracts and a compressed one expands).
Eq. (2) sums these per node.  Its tangent stiffness is ``k e e^T`` along the spring plus the
transverse (geometric, prestress) stiffness ``w (I - e e^T)``, ``w = k (1 - l0/l)``.  The
dashpot damps both: ``-c_axial (e . dv) e - c_t (dv - (e . dv) e)`` with ``dv = v_a - v_b``
and ``c_t = c_transverse max(1 - l0/l, 0)``; with ``c_transverse = c_axial = beta k`` the
dashpot's matrix is ``beta`` times the spring's tangent stiffness, its geometric term dropped
where the spring is compressed (there it is negative, and a dashpot cannot be).  Zero-rest-length
springs (``w = k``) take ``-c (v_a - v_b)``, which is the same thing.

The spring vector ``d = p_a - p_b`` is linear in the body positions: ``d = G X + d0`` with
the signed incidence matrix ``G`` (S, B) (``+1`` at end a, ``-1`` at a body end b; the
ground contributes only to ``d0``).  Forces are then ``F = -G^T f`` and the tangent
stiffness is ``G^T diag(K_s) G`` per coordinate pair: a few small dense products, which is
what keeps a sub-step cheap.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .geometry import Network


def incidence(net: Network) -> np.ndarray:
    """Signed spring-body incidence matrix G, shape (S, n_bodies)."""
    sp = net.springs
    G = np.zeros((sp.count, net.n_bodies))
    rows = np.arange(sp.count)
    G[rows, sp.a] += 1.0
    body_b = sp.b < net.n_bodies
    G[rows[body_b], sp.b[body_b]] -= 1.0
    return G


@dataclass(frozen=True)
class SpringConstants:
    """Per-spring constants under one control vector (each array has S rows).

    ``stiffness`` k, ``rest_length_mm`` l0 (0 for zero-length springs), ``damping_axial`` and
    ``damping_isotropic`` dashpot coefficients, ``damping_transverse`` (the transverse dashpot
    per unit of ``max(1 - l0/l, 0)``), and ``d0`` (S, 2): the constant part of the spring
    vector (end offsets, and the ground end's jaw displacement).
    """

    stiffness: np.ndarray
    rest_length_mm: np.ndarray
    damping_axial: np.ndarray
    damping_isotropic: np.ndarray
    damping_transverse: np.ndarray
    d0: np.ndarray


def spring_constants(net: Network, activation: np.ndarray, jaw_mm: float, *, damping_s: float,
                     transverse_fraction: float = 1.0) -> SpringConstants:
    """Spring constants under muscle activations (n_full_muscles,) in [0, 1] and a jaw opening.

    Orbicularis contraction shortens rest lengths; radial muscle springs gain stiffness in
    proportion to their activation (and damping ``damping_s * k`` like every spring).  The
    transverse dashpot is ``transverse_fraction`` times the axial one (1: the dashpot matrix is
    ``damping_s`` times the tangent stiffness; 0: an axial dashpot only).
    """
    sp = net.springs
    a = np.asarray(activation, float)
    shrink = sp.contraction @ a
    l0 = np.where(sp.linear, 0.0, sp.rest_length_mm * np.clip(1.0 - shrink, 0.05, None))
    k_act = sp.activation_stiffness @ a
    k = sp.stiffness + k_act
    c = sp.damping + damping_s * k_act
    d0 = sp.offset_a - sp.offset_b - sp.jaw_gain_b * float(jaw_mm)
    axial = np.where(sp.linear, 0.0, c)
    return SpringConstants(stiffness=k, rest_length_mm=l0, damping_axial=axial,
                           damping_isotropic=np.where(sp.linear, c, 0.0),
                           damping_transverse=float(transverse_fraction) * axial, d0=d0)


def spring_vectors(G: np.ndarray, X: np.ndarray, c: SpringConstants):
    """Spring vectors d (S, 2), lengths (S,) (never 0) and unit directions e (S, 2)."""
    d = G @ X + c.d0
    length = np.sqrt(d[:, 0] ** 2 + d[:, 1] ** 2)
    safe = np.where(length > 1e-12, length, 1.0)
    return d, safe, d / safe[:, None]


def spring_forces(G: np.ndarray, X: np.ndarray, V: np.ndarray | None, c: SpringConstants) -> np.ndarray:
    """Net spring and dashpot force on every body, shape (n_bodies, 2) (eqs. 1-2)."""
    if V is None:
        d = G @ X + c.d0
        length = np.sqrt(np.einsum("ij,ij->i", d, d))
        length[length < 1e-12] = 1.0
        # k (l - l0) e == k (1 - l0 / l) d, which is also right for zero-length springs (l0 = 0)
        return -(G.T @ ((c.stiffness - c.stiffness * c.rest_length_mm / length)[:, None] * d))
    dd = G @ np.hstack([X, V])          # spring vectors and their rates in one product
    d, dv = dd[:, :2], dd[:, 2:]
    d += c.d0
    sq = np.einsum("ij,ij->i", d, d)
    sq[sq < 1e-24] = 1.0
    stretch = 1.0 - c.rest_length_mm / np.sqrt(sq)
    # the dashpot c_a (e . dv) e + c_t (dv - (e . dv) e) = (c_a - c_t) (d . dv) d / l^2 + c_t dv
    ct = c.damping_transverse * np.maximum(stretch, 0.0)
    w = c.stiffness * stretch + (c.damping_axial - ct) * np.einsum("ij,ij->i", d, dv) / sq
    f = w[:, None] * d + (c.damping_isotropic + ct)[:, None] * dv
    return -(G.T @ f)


def spring_energy(G: np.ndarray, X: np.ndarray, c: SpringConstants) -> float:
    """Elastic energy of all springs (g mm^2 / s^2)."""
    d = G @ X + c.d0
    length = np.sqrt(d[:, 0] ** 2 + d[:, 1] ** 2)
    return float(0.5 * np.sum(c.stiffness * (length - c.rest_length_mm) ** 2))


def _gram(G: np.ndarray, xx: np.ndarray, xy: np.ndarray, yy: np.ndarray, out: np.ndarray) -> np.ndarray:
    """Assemble sum_s G_s^T [[xx, xy], [xy, yy]]_s G_s into interleaved (2B, 2B) ``out``."""
    out[0::2, 0::2] = G.T @ (xx[:, None] * G)
    out[1::2, 1::2] = G.T @ (yy[:, None] * G)
    cross = G.T @ (xy[:, None] * G)
    out[0::2, 1::2] = cross
    out[1::2, 0::2] = cross
    return out


def spring_matrices(G: np.ndarray, X: np.ndarray, c: SpringConstants, *, projected: bool = False,
                    with_damping: bool = True):
    """Tangent stiffness K = -dF/dX and damping C = -dF/dV, each (2B, 2B), interleaved x/y.

    Per spring, ``K_s = k e e^T + k (1 - l0/l) (I - e e^T)``.  With ``projected=True`` the
    geometric term of compressed springs is dropped, making K positive semi-definite (the
    equilibrium solver's Newton matrix).  Per spring ``C_s = c_a e e^T + c_t (I - e e^T)``
    (plus ``c_iso I``), exactly ``-dF/dV``.  K is exact at rest velocities: the dashpots'
    dependence on X (through e and c_t), proportional to the velocity, is left out, as a
    W-method allows (:meth:`synth.model.dynamics.Simulator._ros2`).
    """
    _, length, e = spring_vectors(G, X, c)
    k = c.stiffness
    stretch = 1.0 - c.rest_length_mm / length
    w = k * stretch  # the transverse (geometric) stiffness
    if projected:
        w = np.clip(w, 0.0, None)
    a = k - w
    n = 2 * G.shape[1]
    K = _gram(G, w + a * e[:, 0] ** 2, a * e[:, 0] * e[:, 1], w + a * e[:, 1] ** 2, np.empty((n, n)))
    if not with_damping:
        return K, None
    ct = c.damping_transverse * np.maximum(stretch, 0.0)
    ca, ci = c.damping_axial - ct, c.damping_isotropic + ct
    C = _gram(G, ci + ca * e[:, 0] ** 2, ca * e[:, 0] * e[:, 1], ci + ca * e[:, 1] ** 2, np.empty((n, n)))
    return K, C


# ---- lip contact ---------------------------------------------------------------------------
def contact_incidence(net: Network) -> np.ndarray:
    """Incidence (P, n_bodies): +1 at the upper inner node of a pair, -1 at the lower one."""
    Gc = np.zeros((net.contact_pairs.shape[0], net.n_bodies))
    rows = np.arange(Gc.shape[0])
    Gc[rows, net.contact_pairs[:, 0]] = 1.0
    Gc[rows, net.contact_pairs[:, 1]] = -1.0
    return Gc


def contact_gaps(Gc: np.ndarray, X: np.ndarray) -> np.ndarray:
    """Vertical gap (P,) between each upper and lower inner-lip pair; < 0 means crossing."""
    return Gc @ X[:, 1]


def contact_forces(Gc: np.ndarray, stiffness: np.ndarray, X: np.ndarray, V: np.ndarray | None,
                   damping_s: float) -> np.ndarray:
    """Penalty forces (n_bodies, 2) that push crossing lip pairs apart, vertically.

    One-sided: zero while the lips are apart or just touching (so the closed rest pose is an
    equilibrium), ``k * depth`` once they overlap.  Closing harder therefore compresses and
    flattens the contact instead of crossing.
    """
    g = Gc @ X[:, 1]
    F = np.zeros((Gc.shape[1], 2))
    active = g < 0
    if not active.any():
        return F
    f = stiffness * np.where(active, -g, 0.0)
    if V is not None and damping_s > 0:
        f -= np.where(active, damping_s * stiffness * (Gc @ V[:, 1]), 0.0)
    F[:, 1] = Gc.T @ f
    return F


def contact_energy(Gc: np.ndarray, stiffness: np.ndarray, X: np.ndarray) -> float:
    depth = np.clip(-(Gc @ X[:, 1]), 0.0, None)
    return float(0.5 * np.sum(stiffness * depth**2))


def contact_stiffness_yy(Gc: np.ndarray, stiffness: np.ndarray, X: np.ndarray, *, all_active: bool = False,
                         pairs: np.ndarray | None = None) -> np.ndarray:
    """The y-y block (B, B) of the contact stiffness for the chosen pairs (bool (P,); default:
    the overlapping ones; ``all_active``: every pair)."""
    if all_active:
        k = stiffness
    else:
        chosen = (Gc @ X[:, 1] < 0) if pairs is None else np.asarray(pairs, bool)
        k = np.where(chosen, stiffness, 0.0)
    return Gc.T @ (k[:, None] * Gc)
