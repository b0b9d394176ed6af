"""Parameter determination: the input vectors that reproduce a measured lip track.

Section 5.3 of Waters & Frisbie (1995): in every frame the seven digitised points (the
lip corners, the upper and lower vermilion margins and inner lip edges at the midline,
the chin; :data:`synth.core.landmarks.POINT_NAMES`) are matched by the model, "the Nelder-Mead
optimization procedure then determined the input vector which, when applied to the model,
best matched the digitized data", best meaning "the minimum total distance between the
reference points on the digitized frames and the corresponding points on the model".

Two fits, both one Nelder-Mead search per frame (:mod:`synth.fitting.search`: the objective,
the bounds, the speed):

:func:`synth.fitting.static.fit_static`
    The model point of an input vector is its equilibrium posture
    (:func:`synth.model.equilibrium.equilibrium`): the posture the face settles to.
:func:`synth.fitting.dynamic.fit_dynamic`
    The paper's "driven with a new input vector at the start of each frame": from the
    simulated state at frame ``k - 1`` (:class:`synth.model.dynamics.Simulator`), the vector that,
    applied for one frame interval ``1 / fps``, best matches frame ``k``; the state is then
    advanced with it.  Inertia and damping make this vector lead the static one.

This module holds what both share: the model for a track (:func:`network_for_track`,
:func:`rest_offset_mm`), the checked inputs, the result (:class:`FitResult`) and its CSV
(:func:`write_fit_csv`).
"""
from __future__ import annotations

import csv
import os
import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ..core.errors import InputError, OutputError
from ..core.fileio import atomic_output
from ..core.landmarks import POINT_NAMES
from ..model.geometry import Network, build_network
from ..model.spec import RestShape
from .search import DEFAULT_REGULARISATION_MM, SearchOptions, check_regularisation, distance_sum

__all__ = [
    "N_POINTS",
    "FitResult",
    "network_for_track",
    "rest_offset_mm",
    "prepare_fit",
    "empty_rows",
    "record_frame",
    "fit_result",
    "write_fit_csv",
]

N_POINTS = len(POINT_NAMES)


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


def prepare_fit(net, target_points_mm, *, valid, regularisation, towards, x0, options):
    """Checked inputs of a fit: targets (F, 7, 2), frames to fit (F,), ridge weight, start vector, options."""
    target = _check_points(target_points_mm, what="target points")
    ok = _check_valid(target, valid)
    reg = check_regularisation(regularisation, towards)
    u_start = net.controls.rest() if x0 is None else net.controls.check(np.asarray(x0, float), what="x0")
    options = options if options is not None else SearchOptions()
    if not isinstance(options, SearchOptions):
        raise InputError(f"options is a {type(options).__name__}; expected a SearchOptions")
    return target, ok, reg, np.array(u_start, float), options


def empty_rows(F: int, net: Network) -> dict:
    """The result's columns for F frames, every row not fitted (NaN; 0 evaluations and seconds)."""
    n = net.controls.size
    return dict(controls=np.full((F, n), np.nan), residual_mm=np.full(F, np.nan),
                postures=np.full((F, N_POINTS, 2), np.nan), n_evaluations=np.zeros(F, int),
                seconds=np.zeros(F), positions_mm=np.full((F, net.n_bodies, 2), np.nan),
                objective=np.full(F, np.nan))


def record_frame(out: dict, k: int, *, net: Network, u: np.ndarray, X: np.ndarray, T: np.ndarray,
                 objective: float, n_evaluations: int, t0: float) -> None:
    """Fill row ``k`` of ``out`` (:func:`empty_rows`): vector ``u``, positions ``X``, target ``T`` (7, 2),
    the search's ``objective`` and evaluations, the wall time since ``t0`` (``time.perf_counter``)."""
    P = net.landmarks(X)
    out["controls"][k] = u
    out["positions_mm"][k] = X
    out["postures"][k] = P
    out["residual_mm"][k] = distance_sum(P, T) / N_POINTS
    out["objective"][k] = objective
    out["n_evaluations"][k] = n_evaluations
    out["seconds"][k] = time.perf_counter() - t0


def fit_result(net: Network, out: dict, *, mode: str, reg: float, towards: str) -> FitResult:
    """The :class:`FitResult` of the filled rows ``out``."""
    width = float(net.spec.rest_width_mm)
    return FitResult(residual_frac=out["residual_mm"] / width, mode=mode, regularisation_mm=reg,
                     towards=towards, control_names=tuple(net.controls.names), **out)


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
