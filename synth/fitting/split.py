"""GRID s1 for the viseme build and the experiment: the utterance ids, the fitting / held-out split,
the repository's alignments and one utterance's track and phones.

The split is deterministic (:func:`split_ids`): the viseme build (:mod:`synth.fitting.build`)
and its refinement (:mod:`synth.fitting.refine`) see the fitting set only, the paper's
experiment (:mod:`synth.fitting.experiment`) the held-out set.
"""
from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import yaml

from ..core.data import CHECKOUT_DIR
from ..core.errors import DataFileError, InputError, OutputError
from ..core.fileio import atomic_output
from ..core.timeline import Timeline
from ..formats import read_timing
from .tracks import LipTrack, read_track

#: Phoneme alignments of GRID s1 (synth.fitting.grid.write_grid_alignments), in the repository.
DEFAULT_PHONES_DIR = CHECKOUT_DIR / "data" / "grid_s1" / "phones"

#: Every ``HOLDOUT_EVERY``-th utterance of the sorted ids (starting with the first) is held
#: out: 40 of GRID s1's 240.
HOLDOUT_EVERY = 6
SPLIT_RULE = "ids sorted; index i (0-based) held out when i % 6 == 0, fitted otherwise"


@dataclass(frozen=True)
class Split:
    """Fitting and held-out utterance ids (sorted)."""

    fitting: tuple[str, ...]
    heldout: tuple[str, ...]
    rule: str = SPLIT_RULE


def split_ids(ids: Sequence[str], *, every: int = HOLDOUT_EVERY) -> Split:
    """Deterministic split: sorted ids, index ``i`` held out when ``i % every == 0``.

    Parameters
    ----------
    ids : sequence of str
        Utterance ids (any order; duplicates are an error).
    every : int
        Hold out one in ``every`` (>= 2).
    """
    ids = [str(i) for i in ids]
    if len(set(ids)) != len(ids):
        raise InputError(f"utterance ids contain duplicates; expected {len(ids)} distinct ids")
    if not (isinstance(every, int) and every >= 2):
        raise InputError(f"every = {every!r}; expected an integer >= 2")
    s = sorted(ids)
    return Split(fitting=tuple(x for i, x in enumerate(s) if i % every),
                 heldout=tuple(x for i, x in enumerate(s) if i % every == 0),
                 rule=SPLIT_RULE if every == HOLDOUT_EVERY else SPLIT_RULE.replace("6", str(every)))


def folds(ids: Sequence[str], k: int) -> list[tuple[tuple[str, ...], tuple[str, ...]]]:
    """Deterministic K-fold split for cross-validation over a set (the fitting set).

    Fold ``i`` holds out the sorted ids at indices ``i, i + k, i + 2k, ...`` (every id held
    out exactly once), and fits on the rest.

    Parameters
    ----------
    ids : sequence of str
        Utterance ids (any order; duplicates are an error).
    k : int
        Folds, 2 to ``len(ids)``.

    Returns
    -------
    list of (fit ids, held ids)
        ``k`` pairs of sorted tuples.
    """
    s = sorted(str(i) for i in ids)
    if len(set(s)) != len(s):
        raise InputError(f"utterance ids contain duplicates; expected {len(s)} distinct ids")
    if not (isinstance(k, int) and 2 <= k <= len(s)):
        raise InputError(f"k = {k!r}; expected an integer from 2 to the number of ids ({len(s)})")
    return [(tuple(x for j, x in enumerate(s) if j % k != i), tuple(s[i::k])) for i in range(k)]


def partition_folds(ids: Sequence[str], held: Sequence[Sequence[str]]) -> list[tuple[tuple[str, ...], tuple[str, ...]]]:
    """Cross-validation folds from a given partition: fold ``i`` holds out ``held[i]`` and
    fits on the rest (a fold fitted before, as its ids record, is then reused as it is).

    Parameters
    ----------
    ids : sequence of str
        Utterance ids (any order; duplicates are an error).
    held : sequence of sequence of str
        The held ids per fold: 2 or more nonempty, disjoint sets whose union is ``ids``.

    Returns
    -------
    list of (fit ids, held ids)
        One pair of sorted tuples per element of ``held``, as :func:`folds` returns them.
    """
    s = sorted(str(i) for i in ids)
    if len(set(s)) != len(s):
        raise InputError(f"utterance ids contain duplicates; expected {len(s)} distinct ids")
    groups = [sorted(str(i) for i in g) for g in held]
    if len(groups) < 2 or not all(groups):
        raise InputError(f"{len(groups)} held sets of sizes {[len(g) for g in groups]}; expected 2 or more nonempty")
    seen: dict[str, int] = {}
    for j, g in enumerate(groups):
        for x in g:
            if x in seen:
                raise InputError(f"id {x!r} is held out in folds {seen[x] + 1} and {j + 1}; expected disjoint folds")
            seen[x] = j
    stray, missing = sorted(set(seen) - set(s)), sorted(set(s) - set(seen))
    if stray or missing:
        raise InputError(f"held sets have {len(stray)} ids outside the set (e.g. {stray[:3]}) and miss "
                         f"{len(missing)} of its ids (e.g. {missing[:3]}); expected a partition of the set")
    return [(tuple(x for x in s if seen[x] != j), tuple(g)) for j, g in enumerate(groups)]


def grid_ids(grid_dir: str | os.PathLike) -> list[str]:
    """Utterance ids of a GRID folder (``index.csv``'s ``id`` column)."""
    index = Path(grid_dir) / "index.csv"
    try:
        lines = index.read_text(encoding="utf-8").splitlines()
    except OSError as exc:
        raise DataFileError(f"cannot read GRID index {str(index)!r}: {exc}") from exc
    if not lines or lines[0].split(",")[0] != "id":
        raise DataFileError(f"{str(index)!r} has no 'id' header column; expected a GRID index.csv")
    return [ln.split(",")[0] for ln in lines[1:] if ln.strip()]


def write_split(path: str | os.PathLike, split: Split) -> None:
    """Write a split as YAML (``rule``, ``fitting``, ``heldout``), atomically."""
    doc = {"rule": split.rule, "n_fitting": len(split.fitting), "n_heldout": len(split.heldout),
           "fitting": list(split.fitting), "heldout": list(split.heldout)}
    try:
        with atomic_output(path) as tmp:
            Path(tmp).write_text(yaml.safe_dump(doc, sort_keys=False, width=100), encoding="utf-8")
    except OSError as exc:
        raise OutputError(f"cannot write split {str(path)!r}: {exc}") from exc


def read_split(path: str | os.PathLike) -> Split:
    """Read a split written by :func:`write_split`."""
    try:
        doc = yaml.safe_load(Path(path).read_text(encoding="utf-8"))
        return Split(fitting=tuple(doc["fitting"]), heldout=tuple(doc["heldout"]), rule=str(doc["rule"]))
    except (OSError, yaml.YAMLError, KeyError, TypeError) as exc:
        raise DataFileError(f"cannot read split {str(path)!r}: {exc}; expected keys rule, fitting, heldout") from exc


def load_utterance(grid_dir: str | os.PathLike, phones_dir: str | os.PathLike, uid: str) -> tuple[LipTrack, Timeline]:
    """One GRID utterance: its lip track (``<grid_dir>/tracks/<uid>.csv``, with the ``.align``
    beside it when there is one) and its phone alignment (``<phones_dir>/<uid>.lab``)."""
    csv = Path(grid_dir) / "tracks" / f"{uid}.csv"
    align = csv.with_suffix(".align")
    track = read_track(csv, align=align if align.is_file() else None)
    timeline = read_timing(Path(phones_dir) / f"{uid}.lab")
    return track, timeline
