"""Write the README's long-chain table: optimised against equal lengths per number of vertebrae, from stores.

    python tools/vertebrae_table.py                       # from the shipped snapshots (STORES); rewrites README.md
    python tools/vertebrae_table.py --check               # exit 1 when README.md's block is not the generated one
    tailmorph long-chains --store S.sqlite …              # the same table of other stores, printed (the package's)

The block between :data:`BEGIN` and :data:`END` is replaced whole, from the stores
alone (:func:`tailmorph.reports.long_chain_table.long_chain_table`, the table of
``tailmorph long-chains``); ``tests/test_long_chains.py`` fails
while the README's block differs from the one generated from :data:`STORES`.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from readme_findings import block, rewrite  # noqa: E402  (the marker-block helpers, one home)

REPO = Path(__file__).resolve().parents[1]
README = REPO / "README.md"
BEGIN = "<!-- vertebrae:begin (tools/vertebrae_table.py replaces this block from the stores it names) -->"
END = "<!-- vertebrae:end -->"
#: The shipped store snapshots the README's table is made from (paths relative to the repository).
STORES = (
    "benchmarks/runs/2026-12-24/vertebrae10_rows.sqlite.xz",
    "benchmarks/runs/2026-12-24/vertebrae20_30_results.sqlite.xz",
    "benchmarks/runs/2026-12-24/vertebrae30_results.sqlite.xz",
)


def generate(stores=STORES) -> str:
    """The markdown block of ``stores`` (paths relative to the repository), named as given."""
    from tailmorph.reports.long_chain_table import long_chain_table

    return long_chain_table([Path(name) if Path(name).is_absolute() else REPO / name for name in stores], names=list(stores))


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--readme", type=Path, default=README, help=f"file to rewrite (default {README})")
    p.add_argument("--check", action="store_true", help="change nothing; exit 1 when the block differs")
    a = p.parse_args(argv)
    text = a.readme.read_text(encoding="utf-8")
    new = generate()
    if a.check:
        same = block(text, str(a.readme), BEGIN, END) == new
        print(f"{a.readme}: long-chain block {'is current' if same else 'differs from the generated one'}")
        return 0 if same else 1
    a.readme.write_text(rewrite(text, new, str(a.readme), BEGIN, END), encoding="utf-8")
    print(f"wrote the long-chain block of {a.readme}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
