"""Reading and normalising measured lip tracks.

A lip track is the trajectory of the seven points Waters & Frisbie (1995,
section 5.3) digitised on the mouth: the two lip corners, the upper and lower
vermilion margins and inner lip edges at the midline, and the chin.  This module
reads two formats and brings both into the model's frame:

* **GRID pixel tracks** (``frame,time_s,detected,<point>_x,<point>_y,...``):
  detector output in image pixels, y down, with optional head points
  (:data:`HEAD_POINT_NAMES`).  See :func:`read_track` for the normalisation.
* **musclemouth tracks** (``frame,time_s,phoneme,<pt>_x_mm,<pt>_y_mm,<pt>_x_px,
  <pt>_y_px,...,u_<control>``), the project's own ``--track`` output.  Their
  millimetres are already normalised and are read as they are.

The model frame
---------------
Millimetres, x to image right, y **up**.  The origin is the mouth centre at rest
(midpoint of the rest ``upper_inner`` and ``lower_inner``), the x axis is
parallel to the rest line from ``corner_left`` to ``corner_right``, and the
scale is fixed by the convention *rest mouth width = 50 mm*
(:data:`REST_WIDTH_MM`).  A threshold in mm then means the same in every data
set, whatever the camera distance.

The mouth measures over ``(..., 7, 2)`` point arrays in that frame are in
:mod:`synth.core.landmarks`.
"""
from __future__ import annotations

import csv
import logging
import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

import numpy as np

from ..core.errors import DataFileError, InputError, TimingFormatError
from ..core.landmarks import INDEX, POINT_NAMES, point_distance, width_mm
from ..model.geometry import REST_WIDTH_MM
from .word_alignment import read_word_alignment, speech_span_s

logger = logging.getLogger(__name__)

#: The seven lip points, in the order of the ``points`` axis of every array here.
#: Sides are *image* sides: ``corner_left`` has the smaller image x.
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
#: Convention fixing the model's scale: the rest corner-to-corner distance.

#: Default number of leading valid frames used as rest when no alignment is known.
#: 10 frames = 0.4 s at 25 fps; GRID s1's shortest leading silence is 0.37 s.
DEFAULT_REST_FRAME_COUNT = 10
#: Fewest rest frames accepted from a silence before falling back to another source.
#: Three frames make the per-point median reject one outlier frame.
MIN_REST_FRAMES = 3
#: Leading-silence frames this close before the speech onset are not rest.
#: Tuned on GRID s1 (240 utterances): the median inner aperture rises from
#: 0.2 mm to ~3.5-3.9 mm 160-200 ms before the acoustic onset (breath and
#: preparatory opening) and the lips are still in the onset closure at 0-120 ms,
#: so only frames at least 300 ms before the onset look like rest.
DEFAULT_ONSET_GUARD_S = 0.30
#: Trailing-silence frames this close after the speech offset are not rest.
#: Tuned on GRID s1: the median inner aperture is 0.22 mm at the offset and
#: settles to 0.15 mm (90th percentile 0.30 mm) 80 ms later; 120 ms adds a frame
#: of margin at 25 fps.
DEFAULT_OFFSET_GUARD_S = 0.12
#: Rounds of generalised Procrustes averaging of the rest-frame head points.
#: On GRID s1 (48 utterances checked) one round is within 4e-4 px of the
#: converged mean and two within 1e-7 px; three cost nothing.
_GPA_ROUNDS = 3

_REST_SOURCES = ("trailing", "leading", "both")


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
# The track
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


@dataclass(frozen=True)
class LipTrack:
    """A lip track in the model frame (mm, y up, rest-centred, rest width 50 mm).

    Attributes
    ----------
    source : str
        File the track was read from.
    format : str
        ``"grid_px"`` (normalised here) or ``"musclemouth_mm"`` (read as is).
    times_s : ndarray, shape (F,)
        Frame times.
    points_mm : ndarray, shape (F, 7, 2)
        Points in :attr:`point_names` order; rows of NaN where not valid.
    valid : ndarray of bool, shape (F,)
        Frames with all seven points (and, for pixel tracks with head points,
        all head points) measured.
    fps : float
        Frame rate.
    frame_index : ndarray of int, shape (F,)
        The file's ``frame`` column.
    rest_frames : ndarray of int, shape (R,)
        Row indices used for the rest pose (and the head reference).
    rest_source : str
        How they were chosen: ``"explicit"``, ``"trailing_silence"``,
        ``"leading_silence"``, ``"both_silences"`` or ``"first_frames"``.
    rest_mm : ndarray, shape (7, 2)
        Rest pose in the model frame.  For pixel tracks it defines the frame:
        its inner-lip midpoint is at 0, its corners are level and 50 mm apart.
    rest_width_px : float or None
        Rest mouth width in pixels of the head reference (pixel tracks), or as
        measured from the ``_px`` columns (musclemouth tracks).
    px_per_mm : float or None
        ``rest_width_px / 50``.
    points_px : ndarray, shape (F, 7, 2), or None
        The raw image pixels (x right, y down) as read.
    head_px : ndarray, shape (F, 5, 2), or None
        Raw head points in :data:`HEAD_POINT_NAMES` order (pixel tracks).
    head_motion : HeadMotion or None
        The head motion removed (pixel tracks with head points).
    px_to_mm : ndarray, shape (F, 3, 3), or None
        Per frame, the homogeneous affine map from raw image px to model mm
        (y flip, head stabilisation and normalisation composed); NaN on
        invalid frames.  See :meth:`mm_to_px`.
    words : tuple of (start_s, end_s, word), or None
        The word alignment used, if any.
    phonemes : tuple of str, or None
        Per-frame phoneme (musclemouth tracks).
    controls : mapping of str to ndarray of shape (F,), or None
        The ``u_<name>`` columns of musclemouth tracks, keyed by ``<name>``.
    point_names : tuple of str
        :data:`POINT_NAMES`.
    """

    source: str
    format: str
    times_s: np.ndarray
    points_mm: np.ndarray
    valid: np.ndarray
    fps: float
    frame_index: np.ndarray
    rest_frames: np.ndarray
    rest_source: str
    rest_mm: np.ndarray
    rest_width_px: float | None = None
    px_per_mm: float | None = None
    points_px: np.ndarray | None = field(default=None, repr=False)
    head_px: np.ndarray | None = field(default=None, repr=False)
    head_motion: HeadMotion | None = field(default=None, repr=False)
    px_to_mm: np.ndarray | None = field(default=None, repr=False)
    words: tuple[tuple[float, float, str], ...] | None = field(default=None, repr=False)
    phonemes: tuple[str, ...] | None = field(default=None, repr=False)
    controls: Mapping[str, np.ndarray] | None = field(default=None, repr=False)
    point_names: tuple[str, ...] = POINT_NAMES

    def __post_init__(self) -> None:
        for name in ("times_s", "points_mm", "rest_mm", "points_px", "head_px", "px_to_mm"):
            value = getattr(self, name)
            if value is not None:
                object.__setattr__(self, name, _readonly(np.asarray(value, dtype=float)))
        object.__setattr__(self, "valid", _readonly(np.asarray(self.valid, dtype=bool)))
        object.__setattr__(self, "frame_index", _readonly(np.asarray(self.frame_index, dtype=int)))
        object.__setattr__(self, "rest_frames", _readonly(np.asarray(self.rest_frames, dtype=int)))
        n = self.times_s.shape[0]
        if self.points_mm.shape != (n, len(POINT_NAMES), 2) or self.valid.shape != (n,):
            raise InputError(
                f"LipTrack of {n} frames needs points_mm ({n}, 7, 2) and valid ({n},); "
                f"got {self.points_mm.shape} and {self.valid.shape}"
            )
        if self.words is not None:
            object.__setattr__(self, "words", tuple(tuple(w) for w in self.words))
        if self.phonemes is not None:
            object.__setattr__(self, "phonemes", tuple(self.phonemes))
        if self.controls is not None:
            object.__setattr__(
                self, "controls", MappingProxyType({k: _readonly(np.asarray(v, float)) for k, v in self.controls.items()})
            )

    @property
    def n_frames(self) -> int:
        return int(self.times_s.shape[0])

    def point_mm(self, name: str) -> np.ndarray:
        """Trajectory of one point, shape (F, 2)."""
        if name not in INDEX:
            raise InputError(f"unknown lip point {name!r}; expected one of {', '.join(POINT_NAMES)}")
        return self.points_mm[:, INDEX[name], :]

    def mm_to_px(self, points_mm: np.ndarray) -> np.ndarray:
        """Map model-frame points back to each frame's raw image pixels.

        Parameters
        ----------
        points_mm : ndarray, shape (F, N, 2)
            Per frame, any N points in the model frame (e.g. a synthesised mouth).

        Returns
        -------
        ndarray, shape (F, N, 2)
            Image pixels (x right, y down); NaN on invalid frames.

        Raises
        ------
        InputError
            If this track has no pixel mapping (musclemouth tracks) or the
            frame count differs.
        """
        if self.px_to_mm is None:
            raise InputError(f"track {self.source!r} ({self.format}) has no px<->mm mapping; expected a pixel track")
        points_mm = np.asarray(points_mm, dtype=float)
        if points_mm.ndim != 3 or points_mm.shape[0] != self.n_frames or points_mm.shape[2] != 2:
            raise InputError(f"mm_to_px needs points of shape ({self.n_frames}, N, 2); got {points_mm.shape}")
        out = np.full_like(points_mm, np.nan)
        for f in np.flatnonzero(self.valid):
            inv = np.linalg.inv(self.px_to_mm[f])
            out[f] = points_mm[f] @ inv[:2, :2].T + inv[:2, 2]
        return out


# --------------------------------------------------------------------------------------
# CSV reading
# --------------------------------------------------------------------------------------


def _read_csv(path: Path) -> tuple[list[str], list[list[str]]]:
    try:
        with path.open(newline="", encoding="utf-8-sig") as fh:
            rows = list(csv.reader(fh))
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise InputError(f"cannot read track {str(path)!r}: {exc}") from exc
    rows = [r for r in rows if r and any(c.strip() for c in r)]
    if not rows:
        raise DataFileError(f"track {str(path)!r} is empty; expected a header line and frame rows")
    header = [c.strip() for c in rows[0]]
    return header, rows[1:]


def _numeric_columns(path: Path, header: list[str], rows: list[list[str]], names: Sequence[str]) -> np.ndarray:
    """Columns ``names`` as floats, shape (n_rows, len(names)); empty cells -> NaN."""
    idx = [header.index(n) for n in names]
    out = np.full((len(rows), len(idx)), np.nan)
    for r, row in enumerate(rows):
        if len(row) != len(header):
            raise DataFileError(
                f"{path}: data row {r + 1} has {len(row)} fields; expected {len(header)} as in the header"
            )
        for c, i in enumerate(idx):
            cell = row[i].strip()
            if cell:
                try:
                    out[r, c] = float(cell)
                except ValueError as exc:
                    raise DataFileError(
                        f"{path}: data row {r + 1}, column {header[i]!r}: {cell!r} is not a number"
                    ) from exc
    return out


def _fps_from(frames: np.ndarray, times_s: np.ndarray, path: Path) -> float:
    if len(times_s) < 2:
        raise DataFileError(f"track {path} has {len(times_s)} frame(s); expected at least 2 to know the frame rate")
    if not np.isfinite(times_s).all() or np.any(np.diff(times_s) <= 0):
        raise DataFileError(f"track {path}: time_s is not finite and strictly increasing")
    span_frames = frames[-1] - frames[0]
    if np.isfinite(frames).all() and span_frames > 0:
        fps = span_frames / (times_s[-1] - times_s[0])
    else:
        fps = 1.0 / float(np.median(np.diff(times_s)))
    # Times are written with 3 decimals; snap the estimate to the integer rate
    # it almost always is (25 fps gives exactly 25.0, 30 fps 29.99..30.01).
    if abs(fps - round(fps)) < 0.02:
        fps = float(round(fps))
    return float(fps)


def _xy_columns(names: Sequence[str], suffix: str = "") -> list[str]:
    return [f"{n}_{ax}{suffix}" for n in names for ax in ("x", "y")]


def read_track(
    path: str | os.PathLike,
    *,
    rest_frames: int | Sequence[int] | None = None,
    align: str | os.PathLike | Sequence[tuple[float, float, str]] | bool | None = None,
    rest_from: str = "trailing",
    onset_guard_s: float = DEFAULT_ONSET_GUARD_S,
    offset_guard_s: float = DEFAULT_OFFSET_GUARD_S,
) -> LipTrack:
    """Read a lip track and bring it into the model frame.

    The format is recognised from the header: ``<point>_x_mm`` columns mean a
    musclemouth track (read as is); ``<point>_x``/``<point>_y`` pixel columns
    mean a GRID track, normalised as follows.

    1. **Validity.** A frame is valid when ``detected`` (if present) is not 0
       and all seven lip points and all head points present in the header are
       numbers.  Invalid frames stay as NaN rows and are never used for rest.
    2. **Rest frames** (see ``rest_frames``, ``align``, ``rest_from``).
    3. **Head motion.** With head points (:data:`HEAD_POINT_NAMES`), image y is
       flipped up and the reference head is the generalised-Procrustes mean of
       the rest frames' head points (3 rounds, seeded by the first rest frame),
       put in a canonical pose (centroid at 0, line from the mean left eye
       corner to the mean right eye corner along +x, size = mean raw head size
       over the rest frames, so pixel figures stay image pixels).  Each
       frame gets the least-squares similarity (:func:`similarity_transform`)
       from its head points onto the reference, applied to its lip points.
       Because every step is equivariant, a per-frame similarity applied to
       all of a frame's points leaves the result unchanged.
    4. **Rest pose** = per-point, per-coordinate median of the stabilised lip
       points over the rest frames.
    5. **Normalisation.** Origin at the rest ``upper_inner``/``lower_inner``
       midpoint, rotation making rest ``corner_left -> corner_right`` the +x
       direction, scale making that distance :data:`REST_WIDTH_MM`; y is up.

    Parameters
    ----------
    path : path-like
        The CSV track.
    rest_frames : int or sequence of int, optional
        An int N: the first N valid frames are rest.  A sequence: these row
        indices (invalid ones are dropped).  None (default): from the word
        alignment if there is one, else the first
        :data:`DEFAULT_REST_FRAME_COUNT` valid frames.
    align : path-like, sequence of (start_s, end_s, word), bool or None
        Word alignment (:func:`read_word_alignment`).  None or True: the
        sibling ``<stem>.align`` if it exists.  False: none.  For musclemouth
        tracks without an alignment, the ``phoneme`` column's ``sil`` runs
        stand in for it.
    rest_from : {"trailing", "leading", "both"}
        Which silence holds the rest frames when an alignment is known.  The
        default is the trailing silence: on GRID s1 the lips were apart in the
        leading silence in 53 of 240 utterances (rest inner aperture
        > 1.5 mm, up to 9.7 mm; breath before speaking) but in 1 of 240 in the
        trailing silence.  If the chosen silence has fewer than
        :data:`MIN_REST_FRAMES` valid frames the other one is used, then the
        first frames.
    onset_guard_s : float
        Leading-silence frames later than ``onset - onset_guard_s`` are not
        rest (:data:`DEFAULT_ONSET_GUARD_S`, tuned on GRID s1).
    offset_guard_s : float
        Trailing-silence frames earlier than ``offset + offset_guard_s`` are
        not rest (:data:`DEFAULT_OFFSET_GUARD_S`).

    Returns
    -------
    LipTrack

    Notes
    -----
    A fallback of the rest source (too few valid silent frames) is logged as a
    warning on this module's logger.

    Raises
    ------
    InputError
        If the file cannot be read or an option is invalid.
    DataFileError
        If the header is neither format, a cell is not a number, or no frame
        is valid.
    TimingFormatError
        If the alignment file is malformed.
    """
    path = Path(path)
    if rest_from not in _REST_SOURCES:
        raise InputError(f"rest_from={rest_from!r}; expected one of {', '.join(_REST_SOURCES)}")
    for name, value in (("onset_guard_s", onset_guard_s), ("offset_guard_s", offset_guard_s)):
        if not (math.isfinite(value) and value >= 0):
            raise InputError(f"{name}={value!r}; expected a finite number of seconds >= 0")
    header, rows = _read_csv(path)
    if not rows:
        raise DataFileError(f"track {str(path)!r} has a header but no frame rows")
    for col in ("frame", "time_s"):
        if col not in header:
            raise DataFileError(f"track {str(path)!r} has no {col!r} column; header is {','.join(header)}")
    if all(c in header for c in _xy_columns(POINT_NAMES, "_mm")):
        fmt = "musclemouth_mm"
    elif all(c in header for c in _xy_columns(POINT_NAMES)):
        fmt = "grid_px"
    else:
        raise DataFileError(
            f"track {str(path)!r}: header {','.join(header)!r} has neither <point>_x_mm/_y_mm nor <point>_x/_y "
            f"columns for all of {', '.join(POINT_NAMES)}"
        )
    base = _numeric_columns(path, header, rows, ["frame", "time_s"])
    frames, times_s = base[:, 0], base[:, 1]
    fps = _fps_from(frames, times_s, path)
    words = _resolve_alignment(path, align)
    if fmt == "musclemouth_mm":
        return _read_mm_track(path, header, rows, frames, times_s, fps, words, rest_frames, rest_from,
                              onset_guard_s, offset_guard_s)
    return _read_px_track(path, header, rows, frames, times_s, fps, words, rest_frames, rest_from,
                          onset_guard_s, offset_guard_s)


def _resolve_alignment(path: Path, align) -> tuple[tuple[float, float, str], ...] | None:
    if align is False:
        return None
    if align is None or align is True:
        sibling = path.with_suffix(".align")
        if sibling.is_file():
            return tuple(read_word_alignment(sibling))
        if align is True:
            raise InputError(f"align=True but {str(sibling)!r} does not exist; expected a sibling .align file")
        return None
    if isinstance(align, (str, os.PathLike)):
        return tuple(read_word_alignment(align))
    try:
        words = tuple((float(s), float(e), str(w)) for s, e, w in align)
    except (TypeError, ValueError) as exc:
        raise InputError(f"align={align!r}; expected a path or a sequence of (start_s, end_s, word)") from exc
    return words


def _choose_rest_frames(
    path: Path,
    times_s: np.ndarray,
    valid: np.ndarray,
    words,
    rest_frames,
    rest_from: str,
    onset_guard_s: float,
    offset_guard_s: float,
) -> tuple[np.ndarray, str]:
    valid_idx = np.flatnonzero(valid)
    if valid_idx.size == 0:
        raise DataFileError(f"track {str(path)!r} has no valid frame; expected at least one with all points")
    if rest_frames is not None and not isinstance(rest_frames, (bool, np.bool_)):
        if isinstance(rest_frames, (int, np.integer)):
            if rest_frames < 1:
                raise InputError(f"rest_frames={rest_frames}; expected a count >= 1 or a sequence of frame rows")
            return valid_idx[: int(rest_frames)], "first_frames"
        try:
            idx = np.asarray(rest_frames, dtype=int).ravel()
        except (TypeError, ValueError) as exc:
            raise InputError(f"rest_frames={rest_frames!r}; expected an int or a sequence of row indices") from exc
        n = len(times_s)
        if idx.size and (idx.min() < -n or idx.max() >= n):
            raise InputError(f"rest_frames has rows outside 0..{n - 1}: {idx.tolist()}")
        idx = np.unique(idx % n)
        idx = idx[valid[idx]]
        if idx.size == 0:
            raise InputError(f"rest_frames {np.asarray(rest_frames).tolist()} has no valid frame of {path}")
        return idx, "explicit"
    if rest_frames is not None:
        raise InputError(f"rest_frames={rest_frames!r}; expected an int or a sequence of row indices")
    span = speech_span_s(words) if words else None
    if span is not None:
        onset_s, offset_s = span
        eps = 1e-6  # frame times are rounded to 1 ms
        lead = np.flatnonzero(valid & (times_s < onset_s - onset_guard_s - eps))
        trail = np.flatnonzero(valid & (times_s >= offset_s + offset_guard_s - eps))
        order = {
            "trailing": [(trail, "trailing_silence"), (lead, "leading_silence")],
            "leading": [(lead, "leading_silence"), (trail, "trailing_silence")],
            "both": [(np.union1d(lead, trail), "both_silences")],
        }[rest_from]
        for idx, label in order:
            if idx.size >= MIN_REST_FRAMES:
                if label != order[0][1]:
                    logger.warning("%s: too few valid %s frames; rest taken from the %s", path, order[0][1], label)
                return idx, label
        logger.warning("%s: fewer than %d valid silent frames; rest = first %d valid frames",
                       path, MIN_REST_FRAMES, DEFAULT_REST_FRAME_COUNT)
    return valid_idx[:DEFAULT_REST_FRAME_COUNT], "first_frames"


def _normaliser(rest: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """Similarity (s, R, t) taking a rest pose (7, 2; y up) to the model frame."""
    origin = 0.5 * (rest[INDEX["upper_inner"]] + rest[INDEX["lower_inner"]])
    d = rest[INDEX["corner_right"]] - rest[INDEX["corner_left"]]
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


def _read_px_track(path, header, rows, frames, times_s, fps, words, rest_frames, rest_from,
                   onset_guard_s, offset_guard_s) -> LipTrack:
    n = len(rows)
    lip_px = _numeric_columns(path, header, rows, _xy_columns(POINT_NAMES)).reshape(n, len(POINT_NAMES), 2)
    has_head = all(c in header for c in _xy_columns(HEAD_POINT_NAMES))
    head_px = (
        _numeric_columns(path, header, rows, _xy_columns(HEAD_POINT_NAMES)).reshape(n, len(HEAD_POINT_NAMES), 2)
        if has_head
        else None
    )
    valid = np.isfinite(lip_px).all(axis=(1, 2))
    if has_head:
        valid &= np.isfinite(head_px).all(axis=(1, 2))
    if "detected" in header:
        detected = _numeric_columns(path, header, rows, ["detected"])[:, 0]
        valid &= detected != 0
    rest_idx, rest_source = _choose_rest_frames(
        path, times_s, valid, words, rest_frames, rest_from, onset_guard_s, offset_guard_s
    )

    flip = np.array([1.0, -1.0])  # image y down -> model y up
    lip_up = lip_px * flip
    stab = np.full_like(lip_up, np.nan)
    frame_maps = np.full((n, 3, 3), np.nan)  # y-up px -> stabilised px
    head_motion = None
    if has_head:
        head_up = head_px * flip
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
        head_motion = HeadMotion(scale, angle, shift, resid, disp, ref)
    else:
        stab[valid] = lip_up[valid]
        frame_maps[valid] = np.eye(3)

    rest_px = np.median(stab[rest_idx], axis=0)
    k, rot, t = _normaliser(rest_px)
    points_mm = np.full_like(stab, np.nan)
    points_mm[valid] = apply_similarity(stab[valid], scale=k, rotation=rot, translation=t)
    rest_mm = apply_similarity(rest_px, scale=k, rotation=rot, translation=t)
    norm = _affine(k, rot, t)
    flip_m = np.diag([1.0, -1.0, 1.0])
    px_to_mm = np.full((n, 3, 3), np.nan)
    for f in np.flatnonzero(valid):
        px_to_mm[f] = norm @ frame_maps[f] @ flip_m
    rest_width_px = float(REST_WIDTH_MM / k)
    return LipTrack(
        source=str(path),
        format="grid_px",
        times_s=times_s,
        points_mm=points_mm,
        valid=valid,
        fps=fps,
        frame_index=np.nan_to_num(frames, nan=-1).astype(int),
        rest_frames=rest_idx,
        rest_source=rest_source,
        rest_mm=rest_mm,
        rest_width_px=rest_width_px,
        px_per_mm=rest_width_px / REST_WIDTH_MM,
        points_px=lip_px,
        head_px=head_px,
        head_motion=head_motion,
        px_to_mm=px_to_mm,
        words=words,
    )


def _words_from_phonemes(times_s: np.ndarray, phonemes: Sequence[str], fps: float):
    """A stand-in alignment: one entry per run of equal per-frame phonemes."""
    words = []
    start = 0
    for i in range(1, len(phonemes) + 1):
        if i == len(phonemes) or phonemes[i] != phonemes[start]:
            end_s = times_s[i] if i < len(phonemes) else times_s[-1] + 1.0 / fps
            label = phonemes[start] if phonemes[start] else "sil"
            words.append((float(times_s[start]), float(end_s), label))
            start = i
    return tuple(words)


def _read_mm_track(path, header, rows, frames, times_s, fps, words, rest_frames, rest_from,
                   onset_guard_s, offset_guard_s) -> LipTrack:
    n = len(rows)
    points_mm = _numeric_columns(path, header, rows, _xy_columns(POINT_NAMES, "_mm")).reshape(n, len(POINT_NAMES), 2)
    valid = np.isfinite(points_mm).all(axis=(1, 2))
    points_mm[~valid] = np.nan
    points_px = None
    if all(c in header for c in _xy_columns(POINT_NAMES, "_px")):
        points_px = _numeric_columns(path, header, rows, _xy_columns(POINT_NAMES, "_px")).reshape(n, len(POINT_NAMES), 2)
    phonemes = None
    if "phoneme" in header:
        col = header.index("phoneme")
        phonemes = tuple(r[col].strip() if col < len(r) else "" for r in rows)
    control_cols = [c for c in header if c.startswith("u_") and len(c) > 2]
    controls = None
    if control_cols:
        vals = _numeric_columns(path, header, rows, control_cols)
        controls = {c[2:]: vals[:, i] for i, c in enumerate(control_cols)}
    rest_words = words
    if rest_words is None and phonemes is not None:
        rest_words = _words_from_phonemes(times_s, phonemes, fps)
    rest_idx, rest_source = _choose_rest_frames(
        path, times_s, valid, rest_words, rest_frames, rest_from, onset_guard_s, offset_guard_s
    )
    rest_mm = np.median(points_mm[rest_idx], axis=0)
    rest_width_px = px_per_mm = None
    if points_px is not None:
        ok = valid & np.isfinite(points_px).all(axis=(1, 2))
        if ok.any():
            ratio = point_distance(points_px[ok], "corner_left", "corner_right") / width_mm(points_mm[ok])
            px_per_mm = float(np.median(ratio))
            rest_width_px = px_per_mm * REST_WIDTH_MM
    return LipTrack(
        source=str(path),
        format="musclemouth_mm",
        times_s=times_s,
        points_mm=points_mm,
        valid=valid,
        fps=fps,
        frame_index=np.nan_to_num(frames, nan=-1).astype(int),
        rest_frames=rest_idx,
        rest_source=rest_source,
        rest_mm=rest_mm,
        rest_width_px=rest_width_px,
        px_per_mm=px_per_mm,
        points_px=points_px,
        words=words,
        phonemes=phonemes,
        controls=controls,
    )

