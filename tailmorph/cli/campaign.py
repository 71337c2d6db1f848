"""`tailmorph campaign ...` commands."""

from __future__ import annotations

from pathlib import Path
from typing import List, Optional

import typer

from ..campaign.spec_toml import list_presets

app = typer.Typer(help="Run, watch, resume and export campaigns of many solves.", no_args_is_help=True)


@app.command("run")
def run_command(
    spec: str = typer.Argument(..., help="Spec TOML file, or a shipped preset: " + ", ".join(list_presets()) + "."),
    store: Path = typer.Option(..., "--store", "-s", help="SQLite results store (created if missing; resumed if not)."),
    workers: Optional[int] = typer.Option(None, "--workers", "-w", help="Local worker processes (default: CPUs available)."),
    scheduler: Optional[str] = typer.Option(
        None, "--scheduler", help="Address of an existing Dask scheduler, tcp://HOST:PORT (instead of local workers)."
    ),
    progress: bool = typer.Option(True, "--progress/--no-progress", help="Show the progress bar."),
    blas_threads: Optional[int] = typer.Option(
        None, "--blas-threads", help="OpenBLAS threads of every worker (a worker setting, not in the spec hash) "
        "\\[default: $TAILMORPH_BLAS_THREADS or 1].", show_default=False),
    strict: bool = typer.Option(False, "--strict", help="Refuse to resume a store whose results were solved by other "
                                "code (another version or other solver sources); without it that is a warning."),
    only: Optional[List[str]] = typer.Option(
        None, "--only", help="Run only these configurations (names as 'campaign status' shows them: repeat the flag or "
        "separate by commas, e.g. --only variable-2,variable-3); the others stay pending for a later run."),
    targets: Optional[List[str]] = typer.Option(
        None, "--targets", help="Run only these target ids (repeat the flag or separate by commas, e.g. --targets 1,2; "
        "with --only, of those configurations); the others stay pending for a later run."),
) -> None:
    r"""Run a campaign into a store; rerun the same command to resume it.

    Problem settings come from the spec's tables (\[limits], \[grid], \[solver], \[collision], \[chain], \[objective]),
    with the names of the flags of 'tailmorph solve'.
    """
    from ..provenance import MixedCodeError
    from ..trajopt.blas import check_blas_threads
    from ..campaign.runner import run_campaign, selected_tasks
    from ..campaign.spec import SpecError, load_spec
    from ..campaign.store import StoreError

    try:
        s = load_spec(spec)
    except SpecError as exc:
        raise typer.BadParameter(str(exc), param_hint="SPEC")
    names = [n.strip() for item in only for n in item.split(",") if n.strip()] if only else None
    if only is not None:
        try:
            selected_tasks(s, names)
        except ValueError as exc:
            raise typer.BadParameter(str(exc), param_hint="--only")
    target_ids = None
    if targets is not None:
        try:
            target_ids = [int(n) for item in targets for n in item.split(",") if n.strip()]
        except ValueError:
            raise typer.BadParameter(f"target ids are integers, got {' '.join(targets)!r}", param_hint="--targets")
        try:
            selected_tasks(s, None, target_ids)
        except ValueError as exc:
            raise typer.BadParameter(str(exc), param_hint="--targets")
    if workers is not None and workers < 1:
        raise typer.BadParameter(f"must be >= 1, got {workers}", param_hint="--workers")
    try:
        check_blas_threads(blas_threads)
    except ValueError as exc:
        raise typer.BadParameter(str(exc), param_hint="--blas-threads")
    if scheduler is not None and workers is not None:
        typer.echo("note: --workers is ignored with --scheduler (the cluster's workers are used)", err=True)
    try:
        summary = run_campaign(s, store, workers=workers, scheduler=scheduler, progress=progress, blas_threads=blas_threads,
                               strict=strict, only=names, targets=target_ids)
    except (StoreError, MixedCodeError) as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(code=2)
    typer.echo(str(summary))
    if summary.interrupted:
        raise typer.Exit(code=130)


@app.command("repair")
def repair_command(
    store: Path = typer.Option(..., "--store", "-s", help="SQLite results store of a finished campaign."),
    rtol: float = typer.Option(1e-4, "--rtol", help="Relative slack of the monotonicity check."),
    progress: bool = typer.Option(True, "--progress/--no-progress", help="Show the progress bar."),
) -> None:
    """Re-solve, from continuation starts, every target where n + 1 links (or variable lengths) did worse."""
    from ..campaign.repair import repair_monotonicity
    from ..campaign.store import StoreError

    if not rtol >= 0:
        raise typer.BadParameter(f"must be >= 0, got {rtol}", param_hint="--rtol")
    try:
        table = repair_monotonicity(store, rtol=rtol, progress=progress)
    except StoreError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(code=2)
    if table.empty:
        typer.echo("monotonicity holds on every target: nothing to repair")
        return
    typer.echo(table.to_string(index=False))
    typer.echo(f"{int(table['replaced'].sum())} of {len(table)} results replaced by a lower continuation optimum; "
               f"{int(table['resolved'].sum())} of {len(table)} violations resolved")


@app.command("status")
def status_command(
    store: Path = typer.Option(..., "--store", "-s", help="SQLite results store."),
    failures: int = typer.Option(20, "--failures", help="List at most this many failed tasks."),
) -> None:
    """Counts per configuration (done, converged, failed, pending) and the failed tasks."""
    from ..campaign.store import Store, StoreError

    try:
        st = Store.open(store)
    except StoreError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(code=2)
    with st:
        typer.echo(format_status(st, failures))


def format_status(st, failures: int = 20) -> str:
    meta = st.meta()
    rows = st.status_by_config()
    c = st.counts()
    import json

    spec = json.loads(meta["spec_json"])
    lines = [
        f"store {st.path}: campaign {meta.get('spec_name')!r}, spec {meta.get('spec_hash', '')[:12]}, created {meta.get('created')}",
        f"spec: {len(spec['configurations'])} configurations x {len(spec['targets'])} targets, "
        f"starts {','.join(spec['starts'])}, dt {spec['grid']['dt']} s, duration {spec['grid']['duration']} s",
        f"{c['done']}/{c['total']} tasks done: {c['succeeded']} converged, {c['failed']} failed, {c['pending']} pending",
        "",
        f"{'config':<22} {'n':>2} {'mode':<9} {'total':>6} {'done':>6} {'conv.':>6} {'failed':>6} {'pending':>7} {'mean cost':>11} {'CPU s':>8}",
    ]
    for name, n, mode, total, done, ok, bad, mean_cost, secs in rows:
        mc = f"{mean_cost:.5g}" if mean_cost is not None else "-"
        lines.append(
            f"{name:<22} {n:>2} {mode:<9} {total:>6} {done or 0:>6} {ok or 0:>6} {bad or 0:>6} "
            f"{total - (done or 0):>7} {mc:>11} {secs or 0:>8.1f}"
        )
    from ..provenance import describe

    lines += ["", "code that solved the stored results:"]
    lines += [f"  {n:>6} task(s): {describe(code)}" for code, n in st.code_mix()] or ["  (none stored yet)"]
    failed = st.failed_tasks(limit=failures)
    if failed:
        lines += ["", f"failed tasks ({c['failed']}{', first ' + str(failures) if c['failed'] > failures else ''}):"]
        lines += [f"  {cfg:<22} target {t:>3}  {status}" for cfg, t, status in failed]
        by_status = st.failures_by_status()
        lines += ["", "failures by status: " + ", ".join(f"{s} × {k}" for s, k in by_status)]
    return "\n".join(lines)


@app.command("plan")
def plan_command(
    spec: str = typer.Argument(..., help="Spec TOML file, or a preset name: tiny, quick, study, study100, paper."),
    cores: int = typer.Option(..., "--cores", "-c", help="Cores (worker processes) to run on."),
    memory: Optional[float] = typer.Option(None, "--memory", help="Memory for the workers, GB: how many fit, from "
                                           "the stored peak memory of each configuration."),
    store: Optional[Path] = typer.Option(None, "--store", "-s", help="A results store whose finished tasks time their "
                                         "configurations (and, if it is this spec's, whose pending tasks are the ones to run)."),
) -> None:
    """Project the wall time of a spec on N cores from measured per-configuration medians, and the workers that fit in memory."""
    from ..campaign.plan import plan_campaign
    from ..campaign.spec import SpecError, load_spec
    from ..campaign.store import StoreError

    try:
        s = load_spec(spec)
    except SpecError as exc:
        raise typer.BadParameter(str(exc), param_hint="SPEC")
    if cores < 1:
        raise typer.BadParameter(f"must be >= 1, got {cores}", param_hint="--cores")
    if memory is not None and not memory > 0:
        raise typer.BadParameter(f"must be > 0 GB, got {memory}", param_hint="--memory")
    if store is not None and not store.exists():
        raise typer.BadParameter(f"{store} not found", param_hint="--store")
    try:
        typer.echo(str(plan_campaign(s, cores, memory, store)))
    except StoreError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(code=2)


@app.command("export")
def export_command(
    store: Path = typer.Option(..., "--store", "-s", help="SQLite results store."),
    fmt: str = typer.Option("parquet", "--format", "-f", help="parquet or csv."),
    output: Path = typer.Option(..., "-o", "--output", help="Output file (or folder with --table all)."),
    table: str = typer.Option("results", "--table", help="results, starts, effort, lengths, or all."),
) -> None:
    """Export the results (one row per configuration and target) or another table."""
    from ..campaign.load import TABLES, export
    from ..campaign.store import StoreError

    if fmt not in ("parquet", "csv"):
        raise typer.BadParameter(f"choose parquet or csv, got {fmt!r}", param_hint="--format")
    if table != "all" and table not in TABLES:
        raise typer.BadParameter(f"choose from {', '.join(TABLES)} or all, got {table!r}", param_hint="--table")
    try:
        paths = export(store, output, fmt=fmt, table=table)
    except StoreError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(code=2)
    for p in paths:
        typer.echo(f"wrote {p}")
