"""Effect of the number of links n, targets as subjects (repeated measures, docs/model.md §6).

Every configuration sees the same targets, so targets are the subjects:
:func:`repeated_measures_by_links` (AnovaRM + Friedman) then
:func:`pairwise_wilcoxon` (Holm-corrected). Failed solves are dropped first and
counted. Column names follow :mod:`tailmorph.schema` (statistics vocabulary).
"""

from __future__ import annotations

import warnings
from itertools import combinations

import numpy as np
import pandas as pd
from scipy import stats as sps
from statsmodels.stats.anova import AnovaRM

from ._schema import complete_cases, select_mode, successful
from .multiplicity import adjust_pvalues

__all__ = ["repeated_measures_by_links", "pairwise_wilcoxon", "signed_rank"]


def signed_rank(a, b) -> tuple[float, float]:
    """Wilcoxon signed-rank test of the paired differences ``a − b`` (two-sided): ``(W, p)``.

    :func:`scipy.stats.wilcoxon` with its defaults (``zero_method="wilcox"``: zero
    differences are dropped; exact null distribution for small samples without
    ties, normal approximation otherwise); ``W`` is the smaller signed-rank sum.
    With no pairs, or differences that are all zero, both are NaN.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    if a.shape != b.shape:
        raise ValueError(f"signed_rank needs paired samples of one length, got {a.shape} and {b.shape}")
    d = a - b
    if not d.size or not np.any(d != 0):
        return np.nan, np.nan
    w = sps.wilcoxon(a, b)
    return float(w.statistic), float(w.pvalue)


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
        stat, p = signed_rank(pair[g2].to_numpy(float), pair[g1].to_numpy(float))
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
    out["pval"] = adjust_pvalues(out["pval_raw"].to_numpy(float), p_adjust, alpha)
    out["p_adjust"] = p_adjust
    out["reject"] = out["pval"] < alpha
    cols = [c for c in out.columns if c != "n_excluded"] + ["n_excluded"]
    return out[cols]
