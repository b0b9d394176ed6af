"""The viseme table fitted to GRID s1's fitting set (``say-fit --build-visemes``).

:func:`build_visemes` runs these steps over the fitting utterances (phones from the ``.lab``
alignments, sil skipped):

1. *Boundary shifts* (``boundary_shifts=True``): the lips' boundary offsets per pair of viseme
   classes, fitted through the lagged blend
   (:func:`synth.fitting.boundary_shifts.grid_boundary_shifts`), recorded in the table
   (``boundary_shifts``); every token and trajectory is then taken on the moved boundaries
   (:func:`synth.articulation.boundaries.articulatory_timeline`), as the coarticulation will
   time them.
2. *Tokens* (:func:`synth.fitting.targets.read_tokens`): per phone token the target frame
   (:func:`synth.fitting.targets.target_frame`) gives the token's motion from its
   utterance's rest; per utterance its whole trajectory and blend weights.
3. *Key postures*: per phoneme the per-point median of its tokens' motions, added to the
   fitting set's median rest points (:func:`synth.fitting.targets.median_target`: inner lips
   in contact when the tokens' are within the tracker's noise), or (``aggregate="trajectory"``)
   the key motions that reproduce the fitting set's whole tracks through the coarticulation
   blend (:func:`synth.fitting.targets.trajectory_targets`, with the medians as the ridge
   prior); each fitted once, statically and from rest, on the model built for that rest
   shape (:func:`synth.fitting.fit.network_for_track`).  ``residual_mm`` is that fit's mean
   point distance and ``token_spread_mm`` the tokens' median distance from the median.
4. *Analysis by synthesis* (``synthesis_correction=True``, with ``"trajectory"``): the model
   driven with the fitted vectors through the default coarticulation over every fitting
   utterance, per-phoneme corrections of the key postures fitted to the model's error through
   the lagged blend (:func:`synth.fitting.drive.model_residual`,
   :func:`synth.fitting.targets.trajectory_targets` with a zero prior; P B M F V unchanged),
   and the vectors fitted once more to the fitted postures plus the corrections: through the
   model itself, which the linear blend of postures only approximates.  Then
   (``shift_correction=True``, with boundary shifts) the boundary shifts are corrected the
   same way (:func:`synth.fitting.boundary_shifts.corrected_shifts`): each class pair's shift
   moves by the probe that lowers the model's own error near its boundaries most (the shifts
   were fitted through the lagged blend; the model's lips, which start from a rest and stick
   in contact, do not follow it exactly), each pair recording its ``model_correction_s``, and
   the vectors' correction is repeated on the corrected shifts.
5. *The table*: phonemes GRID s1 lacks borrow their viseme class's vector (:data:`BORROWED`);
   sil is the rest (zero) vector, which is exactly the rest frames' posture since the model's
   rest shape is fitted to them.  Written atomically (:func:`write_table`).
"""
from __future__ import annotations

import datetime as _dt
import logging
import os
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import yaml

from ..articulation import coarticulation
from ..articulation.visemes import PHONEME_CLASS, PHONEMES
from ..core.data import CHECKOUT_DIR
from ..core.errors import DataFileError, InputError, OutputError
from ..core.fileio import atomic_output
from ..core.landmarks import LOWER_INNER, POINT_NAMES, UPPER_INNER, Y
from ..core.timeline import SILENCE
from ..model.equilibrium import equilibrium
from ..model.spec import ModelSpec
from .boundary_shifts import (BOUNDARY_SHRINK_TOKENS, SHIFT_CORRECTION_MIN_TOKENS, SHIFT_CORRECTION_ROUNDS,
                              SHIFT_PROBES_S, corrected_shifts, grid_boundary_shifts)
from .drive import RESPONSE_LAG_S, Progress, lagged_params, model_residual, run_jobs
from .fit import network_for_track
from .search import DEFAULT_REGULARISATION_MM, SearchOptions
from .split import DEFAULT_PHONES_DIR, Split, grid_ids, split_ids
from .static import fit_static
from .targets import (TRAJECTORY_RIDGE, choose_tokens, median_target, read_tokens, trajectory_targets,
                      with_contact)

log = logging.getLogger(__name__)

#: Phone tokens used per phoneme at most (None: all).  Only target frames are read per
#: token (one fit per phoneme), so every token of the fitting set is cheap to use.
DEFAULT_MAX_TOKENS = None

#: Phonemes GRID s1 never says, and where their vector comes from (their viseme class's
#: member that GRID has; HH resolves to the next vowel in the control schedule).
BORROWED = {"SH": "CH", "ZH": "CH", "NG": "K", "ER": "R", "UH": "UW", "OY": "OW", "HH": "AH"}

#: One fit per phoneme, from rest, at tight tolerances: the default ones stop bilabials
#: 0.1-0.2 mm short of contact, where the last tenths of a mm change the objective by under
#: its tolerance (about 4 s a phoneme).
VISEME_SEARCH = SearchOptions(xatol=1e-3, fatol_mm=1e-4, max_evaluations=6000, restarts=3)

#: The ridge of the viseme fits (mm per unit range squared), as for per-frame fits.  1.0 mm
#: (less co-contraction) left the fitted P, B, M 1.50 / 1.75 / 1.14 mm open with the model's
#: firm upper lip, against 1.19 / 1.48 / 0.53 mm at 0.3.
VISEME_REGULARISATION_MM = DEFAULT_REGULARISATION_MM

#: Point weights of the viseme fit where the target's lips are in contact: the inner lips
#: count 4 times.  Contact is what a bilabial must show ("it is critical that the lips
#: close", section 1); at weight 1 the fit traded it for the other points and left P 1.03 mm
#: open on the speaker's rest shape, at 4 0.42 mm (mean point distance 0.51 -> 0.57 mm),
#: and 10 closed no further.
CONTACT_POINT_WEIGHTS = np.array([4.0 if i in (UPPER_INNER, LOWER_INNER) else 1.0 for i in range(len(POINT_NAMES))])

#: How the build turns tokens into one key posture per phoneme (``build_visemes(aggregate=)``).
AGGREGATES = ("trajectory", "median")
#: How the table records each aggregate.
AGGREGATE_TEXT = {
    "median": "per-point median over tokens of the target frames' motion from each utterance's rest",
    "trajectory": ("the key motions from rest that best reproduce every valid frame of the fitting set "
                   "through the dominance blend (least squares, ridge towards the target-frame medians)"),
}


def _fit_key(args):
    """One phoneme's key posture (7, 2) fitted statically from rest (inner lips weighted up
    where the key is a contact: :data:`CONTACT_POINT_WEIGHTS`)."""
    net, target, options = args
    return fit_static(net, target[None], options=options, regularisation=VISEME_REGULARISATION_MM,
                      point_weights=CONTACT_POINT_WEIGHTS if target[UPPER_INNER, Y] == target[LOWER_INNER, Y] else None)


def fit_keys(net, targets: Sequence[np.ndarray], workers: int | None,
             options: Sequence[SearchOptions] | None = None) -> list:
    """`_fit_key` of every target posture (7, 2), each from rest (no warm start from the
    previous phoneme of the list), in ``workers`` processes; ``options`` per target
    (default :data:`VISEME_SEARCH` for all)."""
    options = [VISEME_SEARCH] * len(targets) if options is None else list(options)
    return run_jobs(_fit_key, [(net, t, o) for t, o in zip(targets, options)], workers)


def vector_map(net, phonemes: Sequence[str], fits: list) -> dict:
    """Every phoneme's vector for driving the model during the build: the fitted ones, rest
    for the others (GRID s1 has none of the borrowing phonemes)."""
    vectors = {p: net.controls.rest() for p in PHONEMES}
    vectors.update({p: fit.controls[0] for p, fit in zip(phonemes, fits)})
    return vectors


def _corrected_fits(fits: list, net, phonemes: Sequence[str], run: dict) -> list:
    """The build's key fits after one round of analysis by synthesis (:func:`build_visemes`'s
    ``synthesis_correction``): the model driven over the fitting set
    (:func:`synth.fitting.drive.model_residual`), then :func:`corrected_key_fits`.

    On GRID s1 (the 40 dev utterances, bench/fidelity.py) one round raised the default
    model's outer-aperture r from 0.832 to 0.839 and its lower lip's from 0.839 to 0.844.  A
    second round gained nothing (scratch runs with corrections from 100 of the fitting
    utterances: 0.842 after one round, 0.840 after two).
    """
    names = tuple(net.controls.names)
    vectors = vector_map(net, phonemes, fits)
    jobs = [(str(run["grid_dir"]), str(run["phones_dir"]), uid, names, vectors, run["shifts_s"], run["params"],
             run["lagged"], run["spec"]) for uid in run["uids"]]
    residuals = run_jobs(model_residual, jobs, run["workers"], run["progress"])
    return corrected_key_fits(fits, net, phonemes, residuals, workers=run["workers"])


def corrected_key_fits(fits: list, net, phonemes: Sequence[str], residuals: Sequence[tuple], *,
                       workers: int | None, options: SearchOptions = VISEME_SEARCH) -> list:
    """Key fits refitted to their postures plus a correction fitted to a forward model's error.

    Parameters
    ----------
    fits : list of FitResult
        One static fit per phoneme of ``phonemes``.
    net : Network
        The speaker's model the fits were made on.
    phonemes : sequence of str
    residuals : sequence of tuple
        Per utterance ``(phones, lip weights (F, n_phones), jaw weights (F, n_phones),
        measured - synthesized points (F, 7, 2))``: the forward model's error and the weights
        through which it shows a key (:func:`synth.fitting.targets.trajectory_targets`).
    workers : int or None
        Processes for the refits.
    options : SearchOptions
        The refits' search.

    Returns
    -------
    list of FitResult
        ``fits`` with every phoneme not in :data:`synth.articulation.coarticulation.CRITICAL`
        refitted to its equilibrium posture plus its correction (zero-prior ridge).
    """
    corrections = trajectory_targets(residuals, phonemes, np.zeros((len(phonemes), 7, 2)))
    rest_points = net.landmarks(net.rest_positions_mm)
    out = list(fits)
    redo = [j for j, p in enumerate(phonemes) if p not in coarticulation.CRITICAL]
    # strict=False: a build runs for hours, and one unconverged target posture (logged with
    # its vector) should not stop it
    targets = [with_contact(rest_points, net.landmarks(equilibrium(net, fits[j].controls[0], strict=False))
                            - rest_points + corrections[j])
               for j in redo]
    for j, fit in zip(redo, fit_keys(net, targets, workers, [options] * len(targets))):
        out[j] = fit
    return out


def build_visemes(grid_dir: str | os.PathLike, out_path: str | os.PathLike, *, split: Split | None = None,
                  phones_dir: str | os.PathLike | None = None, workers: int | None = 2,
                  max_tokens: int | None = DEFAULT_MAX_TOKENS, command: str = "say-fit --build-visemes",
                  spec: ModelSpec | None = None, aggregate: str = "trajectory",
                  params: coarticulation.Params = coarticulation.DEFAULT, boundary_shifts: bool = True,
                  synthesis_correction: bool = True, shift_correction: bool = True,
                  progress: Progress | None = None) -> dict:
    """Fit the viseme table to GRID s1's fitting set and write it as YAML (the steps: see the module notes).

    Parameters
    ----------
    grid_dir : path-like
        GRID folder (``index.csv``, ``tracks/<id>.csv``).
    out_path : path-like
        The YAML to write (a folder means ``<folder>/visemes.yaml``).
    split : Split, optional
        Default: :func:`synth.fitting.split.split_ids` of the index.
    phones_dir : path-like, optional
        ``<id>.lab`` alignments (default: the repository's ``data/grid_s1/phones``).
    workers : int or None
        Processes (1 = in this process).
    max_tokens : int or None
        Tokens used per phoneme at most (:data:`DEFAULT_MAX_TOKENS`: all).
    command : str
        Recorded as ``generated_by``.
    spec : ModelSpec, optional
        The muscle model to fit (default: the packaged one), e.g. a variant for a study
        (bench/upper_lip.py).
    aggregate : {"trajectory", "median"}
        How a phoneme's tokens make its key posture (step 3).
    params : coarticulation.Params
        The blend's parameters for ``"trajectory"``.
    boundary_shifts, synthesis_correction, shift_correction : bool
        Steps 1 and 4.
    progress : callable, optional
        ``progress(done, total)``: utterances timed, utterances read, utterances simulated for
        the synthesis correction and for each round of the shift correction, then one step
        for the fits.

    Returns
    -------
    dict
        The YAML document written.
    """
    grid_dir, phones_dir, out = table_paths(grid_dir, phones_dir, out_path)
    if split is None:
        split = split_ids(grid_ids(grid_dir))
    _check_build_options(aggregate, max_tokens)
    chosen = choose_tokens(phones_dir, split.fitting, max_tokens)
    lagged = lagged_params(params)
    uids = [uid for uid in split.fitting if chosen.get(uid)]
    correct = synthesis_correction and aggregate == "trajectory"
    correct_shifts = correct and shift_correction and boundary_shifts
    steps = _Steps(progress, len(uids), boundary_shifts=boundary_shifts, correct=correct, correct_shifts=correct_shifts)
    shifts_s, shift_tokens = {}, {}
    timing = steps.counter(len(uids) if boundary_shifts else 0)
    if boundary_shifts and uids:
        on_fit = None if timing is None else (lambda d, total: timing(d * len(uids) // total))
        shifts_s, shift_tokens = grid_boundary_shifts(grid_dir, phones_dir, uids, params=lagged, workers=workers,
                                                      progress=on_fit)
    tokens, rests, trajectories = read_tokens(grid_dir, phones_dir, uids, chosen, lagged, shifts_s, workers,
                                              steps.counter(len(uids)))
    if not rests:
        raise DataFileError(f"no fitting utterance of {str(grid_dir)!r} has an alignment in {str(phones_dir)!r}")
    net, fitted_phonemes, fits = _speaker_keys(rests, tokens, trajectories, aggregate=aggregate, spec=spec,
                                               workers=workers)
    run = dict(grid_dir=grid_dir, phones_dir=phones_dir, uids=uids, params=params, lagged=lagged, spec=spec,
               workers=workers)
    fits, shifts_s, shift_corrections = _synthesis_corrections(fits, net, fitted_phonemes, shifts_s, run, steps,
                                                               keys=correct, shifts=correct_shifts)
    steps.finish()
    shift_record = _shift_record(shifts_s, shift_tokens, shift_corrections, correct_shifts) if boundary_shifts else None
    doc = _table_document(_viseme_entries(net.controls, fitted_phonemes, fits, tokens), command=command, split=split,
                          phones_dir=phones_dir, fit=_fit_record(aggregate, params, correct, max_tokens),
                          boundary_shifts=shift_record, segments=net.segments)
    write_table(out, doc)
    log.info("visemes: %d phonemes fitted from %d utterances", len(tokens), len(uids))
    return doc


def _check_build_options(aggregate: str, max_tokens: int | None) -> None:
    if aggregate not in AGGREGATES:
        raise InputError(f"aggregate = {aggregate!r}; expected one of {', '.join(AGGREGATES)}")
    if not (max_tokens is None or (isinstance(max_tokens, int) and max_tokens >= 1)):
        raise InputError(f"max_tokens = {max_tokens!r}; expected an integer >= 1 or None (every token)")


class _Steps:
    """The build's ``progress(done, total)``: utterances timed, read and simulated, in turn,
    then one step for the fits."""

    def __init__(self, progress: Progress | None, n_uids: int, *, boundary_shifts: bool, correct: bool,
                 correct_shifts: bool):
        self.progress, self.done = progress, 0
        self.total = ((n_uids if boundary_shifts else 0) + n_uids * (2 if correct else 1)
                      + ((SHIFT_CORRECTION_ROUNDS + 1) * n_uids if correct_shifts else 0) + 1)

    def counter(self, steps: int) -> Callable[[int], None] | None:
        """``report(k)`` for the next ``steps`` steps (k of them done); None without ``progress``."""
        start, self.done = self.done, self.done + steps
        if self.progress is None:
            return None
        return lambda k: self.progress(start + k, self.total)

    def run(self, run: dict, steps: int) -> dict:
        """``run`` with a progress callback that counts ``steps`` more utterances."""
        return {**run, "progress": self.counter(steps)}

    def finish(self) -> None:
        if self.progress is not None:
            self.progress(self.total, self.total)


def _speaker_keys(rests: list, tokens: dict, trajectories: list, *, aggregate: str, spec: ModelSpec | None,
                  workers: int | None) -> tuple:
    """Step 3: the speaker's model, the phonemes with tokens, and their key fits."""
    net, phonemes, targets = speaker_targets(rests, tokens, trajectories, aggregate=aggregate, spec=spec)
    return net, phonemes, fit_keys(net, targets, workers)


def speaker_targets(rests: list, tokens: dict, trajectories: list, *, aggregate: str = "trajectory",
                    spec: ModelSpec | None = None) -> tuple:
    """The speaker's model and one target posture per phoneme with tokens (step 3, before the fits).

    Parameters
    ----------
    rests : list of ndarray, shape (7, 2)
        Every fitting utterance's rest points.
    tokens : dict of str to list of ndarray (7, 2)
        Per phoneme, its tokens' target-frame motion from rest.
    trajectories : list of tuple
        Per utterance ``(phones, lip weights, jaw weights, motion from rest (F, 7, 2))``
        (:func:`synth.fitting.targets.trajectory_targets`), through the weights the keys
        will be shown with.
    aggregate : {"trajectory", "median"}
    spec : ModelSpec, optional

    Returns
    -------
    net : Network
        The model for the median rest points.
    phonemes : list of str
    targets : ndarray, shape (n_phonemes, 7, 2)
        Target points (rest plus key motion, inner lips in contact where the key is one).
    """
    # One model for the speaker: rest shape from the median rest points of the fitting set.
    # Each phoneme's target is that rest plus the per-point median of its tokens' motion from
    # their own utterance's rest, fitted once.  (The median of per-token fitted vectors, the
    # first build, is not a posture: with ~7 coordinates against 11 controls the tokens reach
    # the same points with different vectors, and mixing them gave bilabials 0.45 mm open
    # where every token was closed.)
    net = network_for_track(np.median(np.array(rests), axis=0), spec=spec)
    phonemes = [ph for ph in PHONEMES if ph != SILENCE and ph in tokens]
    rest_points = net.landmarks(net.rest_positions_mm)
    medians = np.array([median_target(rest_points, np.array(tokens[ph])) for ph in phonemes])
    if aggregate == "median":
        return net, phonemes, medians
    keys = trajectory_targets(trajectories, phonemes, medians - rest_points[None])
    return net, phonemes, np.array([with_contact(rest_points, k) for k in keys])


def _synthesis_corrections(fits: list, net, phonemes: Sequence[str], shifts_s: dict, run: dict, steps: _Steps, *,
                           keys: bool, shifts: bool) -> tuple[list, dict, dict]:
    """Step 4: the key fits corrected through the model (``keys``), then the boundary shifts
    (``shifts``) and the keys once more.  Returns ``(fits, shifts_s, model corrections of the
    shifts)``."""
    shift_corrections: dict = {}
    n = len(run["uids"])
    if keys:
        fits = _corrected_fits(fits, net, phonemes, {**steps.run(run, n), "shifts_s": shifts_s})
    if shifts:
        shifts_s, shift_corrections = corrected_shifts(shifts_s, vector_map(net, phonemes, fits),
                                                       tuple(net.controls.names),
                                                       steps.run(run, SHIFT_CORRECTION_ROUNDS * n))
        # the keys once more, on the corrected boundaries (a scratch run with the earlier
        # centre-to-centre probe windows, dev set: outer-aperture r 0.845 with the shifts
        # corrected, 0.846 with the keys then corrected again; the built table scores 0.849)
        fits = _corrected_fits(fits, net, phonemes, {**steps.run(run, n), "shifts_s": shifts_s})
    return fits, shifts_s, shift_corrections


def rounded_controls(names: Sequence[str], vector: np.ndarray) -> dict[str, float]:
    """A vector as a table records it: control name -> value rounded to 4 decimals, zeros left out."""
    return {n: round(float(v), 4) for n, v in zip(names, vector) if abs(float(v)) >= 5e-5}


def _viseme_entries(controls, fitted_phonemes: Sequence[str], fits: list, tokens: dict) -> dict[str, dict]:
    """The table's ``visemes``: sil at rest, the fitted phonemes with their fit's record, the
    phonemes GRID s1 lacks borrowing their donor's vector (:data:`BORROWED`), in
    :data:`synth.articulation.visemes.PHONEMES` order."""
    names = tuple(controls.names)

    def entry(vec: np.ndarray, **extra) -> dict:
        return {**extra, "u": rounded_controls(names, vec)}

    visemes: dict[str, dict] = {SILENCE: entry(controls.rest(), source="rest (zero vector: the model's rest shape "
                                                                      "is fitted to each utterance's rest frames)",
                                               **{"class": "sil"})}
    for j, ph in enumerate(fitted_phonemes):
        motions = np.array(tokens[ph])
        spread = np.linalg.norm(motions - np.median(motions, axis=0), axis=2).mean(axis=1)
        visemes[ph] = entry(fits[j].controls[0], source="fitted: GRID s1 fitting set",
                            tokens=int(len(motions)), residual_mm=round(float(fits[j].residual_mm[0]), 4),
                            token_spread_mm=round(float(np.median(spread)), 4),
                            **{"class": PHONEME_CLASS.get(ph, "none")})
    for ph, donor in BORROWED.items():
        if ph in visemes:
            continue
        if donor not in visemes:
            # only on small subsets (tests): another fitted member of the class, else rest
            mates = [m for m in PHONEMES if m in visemes and PHONEME_CLASS.get(m) == PHONEME_CLASS.get(ph)
                     and m != SILENCE]
            donor = mates[0] if mates else SILENCE
            log.warning("no %s tokens to lend to %s; using %s", BORROWED[ph], ph, donor)
        src = ("next vowel (resolved in the control schedule)" if ph == "HH"
               else f"class {PHONEME_CLASS[ph]} from {donor}")
        visemes[ph] = {"source": src, **({"class": PHONEME_CLASS[ph]} if ph in PHONEME_CLASS else {}),
                       "u": dict(visemes[donor]["u"])}
    for ph in PHONEMES:
        if ph not in visemes:  # only on small subsets: a phoneme without tokens stays at rest
            log.warning("no tokens of %s in the fitting subset; rest vector", ph)
            visemes[ph] = entry(controls.rest(), source="rest (no tokens in the fitting set)")
    missing = [p for p in PHONEMES if p not in visemes]
    if missing:
        raise DataFileError(f"no fitted or borrowed vector for {', '.join(missing)}; expected every ARPAbet phoneme")
    return {p: visemes[p] for p in PHONEMES}


def _fit_record(aggregate: str, params: coarticulation.Params, correct: bool, max_tokens: int | None) -> dict:
    """The table's ``fit``: how the key postures were made."""
    return {"target_frame": "consonants: min inner aperture (the constriction); vowels: max summed "
                            "distance of the seven points from the utterance's rest",
            "aggregate": (AGGREGATE_TEXT[aggregate] + "; added to the fitting set's median rest and "
                          "fitted once (synth.fitting.static.fit_static)"),
            **({"blend": {"theta_anticipatory_per_s": params.theta_anticipatory_per_s,
                          "theta_carryover_per_s": params.theta_carryover_per_s,
                          "exponent": params.exponent, "lips_lead_s": params.lips_lead_s,
                          "jaw_lead_s": params.jaw_lead_s, "response_lag_s": RESPONSE_LAG_S,
                          "bilabial_extra_lead_s": params.bilabial_extra_lead_s,
                          "release_lead_s": params.release_lead_s, "release_share": params.release_share,
                          "ridge": TRAJECTORY_RIDGE,
                          "fixed": "P B M F V keep their target-frame medians (the constriction)"}}
               if aggregate == "trajectory" else {}),
            **({"synthesis_correction": (
                "then one round of analysis by synthesis: the model driven by the fitted vectors through "
                "the default coarticulation over the fitting set, per-phoneme corrections of the key "
                "postures fitted to its error through the blend (P B M F V unchanged), and the vectors "
                "fitted again to their postures plus the corrections; residual_mm is to that target")}
               if correct else {}),
            "residual_mm": "mean point distance of the fitted posture from that target",
            "token_spread_mm": "median over tokens of their mean point distance from the median target",
            "max_tokens_per_phoneme": max_tokens}


def _shift_record(shifts_s: dict, shift_tokens: dict, shift_corrections: dict, correct_shifts: bool) -> dict:
    """The table's ``boundary_shifts``: the method and every class pair's shift."""
    return {
        "method": ("per (left, right) viseme class: the mean over the fitting set's boundaries of the "
                   f"lip-fitted boundary minus the acoustic one, over tokens + {BOUNDARY_SHRINK_TOKENS} "
                   "(synth.fitting.boundary_shifts.fit_boundary_shifts; applied by synth.articulation.boundaries)"),
        **({"model_correction": (
            "then analysis by synthesis (after the vectors' synthesis correction): the model driven by "
            "the vectors over the fitting set with every other boundary moved by "
            f"{', '.join(f'{m * 1000:+.0f}' for m in SHIFT_PROBES_S)} ms; each pair with at least "
            f"{SHIFT_CORRECTION_MIN_TOKENS} tokens moves by the probe that lowers the model's error "
            "near its boundaries most, if any, in each of "
            f"{SHIFT_CORRECTION_ROUNDS} round(s) (synth.fitting.boundary_shifts.corrected_shifts); model_correction_s "
            "is the total; the vectors' synthesis correction is then repeated on these shifts")}
           if correct_shifts else {}),
        "pairs": {f"{a} {b}": {"shift_s": round(v, 4), "tokens": shift_tokens[(a, b)],
                               **({"model_correction_s": round(shift_corrections.get((a, b), 0.0), 4)}
                                  if correct_shifts else {})}
                  for (a, b), v in shifts_s.items()}}


def _table_document(visemes: dict, *, command: str, split: Split, phones_dir: Path, fit: dict,
                    boundary_shifts: dict | None, segments: int) -> dict:
    """The table's YAML document (``boundary_shifts`` None: the table has none; ``segments``:
    the model resolution it was fitted at)."""
    return {"format": "musclemouth-visemes", "version": 2, "generated_by": command,
            "generated_on": _dt.date.today().isoformat(), "segments": int(segments),
            "split": {"rule": split.rule, "n_fitting": len(split.fitting), "n_heldout": len(split.heldout)},
            "alignments": _display_path(phones_dir),
            "fit": fit,
            **({"boundary_shifts": boundary_shifts} if boundary_shifts is not None else {}),
            "visemes": visemes}


def table_paths(grid_dir, phones_dir, out_path) -> tuple[Path, Path, Path]:
    """The GRID folder, the alignments (default :data:`DEFAULT_PHONES_DIR`) and the table to
    write (a folder means ``<folder>/visemes.yaml``) of a build or a refinement."""
    out = Path(out_path)
    if out.is_dir():
        out = out / "visemes.yaml"
    return Path(grid_dir), Path(phones_dir) if phones_dir is not None else DEFAULT_PHONES_DIR, out


def write_table(out: Path, doc: dict) -> None:
    """Write a viseme table document atomically, with the header every generated table has."""
    header = ("# Viseme table fitted to GRID s1 lip tracks (issue 3); regenerate with the command in\n"
              "# generated_by, never edit by hand.  Read through synth.articulation.visemes.load_visemes.\n")
    try:
        with atomic_output(out) as tmp:
            Path(tmp).write_text(header + yaml.safe_dump(doc, sort_keys=False, width=120), encoding="utf-8")
    except OSError as exc:
        raise OutputError(f"cannot write viseme table {str(out)!r}: {exc}") from exc


def _display_path(path: Path) -> str:
    """A path as the build records it: relative to the repository when inside it."""
    repo = CHECKOUT_DIR
    try:
        return Path(path).resolve().relative_to(repo).as_posix()
    except ValueError:
        return str(path)
