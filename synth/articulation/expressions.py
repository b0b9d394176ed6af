"""Facial expressions that sum with speech through the same muscle forces.

An expression is a named set of muscle contractions (speech controls, left and right
together).  ``say --expression smile=0.4,frown=0.2`` adds ``0.4 * smile + 0.2 * frown`` to
every control vector before the dynamics, so the blend is resolved by the forces in the
network, not by an ad hoc rule: the paper's argument for muscles over parameters (section 2).
"""
from __future__ import annotations

import math
from types import MappingProxyType

import numpy as np

from ..core.controls import ControlSpace
from ..core.errors import InputError

EXPRESSIONS = MappingProxyType({
    # zygomaticus major and levator anguli oris lift the corners; risorius widens
    "smile": MappingProxyType({"zygomaticus_major": 1.0, "levator_anguli_oris": 0.4, "risorius": 0.5}),
    # depressor anguli oris pulls the corners down; mentalis pushes up the chin and lower lip
    "frown": MappingProxyType({"depressor_anguli_oris": 0.8, "mentalis": 0.3, "depressor_labii_inferioris": 0.1}),
    # orbicularis oris purses the lips; mentalis protrudes the lower lip
    "pucker": MappingProxyType({"orbicularis_oris": 0.7, "mentalis": 0.3}),
    # levator labii superioris raises the upper lip (disgust)
    "sneer": MappingProxyType({"levator_labii_superioris": 0.8, "depressor_labii_inferioris": 0.2}),
})


#: The joint limit of expressions: their weights sum to at most this.  The closing bilabial's
#: press (synth.articulation.coarticulation.for_expression) saturates the orbicularis marginalis at a
#: total of 0.3 and keeps every P, B and M of tests/test_fidelity.py closing at 1x and 1.5x
#: the normal rate up to a total of 1 (each expression alone at 1, and pairs summing to 1).
#: Beyond it the lips are pulled harder than the sphincter can close them: smile=1 with
#: sneer=1 leaves the fitted B's equilibrium 0.6 mm open with the orbicularis marginalis at 1.
MAX_TOTAL_WEIGHT = 1.0


def check_expression(weights) -> dict[str, float]:
    """Validated expression weights: known names, each 0 to 1, summing to at most
    :data:`MAX_TOTAL_WEIGHT`.

    Parameters
    ----------
    weights : mapping of str -> float

    Returns
    -------
    dict of str -> float
    """
    try:
        items = dict(weights).items()
    except (TypeError, ValueError) as e:
        raise InputError(f"expression {weights!r} is not a mapping of names to weights") from e
    out: dict[str, float] = {}
    for name, value in items:
        if name not in EXPRESSIONS:
            raise InputError(f"expression {name!r} is unknown; expected one of {', '.join(EXPRESSIONS)}")
        try:
            weight = float(value)
        except (TypeError, ValueError) as e:
            raise InputError(f"expression weight {value!r} for {name} is not a number") from e
        if not (math.isfinite(weight) and 0.0 <= weight <= 1.0):
            raise InputError(f"expression weight {name}={weight} is out of range; expected 0 to 1")
        out[name] = weight
    total = sum(out.values())
    if total > MAX_TOTAL_WEIGHT + 1e-9:
        raise InputError(f"expression weights sum to {total:g} ({', '.join(f'{k}={v:g}' for k, v in out.items())}); "
                         f"expected at most {MAX_TOTAL_WEIGHT:g}, beyond which the lips cannot close for P, B and M")
    return out


def parse_expression(text: str | None) -> dict[str, float]:
    """``"smile=0.4,frown=0.2"`` -> ``{"smile": 0.4, "frown": 0.2}`` (weights 0..1, summing to at
    most :data:`MAX_TOTAL_WEIGHT`; a bare name weighs 1)."""
    if not text:
        return {}
    out: dict[str, float] = {}
    for item in text.split(","):
        name, sep, value = item.strip().partition("=")
        out[name.strip()] = value.strip() if sep else 1.0
    return check_expression(out)


def expression_full(controls: ControlSpace, weights: dict[str, float]) -> np.ndarray | None:
    """The full per-side activation (n_full,) of weighted expressions, or None for none."""
    if not weights:
        return None
    u = np.zeros(controls.size)
    for name, w in weights.items():
        for control, value in EXPRESSIONS[name].items():
            u[controls.index(control)] += w * value
    full = controls.expand(u)
    full[-1] = 0.0  # expressions do not move the jaw
    return full
