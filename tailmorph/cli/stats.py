"""`tailmorph findings`, `tailmorph long-chains` and `tailmorph sensitivity`: the study's findings from stores, as tables."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer


def _check_out(path: Optional[Path], option: str) -> None:
    if path is not None and not path.parent.exists():
        raise typer.BadParameter(f"folder {path.parent} does not exist", param_hint=option)


def findings_command(
    store: Optional[list[Path]] = typer.Option(None, "--store", "-s", help="Campaign store (SQLite), e.g. from 'campaign "
                                               "run study'; repeat for stores of the same problems under other time "
                                               "limits, combined (e.g. vertebrae and vertebrae30)."),
    reference: bool = typer.Option(False, "--reference", help="Use the reference table shipped with the package "
                                   "(the study at full power) instead of a store: nothing is solved."),
    reference_name: str = typer.Option("study100", "--reference-name", help="Which shipped reference table."),
    reference_dir: Optional[Path] = typer.Option(None, "--reference-dir", help="Read the reference table from this "
                                                 "folder instead of the package data (one built by "
                                                 "'python -m tailmorph.reference build --out DIR')."),
    csv: Optional[Path] = typer.Option(None, "--csv", "-o", help="Also write the findings as one long tidy CSV here."),
    markdown: Optional[Path] = typer.Option(None, "--markdown", help="Also write the tables as GitHub markdown here "
                                            "(the README's Findings block: tools/readme_findings.py)."),
) -> None:
    """Print the findings of a campaign (or of the shipped reference table): error by n, the tests of n, variable vs
    uniform, effect sizes, length pattern, effort, validation, and the code that solved the rows."""
    from ..campaign.store import StoreError
    from ..reference import ReferenceNotShipped
    from ..stats.findings import findings_from_reference
    from ..stats.findings_combined import findings_from_stores

    store = store or None
    if (store is None) == (not reference and reference_dir is None):
        raise typer.BadParameter("give either --store or --reference (not both, not neither)", param_hint="--store")
    for path in store or ():
        if not path.exists():
            raise typer.BadParameter(f"{path} not found", param_hint="--store")
    if reference_dir is not None and not reference_dir.is_dir():
        raise typer.BadParameter(f"{reference_dir} is not a folder", param_hint="--reference-dir")
    _check_out(csv, "--csv")
    _check_out(markdown, "--markdown")
    try:
        if store is None:
            f = findings_from_reference(reference_name, reference_dir)
        else:
            f = findings_from_stores(store)
    except ReferenceNotShipped as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(code=2)
    except (StoreError, ValueError) as exc:
        where = ", ".join(map(str, store)) if store is not None else f"reference table {reference_name!r}"
        typer.echo(f"error: {exc}" if str(where) in str(exc) else f"error: {where}: {exc}", err=True)
        raise typer.Exit(code=2)
    typer.echo(f.to_text())
    if csv is not None:
        f.to_frame().to_csv(csv, index=False)
        typer.echo(f"\nwrote {csv}")
    if markdown is not None:
        markdown.write_text(f.to_markdown() + "\n")
        typer.echo(f"wrote {markdown}")


def long_chains_command(
    store: list[Path] = typer.Option(..., "--store", "-s", help="Campaign store (SQLite, or a .sqlite.xz snapshot); "
                                     "repeat for stores of the same problems, e.g. from 'campaign run vertebrae' and "
                                     "'campaign run vertebrae30'."),
    markdown: Optional[Path] = typer.Option(None, "--markdown", help="Also write the table as GitHub markdown here."),
) -> None:
    """Optimised against equal lengths per number of vertebrae (tails of 7 links or more), target by target: the
    change of the tracking error, the links at the optimiser's bound, whether the profile rises and falls."""
    from ..campaign.store import StoreError
    from ..reports.long_chain_table import long_chain_table

    _check_out(markdown, "--markdown")
    try:
        table = long_chain_table(store)
    except (FileNotFoundError, StoreError, ValueError) as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(code=2)
    typer.echo(table)
    if markdown is not None:
        markdown.write_text(table + "\n")
        typer.echo(f"\nwrote {markdown}")


def sensitivity_command(
    out: Path = typer.Option(Path("reports/sensitivity"), "--out", "-o", help="Folder of the variants' stores (one SQLite each)."),
    study: str = typer.Option("sensitivity", "--study", help="Sensitivity TOML file or shipped study name."),
    workers: Optional[int] = typer.Option(None, "--workers", "-w", help="Local worker processes (default: CPUs available)."),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", help="Dask scheduler tcp://HOST:PORT."),
    run: bool = typer.Option(True, "--run/--no-run", help="Run (or resume) the variants first; --no-run only compares what is stored."),
) -> None:
    """Re-run a small subset under each variant of the unstated parameters and say which findings are robust."""
    from ..stats.sensitivity import compare_variants, load_sensitivity, robustness, run_sensitivity
    from ..campaign.spec import SpecError

    try:
        s = load_sensitivity(study)
    except SpecError as exc:
        raise typer.BadParameter(str(exc), param_hint="--study")
    if run:
        from ..campaign.interrupt import EXIT_INTERRUPTED, CampaignInterrupted, interrupted_message

        try:
            stores = run_sensitivity(s, out, workers=workers, scheduler=scheduler)
        except CampaignInterrupted as exc:
            typer.echo(interrupted_message(exc.store, exc.done, exc.total,
                                           "No comparison was written; the variants after this one were not run."), err=True)
            raise typer.Exit(code=EXIT_INTERRUPTED)
    else:
        stores = {v.name: s.store_path(out, v.name) for v in s.variants}
    table = compare_variants(stores, s)
    if table.empty:
        typer.echo(f"error: no variant stores in {out}; run without --no-run first", err=True)
        raise typer.Exit(code=2)
    with __import__("pandas").option_context("display.width", 220, "display.max_columns", 30):
        typer.echo(table.to_string(index=False, float_format=lambda x: f"{x:.4g}"))
        typer.echo("")
        typer.echo(robustness(table).to_string(index=False))
    out.mkdir(parents=True, exist_ok=True)
    table.to_csv(out / "variants.csv", index=False)
    robustness(table).to_csv(out / "robustness.csv", index=False)
    typer.echo(f"\nwrote {out / 'variants.csv'} and {out / 'robustness.csv'}")
