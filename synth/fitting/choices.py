"""The record of every modelling and fitting choice: what was chosen, against what, on which set.

``data/grid_s1/choices.yaml`` (beside the split) is hand-maintained: one entry per choice, with
the alternatives, the figure it was chosen on and the set that figure comes from (:data:`SETS`).
The 40 utterances of the split's ``heldout`` list chose several of them, so they are the
*development* set (``dev``), and their figures are development figures.  :func:`load_choices`
reads and validates the file; :func:`choices_table` renders it as the Markdown table of
docs/fidelity.md.
"""
from __future__ import annotations

import os
from dataclasses import dataclass

from ..core.data import CHECKOUT_DIR, Checker, load_yaml

#: The packaged record.
DEFAULT_CHOICES = CHECKOUT_DIR / "data" / "grid_s1" / "choices.yaml"
FORMAT = "musclemouth-choices"
#: Where a choice was made: on the 200 fitting utterances, on a named part of them, by
#: cross-validation over the fitting folds, on the 40 dev utterances (or on data that includes
#: them), by hand against a stated check (no speaker data), or taken from the literature.
SETS = ("fitting", "fitting-subset", "cv", "dev", "hand-set", "literature")
REQUIRED = ("id", "choice", "value", "alternatives", "figure", "set", "where")
OPTIONAL = ("note",)


@dataclass(frozen=True)
class Choice:
    """One recorded choice.

    Attributes
    ----------
    id : str
        Unique key (lower case, hyphens).
    choice : str
        What was chosen.
    value : str
        What it is now.
    alternatives : tuple of str
        What it was chosen against (may be empty for a choice with none measured).
    figure : str
        The figure it was chosen on.
    set : str
        One of :data:`SETS`.
    where : str
        Where it lives (module, constant, doc section).
    note : str
    """

    id: str
    choice: str
    value: str
    alternatives: tuple[str, ...]
    figure: str
    set: str
    where: str
    note: str = ""


def _entry(c: Checker, i: int, seen: set) -> Choice:
    """Entry ``i`` of ``choices``, validated; errors name it by position and id."""
    doc, path = c.doc, ("choices", i)
    raw = c.get(path)
    name = f"choice {i}" + (f" ({raw['id']!r})" if isinstance(raw, dict) and "id" in raw else "")
    keys = f"the keys {', '.join(REQUIRED)} (and optionally {', '.join(OPTIONAL)})"
    if not isinstance(raw, dict):
        raise doc.error(path, f"{name} is {type(raw).__name__} {raw!r}; expected a mapping with {keys}")
    unknown = [k for k in raw if k not in REQUIRED + OPTIONAL]
    missing = [k for k in REQUIRED if k not in raw]
    if unknown or missing:
        what = "; ".join(s for s in (f"unknown key(s) {', '.join(map(repr, unknown))}" if unknown else "",
                                     f"missing {', '.join(missing)}" if missing else "") if s)
        raise doc.error(path, f"{name}: {what}; expected {keys}")
    for key in REQUIRED + OPTIONAL:
        value = raw.get(key, "")
        if key == "alternatives":
            if not isinstance(value, list) or not all(isinstance(a, str) and a.strip() for a in value):
                raise doc.error(path + (key,), f"{name}: alternatives {value!r}; expected a list of non-empty strings")
        elif not isinstance(value, str) or (key in REQUIRED and not value.strip()):
            raise doc.error(path + (key,), f"{name}: {key} {value!r}; expected a non-empty string")
    if raw["set"] not in SETS:
        raise doc.error(path + ("set",), f"{name}: set {raw['set']!r}; expected one of {', '.join(SETS)}")
    if raw["id"] in seen:
        raise doc.error(path + ("id",), f"{name}: id {raw['id']!r} is used twice; expected unique ids")
    seen.add(raw["id"])
    return Choice(id=raw["id"], choice=raw["choice"], value=raw["value"], alternatives=tuple(raw["alternatives"]),
                  figure=raw["figure"], set=raw["set"], where=raw["where"], note=raw.get("note", ""))


def load_choices(path: str | os.PathLike | None = None) -> tuple[Choice, ...]:
    """Read and validate a choices file (default: :data:`DEFAULT_CHOICES`).

    Raises
    ------
    DataFileError
        Not readable or not YAML; not ``format: musclemouth-choices``, ``version: 1``; an
        entry with a missing or unknown key, a non-string field, a ``set`` outside :data:`SETS`
        or a repeated ``id`` (the message names the entry and what was expected).
    """
    source = DEFAULT_CHOICES if path is None else path
    doc = load_yaml(source, source=str(source))
    c = Checker(doc)
    c.mapping((), allowed=("format", "version", "choices"))
    c.string(("format",), choices=(FORMAT,))
    if c.get(("version",)) != 1:
        raise doc.error(("version",), f"version {c.get(('version',))!r}; expected 1")
    entries = c.get(("choices",))
    if not isinstance(entries, list) or not entries:
        raise doc.error(("choices",), f"choices is {entries!r}; expected a non-empty list of entries")
    seen: set = set()
    return tuple(_entry(c, i, seen) for i in range(len(entries)))


def choices_table(choices: tuple[Choice, ...], *, sets: tuple[str, ...] = SETS) -> str:
    """A Markdown table of the choices (choice, value, set, figure) whose set is in ``sets``,
    grouped by set in :data:`SETS` order."""
    rows = ["| choice | value | set | chosen on |", "| --- | --- | --- | --- |"]
    for s in (s for s in SETS if s in sets):
        rows += ["| " + " | ".join(cell.replace("|", "\\|").replace("\n", " ")
                                   for cell in (ch.choice, ch.value, ch.set, ch.figure)) + " |"
                 for ch in choices if ch.set == s]
    return "\n".join(rows) + "\n"


def choices_by_set(choices: tuple[Choice, ...]) -> str:
    """A short Markdown table: each set of :data:`SETS`, its number of choices, and their ids
    (docs/fidelity.md#where-each-choice-was-made)."""
    rows = ["| set | choices | ids |", "| --- | --- | --- |"]
    for s in SETS:
        ids = [ch.id for ch in choices if ch.set == s]
        rows.append(f"| {s} | {len(ids)} | {', '.join(ids) or '-'} |")
    return "\n".join(rows) + "\n"
