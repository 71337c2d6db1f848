"""Files that are not what their name says: each gives one located, plain-words error (or reads correctly), never a traceback.

One test per case (issue 26 item 2, the spreadsheet reader): a PNG, an empty file,
a text file named .xlsx, UTF-16 CSV files (with and without a byte-order mark), a
Latin-1 CSV, a password-protected workbook, and other look-alikes (an .ods or a
damaged .xlsx, an HTML page, a workbook named .csv). Before this change a PNG or an
empty file said "BadZipFile: File is not a zip file".
"""

from __future__ import annotations

import re
import struct
import warnings
import zipfile
import zlib
from pathlib import Path

import pytest
from test_specimens_support import long_rows, write_xlsx
from typer.testing import CliRunner

from tailmorph.cli import app
from tailmorph.specimens import SpecimenError, SpecimenWarning, check_specimens, lengths_of, load_specimens

runner = CliRunner()
#: A real workbook encrypted by msoffcrypto-tool 6.1 with the password "tailmorph" (Agile encryption, as
#: Excel writes it): one sheet 'long', specimen A, Ca1..Ca3 = 5, 6, 7 mm.
ENCRYPTED = Path(__file__).parent / "data" / "specimens_password_protected.xlsx"
TEXT = "specimen,species,vertebra,length_mm\nMüller 1,Genus ä,1,5.0\nMüller 1,Genus ä,2,6.0\nMüller 1,Genus ä,3,7.5\n"


def png_bytes() -> bytes:
    """A valid 1x1 greyscale PNG."""
    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 1, 1, 8, 0, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(b"\x00\x00")) + chunk(b"IEND", b""))


def refused(path: Path, words: str) -> None:
    """One whole-file error naming the file and saying ``words``; the same from load_specimens and the CLI."""
    report = check_specimens(path)
    assert not report.ok and len(report.errors) == 1, report.format()
    e = report.errors[0]
    assert words in e.message, e.message
    assert e.file == str(path) and e.sheet is None and e.row is None
    assert "Error" not in e.message and "zip file" not in e.message  # plain words, not an exception's name
    with pytest.raises(SpecimenError, match=re.escape(words)):
        load_specimens(path)
    res = runner.invoke(app, ["specimens", "check", str(path)])
    assert res.exit_code == 1 and words in res.output and "Traceback" not in res.output


@pytest.mark.parametrize("name", ["tails.xlsx", "tails.csv"])
def test_a_png_is_named_as_an_image(tmp_path, name):
    path = tmp_path / name
    path.write_bytes(png_bytes())
    refused(path, "this is a PNG image, not a spreadsheet")


@pytest.mark.parametrize("name", ["tails.xlsx", "tails.csv"])
def test_an_empty_file_says_it_is_empty(tmp_path, name):
    path = tmp_path / name
    path.write_bytes(b"")
    refused(path, "the file is empty (0 bytes)")


def test_a_text_file_named_xlsx_is_told_to_be_renamed(tmp_path):
    path = tmp_path / "tails.xlsx"
    path.write_text(TEXT, encoding="utf-8")
    refused(path, "holds plain text, not an Excel workbook")
    assert "rename it to .csv" in check_specimens(path).errors[0].message
    assert "'specimen,species,vertebra,length_mm'" in check_specimens(path).errors[0].message


def test_a_utf16_csv_with_a_byte_order_mark_is_read_correctly(tmp_path):
    # Excel's "Unicode Text" export: UTF-16 with a byte-order mark (here comma-separated).
    path = tmp_path / "tails.csv"
    path.write_bytes(TEXT.encode("utf-16"))
    with warnings.catch_warnings():
        warnings.simplefilter("error", SpecimenWarning)  # no encoding warning either
        df = load_specimens(path, allow_implausible=False)
    assert lengths_of(df, "Müller 1").tolist() == [5.0, 6.0, 7.5] and df["species"].iloc[0] == "Genus ä"


def test_a_utf16_csv_without_a_byte_order_mark_is_refused_in_plain_words(tmp_path):
    path = tmp_path / "tails.csv"
    path.write_bytes(TEXT.encode("utf-16-le"))
    refused(path, "looks like UTF-16 text without a byte-order mark")


def test_a_latin1_csv_is_read_with_a_warning_at_the_first_non_utf8_row(tmp_path):
    path = tmp_path / "tails.csv"
    path.write_bytes(TEXT.encode("latin-1"))
    report = check_specimens(path)
    assert report.ok, report.format()
    w = [w for w in report.warnings if "not UTF-8" in w.message]
    assert len(w) == 1 and (w[0].sheet, w[0].row) == ("tails.csv", 2) and "0xFC" in w[0].message
    assert "'Müller 1,Genus ä,1,5.0'" in w[0].message  # what was read there, so the user can check it
    with pytest.warns(SpecimenWarning, match="not UTF-8"):
        df = load_specimens(path)
    assert lengths_of(df, "Müller 1").tolist() == [5.0, 6.0, 7.5]  # Windows-1252 decodes Latin-1 letters


def test_a_password_protected_workbook_says_how_to_remove_the_password():
    assert ENCRYPTED.read_bytes()[:8] == b"\xd0\xcf\x11\xe0\xa1\xb1\x1a\xe1"  # a real encrypted file, not a stand-in
    refused(ENCRYPTED, "the workbook is password-protected (encrypted)")
    assert "remove the password" in check_specimens(ENCRYPTED).errors[0].message


def test_an_ods_a_damaged_xlsx_and_an_html_page_are_named(tmp_path):
    ods = tmp_path / "tails.xlsx"
    with zipfile.ZipFile(ods, "w") as z:
        z.writestr("mimetype", "application/vnd.oasis.opendocument.spreadsheet")
        z.writestr("content.xml", "<office:document-content/>")
    refused(ods, "this is an OpenDocument spreadsheet (.ods)")
    good = write_xlsx(tmp_path / "good.xlsx", {"s": long_rows({"A": ("Genus a", "IM", [5.0, 6.0, 7.0])})})
    damaged = tmp_path / "damaged.xlsx"
    damaged.write_bytes(good.read_bytes()[:2000])  # an interrupted copy
    refused(damaged, "is damaged or incomplete")
    page = tmp_path / "export.xlsx"
    page.write_text("<!DOCTYPE html><html><body><table><tr><td>A</td></tr></table></body></html>")
    refused(page, "this is a web page (HTML)")


def test_a_workbook_named_csv_is_told_to_be_renamed(tmp_path):
    good = write_xlsx(tmp_path / "good.xlsx", {"s": long_rows({"A": ("Genus a", "IM", [5.0, 6.0, 7.0])})})
    path = tmp_path / "tails.csv"
    path.write_bytes(good.read_bytes())
    refused(path, "is an Excel workbook (.xlsx), not text; rename it to .xlsx")
