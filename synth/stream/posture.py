"""What an :class:`~synth.stream.animator.Animator` hands out: the :class:`Posture` at an
instant, and its work counters (:class:`AnimatorStats`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.landmarks import POINT_NAMES


@dataclass(frozen=True, eq=False)
class Posture:
    """The mouth at one instant.

    Attributes
    ----------
    time_s : float
        The instant asked for, on the audio clock.
    positions_mm : ndarray, shape (n_bodies, 2)
        Every body's position (read-only).
    points_mm : ndarray, shape (7, 2)
        The seven points of :data:`synth.core.landmarks.POINT_NAMES` (read-only).
    controls : ndarray, shape (n_controls,)
        The speech control vector in force at ``time_s`` (for a full per-side vector given to
        :meth:`~synth.stream.animator.Animator.step`, its least-squares speech vector: each
        left/right pair's mean), without the expression, which the model adds to it.
    phoneme : str or None
        The phoneme heard at ``time_s`` (``"sil"`` between and after phones); a schedule's
        segment label; None when driven by :meth:`~synth.stream.animator.Animator.step`.
    final : bool
        False if later input may still change this posture (see the look-ahead policy in
        :mod:`synth.stream`).
    """

    time_s: float
    positions_mm: np.ndarray
    points_mm: np.ndarray
    controls: np.ndarray
    phoneme: str | None
    final: bool = True

    def points_dict(self) -> dict[str, tuple[float, float]]:
        """The seven points by name, ``{"corner_left": (x_mm, y_mm), ...}``."""
        return {n: (float(p[0]), float(p[1])) for n, p in zip(POINT_NAMES, self.points_mm)}


@dataclass(frozen=True)
class AnimatorStats:
    """Work counters of an :class:`~synth.stream.animator.Animator` (for tests, benchmarks and logs).

    Attributes
    ----------
    intervals : int
        Grid intervals integrated (frontier and replays).
    forks : int
        Integrations from a grid state to an instant off the grid.
    rebuilds : int
        Control schedules rebuilt for newly arrived phones.
    rollbacks : int
        Times the frontier was moved back because new phones changed controls it had used.
    late_phones : int
        Rebuilds that changed controls at or before an instant already handed out.
    finals_changed : int
        Rebuilds that changed controls before the final horizon (a rule looking further ahead
        than ``lookahead_s``; logged as a warning).
    cached_states : int
        States in the ring now (at most ``max_cached_states``).
    """

    intervals: int = 0
    forks: int = 0
    rebuilds: int = 0
    rollbacks: int = 0
    late_phones: int = 0
    finals_changed: int = 0
    cached_states: int = 0

