"""The mouth interior seen where the lips part: cavity, tongue and teeth, in model mm.

:func:`mouth_interior_rgb` colours given model positions (y up, origin at the rest mouth
centre); the renderer composites the result with the opening's coverage
(:func:`synth.display.opening.opening_coverage`).  The teeth are fixed to the skull (upper)
and to the jaw (lower), so the lower row drops with the jaw opening.

Dimensions are adult averages (incisor crown heights 9-10 mm, upper anterior arch ~34 mm
wide seen from the front); colours and shading tuned by eye on renders of the default face
(1.4 px/mm) at 1x and 8x zoom.
"""
from __future__ import annotations

import numpy as np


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
