"""The renderer's surface mesh over the coupling quads, per quad set.

The vertices of a regular image-space grid that fall inside a set's quads, plus vertices
on every quad edge (so the mesh conforms to the quad edges and above all to the lip line;
vertices on the lip line and the lateral seam exist once per set), triangulated quad by
quad, so no triangle straddles a quad edge or the lip line.  Every vertex is stored as
(quad, u, v): grid vertices get theirs once, from :func:`synth.display.coupling.locate` on
the rest quads, edge vertices by construction; the renderer maps them forward on the
deformed quads each frame.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
from scipy.spatial import Delaunay

from .coupling import bilinear_forward, locate, quad_signed_areas

logger = logging.getLogger(__name__)

#: Grid vertices closer than this fraction of the spacing to a quad edge are
#: dropped: the edge vertices stand in for them and slivers are avoided.
_EDGE_CLEARANCE = 0.3


@dataclass(frozen=True)
class SurfaceMesh:
    """Vertices (as quad and bilinear coordinates) and triangles of both quad sets.

    Attributes
    ----------
    v_quad : ndarray of int64, shape (V,)
        The quad each vertex's (u, v) refer to.
    v_uv : ndarray of float64, shape (V, 2)
    v_set : ndarray, shape (V,)
        The set each vertex belongs to, 0 (upper) or 1 (lower).
    tris : ndarray of int64, shape (T, 3)
        Vertex indices; the set-0 triangles come first.
    tri_set : ndarray, shape (T,)
        0 (upper) or 1 (lower).
    n_per_set : tuple[int, int]
        Vertices of each set (lip-line and seam vertices are in both).
    n_grid : int
        Vertices from the image-space grid.
    roundtrip_px : float
        Largest distance between a grid vertex and the forward map of its (quad, u, v).
    """

    v_quad: np.ndarray
    v_uv: np.ndarray
    v_set: np.ndarray
    tris: np.ndarray
    tri_set: np.ndarray
    n_per_set: tuple[int, int]
    n_grid: int
    roundtrip_px: float


def triangle_signed_areas(p: np.ndarray) -> np.ndarray:
    """Signed areas (T,) of triangles ``p`` (T, 3, 2): positive counter-clockwise in a y-up frame."""
    return 0.5 * ((p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1])
                  - (p[:, 1, 1] - p[:, 0, 1]) * (p[:, 2, 0] - p[:, 0, 0]))


def build_mesh(corners: np.ndarray, quads: np.ndarray, quad_set: np.ndarray, *, lo: np.ndarray,
               hi: np.ndarray, spacing: float) -> SurfaceMesh:
    """The surface mesh of the rest quads.

    Parameters
    ----------
    corners : ndarray, shape (Q, 4, 2)
        Rest quad corners (A, B, C, D), pixels.
    quads : ndarray of int64, shape (Q, 4)
        Lattice indices of the corners (they key the shared edge vertices).
    quad_set : ndarray of int64, shape (Q,)
    lo, hi : ndarray of int, shape (2,)
        The grid spans ``[lo, hi]`` in pixels.
    spacing : float
        Grid spacing and edge sampling step, pixels.
    """
    gx = np.arange(lo[0], hi[0] + 1e-9, spacing)
    gy = np.arange(lo[1], hi[1] + 1e-9, spacing)
    grid = np.stack(np.meshgrid(gx, gy), axis=-1).reshape(-1, 2)
    v_quad, v_uv, v_set, tris, tri_set, n_per_set = [], [], [], [], [], []
    n_grid = 0
    roundtrip = 0.0
    offset = 0
    for k in (0, 1):
        set_q = np.nonzero(quad_set == k)[0]
        if set_q.size == 0:
            n_per_set.append(0)
            continue
        pts, gq, guv, set_roundtrip = _grid_vertices(grid, corners, set_q, spacing)
        roundtrip = max(roundtrip, set_roundtrip)
        vq, vuv, tr = _mesh_set(set_q, corners, quads, pts, gq, guv, spacing)
        n_grid += int(pts.shape[0])
        v_quad.append(vq)
        v_uv.append(vuv)
        v_set.append(np.full(vq.shape[0], k))
        tris.append(tr + offset)
        tri_set.append(np.full(tr.shape[0], k))
        n_per_set.append(int(vq.shape[0]))
        offset += vq.shape[0]
    return SurfaceMesh(v_quad=np.concatenate(v_quad), v_uv=np.concatenate(v_uv), v_set=np.concatenate(v_set),
                       tris=np.concatenate(tris),
                       tri_set=np.concatenate(tri_set), n_per_set=(n_per_set[0], n_per_set[1]), n_grid=n_grid,
                       roundtrip_px=roundtrip)


def _grid_vertices(grid: np.ndarray, corners: np.ndarray, set_q: np.ndarray, spacing: float):
    """The grid points inside the quads ``set_q``, with their quad and (u, v), less those
    within :data:`_EDGE_CLEARANCE` of a quad edge; and the largest round-trip error of the
    located points (0 if none)."""
    gq, guv = locate(grid, corners[set_q])
    sel = gq >= 0
    pts, gq, guv = grid[sel], set_q[gq[sel]], guv[sel]
    roundtrip = 0.0
    if pts.size:
        back = bilinear_forward(corners[gq], guv)
        roundtrip = float(np.abs(back - pts).max())
        c = corners[gq]
        dist = np.min([_seg_distance(pts, c[:, i], c[:, (i + 1) % 4]) for i in range(4)], axis=0)
        keep = dist > _EDGE_CLEARANCE * spacing
        pts, gq, guv = pts[keep], gq[keep], guv[keep]
    return pts, gq, guv, roundtrip


def _mesh_set(set_q, corners, quads, pts, gq, guv, spacing):
    """Vertices (quad, uv) and triangles of one set.

    Each quad is triangulated on its own (Delaunay of its corners, points
    along its edges at ``spacing`` and the grid points inside it); a convex
    quad is the convex hull of those points, so the triangles tile it
    exactly and never cross its edges.  Vertices are keyed so that a lattice
    point, or a point on a lattice edge, exists once in the set whichever
    quads share it.  (Even where two quads sampled a shared edge
    differently, the bilinear map keeps quad edges straight and maps them
    linearly, so the mesh could not tear there.)
    """
    keys: dict[tuple, int] = {}
    vq: list[int] = []
    vuv: list[np.ndarray] = []

    def vertex(key, quad, uv):
        idx = keys.get(key)
        if idx is None:
            idx = keys[key] = len(vq)
            vq.append(quad)
            vuv.append(uv)
        return idx

    order = np.argsort(gq, kind="stable")
    gq_sorted = gq[order]
    starts = np.searchsorted(gq_sorted, set_q, side="left")
    ends = np.searchsorted(gq_sorted, set_q, side="right")
    min_area = 1e-6 * spacing * spacing  # collinear edge points can give flat slivers
    tri_list = []
    for qi, a, b in zip(set_q, starts, ends):
        c = corners[qi]
        lat_idx = quads[qi]
        ids, local_uv = [], []
        for e in range(4):
            la, lb = int(lat_idx[e]), int(lat_idx[(e + 1) % 4])
            n = max(1, int(np.ceil(np.hypot(*(c[(e + 1) % 4] - c[e])) / spacing)))
            # From the edge's first corner (included) to its last (excluded,
            # it starts the next edge); edge points are keyed by the sorted
            # lattice edge and their step counted from its lower index.
            for j, uv in enumerate(_edge_uv(e, np.arange(n) / n)):
                if j == 0:
                    key = ("L", la)
                else:
                    key = ("E", la, lb, j, n) if la < lb else ("E", lb, la, n - j, n)
                ids.append(vertex(key, int(qi), uv))
                local_uv.append(uv)
        sel = order[a:b]
        ids += [vertex(("G", int(g)), int(qi), guv[g]) for g in sel]
        local_pts = np.concatenate([bilinear_forward(c, np.asarray(local_uv)), pts[sel]])
        tri = Delaunay(local_pts).simplices
        p = local_pts[tri]
        ar = np.abs(triangle_signed_areas(p))
        keep = ar > min_area
        qa = abs(float(quad_signed_areas(c)))
        if abs(float(ar[keep].sum()) - qa) > 1e-6 * qa:
            logger.warning("quad %d: its triangles cover %.6g of its %.6g px^2", qi, ar[keep].sum(), qa)
        tri_list.append(np.asarray(ids)[tri[keep]])
    return (np.asarray(vq, dtype=np.int64), np.asarray(vuv, dtype=np.float64).reshape(-1, 2),
            np.concatenate(tri_list).astype(np.int64))


def _seg_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    # Distance from points p (N, 2) to segments a-b (N, 2).
    ab = b - a
    t = np.einsum("ij,ij->i", p - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300)
    t = np.clip(t, 0.0, 1.0)
    return np.hypot(*(p - a - t[:, None] * ab).T)


def _edge_uv(edge: int, t: np.ndarray) -> np.ndarray:
    # (u, v) of the point a fraction t along quad edge `edge` (A->B, B->C, C->D, D->A).
    z, o = np.zeros_like(t), np.ones_like(t)
    return np.stack(
        [(t, z), (o, t), (1.0 - t, o), (z, 1.0 - t)][edge], axis=-1
    )
