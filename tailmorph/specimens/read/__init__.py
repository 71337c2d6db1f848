"""The spreadsheet reader: ``.xlsx``/``.csv`` file -> checked, located, tidy specimen frame.

Data flow (one job per module)::

    sheets (file -> cell grids)  ->  tables (find tables; long / wide / metadata readers)
      -> assemble (cross-checks -> tidy frame)  ->  load (public entry points)

with :mod:`.cells` (one cell), :mod:`.headers` (one header row), :mod:`.observations`
(the records collected) and :mod:`.issues` (located errors and warnings).
"""

from .assemble import coerce_tidy, suspicious_values
from .issues import Issue, Report, SpecimenError, SpecimenWarning
from .load import check_specimens, file_is_synthetic, is_synthetic, load_specimens, read_with_report, synthetic_sources

__all__ = [
    "Issue",
    "Report",
    "SpecimenError",
    "SpecimenWarning",
    "check_specimens",
    "coerce_tidy",
    "file_is_synthetic",
    "is_synthetic",
    "load_specimens",
    "read_with_report",
    "suspicious_values",
    "synthetic_sources",
]
