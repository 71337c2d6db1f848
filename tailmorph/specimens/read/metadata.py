"""The metadata layout: one row per specimen giving its attributes (species, group, family, source), no lengths."""

from __future__ import annotations

from .cells import parse_text
from .headers import Header, column_letter
from .issues import Collector
from .observations import Observations
from .rows import data_rows, read_attrs
from .sheets import RawSheet


def read_metadata(sheet: RawSheet, h: Header, end: int, obs: Observations, log: Collector) -> None:
    """Collect the attributes of a metadata table (header ``h``, rows up to ``end``)."""
    obs.has_metadata = True
    cols = h.columns
    used = {c for c, _, _ in cols.values()}
    rows = [r for r in data_rows(sheet, h, end, used, log) if r > 0]
    if not rows:
        log.warn("the metadata table has a header but no rows; it was skipped (an unused layout?)", sheet=sheet.name,
                 row=h.row)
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
        read_attrs(sheet, r, cols, spec, obs)
