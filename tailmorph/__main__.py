"""``python -m tailmorph``: the command line."""

from .cli import app

app()
