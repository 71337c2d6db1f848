"""Significance tables in the study's style: p-value bands as symbols."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import pandas as pd

__all__ = ["DEFAULT_BANDS", "p_to_symbol", "significance_matrix", "significance_table"]

#: ``(upper bound, symbol)`` pairs, ascending: p < 0.001 → "***", p < 0.01 → "**",
#: p < 0.05 → "*"; anything else gets ``ns_symbol``. Bounds are strict.
DEFAULT_BANDS: tuple[tuple[float, str], ...] = ((0.001, "***"), (0.01, "**"), (0.05, "*"))


def _check_bands(bands) -> list[tuple[float, str]]:
    b = [(float(t), str(s)) for t, s in bands]
    th = [t for t, _ in b]
    if not b or th != sorted(th) or len(set(th)) != len(th) or not (0 < th[0] and th[-1] <= 1):
        raise ValueError(f"bands must be strictly ascending thresholds in (0, 1], got {bands}")
    return b


def p_to_symbol(p: float, bands=DEFAULT_BANDS, ns_symbol: str = "ns", na_symbol: str = "") -> str:
    """Symbol of the first band whose upper bound exceeds ``p`` (strict ``<``).

    ``p`` NaN/None → ``na_symbol``; ``p`` at or above every bound → ``ns_symbol``.
    """
    b = _check_bands(bands)
    if p is None or pd.isna(p):
        return na_symbol
    for thr, sym in b:
        if p < thr:
            return sym
    return ns_symbol


def significance_matrix(
    pairwise: pd.DataFrame,
    pval_col: str = "pval",
    bands: Sequence[tuple[float, str]] = DEFAULT_BANDS,
    ns_symbol: str = "ns",
    diagonal: str = "",
    missing: str = "",
    groups: Sequence[int] | None = None,
) -> pd.DataFrame:
    """Square symbol matrix of a pairwise table (Tukey or Wilcoxon).

    Parameters
    ----------
    pairwise : DataFrame
        Output of :func:`~tailmorph.stats.tukey_by_links` or
        :func:`~tailmorph.stats.pairwise_wilcoxon` (columns ``group1``,
        ``group2`` and ``pval_col``); at most one row per unordered pair.
    pval_col : str
        Column holding the p-value to band (default ``"pval"``, which is the
        multiplicity-adjusted p in both pairwise tables).
    bands : sequence of (threshold, symbol)
        Ascending strict upper bounds, default :data:`DEFAULT_BANDS`.
    ns_symbol : str
        Symbol when p is at or above the last threshold.
    diagonal : str
        Entry on the diagonal (a group against itself).
    missing : str
        Entry for pairs absent from ``pairwise`` or with NaN p.
    groups : sequence of int, optional
        Row/column order; default the sorted union of group1 and group2.

    Returns
    -------
    DataFrame
        Symmetric, of str, index and columns the link counts (both named
        ``"n_links"``). ``.attrs["bands"]`` and ``.attrs["ns_symbol"]`` record
        the legend.
    """
    for c in ("group1", "group2", pval_col):
        if c not in pairwise.columns:
            raise ValueError(f"pairwise table lacks column {c!r}")
    b = _check_bands(bands)
    if groups is None:
        groups = sorted(set(pairwise["group1"]).union(pairwise["group2"]))
    groups = [int(g) for g in groups]
    mat = pd.DataFrame(missing, index=pd.Index(groups, name="n_links"),
                       columns=pd.Index(groups, name="n_links"), dtype=object)
    seen = set()
    for g1, g2, p in pairwise[["group1", "group2", pval_col]].itertuples(index=False):
        key = frozenset((int(g1), int(g2)))
        if key in seen:
            raise ValueError(f"pair {sorted(key)} appears more than once")
        seen.add(key)
        if int(g1) in mat.index and int(g2) in mat.index:
            sym = p_to_symbol(p, b, ns_symbol, na_symbol=missing)
            mat.loc[int(g1), int(g2)] = sym
            mat.loc[int(g2), int(g1)] = sym
    for g in groups:
        mat.loc[g, g] = diagonal
    mat.attrs["bands"] = tuple(b)
    mat.attrs["ns_symbol"] = ns_symbol
    return mat


def significance_table(
    pairwise_by_label: Mapping[str, pd.DataFrame],
    pval_col: str = "pval",
    bands: Sequence[tuple[float, str]] = DEFAULT_BANDS,
    ns_symbol: str = "ns",
) -> pd.DataFrame:
    """Long-format companion: one row per pair, one column per analysis.

    Parameters
    ----------
    pairwise_by_label : mapping of str to DataFrame
        e.g. ``{"tracking error": tukey_cost, "max tip speed": tukey_speed}``.
    pval_col, bands, ns_symbol
        As in :func:`significance_matrix`.

    Returns
    -------
    DataFrame
        Index ``pair`` (strings ``"g1–g2"`` with g1 < g2, sorted), one column of
        symbols per label; pairs missing from an analysis are ``""``.
    """
    cols = {}
    for label, pw in pairwise_by_label.items():
        s = {}
        for g1, g2, p in pw[["group1", "group2", pval_col]].itertuples(index=False):
            a, c = sorted((int(g1), int(g2)))
            s[(a, c)] = p_to_symbol(p, bands, ns_symbol)
        cols[label] = s
    keys = sorted(set().union(*[set(s) for s in cols.values()])) if cols else []
    out = pd.DataFrame(
        {lab: [s.get(k, "") for k in keys] for lab, s in cols.items()},
        index=pd.Index([f"{a}–{c}" for a, c in keys], name="pair"),
    )
    return out
