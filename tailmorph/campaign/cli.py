"""`tailmorph campaign ...` commands."""

import typer

app = typer.Typer(help="Run, watch, resume and export campaigns of many solves.", no_args_is_help=True)
