"""Parameter determination: the input vectors that reproduce a measured lip track.

Section 5.3 of Waters & Frisbie (1995): in every frame the seven digitised points (the
lip corners, the upper and lower vermilion margins and inner lip edges at the midline,
the chin; :data:`synth.core.landmarks.POINT_NAMES`) are matched by the model, "the Nelder-Mead
optimization procedure then determined the input vector which, when applied to the model,
best matched the digitized data", best meaning "the minimum total distance between the
reference points on the digitized frames and the corresponding points on the model".

Two fits, both one Nelder-Mead search per frame (:func:`scipy.optimize.minimize`):

:func:`fit_static`
    The model point of an input vector is its equilibrium posture
    (:func:`synth.model.equilibrium.equilibrium`): the posture the face settles to.
:func:`fit_dynamic`
    The paper's "driven with a new input vector at the start of each frame": from the
    simulated state at frame ``k - 1`` (:class:`synth.model.dynamics.Simulator`), the vector that,
    applied for one frame interval ``1 / fps``, best matches frame ``k``; the state is then
    advanced with it.  Inertia and damping make this vector lead the static one.

Objective
---------
For a frame with target points ``T`` (7, 2) and model points ``P(u)``::

    J(u) = sum_i s(|P_i(u) - T_i|)  +  regularisation_mm * sum_j ((u_j - r_j) / (hi_j - lo_j))^2

with ``s(d) = sqrt(d^2 + eps^2) - eps``.  The first term is the paper's total distance
(mm, sum of the seven Euclidean distances), each distance smoothed within
``eps = SearchOptions.smoothing_mm`` (0.05 mm): ``d - eps <= s(d) <= d``.  Without the
smoothing every distance has a kink at 0, where Nelder-Mead stalls with one or two points
still off: fitting the equilibrium of random in-bounds vectors from rest left up to 0.14 mm
on a point unsmoothed, under 0.02 mm smoothed (``PRECISE_SEARCH``).

The second term is a small ridge on the control vector, normalised by each control's
range, towards the reference ``r``: the rest vector (``towards="rest"``, the default: of the
postures that fit, the least effort) or the previous fitted frame's vector
(``towards="previous"``: temporal smoothness; the first frame uses ``x0``).  It is needed
because the problem is underdetermined: the model is left-right symmetric, so the seven
points carry about seven independent coordinates (corner x and y, four midline heights,
the chin) against ten controls, and without the ridge the search wanders along the flat
directions.  :data:`DEFAULT_REGULARISATION_MM` costs little in fit (see its note).  The
reported residuals are always the plain data term: ``residual_mm`` is the *mean* point
distance (unsmoothed total / 7), ``residual_frac`` that divided by the rest mouth width
(50 mm).

Bounds
------
The search runs in transformed coordinates ``y`` (one per control)::

    u = lo + (hi - lo) * (1 - cos(pi * y)) / 2

which maps every real ``y`` into ``[lo, hi]``, so Nelder-Mead runs unconstrained and every
vector it tries, and every vector returned, is within bounds (a final clip only guards the
last bit of rounding).  Unlike clipping, the transform keeps the objective smooth at the
bounds and the simplex does not collapse onto a bound face; a bound is reached as
``y -> 0`` or ``1``, where ``du/dy = 0``, so controls at rest (0) are found exactly.

Speed
-----
Each frame starts from the previous fitted frame's vector (and, for the static fit, its
equilibrium posture as Newton's start; every evaluation then starts from the last one's
posture, a warm Newton start that converges in 1-2 iterations: about 0.4 ms, 1 ms with the
lips held in contact).  The first simplex has sides of :attr:`SearchOptions.initial_step`
of each control's range; after the search converges it is restarted once with a simplex a
quarter that size, which frees it when it has collapsed in a flat valley.  A dynamic
evaluation is a one-frame simulation (about 4 ms at 25 fps), several equilibria's worth.
Figures: ``bench/fit_speed.py``.
"""
from __future__ import annotations

import csv
import logging
import math
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import minimize

from ..core.controls import ControlSchedule
from ..model.dynamics import INTEGRATORS, Simulator, State
from ..model.equilibrium import equilibrium
from ..core.errors import InputError, ModelError, OutputError
from ..core.landmarks import POINT_NAMES
from ..model.geometry import Network, build_network
from ..model.spec import RestShape
from ..core.fileio import atomic_output

log = logging.getLogger(__name__)

Progress = Callable[[int, int], None]

#: Ridge weight (mm of total distance per squared range-normalised control unit): a control
#: driven over its full range away from the reference costs as much as 0.3 mm of total
#: distance, 0.04 mm of mean point distance, an order of magnitude under the trackers' noise
#: (0.25-0.35 mm SD per coordinate at rest, synth.fitting.tracks).  Tuned on GRID s1 bbaf2n, lbid2n,
#: pgid4n (bench/fit_speed.py, static fit): against no ridge it raises the mean point residual
#: by 0.010 mm (0.818 -> 0.829 mm, 1.3 %) and more than halves the summed control level (sum
#: of range fractions, 3.4 -> 1.6), while the frame-to-frame control change drops by 27 %
#: (0.72 -> 0.53).  In an earlier run at tighter tolerances (xatol 0.01, fatol 0.001 mm),
#: 0.1 mm gave level 1.7 and change -28 %, 0.3 mm level 1.2 and -48 %, 1 mm level 0.8 but
#: +0.033 mm of residual.
DEFAULT_REGULARISATION_MM = 0.3
REGULARISE_TOWARDS = ("rest", "previous")
N_POINTS = len(POINT_NAMES)


@dataclass(frozen=True)
class SearchOptions:
    """Nelder-Mead budget for one frame.

    Attributes
    ----------
    initial_step : float
        Side of the first simplex, as a fraction of each control's range (0 to 0.5).  Frame
        to frame, GRID controls move by a few per cent of their range.
    first_frame_step : float
        The same for the first fitted frame, which starts from ``x0`` (default rest) and may
        be far from it.
    xatol : float
        Convergence in the transformed coordinates ``y`` (a change of 0.01 in ``y`` moves a
        control by at most 1.6 % of its range).
    fatol_mm : float
        Convergence of the objective (mm of total distance).
    max_evaluations : int
        Model evaluations per frame, over all restarts.
    restarts : int
        Extra searches from the converged point, each with a simplex ``restart_shrink``
        times the previous size; a restart stops early if it gains under ``fatol_mm``.
    restart_shrink : float
    adaptive : bool
        Gao & Han's (2012) dimension-adapted Nelder-Mead coefficients, which converge better
        than the classic ones in ten dimensions.
    smoothing_mm : float
        ``eps`` of the smoothed distance (module notes); 0 gives the plain distance.

    Notes
    -----
    The default tolerances were tuned on GRID s1 bbaf2n and pgid4n (static fit, ridge
    0.3 mm): against ``xatol=1e-3, fatol_mm=1e-4`` (about 1700 evaluations per frame) they
    change the mean residual by under 0.002 mm with about 300 evaluations per frame; the
    real residual (about 0.8 mm) is the model's, not the search's.  Targets the model can
    match exactly (synthetic postures) need :data:`PRECISE_SEARCH` to come within 0.02 mm.
    """

    initial_step: float = 0.05
    first_frame_step: float = 0.15
    xatol: float = 3e-2
    fatol_mm: float = 3e-3
    max_evaluations: int = 3000
    restarts: int = 1
    restart_shrink: float = 0.25
    adaptive: bool = True
    smoothing_mm: float = 0.05

    def __post_init__(self) -> None:
        if not (isinstance(self.smoothing_mm, (int, float)) and math.isfinite(self.smoothing_mm)
                and self.smoothing_mm >= 0):
            raise InputError(f"SearchOptions.smoothing_mm = {self.smoothing_mm!r}; expected a finite number of mm >= 0")
        for name in ("initial_step", "first_frame_step"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and 0 < value <= 0.5):
                raise InputError(f"SearchOptions.{name} = {value!r}; expected a fraction of the range in (0, 0.5]")
        for name in ("xatol", "fatol_mm"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise InputError(f"SearchOptions.{name} = {value!r}; expected a finite number > 0")
        if not (isinstance(self.max_evaluations, (int, np.integer)) and self.max_evaluations >= 20):
            raise InputError(f"SearchOptions.max_evaluations = {self.max_evaluations!r}; expected an integer >= 20")
        if not (isinstance(self.restarts, (int, np.integer)) and 0 <= self.restarts <= 10):
            raise InputError(f"SearchOptions.restarts = {self.restarts!r}; expected an integer from 0 to 10")
        if not (isinstance(self.restart_shrink, (int, float)) and 0 < self.restart_shrink <= 1):
            raise InputError(f"SearchOptions.restart_shrink = {self.restart_shrink!r}; expected a number in (0, 1]")


#: Tight tolerances for targets the model can reach exactly (synthetic postures): points come
#: within 0.02 mm, at about 2000-2500 evaluations per frame from rest.
PRECISE_SEARCH = SearchOptions(xatol=1e-3, fatol_mm=1e-4, max_evaluations=5000)


@dataclass(frozen=True)
class FitResult:
    """Fitted input vectors of a track, one row per frame.

    Rows of frames that were not fitted (invalid targets) are NaN everywhere (0 in
    ``n_evaluations`` and ``seconds``).

    Attributes
    ----------
    controls : ndarray, shape (F, n_controls)
        Speech control vectors (``net.controls.names`` order), within bounds.
    residual_mm : ndarray, shape (F,)
        Mean distance between the model's and the target's seven points (mm); the data term
        only, without the regularisation.
    residual_frac : ndarray, shape (F,)
        ``residual_mm`` divided by the model's rest mouth width (50 mm).
    postures : ndarray, shape (F, 7, 2)
        The model's seven points (:data:`~synth.core.landmarks.POINT_NAMES`) under the fit.
    n_evaluations : ndarray of int, shape (F,)
        Model evaluations (equilibria or one-frame simulations) spent on each frame.
    seconds : ndarray, shape (F,)
        Wall time spent on each frame.
    positions_mm : ndarray, shape (F, n_bodies, 2)
        All body positions (what the coupling/renderer needs).
    objective : ndarray, shape (F,)
        The minimised value: smoothed total distance (mm) plus the regularisation term.
    mode : str
        ``"static"`` or ``"dynamic"``.
    regularisation_mm : float
    towards : str
    control_names : tuple of str
    """

    controls: np.ndarray
    residual_mm: np.ndarray
    residual_frac: np.ndarray
    postures: np.ndarray
    n_evaluations: np.ndarray
    seconds: np.ndarray
    positions_mm: np.ndarray = field(repr=False)
    objective: np.ndarray = field(repr=False)
    mode: str = "static"
    regularisation_mm: float = DEFAULT_REGULARISATION_MM
    towards: str = "rest"
    control_names: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        for name in ("controls", "residual_mm", "residual_frac", "postures", "n_evaluations", "seconds",
                     "positions_mm", "objective"):
            a = np.array(getattr(self, name))
            a.setflags(write=False)
            object.__setattr__(self, name, a)

    @property
    def n_frames(self) -> int:
        return int(self.controls.shape[0])

    @property
    def fitted(self) -> np.ndarray:
        """Frames that were fitted, (F,) bool."""
        return np.all(np.isfinite(self.controls), axis=1)

    @property
    def mean_residual_mm(self) -> float:
        """Mean of ``residual_mm`` over the fitted frames (NaN if none)."""
        r = self.residual_mm[self.fitted]
        return float(r.mean()) if r.size else float("nan")

    @property
    def frames_per_second(self) -> float:
        """Fitted frames per second of wall time."""
        total = float(self.seconds.sum())
        return float(self.fitted.sum()) / total if total > 0 else float("nan")


# --------------------------------------------------------------------------------------------
# Helpers
# --------------------------------------------------------------------------------------------
def network_for_track(rest_mm: np.ndarray, **kwargs) -> Network:
    """The model with its rest dimensions matched to a track's rest pose (shape (7, 2), mm).

    The paper's "overall dimensions chosen to match"; ``kwargs`` go to
    :func:`~synth.model.geometry.build_network`.
    """
    return build_network(rest_shape=RestShape.from_points_mm(rest_mm), **kwargs)


def rest_offset_mm(net: Network, rest_mm: np.ndarray) -> np.ndarray:
    """Fixed difference (7, 2) between a face's rest points and the model's rest points.

    The symmetric model cannot show a face's own asymmetry: on GRID s1 the inner-lip
    midpoint sits about 1 mm off the corners' midpoint and the chin up to 1.2 mm off the
    midline, a residual of 0.35-0.5 mm (mean point distance) already at rest.  Subtracting
    this offset from every frame (``targets - rest_offset_mm(net, rest)``) fits the motion
    from rest instead of the absolute positions.
    """
    rest = _check_points(rest_mm, what="rest points", frames=False)
    return rest - net.landmarks(net.rest_positions_mm)


def _check_points(points, *, what: str, frames: bool = True) -> np.ndarray:
    try:
        p = np.asarray(points, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{what} are not numeric: {exc}") from exc
    expected = (N_POINTS, 2)
    if (frames and (p.ndim != 3 or p.shape[1:] != expected)) or (not frames and p.shape != expected):
        raise InputError(f"{what} have shape {p.shape}; expected {'(F, 7, 2)' if frames else '(7, 2)'} mm "
                         f"in the order {', '.join(POINT_NAMES)}")
    if not frames and not np.all(np.isfinite(p)):
        raise InputError(f"{what} contain NaN or infinite values; expected finite mm")
    return p


def _check_valid(target: np.ndarray, valid) -> np.ndarray:
    finite = np.all(np.isfinite(target), axis=(1, 2))
    if valid is None:
        return finite
    v = np.asarray(valid)
    if v.shape != (target.shape[0],):
        raise InputError(f"valid has shape {v.shape}; expected ({target.shape[0]},), one flag per frame")
    v = v.astype(bool)
    bad = v & ~finite
    if bad.any():
        raise InputError(f"frame {int(np.flatnonzero(bad)[0])} is marked valid but its points are not all "
                         f"finite; expected finite mm or valid=False")
    return v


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


def _check_regularisation(regularisation, towards) -> float:
    try:
        reg = float(regularisation)
    except (TypeError, ValueError) as exc:
        raise InputError(f"regularisation = {regularisation!r}; expected a number of mm >= 0") from exc
    if not (math.isfinite(reg) and reg >= 0):
        raise InputError(f"regularisation = {regularisation!r}; expected a finite number of mm >= 0")
    if towards not in REGULARISE_TOWARDS:
        raise InputError(f"towards = {towards!r}; expected one of {', '.join(REGULARISE_TOWARDS)}")
    return reg


class _Transform:
    """``u = lo + span (1 - cos(pi y)) / 2`` and its principal inverse (y in [0, 1])."""

    def __init__(self, net: Network):
        self.lo = np.asarray(net.controls.lower, float)
        self.hi = np.asarray(net.controls.upper, float)
        self.span = self.hi - self.lo

    def u(self, y: np.ndarray) -> np.ndarray:
        return np.clip(self.lo + self.span * (0.5 - 0.5 * np.cos(np.pi * y)), self.lo, self.hi)

    def z(self, u: np.ndarray) -> np.ndarray:
        """Range-normalised controls in [0, 1]."""
        return (u - self.lo) / self.span

    def y(self, u: np.ndarray) -> np.ndarray:
        return np.arccos(np.clip(1.0 - 2.0 * self.z(u), -1.0, 1.0)) / np.pi

    def simplex(self, u: np.ndarray, step: float) -> np.ndarray:
        """Initial simplex (n + 1, n) in y: ``u`` and, per control, ``u`` moved by ``step`` of
        its range (upwards, or downwards where that would pass the upper bound)."""
        z = self.z(u)
        y0 = self.y(u)
        out = np.tile(y0, (z.size + 1, 1))
        for j in range(z.size):
            zj = z[j] + step if z[j] + step <= 1.0 else z[j] - step
            out[j + 1, j] = np.arccos(1.0 - 2.0 * zj) / np.pi
        return out


class _Search:
    """Runs the per-frame Nelder-Mead with restarts and counts evaluations."""

    def __init__(self, options: SearchOptions, transform: _Transform):
        self.options = options
        self.tf = transform

    def run(self, fun: Callable[[np.ndarray], float], u0: np.ndarray, step: float) -> tuple[np.ndarray, float, int]:
        opts = self.options
        u = u0
        best_f = math.inf
        nfev = 0
        for attempt in range(opts.restarts + 1):
            budget = opts.max_evaluations - nfev
            if budget < 2 * u.size + 2:
                break
            res = minimize(fun, self.tf.y(u), method="Nelder-Mead",
                           options=dict(initial_simplex=self.tf.simplex(u, step), xatol=opts.xatol,
                                        fatol=opts.fatol_mm, maxfev=budget, adaptive=opts.adaptive))
            nfev += int(res.nfev)
            gain = best_f - float(res.fun)
            if float(res.fun) < best_f:
                best_f = float(res.fun)
                u = self.tf.u(np.asarray(res.x, float))
            if attempt > 0 and gain < opts.fatol_mm:
                break
            step *= opts.restart_shrink
        return u, best_f, nfev


def _distance_sum(P: np.ndarray, T: np.ndarray, smoothing_mm: float = 0.0, weights: np.ndarray | None = None) -> float:
    d = P - T
    if smoothing_mm > 0:
        e2 = smoothing_mm * smoothing_mm
        dist = np.sqrt(d[:, 0] ** 2 + d[:, 1] ** 2 + e2) - smoothing_mm
    else:
        dist = np.sqrt(d[:, 0] ** 2 + d[:, 1] ** 2)
    return float(dist.sum() if weights is None else dist @ weights)


def _check_point_weights(weights) -> np.ndarray | None:
    if weights is None:
        return None
    w = np.asarray(weights, float)
    if w.shape != (N_POINTS,) or not np.all(np.isfinite(w)) or np.any(w < 0) or not w.any():
        raise InputError(f"point_weights = {weights!r}; expected {N_POINTS} finite weights >= 0, not all 0")
    return w


def _prepare(net, target_points_mm, valid, regularisation, towards, x0, options):
    target = _check_points(target_points_mm, what="target points")
    ok = _check_valid(target, valid)
    reg = _check_regularisation(regularisation, towards)
    u_start = net.controls.rest() if x0 is None else net.controls.check(np.asarray(x0, float), what="x0")
    options = options if options is not None else SearchOptions()
    if not isinstance(options, SearchOptions):
        raise InputError(f"options is a {type(options).__name__}; expected a SearchOptions")
    return target, ok, reg, np.array(u_start, float), options


def _empty(F: int, net: Network) -> dict:
    n = net.controls.size
    return dict(controls=np.full((F, n), np.nan), residual_mm=np.full(F, np.nan),
                postures=np.full((F, N_POINTS, 2), np.nan), n_evaluations=np.zeros(F, int),
                seconds=np.zeros(F), positions_mm=np.full((F, net.n_bodies, 2), np.nan),
                objective=np.full(F, np.nan))


def _finish(net: Network, out: dict, *, mode: str, reg: float, towards: str) -> FitResult:
    width = float(net.spec.rest_width_mm)
    return FitResult(residual_frac=out["residual_mm"] / width, mode=mode, regularisation_mm=reg,
                     towards=towards, control_names=tuple(net.controls.names), **out)


# --------------------------------------------------------------------------------------------
# Static fit
# --------------------------------------------------------------------------------------------
def fit_static(net: Network, target_points_mm: np.ndarray, *, valid: np.ndarray | None = None,
               regularisation: float = DEFAULT_REGULARISATION_MM, towards: str = "rest",
               x0: np.ndarray | None = None, options: SearchOptions | None = None,
               point_weights: np.ndarray | None = None, progress: Progress | None = None) -> FitResult:
    """Fit every frame's equilibrium posture to its seven points (Nelder-Mead per frame).

    Parameters
    ----------
    net : Network
        The model; its rest shape should match the track's rest pose
        (:func:`network_for_track`).
    target_points_mm : ndarray, shape (F, 7, 2)
        Normalised points (model frame: mm, y up, rest-centred, rest width 50 mm), in
        :data:`~synth.core.landmarks.POINT_NAMES` order; NaN rows where not measured.
    valid : ndarray of bool, shape (F,), optional
        Frames to fit (default: those whose points are all finite).  Other frames are not
        fitted and their rows stay NaN; the next fitted frame warm-starts from the last
        fitted one.
    regularisation : float
        Ridge weight in mm (see the module notes); 0 turns it off.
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
    target, ok, reg, u_prev, options = _prepare(net, target_points_mm, valid, regularisation, towards, x0, options)
    weights = _check_point_weights(point_weights)
    F = target.shape[0]
    tf = _Transform(net)
    search = _Search(options, tf)
    rest_z = tf.z(net.controls.rest())
    out = _empty(F, net)
    X_prev = equilibrium(net, u_prev, strict=False)  # only Newton's first warm start: warn, go on
    first = True
    for k in range(F):
        if ok[k]:
            t0 = time.perf_counter()
            T = target[k]
            ref_z = rest_z if towards == "rest" else tf.z(u_prev)
            warm = {"X": X_prev}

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
                return _distance_sum(net.landmarks(X), T, options.smoothing_mm, weights) + reg * float(dz @ dz)

            u, f_best, nfev = search.run(objective, u_prev, options.first_frame_step if first else options.initial_step)
            # the best vector converged when it was scored (strict, above), but from another
            # warm start: an unconverged re-solve keeps the frame, with equilibrium's warning
            X = equilibrium(net, u, start=warm["X"], strict=False)
            P = net.landmarks(X)
            out["controls"][k] = u
            out["positions_mm"][k] = X
            out["postures"][k] = P
            out["residual_mm"][k] = _distance_sum(P, T) / N_POINTS
            out["objective"][k] = f_best
            out["n_evaluations"][k] = nfev + 1
            out["seconds"][k] = time.perf_counter() - t0
            u_prev, X_prev, first = u, X, False
        if progress is not None:
            progress(k + 1, F)
    log.info("static fit: %d of %d frames, mean residual %.3f mm, %.1f s", int(ok.sum()), F,
             np.nanmean(out["residual_mm"]) if ok.any() else float("nan"), float(out["seconds"].sum()))
    return _finish(net, out, mode="static", reg=reg, towards=towards)


# --------------------------------------------------------------------------------------------
# Dynamic fit
# --------------------------------------------------------------------------------------------
def fit_dynamic(net: Network, target_points_mm: np.ndarray, *, fps: float, valid: np.ndarray | None = None,
                regularisation: float = DEFAULT_REGULARISATION_MM, towards: str = "rest",
                x0: np.ndarray | None = None, initial_state: State | None = None,
                integrator: str = "implicit", options: SearchOptions | None = None,
                progress: Progress | None = None) -> FitResult:
    """Fit one input vector per frame interval through the dynamics.

    Frame ``k``'s vector is switched on at frame ``k - 1`` and held for ``1 / fps``; it is
    the one whose simulated posture at frame ``k`` best matches frame ``k`` (same objective
    as :func:`fit_static`).  The state is then advanced with it, so each frame starts from
    the simulated (not the measured) state, velocities included.

    Parameters
    ----------
    net : Network
    target_points_mm : ndarray, shape (F, 7, 2)
        As for :func:`fit_static`.
    fps : float
        Frame rate of the track (frames are taken as consecutive, ``1 / fps`` apart).
    valid : ndarray of bool, shape (F,), optional
        Frames to fit (default: all-finite ones).  Across an invalid frame the state is
        carried by holding the last fitted vector for that frame interval; its rows stay NaN.
    regularisation, towards, x0, options, progress
        As for :func:`fit_static`.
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
    target, ok, reg, u_prev, options = _prepare(net, target_points_mm, valid, regularisation, towards, x0, options)
    try:
        fps = float(fps)
    except (TypeError, ValueError) as exc:
        raise InputError(f"fps = {fps!r}; expected a frame rate > 0") from exc
    if not (math.isfinite(fps) and fps > 0):
        raise InputError(f"fps = {fps!r}; expected a finite frame rate > 0")
    if integrator not in INTEGRATORS:
        raise InputError(f"integrator = {integrator!r}; expected one of {', '.join(INTEGRATORS)}")
    dt = 1.0 / fps
    F = target.shape[0]
    tf = _Transform(net)
    search = _Search(options, tf)
    rest_z = tf.z(net.controls.rest())
    schedule = ControlSchedule.constant(net.controls.rest(), net.controls.names)
    out = _empty(F, net)
    fitted_idx = np.flatnonzero(ok)
    if fitted_idx.size == 0:
        return _finish(net, out, mode="dynamic", reg=reg, towards=towards)
    k0 = int(fitted_idx[0])
    if initial_state is None:
        # the face is taken to be at rest in the first fitted frame's static fit
        first = fit_static(net, target[k0:k0 + 1], regularisation=reg, towards=towards, x0=u_prev, options=options)
        for key in ("controls", "positions_mm", "postures", "residual_mm", "objective", "n_evaluations", "seconds"):
            out[key][k0] = getattr(first, key)[0]
        u_prev = first.controls[0]
        state = State(k0 * dt, first.positions_mm[0].copy(), np.zeros((net.n_bodies, 2)))
        begin = k0 + 1
        if progress is not None:
            progress(begin, F)
    else:
        state = _check_state(net, initial_state)
        begin = 0

    def simulate_frame(u: np.ndarray, st: State) -> Simulator:
        sim = Simulator(net, schedule, integrator=integrator, state=st)
        sim.step(net.controls.expand(u), dt)
        return sim

    for k in range(begin, F):
        if not ok[k]:
            sim = simulate_frame(u_prev, state)  # hold the last vector across the gap
            state = State(state.time_s + dt, sim.X, sim.V)
            if progress is not None:
                progress(k + 1, F)
            continue
        t0 = time.perf_counter()
        T = target[k]
        ref_z = rest_z if towards == "rest" else tf.z(u_prev)
        st = state

        def objective(y: np.ndarray) -> float:
            u = tf.u(y)
            try:
                sim = simulate_frame(u, st)
            except ModelError:
                log.debug("simulation failed at %s; scored as infinite", u)
                return math.inf
            dz = tf.z(u) - ref_z
            return _distance_sum(net.landmarks(sim.X), T, options.smoothing_mm) + reg * float(dz @ dz)

        u, f_best, nfev = search.run(objective, u_prev, options.initial_step)
        sim = simulate_frame(u, state)
        P = net.landmarks(sim.X)
        out["controls"][k] = u
        out["positions_mm"][k] = sim.X
        out["postures"][k] = P
        out["residual_mm"][k] = _distance_sum(P, T) / N_POINTS
        out["objective"][k] = f_best
        out["n_evaluations"][k] = nfev + 1
        out["seconds"][k] = time.perf_counter() - t0
        state = State(state.time_s + dt, sim.X, sim.V)
        u_prev = u
        if progress is not None:
            progress(k + 1, F)
    log.info("dynamic fit: %d of %d frames, mean residual %.3f mm, %.1f s", int(ok.sum()), F,
             float(np.nanmean(out["residual_mm"])), float(out["seconds"].sum()))
    return _finish(net, out, mode="dynamic", reg=reg, towards=towards)


# --------------------------------------------------------------------------------------------
# Output
# --------------------------------------------------------------------------------------------
def write_fit_csv(path: str | os.PathLike, result: FitResult, times_s: np.ndarray,
                  control_names: Sequence[str]) -> None:
    """Write a fit as CSV, one row per frame, atomically.

    Columns: ``frame`` (0-based row), ``time_s``, ``u_<control>`` per control,
    ``residual_mm``, ``residual_frac``.  Frames that were not fitted have empty cells.

    Parameters
    ----------
    path : path-like
    result : FitResult
    times_s : ndarray, shape (F,)
        Frame times (e.g. ``LipTrack.times_s``).
    control_names : sequence of str
        One name per column of ``result.controls`` (``net.controls.names``).

    Raises
    ------
    InputError
        If the lengths do not match.
    OutputError
        If the file cannot be written.
    """
    times = np.asarray(times_s, float)
    names = tuple(control_names)
    if times.shape != (result.n_frames,):
        raise InputError(f"times_s has shape {times.shape}; expected ({result.n_frames},), one per fitted frame")
    if len(names) != result.controls.shape[1]:
        raise InputError(f"{len(names)} control names for {result.controls.shape[1]} control columns; "
                         f"expected one name per column")

    def cell(x: float, fmt: str) -> str:
        return format(x, fmt) if np.isfinite(x) else ""

    try:
        with atomic_output(path) as tmp:
            with open(tmp, "w", newline="", encoding="utf-8") as fh:
                w = csv.writer(fh)
                w.writerow(["frame", "time_s", *(f"u_{n}" for n in names), "residual_mm", "residual_frac"])
                for k in range(result.n_frames):
                    w.writerow([k, cell(times[k], ".6f"), *(cell(x, ".6g") for x in result.controls[k]),
                                cell(result.residual_mm[k], ".6f"), cell(result.residual_frac[k], ".8f")])
    except OSError as exc:
        if isinstance(exc, OutputError):
            raise
        raise OutputError(f"cannot write fit CSV {str(path)!r}: {exc}") from exc
