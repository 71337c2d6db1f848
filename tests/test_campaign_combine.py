"""tailmorph.campaign.combine: one table from stores of one problem set under different time limits.

Real IPOPT and real SQLite stores of the ``tiny`` preset's uniform-1 tasks (about a second each): one store
solved with tiny's limit, and two whose 1 ms and 2 ms limits make every start fail (IPOPT's own
Maximum_WallTime_Exceeded).
"""

from __future__ import annotations

import shutil
import sqlite3

import pandas as pd
import pytest

from tailmorph.campaign import CampaignSpec, Configuration, load, load_combined, load_spec, run_campaign
from tailmorph.campaign.combine import COST_RTOL
from tailmorph.reports.long_chain_table import long_chain_table
from tailmorph.model.config import BodyPlan
from tailmorph.trajopt.problem import Grid

TINY = load_spec("tiny")
ANSWER = ["config", "target", "success", "status", "cost", "iterations"]


def _limited(seconds: float) -> CampaignSpec:
    return TINY.with_(solver=TINY.solver.with_(max_wall_time=seconds))


@pytest.fixture(scope="module")
def stores(tmp_path_factory):
    root = tmp_path_factory.mktemp("combine")
    solved, starved, starved2 = root / "solved.sqlite", root / "starved.sqlite", root / "starved2.sqlite"
    run_campaign(TINY, solved, workers=1, progress=False, only=["uniform-1"])
    for path, seconds in ((starved, 0.001), (starved2, 0.002)):
        run_campaign(_limited(seconds), path, workers=1, progress=False, only=["uniform-1"])
    return solved, starved, starved2


def test_an_answer_replaces_a_failure_of_the_same_problem_under_a_shorter_time_limit(stores):
    solved, starved, _ = stores
    failed = load(starved)
    assert not failed.success.any() and set(failed.status) == {"Maximum_WallTime_Exceeded"}
    combined = load_combined([starved, solved], names=["short", "long"])
    pd.testing.assert_frame_equal(combined.results[ANSWER], load(solved)[ANSWER])
    assert combined.results.store.tolist() == ["long", "long"] and combined.also_failed.empty
    assert combined.time_limits == {"short": 0.001, "long": TINY.solver.ipopt.max_wall_time}
    assert combined.results.time_limit.tolist() == [TINY.solver.ipopt.max_wall_time] * 2
    r = combined.replaced
    assert list(zip(r.target, r.status, r.store, r.replaced_by)) == [(0, "Maximum_WallTime_Exceeded", "short", "long"),
                                                                    (1, "Maximum_WallTime_Exceeded", "short", "long")]
    assert (r.dtypes[ANSWER] == combined.results.dtypes[ANSWER]).all()  # the same typed columns as the results
    assert combined.settings == TINY.settings.with_(solver=TINY.solver.with_(max_wall_time=0.001))  # the first store's


def test_with_no_answer_the_failure_under_the_longest_limit_stands_and_the_others_are_kept(stores):
    _, starved, starved2 = stores
    combined = load_combined([starved, starved2], names=["1 ms", "2 ms"])
    assert combined.results.store.tolist() == ["2 ms", "2 ms"] and combined.replaced.empty
    assert combined.also_failed.store.tolist() == ["1 ms", "1 ms"]
    assert set(combined.also_failed.status) == {"Maximum_WallTime_Exceeded"}


def test_pending_rows_stand_only_where_no_store_has_anything(stores, tmp_path):
    solved, starved, _ = stores
    combined = load_combined([solved], include_pending=True)
    pending = combined.results[combined.results.status == "pending"]
    assert sorted(set(pending.config)) == ["uniform-2", "variable-2"] and len(pending) == 4
    assert len(load_combined([solved]).results) == 2  # without include_pending: the answers only
    # target 1 of uniform-1 pending in one store, answered in the other (listed first): the answer stands
    partial = tmp_path / "partial.sqlite"
    run_campaign(TINY, partial, workers=1, progress=False, only=["uniform-1"], targets=[0])
    both = load_combined([partial, solved], names=["partial", "full"])
    assert list(zip(both.results.target, both.results.store)) == [(0, "partial"), (1, "full")]
    assert both.replaced.empty and both.also_failed.empty


def test_one_answer_in_two_stores_must_agree(stores, tmp_path):
    solved = stores[0]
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


def test_stores_of_other_settings_or_other_problems_are_refused_naming_the_difference(stores, tmp_path):
    solved = stores[0]
    coarse = tmp_path / "coarse.sqlite"
    run_campaign(TINY.with_(grid=Grid(0.025, 0.5)), coarse, workers=1, progress=False, only=["uniform-1"], targets=[0])
    with pytest.raises(ValueError, match=r"solved.sqlite and .*coarse.sqlite have different settings .*max_wall_time\): "
                                         r"grid.dt 0.02 against 0.025; grid.intervals 25 against 20"):
        load_combined([solved, coarse])
    # the same settings, but a configuration of the same name that is another tail: a different problem
    heavier = BodyPlan(tail_mass=2.0)
    other = CampaignSpec("other", [Configuration.explicit("uniform-1", lengths=(1.5,), body=heavier)], TINY.targets[:1],
                         settings=TINY.settings)
    renamed = tmp_path / "renamed.sqlite"
    run_campaign(other, renamed, workers=1, progress=False)
    with pytest.raises(ValueError, match=r"uniform-1 target 0: .*solved.sqlite and .*renamed.sqlite solved different "
                                         r"problems .*: design\."):
        load_combined([solved, renamed])
    with pytest.raises(ValueError, match="no store named"):
        load_combined([])


def test_the_long_chain_table_names_the_users_files_in_its_errors(tmp_path):
    junk = tmp_path / "junk.sqlite"
    junk.write_text("not a database")
    with pytest.raises(Exception, match="junk.sqlite") as err:
        long_chain_table([junk])
    assert "tmp" not in str(err.value).replace(str(tmp_path), "")  # no decompressed copy's path
    bad_xz = tmp_path / "bad.sqlite.xz"
    bad_xz.write_bytes(b"not xz")
    with pytest.raises(ValueError, match=r"bad.sqlite.xz: not a readable .xz snapshot"):
        long_chain_table([bad_xz])
    with pytest.raises(FileNotFoundError, match=r"it is a folder"):
        long_chain_table([tmp_path])


def test_findings_of_combined_stores_read_each_task_from_the_store_that_answered_it(stores):
    from typer.testing import CliRunner

    from tailmorph.cli import app
    from tailmorph.stats.findings import findings_from_store
    from tailmorph.stats.findings_combined import findings_from_stores

    solved, starved, _ = stores
    combined = findings_from_stores([starved, solved])
    alone = findings_from_store(solved)
    pd.testing.assert_frame_equal(combined.by_links, alone.by_links)  # the answers are solved's, the failures gone
    assert "starved.sqlite` (campaign `tiny`, 0.001 s per start): 0 task(s)" in combined.source
    assert "2 failure(s) of one store replaced by another's answer" in combined.source
    assert findings_from_stores([solved]).source == alone.source  # one store: findings_from_store's
    res = CliRunner().invoke(app, ["findings", "--store", str(starved), "--store", str(solved)])
    assert res.exit_code == 0, res.output
    assert "Stores combined" in res.output and "2 failure(s) of one store replaced" in res.output
