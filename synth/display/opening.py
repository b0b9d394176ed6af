"""The lips' opening: its outline and its anti-aliased pixel coverage.

The model's inner lip contours have one point per orbicularis segment; the opening's outline
passes an interpolating spline through each (:func:`smooth_contour`), so that a 9-point
contour shows no corners, and :func:`opening_coverage` integrates the polygon between them
over the pixels exactly along a few vertical lines per pixel column.
"""
from __future__ import annotations

import numpy as np

#: Sub-columns per pixel for the opening coverage.  Coverage along each is
#: exact, and lip edges run mostly horizontally, so 4 are enough for the
#: steeper stretches near the corners.
_COVERAGE_SUBCOLUMNS = 4
#: Spline points per contour segment for the opening outline: at 9 points per
#: contour, 4 keep the chord error of the spline under 0.05 mm.
_CONTOUR_STEPS = 4


def smooth_contour(points: np.ndarray, *, steps: int = _CONTOUR_STEPS) -> np.ndarray:
    """Interpolating spline through a lip contour (centripetal Catmull-Rom).

    The model's contours have one point per orbicularis segment (9 for 8
    segments), and a polygon through them shows its corners.  The centripetal
    parametrisation never overshoots into loops, and the end points (the
    commissures) are kept, so the mouth corners stay sharp.

    Parameters
    ----------
    points : ndarray, shape (K, 2)
    steps : int
        Output points per input segment.

    Returns
    -------
    ndarray, shape ((K - 1) * steps + 1, 2)
        Passes through every input point.
    """
    p = np.asarray(points, dtype=np.float64)
    k = p.shape[0]
    if k < 3 or steps < 2:
        return p
    # Phantom end points mirror the neighbours: natural end tangents.
    ext = np.concatenate([2 * p[:1] - p[1:2], p, 2 * p[-1:] - p[-2:-1]])
    d = np.maximum(np.hypot(*np.diff(ext, axis=0).T) ** 0.5, 1e-9)  # centripetal knot gaps
    tk = np.concatenate([[0.0], np.cumsum(d)])
    s = np.arange(steps) / steps
    # Segment i runs from ext[i + 1] to ext[i + 2]; Barry-Goldman pyramid.
    t0, t1, t2, t3 = (tk[j:j + k - 1, None] for j in range(4))
    q0, q1, q2, q3 = (ext[j:j + k - 1, None, :] for j in range(4))
    tt = (t1 + (t2 - t1) * s[None, :])[..., None]
    t0, t1, t2, t3 = (a[..., None] for a in (t0, t1, t2, t3))
    a1 = ((t1 - tt) * q0 + (tt - t0) * q1) / (t1 - t0)
    a2 = ((t2 - tt) * q1 + (tt - t1) * q2) / (t2 - t1)
    a3 = ((t3 - tt) * q2 + (tt - t2) * q3) / (t3 - t2)
    b1 = ((t2 - tt) * a1 + (tt - t0) * a2) / (t2 - t0)
    b2 = ((t3 - tt) * a2 + (tt - t1) * a3) / (t3 - t1)
    c = ((t2 - tt) * b1 + (tt - t1) * b2) / (t2 - t1)
    return np.concatenate([c.reshape(-1, 2), p[-1:]])


def opening_coverage(upper: np.ndarray, lower: np.ndarray, ox: int, oy: int, ex: int, ey: int):
    """Anti-aliased coverage of the mouth opening over the box [ox, ex) x [oy, ey).

    The opening is the polygon of the upper contour left to right, then the
    lower one right to left (image pixels, y down), where it winds positively:
    where the contours cross (lips pressed together) nothing is open.  Each
    pixel column is sampled by :data:`_COVERAGE_SUBCOLUMNS` vertical lines;
    along each line the open y-interval is found exactly and integrated over
    the pixel rows.  A zero-area opening (closed lips) gives exactly zero.

    Parameters
    ----------
    upper, lower : ndarray, shape (K, 2) and (M, 2)
        Contours in image pixels, left to right.

    Returns
    -------
    alpha : ndarray, shape (ey - oy, ex - ox)
        Coverage in [0, 1].
    dist_px : ndarray, same shape
        Vertical distance from each pixel centre to the nearest contour in its
        column (for the lips' shadow), inf where none.
    """
    n = _COVERAGE_SUBCOLUMNS
    cols = np.arange(ox, ex)
    xs = (cols[:, None] - 0.5 + (np.arange(n) + 0.5) / n).ravel()  # (C*n,)
    if np.all(np.diff(upper[:, 0]) > 0) and np.all(np.diff(lower[:, 0]) > 0):
        # Usual case, both contours are functions of x: each line meets the
        # upper contour once (entering) and the lower once (leaving).
        inside_x = (xs >= max(upper[0, 0], lower[0, 0])) & (xs < min(upper[-1, 0], lower[-1, 0]))
        yc = np.stack([np.interp(xs, upper[:, 0], upper[:, 1]), np.interp(xs, lower[:, 0], lower[:, 1])], axis=1)
        yc = np.where(inside_x[:, None], yc, np.inf)
        top, bot = yc[:, :1], yc[:, 1:]
        active = inside_x[:, None] & (top < bot)
    else:
        # General polygon: all crossings per line, sorted, with the winding.
        poly = np.concatenate([upper, lower[::-1]])
        a, b = poly, np.roll(poly, -1, axis=0)
        ax, ay, bx, by = a[:, 0], a[:, 1], b[:, 0], b[:, 1]
        hit = (xs[:, None] >= np.minimum(ax, bx)) & (xs[:, None] < np.maximum(ax, bx))  # vertices once
        with np.errstate(divide="ignore", invalid="ignore"):
            yc = ay + (xs[:, None] - ax) * (by - ay) / (bx - ax)
        yc = np.where(hit, yc, np.inf)
        dirn = np.where(hit, np.sign(bx - ax), 0.0)
        order = np.argsort(yc, axis=1, kind="stable")
        m = max(int(hit.sum(axis=1).max()), 2)
        yc = np.take_along_axis(yc, order, axis=1)[:, :m]
        dirn = np.take_along_axis(dirn, order, axis=1)[:, :m]
        wind = np.cumsum(dirn, axis=1)[:, :-1]
        top, bot = yc[:, :-1], yc[:, 1:]
        active = (wind > 0) & np.isfinite(bot)
    rows = np.arange(oy, ey, dtype=np.float64)
    lo = rows - 0.5
    top = np.where(active, top, 0.0)[..., None]
    bot = np.where(active, bot, 0.0)[..., None]
    cover = (np.clip(bot - lo, 0.0, 1.0) - np.clip(top - lo, 0.0, 1.0)).sum(axis=1)  # (C*n, R)
    alpha = cover.reshape(ex - ox, n, ey - oy).mean(axis=1)
    mid = yc.reshape(ex - ox, n, -1)[:, n // 2, :]  # the sub-column nearest the pixel centre
    dist = np.min(np.abs(rows[None, None, :] - mid[..., None]), axis=1)
    return np.clip(alpha.T, 0.0, 1.0), dist.T
