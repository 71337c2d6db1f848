"""Trajectory optimisation end to end with the real IPOPT (docs/model.md §4).

Small presets: a coarse grid (dt = 0.02 s, 25 intervals) for most checks and
the default grid (dt = 0.004 s) with a single start where accuracy matters.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from tailmorph.cli import app
from tailmorph.model.config import TailDesign
from tailmorph.trajopt.problem import Grid, Problem, SolverOptions, default_problem
from tailmorph.trajopt.solve import solve

COARSE = Grid(dt=0.02, duration=0.5)
# On the coarse grid multi-link re-simulation gaps reach 1e-2 rad, over the 1e-3 rad
# required of results; tests that only exercise the machinery there accept up to 1 rad.
LOOSE = SolverOptions.flat(validation_tol=1.0, momentum_tol=1.0)


@pytest.fixture(scope="module")
def one_link_default_grid():
    """n = 1, default grid, one start: the accuracy reference."""
    return solve(default_problem(1, 0, starts=("zero",)))


@pytest.fixture(scope="module")
def two_link_variable_coarse():
    return solve(default_problem(2, 1, variable_lengths=True, grid=COARSE, starts=("zero", "line"), solver=LOOSE))


def test_tiny_problem_converges_and_reports_every_start():
    sol = solve(default_problem(1, 2, grid=COARSE, starts=("zero", "feasible", "line", "random1"), solver=LOOSE))
    assert sol.success and sol.status == "Solve_Succeeded"
    assert [s.kind for s in sol.starts] == ["zero", "feasible", "line", "random1"]
    for s in sol.starts:
        assert s.iterations > 0 and s.seconds > 0
    converged = [s.cost for s in sol.starts if s.success]
    # The answer is the lowest-cost converged start.
    assert sol.cost == pytest.approx(min(converged), rel=0, abs=0)
    assert sol.best_start in [s.kind for s in sol.starts if s.success]
    # The reported cost is the Simpson integral of the squared angle error of the returned grid.
    from tailmorph.trajopt.metrics import tracking_cost

    assert tracking_cost(sol.t, sol.q, sol.target) == pytest.approx(sol.cost, rel=1e-9)


def test_resimulation_matches_collocation_on_default_grid(one_link_default_grid):
    sol = one_link_default_grid
    assert sol.success
    val = sol.validation
    # Validation (docs/model.md §4): re-simulated states agree with the collocation states to within 1e-3.
    assert val.max_state_error < 1e-3, val
    # No external moment about the pivot: total angular momentum stays ~0 (kg·m²/s).
    assert val.max_angular_momentum_simulated < 1e-6
    assert val.max_angular_momentum < 1e-3
    # Each interval alone (one-interval shooting) is at least as accurate as the open-loop run.
    assert 0.0 <= val.max_local_angle_error <= val.max_angle_error + 1e-9


def test_local_error_locates_a_bad_interval(one_link_default_grid):
    from tailmorph.dynamics.reference import PinocchioModel
    from tailmorph.trajopt.validation import local_angle_error

    sol = one_link_default_grid
    pm = PinocchioModel.from_design(sol.problem.design, sol.problem.limits)
    data = pm.create_data()
    clean = local_angle_error(pm, data, sol.t, sol.q, sol.v, sol.u)
    q = sol.q.copy()
    q[61, 3] += 0.01  # one midpoint's tail pitch, 0.01 rad off its interval's motion
    dirty = local_angle_error(pm, data, sol.t, q, sol.v, sol.u)
    assert clean < 1e-4
    assert dirty == pytest.approx(0.01, abs=clean + 1e-6)


def test_total_effort_binds_and_is_never_exceeded(one_link_default_grid):
    sol = one_link_default_grid
    E = sol.problem.limits.total_effort
    effort = (sol.u**2).sum(axis=1)
    # The tracking problem wants as much torque as allowed: uᵀu reaches E ...
    assert effort.max() == pytest.approx(E, rel=1e-4)
    # ... and never exceeds it by more than IPOPT's constraint tolerance.
    assert effort.max() <= E * (1 + 1e-6)
    assert sol.metrics.activity["total_effort"] > 0.05
    # Torque and torque-rate bounds hold too.
    assert np.abs(sol.u).max() <= sol.problem.limits.torque * (1 + 1e-6)
    h = sol.problem.grid.dt
    u = sol.u
    rates = np.r_[(-3 * u[0:-1:2] + 4 * u[1::2] - u[2::2]) / h, (u[0:-1:2] - 4 * u[1::2] + 3 * u[2::2]) / h]
    assert np.abs(rates).max() <= sol.problem.limits.torque_rate * (1 + 1e-6)


def test_state_bounds_and_rest_start(two_link_variable_coarse):
    sol = two_link_variable_coarse
    assert sol.success
    lim = sol.problem.limits
    assert np.all(sol.q[0] == 0) and np.all(sol.v[0] == 0)
    assert np.abs(sol.q[:, 3:]).max() <= lim.joint_range + 1e-7
    assert np.abs(sol.v[:, 3:]).max() <= lim.joint_velocity + 1e-7


def test_variable_lengths_respect_sum_and_minimum(two_link_variable_coarse):
    sol = two_link_variable_coarse
    assert sol.lengths.sum() == pytest.approx(1.5, abs=1e-9)
    assert sol.lengths.min() >= 0.2 - 1e-8
    # The optimiser moved away from the uniform initial guess.
    assert not np.allclose(sol.lengths, 0.75, atol=1e-3)
    # Variable lengths can imitate uniform ones: never worse than the uniform optimum (same starts).
    uni = solve(default_problem(2, 1, grid=COARSE, starts=("zero", "line"), solver=LOOSE), validate_solution=False)
    assert sol.cost <= uni.cost * (1 + 1e-6)


def test_failed_solve_is_reported_as_failed():
    sol = solve(default_problem(1, 0, grid=COARSE, starts=("zero",), solver=SolverOptions.flat(max_iter=2)))
    assert not sol.success
    assert sol.status == "Maximum_Iterations_Exceeded"
    assert math.isnan(sol.cost) and sol.metrics is None and sol.validation is None and sol.q is None
    d = sol.to_dict()
    assert d["success"] is False and d["cost"] is None and d["status"] == "Maximum_Iterations_Exceeded"
    assert d["starts"][0]["success"] is False


def test_a_solve_ipopt_refuses_is_failed_with_its_status_and_no_iterations():
    """IPOPT stops before iterating (a linear solver it cannot load): CasADi's iteration count is unset then."""
    bad = SolverOptions.flat(linear_solver="ma57", extra={"hsllib": "/nonexistent/libhsl.so"})
    sol = solve(default_problem(1, 0, grid=COARSE, starts=("zero",), solver=bad))
    assert not sol.success and sol.status == "Invalid_Option"
    assert [s.iterations for s in sol.starts] == [0] and sol.iterations == 0


def test_iteration_count_is_read_from_casadi_stats():
    from tailmorph.trajopt.solve import _iterations

    assert _iterations({"iter_count": 7, "n_call_nlp_jac_g": 9, "n_call_nlp_grad_f": 18}) == 7
    # constant Jacobians and gradient (evaluated once): the count stands
    assert _iterations({"iter_count": 30, "n_call_nlp_jac_g": 1, "n_call_nlp_grad_f": 1, "n_call_nlp_f": 40}) == 30
    assert _iterations({"iter_count": 5}) == 5  # no call counts in the stats
    assert _iterations({"iter_count": -1418392576, "n_call_nlp_f": 0}) == 0
    assert _iterations({"iter_count": 912837, "n_call_nlp_f": 0, "n_call_nlp_g": 0}) == 0  # unset, nothing evaluated


def test_custom_lengths_and_problem_round_trip():
    design = TailDesign(lengths=(0.9, 0.6))
    p = Problem(design=design, target=default_problem(1, 3).target, grid=COARSE, starts=("zero",))
    again = Problem.from_dict(json.loads(json.dumps(p.to_dict())))
    assert again == p
    sol = solve(p, validate_solution=False)
    assert sol.success and tuple(sol.lengths) == pytest.approx((0.9, 0.6))


def test_solution_dict_has_documented_schema(one_link_default_grid):
    d = json.loads(json.dumps(one_link_default_grid.to_dict()))
    for key in ("links", "variable_lengths", "target", "lengths", "success", "status", "cost", "iterations",
                "solve_seconds", "build_seconds", "starts", "best_start", "dt", "duration", "joint_names",
                "grid", "validation", "tip_speed_max", "joint_effort", "max_total_effort"):
        assert key in d, key
    g = d["grid"]
    n_pts = 2 * 125 + 1
    assert len(g["t"]) == n_pts and np.asarray(g["q"]).shape == (n_pts, 5) and np.asarray(g["u"]).shape == (n_pts, 2)
    assert np.asarray(g["target"]).shape == (n_pts, 3)
    assert d["joint_names"] == ["torso_yaw", "torso_pitch", "torso_roll", "tail_1_pitch", "tail_1_yaw"]
    assert set(d["validation"]) >= {"max_state_error", "max_angular_momentum"}
    assert len(d["joint_effort"]) == 1 and d["joint_effort"][0] > 0
    # Target column order is roll, pitch, yaw and matches the target function.
    tgt = one_link_default_grid.problem.target
    assert np.allclose(g["target"], tgt.angles(g["t"]))


def test_tip_speed_matches_finite_difference_of_tip_position(one_link_default_grid):
    from tailmorph.dynamics.reference import PinocchioModel

    sol = one_link_default_grid
    pm = PinocchioModel.from_design(sol.problem.design)
    data = pm.create_data()
    pos = np.array([pm.tip(data, q, v)[0] for q, v in zip(sol.q, sol.v)])
    speed_fd = np.linalg.norm(np.gradient(pos, sol.t, axis=0), axis=1)
    assert sol.metrics.tip_speed_max == pytest.approx(speed_fd.max(), rel=2e-2)


runner = CliRunner()


@pytest.mark.parametrize(
    "args, hint",
    [
        (["--links", "0"], "--links"),
        (["--links", "1", "--starts", "zero,bogus"], "--starts"),
        (["--links", "1", "--target", "100"], "--target"),
        (["--links", "1", "--dt", "0.003"], "--dt"),
        (["--lengths", "1,x"], "--lengths"),
        (["--links", "1", "--targets-file", "/nonexistent.csv"], "--targets-file"),
        (["--links", "1", "--validation-mode", "closed"], "--validation-mode"),
        (["--links", "1", "--dynamics", "semi"], "--dynamics"),
    ],
)
def test_solve_cli_rejects_bad_input(args, hint):
    res = runner.invoke(app, ["solve", *args])
    assert res.exit_code != 0
    assert hint in res.output


def test_solve_cli_writes_json(tmp_path):
    out = tmp_path / "s.json"
    # dt = 0.02 s: not accurate enough to be a result (momentum), so the machinery is run with loose tolerances.
    res = runner.invoke(app, ["solve", "--links", "1", "--starts", "zero", "--dt", "0.02", "--momentum-tol", "1", "--json", str(out)])
    assert res.exit_code == 0, res.output
    assert "tracking error" in res.output
    d = json.loads(out.read_text())
    assert d["success"] is True and d["dt"] == 0.02 and d["links"] == 1


def test_converged_but_inaccurate_solution_is_reported_as_failed():
    # n = 3 on the coarse grid, implicit dynamics: IPOPT converges, but single intervals re-simulated
    # from their knots depart from the collocation angles by more than 1e-3 rad (measured 2.2e-3 rad on
    # target 0) and the angular momentum is not conserved (measured 1.6e-2 of the largest body's), so it
    # is not a result. (The default momentum form holds h = 0 at the points; its coarse answers fail on the
    # per-interval gap: test_validation_criterion.py.)
    implicit = SolverOptions.flat(dynamics="implicit")
    sol = solve(default_problem(3, 0, grid=COARSE, starts=("zero",), solver=implicit))
    assert sol.starts[0].iterations > 0 and np.isfinite(sol.starts[0].cost)  # IPOPT converged ...
    assert sol.starts[0].status == "Validation_Failed"  # ... but the start is not a result
    assert sol.validation.max_local_angle_error > sol.problem.solver.acceptance.validation_tol
    assert sol.validation.relative_angular_momentum > sol.problem.solver.acceptance.momentum_tol
    assert not sol.success and sol.status == "Validation_Failed"
    # The same solve with a looser, explicit tolerance counts.
    loose = solve(default_problem(3, 0, grid=COARSE, starts=("zero",), solver=LOOSE.with_(dynamics="implicit")))
    assert loose.success and loose.cost == pytest.approx(sol.cost, rel=1e-9)


def test_validation_mode_selects_which_gap_is_bounded():
    # Coarse n = 3: the open-loop gap exceeds the per-interval gap; a tolerance between the two
    # fails the solve open loop and passes it locally, with the same cost.
    ref = solve(default_problem(3, 0, grid=COARSE, starts=("zero",), solver=LOOSE))
    local, open_loop = ref.validation.max_local_angle_error, ref.validation.max_angle_error
    assert 0 < local < open_loop
    tol = float(np.sqrt(local * open_loop))
    strict = solve(default_problem(3, 0, grid=COARSE, starts=("zero",),
                                   solver=SolverOptions.flat(validation_tol=tol, validation_mode="open_loop")))
    assert strict.status == "Validation_Failed"
    per_interval = solve(default_problem(3, 0, grid=COARSE, starts=("zero",),
                                         solver=SolverOptions.flat(validation_tol=tol, momentum_tol=1.0)))
    assert per_interval.success and per_interval.cost == pytest.approx(ref.cost, rel=1e-9)


def test_torque_rates_match_the_derivative_of_the_interpolated_control(one_link_default_grid):
    from tailmorph.transcription import hermite_simpson as hs

    sol = one_link_default_grid
    h = sol.problem.grid.dt
    t_dense = np.linspace(0, sol.t[-1], 20001)
    u_dense = hs.interpolate_control(sol.t, sol.u, t_dense)
    rate_fd = np.abs(np.diff(u_dense, axis=0) / np.diff(t_dense)[:, None]).max()
    # Independent of hs.control_rates: numerical derivative of the piecewise-quadratic control.
    assert rate_fd <= sol.problem.limits.torque_rate * (1 + 1e-3)
    r0, r1 = hs.control_rates(sol.u[0:-1:2], sol.u[1::2], sol.u[2::2], h)
    assert max(np.abs(r0).max(), np.abs(r1).max()) == pytest.approx(rate_fd, rel=1e-2)


@pytest.mark.parametrize("axis, joint", [(1, "torso_pitch"), (2, "torso_yaw")])
def test_single_axis_target_is_tracked_by_that_torso_joint(axis, joint):
    # Target columns are (roll, pitch, yaw); q columns are (yaw, pitch, roll, tail…). A one-axis
    # target must move exactly the matching torso joint. (Roll is not used here: a single link
    # has no roll DOF and the zero start is a stationary point for a pure-roll target.)
    from tailmorph.targets import SampledTarget

    t = np.linspace(0, 0.5, 51)
    angle = np.radians(10) * np.sin(np.pi * t / 0.5) ** 2
    values = np.zeros((t.size, 3))
    values[:, axis] = angle
    target = SampledTarget(0, tuple(t), tuple(map(tuple, values)), label=f"{joint}-only")
    sol = solve(Problem(design=TailDesign.uniform(1), target=target, grid=COARSE, starts=("zero",)))
    assert sol.success
    names = sol.joint_names
    q = sol.q[:, names.index(joint)]
    assert np.abs(q).max() > np.radians(3)
    assert np.corrcoef(q, sol.target[:, axis])[0, 1] > 0.9
    others = [nm for nm in ("torso_roll", "torso_pitch", "torso_yaw") if nm != joint]
    for nm in others:
        assert np.abs(sol.q[:, names.index(nm)]).max() < 0.2 * np.abs(q).max(), nm
