"""The findings in sentences: what a reader of a paper or a README wants before the tables.

:func:`summary_lines` writes one sentence per question from the tables of a
:class:`~tailmorph.stats.findings.Findings` — nothing is computed here that the
tables do not hold, so every number in a sentence is in a table below it:

1. how many results were kept (converged and validated);
2. equal links against one link: the % change of the mean tracking error with its
   95 % CI (``effect_sizes``, bootstrap over targets);
3. whether the number of equal links matters: the repeated-measures ANOVA (targets
   as subjects, with the Greenhouse–Geisser p), Friedman's test and the one-way
   ANOVA (``links_tests``), and which pairs Tukey's HSD separates (``links_tukey``);
4. optimised against equal lengths per n: the % change with its CI, the paired t and
   the Wilcoxon signed-rank p (``variable_vs_uniform``, ``effect_sizes``);
5. the optimised length pattern per n: the mean lengths (m) and the positions most
   often shortest and longest, with their Wilson CIs (``length_pattern``).

A sentence whose numbers are missing (too few targets, one mode only) is left out.
"""

from __future__ import annotations

import math

import pandas as pd

from ..schema import DF, DF_DENOM, PVAL, STATISTIC, TEST

__all__ = ["summary_lines"]


def _finite(*xs) -> bool:
    return all(x is not None and not pd.isna(x) and math.isfinite(float(x)) for x in xs)


def _p(p: float) -> str:
    return f"p = {p:.2g}"


def _change(pct: float, lo: float, hi: float) -> str:
    """``"31.5 % lower (95 % CI 29.0 to 33.6 %)"`` from a % change and its CI, % (negative: lower)."""
    word = "lower" if pct < 0 else "higher"
    if lo < 0 < hi:
        return f"{abs(pct):.1f} % {word} (95 % CI from {abs(lo):.1f} % lower to {hi:.1f} % higher)"
    a, b = sorted((abs(lo), abs(hi)))
    return f"{abs(pct):.1f} % {word} (95 % CI {a:.1f} to {b:.1f} %)"


def _kept(by_links: pd.DataFrame) -> list[str]:
    if by_links.empty:
        return []
    kept, failed = int(by_links["n_kept"].sum()), int(by_links["n_failed"].sum())
    return [f"Results kept (converged and validated): {kept} of {kept + failed}; only these enter the findings."]


def _effects(effects: pd.DataFrame, comparison: str, effect: str) -> pd.DataFrame:
    if effects.empty:
        return effects
    return effects[(effects["comparison"] == comparison) & (effects["effect"] == effect)]


def _equal_vs_one(effects: pd.DataFrame) -> list[str]:
    rows = _effects(effects, "uniform n vs 1", "pct_mean_vs_1")
    parts = [f"{int(r.n_links)} links {_change(r.estimate, r.ci_low, r.ci_high)}"
             for r in rows.itertuples() if _finite(r.estimate, r.ci_low, r.ci_high)]
    if not parts:
        return []
    return [f"Equal links against one link, mean tracking error (bootstrap over {int(rows['n'].max())} targets): "
            f"{'; '.join(parts)}."]


def _links_effect(tests: pd.DataFrame, tukey: pd.DataFrame) -> list[str]:
    if tests.empty:
        return []
    by = tests.set_index(TEST)
    parts = []
    if "anova_rm" in by.index and _finite(by.loc["anova_rm", STATISTIC]):
        r = by.loc["anova_rm"]
        gg = f", Greenhouse–Geisser {_p(r['pval_gg'])}" if _finite(r.get("pval_gg")) else ""
        parts.append(f"repeated-measures ANOVA (targets as subjects) F({int(r[DF])}, {int(r[DF_DENOM])}) = "
                     f"{r[STATISTIC]:.3g}, {_p(r[PVAL])}{gg}")
    if "friedman" in by.index and _finite(by.loc["friedman", STATISTIC]):
        r = by.loc["friedman"]
        parts.append(f"Friedman χ²({int(r[DF])}) = {r[STATISTIC]:.3g}, {_p(r[PVAL])}")
    if "anova" in by.index and _finite(by.loc["anova", STATISTIC]):
        r = by.loc["anova"]
        parts.append(f"one-way ANOVA of the raw errors F({int(r[DF])}, {int(r[DF_DENOM])}) = {r[STATISTIC]:.3g}, "
                     f"{_p(r[PVAL])}")
    lines = [f"The number of equal links: {'; '.join(parts)}."] if parts else []
    if not tukey.empty:
        pairs = lambda rows: ", ".join(f"{int(r.group1)}–{int(r.group2)}" for r in rows.itertuples()) or "none"
        lines.append(f"Tukey's HSD (simultaneous 95 %) separates the link counts {pairs(tukey[tukey['reject']])}; "
                     f"not {pairs(tukey[~tukey['reject'].astype(bool)])}.")
    return lines


def _optimised_vs_equal(paired: pd.DataFrame, effects: pd.DataFrame) -> list[str]:
    if paired.empty:
        return []
    ci = _effects(effects, "variable − uniform", "pct_change").set_index("n_links")
    lines = []
    for r in paired[paired["n_links"] > 1].itertuples():
        if not _finite(r.pct_change, r.pval) or r.n_links not in ci.index:
            continue
        lo, hi = ci.loc[r.n_links, "ci_low"], ci.loc[r.n_links, "ci_high"]
        if not _finite(lo, hi):
            continue
        wil = f"; Wilcoxon {_p(r.wilcoxon_pval)}" if _finite(r.wilcoxon_pval) else ""
        lines.append(f"Optimised against equal lengths, {int(r.n_links)} links: the mean tracking error is "
                     f"{_change(r.pct_change, lo, hi)}; paired t({int(getattr(r, DF))}) = {getattr(r, STATISTIC):.3g}, "
                     f"{_p(r.pval)}{wil}; {int(r.n_pairs)} pairs.")
    return lines


def _pattern(pattern: pd.DataFrame) -> list[str]:
    lines = []
    if pattern.empty:
        return lines
    for n, g in pattern.groupby("n_links", sort=True):
        g = g.sort_values("position")
        means = " / ".join(f"{x:.2f}" for x in g["mean_length"])
        short, long = g.loc[g["frac_shortest"].idxmax()], g.loc[g["frac_longest"].idxmax()]

        def most(row, what):
            frac, lo, hi = row[f"frac_{what}"], row[f"{what}_ci_low"], row[f"{what}_ci_high"]
            return (f"link {int(row['position'])} is the {what} on {100 * frac:.0f} % of targets "
                    f"(95 % CI {100 * lo:.0f}–{100 * hi:.0f} %)")

        tied = float(g["tied_shortest"].iloc[0]) if "tied_shortest" in g else 1.0
        shortest = (most(short, "shortest") if tied < 2 else  # many at the minimum: no one link is "the shortest"
                    f"on average {tied:.1f} of {int(n)} links share the shortest length")
        lines.append(f"Optimised lengths, {int(n)} links (base to tip, mean over {int(g['n_targets'].max())} "
                     f"targets): {means} m; {shortest}, {most(long, 'longest')}.")
    return lines


def summary_lines(findings) -> list[str]:
    """The findings in sentences (module docstring), in the order of the questions; empty where nothing is known."""
    f = findings
    return [*_kept(f.by_links), *_equal_vs_one(f.effect_sizes), *_links_effect(f.links_tests, f.links_tukey),
            *_optimised_vs_equal(f.variable_vs_uniform, f.effect_sizes), *_pattern(f.length_pattern)]
