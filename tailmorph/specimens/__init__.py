"""Specimens: import caudal-vertebra spreadsheets, check them, and measure the crescendo (docs/model.md §7).

Data flow::

    read (file -> located, checked, tidy frame; the subpackage :mod:`.read`)
      -> metrics -> compare / plots

Public API
----------
load_specimens, check_specimens
    Read ``.xlsx``/``.csv`` into the tidy frame (one row per vertebra; columns in
    :mod:`.schema`), or just report every problem. Layouts: long, one row per
    specimen (Ca1 … CaN columns), wide; units mm/cm/m stated or inferred per file;
    magnitudes checked against :data:`BOUNDS` (``allow_implausible=True`` keeps outliers).
MammalBounds, BOUNDS
    The physical bounds of a mammal's caudal centra (:mod:`.read.plausibility`).
SpecimenError, SpecimenWarning, Report, Issue
    Collected errors (each naming file, sheet, row, column) and warnings.
specimen_metrics, normalised_profiles, species_summary, lengths_of
    Morphometrics (definitions in :mod:`.metrics`).
compare_groups, welch_test, compare_many_groups, group_labels
    Welch's t-tests between two groups (default: inertial manoeuvrers and
    non-specialists; any two labels with ``groups=``); one-way ANOVA and
    Kruskal–Wallis across k groups; the labels present.
plot_profiles, plot_metric_by_group
    Figures (``ax=None`` in, axes out).
synthetic_specimens, write_synthetic_workbook, write_template
    SYNTHETIC example data and the blank template.
example_path, EXAMPLES
    The shipped files (package data): ``"template"``, ``"synthetic"`` (SYNTHETIC)
    and ``"real"`` (published caudal series of four delphinoids, Gillet et al. 2022).
GROUPS, OTHER_GROUPS, ALL_GROUPS
    The built-in labels: the default compared pair; ``"aquatic"``, left out of
    the default comparison; both. Any other label is accepted as written.
"""

from .compare import compare_groups, compare_many_groups, group_labels, left_out_groups, welch_test
from .examples import EXAMPLES, example_path
from .metrics import lengths_of, normalised_profiles, profile_metrics, species_summary, specimen_metrics
from .plots import plot_metric_by_group, plot_profiles
from .read import (
    Issue,
    Report,
    SpecimenError,
    SpecimenWarning,
    check_specimens,
    file_is_synthetic,
    is_synthetic,
    load_specimens,
    suspicious_values,
    synthetic_sources,
)
from .read.plausibility import BOUNDS, MammalBounds
from .schema import ALL_GROUPS, AQUATIC, GROUPS, INERTIAL, NON_SPECIALIST, OTHER_GROUPS, TIDY_COLUMNS
from .template import write_template

__all__ = [
    "ALL_GROUPS",
    "AQUATIC",
    "BOUNDS",
    "EXAMPLES",
    "GROUPS",
    "INERTIAL",
    "NON_SPECIALIST",
    "OTHER_GROUPS",
    "TIDY_COLUMNS",
    "Issue",
    "MammalBounds",
    "Report",
    "SpecimenError",
    "SpecimenWarning",
    "check_specimens",
    "compare_groups",
    "compare_many_groups",
    "example_path",
    "is_synthetic",
    "file_is_synthetic",
    "group_labels",
    "synthetic_sources",
    "left_out_groups",
    "lengths_of",
    "load_specimens",
    "normalised_profiles",
    "plot_metric_by_group",
    "plot_profiles",
    "profile_metrics",
    "species_summary",
    "specimen_metrics",
    "suspicious_values",
    "synthetic_specimens",
    "welch_test",
    "write_synthetic_workbook",
    "write_template",
]


def __getattr__(name: str):
    # Imported lazily so that ``python -m tailmorph.specimens.synthetic`` runs cleanly.
    if name in ("synthetic_specimens", "write_synthetic_workbook"):
        from . import synthetic

        return getattr(synthetic, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
