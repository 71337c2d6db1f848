"""A group outside the two-group comparison (``aquatic``): accepted, measured, plotted, left out with a note (docs/model.md §7; README, "Example data")."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import openpyxl  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402
from typer.testing import CliRunner  # noqa: E402

from tailmorph.cli import app  # noqa: E402
from tailmorph.specimens import (  # noqa: E402
    ALL_GROUPS,
    AQUATIC,
    GROUPS,
    OTHER_GROUPS,
    check_specimens,
    compare_groups,
    load_specimens,
    plot_metric_by_group,
    plot_profiles,
    specimen_metrics,
    synthetic_specimens,
    write_template,
)
from tailmorph.specimens.schema import canonical_group  # noqa: E402

runner = CliRunner()


def _csv_with_aquatic(tmp_path, aquatic_label="aquatic"):
    """The first 3 + 3 SYNTHETIC specimens of each compared group, plus two specimens of a third group."""
    syn = synthetic_specimens()
    keep = pd.concat([syn[syn.group == g].drop_duplicates("specimen").specimen.head(3) for g in GROUPS])
    base = syn[syn.specimen.isin(keep)][["specimen", "species", "group", "vertebra", "length_mm", "source"]]
    extra = pd.DataFrame(
        [{"specimen": f"AQ-{k}", "species": f"cetacean {k}", "group": aquatic_label, "vertebra": v,
          "length_mm": 30.0 - v * (1 + k), "source": "field notes"} for k in (1, 2) for v in range(1, 8)]
    )
    path = tmp_path / "mixed.csv"
    pd.concat([base, extra]).to_csv(path, index=False)
    return path, base


def test_aquatic_label_and_aliases_are_accepted():
    assert AQUATIC in ALL_GROUPS and AQUATIC in OTHER_GROUPS and AQUATIC not in GROUPS
    for spelling in ("aquatic", "Aquatic tail", "AQ", "swimmer"):
        assert canonical_group(spelling) == AQUATIC
    assert canonical_group("arboreal") is None


def test_a_label_outside_the_built_in_ones_is_accepted_without_errors(tmp_path):
    # Today's main refused 'arboreal' with one error per row plus a contradictory "no group given".
    p = tmp_path / "own.csv"
    p.write_text("specimen,species,group,vertebra,length_mm\nA,Genus a,arboreal,Ca1,6.0\nA,Genus a,Arboreal ,Ca2,6.5\n"
                 "B,Genus b,IM,Ca1,5.0\nB,Genus b,IM,Ca2,5.5\n")
    report = check_specimens(p)
    assert report.ok, report.format()
    df = load_specimens(p)
    # the first spelling names the group; a variant in case or spaces is the same group
    assert df.groupby("specimen")["group"].first().to_dict() == {"A": "arboreal", "B": "inertial_manoeuvrer"}


def test_comparison_leaves_aquatic_out_with_a_note_and_unchanged_statistics(tmp_path):
    path, base = _csv_with_aquatic(tmp_path, aquatic_label="AQ")
    df = load_specimens(path)
    assert set(df.group) == set(GROUPS) | {AQUATIC}
    metrics = specimen_metrics(df)
    assert len(metrics) == df.specimen.nunique()  # aquatic specimens get metrics too
    comp = compare_groups(metrics)
    assert comp.attrs["left_out"] == {AQUATIC: 2}
    assert comp.note.str.contains("left out of the two-group comparison").all()
    assert comp.note.str.contains("2 specimen\\(s\\) of 2 species in group 'aquatic'").all()
    # The test itself only sees the two compared groups: identical to the file without the aquatic rows.
    only_two = tmp_path / "two.csv"
    base.to_csv(only_two, index=False)
    reference = compare_groups(specimen_metrics(load_specimens(only_two)))
    cols = ["n_a", "n_b", "mean_a", "mean_b", "statistic", "df", "pval", "hedges_g"]
    pd.testing.assert_frame_equal(comp[cols], reference[cols])
    assert (reference.note == "").all() and reference.attrs["left_out"] == {}


def test_summarize_cli_prints_the_left_out_note(tmp_path):
    path, _ = _csv_with_aquatic(tmp_path)
    res = runner.invoke(app, ["specimens", "summarize", str(path)])
    assert res.exit_code == 0, res.output
    assert "aquatic" in res.output and "left out of the two-group comparison" in res.output


def test_plots_show_the_third_group(tmp_path):
    path, _ = _csv_with_aquatic(tmp_path)
    df = load_specimens(path)
    fig, (a1, a2) = plt.subplots(1, 2)
    plot_profiles(df, ax=a1)
    assert AQUATIC in [t.get_text() for t in a1.get_legend().get_texts()]
    plot_metric_by_group(specimen_metrics(df), "max_neighbour_diff", ax=a2)
    assert [t.get_text() for t in a2.get_xticklabels()] == list(ALL_GROUPS)
    plt.close(fig)


def test_template_offers_the_aquatic_group(tmp_path):
    path = write_template(tmp_path / "t.xlsx")
    wb = openpyxl.load_workbook(path)
    labels = [r[0] for r in wb["allowed_groups"].iter_rows(min_row=2, values_only=True)]
    assert labels == list(ALL_GROUPS)
    readme = " ".join(str(v) for row in wb["README"].iter_rows(values_only=True) for v in row if v)
    assert "aquatic" in readme and "left out" in readme
    validation = wb["long"].data_validations.dataValidation[0]
    assert all(g in validation.formula1 for g in ALL_GROUPS)
    assert not validation.showErrorMessage  # the drop-down offers the built-in labels and accepts any other


@pytest.mark.parametrize("level", ["species", "specimen"])
def test_only_aquatic_specimens_give_no_test_and_say_why(tmp_path, level):
    p = tmp_path / "aq.csv"
    rows = ["specimen,species,group,vertebra,length_mm"] + [f"W{k},whale {k},aquatic,{v},{20 - v}" for k in range(3) for v in range(1, 6)]
    p.write_text("\n".join(rows) + "\n")
    comp = compare_groups(specimen_metrics(load_specimens(p)), level=level)
    assert comp[["n_a", "n_b"]].eq(0).all().all() and comp.statistic.isna().all()
    assert comp.note.str.contains("no test").all() and comp.note.str.contains("3 specimen\\(s\\)").all()
