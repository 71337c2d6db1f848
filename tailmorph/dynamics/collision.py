"""Sphere over-approximation for tail–torso self-collision (MODEL_SPEC §4).

Default layout (:class:`CollisionGeometry`):

* **Torso**: ``torso_spheres`` (default 5) spheres centred on the torso's long
  (Y) axis, at the centres of equal slabs of the box; each radius is the
  half-diagonal of its slab, so the union contains the whole box.
  With the default 0.3 × 1.0 × 0.3 m torso: centres y = −0.4 … 0.4 m,
  radius √(0.15² + 0.15² + 0.1²) = 0.2345 m.
* **Tail**: one sphere at every tail joint and at the tip, radius = the
  half-diagonal of the tail cross-section (0.0707 m by default).
* The joint at the torso (tail joint 1) is the attachment and is exempt.
  Tail spheres whose arc length from the attachment is shorter than
  ``exempt_arc_length`` are exempt too, because at rest they already lie inside
  the rear torso sphere's bulge behind the rear face (the over-approximation,
  not the torso, would make the rest pose infeasible). ``None`` (default) sets
  it to the shortest arc length that is collision-free at rest,
  ``r_torso + r_tail − (distance from the rear sphere centre to the attachment)``
  (0.2345 + 0.0707 − 0.1 = 0.2052 m at the defaults). This only matters for
  short links (e.g. one link per vertebra): an exempt sphere can reach the torso
  only by curling the chain, and then the spheres further along the chain are
  checked and catch it (no counter-example in a 20,000-pose random search,
  ``tests/test_collision.py``). For variable lengths the exemption is decided
  from the lower bound on link lengths (l ≥ 0.2 m exempts only spheres with arc
  length below 0.2052 m, i.e. none beyond the first link's end when l_1 ≥ 0.21).

Each remaining pair must satisfy ‖c_tail − c_torso‖ ≥ r_tail + r_torso. The
constraint function is written as ``g = (r₁ + r₂)² − ‖d‖² ≤ 0`` (smooth).
The tail sphere centres are computed in the torso frame, so ``g`` depends
only on the tail joint angles and the lengths.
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
    """Sphere layout parameters (see module docstring)."""

    torso_spheres: int = 5
    tail_radius: float | None = None
    exempt_arc_length: float | None = None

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

    def default_exempt_arc_length(self, body: BodyPlan) -> float:
        if self.exempt_arc_length is not None:
            return float(self.exempt_arc_length)
        centres, r_t = self.torso_centres_radius(body)
        gap = float(np.min(np.linalg.norm(centres - body.attachment, axis=1)))
        return max(0.0, r_t + self.tail_sphere_radius(body) - gap)

    def checked_points(self, lengths_for_exemption: np.ndarray, body: BodyPlan) -> list[int]:
        """Indices (into tail points 1…n; n = tip) of tail spheres that are constrained.

        Point j (1-based, j = 1…n) is the proximal end of link j+1 or, for
        j = n, the tip; its rest arc length is ``sum(lengths[:j])``.
        """
        arc = np.cumsum(np.asarray(lengths_for_exemption, dtype=float))
        s_min = self.default_exempt_arc_length(body)
        return [j for j in range(1, len(arc) + 1) if arc[j - 1] >= s_min - 1e-12]

    def to_dict(self) -> dict:
        return {
            "torso_spheres": self.torso_spheres,
            "tail_radius": self.tail_radius,
            "exempt_arc_length": self.exempt_arc_length,
        }


def collision_function(
    n_links: int,
    body: BodyPlan = BodyPlan(),
    geometry: CollisionGeometry = CollisionGeometry(),
    lengths_for_exemption=None,
) -> ca.Function:
    """``collision(q_tail, lengths) -> g``: (n_pairs,) values, m²; feasible iff every g ≤ 0.

    ``lengths_for_exemption`` (n,) decides which spheres are exempt (default:
    the uniform design). Pairs are ordered tail point major, torso sphere minor.
    """
    if lengths_for_exemption is None:
        lengths_for_exemption = np.full(n_links, body.tail_length / n_links)
    pts_fn = tail_points(n_links, body)
    qt = ca.SX.sym("q_tail", 2 * n_links)
    L = ca.SX.sym("lengths", n_links)
    P = pts_fn(qt, L)
    centres, r_t = geometry.torso_centres_radius(body)
    rr = (r_t + geometry.tail_sphere_radius(body)) ** 2
    g = []
    for j in geometry.checked_points(lengths_for_exemption, body):
        for c in centres:
            d = P[:, j] - ca.DM(c)
            g.append(rr - ca.dot(d, d))
    g = ca.vertcat(*g) if g else ca.SX.zeros(0, 1)
    return ca.Function("collision", [qt, L], [g], ["q_tail", "lengths"], ["g"])
