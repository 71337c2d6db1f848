"""Every text file a command reads refuses binary, empty, wrong-type and wrong-encoding input in plain words.

One test per reader, through its command (real files in tmp_path): the targets CSV
(``solve --targets-file``), a campaign spec (``campaign run SPEC``, ``report --preset``),
the settings file (``predict --settings-file``) and the body file (``predict --body-file``).
Each error names the file and the flag, says what is wrong (and where, for an encoding
error), and nothing is solved or written.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from tailmorph.cli import app
from tailmorph.targets import TargetError, load_targets_csv
from tailmorph.textfile import TextFileError, read_user_text

REPO = Path(__file__).resolve().parents[1]
SYNTHETIC = REPO / "data" / "specimens" / "synthetic_example_specimens.xlsx"
runner = CliRunner()


def _png(path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.imsave(path, np.zeros((4, 4)))


def _xlsx(path: Path) -> None:
    import pandas as pd

    pd.DataFrame({"t": [0.0, 0.5], "roll": [0.0, 1.0]}).to_excel(path, index=False)


def _make(kind: str, folder: Path, text: str) -> tuple[Path, str]:
    """A bad file of ``kind`` (its good content would be ``text``) and the words the error must contain."""
    if kind == "png":
        path = folder / "picture.png"
        _png(path)
        return path, "not a text file: it is a PNG image"
    if kind == "xlsx":
        path = folder / "book.xlsx"
        _xlsx(path)
        return path, "not a text file: it is a zip archive (an Excel .xlsx workbook is one)"
    if kind == "empty":
        path = folder / "empty.txt"
        path.write_bytes(b"")
        return path, "the file is empty"
    if kind == "blank":
        path = folder / "blank.txt"
        path.write_text("\n   \n\t\n")
        return path, "the file is empty"
    if kind == "folder":
        path = folder / "a_folder"
        path.mkdir()
        return path, "is a folder, not a file"
    if kind == "nul":
        path = folder / "nul.txt"
        path.write_bytes(b"abc\n\x00\x01\x02")
        return path, "binary data (a NUL byte at line 2, column 1)"
    if kind == "latin1":
        path = folder / "latin1.txt"
        path.write_bytes(("# é\n" + text).encode("latin-1"))
        return path, "line 1, column 3: byte 0xe9 is not UTF-8 text"
    if kind == "utf16":
        path = folder / "utf16.txt"
        path.write_text(text, encoding="utf-16")
        return path, "UTF-16 text"
    raise AssertionError(kind)


KINDS = ["png", "xlsx", "empty", "blank", "folder", "nul", "latin1", "utf16"]


def _flat(output: str) -> str:
    return re.sub(r"[\s│╭╮╰╯─]+", " ", output)


def _refused(res, path: Path, words: str, flag: str) -> None:
    flat = _flat(res.output)
    assert res.exit_code == 2, res.output
    assert res.exception is None or isinstance(res.exception, SystemExit), res.exception  # no traceback
    assert path.name in flat and words in flat and flag in flat, flat


# ---------------------------------------------------------------- the reader itself
def test_a_utf8_file_with_a_byte_order_mark_reads(tmp_path):
    path = tmp_path / "bom.csv"
    path.write_bytes("\ufeff# units: deg\nt,roll,pitch,yaw\n0,0,0,0\n0.25,10,5,2\n0.5,20,10,4\n".encode("utf-8"))
    assert read_user_text(path).startswith("# units: deg")
    target = load_targets_csv(path)  # the units line is found although the file starts with a BOM
    assert target.angles([0.5])[0] == pytest.approx(np.radians([20, 10, 4]))


def test_missing_file_and_what_it_should_be(tmp_path):
    with pytest.raises(TextFileError, match=r"nope\.toml: no such file"):
        read_user_text(tmp_path / "nope.toml")
    (tmp_path / "e.csv").write_text("")
    with pytest.raises(TextFileError, match="the file is empty; a targets file must be a CSV"):
        read_user_text(tmp_path / "e.csv", "a targets file", "a CSV")


# ---------------------------------------------------------------- targets CSV (solve --targets-file)
TARGET_CSV = "# units: deg\nt,roll,pitch,yaw\n0,0,0,0\n0.5,10,5,2\n"


@pytest.mark.parametrize("kind", KINDS)
def test_solve_targets_file_refuses_bad_files(tmp_path, kind):
    path, words = _make(kind, tmp_path, TARGET_CSV)
    res = runner.invoke(app, ["solve", "--links", "1", "--targets-file", str(path)])
    _refused(res, path, words, "--targets-file")
    assert "columns t, roll, pitch, yaw" in _flat(res.output)  # and says what to give instead


@pytest.mark.parametrize("text, words", [
    ("# units: deg\n# nothing else\n", "no header row (only comments or blank lines)"),
    ("t,roll,pitch,yaw\n", "0 row(s) of samples under the header; need at least two"),
    ("t;roll;pitch;yaw\n0;0;0;0\n0.5;1;1;1\n", "the columns look separated by semicolons: use commas"),
    ("t\troll\tpitch\tyaw\n0\t0\t0\t0\n0.5\t1\t1\t1\n", "the columns look separated by tabs: use commas"),
], ids=["comments-only", "header-only", "semicolons", "tabs"])
def test_targets_csv_of_the_wrong_shape_says_what_is_wrong(tmp_path, text, words):
    path = tmp_path / "turn.csv"
    path.write_text(text)
    with pytest.raises(TargetError) as err:
        load_targets_csv(path, units="deg")
    assert str(err.value).startswith(str(path)) and words in str(err.value)


# ---------------------------------------------------------------- campaign spec (campaign run SPEC, report --preset)
SPEC_TOML = '[configurations]\nuniform = [1]\n[targets]\nids = [0]\n'


@pytest.mark.parametrize("kind", KINDS)
def test_campaign_spec_refuses_bad_files(tmp_path, kind):
    path, words = _make(kind, tmp_path, SPEC_TOML)
    store = tmp_path / "s.sqlite"
    res = runner.invoke(app, ["campaign", "run", str(path), "--store", str(store), "--no-progress"])
    _refused(res, path, words, "SPEC")
    assert "a campaign spec must be a TOML text file" in _flat(res.output)
    assert not store.exists()


@pytest.mark.parametrize("kind", ["png", "empty", "latin1"])
def test_report_preset_file_refuses_bad_files(tmp_path, kind):
    path, words = _make(kind, tmp_path, SPEC_TOML)
    res = runner.invoke(app, ["report", "--preset", str(path), "--out", str(tmp_path / "out")])
    _refused(res, path, words, "--preset")
    assert not list((tmp_path / "out").glob("*.sqlite"))


def test_campaign_spec_with_only_comments_is_refused(tmp_path):
    path = tmp_path / "spec.toml"
    path.write_text("# a spec, one day\n")
    res = runner.invoke(app, ["campaign", "run", str(path), "--store", str(tmp_path / "s.sqlite")])
    _refused(res, path, "no tables or keys in it (only comments)", "SPEC")


# ---------------------------------------------------------------- settings file (predict --settings-file)
SETTINGS_TOML = '[solver]\nmu_strategy = "monotone"\n'
PREDICT = ["predict", str(SYNTHETIC), "--specimen", "SYN-001", "--links", "1", "--targets", "1", "--no-report"]


@pytest.mark.parametrize("kind", KINDS)
def test_predict_settings_file_refuses_bad_files(tmp_path, kind):
    path, words = _make(kind, tmp_path, SETTINGS_TOML)
    out = tmp_path / "out"
    res = runner.invoke(app, [*PREDICT, "--settings-file", str(path), "-o", str(out)])
    _refused(res, path, words, "--settings-file")
    assert "a settings file must be a TOML text file" in _flat(res.output)
    assert not out.exists()  # nothing solved, nothing written


def test_predict_settings_file_with_only_comments_is_refused(tmp_path):
    path = tmp_path / "settings.toml"
    path.write_text("# [solver]\n")
    res = runner.invoke(app, [*PREDICT, "--settings-file", str(path), "-o", str(tmp_path / "out")])
    _refused(res, path, "no settings in it (only comments)", "--settings-file")


# ---------------------------------------------------------------- body file (predict --body-file)
BODY_TOML = "torso_mass = 2.0\ntail_mass = 0.2\n"


@pytest.mark.parametrize("kind", KINDS)
def test_predict_body_file_refuses_bad_files(tmp_path, kind):
    path, words = _make(kind, tmp_path, BODY_TOML)
    out = tmp_path / "out"
    res = runner.invoke(app, [*PREDICT, "--body-file", str(path), "-o", str(out)])
    _refused(res, path, words, "--body-file")
    assert "a body file must be a TOML text file with torso_mass" in _flat(res.output)
    assert not out.exists()


@pytest.mark.parametrize("text, words", [
    ("# torso_mass = 2\n", "no body-plan fields in it (only comments)"),
    ("torso_mass = \n", "not valid TOML"),
    ("wings = 2\n", "unknown body-plan parameter(s): ['wings']"),
    ("tail_box = 3\n", "tail_box"),
], ids=["comments-only", "not-toml", "unknown-field", "wrong-type"])
def test_predict_body_file_content_errors_name_the_file(tmp_path, text, words):
    path = tmp_path / "body.toml"
    path.write_text(text)
    res = runner.invoke(app, [*PREDICT, "--body-file", str(path), "-o", str(tmp_path / "out")])
    _refused(res, path, words, "--body-file")
