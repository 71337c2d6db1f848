"""The ``tailmorph`` CLI: ``urdf`` and ``model`` commands, ``--help`` everywhere, clear errors."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import typer
import yourdfpy
from typer.testing import CliRunner

from tailmorph.cli import app
from tailmorph.model import box_inertia, joint_names

runner = CliRunner()


def _all_command_paths(cmd, prefix=()) -> list[tuple[str, ...]]:
    # Typer vendors its own click, so walk groups by duck typing.
    paths = [prefix]
    if hasattr(cmd, "commands"):
        for name, sub in cmd.commands.items():
            paths += _all_command_paths(sub, prefix + (name,))
    return paths


COMMAND_PATHS = _all_command_paths(typer.main.get_command(app))


def test_command_tree_has_urdf_and_model():
    assert ("urdf",) in COMMAND_PATHS and ("model",) in COMMAND_PATHS


@pytest.mark.parametrize("path", COMMAND_PATHS, ids=[" ".join(p) or "tailmorph" for p in COMMAND_PATHS])
def test_help_on_every_command(path):
    result = runner.invoke(app, [*path, "--help"])
    assert result.exit_code == 0, result.output
    assert "Usage:" in result.output and "--help" in result.output


def test_urdf_links_4_writes_loadable_file(tmp_path):
    out = tmp_path / "t.urdf"
    result = runner.invoke(app, ["urdf", "--links", "4", "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert out.is_file()
    assert "nq = 11" in result.output
    text = out.read_text()
    model = pin.buildModelFromXML(text)
    assert model.nq == 11 and list(model.names)[1:] == joint_names(4)
    assert pin.computeTotalMass(model) == pytest.approx(6.5, abs=1e-12)
    for i in range(1, 5):
        link = model.inertias[model.getJointId(f"tail_{i}_yaw")]
        assert link.mass == pytest.approx(0.375)
        np.testing.assert_allclose(link.inertia, np.diag(box_inertia(0.375, (0.1, 0.375, 0.1))), rtol=1e-13)
    robot = yourdfpy.URDF.load(str(out), build_scene_graph=False, load_meshes=False)
    assert robot.actuated_joint_names == joint_names(4)
    assert len(robot.robot.joints) == 3 + 8 + 1  # + fixed tip joint
    masses = {link.name: link.inertial.mass for link in robot.robot.links if link.inertial is not None}
    assert sum(masses.values()) == pytest.approx(6.5, abs=1e-12)
    assert masses["torso"] == pytest.approx(5.0) and all(masses[f"tail_{i}"] == pytest.approx(0.375) for i in range(1, 5))


def test_urdf_with_lengths_to_stdout():
    result = runner.invoke(app, ["urdf", "--lengths", "0.25,0.5,0.75"])
    assert result.exit_code == 0, result.output
    model = pin.buildModelFromXML(result.stdout)
    assert model.nq == 9
    masses = [model.inertias[model.getJointId(f"tail_{i}_yaw")].mass for i in (1, 2, 3)]
    np.testing.assert_allclose(masses, [0.25, 0.5, 0.75], rtol=1e-14)


def test_urdf_links_and_matching_lengths_ok(tmp_path):
    out = tmp_path / "t.urdf"
    result = runner.invoke(app, ["urdf", "--links", "2", "--lengths", "0.5,1.0", "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert pin.buildModelFromXML(out.read_text()).nq == 7


def test_model_summary():
    result = runner.invoke(app, ["model", "--links", "4"])
    assert result.exit_code == 0, result.output
    assert "nq = 11" in result.output
    assert "total mass = 6.5 kg" in result.output
    assert ", ".join(joint_names(4)) in result.output


def test_model_default_is_three_links():
    result = runner.invoke(app, ["model"])
    assert result.exit_code == 0, result.output
    assert "3 link(s)" in result.output and "nq = 9" in result.output


BAD_ARGS = [
    (["--links", "0"], "--links"),
    (["--links", "-3"], "--links"),
    (["--links", "two"], "--links"),
    (["--lengths", "1,x"], "--lengths"),
    (["--lengths", "0.5,0.5"], "--lengths"),  # sums to 1 m, not 1.5 m
    (["--lengths", "1.5,0"], "--lengths"),
    (["--lengths", "nan,1.5"], "--lengths"),
    (["--links", "3", "--lengths", "0.75,0.75"], "--lengths"),  # count mismatch
]


@pytest.mark.parametrize("command", ["urdf", "model"])
@pytest.mark.parametrize("args, option", BAD_ARGS, ids=[" ".join(a) for a, _ in BAD_ARGS])
def test_bad_arguments_exit_nonzero_naming_the_option(command, args, option, tmp_path):
    out = tmp_path / "t.urdf"
    extra = ["-o", str(out)] if command == "urdf" else []
    result = runner.invoke(app, [command, *args, *extra])
    assert result.exit_code != 0, f"{command} {args} was accepted:\n{result.output}"
    assert result.exception is None or isinstance(result.exception, SystemExit), repr(result.exception)
    assert option in result.output, result.output
    assert not out.exists()


def test_urdf_without_links_or_lengths_is_an_error():
    result = runner.invoke(app, ["urdf"])
    assert result.exit_code != 0
    assert "--links" in result.output


def test_lengths_error_names_the_bad_entry():
    result = runner.invoke(app, ["urdf", "--lengths", "1,x"])
    assert "entry 2" in result.output and "'x'" in result.output


def test_lengths_sum_error_states_the_tail_length():
    result = runner.invoke(app, ["urdf", "--lengths", "0.5,0.5"])
    assert result.exit_code != 0
    assert "lengths sum to 1 m" in result.output and "1.5 m" in result.output


def test_console_script_runs():
    # The installed `tailmorph` entry point (pyproject [project.scripts]) next to this interpreter.
    exe = Path(sys.executable).with_name("tailmorph")
    if not exe.exists():
        pytest.skip(f"no console script at {exe} (package not installed in this environment)")
    proc = subprocess.run([str(exe), "urdf", "--links", "0"], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and "--links" in proc.stderr
