"""Tail self-collision rows (``[collision] self_collision``, docs/model.md §9): real IPOPT, real Pinocchio.

The rows and validation's self-clearance share one pair rule (``far_pairs``); the clearance of a result is
measured on Pinocchio's kinematics, independently of the CasADi rows that constrained it.
"""

from __future__ import annotations

import numpy as np
import pytest

from tailmorph.dynamics.collision import CollisionGeometry, arc_gate, far_pairs, self_collision_function
from tailmorph.dynamics.reference import PinocchioModel
from tailmorph.dynamics.self_clearance import SELF_CLEARANCE_TOL, self_clearance
from tailmorph.model.basis import ChainModel
from tailmorph.model.config import TailDesign
from tailmorph.trajopt.constraints import ConstraintTable
from tailmorph.trajopt.nlp import build_nlp
from tailmorph.trajopt.problem import Grid, default_problem
from tailmorph.trajopt.solve import solve


def test_the_pairs_are_the_tail_points_at_least_four_radii_apart_at_rest():
    lengths = np.full(6, 0.25)  # points at arc 0, 0.25, … 1.5 m
    pairs = far_pairs(lengths, 0.1)  # 4 r = 0.4 m: index gap ≥ 2
    assert pairs == tuple((i, j) for i in range(7) for j in range(i + 2, 7))
    assert far_pairs(lengths, 0.5) == ()  # 4 r = 2 m is longer than the tail


def test_off_by_default_and_the_studys_nlp_is_unchanged():
    problem = default_problem(4, 0, grid=Grid(dt=0.05))
    assert problem.self_pairs() == ()
    assert "self_collision" not in problem.collision.to_dict()  # the spec hashes of every preset stay
    on = problem.with_(collision=CollisionGeometry(self_collision=True))
    assert on.collision.to_dict()["self_collision"] is True
    # the rows: one per far pair and collocation point, on top of the study's NLP
    rows = build_nlp(on).solver.size_out("g")[0] - build_nlp(problem).solver.size_out("g")[0]
    assert rows == len(on.self_pairs()) * (2 * problem.grid.intervals + 1) > 0
    # a variable-length tail's far pairs move with its bones: every pair but a bone's two ends is a (gated) row
    variable = on.with_(variable_lengths=True)
    assert variable.self_pairs() == tuple((i, j) for i in range(5) for j in range(i + 2, 5))
    assert ConstraintTable.for_problem(variable).self_gated and not ConstraintTable.for_problem(on).self_gated
    rows = build_nlp(variable).solver.size_out("g")[0] - build_nlp(problem.with_(variable_lengths=True)).solver.size_out("g")[0]
    assert rows == len(variable.self_pairs()) * (2 * problem.grid.intervals + 1)


def test_the_gate_is_zero_for_neighbours_one_for_far_pairs_and_smooth_between():
    r = 0.07
    arcs = np.array([0.0, 2 * r, 3.5 * r, 3.625 * r, 3.75 * r, 3.875 * r, 4 * r, 10 * r])
    np.testing.assert_allclose(arc_gate(arcs, r), [0, 0, 0, 0.15625, 0.5, 0.84375, 1, 1], atol=1e-12)
    # gated rows at the lengths of a fixed tail ask exactly what the fixed rows ask of its far pairs, and
    # nothing of its near ones (the same CasADi function evaluated at one curled configuration)
    n, body, geometry = 6, TailDesign.uniform(6).body, CollisionGeometry(self_collision=True)
    lengths = np.array([0.04, 0.08, 0.43, 0.3, 0.45, 0.2])
    every = geometry.self_pairs(lengths, body, variable_lengths=True)
    q = np.radians(np.tile([35.0, 10.0], n))
    gated = np.array(self_collision_function(n, every, body, geometry, gated=True)(q, lengths)).ravel()
    # (a far pair of one bone's two ends is as far apart as the bone is long, always clear: not a row)
    far = tuple(p for p in far_pairs(lengths, geometry.tail_sphere_radius(body)) if p[1] - p[0] >= 2)
    fixed = np.array(self_collision_function(n, far, body, geometry)(q, lengths)).ravel()
    assert far and set(far) < set(every)
    np.testing.assert_allclose(gated[[every.index(p) for p in far]], fixed, rtol=1e-12, atol=1e-15)
    arcs_all = np.concatenate([[0], np.cumsum(lengths)])
    r = geometry.tail_sphere_radius(body)
    near = [k for k, (i, j) in enumerate(every) if arcs_all[j] - arcs_all[i] <= 3.5 * r]
    free = np.array(self_collision_function(n, every, body, geometry)(q, lengths)).ravel() - (2 * r) ** 2  # −distance²
    assert near
    np.testing.assert_allclose(gated[near], free[near], rtol=1e-12, atol=1e-15)  # (2 r)² · 0 − distance²: nothing asked


def test_a_straight_tail_uses_no_self_collision_and_a_curled_one_is_over_it():
    design = TailDesign.uniform(24)
    problem = default_problem(3, 0).with_(design=design, collision=CollisionGeometry(self_collision=True))
    table = ConstraintTable.for_problem(problem)
    q = np.zeros((2, 3 + 48))
    q[1, 3::2] = np.radians(30.0)  # 720° of pitch in total: two turns of a 1.5 m tail
    v, u = np.zeros_like(q), np.zeros((2, 48))
    usage = table.usage(np.vstack([q, q[:1]]), np.vstack([v, v[:1]]), np.vstack([u, u[:1]]), design.lengths)
    assert usage["self_collision"][0] <= 0.0 + 1e-12  # straight: every far pair at least 4 r apart, usage ≤ 0
    assert usage["self_collision"][1] > 1.0  # curled: some far pair closer than 2 r
    # the same verdict from Pinocchio's kinematics (the clearance validation measures)
    pm = PinocchioModel.from_design(design)
    assert self_clearance(pm, q[:1]) > 0 and self_clearance(pm, q[1:]) < 0


@pytest.mark.slow
def test_the_rows_keep_a_tail_clear_of_itself_that_otherwise_passes_through_itself():
    """8 vertebrae in the smooth basis (3 modes), spheres of radius 0.3 m (2 r = 0.6 m on a 1.5 m tail), target 0:
    without the rows the optimum's tip comes within −0.05 m of the base; with them the tail stays clear and the
    result passes validation. The grid is coarse (dt = 0.05 s, dynamics gaps ≈ 0.04 rad), so the angle criterion
    is loosened to 0.1 rad: this test is about the clearance."""
    base = default_problem(3, 0, grid=Grid(dt=0.05), starts=("zero",)).with_(
        design=TailDesign.uniform(8), chain=ChainModel("smooth", 3))
    base = base.with_(solver=base.solver.with_(validation_tol=0.1))
    fat = CollisionGeometry(tail_radius=0.3)
    pm = PinocchioModel.from_design(base.design)

    free = solve(base.with_(collision=fat))
    assert free.validation is not None and free.validation.min_self_clearance < -SELF_CLEARANCE_TOL
    assert self_clearance(pm, free.q, fat) < -SELF_CLEARANCE_TOL
    assert not free.success  # a tail through itself is not a result

    kept = solve(base.with_(collision=CollisionGeometry(tail_radius=0.3, self_collision=True)))
    assert kept.success, kept.status
    assert self_clearance(pm, kept.q, fat) >= -SELF_CLEARANCE_TOL
    assert kept.validation.min_self_clearance >= -SELF_CLEARANCE_TOL


@pytest.mark.slow
def test_gated_rows_keep_an_optimised_length_tail_clear_of_itself():
    """10 vertebrae with optimised lengths (Σl fixed, ≥ 0.01 m each), smooth basis with 3 modes, target 0, dt 0.02 s:
    without rows the optimum crowds short bones together and passes 0.034 m through itself (as the `vertebrae`
    preset's variable-10 did on the study grid, by 0.044 m); with the arc-gated rows it stays clear. On so coarse a
    grid the short light bones whip between the points (per-interval gaps of 1-2 rad), so the angle criterion is
    switched off (2 rad): this test is about the clearance at the collocation points, which validation measures on
    Pinocchio's kinematics at the optimised lengths, independently of the rows."""
    import dataclasses

    base = default_problem(3, 0, grid=Grid(dt=0.02), starts=("zero",))
    base = base.with_(limits=dataclasses.replace(base.limits, min_link_length=0.01))
    base = base.with_(design=TailDesign.uniform(10), chain=ChainModel("smooth", 3), variable_lengths=True)
    base = base.with_(solver=base.solver.with_(validation_tol=2.0))

    free = solve(base)
    assert free.validation.min_self_clearance < -SELF_CLEARANCE_TOL and not free.success

    kept = solve(base.with_(collision=CollisionGeometry(self_collision=True)))
    assert kept.success, kept.status
    pm = PinocchioModel.from_design(TailDesign(lengths=tuple(kept.lengths), body=base.design.body))
    assert self_clearance(pm, kept.q) >= -SELF_CLEARANCE_TOL
    assert abs(sum(kept.lengths) - base.design.body.tail_length) < 1e-9 and min(kept.lengths) >= 0.01 - 1e-6  # IPOPT bound slack
