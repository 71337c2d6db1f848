"""Monotonicity repair: continuation starts where adding a link made the optimum worse.

The study expects that, on every target (same body plan, limits and grid),

* best cost(uniform n + 1) ≤ best cost(uniform n), and
* best cost(variable n)    ≤ best cost(uniform n),

within solver tolerance. The second is a theorem (the variable-length problem
contains the uniform lengths). The first is one only for n = 1 → 2 (two equal
links with the second joint held straight are the one-link tail); for n ≥ 2 the
joints of n and n + 1 equal links sit at different places along the tail, so it
is an *expected* property, not a guaranteed one. Independent multi-starts can
break either when the larger problem settles in a worse local optimum. After a
campaign, :func:`repair_monotonicity` finds every (target, pair) that breaks it
(or where the larger chain failed and the smaller one converged), re-solves the
larger problem from a ``continuation`` start — the smaller chain's stored
solution mapped onto it — and replaces the stored result only when that start
converges to a *lower* cost (by more than the check's slack), so a repair never makes a result worse; a
remaining violation of the n → n + 1 rule may be the true optimum. The
repaired row's ``best_start`` names its source, e.g. ``continuation(uniform-2)``,
and its ``starts`` rows gain that start under the same name, so which start won
stays on record. Chains are repaired in increasing n, so a repaired n feeds
n + 1.

Pairs are formed from what was solved (each record's problem), not from labels:
"uniform" = fixed, equal lengths (:attr:`TailDesign.is_uniform
<tailmorph.model.config.TailDesign.is_uniform>`); "variable" = lengths optimised. Two
configurations of the same kind, n and body plan are ambiguous and are skipped.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from ..trajopt.problem import Problem
from ..trajopt.status import error_status
from .load import load_solution
from .store import Store, StoreError

#: Relative slack of the check (solver tolerance), plus an absolute floor in rad²·s.
RTOL, ATOL = 1e-4, 1e-8


@dataclass(frozen=True)
class Violation:
    """Target ``target``: ``config`` (larger chain) is worse than ``source`` (smaller or uniform)."""

    target: int
    config: str
    source: str
    cost: float | None
    source_cost: float

    def to_dict(self) -> dict:
        return {"target": self.target, "config": self.config, "source": self.source, "cost": self.cost,
                "source_cost": self.source_cost}


def _done_tasks(store: Store) -> pd.DataFrame:
    """Finished tasks from their records: ``config, target, n_links, kind, success, cost`` (rad²·s) and ``body``
    (the body plan as JSON: configurations are comparable when everything but the tail's link count/lengths agrees)."""
    rows = [(t.config, t.target, t.n_links, _kind(t.record.problem), bool(t.record.success), t.record.cost,
             json.dumps(t.record.problem.design.body.to_dict(), sort_keys=True)) for t in store.tasks()]
    return pd.DataFrame(rows, columns=["config", "target", "n_links", "kind", "success", "cost", "body"])


def _kind(problem: Problem) -> str:
    """"variable", "uniform" (fixed equal lengths) or "explicit" (fixed, unequal), from the problem as solved."""
    if problem.variable_lengths:
        return "variable"
    return "uniform" if problem.design.is_uniform else "explicit"


def _pairs(df: pd.DataFrame) -> list[tuple[str, str]]:
    """(source, config) pairs in repair order: uniform n−1 → uniform n, uniform n → variable n."""
    configs = df.drop_duplicates("config")[["config", "n_links", "kind", "body"]]
    groups = configs.groupby(["kind", "body", "n_links"])["config"].agg(list)
    unique = {k: v[0] for k, v in groups.items() if len(v) == 1}  # ambiguous keys are skipped
    uniform = {(b, n): c for (k, b, n), c in unique.items() if k == "uniform"}
    variable = {(b, n): c for (k, b, n), c in unique.items() if k == "variable"}
    pairs = []
    for body, n in sorted(uniform, key=lambda k: (k[0], k[1])):
        if (body, n - 1) in uniform:
            pairs.append(((n, 0), uniform[(body, n - 1)], uniform[(body, n)]))
        if (body, n) in variable:
            pairs.append(((n, 1), uniform[(body, n)], variable[(body, n)]))
    return [(s, c) for _, s, c in sorted(pairs, key=lambda p: p[0])]


def find_violations(store: "str | Path | Store", rtol: float = RTOL, atol: float = ATOL) -> list[Violation]:
    """Every (target, pair) where the larger configuration is worse than its source, or failed where it converged."""
    st = Store.open(store) if not isinstance(store, Store) else store
    try:
        df = _done_tasks(st)
    finally:
        if st is not store:
            st.close()
    return _violations(df, rtol, atol)


def _holds(cost: float | None, source_cost: float, rtol: float, atol: float) -> bool:
    """Whether a (converged) ``cost`` is no worse than ``source_cost`` within the check's slack."""
    return cost is not None and cost <= source_cost * (1 + rtol) + atol


def _violations(df: pd.DataFrame, rtol: float, atol: float) -> list[Violation]:
    by_key = {(r.config, int(r.target)): r for r in df.itertuples()}
    out = []
    for source, config in _pairs(df):
        for (c, t), src in sorted(by_key.items()):
            if c != source or not src.success:
                continue
            cur = by_key.get((config, t))
            if cur is None:
                continue
            if not _holds(float(cur.cost) if cur.success else None, float(src.cost), rtol, atol):
                out.append(Violation(t, config, source, float(cur.cost) if cur.success else None, float(src.cost)))
    return out


def repair_monotonicity(store: "str | Path", rtol: float = RTOL, atol: float = ATOL, progress: bool = True) -> pd.DataFrame:
    """Re-solve every violation from a continuation start; keep it when it converges lower.

    Returns a tidy table, one row per violation found: ``target, config,
    source, cost_before, source_cost, continuation_status, continuation_cost,
    replaced, resolved``: ``replaced`` when the continuation optimum is lower and
    now stored, ``resolved`` when the stored result then satisfies the rule
    (a replacement can lower the cost and still leave it above the source's).
    Run after :func:`~tailmorph.campaign.run_campaign`; safe to
    rerun (a repaired store has no violations left to act on, unless the
    continuation start also failed to beat the source).
    """
    from tqdm.auto import tqdm

    from ..trajopt.solve import solve
    from ..provenance import code_provenance
    from .worker import worker_id

    path = Path(store)
    records = []
    with Store.open(path) as st:
        pairs = _pairs(_done_tasks(st))
        spec = st.spec()
    bar = tqdm(total=0, desc="monotonicity repair", unit="solve", disable=not progress)
    for source, config in pairs:  # in order, so a repaired n is the source of n + 1
        with Store.open(path) as st:
            df = _done_tasks(st)
        todo = [v for v in _violations(df, rtol, atol) if v.source == source and v.config == config]
        bar.total += len(todo)
        bar.refresh()
        for v in todo:
            src = load_solution(path, v.source, v.target)
            cur = load_solution(path, v.config, v.target)
            problem = cur.problem.with_(starts=("continuation",))
            try:
                sol = solve(problem, warm_start=src.warm_start())
            except Exception as exc:  # keep going; the table says what happened
                records.append({**v.to_dict(), "cost_before": v.cost, "continuation_status": error_status(exc),
                                "continuation_cost": None, "replaced": False, "resolved": False})
                bar.update(1)
                continue
            # Lower by more than the check's slack: a round-off gain would only rename the winning start.
            better = sol.success and (v.cost is None or not _holds(v.cost, float(sol.cost), rtol, atol))
            if better:
                name = f"continuation({v.source})"  # the start that won, named after its source
                starts = tuple(dataclasses.replace(r, kind=name) if r.kind == "continuation" else r for r in sol.starts)
                record = sol.with_(config=v.config, best_start=name, starts=starts, worker=worker_id(),
                                   code=code_provenance())
                # no peak memory: this process's peak covers every repair solve and load so far, not this task's;
                # the store keeps the first solve's
                with Store.create_or_open(path, spec) as w:
                    w.replace_result(record)
            records.append({**v.to_dict(), "cost_before": v.cost, "continuation_status": sol.status,
                            "continuation_cost": float(sol.cost) if sol.success else None, "replaced": bool(better),
                            "resolved": bool(better) and _holds(float(sol.cost), v.source_cost, rtol, atol)})
            bar.update(1)
    bar.close()
    cols = ["target", "config", "source", "cost_before", "source_cost", "continuation_status", "continuation_cost",
            "replaced", "resolved"]
    return pd.DataFrame(records, columns=cols)


__all__ = ["Violation", "find_violations", "repair_monotonicity", "StoreError"]
