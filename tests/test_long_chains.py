"""tailmorph.reports.long_chains: optimised against equal lengths per (n, target), and the profile measures;
tools/vertebrae_table.py: the README's long-chain block is the one generated from the shipped store snapshots."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from tailmorph.reports.long_chains import by_n, optimised_vs_equal, profiles, signed_pct, to_markdown
from tailmorph.specimens.metrics import profile_metrics, rises_and_falls

from _tools import load_tool

REPO = Path(__file__).resolve().parents[1]


def _results(variable_lengths, costs, iterations=(40, 300), targets=(0,)):
    """A results frame (as campaign.load gives) of equal lengths, then ``variable_lengths`` (m), on ``targets``."""
    n = len(variable_lengths)
    rows = []
    for t in targets:
        rows.append({"config": f"uniform-{n}", "n_links": n, "lengths_mode": "uniform", "target": t, "success": True,
                     "cost": costs[0], "iterations": iterations[0], "lengths": [sum(variable_lengths) / n] * n})
        rows.append({"config": f"variable-{n}", "n_links": n, "lengths_mode": "variable", "target": t, "success": True,
                     "cost": costs[1], "iterations": iterations[1], "lengths": list(variable_lengths)})
    return pd.DataFrame(rows)


def test_rise_and_fall_is_the_specimen_measure():
    assert rises_and_falls(profile_metrics([1.0, 2.0, 3.0, 2.0, 1.0, 0.5, 0.4]))
    assert not rises_and_falls(profile_metrics([3.0, 2.0, 1.5, 1.0, 0.8, 0.5, 0.4]))  # longest first
    assert not rises_and_falls(profile_metrics([0.4, 0.5, 0.8, 1.0, 1.5, 2.0, 3.0]))  # longest last


def test_pair_change_links_at_the_bound_and_lengths():
    # Σ 1.5 m; two links at the 0.01 m bound, one 0.8 mm above it (0.0108 m: not at the bound, 0.1 mm tolerance)
    lengths = [0.30, 0.01, 0.0108, 0.50, 0.3592, 0.01, 0.31]
    pairs = optimised_vs_equal(_results(lengths, costs=(0.010, 0.008)), bound=0.01)
    assert len(pairs) == 1
    r = pairs.iloc[0]
    assert r.change_pct == pytest.approx(-20.0) and r.links_at_bound == 2
    assert r.lengths == pytest.approx(tuple(lengths)) and (r.equal_iterations, r.optimised_iterations) == (40, 300)
    # longest (0.50) 4th of 7; OLS slope of l/l1 over links 1-4 is +0.20 per link, over links 4-7 -0.31: rise and fall
    assert bool(r.rise_and_fall)
    summary = by_n(pairs).iloc[0]
    assert summary.pairs == 1 and summary.change_of_mean_pct == pytest.approx(-20.0)
    assert "| 7 | 0 | 0.010000 | 0.008000 | −20.0 % | 40 / 300 | 2 of 7 | yes | 0.300 0.010 0.011 0.500" in to_markdown(pairs)


def test_short_chains_failed_results_and_one_sided_targets_are_left_out():
    results = _results([0.2, 0.3, 0.4, 0.2, 0.2, 0.1, 0.1], costs=(0.01, 0.009), targets=(0, 1))
    failed = results.assign(success=[True, False, True, True])  # target 0's optimised tail failed: only target 1 pairs
    assert optimised_vs_equal(failed, 0.01).target.tolist() == [1]
    assert optimised_vs_equal(results.iloc[[0, 2]], 0.01).empty  # equal lengths only
    assert optimised_vs_equal(results, 0.01, min_links=8).empty
    assert profiles(results, 0.01, min_links=8).empty
    unknown = results.astype({"success": object}).assign(success=[True, None, True, None])  # an unknown outcome is not kept
    assert profiles(unknown, 0.01).empty


def test_two_configurations_of_one_kind_and_missing_lengths_are_errors():
    results = _results([0.2, 0.3, 0.4, 0.2, 0.2, 0.1, 0.1], costs=(0.01, 0.009))
    twice = pd.concat([results, results.iloc[[1]].assign(config="variable-7b")])
    with pytest.raises(ValueError, match="more than one configuration"):
        optimised_vs_equal(twice, 0.01)
    no_lengths = results.copy()
    no_lengths.at[1, "lengths"] = []
    with pytest.raises(ValueError, match="variable-7, target 0: 0 stored lengths for 7 links"):
        optimised_vs_equal(no_lengths, 0.01)


def test_signed_percent_uses_a_true_minus():
    assert signed_pct(-19.64) == "−19.6 %" and signed_pct(3.04) == "+3.0 %"
    assert signed_pct(-0.04) == "0.0 %" and signed_pct(float("nan")) == "—"


def test_readme_long_chain_block_is_generated_from_the_shipped_stores():
    tool = load_tool("vertebrae_table")
    text = (REPO / "README.md").read_text()
    assert tool.block(text, "README.md", tool.BEGIN, tool.END) == tool.generate(), (
        "README.md's long-chain block is not the generated one: run python tools/vertebrae_table.py")


def test_the_tool_rewrites_only_its_block(tmp_path):
    tool = load_tool("vertebrae_table")
    readme = tmp_path / "R.md"
    readme.write_text(f"before\n{tool.BEGIN}\nold\n{tool.END}\nafter\n")
    assert tool.main(["--readme", str(readme)]) == 0
    text = readme.read_text()
    assert text.startswith("before\n") and text.endswith("after\n") and "old" not in text
    assert tool.main(["--readme", str(readme), "--check"]) == 0


def test_the_tool_refuses_no_store():
    with pytest.raises(ValueError, match="no store named"):
        load_tool("vertebrae_table").generate([])


def test_the_long_chains_command_prints_the_readme_block_from_the_same_stores(monkeypatch):
    from typer.testing import CliRunner

    from tailmorph.cli import app

    tool = load_tool("vertebrae_table")
    monkeypatch.chdir(REPO)  # the store names as the README gives them
    res = CliRunner().invoke(app, ["long-chains", *(a for s in tool.STORES for a in ("--store", s))])
    assert res.exit_code == 0, res.output
    assert res.output.strip() == tool.block((REPO / "README.md").read_text(), "README.md", tool.BEGIN, tool.END).strip()
    missing = CliRunner().invoke(app, ["long-chains", "--store", "no/such.sqlite"])
    assert missing.exit_code == 2 and "no/such.sqlite: no such store" in missing.output
