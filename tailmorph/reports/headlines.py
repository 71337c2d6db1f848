"""One-sentence headlines of the reports, in words (markdown strings).

Each report notebook prints its headline in a cell tagged ``headline``; the
index quotes it (:func:`tailmorph.reports.pages.headline_of`). The numbers come
from the report's own tables, so the headline and the tables cannot disagree.
"""

from __future__ import annotations

import math

from ..schema import PVAL
from .context import MIN_FINDING_TARGETS


def _change(pct: float, lower: str = "lower", higher: str = "higher") -> str:
    return f"{abs(pct):.1f} % {lower if pct < 0 else higher}"


def links_headline(by_links, mode: str = "uniform") -> str:
    """From :func:`tailmorph.stats.findings.by_links`: the mean tracking error at the largest n against n = 1."""
    rows = by_links[by_links["lengths_mode"] == mode].sort_values("n_links") if len(by_links) else by_links
    if len(rows) < 2 or not math.isfinite(float(rows.iloc[-1]["pct_mean_vs_1"])):
        return f"Only one number of links ({mode} lengths) has results here: nothing to compare."
    last = rows.iloc[-1]
    n, pct, mean, common = int(last["n_links"]), float(last["pct_mean_vs_1"]), float(last["mean_cost"]), int(last["n_common"])
    return (f"**{n} {mode} links vs 1:** mean tracking error {_change(pct)} "
            f"({mean:.4g} rad²·s; {common} targets solved with both).")


def variable_headline(paired) -> str:
    """Optimised vs equal lengths at the largest n, from :func:`tailmorph.stats.paired_variable_vs_uniform`
    (its ``cost`` rows) or the findings' ``variable_vs_uniform`` table (tracking error only)."""
    cost = paired[paired["metric"] == "cost"] if "metric" in paired.columns else paired
    cost = cost[cost["n_pairs"] > 0].sort_values("n_links") if len(cost) else cost
    if not len(cost):
        return "No target was solved with both equal and optimised lengths: nothing to compare."
    r = cost.iloc[-1]
    n, pct, pairs, pval = int(r["n_links"]), float(r["pct_change"]), int(r["n_pairs"]), float(r[PVAL])
    p = f", paired t-test p = {pval:.3g}" if math.isfinite(pval) else ""
    return (f"**Optimised vs equal lengths, {n} links:** mean tracking error {_change(pct)} with optimised "
            f"lengths ({pairs} paired targets{p}).")


def prediction_headline(pred: dict) -> str:
    """From a ``prediction.json`` document: each specimen's tail against a uniform tail, in words."""
    lines = []
    for p in pred.get("predictions", []):
        imp, n = float(p.get("improvement_pct_mean", float("nan"))), int(p.get("pairs", 0))
        name = f"**{p['specimen']}** ({p['n_links']} links)"
        if not math.isfinite(imp):
            lines.append(f"- {name}: no target solved with both tails, nothing to compare.")
            continue
        word = "better" if imp > 0 else "worse"
        caution = (f" — only {n} paired targets (fewer than {MIN_FINDING_TARGETS}): a caution, not a finding"
                   if n < MIN_FINDING_TARGETS else "")
        lines.append(f"- {name}: its tail tracks the targets {abs(imp):.1f} % {word} than a uniform tail of the "
                     f"same length and mass (mean over {n} paired targets{caution}).")
    return "\n".join(lines) or "No specimen was predicted."
