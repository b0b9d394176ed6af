"""Trial lists: Latin-square assignment of conditions to lists, seeded per-participant orders
with no item twice in a row."""
from __future__ import annotations

from collections import Counter
from collections.abc import Hashable, Sequence

import numpy as np

from ..core.errors import InputError


def latin_square_lists(cells: Sequence[tuple[Hashable, Hashable, Hashable]]) -> list[list[int]]:
    """Assign (block, item, condition) cells to lists, Latin-square fashion within each block.

    In a block with items sorted as i = 0..I-1 and conditions c = 0..C-1 (first-seen order),
    list L holds item i in condition ``(i + L) % C``; so every list has each of the block's
    items once, and over C lists every item meets every condition once.  There are as many
    lists as the largest block has conditions.  Cells that were not planned are skipped;
    several stimuli in one cell (repetitions) stay together.

    Returns
    -------
    list of list of int
        Per list, the indices into ``cells`` it holds.
    """
    blocks: dict = {}
    for k, (block, item, cond) in enumerate(cells):
        b = blocks.setdefault(block, {"items": {}, "conds": {}, "where": {}})
        b["items"][item] = None
        b["conds"][cond] = None
        b["where"].setdefault((item, cond), []).append(k)
    n_lists = max((len(b["conds"]) for b in blocks.values()), default=0)
    out = []
    for L in range(n_lists):
        chosen: list[int] = []
        for b in blocks.values():
            conds = list(b["conds"])
            for i, item in enumerate(sorted(b["items"], key=str)):
                chosen += b["where"].get((item, conds[(i + L) % len(conds)]), [])
        out.append(sorted(chosen))
    return out


def _feasible(counts: Counter, last) -> bool:
    n = sum(counts.values())
    return all(c <= (n - c) + (0 if key == last else 1) for key, c in counts.items() if c)


def order_without_repeats(keys: Sequence[Hashable], *, rng: np.random.Generator) -> list[int]:
    """A random order of ``keys`` (indices) with no key twice in a row.

    Each step picks uniformly among the positions whose key differs from the previous one
    and leaves a remainder that can still be ordered (no key more than one over half).

    Raises
    ------
    InputError
        If no such order exists (one key fills more than half the positions, plus one).
    """
    pending: dict = {}
    for k, key in enumerate(keys):
        pending.setdefault(key, []).append(k)
    for key in pending:
        rng.shuffle(pending[key])
    counts = Counter({key: len(v) for key, v in pending.items()})
    if not _feasible(counts, None):
        key, c = counts.most_common(1)[0]
        raise InputError(f"item {key!r} is {c} of {len(keys)} trials; no order avoids it twice in a row")
    order: list[int] = []
    last = None
    for _ in range(len(keys)):
        options = []
        for key in sorted(pending, key=str):
            if key == last or not counts[key]:
                continue
            counts[key] -= 1
            if _feasible(counts, key):
                options += [key] * (counts[key] + 1)  # weight by what is left: uniform over trials
            counts[key] += 1
        key = options[int(rng.integers(len(options)))]
        counts[key] -= 1
        order.append(pending[key].pop())
        last = key
    return order
