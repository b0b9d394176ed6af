"""The posture track: one row per video frame, written as CSV or JSON.

Columns (CSV; the JSON track holds the same values per frame):

``frame``
    0-based video frame index.
``time_s``
    ``frame / fps``: the instant the posture is sampled at (and shown from).
``phoneme``
    The phoneme heard at that instant: upper-case ARPAbet without stress, or ``sil``.
``<point>_x_mm, <point>_y_mm, <point>_x_px, <point>_y_px``
    For each of the seven points (``corner_left, corner_right, upper_outer, lower_outer,
    upper_inner, lower_inner, chin``; "left" is the image side): model millimetres (origin at
    the rest mouth centre, y up) and output-video pixels (origin top-left, y down).
``u_<control>``
    The input vector in force: what drives the model at that instant, the expression added and
    the bounds and joint limit applied.  One column per speech control (a left/right pair driven
    together has one column named after the muscle, e.g. ``u_risorius``); ``u_jaw_mm`` is the
    jaw opening in mm.  Empty (JSON ``"controls": null``) for the keyframe model, whose
    postures are interpolated equilibria that no input vector drives.

JSON schema::

    {"format": "musclemouth-track", "version": 1, "fps": 30.0, "units": {...},
     "point_names": [...], "control_names": [...], "contour_names": [...],
     "frames": [{"frame": 0, "time_s": 0.0, "phoneme": "sil",
                 "points_mm": {"corner_left": [x, y], ...},
                 "points_px": {"corner_left": [x, y], ...},
                 "controls": {"risorius": 0.0, ..., "jaw_mm": 0.0},
                 "contour_mm": {"upper_inner": [[x, y], ...], "upper_outer": [...],
                                "lower_inner": [...], "lower_outer": [...]}}, ...]}

``contour_mm`` holds every inner and outer orbicularis node, corner to corner, for callers
that drive a 3-D rig.  The track is built from the very states that were rendered.
"""
from __future__ import annotations

import csv
import io
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import TextIO

import numpy as np

from ..core.errors import InputError, OutputError
from ..core.landmarks import POINT_NAMES, X, Y
from ..core.fileio import atomic_output

CONTOUR_ROWS = ("upper_inner", "upper_outer", "lower_inner", "lower_outer")
TRACK_EXTENSIONS = (".csv", ".json")


@dataclass
class TrackRecorder:
    """Accumulates per-frame track rows (a few hundred bytes per frame) while rendering.

    Parameters
    ----------
    fps : float
    control_names : tuple of str
    with_contour : bool
        Also keep the full lip contour per frame (for the JSON track).
    """

    fps: float
    control_names: tuple[str, ...]
    with_contour: bool = True
    frames: list = field(default_factory=list)
    times: list = field(default_factory=list)
    phonemes: list = field(default_factory=list)
    points_mm: list = field(default_factory=list)
    points_px: list = field(default_factory=list)
    controls: list = field(default_factory=list)
    contours: list = field(default_factory=list)

    def add(self, *, frame: int, time_s: float, phoneme: str, points_mm: np.ndarray, points_px: np.ndarray,
            controls: np.ndarray | None, contour_mm: dict | None = None) -> None:
        self.frames.append(int(frame))
        self.times.append(float(time_s))
        self.phonemes.append(phoneme)
        self.points_mm.append(np.asarray(points_mm, float).copy())
        self.points_px.append(np.asarray(points_px, float).copy())
        self.controls.append(None if controls is None else np.asarray(controls, float).copy())
        if self.with_contour and contour_mm is not None:
            self.contours.append({k: np.asarray(v, float).copy() for k, v in contour_mm.items()})

    def __len__(self) -> int:
        return len(self.frames)

    # -- writers ------------------------------------------------------------------------
    def header(self) -> list[str]:
        cols = ["frame", "time_s", "phoneme"]
        for p in POINT_NAMES:
            cols += [f"{p}_x_mm", f"{p}_y_mm", f"{p}_x_px", f"{p}_y_px"]
        cols += [f"u_{c}" for c in self.control_names]
        return cols

    def to_csv(self) -> str:
        buf = io.StringIO()
        self._write_csv(buf)
        return buf.getvalue()

    def to_json(self) -> str:
        buf = io.StringIO()
        self._write_json(buf)
        return buf.getvalue()

    # The writers stream one frame at a time: the whole JSON document as Python objects took
    # 28 KB a frame (1 GB for 20 minutes at 30 fps), against the 2 KB a frame held here.
    def _write_csv(self, fh: TextIO) -> None:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(self.header())
        for i in range(len(self.frames)):
            row = [self.frames[i], f"{self.times[i]:.6f}", self.phonemes[i]]
            mm, px = self.points_mm[i], self.points_px[i]
            for k in range(len(POINT_NAMES)):
                row += [f"{mm[k, X]:.6f}", f"{mm[k, Y]:.6f}", f"{px[k, X]:.4f}", f"{px[k, Y]:.4f}"]
            u = self.controls[i]
            row += [""] * len(self.control_names) if u is None else [f"{x:.6f}" for x in u]
            w.writerow(row)

    def _frame_entry(self, i: int) -> dict:
        entry = {
            "frame": self.frames[i], "time_s": round(self.times[i], 6), "phoneme": self.phonemes[i],
            "points_mm": {p: [round(float(v), 6) for v in self.points_mm[i][k]] for k, p in enumerate(POINT_NAMES)},
            "points_px": {p: [round(float(v), 4) for v in self.points_px[i][k]] for k, p in enumerate(POINT_NAMES)},
            "controls": (None if self.controls[i] is None else
                         {c: round(float(v), 6) for c, v in zip(self.control_names, self.controls[i])}),
        }
        if self.contours:
            entry["contour_mm"] = {k: np.round(v, 6).tolist() for k, v in self.contours[i].items()}
        return entry

    def _write_json(self, fh: TextIO) -> None:
        """The text of ``json.dumps(document, indent=1)``, written a frame at a time."""
        doc = {
            "format": "musclemouth-track", "version": 1, "fps": float(self.fps),
            "units": {"points_mm": "model millimetres, origin at the rest mouth centre, y up",
                      "points_px": "output video pixels, origin top-left, y down", "time_s": "seconds",
                      "controls": "muscle contractions in [0, 1]; jaw_mm in millimetres"},
            "point_names": list(POINT_NAMES), "control_names": list(self.control_names),
            "contour_names": list(CONTOUR_ROWS) if self.contours else [],
            "frames": [],
        }
        head = json.dumps(doc, indent=1)
        if not self.frames:
            fh.write(head)
            return
        # the frames list is the document's last entry, at depth 1: its items indent by 2
        empty = "[]\n}"
        fh.write(head[: -len(empty)] + "[")
        for i in range(len(self.frames)):
            item = json.dumps(self._frame_entry(i), indent=1).replace("\n", "\n  ")
            fh.write(("\n  " if i == 0 else ",\n  ") + item)
        fh.write("\n ]\n}")

    def write(self, path: str | Path) -> Path:
        """Write CSV or JSON by the file's extension, atomically."""
        path = Path(path)
        ext = path.suffix.lower()
        if ext not in TRACK_EXTENSIONS:
            raise InputError(f"track file {str(path)!r} has extension {ext!r}; expected .csv or .json")
        with atomic_output(path) as tmp:
            try:
                with open(tmp, "w", encoding="utf-8", newline="\n") as fh:
                    (self._write_csv if ext == ".csv" else self._write_json)(fh)
            except OSError as exc:
                raise OutputError(f"cannot write {str(path)!r}: {exc.strerror or exc}") from exc
        return path
