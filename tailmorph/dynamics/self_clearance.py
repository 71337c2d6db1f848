"""Tail self-clearance: how close the tail comes to itself along a trajectory (long chains, docs/model.md §9).

With 20–40 joints of ±60° a tail could in principle curl through itself, which the
collision constraints (tail points against the torso) do not see. The clearance of a
configuration is the smallest distance between two tail points (joints and tip) that
are at least ``4 r`` apart along the tail, minus ``2 r`` (r: the tail-point sphere
radius, :meth:`~tailmorph.dynamics.collision.CollisionGeometry.tail_sphere_radius`):
two points closer than ``4 r`` in arc length are neighbours whose spheres may overlap
on a straight tail, so they are not compared. A straight tail has clearance ≥ 2 r; a
tail whose two far parts touch has clearance ≤ 0 (m).
"""

from __future__ import annotations

import numpy as np

from .collision import CollisionGeometry
from .reference import PinocchioModel


def self_clearance(pm: PinocchioModel, q: np.ndarray, collision: CollisionGeometry | None = None) -> float:
    """Smallest tail self-clearance over the configurations ``q`` (m, nq), m (``inf`` when no pair is far enough apart)."""
    collision = collision or CollisionGeometry()
    r = collision.tail_sphere_radius(pm.design.body)
    arcs = np.concatenate([[0.0], np.cumsum(pm.design.lengths)])  # arc length of each joint and the tip
    i, j = np.triu_indices(len(arcs), k=1)
    far = (arcs[j] - arcs[i]) >= 4 * r
    if not far.any():
        return float("inf")
    i, j = i[far], j[far]
    data = pm.create_data()
    worst = np.inf
    for qk in np.atleast_2d(q):
        p = pm.tail_points(data, qk)
        worst = min(worst, float(np.min(np.linalg.norm(p[i] - p[j], axis=1))) - 2 * r)
    return worst
