"""Recognise a sheet row as the header of a table: long, wide, one-row-per-specimen or metadata (see :mod:`.tables`)."""

from __future__ import annotations

from dataclasses import dataclass, field

from openpyxl.utils import get_column_letter

from .columns import match_header, vertebra_header
from .sheets import RawSheet

#: Canonical columns of a long table; a long header names at least two of them.
LONG_KEYS = {"specimen", "species", "group", "vertebra", "length"}
#: Kinds of table, as named in messages.
KIND_NAMES = {
    "long": "long (one row per vertebra)",
    "wide": "wide (one column per specimen)",
    "per_specimen": "one row per specimen (columns Ca1, Ca2, ...)",
    "metadata": "metadata",
}


@dataclass
class Header:
    """A recognised header row: its kind, the canonical columns it names and the cells it does not.

    ``vertebrae`` maps a column to ``(vertebra number, header text, unit as written)``
    for the vertebra columns of a one-row-per-specimen table; ``cervical`` lists
    ``C<n>`` header cells read as cervical (ignored) and ``bare_c`` says whether
    ``C<n>`` headers were read as caudal.
    """

    kind: str  # "long" | "wide" | "per_specimen" | "metadata"
    row: int
    columns: dict[str, tuple[int, str, str | None]]  # canonical -> (col, text, unit)
    others: list[tuple[int, str]]  # unrecognised header cells (wide: specimen columns)
    duplicates: list[tuple[str, int, int]]  # (canonical, first col, duplicate col)
    vertebrae: dict[int, tuple[int, str, str | None]] = field(default_factory=dict)
    cervical: list[tuple[int, str]] = field(default_factory=list)
    bare_c: bool = False


def column_letter(c: int) -> str:
    """Spreadsheet letter of 1-based column ``c`` (1 → A)."""
    return get_column_letter(c)


def _vertebra_columns(others: list[tuple[int, str]]):
    """Split unrecognised header cells into vertebra columns, cervical ``C<n>`` cells and the rest."""
    kinds = {c: vertebra_header(text) for c, text in others}
    explicit = any(k == "caudal" for k, _, _ in kinds.values())
    other_region = any(k == "other_region" for k, _, _ in kinds.values())
    bare_is_caudal = not explicit and not other_region
    vertebrae, cervical, rest = {}, [], []
    for c, text in others:
        kind, n, unit = kinds[c]
        if kind == "caudal" or (kind == "bare_c" and bare_is_caudal):
            vertebrae[c] = (n, text, unit)
        elif kind == "bare_c":
            cervical.append((c, text))
        else:
            rest.append((c, text))
    bare_c = bare_is_caudal and any(k == "bare_c" for k, _, _ in kinds.values())
    return vertebrae, cervical, rest, bare_c


def classify_header(sheet: RawSheet, r: int) -> Header | None:
    """Recognise row ``r`` as a long, wide, one-row-per-specimen or metadata header, or return ``None``."""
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
        return Header("long", r, rec, others, dups)
    if "vertebra" in keys and keys <= {"vertebra", "unit", "notes"} and others:
        return Header("wide", r, rec, others, dups)
    if "specimen" in keys and not keys & {"vertebra", "length"}:
        vertebrae, cervical, rest, bare_c = _vertebra_columns(others)
        if vertebrae:
            return Header("per_specimen", r, rec, rest, dups, vertebrae, cervical, bare_c)
        if keys & {"species", "group", "family", "source"}:
            return Header("metadata", r, rec, others, dups)
    return None


def is_blank(sheet: RawSheet, r: int) -> bool:
    """Row ``r`` (1-based) has no value."""
    return all(v is None for v in sheet.rows[r - 1])
