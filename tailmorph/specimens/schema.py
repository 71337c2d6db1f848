"""The tidy specimen schema, allowed group labels and header aliases.

This module only *describes* things (names, aliases, units); it reads no files.

Tidy schema
-----------
:func:`tailmorph.specimens.load_specimens` returns one row per measured caudal
vertebra with the columns listed in :data:`TIDY_COLUMNS`:

============  =========  ==========================================================
column        dtype      meaning
============  =========  ==========================================================
specimen      str        specimen identifier (museum catalogue number)
species       str        species name as written in the spreadsheet
group         str        ``"inertial_manoeuvrer"``, ``"non_specialist"`` or
                         ``"aquatic"`` (kept, but left out of the two-group
                         statistics; see :data:`OTHER_GROUPS`)
family        str / NaN  family, if given
vertebra      int        caudal vertebra number, 1 = Ca1 (first free vertebra
                         distal to the sacrum)
length_mm     float      centrum length, mm (cm values are converted)
source        str        where the measurements come from ("unspecified" if the
                         spreadsheet has no source); synthetic data say SYNTHETIC
notes         str / NaN  free-text notes, if given
file          str        file the length was read from
sheet         str        sheet name (for CSV files: the file name)
row           int        1-based spreadsheet row of the length cell
column        str        spreadsheet column letter of the length cell
============  =========  ==========================================================

Header matching
---------------
Headers are matched after :func:`header_key` (lower-case, everything except
letters and digits removed), so ``"Centrum length"``, ``"centrum_length"`` and
``"CENTRUM-LENGTH"`` are the same header. A unit may follow a length header:
``"length (mm)"``, ``"length [cm]"``, ``"length_mm"``. The aliases of each
canonical column are in :data:`HEADER_ALIASES`.

Group labels
------------
Allowed group labels and their aliases are in :data:`GROUP_ALIASES`; they are
matched with :func:`header_key` too (so ``"Non-specialist"``, ``"non specialist"``
and ``"NS"`` all mean ``"non_specialist"``).

:data:`GROUPS` are the two groups that :func:`~tailmorph.specimens.compare_groups`
compares (docs/model.md §7). :data:`OTHER_GROUPS` are accepted labels for tails that
belong to neither, e.g. ``"aquatic"`` for cetacean tails (the shipped real example,
Gillet et al. 2022): such specimens load, get metrics and appear in every figure,
and the group comparison leaves them out with a note saying how many.
:data:`ALL_GROUPS` is both.
"""

from __future__ import annotations

import re

#: Canonical group labels (docs/model.md §7).
INERTIAL = "inertial_manoeuvrer"
NON_SPECIALIST = "non_specialist"
#: The two groups compared by the statistics (Welch's t-test).
GROUPS: tuple[str, str] = (INERTIAL, NON_SPECIALIST)
#: Tails that are neither: aquatic (swimming) tails, e.g. cetaceans.
AQUATIC = "aquatic"
#: Accepted groups that the two-group statistics leave out (with a note).
OTHER_GROUPS: tuple[str, ...] = (AQUATIC,)
#: Every accepted group label.
ALL_GROUPS: tuple[str, ...] = GROUPS + OTHER_GROUPS

#: Human descriptions of the groups (used by the template README).
GROUP_DESCRIPTIONS = {
    INERTIAL: "Inertial manoeuvrers: documented in the literature, or seen in video, to swing the tail "
    "actively and rapidly during long aerial phases.",
    NON_SPECIALIST: "Mouse-like non-specialists (e.g. Muridae, Cricetidae, Heteromyidae, Soricidae): "
    "quadrupedal, terrestrial, long tails without an obvious specialised function.",
    AQUATIC: "Aquatic tails (e.g. whales, dolphins, porpoises): the tail propels the animal in water. Accepted and "
    "measured like any other, but left out of the two-group comparison (inertial manoeuvrers vs non-specialists).",
}

#: Accepted spellings of each group, as written (matched after :func:`header_key`).
GROUP_ALIASES: dict[str, tuple[str, ...]] = {
    INERTIAL: (
        "inertial_manoeuvrer",
        "inertial manoeuvrer",
        "inertial maneuverer",
        "inertial manoeuvrers",
        "inertial maneuverers",
        "inertial",
        "manoeuvrer",
        "maneuverer",
        "IM",
    ),
    NON_SPECIALIST: (
        "non_specialist",
        "non-specialist",
        "non specialist",
        "nonspecialist",
        "non-specialists",
        "mouse-like",
        "mouse-like non-specialist",
        "NS",
    ),
    AQUATIC: (
        "aquatic",
        "aquatic tail",
        "aquatic specialist",
        "swimmer",
        "AQ",
    ),
}

#: Canonical column -> accepted header spellings (matched after :func:`header_key`).
HEADER_ALIASES: dict[str, tuple[str, ...]] = {
    "specimen": (
        "specimen",
        "specimen id",
        "specimen number",
        "specimen no",
        "catalogue number",
        "catalog number",
        "catalogue no",
        "catalog no",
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

#: Columns of the tidy frame returned by ``load_specimens`` (in order).
TIDY_COLUMNS: tuple[str, ...] = (
    "specimen",
    "species",
    "group",
    "family",
    "vertebra",
    "length_mm",
    "source",
    "notes",
    "file",
    "sheet",
    "row",
    "column",
)

#: Required per-specimen attributes.
REQUIRED_ATTRIBUTES = ("species", "group")
#: Optional per-specimen attributes.
OPTIONAL_ATTRIBUTES = ("family", "source")

#: ``source`` value used when a spreadsheet gives none.
UNSPECIFIED_SOURCE = "unspecified"

#: Unit spelling -> factor to mm.
UNIT_FACTORS: dict[str, float] = {
    "mm": 1.0,
    "millimetre": 1.0,
    "millimetres": 1.0,
    "millimeter": 1.0,
    "millimeters": 1.0,
    "cm": 10.0,
    "centimetre": 10.0,
    "centimetres": 10.0,
    "centimeter": 10.0,
    "centimeters": 10.0,
}

#: Sheets with these names (after :func:`header_key`) are documentation and are never read
#: as data (the template's README sheet contains example tables).
DOCUMENTATION_SHEETS = ("readme", "about", "instructions", "allowedgroups")


def header_key(text: object) -> str:
    """Normalise a header or label for matching: lower-case letters and digits only.

    >>> header_key("  Centrum Length (mm) ")
    'centrumlengthmm'
    """
    return re.sub(r"[^a-z0-9]", "", str(text).lower())


_ALIAS_TO_COLUMN = {header_key(a): col for col, aliases in HEADER_ALIASES.items() for a in aliases}
_ALIAS_TO_GROUP = {header_key(a): g for g, aliases in GROUP_ALIASES.items() for a in aliases}
_UNIT_KEYS = {header_key(u): f for u, f in UNIT_FACTORS.items()}

_UNIT_SUFFIX = re.compile(r"^(?P<name>.*?)[\s_\-]*(?:[\(\[]\s*(?P<u1>[A-Za-z]+)\s*[\)\]]|[\s_\-]+(?P<u2>mm|cm))\s*$")


def unit_factor(text: object) -> float | None:
    """Factor from the given unit to mm (``"cm"`` -> 10.0), or ``None`` if not a known unit."""
    return _UNIT_KEYS.get(header_key(text))


def split_unit(text: str) -> tuple[str, str | None]:
    """Split a trailing unit off a header: ``"length (mm)" -> ("length", "mm")``.

    Recognised forms are ``name (unit)``, ``name [unit]``, ``name_mm``, ``name mm``
    and ``name-cm``. Anything else returns ``(text, None)``. The unit is returned
    as written (it may be an unknown unit, which the caller reports).
    """
    m = _UNIT_SUFFIX.match(text.strip())
    if not m or not m.group("name"):
        return text.strip(), None
    return m.group("name"), m.group("u1") or m.group("u2")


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


def canonical_group(text: object) -> str | None:
    """Canonical group label for an accepted spelling, else ``None``.

    >>> canonical_group("Non-specialist"), canonical_group("IM"), canonical_group("Aquatic"), canonical_group("arboreal")
    ('non_specialist', 'inertial_manoeuvrer', 'aquatic', None)
    """
    if text is None:
        return None
    return _ALIAS_TO_GROUP.get(header_key(text))


def is_documentation_sheet(name: str) -> bool:
    """Whether a sheet is documentation (README, about, instructions, allowed groups), not data."""
    return header_key(name) in DOCUMENTATION_SHEETS
