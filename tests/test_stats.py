"""Tests of tailmorph.stats.

Expected values come from (a) hand computations written out in the test, or
(b) scipy/statsmodels called directly on the same numbers; each says which.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402
from scipy import stats as sps  # noqa: E402
from statsmodels.stats.multitest import multipletests  # noqa: E402

import tailmorph.stats as ts  # noqa: E402


# ---------------------------------------------------------------- fixtures
def _row(mode, n, target, cost, speed=1.0, success=True):
    return dict(
        config=f"{mode}-{n}", n_links=n, lengths_mode=mode, target=target, success=success,
        status="Solve_Succeeded" if success else "Infeasible_Problem_Detected",
        cost=cost, tip_speed_max=speed, max_total_effort=50.0,
    )


def from_wide(wide: dict[int, list[float]], mode="uniform", speed=None) -> pd.DataFrame:
    """results table from {n: [cost per target]}; NaN cost ⇒ failed solve."""
    rows = []
    for n, costs in wide.items():
        for t, c in enumerate(costs):
            s = 1.0 if speed is None else speed[n][t]
            rows.append(_row(mode, n, t, c, s, success=not np.isnan(c)))
    return pd.DataFrame(rows)


def synthetic(seed=0, n_targets=12, fail_rate=0.15) -> pd.DataFrame:
    """Random campaign-shaped table: uniform n = 1..6, variable n = 1..4."""
    rng = np.random.default_rng(seed)
    rows = []
    for mode, ns in (("uniform", range(1, 7)), ("variable", range(1, 5))):
        for n in ns:
            for t in range(n_targets):
                ok = rng.random() > fail_rate
                c = 1 / n + 0.05 * t / n_targets + rng.normal(0, 0.03)
                rows.append(_row(mode, n, t, c if ok else np.nan, 4 + n + rng.normal(), ok))
    return pd.DataFrame(rows)


# ---------------------------------------------------------------- ANOVA
def test_anova_hand_worked():
    # Hand computation: groups {1,2,3}, {4,5,6}, {7,8,9}; grand mean 5;
    # group means 2, 5, 8: SS_between = 3·(9 + 0 + 9) = 54, SS_within = 3 · 2 = 6,
    # SS_total = 60; F = (54/2) / (6/6) = 27 on (2, 6) df; eta² = 54/60 = 0.9.
    r = from_wide({1: [1, 2, 3], 2: [4, 5, 6], 3: [7, 8, 9]})
    a = ts.anova_by_links(r, "cost").iloc[0]
    assert a["statistic"] == pytest.approx(27.0)
    assert (a["df"], a["df_denom"], a["n"], a["n_groups"]) == (2, 6, 9, 3)
    assert a["eta_squared"] == pytest.approx(0.9)
    assert a["pval"] == pytest.approx(sps.f.sf(27.0, 2, 6))  # scipy.stats.f.sf(27, 2, 6)
    assert a["n_excluded"] == 0


def test_anova_matches_scipy_and_excludes_failures():
    r = synthetic(1)
    ok = r[r.success & (r.lengths_mode == "uniform")]
    # scipy.stats.f_oneway(*groups) on the successful uniform rows
    ref = sps.f_oneway(*[g.cost.to_numpy() for _, g in ok.groupby("n_links")])
    a = ts.anova_by_links(r, "cost", "uniform").iloc[0]
    assert a["statistic"] == pytest.approx(ref.statistic)
    assert a["pval"] == pytest.approx(ref.pvalue)
    n_failed = int((~r.success & (r.lengths_mode == "uniform")).sum())
    assert n_failed > 0 and a["n_excluded"] == n_failed
    # Failed rows carrying garbage finite values must change nothing.
    garbage = r.copy()
    garbage.loc[~garbage.success, "cost"] = 1e6
    b = ts.anova_by_links(garbage, "cost", "uniform").iloc[0]
    assert b["statistic"] == pytest.approx(a["statistic"])


def test_successful_nonfinite_metric_raises():
    r = from_wide({1: [1, 2, 3], 2: [4, 5, 6]})
    r.loc[0, "cost"] = np.nan  # success stays True
    with pytest.raises(ValueError, match="non-finite"):
        ts.anova_by_links(r)


def test_duplicate_rows_and_bad_mode_raise():
    r = from_wide({1: [1, 2, 3], 2: [4, 5, 6]})
    with pytest.raises(ValueError, match="duplicated"):
        ts.anova_by_links(pd.concat([r, r.iloc[:1]]))
    with pytest.raises(ValueError, match="lengths_mode"):
        ts.anova_by_links(r, lengths_mode="both")


# ---------------------------------------------------------------- Tukey
def test_tukey_matches_scipy_tukey_hsd():
    r = synthetic(2)
    ok = r[r.success & (r.lengths_mode == "uniform")]
    ns = sorted(ok.n_links.unique())
    samples = [ok.loc[ok.n_links == n, "cost"].to_numpy() for n in ns]
    ref = sps.tukey_hsd(*samples)  # scipy.stats.tukey_hsd(*samples), statistic[i, j] = mean_i - mean_j
    ci = ref.confidence_interval(0.95)
    tk = ts.tukey_by_links(r, "cost", "uniform")
    assert len(tk) == len(ns) * (len(ns) - 1) // 2
    for row in tk.itertuples():
        i, j = ns.index(row.group1), ns.index(row.group2)
        assert row.group1 < row.group2
        assert row.mean_diff == pytest.approx(ref.statistic[j, i])  # mean(g2) - mean(g1)
        assert row.pval == pytest.approx(ref.pvalue[j, i], abs=1e-6)
        assert row.ci_low == pytest.approx(ci.low[j, i], rel=1e-6)
        assert row.ci_high == pytest.approx(ci.high[j, i], rel=1e-6)
        assert row.reject == (row.pval < 0.05)
        assert (row.n1, row.n2) == (samples[i].size, samples[j].size)


# ---------------------------------------------------------------- repeated measures
RM_WIDE = {  # 5 targets × 3 link counts, hand-made; target 5 fails for n = 2
    1: [3.0, 4.0, 6.0, 5.0, 2.0],
    2: [2.0, 3.5, 4.0, 4.5, np.nan],
    3: [1.0, 3.0, 2.5, 2.0, 1.0],
}


def test_repeated_measures_hand_and_scipy():
    r = from_wide(RM_WIDE)
    rm = ts.repeated_measures_by_links(r, "cost").set_index("test")
    y = np.array([RM_WIDE[n][:4] for n in (1, 2, 3)]).T  # complete cases: targets 0..3
    n, k = y.shape
    # Hand computation of the RM-ANOVA F from sums of squares:
    gm = y.mean()
    ss_n = n * ((y.mean(0) - gm) ** 2).sum()
    ss_s = k * ((y.mean(1) - gm) ** 2).sum()
    ss_e = ((y - gm) ** 2).sum() - ss_n - ss_s
    F = (ss_n / (k - 1)) / (ss_e / ((k - 1) * (n - 1)))
    a = rm.loc["anova_rm"]
    assert a["statistic"] == pytest.approx(F)
    assert (a["df"], a["df_denom"], a["n"]) == (2, 6, 4)
    assert a["pval"] == pytest.approx(sps.f.sf(F, 2, 6))  # scipy.stats.f.sf(F, 2, 6)
    assert a["eta_squared_partial"] == pytest.approx(ss_n / (ss_n + ss_e))
    # Greenhouse–Geisser epsilon via the double-centred covariance (Box 1954),
    # a different route from the module's orthonormal contrasts.
    S = np.cov(y, rowvar=False)
    C = np.eye(k) - 1 / k
    Sc = C @ S @ C
    eps = np.trace(Sc) ** 2 / ((k - 1) * np.trace(Sc @ Sc))
    assert a["epsilon_gg"] == pytest.approx(eps)
    assert 1 / (k - 1) - 1e-12 <= a["epsilon_gg"] <= 1 + 1e-12
    assert a["pval_gg"] == pytest.approx(sps.f.sf(F, eps * 2, eps * 6))
    f = rm.loc["friedman"]
    ref = sps.friedmanchisquare(*y.T)  # scipy.stats.friedmanchisquare(col1, col2, col3)
    assert f["statistic"] == pytest.approx(ref.statistic)
    assert f["pval"] == pytest.approx(ref.pvalue)
    assert f["kendall_w"] == pytest.approx(ref.statistic / (n * (k - 1)))
    assert np.isnan(f["df_denom"])
    assert (rm["n_targets_dropped"] == 1).all() and (rm["n_excluded"] == 1).all()


def test_anova_rm_matches_statsmodels_on_random_data():
    from statsmodels.stats.anova import AnovaRM

    r = synthetic(3, n_targets=15)
    rm = ts.repeated_measures_by_links(r, "cost").set_index("test")
    sub = r[r.lengths_mode == "uniform"]
    wide = sub[sub.success].pivot(index="target", columns="n_links", values="cost").dropna()
    long = wide.stack().rename("cost").reset_index()
    # statsmodels AnovaRM(long, "cost", "target", within=["n_links"]) on complete cases
    tab = AnovaRM(long, "cost", "target", within=["n_links"]).fit().anova_table
    assert rm.loc["anova_rm", "statistic"] == pytest.approx(tab["F Value"].iloc[0])
    assert rm.loc["anova_rm", "n"] == len(wide)
    assert rm.loc["anova_rm", "n_targets_dropped"] == 15 - len(wide)


def test_pairwise_wilcoxon_matches_scipy_and_holm_by_hand():
    r = synthetic(4, n_targets=14, fail_rate=0.05)
    pw = ts.pairwise_wilcoxon(r, "cost", "uniform")
    sub = r[r.lengths_mode == "uniform"]
    wide = sub[sub.success].pivot(index="target", columns="n_links", values="cost").dropna()
    raw = []
    for row in pw.itertuples():
        # scipy.stats.wilcoxon(x_group2, x_group1) on the complete cases
        ref = sps.wilcoxon(wide[row.group2], wide[row.group1])
        assert row.statistic == pytest.approx(ref.statistic)
        assert row.pval_raw == pytest.approx(ref.pvalue)
        assert row.n == len(wide)
        assert row.mean_diff == pytest.approx((wide[row.group2] - wide[row.group1]).mean())
        raw.append(ref.pvalue)
    # Holm by hand: sorted p_(i) · (m − i), running max, capped at 1.
    p = np.array(raw)
    m = p.size
    order = np.argsort(p)
    adj = np.minimum(1, np.maximum.accumulate(p[order] * (m - np.arange(m))))
    holm = np.empty(m)
    holm[order] = adj
    np.testing.assert_allclose(pw["pval"], holm)
    np.testing.assert_allclose(pw["pval"], multipletests(p, method="holm")[1])  # statsmodels
    assert (pw["reject"] == (pw["pval"] < 0.05)).all()


def test_pairwise_wilcoxon_per_pair_cases():
    r = from_wide(RM_WIDE)
    pw = ts.pairwise_wilcoxon(r, "cost", complete=False, p_adjust="none").set_index(
        ["group1", "group2"])
    assert pw.loc[(1, 3), "n"] == 5 and pw.loc[(1, 3), "n_excluded"] == 0
    assert pw.loc[(1, 2), "n"] == 4 and pw.loc[(1, 2), "n_excluded"] == 1
    assert (pw["pval"] == pw["pval_raw"]).all()


# ---------------------------------------------------------------- paired variable vs uniform
def _paired_tables():
    uni = {2: [1.0, 2.0, 3.0, 4.0, 5.0], 3: [2.0, 2.0, 2.0, 2.0, 2.0]}
    var = {2: [2.0, 4.0, 6.0, 5.0, np.nan],  # target 4 failed (variable)
           3: [1.5, 1.0, 2.5, 1.0, 1.5]}
    r = pd.concat([from_wide(uni, "uniform"), from_wide(var, "variable")], ignore_index=True)
    r.loc[(r.lengths_mode == "uniform") & (r.n_links == 3) & (r.target == 0), "success"] = False
    r = pd.concat([r, from_wide({5: [1.0, 2.0]}, "uniform")], ignore_index=True)  # uniform only
    eff = []
    for x in r.itertuples():
        for j in range(1, x.n_links + 1):
            e = x.target + j + (0.5 * x.target * j if x.lengths_mode == "variable" else 0)
            eff.append(dict(config=x.config, n_links=x.n_links, lengths_mode=x.lengths_mode,
                            target=x.target, joint=j, effort=float(e)))
    return r, pd.DataFrame(eff)


def test_paired_hand_worked_and_drop_logic():
    r, _ = _paired_tables()
    out = ts.paired_variable_vs_uniform(r)
    assert sorted(out.n_links.unique()) == [2, 3]  # n = 5 exists in one mode only
    row = out[(out.n_links == 2) & (out.metric == "cost")].iloc[0]
    # Hand: targets 0..3 (4 failed in variable); d = [1, 2, 3, 1], mean 1.75,
    # sd = sqrt(((-.75)²+.25²+1.25²+(-.75)²)/3) = sqrt(2.75/3); t = 1.75 / (sd/2).
    sd = np.sqrt(2.75 / 3)
    assert (row.n_pairs, row.n_excluded, row.df) == (4, 1, 3)
    assert row.mean_diff == pytest.approx(1.75)
    assert row.mean_uniform == pytest.approx(2.5) and row.mean_variable == pytest.approx(4.25)
    assert row["pct_change"] == pytest.approx(70.0)  # 100 · 1.75 / 2.5
    assert row.statistic == pytest.approx(1.75 / (sd / 2))
    assert row.pval == pytest.approx(2 * sps.t.sf(1.75 / (sd / 2), 3))  # two-sided t on 3 df
    assert pd.isna(row.joint)
    row3 = out[(out.n_links == 3) & (out.metric == "cost")].iloc[0]  # uniform target 0 failed
    ref = sps.ttest_rel([1.0, 2.5, 1.0, 1.5], [2.0] * 4)  # scipy.stats.ttest_rel(variable, uniform)
    assert (row3.n_pairs, row3.n_excluded) == (4, 1)
    assert row3.statistic == pytest.approx(ref.statistic)
    assert row3.pval == pytest.approx(ref.pvalue)
    ci = ref.confidence_interval(0.95)
    assert (row3.ci_low, row3.ci_high) == pytest.approx((ci.low, ci.high))


def test_paired_effort_per_joint():
    r, eff = _paired_tables()
    out = ts.paired_variable_vs_uniform(r, eff)
    e = out[out.metric == "effort"]
    assert list(zip(e.n_links, e.joint)) == [(2, 1), (2, 2), (3, 1), (3, 2), (3, 3)]
    row = e[(e.n_links == 3) & (e.joint == 2)].iloc[0]
    targets = [1, 2, 3, 4]  # target 0 failed in uniform-3
    u = [t + 2 for t in targets]
    v = [t + 2 + 0.5 * t * 2 for t in targets]
    ref = sps.ttest_rel(v, u)  # scipy.stats.ttest_rel(variable, uniform)
    assert row.n_pairs == 4 and row.df == 3
    assert row.statistic == pytest.approx(ref.statistic)
    assert row.pval == pytest.approx(ref.pvalue)
    with pytest.raises(ValueError, match="absent from results"):
        bad = pd.concat([eff, eff.iloc[:1].assign(target=99)])
        ts.paired_variable_vs_uniform(r, bad)


def test_paired_identical_members_give_nan_not_error():
    r = pd.concat([from_wide({1: [1.0, 2.0, 3.0]}, "uniform"),
                   from_wide({1: [1.0, 2.0, 3.0]}, "variable")], ignore_index=True)
    row = ts.paired_variable_vs_uniform(r, metrics=["cost"]).iloc[0]
    assert row.n_pairs == 3 and row.mean_diff == 0 and np.isnan(row.pval)


def test_paired_holm_option():
    r = synthetic(5)
    out = ts.paired_variable_vs_uniform(r, p_adjust="holm")
    # statsmodels multipletests(pval, method="holm") over the whole table
    np.testing.assert_allclose(out.pval_adj, multipletests(out.pval, method="holm")[1])
    assert (out.p_adjust == "holm").all()


# ---------------------------------------------------------------- tables
def test_p_to_symbol_bands():
    cases = {0.0009: "***", 0.001: "**", 0.0099: "**", 0.01: "*", 0.0499: "*",
             0.05: "ns", 0.7: "ns"}
    for p, sym in cases.items():
        assert ts.p_to_symbol(p) == sym, p
    assert ts.p_to_symbol(np.nan) == ""
    assert ts.p_to_symbol(0.02, bands=[(0.01, "†"), (0.1, "‡")], ns_symbol="–") == "‡"
    with pytest.raises(ValueError):
        ts.p_to_symbol(0.5, bands=[(0.05, "*"), (0.01, "**")])


def test_significance_matrix():
    pw = pd.DataFrame(dict(group1=[1, 1, 2], group2=[2, 3, 3], pval=[0.0001, 0.03, 0.2]))
    m = ts.significance_matrix(pw, diagonal="—")
    assert list(m.index) == [1, 2, 3] and list(m.columns) == [1, 2, 3]
    assert m.loc[1, 2] == m.loc[2, 1] == "***"
    assert m.loc[1, 3] == m.loc[3, 1] == "*"
    assert m.loc[2, 3] == "ns" and m.loc[2, 2] == "—"
    assert m.attrs["bands"] == ts.DEFAULT_BANDS
    m4 = ts.significance_matrix(pw, groups=[1, 2, 3, 4])
    assert m4.loc[1, 4] == "" and m4.shape == (4, 4)
    with pytest.raises(ValueError, match="more than once"):
        ts.significance_matrix(pd.concat([pw, pw.iloc[:1].rename(
            columns={"group1": "group2", "group2": "group1"})]))
    tab = ts.significance_table({"tracking error": pw, "tip speed": pw.iloc[:2]})
    assert list(tab.index) == ["1–2", "1–3", "2–3"]
    assert tab.loc["2–3", "tip speed"] == "" and tab.loc["1–2", "tracking error"] == "***"


def test_significance_matrix_from_tukey_is_consistent():
    tk = ts.tukey_by_links(synthetic(6), "cost")
    m = ts.significance_matrix(tk)
    for row in tk.itertuples():
        assert m.loc[row.group1, row.group2] == ts.p_to_symbol(row.pval)
    assert (m.to_numpy() == m.to_numpy().T).all()


# ---------------------------------------------------------------- describe
def test_describe_by_links():
    r = from_wide({1: [1.0, 2.0, 3.0, 10.0, np.nan], 2: [4.0, 5.0, 6.0, 7.0, 8.0]})
    d = ts.describe_by_links(r, "cost").set_index("n_links")
    v = np.array([1.0, 2.0, 3.0, 10.0])
    assert d.loc[1, "n"] == 4 and d.loc[1, "n_excluded"] == 1
    assert d.loc[1, "mean"] == pytest.approx(4.0)
    assert d.loc[1, "sd"] == pytest.approx(np.std(v, ddof=1))
    assert d.loc[1, "median"] == pytest.approx(2.5)
    # numpy.quantile(v, [.25, .75]) = [1.75, 4.75] (linear interpolation)
    assert d.loc[1, "iqr"] == pytest.approx(3.0)
    assert (d["lengths_mode"] == "uniform").all() and (d["metric"] == "cost").all()


# ---------------------------------------------------------------- plots
def test_link_palette_is_subset_independent():
    full = ts.link_palette()
    assert sorted(full) == [1, 2, 3, 4, 5, 6]
    sub = ts.link_palette([2, 4])
    assert sub[2] == full[2] and sub[4] == full[4]
    assert len(set(full.values())) == 6
    with pytest.raises(ValueError, match="n_range"):
        ts.link_palette([9])


def test_plots_return_labelled_axes():
    r = synthetic(7)
    ax = ts.plot_metric_by_links(r, "cost")
    assert ax.get_ylabel() == "tracking error [rad²·s]"
    assert ax.get_xlabel() == "number of links n"
    assert "excluded" in ax.get_title()
    fig, axs = plt.subplots(1, 3)
    assert ts.plot_metric_by_links(r, "tip_speed_max", ax=axs[0]) is axs[0]
    assert axs[0].get_ylabel() == "max tip speed [m/s]"
    ax2 = ts.plot_paired(r, "cost", 3, ax=axs[1])
    assert ax2 is axs[1]
    assert [t.get_text() for t in ax2.get_xticklabels()] == ["uniform", "variable"]
    assert ax2.get_ylabel() == "tracking error [rad²·s]"
    m = ts.significance_matrix(ts.tukey_by_links(r))
    ax3 = ts.plot_significance_matrix(m, ax=axs[2])
    assert ax3 is axs[2] and ax3.get_xlabel() == ax3.get_ylabel() == "number of links n"
    assert len(ax3.texts) == int((m.to_numpy() != "").sum())
    plt.close("all")
