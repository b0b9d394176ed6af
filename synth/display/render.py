"""Display: texture-map the face through the deformed coupling lattice (paper 5.2).

The muscle model hands over a *coupling lattice*: points in model mm (some
moving nodes, some riding on the jaw, an outer ring fixed to the skull) and two
sets of quadrilaterals over it, set 0 above and set 1 below the lip line.  At
rest the two sets meet along the closed lip line; they share only the
commissures and the points lateral to them.

Setup (once, :class:`FaceRenderer`): a surface mesh per set, conforming to the
quad edges and above all to the lip line, every vertex given as (quad, u, v) on
the rest quads (:mod:`synth.display.mesh`).

Each frame (:meth:`FaceRenderer.render`):

* the vertices are forward-mapped on the deformed quads (the paper's forward
  equations, :func:`synth.display.coupling.bilinear_forward`, expanded into the
  corner weights of :func:`synth.display.coupling.bilinear_weights` once at setup);
* the deformed triangles are rasterised (:mod:`synth.display.raster`, in the
  coupling region's bounding box only) into per-pixel source coordinates, and
  the face is resampled with ``cv2.remap`` (bilinear);
* where the lips part, the mouth interior (:mod:`synth.display.interior`) is
  painted in model mm and composited with an anti-aliased coverage of the
  opening (:mod:`synth.display.opening`): the polygon between the inner lip
  contours, each smoothed by an interpolating spline.  The texture's lip edge
  follows the lattice polyline; the gap to the spline (well under a pixel) is
  covered by the cavity or by the lip texture, which is extended a couple of
  pixels into uncovered pixels.

Pixels outside the coupling region are the still face's pixels, exactly.
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import cv2
import numpy as np
from scipy import sparse

from ..core.errors import InputError
from ..model.geometry import REST_WIDTH_MM
from .coupling import bilinear_weights, quad_corner_turns, quad_signed_areas
from .face import Face
from .interior import mouth_interior_rgb
from .mesh import SurfaceMesh, build_mesh, triangle_signed_areas
from .opening import opening_coverage, smooth_contour
from .raster import Rasteriser

logger = logging.getLogger(__name__)

#: The finest mesh the rasterizer is given: the default mesh is 2 px at the face's own size,
#: so an output under 1/8 of it would need a finer one.
MIN_MESH_SPACING_PX = 0.25
#: Pixel displacements below this are treated as zero, so unchanged pixels stay
#: bit-exact (remap quantises to 1/32 px anyway).
_STILL_PX = 1e-3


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
        original = face
        face, scale = _scaled_face(face, output_size, fit)
        self.face = face
        lat, q, qs = _check_rest_lattice(rest_lattice_mm, quads, quad_set)
        spacing = _mesh_spacing(mesh_spacing_px, scale=scale, original=original, face=face,
                                output_size=output_size)
        self._rest_mm = lat.copy()
        self._quads = q.astype(np.int64)
        rest_px = face.mm_to_px(lat)
        corners = rest_px[self._quads]  # (Q, 4, 2)
        _check_rest_quads(corners)
        lo, hi, self._bbox = _render_box(rest_px, face.width_px, face.height_px)
        mesh = build_mesh(corners, self._quads, qs.astype(np.int64), lo=lo, hi=hi, spacing=spacing)
        self._mesh = mesh
        self._tris = mesh.tris
        self._forward = _forward_matrix(mesh, self._quads, lat.shape[0])
        # Source coordinates are the forward map on the rest quads (not the grid
        # points themselves), so the rest lattice reproduces them bit for bit.
        self._v_src = self._forward @ rest_px
        rest_area = triangle_signed_areas(self._v_src[self._tris])
        self._rest_sign = np.sign(rest_area)
        self._raster = Rasteriser(self._v_src, self._tris, mesh.tri_set == 0, self._bbox)
        cov, _, _ = self._raster(self._v_src)
        self._region = cov
        self.stats = MeshStats(
            n_vertices=int(mesh.v_quad.shape[0]),
            n_vertices_per_set=mesh.n_per_set,
            n_grid_vertices=mesh.n_grid,
            n_triangles=int(self._tris.shape[0]),
            bbox_px=self._bbox,
            region_px=int(cov.sum()),
            mesh_spacing_px=spacing,
            min_triangle_area_px2=float(np.abs(rest_area).min()),
            max_roundtrip_error_px=mesh.roundtrip_px,
            px_per_mm=face.px_per_mm,
        )
        logger.debug("renderer mesh: %s", self.stats)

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
        area = triangle_signed_areas(self.vertices_px(lattice_mm)[self._tris])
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
        covered, _, _ = self._raster(self.vertices_px(lattice_mm))
        return int(np.count_nonzero(self._region & ~covered))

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
            cov, mx, my = self._raster(verts)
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
            ident_x, ident_y = self._raster.ident_x, self._raster.ident_y
            still = (np.abs(mx - ident_x) < _STILL_PX) & (np.abs(my - ident_y) < _STILL_PX)
            mx = np.where(still, ident_x, mx)
            my = np.where(still, ident_y, my)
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
        alpha, dist_px = opening_coverage(up, lw, ox, oy, ex, ey)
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



# ---------------------------------------------------------------------------
# Setup steps of FaceRenderer
# ---------------------------------------------------------------------------
def _scaled_face(face: Face, output_size: tuple[int, int] | None, fit: str) -> tuple[Face, float]:
    """The face scaled to ``output_size`` (:meth:`Face.scaled`; as given if None) and the scale."""
    if output_size is None:
        return face, 1.0
    try:
        w, h = output_size
    except (TypeError, ValueError) as exc:
        raise InputError(f"output_size {output_size!r}; expected (width, height)") from exc
    scaled = face.scaled(w, h, fit=fit)
    return scaled, scaled.px_per_mm / face.px_per_mm


def _check_rest_lattice(rest_lattice_mm, quads, quad_set) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The rest lattice (L, 2), quads (Q, 4) and quad sets (Q,) as arrays, checked."""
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
    return lat, q, qs


def _mesh_spacing(mesh_spacing_px: float | None, *, scale: float, original: Face, face: Face,
                  output_size: tuple[int, int] | None) -> float:
    """The mesh spacing in output pixels: as given, or 2 px of the ``original`` face."""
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
    return spacing


def _check_rest_quads(corners: np.ndarray) -> None:
    """Raise :class:`InputError` unless every rest quad (Q, 4, 2) is convex and of non-zero area.

    A straight angle is allowed: a ring ending on the lip line next to the commissure makes one.
    """
    area = quad_signed_areas(corners)
    turns = quad_corner_turns(corners)
    flat = 1e-9 * np.abs(area)[:, None]
    bad = np.nonzero(~np.all(turns * np.sign(area)[:, None] >= -flat, axis=1) | (np.abs(area) < 1e-9))[0]
    if bad.size:
        raise InputError(
            f"rest quads {bad[:8].tolist()} are degenerate or not convex (corner turns "
            f"{turns[bad[0]].round(3).tolist()} px^2, area {area[bad[0]]:.3g} px^2); expected convex quads at rest"
        )


def _render_box(rest_px: np.ndarray, W: int, H: int):
    """The lattice's pixel span ``lo``, ``hi`` (int, (2,)) and the rendered box
    ``(x0, y0, x1, y1)``: that span clipped to the W x H frame."""
    lo = np.floor(rest_px.min(axis=0)).astype(int)
    hi = np.ceil(rest_px.max(axis=0)).astype(int) + 1
    x0, y0 = max(int(lo[0]), 0), max(int(lo[1]), 0)
    x1, y1 = min(int(hi[0]), W), min(int(hi[1]), H)
    if x1 <= x0 or y1 <= y0:
        raise InputError(
            f"the coupling lattice spans pixels {lo.tolist()}..{hi.tolist()}, outside the {W}x{H} frame"
        )
    return lo, hi, (x0, y0, x1, y1)


def _forward_matrix(mesh: SurfaceMesh, quads: np.ndarray, n_lattice: int) -> sparse.csr_matrix:
    """The forward map of the mesh's fixed (quad, u, v) as a sparse (n_vertices, L) matrix.

    It is linear in the lattice: the bilinear corner weights
    (:func:`synth.display.coupling.bilinear_forward`, expanded) make one matrix, 10x faster per frame than gathering the corners.
    """
    nv = mesh.v_quad.shape[0]
    return sparse.csr_matrix(
        (bilinear_weights(mesh.v_uv).ravel(),
         (np.repeat(np.arange(nv), 4), quads[mesh.v_quad].ravel())),
        shape=(nv, n_lattice),
    )
