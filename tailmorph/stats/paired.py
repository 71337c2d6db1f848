"""Variable vs uniform link lengths for the same n: paired t-tests (docs/model.md §6)."""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd
from ..schema import DF, PVAL, STATISTIC, TEST
from ._schema import EFFORT_COLUMNS, _require, compared_rows, successful
from .multiplicity import adjust_pvalues
from .repeated import signed_rank
from .ttest import paired_t

__all__ = ["paired_variable_vs_uniform", "WILCOXON_STATISTIC", "WILCOXON_PVAL"]

#: ``test`` of every row of :func:`paired_variable_vs_uniform`.
TTEST_REL = "ttest_rel"
#: The Wilcoxon signed-rank test beside each paired t-test: its W and its two-sided p.
WILCOXON_STATISTIC = f"wilcoxon_{STATISTIC}"
WILCOXON_PVAL = f"wilcoxon_{PVAL}"

def _ttest_row(uni: pd.Series, var: pd.Series, n_universe: int, confidence: float) -> dict:
    """Paired t-test of var − uni on their common index (targets)."""
    pair = pd.concat({"u": uni, "v": var}, axis=1, join="inner").dropna()
    u, v = pair["u"].to_numpy(float), pair["v"].to_numpy(float)
    res = paired_t(v, u, confidence)
    m = res["n_pairs"]
    row = dict(
        n_pairs=m,
        n_excluded=int(n_universe - m),
        mean_uniform=u.mean() if m else np.nan,
        mean_variable=v.mean() if m else np.nan,
        mean_diff=res["mean_diff"],
        sd_diff=res["sd_diff"],
    )
    row["pct_change"] = (
        100.0 * row["mean_diff"] / row["mean_uniform"] if m and row["mean_uniform"] != 0 else np.nan
    )
    row.update({k: res[k] for k in ("ci_low", "ci_high", STATISTIC, DF, PVAL, "cohen_dz")})
    row[WILCOXON_STATISTIC], row[WILCOXON_PVAL] = signed_rank(v, u)
    return row


def paired_variable_vs_uniform(
    results: pd.DataFrame,
    effort: pd.DataFrame | None = None,
    metrics=("cost", "tip_speed_max"),
    p_adjust: str = "none",
    confidence: float = 0.95,
) -> pd.DataFrame:
    """Paired t-tests, variable vs uniform lengths, for every n present in both modes.

    Pairs are (uniform-n, variable-n) solutions for the same target. A target
    enters a test only if both members solved successfully (and, for effort,
    both have that joint's row).

    Parameters
    ----------
    results : DataFrame
        Results table (see :mod:`tailmorph.stats`).
    effort : DataFrame, optional
        Long per-joint effort table (see :mod:`tailmorph.stats`). If given, one
        test per (n, joint) is added with ``metric = "effort"``. Success is taken
        from ``results`` via (config, target); an effort row with no matching
        results row raises ``ValueError``.
    metrics : sequence of str
        Per-solution metrics of ``results`` to test (default tracking error and
        max tip speed).
    p_adjust : str
        ``"none"`` (default, as in the study) or a
        :func:`statsmodels.stats.multitest.multipletests` method applied over all
        rows of the returned table; the adjusted value goes to ``pval_adj``.
    confidence : float
        Level of the CI of ``mean_diff``.

    Returns
    -------
    DataFrame
        One row per (n_links, metric[, joint]), sorted by n_links, then metric in
        the order given (effort last), then joint; columns:

        ``test`` (``"ttest_rel"``), ``n_links, metric``; ``joint`` — joint number
        (1 = base) for effort, <NA> otherwise (nullable ``Int64``);
        ``n_pairs`` — targets used; ``n_excluded`` — targets of this n dropped
        because either member failed (or lacked effort); ``mean_uniform,
        mean_variable``; ``mean_diff`` — mean of (variable − uniform);
        ``sd_diff``; ``pct_change`` — 100 · mean_diff / mean_uniform (change of
        the mean, not a mean of ratios); ``ci_low, ci_high`` — CI of mean_diff;
        ``statistic`` — t (positive when variable is larger); ``df`` —
        n_pairs − 1; ``pval`` — two-sided; ``cohen_dz`` — mean_diff / sd_diff;
        ``wilcoxon_statistic, wilcoxon_pval`` — the Wilcoxon signed-rank test
        on the same pairs (W, the smaller signed-rank sum, and its two-sided p;
        :func:`~tailmorph.stats.repeated.signed_rank`), since tracking errors are skewed;
        ``pval_adj, p_adjust`` — multiplicity-adjusted p (equals ``pval`` when
        ``p_adjust="none"``).

    Notes
    -----
    :func:`tailmorph.stats.ttest.paired_t` (variable, uniform), i.e.
    :func:`scipy.stats.ttest_rel`. With fewer than two pairs, or differences
    that are all identical (e.g. n = 1, where the only length is fixed by the
    total), statistic, p and CI are NaN.
    """
    check_metrics = list(metrics)
    results = compared_rows(results)
    ok_all, _ = successful(results)
    for m in check_metrics:
        successful(results, m)  # validates the column and finiteness
    ns = sorted(
        set(results.loc[results["lengths_mode"] == "uniform", "n_links"].astype(int))
        & set(results.loc[results["lengths_mode"] == "variable", "n_links"].astype(int))
    )
    if effort is not None:
        _require(effort, EFFORT_COLUMNS, "effort")
        effort = compared_rows(effort)
        if effort.duplicated(["config", "target", "joint"]).any():
            raise ValueError("effort has duplicated (config, target, joint) rows")
        keyed = effort.merge(
            results[["config", "target", "success"]], on=["config", "target"], how="left",
            validate="many_to_one",
        )
        if keyed["success"].isna().any():
            bad = keyed.loc[keyed["success"].isna(), ["config", "target"]].drop_duplicates()
            raise ValueError(
                f"effort has {len(bad)} (config, target) pair(s) absent from results, e.g. "
                f"{bad.head(3).to_dict('records')}"
            )
        eff_ok = keyed.loc[keyed["success"].astype(bool)]
        if not np.isfinite(eff_ok["effort"].to_numpy(float)).all():
            raise ValueError("successful solves have non-finite effort values")
    rows = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        for n in ns:
            sel = results["n_links"] == n
            universe = results.loc[sel, "target"].nunique()
            uni = ok_all.loc[(ok_all["n_links"] == n) & (ok_all["lengths_mode"] == "uniform")]
            var = ok_all.loc[(ok_all["n_links"] == n) & (ok_all["lengths_mode"] == "variable")]
            for m in check_metrics:
                r = _ttest_row(uni.set_index("target")[m], var.set_index("target")[m], universe,
                               confidence)
                rows.append({TEST: TTEST_REL, "n_links": n, "metric": m, "joint": pd.NA, **r})
            if effort is None:
                continue
            e = eff_ok.loc[eff_ok["n_links"] == n]
            for j in sorted(e["joint"].astype(int).unique()):
                ej = e.loc[e["joint"] == j]
                eu = ej.loc[ej["lengths_mode"] == "uniform"].set_index("target")["effort"]
                ev = ej.loc[ej["lengths_mode"] == "variable"].set_index("target")["effort"]
                r = _ttest_row(eu, ev, universe, confidence)
                rows.append({TEST: TTEST_REL, "n_links": n, "metric": "effort", "joint": int(j), **r})
    cols = [TEST, "n_links", "metric", "joint", "n_pairs", "n_excluded", "mean_uniform",
            "mean_variable", "mean_diff", "sd_diff", "pct_change", "ci_low", "ci_high",
            STATISTIC, DF, PVAL, "cohen_dz", WILCOXON_STATISTIC, WILCOXON_PVAL]
    out = pd.DataFrame(rows, columns=cols)
    out["joint"] = out["joint"].astype("Int64")
    out["pval_adj"] = adjust_pvalues(out[PVAL].to_numpy(float), p_adjust, 0.05)
    out["p_adjust"] = p_adjust
    return out
