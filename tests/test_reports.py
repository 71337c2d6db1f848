"""Every report notebook executed by papermill against a tiny real campaign store (README, "make demo"),
and the pages opened in headless Chromium (tests/_browser.py)."""

from __future__ import annotations

import html
import json
import os
import re
import time
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import _browser
import tailmorph
from tailmorph.cli import app
from tailmorph.campaign import load, run_campaign
from tailmorph.provenance import code_provenance, describe
from tailmorph.reports.context import SMOKE_TITLE
from tailmorph.reports.runner import REPORT_NOTEBOOKS, TITLES, run_reports

pytestmark = pytest.mark.slow  # minutes of end-to-end runs: scheduled first (tests/conftest.py)

REPO = Path(__file__).resolve().parents[1]
SPECIMENS = REPO / "data" / "specimens" / "synthetic_example_specimens.xlsx"
REAL = REPO / "data" / "specimens" / "real_example_delphinoids_gillet2022.xlsx"
#: Every report the fixture builds: the standard four, the findings and a prediction.
NOTEBOOKS = [*REPORT_NOTEBOOKS, "study", "predict"]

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


def _user_csv(path: Path) -> Path:
    """A biologist's own file: three specimens in mm, no source column, no README (a CSV has none)."""
    rng = np.random.default_rng(5)
    lines = ["specimen,species,group,vertebra,length_mm"]
    for spec, species, group, n in (("LAB-01", "Sciurus carolinensis", "inertial_manoeuvrer", 22),
                                    ("LAB-02", "Rattus norvegicus", "non_specialist", 25),
                                    ("LAB-03", "Rattus norvegicus", "non_specialist", 23)):
        x = np.linspace(0, 1, n)
        profile = 3.0 * (1 + rng.uniform(0.8, 1.6) * np.sin(np.pi * x ** rng.uniform(0.5, 0.9))) * (1 - 0.6 * x)
        lines += [f"{spec},{species},{group},{v},{length:.2f}" for v, length in enumerate(profile, start=1)]
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.fixture(scope="module")
def executed(tiny_store, tmp_path_factory):
    _, store = tiny_store
    out = tmp_path_factory.mktemp("out")
    user = _user_csv(out.parent / "my_tails.csv")
    pred = out.parent / "pred"
    res = CliRunner().invoke(app, ["predict", str(SPECIMENS), "--specimen", "SYN-001", "--links", "2", "--targets", "2",
                                   "--dt", "0.05", "--starts", "zero", "--validation-tol", "1", "--momentum-tol", "1",
                                   "-o", str(pred), "--workers", "1", "--no-report"])
    assert res.exit_code == 0, res.output
    runs = run_reports(store, [SPECIMENS, REAL, user], out, preset="reports-test", notebooks=NOTEBOOKS,
                       extra_parameters={"prediction": str(pred / "prediction.json")}, progress=False)
    return out, runs


def test_every_notebook_runs_without_error(executed):
    out, runs = executed
    assert [r.name for r in runs] == NOTEBOOKS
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


def test_report_cli_resumes_store_and_rebuilds(tiny_store, tmp_path, capfd):
    spec, store = tiny_store
    before = load(store)
    res = CliRunner().invoke(app, ["report", "--store", str(store), "--preset", str(spec), "--specimens", str(SPECIMENS),
                                   "--out", str(tmp_path)])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "index.html").exists()
    # The kernels papermill started said nothing on the terminal (they inherit its stderr).
    printed = capfd.readouterr()
    for text in (printed.out, printed.err, res.output):
        assert "without encryption" not in text and "IPKernelApp" not in text, text[-2000:]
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


# ---------------------------------------------------------------- pages that read like reports
def test_pages_hide_the_code_and_show_the_parameters_once(executed):
    out, runs = executed
    for r in runs:
        page = r.html.read_text()
        code_cells = re.findall(r'class="jp-Cell jp-CodeCell[^"]*"', page)
        assert code_cells and all("jp-mod-noInput" in c for c in code_cells), r.name  # no code cell shows its code
        assert "sns.set_theme" not in page and 'class="highlight' not in page, r.name
        assert "sns.set_theme" in r.ipynb.read_text(), r.name  # the executed notebook keeps it
        assert page.count("Parameters of this report") == 1, r.name
        assert page.count("<th>preset</th>") == 1 and "reports-test" in page, r.name
        assert re.search(rf"href=[\"']{r.name}\.ipynb[\"']", page) and re.search(r"href=[\"']index\.html[\"']", page), r.name
        assert "cdnjs" not in page and "<script src=" not in page, r.name  # a standalone page: nothing from the network


def test_no_table_hides_columns_or_rows(executed):
    out, runs = executed
    for r in runs:
        page = r.html.read_text()
        assert not re.search(r"<t[hd][^>]*>\s*(\.\.\.|…)\s*</t[hd]>", page), r.name  # pandas' truncation cells
    predict = (out / "predict.html").read_text()
    assert "<th>improvement_pct_mean</th>" in predict and "<th>pval</th>" in predict


def test_smoke_test_banner_on_every_page_built_from_the_coarse_store(executed):
    out, runs = executed
    for r in runs:
        page = r.html.read_text()
        # targets and specimens read no campaign store; the others do (the prediction its own store)
        assert (SMOKE_TITLE in page) == (r.name not in ("targets", "specimens")), r.name
    index = (out / "index.html").read_text()
    assert SMOKE_TITLE in index and "time step 0.02 s is coarser than the study&#x27;s 0.004 s" in index
    assert "2 target(s), fewer than 10" in (out / "uniform_links.html").read_text()


def test_specimen_files_are_marked_by_what_they_document(executed):
    out, _ = executed
    page = (out / "specimens.html").read_text()
    assert "SYNTHETIC DATA." in page and "REAL DATA (measured)." in page
    assert "USER DATA (source not stated in the file)." in page and "my_tails.csv" in page
    banners = re.findall(r"<b>(SYNTHETIC DATA\.|REAL DATA \(measured\)\.|USER DATA \(source not stated in the file\)\.)"
                         r"</b>\s*<code>([^<]+)</code>", page)
    assert dict((name, kind) for kind, name in banners) == {
        SPECIMENS.name: "SYNTHETIC DATA.", REAL.name: "REAL DATA (measured).",
        "my_tails.csv": "USER DATA (source not stated in the file)."}
    assert "SYNTHETIC DATA." in (out / "predict.html").read_text()  # SYN-001 comes from the synthetic file


def test_index_says_what_data_preset_date_and_version_it_shows(executed, tiny_store):
    out, runs = executed
    _, store = tiny_store
    index = (out / "index.html").read_text()
    assert str(Path(store).resolve()) in index and "<b>reports-test</b>" in index
    for path in (SPECIMENS, REAL, out.parent / "my_tails.csv"):
        assert str(path.resolve()) in index, path
    assert time.strftime("%Y-%m-%d") in index and f"tailmorph {tailmorph.__version__}" in index
    # The code of the stored results: the store's own record of who solved its 8 tasks (this checkout's code).
    from tailmorph.campaign.store import Store

    with Store.open(store) as st:
        (code, count), = st.code_mix()
    assert count == 8 and code["sources"] == code_provenance()["sources"] or code["commit"] != code_provenance()["commit"]
    assert "code of its results" in index and f"8 task(s): {describe(code)}" in index
    assert str((out.parent / "pred" / "prediction.json").resolve()) in index and "prediction store" in index
    for r in runs:
        assert f'href="{r.name}.html"' in index and f'href="{r.name}.ipynb"' in index
        assert html.escape(TITLES[r.name]) in index
    # One paragraph per report: its introduction and its headline.
    assert "default set of 100 fifth-degree Fourier targets" in index and "<strong>100 targets</strong>" in index
    assert "uniform links vs 1:</strong> mean tracking error" in index
    assert "Optimised vs equal lengths, 2 links:</strong>" in index
    assert "than a uniform tail of the same length and mass" in index
    assert index.count("class='headline'") == len(runs)


# ---------------------------------------------------------------- in a real browser
@pytest.fixture(scope="module")
def browser():
    why = _browser.missing()
    if why:
        if _browser.may_skip():
            pytest.skip(f"TAILMORPH_SKIP_BROWSER=1: {why}")
        pytest.fail(f"headless Chromium is needed for this test: {why} (set TAILMORPH_SKIP_BROWSER=1 to skip locally)")
    with _browser.chromium() as driver:
        yield driver


def test_the_checker_catches_broken_images_clipped_tables_and_tracebacks(browser, tmp_path):
    wide = "<table><tr>" + "".join(f"<td>column_{i}_with_a_long_name</td>" for i in range(60)) + "</tr></table>"
    page = tmp_path / "bad.html"
    page.write_text(f"<html><body><img src='missing.png'><div style='overflow:hidden;width:300px'>{wide}</div>"
                    f"{wide}<div style='overflow-x:auto;max-width:400px'>{wide}</div>"
                    "<pre>Traceback (most recent call last):\n  ValueError: no</pre></body></html>")
    found = _browser.check_page(browser, page, tmp_path / "bad.png")
    assert len(found["broken_images"]) == 1
    assert len(found["clipped"]) == 2, found["clipped"]  # the cut one and the one past the page; the scroll box is fine
    assert any("cut by div" in c for c in found["clipped"]) and any("runs past the page" in c for c in found["clipped"])
    assert found["errors"] and found["page_overflow"] > 0


def test_every_page_loads_cleanly_in_chromium(executed, browser, tmp_path):
    out, runs = executed
    # Under the test's temporary folder (pytest keeps the last three runs'), or TAILMORPH_SCREENSHOTS if set.
    shots = Path(os.environ.get("TAILMORPH_SCREENSHOTS") or tmp_path / "screenshots")
    shots.mkdir(parents=True, exist_ok=True)
    problems = {}
    for page in [out / "index.html", *(r.html for r in runs)]:
        png = shots / f"{page.stem}.png"
        found = _browser.check_page(browser, page, png)
        print(f"screenshot: {png} ({found['height']} px high, {len(found['images'])} images)")
        assert png.stat().st_size > 10_000, png
        bad = {k: found[k] for k in ("broken_images", "clipped", "errors") if found[k]}
        if found["page_overflow"] > 0:
            bad["page_overflow"] = f"the page is {found['page_overflow']} px wider than the window"
        if page.name != "index.html" and not found["images"]:
            bad["images"] = "no figure on the page"
        if "Traceback" in found["text"]:
            bad["text"] = "a traceback is shown"
        if bad:
            problems[page.name] = bad
    assert not problems, problems
