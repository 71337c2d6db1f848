"""One settings object (``ProblemSettings``): declared once, embedded by problems, specs and predictions,
every CLI flag, TOML key and Python keyword derived from it (issue 24).

Real typer commands (invoked with typer's CliRunner, no solve needed) and real spec parsing.
"""

from __future__ import annotations

import dataclasses
import json
import math

import pytest
import typer
from typer.testing import CliRunner

from tailmorph.campaign import CampaignSpec, Configuration, load_spec
from tailmorph.campaign.spec import spec_from_toml_dict
from tailmorph.model.config import Limits
from tailmorph.predict.run import PredictionSettings
from tailmorph.targets import default_targets
from tailmorph.trajopt import settings as settings_module
from tailmorph.cli.settings_flags import settings_flags
from tailmorph.trajopt.problem import Grid, Problem, default_problem
from tailmorph.trajopt.settings import SETTING_NAMES, ProblemSettings, settings_from_tables


def _command():
    """A real typer app with one command that takes the settings flags and prints the resolved settings."""
    app = typer.Typer()

    @app.command()
    @settings_flags
    def show(settings_flags=None) -> None:
        typer.echo(json.dumps(settings_flags.resolve().to_dict()))

    @app.command()
    def other() -> None:  # a second command, so that `show` is addressed by name
        pass

    return app


def test_the_three_carriers_embed_one_settings_object():
    settings = ProblemSettings(grid=Grid(dt=0.05), starts=("zero",), seed=3)
    problem = default_problem(2, 0, settings=settings)
    spec = CampaignSpec("s", (Configuration.uniform(2),), tuple(default_targets([0])), settings=settings)
    prediction = PredictionSettings(targets=1, settings=settings)
    assert problem.settings is settings and prediction.settings is settings
    assert spec.problem(spec.tasks()[0]).settings == settings
    # the settings' attributes read as the carriers' own
    assert problem.grid is settings.grid and spec.starts == ("zero",) and prediction.seed == 3
    # a carrier built from attributes equals one built from the object
    assert default_problem(2, 0, grid=Grid(dt=0.05), starts=("zero",), seed=3) == problem
    with pytest.raises(TypeError, match="unknown argument"):
        Problem(problem.design, problem.target, gird=Grid())


def test_settings_are_checked_once_where_they_are_made():
    with pytest.raises(ValueError, match="unknown start kind"):
        ProblemSettings(starts=("zero", "bogus"))
    with pytest.raises(ValueError, match="seed must be an integer"):
        ProblemSettings(seed=1.5)
    with pytest.raises(ValueError, match="torque_regularisation must be a number >= 0"):
        ProblemSettings(torque_regularisation=-1.0)
    # campaign tasks have no warm start, so a spec refuses the continuation start a problem accepts
    assert default_problem(1, 0, starts=("continuation",)).starts == ("continuation",)
    with pytest.raises(ValueError, match="continuation"):
        CampaignSpec("s", (Configuration.uniform(1),), tuple(default_targets([0])), starts=("continuation",))


def test_every_setting_has_one_name_in_python_toml_and_cli():
    runner = CliRunner()
    app = _command()
    help_text = runner.invoke(app, ["show", "--help"], terminal_width=200).output
    for name, (section, key) in SETTING_NAMES.items():
        if name == "extra":  # raw IPOPT options: a table of the settings file, no flag
            continue
        assert "--" + name.replace("_", "-") in help_text, name
    # R and E, settings the study is silent on, are flags of every command that solves
    args = ["show", "--torque-rate", "300", "--total-effort", "20", "--dt", "0.05", "--starts", "zero,line",
            "--max-wall-time", "99", "--no-collision", "--torque-regularisation", "1e-4"]
    res = runner.invoke(app, args)
    assert res.exit_code == 0, res.output
    got = ProblemSettings.from_dict(json.loads(res.output), stored=False)
    expected = ProblemSettings().with_settings(torque_rate=300.0, total_effort=20.0, dt=0.05, starts="zero,line",
                                               max_wall_time=99.0, collision=False, torque_regularisation=1e-4)
    assert got == expected
    # ... and the same names are TOML keys of their sections
    toml = {"limits": {"torque_rate": 300.0, "total_effort": 20.0}, "grid": {"dt": 0.05}, "starts": ["zero", "line"],
            "solver": {"max_wall_time": 99.0}, "collision": {"enabled": False}, "objective": {"torque_regularisation": 1e-4}}
    assert settings_from_tables(toml) == expected


def test_a_bad_flag_is_blamed_by_name():
    res = CliRunner().invoke(_command(), ["show", "--torque-rate", "-5"])
    flat = " ".join(res.output.split())
    assert res.exit_code == 2 and "Invalid value for --torque-rate" in flat and "torque_rate must be > 0" in flat
    res = CliRunner().invoke(_command(), ["show", "--starts", "zero,sideways"])
    assert res.exit_code == 2 and "--starts" in " ".join(res.output.split())


def test_a_new_setting_needs_one_edit(monkeypatch):
    """A new field of a settings section (here a subclass of Limits with one more documented field, put in the
    section's place) is a Python keyword, a TOML key, a CLI flag and a stored value without any other edit."""

    @dataclasses.dataclass(frozen=True)
    class LimitsPlus(Limits):
        """Limits with one more.

        Attributes
        ----------
        dummy_limit : float
            A made-up limit for this test, N (default 1).
        """

        dummy_limit: float = 1.0

    monkeypatch.setitem(settings_module.SECTIONS, "limits", LimitsPlus)
    monkeypatch.setattr(settings_module, "SETTING_NAMES", settings_module._setting_names())
    base = ProblemSettings()
    assert isinstance(base.limits, LimitsPlus)
    assert base.with_settings(dummy_limit=2.5).limits.dummy_limit == 2.5  # Python
    assert settings_from_tables({"limits": {"dummy_limit": 3.5}}).limits.dummy_limit == 3.5  # TOML
    res = CliRunner().invoke(_command(), ["show", "--dummy-limit", "4.5"])  # CLI (flags are made at decoration)
    assert res.exit_code == 0, res.output
    assert json.loads(res.output)["limits"]["dummy_limit"] == 4.5
    # stored with the problem, and in the spec's hash
    spec = spec_from_toml_dict({"configurations": {"uniform": [1]}, "targets": {"ids": [0]}, "limits": {"dummy_limit": 5.5}})
    assert spec.problem(spec.tasks()[0]).to_dict()["limits"]["dummy_limit"] == 5.5
    assert spec.hash != spec.with_(limits=LimitsPlus()).hash


def test_preset_hashes_do_not_depend_on_how_settings_are_held():
    """The study100 campaign store written before the settings object (spec hash 4569526bacf0…, with the
    wall-time limit under its old name) is the preset read today: its stored spec reads back to today's hash."""
    spec = load_spec("study100")
    old = spec.to_dict()
    ipopt = old["solver"]["ipopt"]
    ipopt["max_cpu_time"] = ipopt.pop("max_wall_time")
    assert CampaignSpec.from_dict(old).hash == spec.hash
    assert spec.solver.ipopt.max_wall_time == 300.0 and math.isclose(spec.grid.dt, 0.004)


def test_configuration_labels_are_stored_but_not_hashed():
    plain = Configuration.uniform(2)
    labelled = dataclasses.replace(plain, labels=(("role", "uniform"), ("body", "study")))
    targets = tuple(default_targets([0]))
    a, b = CampaignSpec("s", (plain,), targets), CampaignSpec("s", (labelled,), targets)
    assert a.hash == b.hash
    assert CampaignSpec.from_dict(b.to_dict()).configurations[0].label("body") == "study"
    with pytest.raises(ValueError, match="labels must map strings to strings"):
        dataclasses.replace(plain, labels=(("n", 2),))


def test_with_takes_a_whole_settings_object_and_attributes_together():
    p = default_problem(1, 0)
    other = ProblemSettings(seed=5)
    q = p.with_(settings=other, starts=("zero",))
    assert q.settings == other.with_(starts=("zero",))
    spec = load_spec("tiny")
    assert spec.with_(settings=other, name="x").settings == other


def test_a_commands_own_solver_defaults_survive_files_and_flags_that_do_not_name_them():
    """predict --per-vertebra's 1800 s per start (its base settings) was lost to the plain defaults when the settings
    were read (the solver table was parsed from scratch): the base stays, a named setting still wins."""
    from tailmorph.predict.run import PER_VERTEBRA_WALL_TIME, default_settings

    base = default_settings(per_vertebra=True)
    assert base.solver.ipopt.max_wall_time == PER_VERTEBRA_WALL_TIME
    assert settings_from_tables({}, base=base).solver.ipopt.max_wall_time == PER_VERTEBRA_WALL_TIME
    kept = settings_from_tables({"solver": {"tol": 1e-5}}, base=base)
    assert (kept.solver.ipopt.tol, kept.solver.ipopt.max_wall_time) == (1e-5, PER_VERTEBRA_WALL_TIME)
    assert kept.collision.self_collision and kept.chain == base.chain
    flagged = settings_from_tables({}, overrides={"max_wall_time": 99.0}, base=base)
    assert flagged.solver.ipopt.max_wall_time == 99.0
    nested = settings_from_tables({"solver": {"ipopt": {"tol": 1e-5}}}, base=base)  # a table in the stored (nested) shape
    assert (nested.solver.ipopt.tol, nested.solver.ipopt.max_wall_time) == (1e-5, PER_VERTEBRA_WALL_TIME)
