"""Helpers shared by the specimens tests (no tests here): write small workbooks and CSV files."""

from __future__ import annotations

import csv
from pathlib import Path

import openpyxl


def write_xlsx(path: Path, sheets: dict, merges: dict | None = None) -> Path:
    """Write ``{sheet name: [row, ...]}`` (rows are lists of cell values; ``None`` = empty cell).

    ``merges`` maps a sheet name to a list of ranges such as ``"A1:E1"``; the
    cells inside a range other than the top-left are left empty, as Excel does.
    """
    wb = openpyxl.Workbook()
    wb.remove(wb.active)
    for name, rows in sheets.items():
        ws = wb.create_sheet(name)
        for r, row in enumerate(rows, start=1):
            for c, v in enumerate(row, start=1):
                if v is not None:
                    ws.cell(row=r, column=c, value=v)
        for rng in (merges or {}).get(name, []):
            ws.merge_cells(rng)
    wb.save(path)
    return path


def write_csv(path: Path, rows: list, delimiter: str = ",") -> Path:
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh, delimiter=delimiter)
        for row in rows:
            w.writerow(["" if v is None else v for v in row])
    return path


LONG_HEADER = ["specimen", "species", "group", "vertebra", "length_mm"]


def long_rows(specimens: dict) -> list:
    """Long-layout rows for ``{specimen: (species, group, [lengths mm])}`` with a header."""
    rows = [list(LONG_HEADER)]
    for spec, (species, group, lengths) in specimens.items():
        for i, L in enumerate(lengths, start=1):
            rows.append([spec, species, group, f"Ca{i}", L])
    return rows
