"""Every report notebook executed by papermill against a tiny real campaign store (README, "make demo")."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from typer.testing import CliRunner

from tailmorph.cli import app
from tailmorph.campaign import load, run_campaign
from tailmorph.reports.runner import REPORT_NOTEBOOKS, run_reports

pytestmark = pytest.mark.slow  # minutes of end-to-end runs: scheduled first (tests/conftest.py)

REPO = Path(__file__).resolve().parents[1]
SPECIMENS = REPO / "data" / "specimens" / "synthetic_example_specimens.xlsx"

TINY_REPORT_SPEC = """
name = "reports-test"
description = "tiny store for the notebook tests"
starts = ["zero"]
[configurations]
uniform = [1, 2, 3]
variable = [2]
[targets]
ids = [0, 1]
[grid]
dt = 0.02
duration = 0.5
[solver]
validation_tol = 1.0   # coarse test grid: machinery only, not results
momentum_tol = 1.0
"""


@pytest.fixture(scope="module")
def tiny_store(tmp_path_factory):
    folder = tmp_path_factory.mktemp("reports")
    spec = folder / "spec.toml"
    spec.write_text(TINY_REPORT_SPEC)
    store = folder / "tiny.sqlite"
    summary = run_campaign(spec, store, workers=2, progress=False)
    assert summary.failed == 0
    return spec, store


@pytest.fixture(scope="module")
def executed(tiny_store, tmp_path_factory):
    _, store = tiny_store
    out = tmp_path_factory.mktemp("out")
    runs = run_reports(store, SPECIMENS, out, preset="reports-test", progress=False)
    return out, runs


def test_every_notebook_runs_without_error(executed):
    out, runs = executed
    assert [r.name for r in runs] == list(REPORT_NOTEBOOKS)
    failed = [(r.name, r.error) for r in runs if not r.ok]
    assert not failed, failed
    for r in runs:
        nb = json.loads(r.ipynb.read_text())
        errors = [o for c in nb["cells"] if c["cell_type"] == "code" for o in c.get("outputs", []) if o.get("output_type") == "error"]
        assert not errors, (r.name, errors)


def test_html_reports_embed_rendered_figures(executed):
    out, runs = executed
    for r in runs:
        text = r.html.read_text()
        n_images = len(re.findall(r"data:image/(png|gif)", text))
        assert n_images >= 2, (r.name, n_images)
    index = (out / "index.html").read_text()
    for name in REPORT_NOTEBOOKS:
        assert f'href="{name}.html"' in index
    # The specimen example is synthetic: the index and the specimen report say so.
    assert "SYNTHETIC" in index
    assert "SYNTHETIC DATA" in (out / "specimens.html").read_text()


def test_figures_and_animation_written(executed):
    out, _ = executed
    for png in ("targets_all.png", "uniform_boxplots.png", "constraint_activity.png", "optimised_lengths.png",
                "specimen_profiles.png"):
        assert (out / png).stat().st_size > 10_000, png
    gifs = list(out.glob("motion_*.gif"))
    assert gifs and gifs[0].stat().st_size > 10_000


def test_report_cli_resumes_store_and_rebuilds(tiny_store, tmp_path):
    spec, store = tiny_store
    before = load(store)
    res = CliRunner().invoke(app, ["report", "--store", str(store), "--preset", str(spec), "--specimens", str(SPECIMENS),
                                   "--out", str(tmp_path)])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "index.html").exists()
    after = load(store)
    # Nothing was re-solved: the store is unchanged.
    assert after[["config", "target", "cost"]].equals(before[["config", "target", "cost"]])


def test_animate_cli(tmp_path):
    sol = tmp_path / "s.json"
    res = CliRunner().invoke(app, ["solve", "--links", "2", "--starts", "zero", "--dt", "0.02", "--validation-tol", "1", "--momentum-tol", "1",
                                   "--json", str(sol)])
    assert res.exit_code == 0, res.output
    gif = tmp_path / "m.gif"
    res = CliRunner().invoke(app, ["animate", str(sol), "-o", str(gif), "--frames", "6"])
    assert res.exit_code == 0, res.output
    from PIL import Image

    with Image.open(gif) as im:
        assert im.n_frames == 6


def test_animate_cli_rejects_failed_solution(tmp_path):
    bad = tmp_path / "failed.json"
    bad.write_text(json.dumps({"success": False, "status": "Maximum_Iterations_Exceeded", "grid": {"q": None}}))
    res = CliRunner().invoke(app, ["animate", str(bad)])
    assert res.exit_code != 0 and "Maximum_Iterations_Exceeded" in res.output
