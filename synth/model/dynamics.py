"""Damped second-order motion of the network (Appendix I, eq. 3) and its integrators.

``m_i x_i'' + gamma_i x_i' = f_i^net`` is integrated by one of:

``"euler"``
    The paper's explicit forward Euler, eqs. (4)-(6) exactly as written: the acceleration
    from the forces and velocity at t, then ``v(t+dt) = v + dt a`` and ``x(t+dt) = x + dt
    v(t)``.  It is only conditionally stable: the sub-step is 0.9 of the bound
    ``dt < min_k -2 Re(lambda_k) / |lambda_k|^2`` over the eigenvalues of the linearised
    system in its stiffest state (:func:`euler_stability_bound_s`), about 1.1 ms here.

``"implicit"`` (default)
    A two-stage, second-order, L-stable Rosenbrock method (ROS2, Verwer et al. 1999) with
    the analytic stiffness and damping matrices.  L-stability means any step is stable, at
    any frame rate; the sub-step is picked for accuracy from the network's stiffness and
    mass: ``dt <= 1 / omega_max``, half the explicit leapfrog bound, with ``omega_max^2`` the
    largest eigenvalue of ``M^-1 K`` in the stiffest state (all muscles contracted, lips in
    contact), reported by :func:`implicit_substep_s` and logged.  At that step the result
    agrees with ``scipy.integrate.solve_ivp(method="Radau")`` to under 1 % of a step response.

Control switches fall exactly on sub-step boundaries, so sampling at any frame rate gives
the same trajectory.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from ..core.controls import ControlSchedule, activation_rise
from ..core.errors import InputError, ModelError
from .equilibrium import equilibrium
from .geometry import Network
from .mechanics import Mechanics, mechanics

log = logging.getLogger(__name__)

INTEGRATORS = ("implicit", "euler")
_GAMMA = 1.0 + 1.0 / np.sqrt(2.0)  # ROS2's L-stable parameter
#: Lip pairs closer than this count as touching in the implicit integrator's Jacobian; about
#: what a closing lip travels in one sub-step at 100 mm/s.
CONTACT_MARGIN_MM = 0.25


@dataclass(frozen=True)
class State:
    """Positions and velocities of all bodies, each (n_bodies, 2), at ``time_s``."""

    time_s: float
    positions_mm: np.ndarray
    velocities_mm_s: np.ndarray


@dataclass(frozen=True)
class PostureTrack:
    """Sampled postures: the stage boundary between dynamics and rendering/export.

    Attributes
    ----------
    times_s : ndarray, shape (F,)
    positions_mm : ndarray, shape (F, n_bodies, 2)
    controls : ndarray, shape (F, n_controls)
        The speech control vector in force at each sample.
    """

    times_s: np.ndarray
    positions_mm: np.ndarray
    controls: np.ndarray
    control_names: tuple[str, ...] = field(default=())

    def __len__(self) -> int:
        return int(self.times_s.size)


def _contact_rest_matrices(mech: Mechanics):
    """K and C in the stiffest state the controls allow: rest geometry, every muscle fully
    contracted (a muscle's stiffness grows with its activation) and every lip pair in contact."""
    u = np.ones(mech.net.controls.full_size)
    u[-1] = 0.0
    return mech.matrices(mech.net.rest_positions_mm, u, all_contacts=True)


@lru_cache(maxsize=32)
def _omega_max(mech: Mechanics) -> float:
    K, _ = _contact_rest_matrices(mech)
    m = mech.mass_dof
    A = K / np.sqrt(m)[:, None] / np.sqrt(m)[None, :]
    return float(np.sqrt(max(np.linalg.eigvalsh(0.5 * (A + A.T)).max(), 1e-12)))


def implicit_substep_s(mech: Mechanics) -> float:
    """The default integrator's maximum sub-step, ``1 / omega_max`` (s).

    Half the explicit leapfrog bound ``2 / omega_max``: against ``solve_ivp(Radau)`` on steps
    between visemes, 2 / omega_max left errors up to 2 % of the step (at the corners, whose
    stiffly damped modes carry the fast transient), 1 / omega_max keeps them under 1 %.
    """
    return 1.0 / _omega_max(mech)


@lru_cache(maxsize=32)
def euler_stability_bound_s(mech: Mechanics) -> float:
    """Largest stable step of the paper's forward Euler at rest with the lips in contact (s)."""
    K, C = _contact_rest_matrices(mech)
    m = mech.mass_dof
    n = m.size
    J = np.block([[np.zeros((n, n)), np.eye(n)], [-K / m[:, None], -C / m[:, None]]])
    lam = np.linalg.eigvals(J)
    lam = lam[np.abs(lam) > 1e-9]
    if np.any(lam.real >= 0):
        raise ModelError("the network has an undamped or unstable mode; forward Euler is unstable at any step")
    return float(np.min(-2.0 * lam.real / np.abs(lam) ** 2))


def modal_damping_ratios(mech: Mechanics) -> np.ndarray:
    """Damping ratio of every mode of the linearised rest network, sorted by frequency
    (:func:`synth.model.modes.posture_damping_ratios`: at any posture, held lips joined).

    Each eigenpair ``(lambda, [phi, lambda phi])`` of the state matrix satisfies
    ``(lambda^2 M + lambda C + K) phi = 0``, so with the quotients ``m = phi^H M phi`` (and
    ``c``, ``k`` alike; M, C and K are symmetric) ``lambda`` is a root of ``m l^2 + c l + k``:
    the mode is a one-degree-of-freedom oscillator of frequency ``sqrt(k / m)`` and damping
    ratio ``c / (2 sqrt(k m))``.  That is ``-Re(lambda) / |lambda|`` for an oscillating
    (complex) mode, and it stays finite, and >= 1, for an overdamped (real) one, so the
    margin above critical damping is measured too.

    Returns
    -------
    ndarray, shape (4 * n_bodies,)
        One ratio per eigenvalue (a complex pair gives the same ratio twice).
    """
    K, C = mech.matrices(mech.net.rest_positions_mm, mech.rest_full())
    return damping_ratios(K, C, mech.mass_dof)


def damping_ratios(K: np.ndarray, C: np.ndarray, m: np.ndarray) -> np.ndarray:
    """Damping ratio of every mode of ``M x'' + C x' + K x = 0``, sorted by frequency
    (:func:`modal_damping_ratios`).

    Parameters
    ----------
    K, C : ndarray, shape (n, n)
        Symmetric stiffness and damping.
    m : ndarray, shape (n,)
        The diagonal of M.

    Returns
    -------
    ndarray, shape (2 n,)
    """
    n = m.size
    J = np.block([[np.zeros((n, n)), np.eye(n)], [-K / m[:, None], -C / m[:, None]]])
    _, vectors = np.linalg.eig(J)
    phi = vectors[:n]
    mq = np.einsum("ij,i,ij->j", phi.conj(), m, phi).real
    cq = np.einsum("ij,ik,kj->j", phi.conj(), C, phi).real
    kq = np.einsum("ij,ik,kj->j", phi.conj(), K, phi).real
    if np.any(kq <= 0):
        raise ModelError("a mode has no stiffness (a free mechanism): it has no damping ratio")
    zeta = cq / (2.0 * np.sqrt(kq * mq))
    return zeta[np.argsort(kq / mq, kind="stable")]


class Simulator:
    """Advances the network in time under a control schedule.

    Parameters
    ----------
    net : Network
    schedule : ControlSchedule
        Speech control vectors (``net.controls`` names) switched at given times.
    integrator : {"implicit", "euler"}
    extra_full : ndarray, shape (n_full,), optional
        Added to every expanded control vector (e.g. an expression), before clipping.
    state : State, optional
        Initial state (default: rest, at rest, at ``schedule.times_s[0]``).
    """

    def __init__(self, net: Network, schedule: ControlSchedule, *, integrator: str = "implicit",
                 extra_full: np.ndarray | None = None, state: State | None = None,
                 max_substep_s: float | None = None):
        if integrator not in INTEGRATORS:
            raise InputError(f"integrator {integrator!r} is unknown; expected one of {', '.join(INTEGRATORS)}")
        if tuple(schedule.names) != tuple(net.controls.names):
            raise InputError(f"schedule controls {schedule.names} do not match the model's {net.controls.names}")
        self.net = net
        self.mech = mechanics(net)
        self.schedule = schedule
        self.integrator = integrator
        self.extra_full = None if extra_full is None else np.asarray(extra_full, float)
        if integrator == "implicit":
            self.max_substep_s = implicit_substep_s(self.mech)
        else:
            self.max_substep_s = 0.9 * euler_stability_bound_s(self.mech)
        if max_substep_s is not None:
            self.max_substep_s = min(self.max_substep_s, float(max_substep_s))
        log.debug("integrator %s: max sub-step %.3g ms (omega_max %.1f rad/s)", integrator,
                  1e3 * self.max_substep_s, _omega_max(self.mech))
        if state is None:
            t0 = float(schedule.times_s[0])
            X = net.rest_positions_mm.copy()
            state = State(t0, X, np.zeros_like(X))
        self.time_s = float(state.time_s)
        self.X = np.array(state.positions_mm, float)
        self.V = np.array(state.velocities_mm_s, float)
        self._start_s = float(state.time_s)
        self._gentle_limit = None
        self._last_step_u = None
        self._last_step_consts = None
        self._step_elapsed = 0.0
        self._fold_warned = False
        self._full_cache: dict[int, np.ndarray] = {}
        self._const_cache: dict[int, object] = {}

    # -- controls -------------------------------------------------------------------------
    def full_controls(self, index: int) -> np.ndarray:
        u = self._full_cache.get(index)
        if u is None:
            u = self._with_extra(self.net.controls.expand(self.schedule.values[index]))
            self._full_cache[index] = u
        return u

    def _with_extra(self, u_full: np.ndarray) -> np.ndarray:
        """``u_full`` plus :attr:`extra_full`, with the bounds and the joint limit applied
        (:meth:`synth.core.controls.ControlSpace.in_force`); ``u_full`` itself without an extra
        (the mechanics apply the limits to every vector)."""
        if self.extra_full is None:
            return u_full
        return self.net.controls.in_force(u_full, self.extra_full)

    @property
    def state(self) -> State:
        return State(self.time_s, self.X.copy(), self.V.copy())

    def seek(self, state: State) -> None:
        """Continue from ``state`` (a state this schedule passes through at ``state.time_s``).

        Unlike a new ``Simulator(state=...)``, the time since the last control switch is still
        counted from the schedule's switches, so the sub-steps (which ramp up after every
        switch) are exactly those of one uninterrupted run: re-simulating from a cached state
        reproduces the original trajectory to the bit.
        """
        self.time_s = float(state.time_s)
        self.X = np.array(state.positions_mm, float)
        self.V = np.array(state.velocities_mm_s, float)

    # -- stepping -------------------------------------------------------------------------
    def advance_to(self, t_s: float) -> None:
        """Integrate from the current time to ``t_s`` (>= current time)."""
        if t_s < self.time_s - 1e-12:
            raise InputError(f"cannot advance backwards from {self.time_s} s to {t_s} s")
        times = self.schedule.times_s
        while self.time_s < t_s - 1e-12:
            i = self.schedule.index_at(self.time_s + 1e-12)
            seg_end = times[i + 1] if i + 1 < times.size else np.inf
            t_end = min(t_s, seg_end)
            elapsed = self.time_s - max(float(times[i]), self._start_s)
            if i > 0 and self._gentle_switch(i):
                elapsed = np.inf  # a small change in the controls needs no ramp-up of sub-steps
            self._integrate(t_end - self.time_s, self.full_controls(i), self._constants(i), elapsed_s=elapsed)
            self.time_s = float(t_end)

    def step(self, u_full: np.ndarray, dt_s: float) -> None:
        """Apply a full control vector for ``dt_s`` seconds (DECface-style driving).

        Each call is treated as a new control switch (the sub-steps ramp up again), unless
        ``u_full`` equals the previous call's vector.  :attr:`extra_full` is added (and the sum
        clipped to the controls' ranges), as to the schedule's vectors, before that comparison.
        """
        u_full = self._with_extra(np.asarray(u_full, float))
        same = self._last_step_u is not None and np.array_equal(u_full, self._last_step_u)
        if not same:
            self._last_step_u = u_full.copy()
            self._last_step_consts = self.mech.constants(u_full)
            self._step_elapsed = 0.0
        self._integrate(float(dt_s), u_full, self._last_step_consts, elapsed_s=self._step_elapsed)
        self._step_elapsed += float(dt_s)
        self.time_s += float(dt_s)

    def _gentle_switch(self, index: int) -> bool:
        """Whether the switch into segment ``index`` is small: at most 0.05 in every muscle and
        0.5 mm of jaw.  Finely sampled schedules (dominance blending every 10 ms) consist of
        such switches; their transients are too small to need the short ramp-up sub-steps."""
        if self._gentle_limit is None:
            self._gentle_limit = np.where(np.array(self.net.controls.names) == "jaw_mm", 0.5, 0.05)
        jump = np.abs(self.schedule.values[index] - self.schedule.values[index - 1])
        return bool(np.all(jump <= self._gentle_limit))

    def _constants(self, index: int):
        c = self._const_cache.get(index)
        if c is None:
            if len(self._const_cache) >= 2:
                # time mostly moves forward: keep the memo small (each entry ~3 KB) so that
                # memory does not grow with the length of the schedule
                self._const_cache.clear()
                self._full_cache.clear()
            c = self._const_cache[index] = self.mech.constants(self.full_controls(index))
        return c

    def _integrate(self, duration_s: float, u_full: np.ndarray, consts=None, *, elapsed_s: float = np.inf) -> None:
        """Integrate ``duration_s`` under one control vector switched on ``elapsed_s`` ago.

        A switch is a step in the forcing, and its fast transient is what a large step gets
        wrong; so after a switch the implicit sub-steps start at ``max_substep / 16`` and
        double up to ``max_substep`` (4 extra steps per switch).
        """
        if duration_s <= 0:
            return
        if consts is None:
            consts = self.mech.constants(u_full)
        if self.integrator == "euler":
            n = max(1, int(np.ceil(duration_s / self.max_substep_s - 1e-9)))
            for _ in range(n):
                self._euler(duration_s / n, consts)
        else:
            h_max = self.max_substep_s
            h0 = h_max / 16.0
            remaining = duration_s
            while remaining > 1e-12:
                if elapsed_s + h0 < h_max:
                    h = min(max(h0, elapsed_s + h0), remaining)
                    self._ros2(h, 1, consts)
                    elapsed_s += h
                    remaining -= h
                else:
                    n = max(1, int(np.ceil(remaining / h_max - 1e-9)))
                    self._ros2(remaining / n, n, consts)
                    remaining = 0.0
        if not (np.all(np.isfinite(self.X)) and np.all(np.isfinite(self.V))):
            raise ModelError(f"the simulation diverged (non-finite state) near t = {self.time_s:.3f} s")

    def _contact_step(self, X: np.ndarray, V: np.ndarray) -> None:
        """The contact constraint after a sub-step (:meth:`Mechanics.resolve_contacts`), in place.

        Where the lip contours fold, their separation is skipped: the first time in a run that
        is a warning naming the time and the fold, later ones are logged at debug level only
        (this runs every sub-step, hundreds per second of speech).
        """
        folded = self.mech.resolve_contacts(X, V, near_mm=CONTACT_MARGIN_MM, warn=False)
        if folded and not self._fold_warned:
            self._fold_warned = True
            log.warning("near t = %.4f s the lip contours fold (%s): their separation is skipped, so the lips "
                        "may cross between contact pairs; later folds in this run are logged at debug level",
                        self.time_s, folded)

    def _euler(self, h: float, consts) -> None:
        # eqs. (4)-(6), exactly: a(t) from f(t), v(t); v += h a; x += h v(t)
        a = self.mech.forces(self.X, self.V, consts) / self.net.masses_g[:, None]
        V_old = self.V
        self.V = V_old + h * a
        self.X = self.X + h * V_old
        self._contact_step(self.X, self.V)

    def _ros2(self, h: float, n_steps: int, consts) -> None:
        """``n_steps`` ROS2 steps of size h.

        The Jacobian is formed at the start and re-formed only when the set of lips in (or
        near) contact changes: ROS2 keeps its second order with an approximate Jacobian (it is
        a W-method, Verwer et al. 1999), and the one nonlinearity that changes fast is the
        contact.  Pairs that overlap, or are closing and within ``CONTACT_MARGIN_MM``, count as in
        contact for the Jacobian, so a contact that begins inside a step is treated
        implicitly; without this the one-sided penalty, met explicitly, pumps energy into a
        closure and the lips chatter.  Opening lips are left out, so a release is not slowed.
        C is the exact ``-dF/dV`` (axial and transverse dashpots); K is ``-dF/dX`` at zero
        velocity, the dashpots' velocity-proportional dependence on X left out.
        """
        mech = self.mech
        m = mech.mass_dof
        g = _GAMMA * h
        W = K = None
        active = None
        x0, v0 = self.X.ravel().copy(), self.V.ravel().copy()
        for _ in range(n_steps):
            X, V = x0.reshape(-1, 2), v0.reshape(-1, 2)
            now = mech.contact_closing(X, V, CONTACT_MARGIN_MM)
            if W is None or not np.array_equal(now, active):
                active = now
                K, C = mech.matrices(X, consts, contact_pairs=now)
                A = g * C + g * g * K
                A[np.diag_indices_from(A)] += m
                # an explicit inverse: the matrix is small (2B = 62) and reused for every
                # stage of every sub-step until the contact set changes, and a mat-vec is
                # cheaper than a triangular solve call
                Ainv = np.linalg.inv(A)
                W = Ainv * m[None, :]        # A^-1 M
                WK = g * (Ainv @ K)          # g A^-1 K
            f1v = mech.forces(X, V, consts).ravel() / m
            # (I - g J) k = r with J = [[0, I], [-M^-1 K, -M^-1 C]], reduced to the velocity block:
            # (M + g C + g^2 K) k_v = M r_v - g K r_x,  k_x = r_x + g k_v
            k1v = W @ f1v - WK @ v0
            k1x = v0 + g * k1v
            x1 = x0 + h * k1x
            v1 = v0 + h * k1v
            f2v = mech.forces(x1.reshape(-1, 2), v1.reshape(-1, 2), consts).ravel() / m
            rx = v1 - 2.0 * k1x
            k2v = W @ (f2v - 2.0 * k1v) - WK @ rx
            k2x = rx + g * k2v
            x0 = x0 + h * (1.5 * k1x + 0.5 * k2x)
            v0 = v0 + h * (1.5 * k1v + 0.5 * k2v)
            self._contact_step(x0.reshape(-1, 2), v0.reshape(-1, 2))
        X, V = x0.reshape(-1, 2), v0.reshape(-1, 2)
        self.X, self.V = X, V


def simulate(net: Network, schedule: ControlSchedule, times_s: np.ndarray, *, integrator: str = "implicit",
             extra_full: np.ndarray | None = None, state: State | None = None,
             progress=None) -> PostureTrack:
    """Simulate and sample postures at ``times_s`` (shape (F,), non-decreasing).

    Returns
    -------
    PostureTrack
        ``positions_mm`` (F, n_bodies, 2) and the speech controls in force at each sample.
    """
    times = np.asarray(times_s, float)
    if times.ndim != 1 or np.any(np.diff(times) < 0):
        raise InputError("sample times must be a non-decreasing 1-D array")
    sim = Simulator(net, schedule, integrator=integrator, extra_full=extra_full, state=state)
    out = np.empty((times.size, net.n_bodies, 2))
    ctrl = np.empty((times.size, net.controls.size))
    for k, t in enumerate(times):
        sim.advance_to(t)
        out[k] = sim.X
        ctrl[k] = schedule.at(t)
        if progress is not None:
            progress(k + 1, times.size)
    return PostureTrack(times, out, ctrl, tuple(net.controls.names))


def step_overshoot(net: Network, X_from: np.ndarray, X_to: np.ndarray, u_to: np.ndarray, *,
                   duration_s: float = 0.4, samples: int = 81, u_from: np.ndarray | None = None,
                   rise_s: float = 0.0, jaw_rise_s: float = 0.0) -> np.ndarray:
    """How far each body passes its final position on a step between two postures.

    The controls switch at t = 0 from whatever held ``X_from`` (n_bodies, 2) to ``u_to``
    (speech vector, shape (n_controls,)), whose equilibrium is ``X_to``; the motion is
    sampled ``samples`` times over ``duration_s``.  Section 4 of the paper: the skin should
    neither oscillate nor overshoot.  With ``rise_s`` > 0 the step is one of neural commands
    from ``u_from`` (required then), which the muscle activations follow with that time
    constant (:func:`synth.core.controls.activation_rise`), as in the coarticulation schedules.

    Returns
    -------
    ndarray, shape (n_bodies,)
        Largest signed distance (mm) beyond ``X_to`` along each body's step direction
        (0 where the body never passes it; bodies that do not move count their whole drift).
    """
    schedule = ControlSchedule.constant(u_to, net.controls.names)
    if rise_s > 0 or jaw_rise_s > 0:
        if u_from is None:
            raise InputError("step_overshoot with rise_s > 0 needs u_from, the command before the step")
        schedule = activation_rise(schedule, rise_s=rise_s, jaw_rise_s=jaw_rise_s, initial=net.controls.check(np.asarray(u_from, float),
                                                                                        what="u_from"))
    sim = Simulator(net, schedule)
    sim.X = np.array(X_from, float)
    step = np.asarray(X_to, float) - sim.X
    size = np.linalg.norm(step, axis=1)
    unit = np.where(size[:, None] > 1e-9, step / np.maximum(size, 1e-12)[:, None], 0.0)
    past = np.zeros(net.n_bodies)
    for t in np.linspace(0.0, duration_s, samples):
        sim.advance_to(t)
        past = np.maximum(past, np.einsum("ij,ij->i", sim.X - X_to, unit))
    return past


#: The step-overshoot allowance of section 4's check: max(0.3 mm, 5 % of a node's step).
OVERSHOOT_FLOOR_MM = 0.3
OVERSHOOT_FRACTION = 0.05


def worst_step_overshoot(net: Network, vectors: dict, *, rise_s: float = 0.0,
                         jaw_rise_s: float = 0.0) -> tuple[float, tuple[str, str]]:
    """The worst overshoot over the steps between every ordered pair of ``vectors``.

    Parameters
    ----------
    vectors : dict of str to ndarray, shape (n_controls,)
        Named speech vectors (e.g. one phoneme per viseme class).
    rise_s, jaw_rise_s : float
        The activation rise the steps pass through (:func:`step_overshoot`).

    Returns
    -------
    ratio : float
        Largest overshoot of any node as a multiple of its allowance,
        ``max(OVERSHOOT_FLOOR_MM, OVERSHOOT_FRACTION * |step|)``.
    pair : (str, str)
        The step it happened on.
    """
    # strict: an overshoot measured against an unconverged end posture would mean nothing
    eq = {k: equilibrium(net, v, strict=True) for k, v in vectors.items()}
    worst = (0.0, ("", ""))
    for a in vectors:
        for b in vectors:
            if a == b:
                continue
            past = step_overshoot(net, eq[a], eq[b], vectors[b], u_from=vectors[a], rise_s=rise_s,
                                  jaw_rise_s=jaw_rise_s)
            allowed = np.maximum(OVERSHOOT_FLOOR_MM, OVERSHOOT_FRACTION * np.linalg.norm(eq[b] - eq[a], axis=1))
            worst = max(worst, (float(np.max(past / allowed)), (a, b)))
    return worst
