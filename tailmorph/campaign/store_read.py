"""Every query that reads a results store: the :class:`StoreReader` half of :class:`~.store.Store`.

Named methods for each question the runner, the loaders (:mod:`.load`), the
repair and the CLI ask; none of them runs SQL itself. The tables are described
in :mod:`.store_schema`. A task's result is read one way, by :func:`task_record`
(a :class:`~tailmorph.trajopt.record.SolutionRecord`, typed metrics and validation):
:meth:`StoreReader.record` for one task with its arrays, :meth:`StoreReader.tasks`
for every task (the loaders' tables and the repair are built from those).
"""

from __future__ import annotations

import json
import sqlite3
from pathlib import Path
from typing import NamedTuple

import pandas as pd

from ..trajopt.problem import Problem
from ..trajopt.record import SolutionRecord
from ..trajopt.status import PENDING
from .spec import CampaignSpec
from .store_schema import from_json, row_of

#: Columns of a ``starts`` row, in the order :meth:`StoreReader.record` and :meth:`StoreReader.tasks` select them.
START_COLUMNS = ("kind", "status", "success", "cost", "iterations", "seconds", "seconds_function_evals")


def task_record(task: dict, starts: list | tuple = (), arrays: bytes | None = None) -> SolutionRecord:
    """A ``tasks`` row (column → value) as its :class:`SolutionRecord`, with its ``starts`` (dicts) and ``arrays`` (npz).

    A pending task (no result yet) reads as a failed record with status :data:`~tailmorph.trajopt.status.PENDING`,
    no starts, and the lengths of its design.
    """
    problem = Problem.from_dict(json.loads(task["problem_json"]))
    if task["state"] != "done":
        return SolutionRecord(config=task["config"], target_id=task["target"], problem=problem, success=False,
                              status=PENDING, cost=float("nan"), best_start=None, iterations=0,
                              lengths=problem.design.lengths)
    return SolutionRecord.from_row({**row_of(task), "starts": list(starts), "arrays": arrays}, problem)


class StoredTask(NamedTuple):
    """One task of a store: the columns that are the campaign's (not the record's), and its record."""

    config: str
    n_links: int
    lengths_mode: str
    target: int
    finished_at: str | None
    record: SolutionRecord


class StoreReader:
    """Read queries on ``self.con`` (an open :mod:`sqlite3` connection to the store at ``self.path``)."""

    path: Path
    con: sqlite3.Connection

    def meta(self) -> dict:
        try:
            return dict(self.con.execute("SELECT key, value FROM meta").fetchall())
        except sqlite3.OperationalError as exc:
            if "no such table" in str(exc):
                return {}
            raise

    def spec(self) -> CampaignSpec:
        """The spec this store was created for."""
        return CampaignSpec.from_dict(json.loads(self.meta()["spec_json"]))

    @property
    def spec_hash(self) -> str:
        return self.meta()["spec_hash"]

    def _added(self, column: str) -> str:
        """``column`` if ``tasks`` has it, else ``NULL AS column`` (a column of :data:`.store_schema.ADDED_COLUMNS`
        that a store written before it lacks until it is opened for writing)."""
        have = {r[1] for r in self.con.execute("PRAGMA table_info(tasks)")}
        return column if column in have else f"NULL AS {column}"

    def _task_rows(self, where: str = "", params: tuple = ()) -> list[dict]:
        """``tasks`` rows (every column the store has) as dicts, in spec order."""
        cur = self.con.execute(f"SELECT * FROM tasks {where} ORDER BY position", params)
        names = [d[0] for d in cur.description]
        return [dict(zip(names, r)) for r in cur.fetchall()]

    def code_mix(self) -> list[tuple[dict | None, int]]:
        """``(provenance dict or None, finished tasks)`` per code that solved this store's results, most first."""
        column = self._added("code_json").split(" AS ")[0]  # NULL for a store written before the column
        rows = self.con.execute(
            f"SELECT {column} AS c, COUNT(*) FROM tasks WHERE state = 'done' GROUP BY c ORDER BY 2 DESC"
        ).fetchall()
        return [(from_json(c), int(n)) for c, n in rows]

    def pending(self) -> set[tuple[str, int]]:
        """(config, target) of tasks without a stored result."""
        return {(c, int(t)) for c, t in self.con.execute("SELECT config, target FROM tasks WHERE state = 'pending'")}

    def counts(self) -> dict:
        """``{"total", "done", "succeeded", "failed", "pending"}`` over the whole store."""
        total, done, ok = self.con.execute(
            "SELECT COUNT(*), COALESCE(SUM(state = 'done'), 0), COALESCE(SUM(state = 'done' AND success = 1), 0) FROM tasks"
        ).fetchone()
        return {"total": total, "done": done, "succeeded": ok, "failed": done - ok, "pending": total - done}

    def trajectory(self, config: str, target: int) -> bytes | None:
        row = self.con.execute(
            "SELECT npz FROM trajectories WHERE config = ? AND target = ?", (config, int(target))
        ).fetchone()
        return None if row is None else row[0]

    def record(self, config: str, target: int) -> SolutionRecord:
        """One finished task as a :class:`~tailmorph.trajopt.record.SolutionRecord` (problem, columns, starts, arrays).

        Raises
        ------
        KeyError
            No such task (the message lists the configurations and targets), or it has no result yet.
        """
        key = (config, int(target))
        rows = self._task_rows("WHERE config = ? AND target = ?", key)
        if not rows:
            configs = [c for (c,) in self.con.execute("SELECT DISTINCT config FROM tasks ORDER BY position")]
            targets = [t for (t,) in self.con.execute("SELECT DISTINCT target FROM tasks ORDER BY target")]
            raise KeyError(f"no task ({config!r}, {target}) in {self.path}; configs {configs}, targets {targets}")
        if rows[0]["state"] != "done":
            raise KeyError(f"task ({config!r}, {target}) in {self.path} has no result yet (pending)")
        starts = self.con.execute(
            f"SELECT {', '.join(START_COLUMNS)} FROM starts WHERE config = ? AND target = ? ORDER BY idx", key
        ).fetchall()
        return task_record(rows[0], [dict(zip(START_COLUMNS, s)) for s in starts], self.trajectory(config, target))

    def tasks(self, include_pending: bool = False) -> list[StoredTask]:
        """Every finished task (and the pending ones with ``include_pending``) in spec order, each with its record
        (:func:`task_record`: starts included, arrays not — :meth:`record` reads those)."""
        rows = self._task_rows("" if include_pending else "WHERE state = 'done'")
        starts: dict[tuple, list] = {}
        for r in self.con.execute(f"SELECT config, target, {', '.join(START_COLUMNS)} FROM starts ORDER BY config, target, idx"):
            starts.setdefault((r[0], int(r[1])), []).append(dict(zip(START_COLUMNS, r[2:])))
        return [StoredTask(t["config"], int(t["n_links"]), t["lengths_mode"], int(t["target"]), t.get("finished_at"),
                           task_record(t, starts.get((t["config"], int(t["target"])), ())))
                for t in rows]

    def starts_frame(self) -> pd.DataFrame:
        """Start rows joined to their task: ``config, n_links, lengths_mode, target, start, kind, status, success,
        cost, iterations, seconds, is_best``, in spec and start order."""
        return pd.read_sql_query(
            "SELECT t.config, t.n_links, t.lengths_mode, t.target, s.idx AS start, s.kind, s.status, s.success, "
            "s.cost, s.iterations, s.seconds, (t.success = 1 AND s.kind = t.best_start) AS is_best "
            "FROM starts s JOIN tasks t ON s.config = t.config AND s.target = t.target "
            "ORDER BY t.position, s.idx",
            self.con,
        )

    def outcomes(self) -> dict[tuple[str, int], bool]:
        """``{(config, target): success}`` of the finished tasks."""
        rows = self.con.execute("SELECT config, target, success FROM tasks WHERE state = 'done'")
        return {(c, int(t)): bool(ok) for c, t, ok in rows}

    def status_by_config(self) -> list[tuple]:
        """Per configuration, in spec order: ``(config, n_links, lengths_mode, total, done, converged, failed,
        mean cost of the converged (rad²·s, None if none), summed wall seconds)``; counts are None when zero rows match."""
        return self.con.execute(
            "SELECT config, MIN(n_links), MIN(lengths_mode), COUNT(*), SUM(state = 'done'), "
            "SUM(state = 'done' AND success = 1), SUM(state = 'done' AND success = 0), "
            "AVG(CASE WHEN success = 1 THEN cost END), SUM(wall_seconds) "
            "FROM tasks GROUP BY config ORDER BY MIN(position)"
        ).fetchall()

    def failed_tasks(self, limit: int | None = None) -> list[tuple[str, int, str]]:
        """``(config, target, status)`` of the failed finished tasks, in spec order (the first ``limit``)."""
        return self.con.execute(
            "SELECT config, target, status FROM tasks WHERE state = 'done' AND success = 0 ORDER BY position LIMIT ?",
            (-1 if limit is None else int(limit),),
        ).fetchall()

    def failures_by_status(self) -> list[tuple[str, int]]:
        """``(status, count)`` of the failed finished tasks, most frequent first."""
        return self.con.execute(
            "SELECT status, COUNT(*) FROM tasks WHERE state = 'done' AND success = 0 GROUP BY status ORDER BY 2 DESC"
        ).fetchall()
