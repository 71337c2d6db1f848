"""Effect of the number of links n on a per-solution metric (docs/model.md §6).

Between-groups analysis (the study's): :func:`anova_by_links` then
:func:`tukey_by_links`. Repeated-measures analysis (every configuration sees the
same targets, so targets are the subjects): :func:`repeated_measures_by_links`
(AnovaRM + Friedman) then :func:`pairwise_wilcoxon` (Holm-corrected).
:func:`describe_by_links` gives the descriptive statistics behind both.

All functions drop failed solves (``success == False``) first and report how
many rows/targets that removed (``n_excluded``).
"""

from __future__ import annotations

import warnings
from itertools import combinations

import numpy as np
import pandas as pd
from scipy import stats as sps
from statsmodels.stats.anova import AnovaRM
from statsmodels.stats.multicomp import pairwise_tukeyhsd
from statsmodels.stats.multitest import multipletests

from ._schema import complete_cases, groups_by_links, select_mode, successful

__all__ = [
    "describe_by_links",
    "anova_by_links",
    "tukey_by_links",
    "repeated_measures_by_links",
    "pairwise_wilcoxon",
]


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


def _gg_epsilon(wide: np.ndarray) -> float:
    """Greenhouse–Geisser epsilon of a subjects × conditions array."""
    n, k = wide.shape
    if k < 3:
        return 1.0
    # Orthonormal contrasts: columns of Q (from QR of a centred basis) orthogonal to 1.
    basis = np.eye(k)[:, : k - 1] - 1.0 / k
    q, _ = np.linalg.qr(basis)
    s = np.cov(wide @ q, rowvar=False, ddof=1)
    return float(np.trace(s) ** 2 / ((k - 1) * np.trace(s @ s)))


def repeated_measures_by_links(
    results: pd.DataFrame, metric: str = "cost", lengths_mode: str = "uniform"
) -> pd.DataFrame:
    """Repeated-measures tests of ``metric`` across n_links, targets as subjects.

    Only complete cases are used: a target enters if its solve succeeded for
    every link count of ``lengths_mode``.

    Parameters
    ----------
    results : DataFrame
        Results table (see :mod:`tailmorph.stats`).
    metric : str
        Metric column.
    lengths_mode : {"uniform", "variable"}
        Family of configurations.

    Returns
    -------
    DataFrame
        Two rows (``test`` = ``"anova_rm"``, then ``"friedman"``), columns:

        ``test, metric, lengths_mode``; ``n`` — targets (subjects) used;
        ``n_groups`` — link counts k; ``statistic`` — F (anova_rm) or χ²
        (friedman); ``df`` — k − 1; ``df_denom`` — (k − 1)(n − 1) for anova_rm,
        NaN for friedman; ``pval``; ``epsilon_gg`` — Greenhouse–Geisser
        sphericity epsilon (anova_rm; NaN for friedman); ``pval_gg`` — p with
        both dfs multiplied by ``epsilon_gg``; ``eta_squared_partial`` —
        SS_n / (SS_n + SS_error) (anova_rm); ``kendall_w`` — χ² / (n (k − 1))
        (friedman); ``n_excluded`` — failed solves in this lengths mode;
        ``n_targets_dropped`` — targets left out because at least one of their
        solves failed.

    Notes
    -----
    F, dfs and p come from :class:`statsmodels.stats.anova.AnovaRM`
    (``subject="target"``, ``within=["n_links"]``), which assumes sphericity;
    ``pval_gg`` is the usual correction when that is doubtful. χ² and p come
    from :func:`scipy.stats.friedmanchisquare` (tie-corrected; needs k ≥ 3,
    otherwise the friedman row is NaN). Sums of squares for eta²:
    SS_n = n Σ_j (ȳ_·j − ȳ)², SS_subj = k Σ_i (ȳ_i· − ȳ)²,
    SS_error = SS_total − SS_n − SS_subj.
    """
    sub = select_mode(results, lengths_mode)
    _, n_excl = successful(sub, metric)
    wide, n_drop = complete_cases(sub, metric)
    n, k = wide.shape
    if k < 2 or n < 2:
        raise ValueError(f"need ≥ 2 link counts and ≥ 2 complete targets, got k={k}, n={n}")
    long = wide.stack().rename(metric).reset_index()
    tab = AnovaRM(long, depvar=metric, subject="target", within=["n_links"]).fit().anova_table
    F = float(tab["F Value"].iloc[0])
    df1, df2 = float(tab["Num DF"].iloc[0]), float(tab["Den DF"].iloc[0])
    y = wide.to_numpy()
    gm = y.mean()
    ss_n = n * ((y.mean(axis=0) - gm) ** 2).sum()
    ss_subj = k * ((y.mean(axis=1) - gm) ** 2).sum()
    ss_err = ((y - gm) ** 2).sum() - ss_n - ss_subj
    eps = _gg_epsilon(y)
    base = dict(metric=metric, lengths_mode=lengths_mode, n=int(n), n_groups=int(k))
    tail = dict(n_excluded=n_excl, n_targets_dropped=n_drop)
    rm = dict(
        test="anova_rm",
        **base,
        statistic=F,
        df=int(df1),
        df_denom=int(df2),
        pval=float(tab["Pr > F"].iloc[0]),
        epsilon_gg=eps,
        pval_gg=float(sps.f.sf(F, eps * df1, eps * df2)),
        eta_squared_partial=float(ss_n / (ss_n + ss_err)) if ss_n + ss_err > 0 else np.nan,
        kendall_w=np.nan,
        **tail,
    )
    if k >= 3:
        fr = sps.friedmanchisquare(*[y[:, j] for j in range(k)])
        chi2, p = float(fr.statistic), float(fr.pvalue)
    else:
        warnings.warn("Friedman test needs at least 3 link counts; friedman row is NaN")
        chi2 = p = np.nan
    fried = dict(
        test="friedman",
        **base,
        statistic=chi2,
        df=int(k - 1),
        df_denom=np.nan,
        pval=p,
        epsilon_gg=np.nan,
        pval_gg=np.nan,
        eta_squared_partial=np.nan,
        kendall_w=chi2 / (n * (k - 1)),
        **tail,
    )
    return pd.DataFrame([rm, fried])


def pairwise_wilcoxon(
    results: pd.DataFrame,
    metric: str = "cost",
    lengths_mode: str = "uniform",
    p_adjust: str = "holm",
    alpha: float = 0.05,
    complete: bool = True,
) -> pd.DataFrame:
    """Pairwise Wilcoxon signed-rank tests between link counts, targets paired.

    The post-hoc companion of the Friedman test in
    :func:`repeated_measures_by_links`.

    Parameters
    ----------
    results : DataFrame
        Results table (see :mod:`tailmorph.stats`).
    metric : str
        Metric column.
    lengths_mode : {"uniform", "variable"}
        Family of configurations.
    p_adjust : str
        Any ``method`` of :func:`statsmodels.stats.multitest.multipletests`
        (default ``"holm"``), applied over all pairs; ``"none"`` to skip.
    alpha : float
        Family-wise error rate for ``reject``.
    complete : bool
        If True (default) every pair uses the same complete-case targets as
        :func:`repeated_measures_by_links`; if False each pair uses every target
        solved successfully by both of its members.

    Returns
    -------
    DataFrame
        One row per pair (group1 < group2), columns:

        ``test`` (``"wilcoxon"``), ``metric, lengths_mode, group1, group2``;
        ``n`` — paired targets used; ``mean_diff`` / ``median_diff`` — mean /
        median over targets of (group2 − group1); ``statistic`` — W, the
        smaller signed-rank sum (scipy's two-sided statistic); ``pval_raw`` —
        unadjusted p; ``pval`` — adjusted p (equals ``pval_raw`` when
        ``p_adjust="none"``); ``p_adjust``; ``reject`` — ``pval < alpha``;
        ``n_excluded`` — targets not used by this pair because a solve failed.

    Notes
    -----
    :func:`scipy.stats.wilcoxon` with its defaults (``zero_method="wilcox"``:
    zero differences are dropped; exact null distribution for small samples
    without ties, normal approximation otherwise). A pair whose differences are
    all zero has NaN statistic and p and is left out of the adjustment.
    """
    sub = select_mode(results, lengths_mode)
    ok, _ = successful(sub, metric)
    n_targets = sub["target"].nunique()
    if complete:
        wide, _ = complete_cases(sub, metric)
    else:
        wide = ok.pivot(index="target", columns="n_links", values=metric)
        wide = wide.reindex(index=sorted(sub["target"].unique()))
    ns = sorted(int(n) for n in sub["n_links"].unique())
    if len(ns) < 2:
        raise ValueError(f"need at least 2 link counts, got {ns}")
    rows = []
    for g1, g2 in combinations(ns, 2):
        pair = wide[[g1, g2]].dropna()
        d = (pair[g2] - pair[g1]).to_numpy(float)
        if d.size and np.any(d != 0):
            w = sps.wilcoxon(pair[g2].to_numpy(float), pair[g1].to_numpy(float))
            stat, p = float(w.statistic), float(w.pvalue)
        else:
            stat = p = np.nan
        rows.append(
            dict(
                test="wilcoxon",
                metric=metric,
                lengths_mode=lengths_mode,
                group1=g1,
                group2=g2,
                n=int(d.size),
                mean_diff=float(d.mean()) if d.size else np.nan,
                median_diff=float(np.median(d)) if d.size else np.nan,
                statistic=stat,
                pval_raw=p,
                n_excluded=int(n_targets - d.size),
            )
        )
    out = pd.DataFrame(rows)
    out["pval"] = _adjust(out["pval_raw"].to_numpy(float), p_adjust, alpha)
    out["p_adjust"] = p_adjust
    out["reject"] = out["pval"] < alpha
    cols = [c for c in out.columns if c != "n_excluded"] + ["n_excluded"]
    return out[cols]


def _adjust(p: np.ndarray, method: str, alpha: float) -> np.ndarray:
    """Multiplicity-adjusted p-values over the finite entries of ``p``."""
    out = p.astype(float).copy()
    if method in (None, "none"):
        return out
    fin = np.isfinite(out)
    if fin.any():
        out[fin] = multipletests(out[fin], alpha=alpha, method=method)[1]
    return out
