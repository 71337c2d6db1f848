"""Defects of the kind "one fact, two rules" and "a reference the reader cannot open", each with the test that catches it.

* The SYNTHETIC banner of the report index follows the data (``source``), as the
  specimens report and ``tailmorph specimens`` do; a file's name says nothing.
* The report's default specimen files are package data: they resolve from any
  working directory, not only from the repository root.
* ``SkeletalDesign.to_dict`` is the record ``prediction.json`` holds of a design.
* Docstrings and notebooks point to the repository's own documents
  (``docs/model.md`` sections, the README), never to "MODEL_SPEC" or an issue
  number, and every ``docs/model.md §N`` they cite exists.
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest

import tailmorph
from tailmorph.predict.design import skeletal_design
from tailmorph.predict.run import design_record
from tailmorph.reports.runner import specimen_banner
from tailmorph.specimens import file_is_synthetic, is_synthetic, load_specimens, synthetic_sources
from tailmorph.specimens.examples import example_path, example_paths

REPO = Path(__file__).resolve().parents[1]
PACKAGE = Path(tailmorph.__file__).resolve().parent


# ---------------------------------------------------------------- synthetic: one rule, one home
def test_banner_follows_the_data_not_the_file_name(tmp_path):
    # REAL measurements in a file whose name says "synthetic", SYNTHETIC ones in a plain name.
    real = shutil.copy(example_path("real"), tmp_path / "synthetic_looking_name.xlsx")
    generated = shutil.copy(example_path("synthetic"), tmp_path / "tails.xlsx")
    assert not file_is_synthetic(real) and file_is_synthetic(generated)
    assert specimen_banner([real]) is None
    banner = specimen_banner([real, generated])
    assert banner.startswith("The specimen data in tails.xlsx are SYNTHETIC")
    assert "synthetic_looking_name.xlsx: measured specimens" in banner


def test_the_report_and_the_specimen_tools_apply_the_same_rule():
    for path in example_paths():
        df = load_specimens(path)
        assert file_is_synthetic(path) == is_synthetic(df) == bool(synthetic_sources(df)) == df.attrs["synthetic"]
        assert (specimen_banner([path]) is not None) == is_synthetic(df)


# ---------------------------------------------------------------- default specimens: package data
def test_default_specimen_files_resolve_from_any_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # not the repository root
    paths = example_paths()
    assert len(paths) == 2
    for p in paths:
        assert p.is_absolute() and p.is_file(), p
        assert PACKAGE in p.resolve().parents, f"{p} is not package data"


# ---------------------------------------------------------------- SkeletalDesign.to_dict is used
def test_prediction_record_of_a_design_is_its_to_dict(tmp_path):
    sd = skeletal_design("X-1", [10.0, 20.0, 30.0, 40.0], links=2)
    rec = design_record(sd, tmp_path / "a.urdf", tmp_path / "b.urdf")
    assert {k: rec[k] for k in sd.to_dict()} == sd.to_dict()
    assert rec["n_links"] == 2 and rec["urdf"].endswith("a.urdf") and rec["uniform_urdf"].endswith("b.urdf")
    assert rec["vertebra_lengths_mm"] == [10.0, 20.0, 30.0, 40.0]


# ---------------------------------------------------------------- references a reader can open
SOURCES = sorted([*PACKAGE.rglob("*.py"), *(REPO / "tools").glob("*.py"), *(REPO / "notebooks").glob("*.ipynb"),
                  *PACKAGE.joinpath("notebooks").glob("*.ipynb")])
#: Files another part of the work still has to mend (named in its report); they fail loudly once mended.
PENDING: set[str] = set()
UNOPENABLE = re.compile(r"MODEL_SPEC|\bissues? #?\d+", re.IGNORECASE)
MODEL_SECTION = re.compile(r"docs/model\.md[\s\"'(,]*§\s*(\d+)")


def _rel(p: Path) -> str:
    return str(p.resolve().relative_to(REPO)) if REPO in p.resolve().parents else str(p)


@pytest.mark.parametrize("path", [pytest.param(p, id=_rel(p), marks=pytest.mark.xfail(strict=True, reason="pending"))
                                  if _rel(p) in PENDING else p for p in SOURCES])
def test_no_reference_a_reader_cannot_open(path):
    hits = [m.group(0) for m in UNOPENABLE.finditer(path.read_text(encoding="utf-8"))]
    assert not hits, f"{_rel(path)} cites {hits}; point to a docs/model.md section or the README instead"


def test_cited_model_sections_exist():
    sections = {int(m.group(1)) for m in re.finditer(r"^## (\d+)\.", (REPO / "docs" / "model.md").read_text(), re.M)}
    assert sections, "docs/model.md has no numbered sections"
    for path in SOURCES:
        for m in MODEL_SECTION.finditer(path.read_text(encoding="utf-8")):
            assert int(m.group(1)) in sections, f"{_rel(path)} cites docs/model.md §{m.group(1)}, which does not exist"
