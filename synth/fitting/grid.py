"""GRID folders: the utterance index, and the phone alignment of a whole folder.

A GRID folder (:data:`DEFAULT_GRID_DIR`) holds ``index.csv`` (:func:`read_grid_index`),
``tracks/<id>.align`` word alignments and ``audio/<id>.flac`` recordings.
:func:`align_grid_utterance` aligns one utterance's phones (:mod:`synth.fitting.align`);
:func:`write_grid_alignments` writes every utterance's ``.lab`` file, by default re-segmented
by the speaker's phone HMMs (:mod:`synth.fitting.phone_hmm`).

Determinism: espeak-ng's wave generator keeps state from one synthesis to
the next (a function-static pitch-flutter counter that no API call
resets), so in one process the espeak-ng reference of an utterance
depends on everything synthesised before it; on GRID s1 that moved 1.8 %
of the DTW boundaries by more than 10 ms.  :func:`write_grid_alignments` therefore
aligns every utterance in a fresh interpreter (``multiprocessing`` "spawn" pool, one
task per child), which makes each DTW file a function of its own inputs
only: the same bytes whatever else was written or synthesised, in any
order.  The HMMs are a function of the training utterances' DTW
alignments and audio, so an ``"hmm"`` file is the same for the same
``train_ids``.
"""
from __future__ import annotations

import csv
import logging
import multiprocessing
import os
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..core.data import SHARED_DATA_DIR
from ..core.errors import InputError, OutputError, TimingFormatError
from ..core.timeline import Phone, Timeline
from ..formats import write_lab
from . import phone_hmm
from .align import align_words_dtw, split_words_proportional
from .word_alignment import read_word_alignment

logger = logging.getLogger(__name__)

__all__ = [
    "DEFAULT_GRID_DIR",
    "METHODS",
    "GridUtterance",
    "read_grid_index",
    "align_grid_utterance",
    "write_grid_alignments",
]

Progress = Callable[[int, int], None]

#: The shared GRID speaker-1 data folder, next to the repository.
DEFAULT_GRID_DIR = SHARED_DATA_DIR / "grid_s1"
#: The phone alignments of :func:`write_grid_alignments`.
METHODS = ("proportional", "dtw", "hmm")


@dataclass(frozen=True)
class GridUtterance:
    """One row of a GRID folder's ``index.csv``.

    Attributes
    ----------
    id : str
        Utterance id, e.g. ``"bbaf2n"``.
    frames : int
        Video frames.
    duration_s : float
        Video duration.
    transcript : str
        The six words.
    """

    id: str
    frames: int
    duration_s: float
    transcript: str


def read_grid_index(grid_dir: str | os.PathLike = DEFAULT_GRID_DIR) -> tuple[GridUtterance, ...]:
    """Read ``<grid_dir>/index.csv`` (``id,frames,duration_s,transcript``).

    Returns
    -------
    tuple of GridUtterance
        In file order.

    Raises
    ------
    InputError
        If the file cannot be read.
    TimingFormatError
        If a row is malformed.
    """
    path = Path(grid_dir) / "index.csv"
    try:
        with path.open(newline="", encoding="utf-8-sig") as fh:
            rows = list(csv.DictReader(fh))
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise InputError(f"cannot read GRID index {str(path)!r}: {exc}") from exc
    out = []
    for n, row in enumerate(rows, start=2):
        try:
            out.append(GridUtterance(row["id"].strip(), int(row["frames"]), float(row["duration_s"]), row["transcript"].strip()))
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            raise TimingFormatError(
                f"{path}:{n}: row {row!r} is not 'id,frames,duration_s,transcript'"
            ) from exc
    if not out:
        raise TimingFormatError(f"{path}: no utterances; expected rows 'id,frames,duration_s,transcript'")
    return tuple(out)


def align_grid_utterance(
    grid_dir: str | os.PathLike, utterance_id: str, *, method: str = "dtw", **options
) -> Timeline:
    """Phone timeline of one GRID utterance (``tracks/<id>.align``, ``audio/<id>.flac``).

    Parameters
    ----------
    grid_dir : path-like
        A GRID folder (see :data:`DEFAULT_GRID_DIR`).
    utterance_id : str
    method : {"dtw", "proportional"}
    **options
        Passed to :func:`~synth.fitting.align.align_words_dtw` or
        :func:`~synth.fitting.align.split_words_proportional`.

    Returns
    -------
    Timeline
    """
    # Deferred: synth.output.audio loads PyAV, which the pool's children of
    # write_grid_alignments (they import this module) do not need.
    from ..output.audio import read_audio

    if method not in ("dtw", "proportional"):
        hint = " (the HMMs are trained on a corpus: use write_grid_alignments)" if method == "hmm" else ""
        raise InputError(f"method={method!r}; expected 'dtw' or 'proportional'{hint}")
    grid = Path(grid_dir)
    words = read_word_alignment(grid / "tracks" / f"{utterance_id}.align")
    if method == "proportional":
        return split_words_proportional(words, **options)
    audio, sr = read_audio(grid / "audio" / f"{utterance_id}.flac")
    return align_words_dtw(words, audio, sr, **options)


def _without_stress(timeline: Timeline) -> Timeline:
    return Timeline(tuple(Phone(p.phoneme, p.start_s, p.end_s, None, p.word) for p in timeline.phones))


def _align_in_worker(task) -> Timeline:
    """Pool task: one utterance in a fresh interpreter (see write_grid_alignments).

    The parent reads the files, so a child imports only this module, the aligners, the
    lexicon and espeak-ng (not PyAV/scipy.signal of ``synth.output.audio``).
    """
    method, words, audio, sample_rate_hz = task
    if method == "proportional":
        timeline = split_words_proportional(words)
    else:
        timeline = align_words_dtw(words, audio, sample_rate_hz)
    return _without_stress(timeline)


def write_grid_alignments(
    grid_dir: str | os.PathLike,
    out_dir: str | os.PathLike,
    *,
    method: str = "hmm",
    train_ids: Sequence[str] | None = None,
    progress: Progress | None = None,
    workers: int | None = None,
) -> list[Path]:
    """Write ``<out_dir>/<id>.lab`` for every utterance of ``<grid_dir>/index.csv``.

    Each file holds ``start end PHONE`` lines in seconds (7 decimals), ARPAbet
    without stress or ``sil``, contiguous from 0 s to the end of the word
    alignment (:func:`synth.formats.write_lab`: temp file + ``os.replace``).

    ``"hmm"`` (the default) runs the ``"dtw"`` alignment of every utterance,
    trains the speaker's phone HMMs on the ``train_ids`` utterances starting
    from it (:func:`synth.fitting.phone_hmm.train_phone_hmm`) and re-segments every
    utterance with them (:func:`synth.fitting.phone_hmm.align_phones`).  Each
    utterance is aligned in a fresh interpreter, so that its file depends on its own inputs
    only (module notes).

    Parameters
    ----------
    grid_dir : path-like
        Folder with ``index.csv``, ``tracks/<id>.align`` and (for ``"dtw"``
        and ``"hmm"``) ``audio/<id>.flac``.
    out_dir : path-like
        Created if missing.
    method : {"hmm", "dtw", "proportional"}
    train_ids : sequence of str, optional
        ``"hmm"`` only: the utterances the HMMs are trained on (default: all
        of them).  The experiment passes its fitting set, so the held-out
        utterances' alignments come from models that never heard them.
    progress : callable, optional
        Called as ``progress(done, total)``: after each utterance (twice per
        utterance for ``"hmm"``, plus once per training round).
    workers : int, optional
        Worker processes (default: the number of CPUs, at most 4).

    Returns
    -------
    list of Path
        The files written, in index order.

    Raises
    ------
    InputError
        Bad method, worker count or training ids, unreadable inputs.
    OutputError
        If a file cannot be written (files already written stay complete).
    """
    workers = _check_options(method=method, train_ids=train_ids, workers=workers)
    grid = Path(grid_dir).resolve()
    utterances = read_grid_index(grid)
    ids = [u.id for u in utterances]
    _check_train_ids(train_ids, ids, grid)
    out = _output_folder(out_dir)
    n = len(utterances)
    total = n if method != "hmm" else 2 * n + phone_hmm.DEFAULT_ITERATIONS
    audio: dict[str, tuple[np.ndarray, int]] = {}
    timelines: list[Timeline] = []
    written: list[Path] = []
    context = multiprocessing.get_context("spawn")
    with context.Pool(processes=min(workers, n), maxtasksperchild=1) as pool:
        # imap keeps index order; each task runs in a new child (maxtasksperchild=1).
        done = pool.imap(_align_in_worker, _tasks(grid, utterances, method=method, keep_audio=audio))
        for k, (utt, timeline) in enumerate(zip(utterances, done), start=1):
            if method == "hmm":
                timelines.append(timeline)
            else:
                written.append(_write_one(out, utt.id, timeline))
            if progress is not None:
                progress(k, total)
    if method != "hmm":
        return written
    return _realign_with_hmms(out, ids, timelines, audio, train_ids=train_ids, progress=progress, total=total)


def _check_options(*, method: str, train_ids: Sequence[str] | None, workers: int | None) -> int:
    """The worker count (default: the CPUs, at most 4), after checking the options."""
    if method not in METHODS:
        raise InputError(f"method={method!r}; expected one of {', '.join(METHODS)}")
    if train_ids is not None and method != "hmm":
        raise InputError(f"train_ids go with method='hmm'; method={method!r} learns nothing")
    if workers is None:
        workers = max(1, min(4, os.cpu_count() or 1))
    if not isinstance(workers, int) or isinstance(workers, bool) or workers < 1:
        raise InputError(f"workers={workers!r}; expected a positive integer")
    return workers


def _check_train_ids(train_ids: Sequence[str] | None, ids: list[str], grid: Path) -> None:
    if train_ids is None:
        return
    unknown = sorted(set(train_ids) - set(ids))
    if unknown:
        raise InputError(f"train_ids {unknown[:5]!r} are not utterances of {str(grid / 'index.csv')!r}; "
                         "expected a subset of its ids")
    if not train_ids:
        raise InputError(f"train_ids is empty; the HMMs need at least one of the {len(ids)} utterances of "
                         f"{str(grid / 'index.csv')!r} to learn from")


def _output_folder(out_dir: str | os.PathLike) -> Path:
    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"cannot create output folder {str(out)!r}: {exc.strerror or exc}") from exc
    return out


def _tasks(grid: Path, utterances: Sequence[GridUtterance], *, method: str,
           keep_audio: dict[str, tuple[np.ndarray, int]]) -> Iterator[tuple]:
    """The pool's tasks, read as the pool asks for them (it reads ahead only as far as it has work).

    ``"hmm"`` starts from ``"dtw"``, and keeps each recording in ``keep_audio`` for the HMMs.
    """
    from ..output.audio import read_audio  # deferred: see align_grid_utterance

    base = "dtw" if method == "hmm" else method
    for utt in utterances:
        words = read_word_alignment(grid / "tracks" / f"{utt.id}.align")
        if base == "dtw":
            samples, sr = read_audio(grid / "audio" / f"{utt.id}.flac")
            if method == "hmm":
                keep_audio[utt.id] = (samples, sr)
        else:
            samples, sr = None, None
        yield base, words, samples, sr


def _realign_with_hmms(out: Path, ids: list[str], timelines: list[Timeline],
                       audio: dict[str, tuple[np.ndarray, int]], *, train_ids: Sequence[str] | None,
                       progress: Progress | None, total: int) -> list[Path]:
    """Train the speaker's HMMs on the DTW ``timelines`` of ``train_ids`` and write every utterance re-segmented."""
    n = len(ids)
    feats = {uid: phone_hmm.features(samples, sample_rate_hz=sr) for uid, (samples, sr) in audio.items()}
    train = set(ids if train_ids is None else train_ids)
    model = phone_hmm.train_phone_hmm(
        [(feats[uid], tl) for uid, tl in zip(ids, timelines) if uid in train],
        progress=None if progress is None else (lambda done, _: progress(n + done, total)))
    logger.info("phone HMMs trained on %d utterances", len(train))
    written: list[Path] = []
    for k, (uid, tl) in enumerate(zip(ids, timelines), start=1):
        written.append(_write_one(out, uid, phone_hmm.align_phones(model, feats[uid], tl)))
        if progress is not None:
            progress(n + phone_hmm.DEFAULT_ITERATIONS + k, total)
    return written


def _write_one(out: Path, uid: str, timeline: Timeline) -> Path:
    target = out / f"{uid}.lab"
    write_lab(target, timeline)
    logger.debug("wrote %s (%d phones)", target, len(timeline.phones))
    return target
