"""Control vectors and control schedules.

The model is driven by an *input vector* (the paper's term): one contraction in [0, 1] per
muscle (left and right separately) plus the jaw opening in millimetres.  For speech, left
and right muscles of a pair share one control; :class:`ControlSpace` maps that symmetric
*speech* vector onto the full, possibly asymmetric, *muscle* vector.

A :class:`ControlSchedule` is the stage boundary between visemes/coarticulation and the
dynamics: a piecewise-constant sequence of speech vectors switched at given times.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from .data import MODEL_PACKAGE, Checker, load_yaml, resource_path
from .errors import InputError

JAW = "jaw_mm"
#: The speech control of the orbicularis oris' marginal part (pars marginalis), which presses
#: the lip margins together; per side it is ``orbicularis_marginalis_left`` / ``_right``.
MARGINALIS = "orbicularis_marginalis"

#: Joint limit: the summed activation of one side's muscles (its radial muscles and its two
#: orbicularis oris sections) may not exceed this.  Found by sampling random per-side vectors
#: within bounds (tests/test_contact.py): beyond it, extreme combinations (a corner pulled
#: sideways by buccinator while its orbicularis section contracts and the jaw is wide open)
#: fold a surface cell at the corner.  Speech visemes stay well below it (about 1 per side).
MAX_SIDE_ACTIVATION = 2.0

#: The activation time constants (s) of the model file's ``dynamics`` section, for
#: :func:`activation_rise`: muscles rising and falling, jaw opening and closing.
ACTIVATION_KEYS = ("activation_rise_s", "activation_fall_s", "jaw_rise_s", "jaw_fall_s")
ACTIVATION_RANGE_S = (0.0, 0.5)
#: The hand-set values, where a section leaves a key out (docs/model.md, "Activation rise").
HAND_SET_ACTIVATION_S = {"activation_rise_s": 0.03, "activation_fall_s": 0.03, "jaw_rise_s": 0.01,
                         "jaw_fall_s": 0.01}


def read_activation_times(checker: Checker, section: tuple = ("dynamics",)) -> dict[str, float]:
    """The activation time constants of a model file's ``section`` (each in
    :data:`ACTIVATION_RANGE_S`, a missing one hand-set); shared by the model's loader
    (:func:`synth.model.spec.load_muscle_model`) and :func:`packaged_activation_times`."""
    lo, hi = ACTIVATION_RANGE_S
    return {k: checker.number(section + (k,), lo=lo, hi=hi, default=HAND_SET_ACTIVATION_S[k])
            for k in ACTIVATION_KEYS}


def packaged_activation_times(path=None) -> dict[str, float]:
    """The packaged ``muscle_model.yaml``'s (or ``path``'s) activation time constants (s), by
    key of :data:`ACTIVATION_KEYS`: the coarticulation's defaults, so that the one file records
    what runs (its other sections are read by :func:`synth.model.spec.load_muscle_model`)."""
    doc = load_yaml(path if path is not None else resource_path(MODEL_PACKAGE, "muscle_model.yaml"),
                    source=str(path) if path is not None else "muscle_model.yaml")
    c = Checker(doc)
    if not c.mapping(("dynamics",), default=None):
        return dict(HAND_SET_ACTIVATION_S)
    return read_activation_times(c)


@dataclass(frozen=True)
class ControlSpace:
    """Names, ranges and the symmetric-to-full mapping of the model's controls.

    Attributes
    ----------
    names : tuple of str
        Speech controls (left/right pairs merged), e.g. ``"risorius"``, ..., ``"jaw_mm"``.
    lower, upper : ndarray, shape (n_controls,)
        Bounds: 0..1 for muscles, millimetres for the jaw.
    full_names : tuple of str
        Per-side controls, e.g. ``"risorius_left"``, ..., ``"jaw_mm"`` (last).
    expand_matrix : ndarray, shape (n_full, n_controls)
        ``full = expand_matrix @ speech``.
    """

    names: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    full_names: tuple[str, ...]
    expand_matrix: np.ndarray = field(repr=False)

    @property
    def size(self) -> int:
        return len(self.names)

    @property
    def full_size(self) -> int:
        return len(self.full_names)

    def index(self, name: str) -> int:
        try:
            return self.names.index(name)
        except ValueError:
            raise InputError(f"unknown control {name!r}; expected one of {', '.join(self.names)}") from None

    def rest(self) -> np.ndarray:
        """The rest vector: every muscle relaxed, jaw closed."""
        return np.clip(np.zeros(self.size), self.lower, self.upper)

    def vector(self, values: Mapping[str, float] | None = None, **kwargs: float) -> np.ndarray:
        """A speech vector from named values (others at rest), validated against the bounds."""
        u = self.rest()
        for name, value in {**(values or {}), **kwargs}.items():
            u[self.index(name)] = float(value)
        self.check(u)
        return u

    def check(self, u: np.ndarray, *, what: str = "control vector") -> np.ndarray:
        """Raise InputError if ``u`` (shape (n_controls,)) is not finite and within bounds."""
        u = np.asarray(u, dtype=float)
        if u.shape != (self.size,):
            raise InputError(f"{what} has shape {u.shape}; expected ({self.size},) for controls {self.names}")
        bad = ~np.isfinite(u) | (u < self.lower - 1e-9) | (u > self.upper + 1e-9)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise InputError(
                f"{what}: {self.names[i]} = {u[i]!r} is out of range; expected {self.lower[i]} to {self.upper[i]}"
            )
        return u

    def clip(self, u: np.ndarray) -> np.ndarray:
        return np.clip(u, self.lower, self.upper)

    def expand(self, u: np.ndarray) -> np.ndarray:
        """Full per-side vector(s) from speech vector(s): shape (..., n_controls) -> (..., n_full)."""
        return np.asarray(u, float) @ self.expand_matrix.T

    def reduce(self, u_full: np.ndarray) -> np.ndarray:
        """The speech vector(s) whose expansion is nearest ``u_full``: shape (..., n_full) ->
        (..., n_controls); a left/right pair gets the mean of its sides (exact for symmetric input)."""
        return np.asarray(u_full, float) @ np.linalg.pinv(self.expand_matrix).T

    def in_force(self, u_full: np.ndarray, extra_full: np.ndarray | None = None) -> np.ndarray:
        """The full vector that drives the model (shape (n_full,)): ``u_full`` plus ``extra_full``
        (an expression), with the bounds and the joint limit applied (:meth:`limit_full`)."""
        return self.limit_full(u_full if extra_full is None else np.asarray(u_full, float) + extra_full)

    def limit_full(self, u_full: np.ndarray) -> np.ndarray:
        """Enforce the bounds and the joint limit on a full vector (shape (n_full,)).

        Each entry is clipped to its bounds (muscles 0..1, the jaw to its range); a side whose
        summed activation exceeds :data:`MAX_SIDE_ACTIVATION` is scaled down to it, keeping
        the proportions between its muscles.
        """
        u = np.asarray(u_full, float).copy()
        u[:-1] = np.clip(u[:-1], 0.0, 1.0)
        u[-1] = np.clip(u[-1], self.lower[-1], self.upper[-1])
        for side in (self._left, ~self._left):
            total = u[:-1][side].sum()
            if total > MAX_SIDE_ACTIVATION:
                u[:-1][side] *= MAX_SIDE_ACTIVATION / total
        return u

    @property
    def _left(self) -> np.ndarray:
        return np.array([n.endswith("_left") for n in self.full_names[:-1]])


@dataclass(frozen=True)
class ControlSchedule:
    """A piecewise-constant control schedule.

    Attributes
    ----------
    times_s : ndarray, shape (k,)
        Switch times, strictly increasing; the first is the schedule start (usually 0).
    values : ndarray, shape (k, n_controls)
        ``values[i]`` holds from ``times_s[i]`` until ``times_s[i+1]`` (the last one forever).
    names : tuple of str
        Control names (a :class:`ControlSpace`'s ``names``).
    labels : tuple of str
        What each segment is (a phoneme, ``"sil"``), for logging and exports.
    """

    times_s: np.ndarray
    values: np.ndarray
    names: tuple[str, ...]
    labels: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        t = np.asarray(self.times_s, float)
        v = np.asarray(self.values, float)
        if t.ndim != 1 or v.shape != (t.size, len(self.names)) or t.size == 0:
            raise InputError(
                f"control schedule shapes times {t.shape}, values {v.shape} do not match "
                f"(expected (k,) and (k, {len(self.names)}), k >= 1)"
            )
        if np.any(np.diff(t) < 0) or not np.all(np.isfinite(t)) or not np.all(np.isfinite(v)):
            raise InputError("control schedule times must be finite and non-decreasing, values finite")
        t.setflags(write=False)
        v.setflags(write=False)
        object.__setattr__(self, "times_s", t)
        object.__setattr__(self, "values", v)
        labels = tuple(self.labels) if self.labels else ("",) * t.size
        object.__setattr__(self, "labels", labels)

    def at(self, t_s: float) -> np.ndarray:
        """The control vector in force at ``t_s`` (shape (n_controls,))."""
        i = max(int(np.searchsorted(self.times_s, t_s, side="right")) - 1, 0)
        return self.values[i]

    def index_at(self, t_s: float) -> int:
        return max(int(np.searchsorted(self.times_s, t_s, side="right")) - 1, 0)

    @classmethod
    def constant(cls, u: np.ndarray, names: tuple[str, ...]) -> "ControlSchedule":
        return cls(np.array([0.0]), np.asarray(u, float)[None, :], names, ("hold",))

    @classmethod
    def step(cls, u0: np.ndarray, u1: np.ndarray, t_step_s: float, names: tuple[str, ...]) -> "ControlSchedule":
        return cls(np.array([0.0, t_step_s]), np.vstack([u0, u1]), names, ("before", "after"))


def activation_rise(schedule: ControlSchedule, *, rise_s: float, jaw_rise_s: float = 0.0, sample_s: float = 0.01,
                    initial: np.ndarray | None = None, fall_s: float | None = None,
                    jaw_fall_s: float | None = None) -> ControlSchedule:
    """The muscle activations that follow a schedule of neural commands.

    A muscle's force does not follow its command at once: activation rises and falls with a
    time constant of some tens of ms (excitation-contraction coupling), and a muscle contracts
    faster than it relaxes.  Every muscle control is passed through a first-order lag
    ``da/dt = (u - a) / tau`` with ``tau = rise_s`` while the command is above the activation
    and ``fall_s`` while it is below, exactly for the piecewise-constant commands (on an
    interval of constant command the activation moves monotonically towards it, so one time
    constant holds throughout); the jaw control (an opening in mm, which the jaw body follows
    through its own stiff spring) through one of ``jaw_rise_s`` opening and ``jaw_fall_s``
    closing (0: unfiltered).  The result is piecewise constant again: on every interval of the
    original switches refined to ``sample_s``, the mean activation over that interval.

    Parameters
    ----------
    schedule : ControlSchedule
        Neural commands; the jaw is the control named :data:`JAW`.
    rise_s, jaw_rise_s : float
        Time constants (s, >= 0) of a rising activation, of the muscles and of the jaw;
        all four 0 returns ``schedule``.
    sample_s : float
        Longest interval of the result (s, > 0).  Every knot costs the simulator a new
        Jacobian: at 5 ms, a 3 s inertia schedule took 2.4x as long to simulate as without the
        rise; at 10 ms (the dominance schedule's own spacing) no longer than the dominance
        schedule alone, and the step overshoots of tests/test_dynamics.py were unchanged.
    initial : ndarray, shape (n_controls,), optional
        The activations at the schedule's start (default: its first command, at rest).
    fall_s, jaw_fall_s : float, optional
        Time constants (s, >= 0) of a falling activation (default: ``rise_s``, ``jaw_rise_s``).

    Returns
    -------
    ControlSchedule
        Knots: the original switches, refined to ``sample_s``, and continued for 6 of the
        longest time constants past the last switch, after which the last command holds.
    """
    fall_s = rise_s if fall_s is None else fall_s
    jaw_fall_s = jaw_rise_s if jaw_fall_s is None else jaw_fall_s
    for name, value in (("rise_s", rise_s), ("jaw_rise_s", jaw_rise_s), ("fall_s", fall_s),
                        ("jaw_fall_s", jaw_fall_s)):
        if not (np.isfinite(value) and value >= 0):
            raise InputError(f"{name} = {value!r}; expected a finite time constant >= 0 s")
    if not (np.isfinite(sample_s) and sample_s > 0):
        raise InputError(f"sample_s = {sample_s!r}; expected a finite interval > 0 s")
    if rise_s == 0 and jaw_rise_s == 0 and fall_s == 0 and jaw_fall_s == 0:
        return schedule
    is_jaw = np.array(schedule.names) == JAW
    tau_up = np.where(is_jaw, float(jaw_rise_s), float(rise_s))
    tau_down = np.where(is_jaw, float(jaw_fall_s), float(fall_s))
    t = schedule.times_s
    end = float(t[-1]) + 6.0 * float(max(tau_up.max(), tau_down.max()))
    grid = np.union1d(t, np.arange(float(t[0]), end, sample_s))
    idx = np.searchsorted(t, grid, side="right") - 1
    u = schedule.values[idx]
    a = np.array(schedule.values[0] if initial is None else initial, float)
    if a.shape != (len(schedule.names),):
        raise InputError(f"initial activations have shape {a.shape}; expected ({len(schedule.names)},)")
    h = np.diff(np.append(grid, end))
    out = np.empty((grid.size + 1, u.shape[1]))
    for k in range(grid.size):
        tau = np.where(u[k] >= a, tau_up, tau_down)
        lagged = tau > 0
        if h[k] <= 0:
            out[k] = np.where(lagged, a, u[k])
            continue
        safe_tau = np.where(lagged, tau, 1.0)
        decay = np.where(lagged, np.exp(-h[k] / safe_tau), 0.0)
        out[k] = u[k] + (a - u[k]) * np.where(lagged, safe_tau / h[k] * (1.0 - decay), 0.0)
        a = u[k] + (a - u[k]) * decay
    out[-1] = schedule.values[-1]
    labels = tuple(schedule.labels[i] for i in idx) + (schedule.labels[-1],)
    return ControlSchedule(np.append(grid, end), out, schedule.names, labels)
