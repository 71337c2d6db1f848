"""One results table from several stores of one problem set (:func:`load_combined`).

A campaign's tasks can end up in more than one store: a second store that gives the starts which
ran out of time a longer limit, or stores from separate machines. The wall-time limit
(:data:`~tailmorph.trajopt.options.TIME_LIMIT_SETTING`) decides whether a start finishes, not what
a start that converged returns (IPOPT's iterations do not depend on it), so it is the one setting
in which the stores may differ. Every other setting (limits, grid, solver, collision, chain,
starts, seed, objective) must be the same in every store, and a task in two stores must be the
same problem as it was solved (its stored problem); anything else is an error, not a merge. The
stores' configurations and targets may differ.

Per (configuration, target) the combined table holds one row:

- a kept answer (``success``) wins over failed and pending rows; the failures it replaces are
  listed in :attr:`CombinedResults.replaced`, so that they stay on record;
- a kept answer in two stores is a check: their costs must agree to :data:`COST_RTOL` (relative),
  or it is an error naming both stores; the first store's row is the one kept;
- with no kept answer, the failure under the longest time limit stands (the first store's on a
  tie), and the task's other failures are listed in :attr:`CombinedResults.also_failed`;
- a pending row stands only where no store has anything else.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import Sequence

import pandas as pd

from ..trajopt.options import TIME_LIMIT_SETTING
from ..trajopt.settings import ProblemSettings
from .load import load
from .store import Store

#: Relative agreement required of the costs of one task kept in two stores.
COST_RTOL = 1e-6
#: Columns :func:`load_combined` adds to :func:`~tailmorph.campaign.load.load`'s: the store's name, its time limit (s).
STORE_COLUMN = "store"
TIME_LIMIT_COLUMN = "time_limit"
#: The time limit every compared problem is set to, so that it does not enter the comparison (any valid value).
_NEUTRAL_LIMIT = 1.0
#: Column of :attr:`CombinedResults.replaced`: the store whose answer replaced the failure.
REPLACED_BY_COLUMN = "replaced_by"


@dataclass(frozen=True)
class CombinedResults:
    """The combined table, what it left out, and the settings the stores share.

    Attributes
    ----------
    results : DataFrame
        :func:`~tailmorph.campaign.load.load`'s columns, ``store`` (the name given for the store the row came
        from) and ``time_limit`` (that store's wall-time limit per start, s); one row per (configuration,
        target), in the order first seen (store order, then spec order).
    replaced : DataFrame
        The failed rows an answer in another store replaced: the same columns and ``replaced_by`` (that store).
    also_failed : DataFrame
        The other failures of tasks that no store answered (the failure in ``results`` is the one under the
        longest time limit): the same columns as ``results``.
    settings : ProblemSettings
        The stores' shared settings, with the first store's time limit.
    time_limits : dict
        Store name → its wall-time limit per start, s.
    """

    results: pd.DataFrame
    replaced: pd.DataFrame
    also_failed: pd.DataFrame
    settings: ProblemSettings
    time_limits: dict

    def to_frame(self) -> pd.DataFrame:
        """:attr:`results`."""
        return self.results


def _time_limit(settings: ProblemSettings) -> float:
    return float(getattr(settings.solver.ipopt, TIME_LIMIT_SETTING))


def _with_time_limit(settings: ProblemSettings, seconds: float) -> ProblemSettings:
    return replace(settings, solver=settings.solver.with_(**{TIME_LIMIT_SETTING: seconds}))


def _leaf_differences(a, b, prefix: str = "") -> list[str]:
    """Dotted paths of the leaves in which two nested dicts differ, with both values."""
    if isinstance(a, dict) and isinstance(b, dict):
        return [d for k in sorted(set(a) | set(b), key=str) if a.get(k) != b.get(k)
                for d in _leaf_differences(a.get(k), b.get(k), f"{prefix}{k}.")]
    return [f"{prefix.rstrip('.')} {a!r} against {b!r}"]


def _read(path, name: str) -> tuple[pd.DataFrame, ProblemSettings]:
    """One store's rows (pending ones too) with the store's name, its time limit and each task's stored problem
    (a dict, its time limit set to :data:`_NEUTRAL_LIMIT` so that it does not enter comparisons)."""
    with Store.open(path) as store:
        settings = store.spec().settings
        problems = {(t.config, t.target): t.record.problem for t in store.tasks(include_pending=True)}
        rows = load(store, include_pending=True)
    limit = _time_limit(settings)
    rows[STORE_COLUMN] = name
    rows[TIME_LIMIT_COLUMN] = limit
    rows["_problem"] = [problems[(c, t)].with_(solver=problems[(c, t)].solver.with_(**{TIME_LIMIT_SETTING: _NEUTRAL_LIMIT})).to_dict()
                        for c, t in zip(rows.config, rows.target)]
    return rows, settings


def load_combined(stores: "Sequence[str | Path]", names: "Sequence[str] | None" = None,
                  include_pending: bool = False) -> CombinedResults:
    """Combine the results of ``stores`` (paths, opened read-only) into one row per (configuration, target).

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
        No store; a store whose settings differ from the first store's in more than the time limit, or a
        task whose stored problems differ so (the message names both stores and the differing keys); a task kept
        in two stores with costs that disagree by more than :data:`COST_RTOL`.
    """
    if not stores:
        raise ValueError("no store named")
    names = [str(p) for p in stores] if names is None else [str(n) for n in names]
    if len(names) != len(stores):
        raise ValueError(f"{len(names)} names for {len(stores)} stores")
    frames, limits, first = [], {}, None
    for path, name in zip(stores, names):
        rows, settings = _read(path, name)
        limits[name] = _time_limit(settings)
        if first is None:
            first = settings
        elif _with_time_limit(settings, _time_limit(first)) != first:
            diff = _leaf_differences(_with_time_limit(first, _NEUTRAL_LIMIT).to_dict(),
                                    _with_time_limit(settings, _NEUTRAL_LIMIT).to_dict())
            raise ValueError(f"{names[0]} and {name} have different settings (stores may differ only in the "
                             f"{TIME_LIMIT_SETTING}): {'; '.join(diff)}")
        frames.append(rows)
    every = pd.concat(frames, ignore_index=True)
    chosen, replaced, also_failed = [], [], []
    for (config, target), group in every.groupby(["config", "target"], sort=False):
        head = group.iloc[0]
        for _, other in group.iloc[1:].iterrows():
            if other._problem != head._problem:
                raise ValueError(f"{config} target {target}: {head.store} and {other.store} solved different problems "
                                 f"(stores may differ only in the {TIME_LIMIT_SETTING}): "
                                 f"{'; '.join(_leaf_differences(head._problem, other._problem))}")
        kept = group[group.success.eq(True)]
        for _, other in kept.iloc[1:].iterrows():
            a, b = float(kept.iloc[0].cost), float(other.cost)
            if abs(a - b) > COST_RTOL * max(abs(a), abs(b)):
                raise ValueError(f"{config} target {target}: kept in {kept.iloc[0].store} at cost {a:.9g} and in "
                                 f"{other.store} at {b:.9g} (they must agree to {COST_RTOL:g}, relative)")
        failed = group[(group.status != "pending") & ~group.success.eq(True)]
        if len(kept):
            chosen.append(kept.index[0])
            replaced += [(i, kept.iloc[0].store) for i in failed.index]
        elif len(failed):
            longest = failed[TIME_LIMIT_COLUMN].idxmax()  # the first of the longest on a tie
            chosen.append(longest)
            also_failed += [i for i in failed.index if i != longest]
        else:
            chosen.append(head.name)
    table = every.drop(columns="_problem")
    results = table.loc[chosen]
    if not include_pending:
        results = results[results.status != "pending"]
    lost = table.loc[[i for i, _ in replaced]].assign(**{REPLACED_BY_COLUMN: [s for _, s in replaced]})
    return CombinedResults(results=results.reset_index(drop=True), replaced=lost.reset_index(drop=True),
                           also_failed=table.loc[also_failed].reset_index(drop=True), settings=first,
                           time_limits=limits)
