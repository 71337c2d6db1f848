"""Read a user's text file (CSV, TOML) or refuse it in plain words: the one reader of every such file.

:func:`read_user_text` returns the file's text, or raises :class:`TextFileError`
(a ``ValueError``) whose message starts with the path and says what is wrong:

* not there, or a folder;
* **empty** (no bytes, or only blanks);
* **binary**: a known kind recognised by its first bytes (PNG, JPEG, GIF, PDF,
  an Excel/zip file, a legacy Excel/Word file, SQLite), or any file holding NUL bytes;
* **wrong encoding**: UTF-16 (Excel's "Unicode text"), or bytes that are not
  UTF-8, located by line and column (usually Latin-1/Windows-1252 from an old
  spreadsheet export). A UTF-8 byte-order mark (Excel's "CSV UTF-8") is accepted
  and dropped.

Each reader adds what it expected (``expected="a CSV with columns t, roll, pitch, yaw"``),
so the message also says what to give instead. This module depends on nothing.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["TextFileError", "read_user_text"]

#: First bytes of the binary kinds users give by mistake → how the message names them.
SIGNATURES = (
    (b"\x89PNG\r\n\x1a\n", "a PNG image"),
    (b"\xff\xd8\xff", "a JPEG image"),
    (b"GIF8", "a GIF image"),
    (b"%PDF", "a PDF document"),
    (b"PK\x03\x04", "a zip archive (an Excel .xlsx workbook is one)"),
    (b"\xd0\xcf\x11\xe0", "a legacy Office file (.xls/.doc)"),
    (b"SQLite format 3\x00", "an SQLite database (a results store?)"),
)
UTF16_BOMS = (b"\xff\xfe", b"\xfe\xff")


class TextFileError(ValueError):
    """A file that cannot be read as UTF-8 text; the message starts with the path and says why."""


def _position(data: bytes, offset: int) -> tuple[int, int]:
    """1-based (line, column) of byte ``offset`` in ``data`` (columns in bytes)."""
    line = data.count(b"\n", 0, offset) + 1
    return line, offset - (data.rfind(b"\n", 0, offset) + 1) + 1


def read_user_text(path: str | Path, what: str = "file", expected: str = "") -> str:
    """The text of ``path`` (UTF-8, an optional byte-order mark dropped), or :class:`TextFileError`.

    ``what`` names the file in the message ("targets CSV", "settings file"); ``expected``
    says what the reader needs ("a CSV with columns t, roll, pitch, yaw") and ends each message.
    """
    path = Path(path)
    need = f"; {what} must be {expected}" if expected else ""
    if not path.exists():
        raise TextFileError(f"{path}: no such file")
    if path.is_dir():
        raise TextFileError(f"{path}: is a folder, not a file{need}")
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise TextFileError(f"{path}: cannot be read ({exc.strerror or exc})") from exc
    if not data.strip():
        raise TextFileError(f"{path}: the file is empty{need}")
    for magic, kind in SIGNATURES:
        if data.startswith(magic):
            raise TextFileError(f"{path}: not a text file: it is {kind}{need}")
    if data.startswith(UTF16_BOMS):
        raise TextFileError(f"{path}: UTF-16 text (Excel's \"Unicode text\"); save it as UTF-8 (Excel: \"CSV UTF-8\"){need}")
    if b"\x00" in data:
        line, col = _position(data, data.index(b"\x00"))
        raise TextFileError(f"{path}: not a text file: binary data (a NUL byte at line {line}, column {col}){need}")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line, col = _position(data, exc.start)
        raise TextFileError(
            f"{path}: line {line}, column {col}: byte 0x{data[exc.start]:02x} is not UTF-8 text (the file is probably "
            f"Latin-1/Windows-1252, e.g. from an old spreadsheet export); save it as UTF-8{need}"
        ) from None
    return text.removeprefix("\ufeff")
