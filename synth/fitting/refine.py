"""One Gauss-Newton step on a fitted viseme table, in control space (``say-fit --refine-visemes``).

The build's analysis by synthesis (:mod:`synth.fitting.build`) corrects the key *postures* and
fits the vectors to them again, and a vector cannot always reach its posture (the fitted AA's
depressor labii inferioris is at its bound, 2.2 mm from its target).  :func:`refine_visemes`
moves the vectors themselves: one damped Gauss-Newton step (:func:`_control_sensitivity`,
:func:`_bounded_step`) on the model's error over the fitting set, driven as ``say`` drives it.
The error is the seven points' plus :data:`REFINE_MEASURE_WEIGHT` times the lip measures'
(outer aperture and lower-lip height, as the boundary shifts' correction scores).  Chosen on
every third fitting utterance (bench/fidelity.py's evaluate; outer aperture r / RMSE 0.868 /
1.959 mm before): on the seven points alone (damping 0.3, 1, 3) the step lowers the points'
error but moves some into the outer aperture (RMSE 1.975 mm at damping 1, r 0.872); on the
measures alone (1, 3) it loses the width (r 0.51 -> 0.0) and four or five of 86 bilabial
closures; with both, weight 2: 0.874 / 1.930 mm at damping 1 and 0.873 / 1.935 at 3
(:data:`REFINE_DAMPING`), every bilabial closed.  The critical P B M F V (their closure is
held by the schedule) and sil (rest) are unchanged; phonemes that borrow a vector copy it
again.

Without a prior the step's vectors failed the step-overshoot check of tests/test_dynamics.py
(AA -> TH at 3.7x the allowance: the rarer consonants went into strong co-contraction); a
ridge (:data:`REFINE_PRIOR`) holds every vector to the table's, so the phonemes with few
tokens move least.  Applied to the packaged table (``generated_by``): held out it raises the
outer aperture's r from 0.849 to 0.851 (bench/fidelity.py).
"""
from __future__ import annotations

import datetime as _dt
import logging
import math
import numbers
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from scipy.optimize import minimize

from ..articulation import coarticulation
from ..articulation.boundaries import articulatory_timeline
from ..articulation.visemes import PHONEMES, VisemeTable, load_visemes
from ..core.controls import JAW
from ..core.data import load_yaml
from ..core.errors import DataFileError, InputError
from ..core.landmarks import LOWER_OUTER, UPPER_OUTER, Y
from ..model.geometry import build_network
from ..model.spec import ModelSpec
from .build import BORROWED, rounded_controls, table_paths, write_table
from .drive import Progress, lagged_params, run_jobs, utterance_drive
from .split import Split, grid_ids, split_ids

log = logging.getLogger(__name__)

#: Probe steps of the model's sensitivity to each control: muscle activation, and jaw mm.
REFINE_PROBE = 0.05
REFINE_PROBE_JAW_MM = 1.0
#: A frame carries a control's sensitivity only where the probe moved that control's schedule
#: by at least this share of the step: elsewhere the phones being probed hardly own it (sil,
#: and the critical phones, are not probed).
REFINE_MIN_SHARE = 0.3
#: Weight of the lip measures' squared error (outer aperture, lower-lip height; mm^2) beside
#: the seven points' summed squared distances.
REFINE_MEASURE_WEIGHT = 2.0
#: Levenberg-Marquardt damping: times the diagonal of the normal matrix.  3, not 1: the step
#: with damping 1 scored as well on the fitting set (below) but narrowed the speaker's UW / IY
#: width contrast so far that the lips at the T of "stew" were only 4.2 % narrower than in
#: "steep", against the 5 % tests/test_fidelity.py asks (7.3 % "too"/"tee" before the step,
#: 5.6 % after); with 3 they are 5.2 % (6.5 % "too"/"tee").
REFINE_DAMPING = 3.0
#: Prior that holds each vector to the build's: a ridge of this many times the mean, over
#: the refined phonemes, of each control's diagonal of the normal matrix.  Unlike the damping
#: (relative to each phoneme's own diagonal, so a phoneme with 17 tokens steps as far as one
#: with 1500) it weighs the same for every phoneme, so the rare ones move least.  Without it
#: the step drove TH, DH and K into co-contraction (TH with five muscles at 1.0), and the
#: step AA -> TH overshot by 3.7x the allowance of tests/test_dynamics.py.  The smallest
#: prior tried that meets that check: the worst class-to-class step is 1.51x the allowance
#: at 0.3 (sil -> K), 1.18x at 0.5 (S -> F), 1.01x at 1 (S -> TH) and 0.96x at 2 (S -> TH).
#: On every third fitting utterance (bench/fidelity.py's evaluate; outer aperture r / RMSE
#: 0.868 / 1.959 mm before the step, 0.873 / 1.935 mm without the prior) 1 gives 0.871 /
#: 1.939 mm and 2 0.871 / 1.941 mm.
REFINE_PRIOR = 2.0
#: Every so many fitting utterances (sorted ids) are simulated.
REFINE_EVERY = 2

REFINE_TEXT = ("then one Gauss-Newton step in control space (say-fit --refine-visemes; "
               "synth.fitting.refine.refine_visemes): the model driven by the table through the default "
               "coarticulation over {which} fitting utterance, its sensitivity to each control measured by "
               "moving that control of every refined phoneme at once ({probe} activation, {jaw} mm of jaw) and "
               "shared among the phonemes by their dominance weights, and the step that best lowers the seven "
               "points' squared error plus {weight} times the lip measures' (outer aperture, lower-lip height), "
               "damped by {damping} times the normal matrix's diagonal, held to the built vectors by a ridge of "
               "{prior} times each control's mean diagonal, and kept within the controls' bounds; "
               "P B M F V and sil unchanged, borrowed vectors copied again; residual_mm is the posture fit's, "
               "before this step")


def _objective_rows(weight: float) -> np.ndarray:
    """(16, 14): the seven points' coordinates, then sqrt(weight) times the outer aperture and
    the lower-lip height, as rows over a frame's flattened points
    (:func:`synth.fitting.boundary_shifts.lip_measures`)."""
    up, low = 2 * UPPER_OUTER + Y, 2 * LOWER_OUTER + Y
    rows = np.zeros((16, 14))
    rows[:14] = np.eye(14)
    rows[14, up], rows[14, low] = math.sqrt(weight), -math.sqrt(weight)
    rows[15, low] = math.sqrt(weight)
    return rows


def _control_sensitivity(args) -> tuple[np.ndarray, np.ndarray, float]:
    """One utterance's normal equations for a step ``d`` (n_phonemes x n_controls, flattened
    phoneme-major) of the refined phonemes' vectors: ``(A'A, A'r, r'r)``, where ``r`` is the
    weighted error (:func:`_objective_rows`) of the model driven by ``vectors`` and ``A d`` its
    linear change.

    Control ``c`` of every refined phoneme is moved by the probe at once (down where that
    would pass the upper bound), and the model driven again.  The schedule then moves by
    ``s(t) = sum_i w_i(t) probe_i`` (the lip weights for muscles, the jaw's for the jaw,
    :data:`synth.fitting.drive.RESPONSE_LAG_S` behind, as in
    :func:`synth.fitting.drive.model_residual`), and the points by ``dy(t)``; ``dy(t) / s(t)``
    is the model's sensitivity at ``t`` to that control, in its state then (lips in contact,
    jaw open), and phoneme ``i`` changes the frame by it times ``w_i(t) d_ic``.
    """
    (grid_dir, phones_dir, uid, names, vectors, shifts_s, params, lagged, spec, phonemes, upper,
     weight) = args
    col = {p: j for j, p in enumerate(phonemes)}
    n, m = len(phonemes), len(names)
    track, timeline, drive = utterance_drive(grid_dir, phones_dir, uid, names, vectors, shifts_s, params, spec)
    ok = track.valid
    times = track.times_s[ok]
    base = drive(timeline).reshape(-1, 14)
    moved = articulatory_timeline(timeline, shifts_s)
    lips, jaw = coarticulation.dominance_weights(moved, times, params=lagged)
    onehot = np.zeros((len(moved.phones), n))
    for i, ph in enumerate(moved.phones):
        if ph.phoneme in col:
            onehot[i, col[ph.phoneme]] = 1.0
    w_lips, w_jaw = lips @ onehot, jaw @ onehot
    rows = _objective_rows(weight)
    F = len(times)
    A = np.zeros((F, rows.shape[0], n * m))
    for c, name in enumerate(names):
        probe = REFINE_PROBE_JAW_MM if name == JAW else REFINE_PROBE
        steps = np.array([probe if vectors[p][c] + probe <= upper[c] else -probe for p in phonemes])
        probed = dict(vectors)
        for p, step in zip(phonemes, steps):
            v = vectors[p].copy()
            v[c] += step
            probed[p] = v
        _, _, drive_probed = utterance_drive(grid_dir, phones_dir, uid, names, probed, shifts_s, params, spec)
        w = w_jaw if name == JAW else w_lips
        moved_by = w @ steps
        felt = np.abs(moved_by) >= REFINE_MIN_SHARE * probe
        dy = drive_probed(timeline).reshape(-1, 14) - base
        sensitivity = np.where(felt[:, None], dy / np.where(felt, moved_by, 1.0)[:, None], 0.0) @ rows.T
        A[:, :, c::m] = sensitivity[:, :, None] * w[:, None, :]
    r = ((track.points_mm[ok].reshape(-1, 14) - base) @ rows.T).ravel()
    A = A.reshape(F * rows.shape[0], n * m)
    return A.T @ A, A.T @ r, float(r @ r)


def _bounded_step(normal: np.ndarray, rhs: np.ndarray, lower: np.ndarray, upper: np.ndarray, *,
                  damping: float, prior: np.ndarray | None = None) -> np.ndarray:
    """The damped Gauss-Newton step: ``argmin_d 0.5 d'(N + damping diag(N) + diag(prior)) d -
    rhs'd`` with ``lower <= d <= upper`` (L-BFGS-B on the problem scaled to a unit diagonal).

    Parameters
    ----------
    normal : ndarray, shape (k, k)
        ``A'A`` (symmetric, positive semi-definite).
    rhs : ndarray, shape (k,)
        ``A'r``.
    lower, upper : ndarray, shape (k,)
        Bounds of the step (``lower <= 0 <= upper``).
    damping : float
        Levenberg-Marquardt damping, >= 0.
    prior : ndarray, shape (k,), optional
        Ridge toward no step, in the units of ``normal`` (>= 0): the weight of a Gaussian
        prior on each parameter at its present value.

    Returns
    -------
    ndarray, shape (k,)
    """
    diag = np.diag(normal).copy()
    diag[diag <= 0] = diag[diag > 0].min() if (diag > 0).any() else 1.0
    H = normal + damping * np.diag(diag)
    if prior is not None:
        H = H + np.diag(prior)
    scale = 1.0 / np.sqrt(np.diag(H))
    Hs = H * scale[:, None] * scale[None, :]
    bs = rhs * scale
    res = minimize(lambda x: (0.5 * x @ Hs @ x - bs @ x, Hs @ x - bs), np.zeros(len(rhs)), jac=True,
                   method="L-BFGS-B", bounds=list(zip(lower / scale, upper / scale)),
                   options=dict(maxiter=10000, ftol=1e-15, gtol=1e-10))
    return np.clip(res.x * scale, lower, upper)


def refine_visemes(grid_dir: str | os.PathLike, table_path: str | os.PathLike, out_path: str | os.PathLike, *,
                   split: Split | None = None, phones_dir: str | os.PathLike | None = None,
                   workers: int | None = 2, every: int = REFINE_EVERY, prior: float = REFINE_PRIOR,
                   command: str = "say-fit --refine-visemes", spec: ModelSpec | None = None,
                   progress: Progress | None = None) -> dict:
    """Refine a fitted viseme table through the model itself, in control space, and write it
    (the step: see the module notes).

    Parameters
    ----------
    grid_dir : path-like
        GRID folder (``tracks/<id>.csv``).
    table_path : path-like
        The fitted table to refine (``say-fit --build-visemes``).
    out_path : path-like
        The YAML to write (a folder means ``<folder>/visemes.yaml``; may be ``table_path``).
    split : Split, optional
        Default: :func:`synth.fitting.split.split_ids` of the GRID index; every ``every``-th
        fitting utterance is simulated.
    phones_dir, workers, spec, progress
        As :func:`synth.fitting.build.build_visemes` (``progress(done, total)`` per utterance).
    prior : float
        Weight of the ridge that holds the vectors to the table's (:data:`REFINE_PRIOR`).
    command : str
        Appended to the table's ``generated_by``.

    Returns
    -------
    dict
        The YAML document written.
    """
    grid_dir, phones_dir, out = table_paths(grid_dir, phones_dir, out_path)
    every, prior = _checked_settings(every, prior)
    controls = build_network(spec).controls
    table = load_visemes(controls, table_path)  # the table first: a bad TABLE is named as such
    doc = load_yaml(Path(table_path)).data
    if split is None:
        split = split_ids(grid_ids(grid_dir))
    phonemes = _refined_phonemes(table, table_path)
    uids = list(split.fitting[::every])
    if not uids:
        raise InputError("the split has no fitting utterances; expected at least one")
    refined = _gauss_newton_step(grid_dir, phones_dir, uids, table, controls, phonemes, prior=prior, spec=spec,
                                 workers=workers, progress=progress)
    _record_refinement(doc, refined, tuple(controls.names), command=command, every=every, prior=prior)
    write_table(out, doc)
    return doc


def _checked_settings(every, prior) -> tuple[int, float]:
    if isinstance(every, bool) or not (isinstance(every, numbers.Integral) and every >= 1):
        raise InputError(f"every = {every!r}; expected an integer >= 1")
    if isinstance(prior, bool) or not (isinstance(prior, numbers.Real) and math.isfinite(prior) and prior >= 0):
        raise InputError(f"prior = {prior!r}; expected a finite number >= 0")
    return int(every), float(prior)


def _refined_phonemes(table: VisemeTable, table_path) -> list[str]:
    """The table's fitted phonemes that the step moves (not the critical P B M F V)."""
    phonemes = [p for p in PHONEMES if str(table.meta[p].get("source", "")).startswith("fitted")
                and p not in coarticulation.CRITICAL]
    if not phonemes:
        raise DataFileError(f"viseme table {str(table_path)!r} has no fitted phonemes to refine; "
                            "expected a table from say-fit --build-visemes")
    return phonemes


def _gauss_newton_step(grid_dir: Path, phones_dir: Path, uids: Sequence[str], table: VisemeTable, controls,
                       phonemes: Sequence[str], *, prior: float, spec: ModelSpec | None, workers: int | None,
                       progress: Progress | None) -> dict[str, np.ndarray]:
    """The refined phonemes' vectors after the step: the normal equations summed over ``uids``
    (:func:`_control_sensitivity`), solved within the controls' bounds (:func:`_bounded_step`)."""
    names = tuple(controls.names)
    params = coarticulation.DEFAULT
    vectors = {p: np.array(v) for p, v in table.vectors.items()}
    jobs = [(str(grid_dir), str(phones_dir), uid, names, vectors, table.boundary_shifts_s, params,
             lagged_params(params), spec, phonemes, controls.upper, REFINE_MEASURE_WEIGHT) for uid in uids]
    report = None if progress is None else (lambda k: progress(k, len(uids)))
    parts = run_jobs(_control_sensitivity, jobs, workers, report)
    normal = sum(p[0] for p in parts)
    rhs = sum(p[1] for p in parts)
    before = np.concatenate([vectors[p] for p in phonemes])
    m = len(names)
    per_control = np.diag(normal).reshape(len(phonemes), m).mean(axis=0)
    step = _bounded_step(normal, rhs, np.tile(controls.lower, len(phonemes)) - before,
                         np.tile(controls.upper, len(phonemes)) - before, damping=REFINE_DAMPING,
                         prior=prior * np.tile(per_control, len(phonemes)))
    predicted = float(rhs @ step - 0.5 * step @ normal @ step) * 2.0
    error = sum(p[2] for p in parts)
    log.info("refine: predicted error %.0f -> %.0f over %d utterances", error, error - predicted, len(uids))
    return {p: np.clip(before[j * m:(j + 1) * m] + step[j * m:(j + 1) * m], controls.lower, controls.upper)
            for j, p in enumerate(phonemes)}


def _record_refinement(doc: dict, refined: dict[str, np.ndarray], names: tuple, *, command: str, every: int,
                       prior: float) -> None:
    """Write the refined vectors into the table document ``doc`` (borrowed ones copied again)
    and record the step."""
    for p, u in refined.items():
        doc["visemes"][p]["u"] = rounded_controls(names, u)
    for ph, donor in BORROWED.items():
        entry = doc["visemes"].get(ph, {})
        if donor in refined and not str(entry.get("source", "")).startswith("fitted"):
            entry["u"] = dict(doc["visemes"][donor]["u"])
    doc["generated_by"] = f"{doc.get('generated_by', '(unknown)')} && {command}"
    doc["generated_on"] = _dt.date.today().isoformat()
    doc.setdefault("fit", {})["control_refinement"] = REFINE_TEXT.format(
        which=_every(every), probe=REFINE_PROBE, jaw=REFINE_PROBE_JAW_MM, weight=REFINE_MEASURE_WEIGHT,
        damping=REFINE_DAMPING, prior=prior)


def _every(k: int) -> str:
    """'every', 'every second', 'every third', 'every 4th', ..."""
    return {1: "every", 2: "every second", 3: "every third"}.get(k, f"every {k}th")
