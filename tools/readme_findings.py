"""Write the README's Findings block: the ``tailmorph findings --markdown`` output, between two markers.

    python tools/readme_findings.py                          # from the shipped reference table; rewrites README.md
    python tools/readme_findings.py --check                  # exit 1 when README.md's block is not the generated one
    python tools/readme_findings.py --store S --readme R.md  # from a store, into another file

The block between :data:`BEGIN` and :data:`END` is replaced whole; nothing
outside it changes. ``tests/test_reference.py`` fails while the README's block
differs from the one generated from the shipped reference table.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
README = REPO / "README.md"
BEGIN = "<!-- findings:begin (tools/readme_findings.py replaces this block by `tailmorph findings --reference --markdown`) -->"
END = "<!-- findings:end -->"


def generate(store=None, reference_name: str | None = None, reference_dir=None) -> str:
    """The markdown ``tailmorph findings --markdown`` writes (without its final newline), from a store or a reference table."""
    from tailmorph.stats.findings import findings_from_reference, findings_from_store

    f = findings_from_store(store) if store is not None else findings_from_reference(reference_name, reference_dir)
    return f.to_markdown()


def _span(text: str, where: str, begin: str = BEGIN, end: str = END) -> tuple[int, int]:
    """Start and end offsets of the block between the markers (the markers' own lines excluded)."""
    for marker in (begin, end):
        count = text.count(marker)
        if count != 1:
            raise ValueError(f"{where}: expected the marker {marker!r} once, found it {count} times")
    start, stop = text.index(begin) + len(begin), text.index(end)
    if stop < start:
        raise ValueError(f"{where}: the end marker comes before the begin marker")
    return start, stop


def block(text: str, where: str = "README.md", begin: str = BEGIN, end: str = END) -> str:
    """The current block between the markers (``begin``, ``end``: the Findings block's unless given),
    without the newline after BEGIN and before END."""
    start, stop = _span(text, where, begin, end)
    return text[start:stop].removeprefix("\n").removesuffix("\n")


def rewrite(text: str, new_block: str, where: str = "README.md", begin: str = BEGIN, end: str = END) -> str:
    """``text`` with the block between the markers replaced by ``new_block``."""
    start, stop = _span(text, where, begin, end)
    return text[:start] + "\n" + new_block.strip("\n") + "\n" + text[stop:]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--store", type=Path, help="campaign store to read instead of the shipped reference table")
    p.add_argument("--reference-name", default=None, help="shipped reference table (default: study100)")
    p.add_argument("--reference-dir", type=Path, default=None, help="folder of the reference table (default: the package's)")
    p.add_argument("--readme", type=Path, default=README, help=f"file to rewrite (default {README})")
    p.add_argument("--check", action="store_true", help="change nothing; exit 1 when the block differs")
    a = p.parse_args(argv)
    text = a.readme.read_text(encoding="utf-8")
    new = generate(a.store, a.reference_name, a.reference_dir)
    if a.check:
        same = block(text, str(a.readme)) == new
        print(f"{a.readme}: Findings block {'is current' if same else 'differs from the generated one'}")
        return 0 if same else 1
    a.readme.write_text(rewrite(text, new, str(a.readme)), encoding="utf-8")
    print(f"wrote the Findings block of {a.readme}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
