"""Recognise a sheet row as the header of a long, wide or metadata table (see :mod:`.layouts`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from openpyxl.utils import get_column_letter

from .sheets import RawSheet
from ..schema import match_header, unit_factor

#: Canonical columns of a long table; a long header names at least two of them.
LONG_KEYS = {"specimen", "species", "group", "vertebra", "length"}


@dataclass
class Header:
    """A recognised header row: its kind, the canonical columns it names and the cells it does not."""

    kind: str  # "long" | "wide" | "metadata"
    row: int
    columns: dict[str, tuple[int, str, str | None]]  # canonical -> (col, text, unit)
    others: list[tuple[int, str]]  # unrecognised header cells (wide: specimen columns)
    duplicates: list[tuple[str, int, int]]  # (canonical, first col, duplicate col)


def column_letter(c: int) -> str:
    """Spreadsheet letter of 1-based column ``c`` (1 → A)."""
    return get_column_letter(c)


def classify_header(sheet: RawSheet, r: int) -> Header | None:
    """Recognise row ``r`` as a long, wide or metadata header, or return ``None``."""
    row = sheet.rows[r - 1]
    rec: dict[str, tuple[int, str, str | None]] = {}
    dups, others = [], []
    for c, v in enumerate(row, start=1):
        if v is None or (r, c) in sheet.filled:
            continue
        col, unit = match_header(v)
        if col is None:
            others.append((c, str(v)))
        elif col in rec:
            dups.append((col, rec[col][0], c))
        else:
            rec[col] = (c, str(v), unit)
    keys = set(rec)
    if keys & {"vertebra", "length"} and len(keys & LONG_KEYS) >= 2:
        kind = "long"
    elif "vertebra" in keys and keys <= {"vertebra", "unit", "notes"} and others:
        kind = "wide"
    elif "specimen" in keys and keys & {"species", "group", "family", "source"} and not keys & {"vertebra", "length"}:
        kind = "metadata"
    else:
        return None
    return Header(kind, r, rec, others, dups)


def is_blank(sheet: RawSheet, r: int) -> bool:
    """Row ``r`` (1-based) has no value."""
    return all(v is None for v in sheet.rows[r - 1])


def is_unit_word(v: Any) -> bool:
    """``v`` is a bare length unit (``mm``, ``(cm)``, ...)."""
    return v is not None and unit_factor(str(v).strip("()[] ")) is not None
