"""Visemes: one stored input vector per phoneme, and the control schedule built from them.

The table lives in the top-level ``visemes/`` folder (package ``synth.visemes_data``) and is
read through :func:`load_visemes`, which checks every phoneme and control against the muscle
model.  :func:`schedule_from_timeline` switches to each phoneme's vector at its onset; the
dynamics' inertia then does the coarticulation (the design card's model).
"""
from __future__ import annotations

import logging
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..core.controls import ControlSchedule, ControlSpace
from ..core.data import VISEME_PACKAGE, Checker, load_yaml, resource_path
from ..core.errors import DataFileError, InputError
from ..core.timeline import ARPABET, SILENCE, VOWELS, Timeline

#: MPEG-4 / Oculus viseme classes (sil plus 14), with their ARPAbet members.  HH has no
#: class: it takes the next vowel's shape.
VISEME_CLASSES: dict[str, tuple[str, ...]] = {
    "sil": ("sil",),
    "PP": ("P", "B", "M"),
    "FF": ("F", "V"),
    "TH": ("TH", "DH"),
    "DD": ("T", "D"),
    "kk": ("K", "G", "NG"),
    "CH": ("CH", "JH", "SH", "ZH"),
    "SS": ("S", "Z"),
    "nn": ("N", "L"),
    "RR": ("R", "ER"),
    "aa": ("AA", "AE", "AH", "AY", "AW"),
    "E": ("EH", "EY"),
    "ih": ("IH", "IY", "Y"),
    "oh": ("AO", "OW", "OY"),
    "ou": ("UW", "UH", "W"),
}
PHONEME_CLASS = {p: c for c, members in VISEME_CLASSES.items() for p in members}
PHONEMES = ARPABET + (SILENCE,)

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class VisemeTable:
    """Named input vectors.

    Attributes
    ----------
    names : tuple of str
        Control names (matching the model's :class:`ControlSpace`).
    vectors : dict of str -> ndarray, shape (n_controls,)
        One vector per phoneme of :data:`PHONEMES`.
    meta : dict of str -> dict
        Per-phoneme provenance (``source``, and for fitted tables ``tokens``, ``residual_mm``).
    boundary_shifts_s : dict of (str, str) -> float
        Where the lips' phone boundary lies after the acoustic one (seconds, negative: before),
        per (left phone's class, right phone's class) (:mod:`synth.articulation.boundaries`); empty for a
        table without articulatory timing.
    segments : int or None
        The orbicularis resolution (segments per band) the vectors were fitted at: the table's
        ``segments``, else the model file's default as given to :func:`load_visemes`; None if
        neither is known.
    """

    names: tuple[str, ...]
    vectors: dict = field(repr=False)
    meta: dict = field(default_factory=dict, repr=False)
    source: str = ""
    boundary_shifts_s: dict = field(default_factory=dict, repr=False)
    segments: int | None = None

    def vector(self, phoneme: str) -> np.ndarray:
        try:
            return self.vectors[phoneme]
        except KeyError:
            raise DataFileError(f"viseme table {self.source} has no vector for phoneme {phoneme!r}") from None


def load_visemes(controls: ControlSpace, path: str | Path | None = None, *, segments: int | None = None,
                 model_segments: int | None = None) -> VisemeTable:
    """Read and validate a viseme YAML against a model's controls (default: packaged table).

    Parameters
    ----------
    controls : ControlSpace
        The model's controls; every vector is checked against their names and bounds.
    path : path, optional
        The table (default: the packaged ``visemes/visemes.yaml``).
    segments : int, optional
        The resolution (orbicularis segments per band) the table is to drive.  A table fitted
        at another resolution is allowed (the mechanics do not depend on it, docs/model.md,
        Resolution); the mismatch is logged at INFO.
    model_segments : int, optional
        The model file's default resolution (:attr:`synth.model.spec.ModelSpec.segments`),
        taken as the fitting resolution of a table without ``segments``.

    Returns
    -------
    VisemeTable
        With :attr:`VisemeTable.segments` the fitting resolution (None if neither the table
        nor ``model_segments`` gives it).

    Raises
    ------
    DataFileError
        A key missing, unknown or out of range (``segments``: an even integer from 2 to 64).
    """
    res = path if path is not None else resource_path(VISEME_PACKAGE, "visemes.yaml")
    doc = load_yaml(res, source=str(path) if path is not None else "visemes/visemes.yaml")
    c = Checker(doc)
    c.mapping((), allowed=("format", "version", "generated_by", "generated_on", "segments", "visemes", "notes",
                           "split", "alignments", "fit", "boundary_shifts"))
    if c.get(("format",), default=None) != "musclemouth-visemes":
        raise doc.error(("format",), "expected format: musclemouth-visemes")
    fitted_at = _fitting_segments(doc, c, model_segments)
    if segments is not None and fitted_at is not None and segments != fitted_at:
        log.info("viseme table %s was fitted at %d segments; driving %d", doc.source, fitted_at, segments)
    entries = c.mapping(("visemes",))
    vectors, meta = {}, {}
    for ph, entry in entries.items():
        if ph not in PHONEMES:
            raise doc.error(("visemes", ph), f"unknown phoneme {ph!r}; expected ARPAbet without stress or 'sil'")
        c.mapping(("visemes", ph), allowed=("source", "u", "tokens", "residual_mm", "token_spread_mm",
                                                         "class"))
        values = c.mapping(("visemes", ph, "u"), default={})
        u = controls.rest()
        for name in values:
            if name not in controls.names:
                raise doc.error(("visemes", ph, "u", name),
                                f"unknown control {name!r}; expected one of {', '.join(controls.names)}")
            i = controls.index(name)
            u[i] = c.number(("visemes", ph, "u", name), lo=controls.lower[i], hi=controls.upper[i])
        u.setflags(write=False)
        vectors[ph] = u
        meta[ph] = {k: v for k, v in entry.items() if k != "u"}
        meta[ph].setdefault("source", "unspecified")
    missing = [p for p in PHONEMES if p not in vectors]
    if missing:
        raise doc.error(("visemes",), f"missing phonemes {', '.join(missing)}; every ARPAbet phoneme and sil is required")
    return VisemeTable(names=tuple(controls.names), vectors=vectors, meta=meta, source=doc.source,
                       boundary_shifts_s=_boundary_shifts(doc, c), segments=fitted_at)


def _fitting_segments(doc, c: Checker, model_segments: int | None) -> int | None:
    """The table's ``segments`` (an even integer from 2 to 64), else ``model_segments``."""
    if c.get(("segments",), default=None) is None:
        return model_segments
    n = c.number(("segments",), lo=2, hi=64, integer=True)
    if n % 2:
        raise doc.error(("segments",), f"segments = {n}; expected an even number (a node sits on the midline)")
    return int(n)


#: The classes a boundary shift may name (synth.articulation.boundaries.boundary_class).
BOUNDARY_CLASSES = tuple(VISEME_CLASSES) + tuple(p for p in PHONEMES if p not in PHONEME_CLASS)
#: Shifts beyond a quarter second are not articulation but a broken alignment.
MAX_BOUNDARY_SHIFT_S = 0.25


def _boundary_shifts(doc, c: Checker) -> dict:
    """``boundary_shifts: {method: ..., model_correction: ..., pairs: {"LEFT RIGHT": {shift_s: S,
    tokens: N, model_correction_s: C}}}`` (``model_correction*`` optional: provenance only)."""
    if c.get(("boundary_shifts",), default=None) is None:
        return {}
    c.mapping(("boundary_shifts",), allowed=("method", "model_correction", "pairs"))
    out = {}
    for key in c.mapping(("boundary_shifts", "pairs")):
        where = ("boundary_shifts", "pairs", key)
        sides = str(key).split()
        if len(sides) != 2 or any(s not in BOUNDARY_CLASSES for s in sides):
            raise doc.error(where, f"boundary {key!r}; expected 'LEFT RIGHT', two of {', '.join(BOUNDARY_CLASSES)}")
        c.mapping(where, allowed=("shift_s", "tokens", "model_correction_s"))
        out[tuple(sides)] = c.number(where + ("shift_s",), lo=-MAX_BOUNDARY_SHIFT_S, hi=MAX_BOUNDARY_SHIFT_S)
        c.number(where + ("tokens",), lo=1, integer=True, default=1)
        c.number(where + ("model_correction_s",), lo=-2 * MAX_BOUNDARY_SHIFT_S, hi=2 * MAX_BOUNDARY_SHIFT_S, default=0.0)
    return out


def phone_vectors(timeline: Timeline, table: VisemeTable) -> np.ndarray:
    """Target vector of every phone (n_phones, n_controls); HH takes the next vowel's vector."""
    phones = timeline.phones
    out = np.array([table.vector(p.phoneme) for p in phones])
    for i, p in enumerate(phones):
        if p.phoneme == "HH" and i + 1 < len(phones) and phones[i + 1].phoneme in VOWELS:
            out[i] = table.vector(phones[i + 1].phoneme)
    return out


def schedule_from_timeline(timeline: Timeline, table: VisemeTable, *, lead_s: float = 0.0,
                           vectors: np.ndarray | None = None) -> ControlSchedule:
    """Switch to each phoneme's vector at its onset (minus ``lead_s``), starting at t = 0.

    Parameters
    ----------
    vectors : ndarray, shape (n_phones, n_controls), optional
        The vectors to switch to, one per phone (default: :func:`phone_vectors`).

    Returns
    -------
    ControlSchedule
        Knots at the phone onsets; before the first phone the silence (rest) vector holds.
    """
    vecs = phone_vectors(timeline, table) if vectors is None else np.asarray(vectors, float)
    if vecs.shape != (len(timeline.phones), len(table.names)):
        raise InputError(f"vectors have shape {vecs.shape}; expected ({len(timeline.phones)}, "
                         f"{len(table.names)}), one per phone")
    starts = np.array([p.start_s for p in timeline.phones]) - lead_s
    labels = [p.phoneme for p in timeline.phones]
    times = [0.0]
    values = [table.vector(SILENCE)]
    lab = [SILENCE]
    for t, v, name in zip(starts, vecs, labels):
        t = max(float(t), 0.0)
        if t <= times[-1] + 1e-12:
            values[-1], lab[-1] = v, name
        else:
            times.append(t); values.append(v); lab.append(name)
    return ControlSchedule(np.array(times), np.array(values), table.names, tuple(lab))
