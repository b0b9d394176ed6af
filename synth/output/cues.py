"""Mouth cues for animation tools: Rhubarb Lip Sync's shapes, read from the model's geometry.

The cues are written in the file formats of Rhubarb Lip Sync (TSV, JSON, XML and
Moho/OpenToonz ``.dat`` switch data), so that plugins and scripts written for Rhubarb's output
(After Effects, Moho, OpenToonz, Godot/Unity importers...) take ours unchanged.  The shape of
each frame is read from the *model's geometry* (:func:`classify_shapes`), not looked up from
the phoneme label: what the mouth does in the video is what the cue says.  Runs of equal shapes
become cues (:func:`shape_cues`), written by :func:`write_cues`; :func:`export_cues` does all
three.

Rhubarb's shapes (its README's descriptions)
--------------------------------------------
A closed mouth with slight pressure (P B M); B slightly open, clenched teeth (most consonants,
EE); C open (EH, AE); D wide open (AA); E slightly rounded (AO, ER); F puckered (UW, OW, W);
G upper teeth on the lower lip (F, V); H tongue raised behind the upper teeth (long L); X idle,
lips closed and relaxed.  G, H and X are Rhubarb's optional *extended* shapes; like Rhubarb's
default (``--extendedShapes GHX``) all three are used.

The classification rule (:func:`classify_shapes`)
-------------------------------------------------
Measured per frame in model millimetres (origin at the rest mouth centre, y up), in this order,
the first rule that holds decides:

1. **Contact**: the inner aperture (``upper_inner`` y minus ``lower_inner`` y, signed: a
   tracked or penalty-contact posture may overlap slightly) is at most :data:`CONTACT_MM` (0.3 mm).  Then **X** if every
   one of the seven points is within :data:`REST_TOLERANCE_MM` (1 mm) of its rest position,
   else **A**: a bilabial closure moves the corners in (2.1 mm for P/B/M), a relaxed mouth does
   not move at all.
2. **G** (labiodental): the lower lip edge is within :data:`LABIODENTAL_TOLERANCE_MM` (1 mm) of
   the upper incisor edge (:data:`synth.display.interior.UPPER_INCISOR_EDGE_MM`, fixed to the skull), the
   upper lip is lifted at least :data:`UPPER_LIP_LIFT_MM` (0.5 mm) above its rest height, so the
   upper teeth show resting on the lower lip, and the mouth is not puckered (rule 4's F).
3. **D**: the aperture is at least :data:`WIDE_APERTURE_MM` (12.5 mm).
4. **Rounding** from the width *corrected for the jaw*: opening the jaw alone pulls the corners
   in by :data:`JAW_NARROWING_MM_PER_MM` per mm, so ``(width + 0.37 * jaw_mm) / rest width``
   measures what the lips themselves do.  Below :data:`PUCKER_RATIO` (0.835) -> **F**; below
   :data:`ROUNDED_RATIO` (0.95) -> **E**.
5. Otherwise by aperture: at least :data:`OPEN_APERTURE_MM` (6 mm) -> **C**, else **B**.
6. **H** cannot be seen from the lips (it is the tongue).  It is the one shape that uses the
   phoneme label, and only as a tie-breaker: a frame the geometry calls B or C while the
   phoneme heard is L becomes H.  (Rhubarb keeps H for *long* L; a one-frame H between two
   equal shapes is removed by the flicker rule below.)

Cues (:func:`shape_cues`): each frame's shape holds from its instant ``k / fps`` to the next
frame's; equal neighbours merge.  A run shorter than ``min_cue_s`` (0.05 s) whose two
neighbours have one same shape is absorbed into them (``B C B`` -> ``B B B``): such a flash
is the aperture hovering at a threshold, not a mouth movement.  In-betweens (``B C D``) are
kept, as Rhubarb emits them (its README's example has a 40 ms C), and the two contact shapes,
A and G, are never removed: a missing lip closure or labiodental is the most visible lip-sync
fault, and at 30 fps a short F or V reaches G for one frame only.
"""
from __future__ import annotations

import json
import logging
import math
import os
from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import escape, quoteattr

import numpy as np

from ..core.errors import InputError
from ..core.fileio import write_text_atomic
from ..core.landmarks import CHIN, CORNER_LEFT, CORNER_RIGHT, LOWER_INNER, POINT_NAMES, UPPER_INNER, Y
from ..display.interior import UPPER_INCISOR_EDGE_MM
from .checks import frame_points, positive

log = logging.getLogger(__name__)

# ---- shapes and formats ----------------------------------------------------------------------
#: Rhubarb's mouth shapes: the six basic ones and the extended G, H, X.
SHAPES = ("A", "B", "C", "D", "E", "F", "G", "H", "X")
#: Rhubarb's ``--datUsePrestonBlair`` names, for Moho switch layers drawn with them and for
#: OpenToonz, which only knows these.
PRESTON_BLAIR = {"A": "MBP", "B": "etc", "C": "E", "D": "AI", "E": "O", "F": "U", "G": "FV", "H": "L", "X": "rest"}
#: Cue file extension -> format.
CUE_FORMATS = {".tsv": "tsv", ".json": "json", ".xml": "xml", ".dat": "dat"}
CUE_EXTENSIONS = tuple(CUE_FORMATS)

# ---- classification thresholds (model mm) ----------------------------------------------------
#: Lips in contact at or below this inner aperture: the closure threshold of the viseme tests
#: and GRID s1's rest noise (median 0.15 mm, 90th percentile 0.30 mm after the offset).
CONTACT_MM = 0.3
#: A closed mouth is X (idle) when every point is this close to rest: about three standard
#: deviations of GRID s1's rest-frame jitter (0.24/0.33 mm x/y), and half of the smallest
#: speech displacement of a closed posture (the corners move 2.1 mm in for P/B/M).
REST_TOLERANCE_MM = 1.0
#: The lower lip edge this close to the upper incisor edge touches the teeth (the viseme
#: tests' labiodental criterion; the hand-set F/V put it 0.22 mm above the edge).
LABIODENTAL_TOLERANCE_MM = 1.0
#: The upper lip lifted at least this much bares the upper teeth.  About 60 % of the hand-set F/V's
#: 0.79 mm lift; Y, whose lower lip is 0.86 mm from the edge too, lifts 0.01 mm and stays B.
UPPER_LIP_LIFT_MM = 0.5
#: Width lost per mm of jaw opening when the jaw alone opens (default model: 50.0 -> 45.2 mm
#: at 13 mm, AA's opening).  Linear through that point; it over-corrects small openings by at
#: most 0.8 mm (1.6 % of the width), inside the 5 % band between unrounded and rounded.
JAW_NARROWING_MM_PER_MM = 0.37
#: Jaw-corrected width ratio below which the lips are puckered (F) / rounded (E).  Hand-set
#: table: UW and W 0.81, OW 0.86, the other rounded postures 0.87-0.94 (AO 0.91), every
#: unrounded one 0.98 or more (AA 0.98).
PUCKER_RATIO = 0.835
ROUNDED_RATIO = 0.95
#: Inner apertures separating B (clenched, slightly open) from C (open) and C from D (wide).
#: Placed in the gaps of the hand-set table's equilibria: consonants reach at most 5.5 mm (K),
#: EY 6.4 mm and EH 7.7 mm are C, AE (12.0 mm, C in Rhubarb's table) below AA's 13.9 mm.
OPEN_APERTURE_MM = 6.0
WIDE_APERTURE_MM = 12.5
#: Shorter one-shape excursions between two equal shapes are flicker (see the module notes):
#: one frame at 24-30 fps, up to three at 60 fps.
MIN_CUE_S = 0.05
#: Shapes the flicker rule never removes: lip contact (A) and lower lip on the teeth (G).
CONTACT_SHAPES = frozenset("AG")
#: Cue times are written to the millisecond, truncated (Rhubarb truncates to centiseconds: its
#: analysis runs at 100 Hz).  Ours start on video frames, which at 30 fps fall between
#: centiseconds; truncated milliseconds keep each cue start within 1 ms at or before its frame,
#: so a reader that shows "the last cue started" at a frame's instant shows the right one.
TIME_DECIMALS = 3
_RESOLUTION_S = 10.0 ** -TIME_DECIMALS


# ==============================================================================================
# Mouth shapes from geometry
# ==============================================================================================
def shape_features(points_mm: np.ndarray, *, rest_points_mm: np.ndarray,
                   jaw_mm: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """The per-frame measures :func:`classify_shapes` decides on.

    Parameters
    ----------
    points_mm : ndarray, shape (F, 7, 2)
        The seven points per frame (:data:`~synth.core.landmarks.POINT_NAMES` order), model mm.
    rest_points_mm : ndarray, shape (7, 2)
        The same points at rest (``net.landmarks(net.rest_positions_mm)``).
    jaw_mm : ndarray, shape (F,), optional
        Jaw opening per frame.  Default: the chin's drop below its rest height (the chin rides
        on the jaw, so the two are equal in this model).

    Returns
    -------
    dict of str -> ndarray, shape (F,)
        ``aperture_mm`` (signed inner aperture), ``width_ratio`` (corner distance / rest),
        ``rounding_ratio`` (jaw-corrected width / rest), ``upper_lift_mm`` (``upper_inner``
        above its rest height), ``lip_to_teeth_mm`` (``lower_inner`` y minus the upper incisor
        edge), ``rest_distance_mm`` (largest point distance from rest), ``jaw_mm``.
    """
    p = frame_points(points_mm)
    rest = np.asarray(rest_points_mm, dtype=float)
    if rest.shape != (len(POINT_NAMES), 2) or not np.all(np.isfinite(rest)):
        raise InputError(f"rest_points_mm has shape {rest.shape} or is not finite; expected (7, 2) finite mm")
    rest_width = float(np.hypot(*(rest[CORNER_RIGHT] - rest[CORNER_LEFT])))
    if rest_width <= 0:
        raise InputError("rest_points_mm has coincident corners; expected a rest width > 0 mm")
    if jaw_mm is None:
        jaw = np.maximum(rest[CHIN, Y] - p[:, CHIN, Y], 0.0)
    else:
        jaw = np.asarray(jaw_mm, dtype=float)
        if jaw.shape != (p.shape[0],) or not np.all(np.isfinite(jaw)):
            raise InputError(f"jaw_mm has shape {jaw.shape} or is not finite; expected ({p.shape[0]},) finite mm")
    corner = p[:, CORNER_RIGHT] - p[:, CORNER_LEFT]
    width = np.hypot(corner[:, 0], corner[:, 1])
    return {
        "aperture_mm": p[:, UPPER_INNER, Y] - p[:, LOWER_INNER, Y],
        "width_ratio": width / rest_width,
        "rounding_ratio": (width + JAW_NARROWING_MM_PER_MM * np.maximum(jaw, 0.0)) / rest_width,
        "upper_lift_mm": p[:, UPPER_INNER, Y] - rest[UPPER_INNER, Y],
        "lip_to_teeth_mm": p[:, LOWER_INNER, Y] - UPPER_INCISOR_EDGE_MM,
        "rest_distance_mm": np.max(np.linalg.norm(p - rest[None], axis=2), axis=1),
        "jaw_mm": jaw,
    }


def classify_shapes(points_mm: np.ndarray, *, rest_points_mm: np.ndarray, jaw_mm: np.ndarray | None = None,
                    phonemes: list[str] | tuple[str, ...] | None = None) -> list[str]:
    """Rhubarb mouth shape of every frame, from the lip geometry (rule in the module notes).

    Parameters
    ----------
    points_mm : ndarray, shape (F, 7, 2)
        The seven points per frame, model mm.
    rest_points_mm : ndarray, shape (7, 2)
        The points at rest.
    jaw_mm : ndarray, shape (F,), optional
        Jaw opening per frame (default: the chin's drop from rest).
    phonemes : sequence of str, length F, optional
        The phoneme heard at each frame; used only to tell H (L) from B/C.  Without it no H is
        emitted.

    Returns
    -------
    list of str
        One of :data:`SHAPES` per frame.
    """
    f = shape_features(points_mm, rest_points_mm=rest_points_mm, jaw_mm=jaw_mm)
    n = f["aperture_mm"].size
    if phonemes is not None and len(phonemes) != n:
        raise InputError(f"phonemes has {len(phonemes)} entries for {n} frames; expected one per frame")
    ap, rnd = f["aperture_mm"], f["rounding_ratio"]
    contact = ap <= CONTACT_MM
    labiodental = (~contact & (np.abs(f["lip_to_teeth_mm"]) <= LABIODENTAL_TOLERANCE_MM)
                   & (f["upper_lift_mm"] >= UPPER_LIP_LIFT_MM) & (rnd >= PUCKER_RATIO))
    shapes = np.select(
        [contact & (f["rest_distance_mm"] <= REST_TOLERANCE_MM), contact, labiodental,
         ap >= WIDE_APERTURE_MM, rnd < PUCKER_RATIO, rnd < ROUNDED_RATIO, ap >= OPEN_APERTURE_MM],
        ["X", "A", "G", "D", "F", "E", "C"], default="B")
    out = [str(s) for s in shapes]
    if phonemes is not None:
        out = ["H" if s in ("B", "C") and ph == "L" else s for s, ph in zip(out, phonemes)]
    return out


# ==============================================================================================
# Cues
# ==============================================================================================
@dataclass(frozen=True)
class MouthCue:
    """One mouth shape held from ``start_s`` to ``end_s`` (seconds, ``start_s < end_s``)."""

    start_s: float
    end_s: float
    shape: str

    def __post_init__(self) -> None:
        if self.shape not in SHAPES:
            raise InputError(f"mouth shape {self.shape!r} is unknown; expected one of {', '.join(SHAPES)}")
        if not (math.isfinite(self.start_s) and math.isfinite(self.end_s)) or not 0 <= self.start_s < self.end_s:
            raise InputError(f"mouth cue {self.shape} has interval [{self.start_s}, {self.end_s}] s; "
                             "expected finite 0 <= start < end")


def shape_cues(shapes, *, fps: float, duration_s: float | None = None,
               min_cue_s: float = MIN_CUE_S) -> tuple[MouthCue, ...]:
    """Per-frame shapes -> cues: runs of one shape, with one-shape flicker removed.

    Parameters
    ----------
    shapes : sequence of str, length F
        Frame ``k``'s shape holds from ``k / fps`` to ``(k + 1) / fps``.
    fps : float
        Frame rate.
    duration_s : float, optional
        End of the last cue (the recording's length); default ``F / fps``.  Must not be before
        the last frame's start; a last frame starting less than 1 ms (the files' time
        resolution) before it is merged into the cue before.
    min_cue_s : float
        Runs shorter than this between two runs of one same shape are absorbed into them
        (never an A or G run: :data:`CONTACT_SHAPES`); 0 keeps every run.

    Returns
    -------
    tuple of MouthCue
        Contiguous cues from 0 to ``duration_s``, no two neighbours of the same shape.
    """
    shapes = list(shapes)
    fps = positive(fps, "fps")
    if not shapes:
        raise InputError("no frames to make cues from; expected at least one shape")
    bad = [s for s in shapes if s not in SHAPES]
    if bad:
        raise InputError(f"mouth shape {bad[0]!r} is unknown; expected one of {', '.join(SHAPES)}")
    n = len(shapes)
    end_s = n / fps if duration_s is None else float(duration_s)
    if not math.isfinite(end_s) or end_s < (n - 1) / fps - 1e-9 or end_s <= _RESOLUTION_S:
        raise InputError(f"duration_s {duration_s!r} ends before the last of {n} frames at {fps} fps starts "
                         f"({(n - 1) / fps:.6f} s); expected a later end")
    # A frame starting less than the files' time resolution before the end (audio a fraction of
    # a millisecond longer than a whole number of frames) cannot be written: it joins its
    # predecessor.
    while n > 1 and (n - 1) / fps > end_s - _RESOLUTION_S:
        n -= 1
    shapes = shapes[:n]
    if not math.isfinite(min_cue_s) or min_cue_s < 0:
        raise InputError(f"min_cue_s {min_cue_s!r} is not usable; expected seconds >= 0")
    runs: list[list] = []  # [shape, first frame, frame count]
    for k, s in enumerate(shapes):
        if runs and runs[-1][0] == s:
            runs[-1][2] += 1
            continue
        runs.append([s, k, 1])
        # A short excursion between two equal shapes is flicker: fold it into them.  Checking
        # after each new run (a stack) also folds flicker that a fold creates.
        while (len(runs) >= 3 and runs[-3][0] == runs[-1][0] and runs[-2][0] not in CONTACT_SHAPES
               and runs[-2][2] / fps < min_cue_s):
            a, _, c = runs[-3:]
            runs[-3:] = [[a[0], a[1], c[1] + c[2] - a[1]]]
    cues = []
    for i, (s, first, _) in enumerate(runs):
        start = first / fps
        end = runs[i + 1][1] / fps if i + 1 < len(runs) else end_s
        cues.append(MouthCue(start, end, s))
    return tuple(cues)


def _time_text(t_s: float, decimals: int = TIME_DECIMALS) -> str:
    # Truncate like Rhubarb; the 1e-6 of a unit absorbs float noise (3/30 is 0.09999...).
    scale = 10 ** decimals
    return f"{math.floor(t_s * scale + 1e-6) / scale:.{decimals}f}"


def _check_cues(cues, duration_s: float) -> tuple[MouthCue, ...]:
    cues = tuple(cues)
    if not cues:
        raise InputError("no mouth cues to write; expected at least one")
    for i, c in enumerate(cues):
        if not isinstance(c, MouthCue):
            raise InputError(f"mouth cue {i} is {c!r}; expected a MouthCue")
    if abs(cues[0].start_s) > 1e-9:
        raise InputError(f"the first mouth cue starts at {cues[0].start_s} s; expected 0 (Rhubarb files start there)")
    for i, (a, b) in enumerate(zip(cues, cues[1:]), 1):
        if abs(b.start_s - a.end_s) > 1e-6:
            raise InputError(f"mouth cue {i} starts at {b.start_s} s but cue {i - 1} ends at {a.end_s} s; "
                             "expected contiguous cues")
    if abs(cues[-1].end_s - duration_s) > 1e-6:
        raise InputError(f"the last mouth cue ends at {cues[-1].end_s} s; expected the duration, {duration_s} s")
    texts = [_time_text(c.start_s) for c in cues] + [_time_text(duration_s)]
    for i, (a, b) in enumerate(zip(texts, texts[1:])):
        if a == b:
            raise InputError(f"mouth cue {i} ({cues[i].shape}, {cues[i].start_s}-{cues[i].end_s} s) is shorter "
                             f"than the files' time resolution of {_RESOLUTION_S:g} s")
    return cues


def format_cues(cues, *, fmt: str, duration_s: float, fps: float | None = None, source_name: str = "",
                preston_blair: bool = False) -> str:
    """The text of a Rhubarb-format cue file.

    Parameters
    ----------
    cues : sequence of MouthCue
        Contiguous, from 0 to ``duration_s``.
    fmt : {"tsv", "json", "xml", "dat"}
        Rhubarb's ``--exportFormat``.  ``tsv``: ``time<TAB>shape`` lines, each shape holding
        until the next line, the last line the end of the recording with X.  ``json``/``xml``:
        ``metadata`` (``soundFile``, ``duration``) and ``mouthCues`` with ``start``, ``end`` and
        the shape.  ``dat``: Moho switch data, ``MohoSwitch1`` then ``frame shape`` lines with
        1-based frame numbers ``1 + floor(fps * start)`` (a cue falling on the frame already
        written is skipped), closed by X at the end's frame (one later if that frame is taken).
    duration_s : float
        Length of the recording.
    fps : float, optional
        Frame rate of the ``dat`` frame numbers (required for ``dat``).
    source_name : str
        The sound file named in the JSON/XML metadata.
    preston_blair : bool
        ``dat`` only: Preston Blair names (:data:`PRESTON_BLAIR`), as Rhubarb's
        ``--datUsePrestonBlair``; OpenToonz needs them.

    Returns
    -------
    str
        The file's text, LF line ends, ending in a newline.
    """
    if fmt not in CUE_FORMATS.values():
        raise InputError(f"cue format {fmt!r} is unknown; expected one of {', '.join(CUE_FORMATS.values())}")
    duration_s = positive(duration_s, "duration_s")
    cues = _check_cues(cues, duration_s)
    t = _time_text
    if fmt == "tsv":
        lines = [f"{t(c.start_s)}\t{c.shape}" for c in cues] + [f"{t(duration_s)}\tX"]
    elif fmt == "json":
        lines = ["{", '  "metadata": {', f'    "soundFile": {json.dumps(str(source_name))},',
                 f'    "duration": {t(duration_s)}', "  },", '  "mouthCues": [']
        for i, c in enumerate(cues):
            comma = "," if i + 1 < len(cues) else ""
            lines.append(f'    {{ "start": {t(c.start_s)}, "end": {t(c.end_s)}, "value": "{c.shape}" }}{comma}')
        lines += ["  ]", "}"]
    elif fmt == "xml":
        lines = ['<?xml version="1.0" encoding="utf-8"?>', "<rhubarbResult>", "  <metadata>",
                 f"    <soundFile>{escape(str(source_name))}</soundFile>",
                 f"    <duration>{t(duration_s)}</duration>", "  </metadata>", "  <mouthCues>"]
        lines += [f"    <mouthCue start={quoteattr(t(c.start_s))} end={quoteattr(t(c.end_s))}>{c.shape}</mouthCue>"
                  for c in cues]
        lines += ["  </mouthCues>", "</rhubarbResult>"]
    else:
        if fps is None:
            raise InputError("the .dat format needs a frame rate; expected fps")
        fps = positive(fps, "fps")
        name = PRESTON_BLAIR.get if preston_blair else str
        lines = ["MohoSwitch1"]
        last = 0
        for c in cues:
            frame = _dat_frame(c.start_s, fps)
            if frame == last:
                continue
            lines.append(f"{frame} {name(c.shape)}")
            last = frame
        end = _dat_frame(duration_s, fps)
        lines.append(f"{end + 1 if end == last else end} {name('X')}")
    return "\n".join(lines) + "\n"


def _dat_frame(t_s: float, fps: float) -> int:
    return 1 + int(math.floor(t_s * fps + 1e-6))


def write_cues(path: str | os.PathLike, cues, *, fps: float, duration_s: float, source_name: str = "",
               preston_blair: bool = False) -> Path:
    """Write mouth cues in the Rhubarb format the extension names, atomically.

    ``.tsv``, ``.json``, ``.xml``, ``.dat`` (:data:`CUE_FORMATS`); see :func:`format_cues`.
    ``fps`` gives the ``.dat`` frame numbers (the video's frame rate, so frame numbers are the
    video's frames, 1-based).  Returns the path.

    Raises
    ------
    InputError
        Unknown extension, or cues that do not cover 0 to ``duration_s``.
    OutputError
        The file cannot be written.
    """
    path = Path(path)
    fmt = CUE_FORMATS.get(path.suffix.lower())
    if fmt is None:
        raise InputError(f"cue file {str(path)!r} has extension {path.suffix or '(none)'!r}; "
                         f"expected one of {', '.join(CUE_EXTENSIONS)}")
    text = format_cues(cues, fmt=fmt, duration_s=duration_s, fps=fps, source_name=source_name,
                       preston_blair=preston_blair)
    write_text_atomic(path, text)
    log.info("wrote %d mouth cues to %s", len(tuple(cues)), path)
    return path


def export_cues(path: str | os.PathLike, *, points_mm: np.ndarray, rest_points_mm: np.ndarray, fps: float,
                duration_s: float, phonemes=None, source_name: str = "", preston_blair: bool = False) -> Path:
    """Classify every frame, make cues and write them: the ``--export-cues`` output in one call.

    Parameters are those of :func:`classify_shapes`, :func:`shape_cues` and :func:`write_cues`;
    ``points_mm`` (F, 7, 2) holds frame ``k`` at ``k / fps``.
    """
    shapes = classify_shapes(points_mm, rest_points_mm=rest_points_mm, phonemes=phonemes)
    cues = shape_cues(shapes, fps=fps, duration_s=duration_s)
    return write_cues(path, cues, fps=fps, duration_s=duration_s, source_name=source_name,
                      preston_blair=preston_blair)
