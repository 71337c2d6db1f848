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


def _not_kept(results, replaced, limits: dict) -> list[str]:
    """The long-chain tasks that are not results: failed (with IPOPT's status), or pending in a configuration
    some store has started; and the failures another store's answer replaced (with both stores' time limits)."""
    from tailmorph.reports.long_chains import LONG_CHAIN_LINKS

    def failed(r) -> str:
        return f"{r.status} after {r.iterations} iterations, {float(r.solve_seconds):.0f} s"

    out = []
    started = set(results.loc[results.status != "pending", "config"])
    rows = results[(results.n_links >= LONG_CHAIN_LINKS) & ~results.success.eq(True) & results.config.isin(started)]
    for r in rows.itertuples():
        out.append(f"{r.config} target {r.target} " + ("pending" if r.status == "pending" else f"failed: {failed(r)}"))
    for r in replaced[replaced.n_links >= LONG_CHAIN_LINKS].itertuples():
        out.append(f"{r.config} target {r.target} failed in `{r.store}` ({limits[r.store]:g} s per start): {failed(r)}; "
                   f"the table has the answer of `{r.replaced_by}` ({limits[r.replaced_by]:g} s per start)")
    return out


def generate(stores=STORES) -> str:
    """The markdown block: the per-(n, target) table, then one summary row per n with the stores it came from.

    The stores are combined (:func:`tailmorph.campaign.combine.load_combined`): they must solve the same problems
    but for the wall-time limit, and a task answered in one store replaces its failure in another."""
    from tailmorph.campaign import Store
    from tailmorph.campaign import load_combined
    from tailmorph.reports.long_chains import AT_BOUND_TOL, LONG_CHAIN_LINKS, by_n, optimised_vs_equal, signed_pct as _pct, to_markdown

    if not stores:
        raise ValueError("no store named")
    with tempfile.TemporaryDirectory() as tmp:
        paths = [_opened(Path(name) if Path(name).is_absolute() else REPO / name, Path(tmp)) for name in stores]
        settings = {}
        for name, db in zip(stores, paths):
            with Store.open(db) as store:  # limits and chain are the spec's, shared by all its configurations
                settings[name] = store.spec().settings
        combined = load_combined(paths, names=stores, include_pending=True)  # pending rows are not kept: no pairs
    first = settings[stores[0]]
    for name, s in settings.items():  # stores with no task in common are not compared by load_combined
        if (s.limits, s.chain) != (first.limits, first.chain):
            raise ValueError(f"{name} and {stores[0]} have different limits or joint-space basis; name stores of one problem set")
    bound = first.limits.min_link_length
    limits = {name: s.solver.ipopt.max_wall_time for name, s in settings.items()}
    results = combined.results
    pairs = optimised_vs_equal(results, bound).sort_values(["n_links", "target"])
    if pairs.empty:
        raise ValueError(f"{', '.join(stores)}: no (n, target) kept with both equal and optimised lengths")
    lines = [to_markdown(pairs), "",
             "| n | pairs | change per target, mean (range) | change of the mean error | links at the bound, mean "
             "| rise and fall | bound | basis | stores (time limit per start) |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in by_n(pairs).itertuples():
        used = results[(results.n_links == r.n_links) & results.success.eq(True)].store
        where = ", ".join(f"`{name}` ({limits[name]:g} s)" for name in stores if name in set(used))
        lines.append(f"| {r.n_links} | {r.pairs} | {_pct(r.change_pct_mean)} ({_pct(r.change_pct_min)} to "
                     f"{_pct(r.change_pct_max)}) | {_pct(r.change_of_mean_pct)} | {r.links_at_bound_mean:.1f} of {r.n_links} "
                     f"| {r.rise_and_fall} of {r.pairs} | {bound:g} m | {_chain(first.chain)} | {where} |")
    not_kept = _not_kept(results[results.n_links >= LONG_CHAIN_LINKS], combined.replaced, limits)
    if not_kept:
        lines += ["", "Not in the table (the stores' own records): " + "; ".join(not_kept) + "."]
    lines += ["", f"Links at the bound: links within {AT_BOUND_TOL * 1000:g} mm of the shortest length the optimiser "
              "was allowed (the bound column, the stores' `min_link_length`). Change < 0: optimised lengths track better. "
              "A task in two stores is one problem: they differ only in the time limit, and an answer in both must agree."]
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
