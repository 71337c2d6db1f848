"""Public entry points for reading specimen files: ``load_specimens`` and ``check_specimens``."""

from __future__ import annotations

import warnings
from pathlib import Path

import pandas as pd

from .assemble import assemble
from .tables import read_observations
from .sheets import read_sheets
from ..schema import TIDY_COLUMNS
from .issues import Collector, Report, SpecimenError, SpecimenWarning


def read_with_report(path: str | Path, allow_implausible: bool = False) -> tuple[pd.DataFrame, Report]:
    """Read ``path`` and return the tidy frame (possibly partial) and the full report.

    Never raises for problems in the file; they are all in the report. The
    frame holds only the rows that could be read and must not be used when
    ``report.ok`` is false. ``allow_implausible``: see :func:`load_specimens`.
    """
    log = Collector(str(path))
    sheets = read_sheets(path, log)
    obs = read_observations(sheets, log)
    if sheets and not obs.lengths and not log.errors:
        log.error("no lengths found in any sheet")
    df = assemble(obs, log, allow_implausible) if obs.lengths else pd.DataFrame(columns=list(TIDY_COLUMNS))
    report = log.report(n_specimens=df["specimen"].nunique(), n_vertebrae=len(df))
    return df, report


def check_specimens(path: str | Path, allow_implausible: bool = False) -> Report:
    """Check a specimen spreadsheet and return every error and warning (nothing is raised or warned).

    Parameters
    ----------
    path : str or Path
        ``.xlsx``/``.xlsm`` workbook or ``.csv``/``.tsv``/``.txt`` file.
    allow_implausible : bool
        Report implausible magnitudes as warnings instead of errors (see :func:`load_specimens`).

    Returns
    -------
    Report
        ``.errors`` and ``.warnings`` (lists of :class:`~.validate.Issue`, each
        naming file, sheet, row and column), ``.ok`` (no errors),
        ``.to_frame()`` (one row per issue), ``.format()`` (text).
    """
    return read_with_report(path, allow_implausible)[1]


def load_specimens(path: str | Path, allow_implausible: bool = False) -> pd.DataFrame:
    """Read caudal-vertebra measurements into the tidy specimen frame.

    Parameters
    ----------
    path : str or Path
        ``.xlsx``/``.xlsm`` workbook (any number of sheets; long, one-row-per-specimen,
        wide and metadata tables; see :mod:`tailmorph.specimens.read.tables`) or
        ``.csv``/``.tsv``/``.txt``.
    allow_implausible : bool
        Keep lengths outside the physical bounds of a mammal's caudal series
        (:mod:`tailmorph.specimens.read.plausibility`: each centrum 0.2–500 mm, the
        longest ≥ 1 mm, their sum 10 mm–10 m), with a warning each, instead of
        refusing the file. Default ``False``: such lengths are errors (a units slip,
        metres or cm under a mm header, would otherwise pass into every metric).

    Returns
    -------
    pandas.DataFrame
        One row per vertebra, sorted by specimen (order of first appearance)
        then vertebra. Columns (see :mod:`tailmorph.specimens.schema`):

        - ``specimen`` (str): specimen id (catalogue number)
        - ``species`` (str)
        - ``group`` (str or NaN): the group label (built-in ``"inertial_manoeuvrer"``,
          ``"non_specialist"``, ``"aquatic"`` for their aliases, else as written);
          NaN when the file gives none
        - ``family`` (str or NaN)
        - ``vertebra`` (int): 1 = Ca1
        - ``length_mm`` (float): centrum length, mm (cm and m converted; undeclared
          units inferred per file, with a warning)
        - ``source`` (str): data source; ``"unspecified"`` if none given
        - ``notes`` (str or NaN)
        - ``file``, ``sheet`` (str), ``row`` (int, 1-based), ``column`` (str,
          letter): where the length was read.

        ``df.attrs["synthetic"]`` is True when any ``source`` says SYNTHETIC.

    Raises
    ------
    SpecimenError
        If anything is wrong; ``.problems`` lists every error (each naming
        file, sheet, row, column), not only the first.

    Warns
    -----
    SpecimenWarning
        For each suspicious-but-possible value or assumption (see
        :func:`tailmorph.specimens.read.assemble.suspicious_values`); values are
        never edited.
    """
    df, report = read_with_report(path, allow_implausible)
    for w in report.warnings:
        warnings.warn(str(w), SpecimenWarning, stacklevel=2)
    if not report.ok:
        raise SpecimenError(report.errors, report.warnings, file=str(path))
    df.attrs["synthetic"] = is_synthetic(df)
    return df


def synthetic_sources(df: pd.DataFrame) -> list[str]:
    """The ``source`` values of a specimen or metrics frame that say SYNTHETIC (case-insensitive), sorted.

    This is the one rule that marks data SYNTHETIC: what the data say, never
    the file's name.
    """
    if "source" not in df.columns:
        return []
    return sorted({s for s in df["source"].astype(str) if "synthetic" in s.lower()})


def is_synthetic(df: pd.DataFrame) -> bool:
    """Whether any ``source`` of a specimen or metrics frame says SYNTHETIC (:func:`synthetic_sources`).

    A frame without sources (or without rows) keeps ``attrs["synthetic"]``.
    """
    if "source" not in df.columns or df.empty:
        return bool(df.attrs.get("synthetic", False))
    return bool(synthetic_sources(df))


def file_is_synthetic(path) -> bool:
    """:func:`is_synthetic` of the specimens read from ``path``; problems in the file are not raised here."""
    df, _ = read_with_report(path)
    return is_synthetic(df)
