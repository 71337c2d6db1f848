"""The command line: ``tailmorph`` and its subcommands (typer), the only package that knows about typer.

One module per command group: :mod:`.main` (the ``tailmorph`` app: model, urdf, solve, animate, and the
groups below), :mod:`.report` (report, demo), :mod:`.campaign`, :mod:`.specimens`, :mod:`.predict`, :mod:`.stats`
(findings, sensitivity), and :mod:`.settings_flags`, the flags derived from the problem settings.
"""

from .main import app

__all__ = ["app"]
