"""The tests and effect sizes of the findings (docs/model.md §6): what a 100-target campaign can test.

Built on the one home of each test (:mod:`.between` for the one-way ANOVA and
Tukey, :mod:`.repeated` for the repeated-measures ANOVA, Friedman and the
signed-rank test, :mod:`.ttest` for the paired t) and of each interval
(:mod:`.intervals`):

:func:`links_tests`
    the effect of the number of equal links on the tracking error: the one-way
    ANOVA (F, both df, p), and beside it, since every n sees the same targets,
    the repeated-measures ANOVA (with the Greenhouse–Geisser p) and Friedman's test.
:func:`links_tukey`
    Tukey's pairwise comparisons of the one-way ANOVA (simultaneous 95 % CIs).
:func:`effect_sizes`
    one row per (comparison, effect) with its 95 % CI and ``ci_method``:
    the % change of the mean against one link and η² (bootstrap), the mean
    paired difference variable − uniform (t, closed form), its % change,
    Cohen's d_z and the matched-pairs rank-biserial correlation (bootstrap).

Every function takes the results table of :mod:`tailmorph.stats` (failed
solves are left out and counted) and returns an empty frame where the
campaign has too little to test (one link count, fewer than two targets).
"""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd
from scipy import stats as sps

from ..schema import DF, DF_DENOM, PVAL, STATISTIC, TEST
from .between import anova_by_links, tukey_by_links
from .intervals import T_CLOSED_FORM, bootstrap_interval, bootstrap_method
from .repeated import repeated_measures_by_links
from .ttest import paired_t

__all__ = ["links_tests", "links_tukey", "effect_sizes", "pct_change_of_means", "cohen_dz", "rank_biserial",
           "eta_squared"]

#: Columns of :func:`effect_sizes`.
EFFECT_COLUMNS = ("comparison", "n_links", "effect", "n", "estimate", "ci_low", "ci_high", "ci_method")


# ------------------------------------------------------------------ vectorised statistics (axis = targets)
def pct_change_of_means(u, v, axis=-1):
    """100 · (mean v − mean u) / mean u along ``axis`` (the change of the mean, not a mean of ratios)."""
    mu = np.mean(u, axis=axis)
    return 100.0 * (np.mean(v, axis=axis) - mu) / mu


def cohen_dz(u, v, axis=-1):
    """Cohen's d_z of the paired differences v − u: mean / SD (ddof = 1)."""
    d = np.asarray(v) - np.asarray(u)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.mean(d, axis=axis) / np.std(d, axis=axis, ddof=1)


def rank_biserial(u, v, axis=-1):
    """Matched-pairs rank-biserial correlation of v − u: (R₊ − R₋) / (R₊ + R₋), in [−1, 1].

    R₊ and R₋ are the sums of the ranks of |v − u| over the positive and the negative
    differences, zero differences dropped before ranking (Wilcoxon's ``zero_method="wilcox"``);
    −1 when every difference is negative. Kerby (2014), Comprehensive Psychology 3, 11.IT.3.1.
    """
    d = np.moveaxis(np.asarray(v, dtype=float) - np.asarray(u, dtype=float), axis, -1)
    nonzero = d != 0
    # Zero differences are the smallest |d|: ranking all and subtracting their count ranks the rest among themselves.
    ranks = sps.rankdata(np.abs(d), axis=-1) - (~nonzero).sum(axis=-1, keepdims=True)
    plus = np.where(d > 0, ranks, 0.0).sum(axis=-1)
    minus = np.where(d < 0, ranks, 0.0).sum(axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return (plus - minus) / (plus + minus)


def eta_squared(wide: np.ndarray):
    """η² = SS_between / SS_total of a one-way layout given as targets × groups (NaN = no value).

    ``wide`` has the targets on axis −2 and the groups (link counts) on axis −1; leading
    axes are resamples. Equals :func:`~tailmorph.stats.between.anova_by_links`'s ``eta_squared``
    on the values present.
    """
    y = np.asarray(wide, dtype=float)
    have = ~np.isnan(y)
    counts = have.sum(axis=-2)
    total = counts.sum(axis=-1)
    grand = np.nansum(y, axis=(-2, -1)) / total
    with np.errstate(invalid="ignore", divide="ignore"):
        means = np.nansum(y, axis=-2) / counts
    between = np.where(counts > 0, counts * (means - grand[..., None]) ** 2, 0.0).sum(axis=-1)
    ss_total = np.nansum((y - grand[..., None, None]) ** 2, axis=(-2, -1))
    with np.errstate(invalid="ignore", divide="ignore"):
        return between / ss_total


# ------------------------------------------------------------------ tables
def _testable(results: pd.DataFrame) -> bool:
    """At least two link counts of equal links, each with two successful solves."""
    ok = results.loc[(results["lengths_mode"] == "uniform") & results["success"].astype(bool)]
    counts = ok.groupby("n_links")["target"].nunique()
    return len(counts) >= 2 and (counts >= 2).all()


def links_tests(results: pd.DataFrame, metric: str = "cost") -> pd.DataFrame:
    """One-way ANOVA of ``metric`` on the number of equal links, with the repeated-measures ANOVA and Friedman beside it.

    Returns
    -------
    DataFrame
        Rows ``test`` = ``anova`` (:func:`~tailmorph.stats.between.anova_by_links`), ``anova_rm``
        and ``friedman`` (:func:`~tailmorph.stats.repeated.repeated_measures_by_links`; targets
        solved at every n only; Friedman with three link counts or more); columns ``test, n`` (observations; targets for the repeated
        tests), ``n_groups, statistic`` (F or χ²), ``df, df_denom, pval``, ``pval_gg``
        (Greenhouse–Geisser-corrected p of ``anova_rm``), ``n_excluded`` (failed solves),
        ``n_targets_dropped`` (repeated tests: targets with a failed solve at some n).
    """
    cols = [TEST, "n", "n_groups", STATISTIC, DF, DF_DENOM, PVAL, "pval_gg", "n_excluded", "n_targets_dropped"]
    if not _testable(results):
        return pd.DataFrame(columns=cols)
    parts = [anova_by_links(results, metric, "uniform")]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # Friedman needs 3 link counts: its row is NaN then
        try:
            parts.append(repeated_measures_by_links(results, metric, "uniform"))
        except ValueError:  # fewer than two targets solved at every n: no repeated-measures rows
            pass
    out = pd.concat(parts, ignore_index=True)
    out = out.loc[(out[TEST] != "friedman") | (out["n_groups"] >= 3)]  # Friedman needs three link counts
    return out.reindex(columns=cols).reset_index(drop=True)


def links_tukey(results: pd.DataFrame, metric: str = "cost") -> pd.DataFrame:
    """Tukey HSD pairs of the one-way ANOVA of :func:`links_tests` (``group2 − group1``, simultaneous 95 % CI)."""
    cols = ["group1", "group2", "n1", "n2", "mean_diff", "ci_low", "ci_high", PVAL, "reject"]
    if not _testable(results):
        return pd.DataFrame(columns=cols)
    return tukey_by_links(results, metric, "uniform")[cols]


def _wide(results: pd.DataFrame, mode: str, metric: str) -> pd.DataFrame:
    """targets × n_links of the successful solves of ``mode`` (NaN where a solve failed), every target of the mode."""
    sub = results.loc[results["lengths_mode"] == mode]
    ok = sub.loc[sub["success"].astype(bool)]
    wide = ok.pivot(index="target", columns="n_links", values=metric)
    return wide.reindex(index=sorted(sub["target"].unique()), columns=sorted(sub["n_links"].unique())).astype(float)


def _row(comparison: str, n_links, effect: str, n: int, estimate: float, ci: tuple[float, float], method: str) -> dict:
    return dict(comparison=comparison, n_links=n_links, effect=effect, n=int(n), estimate=float(estimate),
                ci_low=ci[0], ci_high=ci[1], ci_method=method)


def effect_sizes(results: pd.DataFrame, metric: str = "cost") -> pd.DataFrame:
    """Effect sizes of the findings with 95 % CIs (see the module docstring); one row per (comparison, effect).

    Columns ``comparison`` (``"uniform n vs 1"``, ``"uniform, all n"``, ``"variable − uniform"``),
    ``n_links`` (nullable Int64; <NA> for η²), ``effect``, ``n`` (targets used; observations for η²),
    ``estimate``, ``ci_low, ci_high``, ``ci_method`` (:mod:`.intervals`). Paired effects use the
    targets solved in both members; ``pct_mean_vs_1`` equals the findings' ``by_links`` column of that
    name, ``pct_change`` the paired table's.
    """
    boot = bootstrap_method()
    rows = []
    uni = _wide(results, "uniform", metric) if (results["lengths_mode"] == "uniform").any() else pd.DataFrame()
    if 1 in uni.columns:
        for n in [c for c in uni.columns if c != 1]:
            pair = uni[[1, n]].dropna()
            if len(pair):
                u, v = pair[1].to_numpy(), pair[n].to_numpy()
                rows.append(_row("uniform n vs 1", int(n), "pct_mean_vs_1", len(pair), pct_change_of_means(u, v),
                                 bootstrap_interval(pct_change_of_means, u, v), boot))
    if _testable(results):
        y = uni.to_numpy()
        idx = np.arange(len(uni))
        rows.append(_row("uniform, all n", pd.NA, "eta_squared", int((~np.isnan(y)).sum()), eta_squared(y),
                         bootstrap_interval(lambda i, axis=-1: eta_squared(y[np.asarray(i, dtype=int)]), idx), boot))
    if {"uniform", "variable"} <= set(results["lengths_mode"]):
        var = _wide(results, "variable", metric)
        for n in [c for c in var.columns if c in uni.columns]:
            pair = pd.concat({"u": uni[n], "v": var[n]}, axis=1).dropna()
            if not len(pair):
                continue
            u, v = pair["u"].to_numpy(), pair["v"].to_numpy()
            t = paired_t(v, u)
            rows.append(_row("variable − uniform", int(n), "mean_diff", len(pair), t["mean_diff"],
                             (t["ci_low"], t["ci_high"]), T_CLOSED_FORM))
            for effect, fn in (("pct_change", pct_change_of_means), ("cohen_dz", cohen_dz),
                               ("rank_biserial", rank_biserial)):
                estimate = fn(u, v) if len(pair) > 1 or effect == "pct_change" else np.nan
                rows.append(_row("variable − uniform", int(n), effect, len(pair), estimate,
                                 bootstrap_interval(fn, u, v), boot))
    out = pd.DataFrame(rows, columns=list(EFFECT_COLUMNS))
    out["n_links"] = out["n_links"].astype("Int64")
    return out
