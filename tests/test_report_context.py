"""The rules a report page states: which specimen files are REAL, which stores are a smoke test, how the kernel talks."""

from __future__ import annotations

import dataclasses
import os
import warnings

import openpyxl
import pytest

from tailmorph.campaign import load_spec
from tailmorph.reports.context import (MIN_FINDING_TARGETS, REAL, SMOKE_TITLE, SYNTHETIC, USER_DATA, kind_banner,
                                       smoke_banner, smoke_test_reasons, specimen_kind)
from tailmorph.reports.headlines import prediction_headline
from tailmorph.reports.runner import kernel_config, specimen_banner
from tailmorph.specimens import load_specimens
from tailmorph.specimens.examples import example_path
from tailmorph.targets import default_targets
from tailmorph.trajopt.problem import Grid


def _real_frame():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load_specimens(example_path("real"))


def _workbook(path, readme_rows=None, with_source=True):
    """The REAL example's measurements in a new workbook: optional README rows, optional source column."""
    df = _real_frame()
    wb = openpyxl.Workbook()
    ws = wb.active
    if readme_rows is not None:
        ws.title = "README"
        for r in readme_rows:
            ws.append(r)
        ws = wb.create_sheet("data")
    else:
        ws.title = "data"
    cols = ["specimen", "species", "group", "vertebra", "length_mm"] + (["source"] if with_source else [])
    ws.append(cols)
    for row in df[cols].itertuples(index=False):
        ws.append(list(row))
    wb.save(path)
    return path


# ---------------------------------------------------------------- REAL only where the file documents it
def test_shipped_examples_keep_their_kind():
    assert specimen_kind(example_path("real")) == REAL
    assert specimen_kind(example_path("synthetic")) == SYNTHETIC


def test_measurements_without_a_readme_are_user_data(tmp_path):
    # The same published numbers, with their source column, but no README sheet: not documented here.
    assert specimen_kind(_workbook(tmp_path / "no_readme.xlsx")) == USER_DATA
    csv = tmp_path / "mine.csv"
    _real_frame()[["specimen", "species", "group", "vertebra", "length_mm", "source"]].to_csv(csv, index=False)
    assert specimen_kind(csv) == USER_DATA  # a CSV file has no README sheet


def test_a_readme_without_any_source_is_user_data(tmp_path):
    path = _workbook(tmp_path / "readme_no_source.xlsx", [["Caudal vertebrae of four dolphins"], ["Units", "mm"]],
                     with_source=False)
    assert specimen_kind(path) == USER_DATA


def test_a_readme_with_a_source_row_or_a_source_column_is_real(tmp_path):
    by_row = _workbook(tmp_path / "row.xlsx", [["My tails"], ["Source", "Museum collection, measured by A. B."]],
                       with_source=False)
    assert specimen_kind(by_row) == REAL
    by_column = _workbook(tmp_path / "column.xlsx", [["Caudal vertebrae of four dolphins"]], with_source=True)
    assert specimen_kind(by_column) == REAL
    empty_source = _workbook(tmp_path / "empty.xlsx", [["My tails"], ["Source"]], with_source=False)
    assert specimen_kind(empty_source) == USER_DATA


def test_unreadable_file_is_user_data_not_an_error(tmp_path):
    bad = tmp_path / "broken.xlsx"
    bad.write_bytes(b"not a workbook")
    assert specimen_kind(bad) == USER_DATA


def test_banners_say_what_each_kind_means(tmp_path):
    user = kind_banner(USER_DATA, "mine.csv", 3, 60)
    assert "USER DATA (source not stated in the file)" in user and "REAL" in user and "README" in user
    assert "REAL DATA (measured)" in kind_banner(REAL, "x.xlsx", 1, 20, "Smith 2020")
    assert "SYNTHETIC DATA" in kind_banner(SYNTHETIC, "s.xlsx")
    note = specimen_banner([_workbook(tmp_path / "plain.xlsx"), example_path("real")])
    assert "plain.xlsx: USER DATA" in note and "measured specimens" in note


# ---------------------------------------------------------------- SMOKE TEST — not findings
def test_study_scale_stores_are_not_smoke_tests():
    assert smoke_test_reasons(load_spec("study")) == []
    spec = load_spec("study")
    ten = dataclasses.replace(spec, name="mine", targets=tuple(default_targets(range(MIN_FINDING_TARGETS))))
    assert smoke_test_reasons(ten) == []
    assert smoke_banner([]) == ""


def test_test_presets_coarse_grids_few_targets_and_loose_acceptance_are_smoke_tests():
    tiny = smoke_test_reasons(load_spec("tiny"))
    assert any("'tiny'" in r for r in tiny) and any("0.02 s" in r for r in tiny)
    assert any("2 target(s)" in r for r in tiny) and any("acceptance loosened" in r for r in tiny)
    quick = smoke_test_reasons(load_spec("quick"))
    assert any("'quick'" in r for r in quick) and any("3 target(s)" in r for r in quick)
    assert not any("time step" in r for r in quick)  # quick runs on the study's grid
    spec = load_spec("study")
    coarse = dataclasses.replace(spec, name="mine", grid=Grid(dt=0.005, duration=0.5))
    assert smoke_test_reasons(coarse) == ["time step 0.005 s is coarser than the study's 0.004 s"]
    nine = dataclasses.replace(spec, name="mine", targets=tuple(default_targets(range(MIN_FINDING_TARGETS - 1))))
    assert smoke_test_reasons(nine) == [f"{MIN_FINDING_TARGETS - 1} target(s), fewer than {MIN_FINDING_TARGETS} (the study uses 100)"]
    assert SMOKE_TITLE in smoke_banner(tiny)


def test_prediction_headline_in_words_with_a_caution_under_ten_pairs():
    doc = {"predictions": [dict(specimen="A", n_links=3, improvement_pct_mean=4.26, pairs=3),
                           dict(specimen="B", n_links=3, improvement_pct_mean=-2.0, pairs=12)]}
    text = prediction_headline(doc)
    assert "**A** (3 links): its tail tracks the targets 4.3 % better than a uniform tail" in text
    assert "only 3 paired targets (fewer than 10): a caution, not a finding" in text
    assert "**B** (3 links): its tail tracks the targets 2.0 % worse" in text and text.count("caution") == 1


# ---------------------------------------------------------------- the kernel's transport
@pytest.mark.skipif(os.name != "posix", reason="IPC transport is POSIX only")
def test_kernel_uses_private_ipc_sockets():
    with kernel_config() as config:
        km = config["KernelManager"]
        folder = os.path.dirname(km["ip"])
        assert km["transport"] == "ipc" and os.path.isabs(km["ip"]) and os.path.isdir(folder)
        assert oct(os.stat(folder).st_mode & 0o777) == "0o700"
    assert not os.path.exists(folder)


def test_kernel_says_nothing_on_the_terminal(tmp_path, capfd):
    # ipykernel logs to the stderr it inherits: the TCP warning at start, and "KeyboardInterrupt caught in
    # kernel" (ERROR) when jupyter_client's interrupt-before-shutdown lands in a handler. Neither reaches us.
    import nbformat
    import papermill as pm

    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    nb.cells = [nbformat.v4.new_code_cell("from ipykernel.kernelapp import IPKernelApp\n"
                                          "IPKernelApp.instance().log.error('an ERROR of the kernel log')\nprint('cell output')")]
    src, dst = tmp_path / "t.ipynb", tmp_path / "o.ipynb"
    nbformat.write(nb, str(src))
    with kernel_config() as config:
        pm.execute_notebook(str(src), str(dst), kernel_name="python3", progress_bar=False, cwd=str(tmp_path), config=config)
    printed = capfd.readouterr()
    assert "IPKernelApp" not in printed.err + printed.out and "without encryption" not in printed.err + printed.out
    assert "cell output" in dst.read_text()  # the cell's own output stays in the notebook
    assert sorted(p.name for p in tmp_path.iterdir()) == ["o.ipynb", "t.ipynb"]  # no socket file in the working folder
