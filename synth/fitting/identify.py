"""The model's dynamics identified from real motion, by analysis by synthesis (GRID s1).

The mechanics and the activation time constants of ``muscle_model.yaml`` were set by hand;
this module measures them on the speaker's trajectories, with the viseme table held fixed
(the first half of an alternation with the viseme build).  The model is driven as ``say``
drives it (:func:`synth.fitting.drive.utterance_drive`: the default coarticulation, the
table's articulatory timing) over fitting utterances, and the objective (:data:`OBJECTIVES`) is
the squared error per valid 25 fps frame (mm², the mean over residuals) of the outer-lip
aperture and the lower-lip height (``lips``), or of the four measures the fidelity is scored
on, width and inner aperture included, plus a closure term (``measures``): per P, B and M, the
least inner aperture at 100 fps inside it beyond :data:`CLOSED_MM`, weighted by
:data:`CLOSURE_WEIGHT`.

The knobs (:data:`KNOBS`) are the ``dynamics`` section's keys (:mod:`synth.model.spec`),
searched in log-parameters by a coordinate search with a small budget on a subset of the
fitting set, then confirmed on all of it.  Around the optimum, the curvature of the objective
(central differences: the Gauss-Newton Hessian from the residuals' Jacobian, and the
diagonal second differences) and a 1-D profile of each knob say which of them the data
determine.  :func:`write_dynamics` writes the section, with its provenance, atomically.
"""
from __future__ import annotations

import logging
import math
import re
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from contextlib import nullcontext
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import yaml

from ..articulation import coarticulation
from ..articulation.visemes import VisemeTable, load_visemes
from ..core.errors import DataFileError, InputError, OutputError
from ..core.fileio import atomic_output
from ..core.landmarks import inner_aperture_mm, lower_lip_y_mm, outer_aperture_mm, width_mm
from ..model.dynamics import simulate
from ..model.geometry import build_network
from ..model.modes import equilibrium_damping_ratios
from ..model.spec import (
    DYNAMICS_SCALES, DYNAMICS_TIME_RANGE_S, DYNAMICS_TIMES, DynamicsSpec, ModelSpec, apply_dynamics,
    load_muscle_model,
)
from .arms import CLOSED_MM, sample_grid
from .drive import utterance_drive
from .fit import network_for_track, rest_offset_mm
from .split import DEFAULT_PHONES_DIR, grid_ids, load_utterance, read_split, split_ids

log = logging.getLogger(__name__)

#: Each knob and the ``dynamics`` keys it sets: one damping scale moves the per-node and the
#: spring dashpots together (the data cannot tell them apart at 25 fps; both stay in the file).
KNOBS = {
    "damping_scale": ("node_damping_scale", "spring_damping_scale"),
    **{k: (k,) for k in DYNAMICS_SCALES if k not in ("node_damping_scale", "spring_damping_scale")},
    **{k: (k,) for k in DYNAMICS_TIMES},
}
#: The knobs identified by default.  The stiffness scales also move the visemes' equilibria,
#: which the fixed table was fitted on, so they are left to the alternation with the build.
DEFAULT_KNOBS = ("damping_scale", "mass_scale", "activation_rise_s", "activation_fall_s", "jaw_rise_s",
                 "jaw_fall_s", "jaw_frequency_scale")
#: Shortest time constant searched (s): log-parameters need a floor above 0.
MIN_TIME_S = 0.001

#: The smallest modal damping ratio a candidate may have at rest (docs/model.md, section 4
#: of the paper: the skin neither oscillates nor overshoots).  A heavier network with the same
#: dashpots, or a faster jaw, can fall below it; the search treats such a candidate as
#: infeasible, and :func:`write_dynamics` refuses to write one.
MIN_DAMPING_RATIO = 1.0


def rest_damping_ratio(spec: ModelSpec) -> float:
    """The smallest modal damping ratio of the network built from ``spec``, at rest."""
    net = build_network(spec)
    return float(np.min(equilibrium_damping_ratios(net, net.controls.rest())))


def keys_damping_ratio(spec: ModelSpec, vectors) -> float:
    """The smallest modal damping ratio over the equilibria of the distinct ``vectors`` (each
    (n_controls,)) on the network built from ``spec`` (inf for none)."""
    net = build_network(spec)
    distinct = {np.asarray(v, float).tobytes(): np.asarray(v, float) for v in vectors}
    return min((float(np.min(equilibrium_damping_ratios(net, u))) for u in distinct.values()), default=math.inf)


#: Log-step of the curvature (central differences, a factor 1.28) and the profile's points
#: (wider ones cost 2 evaluations per knob each).
CURVATURE_STEP = 0.25
PROFILE_STEPS = (-CURVATURE_STEP, CURVATURE_STEP)


def knob_values(dynamics: DynamicsSpec, knobs: Sequence[str]) -> np.ndarray:
    """The knobs' current values (a knob of several keys reads its first)."""
    _check_knobs(knobs)
    merged = {**dynamics.scales, **dynamics.times_s}
    return np.array([float(merged[KNOBS[k][0]]) for k in knobs])


def with_knobs(dynamics: DynamicsSpec, knobs: Sequence[str], values: Sequence[float],
               provenance: dict | None = None) -> DynamicsSpec:
    """``dynamics`` with each knob's keys set to its value (and ``provenance``, if given)."""
    _check_knobs(knobs)
    scales, times = dict(dynamics.scales), dict(dynamics.times_s)
    for k, v in zip(knobs, values):
        for key in KNOBS[k]:
            (scales if key in scales else times)[key] = float(v)
    return DynamicsSpec(scales=scales, times_s=times, provenance=dict(provenance or dynamics.provenance))


def knob_bounds(knobs: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
    """Each knob's range (the loader's), the time constants from :data:`MIN_TIME_S`."""
    lo = [DYNAMICS_SCALES[KNOBS[k][0]][0] if KNOBS[k][0] in DYNAMICS_SCALES else MIN_TIME_S for k in knobs]
    hi = [DYNAMICS_SCALES[KNOBS[k][0]][1] if KNOBS[k][0] in DYNAMICS_SCALES else DYNAMICS_TIME_RANGE_S[1]
          for k in knobs]
    return np.array(lo), np.array(hi)


def params_for(dynamics: DynamicsSpec, params: coarticulation.Params = coarticulation.DEFAULT) -> coarticulation.Params:
    """The coarticulation parameters with the section's activation time constants."""
    t = dynamics.times_s
    return replace(params, activation_rise_s=t["activation_rise_s"], activation_fall_s=t["activation_fall_s"],
                   jaw_rise_s=t["jaw_rise_s"], jaw_fall_s=t["jaw_fall_s"])


def _check_knobs(knobs: Sequence[str]) -> None:
    bad = [k for k in knobs if k not in KNOBS]
    if bad or not knobs or len(set(knobs)) != len(knobs):
        raise InputError(f"dynamics knobs {list(knobs)!r}; expected distinct names among {', '.join(KNOBS)}")


#: The objectives: ``lips`` sees the outer aperture and the lower-lip height; ``measures`` the
#: four fidelity measures (outer and inner aperture, width, lower lip) and the closures.
OBJECTIVES = ("lips", "measures")
#: The ``measures`` objective's measures, in the order of the residual vector.
OBJECTIVE_MEASURES = {"lips": {"outer_aperture": outer_aperture_mm, "lower_lip_y": lower_lip_y_mm},
                      "measures": {"outer_aperture": outer_aperture_mm, "inner_aperture": inner_aperture_mm,
                                   "width": width_mm, "lower_lip_y": lower_lip_y_mm}}
#: Weight of a bilabial's squared excess aperture (mm) against one frame-measure's squared
#: error: set by hand so that one P, B or M left 1 mm open costs about a tenth of a typical
#: utterance's summed squared error (~75 frames x 4 measures x ~3 mm²).
CLOSURE_WEIGHT = 100.0


def closure_excess(timeline, grid_s: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Per P, B and M of ``timeline`` (with a grid sample inside it): how far (mm, >= 0) its
    least inner aperture on the grid exceeds :data:`CLOSED_MM`; ``points`` (G, 7, 2) on ``grid_s``."""
    aperture = inner_aperture_mm(points)
    out = []
    for ph in timeline.phones:
        if ph.phoneme in coarticulation.BILABIALS:
            inside = (grid_s >= ph.start_s) & (grid_s < ph.end_s)
            if inside.any():
                out.append(max(0.0, float(aperture[inside].min()) - CLOSED_MM))
    return np.array(out)


def utterance_residuals(args) -> dict[str, np.ndarray]:
    """One utterance's residuals, per measure of ``OBJECTIVE_MEASURES[objective]``: model -
    measured (mm, shape (F,)) over its valid frames, the model driven as ``say`` drives it;
    for ``measures`` also ``closure``: ``sqrt(CLOSURE_WEIGHT)`` x :func:`closure_excess`."""
    grid_dir, phones_dir, uid, names, vectors, shifts_s, params, spec, objective = args
    fns = OBJECTIVE_MEASURES[objective]
    if objective == "lips":
        track, timeline, drive = utterance_drive(grid_dir, phones_dir, uid, names, vectors, shifts_s, params, spec)
        model = drive(timeline)
    else:
        track, timeline = load_utterance(grid_dir, phones_dir, uid)
        net = network_for_track(track.rest_mm, spec=spec)
        table = VisemeTable(names=tuple(names), vectors=vectors, boundary_shifts_s=shifts_s)
        grid, frames = sample_grid(timeline.duration_s, track.times_s[track.valid])
        schedule = coarticulation.control_schedule(timeline, table, params=params)
        points = net.landmarks(simulate(net, schedule, grid).positions_mm)
        model = points[frames] + rest_offset_mm(net, track.rest_mm)
    real = track.points_mm[track.valid]
    out = {name: fn(model) - fn(real) for name, fn in fns.items()}
    if objective != "lips":
        out["closure"] = math.sqrt(CLOSURE_WEIGHT) * closure_excess(timeline, grid, points)
    return out


class Objective:
    """The mean squared error (mm²) of a dynamics section over utterances, cached.

    Parameters
    ----------
    grid_dir, phones_dir : path
        GRID s1 (``tracks/``) and the phone alignments.
    uids : sequence of str
        The utterances (fitting set only).
    base : ModelSpec
        The model whose ``dynamics`` the knobs replace.
    knobs : sequence of str
        Names of :data:`KNOBS`, in the order of the log-parameter vectors.
    table_path : path, optional
        Viseme table (default: the packaged one), held fixed.
    pool : Executor, optional
        Runs the utterances (``map``); None: in this process.
    objective : str
        One of :data:`OBJECTIVES`.
    table : VisemeTable, optional
        The table held fixed, in place of ``table_path``'s.
    """

    def __init__(self, grid_dir, phones_dir, uids: Sequence[str], base: ModelSpec, knobs: Sequence[str], *,
                 table_path=None, pool=None, objective: str = "lips", table: VisemeTable | None = None):
        if objective not in OBJECTIVES:
            raise InputError(f"objective {objective!r}; expected one of {', '.join(OBJECTIVES)}")
        self.base, self.knobs, self.pool, self.objective = base, tuple(knobs), pool, objective
        self.lo, self.hi = knob_bounds(self.knobs)
        if table is None:
            table = load_visemes(build_network(base).controls, table_path)
        vectors = {p: np.array(v) for p, v in table.vectors.items()}
        self._job = (str(grid_dir), str(phones_dir), tuple(table.names), vectors, dict(table.boundary_shifts_s))
        self.uids = tuple(uids)
        self.cache: dict[tuple, list[dict]] = {}
        self._ratios: dict[tuple, float] = {}

    def dynamics(self, x: np.ndarray) -> DynamicsSpec:
        """The section of log-parameters ``x`` (clipped to the knobs' ranges)."""
        return with_knobs(self.base.dynamics, self.knobs, np.clip(np.exp(x), self.lo, self.hi))

    def residuals(self, x: np.ndarray) -> np.ndarray:
        """All utterances' :func:`utterance_residuals` at log-parameters ``x``, concatenated (mm)."""
        return np.concatenate([r for part in self.parts(x) for r in part.values()])

    def parts(self, x: np.ndarray) -> list[dict]:
        """Each utterance's :func:`utterance_residuals` at log-parameters ``x``."""
        key = tuple(np.round(np.asarray(x, float), 6))
        if key not in self.cache:
            dyn = self.dynamics(np.asarray(x, float))
            spec, params = apply_dynamics(self.base, dyn), params_for(dyn)
            g, p, names, vectors, shifts = self._job
            jobs = [(g, p, uid, names, vectors, shifts, params, spec, self.objective) for uid in self.uids]
            fn = utterance_residuals
            parts = list(self.pool.map(fn, jobs) if self.pool is not None else map(fn, jobs))
            self.cache[key] = parts
            log.info("identify: %s -> %.4f mm²", dict(zip(self.knobs, np.exp(x).round(4))),
                     float(np.mean(self.residuals(x) ** 2)))
        return self.cache[key]

    def feasible(self, x: np.ndarray) -> bool:
        """Whether the dynamics at log-parameters ``x`` keep every mode damped at least
        :data:`MIN_DAMPING_RATIO`, at rest and at the equilibrium of every key of the table."""
        key = tuple(np.round(np.asarray(x, float), 6))
        if key not in self._ratios:
            spec = apply_dynamics(self.base, self.dynamics(np.asarray(x, float)))
            self._ratios[key] = min(rest_damping_ratio(spec), keys_damping_ratio(spec, self._job[3].values()))
        ratio = self._ratios[key]
        if ratio < MIN_DAMPING_RATIO:
            log.info("identify: %s underdamped (ratio %.3f < %g): infeasible",
                     dict(zip(self.knobs, np.exp(x).round(4))), ratio, MIN_DAMPING_RATIO)
        return ratio >= MIN_DAMPING_RATIO

    def __call__(self, x: np.ndarray) -> float:
        """The mean squared error (mm²), or infinity where the dynamics are underdamped."""
        if not self.feasible(x):
            return math.inf
        return float(np.mean(self.residuals(x) ** 2))


def coordinate_search(f: Callable[[np.ndarray], float], x0: np.ndarray, lo: np.ndarray, hi: np.ndarray, *,
                      step: float = math.log(2.0), min_step: float = math.log(2.0) / 8,
                      max_evals: int = 40) -> tuple[np.ndarray, float, int]:
    """Minimise ``f`` over log-parameters from ``x0`` within ``[lo, hi]`` (log) by coordinate search.

    Each coordinate in turn tries ``+step`` then ``-step``, and keeps going the way that
    lowered ``f``; a sweep that lowers nothing halves the step, down to ``min_step``.
    Returns ``(x, f(x), evaluations)``; ``max_evals`` counts ``f``'s calls, cached ones included.
    """
    x = np.clip(np.asarray(x0, float), lo, hi)
    fx, evals = f(x), 1
    while step >= min_step and evals < max_evals:
        improved = False
        for i in range(x.size):
            for sign in (1.0, -1.0):
                moved = False
                while evals < max_evals:
                    y = x.copy()
                    y[i] = np.clip(x[i] + sign * step, lo[i], hi[i])
                    if y[i] == x[i]:
                        break
                    fy, evals = f(y), evals + 1
                    if fy >= fx:
                        break
                    x, fx, moved, improved = y, fy, True, True
                if moved:
                    break
        if not improved:
            step /= 2.0
    return x, fx, evals


@dataclass
class Curvature:
    """The objective around an optimum, in log-parameters.

    ``knobs``; ``f0`` (mm²); ``diagonal``: second differences per knob; ``hessian``: the
    Gauss-Newton Hessian ``2 J^T J / N`` (knobs x knobs); ``eigenvalues`` (ascending) and
    ``eigenvectors`` (columns) of it; ``profiles``: per knob, ``(log-step, f)`` pairs;
    ``spread``: per knob, the log-change that raises ``f`` by 1 % alone (``alone``) and with
    the other knobs re-optimised on the quadratic model (``marginal``).
    """

    knobs: tuple[str, ...]
    f0: float
    diagonal: np.ndarray
    hessian: np.ndarray
    eigenvalues: np.ndarray
    eigenvectors: np.ndarray
    profiles: dict = field(default_factory=dict)
    spread: dict = field(default_factory=dict)

    @property
    def condition(self) -> float:
        ev = np.abs(self.eigenvalues)
        return float(ev.max() / ev.min()) if ev.min() > 0 else math.inf


def curvature(objective: Objective, x: np.ndarray, *, h: float = CURVATURE_STEP,
              profile_steps: Sequence[float] = PROFILE_STEPS) -> Curvature:
    """The curvature of ``objective`` at log-parameters ``x`` and each knob's 1-D profile
    (``profile_steps`` must include ``±h``: 2 evaluations per knob per step)."""
    if h not in profile_steps or -h not in profile_steps:
        raise InputError(f"profile_steps {list(profile_steps)} must include ±h = {h}")
    x = np.asarray(x, float)
    r0 = objective.residuals(x)
    f0 = float(np.mean(r0 ** 2))
    n = x.size
    J = np.empty((r0.size, n))
    diag = np.empty(n)
    profiles = {}
    for i, k in enumerate(objective.knobs):
        prof = []
        for s in sorted(set(profile_steps)):
            y = x.copy()
            y[i] += s
            prof.append((float(s), objective(y)))
        profiles[k] = prof
        plus, minus = x.copy(), x.copy()
        plus[i] += h
        minus[i] -= h
        J[:, i] = (objective.residuals(plus) - objective.residuals(minus)) / (2 * h)
        diag[i] = (objective(plus) + objective(minus) - 2 * f0) / h ** 2
    H = 2.0 * J.T @ J / r0.size
    w, V = np.linalg.eigh(H)
    rise = 0.02 * f0  # f rises by 1 % at a log-change d with H d² / 2 = 0.01 f0
    cov = np.linalg.pinv(H)
    spread = {k: {"alone": math.sqrt(rise / H[i, i]) if H[i, i] > 0 else math.inf,
                  "marginal": math.sqrt(rise * cov[i, i]) if cov[i, i] > 0 else math.inf}
              for i, k in enumerate(objective.knobs)}
    return Curvature(tuple(objective.knobs), f0, diag, H, w, V, profiles, spread)


@dataclass
class Identified:
    """The result of :func:`identify_dynamics`: the section, and what it was measured on."""

    dynamics: DynamicsSpec
    knobs: tuple[str, ...]
    before: dict
    after: dict
    search_uids: tuple[str, ...]
    evaluations: int
    curvature: Curvature | None

    def summary(self) -> str:
        """The identified knobs and the objective before / after, on one line."""
        merged = {**self.dynamics.scales, **self.dynamics.times_s}
        values = ", ".join(f"{k} {merged[KNOBS[k][0]]:.4g}" for k in self.knobs)
        return (f"{values}; fitting-set objective {self.before['mse_mm2']:.4f} -> {self.after['mse_mm2']:.4f} mm² "
                f"({self.evaluations} evaluations on {len(self.search_uids)} utterances)")

    def report(self) -> str:
        """The summary, then the curvature table (if measured): per knob the diagonal
        curvature, the 1 % spreads alone and marginal, and the profile; then the eigenvalues."""
        lines = [self.summary()]
        c = self.curvature
        if c is not None:
            steps = [s for s, _ in next(iter(c.profiles.values()))]
            lines.append(f"{'knob':22s} {'d2f':>8s} {'alone':>7s} {'marg.':>7s}  profile f({', '.join(f'{s:+g}' for s in steps)}) "
                         f"- f0, f0 = {c.f0:.4f}")
            for i, k in enumerate(c.knobs):
                prof = " ".join(f"{f - c.f0:+.4f}" for _, f in c.profiles[k])
                lines.append(f"{k:22s} {c.diagonal[i]:8.4f} {c.spread[k]['alone']:7.3f} {c.spread[k]['marginal']:7.3f}  {prof}")
            lines.append("Gauss-Newton eigenvalues " + " ".join(f"{w:.3g}" for w in c.eigenvalues)
                         + f"; condition {c.condition:.3g}")
            for j in range(len(c.knobs)):
                vec = ", ".join(f"{k} {v:+.2f}" for k, v in zip(c.knobs, c.eigenvectors[:, j]) if abs(v) >= 0.2)
                lines.append(f"  eigenvector {j} ({c.eigenvalues[j]:.3g}): {vec}")
        return "\n".join(lines)


def identify_dynamics(grid_dir, *, phones_dir, spec: ModelSpec | None = None, knobs: Sequence[str] = DEFAULT_KNOBS,
                      search_size: int = 40, max_evals: int = 40, workers: int | None = 2, split_path=None,
                      table_path=None, with_curvature: bool = True, command: str = "",
                      objective: str = "lips") -> Identified:
    """Identify the ``knobs`` of the dynamics on the GRID fitting set, the visemes held fixed.

    The search runs on every k-th fitting utterance (``search_size`` of them), from ``spec``'s
    section (default: the packaged model's); the result and the start are then scored on
    the whole fitting set; the curvature is taken on the search subset.

    Parameters
    ----------
    grid_dir : path
        GRID s1 folder (``tracks/``).
    phones_dir : path
        The ``<id>.lab`` phone alignments.
    knobs : sequence of str
        Names of :data:`KNOBS`.
    search_size : int
        Fitting utterances the search runs on (>= 1).
    max_evals : int
        Objective evaluations of the search (each: ``search_size`` drives).
    workers : int, optional
        Processes.
    split_path : path, optional
        The split YAML (default: the split of ``grid_dir``'s ids); only its fitting ids are used.
    command : str
        Recorded in the section's provenance.
    objective : str
        One of :data:`OBJECTIVES`.

    Returns
    -------
    Identified
    """
    base = spec or load_muscle_model()
    fitting = list(read_split(split_path).fitting if split_path else split_ids(grid_ids(grid_dir)).fitting)
    if not (isinstance(search_size, int) and 1 <= search_size) or not (isinstance(max_evals, int) and max_evals >= 1):
        raise InputError(f"search_size = {search_size!r}, max_evals = {max_evals!r}; expected integers >= 1")
    every = max(1, len(fitting) // search_size)
    subset = fitting[::every][:search_size]
    with (ProcessPoolExecutor(workers) if workers and workers > 1 else nullcontext()) as pool:
        search = Objective(grid_dir, phones_dir, subset, base, knobs, table_path=table_path, pool=pool,
                           objective=objective)
        x0 = np.log(knob_values(base.dynamics, knobs))
        x, fx, evals = coordinate_search(search, x0, np.log(search.lo), np.log(search.hi), max_evals=max_evals)
        curv = curvature(search, x) if with_curvature else None
        full = Objective(grid_dir, phones_dir, fitting, base, knobs, table_path=table_path, pool=pool,
                         objective=objective)
        before, after = _scores(full, x0), _scores(full, x)
    prov = {"command": command or "synth.fitting.identify.identify_dynamics",
            "data": f"GRID s1 fitting set ({len(fitting)} utterances; search on {len(subset)}), "
                    f"visemes held fixed ({table_path or 'packaged table'})",
            "objective": objective_text(objective),
            "score": round(after["mse_mm2"], 4)}
    log.info("identify: search %.4f -> %.4f mm² in %d evaluations", search(x0), fx, evals)
    return Identified(replace(search.dynamics(x), provenance=prov), tuple(knobs), before, after, tuple(subset),
                      evals, curv)


def objective_text(objective: str) -> str:
    """The provenance's description of objective ``objective`` (:data:`OBJECTIVES`)."""
    if objective == "lips":
        return ("mean squared error (mm^2) of outer aperture and lower-lip height per valid 25 fps frame, the "
                "model driven as say drives it")
    return ("mean squared error (mm^2) of outer and inner aperture, width and lower-lip height per valid 25 fps "
            f"frame, plus {CLOSURE_WEIGHT:g} x the squared excess over {CLOSED_MM:g} mm of each P, B, M's least "
            "inner aperture at 100 fps, the model driven as say drives it")


def _scores(objective: Objective, x: np.ndarray) -> dict:
    """The objective on ``objective``'s utterances (``mse_mm2``), each measure's RMSE (mm) and,
    for ``measures``, the bilabials left open (``open_bilabials``, of ``bilabials``)."""
    parts = objective.parts(x)
    out = {"mse_mm2": float(np.mean(objective.residuals(x) ** 2))}
    for name in OBJECTIVE_MEASURES[objective.objective]:
        out[f"{name}_rmse_mm"] = float(np.sqrt(np.mean(np.concatenate([p[name] for p in parts]) ** 2)))
    if "closure" in parts[0]:
        excess = np.concatenate([p["closure"] for p in parts])
        out["open_bilabials"], out["bilabials"] = int(np.count_nonzero(excess > 0)), int(excess.size)
    return out


def identify_to_file(grid_dir, out_path, *, phones_dir=None, workers: int | None = 2, search_size: int = 24,
                     max_evals: int = 40, command: str = "", objective: str = "lips") -> Identified:
    """:func:`identify_dynamics` from the model file at ``out_path`` (its other sections and
    its current ``dynamics`` as the start), then :func:`write_dynamics` into it."""
    spec = load_muscle_model(out_path)
    result = identify_dynamics(grid_dir, phones_dir=phones_dir if phones_dir is not None else DEFAULT_PHONES_DIR,
                               spec=spec, workers=workers, search_size=search_size, max_evals=max_evals,
                               command=command, objective=objective)
    write_dynamics(out_path, result.dynamics)
    log.info("identify:\n%s", result.report())
    return result


_SECTION = re.compile(r"^dynamics:.*?(?=^\S|\Z)", re.MULTILINE | re.DOTALL)


def dynamics_yaml(dynamics: DynamicsSpec) -> str:
    """The ``dynamics`` section's text, with the header every generated section has."""
    body = {**{k: round(float(v), 5) for k, v in dynamics.scales.items()},
            **{k: round(float(v), 5) for k, v in dynamics.times_s.items()},
            "provenance": dict(dynamics.provenance)}
    text = yaml.safe_dump({"dynamics": body}, sort_keys=False, width=100)
    head, rest = text.split("\n", 1)
    return (head + "\n  # Generated by the command in provenance (synth.fitting.identify); regenerate, never edit.\n"
            + rest)


def write_dynamics(path, dynamics: DynamicsSpec) -> Path:
    """Replace (or append) the ``dynamics`` section of the muscle-model YAML at ``path``,
    atomically; the file is read back through :func:`load_muscle_model` before it replaces
    the old one.

    Raises
    ------
    DataFileError
        ``path`` is not a valid muscle-model file, the new section does not validate, or it
        leaves a rest mode underdamped (:data:`MIN_DAMPING_RATIO`).
    OutputError
        It cannot be written.
    """
    path = Path(path)
    load_muscle_model(path)
    text = path.read_text(encoding="utf-8")
    section = dynamics_yaml(dynamics)
    new = _SECTION.sub(lambda m: section + ("\n" if m.end() < len(text) else ""), text, count=1) \
        if _SECTION.search(text) else text.rstrip("\n") + "\n\n" + section
    try:
        with atomic_output(path) as tmp:
            Path(tmp).write_text(new, encoding="utf-8")
            ratio = rest_damping_ratio(load_muscle_model(tmp))
            if ratio < MIN_DAMPING_RATIO:
                raise DataFileError(f"dynamics {dict(dynamics.scales)} leave a rest mode underdamped (damping "
                                    f"ratio {ratio:.3f}); expected every ratio >= {MIN_DAMPING_RATIO:g}; "
                                    f"{str(path)!r} not written")
    except DataFileError:
        raise
    except OSError as exc:
        raise OutputError(f"cannot write muscle model {str(path)!r}: {exc}") from exc
    return path
