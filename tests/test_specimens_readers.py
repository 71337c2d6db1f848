"""Reading long/wide/metadata tables from xlsx and csv; every error collected and located."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from test_specimens_support import long_rows, write_csv, write_xlsx

from tailmorph.specimens import (
    TIDY_COLUMNS,
    SpecimenError,
    SpecimenWarning,
    check_specimens,
    lengths_of,
    load_specimens,
)


def locs(report_or_error):
    items = report_or_error.problems if isinstance(report_or_error, SpecimenError) else report_or_error.errors
    return {(p.sheet, p.row, p.column): p.message for p in items}


def load_quiet(path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SpecimenWarning)
        return load_specimens(path)


def test_long_layout_aliases_units_and_provenance(tmp_path):
    rows = [
        ["Catalogue No.", "Taxon", "Locomotor group", "Family", "Caudal vertebra", "Centrum length (cm)", "Source"],
        ["AMNH 1", "Genus alpha", "IM", "Fam", "Ca2", "0.35", "me"],  # text number, rows out of order
        ["AMNH 1", "Genus alpha", "IM", "Fam", "ca 01", 0.25, "me"],
        ["AMNH 1", "Genus alpha", "IM", "Fam", 3, 0.4, "me"],
    ]
    other = [["specimen", "species", "group", "vertebra", "length", "unit"],
             [12345.0, "Genus beta", "Non-specialist", 1, 6.0, "mm"],
             [12345.0, "Genus beta", "Non-specialist", 2, 0.8, "cm"]]
    path = write_xlsx(tmp_path / "m.xlsx", {"first": rows, "second": other})
    df = load_specimens(path)
    assert list(df.columns) == list(TIDY_COLUMNS)
    # cm -> mm: 0.25 cm = 2.5 mm etc.
    np.testing.assert_allclose(lengths_of(df, "AMNH 1"), [2.5, 3.5, 4.0])
    np.testing.assert_allclose(lengths_of(df, "12345"), [6.0, 8.0])  # numeric catalogue number -> "12345"
    a = df[df["specimen"] == "AMNH 1"].set_index("vertebra")
    assert a.loc[1, "row"] == 3 and a.loc[2, "row"] == 2 and a.loc[1, "column"] == "F"
    assert set(df["group"]) == {"inertial_manoeuvrer", "non_specialist"}
    assert a.loc[1, "family"] == "Fam" and a.loc[1, "source"] == "me" and a.loc[1, "sheet"] == "first"
    b = df[df["specimen"] == "12345"]
    assert b["family"].isna().all() and (b["source"] == "unspecified").all()
    assert df.attrs["synthetic"] is False


def test_wide_layout_with_metadata_and_unit_row(tmp_path):
    wide = [
        ["Caudal lengths (title)"],
        ["vertebra", "S1", "S2 (cm)"],
        ["unit", "mm", None],
        ["Ca1", 4.0, 0.6],
        ["Ca2", 5.0, 0.65],
        ["Ca3", 4.5, None],  # S2 has 2 vertebrae: trailing empty cells are fine
        ["Ca4", None, None],
    ]
    meta = [["specimen", "species", "group", "family", "source"],
            ["S1", "Genus a", "inertial_manoeuvrer", "F1", "collection X"],
            ["S2", "Genus b", "NS", None, "collection X"]]
    path = write_xlsx(tmp_path / "w.xlsx", {"wide": wide, "meta": meta, "README": [["specimen", "species"]]},
                      {"wide": ["A1:C1"]})
    df = load_specimens(path)
    np.testing.assert_allclose(lengths_of(df, "S1"), [4.0, 5.0, 4.5])
    np.testing.assert_allclose(lengths_of(df, "S2"), [6.0, 6.5])
    s2 = df[df["specimen"] == "S2"].set_index("vertebra")
    assert s2.loc[2, "row"] == 5 and s2.loc[2, "column"] == "C" and s2.loc[2, "group"] == "non_specialist"


def test_csv_long_and_semicolon_decimal_comma(tmp_path):
    data = {"X1": ("Genus a", "IM", [4.0, 6.0, 5.0])}
    p = write_csv(tmp_path / "a.csv", long_rows(data))
    df = load_specimens(p)
    assert lengths_of(df, "X1").tolist() == [4.0, 6.0, 5.0] and df["sheet"].iloc[0] == "a.csv"
    rows = [["specimen", "species", "group", "vertebra", "length_mm"],
            ["X1", "Genus a", "IM", 1, "5,5"], ["X1", "Genus a", "IM", 2, "6,25"]]
    p = write_csv(tmp_path / "b.csv", rows, delimiter=";")
    assert lengths_of(load_specimens(p), "X1").tolist() == [5.5, 6.25]


def test_wide_and_metadata_blocks_in_one_csv(tmp_path):
    rows = [["vertebra", "S1"], [1, 5.0], [2, 5.2], [], ["specimen", "species", "group"], ["S1", "Genus a", "IM"]]
    with pytest.warns(SpecimenWarning, match="assumed mm"):
        df = load_specimens(write_csv(tmp_path / "one.csv", rows))
    assert lengths_of(df, "S1").tolist() == [5.0, 5.2] and df["species"].iloc[0] == "Genus a"


def test_all_errors_reported_in_one_pass(tmp_path):
    good = long_rows({"A": ("Genus a", "IM", [20.0, 30.0, 40.0])})
    bad = [
        ["specimen", "species", "group", "vertebra", "length_mm"],
        ["B", "Genus b", "arboreal", "Ca1", 20.0],  # row 2: a user-defined group label: fine
        # row 3: the group disagrees with row 2 (C3)
        ["B", "Genus b", "IM", "Ca2", "abc"],  # row 3: text length (E3)
        ["B", "Genus b", "IM", "Ca3", 0],  # row 4: length <= 0 (E4)
        ["B", "Genus b", "IM", "Ca3", 30.0],  # row 5: duplicate Ca3 (E5)
        ["C", "Genus c", "NS", "Ca2", 20.0],  # row 6: no Ca1 (E6)
        ["C", "Genus c", "NS", "Ca3", 20.0],
        ["D", "Genus d", "NS", "Ca1", 20.0],
        ["D", "Genus d", "NS", "Ca3", 20.0],  # row 9: Ca2 skipped (E9)
        ["E", "Genus e", "NS", "T4", 20.0],  # row 10: not a caudal label (D10)
        ["F", "Genus f", "NS", "Ca1", None],  # row 11: empty length (E11)
    ]
    no_len = [["specimen", "species", "group", "vertebra"], ["G", "Genus g", "IM", 1]]
    path = write_xlsx(tmp_path / "bad.xlsx", {"good": good, "bad": bad, "nolen": no_len, "empty": []})
    with pytest.raises(SpecimenError) as info:
        load_quiet(path)
    err = info.value
    assert isinstance(err, ValueError)
    found = locs(err)
    expected = {
        ("bad", 3, "C"): "group 'IM' here, but 'arboreal' at sheet 'bad' row 2",
        ("bad", 3, "E"): "not a number",
        ("bad", 4, "E"): "> 0",
        ("bad", 5, "E"): "twice",
        ("bad", 6, "E"): "no Ca1",
        ("bad", 9, "E"): "skipped",
        ("bad", 10, "D"): "not a caudal label",
        ("bad", 11, "E"): "empty length",
        ("nolen", 1, "length"): "required column 'length'",
        ("empty", None, None): "empty",
    }
    for where, words in expected.items():
        assert where in found and words in found[where], (where, found.get(where))
    assert ("bad", 2, "C") not in found  # any label is accepted
    assert not any("no group" in m for m in found.values())
    assert all(p.file == str(path) for p in err.problems)
    assert "bad.xlsx" in str(err) and "row 3" in str(err)
    # the report gives the same errors without raising
    report = check_specimens(path)
    assert not report.ok and set(locs(report)) == set(found)
    frame = report.to_frame()
    assert list(frame.columns) == ["severity", "file", "sheet", "row", "column", "header", "specimen", "message"]
    assert (frame["severity"] == "error").sum() == len(err.problems)


def test_conflicts_between_rows_and_units(tmp_path):
    rows = [["specimen", "species", "group", "vertebra", "length (mm)", "unit"],
            ["A", "Genus a", "IM", 1, 2.0, None],
            ["A", "Genus z", "IM", 2, 2.0, None],  # species disagrees (B3)
            ["A", "Genus a", "NS", 3, 2.0, None],  # group disagrees (C4)
            ["A", "Genus a", "IM", 4, 2.0, "cm"],  # unit column says cm, header says mm (E5)
            ["A", "Genus a", "IM", 5, "2 cm", None]]  # the cell says cm (E6)
    report = check_specimens(write_xlsx(tmp_path / "c.xlsx", {"s": rows}))
    found = locs(report)
    assert "Genus a" in found[("s", 3, "B")] and "'IM'" in found[("s", 4, "C")]
    assert "conflicting units" in found[("s", 5, "E")] and "conflicting units" in found[("s", 6, "E")]


def test_merged_length_cell_is_an_error_but_merged_species_is_fine(tmp_path):
    rows = long_rows({"A": ("Genus a", "IM", [20.0, 30.0, 40.0])})
    rows[2][1] = rows[3][1] = None  # species merged B2:B4
    rows[2][4] = None  # length merged E2:E3 (E3, Ca2, is the continuation)
    path = write_xlsx(tmp_path / "m.xlsx", {"s": rows}, {"s": ["B2:B4", "E2:E3"]})
    found = locs(check_specimens(path))
    assert list(found) == [("s", 3, "E")] and "merged range E2:E3" in found[("s", 3, "E")]


@pytest.mark.parametrize(
    "name, content, words",
    [
        ("x.xlsx", b"this is not a zip file", "holds plain text"),
        ("x.xlsx", b"\xd0\xcf\x11\xe0\xa1\xb1\x1a\xe1" + b"\0" * 64 + "EncryptedPackage".encode("utf-16-le"),
         "password-protected"),
        ("x.xls", b"\xd0\xcf\x11\xe0\xa1\xb1\x1a\xe1" + b"\0" * 64, "legacy"),
        ("x.ods", b"whatever", "unsupported"),
    ],
)
def test_unreadable_files(tmp_path, name, content, words):
    # The encrypted case is a minimal stand-in: an OLE2 signature plus the "EncryptedPackage" stream name,
    # which is what Excel writes around a password-protected workbook (no encryption library is needed).
    path = tmp_path / name
    path.write_bytes(content)
    report = check_specimens(path)
    assert not report.ok and len(report.errors) == 1
    e = report.errors[0]
    assert words in e.message and e.file == str(path) and e.row is None
    with pytest.raises(SpecimenError, match=words):
        load_specimens(path)


def test_missing_file():
    report = check_specimens("/nonexistent/file.xlsx")
    assert not report.ok and "not found" in report.errors[0].message


def test_suspicious_values_warn_and_are_kept(tmp_path):
    # Ca4 = 40 mm between 4.1 and 4.3 mm: ~10x both neighbours -> "far longer" + "decimal point"
    lengths = [3.0, 3.5, 4.1, 40.0, 4.3, 3.0]
    path = write_xlsx(tmp_path / "s.xlsx", {"s": long_rows({"A": ("Genus a", "IM", lengths)})})
    with pytest.warns(SpecimenWarning, match="decimal point"):
        df = load_specimens(path)
    assert lengths_of(df, "A").tolist() == lengths  # never silently edited
    report = check_specimens(path)
    assert report.ok and len(report.warnings) == 1
    w = report.warnings[0]
    assert (w.sheet, w.row, w.column, w.specimen) == ("s", 5, "E", "A") and "Ca4" in w.message


def test_no_unit_and_hidden_sheet_warnings(tmp_path):
    import openpyxl

    rows = long_rows({"A": ("Genus a", "IM", [20.0, 25.0, 30.0])})
    rows[0][4] = "length"
    path = write_xlsx(tmp_path / "u.xlsx", {"s": rows})
    wb = openpyxl.load_workbook(path)
    wb["s"].sheet_state = "hidden"
    wb.create_sheet("visible").append(["nothing to see"])
    wb.save(path)
    report = check_specimens(path)
    messages = [w.message for w in report.warnings]
    assert any("assumed mm" in m for m in messages) and any("hidden" in m for m in messages)
    assert any("no header row" in e.message and e.sheet == "visible" for e in report.errors)


def test_missing_species_column_without_metadata(tmp_path):
    rows = [["specimen", "group", "vertebra", "length_mm"], ["A", "IM", 1, 12.0]]
    found = locs(check_specimens(write_xlsx(tmp_path / "g.xlsx", {"s": rows})))
    # the error lists every accepted spelling of the missing column
    assert "required column 'species'" in found[("s", 1, "species")]
    assert "'species', 'taxon', 'species name', 'binomial'" in found[("s", 1, "species")]
    # ... but a metadata sheet may supply it
    meta = [["specimen", "species"], ["A", "Genus a"]]
    with pytest.warns(SpecimenWarning, match="only 1 vertebra"):
        df = load_specimens(write_xlsx(tmp_path / "g2.xlsx", {"s": rows, "meta": meta}))
    assert df["species"].tolist() == ["Genus a"] and df["group"].tolist() == ["inertial_manoeuvrer"]


def test_units_rows_that_disagree_are_errors_in_every_layout(tmp_path):
    """A units row may declare a column's unit; disagreeing with the header, or with an earlier units row, is an error."""
    long = [["specimen", "species", "group", "vertebra", "length (mm)"],
            [None, None, None, None, "cm"],  # units row under the header: disagrees with (mm) (E2)
            ["A", "Genus a", "IM", 1, 2.0]]
    per = [["specimen", "species", "group", "Ca1 (mm)", "Ca2"],
           [None, None, None, "cm", "mm"],  # D2 disagrees with the header; E2 declares mm
           [None, None, None, None, "cm"],  # E3 disagrees with the units row above
           ["B", "Genus b", "IM", 2.0, 2.5]]
    wide = [["vertebra", "S1 (mm)", "S2"],
            ["unit", "cm", "mm"],  # B2 disagrees with the header; C2 declares mm
            ["Ca1", 4.0, 5.0],
            ["Ca2", 5.0, 6.0],
            ["unit", None, "cm"]]  # C5: a labelled units row disagreeing with the one above
    report = check_specimens(write_xlsx(tmp_path / "u.xlsx", {"long": long, "per": per, "wide": wide}))
    found = locs(report)
    in_header = "the units row disagrees with the unit in the header"
    earlier = "the units row disagrees with the unit of an earlier units row"
    assert found[("long", 2, "E")] == in_header and found[("per", 2, "D")] == in_header
    assert found[("per", 3, "E")] == earlier and found[("wide", 5, "C")] == earlier
    assert found[("wide", 2, "B")] == in_header
    assert ("per", 2, "E") not in found and ("wide", 2, "C") not in found  # a first declaration is no conflict
    wide_issue = next(p for p in report.errors if (p.sheet, p.row, p.column) == ("wide", 5, "C"))
    assert wide_issue.specimen == "S2" and wide_issue.header == "S2"
