"""Length units: the accepted spellings, their factors to mm, and combining the declarations of one length.

A length's unit may be declared by the cell (``"12.1 mm"``), the row's ``unit``
cell, the column header (``length_cm``, ``MVZ 1234 (cm)``, ``Ca1 (mm)``) or a
``unit`` row under a header. Declarations that disagree are an error. A length
with no declaration is *undeclared*: its unit is inferred once per file from the
magnitudes (:func:`tailmorph.specimens.read.plausibility.infer_file_unit`).
"""

from __future__ import annotations

from typing import Any

from ..schema import header_key
from .issues import Collector
from .observations import Where

#: Factors to mm of the three accepted units.
MM, CM, M = 1.0, 10.0, 1000.0
#: Factor -> the unit's short name (used in messages).
UNIT_NAMES: dict[float, str] = {MM: "mm", CM: "cm", M: "m"}
#: Factor -> the unit's word (used in messages: "values look like metres").
UNIT_WORDS: dict[float, str] = {MM: "millimetres", CM: "centimetres", M: "metres"}

#: Unit spelling -> factor to mm.
UNIT_FACTORS: dict[str, float] = {
    "mm": MM,
    "millimetre": MM,
    "millimetres": MM,
    "millimeter": MM,
    "millimeters": MM,
    "cm": CM,
    "centimetre": CM,
    "centimetres": CM,
    "centimeter": CM,
    "centimeters": CM,
    "m": M,
    "metre": M,
    "metres": M,
    "meter": M,
    "meters": M,
}
#: How the accepted units are named in messages.
ACCEPTED = "mm, cm or m"

_UNIT_KEYS = {header_key(u): f for u, f in UNIT_FACTORS.items()}


def unit_factor(text: object) -> float | None:
    """Factor from the given unit to mm (``"cm"`` -> 10.0), or ``None`` if not a known unit."""
    return _UNIT_KEYS.get(header_key(text))


def is_unit_word(v: Any) -> bool:
    """``v`` is a bare length unit (``mm``, ``(cm)``, ...)."""
    return v is not None and unit_factor(str(v).strip("()[] ")) is not None


def unit_from(text: Any, where: Where, log: Collector, specimen: str | None = None) -> float | None:
    """Factor of a declared unit; an unknown unit is an error at ``where`` (returns ``None``)."""
    if text is None:
        return None
    factor = unit_factor(str(text).strip("()[] "))
    if factor is None:
        log.error(f"unknown unit {text!r} (use {ACCEPTED})", **where.kw(specimen))
    return factor


def resolve_unit(declared: list[tuple[str, float | None]], where: Where, log: Collector,
                 specimen: str) -> tuple[float | None, bool]:
    """Combine the unit declarations ``[(who declares it, factor or None)]`` of one length.

    Returns ``(factor, ok)``: the declared factor (``None`` when nothing declares a
    unit: undeclared) and ``ok`` (``False`` when declarations conflict, reported at ``where``).
    """
    factors = {f for _, f in declared if f is not None}
    if len(factors) > 1:
        text = ", ".join(f"{who} says {UNIT_NAMES[f]}" for who, f in declared if f is not None)
        log.error(f"conflicting units for this length: {text}", **where.kw(specimen))
        return None, False
    return (factors.pop() if factors else None), True
