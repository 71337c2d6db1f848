"""Find the tables of each sheet and hand each to the reader of its layout.

A sheet may hold several tables ("blocks"); each starts at a header row. Rows
above the first header (titles, merged banners) are ignored; blank rows inside
a table are skipped. Four kinds of table are recognised from their header
(:mod:`.headers`), each read by its own module:

* **long** (:mod:`.long`) — one row per vertebra: ``specimen``, ``vertebra``,
  ``length`` (with an optional unit in the header, e.g. ``length_mm``), and
  optionally ``species``, ``group``, ``family``, ``source``, ``unit``, ``notes``.
  A header is *long* when it has a ``vertebra`` or ``length`` column and at
  least two of specimen/species/group/vertebra/length.
* **one row per specimen** (:mod:`.per_specimen`) — ``specimen``, optionally
  ``species``, ``group``, ``family``, ``source``, ``unit``, ``notes``, and one
  column per vertebra whose header names it (``Ca1``, ``Ca 2``, ``caudal 3``;
  :mod:`.columns`).
* **wide** (:mod:`.wide`) — vertebrae as rows, specimens as columns: a
  ``vertebra`` column and one column per specimen (the header cell is the
  specimen id, optionally with a unit: ``MVZ 1234 (cm)``). An optional row right
  under the header whose first cell is ``unit`` gives each column's unit.
  Trailing empty cells (shorter tails) are fine; an empty cell between measured
  vertebrae is an error.
* **metadata** (:mod:`.metadata`) — ``specimen`` plus any of ``species``,
  ``group``, ``family``, ``source``, ``notes``; one row per specimen. Needed for
  wide tables; may also supply attributes that another table lacks.

Merged cells: a merged range's value fills every cell of the range, so a
species merged down 20 rows applies to all 20 rows. A merged *header* cell
spanning several columns names only its first column. A vertebra or length cell
that is a merged continuation is an error (one measurement per cell).

Units: :mod:`.units` (declarations) and :mod:`.plausibility` (the file's unit
when none is declared, and the magnitude checks).
"""

from __future__ import annotations

from .columns import HEADER_ALIASES, is_documentation_sheet
from .headers import classify_header, column_letter
from .issues import Collector
from .long import read_long
from .metadata import read_metadata
from .observations import Observations
from .per_specimen import read_per_specimen
from .sheets import RawSheet
from .wide import read_wide

#: The reader of each kind of table.
READERS = {"long": read_long, "wide": read_wide, "per_specimen": read_per_specimen, "metadata": read_metadata}


def read_observations(sheets: list[RawSheet], log: Collector) -> Observations:
    """Find the tables of every sheet and collect their observations; problems go to ``log``."""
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
                f"no header row recognised; a long table (one row per vertebra) needs columns {expected}; "
                "a table with one row per specimen needs a 'specimen' column and one column per vertebra "
                "(headers Ca1, Ca2, ...); a wide table needs a 'vertebra' column and one column per specimen "
                "(plus a metadata sheet)",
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
            READERS[h.kind](sheet, h, end, obs, log)
    return obs


