"""Compare inertial manoeuvrers with non-specialists: Welch's t-test and effect sizes.

The test itself is :func:`tailmorph.stats.ttest.welch_test` (re-exported
here); columns follow the statistics vocabulary of :mod:`tailmorph.schema`.

Specimens of any other accepted group (:data:`~.schema.OTHER_GROUPS`, e.g.
``"aquatic"``) are left out of the comparison; every row's ``note`` says how
many specimens and species were left out, and ``attrs["left_out"]`` counts
them per group.
"""

from __future__ import annotations

import pandas as pd

from ..schema import PVAL, STATISTIC, TEST
from ..stats.ttest import welch_test
from .schema import GROUPS, INERTIAL, NON_SPECIALIST

__all__ = ["COMPARE_COLUMNS", "compare_groups", "left_out_groups", "welch_test"]

#: ``test`` of every row of :func:`compare_groups`.
WELCH = "welch"

#: Columns of :func:`compare_groups` (in order).
COMPARE_COLUMNS = (
    TEST,
    "metric",
    "level",
    "group_a",
    "group_b",
    "n_a",
    "n_b",
    "mean_a",
    "mean_b",
    "sd_a",
    "sd_b",
    "mean_diff",
    STATISTIC,
    "df",
    PVAL,
    "cohen_d",
    "hedges_g",
    "note",
)


def compare_groups(
    metrics: pd.DataFrame,
    columns: tuple[str, ...] = ("max_neighbour_diff", "n_vertebrae"),
    level: str = "species",
) -> pd.DataFrame:
    """Welch's t-tests between inertial manoeuvrers (a) and non-specialists (b).

    Parameters
    ----------
    metrics : pandas.DataFrame
        Output of :func:`~tailmorph.specimens.specimen_metrics`.
    columns : tuple of str
        Metrics to compare (default: maximum neighbour difference and vertebral count).
    level : {"species", "specimen"}
        Unit of analysis. ``"species"`` (default) first averages each metric over
        the specimens of a species, so a species with several specimens counts
        once (identical to ``"specimen"`` when there is one specimen per species,
        as in the study); ``"specimen"`` uses every specimen.

    Returns
    -------
    pandas.DataFrame
        One row per metric, columns :data:`COMPARE_COLUMNS`:

        - ``test`` (str): ``"welch"``
        - ``metric`` (str), ``level`` (str)
        - ``group_a`` = ``"inertial_manoeuvrer"``, ``group_b`` = ``"non_specialist"``
        - ``n_a``, ``n_b`` (int): sample sizes
        - ``mean_a``, ``mean_b``, ``sd_a``, ``sd_b`` (float, units of the metric; SD ``ddof=1``)
        - ``mean_diff`` (float): ``mean_a - mean_b``
        - ``statistic`` (float): Welch t (positive when group a is larger)
        - ``df`` (float): Welch–Satterthwaite degrees of freedom
        - ``pval`` (float): two-sided p-value
        - ``cohen_d`` (float): standardised difference with pooled SD
        - ``hedges_g`` (float): ``cohen_d`` with the small-sample correction
        - ``note`` (str): why a test was not possible, and which specimens of other
          groups (e.g. ``aquatic``) were left out; empty otherwise

        ``attrs["synthetic"]`` is copied from ``metrics``; ``attrs["left_out"]``
        is ``{group: number of specimens}`` for the groups left out.
    """
    if level not in ("species", "specimen"):
        raise ValueError(f"level must be 'species' or 'specimen', got {level!r}")
    missing = [c for c in ("species", "group", *columns) if c not in metrics.columns]
    if missing:
        raise ValueError(f"metrics frame lacks column(s) {missing}")
    data = metrics
    if level == "species":
        n_groups = metrics.groupby("species")["group"].nunique()
        if (n_groups > 1).any():
            raise ValueError(f"species assigned to both groups: {list(n_groups[n_groups > 1].index)}")
        num = metrics[["species", *columns]].copy()
        for c in columns:
            num[c] = pd.to_numeric(num[c], errors="coerce").astype(float)
        data = num.groupby("species", sort=False).mean().join(metrics.groupby("species")["group"].first())
    left_out, left_note = left_out_groups(metrics)
    rows = []
    for c in columns:
        x = pd.to_numeric(data[c], errors="coerce").astype(float)
        res = welch_test(x[data["group"] == INERTIAL], x[data["group"] == NON_SPECIALIST])
        res["note"] = "; ".join(n for n in (res["note"], left_note) if n)
        rows.append({TEST: WELCH, "metric": c, "level": level, "group_a": INERTIAL, "group_b": NON_SPECIALIST, **res})
    out = pd.DataFrame(rows, columns=list(COMPARE_COLUMNS))
    out.attrs["synthetic"] = bool(metrics.attrs.get("synthetic", False))
    out.attrs["left_out"] = left_out
    return out


def left_out_groups(metrics: pd.DataFrame) -> tuple[dict[str, int], str]:
    """Specimens outside the two compared groups: ``({group: n_specimens}, note)``.

    The note is empty when every specimen is an inertial manoeuvrer or a
    non-specialist, else e.g. ``"left out of the two-group comparison: 4
    specimen(s) of 2 species in group 'aquatic'"``.
    """
    other = metrics[~metrics["group"].isin(GROUPS)]
    counts = {str(g): int(len(f)) for g, f in other.groupby("group", sort=True)}
    if not counts:
        return {}, ""
    parts = [f"{n} specimen(s) of {other.loc[other['group'] == g, 'species'].nunique()} species in group {g!r}"
             for g, n in counts.items()]
    return counts, ("left out of the two-group comparison (inertial_manoeuvrer vs non_specialist): "
                    + ", ".join(parts))
