"""Reference tables (tailmorph.reference), `tailmorph findings --reference`, and the README's generated Findings block.

Everything runs on a real ``tiny`` campaign store (real IPOPT, real SQLite, real parquet files in tmp_path).
"""

from __future__ import annotations

import fnmatch
import json
import tomllib
from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

from tailmorph.campaign import load, load_effort, load_lengths, run_campaign
from tailmorph.campaign.load import with_torso_drift
from tailmorph.campaign.spec import load_spec
from tailmorph.campaign.store import Store
from tailmorph.cli import app
from tailmorph.reference import (
    DEFAULT_NAME, IncompleteStoreError, ReferenceNotShipped, build, load_reference, main, reference_dir, study,
)
from tailmorph.stats.findings import findings_from_reference, findings_from_store

from _tools import load_tool

pytestmark = pytest.mark.slow  # a tiny campaign: scheduled first (tests/conftest.py)

REPO = Path(__file__).resolve().parents[1]


readme_tool = load_tool("readme_findings")


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    path = tmp_path_factory.mktemp("ref") / "tiny.sqlite"
    run_campaign(load_spec("tiny"), path, workers=1, progress=False)
    return path


def _shipped() -> bool:
    try:
        load_reference()
    except ReferenceNotShipped:
        return False
    return True


# ---------------------------------------------------------------- build + load
def test_build_and_load_round_trip_the_store_tables(tiny, tmp_path):
    paths = build(tiny, tmp_path, command="tailmorph campaign run tiny --store tiny.sqlite", machine="test machine")
    assert sorted(p.name for p in paths) == ["tiny.json", "tiny.md", "tiny.parquet"]
    ref = load_reference("tiny", tmp_path)
    expected = with_torso_drift(load(tiny), tiny)
    assert list(ref.results.columns) == list(load(tiny).columns)
    pd.testing.assert_frame_equal(ref.results, expected)
    pd.testing.assert_frame_equal(study("tiny", tmp_path), expected)
    pd.testing.assert_frame_equal(ref.effort, load_effort(tiny))
    pd.testing.assert_frame_equal(ref.lengths, load_lengths(tiny))
    meta = ref.meta
    with Store.open(tiny) as s:
        mix, spec = s.code_mix(), s.spec()
        wall = load(s)["wall_seconds"].sum()
    assert meta["complete"] and meta["tasks"] == "complete: 6 of 6 tasks" and meta["spec_hash"] == spec.hash
    assert meta["spec"] == spec.to_dict() and meta["command"].startswith("tailmorph campaign run tiny")
    assert meta["core_hours"] == pytest.approx(wall / 3600, abs=1e-3)
    assert 0 < meta["wall_hours"] <= meta["span_hours"] + 1e-3 and meta["machine"] == "test machine"
    assert [c["tasks"] for c in meta["code_mix"]] == [n for _, n in mix] == [6]
    assert set(ref.code["code_sources"]) == {mix[0][0]["sources"]}
    sheet = (tmp_path / "tiny.md").read_text()
    assert "complete: 6 of 6 tasks" in sheet and "core-hours" in sheet and mix[0][0]["sources"] in sheet


def test_findings_from_the_table_equal_the_findings_from_the_store(tiny, tmp_path):
    build(tiny, tmp_path)
    a, b = findings_from_store(tiny), findings_from_reference("tiny", tmp_path)
    for name, table in a.tables().items():
        pd.testing.assert_frame_equal(table, b.tables()[name], obj=name)
    pd.testing.assert_frame_equal(a.provenance, b.provenance)
    assert a.criterion == b.criterion and b.source.startswith("Reference table `tiny` (from `")
    assert b.provenance_lines() == [f"6 result(s), {int(load(tiny).success.sum())} kept: " + b.provenance_lines()[0].split(": ", 1)[1]]


def test_an_incomplete_store_is_refused_unless_allowed(tiny, tmp_path):
    partial = tmp_path / "partial.sqlite"
    spec = load_spec("tiny")
    with Store.open(tiny) as done, Store.create_or_open(partial, spec) as s:
        for task in spec.tasks()[:2]:
            assert s.write_result(done.record(task.config, task.target))
    with pytest.raises(IncompleteStoreError, match=r"partial\.sqlite: 4 of 6 tasks are still pending.*--allow-incomplete"):
        build(partial, tmp_path / "out")
    assert not (tmp_path / "out").exists()  # nothing written
    assert main(["build", "--store", str(partial), "--out", str(tmp_path / "out")]) == 2
    build(partial, tmp_path / "out", allow_incomplete=True)
    ref = load_reference("tiny", tmp_path / "out")
    assert ref.meta["tasks"] == "incomplete: 2 of 6 tasks" and not ref.meta["complete"] and len(ref.results) == 2
    assert "NOT the finished campaign" in findings_from_reference("tiny", tmp_path / "out").to_markdown()


def test_a_missing_or_altered_table_is_a_located_error(tiny, tmp_path):
    with pytest.raises(ReferenceNotShipped, match=rf"no reference table 'nope' .*{tmp_path.name} has no nope.parquet"):
        load_reference("nope", tmp_path)
    build(tiny, tmp_path)
    table = tmp_path / "tiny.parquet"
    table.write_bytes(table.read_bytes() + b"x")
    with pytest.raises(ValueError, match=r"tiny\.parquet: its SHA-256 is not the one tiny\.json records"):
        load_reference("tiny", tmp_path)


def test_findings_cli_reads_a_reference_table_and_says_when_none_is_shipped(tiny, tmp_path):
    build(tiny, tmp_path)
    md = tmp_path / "f.md"
    res = CliRunner().invoke(app, ["findings", "--reference-dir", str(tmp_path), "--reference-name", "tiny",
                                   "--markdown", str(md)])
    assert res.exit_code == 0, res.output
    assert "Reference table `tiny`" in res.output and "Code that solved these results" in res.output
    assert "Effect sizes with 95 % confidence intervals" in res.output
    assert md.read_text() == findings_from_reference("tiny", tmp_path).to_markdown() + "\n"
    both = CliRunner().invoke(app, ["findings", "--store", str(tiny), "--reference"])
    assert both.exit_code != 0 and "either --store or --reference" in both.output
    if not _shipped():
        res = CliRunner().invoke(app, ["findings", "--reference"])
        assert res.exit_code == 2 and f"no reference table '{DEFAULT_NAME}' is shipped" in res.output


# ---------------------------------------------------------------- package data
def test_the_package_data_globs_pick_up_every_file_build_writes(tiny, tmp_path):
    globs = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]["package-data"]["tailmorph"]
    names = [f"data/reference/{p.name}" for p in build(tiny, tmp_path)] + ["data/reference/README.md"]
    for name in names:
        assert any(fnmatch.fnmatch(name, g) for g in globs), f"{name} matches no package-data glob of pyproject.toml"
    assert (reference_dir() / "README.md").is_file()


def test_a_shipped_table_is_a_complete_campaign():
    for meta_path in sorted(reference_dir().glob("*.json")):
        meta = json.loads(meta_path.read_text())
        assert meta["complete"], f"{meta_path} was built from an incomplete store ({meta['tasks']}): do not ship it"
        load_reference(meta_path.stem)  # its table is there and is the one the metadata describes
    if not _shipped():
        with pytest.raises(ReferenceNotShipped, match="no reference table 'study100' is shipped"):
            study()


# ---------------------------------------------------------------- README: generated, not pasted
def test_readme_has_one_findings_block_inside_the_findings_section():
    text = (REPO / "README.md").read_text()
    start, end = text.index(readme_tool.BEGIN), text.index(readme_tool.END)
    section = text.index("\n## Findings")
    next_section = text.index("\n## ", section + 1)
    assert section < start < end < next_section
    readme_tool.block(text)  # exactly one pair, in order


def test_readme_findings_block_is_the_generated_one():
    if not _shipped():
        pytest.skip("no reference table is shipped yet: the README block is checked once study100 is built "
                    "(python -m tailmorph.reference build --store …; python tools/readme_findings.py)")
    text = (REPO / "README.md").read_text()
    assert readme_tool.block(text) == readme_tool.generate(), (
        "README.md's Findings block is not the generated one: run python tools/readme_findings.py")


def test_the_readme_tool_rewrites_only_its_block(tiny, tmp_path):
    readme = tmp_path / "README.md"
    original = (REPO / "README.md").read_text()
    readme.write_text(original)
    assert readme_tool.main(["--store", str(tiny), "--readme", str(readme), "--check"]) == 1
    assert readme_tool.main(["--store", str(tiny), "--readme", str(readme)]) == 0
    new = readme.read_text()
    generated = readme_tool.generate(store=tiny)
    assert readme_tool.block(new) == generated and "| lengths_mode | n_links |" in generated
    before, after = original.split(readme_tool.BEGIN)[0], original.split(readme_tool.END)[1]
    assert new.startswith(before + readme_tool.BEGIN) and new.endswith(readme_tool.END + after)
    assert readme_tool.main(["--store", str(tiny), "--readme", str(readme), "--check"]) == 0
    readme.write_text(original.replace(readme_tool.END, ""))
    with pytest.raises(ValueError, match=r"README\.md: expected the marker .* once, found it 0 times"):
        readme_tool.main(["--store", str(tiny), "--readme", str(readme), "--check"])


def test_a_store_from_before_provenance_builds_and_says_its_code_is_unrecorded(tmp_path):
    import shutil

    old = shutil.copy(REPO / "tests" / "data" / "store_f6e2f8f.sqlite", tmp_path / "old.sqlite")
    build(old, tmp_path, name="old")
    ref = load_reference("old", tmp_path)
    pd.testing.assert_frame_equal(ref.results, with_torso_drift(load(old), old))
    assert ref.code[["code_version", "code_sources"]].isna().all().all() and ref.meta["max_peak_memory_mb"] is None
    assert ref.meta["code_mix"] == [{"version": None, "commit": None, "sources": None, "tasks": 2}]
    assert "unrecorded (stored before provenance was recorded)" in (tmp_path / "old.md").read_text()
    lines = findings_from_store(old).provenance_lines()
    assert lines and all("unrecorded" in line for line in lines)
