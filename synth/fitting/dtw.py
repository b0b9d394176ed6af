"""Dynamic time warping of two feature sequences (:func:`dtw_path`).

Local cost: Euclidean distance between feature vectors (:func:`euclidean_cost`).  Step pattern
"symmetric2" of Sakoe & Chiba (1978): steps (1,0) and (0,1) weight 1, (1,1)
weight 2, so every path has the same total weight n + m and no slope is
favoured.  No local slope constraint (P = 0): espeak-ng's stop closures and
GRID's can differ in length several-fold, which a slope limit of 1/2..2 cannot
follow.  Instead a Sakoe-Chiba band keeps the path within ``band`` frames of the
straight line joining the corners (the proportional split), which stops the
path from collapsing a whole phone onto one frame.  Ends are fixed: the first
and last frames of both segments are matched.
"""
from __future__ import annotations

import math

import numpy as np

from ..core.errors import InputError

__all__ = ["euclidean_cost", "dtw_path"]


def euclidean_cost(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Pairwise Euclidean distances between the rows of ``a`` (n, d) and ``b`` (m, d), shape (n, m)."""
    d2 = (a * a).sum(1)[:, None] + (b * b).sum(1)[None, :] - 2.0 * a @ b.T
    return np.sqrt(np.maximum(d2, 0.0))


def dtw_path(cost: np.ndarray, *, band: int | None = None) -> np.ndarray:
    """Minimum-cost monotone warping path through a local cost matrix.

    Step pattern "symmetric2" (Sakoe & Chiba 1978): from (i-1, j) and (i, j-1)
    at weight 1, from (i-1, j-1) at weight 2; no slope constraint.  The path
    runs from (0, 0) to (n-1, m-1).

    Parameters
    ----------
    cost : ndarray, shape (n, m)
        Non-negative local distances between frame i of one sequence and frame
        j of the other.
    band : int, optional
        Sakoe-Chiba band: only cells within ``band`` frames (counted along the
        longer axis) of the straight line from (0, 0) to (n-1, m-1) are
        allowed.  For a non-square matrix it is widened if needed to the
        slope of that line (rounded up), so a path always exists.  None: no
        band.

    Returns
    -------
    ndarray of int, shape (L, 2)
        The path's (i, j) pairs in order; both columns non-decreasing, each
        step (0,1), (1,0) or (1,1).

    Raises
    ------
    InputError
        If ``cost`` is not a finite 2-D array with both sizes >= 1, or ``band`` < 0.
    """
    c = np.asarray(cost, dtype=float)
    if c.ndim != 2 or 0 in c.shape or not np.isfinite(c).all():
        raise InputError(f"dtw_path needs a finite (n, m) cost matrix with n, m >= 1; got shape {c.shape}")
    n, m = c.shape
    allowed = _band_cells(n, m, band)
    acc, step = _accumulate(c, allowed)
    if not np.isfinite(acc[-1, -1]):  # pragma: no cover - the band widening prevents it
        raise InputError(f"dtw_path: no path through the {n}x{m} cost matrix within band {band}")
    return _backtrack(step)


def _band_cells(n: int, m: int, band: int | None) -> np.ndarray:
    """Cells (n, m) of bool a path may visit: the Sakoe-Chiba band (all of them for None)."""
    allowed = np.ones((n, m), dtype=bool)
    if band is not None:
        if band < 0:
            raise InputError(f"band={band}; expected a number of frames >= 0 or None")
        if n > 1 and m > 1:
            i = np.arange(n)[:, None] / (n - 1)
            j = np.arange(m)[None, :] / (m - 1)
            long_axis = max(n, m) - 1
            short_axis = min(n, m) - 1
            # One step along the short axis moves the line by long/short frames on
            # the long axis; a band narrower than that would cut the path.  A
            # square matrix has the plain diagonal as a path, so any band works.
            needed = 0 if n == m else math.ceil(long_axis / short_axis)
            radius = max(float(band), needed)
            allowed = np.abs(i - j) * long_axis <= radius + 1e-9
    return allowed


def _accumulate(c: np.ndarray, allowed: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Accumulated cost (n, m) and the step into each cell (0 diagonal, 1 from (i-1, j), 2 from (i, j-1))."""
    n, m = c.shape
    inf = np.inf
    acc = np.full((n, m), inf)
    step = np.zeros((n, m), dtype=np.int8)
    row_cost = np.where(allowed[0], c[0], inf)
    acc[0] = np.cumsum(row_cost)
    acc[0, 0] = c[0, 0]
    step[0, 1:] = 2
    for i in range(1, n):
        ci = np.where(allowed[i], c[i], inf)
        vert = acc[i - 1] + ci
        diag = np.full(m, inf)
        diag[1:] = acc[i - 1, :-1] + 2.0 * ci[1:]
        a = np.minimum(vert, diag)
        choice = np.where(diag <= vert, 0, 1).astype(np.int8)
        # Horizontal moves: acc[i, j] = min_k<=j (a[k] + sum_{k<l<=j} c[i, l]),
        # a running minimum over a cumulative sum (no Python loop over j).
        finite = np.where(np.isfinite(ci), ci, 0.0)
        csum = np.cumsum(finite)
        best = np.minimum.accumulate(a - csum) + csum
        best = np.where(np.isfinite(ci), best, inf)
        horiz = np.full(m, inf)
        horiz[1:] = best[:-1] + ci[1:]
        use_h = horiz < a
        acc[i] = np.where(use_h, horiz, a)
        step[i] = np.where(use_h, 2, choice)
    return acc, step


def _backtrack(step: np.ndarray) -> np.ndarray:
    """The path (L, 2) from (0, 0) to the last cell, following ``step`` back from the end."""
    n, m = step.shape
    path = [(n - 1, m - 1)]
    i, j = n - 1, m - 1
    while i > 0 or j > 0:
        s = step[i, j]
        if i == 0:
            j -= 1
        elif j == 0:
            i -= 1
        elif s == 0:
            i, j = i - 1, j - 1
        elif s == 1:
            i -= 1
        else:
            j -= 1
        path.append((i, j))
    return np.array(path[::-1], dtype=int)
