"""The results store's tables: DDL, column values of a result, the connection (SQLite).

Schema (``SCHEMA_VERSION`` 2)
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
    ``best_start TEXT, iterations INT, lengths_json TEXT`` (m),
    ``metrics_json TEXT`` (:meth:`Metrics.to_dict <tailmorph.trajopt.metrics.Metrics.to_dict>`: tip speed,
    efforts, constraint activity), ``validation_json TEXT`` (:meth:`Validation.to_dict
    <tailmorph.trajopt.validation.Validation.to_dict>`, the refinement inside), ``build_seconds REAL,
    solve_seconds REAL, wall_seconds REAL`` (s), ``worker TEXT``
    (host:pid), ``error TEXT`` (traceback), ``finished_at TEXT`` (UTC ISO),
    ``code_json TEXT`` (:func:`~tailmorph.provenance.code_provenance` of the
    worker: version, commit, sources fingerprint), ``peak_memory_mb REAL`` (the
    worker process's peak resident memory when it finished the task, MB).
    The last two were added to schema 1 later (:data:`ADDED_COLUMNS`): a store
    opened for writing gains them, NULL for results stored before.
    Each value has one place: the record's columns (:func:`result_values`) and
    its JSON are read back by one reader (:func:`row_of`, then
    :meth:`SolutionRecord.from_row <tailmorph.trajopt.record.SolutionRecord.from_row>`).

Schema 1 (every store written before schema 2; still read, written and resumed)
    also has ``tip_speed_max REAL`` (m/s) and ``max_total_effort REAL`` ((N·m)²)
    in ``tasks`` (:data:`DUPLICATED_COLUMNS`), copies of the values in
    ``metrics_json``. Nothing reads them; a schema-1 store keeps them filled for
    every result written to it (so older tailmorph reads it as before), and keeps
    its version.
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

#: Schema of the stores this code creates; it reads and writes those of :data:`SCHEMA_VERSIONS`.
SCHEMA_VERSION = "2"
SCHEMA_VERSIONS = ("1", "2")
#: Columns of schema-1 ``tasks`` that copied values of ``metrics_json`` (:class:`Metrics` fields, m/s and (N·m)²).
DUPLICATED_COLUMNS = ("tip_speed_max", "max_total_effort")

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


def task_columns(con: sqlite3.Connection) -> set[str]:
    """The columns ``tasks`` has in the store of ``con``."""
    return {r[1] for r in con.execute("PRAGMA table_info(tasks)")}


def add_missing_columns(con: sqlite3.Connection) -> None:
    """ALTER an older store's ``tasks`` to have every column of :data:`ADDED_COLUMNS`."""
    have = task_columns(con)
    for name, kind in ADDED_COLUMNS:
        if name not in have:
            con.execute(f"ALTER TABLE tasks ADD COLUMN {name} {kind}")


class StoreError(RuntimeError):
    """A store that cannot be used (missing, another spec, another schema)."""


class SpecMismatch(StoreError):
    """The store holds results of a different spec."""


def to_json(x) -> str | None:
    return None if x is None else json.dumps(x)


#: The columns of a result that both writers (a new result, a repaired one) set, and the row keys they come from.
RESULT_COLUMNS = (
    ("success", "success"), ("status", "status"), ("cost", "cost"), ("best_start", "best_start"),
    ("iterations", "iterations"), ("lengths_json", "lengths"), ("metrics_json", "metrics"),
    ("validation_json", "validation"), ("code_json", "code"), ("peak_memory_mb", "peak_memory_mb"),
)


def result_assignments(duplicated: bool) -> str:
    """``"success = ?, …"`` of :data:`RESULT_COLUMNS` (and of :data:`DUPLICATED_COLUMNS` in a schema-1 store)."""
    names = [c for c, _ in RESULT_COLUMNS] + (list(DUPLICATED_COLUMNS) if duplicated else [])
    return ", ".join(f"{c} = ?" for c in names)


def result_values(rec: dict, duplicated: bool) -> tuple:
    """The values of :func:`result_assignments` from a record's row (:meth:`SolutionRecord.to_row`)."""
    values = []
    for column, key in RESULT_COLUMNS:
        v = rec.get(key)
        values.append(int(bool(v)) if key == "success" else to_json(v) if column.endswith("_json") else v)
    if duplicated:
        values += [(rec.get("metrics") or {}).get(c) for c in DUPLICATED_COLUMNS]
    return tuple(values)


def row_of(task: dict) -> dict:
    """A finished ``tasks`` row (column → value) as the record row it was written from (:func:`result_values`'s
    inverse; :meth:`SolutionRecord.from_row` reads it), without starts and arrays. Columns a store lacks read as None."""
    row = {key: task.get(column) for column, key in RESULT_COLUMNS}
    for column, key in RESULT_COLUMNS:
        if column.endswith("_json"):
            row[key] = from_json(row[key])
    row.update({k: task.get(k) for k in ("config", "target", "build_seconds", "solve_seconds", "wall_seconds",
                                         "worker", "error")})
    return row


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
