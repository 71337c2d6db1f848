"""Group tests of specimen metrics: Welch's t-test for two groups, one-way ANOVA and Kruskal–Wallis for more.

Groups are the labels of the ``group`` column (any label; built-in ones in
:mod:`.schema`). Specimens without a group, and groups not chosen, are left out;
every row's ``note`` says how many specimens and species, and
``attrs["left_out"]`` counts them per group (``"(no group)"`` for specimens
without one). A frame where no specimen has a group raises ``ValueError``: the
group tests are the one thing that needs groups.

* :func:`compare_groups` — Welch's t-test (:func:`tailmorph.stats.ttest.welch_test`,
  re-exported here) between two groups: by default the study's pair
  (``inertial_manoeuvrer``, ``non_specialist``) when both are present, else the two
  labels present when there are exactly two; ``groups=(a, b)`` for any two.
* :func:`compare_many_groups` — one-way ANOVA (:func:`scipy.stats.f_oneway`, with
  eta²) and Kruskal–Wallis (:func:`scipy.stats.kruskal`, with epsilon²) across k ≥ 2
  groups, by default every label present.

Columns follow the statistics vocabulary of :mod:`tailmorph.schema`.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy import stats as sps

from ..schema import DF, DF_DENOM, PVAL, STATISTIC, TEST
from ..stats.ttest import welch_test
from .schema import ALL_GROUPS, GROUPS, group_key, group_label

__all__ = ["COMPARE_COLUMNS", "MANY_COLUMNS", "compare_groups", "compare_many_groups", "group_labels",
           "left_out_groups", "welch_test"]

#: ``test`` of every row of :func:`compare_groups`.
WELCH = "welch"
#: ``test`` of the rows of :func:`compare_many_groups`.
ANOVA, KRUSKAL = "anova", "kruskal"
#: Key of ``attrs["left_out"]`` for specimens without a group.
NO_GROUP = "(no group)"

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

#: Columns of :func:`compare_many_groups` (in order).
MANY_COLUMNS = (TEST, "metric", "level", "groups", "k", "n", "n_per_group", "mean_per_group", STATISTIC, DF,
                DF_DENOM, PVAL, "effect", "effect_size", "note")


def group_labels(metrics: pd.DataFrame) -> list[str]:
    """The group labels present: built-in ones first (in :data:`~.schema.ALL_GROUPS` order), then others as they appear."""
    if "group" not in metrics.columns:
        return []
    present = [str(g) for g in pd.unique(metrics["group"].dropna())]
    return [g for g in ALL_GROUPS if g in present] + [g for g in present if g not in ALL_GROUPS]


def _labels_or_raise(metrics: pd.DataFrame, what: str) -> list[str]:
    labels = group_labels(metrics)
    if not labels:
        raise ValueError(f"{what} needs groups, and no specimen has one: add a 'group' column (any labels, e.g. "
                         "'arboreal', 'terrestrial') to the spreadsheet's data or metadata table. Everything else "
                         "(load, metrics, figures) works without groups.")
    return labels


def _chosen(groups, labels: list[str]) -> tuple[str, ...]:
    """The requested labels, matched to the labels present (aliases and case/space variants allowed)."""
    by_key = {group_key(g): g for g in labels}
    out = []
    for g in groups:
        label = group_label(g)
        if label is None or group_key(label) not in by_key:
            raise ValueError(f"no specimen in group {g!r}; groups present: {', '.join(map(repr, labels))}")
        out.append(by_key[group_key(label)])
    if len(set(out)) != len(out):
        raise ValueError(f"a group is named twice in {tuple(groups)}")
    return tuple(out)


def _default_pair(labels: list[str]) -> tuple[str, str]:
    if all(g in labels for g in GROUPS) or len(labels) < 2:
        return GROUPS
    if len(labels) == 2:
        return labels[0], labels[1]
    raise ValueError(f"{len(labels)} groups present ({', '.join(map(repr, labels))}): choose two with "
                     "groups=(a, b) (CLI: --groups a,b), or test them all with compare_many_groups")


def _units(metrics: pd.DataFrame, columns, level: str) -> pd.DataFrame:
    """The unit of analysis: specimens, or species means (a species counts once)."""
    if level not in ("species", "specimen"):
        raise ValueError(f"level must be 'species' or 'specimen', got {level!r}")
    missing = [c for c in ("species", "group", *columns) if c not in metrics.columns]
    if missing:
        raise ValueError(f"metrics frame lacks column(s) {missing}")
    if level == "specimen":
        return metrics
    n_groups = metrics.groupby("species")["group"].nunique()
    if (n_groups > 1).any():
        raise ValueError(f"species assigned to more than one group: {list(n_groups[n_groups > 1].index)}")
    num = metrics[["species", *columns]].copy()
    for c in columns:
        num[c] = pd.to_numeric(num[c], errors="coerce").astype(float)
    return num.groupby("species", sort=False).mean().join(metrics.groupby("species", sort=False)["group"].first())


def left_out_groups(metrics: pd.DataFrame, compared=GROUPS) -> tuple[dict[str, int], str]:
    """Specimens outside the compared groups: ``({group: n_specimens}, note)``.

    Specimens without a group count under ``"(no group)"``. The note is empty when
    every specimen is in a compared group, else e.g. ``"left out of the comparison
    (inertial_manoeuvrer vs non_specialist): 4 specimen(s) of 2 species in group
    'aquatic'"``.
    """
    group = metrics["group"].astype(object).where(metrics["group"].notna(), NO_GROUP)
    other = metrics.assign(group=group)[~group.isin(compared)]
    counts = {str(g): int(len(f)) for g, f in other.groupby("group", sort=True)}
    if not counts:
        return {}, ""
    parts = [f"{n} specimen(s) of {other.loc[other['group'] == g, 'species'].nunique()} species "
             + ("without a group" if g == NO_GROUP else f"in group {g!r}") for g, n in counts.items()]
    what = "two-group comparison" if len(compared) == 2 else "comparison"
    return counts, f"left out of the {what} ({' vs '.join(compared)}): " + ", ".join(parts)


def compare_groups(
    metrics: pd.DataFrame,
    columns: tuple[str, ...] = ("max_neighbour_diff", "n_vertebrae"),
    level: str = "species",
    groups: tuple[str, str] | None = None,
) -> pd.DataFrame:
    """Welch's t-tests between two groups (a, b).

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
    groups : (str, str), optional
        The two labels to compare (aliases such as ``"IM"`` allowed). Default: the
        study's pair (inertial_manoeuvrer, non_specialist) when both are present,
        else the two labels present if there are exactly two; with one label (or
        none of the study's and fewer than two) the rows say "no test".

    Returns
    -------
    pandas.DataFrame
        One row per metric, columns :data:`COMPARE_COLUMNS`:

        - ``test`` (str): ``"welch"``
        - ``metric`` (str), ``level`` (str)
        - ``group_a``, ``group_b`` (str): the two labels
        - ``n_a``, ``n_b`` (int): sample sizes
        - ``mean_a``, ``mean_b``, ``sd_a``, ``sd_b`` (float, units of the metric; SD ``ddof=1``)
        - ``mean_diff`` (float): ``mean_a - mean_b``
        - ``statistic`` (float): Welch t (positive when group a is larger)
        - ``df`` (float): Welch–Satterthwaite degrees of freedom
        - ``pval`` (float): two-sided p-value
        - ``cohen_d`` (float): standardised difference with pooled SD
        - ``hedges_g`` (float): ``cohen_d`` with the small-sample correction
        - ``note`` (str): why a test was not possible, and which specimens were
          left out (other groups, no group); empty otherwise

        ``attrs["synthetic"]`` is copied from ``metrics``; ``attrs["left_out"]``
        is ``{group: number of specimens}`` for the groups left out.

    Raises
    ------
    ValueError
        No specimen has a group; an unknown label in ``groups``; more than two
        groups and no default pair (use ``groups=`` or :func:`compare_many_groups`).
    """
    data = _units(metrics, columns, level)
    labels = _labels_or_raise(metrics, "compare_groups")
    if groups is None:
        pair = _default_pair(labels)
    else:
        if len(tuple(groups)) != 2:
            raise ValueError(f"Welch's t-test compares two groups, got {len(tuple(groups))}: {tuple(groups)}; "
                             "for more use compare_many_groups")
        pair = _chosen(groups, labels)
    left_out, left_note = left_out_groups(metrics, pair)
    rows = []
    for c in columns:
        x = pd.to_numeric(data[c], errors="coerce").astype(float)
        res = welch_test(x[data["group"] == pair[0]], x[data["group"] == pair[1]])
        res["note"] = "; ".join(n for n in (res["note"], left_note) if n)
        rows.append({TEST: WELCH, "metric": c, "level": level, "group_a": pair[0], "group_b": pair[1], **res})
    out = pd.DataFrame(rows, columns=list(COMPARE_COLUMNS))
    out.attrs["synthetic"] = bool(metrics.attrs.get("synthetic", False))
    out.attrs["left_out"] = left_out
    return out


def _k_group_rows(vals: list[np.ndarray], names: list[str]) -> tuple[dict, dict]:
    """ANOVA and Kruskal–Wallis of the samples ``vals`` (NaNs dropped): two row dicts (without metric/level)."""
    k, n = len(vals), int(sum(v.size for v in vals))
    nan = float("nan")
    base = dict(groups=", ".join(names), k=k, n=n,
                n_per_group="; ".join(f"{g}: {v.size}" for g, v in zip(names, vals)),
                mean_per_group="; ".join(f"{g}: {v.mean():.4g}" if v.size else f"{g}: -" for g, v in zip(names, vals)))
    anova = dict(base, **{TEST: ANOVA, STATISTIC: nan, DF: float(k - 1), DF_DENOM: float(n - k), PVAL: nan},
                 effect="eta_squared", effect_size=nan, note="")
    kw = dict(base, **{TEST: KRUSKAL, STATISTIC: nan, DF: float(k - 1), DF_DENOM: nan, PVAL: nan},
              effect="epsilon_squared", effect_size=nan, note="")
    empty = [g for g, v in zip(names, vals) if v.size == 0]
    allv = np.concatenate(vals) if vals else np.array([])
    if empty:
        note = f"no values in group(s) {', '.join(map(repr, empty))}: no test"
    elif n - k < 1:
        note = f"{n} values in {k} groups leave no within-group variation to test against: no test"
    elif np.ptp(allv) == 0:
        note = "no variation at all: no test"
    else:
        note = ""
    if note:
        anova["note"] = kw["note"] = note
        return anova, kw
    grand = allv.mean()
    ss_between = float(sum(v.size * (v.mean() - grand) ** 2 for v in vals))
    ss_total = float(((allv - grand) ** 2).sum())
    if ss_total - ss_between <= 1e-15 * ss_total:
        anova["note"] = "no variation within the groups: no F test"
    else:
        res = sps.f_oneway(*vals)
        anova.update({STATISTIC: float(res.statistic), PVAL: float(res.pvalue), "effect_size": ss_between / ss_total})
    res = sps.kruskal(*vals)
    kw.update({STATISTIC: float(res.statistic), PVAL: float(res.pvalue),
               "effect_size": float(res.statistic) / (n - 1)})
    return anova, kw


def compare_many_groups(
    metrics: pd.DataFrame,
    columns: tuple[str, ...] = ("max_neighbour_diff", "n_vertebrae"),
    level: str = "species",
    groups: tuple[str, ...] | None = None,
) -> pd.DataFrame:
    """One-way ANOVA and Kruskal–Wallis tests of each metric across k ≥ 2 groups.

    Parameters
    ----------
    metrics : pandas.DataFrame
        Output of :func:`~tailmorph.specimens.specimen_metrics`.
    columns : tuple of str
        Metrics to test.
    level : {"species", "specimen"}
        Unit of analysis, as in :func:`compare_groups`.
    groups : tuple of str, optional
        The labels to compare (default: every label present, :func:`group_labels`).

    Returns
    -------
    pandas.DataFrame
        Two rows per metric (``test`` = ``"anova"``, then ``"kruskal"``), columns
        :data:`MANY_COLUMNS`:

        - ``metric``, ``level`` (str); ``groups`` (str, comma-separated), ``k`` (int)
        - ``n`` (int): values used; ``n_per_group``, ``mean_per_group`` (str, for reading)
        - ``statistic`` (float): F (ANOVA) or H (Kruskal–Wallis, tie-corrected)
        - ``df`` (float): k − 1; ``df_denom`` (float): n − k for F, NaN for H (χ² with k − 1 df)
        - ``pval`` (float)
        - ``effect`` (str), ``effect_size`` (float): eta² = SS_between / SS_total
          (ANOVA) or epsilon² = H / (n − 1) (Kruskal–Wallis)
        - ``note`` (str): why a test was not possible, and who was left out

        ``attrs["synthetic"]`` and ``attrs["left_out"]`` as in :func:`compare_groups`.

    Raises
    ------
    ValueError
        No specimen has a group, fewer than two groups, or an unknown label.
    """
    data = _units(metrics, columns, level)
    labels = _labels_or_raise(metrics, "compare_many_groups")
    chosen = _chosen(groups, labels) if groups is not None else tuple(labels)
    if len(chosen) < 2:
        raise ValueError(f"a k-group test needs at least two groups; groups present: {', '.join(map(repr, labels))}")
    left_out, left_note = left_out_groups(metrics, chosen)
    rows = []
    for c in columns:
        x = pd.to_numeric(data[c], errors="coerce").astype(float)
        vals = [x[data["group"] == g].dropna().to_numpy() for g in chosen]
        for r in _k_group_rows(vals, list(chosen)):
            r["note"] = "; ".join(n for n in (r["note"], left_note) if n)
            rows.append({"metric": c, "level": level, **r})
    out = pd.DataFrame(rows, columns=list(MANY_COLUMNS))
    out.attrs["synthetic"] = bool(metrics.attrs.get("synthetic", False))
    out.attrs["left_out"] = left_out
    return out
