"""The study's findings from one campaign, as tables (``docs/model.md``, "Findings").

:func:`compute_findings` turns the tidy tables of a store
(:func:`~tailmorph.campaign.load.load`, ``load_effort``, ``load_lengths``) into
a :class:`Findings` with one DataFrame per question:

``by_links``
    per (lengths_mode, n): targets kept / failed, mean and median tracking
    error (rad²·s) and their % change against n = 1 of the same mode, mean max
    tip speed (m/s), mean fraction of collocation points where the total-effort
    limit is active.
``links_tests``, ``links_tukey``
    the one-way ANOVA of the tracking error on the number of equal links (F,
    both df, p) with the repeated-measures ANOVA and Friedman's test beside it,
    and Tukey's pairwise comparisons (:mod:`.findings_tests`).
``variable_vs_uniform``
    per n: paired t-test of the tracking error, variable − uniform lengths
    (mean % change, ``statistic`` (t), ``df``, ``pval``, pairs), the Wilcoxon
    signed-rank test on the same pairs, and why targets were dropped.
``effect_sizes``
    per (comparison, effect): estimate and 95 % CI, and how the CI was made
    (``ci_method``: closed form or a seeded bootstrap; :mod:`.intervals`).
``length_pattern``
    per (n, link position) of the variable-length solutions: mean and SD of the
    optimised length (m), the fraction of targets where this link is the
    shortest and where it is the longest, each with its Wilson 95 % CI.
``effort_by_joint``
    per (lengths_mode, n, joint): mean per-joint effort (N²·m²·s) and its mean
    share of the chain's total effort.
``validation``
    per configuration: results kept, the acceptance figures (per-interval angle
    gap, relative angular momentum), the torso drift the tail motion implies
    (rad), the sensitivity figures (open-loop gap,
    open-loop tracking error ÷ tracking error), and the mesh-refinement change
    where it was computed.

Only successful solves (``success == True``: converged and validated) enter a
finding; every table says how many were left out. ``provenance`` counts the
rows the tables use per code that solved them (:mod:`tailmorph.provenance`),
and ``source`` says where the rows came from (a store, or a shipped reference
table and how it was made).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from ..provenance import describe
from ..reference import CODE_COLUMNS
from ..schema import DF, PVAL, STATISTIC
from ._schema import LENGTHS_MODES, pct_change
from .findings_tests import effect_sizes, links_tests, links_tukey
from .intervals import WILSON, wilson_interval
from .paired import WILCOXON_PVAL, WILCOXON_STATISTIC, paired_variable_vs_uniform

SECTIONS = ("by_links", "links_tests", "links_tukey", "variable_vs_uniform", "effect_sizes", "length_pattern",
            "effort_by_joint", "validation")
TITLES = {
    "by_links": "Tracking error by number of links (change against n = 1 of the same mode)",
    "links_tests": "Effect of the number of equal links on the tracking error (one-way ANOVA; repeated measures and "
                   "Friedman with targets as subjects)",
    "links_tukey": "Equal links, pairwise (Tukey HSD, group2 − group1, rad²·s, simultaneous 95 % CI)",
    "variable_vs_uniform": "Variable vs uniform lengths (paired t-test on the tracking error, variable − uniform; "
                           "Wilcoxon signed-rank on the same pairs)",
    "effect_sizes": "Effect sizes with 95 % confidence intervals (ci_method says how each was made)",
    "length_pattern": f"Optimised link lengths (variable mode), base = position 1 ({WILSON} 95 % CI of each fraction)",
    "effort_by_joint": "Per-joint effort",
    "validation": "Validation (acceptance: per-interval gap, relative momentum; sensitivity: open loop)",
}


def markdown_table(df: pd.DataFrame, float_format: str = "{:.4g}") -> str:
    """A DataFrame as a GitHub markdown table (floats by ``float_format``, NaN as an empty cell)."""
    def cell(x) -> str:
        if x is pd.NA:
            return ""
        if isinstance(x, float):
            return "" if np.isnan(x) else float_format.format(x)
        return str(x)

    head = "| " + " | ".join(map(str, df.columns)) + " |"
    rule = "|" + "---|" * len(df.columns)
    rows = ["| " + " | ".join(cell(x) for x in row) + " |" for row in df.itertuples(index=False)]
    return "\n".join([head, rule, *rows])


@dataclass(frozen=True)
class Findings:
    """The findings tables (see the module docstring); ``to_frame()`` stacks them long.

    ``provenance`` — one row per code that solved the rows used (``code_version, code_commit,
    code_sources, n_rows, n_kept``); ``source`` — where the rows came from, one paragraph.
    """

    by_links: pd.DataFrame
    variable_vs_uniform: pd.DataFrame
    length_pattern: pd.DataFrame
    effort_by_joint: pd.DataFrame
    validation: pd.DataFrame
    criterion: str = ""
    links_tests: pd.DataFrame = field(default_factory=pd.DataFrame)
    links_tukey: pd.DataFrame = field(default_factory=pd.DataFrame)
    effect_sizes: pd.DataFrame = field(default_factory=pd.DataFrame)
    provenance: pd.DataFrame = field(default_factory=pd.DataFrame)
    source: str = ""

    def tables(self) -> dict[str, pd.DataFrame]:
        return {name: getattr(self, name) for name in SECTIONS}

    def to_frame(self) -> pd.DataFrame:
        """Long tidy table: ``section``, the section's key columns, ``quantity``, ``value`` (``provenance`` last)."""
        parts = []
        key_columns = ("config", "lengths_mode", "comparison", "n_links", "group1", "group2", "test", "effect",
                       "position", "joint", *CODE_COLUMNS.values())
        for name, df in {**self.tables(), "provenance": self.provenance}.items():
            if not len(df.columns):
                continue
            keys = [c for c in key_columns if c in df.columns]
            long = df.melt(id_vars=keys, var_name="quantity", value_name="value")
            long.insert(0, "section", name)
            parts.append(long)
        return pd.concat(parts, ignore_index=True)

    def to_dict(self) -> dict:
        return {name: df.to_dict(orient="records") for name, df in {**self.tables(), "provenance": self.provenance}.items()}

    def provenance_lines(self) -> list[str]:
        """One line per code that solved the rows used: ``"1000 result(s), 998 kept: tailmorph 0.1.0, commit …"``."""
        lines = []
        for row in self.provenance.itertuples(index=False):
            code = {k: getattr(row, col) for k, col in CODE_COLUMNS.items()}
            code = None if pd.isna(code["sources"]) else {k: (None if pd.isna(v) else v) for k, v in code.items()}
            lines.append(f"{row.n_rows} result(s), {row.n_kept} kept: {describe(code)}")
        return lines

    def summary_lines(self) -> list[str]:
        """The findings in sentences, every number from the tables (:mod:`.findings_summary`)."""
        from .findings_summary import summary_lines

        return summary_lines(self)

    def to_markdown(self, float_format: str = "{:.4g}", sections=SECTIONS) -> str:
        """The tables as GitHub markdown, one titled block per section (for READMEs and papers' notes), after the
        findings in sentences ("In short")."""
        blocks = [self.source] if self.source else []
        summary = self.summary_lines()
        blocks += ["**In short**\n\n" + "\n".join(f"- {line}" for line in summary)] if summary else []
        blocks += [f"Acceptance criterion: {self.criterion}."] if self.criterion else []
        if len(self.provenance):
            blocks.append("Code that solved these results:\n\n" + "\n".join(f"- {l}" for l in self.provenance_lines()))
        for name in sections:
            df = getattr(self, name)
            blocks.append(f"**{TITLES[name]}**\n\n{markdown_table(df, float_format)}" if len(df) else f"**{TITLES[name]}**: none")
        return "\n\n".join(blocks)

    def to_text(self, float_format: str = "{:.4g}") -> str:
        """The tables as plain text, one titled block per section, after the findings in sentences."""
        blocks = [self.source] if self.source else []
        summary = self.summary_lines()
        blocks += ["In short:\n" + "\n".join(f"  - {line}" for line in summary)] if summary else []
        blocks += [f"Acceptance criterion: {self.criterion}"] if self.criterion else []
        if len(self.provenance):
            blocks.append("Code that solved these results:\n" + "\n".join(f"  {l}" for l in self.provenance_lines()))
        with pd.option_context("display.width", 200, "display.max_columns", 50):
            for name, df in self.tables().items():
                body = df.to_string(index=False, float_format=lambda x: float_format.format(x)) if len(df) else "(none)"
                blocks.append(f"{TITLES[name]}\n{body}")
        return "\n\n".join(blocks)


def by_links(results: pd.DataFrame) -> pd.DataFrame:
    """Per (mode, n): kept/failed counts, mean/median error, % change vs n = 1 on the targets kept in both."""
    rows = []
    one = results.loc[(results["n_links"] == 1) & results["success"]]
    for mode in LENGTHS_MODES:
        sub = results.loc[results["lengths_mode"] == mode]
        if sub.empty:
            continue
        # n = 1 is the same tail in both modes: use this mode's n = 1 when it was run, else the other's.
        ref = one.loc[one["lengths_mode"] == mode] if (one["lengths_mode"] == mode).any() else one
        ref_cost = ref.drop_duplicates("target").set_index("target")["cost"]
        for n, g in sub.groupby("n_links", sort=True):
            ok = g.loc[g["success"]]
            common = ok.loc[ok["target"].isin(ref_cost.index)]
            base = ref_cost.loc[common["target"]]
            row = dict(lengths_mode=mode, n_links=int(n), n_kept=len(ok), n_failed=int(len(g) - len(ok)),
                       mean_cost=ok["cost"].mean(), median_cost=ok["cost"].median(), n_common=len(common),
                       pct_mean_vs_1=pct_change(common["cost"].mean(), base.mean()),
                       pct_median_vs_1=pct_change(common["cost"].median(), base.median()),
                       mean_tip_speed=ok["tip_speed_max"].mean())
            if "activity_total_effort" in ok:
                row["effort_limit_active"] = ok["activity_total_effort"].mean()
            rows.append(row)
    return pd.DataFrame(rows)


def variable_vs_uniform(results: pd.DataFrame) -> pd.DataFrame:
    table = paired_variable_vs_uniform(results, metrics=("cost",))
    out = table[["n_links", "n_pairs", "n_excluded", "mean_uniform", "mean_variable", "pct_change", STATISTIC, DF,
                 PVAL, WILCOXON_STATISTIC, WILCOXON_PVAL]].copy()
    reasons = []
    for n in out["n_links"]:
        sel = results.loc[results["n_links"] == n]
        wide = sel.pivot_table(index="target", columns="lengths_mode", values="status", aggfunc="first")
        ok = sel.pivot_table(index="target", columns="lengths_mode", values="success", aggfunc="first")
        why = {}
        for mode in ("uniform", "variable"):
            if mode not in ok:
                continue
            bad = ok.index[~ok[mode].fillna(False).astype(bool)]
            for target in bad:
                status = wide.loc[target, mode]
                key = f"{mode} {'not stored (pending)' if pd.isna(status) else status}"
                why[key] = why.get(key, 0) + 1
        reasons.append("; ".join(f"{k} ×{v}" for k, v in sorted(why.items())) or "none")
    out["dropped_because"] = reasons
    return out.reset_index(drop=True)


#: Optimised lengths closer than this (m) tie for shortest / longest (links at the 0.2 m bound differ by round-off).
LENGTH_TIE_TOL = 1e-4


def length_pattern(lengths: pd.DataFrame, tie_tol: float = LENGTH_TIE_TOL) -> pd.DataFrame:
    """Per (n, position) of successful variable-length solutions: mean, SD, fraction shortest / longest.

    Positions within ``tie_tol`` m of the shortest (longest) length share that target: each of k tied
    positions gets 1/k, so the fractions of a chain sum to 1. ``shortest_ci_low, shortest_ci_high``
    (``longest_…``): the Wilson 95 % CI of each fraction (:func:`~tailmorph.stats.intervals.wilson_interval`,
    the shared counts as they are). ``tied_shortest``: the mean over targets of how many positions tie for
    shortest (the same on every row of an n): at 10–30 links many sit together at the minimum length.
    """
    var = lengths.loc[(lengths["lengths_mode"] == "variable") & lengths["success"].astype(bool) & (lengths["n_links"] > 1)]
    rows = []
    for n, g in var.groupby("n_links", sort=True):
        wide = g.pivot(index="target", columns="link", values="length").sort_index(axis=1)
        L = wide.to_numpy()
        is_short = L <= L.min(axis=1, keepdims=True) + tie_tol
        is_long = L >= L.max(axis=1, keepdims=True) - tie_tol
        short_share = is_short / is_short.sum(axis=1, keepdims=True)
        long_share = is_long / is_long.sum(axis=1, keepdims=True)
        tied = float(is_short.sum(axis=1).mean())
        for i, pos in enumerate(wide.columns):
            short, long = float(short_share[:, i].sum()), float(long_share[:, i].sum())
            s_lo, s_hi = wilson_interval(short, len(wide))
            l_lo, l_hi = wilson_interval(long, len(wide))
            rows.append(dict(n_links=int(n), position=int(pos), n_targets=len(wide), mean_length=wide[pos].mean(),
                             sd_length=wide[pos].std(ddof=1) if len(wide) > 1 else np.nan,
                             frac_shortest=short / len(wide), shortest_ci_low=s_lo, shortest_ci_high=s_hi,
                             frac_longest=long / len(wide), longest_ci_low=l_lo, longest_ci_high=l_hi,
                             tied_shortest=tied))
    return pd.DataFrame(rows)


def effort_by_joint(effort: pd.DataFrame) -> pd.DataFrame:
    e = effort.copy()
    e["share"] = e["effort"] / e.groupby(["config", "target"])["effort"].transform("sum")
    out = (e.groupby(["lengths_mode", "n_links", "joint"], sort=True)
             .agg(n_targets=("target", "nunique"), mean_effort=("effort", "mean"), mean_share=("share", "mean"))
             .reset_index())
    return out


def validation_summary(results: pd.DataFrame) -> pd.DataFrame:
    """Per configuration: kept / rejected counts, acceptance and sensitivity figures, refinement outcomes."""
    from ..trajopt.status import CONVERGED, VALIDATION_FAILED

    rows = []
    for config, g in results.groupby("config", sort=False):
        ok = g.loc[g["success"]]
        val = g.loc[g["status"] == VALIDATION_FAILED]
        row = dict(config=config, n_kept=len(ok), n_validation_failed=len(val), n_not_converged=len(g) - len(ok) - len(val),
                   max_local_gap=ok["max_local_angle_error"].max(),
                   max_relative_momentum=ok["relative_angular_momentum"].max() if "relative_angular_momentum" in ok else np.nan,
                   max_torso_drift=ok["max_torso_drift"].max() if "max_torso_drift" in ok else np.nan,
                   median_open_loop_gap=ok["max_angle_error"].median(),
                   median_open_loop_cost_ratio=(ok["open_loop_cost"] / ok["cost"]).median() if "open_loop_cost" in ok else np.nan)
        if "refine_status" in g:
            tried = g.loc[g["refine_status"].notna()]
            row["n_refined"] = len(tried)
            row["n_refine_failed"] = int((~tried["refine_status"].isin(CONVERGED)).sum())
            row["max_abs_refine_change"] = tried["refine_relative_change"].abs().max() if len(tried) else np.nan
        rows.append(row)
    return pd.DataFrame(rows)


def criterion_text(solver) -> str:
    """One line naming the acceptance criterion of ``solver`` (:class:`SolverOptions`)."""
    acc = solver.acceptance
    if acc.validation_mode == "open_loop":
        return (f"open-loop replay within {acc.validation_tol:g} rad (the former criterion: long chains are "
                "dropped for their sensitivity, not for being wrong)")
    return (f"every interval within {acc.validation_tol:g} rad and angular momentum within "
            f"{acc.momentum_tol:g} of the largest body's")


def provenance_table(results: pd.DataFrame, code: pd.DataFrame | None) -> pd.DataFrame:
    """Rows of ``results`` (and how many kept) per code that solved them.

    ``code`` has ``config, target`` and the columns of :data:`tailmorph.reference.CODE_COLUMNS`
    (:func:`tailmorph.reference.code_by_task`); rows it lacks count as unrecorded (NaN code).
    Returns ``code_version, code_commit, code_sources, n_rows, n_kept``, most rows first.
    """
    cols = list(CODE_COLUMNS.values())
    if code is None:
        return pd.DataFrame(columns=[*cols, "n_rows", "n_kept"])
    keyed = results[["config", "target", "success"]].merge(code[["config", "target", *cols]], on=["config", "target"],
                                                           how="left", validate="one_to_one")
    out = (keyed.groupby(cols, dropna=False, sort=False)
                .agg(n_rows=("success", "size"), n_kept=("success", "sum")).reset_index())
    out["n_kept"] = out["n_kept"].astype(int)
    return out.sort_values("n_rows", ascending=False, kind="stable").reset_index(drop=True)


def compute_findings(results: pd.DataFrame, effort: pd.DataFrame | None = None,
                     lengths: pd.DataFrame | None = None, criterion: str = "", code: pd.DataFrame | None = None,
                     source: str = "") -> Findings:
    """The findings of one campaign's tables (only ``uniform`` and ``variable`` configurations).

    ``results``, ``effort``, ``lengths`` as returned by :func:`~tailmorph.campaign.load.load`,
    ``load_effort``, ``load_lengths``; other lengths modes (explicit designs) are left out.
    ``code`` (optional): the code that solved each row (:func:`provenance_table`); ``source``:
    a paragraph saying where the rows came from, printed first.
    """
    res = results.loc[results["lengths_mode"].isin(LENGTHS_MODES)].copy()
    res["success"] = res["success"].astype(bool)
    empty = pd.DataFrame()
    has_both = {"uniform", "variable"} <= set(res["lengths_mode"])
    return Findings(
        by_links=by_links(res),
        variable_vs_uniform=variable_vs_uniform(res) if has_both else empty,
        length_pattern=length_pattern(lengths) if lengths is not None and len(lengths) else empty,
        effort_by_joint=effort_by_joint(effort.loc[effort["lengths_mode"].isin(LENGTHS_MODES)])
        if effort is not None and len(effort) else empty,
        validation=validation_summary(res),
        criterion=criterion,
        links_tests=links_tests(res),
        links_tukey=links_tukey(res),
        effect_sizes=effect_sizes(res),
        provenance=provenance_table(res, code) if code is not None else empty,
        source=source,
    )


def findings_from_store(store) -> Findings:
    """:func:`compute_findings` of a results store (path or open store), with the code that solved each row."""
    from ..campaign.load import load, load_effort, load_lengths, with_torso_drift
    from ..campaign.store import open_store
    from ..reference import code_by_task

    s = open_store(store)
    try:
        criterion = criterion_text(s.spec().solver)
        c = s.counts()
        source = (f"Store `{s.path.name}`: campaign `{s.meta().get('spec_name')}`, {c['done']} of {c['total']} tasks "
                  "stored" + ("" if c["pending"] == 0 else f" (INCOMPLETE: {c['pending']} pending)") + ".")
        return compute_findings(with_torso_drift(load(s), s), load_effort(s), load_lengths(s), criterion,
                                code=code_by_task(s), source=source)
    finally:
        if s is not store:
            s.close()


def findings_from_reference(name: str | None = None, folder=None) -> Findings:
    """:func:`compute_findings` of a shipped reference table (:func:`tailmorph.reference.load_reference`), no solving.

    Raises :class:`tailmorph.reference.ReferenceNotShipped` when no such table is shipped.
    """
    from ..campaign.spec import CampaignSpec
    from ..reference import load_reference

    ref = load_reference(name, folder)
    criterion = criterion_text(CampaignSpec.from_dict(ref.meta["spec"]).solver)
    return compute_findings(ref.results, ref.effort, ref.lengths, criterion, code=ref.code, source=ref.describe())
