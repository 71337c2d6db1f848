"""One statistics vocabulary (tailmorph.schema) and one t-test home (tailmorph.stats.ttest).

Expected values come from scipy called directly on the same numbers, or from a
hand computation written out in the test.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from scipy import stats as sps

import tailmorph.stats as ts
from tailmorph.predict.run import summarise
from tailmorph.schema import DF, PVAL, STATISTIC, TEST
from tailmorph.specimens import compare_groups
from tailmorph.stats.ttest import paired_t

#: Names of another vocabulary that must not come back.
FORBIDDEN = {"t", "p", "pvalue", "p_val", "p-val", "T", "F"}


def _results(costs: dict[str, list[float]], n_links=2) -> pd.DataFrame:
    rows = []
    for config, values in costs.items():
        mode = config.split("-")[0]
        for target, c in enumerate(values):
            rows.append(dict(config=config, n_links=n_links, lengths_mode=mode, target=target,
                             success=not np.isnan(c), status="Solve_Succeeded", cost=c,
                             tip_speed_max=1.0 + target, max_total_effort=50.0))
    return pd.DataFrame(rows)


def _campaign() -> pd.DataFrame:
    rng = np.random.default_rng(3)
    parts = [_results({f"{mode}-{n}": list(1 / n + rng.normal(0, 0.05, 8))}, n_links=n)
             for mode in ("uniform", "variable") for n in (1, 2, 3)]
    return pd.concat(parts, ignore_index=True)


def _metrics() -> pd.DataFrame:
    im, ns = [0.91, 0.75, 1.32, 0.84], [0.41, 0.36, 0.45]
    rows = [dict(specimen=f"a{k}", species=f"a{k}", group="inertial_manoeuvrer", max_neighbour_diff=x, n_vertebrae=20 + k)
            for k, x in enumerate(im)]
    rows += [dict(specimen=f"b{k}", species=f"b{k}", group="non_specialist", max_neighbour_diff=x, n_vertebrae=25 + 3 * k)
             for k, x in enumerate(ns)]
    return pd.DataFrame(rows)


def test_every_test_table_speaks_one_vocabulary():
    r = _campaign()
    tables = {
        "anova": ts.anova_by_links(r),
        "tukey": ts.tukey_by_links(r),
        "repeated": ts.repeated_measures_by_links(r),
        "wilcoxon": ts.pairwise_wilcoxon(r),
        "paired": ts.paired_variable_vs_uniform(r),
        "specimens": compare_groups(_metrics()),
    }
    for name, table in tables.items():
        assert PVAL in table.columns and TEST in table.columns, name
        assert not FORBIDDEN & set(table.columns), (name, sorted(FORBIDDEN & set(table.columns)))
        if name != "tukey":  # Tukey reports adjusted p and CIs, no statistic
            assert STATISTIC in table.columns, name
        if name not in ("tukey", "wilcoxon"):  # rank tests have no df
            assert DF in table.columns, name
    summary = summarise(_results({"specimen-x-k2": [1.0, 1.2, 0.9, 1.1], "uniform-2": [1.3, 1.2, 1.4, 1.5]}),
                        pd.DataFrame(columns=["config", "target", "joint", "effort"]), "specimen-x-k2", "uniform-2")
    assert {TEST, STATISTIC, DF, PVAL} <= set(summary) and not FORBIDDEN & set(summary)


def test_paired_t_is_scipy_ttest_rel():
    a, b = [1.0, 2.5, 1.0, 1.5, 3.0], [2.0, 2.0, 2.1, 1.0, 2.2]
    res = paired_t(a, b)
    ref = sps.ttest_rel(a, b)  # scipy.stats.ttest_rel(a, b)
    assert res[STATISTIC] == pytest.approx(ref.statistic) and res[PVAL] == pytest.approx(ref.pvalue)
    assert res[DF] == 4 and res["n_pairs"] == 5
    ci = ref.confidence_interval(0.9)
    assert (paired_t(a, b, 0.9)["ci_low"], paired_t(a, b, 0.9)["ci_high"]) == pytest.approx((ci.low, ci.high))
    d = np.subtract(a, b)
    assert res["cohen_dz"] == pytest.approx(d.mean() / d.std(ddof=1))


def test_paired_t_without_a_test_is_nan():
    # one pair: df = 0, nothing to test; identical differences: no variation, no test; no pairs: df undefined
    for a, b, df in (([1.0], [2.0], 0), ([1.0, 2.0], [0.0, 1.0], 1), ([], [], None)):
        res = paired_t(a, b)
        assert math.isnan(res[STATISTIC]) and math.isnan(res[PVAL]) and math.isnan(res["ci_low"])
        assert (math.isnan(res[DF]) if df is None else res[DF] == df)
    with pytest.raises(ValueError, match="one length"):
        paired_t([1.0, 2.0], [1.0])


def test_predict_summary_uses_the_shared_paired_test():
    # Target 2 failed for the specimen: 3 pairs. Sign: uniform − specimen (t > 0: the measured tail is better).
    spec, uni = [1.0, 1.2, np.nan, 1.1], [1.3, 1.2, 1.4, 1.5]
    s = summarise(_results({"specimen-x-k2": spec, "uniform-2": uni}),
                  pd.DataFrame(columns=["config", "target", "joint", "effort"]), "specimen-x-k2", "uniform-2")
    ref = sps.ttest_rel([1.3, 1.2, 1.5], [1.0, 1.2, 1.1])  # scipy.stats.ttest_rel(uniform, specimen)
    assert s["pairs"] == 3 and s[DF] == 2
    assert s[STATISTIC] == pytest.approx(ref.statistic) and s[PVAL] == pytest.approx(ref.pvalue)


def test_explicit_designs_are_left_out_of_the_statistics_and_unknown_modes_raise():
    # load() labels [[configurations.designs]] "explicit": the statistics compare uniform and variable only.
    r = _campaign()
    designs = pd.concat([_results({"explicit-a": [0.1] * 8}, n_links=2), _results({"explicit-b": [0.2] * 8}, n_links=2)])
    both = pd.concat([r, designs], ignore_index=True)
    pd.testing.assert_frame_equal(ts.paired_variable_vs_uniform(both), ts.paired_variable_vs_uniform(r))
    pd.testing.assert_frame_equal(ts.describe_by_links(both), ts.describe_by_links(r))
    effort = both[["config", "n_links", "lengths_mode", "target"]].assign(joint=1, effort=1.0)
    assert len(ts.paired_variable_vs_uniform(both, effort)) == len(ts.paired_variable_vs_uniform(r, effort[effort.lengths_mode != "explicit"]))
    with pytest.raises(ValueError, match="unknown lengths_mode.*'both'"):
        ts.describe_by_links(r.assign(lengths_mode="both"))
