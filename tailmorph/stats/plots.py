"""Figures for the statistics. Every function takes ``ax=None`` and returns the axes.

Colours for the number of links come from :func:`link_palette`, which maps each n
to the same colour in every figure (it depends on n and the fixed ``n_range``
only, never on which subset of n a figure shows).
"""

from __future__ import annotations

from collections.abc import Iterable

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.colors import BoundaryNorm, ListedColormap

from ._schema import compared_rows, metric_label, select_mode, successful
from .tables import DEFAULT_BANDS

__all__ = ["DEFAULT_N_RANGE", "link_palette", "plot_metric_by_links", "plot_paired",
           "plot_significance_matrix"]

#: Link counts the palette spans by default (the study's 1–6 links).
DEFAULT_N_RANGE = (1, 6)
N_AXIS_LABEL = "number of links n"


def link_palette(ns: Iterable[int] | None = None, n_range=DEFAULT_N_RANGE,
                 cmap: str = "viridis") -> dict[int, tuple]:
    """Colour for each number of links, identical across figures.

    Parameters
    ----------
    ns : iterable of int, optional
        Link counts wanted (default every n in ``n_range``).
    n_range : (int, int)
        Inclusive span the colour map is stretched over. Colours depend on n and
        ``n_range`` only, so keep the default (or one shared value) everywhere.
    cmap : str
        Sequential matplotlib colormap (n is ordinal). Its lightest 15 % is not
        used, so every colour stays visible on white.

    Returns
    -------
    dict
        ``{n: RGBA tuple}``.
    """
    lo, hi = int(n_range[0]), int(n_range[1])
    ns = range(lo, hi + 1) if ns is None else sorted({int(n) for n in ns})
    out_of = [n for n in ns if not lo <= n <= hi]
    if out_of:
        raise ValueError(f"n {out_of} outside n_range {n_range}; pass a wider shared n_range")
    cm = plt.get_cmap(cmap)
    span = max(hi - lo, 1)
    return {n: tuple(cm(0.85 * (n - lo) / span)) for n in ns}


def _ax(ax):
    if ax is None:
        _, ax = plt.subplots(figsize=(5, 3.8), layout="constrained")
    return ax


def plot_metric_by_links(results: pd.DataFrame, metric: str = "cost",
                         lengths_mode: str = "uniform", ax=None, logy: bool = False,
                         seed: int = 0, palette: dict | None = None):
    """Box plot with the individual solutions (jittered strip) per number of links.

    Failed solves are left out; the count shown under each box is of the
    successful ones, and the title states how many were excluded.

    Returns
    -------
    matplotlib.axes.Axes
        x label ``"number of links n"``, y label from the metric (with units, e.g.
        ``"tracking error [rad²·s]"``).
    """
    ax = _ax(ax)
    sub = select_mode(results, lengths_mode)
    ok, n_excl = successful(sub, metric)
    groups = {int(n): g[metric].to_numpy(float) for n, g in ok.groupby("n_links", sort=True)}
    ns = list(groups)
    pal = palette or link_palette(ns)
    rng = np.random.default_rng(seed)
    bp = ax.boxplot([groups[n] for n in ns], positions=ns, widths=0.6, patch_artist=True,
                    showfliers=False, medianprops=dict(color="black"))
    for patch, n in zip(bp["boxes"], ns):
        patch.set_facecolor(pal[n])
        patch.set_alpha(0.55)
    for n in ns:
        v = groups[n]
        ax.scatter(n + rng.uniform(-0.18, 0.18, v.size), v, s=8, color=pal[n],
                   edgecolor="black", linewidth=0.3, zorder=3)
    ax.set_xticks(ns, [f"{n}\n(N={groups[n].size})" for n in ns])
    ax.set_xlabel(N_AXIS_LABEL)
    ax.set_ylabel(metric_label(metric))
    if logy:
        ax.set_yscale("log")
    ax.set_title(f"{lengths_mode} lengths" + (f" ({n_excl} failed solves excluded)" if n_excl else ""),
                 fontsize="medium")
    return ax


def plot_paired(results: pd.DataFrame, metric: str, n_links: int, ax=None,
                palette: dict | None = None):
    """Uniform vs variable lengths for one n: one line per target, means in bold.

    Only targets solved successfully in both modes are drawn.

    Returns
    -------
    matplotlib.axes.Axes
        x ticks ``"uniform", "variable"``, y label from the metric.
    """
    ax = _ax(ax)
    ok, _ = successful(compared_rows(results), metric)
    sel = ok.loc[ok["n_links"] == n_links]
    wide = sel.pivot(index="target", columns="lengths_mode", values=metric)
    wide = wide.reindex(columns=["uniform", "variable"]).dropna()
    colour = (palette or link_palette([n_links]))[n_links]
    x = np.array([0.0, 1.0])
    for _, r in wide.iterrows():
        ax.plot(x, r.to_numpy(float), color="0.6", alpha=0.5, linewidth=0.7)
    ax.scatter(np.zeros(len(wide)), wide["uniform"], s=10, color=colour, zorder=3)
    ax.scatter(np.ones(len(wide)), wide["variable"], s=10, color=colour, zorder=3)
    if len(wide):
        ax.plot(x, wide.mean().to_numpy(float), color="black", linewidth=2.2, marker="o",
                label="mean", zorder=4)
        ax.legend(frameon=False, loc="best")
    ax.set_xticks(x, ["uniform", "variable"])
    ax.set_xlim(-0.4, 1.4)
    ax.set_xlabel("link lengths")
    ax.set_ylabel(metric_label(metric))
    ax.set_title(f"n = {n_links} ({len(wide)} paired targets)", fontsize="medium")
    return ax


def plot_significance_matrix(matrix: pd.DataFrame, ax=None, bands=DEFAULT_BANDS,
                             ns_symbol: str = "ns", title: str | None = None):
    """Draw a :func:`~tailmorph.stats.significance_matrix` as a shaded grid of symbols.

    Darker cells are stronger evidence; blank cells (diagonal, missing) are white.

    Returns
    -------
    matplotlib.axes.Axes
        Both axes labelled ``"number of links n"``.
    """
    ax = _ax(ax)
    bands = matrix.attrs.get("bands", bands)
    ns_symbol = matrix.attrs.get("ns_symbol", ns_symbol)
    order = [ns_symbol] + [s for _, s in reversed(list(bands))]  # weakest → strongest
    level = {s: i + 1 for i, s in enumerate(order)}
    codes = np.vectorize(lambda s: level.get(s, 0))(matrix.to_numpy(dtype=object))
    shades = plt.get_cmap("Blues")(np.linspace(0.15, 0.85, len(order)))
    cmap = ListedColormap([(1, 1, 1, 1), *shades])
    ax.imshow(codes, cmap=cmap, norm=BoundaryNorm(np.arange(-0.5, len(order) + 1), cmap.N))
    for i in range(codes.shape[0]):
        for j in range(codes.shape[1]):
            txt = matrix.iat[i, j]
            if txt:
                ax.text(j, i, txt, ha="center", va="center",
                        color="white" if codes[i, j] >= len(order) - 1 else "black")
    labels = [str(c) for c in matrix.columns]
    ax.set_xticks(range(len(labels)), labels)
    ax.set_yticks(range(len(matrix.index)), [str(i) for i in matrix.index])
    ax.set_xlabel(N_AXIS_LABEL)
    ax.set_ylabel(N_AXIS_LABEL)
    legend = ", ".join(f"{s} p<{t:g}" for t, s in bands) + f", {ns_symbol} p≥{bands[-1][0]:g}"
    ax.set_title(title or legend, fontsize="small")
    return ax
