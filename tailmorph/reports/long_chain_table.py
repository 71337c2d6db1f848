"""The long-chain table from one or more stores: ``tailmorph long-chains --store A [--store B …]``.

One markdown block: a row per (n, target) pair of equal and optimised lengths
(:func:`~tailmorph.reports.long_chains.optimised_vs_equal`), a summary row per n with
the stores it came from and their time limits, and the tasks that are not in the table
(failed, with IPOPT's status, or pending). The stores are combined
(:func:`tailmorph.campaign.load_combined`): they must solve the same problems but for
the wall-time limit, so that a ``vertebrae30`` store's 3 h answers join a ``vertebrae``
store's; they must share the limits and the joint-space basis.
"""

from __future__ import annotations

import lzma
import shutil
import tempfile
from pathlib import Path
from typing import Sequence

from ..campaign import Store, load_combined
from .long_chains import AT_BOUND_TOL, LONG_CHAIN_LINKS, by_n, optimised_vs_equal, signed_pct, to_markdown


def _opened(path: Path, tmp: Path, index: int) -> Path:
    """A readable SQLite copy of ``path`` in ``tmp`` (decompressed when it ends in .xz; the original is not touched)."""
    if not path.exists():
        raise FileNotFoundError(f"{path}: no such store")
    out = tmp / f"{index}-{path.name.removesuffix('.xz')}"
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


def long_chain_table(stores: "Sequence[str | Path]", names: "Sequence[str] | None" = None) -> str:
    """The markdown block of ``stores`` (SQLite, or .sqlite.xz snapshots), called ``names`` in it (default: the paths).

    Raises
    ------
    FileNotFoundError
        A store that does not exist (named).
    ValueError
        No store; stores of different problems (:func:`~tailmorph.campaign.load_combined` names them), or of different
        limits or bases; no (n, target) kept with both equal and optimised lengths.
    """
    if not stores:
        raise ValueError("no store named")
    names = [str(p) for p in stores] if names is None else [str(n) for n in names]
    if len(names) != len(stores):
        raise ValueError(f"{len(names)} names for {len(stores)} stores")
    with tempfile.TemporaryDirectory() as tmp:
        paths = [_opened(Path(p), Path(tmp), i) for i, p in enumerate(stores)]
        settings = {}
        for name, db in zip(names, paths):
            with Store.open(db) as store:  # limits and chain are the spec's, shared by all its configurations
                settings[name] = store.spec().settings
        combined = load_combined(paths, names=names, include_pending=True)  # pending rows are not kept: no pairs
    first = settings[names[0]]
    for name, s in settings.items():  # stores with no task in common are not compared by load_combined
        if (s.limits, s.chain) != (first.limits, first.chain):
            raise ValueError(f"{name} and {names[0]} have different limits or joint-space basis; "
                             "name stores of one problem set")
    bound = first.limits.min_link_length
    limits = {name: s.solver.ipopt.max_wall_time for name, s in settings.items()}
    results = combined.results
    pairs = optimised_vs_equal(results, bound).sort_values(["n_links", "target"])
    if pairs.empty:
        raise ValueError(f"{', '.join(names)}: no (n, target) kept with both equal and optimised lengths")
    lines = [to_markdown(pairs), "",
             "| n | pairs | change per target, mean (range) | change of the mean error | links at the bound, mean "
             "| rise and fall | bound | basis | stores (time limit per start) |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in by_n(pairs).itertuples():
        used = set(results[(results.n_links == r.n_links) & results.success.eq(True)].store)
        where = ", ".join(f"`{name}` ({limits[name]:g} s)" for name in names if name in used)
        lines.append(f"| {r.n_links} | {r.pairs} | {signed_pct(r.change_pct_mean)} ({signed_pct(r.change_pct_min)} to "
                     f"{signed_pct(r.change_pct_max)}) | {signed_pct(r.change_of_mean_pct)} | {r.links_at_bound_mean:.1f} "
                     f"of {r.n_links} | {r.rise_and_fall} of {r.pairs} | {bound:g} m | {_chain(first.chain)} | {where} |")
    not_kept = _not_kept(results[results.n_links >= LONG_CHAIN_LINKS], combined.replaced, limits)
    if not_kept:
        lines += ["", "Not in the table (the stores' own records): " + "; ".join(not_kept) + "."]
    lines += ["", f"Links at the bound: links within {AT_BOUND_TOL * 1000:g} mm of the shortest length the optimiser "
              "was allowed (the bound column, the stores' `min_link_length`). Change < 0: optimised lengths track better. "
              "A task in two stores is one problem: they differ only in the time limit, and an answer in both must agree."]
    return "\n".join(lines)
