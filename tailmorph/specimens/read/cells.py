"""Interpret single cells: lengths, vertebra numbers, labels.

Each parser returns ``(value, problem)``: exactly one is ``None``. The problem
is a sentence for the user; the caller adds the location.

Accepted values
---------------
* **length**: a number (``12.5``), or text holding only a number, optionally with
  a unit: ``"12.5"``, ``"12.5 mm"``, ``"1.25cm"``, ``"0.0125 m"``. A decimal comma (``"12,5"``) is
  accepted only in ``;``-separated CSV files. Dates, booleans, NaN/inf, other
  text and empty cells are errors.
* **vertebra**: a positive whole number (``3``, ``3.0``, ``"3"``) or a caudal
  label ``Ca3``, ``Ca 3``, ``CA03``, ``Cd3``, ``caudal 3`` (1 = Ca1). Labels of
  other regions (``C3``, ``T3``, ``L3``, ``S3``) are errors.
"""

from __future__ import annotations

import datetime as _dt
import math
import numbers
import re
from typing import Any

from .units import ACCEPTED, unit_factor

_NUMBER = r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?"
_LENGTH_TEXT = re.compile(rf"^(?P<num>{_NUMBER})\s*(?P<unit>[A-Za-z]+)?$")
_VERTEBRA_TEXT = re.compile(r"^(?:(?P<prefix>ca|cd|cau|caudal|caudal vertebra)[\s._\-]*)?0*(?P<num>\d+)$", re.I)
_OTHER_REGION = re.compile(r"^(?P<prefix>c|t|th|l|s)[\s._\-]*\d+$", re.I)


def is_number(value: Any) -> bool:
    """A real number (int/float/numpy), not a bool."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def parse_length(value: Any, decimal_comma: bool = False) -> tuple[tuple[float, str | None] | None, str | None]:
    """Parse a length cell into ``((number, unit_or_None), None)`` or ``(None, problem)``.

    The number is returned as written (no unit conversion); the unit is the
    unit written in the cell itself, if any.
    """
    if value is None:
        return None, "empty length"
    if isinstance(value, bool):
        return None, f"length is a TRUE/FALSE value ({value!r}), not a number"
    if isinstance(value, (_dt.datetime, _dt.date, _dt.time, _dt.timedelta)):
        return None, f"length is a date/time ({value}), not a number (did the spreadsheet auto-format it?)"
    if is_number(value):
        x = float(value)
        if not math.isfinite(x):
            return None, f"length is not a finite number ({value!r})"
        return (x, None), None
    text = str(value).strip()
    if decimal_comma and re.fullmatch(r"[+-]?\d+,\d+", text.split()[0] if text else ""):
        text = text.replace(",", ".", 1)
    m = _LENGTH_TEXT.match(text)
    if not m:
        hint = " (use a decimal point: 12.5, not 12,5)" if re.fullmatch(r"[+-]?\d+,\d+", text) else ""
        return None, f"length {text!r} is not a number{hint}"
    unit = m.group("unit")
    if unit is not None and unit_factor(unit) is None:
        return None, f"length {text!r} has unknown unit {unit!r} (use {ACCEPTED})"
    x = float(m.group("num"))
    if not math.isfinite(x):
        return None, f"length {text!r} is not a finite number"
    return (x, unit), None


def parse_vertebra(value: Any) -> tuple[int | None, str | None]:
    """Parse a vertebra cell into ``(number, None)`` (1 = Ca1) or ``(None, problem)``."""
    if value is None:
        return None, "empty vertebra number"
    if isinstance(value, bool) or isinstance(value, (_dt.datetime, _dt.date, _dt.time)):
        return None, f"vertebra {value!r} is not a vertebra number"
    if is_number(value):
        x = float(value)
        if not math.isfinite(x) or x != int(x):
            return None, f"vertebra {value!r} is not a whole number"
        if x < 1:
            return None, f"vertebra {value!r}: numbers start at 1 (= Ca1)"
        return int(x), None
    text = str(value).strip()
    m = _VERTEBRA_TEXT.match(text)
    if m:
        n = int(m.group("num"))
        if n < 1:
            return None, f"vertebra {text!r}: numbers start at 1 (= Ca1)"
        return n, None
    if _OTHER_REGION.match(text):
        return None, f"vertebra {text!r} is not a caudal label (use Ca1, Ca2, ... or 1, 2, ...)"
    try:
        x = float(text)
    except ValueError:
        return None, f"vertebra {text!r} is not a vertebra number (use Ca1, Ca2, ... or 1, 2, ...)"
    return parse_vertebra(x)


def parse_text(value: Any) -> str | None:
    """A label cell as text: whole-number floats lose their ``.0`` (catalogue ``12345.0`` -> ``"12345"``)."""
    if value is None:
        return None
    if is_number(value) and not isinstance(value, bool):
        x = float(value)
        if math.isfinite(x) and x == int(x):
            return str(int(x))
        return repr(x)
    if isinstance(value, _dt.datetime):
        return value.isoformat()
    text = " ".join(str(value).split())
    return text or None
