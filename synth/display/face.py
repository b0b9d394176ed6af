"""Face textures and their model frame.

A :class:`Face` is a still portrait plus the seven landmark points the paper
digitizes (section 5.3) and the similarity transform between image pixels and
the muscle model's millimetres:

* model x points to image right along ``corner_left -> corner_right``,
* model y points UP (image y points down),
* the origin is the mouth centre at rest, the midpoint of ``upper_inner`` and
  ``lower_inner``,
* the rest corner-to-corner width is 50 mm, so ``px_per_mm`` is the corner
  distance in pixels divided by 50.

The default face is a 320x384 crop of the Grace Hopper portrait shipped in
``synth.model_data`` (see the header of ``grace_hopper_points.yaml``).
"""
from __future__ import annotations

import logging
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import cv2
import numpy as np
import yaml

from ..core.data import MODEL_PACKAGE, resource_path
from ..core.errors import DataFileError, InputError
from ..core.landmarks import POINT_NAMES
from ..model.geometry import REST_WIDTH_MM

logger = logging.getLogger(__name__)

#: Rest mouth width (commissure to commissure) that defines the model scale.
REST_MOUTH_WIDTH_MM = REST_WIDTH_MM

#: How far (px) ``upper_inner`` may lie below ``lower_inner``: detector output is
#: about 1 px accurate, and the default face has the upper point 0.05 px below
#: the lower one because its lips are closed.
_INNER_LIP_TOLERANCE_PX = 1.0

_DEFAULT_IMAGE = "grace_hopper.jpg"
_DEFAULT_POINTS = "grace_hopper_points.yaml"


@dataclass(frozen=True, eq=False)
class Face:
    """A portrait and its pixel <-> model-millimetre similarity frame.

    Build one with :func:`load_face`; the frame fields are derived from
    ``points_px`` there.

    Attributes
    ----------
    image : ndarray of uint8, shape (H, W, 3)
        RGB pixels, read-only.
    points_px : Mapping[str, tuple[float, float]]
        Named landmarks in image pixels (x right, y down); at least
        :data:`POINT_NAMES`, possibly more (``nose_tip``, eye corners).
    name : str
        Short name (the image file stem).
    source : str
        Where the image came from (a path or ``"package:..."``).
    px_per_mm : float
        Image pixels per model millimetre.
    origin_px : tuple[float, float]
        The model origin in image pixels.
    rotation_rad : float
        Angle of the model x axis in image coordinates, ``atan2(dy_px, dx_px)``
        of ``corner_left -> corner_right`` (positive = clockwise on screen).
    """

    image: np.ndarray = field(repr=False)
    points_px: Mapping[str, tuple[float, float]]
    name: str
    source: str
    px_per_mm: float
    origin_px: tuple[float, float]
    rotation_rad: float

    @property
    def width_px(self) -> int:
        return int(self.image.shape[1])

    @property
    def height_px(self) -> int:
        return int(self.image.shape[0])

    def _axes(self) -> tuple[np.ndarray, np.ndarray]:
        # Image-space unit vectors of model +x and model +y (up = image -y side).
        ex = np.array([math.cos(self.rotation_rad), math.sin(self.rotation_rad)])
        ey = np.array([ex[1], -ex[0]])
        return ex, ey

    def mm_to_px(self, points_mm: np.ndarray) -> np.ndarray:
        """Model millimetres to image pixels.

        Parameters
        ----------
        points_mm : array_like, shape (..., 2)
            Points in model mm (x right, y up).

        Returns
        -------
        ndarray of float64, shape (..., 2)
            The same points in image pixels (x right, y down).
        """
        p = np.asarray(points_mm, dtype=np.float64)
        if p.shape[-1:] != (2,):
            raise InputError(f"points_mm has shape {p.shape}; expected (..., 2)")
        ex, ey = self._axes()
        s = self.px_per_mm
        return np.asarray(self.origin_px) + s * (p[..., :1] * ex + p[..., 1:] * ey)

    def px_to_mm(self, points_px: np.ndarray) -> np.ndarray:
        """Image pixels to model millimetres (inverse of :meth:`mm_to_px`).

        Parameters
        ----------
        points_px : array_like, shape (..., 2)

        Returns
        -------
        ndarray of float64, shape (..., 2)
        """
        p = np.asarray(points_px, dtype=np.float64)
        if p.shape[-1:] != (2,):
            raise InputError(f"points_px has shape {p.shape}; expected (..., 2)")
        ex, ey = self._axes()
        d = (p - np.asarray(self.origin_px)) / self.px_per_mm
        return np.stack([d @ ex, d @ ey], axis=-1)

    def points_mm(self) -> dict[str, np.ndarray]:
        """The seven :data:`POINT_NAMES` in model mm, each an ndarray of shape (2,)."""
        return {n: self.px_to_mm(self.points_px[n]) for n in POINT_NAMES}

    def scaled(self, width: int, height: int, *, fit: str = "contain") -> "Face":
        """This face resampled to a ``width`` x ``height`` pixel frame.

        The picture is scaled uniformly (a similarity, so the mm frame stays a
        similarity); when the aspect ratio differs from the image's, ``fit``
        says what to do with the difference:

        * ``"contain"`` (default): the whole picture fits, centred, on black bars;
        * ``"cover"``: the picture fills the frame, centred, the overflow cropped.

        With the same aspect ratio both are a plain resize.

        Parameters
        ----------
        width, height : int
            Output frame size in pixels (positive).
        fit : {"contain", "cover"}

        Returns
        -------
        Face
            Points, origin and ``px_per_mm`` follow the image.
        """
        if isinstance(width, bool) or isinstance(height, bool) or not (
            isinstance(width, (int, np.integer)) and isinstance(height, (int, np.integer))
        ) or width <= 0 or height <= 0:
            raise InputError(f"output size {width!r} x {height!r}; expected two positive integers")
        if fit not in ("contain", "cover"):
            raise InputError(f"fit {fit!r}; expected 'contain' or 'cover'")
        width, height = int(width), int(height)
        if (width, height) == (self.width_px, self.height_px):
            return self
        w0, h0 = self.width_px, self.height_px
        sx, sy = width / w0, height / h0
        if abs(sx - sy) * max(w0, h0) < 1.0:
            # Same aspect up to one pixel of rounding: stretch exactly, the
            # anisotropy is below a pixel over the whole frame.
            scale_x, scale_y, off = sx, sy, np.zeros(2)
            canvas = _resize(self.image, width, height)
        else:
            s = min(sx, sy) if fit == "contain" else max(sx, sy)
            wi, hi = max(1, round(w0 * s)), max(1, round(h0 * s))
            scale_x, scale_y = wi / w0, hi / h0  # what the resize really does
            resized = _resize(self.image, wi, hi)
            off = np.array([(width - wi) / 2.0, (height - hi) / 2.0]).round()
            canvas = np.zeros((height, width, 3), np.uint8)
            ox, oy = int(off[0]), int(off[1])
            # Paste the overlapping window (negative offsets crop for "cover").
            dx0, dy0 = max(ox, 0), max(oy, 0)
            sx0, sy0 = dx0 - ox, dy0 - oy
            cw, ch = min(width - dx0, wi - sx0), min(height - dy0, hi - sy0)
            canvas[dy0:dy0 + ch, dx0:dx0 + cw] = resized[sy0:sy0 + ch, sx0:sx0 + cw]

        # Pixel centres: x in the original lands on (x + 0.5) s - 0.5 in the
        # resized picture (OpenCV's resize convention), then the paste offset.
        def tr(p):
            return (
                float((p[0] + 0.5) * scale_x - 0.5 + off[0]),
                float((p[1] + 0.5) * scale_y - 0.5 + off[1]),
            )

        points = {k: tr(v) for k, v in self.points_px.items()}
        return _make_face(canvas, points, name=self.name, source=f"{self.source} scaled to {width}x{height}")


def _resize(image: np.ndarray, width: int, height: int) -> np.ndarray:
    # INTER_AREA when shrinking avoids aliasing; bicubic when enlarging keeps edges.
    shrink = width * height < image.shape[0] * image.shape[1]
    return cv2.resize(image, (width, height), interpolation=cv2.INTER_AREA if shrink else cv2.INTER_CUBIC)


def _make_face(image: np.ndarray, points: dict[str, tuple[float, float]], *, name: str, source: str) -> Face:
    image = np.ascontiguousarray(image, dtype=np.uint8)
    image.setflags(write=False)
    cl = np.asarray(points["corner_left"])
    cr = np.asarray(points["corner_right"])
    d = cr - cl
    width_px = float(np.hypot(*d))
    origin = (np.asarray(points["upper_inner"]) + np.asarray(points["lower_inner"])) / 2.0
    return Face(
        image=image,
        points_px=MappingProxyType(dict(points)),
        name=name,
        source=source,
        px_per_mm=width_px / REST_MOUTH_WIDTH_MM,
        origin_px=(float(origin[0]), float(origin[1])),
        rotation_rad=float(math.atan2(d[1], d[0])),
    )


def _decode_image(data: bytes, where: str) -> np.ndarray:
    buf = np.frombuffer(data, dtype=np.uint8)
    bgr = cv2.imdecode(buf, cv2.IMREAD_COLOR) if buf.size else None
    if bgr is None:
        raise InputError(
            f"face image {where} is not a readable image (expected JPEG, PNG or another format OpenCV decodes)"
        )
    return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)


def _read_bytes(path: str | os.PathLike, what: str) -> bytes:
    try:
        with open(path, "rb") as f:
            return f.read()
    except OSError as exc:
        raise InputError(f"cannot read {what} {os.fspath(path)!r}: {exc.strerror or exc}") from exc


def parse_points(text: str, where: str) -> dict[str, tuple[float, float]]:
    """Parse and validate a landmark-points YAML document.

    Parameters
    ----------
    text : str
        YAML mapping ``name: [x, y]`` in image pixels; it must contain every
        name in :data:`POINT_NAMES` and may contain more.
    where : str
        File name for error messages.

    Returns
    -------
    dict[str, tuple[float, float]]

    Raises
    ------
    DataFileError
        Invalid YAML, a missing or malformed point, or an implausible layout
        (corners out of order, lips upside down).
    """
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise DataFileError(f"points file {where} is not valid YAML: {exc}") from exc
    if not isinstance(data, dict):
        raise DataFileError(
            f"points file {where} holds {type(data).__name__}; expected a mapping 'name: [x, y]'"
        )
    points: dict[str, tuple[float, float]] = {}
    for key, value in data.items():
        ok = (
            isinstance(value, (list, tuple))
            and len(value) == 2
            and all(isinstance(c, (int, float)) and not isinstance(c, bool) for c in value)
            and all(math.isfinite(c) for c in value)
        )
        if not ok:
            raise DataFileError(f"point {key!r} in {where} is {value!r}; expected [x, y], two finite numbers in pixels")
        points[str(key)] = (float(value[0]), float(value[1]))
    for name in POINT_NAMES:
        if name not in points:
            raise DataFileError(f"points file {where} has no point {name!r}; expected all of {', '.join(POINT_NAMES)}")
    p = points
    if not p["corner_left"][0] < p["corner_right"][0]:
        raise DataFileError(
            f"in {where} corner_left x = {p['corner_left'][0]} is not left of corner_right x = {p['corner_right'][0]}; "
            "left/right are image sides, corner_left must have the smaller x"
        )
    if not p["upper_outer"][1] < p["lower_outer"][1]:
        raise DataFileError(
            f"in {where} upper_outer y = {p['upper_outer'][1]} is not above lower_outer y = {p['lower_outer'][1]}; "
            "expected image y down, upper lip first"
        )
    if p["upper_inner"][1] > p["lower_inner"][1] + _INNER_LIP_TOLERANCE_PX:
        raise DataFileError(
            f"in {where} upper_inner y = {p['upper_inner'][1]} lies more than {_INNER_LIP_TOLERANCE_PX} px below "
            f"lower_inner y = {p['lower_inner'][1]}; expected the upper lip edge above (or on) the lower one"
        )
    if not p["chin"][1] > p["lower_outer"][1]:
        raise DataFileError(
            f"in {where} chin y = {p['chin'][1]} is not below lower_outer y = {p['lower_outer'][1]}"
        )
    return points


def load_face(
    image_path: str | os.PathLike | None = None,
    points_path: str | os.PathLike | None = None,
) -> Face:
    """Load a portrait and its landmark points.

    Parameters
    ----------
    image_path : path or None
        Image file (anything OpenCV decodes). None: the packaged default face
        (Grace Hopper, 320x384).
    points_path : path or None
        Points YAML (``name: [x, y]`` pixels, see :func:`parse_points`). None:
        ``<image stem>_points.yaml`` next to the image (or the default face's).

    Returns
    -------
    Face

    Raises
    ------
    InputError
        A file is missing or unreadable, or the image does not decode; a
        points file given without an image.
    DataFileError
        The points file is invalid, or a point lies outside the image.
    """
    if image_path is None:
        if points_path is not None:
            raise InputError(
                f"points file {os.fspath(points_path)!r} given without an image; expected an image_path to go with it"
            )
        where_img = f"package:{MODEL_PACKAGE}/{_DEFAULT_IMAGE}"
        where_pts = f"package:{MODEL_PACKAGE}/{_DEFAULT_POINTS}"
        image = _decode_image(resource_path(MODEL_PACKAGE, _DEFAULT_IMAGE).read_bytes(), where_img)
        points = parse_points(resource_path(MODEL_PACKAGE, _DEFAULT_POINTS).read_text(encoding="utf-8"), where_pts)
        name, source = "grace_hopper", where_img
    else:
        where_img = os.fspath(image_path)
        if points_path is None:
            stem, _ = os.path.splitext(where_img)
            points_path = stem + "_points.yaml"
        where_pts = os.fspath(points_path)
        image = _decode_image(_read_bytes(image_path, "face image"), repr(where_img))
        raw = _read_bytes(points_path, "points file")
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise DataFileError(f"points file {where_pts!r} is not UTF-8 text") from exc
        points = parse_points(text, repr(where_pts))
        name, source = os.path.splitext(os.path.basename(where_img))[0], where_img
    h, w = image.shape[:2]
    for key in POINT_NAMES:
        x, y = points[key]
        if not (0.0 <= x <= w - 1 and 0.0 <= y <= h - 1):
            raise DataFileError(
                f"point {key!r} = ({x}, {y}) in {where_pts} lies outside the {w}x{h} image {where_img}"
            )
    face = _make_face(image, points, name=name, source=source)
    logger.debug("loaded face %s: %dx%d px, %.3f px/mm", name, w, h, face.px_per_mm)
    return face
