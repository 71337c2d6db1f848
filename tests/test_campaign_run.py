"""Campaigns end to end: real IPOPT, real SQLite files, a real Dask LocalCluster, a real SIGKILL.

Everything runs the ``tiny`` preset (dt = 0.02 s, 25 intervals; uniform-1,
uniform-2, variable-2 on targets 0 and 1; starts zero + line), or smaller.
"""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from tailmorph.campaign import (
    CampaignSpec,
    Configuration,
    SpecMismatch,
    export,
    load,
    load_effort,
    load_lengths,
    load_solution,
    load_spec,
    load_starts,
    read_table,
    run_campaign,
)
from tailmorph.campaign.store import wait_for
from tailmorph.cli import app
from tailmorph.targets import default_targets
from tailmorph.trajopt.problem import Grid, Problem, SolverOptions
from tailmorph.trajopt.solve import solve
from _store_rows import stored_rows

pytestmark = pytest.mark.slow  # minutes of end-to-end runs: scheduled first (tests/conftest.py)

TINY = load_spec("tiny")


@pytest.fixture(scope="module")
def local_store(tmp_path_factory):
    path = tmp_path_factory.mktemp("local") / "tiny.sqlite"
    summary = run_campaign("tiny", path, workers=2, progress=False)
    return path, summary


def test_local_pool_stores_every_task_once(local_store):
    path, summary = local_store
    assert (summary.total, summary.ran, summary.skipped, summary.pending, summary.lost) == (6, 6, 0, 0, 0)
    assert summary.succeeded == 6 and summary.starts_solved == 12 and summary.workers == 2
    df = load(path)
    assert list(df[["config", "target"]].itertuples(index=False, name=None)) == [
        (t.config, t.target) for t in TINY.tasks()
    ]
    assert df["success"].all() and (df["status"] == "Solve_Succeeded").all()
    assert df["n_links"].tolist() == [1, 1, 2, 2, 2, 2]
    assert df["lengths_mode"].tolist() == ["uniform"] * 4 + ["variable"] * 2
    assert np.isfinite(df[["cost", "tip_speed_max", "max_total_effort", "solve_seconds"]].to_numpy()).all()
    for lengths in df["lengths"]:
        assert sum(lengths) == pytest.approx(1.5, rel=1e-9)
    # the NLP is built at most once per (worker process, configuration); later tasks find it cached
    assert df.groupby(["worker", "config"])["build_seconds"].apply(lambda s: (s > 0).sum()).le(1).all()
    assert (df["build_seconds"] > 0).sum() <= 2 * 3


def test_stored_result_equals_a_direct_solve(local_store):
    path, _ = local_store
    task = TINY.tasks()[3]  # uniform-2 on target 1
    direct = solve(TINY.problem(task))
    row = load(path).set_index(["config", "target"]).loc[(task.config, task.target)]
    assert row["cost"] == pytest.approx(direct.cost, rel=1e-10)
    assert row["best_start"] == direct.best_start
    sol = load_solution(path, task.config, task.target)
    assert sol.success and sol.target_id == 1 and sol.joint_names == direct.joint_names
    np.testing.assert_allclose(sol.q, direct.q, rtol=0, atol=1e-10)
    np.testing.assert_allclose(sol.u, direct.u, rtol=0, atol=1e-10)
    np.testing.assert_allclose(sol.target, direct.target, rtol=0, atol=0)
    assert sol.t.shape == (51,) and sol.v.shape == sol.a.shape == (51, 7)
    assert sol.problem == Problem.from_dict(TINY.problem(task).to_dict())


def test_tables_follow_the_stats_schema(local_store):
    from tailmorph.stats import describe_by_links, paired_variable_vs_uniform
    from tailmorph.stats._schema import EFFORT_COLUMNS, RESULTS_COLUMNS, check_results

    path, _ = local_store
    res, eff, st = load(path), load_effort(path), load_starts(path)
    check_results(res, "cost")
    assert set(RESULTS_COLUMNS) <= set(res.columns) and list(eff.columns) == list(EFFORT_COLUMNS)
    assert len(eff) == 2 * 1 + 4 * 2 and eff["joint"].tolist()[:2] == [1, 1]
    assert not describe_by_links(res[res.lengths_mode == "uniform"], "cost").empty
    paired = paired_variable_vs_uniform(res, eff)
    assert set(paired["metric"]) >= {"cost", "tip_speed_max", "effort"}
    assert len(st) == 12 and st.groupby(["config", "target"])["is_best"].sum().eq(1).all()
    assert set(st["kind"]) == {"zero", "line"}
    lengths = load_lengths(path)
    assert len(lengths) == 2 * 1 + 4 * 2 and lengths.groupby(["config", "target"])["length"].sum().round(9).eq(1.5).all()


@pytest.mark.parametrize("fmt", ["parquet", "csv"])
def test_export_round_trips(local_store, tmp_path, fmt):
    path, _ = local_store
    out = tmp_path / f"results.{fmt}"
    result = CliRunner().invoke(app, ["campaign", "export", "--store", str(path), "--format", fmt, "-o", str(out)])
    assert result.exit_code == 0, result.output
    back, ref = read_table(out), load(path)
    pd.testing.assert_frame_equal(back, ref, check_dtype=False, rtol=1e-15, atol=0)
    assert back["lengths"].tolist() == ref["lengths"].tolist()
    written = export(path, tmp_path / "all", fmt=fmt, table="all")
    assert sorted(p.name for p in written) == sorted(f"{t}.{fmt}" for t in ("results", "starts", "effort", "lengths"))
    pd.testing.assert_frame_equal(read_table(tmp_path / "all" / f"effort.{fmt}"), load_effort(path), check_dtype=False)


def test_rerun_skips_finished_tasks_and_status_reports(local_store):
    path, _ = local_store
    before = stored_rows(path)
    summary = run_campaign(TINY.with_(name="same spec, new name"), path, workers=1, progress=False)
    assert (summary.ran, summary.skipped, summary.pending) == (0, 6, 0)
    assert stored_rows(path) == before
    out = CliRunner().invoke(app, ["campaign", "status", "--store", str(path)])
    assert out.exit_code == 0, out.output
    assert "6/6 tasks done: 6 converged, 0 failed, 0 pending" in out.output
    assert "variable-2" in out.output


def test_only_runs_the_named_configurations_and_the_rest_stays_pending(local_store, tmp_path):
    path = tmp_path / "only.sqlite"
    res = CliRunner().invoke(app, ["campaign", "run", "tiny", "--store", str(path), "--only", "uniform-1", "--workers", "1",
                                   "--no-progress"])
    assert res.exit_code == 0, res.output
    assert "2 tasks: 0 already stored, 2 run now (2 converged, 0 failed), 0 pending" in res.output
    assert "4 more pending task(s) outside this run's selection" in res.output
    answers = ["config", "target", "status", "cost", "iterations"]
    stored = load(path)[answers]
    assert set(zip(stored.config, stored.target)) == {("uniform-1", 0), ("uniform-1", 1)}
    full = load(local_store[0])[answers]
    pd.testing.assert_frame_equal(stored, full[full.config == "uniform-1"])  # as in the run of every configuration
    # the rest, by comma-separated names, then nothing is left
    res = CliRunner().invoke(app, ["campaign", "run", "tiny", "--store", str(path), "--only", "uniform-2,variable-2",
                                   "--workers", "1", "--no-progress"])
    assert res.exit_code == 0, res.output
    assert "4 tasks: 0 already stored, 4 run now" in res.output and "outside this run's selection" not in res.output
    pd.testing.assert_frame_equal(load(path)[answers], full)


def test_only_with_an_unknown_configuration_names_those_the_spec_has(tmp_path):
    path = tmp_path / "x.sqlite"
    res = CliRunner().invoke(app, ["campaign", "run", "tiny", "--store", str(path), "--only", "uniform-3"])
    assert res.exit_code == 2
    flat = " ".join(res.output.split())
    assert "'uniform-3'" in flat and "uniform-1, uniform-2, variable-2" in flat and "--only" in flat
    assert not path.exists()  # refused before anything was created


def test_targets_run_only_those_target_ids_and_unknown_ids_are_named(local_store, tmp_path):
    path = tmp_path / "targets.sqlite"
    res = CliRunner().invoke(app, ["campaign", "run", "tiny", "--store", str(path), "--only", "uniform-1,uniform-2",
                                   "--targets", "1", "--workers", "1", "--no-progress"])
    assert res.exit_code == 0, res.output
    assert "2 tasks: 0 already stored, 2 run now (2 converged, 0 failed), 0 pending" in res.output
    answers = ["config", "target", "status", "cost", "iterations"]
    stored = load(path)[answers]
    assert set(zip(stored.config, stored.target)) == {("uniform-1", 1), ("uniform-2", 1)}
    full = load(local_store[0])[answers]
    expected = full[full.config.isin(["uniform-1", "uniform-2"]) & (full.target == 1)].reset_index(drop=True)
    pd.testing.assert_frame_equal(stored.reset_index(drop=True), expected)
    res = CliRunner().invoke(app, ["campaign", "run", "tiny", "--store", str(path), "--targets", "0,5"])
    assert res.exit_code == 2
    flat = " ".join(res.output.split())
    assert "no target 5 in spec 'tiny'" in flat and "its target ids are 0, 1" in flat and "--targets" in flat
    res = CliRunner().invoke(app, ["campaign", "run", "tiny", "--store", str(path), "--targets", "one"])
    assert res.exit_code == 2 and "target ids are integers" in " ".join(res.output.split())


def test_mismatched_spec_is_refused(local_store):
    path, _ = local_store
    other = TINY.with_(grid=Grid(0.025, 0.5))
    with pytest.raises(SpecMismatch, match=r"(?s)differs:.*grid: dt 0.02 -> 0.025.*Refusing to mix results"):
        run_campaign(other, path, progress=False)
    result = CliRunner().invoke(app, ["campaign", "run", "quick", "--store", str(path), "--no-progress"])
    assert result.exit_code == 2
    assert "Refusing to mix results" in result.output and "targets: store has 2 (0, 1), spec has 3 (0, 1, 2)" in result.output


def test_store_from_before_new_solver_options_still_resumes(local_store, tmp_path):
    # A store written before SolverOptions gained `dynamics` and `validation_mode` holds a spec
    # without them. It ran what those settings call "implicit" and "open_loop" (options.ADDED_SETTINGS),
    # not today's defaults: it resumes under a spec that names them, and today's defaults are refused.
    # (The rows are tiny's, solved with today's settings: only the stored spec is rewritten here.)
    import hashlib
    import json
    import shutil

    path = tmp_path / "old.sqlite"
    shutil.copy(local_store[0], path)
    con = sqlite3.connect(path)
    spec = json.loads(con.execute("SELECT value FROM meta WHERE key = 'spec_json'").fetchone()[0])
    flat = SolverOptions.from_dict(spec["solver"]).flat_dict()  # the flat table of the time, without the newer options
    spec["solver"] = {k: v for k, v in flat.items() if k not in ("dynamics", "validation_mode", "acceleration_scale")}
    solve_dict = {k: v for k, v in spec.items() if k not in ("name", "description")}
    old_hash = hashlib.sha256(json.dumps(solve_dict, sort_keys=True, separators=(",", ":")).encode()).hexdigest()
    with con:
        con.execute("UPDATE meta SET value = ? WHERE key = 'spec_json'", (json.dumps(spec),))
        con.execute("UPDATE meta SET value = ? WHERE key = 'spec_hash'", (old_hash,))
    con.close()
    before = stored_rows(path)
    as_stored = TINY.with_(solver=TINY.solver.with_(dynamics="implicit", validation_mode="open_loop"))
    summary = run_campaign(as_stored, path, workers=1, progress=False)
    assert (summary.ran, summary.skipped) == (0, 6)
    assert stored_rows(path) == before
    with pytest.raises(SpecMismatch, match=r"(?s)dynamics.*validation_mode|validation_mode.*dynamics"):
        run_campaign(TINY, path, progress=False)
    # A real difference in the new options is still refused.
    with pytest.raises(SpecMismatch, match="dynamics"):
        run_campaign(as_stored.with_(solver=as_stored.solver.with_(dynamics="explicit")), path, progress=False)


def test_dask_local_cluster_matches_the_local_pool(local_store, tmp_path):
    from distributed import LocalCluster

    path, _ = local_store
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        summary = run_campaign("tiny", tmp_path / "dask.sqlite", scheduler=cluster.scheduler_address, progress=False)
    assert summary.engine == "dask" and summary.workers == 2 and (summary.ran, summary.pending) == (6, 0)
    a = load(path).set_index(["config", "target"])
    b = load(tmp_path / "dask.sqlite").set_index(["config", "target"])
    assert a.index.equals(b.index)
    np.testing.assert_allclose(b["cost"], a["cost"], rtol=1e-8, atol=0)
    np.testing.assert_allclose(b["tip_speed_max"], a["tip_speed_max"], rtol=1e-6, atol=0)
    assert (a["best_start"] == b["best_start"]).all() and (a["status"] == b["status"]).all()
    assert b["worker"].nunique() == 2  # both Dask workers took tasks


def test_failed_solves_are_rows_with_their_status(tmp_path):
    spec = CampaignSpec(
        name="failing",
        configurations=(Configuration.uniform(1), Configuration.variable(2)),
        targets=tuple(default_targets([0])),
        starts=("zero", "line"),
        grid=Grid(0.02, 0.5),
        solver=SolverOptions.flat(max_iter=2),  # IPOPT stops after 2 iterations: Maximum_Iterations_Exceeded
    )
    # a raw IPOPT option of the wrong type, given in Python (TOML specs and the CLI check it first): CasADi
    # rejects it in the worker when it builds the NLP
    broken = spec.with_(name="broken", solver=SolverOptions.flat(extra=(("mu_init", "not_a_number"),)),
                        configurations=(Configuration.uniform(1),))
    summary = run_campaign(spec, tmp_path / "f.sqlite", workers=2, progress=False)
    assert (summary.ran, summary.failed, summary.succeeded, summary.pending) == (2, 2, 0, 0)
    df = load(tmp_path / "f.sqlite")
    assert len(df) == 2 and not df["success"].any()
    assert (df["status"] == "Maximum_Iterations_Exceeded").all()
    assert df["cost"].isna().all() and df["best_start"].isna().all() and (df["n_converged"] == 0).all()
    starts = load_starts(tmp_path / "f.sqlite")
    assert len(starts) == 4 and (starts["status"] == "Maximum_Iterations_Exceeded").all() and (starts["iterations"] == 2).all()
    assert load_effort(tmp_path / "f.sqlite").empty
    sol = load_solution(tmp_path / "f.sqlite", "variable-2", 0)
    assert not sol.success and sol.q is None and sol.t.shape == (51,)

    # an exception inside the worker (CasADi rejects the IPOPT option) is a row too
    summary = run_campaign(broken, tmp_path / "b.sqlite", workers=1, progress=False)
    assert (summary.ran, summary.failed) == (1, 1)
    row = load(tmp_path / "b.sqlite").iloc[0]
    assert row["status"].startswith("Error: RuntimeError") and "type mismatch" in row["status"]
    assert "Traceback" in load_solution(tmp_path / "b.sqlite", "uniform-1", 0).error
    out = CliRunner().invoke(app, ["campaign", "status", "--store", str(tmp_path / "b.sqlite")])
    assert "failed tasks (1)" in out.output and "type mismatch" in out.output


def _alive_in_group(pgid: int) -> list[str]:
    out = subprocess.run(["ps", "-o", "pid=,stat=", "-g", str(pgid)], capture_output=True, text=True).stdout
    return [line for line in out.splitlines() if line.split() and not line.split()[1].startswith("Z")]


def test_sigkill_then_resume(local_store, tmp_path):
    path = tmp_path / "killed.sqlite"
    exe = Path(sys.executable).with_name("tailmorph")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "tailmorph"]
    proc = subprocess.Popen(
        cmd + ["campaign", "run", "tiny", "--store", str(path), "--workers", "1", "--no-progress"],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True,
    )
    try:
        wait_for(path, 1, timeout=90)
        os.kill(proc.pid, signal.SIGKILL)  # the client only, mid-campaign
        proc.wait(timeout=10)
        assert proc.returncode == -signal.SIGKILL
        # its pool workers notice the dead client and exit (the watchdog), instead of idling forever
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline and _alive_in_group(proc.pid):
            time.sleep(0.2)
        assert not _alive_in_group(proc.pid)
    finally:
        try:
            os.killpg(proc.pid, signal.SIGKILL)  # safety net: this test's own session only
        except (ProcessLookupError, PermissionError):
            pass
    con = sqlite3.connect(path)
    assert con.execute("PRAGMA integrity_check").fetchone() == ("ok",)
    con.close()
    before = stored_rows(path)
    assert 1 <= len(before) < 6, "the kill should land part way"

    summary = run_campaign("tiny", path, workers=2, progress=False)
    assert summary.skipped == len(before) and summary.ran == 6 - len(before) and summary.pending == 0
    after = stored_rows(path)
    assert sorted(after) == sorted((t.config, t.target) for t in TINY.tasks())
    for key, rows in before.items():
        assert after[key] == rows  # finished results are untouched, bytes included
    con = sqlite3.connect(path)
    (dupes,) = con.execute("SELECT COUNT(*) FROM (SELECT config, target FROM tasks GROUP BY 1, 2 HAVING COUNT(*) > 1)").fetchone()
    per_task = con.execute("SELECT COUNT(*) FROM starts GROUP BY config, target").fetchall()
    n_traj = con.execute("SELECT COUNT(*) FROM trajectories").fetchone()[0]
    con.close()
    assert dupes == 0 and [n for (n,) in per_task] == [2] * 6 and n_traj == 6
    ref = load(local_store[0]).set_index(["config", "target"])["cost"]
    np.testing.assert_allclose(load(path).set_index(["config", "target"])["cost"], ref, rtol=1e-8)


def test_violation_rules():
    from tailmorph.campaign.repair import _violations

    body = "{}"
    df = pd.DataFrame(
        [
            ("uniform-1", 0, 1, "uniform", True, 1.0, body),
            ("uniform-2", 0, 2, "uniform", True, 1.5, body),  # worse than n = 1: violation
            ("variable-2", 0, 2, "variable", True, 1.4, body),  # better than uniform-2, compared with it only
            ("uniform-1", 1, 1, "uniform", True, 1.0, body),
            ("uniform-2", 1, 2, "uniform", False, float("nan"), body),  # failed where n = 1 converged
            ("variable-2", 1, 2, "variable", True, 1.00005, body),  # within rtol of nothing: its source failed
            ("mine-2", 0, 2, "explicit", True, 9.0, body),  # unequal fixed lengths: never paired
            ("other-body-2", 0, 2, "uniform", True, 9.0, '{"torso_mass": 4}'),  # no n = 1 of its body
        ],
        columns=["config", "target", "n_links", "kind", "success", "cost", "body"],
    )
    found = {(v.target, v.source, v.config) for v in _violations(df, rtol=1e-4, atol=1e-8)}
    assert found == {(0, "uniform-1", "uniform-2"), (1, "uniform-1", "uniform-2")}


def test_repair_replaces_a_failed_larger_chain_by_a_continuation_solve(local_store, tmp_path):
    import shutil

    from tailmorph.campaign import find_violations

    path = tmp_path / "repair.sqlite"
    shutil.copy(local_store[0], path)
    assert find_violations(path) == []
    # Make uniform-2, target 0 a failed solve (as when every start of a larger chain fails).
    con = sqlite3.connect(path)
    with con:
        con.execute("UPDATE tasks SET success = 0, status = 'Maximum_Iterations_Exceeded', cost = NULL "
                    "WHERE config = 'uniform-2' AND target = 0")
    con.close()
    (v,) = find_violations(path)
    assert (v.target, v.source, v.config, v.cost) == (0, "uniform-1", "uniform-2", None)
    n_starts_before = len(load_starts(path).query("config == 'uniform-2' and target == 0"))
    from tailmorph.campaign.load import load_provenance
    from tailmorph.provenance import code_provenance

    # A large stored peak (as of a first solve that needed more memory than the repair's): the larger one is kept.
    con = sqlite3.connect(path)
    with con:
        con.execute("UPDATE tasks SET peak_memory_mb = 1e7, code_json = NULL WHERE config = 'uniform-2' AND target = 0")
    con.close()

    result = CliRunner().invoke(app, ["campaign", "repair", "--store", str(path), "--no-progress"])
    assert result.exit_code == 0, result.output
    assert "1 of 1 results replaced by a lower continuation optimum; 1 of 1 violations resolved" in result.output
    who = load_provenance(path).set_index(["config", "target"]).loc[("uniform-2", 0)]
    assert who["code"] == code_provenance()  # the repair records the code that solved the replacement
    assert who["peak_memory_mb"] == 1e7
    df = load(path).set_index(["config", "target"])
    row = df.loc[("uniform-2", 0)]
    assert bool(row["success"]) and row["best_start"] == "continuation(uniform-1)"
    assert row["cost"] <= df.loc[("uniform-1", 0), "cost"] * (1 + 1e-4) + 1e-8
    starts = load_starts(path).query("config == 'uniform-2' and target == 0")
    assert len(starts) == n_starts_before + 1 and starts["kind"].iloc[-1] == "continuation(uniform-1)"
    assert starts["is_best"].iloc[-1] and starts["is_best"].sum() == 1
    sol = load_solution(path, "uniform-2", 0)
    assert sol.cost == pytest.approx(row["cost"]) and sol.q.shape[1] == 7
    # Nothing left to repair; a second pass changes nothing.
    assert find_violations(path) == []
    again = CliRunner().invoke(app, ["campaign", "repair", "--store", str(path), "--no-progress"])
    assert "nothing to repair" in again.output


def test_repair_says_when_a_lower_result_still_breaks_the_rule(local_store, tmp_path):
    """A continuation optimum below the stored result but above the source's is replaced, not resolved."""
    import shutil

    from tailmorph.campaign import repair_monotonicity

    path = tmp_path / "unresolved.sqlite"
    shutil.copy(local_store[0], path)
    df = load(path).set_index(["config", "target"])
    true_two = float(df.loc[("uniform-2", 0), "cost"])
    # The source claims an optimum no 2-link solve can reach; the stored 2-link result is made worse than its own.
    con = sqlite3.connect(path)
    with con:
        con.execute("UPDATE tasks SET cost = ? WHERE config = 'uniform-1' AND target = 0", (true_two * 1e-3,))
        con.execute("UPDATE tasks SET cost = ? WHERE config = 'uniform-2' AND target = 0", (true_two * 10,))
    con.close()
    table = repair_monotonicity(path, progress=False).set_index(["config", "target"])
    row = table.loc[("uniform-2", 0)]
    assert row["continuation_status"] == "Solve_Succeeded"
    assert row["continuation_cost"] < true_two * 10 and row["continuation_cost"] > true_two * 1e-3
    assert bool(row["replaced"]) and not bool(row["resolved"])


def test_a_killed_worker_is_replaced_and_its_task_rerun_on_fewer_workers(tmp_path):
    # The kernel's OOM killer ends a worker with SIGKILL; the pool breaks. The run must restart the pool
    # (with half the workers) and finish every task in the same run — nothing is lost or duplicated.
    path = tmp_path / "oom.sqlite"
    exe = Path(sys.executable).with_name("tailmorph")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "tailmorph"]
    proc = subprocess.Popen(
        cmd + ["campaign", "run", "tiny", "--store", str(path), "--workers", "2", "--no-progress"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
    )
    try:
        wait_for(path, 1, timeout=120)
        children = subprocess.run(["pgrep", "-P", str(proc.pid)], capture_output=True, text=True).stdout.split()
        assert children, "the pool's workers should be running"
        os.kill(int(children[0]), signal.SIGKILL)  # one worker, mid-campaign
        out, err = proc.communicate(timeout=300)
    finally:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass
    assert proc.returncode == 0, err
    assert "0 pending" in out
    rows = stored_rows(path)
    assert sorted(rows) == sorted((t.config, t.target) for t in TINY.tasks())
