"""Find tables in sheets and turn their cells into observations (long, wide and metadata layouts).

A sheet may hold several tables ("blocks"); each starts at a header row. Rows
above the first header (titles, merged banners) are ignored; blank rows inside
a table are skipped. Three kinds of table are recognised from their header:

* **long** — one row per vertebra: ``specimen``, ``vertebra``, ``length`` (with
  an optional unit in the header, e.g. ``length_mm``), and optionally
  ``species``, ``group``, ``family``, ``source``, ``unit``, ``notes``.
  A header is *long* when it has a ``vertebra`` or ``length`` column and at
  least two of specimen/species/group/vertebra/length.
* **wide** — vertebrae as rows, specimens as columns: a ``vertebra`` column and
  one column per specimen (the header cell is the specimen id, optionally with a
  unit: ``MVZ 1234 (cm)``). An optional row right under the header whose first
  cell is ``unit`` gives each column's unit. Trailing empty cells (shorter tails)
  are fine; an empty cell between measured vertebrae is an error.
* **metadata** — ``specimen`` plus any of ``species``, ``group``, ``family``,
  ``source``, ``notes``; one row per specimen. Needed for wide tables; may also
  supply attributes that a long table lacks.

Merged cells: a merged range's value fills every cell of the range, so a
species merged down 20 rows applies to all 20 rows. A merged *header* cell
spanning several columns names only its first column. A vertebra or length cell
that is a merged continuation is an error (one measurement per cell).

Units: a length's unit comes from the cell (``"12.1 mm"``), the row's ``unit``
cell, the column header, or the wide ``unit`` row. Declarations that disagree
are an error. Without any declaration mm is assumed and a warning says so.

Header recognition is :mod:`.headers`; the records collected are
:mod:`.observations` (re-exported here).
"""

from __future__ import annotations

from typing import Any

from .cells import parse_length, parse_text, parse_vertebra
from .headers import Header, classify_header, column_letter, is_blank, is_unit_word
from .observations import ATTRS, AttrObs, LengthObs, Observations, Where
from .sheets import RawSheet
from ..schema import HEADER_ALIASES, header_key, split_unit, unit_factor
from .issues import Collector

__all__ = ["read_observations", "classify_header", "Header", "Where", "LengthObs", "AttrObs", "Observations"]


def read_observations(sheets: list[RawSheet], log: Collector) -> Observations:
    """Find the tables of every sheet and collect their observations; problems go to ``log``."""
    from ..schema import is_documentation_sheet

    obs = Observations()
    for sheet in sheets:
        if is_documentation_sheet(sheet.name):
            continue
        if sheet.is_empty():
            log.error("the sheet is empty", sheet=sheet.name)
            continue
        if sheet.hidden:
            log.warn("the sheet is hidden in the workbook; its data were read", sheet=sheet.name)
        headers = [h for r in range(1, len(sheet.rows) + 1) if (h := classify_header(sheet, r)) is not None]
        if not headers:
            expected = ", ".join(f"{k} (e.g. {HEADER_ALIASES[k][1]!r})" for k in ("specimen", "vertebra", "length"))
            log.error(
                f"no header row recognised; a long table needs columns {expected}; a wide table needs a "
                "'vertebra' column and one column per specimen (plus a metadata sheet)",
                sheet=sheet.name,
            )
            continue
        bounds = [h.row for h in headers[1:]] + [len(sheet.rows) + 1]
        for h, end in zip(headers, bounds):
            obs.n_tables += 1
            for col, c1, c2 in h.duplicates:
                log.error(
                    f"column {col!r} appears twice in the header (columns {column_letter(c1)} and {column_letter(c2)}); "
                    "keep one",
                    sheet=sheet.name,
                    row=h.row,
                    column=column_letter(c2),
                    header=sheet.cell(h.row, c2),
                )
            reader = {"long": _read_long, "wide": _read_wide, "metadata": _read_metadata}[h.kind]
            reader(sheet, h, end, obs, log)
    return obs


def _data_rows(sheet: RawSheet, h: Header, end: int, used_cols: set[int], log: Collector) -> list[int]:
    """Rows of a table after its header (skipping header-continuation and blank rows).

    Warns once per column about values in columns without a header.
    """
    rows = []
    continuation = True
    warned: set[int] = set()
    for r in range(h.row + 1, end):
        if is_blank(sheet, r):
            continue
        row = sheet.rows[r - 1]
        cells = [(c, v) for c, v in enumerate(row, start=1) if v is not None]
        if continuation and all((r, c) in sheet.filled or is_unit_word(v) for c, v in cells):
            rows.append(-r)  # header continuation (units under headers); negative marks it
            continue
        continuation = False
        own = [(c, v) for c, v in cells if (r, c) not in sheet.filled]
        for c, v in own:
            if c not in used_cols and c not in warned:
                warned.add(c)
                log.warn(
                    f"column {column_letter(c)} has values but no recognised header; it was ignored",
                    sheet=sheet.name,
                    row=r,
                    column=column_letter(c),
                )
        if any(c in used_cols for c, _ in own):
            rows.append(r)
    return rows


def _unit_from(text: Any, where: Where, log: Collector, specimen: str | None = None) -> float | None:
    if text is None:
        return None
    factor = unit_factor(str(text).strip("()[] "))
    if factor is None:
        log.error(f"unknown unit {text!r} (use mm or cm)", **where.kw(specimen))
    return factor


def _resolve_unit(
    declared: list[tuple[str, float | None]], where: Where, log: Collector, specimen: str
) -> tuple[float | None, bool]:
    """Combine unit declarations ``[(level, factor)]``; returns (factor, defaulted)."""
    factors = {f for _, f in declared if f is not None}
    if len(factors) > 1:
        text = ", ".join(f"{lvl} says {'cm' if f == 10.0 else 'mm'}" for lvl, f in declared if f is not None)
        log.error(f"conflicting units for this length: {text}", **where.kw(specimen))
        return None, False
    if factors:
        return factors.pop(), False
    return 1.0, True


def _read_long(sheet: RawSheet, h: Header, end: int, obs: Observations, log: Collector) -> None:
    cols = h.columns
    hdr = Where(sheet.name, h.row)
    missing = [k for k in ("specimen", "vertebra", "length") if k not in cols]
    for k in missing:
        aliases = ", ".join(repr(a) for a in HEADER_ALIASES[k][:4])
        log.error(
            f"required column {k!r} not found in the header row (accepted names include {aliases})",
            sheet=sheet.name,
            row=h.row,
            column=k,
        )
    table_specimens: set[str] = set()
    for k in ("species", "group"):
        if k not in cols:
            obs.missing_attr_columns.append((k, hdr, table_specimens))
    used = {c for c, _, _ in cols.values()}
    rows = _data_rows(sheet, h, end, used, log)
    if missing:
        return
    lc, ltext, lunit_text = cols["length"]
    header_factor = _unit_from(lunit_text, Where(sheet.name, h.row, column_letter(lc), ltext), log)
    data = []
    for r in rows:
        if r < 0:  # a units row under the header
            v = sheet.cell(-r, lc)
            if is_unit_word(v) and (-r, lc) not in sheet.filled:
                f = _unit_from(v, Where(sheet.name, -r, column_letter(lc), ltext), log)
                if header_factor is not None and f is not None and f != header_factor:
                    log.error("the units row disagrees with the unit in the header", sheet=sheet.name, row=-r,
                              column=column_letter(lc), header=ltext)
                header_factor = header_factor if header_factor is not None else f
            continue
        data.append(r)
    if not data:
        log.error("the table has a header but no data rows", sheet=sheet.name, row=h.row)
        return
    defaulted = False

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
        for a in ATTRS:
            text = parse_text(val(r, a))
            if text is not None:
                obs.attrs.append(AttrObs(spec, a, text, at(r, a)))
        vert, vproblem = parse_vertebra(val(r, "vertebra"))
        if (r, cols["vertebra"][0]) in sheet.filled:
            vert, vproblem = None, f"vertebra cell is part of merged range {sheet.filled[(r, cols['vertebra'][0])]}; unmerge it"
        if vproblem:
            log.error(vproblem, **at(r, "vertebra").kw(spec))
            continue
        where = at(r, "length")
        if not obs.first_time(spec, vert, where, log):
            continue
        if (r, lc) in sheet.filled:
            log.error(f"length cell is part of merged range {sheet.filled[(r, lc)]}; one measurement per cell",
                      **where.kw(spec))
            obs.reported.add((spec, vert))
            continue
        parsed, lproblem = parse_length(val(r, "length"), sheet.decimal_comma)
        if lproblem:
            log.error(f"{lproblem} (Ca{vert})", **where.kw(spec))
            obs.reported.add((spec, vert))
            continue
        x, cell_unit = parsed
        declared = [("the header", header_factor)]
        if cell_unit is not None:
            declared.append(("the cell", unit_factor(cell_unit)))
        if "unit" in cols:
            declared.append(("the unit column", _unit_from(val(r, "unit"), at(r, "unit"), log, spec)))
        factor, dflt = _resolve_unit(declared, where, log, spec)
        if factor is None:
            obs.reported.add((spec, vert))
            continue
        defaulted |= dflt
        _add_length(obs, log, spec, vert, x * factor, where, parse_text(val(r, "notes")))
    if defaulted:
        log.warn("no unit declared for the lengths (header, unit column or cell); assumed mm",
                 sheet=sheet.name, row=h.row, column=column_letter(lc), header=ltext)


def _add_length(obs: Observations, log: Collector, spec: str, vert: int, mm: float, where: Where, notes) -> None:
    if mm <= 0:
        log.error(f"length must be > 0, got {mm:g} mm (Ca{vert})", **where.kw(spec))
        obs.reported.add((spec, vert))
        return
    obs.lengths.append(LengthObs(spec, vert, mm, where, notes))


def _read_wide(sheet: RawSheet, h: Header, end: int, obs: Observations, log: Collector) -> None:
    vc = h.columns["vertebra"][0]
    row_unit_col = h.columns.get("unit", (None,))[0]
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
        specs[c] = (name, where, _unit_from(unit_text, where, log, name))
        obs.first_seen.setdefault(name, where)
    used = set(specs) | {vc} | ({row_unit_col} if row_unit_col else set())
    rows = _data_rows(sheet, h, end, used, log)
    col_factor: dict[int, float | None] = {c: f for c, (_, _, f) in specs.items()}
    data = []
    for r in rows:
        rr = abs(r)
        first = sheet.cell(rr, vc)
        if r < 0 or (first is not None and header_key(first) in {"unit", "units"}):
            for c, (name, _, f) in specs.items():
                v = sheet.cell(rr, c)
                if v is None or (rr, c) in sheet.filled:
                    continue
                nf = _unit_from(v, Where(sheet.name, rr, column_letter(c), specs[c][1].header), log, name)
                if f is not None and nf is not None and nf != f:
                    log.error("the units row disagrees with the unit in the header", sheet=sheet.name, row=rr,
                              column=column_letter(c), specimen=name)
                col_factor[c] = f if f is not None else nf
            continue
        data.append(rr)
    if not data:
        log.error("the table has a header but no data rows", sheet=sheet.name, row=h.row)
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
    for c, (name, where, _) in specs.items():
        col = sorted(cells[c])
        measured = [vert for vert, _, v in col if v is not None]
        if not measured:
            log.error("this specimen column has no lengths", **where.kw(name))
            continue
        last = max(measured)
        factor = col_factor[c]
        defaulted = False
        for vert, r, v in col:
            cw = Where(sheet.name, r, column_letter(c), where.header)
            if v is None:
                if vert < last:
                    log.error(f"empty length cell (Ca{vert}) between measured vertebrae", **cw.kw(name))
                    obs.reported.add((name, vert))
                continue
            if not obs.first_time(name, vert, cw, log):
                continue
            if (r, c) in sheet.filled:
                log.error(f"length cell is part of merged range {sheet.filled[(r, c)]}; one measurement per cell",
                          **cw.kw(name))
                obs.reported.add((name, vert))
                continue
            parsed, problem = parse_length(v, sheet.decimal_comma)
            if problem:
                log.error(f"{problem} (Ca{vert})", **cw.kw(name))
                obs.reported.add((name, vert))
                continue
            x, cell_unit = parsed
            declared = [("the column", factor)]
            if cell_unit is not None:
                declared.append(("the cell", unit_factor(cell_unit)))
            if row_unit_col is not None:
                declared.append(("the unit column", _unit_from(sheet.cell(r, row_unit_col),
                                                               Where(sheet.name, r, column_letter(row_unit_col)), log)))
            f, dflt = _resolve_unit(declared, cw, log, name)
            if f is None:
                obs.reported.add((name, vert))
                continue
            defaulted |= dflt
            _add_length(obs, log, name, vert, x * f, cw, None)
        if defaulted:
            log.warn("no unit declared for this specimen column (header, unit row or cell); assumed mm",
                     **where.kw(name))


def _read_metadata(sheet: RawSheet, h: Header, end: int, obs: Observations, log: Collector) -> None:
    obs.has_metadata = True
    cols = h.columns
    used = {c for c, _, _ in cols.values()}
    rows = [r for r in _data_rows(sheet, h, end, used, log) if r > 0]
    if not rows:
        log.error("the metadata table has a header but no rows", sheet=sheet.name, row=h.row)
        return
    sc, stext, _ = cols["specimen"]
    seen: dict[str, int] = {}
    for r in rows:
        spec = parse_text(sheet.cell(r, sc))
        if spec is None:
            log.error("empty specimen id in the metadata table", sheet=sheet.name, row=r, column=column_letter(sc),
                      header=stext)
            continue
        if spec in seen:
            log.warn(f"specimen listed twice in the metadata table (rows {seen[spec]} and {r})",
                     sheet=sheet.name, row=r, column=column_letter(sc), header=stext, specimen=spec)
        seen.setdefault(spec, r)
        for a in ATTRS:
            if a in cols:
                c, text, _ = cols[a]
                value = parse_text(sheet.cell(r, c))
                if value is not None:
                    obs.attrs.append(AttrObs(spec, a, value, Where(sheet.name, r, column_letter(c), text)))
