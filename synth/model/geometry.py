"""The muscle model's geometry: the spring network built from a :class:`ModelSpec`.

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
opening moves the ground end of the jaw's positioning spring.  The description itself is
read and validated by :mod:`synth.model.spec`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.controls import JAW, MARGINALIS, ControlSpace
from ..core.errors import DataFileError, InputError
from ..core.landmarks import (
    CHIN, CORNER_LEFT, CORNER_RIGHT, LOWER_INNER, LOWER_OUTER, POINT_NAMES, UPPER_INNER, UPPER_OUTER,
)
from .spec import ModelSpec, MuscleSpec, RestShape, load_muscle_model

#: The scale convention: the rest mouth width (corner to corner) is 50 mm, a typical adult
#: value; an image's pixels-per-mm comes from its rest corner-to-corner distance.
REST_WIDTH_MM = 50.0

OO_SECTIONS = ("upper_left", "upper_right", "lower_left", "lower_right")

#: What a node outside a muscle's arc takes of the arc's length inside its cell
#: (:func:`_attachment`).  Lumping on every cell the arc reaches (1) and on the nodes inside
#: the arc only (0) both converge with the segments, and at 4 segments they err on opposite
#: sides of 8 segments (the fitted AA's inner aperture +2.9 % and -9.6 %, IY's upper lip 2.0
#: and 1.1 mm off); chosen against 8 segments on the fitted table at 4 and 6: with 0.5, AA is
#: within 2 % and every fitted posture's seven points within 1.2 mm (docs/model.md, Resolution).
OUTSIDE_SHARE = 0.5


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


# --------------------------------------------------------------------------------------------
# Building it
# --------------------------------------------------------------------------------------------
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
    lay = _place_bodies(spec, shape, n)
    controls = _control_space(spec)
    springs = _build_springs(spec, lay, controls.full_names[:-1])
    masses, node_damping = _masses(spec, lay)
    pairs = np.array([(lay.rows["upper_inner"][j], lay.rows["lower_inner"][j]) for j in lay.interior], int)
    contact_k = spec.contact_stiffness_per_mm * lay.trib[pairs[:, 0]]
    lw, lo = _landmark_weights(lay)
    lattice = _build_lattice(spec, lay)
    for arr in (lay.rest, masses, node_damping, pairs, contact_k, lw, lo):
        arr.setflags(write=False)
    return Network(
        spec=spec, rest_shape=shape, rest_positions_mm=lay.rest, masses_g=masses, node_damping=node_damping,
        springs=springs, contact_pairs=pairs, contact_stiffness=contact_k, rows=lay.rows,
        landmark_weights=lw, landmark_offsets=lo, lattice=lattice, controls=controls, jaw_body=lay.jaw,
        muscle_names=tuple(m.name for m in spec.muscles),
    )


@dataclass(frozen=True)
class _Layout:
    """The bodies at rest, and where they sit along the rows."""

    rest: np.ndarray       # (n_bodies, 2) rest positions: corners, the rows' interior nodes, the jaw
    rows: dict             # row name -> body indices, corner to corner, (segments + 1,)
    corners: tuple[int, int]
    jaw: int
    s: np.ndarray          # (segments + 1,) position along the rows, -1 (left corner) to 1
    line_y: np.ndarray     # (segments + 1,) the rest lip line's height at s
    trib: np.ndarray       # (n_bodies,) tributary length of each node along its rows (mm)
    half_width_mm: float

    @property
    def n_bodies(self) -> int:
        return int(self.rest.shape[0])

    @property
    def ground(self) -> int:
        """The index that stands for the skull at a spring's ``b`` end."""
        return self.n_bodies

    @property
    def interior(self) -> range:
        """Column indices of the rows' interior nodes (the corners excluded)."""
        return range(1, self.s.size - 1)


def _place_bodies(spec: ModelSpec, shape: RestShape, n: int) -> _Layout:
    """Corners, then the interior nodes of the four rows, then the jaw (at the chin), and each
    node's tributary length (for masses, anchors and contact)."""
    half_w = spec.rest_width_mm / 2.0
    s = np.linspace(-1.0, 1.0, n + 1)
    x = half_w * s
    line_y = shape.corner_height_mm * s**2          # the lip line, through both corners
    bump = (1.0 - s**2).clip(0) ** spec.vermilion_profile
    pos: list[np.ndarray] = []

    def add(p) -> int:
        pos.append(np.asarray(p, float))
        return len(pos) - 1

    corner_l = add((x[0], line_y[0]))
    corner_r = add((x[-1], line_y[-1]))
    rows = {}
    for name, dy in (("upper_inner", 0 * bump), ("upper_outer", shape.upper_vermilion_mm * bump),
                     ("lower_inner", 0 * bump), ("lower_outer", -shape.lower_vermilion_mm * bump)):
        ids = [corner_l] + [add((x[j], line_y[j] + dy[j])) for j in range(1, n)] + [corner_r]
        rows[name] = np.array(ids)
    jaw = add((0.0, -shape.chin_depth_mm))
    rest = np.array(pos)

    trib = np.zeros(rest.shape[0])
    for ids in rows.values():
        seg = np.linalg.norm(np.diff(rest[ids], axis=0), axis=1)
        np.add.at(trib, ids[:-1], seg / 2)
        np.add.at(trib, ids[1:], seg / 2)
    # each corner is shared by four rows; count it like a node of two rows (one per band)
    trib[[corner_l, corner_r]] /= 2.0
    return _Layout(rest=rest, rows=rows, corners=(corner_l, corner_r), jaw=jaw, s=s, line_y=line_y, trib=trib,
                   half_width_mm=half_w)


def _control_space(spec: ModelSpec) -> ControlSpace:
    """The speech controls (one per muscle, both sides together; the orbicularis oris; the
    pars marginalis; the jaw) and their expansion to the full per-side, per-section vector."""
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
    return ControlSpace(names=names, lower=lower, upper=upper, full_names=full_names, expand_matrix=expand)


class _SpringList:
    """The springs, added one at a time (:meth:`add`), then packed into :class:`Springs`."""

    def __init__(self, rest: np.ndarray, ground: int):
        self.rest = rest
        self.ground = ground
        self.S: dict[str, list] = {k: [] for k in ("a", "b", "oa", "ob", "jg", "k", "l0", "lin", "kind", "con", "act")}

    def add(self, a, b, k, *, kind, oa=(0, 0), ob=(0, 0), linear=False, jaw_gain=(0, 0), contraction=None,
            activated_by=None, rest_factor=1.0) -> None:
        """One spring from body ``a`` to body ``b`` (or the ground), its rest length the rest
        distance between its ends times ``rest_factor`` (zero if ``linear``)."""
        S, rest = self.S, self.rest
        pa = rest[a] + np.asarray(oa)
        pb = (rest[b] if b != self.ground else 0) + np.asarray(ob)
        S["a"].append(a); S["b"].append(b); S["oa"].append(oa); S["ob"].append(ob)
        S["jg"].append(jaw_gain); S["lin"].append(linear); S["kind"].append(kind)
        S["l0"].append(0.0 if linear else rest_factor * float(np.linalg.norm(pa - pb)))
        S["con"].append(contraction if contraction is not None else {})
        # a muscle spring has no stiffness of its own: its stiffness is k * activation
        S["k"].append(0.0 if activated_by else k)
        S["act"].append({activated_by: k} if activated_by else {})

    def packed(self, spring_damping_s: float, full_muscles: tuple[str, ...]) -> Springs:
        """The parallel arrays, with the contraction and activation columns of ``full_muscles``."""
        S = self.S
        kind = np.array(S["kind"])
        stiffness = np.array(S["k"], float)
        damping = spring_damping_s * stiffness
        damping[kind == "jaw"] = 0.0  # the jaw is critically damped by its own node damping
        # (muscle springs get damping beta * k(u) at run time, see synth.model.springs.spring_constants)
        n_act = len(full_muscles)
        contraction = np.zeros((len(S["a"]), n_act))
        act_k = np.zeros((len(S["a"]), n_act))
        for i, (con, act) in enumerate(zip(S["con"], S["act"])):
            for name, value in con.items():
                contraction[i, full_muscles.index(name)] = value
            for name, value in act.items():
                act_k[i, full_muscles.index(name)] = value
        return Springs(
            a=np.array(S["a"], int), b=np.array(S["b"], int),
            offset_a=np.array(S["oa"], float).reshape(-1, 2), offset_b=np.array(S["ob"], float).reshape(-1, 2),
            jaw_gain_b=np.array(S["jg"], float).reshape(-1, 2), stiffness=stiffness,
            rest_length_mm=np.array(S["l0"], float), damping=damping, linear=np.array(S["lin"], bool),
            kind=kind, contraction=contraction, activation_stiffness=act_k,
        )


def _build_springs(spec: ModelSpec, lay: _Layout, full_muscles: tuple[str, ...]) -> Springs:
    """Every spring, in this order: the bands, the pars marginalis, the anchors, the radial
    muscles, the jaw's positioning spring."""
    springs = _SpringList(lay.rest, lay.ground)
    _band_springs(springs, spec, lay)
    _marginalis_springs(springs, spec, lay)
    _anchor_springs(springs, spec, lay)
    _radial_muscle_springs(springs, spec, lay)
    # the jaw's positioning spring: zero length, its ground end lowered by jaw_mm
    springs.add(lay.jaw, lay.ground, spec.jaw_mass_g * spec.jaw_frequency_rad_s**2, kind="jaw",
                ob=tuple(lay.rest[lay.jaw]), linear=True, jaw_gain=(0.0, -1.0))
    return springs.packed(spec.spring_damping_s, full_muscles)


def _band_springs(springs: _SpringList, spec: ModelSpec, lay: _Layout) -> None:
    """Each band's two rows (contracted by its orbicularis oris section), rungs and braces.

    Rows are in series, so ``k = rigidity / length`` is already per millimetre.  Rungs and
    braces are in parallel along the row: each stands for the tissue of one column (rung) or
    one segment (brace) of width ``h`` (the segments' x spacing), so its axial rigidity is the
    per-mm rigidity times ``h``.  Given per spring instead, halving ``h`` doubled the bands'
    transverse stiffness, and with it how far the inner rows follow the jaw and the outer
    rows (docs/model.md, Resolution).
    """
    rest, n = lay.rest, lay.s.size - 1
    h = 2.0 * lay.half_width_mm / n

    def section(band: str, xm: float) -> str:
        return f"{band}_{'left' if xm < 0 else 'right'}"

    for band in ("upper", "lower"):
        inner, outer = lay.rows[f"{band}_inner"], lay.rows[f"{band}_outer"]
        for ids, c_max in ((inner, spec.oo_inner_max_contraction), (outer, spec.oo_outer_max_contraction)):
            for i, j in zip(ids[:-1], ids[1:]):
                length = np.linalg.norm(rest[i] - rest[j])
                sec = section(band, 0.5 * (rest[i, 0] + rest[j, 0]))
                springs.add(i, j, spec.row_rigidity / length, kind="row",
                            contraction={f"orbicularis_oris_{sec}": c_max})
        for j in range(1, n):
            length = np.linalg.norm(rest[inner[j]] - rest[outer[j]])
            springs.add(inner[j], outer[j], spec.rung_rigidity_per_mm * h / length, kind="rung")
        for j in range(1, n - 1):
            for p, q in ((inner[j], outer[j + 1]), (outer[j], inner[j + 1])):
                springs.add(p, q, spec.brace_rigidity_per_mm * h / np.linalg.norm(rest[p] - rest[q]), kind="brace")


def _marginalis_springs(springs: _SpringList, spec: ModelSpec, lay: _Layout) -> None:
    """The pars marginalis: a contractile element between each upper and lower inner-lip pair.

    It draws the lips together with a tension u * T nearly independent of their gap (a long
    spring, slack ``slack`` past contact, so the tension changes by gap / slack: the plateau of
    a muscle's force-length curve).  Once the lips touch, the contact constraint holds them.
    A tension that grew with the gap (a short spring) would pull the upper lip down hardest
    while the jaw is still open, and on a step into a closure (EH -> TH, AA -> P) the upper
    lip dipped 1.3 mm past its closed position before the lower lip arrived.  The band rows
    cannot close the lips: the inner rows are straight at rest, so shortening them only
    narrows the mouth.  The midline pair is shared by both sides.
    """
    slack = spec.oo_marginal_slack_mm
    for j in lay.interior:
        upper_node, lower_node = lay.rows["upper_inner"][j], lay.rows["lower_inner"][j]
        k_pair = spec.oo_marginal_tension_per_mm * lay.trib[upper_node] / slack
        sj = lay.s[j]
        sides = ("left", "right") if abs(sj) < 1e-12 else (("left",) if sj < 0 else ("right",))
        for side in sides:
            springs.add(upper_node, lower_node, k_pair / len(sides), kind="muscle", linear=True,
                        oa=(0.0, slack), activated_by=f"{MARGINALIS}_{side}")


def _anchor_springs(springs: _SpringList, spec: ModelSpec, lay: _Layout) -> None:
    """Zero-length springs from every node to the skull, or (lower band) partly to the jaw."""
    rest, rows, jaw = lay.rest, lay.rows, lay.jaw
    corner_l, corner_r = lay.corners
    lower_ids = set(rows["lower_inner"][1:-1]) | set(rows["lower_outer"][1:-1])
    upper_ids = set(rows["upper_inner"][1:-1]) | set(rows["upper_outer"][1:-1])
    for body in range(lay.n_bodies - 1):
        k = spec.anchor_stiffness_per_mm * lay.trib[body]
        if body in upper_ids:
            k *= spec.upper_anchor_factor
        if body in lower_ids or body in (corner_l, corner_r):
            share = float(_interp_share(spec.lower_anchor_jaw_share, abs(rest[body, 0]) / lay.half_width_mm))
            if body in (corner_l, corner_r):
                share *= 0.5  # a corner belongs half to each band
        else:
            share = 0.0
        if share < 1.0:
            springs.add(body, lay.ground, k * (1 - share), kind="anchor", ob=tuple(rest[body]), linear=True)
        if share > 0.0:
            springs.add(body, jaw, k * share, kind="anchor", ob=tuple(rest[body] - rest[jaw]), linear=True)


def _attachment(m: MuscleSpec, sign: float, lay: _Layout, source: str) -> tuple[np.ndarray, np.ndarray]:
    """The nodes muscle ``m`` attaches to on one side (``sign`` -1 left, +1 right), and each
    one's share of the muscle (summing to 1): (A,) int and (A,) float.

    The attachment is a uniform line load along the arc ``sign * s`` in ``s_range`` of its
    row(s), lumped on the nodes by the arc's length inside each node's cell (its tributary
    half-segments), so the muscle's force and its point of action do not depend on the
    segments.  A node outside the arc whose cell the arc reaches takes half of that length
    (:data:`OUTSIDE_SHARE`).  Attached with equal shares to the nodes inside the arc, as
    before, the lower lip's depressor opened the lips 0.7 mm at 4 segments and 2.7 mm at 16.
    A zero-length arc is a point load on the node whose cell holds it (split at a cell edge).
    """
    corner_l, corner_r = lay.corners
    if m.row == "corner":
        return np.array([corner_l if sign < 0 else corner_r]), np.ones(1)
    row_names = ("upper_inner", "lower_inner") if m.row == "corner_band" else (m.row,)
    lo, hi = sorted((sign * m.s_range[0], sign * m.s_range[1]))
    s, half = lay.s, 1.0 / (lay.s.size - 1)          # the cells are [s_j - half, s_j + half], within [-1, 1]
    cell_lo, cell_hi = np.maximum(s - half, -1.0), np.minimum(s + half, 1.0)
    if hi - lo > 1e-9:
        share = np.clip(np.minimum(cell_hi, hi) - np.maximum(cell_lo, lo), 0.0, None)
        share[(s < lo - 1e-9) | (s > hi + 1e-9)] *= OUTSIDE_SHARE
    else:
        share = ((cell_lo <= lo + 1e-12) & (lo <= cell_hi + 1e-12)).astype(float)
    weights: dict[int, float] = {}
    for rn in row_names:
        for body, w in zip(lay.rows[rn], share):
            if w > 1e-12:
                weights[int(body)] = weights.get(int(body), 0.0) + float(w)
    if not weights:
        raise DataFileError(
            f"{source}: muscle {m.name} attaches to no node at segments={lay.s.size - 1} "
            f"(row {m.row}, s in {list(m.s_range)}); expected an arc within [-1, 1]"
        )
    w = np.array(list(weights.values()))
    return np.array(list(weights), int), w / w.sum()


def _radial_muscle_springs(springs: _SpringList, spec: ModelSpec, lay: _Layout) -> None:
    """The radial muscles, mirrored: fan springs from the origin to each attachment node, the
    muscle's stiffness shared among them by :func:`_attachment`."""
    rest, jaw = lay.rest, lay.jaw
    for m in spec.muscles:
        for side, sign in (("left", -1.0), ("right", 1.0)):
            nodes, shares = _attachment(m, sign, lay, spec.source)
            centroid = shares @ rest[nodes]
            theta = np.deg2rad(m.direction_deg if sign > 0 else 180.0 - m.direction_deg)
            origin = centroid + m.length_mm * np.array([np.cos(theta), np.sin(theta)])
            for body, share in zip(nodes, shares):
                kw = dict(kind="muscle", activated_by=f"{m.name}_{side}", rest_factor=1.0 - m.max_contraction)
                if m.origin == "jaw":
                    springs.add(body, jaw, m.stiffness * share, ob=tuple(origin - rest[jaw]), **kw)
                else:
                    springs.add(body, lay.ground, m.stiffness * share, ob=tuple(origin), **kw)


def _masses(spec: ModelSpec, lay: _Layout) -> tuple[np.ndarray, np.ndarray]:
    """Node masses (g) and node damping gamma_i of eq. (3), each (n_bodies,)."""
    m_jaw = spec.jaw_mass_g
    masses = spec.density_g_per_mm * lay.trib
    masses[lay.jaw] = m_jaw
    node_damping = spec.node_damping_per_s * masses
    # slightly over-critical: coupled to the lower lip, an exactly critical jaw gives a mode with
    # damping ratio 0.97 (synth.model.dynamics.modal_damping_ratios)
    node_damping[lay.jaw] = 2.4 * m_jaw * spec.jaw_frequency_rad_s
    return masses, node_damping


def _landmark_weights(lay: _Layout) -> tuple[np.ndarray, np.ndarray]:
    """The seven points as weights (7, n_bodies) and offsets (7, 2): each is one body."""
    mid = (lay.s.size - 1) // 2
    rows = lay.rows
    body_of = {CORNER_LEFT: lay.corners[0], CORNER_RIGHT: lay.corners[1],
               UPPER_OUTER: rows["upper_outer"][mid], LOWER_OUTER: rows["lower_outer"][mid],
               UPPER_INNER: rows["upper_inner"][mid], LOWER_INNER: rows["lower_inner"][mid], CHIN: lay.jaw}
    lw = np.zeros((len(POINT_NAMES), lay.n_bodies))
    lo = np.zeros((len(POINT_NAMES), 2))
    for point, body in body_of.items():
        lw[point, body] = 1.0
    return lw, lo


def _interp_share(pairs, x):
    xs = np.array([p[0] for p in pairs])
    ys = np.array([p[1] for p in pairs])
    order = np.argsort(xs)
    return np.interp(x, xs[order], ys[order])


def _build_lattice(spec: ModelSpec, lay: _Layout) -> Lattice:
    """Coupling quads: two sets of rings around the upper and lower bands (section 5.2)."""
    cp = spec.coupling
    half_w = lay.half_width_mm
    rest, rows, jaw, line_y = lay.rest, lay.rows, lay.jaw, lay.line_y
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
