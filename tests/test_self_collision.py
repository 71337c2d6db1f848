"""Tail self-collision rows (``[collision] self_collision``, docs/model.md §9): real IPOPT, real Pinocchio.

The rows and validation's self-clearance share one pair rule (``far_pairs``); the clearance of a result is
measured on Pinocchio's kinematics, independently of the CasADi rows that constrained it.
"""

from __future__ import annotations

import numpy as np
import pytest

from tailmorph.dynamics.collision import CollisionGeometry, far_pairs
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
    # a variable-length tail's pairs move with its bones: no rows (validation's self-clearance checks it)
    with pytest.warns(UserWarning, match="adds no rows to a variable-length tail"):
        variable = on.with_(variable_lengths=True)
    assert variable.self_pairs() == ()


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
