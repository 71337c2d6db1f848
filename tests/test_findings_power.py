"""The findings at full power: tests of n, Wilcoxon beside each paired t, effect sizes with CIs, Wilson CIs, provenance.

Hand-made tables; expected values come from scipy / statsmodels called directly on
the same numbers, or from a formula written out in the test; each says which.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from scipy import stats as sps
from statsmodels.stats.anova import AnovaRM
from statsmodels.stats.multicomp import pairwise_tukeyhsd
from statsmodels.stats.proportion import proportion_confint

from tailmorph.schema import DF, DF_DENOM, PVAL, STATISTIC
from tailmorph.stats import anova_by_links, paired_variable_vs_uniform
from tailmorph.stats.findings import compute_findings, length_pattern, provenance_table
from tailmorph.stats.findings_tests import (
    cohen_dz, effect_sizes, eta_squared, links_tests, links_tukey, pct_change_of_means, rank_biserial,
)
from tailmorph.stats.intervals import (
    BOOTSTRAP_RESAMPLES, BOOTSTRAP_SEED, T_CLOSED_FORM, bootstrap_interval, bootstrap_method, wilson_interval,
)
from tailmorph.stats.paired import WILCOXON_PVAL, WILCOXON_STATISTIC
from tailmorph.stats.repeated import signed_rank


def campaign(n_targets=12, seed=4, fail=((3, 5), (2, 7))) -> pd.DataFrame:
    """Uniform 1–4 and variable 1–4 on ``n_targets`` targets, skewed (log-normal) costs; ``fail``: (n, target) of
    failed uniform solves."""
    rng = np.random.default_rng(seed)
    hard = rng.lognormal(0, 0.6, n_targets)
    rows = []
    for mode, gain in (("uniform", 1.0), ("variable", 0.9)):
        for n in (1, 2, 3, 4):
            for t in range(n_targets):
                ok = not (mode == "uniform" and (n, t) in fail)
                g = 1.0 if n == 1 else gain
                cost = 0.1 * hard[t] / n**0.6 * g * (1 + 0.05 * rng.standard_normal())
                rows.append(dict(config=f"{mode}-{n}", n_links=n, lengths_mode=mode, target=t, success=ok,
                                 status="Solve_Succeeded" if ok else "Maximum_WallTime_Exceeded",
                                 cost=cost if ok else np.nan, tip_speed_max=2.0 + n, max_total_effort=50.0,
                                 activity_total_effort=0.5, max_local_angle_error=1e-5,
                                 relative_angular_momentum=1e-9, max_angle_error=1e-4))
    return pd.DataFrame(rows)


def wide(res, mode):
    ok = res[(res.lengths_mode == mode) & res.success]
    return ok.pivot(index="target", columns="n_links", values="cost")


# ---------------------------------------------------------------- Wilcoxon beside each paired t
def test_signed_rank_is_scipy_wilcoxon_and_nan_without_differences():
    a, b = [1.0, 2.5, 1.2, 1.5, 3.0, 0.7], [2.0, 2.0, 2.1, 1.0, 2.2, 0.1]
    ref = sps.wilcoxon(a, b)  # scipy.stats.wilcoxon(a, b), two-sided, zero_method="wilcox"
    assert signed_rank(a, b) == pytest.approx((ref.statistic, ref.pvalue))
    assert all(math.isnan(x) for x in signed_rank([1.0, 2.0], [1.0, 2.0]))
    with pytest.raises(ValueError, match="one length"):
        signed_rank([1.0], [1.0, 2.0])


def test_paired_table_puts_a_wilcoxon_beside_each_t_test():
    res = campaign()
    table = paired_variable_vs_uniform(res, metrics=("cost",)).set_index("n_links")
    w = wide(res, "uniform"), wide(res, "variable")
    for n in (2, 3):
        pair = pd.concat({"u": w[0][n], "v": w[1][n]}, axis=1).dropna()
        ref_w = sps.wilcoxon(pair.v, pair.u)
        ref_t = sps.ttest_rel(pair.v, pair.u)
        assert table.loc[n, WILCOXON_STATISTIC] == pytest.approx(ref_w.statistic)
        assert table.loc[n, WILCOXON_PVAL] == pytest.approx(ref_w.pvalue)
        assert table.loc[n, STATISTIC] == pytest.approx(ref_t.statistic) and table.loc[n, DF] == len(pair) - 1
    vu = compute_findings(res).variable_vs_uniform
    assert [WILCOXON_STATISTIC, WILCOXON_PVAL] == list(vu.columns[vu.columns.get_loc(PVAL) + 1:][:2])


# ---------------------------------------------------------------- the effect of n
def test_links_tests_are_scipy_f_oneway_and_statsmodels_anova_rm():
    res = campaign()
    t = links_tests(res).set_index("test")
    ok = res[(res.lengths_mode == "uniform") & res.success]
    ref = sps.f_oneway(*[g.cost.to_numpy() for _, g in ok.groupby("n_links")])  # scipy.stats.f_oneway
    n_obs = len(ok)
    assert t.loc["anova", STATISTIC] == pytest.approx(ref.statistic) and t.loc["anova", PVAL] == pytest.approx(ref.pvalue)
    assert (t.loc["anova", DF], t.loc["anova", DF_DENOM], t.loc["anova", "n"]) == (3, n_obs - 4, n_obs)
    assert t.loc["anova", "n_excluded"] == 2
    complete = wide(res, "uniform").dropna()
    rm = AnovaRM(complete.stack().rename("cost").reset_index(), "cost", "target", within=["n_links"]).fit().anova_table
    assert t.loc["anova_rm", STATISTIC] == pytest.approx(rm["F Value"].iloc[0])
    assert (t.loc["anova_rm", DF], t.loc["anova_rm", DF_DENOM]) == (3, 3 * (len(complete) - 1))
    assert t.loc["anova_rm", "n_targets_dropped"] == 2
    fr = sps.friedmanchisquare(*[complete[n] for n in complete.columns])
    assert t.loc["friedman", STATISTIC] == pytest.approx(fr.statistic)


def test_links_tukey_is_statsmodels_tukeyhsd():
    res = campaign()
    tk = links_tukey(res)
    ok = res[(res.lengths_mode == "uniform") & res.success]
    ref = pairwise_tukeyhsd(ok.cost.to_numpy(), ok.n_links.to_numpy())
    assert len(tk) == 6 and list(zip(tk.group1, tk.group2))[0] == (1, 2)
    np.testing.assert_allclose(tk["mean_diff"], ref.meandiffs)
    np.testing.assert_allclose(tk[PVAL], ref.pvalues)
    np.testing.assert_allclose(tk[["ci_low", "ci_high"]].to_numpy(), ref.confint)


def test_one_link_count_gives_empty_tables_not_errors():
    res = campaign()
    one = res[res.n_links == 1]
    assert links_tests(one).empty and links_tukey(one).empty
    assert set(effect_sizes(one).comparison) == {"variable − uniform"}


# ---------------------------------------------------------------- effect sizes
def test_vectorised_statistics_match_their_formulas():
    rng = np.random.default_rng(0)
    u = rng.lognormal(size=15)
    v = u * 0.9 + rng.normal(0, 0.05, 15)
    v[3] = u[3]  # a zero difference (dropped by the rank statistic, as by Wilcoxon)
    v[7] = u[7] + (v[5] - u[5])  # a tie in |d|
    d = v - u
    assert pct_change_of_means(u, v) == pytest.approx(100 * (v.mean() - u.mean()) / u.mean())
    assert cohen_dz(u, v) == pytest.approx(d.mean() / d.std(ddof=1))
    # rank-biserial (Kerby 2014) from scipy's signed-rank sum: R+ = wilcoxon(d, alternative="greater").statistic
    r_plus = sps.wilcoxon(d, alternative="greater").statistic
    total = np.count_nonzero(d) * (np.count_nonzero(d) + 1) / 2
    assert rank_biserial(u, v) == pytest.approx((r_plus - (total - r_plus)) / total)
    assert rank_biserial(u, u - 1.0) == -1.0
    stack_u, stack_v = np.stack([u, u[::-1]]), np.stack([v, v[::-1]])
    np.testing.assert_allclose(rank_biserial(stack_u, stack_v), [rank_biserial(u, v), rank_biserial(u[::-1], v[::-1])])


def test_eta_squared_is_the_anova_tables_with_missing_cells():
    res = campaign()
    y = wide(res, "uniform").reindex(range(12)).to_numpy()
    assert np.isnan(y).sum() == 2
    assert eta_squared(y) == pytest.approx(anova_by_links(res).loc[0, "eta_squared"])
    np.testing.assert_allclose(eta_squared(np.stack([y, y])), [eta_squared(y)] * 2)


def test_effect_sizes_estimates_intervals_and_methods():
    res = campaign()
    eff = effect_sizes(res).set_index(["comparison", "effect", "n_links"])
    f = compute_findings(res)
    by = f.by_links.set_index(["lengths_mode", "n_links"])
    vu = f.variable_vs_uniform.set_index("n_links")
    w = wide(res, "uniform"), wide(res, "variable")
    # closed form: the t interval of the mean paired difference = scipy's ttest_rel(...).confidence_interval()
    pair = pd.concat({"u": w[0][3], "v": w[1][3]}, axis=1).dropna()
    ci = sps.ttest_rel(pair.v, pair.u).confidence_interval(0.95)
    row = eff.loc[("variable − uniform", "mean_diff", 3)]
    assert (row.ci_low, row.ci_high) == pytest.approx((ci.low, ci.high)) and row.ci_method == T_CLOSED_FORM
    assert row.n == len(pair) == 11 and row.estimate == pytest.approx((pair.v - pair.u).mean())
    # the estimates are the tables' own numbers
    assert eff.loc[("variable − uniform", "pct_change", 3)].estimate == pytest.approx(vu.loc[3, "pct_change"])
    assert eff.loc[("uniform n vs 1", "pct_mean_vs_1", 4)].estimate == pytest.approx(by.loc[("uniform", 4), "pct_mean_vs_1"])
    # bootstrap rows: scipy.stats.bootstrap called directly with the same seed, resamples and method
    row = eff.loc[("variable − uniform", "cohen_dz", 3)]
    ref = sps.bootstrap((pair.u.to_numpy(), pair.v.to_numpy()), cohen_dz, paired=True, vectorized=True,
                        n_resamples=BOOTSTRAP_RESAMPLES, method="BCa", rng=np.random.default_rng(BOOTSTRAP_SEED),
                        batch=2000).confidence_interval
    assert (row.ci_low, row.ci_high) == pytest.approx((ref.low, ref.high)) and row.ci_method == bootstrap_method()
    assert row.ci_low < row.estimate < row.ci_high
    boot = eff.loc[eff.ci_method == bootstrap_method()]
    assert len(boot) and ((boot.ci_low <= boot.estimate) & (boot.estimate <= boot.ci_high)).all()
    # every variable-4 target is better than uniform-4 here: r = −1 on every resample, the interval a point
    assert tuple(eff.loc[("variable − uniform", "rank_biserial", 4), ["estimate", "ci_low", "ci_high"]]) == (-1, -1, -1)
    assert effect_sizes(res).equals(effect_sizes(res))  # a fixed seed: the same table every time


def test_bootstrap_of_a_mean_is_close_to_the_t_interval_and_undefined_on_tiny_samples():
    x = np.random.default_rng(2).normal(1.0, 1.0, 60)
    lo, hi = bootstrap_interval(lambda a, axis=-1: a.mean(axis=axis), x)
    ref = sps.ttest_1samp(x, 0).confidence_interval(0.95)
    assert abs(lo - ref.low) < 0.05 and abs(hi - ref.high) < 0.05  # large-sample agreement, MC error ≪ 0.05
    assert all(math.isnan(v) for v in bootstrap_interval(np.mean, [1.0, 2.0]))
    # a statistic equal on every resample: a point mass, not an undefined interval
    assert bootstrap_interval(lambda a, axis=-1: 0 * a.mean(axis=axis) + 1.0, x) == (1.0, 1.0)


# ---------------------------------------------------------------- length pattern: Wilson CIs
def test_wilson_interval_is_statsmodels_and_the_formula_for_shared_counts():
    assert wilson_interval(7, 10) == pytest.approx(proportion_confint(7, 10, alpha=0.05, method="wilson"))
    # Wilson (1927): (p + z²/2n ± z √(p(1−p)/n + z²/4n²)) / (1 + z²/n), with a fractional count (ties share)
    z, n, x = sps.norm.ppf(0.975), 10, 2.5
    p = x / n
    half = z * math.sqrt(p * (1 - p) / n + z**2 / (4 * n**2))
    centre = p + z**2 / (2 * n)
    assert wilson_interval(x, n) == pytest.approx(((centre - half) / (1 + z**2 / n), (centre + half) / (1 + z**2 / n)))
    assert all(math.isnan(v) for v in wilson_interval(0, 0))


def test_length_pattern_carries_the_wilson_interval_of_each_fraction():
    rows = []
    for t, ls in enumerate([(0.6, 0.5, 0.4), (0.5, 0.6, 0.4), (0.6, 0.4, 0.5), (0.7, 0.5, 0.3), (0.6, 0.2, 0.2)]):
        for link, l in enumerate(ls, start=1):
            rows.append(dict(config="variable-3", n_links=3, lengths_mode="variable", target=t, success=True, link=link,
                             length=l))
    lp = length_pattern(pd.DataFrame(rows)).set_index("position")
    assert lp.loc[3, "frac_shortest"] == pytest.approx(3.5 / 5)  # three shortest + half of the tied last target
    assert (lp.loc[3, "shortest_ci_low"], lp.loc[3, "shortest_ci_high"]) == pytest.approx(wilson_interval(3.5, 5))
    assert (lp.loc[1, "longest_ci_low"], lp.loc[1, "longest_ci_high"]) == pytest.approx(
        proportion_confint(4, 5, method="wilson"))


# ---------------------------------------------------------------- provenance of the rows used
def test_findings_count_the_rows_of_each_code():
    res = campaign()
    code = res[["config", "target"]].copy()
    old = (res.config == "uniform-1") & (res.target < 3)
    code["code_version"] = "0.1.0"
    code["code_commit"] = np.where(old, "aaaa", "bbbb")
    code["code_sources"] = np.where(old, "s-old", "s-new")
    code.loc[(res.config == "variable-4") & (res.target == 0), ["code_version", "code_commit", "code_sources"]] = np.nan
    f = compute_findings(res, code=code, source="hand-made table.")
    prov = f.provenance.set_index("code_sources")
    assert prov.loc["s-new", "n_rows"] == len(res) - 4 and prov.loc["s-old", "n_rows"] == 3
    assert prov.loc["s-new", "n_kept"] == len(res) - 4 - 2
    lines = f.provenance_lines()
    assert lines[0].startswith(f"{len(res) - 4} result(s), {len(res) - 6} kept: tailmorph 0.1.0, commit bbbb")
    assert any("unrecorded" in l and l.startswith("1 result(s)") for l in lines)
    text, md = f.to_text(), f.to_markdown()
    assert text.startswith("hand-made table.") and "Code that solved these results" in text and lines[1] in md
    long = f.to_frame()
    assert {"by_links", "links_tests", "links_tukey", "variable_vs_uniform", "effect_sizes", "validation",
            "provenance"} <= set(long.section)
    assert provenance_table(res, None).empty
