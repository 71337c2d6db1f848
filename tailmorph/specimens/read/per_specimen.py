"""The one-row-per-specimen layout: ``specimen``, attributes and one column per vertebra (``Ca1``, ``Ca2``, ...).

The vertebra number comes from the column header (accepted spellings:
:mod:`.columns`, "Vertebra headers"); columns may be in any order. A specimen's
row may end early (shorter tails leave the last cells empty); an empty cell
between measured vertebrae is an error. A ``unit`` column gives each row's unit,
a unit after a vertebra header (``Ca1 (mm)``) or a units row under the header
gives each column's.
"""

from __future__ import annotations

from .cells import parse_text
from .headers import Header, column_letter
from .issues import Collector
from .observations import Observations, UnitSite, Where
from .rows import data_rows, read_attrs, read_length, units_and_data
from .sheets import RawSheet
from .units import unit_from


def _vertebra_columns(sheet: RawSheet, h: Header, log: Collector):
    """``({number: column}, {column: (Where of header, unit factor)}, numbering ok?)``; header problems reported."""
    for c, text in h.cervical:
        log.warn(f"header {text!r} is read as a cervical vertebra (this header row also has Ca, T, L or S columns); "
                 "its column was ignored. Name caudal columns Ca1, Ca2, ...",
                 sheet=sheet.name, row=h.row, column=column_letter(c), header=text)
    if h.bare_c:
        c = min(h.vertebrae)
        log.warn("headers C1, C2, ... were read as caudal vertebrae Ca1, Ca2, ... (no header of this row names "
                 "another region); write Ca1, Ca2, ... to be explicit (C is also the cervical prefix)",
                 sheet=sheet.name, row=h.row, column=column_letter(c), header=h.vertebrae[c][1])
    by_number: dict[int, int] = {}
    vcols: dict[int, tuple[Where, float | None]] = {}
    for c in sorted(h.vertebrae):
        n, text, unit_text = h.vertebrae[c]
        where = Where(sheet.name, h.row, column_letter(c), text)
        if n in by_number:
            log.error(f"Ca{n} has two columns in this header ({column_letter(by_number[n])} and {column_letter(c)}); "
                      "keep one", **where.kw())
            continue
        by_number[n] = c
        vcols[c] = (where, unit_from(unit_text, where, log))
    numbers = sorted(by_number)
    gaps = sorted(set(range(1, numbers[-1] + 1)) - set(numbers))
    if 1 in gaps:
        log.error(f"the header has no Ca1 column (the first vertebra column is Ca{numbers[0]})",
                  **vcols[by_number[numbers[0]]][0].kw())
    skipped = [g for g in gaps if g > 1]
    if skipped:
        after = min(n for n in numbers if n > skipped[0])
        log.error(f"the header skips {', '.join(f'Ca{g}' for g in skipped)}", **vcols[by_number[after]][0].kw())
    return by_number, vcols, not gaps


def read_per_specimen(sheet: RawSheet, h: Header, end: int, obs: Observations, log: Collector) -> None:
    """Collect the lengths and attributes of a one-row-per-specimen table (header ``h``, rows up to ``end``)."""
    cols = h.columns
    table_specimens: set[str] = set()
    if "species" not in cols:
        obs.missing_attr_columns.append(("species", Where(sheet.name, h.row), table_specimens))
    by_number, vcols, numbering_ok = _vertebra_columns(sheet, h, log)
    row_unit_col = cols.get("unit", (None,))[0]
    used = set(vcols) | {c for c, _, _ in cols.values()}
    rows = data_rows(sheet, h, end, used, log)
    data, col_factor = units_and_data(sheet, h, rows, {c: (f, hw.header, None) for c, (hw, f) in vcols.items()}, log)
    if not data:
        return
    sc, stext, _ = cols["specimen"]
    seen: dict[str, int] = {}
    undeclared = False
    for r in data:
        spec = parse_text(sheet.cell(r, sc))
        sw = Where(sheet.name, r, column_letter(sc), stext)
        if spec is None:
            log.error("empty specimen id (one row per specimen: fill in its catalogue number)", **sw.kw())
            continue
        if spec in seen:
            log.error(f"this specimen has a second row in this table (the first is row {seen[spec]}); keep one row "
                      "per specimen", **sw.kw(spec))
            obs.reported.update((spec, n) for n in by_number)
            continue
        seen[spec] = r
        obs.first_seen.setdefault(spec, sw)
        table_specimens.add(spec)
        if not numbering_ok:
            obs.numbering_reported.add(spec)
        read_attrs(sheet, r, cols, spec, obs)
        values = [(n, c, sheet.cell(r, c)) for n, c in sorted(by_number.items())]
        measured = [n for n, _, v in values if v is not None]
        if not measured:
            log.error("this specimen row has no lengths", **sw.kw(spec))
            continue
        row_unit = None
        if row_unit_col is not None:
            c, text, _ = cols["unit"]
            row_unit = unit_from(sheet.cell(r, c), Where(sheet.name, r, column_letter(c), text), log, spec)
        notes = parse_text(sheet.cell(r, cols["notes"][0])) if "notes" in cols else None
        for n, c, v in values:
            cw = Where(sheet.name, r, column_letter(c), vcols[c][0].header)
            if v is None:
                if n < max(measured):
                    log.error(f"empty length cell (Ca{n}) between measured vertebrae", **cw.kw(spec))
                    obs.reported.add((spec, n))
                continue
            declared = [("the column header", col_factor[c])]
            if row_unit_col is not None:
                declared.append(("the unit column", row_unit))
            o = read_length(sheet, r, c, spec, n, cw, declared, obs, log, notes)
            undeclared |= o is not None and o.factor is None
    if undeclared:
        first = vcols[by_number[min(by_number)]][0]
        obs.unit_sites.append(UnitSite(first, None, "the lengths"))
