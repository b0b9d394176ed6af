"""Modal damping of the linearised network at any posture and control vector.

The damping ratios at rest (:func:`synth.model.dynamics.modal_damping_ratios`) do not bound
them elsewhere: muscle activation changes the springs' stiffness, and a stretched spring adds
a transverse (geometric, prestress) stiffness ``k (1 - l0/l)``.  Here the matrices are those
the implicit integrator uses at the posture (:meth:`synth.model.mechanics.Mechanics.matrices`),
and lip pairs held together by the contact constraint move as one body, as the dynamics'
contact projection keeps them (the modes of the constrained system).

With ``C >= alpha M + beta K`` (the spring dashpots ``beta`` times the tangent stiffness, its
compressed geometric part dropped; the contact damped by ``beta``; the jaw's node damping above
``alpha m + beta k`` for its spring) every mode's quotients satisfy
``c >= alpha m + beta k``, so its damping ratio ``c / (2 sqrt(k m))`` is at least
``sqrt(alpha beta)`` at every posture.
"""
from __future__ import annotations

import numpy as np

from . import springs as sp
from .dynamics import damping_ratios
from .equilibrium import equilibrium
from .geometry import Network
from .mechanics import Mechanics, mechanics

#: Lip pairs whose gap is at most this count as held by the contact constraint (mm): the
#: equilibrium solver and the dynamics' projection join held pairs exactly (gap 0).
HELD_GAP_MM = 1e-9


def held_pairs(mech: Mechanics, X: np.ndarray, *, gap_mm: float = HELD_GAP_MM) -> np.ndarray:
    """Lip pairs (P,) bool touching or overlapping at ``X`` (n_bodies, 2): held together."""
    return sp.contact_gaps(mech.Gc, X) <= gap_mm


def posture_damping_ratios(mech: Mechanics, X: np.ndarray, u_full, *, held: np.ndarray | None = None) -> np.ndarray:
    """Damping ratio of every mode of the network linearised at ``X`` under ``u_full``.

    Parameters
    ----------
    mech : Mechanics
    X : ndarray, shape (n_bodies, 2)
        The posture (an equilibrium of ``u_full`` for the ratios to describe small motions
        about it).
    u_full : ndarray, shape (n_full,), or SpringConstants
        Full control vector (or its :meth:`~synth.model.mechanics.Mechanics.constants`).
    held : ndarray of bool, shape (P,), optional
        Lip pairs held together (default: :func:`held_pairs` at ``X``).  Overlapping pairs
        that are not held add their penalty stiffness, as in the integrator's Jacobian.

    Returns
    -------
    ndarray, shape (2 r,)
        One ratio per eigenvalue of the constrained system (r = 2 n_bodies - 2 * held pairs),
        sorted by frequency (:func:`synth.model.dynamics.damping_ratios`).
    """
    held = held_pairs(mech, X) if held is None else np.asarray(held, bool)
    overlapping = (sp.contact_gaps(mech.Gc, X) < 0) & ~held
    K, C = mech.matrices(X, u_full, contact_pairs=overlapping)
    T = mech.held_basis(held)
    # T^T M T is diagonal: a held pair's coordinate carries both nodes' masses
    m = T.T @ mech.mass_dof
    return damping_ratios(T.T @ K @ T, T.T @ C @ T, m)


def equilibrium_damping_ratios(net: Network, u: np.ndarray) -> np.ndarray:
    """:func:`posture_damping_ratios` at the (strictly converged) equilibrium of the speech
    vector ``u`` (n_controls,), with its held lip pairs."""
    X = equilibrium(net, u, strict=True)
    return posture_damping_ratios(mechanics(net), X, net.controls.expand(np.asarray(u, float)))
