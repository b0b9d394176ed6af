"""The per-frame search of the fits: the objective, the bounds transform and Nelder-Mead.

Both fits (:func:`synth.fitting.static.fit_static`, :func:`synth.fitting.dynamic.fit_dynamic`)
run one bounded Nelder-Mead search per frame (:func:`scipy.optimize.minimize`).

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

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize

from ..core.errors import InputError
from ..core.landmarks import POINT_NAMES
from ..model.geometry import Network

__all__ = [
    "DEFAULT_REGULARISATION_MM",
    "REGULARISE_TOWARDS",
    "SearchOptions",
    "PRECISE_SEARCH",
    "BoundsTransform",
    "FrameSearch",
    "distance_sum",
    "check_regularisation",
    "check_point_weights",
]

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


def check_regularisation(regularisation, towards) -> float:
    """The ridge weight (mm) as a float, after checking it and ``towards``."""
    try:
        reg = float(regularisation)
    except (TypeError, ValueError) as exc:
        raise InputError(f"regularisation = {regularisation!r}; expected a number of mm >= 0") from exc
    if not (math.isfinite(reg) and reg >= 0):
        raise InputError(f"regularisation = {regularisation!r}; expected a finite number of mm >= 0")
    if towards not in REGULARISE_TOWARDS:
        raise InputError(f"towards = {towards!r}; expected one of {', '.join(REGULARISE_TOWARDS)}")
    return reg


class BoundsTransform:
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


class FrameSearch:
    """Runs the per-frame Nelder-Mead with restarts and counts evaluations."""

    def __init__(self, options: SearchOptions, transform: BoundsTransform):
        self.options = options
        self.tf = transform

    def run(self, fun: Callable[[np.ndarray], float], u0: np.ndarray, step: float) -> tuple[np.ndarray, float, int]:
        """Minimise ``fun(y)`` from ``u0`` (n_controls,), first simplex ``step`` of each range.

        Returns the best vector (n_controls,), within bounds, its value and the evaluations spent.
        """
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


def distance_sum(P: np.ndarray, T: np.ndarray, smoothing_mm: float = 0.0, weights: np.ndarray | None = None) -> float:
    """Total (weighted) distance in mm between model points ``P`` and targets ``T`` (7, 2), smoothed
    within ``smoothing_mm`` (module notes; 0: the plain distance)."""
    d = P - T
    if smoothing_mm > 0:
        e2 = smoothing_mm * smoothing_mm
        dist = np.sqrt(d[:, 0] ** 2 + d[:, 1] ** 2 + e2) - smoothing_mm
    else:
        dist = np.sqrt(d[:, 0] ** 2 + d[:, 1] ** 2)
    return float(dist.sum() if weights is None else dist @ weights)


def check_point_weights(weights) -> np.ndarray | None:
    """The objective's point weights (7,) as floats, or None for all 1."""
    if weights is None:
        return None
    w = np.asarray(weights, float)
    if w.shape != (len(POINT_NAMES),) or not np.all(np.isfinite(w)) or np.any(w < 0) or not w.any():
        raise InputError(f"point_weights = {weights!r}; expected {len(POINT_NAMES)} finite weights >= 0, not all 0")
    return w

