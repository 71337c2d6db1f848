"""Shipped data (SYNTHETIC example, template), the generator, plots and the CLI."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import openpyxl  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402
from typer.testing import CliRunner  # noqa: E402

from tailmorph.cli import app  # noqa: E402
from tailmorph.specimens import (  # noqa: E402
    GROUPS,
    SpecimenWarning,
    check_specimens,
    compare_groups,
    lengths_of,
    load_specimens,
    plot_metric_by_group,
    plot_profiles,
    specimen_metrics,
    synthetic_specimens,
    write_synthetic_workbook,
    write_template,
)
from tailmorph.specimens.read.columns import HEADER_ALIASES  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "data" / "specimens" / "synthetic_example_specimens.xlsx"
TEMPLATE = ROOT / "data" / "specimens" / "template.xlsx"
runner = CliRunner()


def test_synthetic_generator_is_seeded_and_plausible():
    a, b = synthetic_specimens(seed=5), synthetic_specimens(seed=5)
    pd.testing.assert_frame_equal(a, b)
    assert not synthetic_specimens(seed=6)["length_mm"].equals(a["length_mm"])
    df = synthetic_specimens()
    counts = df.groupby("specimen")["vertebra"].max()
    assert len(counts) == 19 and counts.between(16, 33).all()
    assert df["source"].str.contains("SYNTHETIC").all() and df.attrs["synthetic"]
    assert df["species"].str.startswith("synthetic species").all()  # placeholders, not real taxa
    m = specimen_metrics(df)
    # rise-plateau-fall: the longest vertebra is neither Ca1 nor the last one
    assert (m["longest_index"] > 1).all() and (m["longest_index"] < m["n_vertebrae"]).all()
    # group-dependent steepness: every manoeuvrer's max step exceeds the non-specialists' median
    im = m[m["group"] == GROUPS[0]]["max_neighbour_diff"]
    ns = m[m["group"] == GROUPS[1]]["max_neighbour_diff"]
    assert im.min() > ns.median()


def test_shipped_example_matches_the_generator_and_says_synthetic(tmp_path):
    assert "synthetic" in EXAMPLE.name
    wb = openpyxl.load_workbook(EXAMPLE, read_only=True)
    assert "SYNTHETIC" in str(next(wb["README"].iter_rows(values_only=True))[0])
    wb.close()
    report = check_specimens(EXAMPLE)
    assert report.ok and not report.warnings and report.n_specimens == 19
    shipped = load_specimens(EXAMPLE)
    assert shipped.attrs["synthetic"]
    regenerated = load_specimens(write_synthetic_workbook(tmp_path / "synthetic_again.xlsx"))
    cols = ["specimen", "species", "group", "family", "vertebra", "length_mm", "source", "sheet", "row", "column"]
    pd.testing.assert_frame_equal(shipped[cols], regenerated[cols])
    pd.testing.assert_frame_equal(shipped[cols], synthetic_specimens()[cols])


def test_template_documents_every_column_and_accepts_filled_layouts(tmp_path):
    wb = openpyxl.load_workbook(TEMPLATE)
    assert {"README", "long", "per_specimen", "wide", "wide_metadata", "allowed_groups"} <= set(wb.sheetnames)
    readme = " ".join(str(v) for row in wb["README"].iter_rows(values_only=True) for v in row if v)
    for col in ("specimen", "species", "group", "family", "vertebra", "length_mm", "source", "notes", "unit"):
        assert col in readme
    for g in GROUPS:
        assert g in readme
    # fill both layouts of a fresh template and load it
    path = write_template(tmp_path / "t.xlsx")
    wb = openpyxl.load_workbook(path)
    for v, L in enumerate([4.0, 5.0, 4.5], start=1):
        wb["long"].append(["L1", "Genus a", "non_specialist", "Muridae", f"Ca{v}", L, "me", None])
    ws = wb["wide"]
    ws["B1"], ws["C1"], ws["D1"] = "W1", "W2", None
    ws["D2"] = None
    for r, (x, y) in enumerate([(10.0, 5.0), (15.0, 7.5)], start=3):
        ws.cell(row=r, column=2, value=x)
        ws.cell(row=r, column=3, value=y)
    wb["wide_metadata"].append(["W1", "Genus b", "IM", None, "me", None])
    wb["wide_metadata"].append(["W2", "Genus c", "inertial_manoeuvrer", None, "me", None])
    wb.save(path)
    with pytest.warns(SpecimenWarning, match="no data rows; it was skipped"):  # the unused per_specimen sheet
        df = load_specimens(path)
    assert lengths_of(df, "L1").tolist() == [4.0, 5.0, 4.5]
    assert lengths_of(df, "W2").tolist() == [5.0, 7.5]
    assert set(df["group"]) == set(GROUPS)
    assert "centrum length" in HEADER_ALIASES["length"]


def test_template_with_only_the_per_specimen_sheet_filled_loads(tmp_path):
    path = write_template(tmp_path / "t.xlsx")
    wb = openpyxl.load_workbook(path)
    ws = wb["per_specimen"]
    header = [c.value for c in ws[1]]
    assert header[:7] == ["specimen", "species", "group", "family", "unit", "source", "notes"]
    assert header[7:10] == ["Ca1", "Ca2", "Ca3"]
    ws.append(["MVZ 1", "Genus a", "arboreal", "Sciuridae", "cm", "me", None, 0.31, 0.34, 0.42])
    ws.append(["MVZ 2", "Genus b", None, None, "mm", "me", None, 2.5, 3.0, 3.5, 4.0])
    wb.save(path)
    report = check_specimens(path)
    assert report.ok, report.format()
    skipped = {w.sheet for w in report.warnings if "skipped" in w.message}
    assert skipped == {"long", "wide", "wide_metadata"}
    df = load_quiet(path)
    assert lengths_of(df, "MVZ 1").tolist() == pytest.approx([3.1, 3.4, 4.2])
    assert lengths_of(df, "MVZ 2").tolist() == [2.5, 3.0, 3.5, 4.0]
    groups = df.drop_duplicates("specimen").set_index("specimen")["group"]
    assert groups["MVZ 1"] == "arboreal" and pd.isna(groups["MVZ 2"])  # MVZ 2: no group


def test_blank_template_says_it_has_no_lengths():
    report = check_specimens(TEMPLATE)
    assert [e.message for e in report.errors] == ["no lengths found in any sheet"]
    assert len([w for w in report.warnings if "skipped" in w.message]) == 4


def load_quiet(path):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SpecimenWarning)
        return load_specimens(path)


def test_plots_take_and_return_axes():
    df = synthetic_specimens()
    fig, (a1, a2) = plt.subplots(1, 2)
    assert plot_profiles(df, ax=a1) is a1
    assert len(a1.get_lines()) >= 19 and "SYNTHETIC" in a1.get_title()
    m = specimen_metrics(df)
    assert plot_metric_by_group(m, "max_neighbour_diff", ax=a2) is a2
    assert [t.get_text() for t in a2.get_xticklabels()] == list(GROUPS)
    assert plot_profiles(df).figure is not fig  # ax=None makes a new figure
    with pytest.raises(ValueError, match="no column"):
        plot_metric_by_group(m, "nope", ax=a2)
    plt.close("all")


def test_cli_summarize_synthetic_example(tmp_path):
    out = tmp_path / "metrics.csv"
    res = runner.invoke(app, ["specimens", "summarize", str(EXAMPLE), "-o", str(out)])
    assert res.exit_code == 0, res.output
    assert res.output.lstrip().startswith("=") and "SYNTHETIC DATA" in res.output.splitlines()[1]
    assert "Group comparison" in res.output and "max_neighbour_diff" in res.output
    metrics = pd.read_csv(out)
    assert len(metrics) == 19 and metrics["source"].str.contains("SYNTHETIC").all()
    expected = compare_groups(specimen_metrics(load_specimens(EXAMPLE)))
    t = expected.set_index("metric").loc["max_neighbour_diff", "statistic"]
    assert f"{t:.4g}" in res.output


def test_cli_check_exit_codes(tmp_path):
    res = runner.invoke(app, ["specimens", "check", str(EXAMPLE)])
    assert res.exit_code == 0 and "OK" in res.output
    bad = tmp_path / "bad.csv"
    bad.write_text("specimen,species,group,vertebra,length_mm\nA,Genus a,IM,Ca1,abc\nA,Genus a,IM,Ca2,2.0\n")
    res = runner.invoke(app, ["specimens", "check", str(bad)])
    assert res.exit_code == 1 and "row 2, column E (length_mm)" in res.output and "'abc'" in res.output
    res = runner.invoke(app, ["specimens", "summarize", str(bad)])
    assert res.exit_code == 1


def test_cli_summarize_real_looking_data_has_no_synthetic_banner(tmp_path):
    rows = ["specimen,species,group,vertebra,length_mm,source"]
    rng = np.random.default_rng(0)
    for k in range(6):
        g = "IM" if k < 3 else "NS"
        for v in range(1, 6):
            rows.append(f"S{k},sp{k},{g},{v},{2 + v * (1 + rng.random()):.2f},field notes")
    p = tmp_path / "real.csv"
    p.write_text("\n".join(rows) + "\n")
    res = runner.invoke(app, ["specimens", "summarize", str(p)])
    assert res.exit_code == 0, res.output
    assert "SYNTHETIC" not in res.output and "Group comparison" in res.output
