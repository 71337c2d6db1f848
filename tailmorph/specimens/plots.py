"""Figures: normalised length profiles and metrics by group (seaborn). Each takes ``ax=None`` and returns the axes."""

from __future__ import annotations

import pandas as pd

from .metrics import normalised_profiles
from .schema import ALL_GROUPS, AQUATIC, INERTIAL, NON_SPECIALIST

#: Colours of the groups, used by every specimen figure.
GROUP_PALETTE = {INERTIAL: "#c0392b", NON_SPECIALIST: "#2471a3", AQUATIC: "#148f77"}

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


def _hue_order(frame: pd.DataFrame) -> list[str]:
    present = set(frame["group"])
    return [g for g in ALL_GROUPS if g in present]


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
    sns.lineplot(data=prof, x=x, y="length_norm", hue="group", hue_order=_hue_order(prof),
                 palette=GROUP_PALETTE, ax=ax, **kw)
    ax.set_xlabel("relative position along the tail (0 = Ca1)" if x == "relative_position" else "caudal vertebra")
    if x == "vertebra":
        from matplotlib.ticker import MaxNLocator

        ax.xaxis.set_major_locator(MaxNLocator(integer=True, min_n_ticks=1))
    ax.set_ylabel("centrum length / Ca1 length")
    ax.set_title("Normalised caudal profiles" + (" — SYNTHETIC data" if synthetic else ""))
    return ax


def plot_metric_by_group(metrics: pd.DataFrame, metric: str, ax=None):
    """Box plot with the individual values (strip plot) of one metric per group.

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
    order = _hue_order(data)
    sns.boxplot(data=data, x="group", y=metric, hue="group", order=order, hue_order=order,
                palette=GROUP_PALETTE, showfliers=False, legend=False, ax=ax, boxprops={"alpha": 0.5})
    sns.stripplot(data=data, x="group", y=metric, order=order, color="black", size=4, jitter=0.15, ax=ax)
    ax.set_xlabel("")
    ax.set_ylabel(METRIC_LABELS.get(metric, metric))
    if metric in COUNT_METRICS:
        from matplotlib.ticker import MaxNLocator

        ax.yaxis.set_major_locator(MaxNLocator(integer=True, min_n_ticks=1))
    if _synthetic(metrics):
        ax.set_title("SYNTHETIC data")
    return ax
