"""SolutionRecord: one record of a solved task, through the worker, the real SQLite store, the solve JSON and the figures.

Real IPOPT and real SQLite throughout. The campaign below solves a 2-link design
with a non-default body plan (torso 3 kg, 0.4 × 1.2 × 0.3 m; tail 0.9 kg) and
non-default limits (±4 N·m, ±1 rad) on a coarse grid (dt = 0.02 s); it also
holds uniform-2 and variable-2, so the variable-lengths statistics see an
``explicit`` design next to them.
"""

from __future__ import annotations

import ast
import json
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from tailmorph.campaign import load, load_effort, load_solution, load_spec, load_starts, run_campaign  # noqa: E402
from tailmorph.campaign.store import Store  # noqa: E402
from tailmorph.model.config import BodyPlan, Limits  # noqa: E402
from tailmorph.reports.animation import animate, load_solution_json  # noqa: E402
from tailmorph.reports.figures import plot_constraint_activity, plot_motion_snapshots  # noqa: E402
from tailmorph.trajopt.record import SolutionRecord  # noqa: E402
from tailmorph.trajopt.solve import solve  # noqa: E402
from tailmorph.trajopt.status import VALIDATION_FAILED  # noqa: E402

DATA = Path(__file__).parent / "data"
PACKAGE = Path(__file__).resolve().parents[1] / "tailmorph"

SPEC = """
name = "record-test"
description = "non-default body and limits; an explicit design next to uniform and variable"
starts = ["zero"]
[configurations]
uniform = [2]
variable = [2]
[[configurations.designs]]
name = "heavy-2"
lengths = [0.9, 0.6]
[targets]
ids = [0, 1]
[grid]
dt = 0.02
duration = 0.5
[body]
torso_mass = 3.0
torso_box = [0.4, 1.2, 0.3]
tail_mass = 0.9
[limits]
torque = 4.0
joint_range = 1.0
[solver]
validation_tol = 1.0   # coarse test grid: machinery only, not results
momentum_tol = 1.0
"""
BODY = BodyPlan(torso_mass=3.0, torso_box=(0.4, 1.2, 0.3), tail_mass=0.9)
LIMITS = Limits(torque=4.0, joint_range=1.0)


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    folder = tmp_path_factory.mktemp("record")
    (folder / "spec.toml").write_text(SPEC)
    spec = load_spec(folder / "spec.toml")
    store = folder / "store.sqlite"
    summary = run_campaign(spec, store, workers=2, progress=False)
    assert summary.ran == 6 and summary.failed == 0
    return spec, store


def _same(a: SolutionRecord, b: SolutionRecord, exact: bool = True) -> None:
    """Every field of two records agrees (arrays exactly, or to solver round-off for two separate solves)."""
    for name in ("config", "target_id", "success", "status", "best_start", "iterations", "joint_names"):
        assert getattr(a, name) == getattr(b, name), name
    assert a.problem == b.problem
    assert [s.kind for s in a.starts] == [s.kind for s in b.starts]
    assert [s.status for s in a.starts] == [s.status for s in b.starts]
    tol = dict(rtol=0, atol=0) if exact else dict(rtol=1e-8, atol=1e-10)
    assert a.cost == pytest.approx(b.cost, rel=tol["rtol"] or 1e-10)
    for name in ("t", "q", "v", "a", "u", "target", "lengths"):
        np.testing.assert_allclose(getattr(a, name), getattr(b, name), **tol, err_msg=name)
    assert type(a.metrics) is type(b.metrics) and type(a.validation) is type(b.validation)
    if exact:
        assert json.dumps(a.metrics.to_dict()) == json.dumps(b.metrics.to_dict())
        assert json.dumps(a.validation.to_dict()) == json.dumps(b.validation.to_dict())


def test_the_worker_stores_the_record_of_a_direct_solve(campaign):
    spec, store = campaign
    task = next(t for t in spec.tasks() if t.config == "heavy-2")
    direct = solve(spec.problem(task)).with_(config=task.config)
    stored = load_solution(store, task.config, task.target)
    _same(stored, direct, exact=False)
    # the problem as solved, with its body plan and limits, is part of the record
    assert stored.body == BODY and stored.limits == LIMITS
    assert stored.worker and stored.wall_seconds > 0 and stored.error is None
    row = load(store).set_index(["config", "target"]).loc[(task.config, task.target)]
    assert row["lengths_mode"] == "explicit" and row["iterations"] == stored.iterations


def test_a_record_round_trips_through_the_real_store(campaign, tmp_path):
    spec, _ = campaign
    task = next(t for t in spec.tasks() if t.config == "heavy-2")
    record = solve(spec.problem(task)).with_(config=task.config, worker="test:0", wall_seconds=1.5)
    path = tmp_path / "one.sqlite"
    with Store.create_or_open(path, spec) as st:
        assert st.write_result(record)
        assert not st.write_result(record)  # at most once
    with Store.open(path) as st:
        back = st.record(task.config, task.target)
    _same(back, record)
    assert (back.worker, back.wall_seconds, back.validation) == ("test:0", 1.5, record.validation)  # typed: by value
    # the other shapes of the same record
    _same(SolutionRecord.from_row(record.to_row(), record.problem), record)
    _same(SolutionRecord.from_dict(json.loads(json.dumps(record.to_dict()))), record)
    assert record.to_frame().shape == (record.t.size, 1 + 2 * 7 + 4 + 3)


def test_figures_draw_the_body_and_limits_of_the_record(campaign):
    _, store = campaign
    rec = load_solution(store, "heavy-2", 0)
    axes = plot_constraint_activity(rec)
    bounds = [sorted({round(float(line.get_ydata()[0]), 9) for line in ax.lines if line.get_linestyle() == ":"})
              for ax in axes]
    assert bounds[0] == [round(-math.degrees(1.0), 9), round(math.degrees(1.0), 9)]
    assert bounds[2] == [-4.0, 4.0]
    plt.close("all")

    ax = plot_motion_snapshots(rec, n_snapshots=2)
    edge_lengths = {round(float(np.linalg.norm(np.diff(np.array(line.get_data_3d()).T, axis=0))), 6)
                    for line in ax.lines if len(line.get_xdata()) == 2}
    assert {0.4, 1.2, 0.3} <= edge_lengths and 1.0 not in edge_lengths  # the record's torso box, not the default
    tail = [line for line in ax.lines if len(line.get_xdata()) == 3][0]  # attachment, joint 2, tip
    attachment = np.array([d[0] for d in tail.get_data_3d()])
    assert np.linalg.norm(attachment) == pytest.approx(0.6)  # rear face of a 1.2 m torso
    plt.close("all")


def test_animate_draws_the_body_of_the_record(campaign, tmp_path):
    """A record solved with another body plan is animated with it: the default body draws another GIF."""
    _, store = campaign
    rec = load_solution(store, "heavy-2", 0)
    own = animate(rec, tmp_path / "own.gif", frames=3, dpi=30).read_bytes()
    assert own == animate(rec, tmp_path / "explicit.gif", frames=3, dpi=30, body=BODY).read_bytes()
    assert own != animate(rec, tmp_path / "default.gif", frames=3, dpi=30, body=BodyPlan()).read_bytes()
    # the solve JSON carries it too
    path = tmp_path / "sol.json"
    path.write_text(json.dumps(rec.to_dict()))
    from_json = load_solution_json(path)
    assert from_json.body == BODY and from_json.limits == LIMITS
    assert animate(from_json, tmp_path / "json.gif", frames=3, dpi=30).read_bytes() == own


def test_solve_json_written_before_the_metrics_key_still_reads(campaign, tmp_path):
    _, store = campaign
    d = load_solution(store, "uniform-2", 1).to_dict()
    metrics = d.pop("metrics")
    for key in ("wall_seconds", "worker", "error"):
        d.pop(key)
    path = tmp_path / "old.json"
    path.write_text(json.dumps(d))
    rec = load_solution_json(path)
    assert rec.metrics.tip_speed_max == metrics["tip_speed_max"]
    assert rec.metrics.activity == metrics["activity"] and rec.body == BODY


def test_a_store_written_before_the_record_still_loads(tmp_path):
    """``tests/data/store_f6e2f8f.sqlite``: written by tailmorph at commit f6e2f8f from ``store_f6e2f8f.toml``."""
    import shutil

    # a copy (with its WAL files): the shipped file is never opened, whatever else runs beside this test
    for suffix in (".sqlite", ".sqlite-wal", ".sqlite-shm"):
        if (DATA / f"store_f6e2f8f{suffix}").exists():
            shutil.copy(DATA / f"store_f6e2f8f{suffix}", tmp_path / f"old{suffix}")
    path = tmp_path / "old.sqlite"
    results = load(path)
    assert results["config"].tolist() == ["uniform-1", "heavy-2"] and results["success"].all()
    rec = load_solution(path, "heavy-2", 0)
    assert rec.body == BodyPlan(torso_mass=3.0, torso_box=(0.4, 1.2, 0.3), tail_mass=0.9)
    assert rec.limits.torque == 4.0 and [s.kind for s in rec.starts] == ["zero", "line"]
    assert rec.cost == results.set_index("config").loc["heavy-2", "cost"] and rec.q.shape == (41, 7)
    assert rec.iterations == next(s.iterations for s in rec.starts if s.kind == rec.best_start)
    plot_constraint_activity(rec)
    plt.close("all")


def test_iterations_count_the_reported_start():
    """One meaning on success and on failure: the IPOPT iterations of the start whose status is reported."""
    spec = load_spec("tiny")
    problem = spec.problem(spec.tasks()[0])  # uniform-1 on target 0, starts zero + line
    failed = solve(problem.with_(solver=problem.solver.with_(max_iter=2)))
    assert not failed.success and [s.iterations for s in failed.starts] == [2, 2]
    assert failed.iterations == 2  # not the sum over the starts
    ok = solve(problem)
    assert ok.success and ok.iterations == next(s.iterations for s in ok.starts if s.kind == ok.best_start)


def test_the_validation_failed_status_is_written_once():
    """Every module reads ``status.VALIDATION_FAILED``; the literal appears only where it is defined."""
    hits = []
    for path in PACKAGE.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Constant) and node.value == VALIDATION_FAILED:
                hits.append(f"{path.relative_to(PACKAGE)}:{node.lineno}")
    assert hits == ["trajopt/status.py:" + str(_line_of_definition())], hits


def _line_of_definition() -> int:
    src = (PACKAGE / "trajopt" / "status.py").read_text().splitlines()
    return next(i for i, line in enumerate(src, start=1) if line.startswith("VALIDATION_FAILED ="))


def test_store_queries_answer_the_status_report(campaign):
    _, store = campaign
    with Store.open(store) as st:
        rows = st.status_by_config()
        assert [r[0] for r in rows] == ["uniform-2", "variable-2", "heavy-2"]
        assert [(r[3], r[4], r[5], r[6]) for r in rows] == [(2, 2, 2, 0)] * 3
        assert st.failed_tasks(limit=5) == [] and st.failures_by_status() == []
        assert st.outcomes() == {(c, t): True for c in ("uniform-2", "variable-2", "heavy-2") for t in (0, 1)}
    assert len(load_starts(store)) == 6


def test_a_spec_with_designs_feeds_the_variable_lengths_statistics(campaign):
    """The variable-lengths report passes the whole results table (explicit designs included) to the paired tests."""
    from tailmorph import stats

    _, store = campaign
    results, effort = load(store), load_effort(store)
    assert set(results["lengths_mode"]) == {"uniform", "variable", "explicit"}
    paired = stats.paired_variable_vs_uniform(results, effort=effort)
    assert set(paired["n_links"]) == {2}
    stats.plot_paired(results, "cost", 2)
    plt.close("all")
