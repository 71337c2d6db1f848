"""Effect of the number of links n, between groups (the study's analysis, docs/model.md §6).

:func:`describe_by_links` gives the descriptive statistics, :func:`anova_by_links`
the one-way ANOVA and :func:`tukey_by_links` its post-hoc pairs. Every function
drops failed solves (``success == False``) first and counts them
(``n_excluded``). Column names follow :mod:`tailmorph.schema` (statistics
vocabulary).
"""

from __future__ import annotations

from itertools import combinations

import numpy as np
import pandas as pd
from scipy import stats as sps
from statsmodels.stats.multicomp import pairwise_tukeyhsd

from ._schema import compared_rows, groups_by_links, select_mode, successful

__all__ = ["describe_by_links", "anova_by_links", "tukey_by_links"]


def describe_by_links(results: pd.DataFrame, metric: str = "cost") -> pd.DataFrame:
    """Descriptive statistics of ``metric`` per (lengths_mode, n_links).

    Parameters
    ----------
    results : DataFrame
        Results table (see :mod:`tailmorph.stats`).
    metric : str
        Column of ``results`` to describe, e.g. ``"cost"`` or ``"tip_speed_max"``.

    Returns
    -------
    DataFrame
        One row per (lengths_mode, n_links), sorted, columns:

        ``lengths_mode, n_links, metric`` — the group and the metric name;
        ``n`` — successful solves used; ``n_excluded`` — failed solves dropped;
        ``mean, sd`` (ddof = 1), ``median, q1, q3, iqr`` (linear-interpolation
        quantiles, ``iqr = q3 - q1``), ``min, max``.
        A group whose solves all failed has ``n = 0`` and NaN statistics.
    """
    results = compared_rows(results)
    ok, _ = successful(results, metric)
    rows = []
    for (mode, n), g in results.groupby(["lengths_mode", "n_links"], sort=True):
        v = ok.loc[(ok["lengths_mode"] == mode) & (ok["n_links"] == n), metric].to_numpy(float)
        q1, med, q3 = np.quantile(v, [0.25, 0.5, 0.75]) if v.size else (np.nan,) * 3
        rows.append(
            dict(
                lengths_mode=mode,
                n_links=int(n),
                metric=metric,
                n=int(v.size),
                n_excluded=int(len(g) - v.size),
                mean=v.mean() if v.size else np.nan,
                sd=v.std(ddof=1) if v.size > 1 else np.nan,
                median=med,
                q1=q1,
                q3=q3,
                iqr=q3 - q1,
                min=v.min() if v.size else np.nan,
                max=v.max() if v.size else np.nan,
            )
        )
    return pd.DataFrame(rows)


def anova_by_links(
    results: pd.DataFrame, metric: str = "cost", lengths_mode: str = "uniform"
) -> pd.DataFrame:
    """One-way between-groups ANOVA of ``metric`` by n_links.

    Parameters
    ----------
    results : DataFrame
        Results table (see :mod:`tailmorph.stats`).
    metric : str
        ``"cost"`` (tracking error), ``"tip_speed_max"``, ...
    lengths_mode : {"uniform", "variable"}
        Which family of configurations to compare.

    Returns
    -------
    DataFrame
        One row, columns:

        ``test`` (``"anova"``), ``source`` (``"n_links"``), ``metric``,
        ``lengths_mode``; ``n`` — observations used; ``n_groups`` — link counts;
        ``statistic`` — F; ``df`` — between-groups df (k − 1); ``df_denom`` —
        within-groups df (N − k); ``pval``; ``eta_squared`` — SS_between /
        SS_total; ``n_excluded`` — failed solves dropped in this lengths mode.

    Notes
    -----
    F = [SS_between / (k − 1)] / [SS_within / (N − k)] with
    SS_between = Σ_g n_g (ȳ_g − ȳ)² and SS_within = Σ_g Σ_i (y_gi − ȳ_g)².
    F and p come from :func:`scipy.stats.f_oneway`; eta² from the sums of
    squares. The test assumes independent groups with equal variances; since
    the groups share targets, :func:`repeated_measures_by_links` is the paired
    alternative.
    """
    sub = select_mode(results, lengths_mode)
    ok, n_excl = successful(sub, metric)
    groups = groups_by_links(ok, metric)
    vals = list(groups.values())
    res = sps.f_oneway(*vals)
    allv = np.concatenate(vals)
    ss_total = float(((allv - allv.mean()) ** 2).sum())
    ss_between = float(sum(v.size * (v.mean() - allv.mean()) ** 2 for v in vals))
    k, N = len(vals), allv.size
    return pd.DataFrame(
        [
            dict(
                test="anova",
                source="n_links",
                metric=metric,
                lengths_mode=lengths_mode,
                n=int(N),
                n_groups=int(k),
                statistic=float(res.statistic),
                df=int(k - 1),
                df_denom=int(N - k),
                pval=float(res.pvalue),
                eta_squared=ss_between / ss_total if ss_total > 0 else np.nan,
                n_excluded=n_excl,
            )
        ]
    )


def tukey_by_links(
    results: pd.DataFrame,
    metric: str = "cost",
    lengths_mode: str = "uniform",
    alpha: float = 0.05,
) -> pd.DataFrame:
    """Tukey honest-significant-difference pairwise comparisons between link counts.

    Parameters
    ----------
    results : DataFrame
        Results table (see :mod:`tailmorph.stats`).
    metric : str
        Metric column.
    lengths_mode : {"uniform", "variable"}
        Family of configurations.
    alpha : float
        Family-wise error rate for ``reject`` and the simultaneous CIs.

    Returns
    -------
    DataFrame
        One row per pair (group1 < group2), columns:

        ``test`` (``"tukey_hsd"``), ``metric``, ``lengths_mode``,
        ``group1, group2`` — the two n_links; ``n1, n2`` — observations;
        ``mean_diff`` — mean(group2) − mean(group1); ``ci_low, ci_high`` —
        simultaneous (1 − alpha) CI of ``mean_diff``; ``pval`` — Tukey-adjusted
        p-value; ``reject`` — ``pval < alpha``; ``n_excluded`` — failed solves
        dropped in this lengths mode (same for every row).

    Notes
    -----
    Computed by :func:`statsmodels.stats.multicomp.pairwise_tukeyhsd`
    (Tukey–Kramer for unequal group sizes, studentized-range distribution).
    """
    sub = select_mode(results, lengths_mode)
    ok, n_excl = successful(sub, metric)
    groups = groups_by_links(ok, metric)
    endog = np.concatenate(list(groups.values()))
    labels = np.concatenate([np.full(v.size, n) for n, v in groups.items()])
    res = pairwise_tukeyhsd(endog, labels, alpha=alpha)
    uniq = [int(g) for g in res.groupsunique]
    rows = []
    # statsmodels orders pairs as in np.triu_indices(k, 1), i.e. combinations().
    for idx, (a, b) in enumerate(combinations(range(len(uniq)), 2)):
        g1, g2 = uniq[a], uniq[b]
        rows.append(
            dict(
                test="tukey_hsd",
                metric=metric,
                lengths_mode=lengths_mode,
                group1=g1,
                group2=g2,
                n1=int(groups[g1].size),
                n2=int(groups[g2].size),
                mean_diff=float(res.meandiffs[idx]),
                ci_low=float(res.confint[idx, 0]),
                ci_high=float(res.confint[idx, 1]),
                pval=float(res.pvalues[idx]),
                reject=bool(res.pvalues[idx] < alpha),
                n_excluded=n_excl,
            )
        )
    return pd.DataFrame(rows)
