"""The spreadsheet reader: ``.xlsx``/``.csv`` file -> checked, located, tidy specimen frame.

Data flow (one job per module)::

    sniff (what the file holds) -> sheets (file -> cell grids)
      -> tables (find the tables of each sheet; headers recognises a header row)
         -> long | per_specimen | wide | metadata (one layout each; rows, cells: shared helpers)
      -> assemble (units inferred and magnitudes checked by plausibility; cross-checks; tidy frame)
      -> load (public entry points)

with :mod:`.columns` (header aliases, vertebra headers), :mod:`.units` (mm, cm, m),
:mod:`.observations` (the records collected) and :mod:`.issues` (located errors and
warnings). The vocabulary shared with the rest of :mod:`tailmorph.specimens` (tidy
columns, group labels) is :mod:`tailmorph.specimens.schema`.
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
