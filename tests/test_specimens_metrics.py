"""Metrics on small hand-computed profiles (expected values worked out in the comments)."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from tailmorph.specimens import (
    lengths_of,
    normalised_profiles,
    profile_metrics,
    species_summary,
    specimen_metrics,
)


def tidy(profiles: dict, species=None, groups=None) -> pd.DataFrame:
    rows = []
    for spec, lengths in profiles.items():
        for v, L in enumerate(lengths, start=1):
            rows.append({"specimen": spec, "species": (species or {}).get(spec, f"sp {spec}"),
                         "group": (groups or {}).get(spec, "non_specialist"), "family": np.nan,
                         "vertebra": v, "length_mm": float(L), "source": "hand-made test profile"})
    return pd.DataFrame(rows)


def test_rise_plateau_fall_profile():
    # L = [2, 3, 5, 6, 6, 4, 2] mm; Ca1 = 2 -> l = [1, 1.5, 2.5, 3, 3, 2, 1]
    # steps d = [0.5, 1.0, 0.5, 0, -1.0, -1.0]; max |d| = 1.0, first at i = 2 (Ca2 -> Ca3)
    # max rise = 1.0; max fall = 1.0
    # longest: first maximum of L is Ca4 (6 mm) -> k = 4, position (4-1)/(7-1) = 0.5
    # crescendo over i = 1..4, l = [1, 1.5, 2.5, 3]: x̄ = 2.5, ȳ = 2.0,
    #   Σ dx·dy = (-1.5)(-1) + (-0.5)(-0.5) + (0.5)(0.5) + (1.5)(1) = 3.5; Σ dx² = 5 -> slope 0.7
    # decrescendo over i = 4..7, l = [3, 3, 2, 1]: x̄ = 5.5, ȳ = 2.25,
    #   Σ dx·dy = (-1.5)(0.75) + (-0.5)(0.75) + (0.5)(-0.25) + (1.5)(-1.25) = -3.5; Σ dx² = 5 -> -0.7
    # total = 2+3+5+6+6+4+2 = 28 mm; max_length_norm = 3
    m = profile_metrics([2, 3, 5, 6, 6, 4, 2])
    assert m["n_vertebrae"] == 7
    assert m["max_neighbour_diff"] == pytest.approx(1.0)
    assert m["max_neighbour_diff_at"] == 2
    assert m["max_rise"] == pytest.approx(1.0) and m["max_fall"] == pytest.approx(1.0)
    assert m["longest_index"] == 4
    assert m["longest_position"] == pytest.approx(0.5)
    assert m["crescendo_slope"] == pytest.approx(0.7)
    assert m["decrescendo_slope"] == pytest.approx(-0.7)
    assert m["total_length_mm"] == pytest.approx(28.0)
    assert m["max_length_norm"] == pytest.approx(3.0)
    assert m["ca1_length_mm"] == 2.0


def test_steep_fall_dominates_absolute_difference():
    # L = [4, 5, 6, 2]; l = [1, 1.25, 1.5, 0.5]; d = [0.25, 0.25, -1.0]
    # |d| max = 1.0 at i = 3 (the fall); max_rise = 0.25; max_fall = 1.0
    # k = 3; crescendo over l = [1, 1.25, 1.5] is exactly linear: slope 0.25
    # decrescendo over i = 3..4, two points: slope (0.5 - 1.5) / 1 = -1.0
    m = profile_metrics([4, 5, 6, 2])
    assert m["max_neighbour_diff"] == pytest.approx(1.0) and m["max_neighbour_diff_at"] == 3
    assert m["max_rise"] == pytest.approx(0.25) and m["max_fall"] == pytest.approx(1.0)
    assert m["crescendo_slope"] == pytest.approx(0.25)
    assert m["decrescendo_slope"] == pytest.approx(-1.0)


def test_longest_at_ends_gives_nan_slopes():
    # monotone decreasing L = [3, 2, 1]: longest is Ca1 -> k = 1, position 0, no crescendo (NaN);
    # decrescendo over l = [1, 2/3, 1/3]: slope -1/3. max_rise = max(-1/3, -1/3) = -1/3 (no rise at all).
    m = profile_metrics([3, 2, 1])
    assert m["longest_index"] == 1 and m["longest_position"] == 0.0
    assert math.isnan(m["crescendo_slope"])
    assert m["decrescendo_slope"] == pytest.approx(-1 / 3)
    assert m["max_rise"] == pytest.approx(-1 / 3)
    # monotone increasing L = [1, 2, 4]: k = n = 3, position 1, no decrescendo.
    # crescendo over l = [1, 2, 4]: x̄ = 2, ȳ = 7/3; Σ dx·dy = (-1)(-4/3) + (1)(5/3) = 3; Σ dx² = 2 -> 1.5
    m = profile_metrics([1, 2, 4])
    assert m["longest_index"] == 3 and m["longest_position"] == 1.0
    assert m["crescendo_slope"] == pytest.approx(1.5)
    assert math.isnan(m["decrescendo_slope"])


def test_ties_take_the_first_longest_and_single_vertebra_is_nan():
    # L = [1, 3, 3, 1]: two longest (Ca2, Ca3); the first, Ca2, is reported -> position 1/3
    m = profile_metrics([1, 3, 3, 1])
    assert m["longest_index"] == 2 and m["longest_position"] == pytest.approx(1 / 3)
    m = profile_metrics([2.5])
    assert m["n_vertebrae"] == 1 and m["total_length_mm"] == 2.5
    assert all(math.isnan(m[k]) for k in ("max_neighbour_diff", "longest_position", "crescendo_slope",
                                          "decrescendo_slope"))


def test_specimen_metrics_frame_is_order_independent():
    # the same profiles as above, rows shuffled: metrics must not depend on row order
    df = tidy({"A": [2, 3, 5, 6, 6, 4, 2], "B": [4, 5, 6, 2]}, groups={"A": "inertial_manoeuvrer"})
    shuffled = df.sample(frac=1.0, random_state=3)
    m = specimen_metrics(shuffled).set_index("specimen")
    assert list(m.index) == list(dict.fromkeys(shuffled["specimen"]))
    assert m.loc["A", "max_neighbour_diff"] == pytest.approx(1.0)
    assert m.loc["A", "crescendo_slope"] == pytest.approx(0.7)
    assert m.loc["B", "decrescendo_slope"] == pytest.approx(-1.0)
    assert m.loc["A", "group"] == "inertial_manoeuvrer" and m.loc["B", "group"] == "non_specialist"
    assert m["n_vertebrae"].to_dict() == {"A": 7, "B": 4} or m["n_vertebrae"].to_dict() == {"B": 4, "A": 7}


def test_specimen_metrics_rejects_incomplete_profiles():
    df = tidy({"A": [2, 3, 5]})
    with pytest.raises(ValueError, match=r"Ca1..Ca2 once each, got \[1, 3\]"):
        specimen_metrics(df[df["vertebra"] != 2])  # Ca2 missing
    with pytest.raises(ValueError, match="lacks column"):
        specimen_metrics(df.drop(columns="length_mm"))


def test_normalised_profiles():
    # L = [2, 3, 5, 2] -> length_norm = [1, 1.5, 2.5, 1]; relative_position = [0, 1/3, 2/3, 1]
    prof = normalised_profiles(tidy({"A": [2, 3, 5, 2]}))
    assert list(prof.columns[:6]) == ["specimen", "species", "group", "vertebra", "relative_position", "length_mm"]
    np.testing.assert_allclose(prof["length_norm"], [1, 1.5, 2.5, 1])
    np.testing.assert_allclose(prof["relative_position"], [0, 1 / 3, 2 / 3, 1])
    assert prof["vertebra"].tolist() == [1, 2, 3, 4]


def test_species_summary_means_and_sds():
    # species X has specimens [2,4] (n=2, max diff 1.0) and [1,1.5,2] (n=3, max diff 0.5):
    # n_vertebrae mean 2.5, sd = sqrt(((2-2.5)^2 + (3-2.5)^2)/1) = sqrt(0.5);
    # max_neighbour_diff mean 0.75, sd = sqrt(2 * 0.25^2) = 0.353553...
    df = tidy({"a": [2, 4], "b": [1, 1.5, 2], "c": [1, 2, 1]}, species={"a": "X", "b": "X", "c": "Y"})
    s = species_summary(specimen_metrics(df)).set_index("species")
    assert s.loc["X", "n_specimens"] == 2 and s.loc["Y", "n_specimens"] == 1
    assert s.loc["X", "n_vertebrae_mean"] == pytest.approx(2.5)
    assert s.loc["X", "n_vertebrae_sd"] == pytest.approx(math.sqrt(0.5))
    assert s.loc["X", "max_neighbour_diff_mean"] == pytest.approx(0.75)
    assert s.loc["X", "max_neighbour_diff_sd"] == pytest.approx(math.sqrt(2 * 0.25**2))
    assert math.isnan(s.loc["Y", "max_neighbour_diff_sd"])


def test_species_in_two_groups_is_rejected():
    df = tidy({"a": [1, 2], "b": [1, 2]}, species={"a": "X", "b": "X"},
              groups={"a": "inertial_manoeuvrer", "b": "non_specialist"})
    with pytest.raises(ValueError, match="more than one group"):
        species_summary(specimen_metrics(df))


def test_lengths_of():
    df = tidy({"A": [2, 3, 5], "B": [1, 1]}).sample(frac=1.0, random_state=1)
    out = lengths_of(df, "A")
    assert isinstance(out, np.ndarray) and out.tolist() == [2.0, 3.0, 5.0]
    with pytest.raises(KeyError, match="available"):
        lengths_of(df, "nope")
