"""``tailmorph report`` (the report notebooks, papermill) and ``tailmorph demo`` (the main job on the shipped data)."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from ..model.config import TailDesign
from ..model.urdf import design_to_urdf

# Default specimen files are package data (tailmorph.specimens.examples): the SYNTHETIC example and
# the REAL example (Gillet et al. 2022) side by side; the demo predicts one real series.


def report_command(
    store: Optional[Path] = typer.Option(None, "--store", help="Campaign store (SQLite). Default: <out>/<preset>.sqlite."),
    specimens: Optional[list[Path]] = typer.Option(
        None, "--specimens", help="Specimen spreadsheet for the specimens report; repeat for several. Default: the "
        "shipped SYNTHETIC example and the REAL example (Gillet et al. 2022), see 'tailmorph specimens examples'."),
    out: Path = typer.Option(Path("reports"), "--out", "-o", help="Output folder for executed notebooks and HTML."),
    preset: str = typer.Option("quick", "--preset", help="Campaign preset (or spec file) run first when the store is missing or incomplete."),
    workers: Optional[int] = typer.Option(None, "--workers", help="Local worker processes for the campaign (default: all cores)."),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", help="Dask scheduler address tcp://HOST:PORT for the campaign."),
    prediction: Optional[Path] = typer.Option(None, "--prediction", help="prediction.json from 'tailmorph predict': also run the predict report."),
    sensitivity: Optional[Path] = typer.Option(None, "--sensitivity", help="Folder of a sensitivity study ('tailmorph sensitivity --out'): run or resume it and add its report."),
) -> None:
    """Run the report notebooks (papermill) and write .ipynb + HTML + index.html to OUT.

    The campaign of --preset is run (or resumed) into --store first, so with no
    store this produces everything from the shipped data.
    """
    from ..campaign import load_spec, run_campaign
    from ..specimens.examples import example_paths

    specimens = [Path(p) for p in specimens] if specimens else example_paths()
    for p in specimens:
        if not p.exists():
            raise typer.BadParameter(f"{p} does not exist", param_hint="--specimens")
    out.mkdir(parents=True, exist_ok=True)
    try:
        spec = load_spec(preset)
    except (ValueError, FileNotFoundError) as exc:
        raise typer.BadParameter(str(exc), param_hint="--preset")
    store = store or out / f"{spec.name}.sqlite"
    typer.echo(f"campaign {spec.name!r} -> {store} (resumes; finished tasks are skipped)")
    from ..campaign import StoreError
    from ..campaign.interrupt import EXIT_INTERRUPTED, interrupted_message, stored_of

    unwritten = "No report was written from this partial campaign."
    try:
        summary = run_campaign(spec, store, workers=workers, scheduler=scheduler, progress=True)
    except StoreError as exc:
        raise typer.BadParameter(str(exc), param_hint="--store")
    except KeyboardInterrupt:  # before the runner's own handling (opening the store)
        typer.echo(interrupted_message(store, *stored_of(store, spec), unwritten), err=True)
        raise typer.Exit(code=EXIT_INTERRUPTED)
    if summary.interrupted:
        typer.echo(interrupted_message(store, summary.skipped + summary.ran, summary.total, unwritten), err=True)
        raise typer.Exit(code=EXIT_INTERRUPTED)
    from ..campaign.interrupt import CampaignInterrupted

    try:
        _run_report_notebooks(store, spec, specimens, out, workers, scheduler, prediction, sensitivity)
    except CampaignInterrupted as exc:  # in the sensitivity study's campaigns
        typer.echo(interrupted_message(exc.store, exc.done, exc.total, "No report was written; the sensitivity "
                                       "variants after this one were not run."), err=True)
        raise typer.Exit(code=EXIT_INTERRUPTED)
    except KeyboardInterrupt:
        typer.echo(f"interrupted (Ctrl-C) while writing the reports: the campaign in {store} is complete and kept; "
                   f"the pages in {out} may be incomplete. Run the same command again to redo them "
                   "(no solve is repeated).", err=True)
        raise typer.Exit(code=EXIT_INTERRUPTED)


def _run_report_notebooks(store, spec, specimens, out, workers, scheduler, prediction, sensitivity) -> None:
    """The part of ``report`` after its campaign: the sensitivity study if asked, the notebooks, the index."""
    from ..reports.runner import REPORT_NOTEBOOKS, has_study_design, run_reports

    notebooks = list(REPORT_NOTEBOOKS)
    extra = {}

    if has_study_design(store):  # the findings table needs several link counts and both modes
        notebooks.append("study")
    if sensitivity is not None:
        from ..stats.sensitivity import load_sensitivity, run_sensitivity

        run_sensitivity(load_sensitivity("sensitivity"), sensitivity, workers=workers, scheduler=scheduler)
        notebooks.append("sensitivity")
        extra["sens_dir"] = str(sensitivity)
    if prediction is not None:
        notebooks.append("predict")
        extra["prediction"] = str(prediction)
    runs = run_reports(store, specimens if len(specimens) > 1 else specimens[0], out, preset=spec.name,
                       notebooks=notebooks, extra_parameters=extra)
    for r in runs:
        typer.echo(f"  {'ok    ' if r.ok else 'FAILED'} {r.name:<18} {r.seconds:6.1f} s  {r.html or ''}" + (f"  {r.error}" if r.error else ""))
    typer.echo(f"index: {out / 'index.html'}")
    if any(str(r.error).startswith("KeyboardInterrupt") for r in runs):  # a kernel got the Ctrl-C
        raise KeyboardInterrupt
    if not all(r.ok for r in runs):
        raise typer.Exit(code=1)


def demo_command(
    out: Path = typer.Option(Path("reports"), "--out", "-o", help="Output folder."),
    workers: Optional[int] = typer.Option(None, "--workers", help="Local worker processes."),
    per_vertebra: bool = typer.Option(True, "--per-vertebra/--no-per-vertebra",
                                      help="Also the short per-vertebra prediction (a smoke test of a few minutes)."),
) -> None:
    """The main job on the shipped data: model summary, quick campaign, every report (see README)."""
    from ..model.urdf import joint_names

    design = TailDesign.uniform(3)
    typer.echo(design.summary())
    typer.echo("  joints: " + ", ".join(joint_names(3)))
    out.mkdir(parents=True, exist_ok=True)
    (out / "tail_3links.urdf").write_text(design_to_urdf(design))
    # A small prediction on a REAL series (the river dolphin of Gillet et al. 2022, whose Ca1 is documented):
    # the same as 'tailmorph predict <real example> --specimen "SMNS 45653" --links 4 --targets 3 --starts zero'.
    from ..predict.design import skeletal_design
    from ..predict.run import PredictionSettings, format_prediction, predict
    from ..specimens import is_synthetic, lengths_of, load_specimens
    from ..specimens.examples import DEMO_REAL_SPECIMEN, example_path, example_paths
    from ..trajopt.problem import Grid

    real = example_path("real")
    df = load_specimens(real)
    first = df[df["specimen"] == DEMO_REAL_SPECIMEN].iloc[0]
    typer.echo(f"prediction on a REAL series: {DEMO_REAL_SPECIMEN} ({first['species']}; {first['source']}), "
               "4 links")
    sd = skeletal_design(DEMO_REAL_SPECIMEN, lengths_of(df, DEMO_REAL_SPECIMEN), links=4)
    settings = PredictionSettings(targets=3, starts=("zero",), grid=Grid())
    pred_dir = out / "predict"
    from ..campaign.interrupt import EXIT_INTERRUPTED, CampaignInterrupted, interrupted_message, stored_of
    from ..predict.run import build_spec

    try:
        doc = predict([(sd, None)], pred_dir / "predict.sqlite", pred_dir, settings, workers=workers,
                      synthetic=is_synthetic(df), announce=lambda estimate: typer.echo(estimate.text()))
    except KeyboardInterrupt as exc:  # CampaignInterrupted (during the solves) or a Ctrl-C around them
        where = (exc.store, exc.done, exc.total) if isinstance(exc, CampaignInterrupted) else (
            pred_dir / "predict.sqlite", *stored_of(pred_dir / "predict.sqlite", build_spec([(sd, None)], settings)))
        typer.echo(interrupted_message(*where, "No prediction.json or report was written from this partial run."), err=True)
        raise typer.Exit(code=EXIT_INTERRUPTED)
    typer.echo(format_prediction(doc))
    if per_vertebra:
        _demo_per_vertebra(df, out, workers, is_synthetic(df))
    # Called as a function, so every option is given (an omitted one would be its typer.Option object).
    report_command(store=None, specimens=example_paths(), out=out, preset="quick", workers=workers, scheduler=None,
           prediction=pred_dir / "prediction.json", sensitivity=None)


#: The demo's short per-vertebra prediction: the real dolphin with every vertebra a joint, on one target and the
#: coarse dt = 0.02 s grid, whose per-interval gaps (5.7e-3 rad for this tail, 3.2e-3 for its uniform tail, measured
#: 2026-12-18) exceed the study's 1e-3 rad: so the acceptance is loosened to 1e-2 rad and the output says SMOKE TEST. The real run is
#: ``tailmorph predict <real example> --specimen "SMNS 45653" --per-vertebra`` (README, "Long chains").
DEMO_PER_VERTEBRA = {"targets": 1, "dt": 0.02, "validation_tol": 1e-2}


def _demo_per_vertebra(df, out: Path, workers, synthetic: bool) -> None:
    """The demo's per-vertebra prediction (:data:`DEMO_PER_VERTEBRA`) into ``out/predict_per_vertebra``."""
    from ..campaign.interrupt import EXIT_INTERRUPTED, interrupted_message
    from ..predict.design import PredictError, skeletal_design
    from ..predict.run import PredictionSettings, default_settings, format_prediction, predict
    from ..specimens import lengths_of
    from ..specimens.examples import DEMO_REAL_SPECIMEN
    from ..trajopt.problem import Grid

    sd = skeletal_design(DEMO_REAL_SPECIMEN, lengths_of(df, DEMO_REAL_SPECIMEN), per_vertebra=True)
    base = default_settings(per_vertebra=True)
    settings = base.with_(grid=Grid(dt=DEMO_PER_VERTEBRA["dt"])).with_settings(validation_tol=DEMO_PER_VERTEBRA["validation_tol"])
    typer.echo(f"SMOKE TEST per-vertebra prediction: {DEMO_REAL_SPECIMEN}, {sd.n_links} vertebrae = {sd.n_links} joints, "
               f"{base.chain.basis} basis with {base.chain.modes} modes per plane, tail kept clear of itself; "
               f"{DEMO_PER_VERTEBRA['targets']} target, dt {DEMO_PER_VERTEBRA['dt']} s, acceptance loosened to "
               f"{DEMO_PER_VERTEBRA['validation_tol']} rad (machinery, not a finding)")
    pv_dir = out / "predict_per_vertebra"
    try:
        doc = predict([(sd, None)], pv_dir / "predict.sqlite", pv_dir,
                      PredictionSettings(targets=DEMO_PER_VERTEBRA["targets"], settings=settings), workers=workers,
                      synthetic=synthetic, announce=lambda estimate: typer.echo(estimate.text()))
    except KeyboardInterrupt as exc:
        typer.echo(interrupted_message(getattr(exc, "store", pv_dir / "predict.sqlite"), getattr(exc, "done", None),
                                       getattr(exc, "total", None), "No per-vertebra prediction.json was written."), err=True)
        raise typer.Exit(code=EXIT_INTERRUPTED)
    except PredictError as exc:  # a smoke test that found no answer: said, and the demo goes on to the reports
        typer.echo(f"warning: the per-vertebra smoke test gave no prediction: {exc}", err=True)
        return
    typer.echo(format_prediction(doc))
