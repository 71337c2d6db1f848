"""Specimens: import caudal-vertebra spreadsheets, check them, and measure the crescendo (docs/model.md §7).

Data flow::

    readers (file -> cell grids) -> layouts (tables -> observations)
      -> assemble (cross-checks -> tidy frame) -> metrics -> compare / plots

Public API
----------
load_specimens, check_specimens
    Read ``.xlsx``/``.csv`` into the tidy frame (one row per vertebra; columns in
    :mod:`.schema`), or just report every problem.
SpecimenError, SpecimenWarning, Report, Issue
    Collected errors (each naming file, sheet, row, column) and warnings.
specimen_metrics, normalised_profiles, species_summary, lengths_of
    Morphometrics (definitions in :mod:`.metrics`).
compare_groups, welch_test
    Welch's t-tests between inertial manoeuvrers and non-specialists.
plot_profiles, plot_metric_by_group
    Figures (``ax=None`` in, axes out).
synthetic_specimens, write_synthetic_workbook, write_template
    SYNTHETIC example data and the blank template.
example_path, EXAMPLES
    The shipped files (package data): ``"template"``, ``"synthetic"`` (SYNTHETIC)
    and ``"real"`` (published caudal series of four delphinoids, Gillet et al. 2022).
GROUPS, OTHER_GROUPS, ALL_GROUPS
    The two compared groups; accepted groups the comparison leaves out
    (``"aquatic"``); both.
"""

from .read import suspicious_values
from .compare import compare_groups, left_out_groups, welch_test
from .examples import EXAMPLES, example_path
from .read import check_specimens, file_is_synthetic, is_synthetic, load_specimens, synthetic_sources
from .metrics import lengths_of, normalised_profiles, profile_metrics, species_summary, specimen_metrics
from .plots import plot_metric_by_group, plot_profiles
from .schema import ALL_GROUPS, AQUATIC, GROUPS, INERTIAL, NON_SPECIALIST, OTHER_GROUPS, TIDY_COLUMNS
from .template import write_template
from .read import Issue, Report, SpecimenError, SpecimenWarning

__all__ = [
    "ALL_GROUPS",
    "AQUATIC",
    "EXAMPLES",
    "GROUPS",
    "INERTIAL",
    "NON_SPECIALIST",
    "OTHER_GROUPS",
    "TIDY_COLUMNS",
    "Issue",
    "Report",
    "SpecimenError",
    "SpecimenWarning",
    "check_specimens",
    "compare_groups",
    "example_path",
    "is_synthetic",
    "file_is_synthetic",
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
