"""The muscle model's geometry: from the YAML description to a spring network.

Section 5.1 of Waters & Frisbie (1995): the orbicularis oris is two cross-braced bands,
upper and lower, meeting at the corners (the modiolus).  Each band has an inner row (the
lip edge) and an outer row (the vermilion margin) joined by rungs and diagonal braces.
Radial muscles are given by an attachment arc on the orbicularis oris, a length and a
direction.  Jaw opening displaces the origins of the muscles of the lower half and moves
the chin.

Everything is built in model millimetres (x right, y up, origin at the rest mouth centre,
rest corner-to-corner width 50 mm), independently of the number of segments and of any
image: masses and stiffnesses are specified per millimetre of tissue and divided among the
nodes, so refining the mesh leaves the mechanics nearly unchanged.

The network has *bodies*: the orbicularis nodes plus one rigid *jaw* body (which carries
the chin).  Springs join two bodies, or a body and the skull (*ground*), with a fixed
attachment offset on each end.  Muscle contraction shortens spring rest lengths; jaw
opening moves the ground end of the jaw's positioning spring.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..core.controls import JAW, MARGINALIS, ControlSpace
from ..core.data import MODEL_PACKAGE, Checker, load_yaml, resource_path
from ..core.errors import DataFileError, InputError

#: The scale convention: the rest mouth width (corner to corner) is 50 mm, a typical adult
#: value; an image's pixels-per-mm comes from its rest corner-to-corner distance.
REST_WIDTH_MM = 50.0


MUSCLE_ROWS = ("upper_outer", "upper_inner", "lower_outer", "lower_inner", "corner", "corner_band")
OO_SECTIONS = ("upper_left", "upper_right", "lower_left", "lower_right")


# --------------------------------------------------------------------------------------------
# The parsed description
# --------------------------------------------------------------------------------------------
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
        centre_y = 0.5 * (p[4, 1] + p[5, 1])
        shape = cls(
            corner_height_mm=float(0.5 * (p[0, 1] + p[1, 1]) - centre_y),
            upper_vermilion_mm=float(p[2, 1] - centre_y),
            lower_vermilion_mm=float(centre_y - p[3, 1]),
            chin_depth_mm=float(centre_y - p[6, 1]),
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
    rung_rigidity: float
    brace_rigidity: float
    node_damping_per_s: float
    spring_damping_s: float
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


def load_muscle_model(path=None) -> ModelSpec:
    """Read and validate a muscle-model YAML (default: the packaged ``muscle_model.yaml``)."""
    doc = load_yaml(path if path is not None else resource_path(MODEL_PACKAGE, "muscle_model.yaml"),
                    source=str(path) if path is not None else "muscle_model.yaml")
    c = Checker(doc)
    top = c.mapping((), allowed=("format", "version", "rest_width_mm", "segments", "rest_shape", "tissue",
                                 "damping", "contact", "jaw", "muscles", "orbicularis_oris", "coupling"))
    if top.get("format") != "musclemouth-muscle-model":
        raise doc.error(("format",), f"expected 'musclemouth-muscle-model', got {top.get('format')!r}")
    segments = c.number(("segments",), lo=2, hi=64, integer=True)
    if segments % 2:
        raise doc.error(("segments",), f"segments = {segments} must be even (a node sits on the midline)")
    c.mapping(("rest_shape",), allowed=("corner_height_mm", "upper_vermilion_mm", "lower_vermilion_mm",
                                        "chin_depth_mm", "vermilion_profile"))
    rest = RestShape(
        corner_height_mm=c.number(("rest_shape", "corner_height_mm"), lo=-10, hi=10),
        upper_vermilion_mm=c.number(("rest_shape", "upper_vermilion_mm"), lo=1, hi=20),
        lower_vermilion_mm=c.number(("rest_shape", "lower_vermilion_mm"), lo=1, hi=25),
        chin_depth_mm=c.number(("rest_shape", "chin_depth_mm"), lo=15, hi=80),
    )
    c.mapping(("tissue",), allowed=("density_g_per_mm", "anchor_stiffness_per_mm", "upper_anchor_factor", "lower_anchor_jaw_share",
                                    "row_rigidity", "rung_rigidity", "brace_rigidity"))
    share = c.get(("tissue", "lower_anchor_jaw_share"))
    if not isinstance(share, list) or len(share) < 2:
        raise doc.error(("tissue", "lower_anchor_jaw_share"), "expected a list of [|s|, share] pairs")
    share_pairs = tuple(tuple(c.numbers(("tissue", "lower_anchor_jaw_share", i), length=2, lo=0, hi=1))
                        for i in range(len(share)))
    c.mapping(("damping",), allowed=("node_per_s", "spring_s"))
    c.mapping(("contact",), allowed=("stiffness_per_mm",))
    c.mapping(("jaw",), allowed=("mass_g", "natural_frequency_rad_s", "range_mm"))
    jaw_range = c.numbers(("jaw", "range_mm"), length=2, lo=0, hi=40)
    if not jaw_range[0] < jaw_range[1]:
        raise doc.error(("jaw", "range_mm"), f"expected low < high, got {jaw_range}")
    muscles = []
    for name in c.mapping(("muscles",)):
        p = ("muscles", name)
        c.mapping(p, allowed=("attach", "length_mm", "direction_deg", "origin", "stiffness", "max_contraction"))
        c.mapping(p + ("attach",), allowed=("row", "s"))
        row = c.string(p + ("attach", "row"), choices=MUSCLE_ROWS)
        s_range = (0.0, 1.0)
        if row not in ("corner",):
            s_range = tuple(c.numbers(p + ("attach", "s"), length=2, lo=0, hi=1))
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
    c.mapping(("orbicularis_oris",), allowed=("inner_max_contraction", "outer_max_contraction",
                                                    "marginal_tension_per_mm", "marginal_slack_mm"))
    coupling_keys = ("cheek_offset_mm", "corner_pad_mm", "upper_boundary_mm", "chin_lateral_rise_mm",
                     "chin_jaw_share", "lower_boundary_below_chin_mm")
    c.mapping(("coupling",), allowed=coupling_keys)
    coupling = {k: c.number(("coupling", k), lo=0, hi=100) for k in coupling_keys if k != "chin_jaw_share"}
    chin_share = c.get(("coupling", "chin_jaw_share"))
    if not isinstance(chin_share, list) or len(chin_share) < 2:
        raise doc.error(("coupling", "chin_jaw_share"), "expected a list of [|x|/half-width, share] pairs")
    coupling["chin_jaw_share"] = tuple(tuple(c.numbers(("coupling", "chin_jaw_share", i), length=2, lo=0, hi=5))
                                       for i in range(len(chin_share)))
    return ModelSpec(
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
        rung_rigidity=c.number(("tissue", "rung_rigidity"), lo=0, hi=1e10),
        brace_rigidity=c.number(("tissue", "brace_rigidity"), lo=0, hi=1e10),
        node_damping_per_s=c.number(("damping", "node_per_s"), lo=0, hi=1e5),
        spring_damping_s=c.number(("damping", "spring_s"), lo=0, hi=10),
        contact_stiffness_per_mm=c.number(("contact", "stiffness_per_mm"), lo=0, hi=1e9),
        jaw_mass_g=c.number(("jaw", "mass_g"), lo=1e-3, hi=1e5),
        jaw_frequency_rad_s=c.number(("jaw", "natural_frequency_rad_s"), lo=1, hi=1e4),
        jaw_range_mm=(jaw_range[0], jaw_range[1]),
        muscles=tuple(muscles),
        oo_inner_max_contraction=c.number(("orbicularis_oris", "inner_max_contraction"), lo=0, hi=0.9),
        oo_outer_max_contraction=c.number(("orbicularis_oris", "outer_max_contraction"), lo=0, hi=0.9),
        oo_marginal_tension_per_mm=c.number(("orbicularis_oris", "marginal_tension_per_mm"), lo=0, hi=1e8),
        oo_marginal_slack_mm=c.number(("orbicularis_oris", "marginal_slack_mm"), lo=1, hi=1e4),
        coupling=coupling,
    )


# --------------------------------------------------------------------------------------------
# The built network
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Springs:
    """All springs of the network as parallel arrays (S springs).

    End ``a`` is always a body; end ``b`` is a body or the ground (index ``n_bodies``).
    An end's world position is ``X[body] + offset`` (ground: ``offset``, plus ``jaw_gain_b *
    jaw_mm`` for the jaw's positioning spring).  ``linear`` springs have zero rest length and
    act as ``f = -k (p_a - p_b)``; the others follow eq. (1).  ``kind`` names each spring's
    role: ``"row"``, ``"rung"``, ``"brace"``, ``"anchor"``, ``"muscle"`` or ``"jaw"``.
    """

    a: np.ndarray
    b: np.ndarray
    offset_a: np.ndarray
    offset_b: np.ndarray
    jaw_gain_b: np.ndarray
    stiffness: np.ndarray
    rest_length_mm: np.ndarray
    damping: np.ndarray
    linear: np.ndarray
    kind: np.ndarray
    contraction: np.ndarray  # (S, n_full_muscles): l0 = rest * (1 - contraction @ activation)
    activation_stiffness: np.ndarray  # (S, n_full_muscles): k = stiffness + activation_stiffness @ activation

    @property
    def count(self) -> int:
        return int(self.a.size)


@dataclass(frozen=True)
class Lattice:
    """The coupling lattice: points that are linear in the body positions, and quads.

    ``points = weights @ X + offsets``, with ``weights`` shape (L, n_bodies).  ``quads`` (Q, 4)
    index the points in the paper's A, B, C, D order; ``quad_set`` is 0 (upper) or 1 (lower).
    """

    weights: np.ndarray
    offsets: np.ndarray
    quads: np.ndarray
    quad_set: np.ndarray

    def points(self, X: np.ndarray) -> np.ndarray:
        """Lattice points (L, 2) from body positions X (n_bodies, 2) or (..., n_bodies, 2)."""
        return np.einsum("lb,...bd->...ld", self.weights, X) + self.offsets


@dataclass(frozen=True, eq=False)
class Network:
    """A built muscle model.

    Attributes
    ----------
    spec : ModelSpec
    rest_positions_mm : ndarray, shape (n_bodies, 2)
        Rest positions; the last body is the jaw (at the chin).
    masses_g : ndarray, shape (n_bodies,)
    node_damping : ndarray, shape (n_bodies,)
        gamma_i of eq. (3).
    springs : Springs
    contact_pairs : ndarray, shape (P, 2)
        (upper inner node, lower inner node) pairs that may not cross.
    contact_stiffness : ndarray, shape (P,)
    rows : dict of str -> ndarray
        Body indices of the four rows corner to corner (``upper_inner``, ``upper_outer``,
        ``lower_inner``, ``lower_outer``).
    landmarks : Lattice-like (weights (7, n_bodies), offsets (7, 2))
        The seven points of :data:`POINT_NAMES`.
    lattice : Lattice
    controls : ControlSpace
    """

    spec: ModelSpec
    rest_shape: RestShape
    rest_positions_mm: np.ndarray
    masses_g: np.ndarray
    node_damping: np.ndarray
    springs: Springs
    contact_pairs: np.ndarray
    contact_stiffness: np.ndarray
    rows: dict
    landmark_weights: np.ndarray
    landmark_offsets: np.ndarray
    lattice: Lattice
    controls: ControlSpace
    jaw_body: int
    muscle_names: tuple[str, ...]

    @property
    def n_bodies(self) -> int:
        return int(self.rest_positions_mm.shape[0])

    @property
    def segments(self) -> int:
        return self.spec.segments

    def landmarks(self, X: np.ndarray) -> np.ndarray:
        """The seven points (..., 7, 2) from body positions (..., n_bodies, 2)."""
        return np.einsum("lb,...bd->...ld", self.landmark_weights, X) + self.landmark_offsets

    def inner_contours(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Inner upper and inner lower lip contours, corner to corner, each (segments + 1, 2)."""
        return X[self.rows["upper_inner"]], X[self.rows["lower_inner"]]


def _interp_share(pairs, x):
    xs = np.array([p[0] for p in pairs])
    ys = np.array([p[1] for p in pairs])
    order = np.argsort(xs)
    return np.interp(x, xs[order], ys[order])


def build_network(spec: ModelSpec | None = None, *, rest_shape: RestShape | None = None,
                  segments: int | None = None) -> Network:
    """Build the spring network.

    Parameters
    ----------
    spec : ModelSpec, optional
        Geometry and materials (default: the packaged model).
    rest_shape : RestShape, optional
        Rest dimensions fitted to a face or a data set (default: the spec's).
    segments : int, optional
        Orbicularis segments per band, overriding the spec (even, >= 2).

    Returns
    -------
    Network
    """
    spec = spec or load_muscle_model()
    shape = rest_shape or spec.rest_shape
    n = segments if segments is not None else spec.segments
    if not isinstance(n, (int, np.integer)) or n < 2 or n % 2 or n > 64:
        raise InputError(f"segments = {n!r}; expected an even integer from 2 to 64")
    half_w = spec.rest_width_mm / 2.0
    s = np.linspace(-1.0, 1.0, n + 1)
    x = half_w * s
    line_y = shape.corner_height_mm * s**2          # the lip line, through both corners
    bump = (1.0 - s**2).clip(0) ** spec.vermilion_profile

    # ---- bodies: corners, then interior nodes of the four rows, then the jaw ---------------
    pos: list[np.ndarray] = []

    def add(p) -> int:
        pos.append(np.asarray(p, float))
        return len(pos) - 1

    corner_l = add((x[0], line_y[0]))
    corner_r = add((x[-1], line_y[-1]))
    interior = range(1, n)
    rows = {}
    for name, dy in (("upper_inner", 0 * bump), ("upper_outer", shape.upper_vermilion_mm * bump),
                     ("lower_inner", 0 * bump), ("lower_outer", -shape.lower_vermilion_mm * bump)):
        ids = [corner_l] + [add((x[j], line_y[j] + dy[j])) for j in interior] + [corner_r]
        rows[name] = np.array(ids)
    jaw = add((0.0, -shape.chin_depth_mm))
    rest = np.array(pos)
    n_bodies = rest.shape[0]
    ground = n_bodies

    # tributary length of every node along its rows (for masses, anchors, contact)
    trib = np.zeros(n_bodies)
    for ids in rows.values():
        seg = np.linalg.norm(np.diff(rest[ids], axis=0), axis=1)
        np.add.at(trib, ids[:-1], seg / 2)
        np.add.at(trib, ids[1:], seg / 2)
    # each corner is shared by four rows; count it like a node of two rows (one per band)
    trib[[corner_l, corner_r]] /= 2.0

    # ---- controls ---------------------------------------------------------------------------
    muscle_names = tuple(m.name for m in spec.muscles)
    full_muscles = [f"{m}_{side}" for m in muscle_names for side in ("left", "right")]
    full_muscles += [f"orbicularis_oris_{sec}" for sec in OO_SECTIONS]
    full_muscles += [f"{MARGINALIS}_{side}" for side in ("left", "right")]
    full_names = tuple(full_muscles) + (JAW,)
    names = muscle_names + ("orbicularis_oris", MARGINALIS, JAW)
    expand = np.zeros((len(full_names), len(names)))
    for i, m in enumerate(muscle_names + (MARGINALIS,)):
        expand[full_names.index(f"{m}_left"), names.index(m)] = 1.0
        expand[full_names.index(f"{m}_right"), names.index(m)] = 1.0
    for sec in OO_SECTIONS:
        expand[full_names.index(f"orbicularis_oris_{sec}"), names.index("orbicularis_oris")] = 1.0
    expand[-1, -1] = 1.0
    lower = np.zeros(len(names))
    upper = np.ones(len(names))
    lower[-1], upper[-1] = spec.jaw_range_mm
    controls = ControlSpace(names=names, lower=lower, upper=upper, full_names=full_names, expand_matrix=expand)
    n_act = len(full_muscles)

    # ---- springs ----------------------------------------------------------------------------
    S: dict[str, list] = {k: [] for k in ("a", "b", "oa", "ob", "jg", "k", "l0", "lin", "kind", "con")}

    S["act"] = []

    def spring(a, b, k, *, kind, oa=(0, 0), ob=(0, 0), linear=False, jaw_gain=(0, 0), contraction=None,
               activated_by=None, rest_factor=1.0):
        pa = rest[a] + np.asarray(oa)
        pb = (rest[b] if b != ground else 0) + np.asarray(ob)
        S["a"].append(a); S["b"].append(b); S["oa"].append(oa); S["ob"].append(ob)
        S["jg"].append(jaw_gain); S["lin"].append(linear); S["kind"].append(kind)
        S["l0"].append(0.0 if linear else rest_factor * float(np.linalg.norm(pa - pb)))
        S["con"].append(contraction if contraction is not None else {})
        # a muscle spring has no stiffness of its own: its stiffness is k * activation
        S["k"].append(0.0 if activated_by else k)
        S["act"].append({activated_by: k} if activated_by else {})

    def section(band: str, xm: float) -> str:
        return f"{band}_{'left' if xm < 0 else 'right'}"

    for band in ("upper", "lower"):
        inner, outer = rows[f"{band}_inner"], rows[f"{band}_outer"]
        for ids, c_max in ((inner, spec.oo_inner_max_contraction), (outer, spec.oo_outer_max_contraction)):
            for i, j in zip(ids[:-1], ids[1:]):
                length = np.linalg.norm(rest[i] - rest[j])
                sec = section(band, 0.5 * (rest[i, 0] + rest[j, 0]))
                spring(i, j, spec.row_rigidity / length, kind="row",
                       contraction={f"orbicularis_oris_{sec}": c_max})
        for j in range(1, n):
            length = np.linalg.norm(rest[inner[j]] - rest[outer[j]])
            spring(inner[j], outer[j], spec.rung_rigidity / length, kind="rung")
        for j in range(1, n - 1):
            for p, q in ((inner[j], outer[j + 1]), (outer[j], inner[j + 1])):
                spring(p, q, spec.brace_rigidity / np.linalg.norm(rest[p] - rest[q]), kind="brace")

    # pars marginalis: a contractile element between each upper and lower inner-lip pair that
    # draws the lips together with a tension u * T nearly independent of their gap (a long
    # spring, slack `slack` past contact, so the tension changes by gap / slack: the plateau of
    # a muscle's force-length curve).  Once the lips touch, the contact constraint holds them.
    # A tension that grew with the gap (a short spring) would pull the upper lip down hardest
    # while the jaw is still open, and on a step into a closure (EH -> TH, AA -> P) the upper
    # lip dipped 1.3 mm past its closed position before the lower lip arrived.  The band rows
    # cannot close the lips: the inner rows are straight at rest, so shortening them only
    # narrows the mouth.  The midline pair is shared by both sides.
    slack = spec.oo_marginal_slack_mm
    for j in interior:
        upper_node, lower_node = rows["upper_inner"][j], rows["lower_inner"][j]
        k_pair = spec.oo_marginal_tension_per_mm * trib[upper_node] / slack
        sides = ("left", "right") if abs(s[j]) < 1e-12 else (("left",) if s[j] < 0 else ("right",))
        for side in sides:
            spring(upper_node, lower_node, k_pair / len(sides), kind="muscle", linear=True,
                   oa=(0.0, slack), activated_by=f"{MARGINALIS}_{side}")

    # anchors: zero-length springs to the skull, or (lower band) partly to the jaw
    lower_ids = set(rows["lower_inner"][1:-1]) | set(rows["lower_outer"][1:-1])
    upper_ids = set(rows["upper_inner"][1:-1]) | set(rows["upper_outer"][1:-1])
    for body in range(n_bodies - 1):
        k = spec.anchor_stiffness_per_mm * trib[body]
        if body in upper_ids:
            k *= spec.upper_anchor_factor
        if body in lower_ids or body in (corner_l, corner_r):
            share = float(_interp_share(spec.lower_anchor_jaw_share, abs(rest[body, 0]) / half_w))
            if body in (corner_l, corner_r):
                share *= 0.5  # a corner belongs half to each band
        else:
            share = 0.0
        if share < 1.0:
            spring(body, ground, k * (1 - share), kind="anchor", ob=tuple(rest[body]), linear=True)
        if share > 0.0:
            spring(body, jaw, k * share, kind="anchor", ob=tuple(rest[body] - rest[jaw]), linear=True)

    # radial muscles, mirrored: fan springs from the origin to each attachment node
    for m in spec.muscles:
        for side, sign in (("left", -1.0), ("right", 1.0)):
            if m.row == "corner":
                nodes = [corner_l if sign < 0 else corner_r]
            else:
                row_names = ("upper_inner", "lower_inner") if m.row == "corner_band" else (m.row,)
                nodes = []
                for rn in row_names:
                    for j, body in enumerate(rows[rn]):
                        sj = s[j]
                        if sign * sj >= -1e-12 and m.s_range[0] - 1e-9 <= abs(sj) <= m.s_range[1] + 1e-9:
                            if body not in nodes:
                                nodes.append(body)
                if not nodes:
                    raise DataFileError(
                        f"{spec.source}: muscle {m.name} attaches to no node at segments={n} "
                        f"(row {m.row}, |s| in {list(m.s_range)}); widen its arc"
                    )
            centroid = rest[nodes].mean(axis=0)
            theta = np.deg2rad(m.direction_deg if sign > 0 else 180.0 - m.direction_deg)
            origin = centroid + m.length_mm * np.array([np.cos(theta), np.sin(theta)])
            k_each = m.stiffness / len(nodes)
            for body in nodes:
                kw = dict(kind="muscle", activated_by=f"{m.name}_{side}", rest_factor=1.0 - m.max_contraction)
                if m.origin == "jaw":
                    spring(body, jaw, k_each, ob=tuple(origin - rest[jaw]), **kw)
                else:
                    spring(body, ground, k_each, ob=tuple(origin), **kw)

    # the jaw's positioning spring: zero length, its ground end lowered by jaw_mm
    m_jaw = spec.jaw_mass_g
    spring(jaw, ground, m_jaw * spec.jaw_frequency_rad_s**2, kind="jaw", ob=tuple(rest[jaw]),
           linear=True, jaw_gain=(0.0, -1.0))

    kind = np.array(S["kind"])
    stiffness = np.array(S["k"], float)
    damping = spec.spring_damping_s * stiffness
    damping[kind == "jaw"] = 0.0  # the jaw is critically damped by its own node damping below
    # (muscle springs get damping beta * k(u) at run time, see synth.model.springs.spring_constants)
    contraction = np.zeros((len(S["a"]), n_act))
    act_k = np.zeros((len(S["a"]), n_act))
    for i, (con, act) in enumerate(zip(S["con"], S["act"])):
        for name, value in con.items():
            contraction[i, full_muscles.index(name)] = value
        for name, value in act.items():
            act_k[i, full_muscles.index(name)] = value
    springs = Springs(
        a=np.array(S["a"], int), b=np.array(S["b"], int),
        offset_a=np.array(S["oa"], float).reshape(-1, 2), offset_b=np.array(S["ob"], float).reshape(-1, 2),
        jaw_gain_b=np.array(S["jg"], float).reshape(-1, 2), stiffness=stiffness,
        rest_length_mm=np.array(S["l0"], float), damping=damping, linear=np.array(S["lin"], bool),
        kind=kind, contraction=contraction, activation_stiffness=act_k,
    )

    masses = spec.density_g_per_mm * trib
    masses[jaw] = m_jaw
    node_damping = spec.node_damping_per_s * masses
    # slightly over-critical: coupled to the lower lip, an exactly critical jaw gives a mode with
    # damping ratio 0.97 (synth.model.dynamics.modal_damping_ratios)
    node_damping[jaw] = 2.4 * m_jaw * spec.jaw_frequency_rad_s

    pairs = np.array([(rows["upper_inner"][j], rows["lower_inner"][j]) for j in interior], int)
    contact_k = spec.contact_stiffness_per_mm * trib[pairs[:, 0]]

    mid = n // 2
    lw = np.zeros((7, n_bodies))
    lo = np.zeros((7, 2))
    for i, body in enumerate((corner_l, corner_r, rows["upper_outer"][mid], rows["lower_outer"][mid],
                              rows["upper_inner"][mid], rows["lower_inner"][mid], jaw)):
        lw[i, body] = 1.0

    lattice = _build_lattice(spec, shape, rest, rows, jaw, s, line_y)
    for arr in (rest, masses, node_damping, pairs, contact_k, lw, lo):
        arr.setflags(write=False)
    return Network(
        spec=spec, rest_shape=shape, rest_positions_mm=rest, masses_g=masses, node_damping=node_damping,
        springs=springs, contact_pairs=pairs, contact_stiffness=contact_k, rows=rows,
        landmark_weights=lw, landmark_offsets=lo, lattice=lattice, controls=controls, jaw_body=jaw,
        muscle_names=muscle_names,
    )


def _build_lattice(spec, shape, rest, rows, jaw, s, line_y) -> Lattice:
    """Coupling quads: two sets of rings around the upper and lower bands (section 5.2)."""
    cp = spec.coupling
    half_w = spec.rest_width_mm / 2.0
    n_bodies = rest.shape[0]
    W: list[np.ndarray] = []
    O: list[np.ndarray] = []

    def fixed(p) -> int:
        W.append(np.zeros(n_bodies)); O.append(np.asarray(p, float)); return len(W) - 1

    def on_body(body, offset=(0.0, 0.0)) -> int:
        w = np.zeros(n_bodies); w[body] = 1.0
        W.append(w); O.append(np.asarray(offset, float)); return len(W) - 1

    def on_jaw(p, share) -> int:
        w = np.zeros(n_bodies); w[jaw] = share
        W.append(w); O.append(np.asarray(p, float) - share * rest[jaw]); return len(W) - 1

    cheek = half_w + cp["cheek_offset_mm"]
    pad = cp["corner_pad_mm"]
    yc = line_y[0]
    # ring 0: the lip line, extended to fixed cheek points on both sides (shared by both sets)
    cheek_l, cheek_r = fixed((-cheek, yc)), fixed((cheek, yc))
    ring0 = {}
    for band in ("upper", "lower"):
        ids = rows[f"{band}_inner"]
        ring0[band] = [cheek_l] + [on_body(b) for b in ids] + [cheek_r]
    # share the corner lattice points between the sets
    ring0["lower"][1], ring0["lower"][-2] = ring0["upper"][1], ring0["upper"][-2]
    cols_x = np.concatenate([[-cheek], rest[rows["upper_inner"], 0], [cheek]])
    quads, qset = [], []

    def connect(r_in, r_out, which):
        for c in range(len(r_in) - 1):
            quads.append((r_in[c], r_in[c + 1], r_out[c + 1], r_out[c]))
            qset.append(which)

    # upper set: lip line -> vermilion -> fixed boundary below the nose
    ub = cp["upper_boundary_mm"]
    uo = rows["upper_outer"]
    ring1 = ([fixed((-cheek, yc + pad * 1.5))] + [on_body(uo[0], (0, pad))]
             + [on_body(b) for b in uo[1:-1]] + [on_body(uo[-1], (0, pad))] + [fixed((cheek, yc + pad * 1.5))])
    ring2 = [fixed((xx, yc + ub * (0.75 if abs(xx) > half_w + 1e-9 else 1.0))) for xx in cols_x]
    connect(ring0["upper"], ring1, 0)
    connect(ring1, ring2, 0)
    # lower set: lip line -> vermilion -> chin skin (rides on the jaw) -> fixed ring below the chin
    lo = rows["lower_outer"]
    ring1 = ([fixed((-cheek, yc - pad * 1.5))] + [on_body(lo[0], (0, -pad))]
             + [on_body(b) for b in lo[1:-1]] + [on_body(lo[-1], (0, -pad))] + [fixed((cheek, yc - pad * 1.5))])
    chin_y = rest[jaw, 1]
    rise = cp["chin_lateral_rise_mm"]
    ring2, ring3 = [], []
    for xx in cols_x:
        r = abs(xx) / half_w
        y = chin_y + rise * min(r, 1.6) ** 2 / 1.0
        share = float(_interp_share(cp["chin_jaw_share"], r))
        ring2.append(on_jaw((xx, y), share))
        ring3.append(fixed((xx, y - cp["lower_boundary_below_chin_mm"])))
    connect(ring0["lower"], ring1, 1)
    connect(ring1, ring2, 1)
    connect(ring2, ring3, 1)
    weights = np.array(W)
    offsets = np.array(O)
    q = np.array(quads, int)
    qs = np.array(qset, int)
    for arr in (weights, offsets, q, qs):
        arr.setflags(write=False)
    return Lattice(weights=weights, offsets=offsets, quads=q, quad_set=qs)
