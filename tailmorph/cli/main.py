"""The ``tailmorph`` command line (Typer)."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from ..model.config import BodyPlan, DesignError, TailDesign
from .campaign import app as campaign_app
from .predict import predict_command
from .specimens import app as specimens_app
from .stats import findings_command, sensitivity_command
from .settings_flags import flag_name, settings_flags
from ..model.urdf import design_to_urdf

app = typer.Typer(
    help="tailmorph: score how well a tail morphology can rotate a body in mid-air.",
    no_args_is_help=True,
    add_completion=False,
)
app.add_typer(specimens_app, name="specimens")
app.add_typer(campaign_app, name="campaign")
app.command("predict")(predict_command)
app.command("findings")(findings_command)
app.command("sensitivity")(sensitivity_command)


def _print_version(value: bool) -> None:
    if value:
        from .. import __version__

        typer.echo(f"tailmorph {__version__}")
        raise typer.Exit()


@app.callback()
def _main(
    version: bool = typer.Option(False, "--version", callback=_print_version, is_eager=True,
                                 help="Print the version and exit."),
) -> None:
    """tailmorph: score how well a tail morphology can rotate a body in mid-air."""


def parse_lengths(text: str | None) -> list[float] | None:
    """Parse ``"0.5,0.5,0.5"`` into floats; raise ``typer.BadParameter`` naming the bad entry."""
    if text is None:
        return None
    out = []
    for i, tok in enumerate(text.split(",")):
        tok = tok.strip()
        try:
            out.append(float(tok))
        except ValueError:
            raise typer.BadParameter(f"entry {i + 1} ({tok!r}) is not a number", param_hint="--lengths")
    return out


def check_output_path(path: Path | None, option: str) -> None:
    """Refuse an output path whose folder does not exist (before any work is done)."""
    if path is not None and not path.parent.exists():
        raise typer.BadParameter(f"folder {path.parent} does not exist", param_hint=option)


def design_from_options(links: Optional[int], lengths: Optional[str], body: BodyPlan | None = None) -> TailDesign:
    """Build a design from ``--links``/``--lengths``; errors name the option."""
    body = body or BodyPlan()
    values = parse_lengths(lengths)
    try:
        if values is not None:
            if links is not None and links != len(values):
                raise typer.BadParameter(
                    f"--links {links} but --lengths has {len(values)} entries", param_hint="--lengths"
                )
            return TailDesign(lengths=tuple(values), body=body)
        if links is None:
            raise typer.BadParameter("give --links N or --lengths a,b,c", param_hint="--links")
        return TailDesign.uniform(links, body=body)
    except DesignError as exc:
        raise typer.BadParameter(str(exc), param_hint="--lengths" if values is not None else "--links")


@app.command()
def urdf(
    links: Optional[int] = typer.Option(None, "--links", "-n", help="Number of equal links (n >= 1)."),
    lengths: Optional[str] = typer.Option(
        None, "--lengths", help="Comma-separated link lengths in m, base to tip; must sum to the tail length (1.5 m)."
    ),
    output: Optional[Path] = typer.Option(None, "-o", "--output", help="Write the URDF here (default: stdout)."),
) -> None:
    """Write the URDF of a tail design."""
    design = design_from_options(links, lengths)
    text = design_to_urdf(design)
    check_output_path(output, "--output")
    if output is None:
        typer.echo(text, nl=False)
    else:
        output.write_text(text)
        typer.echo(f"wrote {output} ({design.n_links} links, nq = {design.nq})", err=True)


@app.command()
def model(
    links: Optional[int] = typer.Option(None, "--links", "-n", help="Number of equal links (default 3)."),
    lengths: Optional[str] = typer.Option(None, "--lengths", help="Comma-separated link lengths, m."),
) -> None:
    """Print a summary of a tail model (masses, inertias, joints) as Pinocchio loads it."""
    from ..dynamics.reference import PinocchioModel
    from ..model.urdf import joint_names

    design = design_from_options(links if (links is not None or lengths) else 3, lengths)
    pm = PinocchioModel.from_design(design)
    import pinocchio as pin

    typer.echo(design.summary())
    typer.echo(f"  Pinocchio: nq = {pm.model.nq}, total mass = {pin.computeTotalMass(pm.model):.6g} kg")
    typer.echo("  joints: " + ", ".join(joint_names(design.n_links)))


@app.command("solve")
@settings_flags
def solve_command(
    links: Optional[int] = typer.Option(None, "--links", "-n", help="Number of links (equal lengths unless --lengths)."),
    lengths: Optional[str] = typer.Option(None, "--lengths", help="Comma-separated link lengths, m (sum 1.5)."),
    variable_lengths: bool = typer.Option(False, "--variable-lengths", help="Optimise the link lengths too."),
    target: int = typer.Option(0, "--target", "-t", help="Default target id (0-99)."),
    targets_file: Optional[Path] = typer.Option(None, "--targets-file", help="CSV with t, roll, pitch, yaw (overrides --target)."),
    units: Optional[str] = typer.Option(None, "--units", help="Angle units of --targets-file: deg or rad."),
    refine: bool = typer.Option(False, "--refine", help="Re-solve the answer on a grid twice as fine and report the relative cost change."),
    json_out: Optional[Path] = typer.Option(None, "--json", help="Write the solution as JSON here."),
    settings_flags=None,
) -> None:
    """Solve one trajectory optimisation (multi-start IPOPT) and print a summary."""
    import json

    from ..targets import TargetError, default_targets, load_targets_csv
    from ..trajopt.problem import Problem
    from ..trajopt.solve import solve

    design = design_from_options(links, lengths)
    settings = settings_flags.resolve()
    duration = settings.grid.duration
    try:
        if targets_file is not None:
            tgt = load_targets_csv(targets_file, units=units, duration=duration)
        else:
            tgt = default_targets([target])[0]
    except TargetError as exc:
        raise typer.BadParameter(str(exc), param_hint="--targets-file" if targets_file else "--target")
    try:
        problem = Problem(design, tgt, variable_lengths, settings)
    except ValueError as exc:
        raise typer.BadParameter(str(exc), param_hint=flag_name(exc.settings[0]) if getattr(exc, "settings", ()) else "--links")
    check_output_path(json_out, "--json")
    from ..trajopt.refine import NOT_REFINABLE, refinable

    if refine and not refinable(problem.solver):
        raise typer.BadParameter(f"{NOT_REFINABLE}; drop --refine or use --dynamics momentum (the default) or implicit", param_hint="--refine")
    settings_flags.apply_blas_threads()
    sol = solve(problem)
    if refine and sol.success:
        from ..trajopt.refine import refine as refine_solution

        sol = sol.with_refinement(refine_solution(sol))
    typer.echo(format_solution(sol))
    if json_out is not None:
        json_out.write_text(json.dumps(sol.to_dict()))
        typer.echo(f"wrote {json_out}")
    if not sol.success:
        raise typer.Exit(code=2)


def format_solution(sol) -> str:
    """Readable multi-line summary of a :class:`~tailmorph.trajopt.record.SolutionRecord`."""
    p = sol.problem
    lines = [f"{p.config_name} on target {p.target.target_id} ({p.target.label}): "
             + ("converged" if sol.success else "FAILED") + f" [{sol.status}]"]
    if sol.success:
        m, val = sol.metrics, sol.validation
        lines += [
            f"  tracking error      {sol.cost:.6g} rad²·s   (best start: {sol.best_start})",
            f"  max tip speed       {m.tip_speed_max:.4g} m/s",
            f"  max total effort    {m.max_total_effort:.4g} (N·m)²  (limit {p.limits.total_effort:g})",
            "  joint effort        " + ", ".join(f"{e:.3g}" for e in m.joint_effort) + " N²·m²·s",
            "  lengths             " + ", ".join(f"{l:.4f}" for l in sol.lengths) + " m",
            "  active constraints  " + ", ".join(f"{k} {100 * v:.0f}%" for k, v in m.activity.items() if v > 0),
        ]
    val = sol.validation
    if val is not None:  # also for Validation_Failed: say why
        acc = p.solver.acceptance
        local = acc.validation_mode == "local"
        lines += [
            f"  validation          per-interval angle gap {val.max_local_angle_error:.2e} rad"
            + (f" (limit {acc.validation_tol:g})" if local else "")
            + f", |angular momentum| {val.relative_angular_momentum:.2e} of the largest body's"
            + (f" (limit {acc.momentum_tol:g})" if local else ""),
            f"  open-loop replay    angle gap {val.max_angle_error:.2e} rad"
            + ("" if local else f" (limit {acc.validation_tol:g}: the criterion)")
            + f", tracking error {val.open_loop_cost:.6g} rad²·s" + (" (sensitivity, not a criterion)" if local else ""),
        ]
        if val.min_self_clearance is not None:
            from ..dynamics.self_clearance import SELF_CLEARANCE_TOL

            lines.append(f"  self-clearance      {val.min_self_clearance:.4g} m between far tail points "
                         f"(below −{SELF_CLEARANCE_TOL:g} m: the tail passes through itself, a failed result)")
    r = val.refinement if val is not None else None
    if r is not None:
        lines.append(f"  refined (dt {r.dt:g})  [{r.status}] tracking error {r.cost:.6g} rad²·s, "
                     f"relative change {r.relative_change:+.2e}")
    lines.append(f"  build {sol.build_seconds:.2f} s, solve {sol.solve_seconds:.2f} s (all starts)")
    lines.append("  start       status                        cost          iter   seconds")
    for s in sol.starts:
        lines.append(f"  {s.kind:<10}  {s.status[:28]:<28}  {s.cost:<12.6g}  {s.iterations:>5}  {s.seconds:7.2f}")
    return "\n".join(lines)


# Default specimen files are package data (tailmorph.specimens.examples): the SYNTHETIC example and
# the REAL example (Gillet et al. 2022) side by side; the demo predicts one real series.


@app.command()
def report(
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
    try:
        _run_report_notebooks(store, spec, specimens, out, workers, scheduler, prediction, sensitivity)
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


@app.command()
def demo(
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
    # the same as 'tailmorph predict <real example> --specimen "SMNS 45653" --links 4 --targets 3 --starts zero
    # --min-link-length 0.15' (its distal link is 0.179 m; for measured lengths that bound only guards the lumping).
    from ..model.config import Limits
    from ..predict.design import skeletal_design
    from ..predict.run import PredictionSettings, format_prediction, predict
    from ..specimens import is_synthetic, lengths_of, load_specimens
    from ..specimens.examples import DEMO_MIN_LINK_LENGTH, DEMO_REAL_SPECIMEN, example_path, example_paths
    from ..trajopt.problem import Grid

    real = example_path("real")
    df = load_specimens(real)
    first = df[df["specimen"] == DEMO_REAL_SPECIMEN].iloc[0]
    typer.echo(f"prediction on a REAL series: {DEMO_REAL_SPECIMEN} ({first['species']}; {first['source']}), "
               f"4 links, --min-link-length {DEMO_MIN_LINK_LENGTH}")
    limits = Limits(min_link_length=DEMO_MIN_LINK_LENGTH)
    sd = skeletal_design(DEMO_REAL_SPECIMEN, lengths_of(df, DEMO_REAL_SPECIMEN), links=4, limits=limits)
    settings = PredictionSettings(targets=3, starts=("zero",), grid=Grid(), limits=limits)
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
    report(store=None, specimens=example_paths(), out=out, preset="quick", workers=workers, scheduler=None,
           prediction=pred_dir / "prediction.json", sensitivity=None)


#: The demo's short per-vertebra prediction: the real dolphin with every vertebra a joint, on one target and the
#: coarse dt = 0.02 s grid, whose per-interval gaps (2.3e-3 rad for this tail, measured 2026-12-18) exceed the
#: study's 1e-3 rad: so the acceptance is loosened to 5e-3 rad and the output says SMOKE TEST. The real run is
#: ``tailmorph predict <real example> --specimen "SMNS 45653" --per-vertebra`` (README, "Long chains").
DEMO_PER_VERTEBRA = {"targets": 1, "dt": 0.02, "validation_tol": 5e-3}


def _demo_per_vertebra(df, out: Path, workers, synthetic: bool) -> None:
    """The demo's per-vertebra prediction (:data:`DEMO_PER_VERTEBRA`) into ``out/predict_per_vertebra``."""
    from ..campaign.interrupt import EXIT_INTERRUPTED, interrupted_message
    from ..predict.design import skeletal_design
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
    typer.echo(format_prediction(doc))


@app.command()
def animate(
    solution: Path = typer.Argument(..., help="Solution JSON written by 'tailmorph solve --json'."),
    output: Path = typer.Option(Path("motion.gif"), "-o", "--output", help="GIF to write."),
    frames: int = typer.Option(63, "--frames", help="Number of frames."),
    fps: int = typer.Option(25, "--fps", help="Frames per second."),
) -> None:
    """Animate a solution in 3D (torso box, tail links, target torso as a dashed ghost) as a GIF."""
    from ..reports.animation import animate as _animate
    from ..reports.animation import load_solution_json

    if not solution.exists():
        raise typer.BadParameter(f"{solution} does not exist", param_hint="SOLUTION")
    try:
        sol = load_solution_json(solution)
    except ValueError as exc:
        raise typer.BadParameter(str(exc), param_hint="SOLUTION")
    path = _animate(sol, output, fps=fps, frames=frames)
    typer.echo(f"wrote {path}")


def main() -> None:  # pragma: no cover
    app()


if __name__ == "__main__":  # pragma: no cover
    main()
