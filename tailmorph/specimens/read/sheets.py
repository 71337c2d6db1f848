"""Read the cells of ``.xlsx`` and ``.csv`` files into plain grids (:class:`RawSheet`).

This layer knows nothing about specimens: it turns a file into sheets of cell
values with 1-based row numbers, fills merged ranges (remembering which cells
were filled), and reports whole-file problems (missing, unreadable, encrypted,
legacy ``.xls``) into a :class:`~tailmorph.specimens.validate.Collector`.
Interpreting the cells (layouts, headers, numbers) is :mod:`.layouts`' job.
"""

from __future__ import annotations

import csv
import io
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .issues import Collector

#: Signature of OLE2 compound files: legacy ``.xls``, and password-protected (encrypted) ``.xlsx``.
OLE_MAGIC = b"\xd0\xcf\x11\xe0\xa1\xb1\x1a\xe1"
#: Stream name present in encrypted Office files (UTF-16-LE inside the compound file).
ENCRYPTED_STREAM = "EncryptedPackage".encode("utf-16-le")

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
        with path.open("rb") as fh:
            head = fh.read(8)
    except OSError as exc:
        log.error(f"cannot open the file: {exc}")
        return []
    suffix = path.suffix.lower()
    if head == OLE_MAGIC:
        data = path.read_bytes()
        if ENCRYPTED_STREAM in data:
            log.error(
                "the workbook is password-protected (encrypted); open it in Excel, remove the password "
                "(File > Info > Protect Workbook) and save it again as .xlsx"
            )
        else:
            log.error("this is a legacy Excel 97-2003 (.xls) file; save it as .xlsx (or .csv) and try again")
        return []
    if suffix in XLSX_SUFFIXES or (suffix not in CSV_SUFFIXES and head[:2] == b"PK"):
        return _read_xlsx(path, log)
    if suffix in CSV_SUFFIXES:
        return _read_csv(path, log)
    log.error(f"unsupported file type {suffix or '(no extension)'!r}; use .xlsx or .csv")
    return []


def _read_xlsx(path: Path, log: Collector) -> list[RawSheet]:
    import openpyxl
    from openpyxl.utils.exceptions import InvalidFileException

    try:
        wb = openpyxl.load_workbook(path, data_only=True)
    except (zipfile.BadZipFile, InvalidFileException, KeyError, OSError, ValueError, TypeError) as exc:
        log.error(f"cannot read the file as an .xlsx workbook ({type(exc).__name__}: {exc})")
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


def _read_csv(path: Path, log: Collector) -> list[RawSheet]:
    raw = path.read_bytes()
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        text = raw.decode("cp1252", errors="replace")
        log.warn("the file is not UTF-8; read it as Windows-1252 (check accented names)", sheet=path.name)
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
