"""Settings every test shares."""

import pytest


@pytest.fixture(autouse=True)
def _wide_cli_errors(monkeypatch):
    # Typer prints usage errors in a box as wide as the terminal (80 columns without one), so a path in
    # the error text wraps, and a test that looks for a file's name in it would depend on how long
    # pytest's temporary folders are (longer under pytest-xdist, which adds a folder per worker).
    monkeypatch.setenv("COLUMNS", "400")


def pytest_collection_modifyitems(session, config, items):
    # `make test` shares the test files between two processes (pytest-xdist, a file at a time). Handing
    # out the files with `slow` tests first (minutes of end-to-end runs) lets the many short files fill
    # in behind them, so the two processes end together. The sort is stable: file order is kept otherwise.
    items.sort(key=lambda item: item.get_closest_marker("slow") is None)
