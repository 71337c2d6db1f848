"""Problems found while reading specimen spreadsheets, collected into one report.

Reading never stops at the first problem: every error and warning is recorded
as an :class:`Issue` that names its file, sheet, row and column, and the whole
list is shown at once (:class:`Report`). ``load_specimens`` raises
:class:`SpecimenError` carrying every error, and emits every warning as a
:class:`SpecimenWarning`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable

import pandas as pd

ERROR = "error"
WARNING = "warning"

#: Columns of :meth:`Report.to_frame`.
REPORT_COLUMNS = ("severity", "file", "sheet", "row", "column", "header", "specimen", "message")


class SpecimenWarning(UserWarning):
    """A suspicious but possible value (never silently edited), or an assumption made while reading."""


@dataclass(frozen=True)
class Issue:
    """One problem in a specimen spreadsheet.

    Attributes
    ----------
    severity : {"error", "warning"}
    file : str
        File name (as given to the reader).
    sheet : str or None
        Sheet name; for CSV files the file name; ``None`` for whole-file problems.
    row : int or None
        1-based spreadsheet row; ``None`` when the problem is not in one row
        (e.g. a missing column is reported at the header row; a whole-file
        problem has no row).
    column : str or None
        Spreadsheet column letter (``"C"``), or the name of a missing column.
    header : str or None
        The header text of that column, as written.
    specimen : str or None
        The specimen concerned, when known.
    message : str
        What is wrong and, where possible, how to fix it.
    """

    severity: str
    file: str
    sheet: str | None
    row: int | None
    column: str | None
    header: str | None
    specimen: str | None
    message: str

    def location(self) -> str:
        """``"file.xlsx, sheet 'long', row 5, column C (length_mm)"``."""
        parts = [self.file]
        if self.sheet is not None and self.sheet != Path(self.file).name:
            parts.append(f"sheet {self.sheet!r}")
        if self.row is not None:
            parts.append(f"row {self.row}")
        if self.column is not None:
            col = f"column {self.column}"
            if self.header is not None and self.header != self.column:
                col += f" ({self.header})"
            parts.append(col)
        return ", ".join(parts)

    def __str__(self) -> str:
        who = f" [specimen {self.specimen}]" if self.specimen is not None else ""
        return f"{self.severity}: {self.location()}{who}: {self.message}"


@dataclass
class Report:
    """All errors and warnings found in one file.

    Attributes
    ----------
    file : str
        The file checked.
    errors : list of Issue
    warnings : list of Issue
    n_specimens, n_vertebrae : int
        Counts of what could be read (0 when nothing could).
    """

    file: str
    errors: list[Issue] = field(default_factory=list)
    warnings: list[Issue] = field(default_factory=list)
    n_specimens: int = 0
    n_vertebrae: int = 0

    @property
    def ok(self) -> bool:
        """``True`` when there are no errors (warnings allowed)."""
        return not self.errors

    def to_frame(self) -> pd.DataFrame:
        """One row per issue, errors first; columns :data:`REPORT_COLUMNS`."""
        rows = [vars(i) for i in self.errors + self.warnings]
        return pd.DataFrame(rows, columns=list(REPORT_COLUMNS))

    def format(self, max_lines: int | None = None) -> str:
        """A human-readable report: a summary line, then one line per issue."""
        status = "OK" if self.ok else "FAILED"
        head = (
            f"{self.file}: {status} — {len(self.errors)} error(s), {len(self.warnings)} warning(s); "
            f"{self.n_specimens} specimen(s), {self.n_vertebrae} vertebra(e) read"
        )
        lines = [str(i) for i in self.errors + self.warnings]
        if max_lines is not None and len(lines) > max_lines:
            lines = lines[:max_lines] + [f"... and {len(lines) - max_lines} more"]
        return "\n".join([head, *lines])

    def __str__(self) -> str:
        return self.format()


class SpecimenError(ValueError):
    """Errors in a specimen spreadsheet; ``problems`` lists every one (each names its location).

    Attributes
    ----------
    problems : list of Issue
        Every error found (not only the first).
    warnings : list of Issue
        Warnings found in the same pass.
    """

    def __init__(self, problems: Iterable[Issue], warnings: Iterable[Issue] = (), file: str | None = None):
        self.problems = list(problems)
        self.warnings = list(warnings)
        self.file = file
        lines = [str(p) for p in self.problems[:50]]
        if len(self.problems) > 50:
            lines.append(f"... and {len(self.problems) - 50} more")
        where = f" in {file}" if file else ""
        super().__init__(f"{len(self.problems)} error(s){where}:\n" + "\n".join(lines))


class Collector:
    """Accumulates issues for one file while it is read (internal helper)."""

    def __init__(self, file: str):
        self.file = file
        self.errors: list[Issue] = []
        self.warnings: list[Issue] = []

    def _issue(self, severity, message, sheet=None, row=None, column=None, header=None, specimen=None) -> Issue:
        return Issue(
            severity=severity,
            file=self.file,
            sheet=sheet,
            row=row,
            column=column,
            header=None if header is None else str(header),
            specimen=specimen,
            message=message,
        )

    def error(self, message: str, **where) -> None:
        """Record an error at ``sheet=, row=, column=, header=, specimen=``."""
        self.errors.append(self._issue(ERROR, message, **where))

    def warn(self, message: str, **where) -> None:
        """Record a warning at ``sheet=, row=, column=, header=, specimen=``."""
        self.warnings.append(self._issue(WARNING, message, **where))

    def report(self, n_specimens: int = 0, n_vertebrae: int = 0) -> Report:
        return Report(self.file, list(self.errors), list(self.warnings), n_specimens, n_vertebrae)
