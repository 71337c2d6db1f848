"""Per-specimen morphometrics of the caudal length profile (docs/model.md §7).

Definitions
-----------
For one specimen with centrum lengths ``L_1 .. L_n`` (mm, ``L_1`` = Ca1):

* normalised length ``l_i = L_i / L_1`` (Ca1 tracks body size);
* relative position of vertebra ``i``: ``(i - 1) / (n - 1)`` (0 = Ca1, 1 = last);
* step ``d_i = l_{i+1} - l_i`` for ``i = 1 .. n-1``;
* ``max_neighbour_diff = max_i |d_i|`` — the maximum difference in normalised
  length between neighbouring vertebrae (the steepness of the crescendo in a
  rise–plateau–fall profile); ``max_rise = max_i d_i`` and
  ``max_fall = max_i (-d_i)`` separate the rise from the fall;
* longest vertebra ``k = argmax_i L_i`` (the first one if tied);
* ``crescendo_slope``: the ordinary least-squares slope of ``l_i`` against
  ``i`` over ``i = 1 .. k`` (Ca1 to the longest vertebra, inclusive), in Ca1
  lengths per vertebra; NaN when ``k = 1``;
* ``decrescendo_slope``: the same over ``i = k .. n`` (longest to last,
  inclusive); NaN when ``k = n``. Usually negative.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

#: Columns of :func:`specimen_metrics` (in order).
METRIC_COLUMNS = (
    "specimen",
    "species",
    "group",
    "family",
    "source",
    "n_vertebrae",
    "ca1_length_mm",
    "total_length_mm",
    "max_length_norm",
    "max_neighbour_diff",
    "max_neighbour_diff_at",
    "max_rise",
    "max_fall",
    "longest_index",
    "longest_position",
    "crescendo_slope",
    "decrescendo_slope",
)

#: Numeric metrics summarised per species and usable with ``compare_groups``: the metrics of
#: :data:`METRIC_COLUMNS` after the identity columns, except ``max_neighbour_diff_at`` (a position, not a size).
NUMERIC_METRICS = tuple(c for c in METRIC_COLUMNS[METRIC_COLUMNS.index("n_vertebrae"):] if c != "max_neighbour_diff_at")

#: Columns a specimen frame must have (``group`` is optional: NaN when absent).
_REQUIRED = ("specimen", "species", "vertebra", "length_mm")


def _check_frame(df: pd.DataFrame) -> None:
    missing = [c for c in _REQUIRED if c not in df.columns]
    if missing:
        raise ValueError(f"specimen frame lacks column(s) {missing}; build it with load_specimens()")


def _profiles(df: pd.DataFrame):
    """Yield ``(specimen, first_row, lengths)`` per specimen, checking Ca1..Cn completeness."""
    _check_frame(df)
    for spec, g in df.groupby("specimen", sort=False):
        g = g.sort_values("vertebra")
        v = g["vertebra"].to_numpy()
        if not np.array_equal(v, np.arange(1, len(v) + 1)):
            raise ValueError(f"specimen {spec!r}: vertebrae must be Ca1..Ca{len(v)} once each, got {[int(x) for x in v]}")
        L = g["length_mm"].to_numpy(dtype=float)
        if not np.all(np.isfinite(L)) or np.any(L <= 0):
            raise ValueError(f"specimen {spec!r}: lengths must be finite and > 0")
        yield spec, g.iloc[0], L


def ols_slope(x: np.ndarray, y: np.ndarray) -> float:
    """Least-squares slope of ``y`` on ``x``; NaN for fewer than 2 points.

    ``sum((x - x̄)(y - ȳ)) / sum((x - x̄)²)``.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if len(x) < 2:
        return float("nan")
    dx = x - x.mean()
    return float(np.sum(dx * (y - y.mean())) / np.sum(dx * dx))


def rises_and_falls(metrics: dict) -> bool:
    """The crescendo–decrescendo criterion on one :func:`profile_metrics` result: the longest
    bone is neither the first nor the last, lengths rise towards it (``crescendo_slope`` > 0)
    and fall after it (``decrescendo_slope`` < 0).

    >>> rises_and_falls(profile_metrics([2.0, 4.0, 5.0, 3.0]))
    True
    """
    return bool(0 < metrics["longest_position"] < 1 and metrics["crescendo_slope"] > 0 and metrics["decrescendo_slope"] < 0)


def profile_metrics(lengths) -> dict:
    """Metrics of one length profile (mm, Ca1 first); keys as in :data:`METRIC_COLUMNS` from ``n_vertebrae``.

    >>> m = profile_metrics([2.0, 4.0, 5.0, 3.0])
    >>> m["max_neighbour_diff"], m["longest_index"], m["crescendo_slope"]
    (1.0, 3, 0.75)
    """
    L = np.asarray(lengths, dtype=float)
    n = len(L)
    if n == 0:
        raise ValueError("empty length profile")
    l = L / L[0]
    i = np.arange(1, n + 1)
    k = int(np.argmax(L)) + 1
    d = np.diff(l)
    nan = float("nan")
    return {
        "n_vertebrae": n,
        "ca1_length_mm": float(L[0]),
        "total_length_mm": float(L.sum()),
        "max_length_norm": float(l.max()),
        "max_neighbour_diff": float(np.abs(d).max()) if n > 1 else nan,
        "max_neighbour_diff_at": int(np.argmax(np.abs(d))) + 1 if n > 1 else pd.NA,
        "max_rise": float(d.max()) if n > 1 else nan,
        "max_fall": float((-d).max()) if n > 1 else nan,
        "longest_index": k,
        "longest_position": (k - 1) / (n - 1) if n > 1 else nan,
        "crescendo_slope": ols_slope(i[:k], l[:k]),
        "decrescendo_slope": ols_slope(i[k - 1:], l[k - 1:]),
    }


def specimen_metrics(df: pd.DataFrame) -> pd.DataFrame:
    """Morphometrics per specimen.

    Parameters
    ----------
    df : pandas.DataFrame
        Tidy specimen frame (:func:`~tailmorph.specimens.load_specimens`).

    Returns
    -------
    pandas.DataFrame
        One row per specimen (order of first appearance), columns:

        - ``specimen``, ``species``, ``group``, ``family``, ``source``: as in ``df``
          (``group`` NaN when the file gives none)
        - ``n_vertebrae`` (int): vertebral count (Ca1..Cn)
        - ``ca1_length_mm`` (float): length of Ca1, mm (the normaliser)
        - ``total_length_mm`` (float): sum of centrum lengths, mm (intervertebral
          discs are not measured, so this is below the tail's length in life)
        - ``max_length_norm`` (float): longest vertebra / Ca1
        - ``max_neighbour_diff`` (float): max ``|l_{i+1} - l_i|`` of normalised
          lengths, Ca1 lengths (NaN for one vertebra)
        - ``max_neighbour_diff_at`` (Int64): ``i`` of that step (between Ca_i and Ca_{i+1})
        - ``max_rise``, ``max_fall`` (float): largest increase / decrease between
          neighbours, Ca1 lengths
        - ``longest_index`` (int): vertebra number of the longest vertebra (first if tied)
        - ``longest_position`` (float): ``(longest_index - 1) / (n - 1)``, 0 = Ca1, 1 = last
        - ``crescendo_slope`` (float): OLS slope of normalised length on vertebra
          number from Ca1 to the longest vertebra, Ca1 lengths per vertebra
        - ``decrescendo_slope`` (float): the same from the longest vertebra to the last

        ``attrs["synthetic"]`` is copied from ``df``.

    Notes
    -----
    See the module docstring for the formulas.
    """
    rows = []
    for spec, first, L in _profiles(df):
        row = {c: first.get(c, np.nan) for c in ("specimen", "species", "group", "family", "source")}
        row.update(profile_metrics(L))
        rows.append(row)
    out = pd.DataFrame(rows, columns=list(METRIC_COLUMNS))
    out["max_neighbour_diff_at"] = out["max_neighbour_diff_at"].astype("Int64")
    for c in ("n_vertebrae", "longest_index"):
        out[c] = out[c].astype(int)
    out.attrs["synthetic"] = bool(df.attrs.get("synthetic", False)) or _source_synthetic(df)
    return out


def _source_synthetic(df: pd.DataFrame) -> bool:
    return "source" in df.columns and bool(df["source"].astype(str).str.contains("synthetic", case=False).any())


def normalised_profiles(df: pd.DataFrame) -> pd.DataFrame:
    """Length profiles normalised by Ca1, one row per vertebra.

    Parameters
    ----------
    df : pandas.DataFrame
        Tidy specimen frame.

    Returns
    -------
    pandas.DataFrame
        Columns ``specimen``, ``species``, ``group`` (str), ``vertebra`` (int,
        1 = Ca1), ``relative_position`` (float, ``(vertebra - 1) / (n - 1)``,
        0 = Ca1, 1 = last; NaN for a single vertebra), ``length_mm`` (float, mm)
        and ``length_norm`` (float, length / Ca1 length, dimensionless).
    """
    parts = []
    for spec, first, L in _profiles(df):
        n = len(L)
        parts.append(pd.DataFrame({
            "specimen": spec,
            "species": first["species"],
            "group": first.get("group", np.nan),
            "vertebra": np.arange(1, n + 1),
            "relative_position": np.arange(n) / (n - 1) if n > 1 else np.full(n, np.nan),
            "length_mm": L,
            "length_norm": L / L[0],
        }))
    cols = ["specimen", "species", "group", "vertebra", "relative_position", "length_mm", "length_norm"]
    return pd.concat(parts, ignore_index=True) if parts else pd.DataFrame(columns=cols)


def species_summary(metrics: pd.DataFrame) -> pd.DataFrame:
    """Mean and SD of each metric per species (for several specimens per species).

    Parameters
    ----------
    metrics : pandas.DataFrame
        Output of :func:`specimen_metrics`.

    Returns
    -------
    pandas.DataFrame
        One row per species: ``species``, ``group``, ``family`` (first given),
        ``n_specimens`` (int), and for every metric ``m`` in
        :data:`NUMERIC_METRICS` the columns ``m_mean`` and ``m_sd`` (sample SD,
        ``ddof=1``; NaN for a single specimen). Units as in ``metrics``.

    Raises
    ------
    ValueError
        If one species is assigned to both groups.
    """
    if "group" not in metrics.columns:
        metrics = metrics.assign(group=np.nan)
    groups = metrics.groupby("species", sort=False)["group"].nunique()
    mixed = groups[groups > 1]
    if len(mixed):
        raise ValueError(f"species assigned to more than one group: {list(mixed.index)}")
    rows = []
    for sp, g in metrics.groupby("species", sort=False):
        fam = g["family"].dropna()
        grp = g["group"].dropna()
        row = {"species": sp, "group": grp.iloc[0] if len(grp) else np.nan, "family": fam.iloc[0] if len(fam) else np.nan,
               "n_specimens": len(g)}
        for m in NUMERIC_METRICS:
            x = pd.to_numeric(g[m], errors="coerce").astype(float)
            row[f"{m}_mean"] = float(x.mean())
            row[f"{m}_sd"] = float(x.std(ddof=1)) if x.notna().sum() > 1 else np.nan
        rows.append(row)
    return pd.DataFrame(rows)


def lengths_of(df: pd.DataFrame, specimen_id: str) -> np.ndarray:
    """Centrum lengths of one specimen, mm, Ca1 first.

    Parameters
    ----------
    df : pandas.DataFrame
        Tidy specimen frame.
    specimen_id : str
        Value of the ``specimen`` column.

    Returns
    -------
    numpy.ndarray, shape (n_vertebrae,)
        Lengths in mm; ``[0]`` is Ca1.

    Raises
    ------
    KeyError
        If the specimen is not in ``df`` (the message lists the available ones).
    """
    _check_frame(df)
    sub = df[df["specimen"].astype(str) == str(specimen_id)]
    if sub.empty:
        have = list(dict.fromkeys(df["specimen"].astype(str)))
        raise KeyError(f"specimen {specimen_id!r} not found; available: {have[:20]}{' ...' if len(have) > 20 else ''}")
    for _, _, L in _profiles(sub):
        return L.copy()
    raise AssertionError("unreachable")  # pragma: no cover
