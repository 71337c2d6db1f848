"""Compare inertial manoeuvrers with non-specialists: Welch's t-test and effect sizes.

Specimens of any other accepted group (:data:`~.schema.OTHER_GROUPS`, e.g.
``"aquatic"``) are left out of the comparison; every row's ``note`` says how
many specimens and species were left out, and ``attrs["left_out"]`` counts
them per group.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
from scipy import special, stats

from .schema import GROUPS, INERTIAL, NON_SPECIALIST

#: Columns of :func:`compare_groups` (in order).
COMPARE_COLUMNS = (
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
    "t",
    "df",
    "p",
    "cohen_d",
    "hedges_g",
    "note",
)


def welch_test(a, b) -> dict:
    """Welch's two-sample t-test (unequal variances) with Cohen's d and Hedges' g.

    Parameters
    ----------
    a, b : array_like
        The two samples (NaNs are dropped).

    Returns
    -------
    dict
        ``n_a, n_b, mean_a, mean_b, sd_a, sd_b, mean_diff, t, df, p, cohen_d,
        hedges_g, note`` (see :func:`compare_groups`).

    Notes
    -----
    With sample variances :math:`s_a^2, s_b^2` (``ddof=1``):

    .. math::

        t = \\frac{\\bar a - \\bar b}{\\sqrt{s_a^2/n_a + s_b^2/n_b}}, \\quad
        \\nu = \\frac{(s_a^2/n_a + s_b^2/n_b)^2}
                    {\\frac{(s_a^2/n_a)^2}{n_a - 1} + \\frac{(s_b^2/n_b)^2}{n_b - 1}}

    (Welch–Satterthwaite), two-sided :math:`p = 2\\,P(T_\\nu > |t|)`.
    Cohen's :math:`d = (\\bar a - \\bar b)/s_p` with the pooled SD
    :math:`s_p^2 = ((n_a-1)s_a^2 + (n_b-1)s_b^2)/(n_a+n_b-2)`; Hedges'
    :math:`g = J\\,d` with the exact small-sample correction
    :math:`J = \\Gamma(m/2) / (\\sqrt{m/2}\\,\\Gamma((m-1)/2))`, :math:`m = n_a+n_b-2`.

    References
    ----------
    Welch, B. L. (1947) Biometrika 34, 28–35. Hedges, L. V. (1981) J. Educ. Stat. 6, 107–128.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    a, b = a[~np.isnan(a)], b[~np.isnan(b)]
    na, nb = len(a), len(b)
    nan = float("nan")
    out = dict(n_a=na, n_b=nb, mean_a=float(a.mean()) if na else nan, mean_b=float(b.mean()) if nb else nan,
               sd_a=float(a.std(ddof=1)) if na > 1 else nan, sd_b=float(b.std(ddof=1)) if nb > 1 else nan,
               t=nan, df=nan, p=nan, cohen_d=nan, hedges_g=nan, note="")
    out["mean_diff"] = out["mean_a"] - out["mean_b"]
    if na < 2 or nb < 2:
        out["note"] = "fewer than 2 values in a group: no test"
        return out
    va, vb = out["sd_a"] ** 2, out["sd_b"] ** 2
    se2 = va / na + vb / nb
    if se2 == 0:
        out["note"] = "no variation within either group: no test"
        return out
    t = out["mean_diff"] / math.sqrt(se2)
    df = se2**2 / ((va / na) ** 2 / (na - 1) + (vb / nb) ** 2 / (nb - 1))
    out.update(t=t, df=df, p=float(2 * stats.t.sf(abs(t), df)))
    m = na + nb - 2
    sp = math.sqrt(((na - 1) * va + (nb - 1) * vb) / m)
    if sp > 0:
        d = out["mean_diff"] / sp
        j = math.exp(special.gammaln(m / 2) - 0.5 * math.log(m / 2) - special.gammaln((m - 1) / 2))
        out.update(cohen_d=d, hedges_g=j * d)
    return out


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

        - ``metric`` (str), ``level`` (str)
        - ``group_a`` = ``"inertial_manoeuvrer"``, ``group_b`` = ``"non_specialist"``
        - ``n_a``, ``n_b`` (int): sample sizes
        - ``mean_a``, ``mean_b``, ``sd_a``, ``sd_b`` (float, units of the metric; SD ``ddof=1``)
        - ``mean_diff`` (float): ``mean_a - mean_b``
        - ``t`` (float): Welch t (positive when group a is larger)
        - ``df`` (float): Welch–Satterthwaite degrees of freedom
        - ``p`` (float): two-sided p-value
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
        rows.append({"metric": c, "level": level, "group_a": INERTIAL, "group_b": NON_SPECIALIST, **res})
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
