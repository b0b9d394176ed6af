"""The seven lip points of the paper (Waters & Frisbie 1995, section 5.3) and the mouth measures.

Every array of lip points in this package has shape ``(..., 7, 2)``: the points axis in
:data:`POINT_NAMES` order and the coordinate axis ``(x, y)``, in the model frame (millimetres,
x to image right, y up, origin at the rest mouth centre).  Index it with the named constants,
``P[..., UPPER_INNER, Y]``, never with bare numbers; the measures below are pure functions over
such arrays.  Sides are *image* sides: ``corner_left`` has the smaller image x.
"""
from __future__ import annotations

from types import MappingProxyType

import numpy as np

from .errors import InputError

#: The seven points digitized in the paper (section 5.3), in this order everywhere.
POINT_NAMES = (
    "corner_left", "corner_right", "upper_outer", "lower_outer", "upper_inner", "lower_inner", "chin",
)
#: Index of each point on the points axis.
CORNER_LEFT, CORNER_RIGHT, UPPER_OUTER, LOWER_OUTER, UPPER_INNER, LOWER_INNER, CHIN = range(len(POINT_NAMES))
#: Name -> index on the points axis.
INDEX = MappingProxyType({name: i for i, name in enumerate(POINT_NAMES)})
#: Index on the coordinate axis.
X, Y = 0, 1

# --------------------------------------------------------------------------------------
# Mouth measures over (..., 7, 2) arrays in the model frame
# --------------------------------------------------------------------------------------


def _check_points(points_mm: np.ndarray) -> np.ndarray:
    points_mm = np.asarray(points_mm, dtype=float)
    if points_mm.ndim < 2 or points_mm.shape[-2:] != (len(POINT_NAMES), 2):
        raise InputError(
            f"mouth points have shape {points_mm.shape}; expected (..., {len(POINT_NAMES)}, 2) in POINT_NAMES order"
        )
    return points_mm


def point_distance(points_mm: np.ndarray, a: str, b: str) -> np.ndarray:
    """Euclidean distance from point ``a`` to point ``b`` (names of :data:`POINT_NAMES`), shape (...)."""
    unknown = [name for name in (a, b) if name not in INDEX]
    if unknown:
        raise InputError(f"unknown lip point {unknown[0]!r}; expected one of {', '.join(POINT_NAMES)}")
    p = _check_points(points_mm)
    diff = p[..., INDEX[b], :] - p[..., INDEX[a], :]
    return np.hypot(diff[..., X], diff[..., Y])


def inner_aperture_mm(points_mm: np.ndarray) -> np.ndarray:
    """Inner lip opening: distance ``upper_inner`` to ``lower_inner``.

    Parameters
    ----------
    points_mm : ndarray, shape (..., 7, 2)
        Points in :data:`POINT_NAMES` order, model frame.

    Returns
    -------
    ndarray, shape (...)
        Euclidean distance (never negative; ~0 at a bilabial closure). NaN
        where a point is NaN.
    """
    return point_distance(points_mm, "upper_inner", "lower_inner")


def outer_aperture_mm(points_mm: np.ndarray) -> np.ndarray:
    """Outer lip height: distance ``upper_outer`` to ``lower_outer``, shape (...)."""
    return point_distance(points_mm, "upper_outer", "lower_outer")


def width_mm(points_mm: np.ndarray) -> np.ndarray:
    """Mouth width: distance ``corner_left`` to ``corner_right``, shape (...)."""
    return point_distance(points_mm, "corner_left", "corner_right")


def upper_lip_y_mm(points_mm: np.ndarray) -> np.ndarray:
    """Height of the upper vermilion margin (``upper_outer`` y, up positive), shape (...)."""
    return _check_points(points_mm)[..., UPPER_OUTER, Y]


def lower_lip_y_mm(points_mm: np.ndarray) -> np.ndarray:
    """Height of the lower vermilion margin (``lower_outer`` y, up positive), shape (...)."""
    return _check_points(points_mm)[..., LOWER_OUTER, Y]


def chin_y_mm(points_mm: np.ndarray) -> np.ndarray:
    """Height of the chin point (``chin`` y; more negative = jaw lower), shape (...)."""
    return _check_points(points_mm)[..., CHIN, Y]


def corner_y_mm(points_mm: np.ndarray) -> np.ndarray:
    """Mean height of the two lip corners (raised in a smile), shape (...)."""
    p = _check_points(points_mm)
    return 0.5 * (p[..., CORNER_LEFT, Y] + p[..., CORNER_RIGHT, Y])


def upper_lip_thickness_mm(points_mm: np.ndarray) -> np.ndarray:
    """Visible upper-lip red height: ``upper_outer`` y minus ``upper_inner`` y, shape (...)."""
    p = _check_points(points_mm)
    return p[..., UPPER_OUTER, Y] - p[..., UPPER_INNER, Y]


def lower_lip_thickness_mm(points_mm: np.ndarray) -> np.ndarray:
    """Visible lower-lip red height: ``lower_inner`` y minus ``lower_outer`` y, shape (...)."""
    p = _check_points(points_mm)
    return p[..., LOWER_INNER, Y] - p[..., LOWER_OUTER, Y]


#: Name -> function of every scalar mouth measure, for tables and fidelity reports.
MOUTH_MEASURES = MappingProxyType(
    {
        "inner_aperture_mm": inner_aperture_mm,
        "outer_aperture_mm": outer_aperture_mm,
        "width_mm": width_mm,
        "upper_lip_y_mm": upper_lip_y_mm,
        "lower_lip_y_mm": lower_lip_y_mm,
        "chin_y_mm": chin_y_mm,
        "corner_y_mm": corner_y_mm,
        "upper_lip_thickness_mm": upper_lip_thickness_mm,
        "lower_lip_thickness_mm": lower_lip_thickness_mm,
    }
)


def mouth_measures(points_mm: np.ndarray) -> dict[str, np.ndarray]:
    """All of :data:`MOUTH_MEASURES` at once.

    Parameters
    ----------
    points_mm : ndarray, shape (..., 7, 2)

    Returns
    -------
    dict of str to ndarray, each of shape (...)
    """
    points_mm = _check_points(points_mm)
    return {name: fn(points_mm) for name, fn in MOUTH_MEASURES.items()}
