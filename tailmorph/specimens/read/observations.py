"""What the table readers collect from a file before cross-checks: located lengths and attributes."""

from __future__ import annotations

from dataclasses import dataclass, field

from .issues import Collector

#: Per-specimen attributes a long or metadata table may give.
ATTRS = ("species", "group", "family", "source")


@dataclass(frozen=True)
class Where:
    """Location of a cell."""

    sheet: str
    row: int | None
    column: str | None = None
    header: str | None = None

    def kw(self, specimen: str | None = None) -> dict:
        return dict(sheet=self.sheet, row=self.row, column=self.column, header=self.header, specimen=specimen)


@dataclass
class LengthObs:
    """One length cell: the number as written and the factor of its unit to mm.

    ``factor`` is ``None`` while the length is undeclared (no cell, row, column or
    header gives a unit); the file's inferred unit is filled in before assembly.
    """

    specimen: str
    vertebra: int
    value: float
    factor: float | None
    where: Where
    notes: str | None = None
    #: whether ``factor`` is the file's inferred unit (no declaration)
    unit_inferred: bool = False

    @property
    def length_mm(self) -> float:
        """Centrum length, mm (undeclared lengths must have been given the file's unit first)."""
        if self.factor is None:
            raise ValueError(f"{self.specimen} Ca{self.vertebra}: unit not resolved yet")
        return self.value * self.factor


@dataclass
class UnitSite:
    """A table (long, one-row-per-specimen) or a specimen column (wide) with undeclared lengths."""

    where: Where
    specimen: str | None
    what: str  # "the lengths" | "this specimen column"


@dataclass
class AttrObs:
    specimen: str
    attr: str
    value: str
    where: Where


@dataclass
class Observations:
    """Everything read from one file, before cross-checks."""

    lengths: list[LengthObs] = field(default_factory=list)
    attrs: list[AttrObs] = field(default_factory=list)
    #: (specimen, vertebra) pairs whose length cell was bad or empty (already reported).
    reported: set[tuple[str, int]] = field(default_factory=set)
    #: specimen -> where it first appears (for errors about a specimen as a whole).
    first_seen: dict[str, Where] = field(default_factory=dict)
    #: specimens whose vertebra numbering problems were already reported at the sheet level.
    numbering_reported: set[str] = field(default_factory=set)
    #: tables without a species column: (attr, Where of header row, specimens in the table).
    missing_attr_columns: list[tuple[str, Where, set[str]]] = field(default_factory=list)
    #: (specimen, vertebra) -> where it was first given (any row with a valid vertebra number).
    seen: dict[tuple[str, int], Where] = field(default_factory=dict)
    #: tables or columns whose lengths declare no unit (warned once the file's unit is inferred).
    unit_sites: list[UnitSite] = field(default_factory=list)
    has_metadata: bool = False
    n_tables: int = 0

    def first_time(self, spec: str, vert: int, where: Where, log: Collector) -> bool:
        """Record that ``spec`` has ``vert`` at ``where``; a second time is an error (returns False)."""
        prev = self.seen.get((spec, vert))
        if prev is None:
            self.seen[(spec, vert)] = where
            return True
        log.error(f"Ca{vert} is given twice for this specimen (also at sheet {prev.sheet!r} row {prev.row}, "
                  f"column {prev.column}); keep one", **where.kw(spec))
        return False
