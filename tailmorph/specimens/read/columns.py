"""What a header cell may say: canonical columns and their aliases, units after a header, vertebra headers.

Headers are matched after :func:`~tailmorph.specimens.schema.header_key`
(lower-case, everything except letters and digits removed), so ``"Centrum
length"``, ``"centrum_length"`` and ``"CENTRUM-LENGTH"`` are the same header. A
unit may follow a length header: ``"length (mm)"``, ``"length [cm]"``,
``"length_mm"``, ``"length_m"``. The aliases of each canonical column are in
:data:`HEADER_ALIASES`.

Vertebra headers (one-row-per-specimen layout)
----------------------------------------------
A column whose header names one caudal vertebra holds that vertebra's length:
``Ca1``, ``Ca 1``, ``Ca_01``, ``CA1``, ``Cd1``, ``Cau1``, ``caudal 1``, ``caudal
vertebra 1``, optionally with a unit (``Ca1 (mm)``). A bare ``C1`` is read as
caudal only when no header of that row names another region or uses an explicit
caudal prefix (``C`` is also the cervical prefix): ``C1 … C20`` alone are Ca1 …
Ca20 (with a warning); next to ``Ca`` or ``T``/``L``/``S`` headers they are
cervical and ignored. Bare numbers (``1``, ``2``) are not vertebra headers.
"""

from __future__ import annotations

import re

from ..schema import header_key

#: Canonical column -> accepted header spellings (matched after :func:`header_key`).
HEADER_ALIASES: dict[str, tuple[str, ...]] = {
    "specimen": (
        "specimen",
        "specimen id",
        "id",
        "specimen number",
        "specimen no",
        "catalogue number",
        "catalog number",
        "catalogue no",
        "catalog no",
        "catalogue",
        "catalog",
        "cat no",
        "museum number",
        "museum id",
        "voucher",
    ),
    "species": ("species", "taxon", "species name", "binomial"),
    "group": ("group", "locomotor group", "functional group", "category"),
    "family": ("family",),
    "vertebra": (
        "vertebra",
        "vertebra number",
        "vertebra no",
        "caudal vertebra",
        "caudal",
        "vertebral position",
        "position",
    ),
    "length": ("length", "centrum length", "caudal length", "vertebra length", "centrum"),
    "unit": ("unit", "units"),
    "notes": ("notes", "note", "comment", "comments", "remarks"),
    "source": ("source", "reference", "citation", "data source"),
}

#: Sheets with these names (after :func:`header_key`) are documentation and are never read
#: as data (the template's README sheet contains example tables).
DOCUMENTATION_SHEETS = ("readme", "about", "instructions", "allowedgroups")

_ALIAS_TO_COLUMN = {header_key(a): col for col, aliases in HEADER_ALIASES.items() for a in aliases}

_UNIT_SUFFIX = re.compile(
    r"^(?P<name>.*?)[\s_\-]*(?:[\(\[]\s*(?P<u1>[A-Za-z]+)\s*[\)\]]|[\s_\-]+(?P<u2>mm|cm)|_(?P<u3>m))\s*$"
)
_CAUDAL_HEADER = re.compile(r"^(?:ca|cd|cau|caudal|caudal vertebra)[\s._\-]*0*(?P<num>\d+)$", re.I)
_BARE_C_HEADER = re.compile(r"^c[\s._\-]*0*(?P<num>\d+)$", re.I)
_OTHER_REGION_HEADER = re.compile(r"^(?:t|th|l|s|thoracic|lumbar|sacral|cervical)[\s._\-]*\d+$", re.I)


def accepted_names(column: str) -> str:
    """The accepted header spellings of a canonical column, quoted, for error messages.

    >>> accepted_names("species")
    "'species', 'taxon', 'species name', 'binomial'"
    """
    return ", ".join(repr(a) for a in HEADER_ALIASES[column])


def split_unit(text: str) -> tuple[str, str | None]:
    """Split a trailing unit off a header: ``"length (mm)" -> ("length", "mm")``.

    Recognised forms are ``name (unit)``, ``name [unit]``, ``name_mm``, ``name mm``,
    ``name-cm`` and ``name_m``. Anything else returns ``(text, None)``. The unit is
    returned as written (it may be an unknown unit, which the caller reports).
    """
    m = _UNIT_SUFFIX.match(text.strip())
    if not m or not m.group("name"):
        return text.strip(), None
    return m.group("name"), m.group("u1") or m.group("u2") or m.group("u3")


def match_header(text: object) -> tuple[str | None, str | None]:
    """Canonical column name and unit (as written) of a header cell.

    Returns ``(None, None)`` when the header is not a known alias.

    >>> match_header("Centrum length [cm]")
    ('length', 'cm')
    >>> match_header("length_mm")
    ('length', 'mm')
    >>> match_header("Catalogue No.")
    ('specimen', None)
    """
    if text is None:
        return None, None
    raw = str(text).strip()
    col = _ALIAS_TO_COLUMN.get(header_key(raw))
    if col is not None:
        return col, None
    name, unit = split_unit(raw)
    if unit is not None:
        col = _ALIAS_TO_COLUMN.get(header_key(name))
        if col == "length":
            return col, unit
    return None, None


def vertebra_header(text: object) -> tuple[str, int | None, str | None]:
    """Classify a header cell as a vertebra column: ``(kind, number, unit as written)``.

    ``kind`` is ``"caudal"`` (``Ca3``, ``caudal 3``), ``"bare_c"`` (``C3``: caudal or
    cervical, see the module docstring), ``"other_region"`` (``T3``, ``L3``, ``S3``) or
    ``""`` (not a vertebra header; number and unit ``None``).

    >>> vertebra_header("Ca 12 (mm)"), vertebra_header("C3"), vertebra_header("L1"), vertebra_header("species")
    (('caudal', 12, 'mm'), ('bare_c', 3, None), ('other_region', None, None), ('', None, None))
    """
    if text is None or not isinstance(text, str):
        return "", None, None
    name, unit = split_unit(text)
    for kind, pattern in (("caudal", _CAUDAL_HEADER), ("bare_c", _BARE_C_HEADER)):
        m = pattern.match(name.strip())
        if m and int(m.group("num")) >= 1:
            return kind, int(m.group("num")), unit
    if _OTHER_REGION_HEADER.match(text.strip()):
        return "other_region", None, None
    return "", None, None


def is_documentation_sheet(name: str) -> bool:
    """Whether a sheet is documentation (README, about, instructions, allowed groups), not data."""
    return header_key(name) in DOCUMENTATION_SHEETS
