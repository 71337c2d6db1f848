"""tailmorph.campaign.combine: one table from stores that solved the same problems under different time limits.

Real IPOPT and real SQLite stores of the ``tiny`` preset's uniform-1 tasks (about a second each): one store
solved with tiny's limit, one whose 1 ms limit makes every start fail (IPOPT's own Maximum_WallTime_Exceeded).
"""

from __future__ import annotations

import shutil
import sqlite3

import pandas as pd
import pytest

from tailmorph.campaign import load, load_spec, run_campaign
from tailmorph.campaign.combine import COST_RTOL, load_combined
from tailmorph.trajopt.problem import Grid

TINY = load_spec("tiny")
ANSWER = ["config", "target", "success", "status", "cost", "iterations"]


@pytest.fixture(scope="module")
def stores(tmp_path_factory):
    root = tmp_path_factory.mktemp("combine")
    solved, starved = root / "solved.sqlite", root / "starved.sqlite"
    run_campaign(TINY, solved, workers=1, progress=False, only=["uniform-1"])
    run_campaign(TINY.with_(solver=TINY.solver.with_(max_wall_time=0.001)), starved, workers=1, progress=False,
                 only=["uniform-1"])
    return solved, starved


def test_an_answer_replaces_a_failure_of_the_same_problem_under_a_shorter_time_limit(stores):
    solved, starved = stores
    failed = load(starved)
    assert not failed.success.any() and set(failed.status) == {"Maximum_WallTime_Exceeded"}
    combined = load_combined([starved, solved], names=["short", "long"])
    expected = load(solved)[ANSWER]
    pd.testing.assert_frame_equal(combined.results[ANSWER], expected)
    assert combined.results.store.tolist() == ["long", "long"]
    assert list(zip(combined.replaced.target, combined.replaced.status, combined.replaced.store,
                    combined.replaced.replaced_by)) == [(0, "Maximum_WallTime_Exceeded", "short", "long"),
                                                        (1, "Maximum_WallTime_Exceeded", "short", "long")]


def test_pending_rows_stand_only_where_no_store_has_anything(stores):
    solved, starved = stores
    combined = load_combined([solved], include_pending=True)
    assert (combined.results.config == "uniform-1").sum() == 2 and combined.replaced.empty
    pending = combined.results[combined.results.status == "pending"]
    assert sorted(set(pending.config)) == ["uniform-2", "variable-2"] and len(pending) == 4
    assert len(load_combined([solved]).results) == 2  # without include_pending: the answers only
    # the failures of the starved store stand where nothing replaces them, and are not "replaced"
    alone = load_combined([starved])
    assert set(alone.results.status) == {"Maximum_WallTime_Exceeded"} and alone.replaced.empty


def test_one_answer_in_two_stores_must_agree(stores, tmp_path):
    solved, _ = stores
    twin = tmp_path / "twin.sqlite"
    shutil.copyfile(solved, twin)
    both = load_combined([solved, twin], names=["a", "b"])
    assert both.results.store.tolist() == ["a", "a"] and both.replaced.empty
    cost = float(load(solved).cost.iloc[0])
    with sqlite3.connect(twin) as con:  # a copy whose answer differs by 10x the tolerance
        con.execute("UPDATE tasks SET cost = ? WHERE config = 'uniform-1' AND target = 0",
                    (cost * (1 + 10 * COST_RTOL),))
    with pytest.raises(ValueError, match=r"uniform-1 target 0: kept in a at cost .* and in b at .*must agree"):
        load_combined([solved, twin], names=["a", "b"])


def test_stores_of_other_problems_are_refused_naming_the_difference(stores, tmp_path):
    solved, _ = stores
    coarse = tmp_path / "coarse.sqlite"
    run_campaign(TINY.with_(grid=Grid(0.025, 0.5)), coarse, workers=1, progress=False, only=["uniform-1"],
                 targets=[0])
    with pytest.raises(ValueError, match=r"uniform-1 target 0: .*solved.sqlite and .*coarse.sqlite solved different "
                                         r"problems .*: grid\.dt"):
        load_combined([solved, coarse])
    with pytest.raises(ValueError, match="no store named"):
        load_combined([])
