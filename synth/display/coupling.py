"""Bilinear coupling between the muscle model and the image (paper Appendix II).

A quadrilateral is given by its corners in the paper's order A, B, C, D, which
sit at bilinear coordinates (0, 0), (1, 0), (1, 1), (0, 1):

    alpha = A + u (B - A)
    beta  = D + u (C - D)
    S     = alpha + v (beta - alpha)

:func:`bilinear_forward` evaluates that map, :func:`bilinear_inverse` solves it
for (u, v) with the paper's quadratic in v, and :func:`locate` finds which of a
set of quads encloses each point.  All functions are vectorised and work in any
length unit (they commute with similarity transforms, so mm and px give the
same (u, v)).
"""
from __future__ import annotations

import numpy as np

from ..core.errors import InputError

#: (u, v) values within this distance outside [0, 1] are rounding noise of a
#: border point and are clipped back.  Rounding of S itself (a small quad far
#: from the origin, ~1e-14 relative) amplified by a thin quad's conditioning
#: reaches ~1e-12; 1e-9 of the quad size is also the round-trip target.
_CLIP_TOL = 1e-9


def _cross(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    return p[..., 0] * q[..., 1] - p[..., 1] * q[..., 0]


def bilinear_forward(corners: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """Map bilinear coordinates to points (the forward problem).

    Parameters
    ----------
    corners : array_like, shape (..., 4, 2)
        Quad corners A, B, C, D.
    uv : array_like, shape (..., 2)
        Bilinear coordinates; leading dimensions broadcast with ``corners``'s.

    Returns
    -------
    ndarray of float64, shape (..., 2)
    """
    q = np.asarray(corners, dtype=np.float64)
    t = np.asarray(uv, dtype=np.float64)
    if q.shape[-2:] != (4, 2):
        raise InputError(f"corners have shape {q.shape}; expected (..., 4, 2)")
    if t.shape[-1:] != (2,):
        raise InputError(f"uv has shape {t.shape}; expected (..., 2)")
    a, b, c, d = q[..., 0, :], q[..., 1, :], q[..., 2, :], q[..., 3, :]
    u, v = t[..., 0:1], t[..., 1:2]
    alpha = a + u * (b - a)
    beta = d + u * (c - d)
    return alpha + v * (beta - alpha)


def bilinear_weights(uv: np.ndarray) -> np.ndarray:
    """Corner weights of the forward map: ``S = sum_k w_k corner_k``.

    Expanding the forward equations gives ``w = ((1-u)(1-v), u(1-v), uv,
    (1-u)v)`` for A, B, C, D, so a fixed set of (quad, u, v) turns the forward
    map into one linear map of the lattice (which a renderer can precompute).

    Parameters
    ----------
    uv : array_like, shape (..., 2)

    Returns
    -------
    ndarray of float64, shape (..., 4)
    """
    t = np.asarray(uv, dtype=np.float64)
    if t.shape[-1:] != (2,):
        raise InputError(f"uv has shape {t.shape}; expected (..., 2)")
    u, v = t[..., 0], t[..., 1]
    return np.stack([(1.0 - u) * (1.0 - v), u * (1.0 - v), u * v, (1.0 - u) * v], axis=-1)


def _u_for_v(s: np.ndarray, b: np.ndarray, d: np.ndarray, e: np.ndarray, v: np.ndarray) -> np.ndarray:
    # Paper: u = (S - v D) / (B + v (C - D - B)), per component.  Use the
    # component with the larger denominator (better conditioned).  When both are
    # zero the v-line has collapsed to a point (a degenerate quad edge): every u
    # maps to the same S, so return the midpoint.
    w = b + v[:, None] * e
    num = s - v[:, None] * d
    use_x = np.abs(w[:, 0]) >= np.abs(w[:, 1])
    den = np.where(use_x, w[:, 0], w[:, 1])
    nu = np.where(use_x, num[:, 0], num[:, 1])
    with np.errstate(divide="ignore", invalid="ignore"):
        u = nu / den
    return np.where(den == 0.0, np.where(np.isfinite(v), 0.5, np.nan), u)


def bilinear_inverse(points: np.ndarray, corners: np.ndarray) -> np.ndarray:
    """Bilinear coordinates of points in quads (the inverse problem).

    Follows Appendix II: translate A to the origin, solve the quadratic in v,
    keep the root whose (u, v) lies in (or nearest to) the unit square, then u
    from the paper's formula using the better-conditioned coordinate.  The
    roots use the cancellation-free form ``q = -(b + sign(b) sqrt(disc)) / 2``,
    ``v = q / a`` or ``c / q``, which also covers a zero leading coefficient
    (parallelogram-like quads, where the equation is linear).  One Newton step
    on the 2x2 system polishes the result.

    Parameters
    ----------
    points : array_like, shape (N, 2)
    corners : array_like, shape (N, 4, 2)
        The quad (A, B, C, D) for each point.

    Returns
    -------
    ndarray of float64, shape (N, 2)
        (u, v).  Inside (or on the border of) a non-degenerate quad both lie in
        [0, 1]; for points outside, the returned pair lies outside [0, 1]^2;
        NaN where there is no real solution.
    """
    p = np.asarray(points, dtype=np.float64)
    q = np.asarray(corners, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 2:
        raise InputError(f"points have shape {p.shape}; expected (N, 2)")
    if q.shape != (p.shape[0], 4, 2):
        raise InputError(f"corners have shape {q.shape}; expected ({p.shape[0]}, 4, 2) to match points")
    a = q[:, 0]
    b = q[:, 1] - a
    c = q[:, 2] - a
    d = q[:, 3] - a
    s = p - a
    e = c - d - b
    r1, r2 = _v_roots(s, b, d, e)
    u1 = _u_for_v(s, b, d, e, r1)
    u2 = _u_for_v(s, b, d, e, r2)
    take2 = _outside(u2, r2) <= _outside(u1, r1)
    u = np.where(take2, u2, u1)
    v = np.where(take2, r2, r1)
    u, v = _newton_polish(u, v, s, b, d, e)
    uv = np.stack([u, v], axis=1)
    near = (uv >= -_CLIP_TOL) & (uv <= 1.0 + _CLIP_TOL)
    return np.where(near, np.clip(uv, 0.0, 1.0), uv)


def _v_roots(s: np.ndarray, b: np.ndarray, d: np.ndarray, e: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Both roots (N,) of the paper's quadratic in v, NaN where a root is not finite.

    ``cross(S - vD, B + vE) = 0`` with A translated to the origin; the cancellation-free
    form (:func:`bilinear_inverse`) also covers a zero leading coefficient.
    """
    # cross(S - vD, B + vE) = 0, i.e. the paper's quadratic (up to sign):
    qa = _cross(d, e)
    qb = _cross(e, s) + _cross(d, b)
    qc = _cross(b, s)
    disc = qb * qb - 4.0 * qa * qc
    # A point on an edge where both roots meet can give disc = -1e-17: clamp
    # rounding-sized negatives, relative to the terms that formed it.
    scale = qb * qb + np.abs(4.0 * qa * qc)
    disc = np.where((disc < 0) & (disc > -1e-12 * scale), 0.0, disc)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):  # non-finite roots are dropped below
        sq = np.sqrt(disc)
        qq = -0.5 * (qb + np.where(qb >= 0, 1.0, -1.0) * sq)
        r1 = qq / qa
        r2 = qc / qq
    # qq == 0 means qb == 0 and disc == 0: a double root v = 0 (qc == 0) if the
    # equation is quadratic, no determinate root if it is not.
    r2 = np.where(qq == 0.0, np.where(qa != 0.0, 0.0, np.nan), r2)
    r1 = np.where(np.isfinite(r1), r1, np.nan)
    r2 = np.where(np.isfinite(r2), r2, np.nan)
    return r1, r2


def _outside(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """How far (u, v) lies outside the unit square (L1, 0 inside); inf where not finite."""
    o = np.maximum(np.maximum(-u, u - 1.0), 0.0) + np.maximum(np.maximum(-v, v - 1.0), 0.0)
    return np.where(np.isfinite(o), o, np.inf)


def _newton_polish(u: np.ndarray, v: np.ndarray, s: np.ndarray, b: np.ndarray, d: np.ndarray,
                   e: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """One Newton step on ``F(u, v) = u b + v d + u v e - s``, skipped where the Jacobian is
    singular (a degenerate quad or corner)."""
    f = u[:, None] * b + v[:, None] * d + (u * v)[:, None] * e - s
    ju = b + v[:, None] * e
    jv = d + u[:, None] * e
    det = _cross(ju, jv)
    size = np.linalg.norm(b, axis=1) + np.linalg.norm(d, axis=1) + np.linalg.norm(e, axis=1)
    ok = np.isfinite(det) & (np.abs(det) > 1e-12 * size * size)
    with np.errstate(divide="ignore", invalid="ignore"):
        du = _cross(f, jv) / det
        dv = _cross(ju, f) / det
    return np.where(ok, u - du, u), np.where(ok, v - dv, v)


def locate(
    points: np.ndarray, quads_corners: np.ndarray, *, tol: float = 1e-9
) -> tuple[np.ndarray, np.ndarray]:
    """Assign each point to an enclosing quad.

    Parameters
    ----------
    points : array_like, shape (N, 2)
    quads_corners : array_like, shape (Q, 4, 2)
        Quads (A, B, C, D), expected convex and non-overlapping (sharing edges).
    tol : float
        A point counts as inside when both bilinear coordinates lie in
        [-tol, 1 + tol].

    Returns
    -------
    quad_index : ndarray of int64, shape (N,)
        The enclosing quad, -1 if none.  A point on an edge or corner shared by
        several quads goes to the lowest quad index (deterministic tie-break).
    uv : ndarray of float64, shape (N, 2)
        Bilinear coordinates in that quad, clipped to [0, 1]; NaN where
        ``quad_index`` is -1.
    """
    p = np.asarray(points, dtype=np.float64)
    q = np.asarray(quads_corners, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 2:
        raise InputError(f"points have shape {p.shape}; expected (N, 2)")
    if q.ndim != 3 or q.shape[1:] != (4, 2):
        raise InputError(f"quads_corners have shape {q.shape}; expected (Q, 4, 2)")
    n, nq = p.shape[0], q.shape[0]
    index = np.full(n, -1, dtype=np.int64)
    uv = np.full((n, 2), np.nan)
    if n == 0 or nq == 0:
        return index, uv
    lo = q.min(axis=1)
    hi = q.max(axis=1)
    pad = (hi - lo).max(axis=1, keepdims=True) * 1e-6 + 1e-12
    lo, hi = lo - pad, hi + pad
    chunk = max(1, 2_000_000 // nq)  # bound the (points x quads) candidate mask
    for start in range(0, n, chunk):
        pc = p[start:start + chunk]
        cand = np.all((pc[:, None, :] >= lo[None]) & (pc[:, None, :] <= hi[None]), axis=2)
        pi, qi = np.nonzero(cand)  # row-major: per point, quads ascending
        if pi.size == 0:
            continue
        t = bilinear_inverse(pc[pi], q[qi])
        inside = np.all((t >= -tol) & (t <= 1.0 + tol), axis=1)
        pi, qi, t = pi[inside], qi[inside], t[inside]
        first_pt, first = np.unique(pi, return_index=True)
        index[start + first_pt] = qi[first]
        uv[start + first_pt] = np.clip(t[first], 0.0, 1.0)
    return index, uv


def quad_signed_areas(corners: np.ndarray) -> np.ndarray:
    """Signed areas of quads (shoelace over A, B, C, D).

    Parameters
    ----------
    corners : array_like, shape (..., 4, 2)

    Returns
    -------
    ndarray of float64, shape (...)
        Positive for counter-clockwise A->B->C->D in a y-up frame.
    """
    q = np.asarray(corners, dtype=np.float64)
    if q.shape[-2:] != (4, 2):
        raise InputError(f"corners have shape {q.shape}; expected (..., 4, 2)")
    nxt = np.roll(q, -1, axis=-2)
    return 0.5 * np.sum(_cross(q, nxt), axis=-1)


def quad_corner_turns(corners: np.ndarray) -> np.ndarray:
    """Cross products of the two edges at each corner of quads.

    All four share the sign of the quad's signed area iff the quad is convex
    and not folded; the model can check its lattice with this.

    Parameters
    ----------
    corners : array_like, shape (..., 4, 2)

    Returns
    -------
    ndarray of float64, shape (..., 4)
        ``cross(P[i] - P[i-1], P[i+1] - P[i])`` at corners A, B, C, D.
    """
    q = np.asarray(corners, dtype=np.float64)
    if q.shape[-2:] != (4, 2):
        raise InputError(f"corners have shape {q.shape}; expected (..., 4, 2)")
    prev = np.roll(q, 1, axis=-2)
    nxt = np.roll(q, -1, axis=-2)
    return _cross(q - prev, nxt - q)
