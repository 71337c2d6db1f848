"""Sphere over-approximation for tail–torso self-collision (docs/model.md §4).

Default layout (:class:`CollisionGeometry`):

* **Torso**: ``torso_spheres`` (default 5) spheres centred on the torso's long
  (Y) axis, at the centres of equal slabs of the box; each radius is the
  half-diagonal of its slab, so the union contains the whole box.
  With the default 0.3 × 1.0 × 0.3 m torso: centres y = −0.4 … 0.4 m,
  radius √(0.15² + 0.15² + 0.1²) = 0.2345 m.
* **Tail**: one sphere at every tail joint and at the tip, radius = the
  half-diagonal of the tail cross-section (0.0707 m by default).
* The joint at the torso (tail joint 1) is the attachment and is exempt.
* A (tail sphere, torso sphere) **pair** is exempt when it would already
  overlap at rest: the spheres over-approximate the bodies, so near the
  attachment a tail sphere sits inside the rear torso sphere's bulge behind the
  rear face without touching the torso. With the defaults only the rear torso
  sphere (centre y = −0.4 m) can be affected, and only for tail spheres with
  rest arc length < 0.2345 + 0.0707 − 0.1 = 0.2052 m from the attachment;
  such a sphere is still checked against the other four torso spheres, so
  curling the tail into the torso is caught. The rest arc length used is the
  shortest the sphere can have: the fixed design's for fixed lengths, and
  j · ``min_link_length`` (the tip: the tail length) for variable lengths.
  This rule leaves the rest pose feasible for every design (tested for n =
  1…6 and 30 links).

Each remaining pair must satisfy ‖c_tail − c_torso‖ ≥ r_tail + r_torso. The
constraint function is written as ``g = (r₁ + r₂)² − ‖d‖² ≤ 0`` (smooth).
The tail sphere centres are computed in the torso frame, so ``g`` depends
only on the tail joint angles and the lengths.

**Tail self-collision** (``self_collision = true``, off by default; long chains,
docs/model.md §9): two tail points (joints 1…n and the tip) at least ``4 r`` apart
along the resting tail (:func:`far_pairs`) must stay ``2 r`` apart,
``g = (2 r)² − ‖p_i − p_j‖² ≤ 0``. Points closer than ``4 r`` in arc length are
neighbours whose spheres may overlap on a bent but not self-crossing tail, so they are not
compared; the same pairs are what validation's self-clearance measures
(:mod:`tailmorph.dynamics.self_clearance`). The pairs depend on where the bones are: for a
variable-length tail, whose bones are being optimised, every pair of points that are not
one bone's two ends is a row, gated by its arc length s along the tail,
``g = (2 r)² · gate(s) − ‖p_i − p_j‖² ≤ 0`` (:func:`arc_gate`: 0 below 3.5 r of arc, 1 from
4 r, a smoothstep between), so that the far pairs at the optimised lengths keep exactly
what validation measures, near pairs keep nothing as on a fixed-length tail, and the
rows stay differentiable in the lengths.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from .symbolic import tail_points
from ..model.config import BodyPlan


@dataclass(frozen=True)
class CollisionGeometry:
    """Sphere layout parameters (see module docstring).

    Attributes
    ----------
    torso_spheres : int
        Spheres along the torso's long axis that over-approximate the torso box (default 5).
    tail_radius : float or None
        Radius of the tail-point spheres, m (default unset: half the diagonal of the tail's cross-section).
    enabled : bool
        Constrain tail–torso collision (default true). False drops every collision constraint
        (a sensitivity variant, not a physical tail).
    self_collision : bool
        Also keep the tail clear of itself (default false: the study's six links cannot reach
        themselves; on for per-vertebra predictions). Variable lengths: arc-gated rows (module docstring).
    """

    torso_spheres: int = 5
    tail_radius: float | None = None
    enabled: bool = True
    self_collision: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.torso_spheres, (int, np.integer)) or isinstance(self.torso_spheres, bool) or self.torso_spheres < 1:
            raise ValueError(f"collision.torso_spheres must be an integer >= 1, got {self.torso_spheres!r}")
        for name in ("enabled", "self_collision"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"collision.{name} must be true or false, got {getattr(self, name)!r}")
        if self.tail_radius is not None and not (isinstance(self.tail_radius, (int, float)) and self.tail_radius > 0):
            raise ValueError(f"collision.tail_radius must be a number > 0 (or unset), got {self.tail_radius!r}")

    def torso_centres_radius(self, body: BodyPlan) -> tuple[np.ndarray, float]:
        """((K, 3) centres in the torso frame, m; common radius, m)."""
        k = int(self.torso_spheres)
        if k < 1:
            raise ValueError(f"torso_spheres must be >= 1, got {k}")
        bx, by, bz = body.torso_box
        slab = by / k
        ys = -by / 2 + slab * (np.arange(k) + 0.5)
        centres = np.column_stack([np.zeros(k), ys, np.zeros(k)])
        return centres, math.sqrt((bx / 2) ** 2 + (bz / 2) ** 2 + (slab / 2) ** 2)

    def tail_sphere_radius(self, body: BodyPlan) -> float:
        if self.tail_radius is not None:
            return float(self.tail_radius)
        return math.hypot(body.tail_box[0] / 2, body.tail_box[2] / 2)

    def checked_pairs(self, min_arc_lengths, body: BodyPlan) -> tuple[tuple[int, int], ...]:
        """(tail point j, torso sphere c) pairs that are constrained.

        Tail point j = 1…n is the proximal end of link j + 1 or, for j = n, the
        tip; ``min_arc_lengths[j-1]`` is its shortest possible rest arc length
        from the attachment, m. A pair is exempt when the two spheres would
        overlap at that rest position. Empty when ``enabled`` is False.
        """
        if not self.enabled:
            return ()
        centres, r_t = self.torso_centres_radius(body)
        rr = r_t + self.tail_sphere_radius(body)
        out = []
        for j, s in enumerate(np.asarray(min_arc_lengths, dtype=float), start=1):
            rest = body.attachment + np.array([0.0, -s, 0.0])
            for c, centre in enumerate(centres):
                if np.linalg.norm(rest - centre) >= rr - 1e-12:
                    out.append((j, c))
        return tuple(out)

    def to_dict(self) -> dict:
        d = {"torso_spheres": self.torso_spheres, "tail_radius": self.tail_radius}
        if not self.enabled:  # written only when off: the default layout keeps its spec hash
            d["enabled"] = False
        if self.self_collision:  # written only when on, for the same reason
            d["self_collision"] = True
        return d

    def self_distance(self, body: BodyPlan) -> float:
        """2 r, m: how far apart two far tail points must stay (two tail spheres touching)."""
        return 2 * self.tail_sphere_radius(body)

    def self_pairs(self, lengths, body: BodyPlan, variable_lengths: bool = False) -> tuple[tuple[int, int], ...]:
        """(tail point i, tail point j) pairs kept apart when ``self_collision`` (else empty); points 0…n as in
        :func:`~tailmorph.dynamics.symbolic.tail_points` (0: tail joint 1 at the attachment, n: the tip).

        Fixed lengths: the far pairs of ``lengths`` (:func:`far_pairs`). Variable lengths: every pair that is not
        one bone's two ends (j ≥ i + 2), since which pairs are far depends on the lengths being optimised; their
        rows are gated by the arc length (:func:`self_collision_function` with ``gated``)."""
        if not (self.enabled and self.self_collision):
            return ()
        if variable_lengths:
            i, j = np.triu_indices(len(lengths) + 1, k=2)
            return tuple(zip(i.tolist(), j.tolist()))
        return far_pairs(lengths, self.tail_sphere_radius(body))


def far_pairs(lengths, radius: float) -> tuple[tuple[int, int], ...]:
    """(i, j), i < j, of tail points 0…n (joints and tip) at least ``4 radius`` apart along the resting tail.

    ``lengths`` (n,) m, ``radius`` m (the tail-point sphere radius). The one pair rule of tail self-collision,
    for the NLP's rows and for validation's self-clearance.
    """
    arcs = np.concatenate([[0.0], np.cumsum(np.asarray(lengths, dtype=float))])
    i, j = np.triu_indices(len(arcs), k=1)
    far = (arcs[j] - arcs[i]) >= 4 * radius
    return tuple(zip(i[far].tolist(), j[far].tolist()))


def min_arc_lengths(lengths, variable_lengths: bool = False, min_link_length: float = 0.2, tail_length: float | None = None) -> np.ndarray:
    """(n,) shortest rest arc lengths of tail points 1…n (see :meth:`CollisionGeometry.checked_pairs`)."""
    lengths = np.asarray(lengths, dtype=float)
    if not variable_lengths:
        return np.cumsum(lengths)
    n = lengths.size
    total = float(lengths.sum()) if tail_length is None else float(tail_length)
    arcs = min_link_length * np.arange(1, n + 1, dtype=float)
    arcs[-1] = total
    return arcs


def collision_function(
    n_links: int,
    body: BodyPlan = BodyPlan(),
    geometry: CollisionGeometry = CollisionGeometry(),
    pairs=None,
) -> ca.Function:
    """``collision(q_tail, lengths) -> g``: (n_pairs,) values, m²; feasible iff every g ≤ 0.

    ``pairs``: (tail point, torso sphere) pairs to constrain; default: those of
    the uniform design (:meth:`CollisionGeometry.checked_pairs`). Pairs are in
    the given order (tail point major by default).
    """
    if pairs is None:
        pairs = geometry.checked_pairs(min_arc_lengths(np.full(n_links, body.tail_length / n_links)), body)
    pts_fn = tail_points(n_links, body)
    qt = ca.SX.sym("q_tail", 2 * n_links)
    L = ca.SX.sym("lengths", n_links)
    P = pts_fn(qt, L)
    centres, r_t = geometry.torso_centres_radius(body)
    rr = (r_t + geometry.tail_sphere_radius(body)) ** 2
    g = [rr - ca.sumsqr(P[:, j] - ca.DM(centres[c])) for j, c in pairs]
    g = ca.vertcat(*g) if g else ca.SX.zeros(0, 1)
    return ca.Function("collision", [qt, L], [g], ["q_tail", "lengths"], ["g"])


#: Width of the arc-length band over which a variable-length tail's self-collision rows switch on, in tail-sphere
#: radii: a pair keeps nothing below (4 − GATE_WIDTH) r of arc and the full 2 r from 4 r on, as a fixed-length tail's
#: far pairs do (docs/model.md §9). Narrow, so that the variable rows ask hardly more than the fixed ones.
GATE_WIDTH = 0.5


def arc_gate(arc, radius):
    """How much of the squared self-collision distance two tail points ``arc`` m apart along the tail keep, 0…1.

    0 up to ``(4 − GATE_WIDTH) radius`` of arc, 1 from ``4 radius`` (the far pairs of :func:`far_pairs`), the
    smoothstep 3x² − 2x³ between (continuously differentiable in the lengths). CasADi or NumPy."""
    x = (arc - (4 - GATE_WIDTH) * radius) / (GATE_WIDTH * radius)
    x = ca.fmin(ca.fmax(x, 0), 1) if isinstance(x, (ca.SX, ca.MX)) else np.clip(x, 0.0, 1.0)
    return x * x * (3 - 2 * x)


def self_collision_function(n_links: int, pairs, body: BodyPlan = BodyPlan(),
                            geometry: CollisionGeometry = CollisionGeometry(), gated: bool = False) -> ca.Function:
    """``self_collision(q_tail, lengths) -> g``: (n_pairs,) values ``(2 r)² − ‖p_i − p_j‖²``, m²; clear iff every
    g ≤ 0. ``pairs``: (i, j) tail points (:meth:`CollisionGeometry.self_pairs`).

    ``gated`` (variable lengths): ``(2 r)² · arc_gate(s_ij) − ‖p_i − p_j‖²``, with s_ij the pair's arc length along
    the tail (the lengths are decision variables): a pair at least 4 r apart along the tail keeps 2 r, as for
    fixed lengths; a pair closer than (4 − GATE_WIDTH) r along it keeps nothing."""
    pts_fn = tail_points(n_links, body)
    qt = ca.SX.sym("q_tail", 2 * n_links)
    L = ca.SX.sym("lengths", n_links)
    P = pts_fn(qt, L)
    rr = geometry.self_distance(body) ** 2
    r = geometry.tail_sphere_radius(body)
    arcs = ca.vertcat(0, ca.cumsum(L))
    g = [rr * (arc_gate(arcs[j] - arcs[i], r) if gated else 1) - ca.sumsqr(P[:, i] - P[:, j]) for i, j in pairs]
    g = ca.vertcat(*g) if g else ca.SX.zeros(0, 1)
    return ca.Function("self_collision", [qt, L], [g], ["q_tail", "lengths"], ["g"])
