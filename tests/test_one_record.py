"""One shape of a solved task (issue 24): ``solve`` returns the frozen record, typed everywhere it travels.

Real IPOPT, real SQLite. The fixtures under ``tests/data`` were written by the code at 3a0243f
(``tests/data/make_store_3a0243f.py``): a store of a campaign still being written (schema 1, with
``tip_speed_max`` and ``max_total_effort`` columns beside ``metrics_json``; two tasks pending), the
four tables that code exported from it, and a ``tailmorph solve --refine --json`` file.
"""

from __future__ import annotations

import ast
import dataclasses
import json
import math
import shutil
import sqlite3
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from tailmorph.campaign import CampaignSpec, Configuration, load, load_effort, load_lengths, load_starts, read_table
from tailmorph.campaign import run_campaign
from tailmorph.campaign.store import Store
from tailmorph.campaign.store_schema import DUPLICATED_COLUMNS
from tailmorph.campaign.worker import _refined
from tailmorph.reports.animation import load_solution_json
from tailmorph.targets import default_targets
from tailmorph.trajopt import status
from tailmorph.trajopt.metrics import Metrics
from tailmorph.trajopt.problem import Grid, SolverOptions
from tailmorph.trajopt.record import SolutionRecord
from tailmorph.trajopt.refine import refine
from tailmorph.trajopt.solve import solve
from tailmorph.trajopt.validation import Refinement, Validation
from _store_rows import stored_rows

DATA = Path(__file__).parent / "data"
PACKAGE = Path(__file__).resolve().parents[1] / "tailmorph"
TABLES = {"results": load, "starts": load_starts, "effort": load_effort, "lengths": load_lengths}

SPEC = CampaignSpec(
    name="one-record", configurations=(Configuration.uniform(1),), targets=tuple(default_targets([0])),
    starts=("zero",), grid=Grid(0.02, 0.5), solver=SolverOptions.flat(validation_tol=1.0, momentum_tol=1.0),
)
TASK = SPEC.tasks()[0]


@pytest.fixture(scope="module")
def refined() -> SolutionRecord:
    """uniform-1 on target 0 (dt = 0.02 s, one start) with its refinement on dt = 0.01 s."""
    sol = solve(SPEC.problem(TASK))
    assert sol.success
    return sol.with_refinement(refine(sol))


def _copy(name: str, folder: Path) -> Path:
    path = folder / name
    shutil.copy(DATA / name, path)  # the shipped file is never opened
    return path


def _json(x) -> str:
    return json.dumps(x, sort_keys=True)


# ------------------------------------------------------------------ the record is frozen and typed
def test_the_result_of_solve_is_the_frozen_record(refined):
    assert isinstance(refined, SolutionRecord)
    assert isinstance(refined.metrics, Metrics) and isinstance(refined.validation, Validation)
    assert isinstance(refined.validation.refinement, Refinement) and refined.validation.refinement.dt == 0.01
    with pytest.raises(dataclasses.FrozenInstanceError):
        refined.status = "changed"  # the CLI once set ``sol.refinement = ...`` on the result
    for part in (refined.metrics, refined.validation, refined.validation.refinement):
        with pytest.raises(dataclasses.FrozenInstanceError):
            part.cost = 0.0
    with pytest.raises(ValueError, match="read-only"):
        refined.q[0, 0] = 1.0
    # the refinement is set by construction: the unrefined record is untouched
    plain = refined.with_(validation=refined.validation.with_(refinement=None))
    assert plain.validation.refinement is None and refined.validation.refinement is not None
    assert "refinement" not in plain.to_dict()["validation"] and "refinement" in refined.to_dict()["validation"]


def test_a_refinement_needs_a_validation():
    failed = solve(SPEC.problem(TASK).with_(solver=SPEC.solver.with_(max_iter=2)))
    assert not failed.success and failed.validation is None and failed.metrics is None
    with pytest.raises(ValueError, match="no validation to attach a refinement to"):
        failed.with_refinement(Refinement(0.01, "Solve_Succeeded", True, 1.0, 0.0, 1, 1.0))


def test_metrics_and_validation_stay_typed_through_the_store_and_the_json(refined, tmp_path):
    path = tmp_path / "new.sqlite"
    with Store.create_or_open(path, SPEC) as st:
        assert st.write_result(refined.with_(config=TASK.config, worker="test:0"))
    with Store.open(path) as st:
        stored = st.record(TASK.config, TASK.target)
        (task,) = st.tasks()
    from_json = SolutionRecord.from_dict(json.loads(json.dumps(refined.to_dict())))
    from_row = SolutionRecord.from_row(refined.to_row(), refined.problem)
    for back in (stored, task.record, from_json, from_row):
        assert isinstance(back.metrics, Metrics) and isinstance(back.validation, Validation)
        assert isinstance(back.validation.refinement, Refinement)
        assert back.metrics == refined.metrics and back.validation == refined.validation  # every field, by value
        assert back.validation.max_local_angle_error == refined.validation.max_local_angle_error
    # the store's table columns are the record's attributes
    row = load(path).iloc[0]
    assert row["tip_speed_max"] == refined.metrics.tip_speed_max
    assert row["max_total_effort"] == refined.metrics.max_total_effort
    assert row["refine_status"] == refined.validation.refinement.status
    assert row["refine_relative_change"] == refined.validation.refinement.relative_change
    assert row["relative_angular_momentum"] == refined.validation.relative_angular_momentum


def test_a_new_store_holds_each_value_once(refined, tmp_path):
    path = tmp_path / "new.sqlite"
    with Store.create_or_open(path, SPEC) as st:
        st.write_result(refined.with_(config=TASK.config))
    con = sqlite3.connect(path)
    try:
        columns = {r[1] for r in con.execute("PRAGMA table_info(tasks)")}
        (version,) = con.execute("SELECT value FROM meta WHERE key = 'schema_version'").fetchone()
        (metrics_json,) = con.execute("SELECT metrics_json FROM tasks").fetchone()
    finally:
        con.close()
    assert not set(DUPLICATED_COLUMNS) & columns and version == "2"
    assert json.loads(metrics_json)["tip_speed_max"] == refined.metrics.tip_speed_max  # its one place
    assert {"tip_speed_max", "max_total_effort"} <= set(load(path).columns)  # the table keeps its columns



def test_a_result_is_written_once_and_replaced_with_its_starts_kept(refined, tmp_path):
    """write_result and replace_result: the shared row/key, SET and trajectory steps (issue 24), real SQLite."""
    from tailmorph.campaign import StoreError

    path = tmp_path / "replace.sqlite"
    first = refined.with_(config=TASK.config, worker="test:0", solve_seconds=2.0)
    better = refined.with_(config=TASK.config, worker="test:1", solve_seconds=3.0)
    with Store.create_or_open(path, SPEC) as st:
        with pytest.raises(StoreError, match="no finished result to replace"):
            st.replace_result(better)  # still pending
        assert st.write_result(first)
        assert not st.write_result(better)  # a finished task keeps its result
        st.replace_result(better)
        assert st.record(TASK.config, TASK.target).worker == "test:1"
    row = load(path).iloc[0]
    assert row["worker"] == "test:1" and row["solve_seconds"] == 5.0  # the seconds of both solves add up
    con = sqlite3.connect(path)
    try:
        idx = [i for (i,) in con.execute("SELECT idx FROM starts ORDER BY idx")]
        (n_traj,) = con.execute("SELECT COUNT(*) FROM trajectories").fetchone()
    finally:
        con.close()
    assert refined.starts and idx == list(range(2 * len(refined.starts)))  # the replacement's starts come after
    assert len(load_starts(path)) == 2 * len(refined.starts)  # every start ever tried stays on record
    assert n_traj == 1  # the old trajectory gave way to the new one
    with Store.open(path) as st:
        with pytest.raises(StoreError, match="read-only"):
            st.replace_result(better)


# --------------------------------------------------------------- stores and JSON of the branch point
def test_solve_json_of_the_branch_point_reads_typed_and_writes_back_the_same(tmp_path):
    old = json.loads((DATA / "solve_3a0243f.json").read_text())
    rec = load_solution_json(DATA / "solve_3a0243f.json")
    r = rec.validation.refinement
    assert isinstance(rec.metrics, Metrics) and isinstance(r, Refinement)
    ref = old["validation"]["refinement"]
    assert (r.dt, r.status, r.cost, r.iterations) == (ref["dt"], ref["status"], ref["cost"], ref["iterations"])
    new = json.loads(json.dumps(rec.to_dict()))
    assert sorted(new) == sorted(old)
    for key in old:
        if key != "problem":  # the problem's own shape belongs to Problem.to_dict
            assert _json(new[key]) == _json(old[key]), key


def test_a_failed_refinement_stored_before_reads_as_a_refinement():
    """The worker used to store only ``status, success, cost, relative_change`` of a refinement that raised."""
    short = {"status": "Error: MemoryError: ", "success": False, "cost": None, "relative_change": None}
    v = Validation.from_dict({"max_state_error": 1.0, "max_angle_error": 1.0, "max_angular_momentum": 0.0,
                              "max_angular_momentum_simulated": 0.0, "refinement": short})
    r = v.refinement
    assert (r.status, r.success, r.iterations) == (short["status"], False, 0)
    assert math.isnan(r.cost) and math.isnan(r.relative_change) and math.isnan(r.dt)


def test_an_error_on_the_finer_grid_is_recorded_by_the_worker():
    """Explicit dynamics are not refined: ``refine`` raises, the worker keeps the answer and records why."""
    problem = SPEC.problem(TASK)
    sol = solve(problem.with_(solver=problem.solver.with_(dynamics="explicit")))
    assert sol.success
    kept = _refined(sol, 2)
    r = kept.validation.refinement
    assert r.status.startswith("Error: ValueError: ") and "not refined" in r.status and not r.success
    assert (r.dt, r.iterations) == (0.01, 0) and math.isnan(r.cost) and r.seconds >= 0
    assert kept.cost == sol.cost and kept.success


@pytest.mark.parametrize("name", ["store_3a0243f.sqlite", "store_f6e2f8f.sqlite"])
def test_a_schema_1_store_reads_its_duplicated_columns_from_metrics(name, tmp_path):
    """The columns dropped from new stores held exactly what ``metrics_json`` holds; so does the table."""
    path = _copy(name, tmp_path)
    con = sqlite3.connect(path)
    try:
        rows = con.execute("SELECT config, target, tip_speed_max, max_total_effort, metrics_json, validation_json "
                           "FROM tasks WHERE state = 'done' AND metrics_json IS NOT NULL ORDER BY position").fetchall()
    finally:
        con.close()
    table = load(path).set_index(["config", "target"])
    assert rows
    for config, target, tip, effort, mj, vj in rows:
        assert json.loads(mj)["tip_speed_max"] == tip == table.loc[(config, target), "tip_speed_max"]
        assert json.loads(mj)["max_total_effort"] == effort == table.loc[(config, target), "max_total_effort"]
        # the relative momentum the record computes is the one stored beside its inputs
        assert Validation.from_dict(json.loads(vj)).relative_angular_momentum == json.loads(vj)["relative_angular_momentum"]


def test_a_store_being_written_by_the_branch_point_code_reads_the_same_and_resumes(tmp_path):
    path = _copy("store_3a0243f.sqlite", tmp_path)
    exported = {name: read_table(DATA / "store_3a0243f" / f"{name}.parquet") for name in TABLES}
    # read: every table exactly as the code that wrote the store exported it (values and dtypes)
    for name, fn in TABLES.items():
        pd.testing.assert_frame_equal(fn(path), exported[name], check_exact=True, obj=name)
    pending = read_table(DATA / "store_3a0243f" / "results_with_pending.parquet")
    pd.testing.assert_frame_equal(load(path, include_pending=True), pending, check_exact=True)
    assert (pending["status"] == status.PENDING).sum() == 2

    # resume with this code: the two pending tasks are solved, nothing finished is touched
    before = stored_rows(path, named=True)
    with Store.open(path) as st:
        spec = st.spec()
    with pytest.warns(UserWarning, match="results of other code"):  # the provenance of the stored results differs
        summary = run_campaign(spec, path, workers=1, progress=False)
    assert (summary.ran, summary.skipped, summary.pending) == (2, 6, 0)
    after = stored_rows(path, named=True)
    assert sorted(after) == sorted((t.config, t.target) for t in spec.tasks())
    for key, rows in before.items():
        assert after[key] == rows  # bytes included
    # the store keeps its schema: the new results fill the schema-1 columns too, from their metrics
    with Store.open(path) as st:
        assert st.meta()["schema_version"] == "1"
    for key in set(after) - set(before):
        task = after[key][0]
        assert task["success"] == 1 and task["tip_speed_max"] == json.loads(task["metrics_json"])["tip_speed_max"]
        assert task["max_total_effort"] == json.loads(task["metrics_json"])["max_total_effort"]
    # and the rows read before read the same after
    results = load(path).set_index(["config", "target"])
    old = exported["results"].set_index(["config", "target"])
    pd.testing.assert_frame_equal(results.loc[old.index], old, check_exact=True)
    new = results.drop(old.index)
    assert new["success"].all() and np.isfinite(new["tip_speed_max"]).all() and new["refine_status"].isna().all()


# ------------------------------------------------------------------------ status words and imports
def _imports(path: Path) -> list[tuple[str, str, int]]:
    """(module as written, name, level) of every ``from … import name`` in ``path``, at any depth."""
    out = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            out.extend((node.module or "", a.name, node.level) for a in node.names)
    return out


STATUS_WORDS = {"CONVERGED", "ACCEPTABLE", "VALIDATION_FAILED", "ERROR_PREFIX", "PENDING"}


def test_the_status_words_are_imported_from_the_status_module():
    for folder in ("stats", "campaign", "reports"):
        for path in (PACKAGE / folder).rglob("*.py"):
            bad = [(m, n) for m, n, _ in _imports(path) if n in STATUS_WORDS and not m.endswith("status")]
            assert not bad, f"{path.relative_to(PACKAGE)} imports status words from {bad}"
    defined = {}
    for path in PACKAGE.rglob("*.py"):
        for node in ast.parse(path.read_text()).body:
            targets = node.targets if isinstance(node, ast.Assign) else []
            for t in targets:
                if isinstance(t, ast.Name) and t.id in STATUS_WORDS:
                    defined.setdefault(t.id, []).append(str(path.relative_to(PACKAGE)))
    assert defined == {w: ["trajopt/status.py"] for w in STATUS_WORDS}


def test_the_error_prefix_is_written_once():
    """An ``Error: …`` status is made from ``status.ERROR_PREFIX`` (or ``status.error_status``) everywhere."""
    hits = []
    for path in PACKAGE.rglob("*.py"):
        tree = ast.parse(path.read_text())
        docstrings = {id(n.value) for n in ast.walk(tree) if isinstance(n, ast.Expr) and isinstance(n.value, ast.Constant)}
        for node in ast.walk(tree):
            if isinstance(node, ast.Constant) and isinstance(node.value, str) and node.value.startswith("Error:") \
                    and id(node) not in docstrings:
                hits.append(f"{path.relative_to(PACKAGE)}:{node.lineno}")
    assert hits == [f"trajopt/status.py:{_line('trajopt/status.py', 'ERROR_PREFIX =')}"], hits


def _line(module: str, start: str) -> int:
    return next(i for i, l in enumerate((PACKAGE / module).read_text().splitlines(), 1) if l.startswith(start))


def test_no_import_cycle_in_trajopt():
    """The modules of ``trajopt`` import one way (solve ↔ refine once imported each other, inside a function)."""
    modules = {p.stem: p for p in (PACKAGE / "trajopt").glob("*.py")}
    graph = {}
    for m, p in modules.items():
        deps = {mod.split(".")[0] if mod else name for mod, name, level in _imports(p) if level == 1}
        graph[m] = {d for d in deps if d in modules and d != m}
    seen, done = set(), set()

    def visit(m, path):
        assert m not in seen or m in done, f"import cycle: {' → '.join(path + [m])}"
        if m in done:
            return
        seen.add(m)
        for d in sorted(graph[m]):
            visit(d, path + [m])
        done.add(m)

    for m in sorted(graph):
        visit(m, [])
    assert "refine" not in graph["solve"] and "solve" in graph["refine"]


def test_the_uniform_lengths_rule_has_one_home():
    """The repair pairs configurations by ``TailDesign.is_uniform``, the rule campaign specs label them with."""
    import re

    from tailmorph.campaign.repair import _kind
    from tailmorph.model.config import TailDesign

    problem = SPEC.problem(TASK)
    nearly = TailDesign((0.75 * (1 + 1e-12), 1.5 - 0.75 * (1 + 1e-12)))
    assert nearly.is_uniform and not TailDesign((0.9, 0.6)).is_uniform
    assert _kind(problem.with_(design=nearly)) == "uniform" == Configuration("n", nearly).lengths_mode
    assert _kind(problem.with_(design=TailDesign((0.9, 0.6)))) == "explicit"
    assert _kind(problem.with_(design=TailDesign((0.9, 0.6)), variable_lengths=True)) == "variable"
    written = [str(p.relative_to(PACKAGE)) for p in PACKAGE.rglob("*.py")
               if re.search(r"allclose\([^)]*lengths", p.read_text())]
    assert written == ["model/config.py"]
