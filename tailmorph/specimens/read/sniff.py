"""Tell what a file holds before reading it: a workbook, text, or something else (said in plain words).

:func:`identify` looks at the bytes, never at the name alone, so that an image,
an empty file, a renamed CSV or an encrypted workbook gets a sentence that says
what the file is and what to do, instead of a parser's exception.
"""

from __future__ import annotations

import zipfile
from dataclasses import dataclass
from pathlib import Path

#: Signature of OLE2 compound files: legacy ``.xls``, and password-protected (encrypted) ``.xlsx``.
OLE_MAGIC = b"\xd0\xcf\x11\xe0\xa1\xb1\x1a\xe1"
#: Stream name present in encrypted Office files (UTF-16-LE inside the compound file).
ENCRYPTED_STREAM = "EncryptedPackage".encode("utf-16-le")
#: Leading bytes of formats that are not spreadsheets -> what to call them.
SIGNATURES: tuple[tuple[bytes, str], ...] = (
    (b"\x89PNG\r\n\x1a\n", "a PNG image"),
    (b"\xff\xd8\xff", "a JPEG image"),
    (b"GIF87a", "a GIF image"),
    (b"GIF89a", "a GIF image"),
    (b"II*\x00", "a TIFF image"),
    (b"MM\x00*", "a TIFF image"),
    (b"%PDF", "a PDF document"),
    (b"\x1f\x8b", "a gzip archive"),
    (b"7z\xbc\xaf\x27\x1c", "a 7-Zip archive"),
    (b"Rar!", "a RAR archive"),
    (b"{\\rtf", "an RTF (word-processor) document"),
)
#: Byte-order marks of UTF-16 text (what Excel's "Unicode Text" export writes).
UTF16_BOMS = (b"\xff\xfe", b"\xfe\xff")
#: How much of a file is looked at to recognise text.
HEAD_BYTES = 8192


@dataclass(frozen=True)
class FileKind:
    """What a file holds.

    Attributes
    ----------
    kind : {"xlsx", "text", "problem"}
        A workbook to read with openpyxl, text to read as CSV, or neither.
    message : str or None
        For ``"problem"``: what the file is and what to do, in plain words.
    encoding : str or None
        For ``"text"``: ``"utf-16"`` (byte-order mark seen) or ``None`` (decided while reading).
    """

    kind: str
    message: str | None = None
    encoding: str | None = None


def _problem(message: str) -> FileKind:
    return FileKind("problem", message)


def _zip_kind(path: Path) -> FileKind:
    try:
        with zipfile.ZipFile(path) as z:
            names = z.namelist()
            mimetype = z.read("mimetype").decode("ascii", "replace") if "mimetype" in names else ""
    except (zipfile.BadZipFile, OSError, EOFError, ValueError):
        return _problem("the file starts like an .xlsx workbook (a zip archive) but is damaged or incomplete: "
                        "was a download or copy interrupted? Open it in Excel and save it again")
    if "xl/workbook.xml" in names:
        return FileKind("xlsx")
    if "opendocument.spreadsheet" in mimetype:
        return _problem("this is an OpenDocument spreadsheet (.ods), not an .xlsx workbook; save it as .xlsx or .csv "
                        "(LibreOffice: File > Save As)")
    if any(n.startswith("word/") for n in names):
        return _problem("this is a Word document (.docx), not a spreadsheet; copy the table into a spreadsheet and "
                        "save it as .xlsx or .csv")
    if any(n.startswith("ppt/") for n in names):
        return _problem("this is a PowerPoint file (.pptx), not a spreadsheet")
    inside = [n for n in names if n.lower().endswith((".xlsx", ".csv"))]
    hint = f" (it contains {', '.join(inside[:3])}: unzip it and give that file)" if inside else ""
    return _problem(f"this is a zip archive, not an Excel workbook{hint}")


def _looks_utf16_without_bom(head: bytes) -> bool:
    """Mostly-ASCII UTF-16 text: NUL in (nearly) every other byte."""
    sample = head[:400]
    if len(sample) < 8:
        return False
    even, odd = sample[0::2], sample[1::2]
    return max(even.count(0) / len(even), odd.count(0) / len(odd)) > 0.7


def _first_line(head: bytes) -> str:
    line = head.split(b"\n", 1)[0][:60].decode("utf-8", "replace").strip()
    return line


def identify(path: Path) -> FileKind:
    """What ``path`` holds (see :class:`FileKind`). The file must exist and be readable."""
    size = path.stat().st_size
    if size == 0:
        return _problem("the file is empty (0 bytes): there is nothing to read. Was it saved? Save the spreadsheet "
                        "again as .xlsx or .csv")
    with path.open("rb") as fh:
        head = fh.read(HEAD_BYTES)
    if head.startswith(OLE_MAGIC):
        if ENCRYPTED_STREAM in path.read_bytes():
            return _problem("the workbook is password-protected (encrypted); open it in Excel, remove the password "
                            "(File > Info > Protect Workbook) and save it again as .xlsx")
        return _problem("this is a legacy Excel 97-2003 (.xls) file; save it as .xlsx (or .csv) and try again")
    for magic, what in SIGNATURES:
        if head.startswith(magic):
            return _problem(f"this is {what}, not a spreadsheet; give the .xlsx workbook or .csv file that holds "
                            "the measurements")
    if head.startswith(b"PK\x03\x04") or head.startswith(b"PK\x05\x06"):
        return _zip_kind(path)
    if head.startswith(UTF16_BOMS):
        return FileKind("text", encoding="utf-16")
    if b"\x00" in head:
        if _looks_utf16_without_bom(head):
            return _problem("the file looks like UTF-16 text without a byte-order mark, which cannot be read "
                            "reliably; save it as \"CSV UTF-8\" (Excel: File > Save As)")
        return _problem("the file holds binary data, not a spreadsheet or text (is it a different kind of file "
                        "renamed?); give the .xlsx workbook or .csv file that holds the measurements")
    text = head.lstrip().lower()
    if text.startswith((b"<!doctype html", b"<html")):
        return _problem("this is a web page (HTML), not a spreadsheet (some database exports write HTML under an "
                        ".xls name); open it in Excel and save it as .xlsx")
    if text.startswith(b"<?xml") and b"urn:schemas-microsoft-com:office:spreadsheet" in head:
        return _problem("this is an Excel 2003 XML spreadsheet; open it in Excel and save it as .xlsx")
    return FileKind("text")


def text_named_as_workbook(path: Path) -> str:
    """The message for a text file with an ``.xlsx`` name."""
    with path.open("rb") as fh:
        line = _first_line(fh.read(HEAD_BYTES))
    return (f"the file is named {path.name} but holds plain text, not an Excel workbook (its first line is "
            f"{line!r}); if it is comma-, semicolon- or tab-separated, rename it to .csv")
