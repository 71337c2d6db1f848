"""Every stored row of a results store, bytes included: what a test compares before and after a resume."""

from __future__ import annotations

import sqlite3
from pathlib import Path


def stored_rows(path: Path, named: bool = False) -> dict:
    """(task row, start rows, npz) of every finished task, keyed by (config, target); ``named``: task rows as
    column → value dicts (for stores whose columns differ by schema)."""
    con = sqlite3.connect(path)
    try:
        tasks = {(r[0], r[1]): r for r in con.execute("SELECT * FROM tasks WHERE state = 'done'")}
        starts = {}
        for r in con.execute("SELECT * FROM starts ORDER BY config, target, idx"):
            starts.setdefault((r[0], r[1]), []).append(r)
        traj = {(r[0], r[1]): r[2] for r in con.execute("SELECT config, target, npz FROM trajectories")}
        columns = [r[1] for r in con.execute("PRAGMA table_info(tasks)")]
    finally:
        con.close()
    return {k: (dict(zip(columns, tasks[k])) if named else tasks[k], starts.get(k), traj.get(k)) for k in tasks}
