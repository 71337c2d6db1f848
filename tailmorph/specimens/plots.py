"""Figures: normalised length profiles and metrics by group (seaborn). Each takes ``ax=None`` and returns the axes.

Groups are optional: specimens without one are drawn as ``"no group"`` (grey); a
file without any group gives one colour and no legend. Built-in groups keep their
colours (:data:`GROUP_PALETTE`); user labels get :data:`USER_COLOURS` in order.
"""

from __future__ import annotations

import textwrap

import pandas as pd

from .compare import group_labels
from .metrics import normalised_profiles
from .schema import AQUATIC, INERTIAL, NON_SPECIALIST

#: Colours of the built-in groups, used by every specimen figure.
GROUP_PALETTE = {INERTIAL: "#c0392b", NON_SPECIALIST: "#2471a3", AQUATIC: "#148f77"}
#: Colours of user-defined labels, in order of appearance (then repeated).
USER_COLOURS = ("#7d3c98", "#d68910", "#2e4053", "#a04000", "#1e8449", "#c71585", "#5d6d7e", "#b7950b")
#: How specimens without a group are labelled in figures, and their colour.
NO_GROUP_LABEL, NO_GROUP_COLOUR = "no group", "#7f7f7f"

#: Axis labels (with units) of the metrics.
METRIC_LABELS = {
    "n_vertebrae": "vertebral count",
    "max_neighbour_diff": "max. neighbour difference (× Ca1)",
    "max_rise": "max. rise between neighbours (× Ca1)",
    "max_fall": "max. fall between neighbours (× Ca1)",
    "longest_position": "position of longest vertebra (0 = Ca1, 1 = tip)",
    "longest_index": "longest vertebra (Ca number)",
    "crescendo_slope": "crescendo slope (× Ca1 per vertebra)",
    "decrescendo_slope": "decrescendo slope (× Ca1 per vertebra)",
    "total_length_mm": "total centrum length (mm)",
    "ca1_length_mm": "Ca1 length (mm)",
    "max_length_norm": "longest vertebra (× Ca1)",
}
#: Metrics that are counts or vertebra numbers: their axis gets integer ticks only.
COUNT_METRICS = ("n_vertebrae", "longest_index")


def _ax(ax):
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(6, 4))
    return ax


def _grouped(frame: pd.DataFrame) -> tuple[pd.DataFrame, list[str], dict[str, str]]:
    """``frame`` with missing groups labelled :data:`NO_GROUP_LABEL`, the label order and their colours."""
    labels = group_labels(frame)
    users = [g for g in labels if g not in GROUP_PALETTE]
    palette = {g: GROUP_PALETTE.get(g) or USER_COLOURS[users.index(g) % len(USER_COLOURS)] for g in labels}
    group = frame["group"] if "group" in frame.columns else pd.Series(pd.NA, index=frame.index, dtype=object)
    if group.isna().any():
        labels = labels + [NO_GROUP_LABEL]
        palette[NO_GROUP_LABEL] = NO_GROUP_COLOUR
    return frame.assign(group=group.astype(object).where(group.notna(), NO_GROUP_LABEL)), labels, palette


def _synthetic(frame: pd.DataFrame) -> bool:
    if frame.attrs.get("synthetic"):
        return True
    return "source" in frame.columns and bool(frame["source"].astype(str).str.contains("synthetic", case=False).any())


def plot_profiles(df: pd.DataFrame, ax=None, x: str = "relative_position", **kwargs):
    """Normalised length (length / Ca1) along the tail, one line per specimen, coloured by group.

    Parameters
    ----------
    df : pandas.DataFrame
        Tidy specimen frame (``load_specimens``) or the output of
        ``normalised_profiles``.
    ax : matplotlib Axes, optional
        Axes to draw on (a new figure if ``None``).
    x : {"relative_position", "vertebra"}
        Abscissa: relative position (0 = Ca1, 1 = last) or vertebra number.
    **kwargs
        Passed to ``seaborn.lineplot``.

    Returns
    -------
    matplotlib Axes
        The title says SYNTHETIC when the data are synthetic.
    """
    import seaborn as sns

    ax = _ax(ax)
    synthetic = _synthetic(df)
    prof = df if {"length_norm", "relative_position"} <= set(df.columns) else normalised_profiles(df)
    kw = dict(units="specimen", estimator=None, alpha=0.8, linewidth=1.2)
    kw.update(kwargs)
    prof, order, palette = _grouped(prof)
    if order == [NO_GROUP_LABEL]:  # no groups at all: one colour, no legend
        sns.lineplot(data=prof, x=x, y="length_norm", color=NO_GROUP_COLOUR, ax=ax, **kw)
    else:
        sns.lineplot(data=prof, x=x, y="length_norm", hue="group", hue_order=order, palette=palette, ax=ax, **kw)
    ax.set_xlabel("relative position along the tail (0 = Ca1)" if x == "relative_position" else "caudal vertebra")
    if x == "vertebra":
        from matplotlib.ticker import MaxNLocator

        ax.xaxis.set_major_locator(MaxNLocator(integer=True, min_n_ticks=1))
    ax.set_ylabel("centrum length / Ca1 length")
    ax.set_title("Normalised caudal profiles" + (" — SYNTHETIC data" if synthetic else ""))
    return ax


def plot_metric_by_group(metrics: pd.DataFrame, metric: str, ax=None):
    """Box plot with the individual values (strip plot) of one metric per group (one box without groups).

    Parameters
    ----------
    metrics : pandas.DataFrame
        Output of ``specimen_metrics`` (or ``species_summary`` with a ``*_mean`` column).
    metric : str
        Column to plot, e.g. ``"max_neighbour_diff"``.
    ax : matplotlib Axes, optional

    Returns
    -------
    matplotlib Axes
    """
    import seaborn as sns

    if metric not in metrics.columns:
        raise ValueError(f"no column {metric!r}; available: {list(metrics.columns)}")
    ax = _ax(ax)
    data = metrics.assign(**{metric: pd.to_numeric(metrics[metric], errors="coerce").astype(float)})
    data, order, palette = _grouped(data)
    sns.boxplot(data=data, x="group", y=metric, hue="group", order=order, hue_order=order,
                palette=palette, showfliers=False, legend=False, ax=ax, boxprops={"alpha": 0.5})
    sns.stripplot(data=data, x="group", y=metric, order=order, color="black", size=4, jitter=0.15, ax=ax)
    ax.set_xlabel("")
    # wrapped: side by side in a row of panels, a long label would run into its neighbour
    ax.set_ylabel(textwrap.fill(METRIC_LABELS.get(metric, metric), 30))
    if metric in COUNT_METRICS:
        from matplotlib.ticker import MaxNLocator

        ax.yaxis.set_major_locator(MaxNLocator(integer=True, min_n_ticks=1))
    if _synthetic(metrics):
        ax.set_title("SYNTHETIC data")
    return ax
