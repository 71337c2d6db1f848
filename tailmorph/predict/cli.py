"""The ``tailmorph predict`` command."""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Optional

import typer

from ..model.config import BodyPlan, DesignError
from ..trajopt.cli_options import settings_flags
from .design import PredictError, animal_body_plan, skeletal_design


@settings_flags
def predict_command(
    file: Path = typer.Argument(..., help="Specimen spreadsheet (.xlsx or .csv, long or wide layout)."),
    specimen: Optional[list[str]] = typer.Option(None, "--specimen", "-s", help="Specimen id (repeatable)."),
    all_specimens: bool = typer.Option(False, "--all", help="Predict every specimen in FILE."),
    per_vertebra: bool = typer.Option(False, "--per-vertebra", help="One link per vertebra (the real morphology)."),
    links: Optional[int] = typer.Option(None, "--links", "-k", help="Lump the series into k contiguous links (equal vertebra counts)."),
    targets: int = typer.Option(100, "--targets", help="Use the first K default targets (1-100)."),
    store: Optional[Path] = typer.Option(None, "--store", help="Results store (default: OUT/predict.sqlite); shared stores rank specimens."),
    out: Path = typer.Option(Path("reports/predict"), "-o", "--out", help="Output folder: prediction.json, URDFs, report."),
    workers: Optional[int] = typer.Option(None, "--workers", help="Local worker processes."),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", help="Dask scheduler tcp://HOST:PORT."),
    body_mass: Optional[float] = typer.Option(None, "--body-mass", help="Animal's torso mass, kg (own body plan; needs --tail-mass and --torso)."),
    tail_mass: Optional[float] = typer.Option(None, "--tail-mass", help="Animal's tail mass, kg."),
    torso: Optional[str] = typer.Option(None, "--torso", help="Torso box X,Y,Z (width,length,height), m."),
    tail_width: Optional[float] = typer.Option(None, "--tail-width", help="Tail cross-section side, m (default: study proportion)."),
    body_file: Optional[Path] = typer.Option(None, "--body-file", help="TOML with BodyPlan fields (torso_mass, torso_box, tail_mass, tail_box)."),
    report: bool = typer.Option(True, "--report/--no-report", help="Execute the predict notebook into OUT."),
    settings_flags=None,
) -> None:
    """Predict the inertial-manoeuvring capability of measured tails against equal-length tails."""
    import warnings

    from ..specimens import SpecimenError, is_synthetic, lengths_of, load_specimens
    from .run import PredictionSettings, format_prediction, predict

    if not file.exists():
        raise typer.BadParameter(f"{file} does not exist", param_hint="FILE")
    if per_vertebra == (links is not None):
        raise typer.BadParameter("give exactly one of --per-vertebra or --links k", param_hint="--links")
    if not 1 <= targets <= 100:
        raise typer.BadParameter(f"--targets must be between 1 and 100, got {targets}", param_hint="--targets")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            df = load_specimens(file)
        except SpecimenError as exc:
            raise typer.BadParameter(f"{file}: {exc}", param_hint="FILE")
    available = sorted(df["specimen"].unique())
    if all_specimens:
        ids = available
    elif specimen:
        unknown = [s for s in specimen if s not in available]
        if unknown:
            raise typer.BadParameter(f"unknown specimen(s) {unknown}; available: {', '.join(available)}", param_hint="--specimen")
        ids = list(specimen)
    else:
        raise typer.BadParameter(f"give --specimen ID or --all; available: {', '.join(available)}", param_hint="--specimen")
    settings = settings_flags.resolve()
    limits = settings.limits

    own_body = any(v is not None for v in (body_mass, tail_mass, torso)) or body_file is not None
    designs = []
    for sid in ids:
        mm = lengths_of(df, sid)
        body = BodyPlan()
        tag = None
        try:
            if body_file is not None:
                try:
                    body = BodyPlan.from_dict(tomllib.loads(body_file.read_text()))
                except (OSError, tomllib.TOMLDecodeError, DesignError, TypeError) as exc:
                    raise typer.BadParameter(f"{body_file}: {exc}", param_hint="--body-file")
                tag = sid
            elif own_body:
                if body_mass is None or tail_mass is None or torso is None:
                    raise PredictError("the animal's own body plan needs --body-mass, --tail-mass and --torso X,Y,Z")
                box = tuple(float(x) for x in torso.split(","))
                body = animal_body_plan(mm, body_mass, tail_mass, box, tail_width)
                tag = sid
            designs.append((skeletal_design(sid, mm, links=links, per_vertebra=per_vertebra, body=body, limits=limits), tag))
        except (PredictError, DesignError, ValueError) as exc:
            raise typer.BadParameter(str(exc), param_hint="--links" if "link" in str(exc) else "--body-mass")
    store = store or out / "predict.sqlite"
    from ..campaign import StoreError

    prediction = PredictionSettings(targets=targets, settings=settings, blas_threads=settings_flags.blas_threads)
    try:
        doc = predict(designs, store, out, prediction, workers=workers, scheduler=scheduler, synthetic=is_synthetic(df))
    except StoreError as exc:
        raise typer.BadParameter(str(exc), param_hint="--store")
    except PredictError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(code=2)
    typer.echo(format_prediction(doc))
    typer.echo(f"wrote {out / 'prediction.json'}")
    if report:
        from ..reports.runner import execute_notebook

        run = execute_notebook("predict", {"store": str(store), "specimens": str(file), "out_dir": str(out),
                                           "preset": "predict", "prediction": str(out / "prediction.json")}, out)
        typer.echo(f"report: {run.html}" if run.ok else f"report FAILED: {run.error}")
        if not run.ok:
            raise typer.Exit(code=1)
