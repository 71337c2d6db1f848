"""Every command's --help renders, in plain words (issue 26 item 6).

Rendered by typer's own machinery (CliRunner on the real app), every command and subcommand:
no rich markup swallowed (a [table] name stays in the text), every option explained, the
everyday options before the solver internals, the shipped presets all named.
"""

from __future__ import annotations

import re

import pytest
import typer.main
from typer.testing import CliRunner

from tailmorph.campaign.spec import list_presets
from tailmorph.cli import app

ROOT = typer.main.get_command(app)


def _commands(group=ROOT, prefix=()):
    for name, cmd in sorted(group.commands.items()):
        yield prefix + (name,), cmd
        if hasattr(cmd, "commands"):
            yield from _commands(cmd, prefix + (name,))


COMMANDS = list(_commands())


@pytest.mark.parametrize("path", [p for p, _ in COMMANDS], ids=[" ".join(p) for p, _ in COMMANDS])
def test_help_renders_and_explains_every_option(path):
    res = CliRunner().invoke(app, [*path, "--help"], terminal_width=120)
    assert res.exit_code == 0, res.output
    assert "Traceback" not in res.output
    cmd = dict(COMMANDS)[path]
    for param in getattr(cmd, "params", []):
        if param.param_type_name == "option" and not param.hidden:
            assert (param.help or "").strip(), f"{' '.join(path)}: {param.opts[0]} has no help text"
            assert not re.search(r"(?<!\\)\[(?:solver|limits|grid|collision|chain|objective)\]", param.help or "") or \
                "\\[" in (param.help or ""), f"{param.opts[0]}: an unescaped [table] is swallowed by rich markup"


def test_table_names_and_presets_survive_rendering():
    text = " ".join(CliRunner().invoke(app, ["campaign", "run", "--help"], terminal_width=200).output.split())
    assert "[solver]" in text and "[limits]" in text
    for preset in list_presets():
        assert preset in text, preset


def test_everyday_options_come_before_the_solver_internals():
    for command in ("solve", "predict"):
        text = CliRunner().invoke(app, [command, "--help"], terminal_width=120).output
        assert text.index("--links") < text.index("Solver (advanced)"), command
        assert text.index("Limits") < text.index("Solver (advanced)") and text.index("--torque-rate") < text.index("--tol ")
