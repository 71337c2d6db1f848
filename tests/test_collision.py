"""Tail–torso collision spheres (tailmorph.dynamics.collision, docs/model.md §4).

The geometry is recomputed here independently: tail point positions come
from Pinocchio's joint placements on the design's URDF (torso angles zero, so
world = torso frame) and the documented default sphere layout is written out
by hand: 5 torso spheres on the Y axis at y = −0.4, −0.2, 0, 0.2, 0.4 m with
radius √(0.15² + 0.15² + 0.1²) m (half-diagonal of a 0.3 × 0.2 × 0.3 slab),
tail spheres of radius √(0.05² + 0.05²) m (half-diagonal of the 0.1 × 0.1
cross-section), and g = (r₁ + r₂)² − ‖d‖².
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from tailmorph.dynamics import CollisionGeometry, collision_function, tail_points
from tailmorph.model import BodyPlan, TailDesign
from tailmorph.model.urdf import design_to_urdf

TORSO_CENTRES = np.array([[0.0, y, 0.0] for y in (-0.4, -0.2, 0.0, 0.2, 0.4)])
R_TORSO = math.sqrt(0.15**2 + 0.15**2 + 0.1**2)
R_TAIL = math.sqrt(0.05**2 + 0.05**2)
HALF_BOX = np.array([0.15, 0.5, 0.15])


def pin_tail_points(design: TailDesign, q_tail: np.ndarray) -> np.ndarray:
    """(n+1, 3) torso-frame positions of tail joints 1…n and the tip, from Pinocchio on the URDF."""
    model = pin.buildModelFromXML(design_to_urdf(design))
    data = model.createData()
    q = np.concatenate([np.zeros(3), q_tail])
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    pts = [data.oMi[model.getJointId(f"tail_{i}_pitch")].translation.copy() for i in range(1, design.n_links + 1)]
    pts.append(data.oMf[model.getFrameId("tail_tip")].translation.copy())
    return np.array(pts)


def independent_g(points: np.ndarray, checked: list[int]) -> np.ndarray:
    """g for the given tail point indices (0 = attachment), tail-point major, torso-sphere minor."""
    d = points[checked][:, None, :] - TORSO_CENTRES[None, :, :]
    return ((R_TORSO + R_TAIL) ** 2 - np.sum(d * d, axis=-1)).ravel()


def inside_torso_box(p: np.ndarray) -> bool:
    return bool(np.all(np.abs(p) < HALF_BOX))


def test_default_layout_is_as_documented():
    geo, body = CollisionGeometry(), BodyPlan()
    centres, r = geo.torso_centres_radius(body)
    np.testing.assert_allclose(centres, TORSO_CENTRES, atol=1e-15)
    assert r == pytest.approx(R_TORSO, rel=1e-15)  # 0.2345 m
    assert geo.tail_sphere_radius(body) == pytest.approx(R_TAIL, rel=1e-15)  # 0.0707 m
    # A tail sphere on the axis at rest arc length s is exempt from the rear torso sphere only
    # while s < r_torso + r_tail − 0.1 (rear centre to attachment) = 0.2052 m.
    cut = R_TORSO + R_TAIL - 0.1
    assert (1, 0) not in geo.checked_pairs([cut - 1e-6], body)
    assert (1, 0) in geo.checked_pairs([cut + 1e-6], body)
    # ... and always checked against the four other torso spheres.
    assert [c for j, c in geo.checked_pairs([0.01], body)] == [1, 2, 3, 4]


def test_torso_spheres_cover_the_torso_box():
    # Over-approximation: every point of the 0.3 × 1.0 × 0.3 box lies in some torso sphere.
    g = np.linspace(-1, 1, 11)
    grid = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3) * HALF_BOX
    dist = np.linalg.norm(grid[:, None, :] - TORSO_CENTRES[None], axis=-1).min(axis=1)
    assert np.all(dist <= R_TORSO + 1e-12)


@pytest.mark.parametrize("n", [1, 2, 3, 4, 5, 6])
def test_rest_pose_feasible_uniform(n):
    design = TailDesign.uniform(n)
    L = np.asarray(design.lengths)
    g = np.asarray(collision_function(n)(np.zeros(2 * n), L)).ravel()
    assert g.size == 5 * n  # points 1…n (n = tip); the attachment (point 0) is exempt
    assert np.all(g <= 0)
    pts = pin_tail_points(design, np.zeros(2 * n))
    np.testing.assert_allclose(pts[0], [0, -0.5, 0], atol=1e-15)
    np.testing.assert_allclose(g, independent_g(pts, list(range(1, n + 1))), atol=1e-12)
    # Independent distances: every non-exempt tail sphere clears every torso sphere at rest.
    d = np.linalg.norm(pts[1:, None, :] - TORSO_CENTRES[None], axis=-1)
    assert d.min() >= R_TORSO + R_TAIL
    # The attachment itself is inside the rear torso sphere, hence the exemption.
    assert np.linalg.norm(pts[0] - TORSO_CENTRES[0]) < R_TORSO + R_TAIL


def test_rest_pose_feasible_30_links():
    n = 30
    design = TailDesign.uniform(n)
    L = np.asarray(design.lengths)
    geo, body = CollisionGeometry(), BodyPlan()
    pairs = geo.checked_pairs(np.cumsum(L), body)
    # 0.05 m links: points at arc length 0.05 … 0.20 m < 0.2052 m are exempt from the rear sphere
    # only (documented rule); every other pair is checked.
    exempt = sorted(set((j, c) for j in range(1, n + 1) for c in range(5)) - set(pairs))
    assert exempt == [(1, 0), (2, 0), (3, 0), (4, 0)]
    g = np.asarray(collision_function(n, pairs=pairs)(np.zeros(2 * n), L)).ravel()
    assert g.size == len(pairs) == 5 * n - 4
    assert np.all(g <= 0)
    pts = pin_tail_points(design, np.zeros(2 * n))
    d = np.array([np.linalg.norm(pts[j] - TORSO_CENTRES[c]) for j, c in pairs])
    np.testing.assert_allclose(g, (R_TORSO + R_TAIL) ** 2 - d**2, atol=1e-12)
    assert d.min() >= R_TORSO + R_TAIL


def test_tail_curled_into_torso_is_infeasible():
    n = 6
    design = TailDesign.uniform(n)
    q_tail = np.zeros(2 * n)
    q_tail[0::2] = math.radians(60)  # every tail pitch joint at +60°: the tail curls back under the torso
    pts = pin_tail_points(design, q_tail)
    # Independent geometry: a hexagon of 0.25 m sides; joint 5 comes back to (0, −0.25, 0), inside the torso.
    np.testing.assert_allclose(pts[5], [0.0, -0.25, 0.0], atol=1e-12)
    assert inside_torso_box(pts[5])
    d = np.linalg.norm(pts[1:, None, :] - TORSO_CENTRES[None], axis=-1)
    assert d.min() < R_TORSO + R_TAIL
    g = np.asarray(collision_function(n)(q_tail, np.asarray(design.lengths))).ravel()
    assert g.max() > 0
    np.testing.assert_allclose(g, independent_g(pts, list(range(1, n + 1))), atol=1e-12)
    # The violated pairs are exactly those the independent distances flag.
    np.testing.assert_array_equal((g > 0).reshape(n, 5), d < R_TORSO + R_TAIL)


@pytest.mark.parametrize("n", [1, 2, 3, 4, 5, 6])
def test_g_matches_independent_geometry_random_poses(n):
    rng = np.random.default_rng(n)
    f = collision_function(n)
    checked = list(range(1, n + 1))
    for kind in ("uniform", "nonuniform"):
        design = TailDesign.uniform(n) if kind == "uniform" else TailDesign.from_proportions(rng.uniform(0.3, 1, n))
        L = np.asarray(design.lengths)
        pts_fn = tail_points(n)
        for _ in range(15):
            q_tail = rng.uniform(-math.pi / 3, math.pi / 3, 2 * n)
            pts = pin_tail_points(design, q_tail)
            np.testing.assert_allclose(np.asarray(pts_fn(q_tail, L)).T, pts, atol=1e-12)
            np.testing.assert_allclose(np.asarray(f(q_tail, L)).ravel(), independent_g(pts, checked), atol=1e-12)


def test_tail_point_inside_torso_always_violates():
    # Because the spheres cover the box, any checked tail joint inside the torso gives some g > 0.
    n = 6
    design = TailDesign.uniform(n)
    L = np.asarray(design.lengths)
    f = collision_function(n)
    rng = np.random.default_rng(3)
    hits = 0
    for _ in range(200):
        q_tail = rng.uniform(-2.0, 2.0, 2 * n)
        pts = pin_tail_points(design, q_tail)
        g = np.asarray(f(q_tail, L)).ravel().reshape(n, 5)
        for j in range(1, n + 1):
            if inside_torso_box(pts[j]):
                hits += 1
                assert g[j - 1].max() > 0
    assert hits >= 5  # the sample did probe the inside of the torso


def test_g_depends_on_lengths():
    # Same angles, different lengths: the function's lengths input is live (variable-length problem).
    n = 3
    f = collision_function(n)
    q_tail = np.array([1.0, 0.0, 1.0, 0.0, 1.0, 0.0])
    design = TailDesign(lengths=(0.3, 0.9, 0.3))
    g = np.asarray(f(q_tail, np.asarray(design.lengths))).ravel()
    np.testing.assert_allclose(g, independent_g(pin_tail_points(design, q_tail), [1, 2, 3]), atol=1e-12)
    assert not np.allclose(g, np.asarray(f(q_tail, np.full(3, 0.5))).ravel())
