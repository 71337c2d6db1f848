"""The results store's tables: DDL, column values of a result, the connection (SQLite).

Schema (``SCHEMA_VERSION`` 1)
-----------------------------
``meta(key TEXT PRIMARY KEY, value TEXT)``
    ``schema_version``, ``spec_hash``, ``spec_json`` (:meth:`CampaignSpec.to_dict`),
    ``spec_name``, ``created``, ``tailmorph_version``.
``tasks`` — one row per (configuration, target), created ``pending`` when the
    store is initialised, filled in once when its result arrives:
    ``config TEXT, target INT`` (primary key), ``position INT`` (spec order),
    ``n_links INT, lengths_mode TEXT, variable_lengths INT, problem_json TEXT``
    (:meth:`Problem.to_dict`, the problem as solved), ``state TEXT``
    (``pending``/``done``), ``success INT, status TEXT`` (IPOPT status, or
    ``Error: …`` for an exception in the worker), ``cost REAL`` (rad²·s),
    ``best_start TEXT, iterations INT, tip_speed_max REAL`` (m/s),
    ``max_total_effort REAL`` ((N·m)²), ``lengths_json TEXT`` (m),
    ``metrics_json TEXT, validation_json TEXT``, ``build_seconds REAL,
    solve_seconds REAL, wall_seconds REAL`` (s), ``worker TEXT``
    (host:pid), ``error TEXT`` (traceback), ``finished_at TEXT`` (UTC ISO),
    ``code_json TEXT`` (:func:`~tailmorph.provenance.code_provenance` of the
    worker: version, commit, sources fingerprint), ``peak_memory_mb REAL`` (the
    worker process's peak resident memory when it finished the task, MB).
    The last two were added to schema 1 later (:data:`ADDED_COLUMNS`): a store
    opened for writing gains them, NULL for results stored before.
``starts(config, target, idx, kind, status, success, cost, iterations, seconds, seconds_function_evals)``
    one row per start of a finished task; primary key (config, target, idx).
``trajectories(config, target, npz BLOB)``
    ``np.savez_compressed`` of t, q, v, a, u, target, lengths, joint_names
    (q/v/a/u absent when the task failed).

Only :mod:`tailmorph.campaign.store` (``Store``) runs SQL on these tables.
"""

from __future__ import annotations

import json
import sqlite3
from datetime import datetime, timezone
from pathlib import Path

SCHEMA_VERSION = "1"

DDL = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS tasks (
    config TEXT NOT NULL,
    target INTEGER NOT NULL,
    position INTEGER NOT NULL,
    n_links INTEGER NOT NULL,
    lengths_mode TEXT NOT NULL,
    variable_lengths INTEGER NOT NULL,
    problem_json TEXT NOT NULL,
    state TEXT NOT NULL DEFAULT 'pending',
    success INTEGER,
    status TEXT,
    cost REAL,
    best_start TEXT,
    iterations INTEGER,
    tip_speed_max REAL,
    max_total_effort REAL,
    lengths_json TEXT,
    metrics_json TEXT,
    validation_json TEXT,
    build_seconds REAL,
    solve_seconds REAL,
    wall_seconds REAL,
    worker TEXT,
    error TEXT,
    finished_at TEXT,
    code_json TEXT,
    peak_memory_mb REAL,
    PRIMARY KEY (config, target)
);
CREATE INDEX IF NOT EXISTS tasks_state ON tasks(state);
CREATE TABLE IF NOT EXISTS starts (
    config TEXT NOT NULL,
    target INTEGER NOT NULL,
    idx INTEGER NOT NULL,
    kind TEXT NOT NULL,
    status TEXT,
    success INTEGER,
    cost REAL,
    iterations INTEGER,
    seconds REAL,
    seconds_function_evals REAL,
    PRIMARY KEY (config, target, idx)
);
CREATE TABLE IF NOT EXISTS trajectories (
    config TEXT NOT NULL,
    target INTEGER NOT NULL,
    npz BLOB NOT NULL,
    PRIMARY KEY (config, target)
);
"""


#: Columns added to ``tasks`` after schema 1 was first written: (name, SQL type). Old stores gain them when
#: opened for writing; readers treat a missing one as NULL.
ADDED_COLUMNS = (("code_json", "TEXT"), ("peak_memory_mb", "REAL"))


def add_missing_columns(con: sqlite3.Connection) -> None:
    """ALTER an older store's ``tasks`` to have every column of :data:`ADDED_COLUMNS`."""
    have = {r[1] for r in con.execute("PRAGMA table_info(tasks)")}
    for name, kind in ADDED_COLUMNS:
        if name not in have:
            con.execute(f"ALTER TABLE tasks ADD COLUMN {name} {kind}")


class StoreError(RuntimeError):
    """A store that cannot be used (missing, another spec, another schema)."""


class SpecMismatch(StoreError):
    """The store holds results of a different spec."""


def to_json(x) -> str | None:
    return None if x is None else json.dumps(x)


def result_values(rec: dict) -> tuple:
    """success … peak_memory_mb column values of a worker result, in the order both writers use."""
    metrics = rec.get("metrics") or {}
    return (
        int(bool(rec["success"])), rec["status"], rec.get("cost"), rec.get("best_start"), rec.get("iterations"),
        metrics.get("tip_speed_max"), metrics.get("max_total_effort"), to_json(rec.get("lengths")),
        to_json(rec.get("metrics")), to_json(rec.get("validation")), to_json(rec.get("code")), rec.get("peak_memory_mb"),
    )


RESULT_COLUMNS = (
    "success = ?, status = ?, cost = ?, best_start = ?, iterations = ?, tip_speed_max = ?, max_total_effort = ?, "
    "lengths_json = ?, metrics_json = ?, validation_json = ?, code_json = ?, peak_memory_mb = ?"
)


def now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="milliseconds")


def connect(path: Path, readonly: bool = False) -> sqlite3.Connection:
    if readonly:
        con = sqlite3.connect(f"file:{path}?mode=ro", uri=True, timeout=30)
    else:
        con = sqlite3.connect(str(path), timeout=30, isolation_level=None)  # explicit BEGIN/COMMIT
        con.execute("PRAGMA journal_mode=WAL")
        con.execute("PRAGMA synchronous=NORMAL")
    con.execute("PRAGMA busy_timeout=30000")
    return con


def from_json(x):
    """A JSON column's value (None for NULL)."""
    return json.loads(x) if isinstance(x, (str, bytes)) else None


#: Insert one pending task (both writers of task rows: a new store and an extended one).
INSERT_TASK = (
    "INSERT INTO tasks(config, target, position, n_links, lengths_mode, variable_lengths, problem_json) "
    "VALUES (?, ?, ?, ?, ?, ?, ?)"
)
