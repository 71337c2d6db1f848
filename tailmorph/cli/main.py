"""The ``tailmorph`` command line (Typer)."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from ..model.config import BodyPlan, DesignError, TailDesign
from .campaign import app as campaign_app
from .predict import predict_command
from .specimens import app as specimens_app
from .report import demo_command, report_command
from .stats import findings_command, long_chains_command, sensitivity_command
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
app.command("long-chains")(long_chains_command)
app.command("sensitivity")(sensitivity_command)
app.command("report")(report_command)
app.command("demo")(demo_command)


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
