"""Read the cells of ``.xlsx`` and ``.csv`` files into plain grids (:class:`RawSheet`).

This layer knows nothing about specimens: it turns a file into sheets of cell
values with 1-based row numbers, fills merged ranges (remembering which cells
were filled), and reports whole-file problems (missing, empty, not a spreadsheet,
encrypted, legacy ``.xls``, a name that does not match the content; see
:mod:`.sniff`) into a :class:`~tailmorph.specimens.read.issues.Collector`.
Interpreting the cells (tables, headers, numbers) is :mod:`.tables`' job.

Text files are read as UTF-8 (with or without a byte-order mark) or, with a
byte-order mark, UTF-16 (Excel's "Unicode Text"); anything else is read as
Windows-1252 (a superset of Latin-1) with a warning at the first row that is not
UTF-8. The delimiter (comma, semicolon, tab) is detected; ``;``-separated files
may use a decimal comma.
"""

from __future__ import annotations

import csv
import io
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .issues import Collector
from .sniff import identify, text_named_as_workbook

XLSX_SUFFIXES = {".xlsx", ".xlsm"}
CSV_SUFFIXES = {".csv", ".tsv", ".txt"}


@dataclass
class RawSheet:
    """The cells of one sheet.

    Attributes
    ----------
    name : str
        Sheet name (for CSV: the file name).
    rows : list of list
        ``rows[r - 1][c - 1]`` is the value of row ``r``, column ``c`` (1-based);
        ``None`` for empty cells; strings are stripped and empty strings become ``None``.
    filled : dict
        ``(r, c) -> "A1:B2"`` for cells that were empty in the file but are part
        of a merged range and received the range's top-left value.
    decimal_comma : bool
        Whether numbers in text cells use a decimal comma (``;``-separated CSV).
    hidden : bool
        Whether the sheet is hidden in the workbook.
    """

    name: str
    rows: list[list[Any]]
    filled: dict[tuple[int, int], str] = field(default_factory=dict)
    decimal_comma: bool = False
    hidden: bool = False

    def cell(self, r: int, c: int) -> Any:
        """Value at 1-based row ``r``, column ``c`` (``None`` outside the grid)."""
        if r < 1 or r > len(self.rows):
            return None
        row = self.rows[r - 1]
        return row[c - 1] if 1 <= c <= len(row) else None

    @property
    def n_cols(self) -> int:
        return max((len(r) for r in self.rows), default=0)

    def is_empty(self) -> bool:
        return all(v is None for row in self.rows for v in row)


def _clean(value: Any) -> Any:
    if isinstance(value, str):
        value = value.strip()
        return value or None
    return value


def read_sheets(path: str | Path, log: Collector) -> list[RawSheet]:
    """Read every sheet of ``path``; whole-file problems go to ``log`` and return ``[]``."""
    path = Path(path)
    if not path.exists():
        log.error(f"file not found: {path}")
        return []
    if path.is_dir():
        log.error(f"{path} is a directory, not a spreadsheet")
        return []
    try:
        kind = identify(path)
    except OSError as exc:
        log.error(f"cannot open the file: {exc}")
        return []
    if kind.kind == "problem":
        log.error(kind.message)
        return []
    suffix = path.suffix.lower()
    if suffix in XLSX_SUFFIXES:
        if kind.kind == "text":
            log.error(text_named_as_workbook(path))
            return []
        return _read_xlsx(path, log)
    if suffix in CSV_SUFFIXES:
        if kind.kind == "xlsx":
            log.error(f"the file is named {path.name} but is an Excel workbook (.xlsx), not text; rename it to .xlsx")
            return []
        return _read_csv(path, log, kind.encoding)
    if kind.kind == "xlsx":
        return _read_xlsx(path, log)
    log.error(f"unsupported file type {suffix or '(no extension)'!r}; use .xlsx or .csv")
    return []


def _read_xlsx(path: Path, log: Collector) -> list[RawSheet]:
    import openpyxl
    from openpyxl.utils.exceptions import InvalidFileException

    try:
        wb = openpyxl.load_workbook(path, data_only=True)
    except (zipfile.BadZipFile, InvalidFileException, KeyError, OSError, ValueError, TypeError) as exc:
        log.error(f"the workbook cannot be read: it looks damaged ({type(exc).__name__}: {exc}); open it in Excel "
                  "and save it again as .xlsx")
        return []
    sheets = []
    try:
        for ws in wb.worksheets:
            rows = [[_clean(v) for v in row] for row in ws.iter_rows(values_only=True)]
            while rows and all(v is None for v in rows[-1]):
                rows.pop()
            sheet = RawSheet(name=ws.title, rows=rows, hidden=ws.sheet_state != "visible")
            for rng in ws.merged_cells.ranges:
                top = sheet.cell(rng.min_row, rng.min_col)
                for r in range(rng.min_row, rng.max_row + 1):
                    for c in range(rng.min_col, rng.max_col + 1):
                        if (r, c) == (rng.min_row, rng.min_col) or r > len(rows):
                            continue
                        row = rows[r - 1]
                        if len(row) < c:
                            row.extend([None] * (c - len(row)))
                        if row[c - 1] is None and top is not None:
                            row[c - 1] = top
                            sheet.filled[(r, c)] = rng.coord
            sheets.append(sheet)
    finally:
        wb.close()
    return sheets


def _decode(raw: bytes, encoding: str | None, path: Path, log: Collector) -> str | None:
    """The text of a CSV file (see the module docstring for the encodings); ``None`` after an error."""
    if encoding == "utf-16":
        try:
            return raw.decode("utf-16")
        except UnicodeDecodeError as exc:
            log.error(f"the file starts like UTF-16 text but is not valid UTF-16 ({exc.reason} at byte {exc.start}); "
                      "save it as \"CSV UTF-8\"")
            return None
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        row = raw[: exc.start].count(b"\n") + 1
        line_start = raw.rfind(b"\n", 0, exc.start) + 1
        line_end = raw.find(b"\n", exc.start)
        line = raw[line_start: line_end if line_end >= 0 else len(raw)].decode("cp1252", errors="replace").strip()
        log.warn(f"the file is not UTF-8 (byte 0x{raw[exc.start]:02X} in row {row}); it was read as Windows-1252/"
                 f"Latin-1, which gives {line[:60]!r} there: check accented names, or save the file as \"CSV UTF-8\"",
                 sheet=path.name, row=row)
        return raw.decode("cp1252", errors="replace")


def _read_csv(path: Path, log: Collector, encoding: str | None = None) -> list[RawSheet]:
    text = _decode(path.read_bytes(), encoding, path, log)
    if text is None:
        return []
    if "\x00" in text:
        log.error("the file contains NUL bytes: it is not a text CSV file (is it a renamed workbook?)")
        return []
    sample = text[:20000]
    delimiter = "\t" if path.suffix.lower() == ".tsv" else ","
    if path.suffix.lower() != ".tsv":
        try:
            delimiter = csv.Sniffer().sniff(sample, delimiters=",;\t").delimiter
        except csv.Error:
            delimiter = ","
    rows = [[_clean(v) for v in row] for row in csv.reader(io.StringIO(text), delimiter=delimiter)]
    while rows and all(v is None for v in rows[-1]):
        rows.pop()
    return [RawSheet(name=path.name, rows=rows, decimal_comma=delimiter == ";")]
