"""The tidy specimen schema and the group vocabulary (built-in labels, their aliases, user labels).

This module only *describes* things (names, labels); it reads no files. What a
spreadsheet's headers and units may say is the reader's vocabulary
(:mod:`tailmorph.specimens.read.columns`, :mod:`tailmorph.specimens.read.units`).

Tidy schema
-----------
:func:`tailmorph.specimens.load_specimens` returns one row per measured caudal
vertebra with the columns listed in :data:`TIDY_COLUMNS`:

============  =========  ==========================================================
column        dtype      meaning
============  =========  ==========================================================
specimen      str        specimen identifier (museum catalogue number)
species       str        species name as written in the spreadsheet
group         str / NaN  group label (see below); NaN when the file gives none
family        str / NaN  family, if given
vertebra      int        caudal vertebra number, 1 = Ca1 (first free vertebra
                         distal to the sacrum)
length_mm     float      centrum length, mm (cm and m values are converted)
source        str        where the measurements come from ("unspecified" if the
                         spreadsheet has no source); synthetic data say SYNTHETIC
notes         str / NaN  free-text notes, if given
file          str        file the length was read from
sheet         str        sheet name (for CSV files: the file name)
row           int        1-based spreadsheet row of the length cell
column        str        spreadsheet column letter of the length cell
============  =========  ==========================================================

Group labels
------------
``group`` is optional: a file without it loads, gets metrics and figures; only
the group tests need it. Any label is accepted (``"arboreal"``, ``"glider"``,
``"1"``). Three labels are built in, with aliases matched after
:func:`header_key` (so ``"Non-specialist"``, ``"non specialist"`` and ``"NS"`` all
mean ``"non_specialist"``; :data:`GROUP_ALIASES`):

* :data:`GROUPS` — ``inertial_manoeuvrer`` and ``non_specialist``, the study's two
  groups (docs/model.md §7) and the default pair of
  :func:`~tailmorph.specimens.compare_groups`;
* :data:`OTHER_GROUPS` — ``aquatic``, for tails that are neither (cetaceans, the
  shipped real example): left out of the default two-group comparison with a note.

Other labels are kept as first written in the file; later spellings that differ
only in case, spaces or punctuation (``"Arboreal"``, ``"arboreal "``) are the same
group (:func:`group_label`).
"""

from __future__ import annotations

import re

#: Canonical group labels (docs/model.md §7).
INERTIAL = "inertial_manoeuvrer"
NON_SPECIALIST = "non_specialist"
#: The study's two groups: the default pair of the two-group test (Welch's t-test).
GROUPS: tuple[str, str] = (INERTIAL, NON_SPECIALIST)
#: Tails that are neither: aquatic (swimming) tails, e.g. cetaceans.
AQUATIC = "aquatic"
#: Built-in labels that the default two-group comparison leaves out (with a note).
OTHER_GROUPS: tuple[str, ...] = (AQUATIC,)
#: Every built-in group label (any other label is accepted too, as written).
ALL_GROUPS: tuple[str, ...] = GROUPS + OTHER_GROUPS

#: Human descriptions of the built-in groups (used by the template README).
GROUP_DESCRIPTIONS = {
    INERTIAL: "Inertial manoeuvrers: documented in the literature, or seen in video, to swing the tail "
    "actively and rapidly during long aerial phases.",
    NON_SPECIALIST: "Mouse-like non-specialists (e.g. Muridae, Cricetidae, Heteromyidae, Soricidae): "
    "quadrupedal, terrestrial, long tails without an obvious specialised function.",
    AQUATIC: "Aquatic tails (e.g. whales, dolphins, porpoises): the tail propels the animal in water. Accepted and "
    "measured like any other, but left out of the two-group comparison (inertial manoeuvrers vs non-specialists).",
}

#: Accepted spellings of each built-in group, as written (matched after :func:`header_key`).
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

#: Per-specimen attributes a file must give (in a data table or a metadata sheet).
REQUIRED_ATTRIBUTES = ("species",)
#: Per-specimen attributes a file may give.
OPTIONAL_ATTRIBUTES = ("group", "family", "source")

#: ``source`` value used when a spreadsheet gives none.
UNSPECIFIED_SOURCE = "unspecified"


def header_key(text: object) -> str:
    """Normalise a header or label for matching: lower-case letters and digits only.

    >>> header_key("  Centrum Length (mm) ")
    'centrumlengthmm'
    """
    return re.sub(r"[^a-z0-9]", "", str(text).lower())


_ALIAS_TO_GROUP = {header_key(a): g for g, aliases in GROUP_ALIASES.items() for a in aliases}


def canonical_group(text: object) -> str | None:
    """Canonical built-in label for an accepted spelling, else ``None`` (a user label, or no label).

    >>> canonical_group("Non-specialist"), canonical_group("IM"), canonical_group("Aquatic"), canonical_group("arboreal")
    ('non_specialist', 'inertial_manoeuvrer', 'aquatic', None)
    """
    if text is None:
        return None
    return _ALIAS_TO_GROUP.get(header_key(text))


def group_label(text: object) -> str | None:
    """The label a group cell stands for: a built-in label for its aliases, else the text as written.

    Whitespace is collapsed; ``None`` for an empty cell (or one with no letter or digit).

    >>> group_label(" NS "), group_label("Arboreal  glider"), group_label("  ")
    ('non_specialist', 'Arboreal glider', None)
    """
    if text is None:
        return None
    written = " ".join(str(text).split())
    if not header_key(written):
        return None
    return canonical_group(written) or written


def group_key(label: str) -> str:
    """Identity of a group label: two labels with the same key are the same group (``"Arboreal"`` = ``"arboreal"``)."""
    return canonical_group(label) or header_key(label)
