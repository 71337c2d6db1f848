"""The long-chain table from one or more stores: ``tailmorph long-chains --store A [--store B …]``.

One markdown block: a row per (n, target) pair of equal and optimised lengths
(:func:`~tailmorph.reports.long_chains.optimised_vs_equal`), a summary row per n with
the stores it came from and their time limits, and the tasks that are not in the table
(failed, with IPOPT's status, or pending). The stores are combined
(:func:`tailmorph.campaign.load_combined`): they must solve the same problems but for
the wall-time limit, so that a ``vertebrae30`` store's 3 h answers join a ``vertebrae``
store's.
"""

from __future__ import annotations

import lzma
import shutil
import tempfile
from pathlib import Path
from typing import Sequence

from ..campaign import StoreError, load_combined
from .long_chains import AT_BOUND_TOL, LONG_CHAIN_LINKS, by_n, optimised_vs_equal, signed_pct, to_markdown


def _opened(path: Path, tmp: Path, index: int) -> Path:
    """``path`` itself (a store is opened read-only), or for a .xz snapshot a decompressed copy in ``tmp``."""
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such store" + (" (it is a folder)" if path.is_dir() else ""))
    if path.suffix != ".xz":
        return path
    out = tmp / f"{index}-{path.name.removesuffix('.xz')}"
    try:
        with lzma.open(path) as src, open(out, "wb") as dst:
            shutil.copyfileobj(src, dst)
    except (lzma.LZMAError, EOFError) as exc:
        raise ValueError(f"{path}: not a readable .xz snapshot ({exc})") from None
    return out


def _chain(chain) -> str:
    """A store's joint-space basis (its spec's ``ChainModel``) in words."""
    if chain.basis == "identity":
        return "full model"
    return f"{chain.basis}, {chain.modes} modes per plane, {chain.actuation}"


def _not_kept(combined) -> list[str]:
    """The long-chain tasks that are not results: failed (with IPOPT's status and the other stores' failures), or
    pending in a configuration some store has started; and the failures another store's answer replaced."""

    def failed(r) -> str:
        return f"{r.status} after {r.iterations} iterations, {r.solve_seconds:.0f} s"

    def where(store: str) -> str:
        return f"`{store}` ({combined.time_limits[store]:g} s per start)"

    results = combined.results[combined.results.n_links >= LONG_CHAIN_LINKS]
    out = []
    started = set(results.loc[results.status != "pending", "config"])
    rows = results[~results.success.eq(True) & results.config.isin(started)]
    also = combined.also_failed
    for r in rows.itertuples():
        if r.status == "pending":
            out.append(f"{r.config} target {r.target} pending")
            continue
        others = also[(also.config == r.config) & (also.target == r.target)]
        out.append(f"{r.config} target {r.target} failed in {where(r.store)}: {failed(r)}"
                   + "".join(f", and in {where(o.store)}: {failed(o)}" for o in others.itertuples()))
    replaced = combined.replaced
    for r in replaced[replaced.n_links >= LONG_CHAIN_LINKS].itertuples():
        out.append(f"{r.config} target {r.target} failed in {where(r.store)}: {failed(r)}; "
                   f"the table has the answer of {where(r.replaced_by)}")
    return out


def long_chain_table(stores: "Sequence[str | Path]", names: "Sequence[str] | None" = None) -> str:
    """The markdown block of ``stores`` (SQLite, or .sqlite.xz snapshots), called ``names`` in it (default: the paths).

    Raises
    ------
    FileNotFoundError
        A store that does not exist (named).
    StoreError
        A file that is not a results store (named).
    ValueError
        No store; an unreadable .xz snapshot; stores of different settings or problems
        (:func:`~tailmorph.campaign.load_combined` names them and the keys); no (n, target) kept with both equal and
        optimised lengths.
    """
    names = [str(p) for p in stores] if names is None else [str(n) for n in names]
    with tempfile.TemporaryDirectory() as tmp:
        paths = [_opened(Path(p), Path(tmp), i) for i, p in enumerate(stores)]
        try:
            combined = load_combined(paths, names=names, include_pending=True)  # pending rows are not kept: no pairs
        except (StoreError, ValueError) as exc:  # name the user's file, not a decompressed copy
            message = str(exc)
            for copy, name in zip(paths, names):
                message = message.replace(str(copy), name)
            raise type(exc)(message) from None
    bound = combined.settings.limits.min_link_length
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
        where = ", ".join(f"`{name}` ({combined.time_limits[name]:g} s)" for name in names if name in used)
        lines.append(f"| {r.n_links} | {r.pairs} | {signed_pct(r.change_pct_mean)} ({signed_pct(r.change_pct_min)} to "
                     f"{signed_pct(r.change_pct_max)}) | {signed_pct(r.change_of_mean_pct)} | {r.links_at_bound_mean:.1f} "
                     f"of {r.n_links} | {r.rise_and_fall} of {r.pairs} | {bound:g} m | {_chain(combined.settings.chain)} | {where} |")
    not_kept = _not_kept(combined)
    if not_kept:
        lines += ["", "Not in the table (the stores' own records): " + "; ".join(not_kept) + "."]
    lines += ["", f"Links at the bound: links within {AT_BOUND_TOL * 1000:g} mm of the shortest length the optimiser "
              "was allowed (the bound column, the stores' `min_link_length`). Change < 0: optimised lengths track better. "
              "A task in two stores is one problem: they differ only in the time limit, and an answer in both must agree."]
    return "\n".join(lines)
