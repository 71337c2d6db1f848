"""The wide layout: vertebrae as rows (a ``vertebra`` column), one column per specimen (header = specimen id)."""

from __future__ import annotations

from typing import Any

from ..schema import header_key
from .cells import parse_text, parse_vertebra
from .columns import split_unit
from .headers import Header, column_letter
from .issues import Collector
from .observations import Observations, UnitSite, Where
from .rows import data_rows, read_length, units_and_data
from .sheets import RawSheet
from .units import unit_from


def _specimen_columns(sheet: RawSheet, h: Header, obs: Observations, log: Collector):
    """``{column: (specimen, Where of its header, header unit factor)}``; a repeated specimen is an error."""
    specs: dict[int, tuple[str, Where, float | None]] = {}
    names: dict[str, int] = {}
    for c, text in h.others:
        name, unit_text = split_unit(text)
        name = parse_text(name) or text
        where = Where(sheet.name, h.row, column_letter(c), text)
        if name in names:
            log.error(f"specimen {name!r} has two columns in this table ({column_letter(names[name])} and {column_letter(c)})",
                      **where.kw(name))
            continue
        names[name] = c
        specs[c] = (name, where, unit_from(unit_text, where, log, name))
        obs.first_seen.setdefault(name, where)
    return specs


def read_wide(sheet: RawSheet, h: Header, end: int, obs: Observations, log: Collector) -> None:
    """Collect the lengths of a wide table (header ``h``, rows up to ``end``); attributes come from metadata."""
    vc = h.columns["vertebra"][0]
    row_unit_col = h.columns.get("unit", (None,))[0]
    specs = _specimen_columns(sheet, h, obs, log)
    used = set(specs) | {vc} | ({row_unit_col} if row_unit_col else set())
    rows = data_rows(sheet, h, end, used, log)
    def labelled_units(r: int) -> bool:  # a row whose vertebra cell says "unit" also gives the columns' units
        first = sheet.cell(r, vc)
        return first is not None and header_key(first) in {"unit", "units"}

    data, col_factor = units_and_data(sheet, h, rows, {c: (f, where.header, name) for c, (name, where, f) in specs.items()},
                                      log, labelled_units)
    if not data:
        return
    seen_rows: dict[int, int] = {}
    cells: dict[int, list[tuple[int, int, Any]]] = {c: [] for c in specs}  # col -> [(vertebra, row, value)]
    vwhere = lambda r: Where(sheet.name, r, column_letter(vc), h.columns["vertebra"][1])  # noqa: E731
    for r in data:
        values = {c: sheet.cell(r, c) for c in specs}
        # a labelled row without measurements (e.g. the template's prefilled Ca1..Ca50) is kept so that an
        # empty cell between measured vertebrae is reported at its own cell; unlabelled empty rows are skipped
        empty = all(v is None for v in values.values())
        vert, problem = parse_vertebra(sheet.cell(r, vc))
        if (r, vc) in sheet.filled:
            problem = f"vertebra cell is part of merged range {sheet.filled[(r, vc)]}; unmerge it"
        if problem:
            if not empty:
                log.error(problem, **vwhere(r).kw())
            continue
        if vert in seen_rows and empty:
            continue
        if vert in seen_rows:
            log.error(f"Ca{vert} appears twice in the vertebra column (rows {seen_rows[vert]} and {r}); "
                      "this row was not read", **vwhere(r).kw())
            for name, _, _ in specs.values():
                obs.reported.add((name, vert))
            continue
        seen_rows[vert] = r
        for c, v in values.items():
            cells[c].append((vert, r, v))
    present = sorted(seen_rows)
    if present:
        gaps = sorted(set(range(1, present[-1] + 1)) - set(present))
        if gaps:
            labels = ", ".join(f"Ca{g}" for g in gaps)
            first_row = seen_rows[present[0]]
            if 1 in gaps:
                log.error(f"the vertebra column has no Ca1 (first is Ca{present[0]})", **vwhere(first_row).kw())
            if [g for g in gaps if g > 1]:
                log.error(f"the vertebra column skips {labels}", **vwhere(first_row).kw())
            obs.numbering_reported.update(n for n, _, _ in specs.values())
    if not any(v is not None for col in cells.values() for _, _, v in col):
        log.warn("the table has vertebra rows but no lengths; it was skipped (an unused layout?)",
                 sheet=sheet.name, row=h.row)
        for name, where, _ in specs.values():
            if obs.first_seen.get(name) == where:
                del obs.first_seen[name]
        return
    for c, (name, where, _) in specs.items():
        col = sorted(cells[c])
        measured = [vert for vert, _, v in col if v is not None]
        if not measured:
            log.error("this specimen column has no lengths", **where.kw(name))
            continue
        last = max(measured)
        undeclared = False
        for vert, r, v in col:
            cw = Where(sheet.name, r, column_letter(c), where.header)
            if v is None:
                if vert < last:
                    log.error(f"empty length cell (Ca{vert}) between measured vertebrae", **cw.kw(name))
                    obs.reported.add((name, vert))
                continue
            declared = [("the column", col_factor[c])]
            if row_unit_col is not None:
                declared.append(("the unit column", unit_from(sheet.cell(r, row_unit_col),
                                                              Where(sheet.name, r, column_letter(row_unit_col)), log)))
            o = read_length(sheet, r, c, name, vert, cw, declared, obs, log)
            undeclared |= o is not None and o.factor is None
        if undeclared:
            obs.unit_sites.append(UnitSite(where, name, "this specimen column"))
