"""The ``tailmorph`` command line (Typer)."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from .model.config import BodyPlan, DesignError, TailDesign
from .specimens.cli import app as specimens_app

app = typer.Typer(
    help="tailmorph: score how well a tail morphology can rotate a body in mid-air.",
    no_args_is_help=True,
    add_completion=False,
)
app.add_typer(specimens_app, name="specimens")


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
    text = design.to_urdf()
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
    from .dynamics.reference import PinocchioModel
    from .model.urdf import joint_names

    design = design_from_options(links if (links is not None or lengths) else 3, lengths)
    pm = PinocchioModel.from_design(design)
    import pinocchio as pin

    typer.echo(design.summary())
    typer.echo(f"  Pinocchio: nq = {pm.model.nq}, total mass = {pin.computeTotalMass(pm.model):.6g} kg")
    typer.echo("  joints: " + ", ".join(joint_names(design.n_links)))


def main() -> None:  # pragma: no cover
    app()


if __name__ == "__main__":  # pragma: no cover
    main()
