"""Exports for animation tools: Rhubarb Lip Sync mouth cues and MPEG-4/Oculus viseme weights.

Two products are made from a run's per-frame postures:

**Mouth cues** in the file formats of Rhubarb Lip Sync (TSV, JSON, XML and Moho/OpenToonz
``.dat`` switch data), so that plugins and scripts written for Rhubarb's output (After
Effects, Moho, OpenToonz, Godot/Unity importers...) take ours unchanged.  The shape of each
frame is read from the *model's geometry* (:func:`classify_shapes`), not looked up from the
phoneme label: what the mouth does in the video is what the cue says.  Runs of equal shapes
become cues (:func:`shape_cues`), written by :func:`write_cues`.

**Viseme weights**: per frame, 15 non-negative weights summing to 1 over the MPEG-4 / Oculus
classes ``sil, PP, FF, TH, DD, kk, CH, SS, nn, RR, aa, E, ih, oh, ou`` (:data:`VISEME_COLUMNS`),
for blendshape rigs (:func:`viseme_weights`, :func:`write_viseme_weights`).  They come from the
phoneme timeline through the model's dynamics: each frame's simulated posture is unmixed into
the target postures of the phonemes the dynamics are chasing.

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
   the upper incisor edge (:data:`synth.display.render.UPPER_INCISOR_EDGE_MM`, fixed to the skull), the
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

Viseme weights (:func:`viseme_weights`)
---------------------------------------
Each frame's simulated posture (the seven points' displacement from rest) is written as a
non-negative blend, summing to one, of the target postures (equilibria) of the schedule
segments the dynamics are still chasing, plus rest for ``sil``.  Each segment's weight goes to
its phoneme's class.  Why this and not the simpler choices:

* Decomposing onto the 14 class postures alone is not unique: the symmetric seven points
  carry about seven independent numbers, fewer than the classes, so a non-negative
  least-squares fit picks one of many equally good blends and can swap between them frame to
  frame.  Restricting the blend to the few segments being spoken makes it well posed, and
  using each segment's own target (not its class representative) makes a held AE weigh 1 on
  ``aa`` rather than blend AA with rest.
* Blending by timing alone (the linear superposition of one step response,
  :func:`superposition_weights`) ignores that the lips move faster than the jaw (P reaches
  half-way in 14 ms, AA in 32 ms) and the lip contact; unmixing the posture halves the misfit.
  The timing is kept as a weak prior that separates look-alike targets (T then S).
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
from scipy.optimize import lsq_linear
from scipy.special import lambertw

from ..core.controls import ControlSchedule
from ..model.equilibrium import equilibrium
from ..core.errors import InputError
from ..core.fileio import write_text_atomic
from ..core.landmarks import POINT_NAMES
from ..model.geometry import Network
from ..display.render import UPPER_INCISOR_EDGE_MM
from ..articulation.visemes import PHONEME_CLASS, VISEME_CLASSES, VisemeTable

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
VISEME_EXTENSIONS = (".csv",)
#: Columns of the viseme weights, in MPEG-4 / Oculus order.
VISEME_COLUMNS = tuple(VISEME_CLASSES)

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

# ---- viseme weight dynamics -------------------------------------------------------------------
#: Natural frequency of the critically damped response ``1 - exp(-w t) (1 + w t)`` fitted
#: (RMS error 0.013) to the default model's mean normalised step response from rest to the 14
#: class representatives (t50 26 ms, t90 66 ms, simulated with the implicit integrator).
RESPONSE_RAD_S = 64.0
#: How strongly the unmixing is pulled towards the linear superposition of that response (mm
#: of posture misfit per unit of weight).  Weak against postures of 5-20 mm, strong enough to
#: split two similar targets (T then S) by timing: at 1 mm the weights' largest frame-to-frame
#: change halves when the frame rate doubles from 120 to 240 fps (continuous); at 0.3 mm and
#: below it shrinks by only 15-35 % (the split jumps between the look-alikes).
PRIOR_WEIGHT_MM = 1.0
#: Weight of the sum-to-one row of the unmixing (fully constrained least squares); the result
#: is normalised exactly afterwards.
_SUM_ROW_WEIGHT = 100.0
#: The weight envelopes (:func:`_weight_envelopes`) use responses this much faster and slower
#: than :data:`RESPONSE_RAD_S`: 128 and 32 rad/s, around the fastest (P, t50 14 ms, about
#: 120 rad/s) and slowest (K, t50 32 ms, about 52 rad/s) class responses of the default model,
#: so they only cut what the model could not do.
_ENVELOPE_SPEEDUP = 2.0
#: Segments whose envelope is below this are left out of a frame's unmixing.
_CANDIDATE_MIN_BOUND = 1e-4
#: A segment that ended this long before a frame is left out of the frame's unmixing only when
#: its prior weight there is below this (:func:`_segment_reach_s`): negligible against the
#: 1e-9 to which the unmixing is reproduced (tests/test_exports.py).
_PRIOR_NEGLIGIBLE = 1e-12

_P = {name: i for i, name in enumerate(POINT_NAMES)}


# ==============================================================================================
# Mouth shapes from geometry
# ==============================================================================================
def _points(points_mm, what: str = "points_mm") -> np.ndarray:
    p = np.asarray(points_mm, dtype=float)
    if p.ndim != 3 or p.shape[1:] != (len(POINT_NAMES), 2) or p.shape[0] == 0:
        raise InputError(f"{what} has shape {p.shape}; expected (F, 7, 2) with F >= 1, points in POINT_NAMES order")
    if not np.all(np.isfinite(p)):
        raise InputError(f"{what} holds non-finite values; expected finite millimetres")
    return p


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
    p = _points(points_mm)
    rest = np.asarray(rest_points_mm, dtype=float)
    if rest.shape != (len(POINT_NAMES), 2) or not np.all(np.isfinite(rest)):
        raise InputError(f"rest_points_mm has shape {rest.shape} or is not finite; expected (7, 2) finite mm")
    rest_width = float(np.hypot(*(rest[_P["corner_right"]] - rest[_P["corner_left"]])))
    if rest_width <= 0:
        raise InputError("rest_points_mm has coincident corners; expected a rest width > 0 mm")
    if jaw_mm is None:
        jaw = np.maximum(rest[_P["chin"], 1] - p[:, _P["chin"], 1], 0.0)
    else:
        jaw = np.asarray(jaw_mm, dtype=float)
        if jaw.shape != (p.shape[0],) or not np.all(np.isfinite(jaw)):
            raise InputError(f"jaw_mm has shape {jaw.shape} or is not finite; expected ({p.shape[0]},) finite mm")
    corner = p[:, _P["corner_right"]] - p[:, _P["corner_left"]]
    width = np.hypot(corner[:, 0], corner[:, 1])
    return {
        "aperture_mm": p[:, _P["upper_inner"], 1] - p[:, _P["lower_inner"], 1],
        "width_ratio": width / rest_width,
        "rounding_ratio": (width + JAW_NARROWING_MM_PER_MM * np.maximum(jaw, 0.0)) / rest_width,
        "upper_lift_mm": p[:, _P["upper_inner"], 1] - rest[_P["upper_inner"], 1],
        "lip_to_teeth_mm": p[:, _P["lower_inner"], 1] - UPPER_INCISOR_EDGE_MM,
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
    fps = _positive(fps, "fps")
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


def _positive(value, what: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{what} {value!r} is not a number; expected a positive number") from exc
    if not math.isfinite(v) or v <= 0:
        raise InputError(f"{what} {value!r} is not usable; expected a positive finite number")
    return v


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
    duration_s = _positive(duration_s, "duration_s")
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
        fps = _positive(fps, "fps")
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


# ==============================================================================================
# MPEG-4 / Oculus viseme weights
# ==============================================================================================
def step_response(tau_s: np.ndarray, *, omega_rad_s: float = RESPONSE_RAD_S) -> np.ndarray:
    """Normalised step response ``1 - exp(-w t)(1 + w t)`` (0 for ``t <= 0``), same shape as ``tau_s``."""
    tau = np.maximum(np.asarray(tau_s, dtype=float), 0.0)
    wt = omega_rad_s * tau
    return 1.0 - np.exp(-wt) * (1.0 + wt)


def superposition_weights(schedule: ControlSchedule, times_s: np.ndarray, *,
                          omega_rad_s: float = RESPONSE_RAD_S) -> tuple[np.ndarray, np.ndarray]:
    """How much of each schedule segment's target a linear model would show at each time.

    With one step response ``g``, a model starting at rest at ``schedule.times_s[0]`` shows
    ``sum_i w_i T_i`` with ``w_i(t) = g(t - t_i) - g(t - t_{i+1})``: non-negative (``g`` is
    monotone: every mode of the network is at least critically damped), summing to one with
    the initial rest, continuous in time.

    Dense, for short schedules; :func:`viseme_weights` evaluates each frame's row over the
    segments near it only (:func:`_segment_reach_s`).

    Returns
    -------
    weights : ndarray, shape (F, n_segments)
    initial_rest : ndarray, shape (F,)
        The share of the rest posture the simulation starts from, ``1 - g(t - t_0)``.
    """
    times = np.asarray(times_s, dtype=float)
    starts, ends = _segment_bounds(schedule)
    W = _superposition(times, starts, ends, omega_rad_s=omega_rad_s)
    return W, 1.0 - step_response(times - starts[0], omega_rad_s=omega_rad_s)


def _segment_bounds(schedule: ControlSchedule) -> tuple[np.ndarray, np.ndarray]:
    """Start and end of every schedule segment, (n_segments,) each; the last ends at inf."""
    return schedule.times_s, np.append(schedule.times_s[1:], np.inf)


def _superposition(times_s: np.ndarray, starts: np.ndarray, ends: np.ndarray, *,
                   omega_rad_s: float) -> np.ndarray:
    """``g(t - start) - g(t - end)`` for these segments, (F, n) (:func:`superposition_weights`)."""
    t = np.asarray(times_s, float)[:, None]
    return (step_response(t - starts[None, :], omega_rad_s=omega_rad_s)
            - step_response(t - ends[None, :], omega_rad_s=omega_rad_s))


def _segment_reach_s(omega_rad_s: float) -> float:
    """How long after its end a segment can still matter to a frame's unmixing (s).

    A segment that ended ``tau`` ago has prior weight at most ``1 - g(tau) = exp(-w tau)(1 + w
    tau)``, and the prior weights of all the segments before it sum to at most that too (their
    weights telescope to ``g(t - t_0) - g(tau)``); its envelope is at most ``1 - g_slow(tau)``.
    So past the larger of the times where the first falls below :data:`_PRIOR_NEGLIGIBLE` and
    the second below :data:`_CANDIDATE_MIN_BOUND` (then it is no candidate), it changes
    nothing.  ``(1 + x) exp(-x) = eps`` solves as ``x = -1 - W_{-1}(-eps / e)`` (Lambert W):
    0.49 s at the default 64 rad/s.  Segments that start after the frame have weight 0.
    """
    def solve(eps: float, omega: float) -> float:
        return float(-1.0 - lambertw(-eps / math.e, -1).real) / omega

    return max(solve(_PRIOR_NEGLIGIBLE, omega_rad_s),
               solve(_CANDIDATE_MIN_BOUND, omega_rad_s / _ENVELOPE_SPEEDUP))


def viseme_weights(net: Network, schedule: ControlSchedule, *, times_s: np.ndarray,
                   points_mm: np.ndarray | None = None, table: VisemeTable | None = None,
                   prior_weight_mm: float = PRIOR_WEIGHT_MM, omega_rad_s: float = RESPONSE_RAD_S,
                   integrator: str = "implicit") -> np.ndarray:
    """MPEG-4 / Oculus viseme weights of every frame, from the schedule through the dynamics.

    Each frame's simulated posture (seven points, displacement from rest: 14 numbers) is
    unmixed into the *target postures* (equilibria) of the schedule segments the dynamics are
    still chasing, plus rest (``sil``): non-negative weights summing to one (fully constrained
    least squares, :func:`scipy.optimize.lsq_linear` with a sum-to-one row), pulled by
    ``prior_weight_mm`` towards :func:`superposition_weights` and each segment's weight capped
    by an envelope of faster and slower responses (:func:`_weight_envelopes`), so segments
    enter and leave without jumps.  The timing prior decides between targets that look alike,
    the posture decides how far each has got (it halves the median misfit of the timing alone:
    0.27 against 0.54 mm on a sentence of class representatives).  A
    segment's weight goes to its phoneme's class (:data:`~synth.articulation.visemes.PHONEME_CLASS`); a
    phoneme without one (HH, which takes the next vowel's vector) goes to the class of a
    neighbouring segment with the same vector, else to the class whose representative
    (first-listed phoneme in ``table``) has the nearest target.

    Parameters
    ----------
    net : Network
    schedule : ControlSchedule
        The control schedule (``schedule_from_timeline``) that drove the simulation; its labels
        are the phonemes.
    times_s : ndarray, shape (F,)
        Frame instants, non-decreasing.
    points_mm : ndarray, shape (F, 7, 2), optional
        The simulated seven points at ``times_s``; default: simulated here.
    table : VisemeTable, optional
        For class representatives (HH only); default: the packaged table, loaded if needed.
    prior_weight_mm, omega_rad_s : float
        See :data:`PRIOR_WEIGHT_MM`, :data:`RESPONSE_RAD_S`.
    integrator : str
        For the simulation when ``points_mm`` is not given.

    Returns
    -------
    ndarray, shape (F, 15)
        Columns :data:`VISEME_COLUMNS`; every row in [0, 1] summing to 1.
    """
    times = np.asarray(times_s, dtype=float)
    if times.ndim != 1 or times.size == 0 or not np.all(np.isfinite(times)) or np.any(np.diff(times) < 0):
        raise InputError(f"times_s has shape {times.shape} or is not finite and non-decreasing; "
                         "expected (F,) frame instants in order")
    if tuple(schedule.names) != tuple(net.controls.names):
        raise InputError(f"schedule controls {schedule.names} do not match the model's {net.controls.names}")
    prior_weight_mm = _positive(prior_weight_mm, "prior_weight_mm")
    omega_rad_s = _positive(omega_rad_s, "omega_rad_s")
    rest = net.landmarks(net.rest_positions_mm)
    if points_mm is None:
        from ..model.dynamics import simulate  # only when asked to simulate
        points = net.landmarks(simulate(net, schedule, times, integrator=integrator).positions_mm)
    else:
        points = _points(points_mm)
        if points.shape[0] != times.size:
            raise InputError(f"points_mm has {points.shape[0]} frames for {times.size} times; expected one per time")
    x = (points - rest[None]).reshape(times.size, -1)

    targets = _segment_targets(net, schedule, rest)
    classes = _segment_classes(net, schedule, targets, table, rest)
    col = {c: j for j, c in enumerate(VISEME_COLUMNS)}
    is_rest = np.array([c == "sil" for c in classes])
    starts, ends = _segment_bounds(schedule)
    initial_rest = 1.0 - step_response(times - starts[0], omega_rad_s=omega_rad_s)
    # each frame sees the segments from _segment_reach_s before it up to its instant: the
    # dense (frames x segments) prior and envelopes of a 5-minute text took gigabytes
    first = np.searchsorted(ends, times - _segment_reach_s(omega_rad_s), side="right")
    last = np.searchsorted(starts, times, side="right")
    out = np.zeros((times.size, len(VISEME_COLUMNS)))
    m = x.shape[1]
    for k in range(times.size):
        seg = slice(first[k], last[k])
        tk = times[k: k + 1]
        prior = _superposition(tk, starts[seg], ends[seg], omega_rad_s=omega_rad_s)[0]
        upper = _weight_envelopes(tk, starts[seg], ends[seg], omega_rad_s=omega_rad_s)[0]
        near = np.flatnonzero((upper > _CANDIDATE_MIN_BOUND) & ~is_rest[seg])
        cand = first[k] + near
        n = cand.size
        rest_prior = initial_rest[k] + prior[is_rest[seg]].sum()
        # columns: the candidates' targets, then rest (zero displacement); rows: the posture,
        # the pull towards the prior, the sum-to-one row
        A = np.zeros((m + n + 2, n + 1))
        A[:m, :n] = targets[cand].T
        A[m: m + n + 1, :] = prior_weight_mm * np.eye(n + 1)
        A[-1, :] = _SUM_ROW_WEIGHT
        b = np.concatenate([x[k], prior_weight_mm * np.append(prior[near], rest_prior), [_SUM_ROW_WEIGHT]])
        w = lsq_linear(A, b, bounds=(np.zeros(n + 1), np.append(upper[near], 1.0)), method="bvls").x
        w = np.maximum(w, 0.0)
        total = w.sum()
        if total <= 0:  # cannot happen with the sum row; keep the promise of rows summing to 1
            w, total = np.append(np.zeros(n), 1.0), 1.0
        w /= total
        for i, wi in zip(cand, w[:n]):
            out[k, col[classes[i]]] += wi
        out[k, col["sil"]] += w[n]
    return np.clip(out, 0.0, 1.0)


def _weight_envelopes(times_s: np.ndarray, starts: np.ndarray, ends: np.ndarray, *,
                      omega_rad_s: float) -> np.ndarray:
    """Largest weight each of these segments may take at each time, (F, n).

    ``min(g_fast(t - t_i), 1 - g_slow(t - t_{i+1}))``: a target cannot show faster than the
    fast response brings it in, nor linger longer than the slow one lets its successor take
    over.  Both are continuous and 0 at the ends, so a segment enters and leaves the unmixing
    without a jump.
    """
    t = np.asarray(times_s, float)[:, None]
    rise = step_response(t - starts[None, :], omega_rad_s=_ENVELOPE_SPEEDUP * omega_rad_s)
    fall = 1.0 - step_response(np.where(np.isfinite(ends[None, :]), t - ends[None, :], -1.0),
                               omega_rad_s=omega_rad_s / _ENVELOPE_SPEEDUP)
    return np.minimum(rise, fall)


def _segment_targets(net: Network, schedule: ControlSchedule, rest: np.ndarray) -> np.ndarray:
    """Equilibrium displacement of the seven points for every segment, (n_segments, 14)."""
    cache: dict[bytes, np.ndarray] = {}
    out = np.empty((schedule.values.shape[0], 2 * len(POINT_NAMES)))
    for i, u in enumerate(schedule.values):
        key = np.ascontiguousarray(u).tobytes()
        if key not in cache:
            # a cue's class target: an unconverged posture (logged with its vector) can at worst
            # change one cue's class, so it warns rather than fails the export
            cache[key] = (net.landmarks(equilibrium(net, u, strict=False)) - rest).ravel()
        out[i] = cache[key]
    return out


def _segment_classes(net: Network, schedule: ControlSchedule, targets: np.ndarray,
                     table: VisemeTable | None, rest: np.ndarray) -> list[str]:
    labels = schedule.labels
    classes: list[str | None] = [PHONEME_CLASS.get(lab) for lab in labels]
    reps = None
    for i, c in enumerate(classes):
        if c is not None:
            continue
        for j in (i + 1, i - 1):  # HH carries the next vowel's vector
            if 0 <= j < len(labels) and PHONEME_CLASS.get(labels[j]) and np.array_equal(
                    schedule.values[j], schedule.values[i]):
                classes[i] = PHONEME_CLASS[labels[j]]
                break
        if classes[i] is None:
            if reps is None:
                reps = _class_representatives(net, table, rest)
            names = list(reps)
            dist = [float(np.linalg.norm(reps[n] - targets[i])) for n in names]
            classes[i] = names[int(np.argmin(dist))]
    return classes  # type: ignore[return-value]


def _class_representatives(net: Network, table: VisemeTable | None, rest: np.ndarray) -> dict[str, np.ndarray]:
    if table is None:
        from ..articulation.visemes import load_visemes
        table = load_visemes(net.controls)
    return {c: (net.landmarks(equilibrium(net, table.vector(members[0]), strict=False)) - rest).ravel()
            for c, members in VISEME_CLASSES.items()}


def write_viseme_weights(path: str | os.PathLike, times_s: np.ndarray, weights: np.ndarray) -> Path:
    """Write viseme weights as CSV ``frame,time_s,sil,PP,...,ou``, atomically.

    Parameters
    ----------
    path : str or os.PathLike
        A ``.csv`` file.
    times_s : ndarray, shape (F,)
        Frame instants; ``frame`` is the 0-based row index.
    weights : ndarray, shape (F, 15)
        Columns :data:`VISEME_COLUMNS`.
    """
    path = Path(path)
    if path.suffix.lower() not in VISEME_EXTENSIONS:
        raise InputError(f"viseme file {str(path)!r} has extension {path.suffix or '(none)'!r}; expected .csv")
    times = np.asarray(times_s, dtype=float)
    w = np.asarray(weights, dtype=float)
    if times.ndim != 1 or w.shape != (times.size, len(VISEME_COLUMNS)):
        raise InputError(f"viseme weights have shape {w.shape} for times {times.shape}; "
                         f"expected (F, {len(VISEME_COLUMNS)}) and (F,)")
    if not (np.all(np.isfinite(w)) and np.all(np.isfinite(times))):
        raise InputError("viseme weights or times are not finite; expected finite numbers")
    lines = [",".join(("frame", "time_s") + VISEME_COLUMNS)]
    lines += [f"{k},{t:.6f}," + ",".join(f"{v:.6f}" for v in row) for k, (t, row) in enumerate(zip(times, w))]
    write_text_atomic(path, "\n".join(lines) + "\n")
    return path


def export_visemes(path: str | os.PathLike, net: Network, schedule: ControlSchedule, *, times_s: np.ndarray,
                   points_mm: np.ndarray, table: VisemeTable | None = None) -> Path:
    """:func:`viseme_weights` then :func:`write_viseme_weights`: the ``--export-visemes`` output."""
    weights = viseme_weights(net, schedule, times_s=times_s, points_mm=points_mm, table=table)
    return write_viseme_weights(path, times_s, weights)
