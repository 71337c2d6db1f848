"""Tail self-clearance: how close the tail comes to itself along a trajectory (long chains, docs/model.md §9).

With 20–40 joints of ±60° a tail could in principle curl through itself, which the
collision constraints (tail points against the torso) do not see. The clearance of a
configuration is the smallest distance between two tail points (joints and tip) that
are at least ``4 r`` apart along the tail, minus ``2 r`` (r: the tail-point sphere
radius, :meth:`~tailmorph.dynamics.collision.CollisionGeometry.tail_sphere_radius`):
two points closer than ``4 r`` in arc length are neighbours whose spheres may overlap
on a straight tail, so they are not compared. A straight tail has clearance ≥ 2 r; a
tail whose two far parts touch has clearance ≤ 0 (m).

A result whose clearance is below ``−SELF_CLEARANCE_TOL`` fails validation. The
tolerance is there for answers *with* self-collision rows, whose pairs sit exactly at
touching (clearance 0 up to IPOPT's constraint tolerance) when the rows are active; 1 mm
is 1.4 % of the default sphere radius, and the spheres over-approximate the bones anyway.
"""

from __future__ import annotations

import numpy as np

from .collision import CollisionGeometry, far_pairs
from .reference import PinocchioModel

#: Largest tolerated overlap of two far tail spheres, m (module docstring).
SELF_CLEARANCE_TOL = 1e-3


def self_clearance(pm: PinocchioModel, q: np.ndarray, collision: CollisionGeometry | None = None) -> float:
    """Smallest tail self-clearance over the configurations ``q`` (m, nq), m (``inf`` when no pair is far enough apart)."""
    collision = collision or CollisionGeometry()
    r = collision.tail_sphere_radius(pm.design.body)
    pairs = far_pairs(pm.design.lengths, r)
    if not pairs:
        return float("inf")
    i, j = (np.array(side) for side in zip(*pairs))
    data = pm.create_data()
    worst = np.inf
    for qk in np.atleast_2d(q):
        p = pm.tail_points(data, qk)
        worst = min(worst, float(np.min(np.linalg.norm(p[i] - p[j], axis=1))) - collision.self_distance(pm.design.body))
    return worst
