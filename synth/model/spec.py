"""The muscle model's description: the validated contents of its YAML file.

:func:`load_muscle_model` reads ``muscle_model.yaml`` (or a given file), checks every key
and range, and returns a :class:`ModelSpec`; an error names the key and its line.  The
network is built from a spec by :func:`synth.model.geometry.build_network`.  Lengths are model
millimetres, masses grams, and tissue properties are given per millimetre of tissue.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ..core.controls import ACTIVATION_KEYS, ACTIVATION_RANGE_S, HAND_SET_ACTIVATION_S, read_activation_times
from ..core.data import MODEL_PACKAGE, Checker, YamlDoc, load_yaml, resource_path
from ..core.errors import InputError
from ..core.landmarks import CHIN, CORNER_LEFT, CORNER_RIGHT, LOWER_INNER, LOWER_OUTER, UPPER_INNER, UPPER_OUTER, Y

#: Where a radial muscle may attach: a row of the orbicularis oris, a corner, or the inner rows
#: of both bands near the corner.
MUSCLE_ROWS = ("upper_outer", "upper_inner", "lower_outer", "lower_inner", "corner", "corner_band")
#: The keys of the ``coupling`` section (:attr:`ModelSpec.coupling`).
_COUPLING_KEYS = ("cheek_offset_mm", "corner_pad_mm", "upper_boundary_mm", "chin_lateral_rise_mm",
                 "chin_jaw_share", "lower_boundary_below_chin_mm")


@dataclass(frozen=True)
class MuscleSpec:
    """One radial muscle (image-right side; the left one is its mirror)."""

    name: str
    row: str
    s_range: tuple[float, float]
    length_mm: float
    direction_deg: float
    origin: str  # "skull" or "jaw"
    stiffness: float
    max_contraction: float


@dataclass(frozen=True)
class RestShape:
    """Rest dimensions of the mouth (mm), from a face's seven points or the defaults."""

    corner_height_mm: float
    upper_vermilion_mm: float
    lower_vermilion_mm: float
    chin_depth_mm: float

    @classmethod
    def from_points_mm(cls, points_mm: np.ndarray) -> "RestShape":
        """Rest shape from the seven points in model mm (shape (7, 2), :data:`POINT_NAMES` order).

        The points must already be normalised (origin at the inner-lip midpoint, corners on
        the x axis at +-25 mm); the upper and lower inner points are taken as touching (the
        rest pose is closed), so only the vertical offsets of the outer points, the chin and
        the corners are used.
        """
        p = np.asarray(points_mm, float)
        if p.shape != (7, 2) or not np.all(np.isfinite(p)):
            raise InputError(f"rest points have shape {p.shape} or are not finite; expected (7, 2) finite mm")
        centre_y = 0.5 * (p[UPPER_INNER, Y] + p[LOWER_INNER, Y])
        shape = cls(
            corner_height_mm=float(0.5 * (p[CORNER_LEFT, Y] + p[CORNER_RIGHT, Y]) - centre_y),
            upper_vermilion_mm=float(p[UPPER_OUTER, Y] - centre_y),
            lower_vermilion_mm=float(centre_y - p[LOWER_OUTER, Y]),
            chin_depth_mm=float(centre_y - p[CHIN, Y]),
        )
        for name, value, lo, hi in (
            ("upper vermilion height", shape.upper_vermilion_mm, 1.0, 20.0),
            ("lower vermilion height", shape.lower_vermilion_mm, 1.0, 25.0),
            ("chin depth", shape.chin_depth_mm, 15.0, 80.0),
            ("corner height", shape.corner_height_mm, -10.0, 10.0),
        ):
            if not lo <= value <= hi:
                raise InputError(f"rest {name} is {value:.2f} mm; expected {lo} to {hi} mm for a frontal face")
        return shape


#: The ``dynamics`` section's scales and their ranges: each multiplies the hand-set value(s) it
#: names (:func:`apply_dynamics`).
DYNAMICS_SCALES = {
    "mass_scale": (0.01, 100.0),               # tissue inertia (density_g_per_mm); not the damping
    "node_damping_scale": (0.01, 100.0),       # the per-node dashpots' coefficient (node_per_s x mass)
    "spring_damping_scale": (0.01, 100.0),     # the spring dashpots (spring_s)
    "tissue_stiffness_scale": (0.1, 10.0),     # anchors, rows, rungs, braces
    "muscle_stiffness_scale": (0.1, 10.0),     # radial muscles and the marginalis' tension
    "jaw_frequency_scale": (0.1, 10.0),        # the jaw's natural frequency (mass and damping ratio kept)
}
#: The ``dynamics`` section's activation time constants (s) and their range
#: (synth.core.controls.activation_rise).
DYNAMICS_TIMES = ACTIVATION_KEYS
DYNAMICS_TIME_RANGE_S = ACTIVATION_RANGE_S
#: The ``dynamics`` section's provenance keys (a generated section says which command made it).
PROVENANCE_KEYS = ("command", "data", "objective", "score")


@dataclass(frozen=True)
class DynamicsSpec:
    """The ``dynamics`` section: scales of the hand-set mechanics and the activation time constants.

    ``scales`` maps each key of :data:`DYNAMICS_SCALES` to its factor, ``times_s`` each key
    of :data:`DYNAMICS_TIMES` to seconds; ``provenance`` holds ``command``, ``data``,
    ``objective`` (strings) and ``score`` (a number, or None for a hand-set section).
    """

    scales: dict = field(default_factory=lambda: {k: 1.0 for k in DYNAMICS_SCALES})
    times_s: dict = field(default_factory=lambda: dict(HAND_SET_ACTIVATION_S))
    provenance: dict = field(default_factory=lambda: {"command": "hand-set", "data": "none",
                                                      "objective": "none", "score": None})


@dataclass(frozen=True)
class ModelSpec:
    """The validated contents of a muscle-model YAML file."""

    source: str
    rest_width_mm: float
    segments: int
    rest_shape: RestShape
    vermilion_profile: float
    density_g_per_mm: float
    anchor_stiffness_per_mm: float
    upper_anchor_factor: float
    lower_anchor_jaw_share: tuple[tuple[float, float], ...]
    row_rigidity: float
    rung_rigidity_per_mm: float
    brace_rigidity_per_mm: float
    node_damping_per_s: float
    spring_damping_s: float
    spring_damping_transverse: float
    contact_stiffness_per_mm: float
    jaw_mass_g: float
    jaw_frequency_rad_s: float
    jaw_range_mm: tuple[float, float]
    muscles: tuple[MuscleSpec, ...]
    oo_inner_max_contraction: float
    oo_outer_max_contraction: float
    oo_marginal_tension_per_mm: float
    oo_marginal_slack_mm: float
    coupling: dict = field(default_factory=dict)
    #: the scales already applied to the fields above, and the activation time constants
    dynamics: DynamicsSpec = field(default_factory=DynamicsSpec)


def load_muscle_model(path=None) -> ModelSpec:
    """Read and validate a muscle-model YAML (default: the packaged ``muscle_model.yaml``).

    Each section's keys are checked first (header, rest shape, tissue, damping, contact, jaw,
    muscles, orbicularis oris, coupling), then the scalar values of the spec.

    Raises
    ------
    DataFileError
        A key missing, unknown or out of range, naming the key and its line.
    """
    doc = load_yaml(path if path is not None else resource_path(MODEL_PACKAGE, "muscle_model.yaml"),
                    source=str(path) if path is not None else "muscle_model.yaml")
    c = Checker(doc)
    segments = _read_header(doc, c)
    rest = _read_rest_shape(c)
    share_pairs = _read_tissue_share(doc, c)
    c.mapping(("damping",), allowed=("node_per_s", "spring_s", "transverse_fraction"))
    c.mapping(("contact",), allowed=("stiffness_per_mm",))
    jaw_range = _read_jaw_range(doc, c)
    muscles = _read_muscles(doc, c)
    c.mapping(("orbicularis_oris",), allowed=("inner_max_contraction", "outer_max_contraction",
                                                    "marginal_tension_per_mm", "marginal_slack_mm"))
    coupling = _read_coupling(doc, c)
    dynamics = read_dynamics(doc, c)
    spec = ModelSpec(
        source=doc.source,
        rest_width_mm=c.number(("rest_width_mm",), lo=10, hi=200),
        segments=segments,
        rest_shape=rest,
        vermilion_profile=c.number(("rest_shape", "vermilion_profile"), lo=0.05, hi=3),
        density_g_per_mm=c.number(("tissue", "density_g_per_mm"), lo=1e-6, hi=1e3),
        anchor_stiffness_per_mm=c.number(("tissue", "anchor_stiffness_per_mm"), lo=0, hi=1e8),
        upper_anchor_factor=c.number(("tissue", "upper_anchor_factor"), lo=0.1, hi=100),
        lower_anchor_jaw_share=share_pairs,
        row_rigidity=c.number(("tissue", "row_rigidity"), lo=0, hi=1e10),
        rung_rigidity_per_mm=c.number(("tissue", "rung_rigidity_per_mm"), lo=0, hi=1e10),
        brace_rigidity_per_mm=c.number(("tissue", "brace_rigidity_per_mm"), lo=0, hi=1e10),
        node_damping_per_s=c.number(("damping", "node_per_s"), lo=0, hi=1e5),
        spring_damping_s=c.number(("damping", "spring_s"), lo=0, hi=10),
        spring_damping_transverse=c.number(("damping", "transverse_fraction"), lo=0, hi=1),
        contact_stiffness_per_mm=c.number(("contact", "stiffness_per_mm"), lo=0, hi=1e9),
        jaw_mass_g=c.number(("jaw", "mass_g"), lo=1e-3, hi=1e5),
        jaw_frequency_rad_s=c.number(("jaw", "natural_frequency_rad_s"), lo=1, hi=1e4),
        jaw_range_mm=(jaw_range[0], jaw_range[1]),
        muscles=muscles,
        oo_inner_max_contraction=c.number(("orbicularis_oris", "inner_max_contraction"), lo=0, hi=0.9),
        oo_outer_max_contraction=c.number(("orbicularis_oris", "outer_max_contraction"), lo=0, hi=0.9),
        oo_marginal_tension_per_mm=c.number(("orbicularis_oris", "marginal_tension_per_mm"), lo=0, hi=1e8),
        oo_marginal_slack_mm=c.number(("orbicularis_oris", "marginal_slack_mm"), lo=1, hi=1e4),
        coupling=coupling,
    )
    return apply_dynamics(spec, dynamics)


def _read_header(doc: YamlDoc, c: Checker) -> int:
    """The top-level keys and the format tag checked; the segments per band (even)."""
    top = c.mapping((), allowed=("format", "version", "rest_width_mm", "segments", "rest_shape", "tissue",
                                 "damping", "contact", "jaw", "muscles", "orbicularis_oris", "coupling", "dynamics"))
    if top.get("format") != "musclemouth-muscle-model":
        raise doc.error(("format",), f"expected 'musclemouth-muscle-model', got {top.get('format')!r}")
    segments = c.number(("segments",), lo=2, hi=64, integer=True)
    if segments % 2:
        raise doc.error(("segments",), f"segments = {segments} must be even (a node sits on the midline)")
    return segments


def _read_rest_shape(c: Checker) -> RestShape:
    """The ``rest_shape`` section (its ``vermilion_profile`` is read with the rest of the spec)."""
    c.mapping(("rest_shape",), allowed=("corner_height_mm", "upper_vermilion_mm", "lower_vermilion_mm",
                                        "chin_depth_mm", "vermilion_profile"))
    return RestShape(
        corner_height_mm=c.number(("rest_shape", "corner_height_mm"), lo=-10, hi=10),
        upper_vermilion_mm=c.number(("rest_shape", "upper_vermilion_mm"), lo=1, hi=20),
        lower_vermilion_mm=c.number(("rest_shape", "lower_vermilion_mm"), lo=1, hi=25),
        chin_depth_mm=c.number(("rest_shape", "chin_depth_mm"), lo=15, hi=80),
    )


def _read_pairs(doc: YamlDoc, c: Checker, path: tuple, *, hi: float, what: str) -> tuple[tuple[float, float], ...]:
    """A list of at least two ``[x, y]`` pairs of numbers in [0, ``hi``] at ``path``."""
    pairs = c.get(path)
    if not isinstance(pairs, list) or len(pairs) < 2:
        raise doc.error(path, f"expected a list of [{what}] pairs")
    return tuple(tuple(c.numbers(path + (i,), length=2, lo=0, hi=hi)) for i in range(len(pairs)))


def _read_tissue_share(doc: YamlDoc, c: Checker) -> tuple[tuple[float, float], ...]:
    """The ``tissue`` section's keys checked; its ``lower_anchor_jaw_share`` pairs."""
    c.mapping(("tissue",), allowed=("density_g_per_mm", "anchor_stiffness_per_mm", "upper_anchor_factor", "lower_anchor_jaw_share",
                                    "row_rigidity", "rung_rigidity_per_mm", "brace_rigidity_per_mm"))
    return _read_pairs(doc, c, ("tissue", "lower_anchor_jaw_share"), hi=1, what="|s|, share")


def _read_jaw_range(doc: YamlDoc, c: Checker) -> list[float]:
    """The ``jaw`` section's keys checked; its opening range ``[low, high]`` (mm)."""
    c.mapping(("jaw",), allowed=("mass_g", "natural_frequency_rad_s", "range_mm"))
    jaw_range = c.numbers(("jaw", "range_mm"), length=2, lo=0, hi=40)
    if not jaw_range[0] < jaw_range[1]:
        raise doc.error(("jaw", "range_mm"), f"expected low < high, got {jaw_range}")
    return jaw_range


def _read_muscles(doc: YamlDoc, c: Checker) -> tuple[MuscleSpec, ...]:
    """The ``muscles`` section: one :class:`MuscleSpec` per entry, in file order (at least one)."""
    muscles = []
    for name in c.mapping(("muscles",)):
        p = ("muscles", name)
        c.mapping(p, allowed=("attach", "length_mm", "direction_deg", "origin", "stiffness", "max_contraction"))
        c.mapping(p + ("attach",), allowed=("row", "s"))
        row = c.string(p + ("attach", "row"), choices=MUSCLE_ROWS)
        s_range = (0.0, 1.0)
        if row not in ("corner",):
            # signed s of the image-right muscle: an arc may cross the midline (s < 0)
            s_range = tuple(c.numbers(p + ("attach", "s"), length=2, lo=-1, hi=1))
            if s_range[0] > s_range[1]:
                raise doc.error(p + ("attach", "s"), f"expected low <= high, got {list(s_range)}")
        muscles.append(MuscleSpec(
            name=name, row=row, s_range=s_range,
            length_mm=c.number(p + ("length_mm",), lo=1, hi=120),
            direction_deg=c.number(p + ("direction_deg",), lo=-180, hi=180),
            origin=c.string(p + ("origin",), choices=("skull", "jaw")),
            stiffness=c.number(p + ("stiffness",), lo=0, hi=1e7),
            max_contraction=c.number(p + ("max_contraction",), lo=0, hi=0.9),
        ))
    if not muscles:
        raise doc.error(("muscles",), "expected at least one muscle")
    return tuple(muscles)


def _read_coupling(doc: YamlDoc, c: Checker) -> dict:
    """The ``coupling`` section: its distances (mm) and the ``chin_jaw_share`` pairs."""
    c.mapping(("coupling",), allowed=_COUPLING_KEYS)
    coupling = {k: c.number(("coupling", k), lo=0, hi=100) for k in _COUPLING_KEYS if k != "chin_jaw_share"}
    coupling["chin_jaw_share"] = _read_pairs(doc, c, ("coupling", "chin_jaw_share"), hi=5,
                                             what="|x|/half-width, share")
    return coupling


def read_dynamics(doc: YamlDoc, c: Checker) -> DynamicsSpec:
    """The optional ``dynamics`` section (absent: the hand-set :class:`DynamicsSpec`).

    Every scale within its :data:`DYNAMICS_SCALES` range, every time constant within
    :data:`DYNAMICS_TIME_RANGE_S`, and the :data:`PROVENANCE_KEYS`; a missing key takes the
    hand-set value, except that a section must say where it came from (``provenance``).
    """
    section = c.mapping(("dynamics",), allowed=tuple(DYNAMICS_SCALES) + DYNAMICS_TIMES + ("provenance",),
                        default=None)
    base = DynamicsSpec()
    if not section:
        return base
    scales = {k: c.number(("dynamics", k), lo=lo, hi=hi, default=base.scales[k])
              for k, (lo, hi) in DYNAMICS_SCALES.items()}
    times = read_activation_times(c)
    c.mapping(("dynamics", "provenance"), allowed=PROVENANCE_KEYS)
    prov = {k: c.string(("dynamics", "provenance", k)) for k in PROVENANCE_KEYS[:3]}
    score = c.get(("dynamics", "provenance", "score"))
    prov["score"] = None if score is None else c.number(("dynamics", "provenance", "score"), lo=0)
    return DynamicsSpec(scales=scales, times_s=times, provenance=prov)


def apply_dynamics(spec: ModelSpec, dynamics: DynamicsSpec) -> ModelSpec:
    """``spec`` with the mechanics scaled by ``dynamics`` in place of ``spec.dynamics``.

    ``mass_scale`` scales the tissue's inertia only (the per-node damping rate is divided by
    it, so the dashpots' coefficient is set by ``node_damping_scale`` alone); the spring
    dashpots stay proportional to their springs (``spring_s`` x stiffness); the jaw keeps its
    mass and damping ratio.  Rescaling twice composes by the ratios of the scales.
    """
    new, old = dynamics.scales, spec.dynamics.scales
    r = {k: float(new[k]) / float(old[k]) for k in DYNAMICS_SCALES}
    tissue = r["tissue_stiffness_scale"]
    muscles = tuple(replace(m, stiffness=m.stiffness * r["muscle_stiffness_scale"]) for m in spec.muscles)
    return replace(
        spec, dynamics=dynamics, muscles=muscles,
        density_g_per_mm=spec.density_g_per_mm * r["mass_scale"],
        node_damping_per_s=spec.node_damping_per_s * r["node_damping_scale"] / r["mass_scale"],
        spring_damping_s=spec.spring_damping_s * r["spring_damping_scale"],
        anchor_stiffness_per_mm=spec.anchor_stiffness_per_mm * tissue,
        row_rigidity=spec.row_rigidity * tissue,
        rung_rigidity_per_mm=spec.rung_rigidity_per_mm * tissue,
        brace_rigidity_per_mm=spec.brace_rigidity_per_mm * tissue,
        oo_marginal_tension_per_mm=spec.oo_marginal_tension_per_mm * r["muscle_stiffness_scale"],
        jaw_frequency_rad_s=spec.jaw_frequency_rad_s * r["jaw_frequency_scale"],
    )
