"""Helpers shared by the table readers: the data rows of a table, its units rows, a row's attributes and one length cell."""

from __future__ import annotations

from typing import Callable

from .cells import parse_length, parse_text
from .headers import Header, column_letter, is_blank
from .issues import Collector
from .observations import ATTRS, AttrObs, LengthObs, Observations, Where
from .sheets import RawSheet
from .units import is_unit_word, resolve_unit, unit_factor, unit_from

#: What a length column declares before its units rows: ``(factor to mm from its header or None, header text,
#: specimen the column belongs to or None)``.
HeaderUnit = tuple[float | None, str | None, str | None]


def data_rows(sheet: RawSheet, h: Header, end: int, used_cols: set[int], log: Collector) -> list[int]:
    """Rows of a table after its header (skipping blank rows); header-continuation rows are negative.

    A row right under the header holding only unit words (or merged header cells)
    continues the header (``-r``). Warns once per column about values in columns
    without a header.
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


def units_and_data(sheet: RawSheet, h: Header, rows: list[int], columns: dict[int, HeaderUnit], log: Collector,
                   is_units_row: Callable[[int], bool] | None = None) -> tuple[list[int], dict[int, float | None]]:
    """Split the rows of :func:`data_rows` into units rows and data rows: ``(data rows, {column: factor})``.

    A units row is a header continuation (negative in ``rows``) or a row for which
    ``is_units_row(row)`` is true. Its cell in each of ``columns`` (not merged,
    not empty) gives that column's unit when the header gives none; a unit that
    disagrees with the header's, or with an earlier units row's, is an error at
    that cell. ``factor`` is ``None`` for a column no header or units row
    declares. A table without data rows is warned about (and ``[]`` returned):
    it is skipped.
    """
    factors = {c: f for c, (f, _, _) in columns.items()}
    data = []
    for r in rows:
        rr = abs(r)
        if not (r < 0 or (is_units_row is not None and is_units_row(rr))):
            data.append(rr)
            continue
        for c, (header_factor, header, specimen) in columns.items():
            v = sheet.cell(rr, c)
            if v is None or (rr, c) in sheet.filled:
                continue
            where = Where(sheet.name, rr, column_letter(c), header)
            f = unit_from(v, where, log, specimen)
            before = factors[c]
            if before is not None and f is not None and f != before:
                log.error("the units row disagrees with the unit in the header" if header_factor is not None
                          else "the units row disagrees with the unit of an earlier units row", **where.kw(specimen))
            factors[c] = before if before is not None else f
    if not data:
        log.warn("the table has a header but no data rows; it was skipped (an unused layout?)",
                 sheet=sheet.name, row=h.row)
    return data, factors


def read_attrs(sheet: RawSheet, r: int, cols: dict, spec: str, obs: Observations) -> None:
    """Record the attributes (:data:`~.observations.ATTRS`) that row ``r`` gives ``spec`` in the columns ``cols``.

    ``cols`` is :attr:`.headers.Header.columns` (``{key: (column, header text, unit text)}``);
    an attribute without a column, or an empty cell, gives nothing.
    """
    for a in ATTRS:
        if a in cols:
            c, text, _ = cols[a]
            value = parse_text(sheet.cell(r, c))
            if value is not None:
                obs.attrs.append(AttrObs(spec, a, value, Where(sheet.name, r, column_letter(c), text)))


def read_length(sheet: RawSheet, r: int, c: int, spec: str, vert: int, where: Where,
                declared: list[tuple[str, float | None]], obs: Observations, log: Collector,
                notes: str | None = None) -> LengthObs | None:
    """Read the length cell at row ``r``, column ``c`` as ``spec``'s Ca``vert``.

    ``declared`` lists the units declared for it outside the cell (``[(who, factor
    or None)]``); the cell's own unit is added. Every problem (second value for this
    vertebra, merged cell, not a number, conflicting units, length <= 0) is reported
    at ``where`` and returns ``None``; otherwise the observation is recorded and
    returned (its ``factor`` is ``None`` when no unit is declared).
    """
    if not obs.first_time(spec, vert, where, log):
        return None
    if (r, c) in sheet.filled:
        log.error(f"length cell is part of merged range {sheet.filled[(r, c)]}; one measurement per cell",
                  **where.kw(spec))
        obs.reported.add((spec, vert))
        return None
    parsed, problem = parse_length(sheet.cell(r, c), sheet.decimal_comma)
    if problem:
        log.error(f"{problem} (Ca{vert})", **where.kw(spec))
        obs.reported.add((spec, vert))
        return None
    x, cell_unit = parsed
    if cell_unit is not None:
        declared = [*declared, ("the cell", unit_factor(cell_unit))]
    factor, ok = resolve_unit(declared, where, log, spec)
    if not ok:
        obs.reported.add((spec, vert))
        return None
    if x <= 0:
        log.error(f"length must be > 0, got {x:g} (Ca{vert})", **where.kw(spec))
        obs.reported.add((spec, vert))
        return None
    o = LengthObs(spec, vert, x, factor, where, notes)
    obs.lengths.append(o)
    return o
