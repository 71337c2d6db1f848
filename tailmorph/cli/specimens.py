"""`tailmorph specimens ...` commands."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import pandas as pd
import typer

from ..schema import DF, DF_DENOM, PVAL, STATISTIC

app = typer.Typer(help="Import, check and summarise caudal-vertebra spreadsheets.", no_args_is_help=True)

#: Help text of ``--allow-implausible`` (check and summarize).
ALLOW_HELP = ("Keep lengths outside the physical bounds of a mammal's caudal series (each centrum 0.2-500 mm, the "
              "longest >= 1 mm, their sum 10 mm-10 m) as warnings instead of refusing the file: for real outliers or "
              "partial series, never for a units slip.")

#: Metric columns printed by ``summarize`` (all columns go to ``-o``).
SHOWN_METRICS = (
    "specimen", "species", "group", "n_vertebrae", "max_neighbour_diff", "longest_index",
    "longest_position", "crescendo_slope", "decrescendo_slope", "total_length_mm",
)


def _synthetic_banner(df: pd.DataFrame) -> str:
    from ..specimens.read import synthetic_sources

    sources = synthetic_sources(df)
    return "\n".join([
        "=" * 78,
        "SYNTHETIC DATA — generated numbers, NOT measurements of real specimens.",
        *[f"source: {s}" for s in sources],
        "=" * 78,
    ])


@app.command()
def check(
    file: Path = typer.Argument(..., help="Spreadsheet (.xlsx or .csv) to check."),
    allow_implausible: bool = typer.Option(False, "--allow-implausible", help=ALLOW_HELP),
) -> None:
    """Check a specimen spreadsheet; print every error and warning (exit code 1 if there are errors)."""
    from ..specimens.read import check_specimens

    report = check_specimens(file, allow_implausible=allow_implausible)
    typer.echo(report.format())
    if not report.ok:
        raise typer.Exit(code=1)


def _group_test(metrics: pd.DataFrame, groups: Optional[str], level: str) -> None:
    """Print the group test: Welch for two groups, ANOVA and Kruskal-Wallis for more (or why there is none)."""
    from ..specimens.compare import compare_groups, compare_many_groups, group_labels
    from ..specimens.schema import GROUPS

    labels = group_labels(metrics)
    chosen = None
    if groups is not None:
        chosen = tuple(g.strip() for g in groups.split(",") if g.strip())
        if len(chosen) < 2:
            raise typer.BadParameter(f"give two or more group labels separated by commas, got {groups!r}",
                                     param_hint="--groups")
    if not labels:
        if chosen is not None:
            raise typer.BadParameter("no specimen in the file has a group", param_hint="--groups")
        typer.echo("No group test: no specimen has a group (add a 'group' column, any labels, to compare groups).")
        return
    many = len(chosen) > 2 if chosen is not None else (len(labels) > 2 and not all(g in labels for g in GROUPS))
    try:
        comp = (compare_many_groups if many else compare_groups)(metrics, level=level, groups=chosen)
    except ValueError as exc:
        raise typer.BadParameter(str(exc).replace("groups=(a, b)", "--groups a,b"), param_hint="--groups")
    typer.echo("")
    if many:
        typer.echo(f"Group comparison of {comp['k'].iloc[0]} groups (one-way ANOVA: F, df/df_denom, eta²; "
                   f"Kruskal-Wallis: H, df, epsilon²; unit = {level}): {comp['groups'].iloc[0]}")
        cols = ["test", "metric", "n", STATISTIC, DF, DF_DENOM, PVAL, "effect_size", "n_per_group"]
    else:
        a, b = comp["group_a"].iloc[0], comp["group_b"].iloc[0]
        typer.echo(f"Group comparison (Welch's t-test, unit = {level}; a = {a}, b = {b}):")
        cols = ["metric", "n_a", "n_b", "mean_a", "sd_a", "mean_b", "sd_b", STATISTIC, DF, PVAL, "hedges_g"]
    typer.echo(comp[cols].to_string(index=False, float_format=lambda x: f"{x:.4g}"))
    for n in dict.fromkeys(f"{r.metric}: {r.note}" for r in comp.itertuples() if r.note):
        typer.echo(f"  note: {n}")


@app.command()
def summarize(
    file: Path = typer.Argument(..., help="Spreadsheet (.xlsx or .csv)."),
    output: Optional[Path] = typer.Option(None, "-o", "--output", help="Write the per-specimen metrics CSV here."),
    level: str = typer.Option("species", "--level", help="Unit of the group comparison: species or specimen."),
    groups: Optional[str] = typer.Option(
        None, "--groups", help="Group labels to compare, comma-separated: two get Welch's t-test, more get one-way "
        "ANOVA and Kruskal-Wallis. Default: inertial_manoeuvrer vs non_specialist when both are present, else "
        "every label in the file."),
    figure: Optional[Path] = typer.Option(None, "--figure", help="Also save profile and metric figures here (.png/.pdf)."),
    allow_implausible: bool = typer.Option(False, "--allow-implausible", help=ALLOW_HELP),
) -> None:
    """Per-specimen metrics and the group test (Welch's t-test; ANOVA and Kruskal-Wallis for more groups)."""
    from ..specimens.metrics import specimen_metrics
    from ..specimens.read import is_synthetic, read_with_report

    if level not in ("species", "specimen"):
        raise typer.BadParameter("use 'species' or 'specimen'", param_hint="--level")
    df, report = read_with_report(file, allow_implausible=allow_implausible)
    if not report.ok:
        typer.echo(report.format(), err=True)
        raise typer.Exit(code=1)
    synthetic = is_synthetic(df)
    if synthetic:
        typer.echo(_synthetic_banner(df))
    if report.warnings:
        typer.echo(f"{len(report.warnings)} warning(s):")
        for w in report.warnings:
            typer.echo(f"  {w}")
    metrics = specimen_metrics(df)
    counts = metrics["group"].value_counts()
    n_none = int(metrics["group"].isna().sum())
    parts = [f"{n} {g}" for g, n in counts.items()] + ([f"{n_none} without a group"] if n_none else [])
    typer.echo(f"{file}: {len(metrics)} specimens, {metrics['species'].nunique()} species ({', '.join(parts)})")
    typer.echo("")
    typer.echo("Per-specimen metrics (normalised lengths are in units of Ca1; slopes per vertebra):")
    with pd.option_context("display.width", 200, "display.max_columns", 30, "display.max_rows", 500):
        typer.echo(metrics[list(SHOWN_METRICS)].to_string(index=False, float_format=lambda x: f"{x:.3f}"))
        _group_test(metrics, groups, level)
    if synthetic:
        typer.echo("(SYNTHETIC data: these numbers say nothing about real animals.)")
    if output is not None:
        metrics.to_csv(output, index=False)
        typer.echo(f"wrote {output}", err=True)
    if figure is not None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        from ..specimens.plots import plot_metric_by_group, plot_profiles

        fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
        plot_profiles(df, ax=axes[0])
        plot_metric_by_group(metrics, "max_neighbour_diff", ax=axes[1])
        plot_metric_by_group(metrics, "n_vertebrae", ax=axes[2])
        if synthetic:
            fig.suptitle("SYNTHETIC data — not measurements", color="#c00000")
        fig.tight_layout()
        fig.savefig(figure)
        plt.close(fig)
        typer.echo(f"wrote {figure}", err=True)


@app.command()
def template(output: Path = typer.Argument(..., help="Where to write the blank template (.xlsx).")) -> None:
    """Write the blank specimen template workbook (the three layouts, README, built-in group labels)."""
    from ..specimens.template import write_template

    typer.echo(f"wrote {write_template(output)}")


@app.command()
def examples(
    copy_to: Optional[Path] = typer.Option(None, "--copy-to", help="Copy the shipped files into this folder (created)."),
) -> None:
    """List the specimen files shipped with tailmorph (template, SYNTHETIC example, REAL example) and their paths."""
    import shutil

    from ..specimens.examples import EXAMPLES, example_path

    for name, e in EXAMPLES.items():
        path = example_path(name)
        typer.echo(f"{name:<10} {e.kind:<10} {path}")
        typer.echo(f"{'':<21} {e.description}")
        if copy_to is not None:
            copy_to.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(path, copy_to / path.name)
            typer.echo(f"{'':<21} copied to {copy_to / path.name}")
