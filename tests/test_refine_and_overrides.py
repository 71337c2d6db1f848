"""Mesh refinement (solve and campaign) and per-configuration overrides in campaign specs."""

import numpy as np
import pandas as pd
import pytest

from tailmorph.campaign import load, run_campaign
from tailmorph.campaign.spec import SpecError, spec_from_toml_dict
from tailmorph.trajopt.problem import Grid, SolverOptions, default_problem
from tailmorph.trajopt.refine import interpolated_guess, refine
from tailmorph.trajopt.solve import solve
from tailmorph.transcription import hermite_simpson as hs

LOOSE = SolverOptions.flat(validation_tol=1.0, momentum_tol=1.0)  # coarse test grids: machinery, not results


def test_refine_resolves_on_the_finer_grid_near_the_coarse_optimum():
    sol = solve(default_problem(1, 0, grid=Grid(dt=0.02), starts=("zero",), solver=LOOSE))
    r = refine(sol)
    assert r.dt == pytest.approx(0.01)
    assert r.success and r.status == "Solve_Succeeded"
    assert r.relative_change == pytest.approx((r.cost - sol.cost) / sol.cost)
    # One link, a smooth target: halving the step moves the optimum by well under 1 %.
    assert abs(r.relative_change) < 1e-2


def test_interpolated_guess_is_a_motion_of_the_model_on_the_finer_grid():
    from tailmorph.trajopt.validation import validate

    sol = solve(default_problem(2, 1, grid=Grid(dt=0.01), starts=("zero",), solver=LOOSE))
    t_fine = hs.collocation_times(0.5, 0.005)
    g = interpolated_guess(sol, t_fine)
    # Every coarse collocation point is a fine one (every other fine point) ...
    assert np.allclose(g["q"][::2], sol.q, atol=1e-12) and np.allclose(g["u"][::2], sol.u, atol=1e-12)
    # ... and the new points in between are not arbitrary: each fine interval, re-simulated from its
    # interpolated knot under the interpolated torques, follows the interpolated angles.
    fine = sol.problem.with_(grid=Grid(dt=0.005))
    val = validate(fine, t_fine, g["q"], g["v"], g["u"], sol.lengths, fine.target.angles(t_fine))
    assert val.max_local_angle_error < 1e-4


TOML = {
    "name": "t",
    "starts": ["zero", "line"],
    "configurations": {"uniform": [1], "variable": [2],
                       "overrides": {"variable-2": {"starts": ["zero"], "solver": {"dynamics": "explicit"}}}},
    "targets": {"ids": [0]},
    "grid": {"dt": 0.02, "duration": 0.5},
    "solver": {"validation_tol": 1.0, "momentum_tol": 1.0},
    "refine": {"targets": [0]},
}


def test_overrides_reach_the_problem_and_the_hash():
    spec = spec_from_toml_dict(TOML)
    u1, v2 = spec.problem(spec.tasks()[0]), spec.problem(spec.tasks()[1])
    assert u1.starts == ("zero", "line") and u1.solver.transcription.dynamics == SolverOptions().transcription.dynamics
    assert v2.starts == ("zero",) and v2.solver.transcription.dynamics == "explicit" and v2.solver.acceptance.validation_tol == 1.0
    plain = spec_from_toml_dict({**TOML, "configurations": {"uniform": [1], "variable": [2]}})
    assert plain.hash != spec.hash
    assert spec.from_dict(spec.to_dict()).hash == spec.hash


@pytest.mark.parametrize("overrides, message", [
    ({"variable-9": {"starts": ["zero"]}}, "no configuration 'variable-9'"),
    ({"variable-2": {"start": ["zero"]}}, "give a table with 'starts'"),
    ({"variable-2": {"starts": ["sideways"]}}, "unknown start kind"),
    ({"variable-2": {"solver": {"speed": 3}}}, "unknown solver option"),
])
def test_bad_overrides_name_the_table(overrides, message):
    doc = {**TOML, "configurations": {"uniform": [1], "variable": [2], "overrides": overrides}}
    with pytest.raises(SpecError, match=message):
        spec_from_toml_dict(doc)


def test_bad_refine_table_is_named():
    with pytest.raises(SpecError, match=r"\[refine\]"):
        spec_from_toml_dict({**TOML, "refine": {"targets": [0], "every": 2}})
    with pytest.raises(SpecError, match=r"\[refine\] targets \[99\] are not targets"):
        spec_from_toml_dict({**TOML, "refine": {"targets": [99]}})


def test_override_starts_of_the_wrong_type_are_named():
    doc = {**TOML, "configurations": {"uniform": [1], "variable": [2], "overrides": {"variable-2": {"starts": 5}}}}
    with pytest.raises(SpecError, match="variable-2.*starts"):
        spec_from_toml_dict(doc)


def test_configurations_without_overrides_write_no_override_keys():
    # Specs without overrides hash exactly as before overrides existed: their configuration dicts
    # carry no "starts"/"solver" keys.
    plain = spec_from_toml_dict({**TOML, "configurations": {"uniform": [1], "variable": [2]}})
    assert all(set(c) == {"name", "n_links", "lengths_mode", "variable_lengths", "design"} for c in plain.solve_dict()["configurations"])
    assert "refine" not in spec_from_toml_dict({k: v for k, v in TOML.items() if k != "refine"}).solve_dict()


def test_collision_enabled_must_be_a_boolean():
    from tailmorph.dynamics.collision import CollisionGeometry

    with pytest.raises(ValueError, match="collision.enabled"):
        CollisionGeometry(enabled="false")
    assert CollisionGeometry(enabled=False).checked_pairs([0.5], __import__("tailmorph").model.config.BodyPlan()) == ()


def test_campaign_stores_the_refinement_and_both_validation_figures(tmp_path):
    spec = spec_from_toml_dict(TOML)
    run_campaign(spec, tmp_path / "r.sqlite", workers=1, progress=False)
    df = load(tmp_path / "r.sqlite").set_index("config")
    assert df["success"].all()
    u1 = df.loc["uniform-1"]
    assert u1["refine_status"] == "Solve_Succeeded"
    assert np.isfinite(u1["refine_relative_change"]) and np.isfinite(u1["refine_cost"])
    assert pd.isna(df.loc["variable-2", "refine_status"])  # explicit dynamics (its override): not refined
    for config in ("uniform-1", "variable-2"):
        row = df.loc[config]
        assert np.isfinite(row["open_loop_cost"]) and np.isfinite(row["relative_angular_momentum"])
        assert np.isfinite(row["max_local_angle_error"]) and np.isfinite(row["max_angle_error"])
        assert np.isfinite(row["max_torso_drift"])


def test_explicit_dynamics_are_not_refined_and_the_reason_is_given():
    from typer.testing import CliRunner

    from tailmorph.cli import app

    res = CliRunner().invoke(app, ["solve", "--links", "1", "--dt", "0.05", "--starts", "zero", "--dynamics", "explicit", "--refine"])
    assert res.exit_code != 0 and "not refined" in res.output
    spec = spec_from_toml_dict(TOML)
    assert [t.config for t in spec.tasks() if spec.refines(t)] == ["uniform-1"]  # variable-2 is explicit here
