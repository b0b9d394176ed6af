"""The assembled mechanical system: net forces, energies and tangent matrices.

Combines the springs (with their dashpots), the per-node damping of eq. (3) and the lip
contact into what the integrators and the equilibrium solver need.  A *full* control vector
(shape ``(n_full,)``, see :class:`synth.core.controls.ControlSpace`) holds the per-side muscle
activations followed by the jaw opening in mm; :meth:`Mechanics.constants` turns it into
per-spring constants once, so that the many force evaluations under one vector are cheap.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np

from . import springs as sp
from .geometry import Network

log = logging.getLogger(__name__)


def _fold(X: np.ndarray, row: np.ndarray, name: str) -> str:
    """Where the contour ``row`` (node indices, left to right) folds back: its x stops
    increasing.  "" if it does not."""
    dx = np.diff(X[row, 0])
    bad = np.flatnonzero(dx <= 0)
    if bad.size == 0:
        return ""
    k = int(bad[0])
    return (f"{name} folds back at {bad.size} of its {dx.size} segments, first between nodes "
            f"{int(row[k])} (x {X[row[k], 0]:.4f} mm) and {int(row[k + 1])} (x {X[row[k + 1], 0]:.4f} mm)")


@dataclass(frozen=True, eq=False)
class Mechanics:
    """Force model of a :class:`~synth.model.geometry.Network`."""

    net: Network

    @cached_property
    def G(self) -> np.ndarray:
        return sp.incidence(self.net)

    @cached_property
    def Gc(self) -> np.ndarray:
        return sp.contact_incidence(self.net)

    @cached_property
    def mass_dof(self) -> np.ndarray:
        """Mass per degree of freedom (2B,), interleaved x/y."""
        return np.repeat(self.net.masses_g, 2)

    @cached_property
    def node_damping_dof(self) -> np.ndarray:
        return np.repeat(self.net.node_damping, 2)

    @property
    def contact_damping_s(self) -> float:
        # contact pairs are damped like springs (Rayleigh beta), so a closure does not bounce
        return self.net.spec.spring_damping_s

    def constants(self, u_full: np.ndarray) -> sp.SpringConstants:
        """Spring constants under a full control vector, after the bounds and joint limit
        (:meth:`synth.core.controls.ControlSpace.limit_full`) are enforced."""
        u_full = self.net.controls.limit_full(u_full)
        return sp.spring_constants(self.net, u_full[:-1], float(u_full[-1]),
                                   damping_s=self.net.spec.spring_damping_s,
                                   transverse_fraction=self.net.spec.spring_damping_transverse)

    def _consts(self, u_or_consts) -> sp.SpringConstants:
        return u_or_consts if isinstance(u_or_consts, sp.SpringConstants) else self.constants(u_or_consts)

    def forces(self, X: np.ndarray, V: np.ndarray | None, u_full) -> np.ndarray:
        """Net force on every body (n_bodies, 2): springs, dashpots, node damping, contact.

        ``u_full`` is a full control vector or its :meth:`constants`.
        """
        c = self._consts(u_full)
        F = sp.spring_forces(self.G, X, V, c)
        F += sp.contact_forces(self.Gc, self.net.contact_stiffness, X, V, self.contact_damping_s)
        if V is not None:
            F -= self.net.node_damping[:, None] * V
        return F

    def static_forces(self, X: np.ndarray, u_full) -> np.ndarray:
        return self.forces(X, None, u_full)

    def energy(self, X: np.ndarray, u_full) -> float:
        """Potential energy (springs + contact), whose gradient is minus the static force."""
        c = self._consts(u_full)
        return sp.spring_energy(self.G, X, c) + sp.contact_energy(self.Gc, self.net.contact_stiffness, X)

    def matrices(self, X: np.ndarray, u_full, *, projected: bool = False, with_damping: bool = True,
                 all_contacts: bool = False, contact_pairs: np.ndarray | None = None):
        """Tangent stiffness K and damping C, each (2B, 2B) interleaved x/y, at positions X.

        ``contact_pairs`` (bool, (P,)) chooses which lip pairs count as in contact (default:
        the overlapping ones; ``all_contacts``: every pair).
        """
        c = self._consts(u_full)
        K, C = sp.spring_matrices(self.G, X, c, projected=projected, with_damping=with_damping)
        Kc = sp.contact_stiffness_yy(self.Gc, self.net.contact_stiffness, X, all_active=all_contacts,
                                     pairs=contact_pairs)
        K[1::2, 1::2] += Kc
        if with_damping:
            C[1::2, 1::2] += self.contact_damping_s * Kc
            C[np.diag_indices_from(C)] += self.node_damping_dof
        return K, C

    def held_basis(self, held: np.ndarray) -> np.ndarray:
        """Basis T (2B, r) of the motions that keep each held lip pair (bool (P,)) together:
        ``x = T q``, each held pair's lower node taking its upper node's coordinates, every other
        coordinate its own (the contact constraint's reduced coordinates)."""
        pairs = self.net.contact_pairs[np.asarray(held, bool)]
        n = 2 * self.net.n_bodies
        lower = np.concatenate([2 * pairs[:, 1], 2 * pairs[:, 1] + 1])
        upper = np.concatenate([2 * pairs[:, 0], 2 * pairs[:, 0] + 1])
        keep = np.ones(n, bool)
        keep[lower] = False
        cols = np.cumsum(keep) - 1
        T = np.zeros((n, int(keep.sum())))
        T[np.flatnonzero(keep), cols[keep]] = 1.0
        T[lower, cols[upper]] = 1.0
        return T

    def contact_closing(self, X: np.ndarray, V: np.ndarray, margin_mm: float) -> np.ndarray:
        """Pairs overlapping, or closing (gap shrinking) and within ``margin_mm``: (P,) bool."""
        g = sp.contact_gaps(self.Gc, X)
        rate = self.Gc @ V[:, 1]
        return (g < 0) | ((g < margin_mm) & (rate < 0))

    @cached_property
    def _pair_mass(self) -> tuple[np.ndarray, np.ndarray]:
        m = self.net.masses_g
        up, lo = self.net.contact_pairs[:, 0], self.net.contact_pairs[:, 1]
        return m[up] / (m[up] + m[lo]), m[lo] / (m[up] + m[lo])

    def project_contacts(self, X: np.ndarray, V: np.ndarray | None = None) -> bool:
        """Resolve lip interpenetration in place: the contact constraint.

        Every pair whose upper node lies below its lower node is joined: both nodes move to
        their mass-weighted mean position (so momentum is kept) and take their mean velocity
        (a perfectly inelastic contact: lips do not bounce).  Touching lips stick rather than
        slide (moist lips adhere), so the two contours coincide along the contact and cannot
        cross between nodes either.  The penalty force carries the pressure between the lips;
        this projection guarantees they never cross.  Returns True if any pair was joined.
        """
        up, lo = self.net.contact_pairs[:, 0], self.net.contact_pairs[:, 1]
        hit = X[up, 1] - X[lo, 1] < 0
        if not hit.any():
            return False
        wu, wl = self._pair_mass
        u, l = up[hit], lo[hit]
        mean = wu[hit, None] * X[u] + wl[hit, None] * X[l]
        X[u] = mean
        X[l] = mean
        if V is not None:
            vm = wu[hit, None] * V[u] + wl[hit, None] * V[l]
            V[u] = vm
            V[l] = vm
        return True

    def lips_within(self, X: np.ndarray, gap_mm: float) -> bool:
        """Whether any contact pair's upper node is less than ``gap_mm`` above its lower node."""
        up, lo = self.net.contact_pairs[:, 0], self.net.contact_pairs[:, 1]
        return bool(np.min(X[up, 1] - X[lo, 1]) < gap_mm)

    def resolve_contacts(self, X: np.ndarray, V: np.ndarray | None = None, *, near_mm: float,
                         warn: bool = True) -> str:
        """The dynamics' contact step, in place: join crossed pairs (:meth:`project_contacts`),
        then, if any pair crossed or is within ``near_mm``, keep the contours from crossing
        between the pairs (:meth:`separate_contours`, whose result, and ``warn``, this passes on).

        Nearly touching lips can cross between nodes with no pair crossed (near a corner, when
        the two rows shift sideways differently): on the fitted visemes a step AA -> P crossed
        by 26 um that way while the separation ran only after a joined pair.  The gate keeps
        the separation (about 60 us) off the sub-steps where the lips are well apart.
        """
        joined = self.project_contacts(X, V)
        if joined or self.lips_within(X, near_mm):
            return self.separate_contours(X, V, warn=warn)
        return ""

    def separate_contours(self, X: np.ndarray, V: np.ndarray | None = None, *, passes: int = 3,
                          warn: bool = True) -> str:
        """Keep the inner lip contours from crossing *between* contact pairs, in place.

        Pairs are matched by column, but the two rows can shift sideways differently (near a
        corner pulled down, the lower row bunches), and then the polylines can cross between
        nodes.  Each node of one inner contour that lies on the wrong side of the other contour
        (interpolated at its x) is moved vertically onto it.  If every node of both contours is
        on its own side, the contours cannot cross anywhere (their difference is linear between
        the union of their nodes).  The moves are tiny (hundredths of a mm).

        A contour whose x does not increase along it (folded back on itself) is no function
        of x, and then nothing is moved: the result says which contour folds and where, and is
        logged as a warning (at debug level with ``warn=False``: the simulator, which calls
        this every sub-step, warns once per run itself).  The result is "" when the separation ran.
        """
        upper, lower = self.net.rows["upper_inner"], self.net.rows["lower_inner"]
        # the moves below are vertical, so a contour that does not fold now does not later
        folded = "; ".join(f for f in (_fold(X, upper, "upper_inner"), _fold(X, lower, "lower_inner")) if f)
        if folded:
            # a folded contour is no function of x: nothing sensible to interpolate
            log.log(logging.WARNING if warn else logging.DEBUG,
                    "lip contour separation skipped: %s; the inner lip contours may cross", folded)
            return folded
        # (row to move, the other row, +1 if the moved row must stay above the other)
        sides = ((lower, upper, -1.0), (upper, lower, 1.0))
        for _ in range(passes):
            moved = False
            for row, other, sign in sides:
                inner = row[1:-1]
                limit = np.interp(X[inner, 0], X[other, 0], X[other, 1])
                bad = sign * (X[inner, 1] - limit) < 0
                if bad.any():
                    idx = inner[bad]
                    X[idx, 1] = limit[bad]
                    if V is not None:  # keep only the velocity that moves it back to its side
                        V[idx, 1] = sign * np.maximum(sign * V[idx, 1], 0.0)
                    moved = True
            if not moved:
                break
        return ""

    def kinetic_energy(self, V: np.ndarray) -> float:
        return float(0.5 * np.sum(self.net.masses_g[:, None] * V**2))

    def rest_full(self) -> np.ndarray:
        return self.net.controls.expand(self.net.controls.rest())


@lru_cache(maxsize=32)
def mechanics(net: Network) -> Mechanics:
    """The (cached) :class:`Mechanics` of a network: the simulator and the equilibrium solver
    share one per network, with its incidence matrices and the integrators' memoised bounds."""
    return Mechanics(net)
