"""The dynamic fit: per frame interval, the input vector that drives the simulated face onto the points.

The paper's "driven with a new input vector at the start of each frame": from the simulated
state at frame ``k - 1`` (:class:`synth.model.dynamics.Simulator`), the vector that, applied for
one frame interval ``1 / fps``, best matches frame ``k``; the state is then advanced with it.
Inertia and damping make this vector lead the static one.  The objective and the search are in
:mod:`synth.fitting.search`, the result in :mod:`synth.fitting.fit`.
"""
from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable

import numpy as np

from ..core.controls import ControlSchedule
from ..core.errors import InputError, ModelError
from ..model.dynamics import INTEGRATORS, Simulator, State
from ..model.geometry import Network
from .fit import FitResult, empty_rows, fit_result, prepare_fit, record_frame
from .search import DEFAULT_REGULARISATION_MM, BoundsTransform, FrameSearch, SearchOptions, distance_sum
from .static import fit_static

log = logging.getLogger(__name__)

__all__ = ["fit_dynamic"]

Progress = Callable[[int, int], None]


def fit_dynamic(net: Network, target_points_mm: np.ndarray, *, fps: float, valid: np.ndarray | None = None,
                regularisation: float = DEFAULT_REGULARISATION_MM, towards: str = "rest",
                x0: np.ndarray | None = None, initial_state: State | None = None,
                integrator: str = "implicit", options: SearchOptions | None = None,
                progress: Progress | None = None) -> FitResult:
    """Fit one input vector per frame interval through the dynamics.

    Frame ``k``'s vector is switched on at frame ``k - 1`` and held for ``1 / fps``; it is
    the one whose simulated posture at frame ``k`` best matches frame ``k`` (same objective
    as :func:`~synth.fitting.static.fit_static`).  The state is then advanced with it, so each frame starts from
    the simulated (not the measured) state, velocities included.

    Parameters
    ----------
    net : Network
    target_points_mm : ndarray, shape (F, 7, 2)
        As for :func:`~synth.fitting.static.fit_static`.
    fps : float
        Frame rate of the track (frames are taken as consecutive, ``1 / fps`` apart).
    valid : ndarray of bool, shape (F,), optional
        Frames to fit (default: all-finite ones).  Across an invalid frame the state is
        carried by holding the last fitted vector for that frame interval; its rows stay NaN.
    regularisation, towards, x0, options, progress
        As for :func:`~synth.fitting.static.fit_static`.
    initial_state : State, optional
        The state one frame before the first fitted frame.  Default: the first fitted frame
        is fitted statically and the face is taken to be at rest there (zero velocity), as
        the paper's first frame is; its row holds that static fit.
    integrator : {"implicit", "euler"}
        :class:`~synth.model.dynamics.Simulator` integrator.

    Returns
    -------
    FitResult
        ``mode="dynamic"``; ``n_evaluations`` counts one-frame simulations (and, for a
        statically fitted first frame, equilibria).

    Raises
    ------
    InputError
        Bad shapes, fps, state or options.
    ModelError
        If the simulation diverges.
    """
    target, ok, reg, u_prev, options = prepare_fit(
        net, target_points_mm, valid=valid, regularisation=regularisation, towards=towards, x0=x0, options=options)
    dt = 1.0 / _check_fps(fps, integrator)
    F = target.shape[0]
    tf = BoundsTransform(net)
    search = FrameSearch(options, tf)
    rest_z = tf.z(net.controls.rest())
    out = empty_rows(F, net)
    fitted_idx = np.flatnonzero(ok)
    if fitted_idx.size == 0:
        return fit_result(net, out, mode="dynamic", reg=reg, towards=towards)
    state, u_prev, begin = _starting_state(net, target, int(fitted_idx[0]), out, initial_state=initial_state,
                                           dt=dt, reg=reg, towards=towards, u_start=u_prev, options=options)
    if begin and progress is not None:
        progress(begin, F)
    simulate_frame = _frame_simulator(net, integrator=integrator, dt=dt)
    for k in range(begin, F):
        if ok[k]:
            t0 = time.perf_counter()
            ref_z = rest_z if towards == "rest" else tf.z(u_prev)
            u_prev, f_best, nfev = _fit_frame(net, target[k], search, tf, simulate_frame, state=state, u_start=u_prev,
                                              ref_z=ref_z, reg=reg, smoothing_mm=options.smoothing_mm,
                                              step=options.initial_step)
        sim = simulate_frame(u_prev, state)  # not fitted: the last vector is held across the gap
        if ok[k]:
            record_frame(out, k, net=net, u=u_prev, X=sim.X, T=target[k], objective=f_best, n_evaluations=nfev + 1,
                         t0=t0)
        state = State(state.time_s + dt, sim.X, sim.V)
        if progress is not None:
            progress(k + 1, F)
    log.info("dynamic fit: %d of %d frames, mean residual %.3f mm, %.1f s", int(ok.sum()), F,
             float(np.nanmean(out["residual_mm"])), float(out["seconds"].sum()))
    return fit_result(net, out, mode="dynamic", reg=reg, towards=towards)


def _frame_simulator(net: Network, *, integrator: str, dt: float) -> Callable[[np.ndarray, State], Simulator]:
    """``simulate_frame(u, state)``: the simulator one frame interval ``dt`` on, under vector ``u``."""
    schedule = ControlSchedule.constant(net.controls.rest(), net.controls.names)

    def simulate_frame(u: np.ndarray, st: State) -> Simulator:
        sim = Simulator(net, schedule, integrator=integrator, state=st)
        sim.step(net.controls.expand(u), dt)
        return sim

    return simulate_frame


def _check_fps(fps, integrator: str) -> float:
    try:
        fps = float(fps)
    except (TypeError, ValueError) as exc:
        raise InputError(f"fps = {fps!r}; expected a frame rate > 0") from exc
    if not (math.isfinite(fps) and fps > 0):
        raise InputError(f"fps = {fps!r}; expected a finite frame rate > 0")
    if integrator not in INTEGRATORS:
        raise InputError(f"integrator = {integrator!r}; expected one of {', '.join(INTEGRATORS)}")
    return fps


def _check_state(net: Network, state) -> State:
    if not isinstance(state, State):
        raise InputError(f"initial_state is a {type(state).__name__}; expected a synth.model.dynamics.State")
    X = np.asarray(state.positions_mm, float)
    V = np.asarray(state.velocities_mm_s, float)
    shape = (net.n_bodies, 2)
    if X.shape != shape or V.shape != shape or not (np.all(np.isfinite(X)) and np.all(np.isfinite(V))):
        raise InputError(f"initial_state has positions {X.shape} and velocities {V.shape}; expected finite "
                         f"{shape} arrays for this network")
    return State(float(state.time_s), X.copy(), V.copy())



def _starting_state(net: Network, target: np.ndarray, k0: int, out: dict, *, initial_state: State | None,
                    dt: float, reg: float, towards: str, u_start: np.ndarray,
                    options: SearchOptions) -> tuple[State, np.ndarray, int]:
    """The state before the first frame to search, the vector it holds and that frame's row.

    Without ``initial_state`` the first fitted frame ``k0`` is fitted statically (its row of
    ``out`` filled) and the face is taken to be at rest in that posture.
    """
    if initial_state is not None:
        return _check_state(net, initial_state), u_start, 0
    first = fit_static(net, target[k0:k0 + 1], regularisation=reg, towards=towards, x0=u_start, options=options)
    for key in ("controls", "positions_mm", "postures", "residual_mm", "objective", "n_evaluations", "seconds"):
        out[key][k0] = getattr(first, key)[0]
    state = State(k0 * dt, first.positions_mm[0].copy(), np.zeros((net.n_bodies, 2)))
    return state, first.controls[0], k0 + 1


def _fit_frame(net: Network, T: np.ndarray, search: FrameSearch, tf: BoundsTransform,
               simulate_frame: Callable[[np.ndarray, State], Simulator], *, state: State, u_start: np.ndarray,
               ref_z: np.ndarray, reg: float, smoothing_mm: float, step: float) -> tuple[np.ndarray, float, int]:
    """One frame interval's search from ``state``: vector, objective, evaluations."""

    def objective(y: np.ndarray) -> float:
        u = tf.u(y)
        try:
            sim = simulate_frame(u, state)
        except ModelError:
            log.debug("simulation failed at %s; scored as infinite", u)
            return math.inf
        dz = tf.z(u) - ref_z
        return distance_sum(net.landmarks(sim.X), T, smoothing_mm) + reg * float(dz @ dz)

    return search.run(objective, u_start, step)
