"""The long layout: one row per vertebra (``specimen``, ``vertebra``, ``length`` and optional attributes)."""

from __future__ import annotations

from typing import Any

from .cells import parse_text, parse_vertebra
from .columns import accepted_names
from .headers import Header, column_letter
from .issues import Collector
from .observations import Observations, UnitSite, Where
from .rows import data_rows, read_attrs, read_length, units_and_data
from .sheets import RawSheet
from .units import unit_from

#: Columns a long table must have.
LONG_REQUIRED = ("specimen", "vertebra", "length")


def missing_column(log: Collector, sheet: RawSheet, h: Header, column: str, extra: str = "") -> None:
    """Report a required column missing from a header row, listing every accepted spelling."""
    log.error(f"required column {column!r} not found in the header row{extra}; accepted names: "
              f"{accepted_names(column)} (case, spaces, '_' and '-' ignored)",
              sheet=sheet.name, row=h.row, column=column)


def read_long(sheet: RawSheet, h: Header, end: int, obs: Observations, log: Collector) -> None:
    """Collect the lengths and attributes of a long table (header ``h``, rows up to ``end``)."""
    cols = h.columns
    hdr = Where(sheet.name, h.row)
    missing = [k for k in LONG_REQUIRED if k not in cols]
    for k in missing:
        missing_column(log, sheet, h, k)
    table_specimens: set[str] = set()
    if "species" not in cols:
        obs.missing_attr_columns.append(("species", hdr, table_specimens))
    used = {c for c, _, _ in cols.values()}
    rows = data_rows(sheet, h, end, used, log)
    if missing:
        return
    lc, ltext, lunit_text = cols["length"]
    header_factor = unit_from(lunit_text, Where(sheet.name, h.row, column_letter(lc), ltext), log)
    data, factors = units_and_data(sheet, h, rows, {lc: (header_factor, ltext, None)}, log)
    if not data:
        return
    header_factor = factors[lc]
    undeclared = False

    def at(r: int, key: str) -> Where:
        c, text, _ = cols[key]
        return Where(sheet.name, r, column_letter(c), text)

    def val(r: int, key: str) -> Any:
        return sheet.cell(r, cols[key][0]) if key in cols else None

    for r in data:
        spec = parse_text(val(r, "specimen"))
        if spec is None:
            log.error("empty specimen id (fill it in on every row; merged cells are fine)", **at(r, "specimen").kw())
            continue
        obs.first_seen.setdefault(spec, at(r, "specimen"))
        table_specimens.add(spec)
        read_attrs(sheet, r, cols, spec, obs)
        vert, vproblem = parse_vertebra(val(r, "vertebra"))
        if (r, cols["vertebra"][0]) in sheet.filled:
            vert, vproblem = None, f"vertebra cell is part of merged range {sheet.filled[(r, cols['vertebra'][0])]}; unmerge it"
        if vproblem:
            log.error(vproblem, **at(r, "vertebra").kw(spec))
            continue
        declared = [("the header", header_factor)]
        if "unit" in cols:
            declared.append(("the unit column", unit_from(val(r, "unit"), at(r, "unit"), log, spec)))
        o = read_length(sheet, r, lc, spec, vert, at(r, "length"), declared, obs, log, parse_text(val(r, "notes")))
        undeclared |= o is not None and o.factor is None
    if undeclared:
        obs.unit_sites.append(UnitSite(Where(sheet.name, h.row, column_letter(lc), ltext), None, "the lengths"))
