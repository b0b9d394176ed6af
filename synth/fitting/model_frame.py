"""GRID pixel tracks into the model frame: head stabilisation and normalisation.

The model frame
---------------
Millimetres, x to image right, y **up**.  The origin is the mouth centre at rest
(midpoint of the rest ``upper_inner`` and ``lower_inner``), the x axis is
parallel to the rest line from ``corner_left`` to ``corner_right``, and the
scale is fixed by the convention *rest mouth width = 50 mm*
(:data:`~synth.model.geometry.REST_WIDTH_MM`).  A threshold in mm then means the
same in every data set, whatever the camera distance.

From image pixels
-----------------
Given the valid frames and the rest frames (:mod:`synth.fitting.rest`):

1. **Head motion** (:func:`stabilise`).  With head points (:data:`HEAD_POINT_NAMES`),
   image y is flipped up and the reference head is the generalised-Procrustes mean of
   the rest frames' head points (3 rounds, seeded by the first rest frame),
   put in a canonical pose (centroid at 0, line from the mean left eye
   corner to the mean right eye corner along +x, size = mean raw head size
   over the rest frames, so pixel figures stay image pixels).  Each
   frame gets the least-squares similarity (:func:`similarity_transform`)
   from its head points onto the reference, applied to its lip points.
   Because every step is equivariant, a per-frame similarity applied to
   all of a frame's points leaves the result unchanged.
2. **Rest pose** = per-point, per-coordinate median of the stabilised lip
   points over the rest frames.
3. **Normalisation** (:func:`normalise`).  Origin at the rest ``upper_inner``/``lower_inner``
   midpoint, rotation making rest ``corner_left -> corner_right`` the +x
   direction, scale making that distance ``REST_WIDTH_MM``; y is up.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..core.errors import DataFileError, InputError
from ..core.landmarks import CORNER_LEFT, CORNER_RIGHT, LOWER_INNER, UPPER_INNER
from ..model.geometry import REST_WIDTH_MM

__all__ = [
    "HEAD_POINT_NAMES",
    "HEAD_POINT_WEIGHTS",
    "HeadMotion",
    "similarity_transform",
    "apply_similarity",
    "stabilise",
    "normalise",
]

#: Head reference points of the GRID tracks (MediaPipe mesh 1, 33, 263, 133, 362).
#: They move with the skull, not the lips, so they carry the head motion.
HEAD_POINT_NAMES = (
    "nose_tip",
    "eye_outer_left",
    "eye_outer_right",
    "eye_inner_left",
    "eye_inner_right",
)
#: Weight of each head point in the per-frame head fit, in HEAD_POINT_NAMES order.
#: Equal weights, checked on 80 GRID s1 utterances: the nose tip follows the mouth
#: a little (its fit residual grows from 0.23 to 0.62 px as the lips open), but
#: dropping it (eyes only) made the stabilised lips noisier (rest-frame SD
#: 0.26/0.37 mm x/y against 0.24/0.33 mm) and weight 0.3 was no better overall.
HEAD_POINT_WEIGHTS = (1.0, 1.0, 1.0, 1.0, 1.0)
#: Rounds of generalised Procrustes averaging of the rest-frame head points.
#: On GRID s1 (48 utterances checked) one round is within 4e-4 px of the
#: converged mean and two within 1e-7 px; three cost nothing.
_GPA_ROUNDS = 3


# --------------------------------------------------------------------------------------
# Similarity transforms
# --------------------------------------------------------------------------------------


def similarity_transform(
    src: np.ndarray, dst: np.ndarray, *, weights: np.ndarray | None = None
) -> tuple[float, np.ndarray, np.ndarray]:
    """Least-squares similarity transform mapping ``src`` onto ``dst`` (Umeyama 1991).

    Finds the uniform scale ``s``, proper rotation ``R`` (det +1, no reflection)
    and translation ``t`` minimising ``sum_i w_i ||s R src_i + t - dst_i||^2``.

    Parameters
    ----------
    src, dst : ndarray, shape (N, d)
        Corresponding points, ``N >= 2``; ``d`` is usually 2.
    weights : ndarray, shape (N,), optional
        Non-negative point weights (default all 1); at least two must be > 0.

    Returns
    -------
    scale : float
    rotation : ndarray, shape (d, d)
    translation : ndarray, shape (d,)

    Raises
    ------
    InputError
        If the shapes differ or are not (N, d) with N >= 2, if a value is not
        finite, or if ``src`` has all its points in one place.
    """
    src = np.asarray(src, dtype=float)
    dst = np.asarray(dst, dtype=float)
    if src.ndim != 2 or src.shape != dst.shape or src.shape[0] < 2:
        raise InputError(
            f"similarity_transform needs src and dst of one shape (N, d) with N >= 2; got {src.shape} and {dst.shape}"
        )
    if not (np.isfinite(src).all() and np.isfinite(dst).all()):
        raise InputError("similarity_transform got non-finite points; expected finite src and dst")
    n, d = src.shape
    if weights is None:
        w = np.full(n, 1.0 / n)
    else:
        w = np.asarray(weights, dtype=float)
        if w.shape != (n,) or not np.isfinite(w).all() or (w < 0).any() or np.count_nonzero(w) < 2:
            raise InputError(
                f"similarity_transform weights {np.asarray(weights).tolist()!r}; expected {n} finite values >= 0, "
                "at least two of them > 0"
            )
        w = w / w.sum()
    mu_src = w @ src
    mu_dst = w @ dst
    x = src - mu_src
    y = dst - mu_dst
    var_src = float(w @ (x * x).sum(axis=1))
    if var_src <= 1e-300:
        raise InputError(f"similarity_transform: all {n} src points coincide at {mu_src.tolist()}; expected spread points")
    cov = (y * w[:, None]).T @ x
    u, sing, vt = np.linalg.svd(cov)
    sign = np.ones(d)
    # Force a proper rotation: a reflection would mirror the face.
    if np.linalg.det(u) * np.linalg.det(vt) < 0:
        sign[-1] = -1.0
    rotation = (u * sign) @ vt
    scale = float((sing * sign).sum() / var_src)
    translation = mu_dst - scale * rotation @ mu_src
    return scale, rotation, translation


def apply_similarity(points: np.ndarray, *, scale: float, rotation: np.ndarray, translation: np.ndarray) -> np.ndarray:
    """Apply ``p -> scale * rotation @ p + translation`` to points.

    Parameters
    ----------
    points : ndarray, shape (..., d)
    scale : float
    rotation : ndarray, shape (d, d)
    translation : ndarray, shape (d,)

    Returns
    -------
    ndarray, shape (..., d)
    """
    points = np.asarray(points, dtype=float)
    rotation = np.asarray(rotation, dtype=float)
    translation = np.asarray(translation, dtype=float)
    d = points.shape[-1] if points.ndim else 0
    if rotation.shape != (d, d) or translation.shape != (d,):
        raise InputError(
            f"apply_similarity: points of dimension {d} need rotation ({d}, {d}) and translation ({d},); "
            f"got {rotation.shape} and {translation.shape}"
        )
    return scale * points @ rotation.T + translation


def _rotation_2d(angle_rad: float) -> np.ndarray:
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return np.array([[c, -s], [s, c]])


# --------------------------------------------------------------------------------------
# Head motion
# --------------------------------------------------------------------------------------


def _readonly(a: np.ndarray | None) -> np.ndarray | None:
    if a is None:
        return None
    a = np.array(a)  # own copy, so the caller's array stays writable
    a.setflags(write=False)
    return a


@dataclass(frozen=True)
class HeadMotion:
    """Per-frame head motion removed from a pixel track.

    Transform ``f`` maps frame ``f``'s head points (image px with y flipped
    up) onto :attr:`reference_px`: ``p -> scale[f] * R(rotation_rad[f]) @ p +
    translation_px[f]``.

    Attributes
    ----------
    scale : ndarray, shape (F,)
        Uniform scale (NaN on invalid frames); ~1 for a still head.
    rotation_rad : ndarray, shape (F,)
        Counter-clockwise rotation in the y-up frame.
    translation_px : ndarray, shape (F, 2)
    residual_rms_px : ndarray, shape (F,)
        RMS distance, over the head points, between the transformed head
        points and the reference: what a similarity cannot explain (detector
        noise, out-of-plane rotation).
    displacement_rms_px : ndarray, shape (F,)
        RMS distance, over the head points, between the raw head points and
        their per-point median over the rest frames (image px): how far the
        head had moved, i.e. what the transform removed.
    reference_px : ndarray, shape (5, 2)
        Reference head points in :data:`HEAD_POINT_NAMES` order (y up,
        centroid at 0, eye line along +x, scaled to the mean rest-frame head
        size in image px): the Procrustes mean over the rest frames.
    """

    scale: np.ndarray
    rotation_rad: np.ndarray
    translation_px: np.ndarray
    residual_rms_px: np.ndarray
    displacement_rms_px: np.ndarray
    reference_px: np.ndarray

    def __post_init__(self) -> None:
        for name in ("scale", "rotation_rad", "translation_px", "residual_rms_px", "displacement_rms_px", "reference_px"):
            object.__setattr__(self, name, _readonly(np.asarray(getattr(self, name), dtype=float)))


def _normaliser(rest: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """Similarity (s, R, t) taking a rest pose (7, 2; y up) to the model frame."""
    origin = 0.5 * (rest[UPPER_INNER] + rest[LOWER_INNER])
    d = rest[CORNER_RIGHT] - rest[CORNER_LEFT]
    width = float(np.hypot(*d))
    if not width > 0:
        raise DataFileError(f"rest mouth width is {width} px; expected corners apart")
    rot = _rotation_2d(-math.atan2(d[1], d[0]))
    scale = REST_WIDTH_MM / width
    return scale, rot, -scale * rot @ origin


def _procrustes_reference(heads: np.ndarray) -> np.ndarray:
    """Generalised Procrustes mean of head point sets (R, 5, 2), canonical pose."""
    ref = heads[0]
    for _ in range(_GPA_ROUNDS):
        aligned = []
        for h in heads:
            s, r, t = similarity_transform(h, ref, weights=np.asarray(HEAD_POINT_WEIGHTS))
            aligned.append(apply_similarity(h, scale=s, rotation=r, translation=t))
        ref = np.mean(aligned, axis=0)
    ref = ref - ref.mean(axis=0)
    # Procrustes means live at the scale of the seed frame; rescale to the mean
    # raw head size so pixel figures (rest_width_px) are typical image pixels.
    # A uniform rescale of the reference scales every stabilised point alike,
    # which the normalisation removes, so points_mm do not depend on it.
    size = np.sqrt((ref**2).sum(axis=1).mean())
    raw_size = np.mean([np.sqrt(((h - h.mean(axis=0)) ** 2).sum(axis=1).mean()) for h in heads])
    ref = ref * (raw_size / size)
    h = {n: i for i, n in enumerate(HEAD_POINT_NAMES)}
    left = 0.5 * (ref[h["eye_outer_left"]] + ref[h["eye_inner_left"]])
    right = 0.5 * (ref[h["eye_outer_right"]] + ref[h["eye_inner_right"]])
    d = right - left
    return ref @ _rotation_2d(-math.atan2(d[1], d[0])).T


def _affine(scale: float, rot: np.ndarray, t: np.ndarray) -> np.ndarray:
    m = np.eye(3)
    m[:2, :2] = scale * rot
    m[:2, 2] = t
    return m


# --------------------------------------------------------------------------------------
# Pixel tracks into the model frame
# --------------------------------------------------------------------------------------


def stabilise(
    lip_px: np.ndarray, head_px: np.ndarray | None, *, valid: np.ndarray, rest_idx: np.ndarray
) -> tuple[np.ndarray, np.ndarray, HeadMotion | None]:
    """Flip image y up and remove the head motion (module notes, step 1).

    Parameters
    ----------
    lip_px : ndarray, shape (F, 7, 2)
        Raw lip points, image px (y down).
    head_px : ndarray, shape (F, 5, 2), or None
        Raw head points in :data:`HEAD_POINT_NAMES` order; None: no stabilisation.
    valid : ndarray of bool, shape (F,)
    rest_idx : ndarray of int, shape (R,)
        Rows of the rest frames (valid ones).

    Returns
    -------
    stabilised_px : ndarray, shape (F, 7, 2)
        Lip points, y up, in the reference head's pixels; NaN on invalid frames.
    frame_maps : ndarray, shape (F, 3, 3)
        Per frame, the homogeneous map from y-up px to stabilised px; NaN on invalid frames.
    head_motion : HeadMotion or None
    """
    flip = np.array([1.0, -1.0])  # image y down -> model y up
    lip_up = lip_px * flip
    if head_px is not None:
        return _follow_head(lip_up, head_px * flip, valid=valid, rest_idx=rest_idx)
    stab = np.full_like(lip_up, np.nan)
    frame_maps = np.full((lip_up.shape[0], 3, 3), np.nan)
    stab[valid] = lip_up[valid]
    frame_maps[valid] = np.eye(3)
    return stab, frame_maps, None


def _follow_head(
    lip_up: np.ndarray, head_up: np.ndarray, *, valid: np.ndarray, rest_idx: np.ndarray
) -> tuple[np.ndarray, np.ndarray, HeadMotion]:
    """Map every valid frame's head points onto the rest frames' Procrustes mean, lips with them."""
    n = lip_up.shape[0]
    stab = np.full_like(lip_up, np.nan)
    frame_maps = np.full((n, 3, 3), np.nan)  # y-up px -> stabilised px
    ref = _procrustes_reference(head_up[rest_idx])
    scale = np.full(n, np.nan)
    angle = np.full(n, np.nan)
    shift = np.full((n, 2), np.nan)
    resid = np.full(n, np.nan)
    disp = np.full(n, np.nan)
    for f in np.flatnonzero(valid):
        s, r, t = similarity_transform(head_up[f], ref, weights=np.asarray(HEAD_POINT_WEIGHTS))
        scale[f], angle[f], shift[f] = s, math.atan2(r[1, 0], r[0, 0]), t
        stab[f] = apply_similarity(lip_up[f], scale=s, rotation=r, translation=t)
        frame_maps[f] = _affine(s, r, t)
        moved = apply_similarity(head_up[f], scale=s, rotation=r, translation=t) - ref
        resid[f] = math.sqrt(float((moved**2).sum(axis=1).mean()))
    # Displacement: how far the raw head points are from where they sit at rest,
    # in image pixels -- the motion the stabilisation had to remove.
    rest_head = np.median(head_up[rest_idx], axis=0)
    disp[valid] = np.sqrt(((head_up[valid] - rest_head) ** 2).sum(axis=2).mean(axis=1))
    return stab, frame_maps, HeadMotion(scale, angle, shift, resid, disp, ref)


def normalise(
    stabilised_px: np.ndarray, frame_maps: np.ndarray, *, valid: np.ndarray, rest_idx: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """Stabilised lip points into the model frame, fixed by their rest pose (module notes, steps 2-3).

    Parameters
    ----------
    stabilised_px, frame_maps, valid, rest_idx
        As from :func:`stabilise`.

    Returns
    -------
    points_mm : ndarray, shape (F, 7, 2)
        NaN on invalid frames.
    rest_mm : ndarray, shape (7, 2)
        The rest pose in the model frame.
    px_to_mm : ndarray, shape (F, 3, 3)
        Per frame, the homogeneous map from raw image px (y down) to model mm; NaN on
        invalid frames.
    rest_width_px : float
        Rest mouth width in stabilised px.

    Raises
    ------
    DataFileError
        If the rest pose's corners coincide.
    """
    n = stabilised_px.shape[0]
    rest_px = np.median(stabilised_px[rest_idx], axis=0)
    k, rot, t = _normaliser(rest_px)
    points_mm = np.full_like(stabilised_px, np.nan)
    points_mm[valid] = apply_similarity(stabilised_px[valid], scale=k, rotation=rot, translation=t)
    rest_mm = apply_similarity(rest_px, scale=k, rotation=rot, translation=t)
    norm = _affine(k, rot, t)
    flip_m = np.diag([1.0, -1.0, 1.0])
    px_to_mm = np.full((n, 3, 3), np.nan)
    for f in np.flatnonzero(valid):
        px_to_mm[f] = norm @ frame_maps[f] @ flip_m
    return points_mm, rest_mm, px_to_mm, float(REST_WIDTH_MM / k)
