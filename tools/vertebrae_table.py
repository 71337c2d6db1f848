"""Write the README's long-chain table: optimised against equal lengths per number of vertebrae, from stores.

    python tools/vertebrae_table.py                       # from the shipped snapshots (STORES); rewrites README.md
    python tools/vertebrae_table.py --check               # exit 1 when README.md's block is not the generated one
    python tools/vertebrae_table.py --store S.sqlite …    # other stores (.sqlite or .sqlite.xz), printed only

The block between :data:`BEGIN` and :data:`END` is replaced whole, from the stores
alone (:mod:`tailmorph.reports.long_chains`); ``tests/test_long_chains.py`` fails
while the README's block differs from the one generated from :data:`STORES`.
"""

from __future__ import annotations

import argparse
import lzma
import shutil
import sys
import tempfile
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
)


def _opened(path: Path, tmp: Path) -> Path:
    """A readable SQLite copy of ``path`` (decompressed when it ends in .xz; never the original file)."""
    out = tmp / path.name.removesuffix(".xz")
    if path.suffix == ".xz":
        with lzma.open(path) as src, open(out, "wb") as dst:
            shutil.copyfileobj(src, dst)
    else:
        shutil.copyfile(path, out)
    return out


def _chain(chain) -> str:
    """A store's joint-space basis (its spec's ``ChainModel``) in words."""
    if chain.basis == "identity":
        return "full model"
    return f"{chain.basis}, {chain.modes} modes per plane, {chain.actuation}"


def _not_kept(results, name: str) -> list[str]:
    """The long-chain tasks of a store that are not results: failed (with IPOPT's status), or pending in a
    configuration the store has started (a configuration it never ran is another store's)."""
    from tailmorph.reports.long_chains import LONG_CHAIN_LINKS

    out = []
    started = set(results.loc[results.status != "pending", "config"])
    rows = results[(results.n_links >= LONG_CHAIN_LINKS) & ~results.success.eq(True) & results.config.isin(started)]
    for r in rows.itertuples():
        if r.status == "pending":
            out.append(f"{r.config} target {r.target} pending")
        else:
            out.append(f"{r.config} target {r.target} failed: {r.status} after {r.iterations} iterations, "
                       f"{r.solve_seconds:.0f} s")
    return out


def generate(stores=STORES) -> str:
    """The markdown block: the per-(n, target) table, then one summary row per n with the store it came from."""
    from tailmorph.campaign import Store, load
    from tailmorph.reports.long_chains import AT_BOUND_TOL, by_n, optimised_vs_equal, signed_pct as _pct, to_markdown

    import pandas as pd

    if not stores:
        raise ValueError("no store named")
    tables, summary, not_kept = [], [], []
    with tempfile.TemporaryDirectory() as tmp:
        for name in stores:
            path = Path(name) if Path(name).is_absolute() else REPO / name
            db = _opened(path, Path(tmp))
            with Store.open(db) as store:  # limits and chain are the spec's, shared by all its configurations
                settings = store.spec().settings
            bound = settings.limits.min_link_length
            results = load(db, include_pending=True)  # pending rows are not kept: the pairs leave them out
            pairs = optimised_vs_equal(results, bound)
            if pairs.empty:
                raise ValueError(f"{name}: no (n, target) kept with both equal and optimised lengths")
            tables.append(pairs)
            not_kept += _not_kept(results, name)
            for row in by_n(pairs).itertuples():
                summary.append((row, _chain(settings.chain), bound, name))
    pairs = pd.concat(tables, ignore_index=True).sort_values(["n_links", "target"])
    if pairs.duplicated(["n_links", "target"]).any():
        raise ValueError("two stores hold the same (n, target) pair; name each n's store once")
    lines = [to_markdown(pairs), "",
             "| n | pairs | change per target, mean (range) | change of the mean error | links at the bound, mean "
             "| rise and fall | bound | basis | store |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r, chain, bound, name in sorted(summary, key=lambda s: s[0].n_links):
        lines.append(f"| {r.n_links} | {r.pairs} | {_pct(r.change_pct_mean)} ({_pct(r.change_pct_min)} to "
                     f"{_pct(r.change_pct_max)}) | {_pct(r.change_of_mean_pct)} | {r.links_at_bound_mean:.1f} of {r.n_links} "
                     f"| {r.rise_and_fall} of {r.pairs} | {bound:g} m | {chain} | `{name}` |")
    if not_kept:
        lines += ["", "Not in the table (the store's own records): " + "; ".join(not_kept) + "."]
    lines += ["", f"Links at the bound: links within {AT_BOUND_TOL * 1000:g} mm of the shortest length the optimiser "
              "was allowed (the bound column, the store's `min_link_length`). Change < 0: optimised lengths track better."]
    return "\n".join(lines)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--store", type=Path, action="append", help="store to read instead of the shipped snapshots (repeat)")
    p.add_argument("--readme", type=Path, default=README, help=f"file to rewrite (default {README})")
    p.add_argument("--check", action="store_true", help="change nothing; exit 1 when the block differs")
    a = p.parse_args(argv)
    if a.store:
        print(generate([str(s.resolve()) for s in a.store]))
        return 0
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
