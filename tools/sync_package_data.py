"""Copy the editable report notebooks and specimen files into the package (package data).

The editable sources stay where users and ``tools/make_notebooks.py`` expect
them; the installed package reads only the copies, through
:mod:`importlib.resources`:

=========================  ==================================
source (edit these)        packaged copy (generated)
=========================  ==================================
``notebooks/*.ipynb``      ``tailmorph/notebooks/*.ipynb``
``data/specimens/*.xlsx``  ``tailmorph/data/specimens/*.xlsx``
=========================  ==================================

Every file matching the pattern is copied (no list of names), and a packaged
copy whose source is gone is removed. ``make test`` and ``make demo`` run this
first; ``tests/test_packaging.py`` fails when the committed copies differ from
their sources.

Usage::

    python tools/sync_package_data.py          # copy what changed, print what it did
    python tools/sync_package_data.py --check  # change nothing; exit 1 if a copy is stale
"""

from __future__ import annotations

import argparse
import filecmp
import shutil
import sys
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

#: (source folder, glob, packaged folder), relative to the repository root.
PAIRS = (
    ("notebooks", "*.ipynb", "tailmorph/notebooks"),
    ("data/specimens", "*.xlsx", "tailmorph/data/specimens"),
)


@dataclass(frozen=True)
class Action:
    kind: str  # "copy" (new or changed) or "remove" (source gone)
    source: Path | None
    target: Path

    def __str__(self) -> str:
        if self.kind == "copy":
            return f"copy   {self.source} -> {self.target}"
        return f"remove {self.target} (no {self.target.name} in the source folder)"


def plan(root: Path = REPO, pairs=PAIRS) -> list[Action]:
    """What :func:`sync` would do; empty when every packaged copy equals its source."""
    root = Path(root)
    actions = []
    for src_rel, pattern, dst_rel in pairs:
        src_dir, dst_dir = root / src_rel, root / dst_rel
        if not src_dir.is_dir():
            raise FileNotFoundError(f"source folder {src_dir} does not exist")
        sources = {p.name: p for p in sorted(src_dir.glob(pattern)) if p.is_file()}
        if not sources:
            raise FileNotFoundError(f"no {pattern} files in {src_dir}")
        for name, src in sources.items():
            dst = dst_dir / name
            if not dst.is_file() or not filecmp.cmp(src, dst, shallow=False):
                actions.append(Action("copy", src, dst))
        if dst_dir.is_dir():
            for dst in sorted(dst_dir.glob(pattern)):
                if dst.name not in sources:
                    actions.append(Action("remove", None, dst))
    return actions


def sync(root: Path = REPO, pairs=PAIRS) -> list[Action]:
    """Bring every packaged copy up to date; return what was done."""
    actions = plan(root, pairs)
    for a in actions:
        if a.kind == "copy":
            a.target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(a.source, a.target)
        else:
            a.target.unlink()
    return actions


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description="Copy notebooks/ and data/specimens/ into the package.")
    p.add_argument("--check", action="store_true", help="change nothing; exit 1 if any packaged copy is stale")
    args = p.parse_args(argv)
    if args.check:
        stale = plan()
        for a in stale:
            print(f"stale: {a}")
        if stale:
            print("run: python tools/sync_package_data.py (then commit the packaged copies)")
        return 1 if stale else 0
    done = sync()
    for a in done:
        print(a)
    if done:
        print(f"{len(done)} packaged file(s) updated: commit them with their sources")
    return 0


if __name__ == "__main__":
    sys.exit(main())
