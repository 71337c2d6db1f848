"""Welch's t-test and effect sizes, checked against scipy and hand computations."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from tailmorph.specimens import compare_groups, welch_test


def metrics_frame(im, ns, im_species=None):
    rows = []
    for k, x in enumerate(im):
        rows.append({"specimen": f"im{k}", "species": (im_species or {}).get(k, f"im sp{k}"),
                     "group": "inertial_manoeuvrer", "max_neighbour_diff": x, "n_vertebrae": 20 + k})
    for k, x in enumerate(ns):
        rows.append({"specimen": f"ns{k}", "species": f"ns sp{k}", "group": "non_specialist",
                     "max_neighbour_diff": x, "n_vertebrae": 25 + 2 * k})
    return pd.DataFrame(rows)


def test_welch_matches_scipy():
    im = [0.91, 0.75, 1.32, 0.84, 0.66, 0.95]
    ns = [0.41, 0.36, 0.45, 0.38, 0.52]
    res = compare_groups(metrics_frame(im, ns)).set_index("metric")
    ref = stats.ttest_ind(im, ns, equal_var=False)  # scipy reference
    row = res.loc["max_neighbour_diff"]
    assert row["statistic"] == pytest.approx(ref.statistic, rel=1e-12)
    assert row["pval"] == pytest.approx(ref.pvalue, rel=1e-10)
    assert row["df"] == pytest.approx(ref.df, rel=1e-12)
    assert row["n_a"] == 6 and row["n_b"] == 5
    assert row["mean_a"] == pytest.approx(np.mean(im)) and row["sd_b"] == pytest.approx(np.std(ns, ddof=1))
    # vertebral counts: im 20..25, ns 25, 27, ..., 33
    ref_n = stats.ttest_ind(np.arange(20, 26), 25 + 2 * np.arange(5), equal_var=False)
    assert res.loc["n_vertebrae", "statistic"] == pytest.approx(ref_n.statistic, rel=1e-12)
    assert res.loc["n_vertebrae", "pval"] == pytest.approx(ref_n.pvalue, rel=1e-10)


def test_effect_sizes_by_hand():
    # a = [1, 2, 3], b = [4, 6]: means 2 and 5; variances 1 and 2; pooled s² = (2·1 + 1·2)/3 = 4/3
    # Cohen's d = (2 - 5)/sqrt(4/3) = -2.598076...; m = 3,
    # J = Γ(1.5) / (sqrt(1.5) Γ(1)) = 0.886227 / 1.224745 = 0.723601 -> g = -1.879971
    # Welch: se² = 1/3 + 2/2 = 4/3 -> t = -3/sqrt(4/3) = -2.598076;
    #   df = (4/3)² / ((1/3)²/2 + 1²/1) = 1.777778 / 1.055556 = 1.684211
    r = welch_test([1, 2, 3], [4, 6])
    assert r["cohen_d"] == pytest.approx(-3 / math.sqrt(4 / 3))
    assert r["hedges_g"] == pytest.approx(-3 / math.sqrt(4 / 3) * math.gamma(1.5) / math.sqrt(1.5))
    assert r["statistic"] == pytest.approx(-3 / math.sqrt(4 / 3))
    assert r["df"] == pytest.approx((4 / 3) ** 2 / ((1 / 3) ** 2 / 2 + 1.0))
    assert r["mean_diff"] == pytest.approx(-3.0)


def test_too_few_or_constant_values_give_nan_with_a_note():
    r = welch_test([1.0], [2.0, 3.0])
    assert math.isnan(r["statistic"]) and math.isnan(r["pval"]) and "fewer than 2" in r["note"]
    r = welch_test([1.0, 1.0], [2.0, 2.0])
    assert math.isnan(r["statistic"]) and "no variation" in r["note"]


def test_species_level_averages_specimens_first():
    # im specimens 0 and 1 belong to the same species: species mean (0.9 + 1.1)/2 = 1.0
    im = [0.9, 1.1, 0.7, 0.8]
    ns = [0.4, 0.5, 0.3]
    m = metrics_frame(im, ns, im_species={0: "shared", 1: "shared"})
    by_species = compare_groups(m, level="species").set_index("metric").loc["max_neighbour_diff"]
    ref = stats.ttest_ind([1.0, 0.7, 0.8], ns, equal_var=False)
    assert by_species["n_a"] == 3 and by_species["statistic"] == pytest.approx(ref.statistic)
    by_specimen = compare_groups(m, level="specimen").set_index("metric").loc["max_neighbour_diff"]
    assert by_specimen["n_a"] == 4
    assert by_specimen["statistic"] == pytest.approx(stats.ttest_ind(im, ns, equal_var=False).statistic)


def test_bad_arguments():
    with pytest.raises(ValueError, match="level"):
        compare_groups(metrics_frame([1, 2], [3, 4]), level="genus")
    with pytest.raises(ValueError, match="lacks"):
        compare_groups(metrics_frame([1, 2], [3, 4]), columns=("nope",))
