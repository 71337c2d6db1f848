"""Campaign specs: TOML parsing, presets, tasks, hashing (no solves)."""

from __future__ import annotations

import json
import textwrap

import pytest

from tailmorph.campaign import CampaignSpec, Configuration, SpecError, list_presets, load_spec
from tailmorph.campaign.spec import diff_specs
from tailmorph.model.config import BodyPlan
from tailmorph.targets import default_targets
from tailmorph.trajopt.problem import START_KINDS, Grid


def write(tmp_path, text, name="spec.toml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


def test_presets_have_the_documented_sizes():
    assert {"tiny", "quick", "paper"} <= set(list_presets())
    paper = load_spec("paper")
    assert [c.name for c in paper.configurations] == [f"uniform-{n}" for n in range(1, 7)] + [
        f"variable-{n}" for n in range(1, 7)
    ]
    assert len(paper.targets) == 100 and paper.starts == START_KINDS and paper.grid.dt == 0.004
    assert paper.n_tasks == 1200
    quick = load_spec("quick")
    assert [c.name for c in quick.configurations] == ["uniform-1", "uniform-2", "uniform-3", "variable-2", "variable-3"]
    assert len(quick.targets) == 3 and quick.starts == ("zero", "line") and quick.grid.dt == 0.004
    tiny = load_spec("tiny")
    assert tiny.n_tasks == 6 and tiny.grid.intervals == 25


def test_vertebrae30_is_vertebrae_at_n_30_with_a_longer_time_limit():
    """The two presets' n = 30 problems are the same but for the wall-time limit per start (3 h against 1 h)."""
    from tailmorph.trajopt.options import TIME_LIMIT_SETTING

    full, long30 = load_spec("vertebrae"), load_spec("vertebrae30")

    def problems(spec, only=None):
        out = {}
        for task in spec.tasks():
            if only is None or task.config.endswith(only):
                d = spec.problem(task).to_dict()
                out[(task.config, task.target)] = (d["solver"]["ipopt"].pop(TIME_LIMIT_SETTING), d)
        return out

    a, b = problems(full, "-30"), problems(long30)
    assert sorted(a) == sorted(b) == [(c, t) for c in ("uniform-30", "variable-30") for t in range(5)]
    for key in a:
        assert a[key][1] == b[key][1], key
        assert (a[key][0], b[key][0]) == (3600.0, 10800.0)


def test_tasks_are_configuration_major_and_problems_match():
    spec = load_spec("tiny")
    tasks = spec.tasks()
    assert [(t.config, t.target) for t in tasks] == [
        (c, t) for c in ("uniform-1", "uniform-2", "variable-2") for t in (0, 1)
    ]
    assert [t.position for t in tasks] == list(range(6))
    p = spec.problem(tasks[4])
    assert p.variable_lengths and p.n_links == 2 and p.target.target_id == 0
    assert p.grid == Grid(0.02, 0.5) and p.starts == ("zero", "line")


def test_toml_with_overrides_and_explicit_designs(tmp_path):
    path = write(
        tmp_path,
        """
        name = "mine"
        starts = "zero, line"
        seed = 3
        [configurations]
        uniform = [2]
        [[configurations.designs]]
        name = "specimen-XYZ-3"
        proportions = [3, 2, 1]
        body = { tail_mass = 1.2 }
        [targets]
        ids = [4, 7]
        [grid]
        dt = 0.02
        [limits]
        torque = 4.0
        [body]
        torso_mass = 6.0
        [solver]
        max_iter = 50
        [solver.extra]
        acceptable_tol = 1e-4
        """,
    )
    spec = load_spec(path)
    assert spec.name == "mine" and spec.seed == 3 and spec.starts == ("zero", "line")
    uni, xyz = spec.configurations
    assert uni.name == "uniform-2" and uni.design.body.torso_mass == 6.0
    assert xyz.name == "specimen-XYZ-3" and xyz.lengths_mode == "explicit" and not xyz.variable_lengths
    assert xyz.design.body.torso_mass == 6.0 and xyz.design.body.tail_mass == 1.2  # campaign body, then design body
    assert xyz.design.lengths == pytest.approx((0.75, 0.5, 0.25))
    assert [t.target_id for t in spec.targets] == [4, 7]
    p = spec.problem(spec.tasks()[-1])
    assert p.limits.torque == 4.0 and p.solver.ipopt.max_iter == 50 and dict(p.solver.ipopt.extra) == {"acceptable_tol": 1e-4}


def test_targets_from_csv_files(tmp_path):
    (tmp_path / "a.csv").write_text("# units: deg\nt,roll,pitch,yaw\n0,0,0,0\n0.25,10,5,0\n0.5,20,0,-5\n")
    path = write(tmp_path, '[configurations]\nuniform = [1]\n[targets]\nfiles = ["a.csv"]\n[grid]\ndt = 0.02\n')
    spec = load_spec(path)
    assert spec.targets[0].label == "a.csv" and spec.targets[0].target_id == 0


@pytest.mark.parametrize(
    "body, message",
    [
        ("[configurations]\nuniform = [1]\n", "[targets] is required"),
        ("[configurations]\nuniform = [1]\n[targets]\nids = [0]\ncount = 2\n", "exactly one of ids, count"),
        ("[configurations]\nuniform = [1]\n[targets]\nids = [500]\n", "out of range"),
        ("[configurations]\nuniform = [1]\nvariable = [1]\n[targets]\nids = [0]\n[limits]\ntorq = 1\n", "torq"),
        ("[configurations]\nuniform = [1, 1]\n[targets]\nids = [0]\n", "duplicate configuration"),
        ("[configurations]\n[[configurations.designs]]\nlengths = [1.5]\n[targets]\nids = [0]\n", "'name' is required"),
        ("[configurations]\n[[configurations.designs]]\nname = 'a'\nlengths = [1.0]\n[targets]\nids = [0]\n", "sum to"),
        ("[configurations]\nuniform = [1]\n[targets]\nids = [0]\n[grid]\nduration = 1.0\n", "grid.duration"),
        ("starts = ['zero', 'warm']\n[configurations]\nuniform = [1]\n[targets]\nids = [0]\n", "warm"),
        ("[configurations]\nvariable = [8]\n[targets]\nids = [0]\n", "min_link_length"),
    ],
)
def test_bad_specs_name_the_problem(tmp_path, body, message):
    with pytest.raises(SpecError, match=message.replace("[", r"\[").replace("(", r"\(")):
        load_spec(write(tmp_path, body))


def test_unknown_preset_lists_the_presets():
    with pytest.raises(SpecError, match="presets: .*quick"):
        load_spec("no-such-preset")


def test_hash_is_stable_ignores_name_and_sees_every_solve_input(tmp_path):
    tiny = load_spec("tiny")
    again = CampaignSpec.from_dict(json.loads(json.dumps(tiny.to_dict())))
    assert again.hash == tiny.hash and again == tiny  # round trip through the store's JSON
    assert tiny.with_(name="renamed", description="x").hash == tiny.hash
    assert tiny.with_(seed=1).hash != tiny.hash
    assert tiny.with_(grid=Grid(0.025, 0.5)).hash != tiny.hash
    assert tiny.with_(targets=tuple(default_targets([0, 2]))).hash != tiny.hash
    heavier = Configuration.uniform(2, body=BodyPlan(torso_mass=6.0))
    other = tiny.with_(configurations=(tiny.configurations[0], heavier, tiny.configurations[2]))
    assert other.hash != tiny.hash
    diffs = diff_specs(tiny.solve_dict(), other.solve_dict())
    assert diffs == ["configurations: ['uniform-2'] differ (lengths, body plan or mode)"]


def test_python_built_spec_with_named_explicit_design():
    spec = CampaignSpec(
        name="predict-XYZ",
        configurations=(
            Configuration.explicit("specimen-XYZ-4", lengths=(0.6, 0.4, 0.3, 0.2)),
            Configuration.uniform(4),
        ),
        targets=tuple(default_targets([0, 1, 2])),
        starts=("zero",),
        grid=Grid(0.02, 0.5),
    )
    assert [t.key for t in spec.tasks()[:2]] == ["specimen-XYZ-4|0", "specimen-XYZ-4|1"]
    assert spec.configuration("specimen-XYZ-4").lengths_mode == "explicit"
    assert spec.problem(spec.tasks()[0]).design.lengths == (0.6, 0.4, 0.3, 0.2)


def test_a_spec_extends_another_replacing_designs_and_targets_and_merging_tables(tmp_path):
    base = write(tmp_path, """
        name = "base"
        description = "the base"
        starts = ["zero", "line"]
        [configurations]
        uniform = [1, 2]
        [targets]
        count = 2
        [grid]
        dt = 0.02
        duration = 0.5
        [solver]
        max_wall_time = 60.0
        tol = 1e-7
        """, name="base.toml")
    child = write(tmp_path, """
        extends = "base.toml"
        name = "child"
        [configurations]
        variable = [2]
        [solver]
        max_wall_time = 120.0
        """, name="child.toml")
    b, c = load_spec(base), load_spec(child)
    assert c.name == "child" and c.description == ""  # never inherited
    assert [x.name for x in c.configurations] == ["variable-2"]  # replaced whole
    assert c.targets == b.targets and c.grid == b.grid and c.starts == b.starts  # inherited
    assert c.solver.ipopt.max_wall_time == 120.0 and c.solver.ipopt.tol == 1e-7  # merged key by key
    # a preset extended from a file: the same problems as the preset where nothing is changed
    over = write(tmp_path, 'extends = "tiny"\nname = "t2"\n', name="t2.toml")
    assert load_spec(over).hash == load_spec("tiny").hash


def test_a_spec_extending_a_missing_or_circular_spec_is_refused_naming_it(tmp_path):
    missing = write(tmp_path, 'extends = "nope.toml"\n', name="m.toml")
    with pytest.raises(SpecError, match=r"m.toml: extends 'nope.toml': .*nope.toml: spec file not found"):
        load_spec(missing)
    unknown = write(tmp_path, 'extends = "no_such_preset"\n', name="u.toml")
    with pytest.raises(SpecError, match=r"extends 'no_such_preset': .*neither a spec file nor a preset"):
        load_spec(unknown)
    write(tmp_path, 'extends = "b.toml"\n', name="a.toml")
    write(tmp_path, 'extends = "a.toml"\n', name="b.toml")
    with pytest.raises(SpecError, match="makes a circle"):
        load_spec(tmp_path / "a.toml")
