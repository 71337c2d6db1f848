"""Read a results store into tidy DataFrames (the schema :mod:`tailmorph.stats` expects).

Every function takes a store path (or an open :class:`~tailmorph.campaign.store.Store`).
Only finished tasks appear unless ``include_pending=True``; failed solves are
rows with ``success = False`` and their IPOPT status — it is the statistics
that exclude them, not the loader. Every table is built from the store's
records (:meth:`Store.tasks <tailmorph.campaign.store_read.StoreReader.tasks>`:
one :class:`~tailmorph.trajopt.record.SolutionRecord` per task, typed metrics
and validation), so a column is one record attribute, read in one place.

Tables
------
:func:`load` — one row per (configuration, target):

====================  =======  ================================================
column                dtype    meaning
====================  =======  ================================================
``config``            str      configuration id (``uniform-3``, ``variable-3``, or a given name)
``n_links``           int      number of links n
``lengths_mode``      str      ``uniform``, ``variable`` or ``explicit``
``target``            int      target id
``target_label``      str      target set label (``default``, ``user``)
``success``           bool     the answer converged (IPOPT ``Solve_Succeeded``) and passed validation
``status``            str      IPOPT status of the answer / best failed start, ``Validation_Failed``, ``Error: …``,
                               or ``pending`` (the words: :mod:`tailmorph.trajopt.status`)
``cost``              float    tracking error, rad²·s (NaN when failed)
``tip_speed_max``     float    max tail-tip speed, m/s
``max_total_effort``  float    max over time of uᵀu, (N·m)²
``best_start``        str      start kind of the answer (None when failed)
``iterations``        int      IPOPT iterations of the start ``status`` describes (the answer's, or the
                               lowest-cost failed start's; stores written before this rule: all starts when failed)
``n_starts``          int      starts tried
``n_converged``       int      starts that converged
``lengths``           list     link lengths of the answer, m, base to tip (optimised when variable)
``build_seconds``     float    NLP build time in the worker, s (0 when the worker's cache had it)
``solve_seconds``     float    IPOPT time over all starts, s
``wall_seconds``      float    worker wall time of the task (solve + validation + metrics), s
``max_state_error``   float    open-loop re-simulation gap of the answer (a sensitivity measure)
``max_angle_error``   float    its angle part, rad
``max_local_angle_error`` float  per-interval (one-interval shooting) angle gap, rad (bounded by ``validation_tol``)
``relative_angular_momentum`` float  max ‖h‖ along the collocation trajectory ÷ largest single-body ‖h‖ (bounded by ``momentum_tol``)
``open_loop_cost``    float    tracking error of the open-loop replay, rad²·s (a sensitivity measure)
``max_torso_drift``   float    torso angles implied by the tail motion through h = 0 vs the collocation ones, rad
``refine_status``     str      status of the re-solve on a finer grid (None when not refined)
``refine_cost``       float    its tracking error, rad²·s
``refine_relative_change`` float  (refine_cost − cost) / cost
``activity_<family>`` float    fraction of points where a constraint family is active
``worker``            str      host:pid that solved it
``finished_at``       str      UTC time the result was stored
====================  =======  ================================================

:func:`load_starts` — one row per (configuration, target, start): ``config,
n_links, lengths_mode, target, start`` (0-based order tried), ``kind, status,
success, cost, iterations, seconds, is_best``.

:func:`load_effort` — long, one row per (configuration, target, joint) of the
converged tasks: ``config, n_links, lengths_mode, target, joint`` (1 = base),
``effort`` (N²·m²·s).

:func:`load_lengths` — long, one row per (configuration, target, link):
``config, n_links, lengths_mode, target, success, link`` (1 = base),
``length`` (m).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from ..schema import CONSTRAINT_FAMILIES, KEY_COLUMNS
from ..trajopt.record import SolutionRecord
from ..trajopt.status import CONVERGED, VALIDATION_FAILED
from ..trajopt.stored import float_or_nan
from .store import Store, open_store
from .store_read import StoredTask


def _with_store(store, fn):
    s = open_store(store)
    try:
        return fn(s)
    finally:
        if s is not store:
            s.close()


#: Columns of :func:`load` read from the record's validation, and of the refinement (``refine_<field>``).
VALIDATION_COLUMNS = ("max_state_error", "max_angle_error", "max_local_angle_error", "relative_angular_momentum",
                      "open_loop_cost", "max_torso_drift")
REFINE_COLUMNS = ("status", "cost", "relative_change")
#: Columns of :func:`load`, in order (the module docstring's table).
LOAD_COLUMNS = (
    *KEY_COLUMNS, "target_label", "success", "status", "cost", "tip_speed_max", "max_total_effort", "best_start",
    "iterations", "n_starts", "n_converged", "lengths", "build_seconds", "solve_seconds", "wall_seconds",
    *VALIDATION_COLUMNS, *(f"refine_{c}" for c in REFINE_COLUMNS), *(f"activity_{f}" for f in CONSTRAINT_FAMILIES),
    "worker", "finished_at",
)
#: Integer and float columns of :func:`load` (the rest are strings, lists or bools).
_INTS = ("n_links", "target", "iterations", "n_starts", "n_converged")
_FLOATS = ("cost", "tip_speed_max", "max_total_effort", "build_seconds", "solve_seconds", "wall_seconds",
           *VALIDATION_COLUMNS, "refine_cost", "refine_relative_change", *(f"activity_{f}" for f in CONSTRAINT_FAMILIES))


def _results_row(task: StoredTask) -> dict:
    """One row of :func:`load`: the task's key columns and its record's attributes (NaN where it has none)."""
    rec, nan = task.record, np.nan
    m, val = rec.metrics, rec.validation
    ref = None if val is None else val.refinement
    return {
        "config": task.config, "n_links": task.n_links, "lengths_mode": task.lengths_mode, "target": task.target,
        "target_label": rec.problem.target.label, "success": bool(rec.success), "status": rec.status, "cost": rec.cost,
        "tip_speed_max": m.tip_speed_max if m else nan, "max_total_effort": m.max_total_effort if m else nan,
        "best_start": rec.best_start, "iterations": rec.iterations, "n_starts": len(rec.starts),
        "n_converged": sum(bool(s.success) for s in rec.starts), "lengths": [float(x) for x in rec.lengths],
        **{c: float_or_nan(getattr(rec, c)) for c in ("build_seconds", "solve_seconds", "wall_seconds")},
        **{c: getattr(val, c) if val else nan for c in VALIDATION_COLUMNS},
        **{f"refine_{c}": getattr(ref, c) if ref else nan for c in REFINE_COLUMNS},  # NaN when not refined, as in CSV
        **{f"activity_{f}": m.activity.get(f, nan) if m else nan for f in CONSTRAINT_FAMILIES},
        "worker": rec.worker, "finished_at": task.finished_at,
    }


def load(store: "str | Path | Store", include_pending: bool = False) -> pd.DataFrame:
    """Results table, one row per (configuration, target), in spec order (see module docstring)."""

    def read(s: Store) -> pd.DataFrame:
        df = pd.DataFrame([_results_row(t) for t in s.tasks(include_pending)], columns=list(LOAD_COLUMNS))
        return df.astype({**{c: int for c in _INTS}, **{c: float for c in _FLOATS}, "success": bool})

    return _with_store(store, read)


def load_starts(store: "str | Path | Store") -> pd.DataFrame:
    """Per-start table of the finished tasks (see module docstring)."""

    def read(s: Store) -> pd.DataFrame:
        df = s.starts_frame()
        for c in ("success", "is_best"):
            df[c] = df[c].fillna(0).astype(bool)
        df["cost"] = pd.to_numeric(df["cost"], errors="coerce").astype(float)
        return df

    return _with_store(store, read)


def load_effort(store: "str | Path | Store") -> pd.DataFrame:
    """Long per-joint effort table of the converged tasks (see module docstring)."""

    def read(s: Store) -> pd.DataFrame:
        out = [(t.config, t.n_links, t.lengths_mode, t.target, j, float(e))
               for t in s.tasks() if t.record.success
               for j, e in enumerate(t.record.metrics.joint_effort, start=1)]
        return pd.DataFrame(out, columns=[*KEY_COLUMNS, "joint", "effort"]).astype(
            {"n_links": int, "target": int, "joint": int, "effort": float}
        )

    return _with_store(store, read)


def load_lengths(store: "str | Path | Store") -> pd.DataFrame:
    """Long link-length table of the finished tasks (see module docstring)."""
    res = load(store)
    rows = [
        (r.config, r.n_links, r.lengths_mode, r.target, r.success, i, float(l))
        for r in res.itertuples()
        for i, l in enumerate(r.lengths, start=1)
    ]
    return pd.DataFrame(rows, columns=[*KEY_COLUMNS, "success", "link", "length"])


def load_provenance(store: "str | Path | Store") -> pd.DataFrame:
    """Who solved each finished task: ``config, target, code`` (the provenance dict, None in stores written
    before it was recorded) and ``peak_memory_mb`` (NaN likewise), in spec order."""

    def read(s: Store) -> pd.DataFrame:
        rows = [{"config": t.config, "target": t.target, "code": t.record.code,
                 "peak_memory_mb": float_or_nan(t.record.peak_memory_mb)} for t in s.tasks()]
        return pd.DataFrame(rows, columns=["config", "target", "code", "peak_memory_mb"]).astype(
            {"target": int, "peak_memory_mb": float})

    return _with_store(store, read)


def load_solution(store: "str | Path | Store", config: str, target: int) -> SolutionRecord:
    """One task's :class:`~tailmorph.trajopt.record.SolutionRecord`: what was solved and its arrays.

    ``record.problem`` is the problem as solved (its body plan and limits are
    ``record.body`` and ``record.limits``); the arrays are those
    :func:`~tailmorph.trajopt.solve.solve` returned: ``t`` (2N+1,) s, ``q, v, a``
    (2N+1, nq) rad, rad/s, rad/s², ``u`` (2N+1, 2n) N·m, ``target`` (2N+1, 3)
    target roll/pitch/yaw, rad, ``lengths`` (n,) m, and ``joint_names``. ``q,
    v, a, u`` are None when the task failed (``t`` and ``target`` too after an
    exception in the worker).

    Raises
    ------
    KeyError
        No such task, or it has no result yet.
    """
    return _with_store(store, lambda s: s.record(config, target))


# ----------------------------------------------------------------- export
TABLES = {"results": load, "starts": load_starts, "effort": load_effort, "lengths": load_lengths}


def with_torso_drift(results: pd.DataFrame, store: "str | Path | Store") -> pd.DataFrame:
    """``results`` with ``max_torso_drift`` filled from the stored trajectories where the record lacks it.

    Stores written before the figure existed hold everything needed (q, v, a, lengths): the drift is
    recomputed with :func:`tailmorph.trajopt.validation.torso_drift` (about a second per result).
    """
    from ..dynamics.reference import PinocchioModel
    from ..model.config import TailDesign
    from ..trajopt.validation import torso_drift

    out = results.copy()
    missing = out["max_torso_drift"].isna() & out["status"].isin([*CONVERGED, VALIDATION_FAILED])
    for i in out.index[missing]:
        sol = load_solution(store, out.at[i, "config"], int(out.at[i, "target"]))
        if sol.q is None or sol.a is None:
            continue
        pm = PinocchioModel.from_design(TailDesign(tuple(sol.lengths), sol.body))
        out.at[i, "max_torso_drift"] = torso_drift(pm, pm.create_data(), sol.t, sol.q, sol.v, sol.a)
    return out


def export(store: "str | Path | Store", out: str | Path, fmt: str = "parquet", table: str = "results") -> list[Path]:
    """Write ``table`` (``results``, ``starts``, ``effort``, ``lengths`` or ``all``) as parquet or CSV.

    With ``table="all"``, ``out`` is a folder receiving ``<table>.<fmt>`` for each
    table. In CSV the ``lengths`` column is a JSON list (``"[0.5, 0.5, 0.5]"``);
    :func:`read_table` reads either format back into the loaders' dtypes.
    """
    if fmt not in ("parquet", "csv"):
        raise ValueError(f"format must be 'parquet' or 'csv', got {fmt!r}")
    out = Path(out)
    names = list(TABLES) if table == "all" else [table]
    bad = [n for n in names if n not in TABLES]
    if bad:
        raise ValueError(f"unknown table {bad[0]!r}; choose from {list(TABLES)} or 'all'")
    written = []
    for name in names:
        path = out / f"{name}.{fmt}" if table == "all" else out
        path.parent.mkdir(parents=True, exist_ok=True)
        df = TABLES[name](store)
        if fmt == "parquet":
            df.to_parquet(path, index=False)
        else:
            if "lengths" in df.columns and name == "results":
                df = df.assign(lengths=[json.dumps(l) for l in df["lengths"]])
            df.to_csv(path, index=False)
        written.append(path)
    return written


def read_table(path: str | Path) -> pd.DataFrame:
    """Read an exported table (parquet or CSV) with the loaders' dtypes (``lengths`` as lists)."""
    path = Path(path)
    if path.suffix == ".parquet":
        df = pd.read_parquet(path)
        if "lengths" in df.columns:
            df["lengths"] = [list(map(float, l)) for l in df["lengths"]]
        return df
    df = pd.read_csv(path, keep_default_na=True)
    if "lengths" in df.columns:
        df["lengths"] = [json.loads(l) if isinstance(l, str) else l for l in df["lengths"]]
    return df
