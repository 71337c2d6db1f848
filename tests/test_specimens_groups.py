"""Groups as biologists use them: optional, any labels, the two-group test for any pair, a k-group test for more.

Expected statistics come from scipy called directly on the same numbers, or from a
hand computation written out in the test.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402
from scipy import stats as sps  # noqa: E402
from typer.testing import CliRunner  # noqa: E402

from tailmorph.cli import app  # noqa: E402
from tailmorph.specimens import (  # noqa: E402
    check_specimens,
    compare_groups,
    compare_many_groups,
    group_labels,
    load_specimens,
    plot_metric_by_group,
    plot_profiles,
    specimen_metrics,
)

runner = CliRunner()


def tails_csv(tmp_path, groups: dict, name="tails.csv", with_group=True):
    """One specimen (and species) per entry of ``{group: [peak, ...]}``; each a 6-vertebra rise-and-fall, mm."""
    rows = ["specimen,species," + ("group," if with_group else "") + "vertebra,length_mm"]
    k = 0
    for g, peaks in groups.items():
        for peak in peaks:
            profile = [3.0, 3.0 + peak / 2, 3.0 + peak, 3.0 + peak, 3.0 + peak / 3, 2.5 + k % 3]
            for v, L in enumerate(profile, start=1):
                rows.append(f"S{k},species {k}," + (f"{g}," if with_group else "") + f"{v},{L:.3f}")
            k += 1
    path = tmp_path / name
    path.write_text("\n".join(rows) + "\n")
    return path


def test_without_groups_everything_but_the_group_test_works(tmp_path):
    path = tails_csv(tmp_path, {"-": [2.0, 4.0, 6.0]}, with_group=False)
    report = check_specimens(path)
    assert report.ok and not report.warnings, report.format()  # today: "required column 'group' not found"
    df = load_specimens(path)
    assert df["group"].isna().all()
    m = specimen_metrics(df)
    assert len(m) == 3 and m["group"].isna().all() and group_labels(m) == []
    fig, (a1, a2) = plt.subplots(1, 2)
    plot_profiles(df, ax=a1)
    assert len(a1.get_lines()) == 3 and a1.get_legend() is None
    plot_metric_by_group(m, "max_neighbour_diff", ax=a2)
    assert [t.get_text() for t in a2.get_xticklabels()] == ["no group"]
    plt.close(fig)
    with pytest.raises(ValueError, match="needs groups"):
        compare_groups(m)
    with pytest.raises(ValueError, match="needs groups"):
        compare_many_groups(m)
    res = runner.invoke(app, ["specimens", "summarize", str(path)])
    assert res.exit_code == 0, res.output
    assert "No group test: no specimen has a group" in res.output and "Per-specimen metrics" in res.output


def test_any_two_labels_get_welch_and_specimens_without_a_group_are_left_out(tmp_path):
    path = tails_csv(tmp_path, {"arboreal": [6.0, 7.5, 9.0, 8.0], "terrestrial": [2.0, 3.0, 2.5]})
    text = path.read_text().replace("S0,species 0,arboreal", "S0,species 0,")  # S0 has no group
    path.write_text(text)
    report = check_specimens(path)
    assert report.ok and any("no group given" in w.message and w.specimen == "S0" for w in report.warnings)
    m = specimen_metrics(load_specimens(path))
    comp = compare_groups(m).set_index("metric")
    row = comp.loc["max_neighbour_diff"]
    assert (row["group_a"], row["group_b"]) == ("arboreal", "terrestrial")
    x = m.set_index("specimen")["max_neighbour_diff"]
    ref = sps.ttest_ind(x[["S1", "S2", "S3"]], x[["S4", "S5", "S6"]], equal_var=False)
    assert row["statistic"] == pytest.approx(ref.statistic, rel=1e-12) and row["pval"] == pytest.approx(ref.pvalue)
    assert "1 specimen(s) of 1 species without a group" in row["note"]
    assert comp.attrs["left_out"] == {"(no group)": 1}
    swapped = compare_groups(m, groups=("Terrestrial", "arboreal")).set_index("metric").loc["max_neighbour_diff"]
    assert swapped["statistic"] == pytest.approx(-ref.statistic) and swapped["group_a"] == "terrestrial"
    with pytest.raises(ValueError, match="no specimen in group 'gliders'"):
        compare_groups(m, groups=("arboreal", "gliders"))
    res = runner.invoke(app, ["specimens", "summarize", str(path), "--groups", "terrestrial,arboreal"])
    assert res.exit_code == 0 and "a = terrestrial, b = arboreal" in res.output


def test_more_than_two_groups_get_anova_and_kruskal_wallis(tmp_path):
    peaks = {"arboreal": [6.0, 7.5, 9.0], "terrestrial": [2.0, 3.0, 2.5, 3.5], "glider": [4.0, 5.5, 4.5]}
    path = tails_csv(tmp_path, peaks)
    m = specimen_metrics(load_specimens(path))
    assert group_labels(m) == ["arboreal", "terrestrial", "glider"]
    with pytest.raises(ValueError, match="3 groups present.*compare_many_groups"):
        compare_groups(m)
    comp = compare_many_groups(m)
    x = m.set_index("specimen")["max_neighbour_diff"]
    samples = [x[m.set_index("specimen")["group"] == g].to_numpy() for g in peaks]
    anova = comp[(comp.metric == "max_neighbour_diff") & (comp.test == "anova")].iloc[0]
    ref = sps.f_oneway(*samples)
    assert anova["statistic"] == pytest.approx(ref.statistic) and anova["pval"] == pytest.approx(ref.pvalue)
    assert (anova["df"], anova["df_denom"], anova["k"], anova["n"]) == (2, 7, 3, 10)
    allv = np.concatenate(samples)
    ss_b = sum(len(s) * (s.mean() - allv.mean()) ** 2 for s in samples)
    assert anova["effect_size"] == pytest.approx(ss_b / ((allv - allv.mean()) ** 2).sum())  # eta²
    kw = comp[(comp.metric == "max_neighbour_diff") & (comp.test == "kruskal")].iloc[0]
    ref = sps.kruskal(*samples)
    assert kw["statistic"] == pytest.approx(ref.statistic) and kw["pval"] == pytest.approx(ref.pvalue)
    assert kw["df"] == 2 and np.isnan(kw["df_denom"]) and kw["effect_size"] == pytest.approx(ref.statistic / 9)
    assert anova["n_per_group"] == "arboreal: 3; terrestrial: 4; glider: 3"
    # two of the three, chosen by the user: Welch on those, the third left out with a note
    two = compare_groups(m, groups=("arboreal", "glider"))
    assert two.attrs["left_out"] == {"terrestrial": 4} and two.note.str.contains("terrestrial").all()
    res = runner.invoke(app, ["specimens", "summarize", str(path)])
    assert res.exit_code == 0, res.output
    assert "Group comparison of 3 groups (one-way ANOVA" in res.output and "kruskal" in res.output
    res = runner.invoke(app, ["specimens", "summarize", str(path), "--groups", "arboreal"])
    assert res.exit_code == 2 and "--groups" in res.output


def test_k_group_test_without_variation_says_so():
    m = pd.DataFrame({"specimen": list("abcdef"), "species": list("abcdef"), "group": list("xxyyzz"),
                      "max_neighbour_diff": [1.0] * 6, "n_vertebrae": [20, 20, 21, 21, 22, 22]})
    comp = compare_many_groups(m).set_index(["metric", "test"])
    assert comp.loc[("max_neighbour_diff", "anova"), "note"].startswith("no variation at all")
    assert np.isnan(comp.loc[("max_neighbour_diff", "kruskal"), "statistic"])
    assert comp.loc[("n_vertebrae", "anova"), "note"] == "no variation within the groups: no F test"
    assert comp.loc[("n_vertebrae", "kruskal"), "pval"] == pytest.approx(sps.kruskal([20, 20], [21, 21], [22, 22]).pvalue)


def test_the_missing_column_error_lists_every_accepted_name(tmp_path):
    path = tmp_path / "nospec.csv"
    path.write_text("taxon,group,vertebra,length_mm\nGenus a,IM,1,5\nGenus a,IM,2,6\n")
    e = [e for e in check_specimens(path).errors if e.column == "specimen"]
    assert len(e) == 1 and e[0].row == 1
    for alias in ("'specimen'", "'catalogue number'", "'museum number'", "'voucher'", "'id'"):
        assert alias in e[0].message
