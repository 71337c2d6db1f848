"""`tailmorph specimens ...` commands."""

import typer

app = typer.Typer(help="Import, check and summarise caudal-vertebra spreadsheets.", no_args_is_help=True)
