"""The one-row-per-specimen layout (columns Ca1 ... CaN, the vertebra number from the header), as biologists write it.

Before this change such a sheet was rejected with "no header row recognised" and no hint.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from test_specimens_support import write_csv, write_xlsx

from tailmorph.specimens import SpecimenWarning, check_specimens, lengths_of, load_specimens, specimen_metrics
from tailmorph.specimens.read.columns import vertebra_header


def locs(report):
    return {(p.sheet, p.row, p.column): p.message for p in report.errors}


def load_quiet(path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SpecimenWarning)
        return load_specimens(path)


def test_vertebra_numbers_come_from_the_headers_in_any_order_and_spelling(tmp_path):
    header = ["Species", "Specimen ID", "Group", "unit", "Ca1", "caudal 3", "Ca 2", "Ca_04 (mm)", "Notes"]
    rows = [
        header,
        ["Sciurus vulgaris", "SQ1", "arboreal", "mm", 3.1, 6.5, 4.2, 8.8, "left side"],
        ["Rattus norvegicus", "RAT1", "terrestrial", "cm", 0.31, 0.72, 0.45, None, None],  # a shorter series
    ]
    path = write_xlsx(tmp_path / "rows.xlsx", {"tails": rows})
    # RAT1's unit column says cm and the Ca_04 header says mm: they would disagree only on RAT1's Ca4, which is empty
    report = check_specimens(path)
    assert report.ok and not report.warnings, report.format()
    df = load_specimens(path)
    np.testing.assert_allclose(lengths_of(df, "SQ1"), [3.1, 4.2, 6.5, 8.8])
    np.testing.assert_allclose(lengths_of(df, "RAT1"), [3.1, 4.5, 7.2])
    sq = df[df.specimen == "SQ1"].set_index("vertebra")
    # located at the cell each length was read from
    assert (sq.loc[2, "sheet"], sq.loc[2, "row"], sq.loc[2, "column"]) == ("tails", 2, "G")
    assert (sq.loc[3, "column"], sq.loc[4, "column"]) == ("F", "H")
    assert sq.loc[1, "notes"] == "left side" and sq.loc[1, "group"] == "arboreal"
    assert specimen_metrics(df).set_index("specimen").loc["RAT1", "n_vertebrae"] == 3


def test_problems_in_a_specimen_row_are_located(tmp_path):
    rows = [
        ["specimen", "species", "Ca1", "Ca2", "Ca3", "Ca4"],
        ["A", "Genus a", 5.0, None, 7.0, None],  # row 2: empty Ca2 between measured vertebrae (D2)
        ["B", "Genus b", 5.0, "abc", 7.0, 7.5],  # row 3: text length (D3)
        ["A", "Genus a", 5.0, 6.0, 7.0, None],  # row 4: A has a second row (A4)
        ["C", "Genus c", None, None, None, None],  # row 5: no lengths (A5)
        [None, "Genus d", 5.0, 6.0, 7.0, None],  # row 6: no specimen id (A6)
    ]
    found = locs(check_specimens(write_xlsx(tmp_path / "bad.xlsx", {"s": rows})))
    expected = {("s", 2, "D"): "empty length cell (Ca2)", ("s", 3, "D"): "not a number",
                ("s", 4, "A"): "second row", ("s", 5, "A"): "no lengths", ("s", 6, "A"): "empty specimen id"}
    for where, words in expected.items():
        assert where in found and words in found[where], (where, found.get(where), found)


def test_header_numbering_problems_are_reported_at_the_header(tmp_path):
    rows = [["specimen", "species", "Ca2", "Ca3", "Ca5", "Ca3"], ["A", "Genus a", 5.0, 6.0, 7.0, 8.0]]
    found = locs(check_specimens(write_xlsx(tmp_path / "h.xlsx", {"s": rows})))
    assert "no Ca1 column" in found[("s", 1, "C")]
    assert "skips Ca4" in found[("s", 1, "E")]
    assert "Ca3 has two columns" in found[("s", 1, "F")]
    assert not any(k[1] != 1 for k in found)  # reported once, at the header, not again for each specimen


def test_bare_c_headers_are_caudal_alone_and_cervical_next_to_other_regions(tmp_path):
    assert vertebra_header("C3") == ("bare_c", 3, None) and vertebra_header("Cd 3") == ("caudal", 3, None)
    alone = write_csv(tmp_path / "c.csv", [["specimen", "species", "C1", "C2", "C3"], ["A", "Genus a", 5, 6, 7]])
    report = check_specimens(alone)
    assert report.ok and any("read as caudal vertebrae Ca1, Ca2" in w.message for w in report.warnings)
    assert lengths_of(load_quiet(alone), "A").tolist() == [5.0, 6.0, 7.0]
    mixed = write_csv(tmp_path / "m.csv", [["specimen", "species", "C1", "Ca1", "Ca2", "Ca3"],
                                           ["A", "Genus a", 9.0, 5, 6, 7]])
    report = check_specimens(mixed)
    assert report.ok and any("read as a cervical vertebra" in w.message and w.column == "C" for w in report.warnings)
    assert lengths_of(load_quiet(mixed), "A").tolist() == [5.0, 6.0, 7.0]


def test_attributes_may_come_from_a_metadata_sheet_and_a_units_row(tmp_path):
    rows = [["specimen", "Ca1", "Ca2", "Ca3"], [None, "cm", "cm", "cm"], ["A", 0.5, 0.6, 0.7]]
    meta = [["specimen", "species", "group"], ["A", "Genus a", "glider"]]
    df = load_specimens(write_xlsx(tmp_path / "u.xlsx", {"rows": rows, "meta": meta}))
    np.testing.assert_allclose(lengths_of(df, "A"), [5.0, 6.0, 7.0])
    assert df["species"].iloc[0] == "Genus a" and df["group"].iloc[0] == "glider"


def test_a_sheet_without_a_specimen_column_gets_a_hint(tmp_path):
    report = check_specimens(write_csv(tmp_path / "x.csv", [["name", "Ca1", "Ca2"], ["A", 5, 6]]))
    assert not report.ok
    msg = report.errors[0].message
    assert "no header row recognised" in msg and "one row per specimen" in msg and "Ca1, Ca2" in msg
