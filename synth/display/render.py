"""Display: texture-map the face through the deformed coupling lattice (paper 5.2).

The muscle model hands over a *coupling lattice*: points in model mm (some
moving nodes, some riding on the jaw, an outer ring fixed to the skull) and two
sets of quadrilaterals over it, set 0 above and set 1 below the lip line.  At
rest the two sets meet along the closed lip line; they share only the
commissures and the points lateral to them.

Setup (once, :class:`FaceRenderer`):

* a surface mesh is built per set: the vertices of a regular image-space grid
  that fall inside the set's quads, plus vertices on every quad edge (so the
  mesh conforms to the quad edges and above all to the lip line; vertices on
  the lip line and the lateral seam exist once per set), triangulated quad by
  quad, so no triangle straddles a quad edge or the lip line;
* every grid vertex gets (quad, u, v) once, by :func:`synth.display.coupling.locate`
  (``bilinear_inverse``) on the rest quads; edge vertices have their (u, v)
  by construction.

Each frame (:meth:`FaceRenderer.render`):

* the vertices are forward-mapped on the deformed quads (the paper's forward
  equations, :func:`synth.display.coupling.bilinear_forward`, expanded into the
  corner weights of :func:`synth.display.coupling.bilinear_weights` once at setup);
* the deformed triangles are rasterised (vectorised, in the coupling region's
  bounding box only) into per-pixel source coordinates (barycentric), and the
  face is resampled with ``cv2.remap`` (bilinear);
* where the lips part, the mouth interior (cavity, teeth, tongue) is painted in
  model mm and composited with an anti-aliased coverage of the opening: the
  polygon between the inner lip contours, each smoothed by an interpolating
  spline (:func:`smooth_contour`) so that a 9-point contour shows no corners.
  The texture's lip edge follows the lattice polyline; the gap to the spline
  (well under a pixel) is covered by the cavity or by the lip texture, which
  is extended a couple of pixels into uncovered pixels.

Pixels outside the coupling region are the still face's pixels, exactly.
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import cv2
import numpy as np
from scipy import sparse
from scipy.spatial import Delaunay

from .coupling import bilinear_forward, bilinear_weights, locate, quad_corner_turns, quad_signed_areas
from ..core.errors import InputError
from .face import Face
from ..model.geometry import REST_WIDTH_MM

logger = logging.getLogger(__name__)

#: The finest mesh the rasterizer is given: the default mesh is 2 px at the face's own size,
#: so an output under 1/8 of it would need a finer one.
MIN_MESH_SPACING_PX = 0.25


# ---------------------------------------------------------------------------
# Mouth interior, all in model mm (y up, origin = mouth centre at rest).
# Dimensions are adult averages (incisor crown heights 9-10 mm, upper anterior
# arch ~34 mm wide seen from the front); colours and shading tuned by eye on
# renders of the default face (1.4 px/mm) at 1x and 8x zoom.
# ---------------------------------------------------------------------------

#: Upper incisal edge at the midline, just below the closed lip line.
UPPER_INCISOR_EDGE_MM = -1.5
#: Lower incisal edge at the midline with the jaw closed; it drops with jaw_mm.
LOWER_INCISOR_EDGE_MM = -2.5
#: Visible crown heights (the rest is hidden behind the lips anyway).
UPPER_TOOTH_HEIGHT_MM = 9.0
LOWER_TOOTH_HEIGHT_MM = 8.0
#: Tooth boundaries across the arch as seen from the front (projected widths
#: shrink laterally because the arch curves away): central incisor, lateral
#: incisor, canine.  Upper spans 34 mm, lower (narrower arch) 28 mm.
_UPPER_TEETH_X_MM = (0.0, 7.5, 13.0, 17.0)
_LOWER_TEETH_X_MM = (0.0, 5.0, 10.0, 14.0)
#: Arch curvature of the incisal line, mm per mm^2 from the midline: the
#: lateral teeth sit higher (upper) / lower (lower) as the arch recedes.
_UPPER_ARCH_CURVE = 0.006
_LOWER_ARCH_CURVE = -0.004
#: Half the interproximal gap between neighbouring crowns: faint dark lines.
_TOOTH_HALF_GAP_MM = 0.11
#: Rounding radius of the incisal corners (larger on the narrow lateral teeth
#: relative to their width, as on real canines).
_TOOTH_CORNER_MM = (1.0, 1.2, 1.6)
_TOOTH_RGB = np.array([226.0, 218.0, 198.0])  # ivory; pure white looked false on the warm photo
_TOOTH_EDGE_RGB = np.array([200.0, 196.0, 192.0])  # translucent incisal edge
_CAVITY_BACK_RGB = np.array([34.0, 10.0, 12.0])
_CAVITY_FRONT_RGB = np.array([98.0, 36.0, 36.0])
_TONGUE_RGB = np.array([150.0, 62.0, 66.0])
#: Tongue hint: an ellipse behind the lower teeth whose top sits this far
#: above the lower incisal edge.
_TONGUE_ABOVE_TEETH_MM = 1.0
_TONGUE_HALF_AXES_MM = (15.0, 7.0)
#: Shadow cast by the lips on the interior: darkening depth and decay length.
_LIP_SHADOW_DEPTH = 0.45
_LIP_SHADOW_MM = 1.0
#: A narrow opening lets little light in; full light from this opening height.
_FULL_LIGHT_OPENING_MM = 10.0

#: Sub-columns per pixel for the opening coverage.  Coverage along each is
#: exact, and lip edges run mostly horizontally, so 4 are enough for the
#: steeper stretches near the corners.
_COVERAGE_SUBCOLUMNS = 4
#: Spline points per contour segment for the opening outline: at 9 points per
#: contour, 4 keep the chord error of the spline under 0.05 mm.
_CONTOUR_STEPS = 4
#: Pixel displacements below this are treated as zero, so unchanged pixels stay
#: bit-exact (remap quantises to 1/32 px anyway).
_STILL_PX = 1e-3
#: Grid vertices closer than this fraction of the spacing to a quad edge are
#: dropped: the edge vertices stand in for them and slivers are avoided.
_EDGE_CLEARANCE = 0.3


@dataclass(frozen=True)
class MeshStats:
    """Size and conditioning of a renderer's surface mesh.

    Attributes
    ----------
    n_vertices : int
        Surface vertices, both sets (lip-line and seam vertices counted twice).
    n_vertices_per_set : tuple[int, int]
    n_grid_vertices : int
        Vertices from the image-space grid (located by ``bilinear_inverse``).
    n_triangles : int
    bbox_px : tuple[int, int, int, int]
        Rendered box ``(x0, y0, x1, y1)``, half-open, in output pixels.
    region_px : int
        Pixels inside the coupling region.
    mesh_spacing_px : float
    min_triangle_area_px2 : float
        Smallest rest triangle (slivers would show up here).
    max_roundtrip_error_px : float
        Largest distance between a grid vertex and the forward map of its
        (quad, u, v) on the rest quads.
    px_per_mm : float
    """

    n_vertices: int
    n_vertices_per_set: tuple[int, int]
    n_grid_vertices: int
    n_triangles: int
    bbox_px: tuple[int, int, int, int]
    region_px: int
    mesh_spacing_px: float
    min_triangle_area_px2: float
    max_roundtrip_error_px: float
    px_per_mm: float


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


class FaceRenderer:
    """Texture-map a face through a deformable coupling lattice.

    Parameters
    ----------
    face : Face
        The still face; its mm frame places the lattice.
    rest_lattice_mm : array_like, shape (L, 2)
        Lattice points at rest, model mm.
    quads : array_like of int, shape (Q, 4)
        Lattice indices of each quad's corners in the order A, B, C, D.  Rest
        quads must be convex; either winding is accepted.
    quad_set : array_like of int, shape (Q,)
        0 for the upper set, 1 for the lower set.
    output_size : (int, int) or None
        ``(width, height)`` of the rendered frames.  The face is scaled once,
        uniformly, with :meth:`Face.scaled` (``fit`` says how a different
        aspect ratio is handled: ``"contain"`` letterboxes, ``"cover"`` crops).
        None renders at the face's own size.
    mesh_spacing_px : float or None
        Surface grid spacing in output pixels.  None: 2 pixels of the face as
        given (before ``output_size`` scaling), i.e. the same mesh relative to
        the face at any output size; the texture has no finer detail than that.
        At 2 px the piecewise-linear mesh stays within ~0.4 px of the exact
        bilinear warp for strong gestures (0.1 px at the 99th percentile);
        larger is faster.
    fit : {"contain", "cover"}

    Attributes
    ----------
    face : Face
        The (scaled) face frames are rendered on.
    stats : MeshStats
    """

    def __init__(
        self,
        face: Face,
        rest_lattice_mm: np.ndarray,
        quads: np.ndarray,
        quad_set: np.ndarray,
        *,
        output_size: tuple[int, int] | None = None,
        mesh_spacing_px: float | None = None,
        fit: str = "contain",
    ) -> None:
        scale = 1.0
        original = face
        if output_size is not None:
            try:
                w, h = output_size
            except (TypeError, ValueError) as exc:
                raise InputError(f"output_size {output_size!r}; expected (width, height)") from exc
            scaled = face.scaled(w, h, fit=fit)
            scale = scaled.px_per_mm / face.px_per_mm
            face = scaled
        self.face = face
        lat = np.asarray(rest_lattice_mm, dtype=np.float64)
        if lat.ndim != 2 or lat.shape[1] != 2 or lat.shape[0] < 4 or not np.all(np.isfinite(lat)):
            raise InputError(f"rest_lattice_mm has shape {lat.shape}; expected finite (L, 2) with L >= 4")
        q = np.asarray(quads)
        if q.ndim != 2 or q.shape[1] != 4 or q.shape[0] == 0 or not np.issubdtype(q.dtype, np.integer):
            raise InputError(f"quads have shape {q.shape} and dtype {q.dtype}; expected integer (Q, 4)")
        if q.min() < 0 or q.max() >= lat.shape[0]:
            raise InputError(f"quads index lattice points {q.min()}..{q.max()}; expected 0..{lat.shape[0] - 1}")
        qs = np.asarray(quad_set)
        if qs.shape != (q.shape[0],) or not np.all(np.isin(qs, (0, 1))):
            raise InputError(
                f"quad_set has shape {qs.shape} and values {np.unique(qs)}; expected ({q.shape[0]},) of 0/1"
            )
        spacing = 2.0 * scale if mesh_spacing_px is None else float(mesh_spacing_px)
        if mesh_spacing_px is None and spacing < MIN_MESH_SPACING_PX:
            # the default mesh follows the output scale, so a small output makes it too fine to rasterize
            s_min = MIN_MESH_SPACING_PX / 2.0
            w_min, h_min = (2 * math.ceil(n * s_min / 2) for n in (original.width_px, original.height_px))
            raise InputError(f"output size {output_size[0]}x{output_size[1]} is too small for the face "
                             f"{original.source}: its mouth would be {face.px_per_mm * REST_WIDTH_MM:.1f} px wide; "
                             f"expected at least {w_min}x{h_min}")
        if not (MIN_MESH_SPACING_PX <= spacing <= 64.0):
            raise InputError(f"mesh_spacing_px {mesh_spacing_px!r}; expected {MIN_MESH_SPACING_PX} to 64 px")
        self._rest_mm = lat.copy()
        self._quads = q.astype(np.int64)
        self._quad_set = qs.astype(np.int64)

        rest_px = face.mm_to_px(lat)
        corners = rest_px[self._quads]  # (Q, 4, 2)
        area = quad_signed_areas(corners)
        turns = quad_corner_turns(corners)
        # Convex, possibly with a straight angle (a ring ending on the lip line
        # next to the commissure makes one), and of non-zero area.
        flat = 1e-9 * np.abs(area)[:, None]
        bad = np.nonzero(~np.all(turns * np.sign(area)[:, None] >= -flat, axis=1) | (np.abs(area) < 1e-9))[0]
        if bad.size:
            raise InputError(
                f"rest quads {bad[:8].tolist()} are degenerate or not convex (corner turns "
                f"{turns[bad[0]].round(3).tolist()} px^2, area {area[bad[0]]:.3g} px^2); expected convex quads at rest"
            )
        H, W = face.height_px, face.width_px
        lo = np.floor(rest_px.min(axis=0)).astype(int)
        hi = np.ceil(rest_px.max(axis=0)).astype(int) + 1
        x0, y0 = max(int(lo[0]), 0), max(int(lo[1]), 0)
        x1, y1 = min(int(hi[0]), W), min(int(hi[1]), H)
        if x1 <= x0 or y1 <= y0:
            raise InputError(
                f"the coupling lattice spans pixels {lo.tolist()}..{hi.tolist()}, outside the {W}x{H} frame"
            )
        self._bbox = (x0, y0, x1, y1)

        # --- surface mesh, per set -------------------------------------------------
        gx = np.arange(lo[0], hi[0] + 1e-9, spacing)
        gy = np.arange(lo[1], hi[1] + 1e-9, spacing)
        grid = np.stack(np.meshgrid(gx, gy), axis=-1).reshape(-1, 2)
        v_quad, v_uv, v_set, tris, tri_set, n_per_set = [], [], [], [], [], []
        n_grid = 0
        roundtrip = 0.0
        offset = 0
        for k in (0, 1):
            set_q = np.nonzero(self._quad_set == k)[0]
            if set_q.size == 0:
                n_per_set.append(0)
                continue
            gq, guv = locate(grid, corners[set_q])
            sel = gq >= 0
            pts, gq, guv = grid[sel], set_q[gq[sel]], guv[sel]
            if pts.size:
                back = bilinear_forward(corners[gq], guv)
                roundtrip = max(roundtrip, float(np.abs(back - pts).max()))
                c = corners[gq]
                dist = np.min([_seg_distance(pts, c[:, i], c[:, (i + 1) % 4]) for i in range(4)], axis=0)
                keep = dist > _EDGE_CLEARANCE * spacing
                pts, gq, guv = pts[keep], gq[keep], guv[keep]
            vq, vuv, tr = self._mesh_set(set_q, corners, pts, gq, guv, spacing)
            n_grid += int(pts.shape[0])
            v_quad.append(vq)
            v_uv.append(vuv)
            v_set.append(np.full(vq.shape[0], k))
            tris.append(tr + offset)
            tri_set.append(np.full(tr.shape[0], k))
            n_per_set.append(int(vq.shape[0]))
            offset += vq.shape[0]
        self._v_quad = np.concatenate(v_quad)
        self._v_uv = np.concatenate(v_uv)
        self._v_set = np.concatenate(v_set)
        self._tris = np.concatenate(tris)
        self._tri_set = np.concatenate(tri_set)
        # The forward map of fixed (quad, u, v) is linear in the lattice: keep
        # it as a sparse (n_vertices, L) matrix of the bilinear corner weights
        # (bilinear_forward, expanded; 10x faster per frame than gathering).
        nv = self._v_quad.shape[0]
        self._forward = sparse.csr_matrix(
            (bilinear_weights(self._v_uv).ravel(),
             (np.repeat(np.arange(nv), 4), self._quads[self._v_quad].ravel())),
            shape=(nv, lat.shape[0]),
        )
        # Source coordinates are the forward map on the rest quads (not the grid
        # points themselves), so the rest lattice reproduces them bit for bit.
        self._v_src = self._forward @ rest_px
        s = self._v_src[self._tris]
        rest_area = 0.5 * ((s[:, 1, 0] - s[:, 0, 0]) * (s[:, 2, 1] - s[:, 0, 1])
                           - (s[:, 1, 1] - s[:, 0, 1]) * (s[:, 2, 0] - s[:, 0, 0]))
        self._rest_sign = np.sign(rest_area)
        # Triangle data for the rasteriser, one contiguous array per field.
        sk = self._v_src[self._tris]  # (T, 3, 2)
        self._tri_soa = tuple(
            np.ascontiguousarray(a)
            for a in (
                *self._tris.T, *sk[:, 0].T, *(sk[:, 1] - sk[:, 0]).T, *(sk[:, 2] - sk[:, 0]).T,
                self._tri_set == 0,
            )
        )
        self._ident_x, self._ident_y = np.meshgrid(
            np.arange(x0, x1, dtype=np.float32), np.arange(y0, y1, dtype=np.float32)
        )
        cov, _, _ = self._rasterise(self._v_src)
        self._region = cov
        self.stats = MeshStats(
            n_vertices=int(self._v_quad.shape[0]),
            n_vertices_per_set=(n_per_set[0], n_per_set[1]),
            n_grid_vertices=n_grid,
            n_triangles=int(self._tris.shape[0]),
            bbox_px=self._bbox,
            region_px=int(cov.sum()),
            mesh_spacing_px=spacing,
            min_triangle_area_px2=float(np.abs(rest_area).min()),
            max_roundtrip_error_px=roundtrip,
            px_per_mm=face.px_per_mm,
        )
        logger.debug("renderer mesh: %s", self.stats)

    # ------------------------------------------------------------------ setup
    def _mesh_set(self, set_q, corners, pts, gq, guv, spacing):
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
            lat_idx = self._quads[qi]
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
            ar = 0.5 * np.abs((p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1])
                              - (p[:, 1, 1] - p[:, 0, 1]) * (p[:, 2, 0] - p[:, 0, 0]))
            keep = ar > min_area
            qa = abs(float(quad_signed_areas(c)))
            if abs(float(ar[keep].sum()) - qa) > 1e-6 * qa:
                logger.warning("quad %d: its triangles cover %.6g of its %.6g px^2", qi, ar[keep].sum(), qa)
            tri_list.append(np.asarray(ids)[tri[keep]])
        return (np.asarray(vq, dtype=np.int64), np.asarray(vuv, dtype=np.float64).reshape(-1, 2),
                np.concatenate(tri_list).astype(np.int64))

    # -------------------------------------------------------------- per frame
    def _check_lattice(self, lattice_mm) -> np.ndarray:
        lat = np.asarray(lattice_mm, dtype=np.float64)
        if lat.shape != self._rest_mm.shape:
            raise InputError(f"lattice_mm has shape {lat.shape}; expected {self._rest_mm.shape} like the rest lattice")
        if not np.all(np.isfinite(lat)):
            raise InputError("lattice_mm contains NaN or infinite coordinates; expected finite mm")
        return lat

    def vertices_px(self, lattice_mm: np.ndarray) -> np.ndarray:
        """Surface-mesh vertices for a deformed lattice.

        Parameters
        ----------
        lattice_mm : array_like, shape (L, 2)

        Returns
        -------
        ndarray of float64, shape (n_vertices, 2)
            Output-image pixels.
        """
        lp = self.face.mm_to_px(self._check_lattice(lattice_mm))
        return self._forward @ lp

    def cell_orientations(self, lattice_mm: np.ndarray) -> np.ndarray:
        """Oriented areas of the surface triangles for a deformed lattice.

        Parameters
        ----------
        lattice_mm : array_like, shape (L, 2)

        Returns
        -------
        ndarray of float64, shape (n_triangles,)
            Signed area in mm^2, multiplied by the sign of the same triangle at
            rest: every entry > 0 means no cell has folded over or collapsed.
        """
        v = self.vertices_px(lattice_mm)[self._tris]
        area = 0.5 * ((v[:, 1, 0] - v[:, 0, 0]) * (v[:, 2, 1] - v[:, 0, 1])
                      - (v[:, 1, 1] - v[:, 0, 1]) * (v[:, 2, 0] - v[:, 0, 0]))
        return area * self._rest_sign / self.face.px_per_mm ** 2

    def uncovered_px(self, lattice_mm: np.ndarray) -> int:
        """Coupling-region pixels that no deformed surface triangle covers.

        Zero while the lips are closed (no tear or seam anywhere); where they
        part, the opening's pixels.

        Parameters
        ----------
        lattice_mm : array_like, shape (L, 2)

        Returns
        -------
        int
        """
        covered, _, _ = self._rasterise(self.vertices_px(lattice_mm))
        return int(np.count_nonzero(self._region & ~covered))

    def _rasterise(self, verts: np.ndarray):
        """Per-pixel source coordinates of the triangles drawn at ``verts``.

        A vectorised rasteriser: every triangle tests the pixel centres of a
        k x k stencil at its bounding box (triangles are batched in three
        stencil sizes, to keep the number of array operations small), keeps
        those inside (closed test, so pixels on a shared edge are claimed,
        never lost), and maps them to the source through the triangle's affine
        map.  Lower-set pixels are written first, so the upper lip wins where
        the sets overlap.

        Returns ``(covered, map_x, map_y)`` over the bounding box.
        """
        x0, y0, x1, y1 = self._bbox
        bw, bh = x1 - x0, y1 - y0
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
        k_max = int(k_size.max(initial=0.0))
        parts = []
        # Stencil batches: 2x2 covers most triangles at 2 px spacing, 3x3 the
        # slightly stretched ones; larger ones go in batches growing by 1.5x.
        # Arrays are (k*k, T): broadcasting along the long axis is the fast one.
        sizes = [2, 3, 5, 8]
        while sizes[-1] < k_max:
            sizes.append(int(np.ceil(sizes[-1] * 1.5)))
        for lo_k, k in zip([1] + [s + 1 for s in sizes[:-1]], sizes):
            if lo_k > k_max:
                break
            sel = np.nonzero((k_size >= lo_k) & (k_size <= k))[0]
            if sel.size == 0:
                continue
            oy, ox = np.divmod(np.arange(k * k, dtype=np.float64), k)
            oy, ox = oy[:, None], ox[:, None]
            px = lox[sel] + ox
            py = loy[sel] + oy
            dx = px - ax[sel]
            dy = py - ay[sel]
            l1 = m00[sel] * dx + m01[sel] * dy
            l2 = m10[sel] * dx + m11[sel] * dy
            tol = -1e-9
            # Stencil pixels beyond a triangle's box fail the barycentric test;
            # only the rendered box's far edges need an explicit check.
            inside = (l1 >= tol) & (l2 >= tol) & (l1 + l2 <= 1.0 - tol) & (px < x1) & (py < y1)
            # flatnonzero + take: several times faster than 2-D boolean masks.
            hit = np.flatnonzero(inside)
            t = sel[hit % sel.size]
            dx = np.take(dx, hit)
            dy = np.take(dy, hit)
            parts.append((
                ((np.take(py, hit) - y0) * bw + (np.take(px, hit) - x0)).astype(np.int64),
                s0x[t] + a00[t] * dx + a01[t] * dy,
                s0y[t] + a10[t] * dx + a11[t] * dy,
                upper[t],
            ))
        covered = np.zeros(bw * bh, dtype=bool)
        map_x = self._ident_x.ravel().copy()  # uncovered pixels: the still face
        map_y = self._ident_y.ravel().copy()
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

    def render(
        self,
        lattice_mm: np.ndarray,
        inner_upper_mm: np.ndarray,
        inner_lower_mm: np.ndarray,
        jaw_mm: float,
    ) -> np.ndarray:
        """Render one frame.

        Parameters
        ----------
        lattice_mm : array_like, shape (L, 2)
            Deformed lattice, model mm.
        inner_upper_mm, inner_lower_mm : array_like, shape (K, 2)
            Inner lip contours from commissure to commissure (either direction;
            same end points), model mm.  Where the upper one lies above the
            lower one the lips are parted and the mouth interior shows.
        jaw_mm : float
            Downward jaw displacement (>= 0; negative values are treated as 0,
            the jaw cannot close past occlusion).  Moves the lower teeth.

        Returns
        -------
        ndarray of uint8, shape (H, W, 3)
            RGB frame at the renderer's output size.
        """
        lat = self._check_lattice(lattice_mm)
        up = _check_contour(inner_upper_mm, "inner_upper_mm")
        lw = _check_contour(inner_lower_mm, "inner_lower_mm")
        jaw = float(jaw_mm)
        if not np.isfinite(jaw):
            raise InputError(f"jaw_mm {jaw_mm!r}; expected a finite displacement in mm")
        jaw = max(jaw, 0.0)
        frame = self.face.image.copy()
        x0, y0, x1, y1 = self._bbox
        moved = not np.array_equal(lat, self._rest_mm)
        if moved:
            verts = self.vertices_px(lat)
            cov, mx, my = self._rasterise(verts)
            holes = self._region & ~cov
            if holes.any():
                # Uncovered pixels inside the region are where the lips parted:
                # extend the lip texture a couple of pixels into them (a
                # normalised 5x5 box average of the covered neighbours) so the
                # anti-aliased lip edge blends with lip colour, not with the
                # still face underneath.
                c = cov.astype(np.float32)
                den = cv2.boxFilter(c, -1, (5, 5), normalize=False)
                fill = holes & (den > 0)
                with np.errstate(invalid="ignore", divide="ignore"):
                    fx = cv2.boxFilter(mx * c, -1, (5, 5), normalize=False) / den
                    fy = cv2.boxFilter(my * c, -1, (5, 5), normalize=False) / den
                mx = np.where(fill, fx, mx)
                my = np.where(fill, fy, my)
                holes &= ~fill
            # Bit-exact still face where the warp is (numerically) the identity.
            still = (np.abs(mx - self._ident_x) < _STILL_PX) & (np.abs(my - self._ident_y) < _STILL_PX)
            mx = np.where(still, self._ident_x, mx)
            my = np.where(still, self._ident_y, my)
            frame[y0:y1, x0:x1] = cv2.remap(
                self.face.image, mx, my, interpolation=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT_101
            )
        else:
            holes = None
        self._paint_interior(frame, up, lw, jaw, holes)
        return frame

    # --------------------------------------------------------- mouth interior
    def _paint_interior(self, frame, up_mm, lw_mm, jaw, holes) -> None:
        face = self.face
        up_mm = smooth_contour(_left_to_right(up_mm))
        lw_mm = smooth_contour(_left_to_right(lw_mm))
        up = face.mm_to_px(up_mm)
        lw = face.mm_to_px(lw_mm)
        poly = np.concatenate([up, lw])
        H, W = frame.shape[:2]
        lo = np.floor(poly.min(axis=0)).astype(int) - 1
        hi = np.ceil(poly.max(axis=0)).astype(int) + 2
        ox, oy = max(int(lo[0]), 0), max(int(lo[1]), 0)
        ex, ey = min(int(hi[0]), W), min(int(hi[1]), H)
        if ex <= ox or ey <= oy:
            return
        alpha, dist_px = _opening_coverage(up, lw, ox, oy, ex, ey)
        if holes is not None:
            # Region pixels no triangle reaches and no lip texture extends to
            # are looking into the mouth: paint them as interior.
            bx0, by0, bx1, by1 = self._bbox
            sub = np.zeros_like(alpha, dtype=bool)
            ix0, iy0 = max(ox, bx0), max(oy, by0)
            ix1, iy1 = min(ex, bx1), min(ey, by1)
            if ix1 > ix0 and iy1 > iy0:
                sub[iy0 - oy:iy1 - oy, ix0 - ox:ix1 - ox] = holes[iy0 - by0:iy1 - by0, ix0 - bx0:ix1 - bx0]
            alpha = np.maximum(alpha, sub.astype(np.float64))
        # Below half a grey level the interior cannot change a pixel.
        hit = np.flatnonzero(alpha >= 1.0 / 512.0)
        if hit.size == 0:
            return
        pw = ex - ox
        ys, xs = np.divmod(hit, pw)
        pm = face.px_to_mm(np.stack([xs + ox, ys + oy], axis=-1).astype(np.float64))
        rgb = mouth_interior_rgb(
            pm[:, 0], pm[:, 1], up_mm=up_mm, lw_mm=lw_mm,
            jaw_mm=jaw, px_per_mm=face.px_per_mm, lip_distance_mm=np.take(dist_px, hit) / face.px_per_mm,
        )
        a = np.take(alpha, hit)[:, None]
        patch = frame[oy:ey, ox:ex].reshape(-1, 3)  # a copy if the crop is not contiguous
        mixed = np.take(patch, hit, axis=0) * (1.0 - a) + rgb * a
        patch[hit] = np.clip(mixed + 0.5, 0, 255).astype(np.uint8)
        frame[oy:ey, ox:ex] = patch.reshape(ey - oy, pw, 3)


def _check_contour(c, name: str) -> np.ndarray:
    a = np.asarray(c, dtype=np.float64)
    if a.ndim != 2 or a.shape[1] != 2 or a.shape[0] < 2 or not np.all(np.isfinite(a)):
        raise InputError(f"{name} has shape {a.shape}; expected finite (K, 2) with K >= 2, model mm")
    return a


def _left_to_right(c: np.ndarray) -> np.ndarray:
    return c if c[0, 0] <= c[-1, 0] else c[::-1]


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


def _opening_coverage(upper: np.ndarray, lower: np.ndarray, ox: int, oy: int, ex: int, ey: int):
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


def _smooth_alpha(sd_mm: np.ndarray, px_per_mm: float) -> np.ndarray:
    # Signed distance (mm, negative inside) to coverage: a one-pixel linear ramp.
    return np.clip(0.5 - sd_mm * px_per_mm, 0.0, 1.0)


def _teeth(x, y, bounds, edge_mm, curve, height_mm, direction, px_per_mm):
    """Coverage and shading of one row of teeth.

    Parameters
    ----------
    x, y : ndarray, shape (P,)
        Pixel centres in model mm.
    bounds : tuple of float
        Tooth boundaries from the midline outwards (mirrored to the left).
    edge_mm : float
        Incisal edge height at the midline.
    curve : float
        Arch curvature of the incisal line (mm / mm^2).
    height_mm : float
        Crown height; crowns extend from the edge ``direction`` * height.
    direction : +1 (upper: crowns go up) or -1 (lower: crowns go down).
    px_per_mm : float
        For a one-pixel anti-aliasing ramp.

    Returns
    -------
    alpha : ndarray, shape (P,)
    shade : ndarray, shape (P,)
        Brightness factor in (0, 1].
    edge_mix : ndarray, shape (P,)
        How much of the translucent incisal-edge colour to mix in.
    """
    b = np.asarray(bounds)
    n = len(b) - 1  # teeth per side
    # Each pixel belongs to the crown it lies over (nearest by x); the gap
    # between crowns comes from shrinking each by the half gap.  Crowns never
    # overlap, so this equals the union of all crowns up to the rounded corners.
    ax_ = np.abs(x)
    i = np.clip(np.searchsorted(b, ax_, side="right") - 1, 0, n - 1)  # 0 = central incisor
    xm = 0.5 * (b[i] + b[i + 1])
    hw = 0.5 * (b[i + 1] - b[i]) - _TOOTH_HALF_GAP_MM
    radius = np.asarray(_TOOTH_CORNER_MM)[np.minimum(i, len(_TOOTH_CORNER_MM) - 1)]
    # Shear the crown so its incisal edge follows the arch curve: yp is the
    # height above (upper) / below (lower) the local incisal line.
    yp = direction * (y - (edge_mm + curve * x * x))
    dx = np.abs(ax_ - xm) - (hw - radius)
    dy = radius - yp
    # Rounded box: incisal corners rounded, the far end capped at height_mm
    # (hidden behind the lip anyway); outside the arch it is cut off.
    sd = np.hypot(np.maximum(dx, 0.0), np.maximum(dy, 0.0)) + np.minimum(np.maximum(dx, dy), 0.0) - radius
    sd = np.maximum(sd, yp - height_mm)
    alpha = _smooth_alpha(sd, px_per_mm)
    rel = np.clip(((ax_ - xm) / hw) ** 2, 0.0, 1.0)
    # Convex crowns: darker towards each crown's sides; the whole row darker
    # laterally as the arch turns away from the light.
    shade = (1.0 - 0.16 * rel) * (1.0 - 0.38 * np.clip(ax_ / b[-1], 0.0, 1.0) ** 1.5)
    edge_mix = 0.45 * np.exp(-np.clip(yp, 0.0, None) / 0.9)
    return alpha, shade, edge_mix


def mouth_interior_rgb(
    x_mm: np.ndarray,
    y_mm: np.ndarray,
    *,
    up_mm: np.ndarray,
    lw_mm: np.ndarray,
    jaw_mm: float,
    px_per_mm: float,
    lip_distance_mm: np.ndarray | None = None,
) -> np.ndarray:
    """Colour of the mouth interior at given model positions.

    Parameters
    ----------
    x_mm, y_mm : ndarray, shape (...)
        Pixel centres in model mm.
    up_mm, lw_mm : ndarray, shape (K, 2)
        Inner lip contours, left to right, model mm.
    jaw_mm : float
        Jaw opening (>= 0): lowers the lower teeth and the tongue.
    px_per_mm : float
        Output scale, for anti-aliasing the teeth outlines to one pixel.
    lip_distance_mm : ndarray, shape (...), optional
        Distance to the nearest lip edge, for the lips' shadow.

    Returns
    -------
    ndarray of float64, shape (..., 3)
        RGB in [0, 255], to be composited with the opening's coverage.
    """
    shp = np.shape(x_mm)
    x = np.ravel(np.asarray(x_mm, dtype=np.float64))
    y = np.ravel(np.asarray(y_mm, dtype=np.float64))
    up_mm = np.asarray(up_mm, dtype=np.float64)
    lw_mm = np.asarray(lw_mm, dtype=np.float64)
    # Cavity: darker towards the back, i.e. the middle of the opening.
    cl, cr = up_mm[0], up_mm[-1]
    cx = 0.5 * (cl[0] + cr[0])
    half_w = max(0.5 * abs(cr[0] - cl[0]), 1.0)
    # Highest point of the upper lip edge, lowest of the lower (robust to
    # contours that are not monotonic in x near the corners).
    top = float(np.max(up_mm[:, 1]))
    bot = float(np.min(lw_mm[:, 1]))
    opening = max(top - bot, 0.0)
    cy = 0.5 * (top + bot)
    r = np.sqrt(((x - cx) / half_w) ** 2 + ((y - cy) / (0.5 * opening + 4.0)) ** 2)
    f = np.clip(r, 0.0, 1.0) ** 1.5
    # Colours are (3, P), channel-major: broadcasting along P is the fast axis.
    rgb = _CAVITY_BACK_RGB[:, None] + (_CAVITY_FRONT_RGB - _CAVITY_BACK_RGB)[:, None] * f
    # Tongue hint behind the lower teeth.
    lower_edge = LOWER_INCISOR_EDGE_MM - jaw_mm
    tax, tay = _TONGUE_HALF_AXES_MM
    tcy = lower_edge + _TONGUE_ABOVE_TEETH_MM - tay
    sd_t = (np.sqrt((x / tax) ** 2 + ((y - tcy) / tay) ** 2) - 1.0) * tay
    a_t = _smooth_alpha(sd_t, px_per_mm * 0.5)  # softer: it is out of focus, behind
    t_shade = 0.55 + 0.45 * np.clip((y - tcy) / tay, 0.0, 1.0)  # lit from above
    rgb += (_TONGUE_RGB[:, None] * t_shade - rgb) * a_t
    # Lower teeth, then the upper teeth in front of them (overjet).  The lower
    # row sits further back, in the shadow of the upper teeth: dimmed by 0.82
    # (by eye, so it reads as behind without turning grey).
    for bounds, edge, curve, height, direction, dim in (
        (_LOWER_TEETH_X_MM, lower_edge, _LOWER_ARCH_CURVE, LOWER_TOOTH_HEIGHT_MM, -1.0, 0.82),
        (_UPPER_TEETH_X_MM, UPPER_INCISOR_EDGE_MM, _UPPER_ARCH_CURVE, UPPER_TOOTH_HEIGHT_MM, 1.0, 1.0),
    ):
        a, shade, mix = _teeth(x, y, bounds, edge, curve, height, direction, px_per_mm)
        col = (_TOOTH_RGB[:, None] + (_TOOTH_EDGE_RGB - _TOOTH_RGB)[:, None] * mix) * (dim * shade)
        rgb += (col - rgb) * a
    # Lips shade the interior near their edges; a narrow opening is darker.
    light = 0.45 + 0.55 * min(1.0, opening / _FULL_LIGHT_OPENING_MM)
    if lip_distance_mm is not None:
        d = np.ravel(lip_distance_mm)
        light = light * (1.0 - _LIP_SHADOW_DEPTH * np.exp(-np.where(np.isfinite(d), d, 1e9) / _LIP_SHADOW_MM))
    rgb *= light
    rgb = rgb.T
    return np.clip(rgb, 0.0, 255.0).reshape(*shp, 3)

