"""The joint-space basis in the NLP (issue 23): it restricts today's problem, exactly.

Real IPOPT on coarse grids (dt = 0.02–0.05 s) and real re-simulation (Pinocchio ABA + DOP853).
"""

from __future__ import annotations

import numpy as np
import pytest

from tailmorph.model.basis import ChainModel
from tailmorph.model.config import TailDesign
from tailmorph.trajopt.problem import Grid, default_problem
from tailmorph.trajopt.solve import solve
from tailmorph.trajopt.validation import validate

COARSE = Grid(dt=0.02)
VERY_COARSE = Grid(dt=0.05)

pytestmark = pytest.mark.slow


def test_identity_through_the_basis_machinery_is_todays_problem():
    """lumped with m = n is Φ = I (every joint its own group): the basis NLP (coordinates, rows for the joint
    limits, projected starts) reaches today's optimum from the same start, with either actuation."""
    base = default_problem(3, 0, grid=COARSE, starts=("zero",))
    full = solve(base, validate_solution=False)
    assert full.success, full.status
    for actuation in ("motors", "synergy"):
        sol = solve(base.with_(chain=ChainModel("lumped", 3, actuation)), validate_solution=False)
        assert sol.success, (actuation, sol.status)
        assert sol.cost == pytest.approx(full.cost, rel=1e-6), actuation
        assert np.allclose(sol.q, full.q, atol=1e-6)


def test_synergy_with_a_selection_basis_is_the_lumped_k_link_model():
    """12 equal vertebrae in 3 rigid groups of 4, one actuator per group: the uniform 3-link tail (same mass,
    length and inertia: four boxes end to end are one box), so the same optimum."""
    uniform3 = solve(default_problem(3, 0, grid=COARSE, starts=("zero",)), validate_solution=False)
    lumped = default_problem(3, 0, grid=COARSE, starts=("zero",)).with_(
        design=TailDesign.uniform(12), chain=ChainModel("lumped", 3, "synergy"))
    sol = solve(lumped, validate_solution=False)
    assert uniform3.success and sol.success, (uniform3.status, sol.status)
    assert sol.cost == pytest.approx(uniform3.cost, rel=1e-6)
    # the locked joints stay at zero; the joint torques of the record are those along the motion
    locked = [j for j in range(12) if j % 4]
    assert np.abs(sol.q[:, 3:][:, [2 * j for j in locked] + [2 * j + 1 for j in locked]]).max() < 1e-9
    assert sol.u.shape == (len(sol.t), 24)


def test_the_cost_does_not_rise_as_nested_smooth_bases_grow():
    """smooth(m) ⊂ smooth(m + 1) ⊂ … ⊂ smooth(n) = the full joint space: the optimum can only fall with m.
    A local optimum of the larger basis can be worse than the smaller one's; then it is solved again from the
    smaller basis' solution (continuation), as campaign repair does for n."""
    n, base = 6, default_problem(6, 0, grid=VERY_COARSE, starts=("zero",))
    costs, previous = [], None
    for m in range(1, n + 1):
        problem = base.with_(chain=ChainModel("smooth", m))
        sol = solve(problem, validate_solution=False)
        if previous is not None and (not sol.success or sol.cost > previous.cost * (1 + 1e-6)):
            sol = solve(problem.with_(starts=("continuation",)), warm_start=previous.warm_start(),
                        validate_solution=False)
        assert sol.success, (m, sol.status)
        costs.append(sol.cost)
        previous = sol
    assert all(b <= a * (1 + 1e-6) for a, b in zip(costs, costs[1:])), costs
    assert costs[0] > costs[-1] * 1.05  # one mode per plane is a real restriction
    # m = n spans the joint space: its optimum is one of the full model (solved from it, the full model stays there;
    # from the zero start the full model may stop at another local optimum)
    full = solve(base.with_(starts=("continuation",)), warm_start=previous.warm_start(), validate_solution=False)
    assert full.success and full.cost == pytest.approx(costs[-1], rel=1e-4)


def test_a_basis_solution_with_perturbed_modes_fails_validation():
    """A validated smooth-basis solution passes; the same torques with the mode coordinates perturbed (a motion
    still in the basis, up to 0.5 rad of extra total bend) no longer reproduce it when re-simulated."""
    problem = default_problem(4, 0, grid=Grid(dt=0.01), starts=("zero",)).with_(chain=ChainModel("smooth", 2))
    sol = solve(problem)
    assert sol.success, (sol.status, sol.validation)
    assert sol.validation.min_self_clearance > 0  # measured for basis problems: a 4-link tail cannot curl into itself
    phi = problem.chain.tail_matrix(problem.design.lengths)
    bend = 0.5 * np.sin(np.pi * sol.t / sol.t[-1])[:, None] * np.array([1.0, 0.0, 0.5, 0.0])[None, :]  # c_0, c_1 in pitch
    q = sol.q.copy()
    q[:, 3:] += bend @ phi.T
    val = validate(problem, sol.t, q, sol.v, sol.u, sol.lengths, sol.target)
    assert not val.passes(problem.solver.acceptance)
    assert val.max_local_angle_error > problem.solver.acceptance.validation_tol


def test_a_basis_needs_implicit_or_momentum_dynamics_and_enough_links():
    from tailmorph.trajopt.options import SolverOptions

    with pytest.raises(ValueError, match="needs the separated transcription"):
        default_problem(3, 0, chain=ChainModel("smooth", 2), solver=SolverOptions.flat(dynamics="explicit"))
    with pytest.raises(ValueError, match="modes = 4 is more than the tail's 3 links"):
        default_problem(3, 0, chain=ChainModel("smooth", 4))
