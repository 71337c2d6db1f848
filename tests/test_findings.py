"""Findings tables (hand-made tables with known answers) and the study / sensitivity reports on tiny campaigns."""

import json
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy import stats as sps
from typer.testing import CliRunner

from tailmorph.schema import STATISTIC
from tailmorph.stats.findings import compute_findings

pytestmark = pytest.mark.slow  # minutes of end-to-end runs: scheduled first (tests/conftest.py)


def _results():
    rng = np.random.default_rng(0)
    rows = []
    targets = range(6)
    base = {t: 0.1 + 0.02 * t for t in targets}
    for mode, n, factor in [("uniform", 1, 1.0), ("uniform", 2, 0.6), ("uniform", 3, 0.5), ("variable", 2, 0.5),
                            ("variable", 3, 0.4), ("variable", 1, 1.0)]:
        for t in targets:
            ok = not (mode == "variable" and n == 3 and t == 5)  # one failed variable-3 solve
            rows.append(dict(config=f"{mode}-{n}", n_links=n, lengths_mode=mode, target=t, success=ok,
                             status="Solve_Succeeded" if ok else "Maximum_WallTime_Exceeded",
                             cost=base[t] * factor * (1 + 0.05 * rng.standard_normal()) if ok else np.nan,
                             tip_speed_max=2.0 + n, activity_total_effort=0.1 * n,
                             max_local_angle_error=1e-5, relative_angular_momentum=1e-4, max_angle_error=1e-3,
                             open_loop_cost=np.nan, refine_relative_change=np.nan))
    return pd.DataFrame(rows)


def test_by_links_percentages_are_against_one_link_of_the_same_mode():
    res = _results()
    f = compute_findings(res)
    by = f.by_links.set_index(["lengths_mode", "n_links"])
    u1 = res[(res.config == "uniform-1")].cost.mean()
    u3 = res[(res.config == "uniform-3")].cost.mean()
    assert by.loc[("uniform", 3), "pct_mean_vs_1"] == pytest.approx(100 * (u3 - u1) / u1)
    assert by.loc[("variable", 3), "n_kept"] == 5 and by.loc[("variable", 3), "n_failed"] == 1
    assert by.loc[("uniform", 2), "effort_limit_active"] == pytest.approx(0.2)


def test_variable_vs_uniform_is_scipy_paired_t_and_names_the_dropped_target():
    res = _results()
    vu = compute_findings(res).variable_vs_uniform.set_index("n_links")
    u = res[res.config == "uniform-3"].set_index("target").cost
    v = res[res.config == "variable-3"].set_index("target").cost.dropna()
    ref = sps.ttest_rel(v, u.loc[v.index])
    assert vu.loc[3, STATISTIC] == pytest.approx(ref.statistic) and vu.loc[3, "pval"] == pytest.approx(ref.pvalue)
    assert vu.loc[3, "df"] == 4 and vu.loc[3, "n_pairs"] == 5 and vu.loc[3, "n_excluded"] == 1
    assert vu.loc[3, "dropped_because"] == "variable Maximum_WallTime_Exceeded ×1"
    assert vu.loc[2, "dropped_because"] == "none"
    # a variable row not stored at all (a task still pending): said so, not "nan"
    missing = res[~((res.config == "variable-2") & (res.target == 0))]
    vu2 = compute_findings(missing).variable_vs_uniform.set_index("n_links")
    assert vu2.loc[2, "dropped_because"] == "variable not stored (pending) ×1" and vu2.loc[2, "n_pairs"] == 5


def test_length_pattern_counts_shortest_and_longest():
    rows = []
    for t, ls in enumerate([(0.6, 0.5, 0.4), (0.5, 0.6, 0.4), (0.6, 0.4, 0.5), (0.7, 0.5, 0.3)]):
        for link, l in enumerate(ls, start=1):
            rows.append(dict(config="variable-3", n_links=3, lengths_mode="variable", target=t, success=True, link=link, length=l))
    lengths = pd.DataFrame(rows)
    res = _results()
    lp = compute_findings(res, lengths=lengths).length_pattern.set_index("position")
    assert lp.loc[3, "frac_shortest"] == pytest.approx(0.75) and lp.loc[2, "frac_shortest"] == pytest.approx(0.25)
    assert lp.loc[1, "frac_longest"] == pytest.approx(0.75) and lp.loc[2, "frac_longest"] == pytest.approx(0.25)
    assert lp.loc[1, "mean_length"] == pytest.approx(0.6)


def test_tied_lengths_share_shortest_and_longest():
    # Two links at the 0.2 m bound (round-off apart) tie for shortest; each gets half of that target.
    rows = [dict(config="variable-3", n_links=3, lengths_mode="variable", target=0, success=True, link=k, length=l)
            for k, l in ((1, 1.1), (2, 0.2 + 3e-6), (3, 0.2))]
    lp = compute_findings(_results(), lengths=pd.DataFrame(rows)).length_pattern.set_index("position")
    assert lp.loc[2, "frac_shortest"] == pytest.approx(0.5) and lp.loc[3, "frac_shortest"] == pytest.approx(0.5)
    assert lp.loc[1, "frac_longest"] == pytest.approx(1.0)


def test_percent_change_uses_the_targets_kept_at_both_n():
    # A hard target (high cost) failed at n = 3: the gain must not be inflated by leaving it out of one mean only.
    res = _results()
    hard = res.target == 5
    res.loc[hard & (res.config == "uniform-3"), ["success", "cost"]] = [False, np.nan]
    res.loc[hard, "cost"] = res.loc[hard, "cost"] * 10
    by = compute_findings(res).by_links.set_index(["lengths_mode", "n_links"])
    u1 = res[(res.config == "uniform-1") & (res.target < 5)].cost.mean()
    u3 = res[(res.config == "uniform-3") & (res.target < 5)].cost.mean()
    assert by.loc[("uniform", 3), "n_common"] == 5
    assert by.loc[("uniform", 3), "pct_mean_vs_1"] == pytest.approx(100 * (u3 - u1) / u1)


def test_robustness_names_the_variants_where_a_finding_fails():
    from tailmorph.stats.sensitivity import robustness

    table = pd.DataFrame({"variant": ["base", "E25", "gentle"], "gain_links_pct": [-40.0, -35.0, -50.0],
                          "gain_variable_pct": [-5.0, -4.0, 2.0], "pval": [0.01, 0.2, 0.5],
                          "shortest_link": [3, 3, 2], "longest_link": [1, 1, 1]})
    rob = robustness(table).set_index("finding")
    assert rob.iloc[0]["verdict"] == "robust" and rob.iloc[0]["holds_in"] == 3
    assert rob.loc["optimised lengths track better than equal ones (mean change < 0)", "verdict"] == "depends on: gentle"
    assert rob.loc["… and significantly (paired t, p < 0.05)", "verdict"] == "depends on: E25, gentle"
    assert rob.loc["link 3 is the one most often shortest", "holds_in"] == 2
    assert rob.loc["link 1 is the one most often longest", "verdict"] == "robust"


def test_effort_shares_sum_to_one_per_chain():
    rows = [dict(config="uniform-2", n_links=2, lengths_mode="uniform", target=t, joint=j, effort=e)
            for t in range(3) for j, e in ((1, 3.0 + t), (2, 1.0))]
    eff = compute_findings(_results(), effort=pd.DataFrame(rows)).effort_by_joint
    assert eff["mean_share"].sum() == pytest.approx(1.0)
    assert eff.loc[eff.joint == 2, "mean_effort"].item() == pytest.approx(1.0)


def test_to_frame_is_long_and_keeps_every_section():
    f = compute_findings(_results())
    long = f.to_frame()
    assert {"section", "quantity", "value"} <= set(long.columns)
    # no lengths, no effort, no code given: those sections are empty and left out of the long table
    assert set(long.section) == {"by_links", "links_tests", "links_tukey", "variable_vs_uniform", "effect_sizes",
                                 "validation"}


TINY_SENSITIVITY = """
name = "tinysens"
[base]
starts = ["zero"]
configurations = { uniform = [1, 2], variable = [2] }
targets = { ids = [0, 1] }
grid = { dt = 0.02, duration = 0.5 }
solver = { validation_tol = 1.0, momentum_tol = 1.0 }   # coarse test grid: machinery, not results
[[variants]]
name = "base"
[[variants]]
name = "E25"
factor = "total effort E"
limits = { total_effort = 25.0 }
[[variants]]
name = "gentle"
factor = "target aggressiveness"
target_scale = 0.5
[[variants]]
name = "no-collision"
factor = "collision spheres"
collision = { enabled = false }
"""


@pytest.fixture(scope="module")
def tiny_sensitivity(tmp_path_factory):
    from tailmorph.stats.sensitivity import load_sensitivity, run_sensitivity

    tmp_path = tmp_path_factory.mktemp("sensitivity")
    path = tmp_path / "s.toml"
    path.write_text(TINY_SENSITIVITY)
    study = load_sensitivity(path)
    return path, study, run_sensitivity(study, tmp_path / "sens", workers=1, progress=False)


def test_sensitivity_runs_each_variant_into_its_own_store_and_compares(tiny_sensitivity):
    from tailmorph.campaign import load
    from tailmorph.stats.sensitivity import compare_variants, robustness

    path, study, stores = tiny_sensitivity
    specs = study.specs()
    assert specs["E25"].limits.total_effort == 25.0 and specs["base"].limits.total_effort == 50.0
    assert specs["gentle"].targets[0].a[0][1] == pytest.approx(0.5 * specs["base"].targets[0].a[0][1])
    assert specs["no-collision"].collision.enabled is False
    assert sorted(p.name for p in stores.values()) == ["E25.sqlite", "base.sqlite", "gentle.sqlite", "no-collision.sqlite"]
    # The gentler targets cost less to track than the default ones (same starts, same chain).
    base, gentle = load(stores["base"]), load(stores["gentle"])
    assert (gentle.cost.to_numpy() < base.cost.to_numpy()).all()
    table = compare_variants(stores, study)
    assert list(table.variant) == ["base", "E25", "gentle", "no-collision"] and table["complete"].all()
    rob = robustness(table)
    assert set(rob.columns) == {"finding", "holds_in", "of", "verdict"} and (rob["of"] == 4).all()


def test_bad_sensitivity_files_name_the_variant(tmp_path):
    from tailmorph.stats.sensitivity import load_sensitivity
    from tailmorph.campaign.spec import SpecError

    path = tmp_path / "bad.toml"
    path.write_text(TINY_SENSITIVITY.replace('target_scale = 0.5', 'target_scale = -1.0'))
    with pytest.raises(SpecError, match=r"#3 \('gentle'\): target_scale must be a number > 0"):
        load_sensitivity(path)
    path.write_text(TINY_SENSITIVITY.replace('target_scale = 0.5', 'target_scale = "x"'))
    with pytest.raises(SpecError, match="target_scale"):
        load_sensitivity(path)
    path.write_text(TINY_SENSITIVITY.replace('collision = { enabled = false }', 'collision = { enabled = "false" }'))
    with pytest.raises(SpecError, match="collision.enabled"):
        load_sensitivity(path)
    path.write_text(TINY_SENSITIVITY.replace('limits = { total_effort = 25.0 }', 'limit = { total_effort = 25.0 }'))
    with pytest.raises(SpecError, match=r"#2 \('E25'\): unknown key"):
        load_sensitivity(path)


def test_shipped_sensitivity_study_builds():
    from tailmorph.stats.sensitivity import load_sensitivity

    s = load_sensitivity("sensitivity")
    specs = s.specs()
    assert specs["R-unlimited"].limits.torque_rate >= 1e5 and specs["trial-0.7s"].grid.intervals == 175
    assert specs["all-starts"].starts == ("zero", "feasible", "line", "random1", "random2", "random3")


def test_findings_cli_prints_and_writes_csv(tmp_path):
    from tailmorph.campaign import run_campaign
    from tailmorph.campaign.spec import load_spec
    from tailmorph.cli import app

    store = tmp_path / "tiny.sqlite"
    run_campaign(load_spec("tiny"), store, workers=1, progress=False)
    out, md = tmp_path / "f.csv", tmp_path / "f.md"
    res = CliRunner().invoke(app, ["findings", "--store", str(store), "--csv", str(out), "--markdown", str(md)])
    assert res.exit_code == 0, res.output
    assert "Variable vs uniform lengths" in res.output and "Optimised link lengths" in res.output
    long = pd.read_csv(out)
    text = md.read_text()
    assert "Acceptance criterion" in text and "| lengths_mode | n_links |" in text
    assert {"by_links", "links_tests", "links_tukey", "variable_vs_uniform", "effect_sizes", "length_pattern",
            "effort_by_joint", "validation", "provenance"} == set(long.section)
    assert "Code that solved these results" in res.output and "tiny.sqlite" in text
    missing = CliRunner().invoke(app, ["findings", "--store", str(tmp_path / "nope.sqlite")])
    assert missing.exit_code != 0 and "nope.sqlite" in missing.output


def test_study_and_sensitivity_notebooks_execute(tiny_sensitivity, tmp_path):
    from tailmorph.campaign import run_campaign
    from tailmorph.campaign.spec import load_spec
    from tailmorph.reports.runner import has_study_design, run_reports

    path, study, stores = tiny_sensitivity
    store = tmp_path / "tiny.sqlite"
    run_campaign(load_spec("tiny"), store, workers=1, progress=False)
    assert has_study_design(store)
    # long_chain_links = 2: section 3b (long chains) runs on the tiny store's 2-link variable tails, combined with
    # a copy of the store (long_chain_stores: the same answers twice, which must agree)
    twin = tmp_path / "twin.sqlite"
    shutil.copyfile(store, twin)
    runs = run_reports(store, [], tmp_path / "out", preset="tiny", notebooks=("study", "sensitivity"),
                       extra_parameters={"sens_dir": str(next(iter(stores.values())).parent), "study": str(path),
                                         "long_chain_links": 2, "long_chain_stores": [str(twin)]},
                       progress=False)
    assert all(r.ok for r in runs), [r.error for r in runs]
    assert (tmp_path / "out" / "study_by_links.png").exists() and (tmp_path / "out" / "sensitivity_gains.png").exists()
    assert "findings" in (tmp_path / "out" / "study.html").read_text().lower()
    assert (tmp_path / "out" / "study_long_chains.png").exists()
    html = (tmp_path / "out" / "study.html").read_text()
    assert "rise_and_fall" in html and "links_at_bound" in html
    assert f"Combined with {twin}: 0 failed task(s)" in html
    # uniform-2 and variable-2 on the same targets: the target-by-target table of section 3b is there when both were kept
    from tailmorph.campaign import load

    kept = load(store).query("success and n_links == 2").groupby("target").lengths_mode.nunique()
    assert ("change_of_mean_pct" in html) == bool((kept == 2).any())


def test_ctrl_c_stops_the_whole_sensitivity_study_and_names_the_store(tmp_path):
    """A real SIGINT to this process part way through the first variant: the study stops there (it used to go on
    to the next variant), the error names that variant's store, its stored results are kept, no later variant ran."""
    import os
    import signal
    import threading

    from tailmorph.campaign.interrupt import CampaignInterrupted, stored_of
    from tailmorph.stats.sensitivity import load_sensitivity, run_sensitivity

    path = tmp_path / "s.toml"
    path.write_text(TINY_SENSITIVITY.replace("targets = { ids = [0, 1] }", "targets = { count = 40 }")
                    .replace("dt = 0.02", "dt = 0.01"))  # 120 tasks: minutes, so the signal lands part way
    study = load_sensitivity(path)
    # Python's own Ctrl-C handler, as in a terminal: a pytest-xdist worker process ignores SIGINT
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(20.0, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    try:
        with pytest.raises(CampaignInterrupted) as info:
            run_sensitivity(study, tmp_path / "sens", workers=1, progress=False)
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    first = study.store_path(tmp_path / "sens", "base")
    assert info.value.store == first and info.value.total == 120 and info.value.done < 120
    assert stored_of(first, study.specs()["base"]) == (info.value.done, 120)  # what the message says is stored is
    assert not study.store_path(tmp_path / "sens", "E25").exists()
