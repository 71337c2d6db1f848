"""Monotonicity repair: continuation starts where adding a link made the optimum worse (issue 4).

A tail with n + 1 equal links can imitate one with n links, and a variable-length
tail can take the uniform lengths, so within solver tolerance

* best cost(uniform n + 1) ≤ best cost(uniform n), and
* best cost(variable n)    ≤ best cost(uniform n)

on every target (same body plan, limits and grid). Independent multi-starts do
not guarantee it: a larger chain may settle in a worse local optimum. After a
campaign, :func:`repair_monotonicity` finds every (target, pair) that breaks it
(or where the larger chain failed and the smaller one converged), re-solves the
larger problem from a ``continuation`` start — the smaller chain's stored
solution mapped onto it — and, when that start converges to a lower cost,
replaces the stored result. The repaired row's ``best_start`` names its source,
e.g. ``continuation(uniform-2)``, and its ``starts`` rows gain the new start, so
which start won stays on record. Chains are repaired in increasing n, so a
repaired n feeds n + 1.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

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
    rows = store.con.execute(
        "SELECT config, target, n_links, lengths_mode, success, cost, problem_json FROM tasks WHERE state = 'done'"
    ).fetchall()
    df = pd.DataFrame(rows, columns=["config", "target", "n_links", "lengths_mode", "success", "cost", "problem_json"])
    problems = [json.loads(p) for p in df["problem_json"]]
    # Configurations are comparable when everything but the tail's link count/lengths agrees.
    df["body"] = [json.dumps(p["design"]["body"], sort_keys=True) for p in problems]
    df["success"] = df["success"].astype(bool)
    return df.drop(columns="problem_json")


def _pairs(df: pd.DataFrame) -> list[tuple[str, str]]:
    """(source, config) pairs in repair order: uniform n−1 → uniform n, uniform n → variable n."""
    configs = df.drop_duplicates("config")[["config", "n_links", "lengths_mode", "body"]]
    uniform = {(r.body, r.n_links): r.config for r in configs.itertuples() if r.lengths_mode == "uniform"}
    variable = {(r.body, r.n_links): r.config for r in configs.itertuples() if r.lengths_mode == "variable"}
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
            if not cur.success or cur.cost > src.cost * (1 + rtol) + atol:
                out.append(Violation(t, config, source, float(cur.cost) if cur.success else None, float(src.cost)))
    return out


def repair_monotonicity(store: "str | Path", rtol: float = RTOL, atol: float = ATOL, progress: bool = True) -> pd.DataFrame:
    """Re-solve every violation from a continuation start; keep it when it converges lower.

    Returns a tidy table, one row per violation found: ``target, config,
    source, cost_before, source_cost, continuation_status, continuation_cost,
    replaced``. Run after :func:`~tailmorph.campaign.run_campaign`; safe to
    rerun (a repaired store has no violations left to act on, unless the
    continuation start also failed to beat the source).
    """
    from tqdm.auto import tqdm

    from ..trajopt.problem import Problem
    from ..trajopt.solve import solve
    from .worker import encode_arrays, worker_id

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
            problem = Problem.from_dict(cur["problem"]).with_(starts=("continuation",))
            warm = {"grid": {k: src[k] for k in ("q", "v", "a", "u")}, "lengths": src["lengths"]}
            sol = solve(problem, warm_start=warm)
            better = sol.success and (v.cost is None or sol.cost < v.cost)
            if better:
                arrays = {"t": sol.t, "q": sol.q, "v": sol.v, "a": sol.a, "u": sol.u, "target": sol.target,
                          "lengths": np.asarray(sol.lengths, float), "joint_names": np.array(sol.joint_names)}
                with Store.create_or_open(path, spec) as w:
                    w.replace_result(
                        {
                            "config": v.config, "target": v.target, "success": True, "status": sol.status,
                            "cost": float(sol.cost), "best_start": f"continuation({v.source})",
                            "iterations": int(sol.iterations), "lengths": [float(x) for x in sol.lengths],
                            "metrics": sol.metrics.to_dict() if sol.metrics else None,
                            "validation": sol.validation.to_dict() if sol.validation else None,
                            "starts": [s.to_dict() for s in sol.starts], "solve_seconds": float(sol.solve_seconds),
                            "worker": worker_id(), "arrays": encode_arrays(arrays),
                        }
                    )
            records.append({**v.to_dict(), "cost_before": v.cost, "continuation_status": sol.status,
                            "continuation_cost": float(sol.cost) if sol.success else None, "replaced": bool(better)})
            bar.update(1)
    bar.close()
    cols = ["target", "config", "source", "cost_before", "source_cost", "continuation_status", "continuation_cost", "replaced"]
    return pd.DataFrame(records, columns=cols)


__all__ = ["Violation", "find_violations", "repair_monotonicity", "StoreError"]
