"""Static equilibrium: the posture an input vector settles to.

Solves the force balance ``F(X; u) = 0`` (springs + contact; damping does no work at rest)
by Newton's method with the analytic tangent stiffness.  Each step is backtracked on the
potential energy, so every iteration descends and the solver converges from any start; near
the solution the full force balance is met to ``tol_force``.

The Newton matrix is the full tangent stiffness whenever it is positive definite (then the
step is a descent direction and convergence is quadratic: a warm start a small control change
away converges in 1-2 steps).  Where compressed springs make the full tangent indefinite, the
geometric term of the compressed springs is dropped (the positive-definite "projected"
stiffness), which still descends but converges only linearly.  Fitting calls this thousands
of times, so it warm-starts from a given posture, evaluates the spring constants of the
control vector once per call, and never time-steps.

A solve that does not converge returns its state with a logged warning, or raises
:class:`~synth.core.errors.ModelError` with ``strict=True`` (:func:`equilibrium`).
"""
from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from . import springs as sp
from ..core.errors import InputError, ModelError
from .geometry import Network
from .mechanics import mechanics

log = logging.getLogger(__name__)

#: Without ``strict``, a state whose residual is within this factor of ``tol_force`` after
#: ``max_iter`` Newton steps is accepted, with a warning (the projected stiffness converges
#: only linearly, and 1e-3 mm of equivalent displacement is invisible on the face).
LOOSE_FACTOR = 1e3


def _newton_step(mech, X: np.ndarray, F: np.ndarray, consts) -> np.ndarray:
    """Solve ``K step = F``: full tangent if positive definite, else the projected one.

    Lip pairs that touch (gap <= 0, not only < 0) count as in contact in K: a warm start
    from a held solution has its pressed pairs at gap 0, and leaving them out lets the first
    step cross the lips and the line search cut it back.  This changes only the direction,
    not the force balance being solved.
    """
    touching = sp.contact_gaps(mech.Gc, X) <= 0
    for projected in (False, True):
        K, _ = mech.matrices(X, consts, projected=projected, with_damping=False, contact_pairs=touching)
        try:
            factor = scipy.linalg.cho_factor(K, check_finite=False, overwrite_a=True)
        except (np.linalg.LinAlgError, ValueError):
            continue
        step = scipy.linalg.cho_solve(factor, F.ravel(), check_finite=False)
        if np.all(np.isfinite(step)):
            return step.reshape(-1, 2)
    # the projected matrix is only semi-definite (a free mechanism): least squares
    K, _ = mech.matrices(X, consts, projected=True, with_damping=False)
    return np.linalg.lstsq(K, F.ravel(), rcond=None)[0].reshape(-1, 2)


def _reduced_step(mech, X: np.ndarray, consts, T: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Newton step ``(T^T K T) q = F`` of the springs alone in the reduced coordinates: the full
    tangent if positive definite (quadratic convergence), else the projected one."""
    for projected in (False, True):
        K, _ = sp.spring_matrices(mech.G, X, consts, projected=projected, with_damping=False)
        try:
            factor = scipy.linalg.cho_factor(T.T @ K @ T, check_finite=False, overwrite_a=True)
        except (np.linalg.LinAlgError, ValueError):
            continue
        step = scipy.linalg.cho_solve(factor, F, check_finite=False)
        if np.all(np.isfinite(step)):
            return step
    K, _ = sp.spring_matrices(mech.G, X, consts, projected=True, with_damping=False)
    return np.linalg.lstsq(T.T @ K @ T, F, rcond=None)[0]


@dataclass(frozen=True)
class _Held:
    """What :func:`_hold_contacts` reached: its state and whether it met its tolerance."""

    X: np.ndarray
    converged: bool
    residual: float     # largest reduced spring force at the end (force units, not scaled)
    iterations: int     # Newton steps of the last active set
    rounds: int         # active-set rounds
    changing: tuple     # lip pairs (indices into net.contact_pairs) still joining or leaving
                        # the held set after the last round; () once it settled
    pulled_apart: bool = False  # it stopped because every held pair pulls apart


def _hold_contacts(mech, X: np.ndarray, consts, tol: float, max_iter: int) -> _Held:
    """Re-solve with the lip contact as a hard constraint (an active-set method).

    The penalty solution lets pressed lips overlap by ``force / k_contact``.  Here every
    overlapping pair is instead held together (the two nodes share one position: touching lips
    stick, as in the dynamics' contact projection; the springs' force balance is solved in the
    reduced coordinates), pairs that pull apart are released and newly crossing ones added,
    until the set is stable.  This is the
    state the dynamics' contact projection settles to, so equilibrium and long time-stepping
    agree, and the lips never cross.

    Returns the last state whether or not it converged: ``converged`` is False when the last
    active set's Newton loop ended ``max_iter`` steps without meeting ``tol``, when every held
    pair pulls apart, or when the set was still changing after its last round (``changing``
    names the pairs: typically a pair held together pulls apart, and crosses once released);
    the caller decides (:func:`equilibrium`).
    """
    net = mech.net
    pairs = net.contact_pairs
    active = sp.contact_gaps(mech.Gc, X) < 0
    if not active.any():
        return _Held(X, True, 0.0, 0, 0, ())
    m = net.masses_g
    rounds = pairs.shape[0] + 2
    for r in range(rounds):
        # reduction X_flat = T q: each held pair's lower node takes its upper node's coordinates
        T = mech.held_basis(active)
        X = X.copy()
        wu = (m[pairs[active, 0]] / (m[pairs[active, 0]] + m[pairs[active, 1]]))[:, None]
        mean = wu * X[pairs[active, 0]] + (1 - wu) * X[pairs[active, 1]]
        X[pairs[active, 0]] = mean
        X[pairs[active, 1]] = mean
        E = sp.spring_energy(mech.G, X, consts)
        iterations = 0
        while True:
            F = T.T @ sp.spring_forces(mech.G, X, None, consts).ravel()
            residual = float(np.max(np.abs(F)))
            if residual < tol or iterations == max_iter:
                break
            step = (T @ _reduced_step(mech, X, consts, T, F)).reshape(-1, 2)
            alpha, slope = 1.0, -float(F @ (T.T @ step.ravel()))
            while True:
                X_new = X + alpha * step
                E_new = sp.spring_energy(mech.G, X_new, consts)
                if E_new <= E + 1e-4 * alpha * slope or alpha < 1e-6:
                    break
                alpha *= 0.5
            X, E = X_new, E_new
            iterations += 1
        # a held pair stays held while the springs press it together (upper pushed down
        # relative to lower); crossing pairs join
        Fs = sp.spring_forces(mech.G, X, None, consts)
        pressing = Fs[pairs[:, 0], 1] / m[pairs[:, 0]] - Fs[pairs[:, 1], 1] / m[pairs[:, 1]] < 0
        new_active = (active & pressing) | (sp.contact_gaps(mech.Gc, X) < -1e-12)
        if np.array_equal(new_active, active):
            return _Held(X, residual < tol, residual, iterations, r + 1, ())
        changing = tuple(int(i) for i in np.flatnonzero(new_active != active))
        if not new_active.any():
            # every held pair pulls apart: this state, which holds them, is no equilibrium (and
            # released, they cross again: on sampled vectors the set then cycled)
            return _Held(X, False, residual, iterations, r + 1, changing, pulled_apart=True)
        active = new_active
    return _Held(X, False, residual, iterations, rounds, changing)


def _newton(mech, X: np.ndarray, consts, tol_force: float, scale: float, max_iter: int) -> tuple[np.ndarray, float]:
    """Newton's method on the penalty force balance, each step backtracked on the energy: the
    state after meeting ``tol_force`` or ``max_iter`` steps, and its residual (the largest
    nodal force over ``scale``, the stiffest anchor: mm of equivalent displacement)."""
    E = mech.energy(X, consts)
    steps = 0
    while True:
        F = mech.static_forces(X, consts)
        residual = float(np.max(np.abs(F))) / scale
        if residual < tol_force or steps == max_iter:
            return X, residual
        step = _newton_step(mech, X, F, consts)
        alpha = 1.0
        slope = -float(np.dot(F.ravel(), step.ravel()))
        while True:
            X_new = X + alpha * step
            E_new = mech.energy(X_new, consts)
            if E_new <= E + 1e-4 * alpha * slope or alpha < 1e-6:
                break
            alpha *= 0.5
        X, E = X_new, E_new
        steps += 1


def _where(u_full: np.ndarray) -> str:
    """The control vector, for a message (formatted only when one is needed: fitting calls
    the solver thousands of times)."""
    return f"u_full={np.array2string(np.asarray(u_full, float), precision=3, max_line_width=10**6)}"


def equilibrium(net: Network, u: np.ndarray | None = None, *, u_full: np.ndarray | None = None,
                start: np.ndarray | None = None, tol_force: float = 1e-6, max_iter: int = 60,
                strict: bool = False) -> np.ndarray:
    """Equilibrium body positions for a control vector.

    Whether it converged is reported through ``strict`` (a flag, not a result object, so the
    result stays the positions array that every caller uses):

    * converged (the Newton loop met ``tol_force`` within ``max_iter`` steps, and so did the
      held-contact re-solve, whose active set settled): the positions, silently, whatever
      ``strict`` is;
    * not converged, ``strict=False`` (the default): a state whose residual is within
      ``LOOSE_FACTOR * tol_force`` is returned with a warning (logger ``synth.model.equilibrium``)
      naming the residual, the tolerance and the steps; beyond that, :class:`ModelError`;
    * not converged, ``strict=True``: :class:`ModelError` naming the residual, the tolerance
      and the steps taken.

    The held-contact re-solve does not always settle: a lip pair held together can pull apart
    and cross once released (the re-solve has no penalty force for pairs it does not hold),
    and the set of held pairs then cycles, or every held pair pulls apart at once.  That
    happened on 2 of 1500 vectors drawn as tests/test_contact.py draws them (each control
    at a bound or between), on 3 of 1500 near rest, on 1 of 1000 uniform ones warm-started
    from the last, and on none of 1000 from rest.  The state returned is the last round's;
    long time-stepping settled 0.55 mm away from it on one.

    Parameters
    ----------
    net : Network
    u : ndarray, shape (n_controls,), optional
        Speech control vector (default: rest).
    u_full : ndarray, shape (n_full,), optional
        Full per-side vector; overrides ``u``.
    start : ndarray, shape (n_bodies, 2), optional
        Initial guess (default: the rest positions).
    tol_force : float
        Convergence threshold on the largest nodal force, relative to the stiffest anchor
        (so it is in mm of equivalent displacement).
    max_iter : int
        Newton steps allowed (and again per active set of the held-contact re-solve).
    strict : bool
        Raise instead of accepting an unconverged state (see above).

    Returns
    -------
    ndarray, shape (n_bodies, 2)

    Raises
    ------
    ModelError
        Not converged and ``strict``, or not converged to within ``LOOSE_FACTOR * tol_force``.
    InputError
        ``tol_force`` not positive, or ``max_iter`` not a whole number >= 0.
    """
    _check_solver_args(tol_force, max_iter)
    mech = mechanics(net)
    if u_full is None:
        u_full = net.controls.expand(net.controls.rest() if u is None else np.asarray(u, float))
    consts = mech.constants(u_full)  # once per call: every force/energy/matrix below reuses them
    X = np.array(net.rest_positions_mm if start is None else start, float)
    scale = float(np.max(net.springs.stiffness[net.springs.kind == "anchor"]))
    X, converged = _penalty_solve(mech, X, consts, u_full, tol_force=tol_force, scale=scale,
                                  max_iter=max_iter, strict=strict)
    tol = (tol_force if converged else LOOSE_FACTOR * tol_force) * scale
    held = _hold_contacts(mech, X, consts, tol, max_iter)
    if not held.converged:
        msg = _held_failure(held, net.contact_pairs.shape[0], tol=tol, scale=scale, max_iter=max_iter)
        if strict:
            raise ModelError(f"{msg} ({_where(u_full)})")
        log.warning("%s; returning its last state (%s)", msg, _where(u_full))
    X = held.X
    mech.separate_contours(X)
    return X


def _check_solver_args(tol_force: float, max_iter: int) -> None:
    """Raise :class:`InputError` unless ``tol_force`` is positive and ``max_iter`` a whole number >= 0."""
    if not (np.isfinite(tol_force) and tol_force > 0):
        raise InputError(f"tol_force {tol_force!r} must be a positive number (mm of equivalent displacement)")
    if isinstance(max_iter, bool) or not isinstance(max_iter, (int, np.integer)) or max_iter < 0:
        raise InputError(f"max_iter {max_iter!r} must be a whole number >= 0 (Newton steps)")


def _penalty_solve(mech, X: np.ndarray, consts, u_full: np.ndarray, *, tol_force: float, scale: float,
                   max_iter: int, strict: bool) -> tuple[np.ndarray, bool]:
    """The penalty force balance solved from ``X`` (:func:`_newton`): its state and whether it
    met ``tol_force``.  Unconverged, it is accepted with a warning within ``LOOSE_FACTOR`` x the
    tolerance unless ``strict``; otherwise :class:`ModelError`."""
    X, residual = _newton(mech, X, consts, tol_force, scale, max_iter)
    converged = residual < tol_force
    if not converged:
        msg = (f"equilibrium did not converge in {max_iter} Newton steps: residual {residual:.3g} mm "
               f"(largest nodal force / stiffest anchor), tolerance {tol_force:.3g} mm")
        if strict or residual >= LOOSE_FACTOR * tol_force:
            raise ModelError(f"{msg}; the control vector may be outside the model's range ({_where(u_full)})")
        # accepted at the loose tolerance, and the contact re-solve held to it too
        log.warning("%s; accepting it within %g x the tolerance (%s)", msg, LOOSE_FACTOR, _where(u_full))
    return X, converged


def _held_failure(held: _Held, n_pairs: int, *, tol: float, scale: float, max_iter: int) -> str:
    """What went wrong in an unconverged held-contact re-solve, for the warning or the error."""
    pairs = f"lip pairs {list(held.changing)} of {n_pairs}"
    if held.pulled_apart:
        why = f"in round {held.rounds} every held pair ({pairs}) pulls apart, so the state holding them is no equilibrium"
    elif held.changing:
        why = f"after {held.rounds} rounds the held set was still changing ({pairs} joining or leaving it)"
    else:
        why = f"{held.iterations} of {max_iter} Newton steps in round {held.rounds}"
    return (f"equilibrium's held-contact re-solve did not converge: residual {held.residual / scale:.3g} mm, "
            f"tolerance {tol / scale:.3g} mm; {why}")
