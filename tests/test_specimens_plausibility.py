"""Units stated or inferred, and magnitudes checked against a mammal's caudal series: a units slip is refused.

Before this change lengths in metres under a millimetre header loaded silently (a
squirrel tail summing to 0.0479 mm) and a 1e9 mm centrum was only a warning.
"""

from __future__ import annotations

import warnings

import numpy as np
import openpyxl
import pytest
from test_specimens_support import write_csv, write_xlsx
from typer.testing import CliRunner

from tailmorph.cli import app
from tailmorph.specimens import (
    BOUNDS,
    MammalBounds,
    SpecimenError,
    SpecimenWarning,
    check_specimens,
    lengths_of,
    load_specimens,
)
from tailmorph.specimens.examples import example_path
from tailmorph.specimens.read.plausibility import implausibilities, is_plausible

runner = CliRunner()
#: A red squirrel's first seven caudal centra, mm (a rise towards the mid-tail).
SQUIRREL_MM = [3.1, 4.2, 6.5, 8.8, 9.1, 9.0, 7.2]
#: A rat's first five caudal centra, mm.
RAT_MM = [3.1, 4.5, 7.2, 8.1, 8.0]


def long_file(tmp_path, specimens: dict, header="length_mm", name="tails.xlsx"):
    """A long-layout workbook ``{specimen: [lengths as written]}``; the lengths are in column E."""
    rows = [["specimen", "species", "group", "vertebra", header]]
    for spec, lengths in specimens.items():
        rows += [[spec, f"species of {spec}", "arboreal", f"Ca{v}", x] for v, x in enumerate(lengths, start=1)]
    return write_xlsx(tmp_path / name, {"caudal": rows})


def only_problem(path, specimen):
    with pytest.raises(SpecimenError) as info:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", SpecimenWarning)
            load_specimens(path)
    mine = [p for p in info.value.problems if p.specimen == specimen]
    assert len(mine) == 1, [str(p) for p in info.value.problems]
    return mine[0]


def test_metres_under_a_millimetre_header_are_refused_with_the_fix(tmp_path):
    path = long_file(tmp_path, {"SQ1": [x / 1000 for x in SQUIRREL_MM], "RAT1": RAT_MM})
    p = only_problem(path, "SQ1")
    # located: file, sheet, the specimen's first length cell, the column and its header
    assert (p.file, p.sheet, p.row, p.column, p.header) == (str(path), "caudal", 2, "E", "length_mm")
    assert "declared in mm" in p.message and "values look like metres" in p.message
    assert "use unit m" in p.message and "multiply them by 1000" in p.message
    assert "--allow-implausible" in p.message
    assert check_specimens(path).errors == [p]  # the rat in mm is fine


def test_centimetres_under_a_millimetre_header_are_refused(tmp_path):
    p = only_problem(long_file(tmp_path, {"RAT1": [x / 10 for x in RAT_MM]}), "RAT1")
    assert "values look like centimetres" in p.message and "multiply them by 10" in p.message


def test_millimetres_under_a_centimetre_header_are_refused(tmp_path):
    # a dolphin's caudal centra in mm (28-60 mm) typed under a cm header: 28-60 cm each, over 10 m in all
    dolphin_mm = [28.0, 35.0, 42.0, 50.0, 55.0, 60.0, 58.0, 52.0] * 3
    p = only_problem(long_file(tmp_path, {"D1": dolphin_mm}, header="length (cm)"), "D1")
    assert "declared in cm" in p.message and "values look like millimetres" in p.message
    assert "divide them by 10" in p.message


def test_a_1e9_value_is_an_error_at_its_cell_not_a_warning(tmp_path):
    path = long_file(tmp_path, {"BIG": [3.1, 1e9, 5.0, 5.0]})
    report = check_specimens(path)
    assert not report.ok
    cell = [e for e in report.errors if e.row == 3]
    assert len(cell) == 1 and (cell[0].column, cell[0].specimen) == ("E", "BIG")
    assert "Ca2 is 1e+09 mm, longer than any mammal's caudal centrum" in cell[0].message
    assert not any("look like" in e.message for e in report.errors)  # no unit explains one wild value
    res = runner.invoke(app, ["specimens", "summarize", str(path)])
    assert res.exit_code == 1 and "longer than any mammal" in res.output  # nothing written, rc 1


def test_the_override_keeps_the_values_as_warnings(tmp_path):
    written = [x / 1000 for x in SQUIRREL_MM]
    path = long_file(tmp_path, {"SQ1": written})
    report = check_specimens(path, allow_implausible=True)
    assert report.ok and any("values look like metres" in w.message and "allowed" in w.message
                             for w in report.warnings)
    with pytest.warns(SpecimenWarning, match="values look like metres"):
        df = load_specimens(path, allow_implausible=True)
    assert lengths_of(df, "SQ1").tolist() == written  # kept as written, never rescaled
    assert runner.invoke(app, ["specimens", "check", str(path)]).exit_code == 1
    res = runner.invoke(app, ["specimens", "check", str(path), "--allow-implausible"])
    assert res.exit_code == 0 and "values look like metres" in res.output
    res = runner.invoke(app, ["specimens", "summarize", str(path), "--allow-implausible"])
    assert res.exit_code == 0 and "Per-specimen metrics" in res.output


def test_metre_units_are_read_from_the_header_the_unit_column_and_the_cell(tmp_path):
    m = [x / 1000 for x in SQUIRREL_MM]
    df = load_specimens(long_file(tmp_path, {"SQ1": m}, header="length (m)", name="a.xlsx"))
    np.testing.assert_allclose(lengths_of(df, "SQ1"), SQUIRREL_MM)
    rows = [["specimen", "species", "vertebra", "length", "unit"]]
    rows += [["SQ1", "Sciurus vulgaris", v, x, "m"] for v, x in enumerate(m, start=1)]
    rows[3][3], rows[3][4] = f"{m[2]} m", None  # the cell says m, no unit column value
    np.testing.assert_allclose(lengths_of(load_specimens(write_csv(tmp_path / "b.csv", rows)), "SQ1"), SQUIRREL_MM)


def test_an_undeclared_unit_is_inferred_per_file_from_the_magnitudes(tmp_path):
    path = long_file(tmp_path, {"SQ1": [x / 1000 for x in SQUIRREL_MM]}, header="length")
    report = check_specimens(path)
    assert report.ok, report.format()
    w = [w for w in report.warnings if "no unit declared" in w.message]
    assert len(w) == 1 and "read as m" in w[0].message and (w[0].row, w[0].column) == (1, "E")
    with pytest.warns(SpecimenWarning, match="read as m"):
        df = load_specimens(path)
    np.testing.assert_allclose(lengths_of(df, "SQ1"), SQUIRREL_MM)
    # plausible in mm: mm, as before
    with pytest.warns(SpecimenWarning, match="assumed mm"):
        df = load_specimens(long_file(tmp_path, {"SQ1": SQUIRREL_MM}, header="length", name="mm.xlsx"))
    assert lengths_of(df, "SQ1").tolist() == SQUIRREL_MM
    # no single unit fits the file (m and mm specimens mixed, neither declared): mm is assumed, the m one refused
    mixed = long_file(tmp_path, {"SQ1": [x / 1000 for x in SQUIRREL_MM], "RAT1": RAT_MM}, header="length",
                      name="mixed.xlsx")
    p = only_problem(mixed, "SQ1")
    assert "read as mm (no unit declared)" in p.message and "values look like metres" in p.message


def test_bounds_admit_the_smallest_and_the_largest_mammal_tails():
    # an Etruscan-shrew-sized tail: 0.3-1.6 mm centra, 20 of them (about 2 cm)
    shrew = np.concatenate([np.linspace(0.6, 1.6, 8), np.linspace(1.6, 0.3, 12)])
    assert is_plausible(shrew) and 10 <= shrew.sum() <= 30
    # a blue-whale-sized caudal series: 27 centra of 150-300 mm (about 6 m)
    whale = np.concatenate([np.linspace(300, 250, 10), np.linspace(250, 150, 17)])
    assert is_plausible(whale) and whale.sum() < BOUNDS.max_total_mm
    # just outside each bound
    assert [i for i, _ in implausibilities([0.19, 5.0, 5.0])] == [0]
    assert [i for i, _ in implausibilities([400.0, 501.0, 400.0])] == [1]
    assert [i for i, _ in implausibilities([0.9, 0.8, 0.7] * 5)] == [None]  # longest under 1 mm
    assert [i for i, _ in implausibilities([3.0, 3.0, 3.0])] == [None]  # 9 mm in all
    assert [i for i, _ in implausibilities([400.0] * 26)] == [None]  # 10.4 m in all
    with pytest.raises(ValueError):
        MammalBounds(min_centrum_mm=2.0, min_longest_mm=1.0)


def test_the_shipped_workbooks_pass_and_the_real_example_is_in_cm():
    for name in ("synthetic", "real"):
        report = check_specimens(example_path(name))
        assert report.ok and not report.warnings, report.format()
    path = example_path("real")
    ws = openpyxl.load_workbook(path, read_only=True)["measurements"]
    rows = list(ws.iter_rows(values_only=True))
    assert rows[0][5] == "length_cm"
    df = load_specimens(path)
    written = {(r[0], r[4]): r[5] for r in rows[1:]}
    for row in df.itertuples():
        assert row.length_mm == pytest.approx(10 * written[(row.specimen, f"Ca{row.vertebra}")])
    # delphinoid caudal centra: a few mm at the fluke tip to about 3 cm
    assert 3.0 < df.length_mm.min() and df.length_mm.max() < 30.0
