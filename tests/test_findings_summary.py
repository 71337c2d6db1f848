"""The findings in sentences (tailmorph.stats.findings_summary): every number a sentence quotes is in a table.

Hand-made campaign tables (tests/test_findings_power.py's generator); each check reads the value from the
findings table and looks for it, formatted as the sentence formats it.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from test_findings_power import campaign
from tailmorph.stats.findings import compute_findings


def lengths_table(res: pd.DataFrame) -> pd.DataFrame:
    """Variable-length solutions whose last link is the longest and whose first is the shortest (n ≥ 2)."""
    rows = []
    for r in res[(res.lengths_mode == "variable") & res.success].itertuples():
        raw = np.arange(1, r.n_links + 1, dtype=float) + 0.01 * r.target
        for k, length in enumerate(1.5 * raw / raw.sum(), start=1):
            rows.append(dict(config=r.config, n_links=r.n_links, lengths_mode="variable", target=r.target,
                             success=True, link=k, length=length))
    return pd.DataFrame(rows)


def findings():
    res = campaign()
    return compute_findings(res, lengths=lengths_table(res))


def test_each_question_gets_its_sentence_with_the_tables_numbers():
    f = findings()
    lines = f.summary_lines()
    text = "\n".join(lines)
    kept, failed = int(f.by_links.n_kept.sum()), int(f.by_links.n_failed.sum())
    assert lines[0].startswith(f"Results kept (converged and validated): {kept} of {kept + failed}")

    es = f.effect_sizes.set_index(["comparison", "effect", "n_links"])
    r = es.loc[("uniform n vs 1", "pct_mean_vs_1", 3)]
    assert r.estimate < 0 and f"3 links {abs(r.estimate):.1f} % lower" in text
    assert f"95 % CI {min(abs(r.ci_low), abs(r.ci_high)):.1f} to {max(abs(r.ci_low), abs(r.ci_high)):.1f} %" in text

    rm = f.links_tests.set_index("test").loc["anova_rm"]
    assert f"F({int(rm.df)}, {int(rm.df_denom)}) = {rm.statistic:.3g}, p = {rm.pval:.2g}" in text
    fr = f.links_tests.set_index("test").loc["friedman"]
    assert f"Friedman χ²({int(fr.df)}) = {fr.statistic:.3g}" in text
    separated = [f"{int(t.group1)}–{int(t.group2)}" for t in f.links_tukey.itertuples() if t.reject]
    assert "Tukey's HSD" in text and all(p in text for p in separated)

    for row in f.variable_vs_uniform[f.variable_vs_uniform.n_links > 1].itertuples():
        line = next(l for l in lines if l.startswith(f"Optimised against equal lengths, {row.n_links} links"))
        assert f"{abs(row.pct_change):.1f} % {'lower' if row.pct_change < 0 else 'higher'}" in line
        assert f"paired t({int(row.df)}) = {row.statistic:.3g}, p = {row.pval:.2g}" in line
        assert f"Wilcoxon p = {row.wilcoxon_pval:.2g}" in line and f"{row.n_pairs} pairs" in line

    pat = f.length_pattern[f.length_pattern.n_links == 3].sort_values("position")
    line = next(l for l in lines if l.startswith("Optimised lengths, 3 links"))
    assert " / ".join(f"{x:.2f}" for x in pat.mean_length) + " m" in line
    assert "link 1 is the shortest on 100 % of targets" in line and "link 3 is the longest on 100 %" in line


def test_a_ci_across_zero_says_both_directions_and_missing_tables_give_no_sentence():
    from tailmorph.stats.findings_summary import _change

    assert _change(-2.0, -5.0, 1.5) == "2.0 % lower (95 % CI from 5.0 % lower to 1.5 % higher)"
    assert _change(4.0, 1.0, 7.0) == "4.0 % higher (95 % CI 1.0 to 7.0 %)"
    res = campaign()
    only_uniform = compute_findings(res[res.lengths_mode == "uniform"])
    lines = only_uniform.summary_lines()
    assert lines and not any(l.startswith("Optimised") for l in lines)
    assert only_uniform.to_markdown().split("\n\n")[0] == "**In short**"  # the sentences come first


def test_a_long_chain_with_many_links_at_the_minimum_says_how_many_share_it():
    res = campaign()
    lengths = lengths_table(res)
    three = lengths.n_links == 3
    lengths.loc[three & (lengths.link < 3), "length"] = 0.01  # links 1 and 2 at the bound on every target
    f = compute_findings(res, lengths=lengths)
    pat = f.length_pattern[f.length_pattern.n_links == 3]
    assert (pat.tied_shortest == 2.0).all()
    line = next(l for l in f.summary_lines() if l.startswith("Optimised lengths, 3 links"))
    assert "on average 2.0 of 3 links share the shortest length" in line and "is the shortest" not in line
    assert "link 3 is the longest on 100 %" in line
