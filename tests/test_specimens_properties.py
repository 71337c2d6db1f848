"""Property-based tests: malformed workbooks give correct metrics or a SpecimenError naming the location.

Each example draws a true data set (specimens with lengths in mm), writes it as
a long- or wide-layout workbook, and applies random *harmless* changes (shuffled
rows and columns, blank rows, merged title and header cells, header aliases,
numbers stored as text, units in cm, vertebra labels "Ca3"/"ca 03"/3/3.0,
merged species cells) and random *harmful* ones (bad text in a length, empty
cells, length <= 0, duplicated, skipped or missing-Ca1 vertebrae, a group that
disagrees between rows, cervical labels, missing species). Group labels are built-in
spellings or the user's own. True lengths are those of a plausible mammal tail
(the magnitude bounds of tailmorph.specimens.read.plausibility; 1.5-25 mm, sum >= 10 mm). Harmless-only workbooks must load to
exactly the true lengths and metrics; a workbook with harmful changes must raise
SpecimenError with a problem at each harmful change's sheet, row and column.
Any other exception fails the test.
"""

from __future__ import annotations

import os
import uuid
import warnings

import numpy as np
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from openpyxl.utils import get_column_letter
from test_specimens_support import write_xlsx

from tailmorph.specimens import (
    SpecimenError,
    SpecimenWarning,
    lengths_of,
    load_specimens,
    profile_metrics,
    specimen_metrics,
)
from tailmorph.specimens.schema import group_label

# 40 examples per test keeps the suite fast; set TAILMORPH_SPECIMEN_EXAMPLES=1000 for a deeper search.
SETTINGS = settings(max_examples=int(os.environ.get("TAILMORPH_SPECIMEN_EXAMPLES", "40")), deadline=None,
                    suppress_health_check=[HealthCheck.function_scoped_fixture])

GROUP_SPELLINGS = ["IM", "inertial_manoeuvrer", "Inertial maneuverer", "NS", "Non-specialist", "non_specialist",
                   "arboreal", "Rock  climber"]
HEADERS = {
    "specimen": ["specimen", "Catalogue No.", "Specimen ID"],
    "species": ["species", "Taxon"],
    "group": ["group", "Locomotor group"],
    "vertebra": ["vertebra", "Caudal vertebra", "Vertebra number"],
}
CELL_ERRORS = ["bad_text", "blank_length", "nonpositive", "blank_vertebra", "cervical_label"]
STRUCT_ERRORS = ["duplicate", "drop_first", "drop_interior", "no_species", "conflicting_group"]


@st.composite
def truths(draw):
    """{specimen: (species, group spelling, [lengths mm])}; lengths at 0.01 mm resolution."""
    n = draw(st.integers(1, 3))
    out = {}
    for k in range(n):
        lengths = draw(st.lists(st.integers(150, 2500).map(lambda x: x / 100), min_size=3, max_size=7)
                       .filter(lambda L: sum(L) >= 10))
        out[f"MVZ {1000 + k}"] = (f"Genus species{k}", draw(st.sampled_from(GROUP_SPELLINGS)), lengths)
    return out


def vertebra_label(style: str, v: int):
    return {"int": v, "Ca": f"Ca{v}", "ca0": f"ca {v:02d}", "float": float(v)}[style]


def length_cell(value: float, as_text: bool, with_unit: str | None):
    if with_unit:
        return f"{value} {with_unit}"
    return f" {value} " if as_text else value


def check_outcome(path, truth_mm: dict, truth_groups: dict, expected_cells: list, expected_struct: list,
                  expected_sheet: list = ()):
    """Load ``path`` and check it against the truth or the expected errors.

    ``expected_cells``: ``(kind, (sheet, row, column))`` that must each carry a problem;
    ``expected_struct``: ``(kind, specimen, words)``: a problem about that specimen, located, mentioning a word;
    ``expected_sheet``: ``(kind, sheet, column, words)``: a located problem in that sheet and column.
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SpecimenWarning)
        if not expected_cells and not expected_struct and not expected_sheet:
            event("loads: metrics checked")
            df = load_specimens(path)
            assert set(df["specimen"]) == set(truth_mm)
            assert df["length_mm"].dtype == float and df["vertebra"].dtype == int
            metrics = specimen_metrics(df).set_index("specimen")
            for spec, L in truth_mm.items():
                np.testing.assert_allclose(lengths_of(df, spec), L, rtol=1e-12)
                assert metrics.loc[spec, "group"] == truth_groups[spec]
                want = profile_metrics(L)
                for key in ("n_vertebrae", "max_neighbour_diff", "longest_index", "crescendo_slope", "total_length_mm"):
                    np.testing.assert_allclose(float(metrics.loc[spec, key]), float(want[key]), rtol=1e-12,
                                               equal_nan=True)
            return
        try:
            load_specimens(path)
        except SpecimenError as exc:
            problems = exc.problems
        else:
            raise AssertionError(f"expected SpecimenError for {expected_cells + expected_struct + list(expected_sheet)}")
    for kind, *_ in [*expected_cells, *expected_struct, *expected_sheet]:
        event(f"error located: {kind}")
    assert problems and all(p.file == str(path) for p in problems)
    locs = {(p.sheet, p.row, p.column) for p in problems}
    for kind, where in expected_cells:
        assert where in locs, f"{kind}: no problem at {where}; got {sorted(map(str, problems))}"
    for kind, spec, words in expected_struct:
        hits = [p for p in problems if p.specimen == spec and any(w in p.message for w in words)]
        assert hits, f"{kind}: no problem for {spec} mentioning {words}; got {[str(p) for p in problems]}"
        assert all(h.sheet is not None and h.row is not None and h.column is not None for h in hits)
    for kind, sheet, column, words in expected_sheet:
        hits = [p for p in problems if p.sheet == sheet and p.column == column and p.row is not None
                and any(w in p.message for w in words)]
        assert hits, f"{kind}: no problem in {sheet}/{column} mentioning {words}; got {[str(p) for p in problems]}"


@SETTINGS
@given(truth=truths(), data=st.data())
def test_long_workbooks(tmp_path, truth, data):
    draw = data.draw
    unit = draw(st.sampled_from(["mm", "cm"]))
    factor = 10.0 if unit == "cm" else 1.0
    two_row_header = draw(st.booleans())
    length_header = "Centrum length" if two_row_header else draw(
        st.sampled_from([f"length_{unit}", f"Centrum length ({unit})", f"length [{unit}]"]))
    header = {k: draw(st.sampled_from(v)) for k, v in HEADERS.items()}
    header["length"] = length_header
    columns = draw(st.permutations(["specimen", "species", "group", "vertebra", "length"]))
    if draw(st.booleans()):  # an empty column under a header merged across two columns
        i = draw(st.integers(0, len(columns) - 1))
        columns = columns[: i + 1] + ["__pad__"] + columns[i + 1:]
    vstyle = draw(st.sampled_from(["int", "Ca", "ca0", "float"]))

    # rows: dicts of column -> value, plus bookkeeping
    rows, truth_mm = [], {}
    for spec, (species, group, lengths) in truth.items():
        written = [round(L / factor, 4) for L in lengths]
        truth_mm[spec] = [w * factor for w in written]
        for v, w in enumerate(written, start=1):
            as_text = draw(st.booleans())
            rows.append({"specimen": spec, "species": species, "group": group, "vertebra": vertebra_label(vstyle, v),
                         "length": length_cell(w, as_text, unit if draw(st.integers(0, 5)) == 0 else None),
                         "_spec": spec, "_v": v, "_n": len(written), "_id": len(rows)})
    if draw(st.booleans()):
        rows = draw(st.permutations(rows))
    # harmless: species left empty on some rows of a specimen that keeps it on others
    if draw(st.booleans()):
        for spec in truth:
            own = [r for r in rows if r["_spec"] == spec]
            for r in own[1:]:
                if draw(st.booleans()):
                    r["species"] = None

    # harmful changes, each on its own specimen
    specs = list(truth)
    n_err = draw(st.integers(0, min(2, len(specs))))
    targets = draw(st.permutations(specs))[:n_err]
    cell_errors, struct_errors = [], []
    for spec in targets:
        kind = draw(st.sampled_from(CELL_ERRORS + STRUCT_ERRORS))
        own = [r for r in rows if r["_spec"] == spec]
        if kind in CELL_ERRORS:
            r = draw(st.sampled_from(own))
            col, value = {
                "bad_text": ("length", draw(st.sampled_from(["12,5", "abc", "1..2", "n/a", "?", "3 inches"]))),
                "blank_length": ("length", None),
                "nonpositive": ("length", draw(st.sampled_from([0, -1.5, "0", "-2"]))),
                "blank_vertebra": ("vertebra", None),
                "cervical_label": ("vertebra", f"C{r['_v']}"),
            }[kind]
            r[col] = value
            cell_errors.append((kind, r["_id"], col))
        elif kind == "duplicate":
            r = draw(st.sampled_from(own))
            copy = dict(r, _id=len(rows) + 1000)
            pos = draw(st.integers(0, len(rows)))
            rows.insert(pos, copy)
            struct_errors.append((kind, spec, ["twice"]))
        elif kind == "drop_first":
            rows.remove(next(r for r in own if r["_v"] == 1))
            struct_errors.append((kind, spec, ["no Ca1"]))
        elif kind == "drop_interior":
            v = draw(st.integers(2, own[0]["_n"] - 1))
            rows.remove(next(r for r in own if r["_v"] == v))
            struct_errors.append((kind, spec, ["skipped"]))
        elif kind == "no_species":
            for r in own:
                r["species"] = None
            struct_errors.append((kind, spec, ["no species"]))
        elif kind == "conflicting_group":  # one row names another group: reported for that specimen, located
            r = draw(st.sampled_from(own))
            r["group"] = "hopper" if group_label(r["group"]) != "hopper" else "IM"
            struct_errors.append((kind, spec, ["group"]))

    # harmless: blank rows
    for _ in range(draw(st.integers(0, 3))):
        rows.insert(draw(st.integers(0, len(rows))), None)

    # lay out the sheet
    grid, merges = [], []
    ncol = len(columns)
    last = get_column_letter(ncol)
    if draw(st.booleans()):
        grid.append(["Caudal vertebrae, project X (merged title)"] + [None] * (ncol - 1))
        merges.append(f"A1:{last}1")
    h = len(grid) + 1
    grid.append([None if c == "__pad__" else header[c] for c in columns])
    if "__pad__" in columns:
        i = columns.index("__pad__")
        merges.append(f"{get_column_letter(i)}{h}:{get_column_letter(i + 1)}{h}")
    if two_row_header:
        grid.append([unit if c == "length" else None for c in columns])
        pad_left = columns.index("__pad__") if "__pad__" in columns else -1  # 1-based column before the pad
        for i, c in enumerate(columns, start=1):
            if c not in ("length", "__pad__") and i != pad_left:
                merges.append(f"{get_column_letter(i)}{h}:{get_column_letter(i)}{h + 1}")
    row_of = {}
    for r in rows:
        if r is None:
            grid.append([None] * ncol)
            continue
        grid.append([None if c == "__pad__" else r[c] for c in columns])
        row_of.setdefault(r["_id"], len(grid))
    # harmless: species merged down over each specimen's block when its rows are contiguous
    if draw(st.booleans()):
        sc = columns.index("species") + 1
        for spec in truth:
            idx = [row_of[r["_id"]] for r in rows if r is not None and r["_spec"] == spec]
            if len(idx) > 1 and max(idx) - min(idx) + 1 == len(idx) and grid[min(idx) - 1][sc - 1] is not None:
                for k in idx[1:]:
                    grid[k - 1][sc - 1] = None
                merges.append(f"{get_column_letter(sc)}{min(idx)}:{get_column_letter(sc)}{max(idx)}")

    sheet = draw(st.sampled_from(["Sheet1", "caudal lengths"]))
    path = write_xlsx(tmp_path / f"{uuid.uuid4().hex}.xlsx", {sheet: grid}, {sheet: merges})
    expected_cells = [(kind, (sheet, row_of[rid], get_column_letter(columns.index(col) + 1)))
                      for kind, rid, col in cell_errors]
    groups = {s: group_label(g) for s, (_, g, _) in truth.items()}
    check_outcome(path, truth_mm, groups, expected_cells, struct_errors)


@SETTINGS
@given(truth=truths(), data=st.data())
def test_wide_workbooks(tmp_path, truth, data):
    draw = data.draw
    specs = list(truth)
    unit_mode = draw(st.sampled_from(["header", "row", "none"]))
    vstyle = draw(st.sampled_from(["int", "Ca", "ca0", "float"]))
    nmax = max(len(L) for _, _, L in truth.values())
    factor = {s: (10.0 if draw(st.booleans()) and unit_mode != "none" else 1.0) for s in specs}
    written = {s: [round(L / factor[s], 4) for L in truth[s][2]] for s in specs}
    truth_mm = {s: [w * factor[s] for w in written[s]] for s in specs}
    unit_name = {10.0: "cm", 1.0: "mm"}

    header = ["vertebra"] + [f"{s} ({unit_name[factor[s]]})" if unit_mode == "header" else s for s in specs]
    body = []
    for v in range(1, nmax + 1):
        row = [vertebra_label(vstyle, v)]
        for s in specs:
            w = written[s]
            row.append(length_cell(w[v - 1], draw(st.booleans()), None) if v <= len(w) else None)
        body.append({"cells": row, "_v": v, "_id": v})

    cell_errors, struct_errors, sheet_errors = [], [], []
    meta_drop, bad_group = set(), set()
    row_kind = draw(st.sampled_from([None, None, "duplicate_row", "drop_row"]))
    if row_kind == "duplicate_row":  # a whole vertebra row given twice: reported once, at the later row
        v = draw(st.integers(1, nmax))
        body.insert(draw(st.integers(0, len(body))), {"cells": list(body[v - 1]["cells"]), "_v": v, "_id": 100 + v})
        cell_errors.append(("duplicate_row", "dup", v))
    elif row_kind == "drop_row":  # a vertebra row missing (not the last one)
        v = draw(st.integers(1, nmax - 1))
        body = [b for b in body if b["_v"] != v]
        sheet_errors.append(("drop_row", "lengths", "A", ["no Ca1"] if v == 1 else ["skips"]))
    else:
        n_err = draw(st.integers(0, min(2, len(specs))))
        for si in draw(st.permutations(list(range(len(specs)))))[:n_err]:
            spec = specs[si]
            n = len(written[spec])
            kind = draw(st.sampled_from(["bad_text", "blank_interior", "nonpositive", "no_metadata", "conflicting_group"]))
            if kind in ("bad_text", "nonpositive"):
                v = draw(st.integers(1, n))
                body[v - 1]["cells"][si + 1] = "abc" if kind == "bad_text" else -1.0
                cell_errors.append((kind, v, si + 2))
            elif kind == "blank_interior":  # includes a blank Ca1 when later cells are filled
                v = draw(st.integers(1, n - 1))
                body[v - 1]["cells"][si + 1] = None
                cell_errors.append((kind, v, si + 2))
            elif kind == "no_metadata":
                meta_drop.add(spec)
                struct_errors.append((kind, spec, ["no species"]))
            else:
                bad_group.add(spec)

    if draw(st.booleans()):
        body = draw(st.permutations(body))
    for _ in range(draw(st.integers(0, 2))):
        body.insert(draw(st.integers(0, len(body))), None)

    grid, merges = [], []
    last = get_column_letter(len(header))
    if draw(st.booleans()):
        grid.append(["Wide table (merged title)"] + [None] * (len(header) - 1))
        merges.append(f"A1:{last}1")
    h = len(grid) + 1
    grid.append(header)
    if unit_mode == "row":
        grid.append(["unit"] + [unit_name[factor[s]] for s in specs])
    row_of = {}
    for b in body:
        if b is None:
            grid.append([None] * len(header))
            continue
        grid.append(b["cells"])
        row_of.setdefault(b["_id"], len(grid))

    meta = [["specimen", "species", "group", "family"]]
    for spec in specs:
        if spec in meta_drop:
            continue
        meta.append([spec, truth[spec][0], truth[spec][1], "Placeholderidae"])
        if spec in bad_group:  # listed again with another group: the second row's group cell is the error
            meta.append([spec, truth[spec][0], "hopper", "Placeholderidae"])
            cell_errors.append(("conflicting_group", "meta", len(meta)))

    path = write_xlsx(tmp_path / f"{uuid.uuid4().hex}.xlsx", {"lengths": grid, "metadata": meta},
                      {"lengths": merges})
    expected_cells = []
    for kind, a, b in cell_errors:
        if a == "meta":
            expected_cells.append((kind, ("metadata", b, "C")))
        elif a == "dup":
            label = vertebra_label(vstyle, b)
            later = max(i for i, row in enumerate(grid, start=1) if i > h and row and row[0] == label)
            expected_cells.append((kind, ("lengths", later, "A")))
        else:
            expected_cells.append((kind, ("lengths", row_of[a], get_column_letter(b))))
    groups = {s: group_label(g) for s, (_, g, _) in truth.items()}
    check_outcome(path, truth_mm, groups, expected_cells, struct_errors, sheet_errors)
