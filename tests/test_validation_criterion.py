"""The acceptance criterion: per-interval accuracy and conserved angular momentum.

Correct solutions on the study's grid are kept; deliberately wrong ones (a
too-coarse transcription, perturbed torques, perturbed torso velocities) are
rejected. Real IPOPT, real Pinocchio, real DOP853.
"""

import numpy as np
import pytest

from tailmorph.dynamics.reference import PinocchioModel
from tailmorph.model.config import TailDesign
from tailmorph.trajopt.problem import Grid, SolverOptions, default_problem
from tailmorph.trajopt.solve import solve
from tailmorph.trajopt.validation import Validation, validate


@pytest.fixture(scope="module")
def two_links_study_grid():
    # The study's grid (dt = 0.004 s): the kind of solution the campaigns keep.
    return solve(default_problem(2, 0, starts=("zero",)))


def test_a_correct_solution_passes_with_both_figures_well_inside(two_links_study_grid):
    sol = two_links_study_grid
    val, opts = sol.validation, sol.problem.solver.acceptance
    assert sol.success and val.passes(opts)
    assert val.max_local_angle_error < 0.1 * opts.validation_tol
    assert val.relative_angular_momentum < 1e-9  # the default momentum form imposes h = 0 at the points
    # The open-loop replay of an accurate short chain tracks like the collocation trajectory.
    assert val.open_loop_cost == pytest.approx(sol.cost, rel=1e-2)


def test_a_correct_implicit_solution_conserves_momentum_without_imposing_it():
    # The implicit form integrates the torso rates from the torso accelerations: h = 0 is not a row,
    # so a correct solution's momentum figure is a real check of its accuracy.
    sol = solve(default_problem(2, 0, starts=("zero",), solver=SolverOptions.flat(dynamics="implicit")))
    val, opts = sol.validation, sol.problem.solver.acceptance
    assert sol.success and val.passes(opts)
    assert 1e-9 < val.relative_angular_momentum < 0.2 * opts.momentum_tol
    assert val.max_local_angle_error < 0.1 * opts.validation_tol


def test_perturbed_torques_are_rejected(two_links_study_grid):
    # White noise of 2 N·m (40 % of the torque bound) on every torque sample: the torques no longer
    # produce the collocation motion; each interval re-simulated from its knot shows it.
    sol = two_links_study_grid
    u = sol.u + 2.0 * np.random.default_rng(0).standard_normal(sol.u.shape)
    val = validate(sol.problem, sol.t, sol.q, sol.v, u, sol.lengths, sol.target)
    assert val.max_local_angle_error > sol.problem.solver.acceptance.validation_tol
    assert not val.passes(sol.problem.solver.acceptance)


def test_a_small_torque_perturbation_still_passes(two_links_study_grid):
    # 1 % of the torque bound (0.05 N·m) of noise moves each interval by ~1e-5 rad: below the tolerance.
    # The check is about the transcription's accuracy, not a test of the torques to the last digit.
    sol = two_links_study_grid
    u = sol.u + 0.05 * np.random.default_rng(0).standard_normal(sol.u.shape)
    val = validate(sol.problem, sol.t, sol.q, sol.v, u, sol.lengths, sol.target)
    assert val.max_local_angle_error < sol.problem.solver.acceptance.validation_tol and val.passes(sol.problem.solver.acceptance)


def test_perturbed_torso_velocities_break_momentum_conservation(two_links_study_grid):
    # A torso that spins without the tail paying for it: 0.05 rad/s of extra yaw rate after t = 0.
    sol = two_links_study_grid
    v = sol.v.copy()
    v[1:, 0] += 0.05
    val = validate(sol.problem, sol.t, sol.q, v, sol.u, sol.lengths, sol.target)
    assert val.relative_angular_momentum > sol.problem.solver.acceptance.momentum_tol
    assert not val.passes(sol.problem.solver.acceptance)


@pytest.mark.parametrize("dynamics", ["momentum", "implicit"])
def test_a_too_coarse_transcription_is_rejected(dynamics):
    # dt = 0.05 s (10 intervals): IPOPT converges, but the transcription is not the dynamics.
    sol = solve(default_problem(2, 0, grid=Grid(dt=0.05), starts=("zero",), solver=SolverOptions.flat(dynamics=dynamics)))
    assert sol.starts[0].iterations > 0 and np.isfinite(sol.starts[0].cost)  # IPOPT converged ...
    assert sol.starts[0].status == "Validation_Failed"  # ... but the start is not a result
    assert sol.status == "Validation_Failed" and not sol.success
    # The per-interval re-simulation rejects it in either form. The momentum form holds h = 0 at every
    # point by construction, so only the implicit form's answer also fails the momentum figure.
    acceptance = sol.problem.solver.acceptance
    assert sol.validation.max_local_angle_error > acceptance.validation_tol
    if dynamics == "implicit":
        assert sol.validation.relative_angular_momentum > acceptance.momentum_tol
    else:
        assert sol.validation.relative_angular_momentum <= 1e-9


def test_open_loop_mode_is_still_available_and_uses_the_open_loop_gap(two_links_study_grid):
    val = two_links_study_grid.validation
    assert val.passes(SolverOptions.flat(validation_mode="open_loop", validation_tol=2 * val.max_angle_error).acceptance)
    assert not val.passes(SolverOptions.flat(validation_mode="open_loop", validation_tol=0.5 * val.max_angle_error).acceptance)


def test_body_momenta_sum_to_the_total_and_scale_is_positive():
    # Pinocchio's per-body momenta (about the pivot, world frame) must add up to its centroidal total.
    pm = PinocchioModel.from_design(TailDesign.uniform(3))
    data = pm.create_data()
    rng = np.random.default_rng(3)
    for _ in range(5):
        q, v = rng.normal(size=pm.model.nq) * 0.5, rng.normal(size=pm.model.nv)
        rows = pm.body_angular_momenta(data, q, v)
        assert np.allclose(rows.sum(axis=0), pm.angular_momentum(data, q, v), atol=1e-12)
        assert np.linalg.norm(rows, axis=1).max() > 0


def test_validation_round_trips_through_its_dict(two_links_study_grid):
    val = two_links_study_grid.validation
    back = Validation.from_dict(val.to_dict())
    assert back == val
    old = {k: v for k, v in val.to_dict().items() if k not in ("body_angular_momentum", "open_loop_cost")}
    assert np.isnan(Validation.from_dict(old).open_loop_cost)  # records from before the field existed


def test_a_start_that_fails_validation_gives_way_to_the_next_converged_one():
    # dt = 0.05 s, n = 2: every start converges and fails validation, so the solve fails, every
    # converged start's record says why, and the lowest-cost trajectory is kept for inspection.
    sol = solve(default_problem(2, 0, grid=Grid(dt=0.05), starts=("zero", "line")))
    assert sol.status == "Validation_Failed" and not sol.success
    assert [r.status for r in sol.starts] == ["Validation_Failed", "Validation_Failed"]
    assert sol.cost == pytest.approx(min(r.cost for r in sol.starts))
    # A passing solve keeps IPOPT's status on the start it kept.
    good = solve(default_problem(2, 0, grid=Grid(dt=0.05), starts=("zero", "line"), solver=SolverOptions.flat(validation_tol=1.0, momentum_tol=1.0)))
    assert good.success and [r.status for r in good.starts] == ["Solve_Succeeded", "Solve_Succeeded"]


def test_torso_drift_measures_the_tracked_angles_own_accuracy(two_links_study_grid):
    # Given the tail's collocated motion, h = 0 fixes the torso's: integrating it must reproduce the
    # collocation torso angles on a correct solution, and expose torso angles that were shifted by hand.
    from tailmorph.trajopt.validation import torso_drift

    sol = two_links_study_grid
    assert sol.validation.max_torso_drift < 1e-4
    pm = PinocchioModel.from_design(TailDesign(tuple(sol.lengths), sol.problem.design.body))
    q = sol.q.copy()
    q[:, 0] += 0.01 * sol.t  # torso yaw drifting by 5 mrad over the trial, tail untouched
    drift = torso_drift(pm, pm.create_data(), sol.t, q, sol.v, sol.a)
    assert drift == pytest.approx(0.005, rel=0.1)
