"""tailmorph.stats.long_chains: optimised against equal lengths per (n, target), and the profile measures;
tools/vertebrae_table.py: the README's long-chain block is the one generated from the shipped store snapshots."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from tailmorph.stats.long_chains import by_n, optimised_vs_equal, profiles, rises_and_falls, signed_pct, to_markdown
from tailmorph.specimens.metrics import profile_metrics

from _tools import load_tool

REPO = Path(__file__).resolve().parents[1]


def _frames(variable_lengths, costs, iterations=(40, 300)):
    """results and lengths frames of one (n, target 0) pair: equal lengths, then ``variable_lengths`` (m)."""
    n = len(variable_lengths)
    results = pd.DataFrame([
        {"config": f"uniform-{n}", "n_links": n, "lengths_mode": "uniform", "target": 0, "success": True,
         "cost": costs[0], "iterations": iterations[0]},
        {"config": f"variable-{n}", "n_links": n, "lengths_mode": "variable", "target": 0, "success": True,
         "cost": costs[1], "iterations": iterations[1]}])
    rows = [{"config": f"uniform-{n}", "n_links": n, "lengths_mode": "uniform", "target": 0, "success": True,
             "link": i + 1, "length": sum(variable_lengths) / n} for i in range(n)]
    rows += [{"config": f"variable-{n}", "n_links": n, "lengths_mode": "variable", "target": 0, "success": True,
              "link": i + 1, "length": x} for i, x in enumerate(variable_lengths)]
    return results, pd.DataFrame(rows)


def test_rise_and_fall_is_the_specimen_measure():
    assert rises_and_falls(profile_metrics([1.0, 2.0, 3.0, 2.0, 1.0, 0.5, 0.4]))
    assert not rises_and_falls(profile_metrics([3.0, 2.0, 1.5, 1.0, 0.8, 0.5, 0.4]))  # longest first
    assert not rises_and_falls(profile_metrics([0.4, 0.5, 0.8, 1.0, 1.5, 2.0, 3.0]))  # longest last


def test_pair_change_minimum_count_and_lengths():
    lengths = [0.30, 0.01, 0.01, 0.50, 0.36, 0.01, 0.31]  # Σ 1.5 m; three links at the 0.01 m minimum
    results, frame = _frames(lengths, costs=(0.010, 0.008))
    pairs = optimised_vs_equal(results, frame)
    assert len(pairs) == 1
    r = pairs.iloc[0]
    assert r.change_pct == pytest.approx(-20.0) and r.links_at_minimum == 3
    assert r.lengths == pytest.approx(tuple(lengths)) and (r.equal_iterations, r.optimised_iterations) == (40, 300)
    # longest (0.50) 4th of 7; OLS slope of l/l1 over links 1-4 is +0.20 per link, over links 4-7 -0.31: rise and fall
    assert bool(r.rise_and_fall)
    summary = by_n(pairs).iloc[0]
    assert summary.pairs == 1 and summary.change_of_mean_pct == pytest.approx(-20.0)
    assert "| 7 | 0 | 0.010000 | 0.008000 | −20.0 % | 40 / 300 | 3 of 7 |" in to_markdown(pairs)


def test_short_chains_failed_results_and_unpaired_targets_are_left_out():
    results, frame = _frames([0.2, 0.3, 0.4, 0.2, 0.2, 0.1, 0.1], costs=(0.01, 0.009))
    failed = results.assign(success=[True, False])
    assert optimised_vs_equal(failed, frame.assign(success=frame.lengths_mode == "uniform")).empty
    assert optimised_vs_equal(results, frame, min_links=8).empty
    assert profiles(frame, min_links=8).empty


def test_two_configurations_of_one_kind_are_an_error():
    results, frame = _frames([0.2, 0.3, 0.4, 0.2, 0.2, 0.1, 0.1], costs=(0.01, 0.009))
    twice = pd.concat([results, results.iloc[[1]].assign(config="variable-7b")])
    with pytest.raises(ValueError, match="more than one configuration"):
        optimised_vs_equal(twice, frame)


def test_signed_percent_uses_a_true_minus():
    assert signed_pct(-19.64) == "−19.6 %" and signed_pct(3.04) == "+3.0 %"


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
