"""One results table from several stores that solved the same problems (:func:`load_combined`).

A campaign's tasks can end up in more than one store: a second store that gives the starts which
ran out of time a longer limit, or stores from separate machines. The wall-time limit decides
whether a start finishes, not what a start that converged returns (IPOPT's iterations do not
depend on it), so it is the one setting in which the stores may differ; any other difference in a
(configuration, target)'s problem is an error, not a merge.

Per (configuration, target) the combined table holds one row:

- a kept answer (``success``) wins over a failed or pending one; the failed rows it replaces are
  listed in :attr:`CombinedResults.replaced`, so that the failure stays on record;
- a kept answer in two stores is a check: their costs must agree to :data:`COST_RTOL` (relative), or
  it is an error naming both stores; the first store's row is the one kept;
- with no kept answer, the first failed row (store order) stands, and a later store's failure is listed as
  replaced; a pending row stands only where no store has anything else.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import pandas as pd

from .load import load
from .store import Store

#: Where the one setting that may differ between the stores sits in a problem's ``to_dict()``.
TIME_LIMIT_KEY = ("solver", "ipopt", "max_wall_time")
#: Relative agreement required of the costs of one task kept in two stores.
COST_RTOL = 1e-6
#: Columns :func:`load_combined` adds to :func:`~tailmorph.campaign.load.load`'s.
STORE_COLUMN = "store"
REPLACED_BY_COLUMN = "replaced_by"


@dataclass(frozen=True)
class CombinedResults:
    """The combined table and what it left out.

    Attributes
    ----------
    results : DataFrame
        :func:`~tailmorph.campaign.load.load`'s columns and ``store`` (the name given for the store the row
        came from); one row per (configuration, target), in the order first seen (store order, spec order).
    replaced : DataFrame
        The failed rows another store's row replaced: the same columns and ``replaced_by`` (that store).
    """

    results: pd.DataFrame
    replaced: pd.DataFrame

    def to_frame(self) -> pd.DataFrame:
        """:attr:`results`."""
        return self.results


def _problem_without_time_limit(spec, task) -> tuple[str, float]:
    """``task``'s problem as canonical JSON without the wall-time limit, and that limit (s)."""
    d = spec.problem(task).to_dict()
    *path, last = TIME_LIMIT_KEY
    inner = d
    for key in path:
        inner = inner[key]
    limit = inner.pop(last)
    return json.dumps(d, sort_keys=True, separators=(",", ":"), allow_nan=False), float(limit)


def _differing_keys(a: str, b: str) -> list[str]:
    """The problem sections (and keys within them) in which two canonical problem JSONs differ."""
    da, db = json.loads(a), json.loads(b)
    out = []
    for k in sorted(set(da) | set(db)):
        if da.get(k) == db.get(k):
            continue
        va, vb = da.get(k), db.get(k)
        if isinstance(va, dict) and isinstance(vb, dict):
            out += [f"{k}.{kk}" for kk in sorted(set(va) | set(vb)) if va.get(kk) != vb.get(kk)]
        else:
            out.append(k)
    return out


def load_combined(stores: "Sequence[str | Path]", names: "Sequence[str] | None" = None,
                  include_pending: bool = False) -> CombinedResults:
    """Combine the results of ``stores`` (paths, read-only) into one row per (configuration, target).

    Parameters
    ----------
    stores : sequence of path
        Results stores, in order of precedence for repeated answers.
    names : sequence of str, optional
        What to call each store in the ``store`` column and in messages (default: the paths).
    include_pending : bool
        Keep the rows no store has a result for (``status = "pending"``).

    Raises
    ------
    ValueError
        No store; a (configuration, target) whose problems differ in more than the wall-time limit
        (the message names both stores and the differing keys); one kept in two stores with costs that
        disagree by more than :data:`COST_RTOL`.
    """
    if not stores:
        raise ValueError("no store named")
    names = [str(p) for p in stores] if names is None else [str(n) for n in names]
    if len(names) != len(stores):
        raise ValueError(f"{len(names)} names for {len(stores)} stores")
    frames = []
    for path, name in zip(stores, names):
        with Store.open(path) as store:
            spec = store.spec()
        problems = {(t.config, t.target): _problem_without_time_limit(spec, t)[0] for t in spec.tasks()}
        rows = load(path, include_pending=True)
        rows[STORE_COLUMN] = name
        rows["_problem"] = [problems[(c, t)] for c, t in zip(rows.config, rows.target)]
        frames.append(rows)
    every = pd.concat(frames, ignore_index=True)
    chosen, replaced = [], []
    for (config, target), group in every.groupby(["config", "target"], sort=False):
        first = group.iloc[0]
        for _, other in group.iloc[1:].iterrows():
            if other._problem != first._problem:
                raise ValueError(f"{config} target {target}: {first.store} and {other.store} solved different problems "
                                 f"(stores may differ only in the wall-time limit): {', '.join(_differing_keys(first._problem, other._problem))}")
        kept = group[group.success.eq(True)]
        for _, other in kept.iloc[1:].iterrows():
            a, b = float(kept.iloc[0].cost), float(other.cost)
            if abs(a - b) > COST_RTOL * max(abs(a), abs(b)):
                raise ValueError(f"{config} target {target}: kept in {kept.iloc[0].store} at cost {a:.9g} and in "
                                 f"{other.store} at {b:.9g} (they must agree to {COST_RTOL:g}, relative)")
        stated = group[group.status != "pending"]
        row = kept.iloc[0] if len(kept) else (stated.iloc[0] if len(stated) else first)
        chosen.append(row)
        lost = stated[(stated.index != row.name) & ~stated.success.eq(True)]
        replaced += [r.to_frame().T.assign(**{REPLACED_BY_COLUMN: row.store}) for _, r in lost.iterrows()]
    results = pd.DataFrame(chosen).drop(columns="_problem").astype(every.drop(columns="_problem").dtypes.to_dict())
    if not include_pending:
        results = results[results.status != "pending"]
    columns = [c for c in every.columns if c != "_problem"] + [REPLACED_BY_COLUMN]
    lost = pd.concat(replaced, ignore_index=True)[columns] if replaced else pd.DataFrame(columns=columns)
    return CombinedResults(results=results.reset_index(drop=True), replaced=lost)
