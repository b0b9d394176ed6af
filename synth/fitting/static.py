"""The static fit: per frame, the input vector whose equilibrium posture best matches the points.

The model point of an input vector is its equilibrium posture
(:func:`synth.model.equilibrium.equilibrium`): the posture the face settles to.  The
objective and the search are in :mod:`synth.fitting.search`, the result in
:mod:`synth.fitting.fit`.
"""
from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable

import numpy as np

from ..core.errors import ModelError
from ..model.equilibrium import equilibrium
from ..model.geometry import Network
from .fit import FitResult, empty_rows, fit_result, prepare_fit, record_frame
from .search import (DEFAULT_REGULARISATION_MM, BoundsTransform, FrameSearch, SearchOptions, check_point_weights,
                     distance_sum)

log = logging.getLogger(__name__)

__all__ = ["fit_static"]

Progress = Callable[[int, int], None]


def fit_static(net: Network, target_points_mm: np.ndarray, *, valid: np.ndarray | None = None,
               regularisation: float = DEFAULT_REGULARISATION_MM, towards: str = "rest",
               x0: np.ndarray | None = None, options: SearchOptions | None = None,
               point_weights: np.ndarray | None = None, progress: Progress | None = None) -> FitResult:
    """Fit every frame's equilibrium posture to its seven points (Nelder-Mead per frame).

    Parameters
    ----------
    net : Network
        The model; its rest shape should match the track's rest pose
        (:func:`~synth.fitting.fit.network_for_track`).
    target_points_mm : ndarray, shape (F, 7, 2)
        Normalised points (model frame: mm, y up, rest-centred, rest width 50 mm), in
        :data:`~synth.core.landmarks.POINT_NAMES` order; NaN rows where not measured.
    valid : ndarray of bool, shape (F,), optional
        Frames to fit (default: those whose points are all finite).  Other frames are not
        fitted and their rows stay NaN; the next fitted frame warm-starts from the last
        fitted one.
    regularisation : float
        Ridge weight in mm (:mod:`synth.fitting.search`); 0 turns it off.
    towards : {"rest", "previous"}
        The ridge's reference: the rest vector or the previous fitted frame's vector.
    x0 : ndarray, shape (n_controls,), optional
        Start vector for the first fitted frame (default: rest); must be within bounds.
    options : SearchOptions, optional
    point_weights : ndarray, shape (7,), optional
        Weights of the points' distances in the objective (default: all 1, the paper's total
        distance).  ``residual_mm`` stays the unweighted mean distance.
    progress : callable, optional
        Called as ``progress(frames_done, n_frames)`` after every frame.

    Returns
    -------
    FitResult
        ``mode="static"``.

    Raises
    ------
    InputError
        Bad shapes, a valid frame with NaN points, bad options.
    ModelError
        If the equilibrium at the start vector fails beyond its loose tolerance (never seen
        within bounds).  Vectors tried by the search whose equilibrium does not converge are
        scored as infinite (logged at debug level).
    """
    target, ok, reg, u_prev, options = prepare_fit(
        net, target_points_mm, valid=valid, regularisation=regularisation, towards=towards, x0=x0, options=options)
    weights = check_point_weights(point_weights)
    F = target.shape[0]
    tf = BoundsTransform(net)
    search = FrameSearch(options, tf)
    rest_z = tf.z(net.controls.rest())
    out = empty_rows(F, net)
    X_prev = equilibrium(net, u_prev, strict=False)  # only Newton's first warm start: warn, go on
    first = True
    for k in range(F):
        if ok[k]:
            t0 = time.perf_counter()
            ref_z = rest_z if towards == "rest" else tf.z(u_prev)
            u, X, f_best, nfev = _fit_frame(net, target[k], search, tf, u_start=u_prev, X_start=X_prev, ref_z=ref_z,
                                            reg=reg, weights=weights, smoothing_mm=options.smoothing_mm,
                                            step=options.first_frame_step if first else options.initial_step)
            record_frame(out, k, net=net, u=u, X=X, T=target[k], objective=f_best, n_evaluations=nfev + 1, t0=t0)
            u_prev, X_prev, first = u, X, False
        if progress is not None:
            progress(k + 1, F)
    log.info("static fit: %d of %d frames, mean residual %.3f mm, %.1f s", int(ok.sum()), F,
             np.nanmean(out["residual_mm"]) if ok.any() else float("nan"), float(out["seconds"].sum()))
    return fit_result(net, out, mode="static", reg=reg, towards=towards)


def _fit_frame(net: Network, T: np.ndarray, search: FrameSearch, tf: BoundsTransform, *, u_start: np.ndarray,
               X_start: np.ndarray, ref_z: np.ndarray, reg: float, weights: np.ndarray | None, smoothing_mm: float,
               step: float) -> tuple[np.ndarray, np.ndarray, float, int]:
    """One frame's search from ``u_start`` (posture ``X_start``): vector, posture, objective, evaluations."""
    warm = {"X": X_start}

    def objective(y: np.ndarray) -> float:
        u = tf.u(y)
        try:
            # strict: an unconverged posture would score a point that is not the
            # model's, so the search is steered away from it instead
            X = equilibrium(net, u, start=warm["X"], strict=True)
        except ModelError as exc:
            log.debug("equilibrium failed at %s; scored as infinite: %s", u, exc)
            return math.inf
        warm["X"] = X
        dz = tf.z(u) - ref_z
        return distance_sum(net.landmarks(X), T, smoothing_mm, weights) + reg * float(dz @ dz)

    u, f_best, nfev = search.run(objective, u_start, step)
    # the best vector converged when it was scored (strict, above), but from another
    # warm start: an unconverged re-solve keeps the frame, with equilibrium's warning
    X = equilibrium(net, u, start=warm["X"], strict=False)
    return u, X, f_best, nfev
