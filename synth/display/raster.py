"""A vectorised triangle rasteriser: per-pixel source coordinates of a warped mesh.

Every triangle tests the pixel centres of a k x k stencil at its bounding box (triangles are
batched in a few stencil sizes, to keep the number of array operations small), keeps those
inside (closed test, so pixels on a shared edge are claimed, never lost), and maps them to
the source through the triangle's affine map.  The result feeds ``cv2.remap``.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np


class _Triangles(NamedTuple):
    """Per-triangle setup for one frame, each (T,): the first vertex, the stencil origin and
    size, barycentric ``l = M (pixel - a)`` and source ``s0 + A (pixel - a)`` maps."""

    ax: np.ndarray
    ay: np.ndarray
    lox: np.ndarray
    loy: np.ndarray
    k_size: np.ndarray
    m00: np.ndarray
    m01: np.ndarray
    m10: np.ndarray
    m11: np.ndarray
    a00: np.ndarray
    a01: np.ndarray
    a10: np.ndarray
    a11: np.ndarray


class Rasteriser:
    """Draws a triangle mesh over a fixed pixel box into per-pixel source coordinates.

    Parameters
    ----------
    src_px : ndarray, shape (V, 2)
        Where each vertex samples the source image (pixels).
    tris : ndarray of int, shape (T, 3)
    upper : ndarray of bool, shape (T,)
        Triangles drawn in front where both kinds claim a pixel (the upper lip).
    bbox : (int, int, int, int)
        The box ``(x0, y0, x1, y1)``, half-open, in output pixels.

    Attributes
    ----------
    ident_x, ident_y : ndarray of float32, shape (y1 - y0, x1 - x0)
        The identity maps: each pixel samples itself.
    """

    def __init__(self, src_px: np.ndarray, tris: np.ndarray, upper: np.ndarray,
                 bbox: tuple[int, int, int, int]) -> None:
        self.bbox = bbox
        # Triangle data, one contiguous array per field.
        sk = src_px[tris]  # (T, 3, 2)
        self._tri_soa = tuple(
            np.ascontiguousarray(a)
            for a in (*tris.T, *sk[:, 0].T, *(sk[:, 1] - sk[:, 0]).T, *(sk[:, 2] - sk[:, 0]).T, upper)
        )
        x0, y0, x1, y1 = bbox
        self.ident_x, self.ident_y = np.meshgrid(
            np.arange(x0, x1, dtype=np.float32), np.arange(y0, y1, dtype=np.float32)
        )

    def __call__(self, verts: np.ndarray):
        """Per-pixel source coordinates of the triangles drawn at ``verts`` (V, 2), pixels.

        Lower-set pixels are written first, so the upper lip wins where the sets overlap.

        Returns
        -------
        covered : ndarray of bool, shape (y1 - y0, x1 - x0)
        map_x, map_y : ndarray of float32, same shape
            Source coordinates (the identity where nothing is drawn).
        """
        tri = self._setup(verts)
        parts = [self._stencil_hits(tri, sel, k) for sel, k in _stencil_batches(tri.k_size)]
        return self._maps(parts)

    def _setup(self, verts: np.ndarray) -> _Triangles:
        x0, y0, x1, y1 = self.bbox
        i0, i1, i2, s0x, s0y, d1x, d1y, d2x, d2y, upper = self._tri_soa
        vx = np.ascontiguousarray(verts[:, 0])
        vy = np.ascontiguousarray(verts[:, 1])
        ax, ay, bx, by, cx, cy = vx[i0], vy[i0], vx[i1], vy[i1], vx[i2], vy[i2]
        lox = np.maximum(np.ceil(np.minimum(np.minimum(ax, bx), cx) - 1e-9), x0)
        loy = np.maximum(np.ceil(np.minimum(np.minimum(ay, by), cy) - 1e-9), y0)
        nx = np.minimum(np.floor(np.maximum(np.maximum(ax, bx), cx) + 1e-9), x1 - 1) - lox + 1
        ny = np.minimum(np.floor(np.maximum(np.maximum(ay, by), cy) + 1e-9), y1 - 1) - loy + 1
        e1x, e1y, e2x, e2y = bx - ax, by - ay, cx - ax, cy - ay
        den = e1x * e2y - e1y * e2x
        ok = (nx > 0) & (ny > 0) & (np.abs(den) > 1e-12)
        k_size = np.where(ok, np.maximum(nx, ny), 0.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = np.where(ok, 1.0 / den, 0.0)
        # With d = pixel - a: barycentric l = M d, source = s0 + A d.
        m00, m01, m10, m11 = e2y * inv, -e2x * inv, -e1y * inv, e1x * inv
        a00, a01 = d1x * m00 + d2x * m10, d1x * m01 + d2x * m11
        a10, a11 = d1y * m00 + d2y * m10, d1y * m01 + d2y * m11
        return _Triangles(ax, ay, lox, loy, k_size, m00, m01, m10, m11, a00, a01, a10, a11)

    def _stencil_hits(self, tri: _Triangles, sel: np.ndarray, k: int):
        """The pixels of triangles ``sel`` (each within a k x k stencil) that they cover:
        (flat pixel index, source x, source y, upper) per hit."""
        x0, y0, x1, y1 = self.bbox
        bw = x1 - x0
        s0x, s0y, upper = self._tri_soa[3], self._tri_soa[4], self._tri_soa[9]
        oy, ox = np.divmod(np.arange(k * k, dtype=np.float64), k)
        oy, ox = oy[:, None], ox[:, None]
        px = tri.lox[sel] + ox
        py = tri.loy[sel] + oy
        dx = px - tri.ax[sel]
        dy = py - tri.ay[sel]
        l1 = tri.m00[sel] * dx + tri.m01[sel] * dy
        l2 = tri.m10[sel] * dx + tri.m11[sel] * dy
        tol = -1e-9
        # Stencil pixels beyond a triangle's box fail the barycentric test;
        # only the rendered box's far edges need an explicit check.
        inside = (l1 >= tol) & (l2 >= tol) & (l1 + l2 <= 1.0 - tol) & (px < x1) & (py < y1)
        # flatnonzero + take: several times faster than 2-D boolean masks.
        hit = np.flatnonzero(inside)
        t = sel[hit % sel.size]
        dx = np.take(dx, hit)
        dy = np.take(dy, hit)
        return (
            ((np.take(py, hit) - y0) * bw + (np.take(px, hit) - x0)).astype(np.int64),
            s0x[t] + tri.a00[t] * dx + tri.a01[t] * dy,
            s0y[t] + tri.a10[t] * dx + tri.a11[t] * dy,
            upper[t],
        )

    def _maps(self, parts: list):
        """The covered mask and the source maps over the box, from the stencil hits."""
        x0, y0, x1, y1 = self.bbox
        bw, bh = x1 - x0, y1 - y0
        covered = np.zeros(bw * bh, dtype=bool)
        map_x = self.ident_x.ravel().copy()  # uncovered pixels: the still face
        map_y = self.ident_y.ravel().copy()
        if parts:
            flat, mx, my, up = (np.concatenate(a) for a in zip(*parts))
            covered[flat] = True
            map_x[flat] = mx
            map_y[flat] = my
            # Where both sets claim a pixel (lips pressed together) the order
            # of a repeated-index write is unspecified: write the upper set
            # again so that the upper lip is deterministically in front.
            up = np.flatnonzero(up)
            map_x[flat[up]] = mx[up]
            map_y[flat[up]] = my[up]
        return covered.reshape(bh, bw), map_x.reshape(bh, bw), map_y.reshape(bh, bw)


def _stencil_batches(k_size: np.ndarray):
    """(triangles, stencil size k) batches: every triangle whose box needs at most k x k
    pixels, and more than the previous batch's.

    2x2 covers most triangles at 2 px spacing, 3x3 the slightly stretched ones; larger ones
    go in batches growing by 1.5x.  Arrays are (k*k, T): broadcasting along the long axis is
    the fast one.
    """
    k_max = int(k_size.max(initial=0.0))
    sizes = [2, 3, 5, 8]
    while sizes[-1] < k_max:
        sizes.append(int(np.ceil(sizes[-1] * 1.5)))
    for lo_k, k in zip([1] + [s + 1 for s in sizes[:-1]], sizes):
        if lo_k > k_max:
            break
        sel = np.nonzero((k_size >= lo_k) & (k_size <= k))[0]
        if sel.size == 0:
            continue
        yield sel, k
