"""Every query that reads a results store: the :class:`StoreReader` half of :class:`~.store.Store`.

Named methods for each question the runner, the loaders (:mod:`.load`), the
repair and the CLI ask; none of them runs SQL itself. The tables are described
in :mod:`.store_schema`.
"""

from __future__ import annotations

import json
import sqlite3
from pathlib import Path

import pandas as pd

from ..trajopt.record import SolutionRecord
from .spec import CampaignSpec
from .store_schema import from_json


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

    def code_mix(self) -> list[tuple[dict | None, int]]:
        """``(provenance dict or None, finished tasks)`` per code that solved this store's results, most first."""
        rows = self.con.execute(
            f"SELECT {self._added('code_json')} AS c, COUNT(*) FROM tasks WHERE state = 'done' GROUP BY c ORDER BY 2 DESC"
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
        from ..trajopt.problem import Problem

        key = (config, int(target))
        row = self.con.execute(
            "SELECT state, success, status, cost, best_start, iterations, lengths_json, metrics_json, validation_json, "
            f"problem_json, build_seconds, solve_seconds, wall_seconds, worker, error, {self._added('code_json')}, "
            f"{self._added('peak_memory_mb')} FROM tasks WHERE config = ? AND target = ?",
            key,
        ).fetchone()
        if row is None:
            configs = [c for (c,) in self.con.execute("SELECT DISTINCT config FROM tasks ORDER BY position")]
            targets = [t for (t,) in self.con.execute("SELECT DISTINCT target FROM tasks ORDER BY target")]
            raise KeyError(f"no task ({config!r}, {target}) in {self.path}; configs {configs}, targets {targets}")
        state, success, status, cost, best, iterations, lj, mj, vj, pj, build, solve, wall, worker, error, cj, peak = row
        if state != "done":
            raise KeyError(f"task ({config!r}, {target}) in {self.path} has no result yet (pending)")
        starts = self.con.execute(
            "SELECT kind, status, success, cost, iterations, seconds, seconds_function_evals FROM starts "
            "WHERE config = ? AND target = ? ORDER BY idx",
            key,
        ).fetchall()
        columns = ("kind", "status", "success", "cost", "iterations", "seconds", "seconds_function_evals")
        return SolutionRecord.from_row(
            {"config": config, "target": int(target), "success": success, "status": status, "cost": cost,
             "best_start": best, "iterations": iterations, "lengths": from_json(lj), "metrics": from_json(mj),
             "validation": from_json(vj), "starts": [dict(zip(columns, s)) for s in starts], "build_seconds": build,
             "solve_seconds": solve, "wall_seconds": wall, "worker": worker, "error": error,
             "code": from_json(cj), "peak_memory_mb": peak, "arrays": self.trajectory(config, target)},
            Problem.from_dict(json.loads(pj)),
        )

    def results_frame(self, include_pending: bool = False) -> pd.DataFrame:
        """Every column of ``tasks`` plus ``n_starts, n_converged``, one row per task in spec order (finished only by default)."""
        where = "" if include_pending else "WHERE t.state = 'done'"
        return pd.read_sql_query(
            "SELECT t.*, COUNT(s.idx) AS n_starts, COALESCE(SUM(s.success), 0) AS n_converged "
            "FROM tasks t LEFT JOIN starts s ON s.config = t.config AND s.target = t.target "
            f"{where} GROUP BY t.config, t.target ORDER BY t.position",
            self.con,
        )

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

    def converged_metrics(self) -> list[tuple[str, int, str, int, dict]]:
        """``(config, n_links, lengths_mode, target, metrics)`` of every converged task, in spec order."""
        rows = self.con.execute(
            "SELECT config, n_links, lengths_mode, target, metrics_json FROM tasks "
            "WHERE state = 'done' AND success = 1 ORDER BY position"
        ).fetchall()
        return [(c, int(n), mode, int(t), json.loads(mj)) for c, n, mode, t, mj in rows]

    def done_tasks(self) -> pd.DataFrame:
        """Finished tasks: ``config, target, n_links, lengths_mode, success`` (bool), ``cost`` and ``problem`` (dict)."""
        rows = self.con.execute(
            "SELECT config, target, n_links, lengths_mode, success, cost, problem_json FROM tasks WHERE state = 'done'"
        ).fetchall()
        df = pd.DataFrame(rows, columns=["config", "target", "n_links", "lengths_mode", "success", "cost", "problem"])
        df["success"] = df["success"].astype(bool)
        df["problem"] = [json.loads(p) for p in df["problem"]]
        return df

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
