"""Reading measured lip tracks into the model's frame.

A lip track is the trajectory of the seven points Waters & Frisbie (1995,
section 5.3) digitised on the mouth: the two lip corners, the upper and lower
vermilion margins and inner lip edges at the midline, and the chin.  This module
reads two formats and brings both into the model's frame
(:mod:`synth.fitting.model_frame`: millimetres, y up, rest-centred, rest width 50 mm):

* **GRID pixel tracks** (``frame,time_s,detected,<point>_x,<point>_y,...``):
  detector output in image pixels, y down, with optional head points
  (:data:`~synth.fitting.model_frame.HEAD_POINT_NAMES`).
* **musclemouth tracks** (``frame,time_s,phoneme,<pt>_x_mm,<pt>_y_mm,<pt>_x_px,
  <pt>_y_px,...,u_<control>``), the project's own ``--track`` output.  Their
  millimetres are already normalised and are read as they are.

A pixel track is normalised in steps:

1. **Validity.** A frame is valid when ``detected`` (if present) is not 0
   and all seven lip points and all head points present in the header are
   numbers.  Invalid frames stay as NaN rows and are never used for rest.
2. **Rest frames** (:func:`synth.fitting.rest.choose_rest_frames`).
3. **Head motion, rest pose, normalisation**
   (:func:`synth.fitting.model_frame.stabilise`, :func:`~synth.fitting.model_frame.normalise`).

The mouth measures over ``(..., 7, 2)`` point arrays in that frame are in
:mod:`synth.core.landmarks`.
"""
from __future__ import annotations

import csv
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

import numpy as np

from ..core.errors import DataFileError, InputError
from ..core.landmarks import INDEX, POINT_NAMES, point_distance, width_mm
from ..model.geometry import REST_WIDTH_MM
from .model_frame import HEAD_POINT_NAMES, HeadMotion, _readonly, normalise, stabilise
from .rest import (DEFAULT_OFFSET_GUARD_S, DEFAULT_ONSET_GUARD_S, check_rest_options, choose_rest_frames,
                   words_from_phonemes)
from .word_alignment import read_word_alignment

__all__ = ["LipTrack", "read_track"]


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
    mean a GRID track, normalised as in the module notes.

    Parameters
    ----------
    path : path-like
        The CSV track.
    rest_frames : int or sequence of int, optional
        An int N: the first N valid frames are rest.  A sequence: these row
        indices (invalid ones are dropped).  None (default): from the word
        alignment if there is one, else the first
        :data:`~synth.fitting.rest.DEFAULT_REST_FRAME_COUNT` valid frames.
    align : path-like, sequence of (start_s, end_s, word), bool or None
        Word alignment (:func:`~synth.fitting.word_alignment.read_word_alignment`).  None or True: the
        sibling ``<stem>.align`` if it exists.  False: none.  For musclemouth
        tracks without an alignment, the ``phoneme`` column's ``sil`` runs
        stand in for it.
    rest_from : {"trailing", "leading", "both"}
        Which silence holds the rest frames when an alignment is known.  The
        default is the trailing silence: on GRID s1 the lips were apart in the
        leading silence in 53 of 240 utterances (rest inner aperture
        > 1.5 mm, up to 9.7 mm; breath before speaking) but in 1 of 240 in the
        trailing silence.  If the chosen silence has fewer than
        :data:`~synth.fitting.rest.MIN_REST_FRAMES` valid frames the other one is used, then the
        first frames.
    onset_guard_s : float
        Leading-silence frames later than ``onset - onset_guard_s`` are not
        rest (:data:`~synth.fitting.rest.DEFAULT_ONSET_GUARD_S`, tuned on GRID s1).
    offset_guard_s : float
        Trailing-silence frames earlier than ``offset + offset_guard_s`` are
        not rest (:data:`~synth.fitting.rest.DEFAULT_OFFSET_GUARD_S`).

    Returns
    -------
    LipTrack

    Notes
    -----
    A fallback of the rest source (too few valid silent frames) is logged as a
    warning on the logger of :mod:`synth.fitting.rest`.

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
    check_rest_options(rest_from=rest_from, onset_guard_s=onset_guard_s, offset_guard_s=offset_guard_s)
    header, rows = _read_csv(path)
    fmt = _track_format(path, header, rows)
    base = _numeric_columns(path, header, rows, ["frame", "time_s"])
    frames, times_s = base[:, 0], base[:, 1]
    fps = _fps_from(frames, times_s, path)
    words = _resolve_alignment(path, align)
    read = _read_mm_track if fmt == "musclemouth_mm" else _read_px_track
    return read(path, header, rows, frames, times_s, fps, words,
                dict(rest_frames=rest_frames, rest_from=rest_from, onset_guard_s=onset_guard_s,
                     offset_guard_s=offset_guard_s))


def _track_format(path: Path, header: list[str], rows: list[list[str]]) -> str:
    """``"musclemouth_mm"`` or ``"grid_px"``, from the header."""
    if not rows:
        raise DataFileError(f"track {str(path)!r} has a header but no frame rows")
    for col in ("frame", "time_s"):
        if col not in header:
            raise DataFileError(f"track {str(path)!r} has no {col!r} column; header is {','.join(header)}")
    if all(c in header for c in _xy_columns(POINT_NAMES, "_mm")):
        return "musclemouth_mm"
    if all(c in header for c in _xy_columns(POINT_NAMES)):
        return "grid_px"
    raise DataFileError(
        f"track {str(path)!r}: header {','.join(header)!r} has neither <point>_x_mm/_y_mm nor <point>_x/_y "
        f"columns for all of {', '.join(POINT_NAMES)}"
    )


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

def _read_px_track(path, header, rows, frames, times_s, fps, words, rest_options) -> LipTrack:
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
    rest_idx, rest_source = choose_rest_frames(path, times_s, valid, words=words, **rest_options)
    stab, frame_maps, head_motion = stabilise(lip_px, head_px, valid=valid, rest_idx=rest_idx)
    points_mm, rest_mm, px_to_mm, rest_width_px = normalise(stab, frame_maps, valid=valid, rest_idx=rest_idx)
    return _lip_track(
        path, "grid_px", frames, times_s, fps, valid, rest_idx, rest_source,
        points_mm=points_mm,
        rest_mm=rest_mm,
        rest_width_px=rest_width_px,
        px_per_mm=rest_width_px / REST_WIDTH_MM,
        points_px=lip_px,
        head_px=head_px,
        head_motion=head_motion,
        px_to_mm=px_to_mm,
        words=words,
    )


def _read_mm_track(path, header, rows, frames, times_s, fps, words, rest_options) -> LipTrack:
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
        rest_words = words_from_phonemes(times_s, phonemes, fps=fps)
    rest_idx, rest_source = choose_rest_frames(path, times_s, valid, words=rest_words, **rest_options)
    rest_mm = np.median(points_mm[rest_idx], axis=0)
    rest_width_px = px_per_mm = None
    if points_px is not None:
        ok = valid & np.isfinite(points_px).all(axis=(1, 2))
        if ok.any():
            ratio = point_distance(points_px[ok], "corner_left", "corner_right") / width_mm(points_mm[ok])
            px_per_mm = float(np.median(ratio))
            rest_width_px = px_per_mm * REST_WIDTH_MM
    return _lip_track(
        path, "musclemouth_mm", frames, times_s, fps, valid, rest_idx, rest_source,
        points_mm=points_mm,
        rest_mm=rest_mm,
        rest_width_px=rest_width_px,
        px_per_mm=px_per_mm,
        points_px=points_px,
        words=words,
        phonemes=phonemes,
        controls=controls,
    )


def _lip_track(path: Path, fmt: str, frames: np.ndarray, times_s: np.ndarray, fps: float, valid: np.ndarray,
               rest_idx: np.ndarray, rest_source: str, **fields) -> LipTrack:
    """The :class:`LipTrack` of either format: the columns both share, and the format's ``fields``."""
    return LipTrack(
        source=str(path),
        format=fmt,
        times_s=times_s,
        valid=valid,
        fps=fps,
        frame_index=np.nan_to_num(frames, nan=-1).astype(int),
        rest_frames=rest_idx,
        rest_source=rest_source,
        **fields,
    )
