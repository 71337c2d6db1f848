"""``collision_constraints = "lazy"``: the same optimum as holding every collision pair (real IPOPT).

The test geometry makes one collision pair bind. One link of length L = 1.5 m hangs
from the attachment, d = 0.1 m behind the nearest torso sphere centre (y = −0.4 m; the
attachment is at y = −0.5 m). The tip's distance to that centre is L + d at rest and
√(L² + d² + L·d) when the link is pitched by the 60° joint limit. With the two radii
summing to a value between those distances, that pair is checked (clear at rest) but in
the way of a full swing; the four other spheres stay out of reach. Every default target swings the tail that far when nothing
stops it, so the solve without collision rows crosses the torso sphere. The lazy solve
must then add the pair and solve again.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from tailmorph.dynamics import CollisionGeometry
from tailmorph.trajopt.constraints import ConstraintTable
from tailmorph.trajopt.options import SolverOptions
from tailmorph.trajopt.problem import Grid, default_problem
from tailmorph.trajopt.solve import solve, solve_run

L, D = 1.5, 0.1
R_TORSO = math.sqrt(0.15**2 + 0.15**2 + 0.1**2)
#: Sum of radii halfway between the tip's distance at the 60° limit and at rest.
RR = 0.5 * (math.sqrt(L**2 + D**2 + L * D) + (L + D))
GEOMETRY = CollisionGeometry(tail_radius=RR - R_TORSO)


def _problem(target: int, mode: str, geometry: CollisionGeometry = GEOMETRY):
    p = default_problem(1, target, starts=("zero",), grid=Grid(dt=0.02, duration=0.5),
                        solver=SolverOptions.flat(collision_constraints=mode))
    return p.with_(collision=geometry)


def _max_collision_usage(solution) -> float:
    """Largest collision usage of ``solution`` over every pair of the test geometry (1 at contact)."""
    table = ConstraintTable.for_problem(_problem(0, "all"))
    return float(np.nanmax(table.usage(solution.q, solution.v, solution.u, solution.lengths)["collision"]))


def test_the_test_geometry_checks_the_tip_against_every_torso_sphere():
    # all five are clear at rest; only the nearest (sphere 0) can be reached at the joint limit
    assert _problem(0, "all").collision_pairs() == tuple((1, c) for c in range(5))


@pytest.mark.parametrize("target", [1, 2])
def test_lazy_adds_the_violated_pair_and_reaches_the_full_optimum(target):
    free = solve(_problem(target, "all", CollisionGeometry(enabled=False)), validate_solution=False)
    full = solve(_problem(target, "all"), validate_solution=False)
    run = solve_run(_problem(target, "lazy"), validate_solution=False)
    lazy = run.record
    assert free.success and full.success and lazy.success
    assert run.nlp.key.collision_pairs == ((1, 0),)  # the answer's NLP holds the one pair that binds, added
    assert _max_collision_usage(free) > 1.001  # without the pair the tail crosses the torso sphere
    assert lazy.cost == pytest.approx(full.cost, rel=1e-6)
    assert lazy.cost > free.cost * (1 + 1e-3)  # the pair binds: the optimum moved
    assert _max_collision_usage(lazy) <= 1 + 1e-6
    # the lazy start's iterations are those of both IPOPT runs (without the pair, then with it)
    assert lazy.starts[0].iterations > free.starts[0].iterations


def test_lazy_solves_once_when_no_pair_binds():
    p = default_problem(2, 0, starts=("zero",), grid=Grid(dt=0.02, duration=0.5))
    full = solve(p, validate_solution=False)
    lazy = solve(p.with_(solver=p.solver.with_(collision_constraints="lazy")), validate_solution=False)
    free = solve(p.with_(collision=CollisionGeometry(enabled=False)), validate_solution=False)
    assert lazy.success and full.success
    assert lazy.cost == pytest.approx(full.cost, rel=1e-6)
    # one IPOPT run, the one without collision rows
    assert lazy.starts[0].iterations == free.starts[0].iterations


def test_an_unknown_collision_mode_is_refused_by_name():
    with pytest.raises(ValueError, match="solver.collision_constraints must be one of 'all', 'lazy'"):
        SolverOptions.flat(collision_constraints="sometimes")
