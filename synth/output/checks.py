"""Argument checks shared by the mouth-cue and viseme-weight exports."""
from __future__ import annotations

import math

import numpy as np

from ..core.errors import InputError
from ..core.landmarks import POINT_NAMES


def frame_points(points_mm, what: str = "points_mm") -> np.ndarray:
    """``points_mm`` as finite float millimetres of shape (F, 7, 2), F >= 1 (:data:`POINT_NAMES` order)."""
    p = np.asarray(points_mm, dtype=float)
    if p.ndim != 3 or p.shape[1:] != (len(POINT_NAMES), 2) or p.shape[0] == 0:
        raise InputError(f"{what} has shape {p.shape}; expected (F, 7, 2) with F >= 1, points in POINT_NAMES order")
    if not np.all(np.isfinite(p)):
        raise InputError(f"{what} holds non-finite values; expected finite millimetres")
    return p


def positive(value, what: str) -> float:
    """``value`` as a positive finite float; ``what`` names it in the error."""
    try:
        v = float(value)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{what} {value!r} is not a number; expected a positive number") from exc
    if not math.isfinite(v) or v <= 0:
        raise InputError(f"{what} {value!r} is not usable; expected a positive finite number")
    return v
