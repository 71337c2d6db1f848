"""Settings every test shares."""

import pytest


@pytest.fixture(autouse=True)
def _wide_cli_errors(monkeypatch):
    # Typer prints usage errors in a box as wide as the terminal (80 columns without one), so a path in
    # the error text wraps, and a test that looks for a file's name in it would depend on how long
    # pytest's temporary folders are (longer under pytest-xdist, which adds a folder per worker).
    monkeypatch.setenv("COLUMNS", "400")
