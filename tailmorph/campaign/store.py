"""The results store: one SQLite file, written by one writer (the client).

The tables are described in :mod:`.store_schema`. Every SQL statement on them
runs here, in a named :class:`Store` method: the runner, the loaders
(:mod:`.load`), the repair and the CLI call those methods, never ``Store.con``.
Results go in and come out as :class:`~tailmorph.trajopt.record.SolutionRecord`
(:meth:`Store.write_result`, :meth:`Store.record`).

Durability: WAL journal, ``synchronous=NORMAL``; each result is one
transaction (task row + its starts + its trajectory), and a task row is only
updated while ``state = 'pending'``, so a result is stored at most once and a
killed writer leaves either the whole result or nothing.
"""

from __future__ import annotations

import json
import sqlite3
import time
from contextlib import contextmanager
from datetime import datetime, timezone
from pathlib import Path

from ..trajopt.record import SolutionRecord
from .spec import CampaignSpec, diff_specs
from .store_read import StoreReader
from .store_schema import (
    DDL, DUPLICATED_COLUMNS, INSERT_TASK, SCHEMA_VERSION, SCHEMA_VERSIONS, SpecMismatch, StoreError, add_missing_columns,
    connect, now, result_assignments, result_values, task_columns,
)

__all__ = ["SCHEMA_VERSION", "SpecMismatch", "Store", "StoreError", "open_store", "wait_for"]


class Store(StoreReader):
    """A campaign results store (SQLite file at ``path``); its queries are :class:`~.store_read.StoreReader`'s.

    Open for writing with :meth:`create_or_open` (the runner) and for reading
    with :meth:`open` (``load``, ``status``, ``export``).
    """

    def __init__(self, path: str | Path, con: sqlite3.Connection, writable: bool):
        self.path = Path(path)
        self.con = con
        self.writable = writable
        self._duplicates: bool | None = None  # schema-1 metric columns present (read when first writing)

    # ------------------------------------------------------------ opening
    @classmethod
    def open(cls, path: str | Path) -> "Store":
        """Open an existing store read-only."""
        path = Path(path)
        if not path.exists():
            raise StoreError(f"{path}: no such results store")
        con = connect(path, readonly=True)
        store = cls(path, con, writable=False)
        try:
            version = store.meta().get("schema_version")
        except sqlite3.DatabaseError as exc:
            con.close()
            hint = (f"; it looks like an xz-compressed snapshot: decompress it first (xz -dk {path}); "
                    "tailmorph long-chains reads .xz as it is") if path.suffix == ".xz" else ""
            raise StoreError(f"{path}: not a tailmorph results store ({exc}){hint}") from exc
        if version is None:
            con.close()
            raise StoreError(f"{path}: not a tailmorph results store (no tailmorph metadata)")
        if version not in SCHEMA_VERSIONS:
            con.close()
            raise StoreError(f"{path}: store schema version {version!r}, this tailmorph reads {' and '.join(SCHEMA_VERSIONS)}")
        return store

    @classmethod
    def create_or_open(cls, path: str | Path, spec: CampaignSpec, extend: bool = False) -> "Store":
        """Open ``path`` for writing results of ``spec``, creating it (with every task pending) if new.

        With ``extend=True`` a store made for another spec is accepted when the
        two differ only by *added* configurations or *added* targets (same starts, seed,
        grid, limits, solver and collision options, identical definitions of the
        configurations they share, the stored targets first among the given ones):
        the stored spec becomes the union and the new tasks are added as pending.
        ``tailmorph predict`` uses this so that several specimens share one store,
        and so that ``--targets 3`` can be grown to ``--targets 10``.

        Raises
        ------
        SpecMismatch
            The store was created for a spec with a different hash (and cannot be extended).
        """
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        try:
            con = connect(path)
            tables = {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
        except sqlite3.DatabaseError as exc:
            raise StoreError(f"{path}: not a readable SQLite results store ({exc})") from exc
        if tables and "meta" not in tables:
            con.close()
            raise StoreError(f"{path}: an SQLite database that is not a tailmorph results store (tables {sorted(tables)}); "
                             "refusing to write into it: choose another --store")
        store = cls(path, con, writable=True)
        try:
            con.execute("BEGIN IMMEDIATE")
            for stmt in DDL.strip().split(";"):
                if stmt.strip():
                    con.execute(stmt)
            add_missing_columns(con)
            meta = store.meta()
            if not meta:
                store._init(spec)
            else:
                store._check(meta, spec, extend=extend)
            con.execute("COMMIT")
        except BaseException:
            if con.in_transaction:
                con.execute("ROLLBACK")
            con.close()
            raise
        return store

    def _init(self, spec: CampaignSpec) -> None:
        from .. import __version__ as version

        now = datetime.now(timezone.utc).isoformat(timespec="seconds")
        rows = {
            "schema_version": SCHEMA_VERSION,
            "spec_hash": spec.hash,
            "spec_json": json.dumps(spec.to_dict()),
            "spec_name": spec.name,
            "created": now,
            "tailmorph_version": str(version),
        }
        self.con.executemany("INSERT INTO meta(key, value) VALUES (?, ?)", rows.items())
        tasks = []
        for task in spec.tasks():
            c = spec.configuration(task.config)
            tasks.append(
                (task.config, task.target, task.position, c.n_links, c.lengths_mode, int(c.variable_lengths),
                 json.dumps(spec.problem(task).to_dict()))
            )
        self.con.executemany(INSERT_TASK, tasks)

    def _check(self, meta: dict, spec: CampaignSpec, extend: bool = False) -> None:
        if meta.get("schema_version") not in SCHEMA_VERSIONS:
            raise StoreError(f"{self.path}: store schema version {meta.get('schema_version')!r}, this tailmorph writes "
                             f"{' and '.join(SCHEMA_VERSIONS)}")
        if meta.get("spec_hash") == spec.hash:
            return
        stored = json.loads(meta["spec_json"])
        try:  # written by an older tailmorph: options added since then read back as their defaults
            stored = CampaignSpec.from_dict(stored).to_dict()
            if CampaignSpec.from_dict(stored).hash == spec.hash:
                return
        except (KeyError, TypeError, ValueError):
            pass
        stored_solve = {k: v for k, v in stored.items() if k not in ("name", "description")}
        if extend and self._extend(stored, spec):
            return
        diffs = diff_specs(stored_solve, spec.solve_dict()) or ["(hash differs)"]
        raise SpecMismatch(
            f"{self.path} holds results of campaign {meta.get('spec_name')!r} (spec hash {meta['spec_hash'][:12]}), "
            f"but the spec given ({spec.name!r}, hash {spec.hash[:12]}) differs:\n  - "
            + "\n  - ".join(diffs)
            + "\nRefusing to mix results: use another --store, or run the store's own spec "
            "(`tailmorph campaign status --store` shows it)."
        )

    def _extend(self, stored: dict, spec: CampaignSpec) -> bool:
        """Merge ``spec``'s new configurations and targets into the stored spec; False if it is not a pure extension.

        A pure extension has the same settings, the stored configurations unchanged, and the stored targets as
        the first of its own (``--targets 3`` grown to ``--targets 10``); every new (configuration, target) pair
        becomes a pending task, and nothing stored changes. Targets are added only by a spec that holds every stored
        configuration (in a store shared by several specimens, grow them all at once), so that none is left pending.
        """
        new = spec.solve_dict()
        for key in new:
            if key not in ("configurations", "targets") and stored.get(key) != new[key]:
                return False
        old_targets, new_targets = stored.get("targets", []), new.get("targets", [])
        if new_targets[:len(old_targets)] != old_targets:
            return False
        have = {c["name"]: {k: v for k, v in c.items() if k != "labels"} for c in stored["configurations"]}
        added = []
        for c in new["configurations"]:  # solve_dict: without labels
            if c["name"] in have:
                if have[c["name"]] != c:
                    return False
            else:
                added.append(c["name"])
        added_targets = spec.targets[len(old_targets):]
        if not added and not added_targets:
            return False
        if added_targets and set(have) - {c["name"] for c in new["configurations"]}:
            return False  # new targets for configurations this spec would not run: they would stay pending
        merged = CampaignSpec.from_dict(stored)
        merged = merged.with_(configurations=merged.configurations + tuple(spec.configuration(n) for n in added),
                              targets=spec.targets)
        start = self.con.execute("SELECT COALESCE(MAX(position), -1) + 1 FROM tasks").fetchone()[0]
        pairs = [(c.name, t) for c in merged.configurations for t in added_targets]  # new targets, every configuration
        pairs += [(name, t) for name in added for t in spec.targets[:len(old_targets)]]  # new configurations, old targets
        rows = []
        for name, t in pairs:
            c = merged.configuration(name)
            rows.append((name, int(t.target_id), start + len(rows), c.n_links, c.lengths_mode, int(c.variable_lengths),
                         json.dumps(merged.problem_for(c, t).to_dict())))
        self.con.executemany(INSERT_TASK, rows)
        self.con.execute("UPDATE meta SET value = ? WHERE key = 'spec_hash'", (merged.hash,))
        self.con.execute("UPDATE meta SET value = ? WHERE key = 'spec_json'", (json.dumps(merged.to_dict()),))
        return True

    def close(self) -> None:
        self.con.close()

    def __enter__(self) -> "Store":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # ------------------------------------------------------------- writing
    @property
    def _duplicated(self) -> bool:
        """Whether ``tasks`` has the schema-1 copies of metrics (:data:`~.store_schema.DUPLICATED_COLUMNS`), kept filled."""
        if self._duplicates is None:
            self._duplicates = set(DUPLICATED_COLUMNS) <= task_columns(self.con)
        return self._duplicates

    def write_result(self, rec: "dict | SolutionRecord") -> bool:
        """Store one result — a :class:`SolutionRecord` or its :meth:`~SolutionRecord.to_row` (what
        :func:`~tailmorph.campaign.worker.run_task` returns) — in one transaction.

        Returns False (and changes nothing) if the task already has a result.
        """
        rec, key = self._result_row(rec)
        with self._transaction():
            written = self._set_result(
                rec, key, "pending",
                "state = 'done', build_seconds = ?, solve_seconds = ?, wall_seconds = ?, worker = ?, error = ?, finished_at = ?",
                (rec.get("build_seconds"), rec.get("solve_seconds"), rec.get("wall_seconds"), rec.get("worker"),
                 rec.get("error"), now()),
            )
            if not written:
                self.con.execute("ROLLBACK")
                return False
            self._insert_starts(key, rec.get("starts") or [], first=0)
            self._insert_trajectory(key, rec)
        return True

    def _result_row(self, rec: "dict | SolutionRecord") -> tuple[dict, tuple[str, int]]:
        """``(row, (config, target))`` of a result about to be written; a read-only store refuses it."""
        if not self.writable:
            raise StoreError(f"{self.path} is open read-only")
        rec = rec.to_row() if isinstance(rec, SolutionRecord) else rec
        return rec, (rec["config"], int(rec["target"]))

    def _set_result(self, rec: dict, key: tuple, state: str, assignments: str, values: tuple) -> bool:
        """Write ``rec``'s result columns, and ``assignments`` (``"col = ?, ..."``, filled by ``values``), into task
        ``key`` if it is in ``state``; whether it was."""
        cur = self.con.execute(
            f"UPDATE tasks SET {result_assignments(self._duplicated)}, {assignments} "
            "WHERE config = ? AND target = ? AND state = ?",
            (*result_values(rec, self._duplicated), *values, *key, state),
        )
        return cur.rowcount == 1

    def _insert_trajectory(self, key: tuple, rec: dict) -> None:
        """Store ``rec["arrays"]`` (the npz bytes) as the task's trajectory, if the result has one."""
        if rec.get("arrays") is not None:
            self.con.execute("INSERT INTO trajectories(config, target, npz) VALUES (?, ?, ?)", (*key, rec["arrays"]))

    @contextmanager
    def _transaction(self):
        """One write transaction: committed on success (unless already rolled back), rolled back on any error."""
        self.con.execute("BEGIN IMMEDIATE")
        try:
            yield
            if self.con.in_transaction:
                self.con.execute("COMMIT")
        except BaseException:
            if self.con.in_transaction:
                self.con.execute("ROLLBACK")
            raise

    def _insert_starts(self, key: tuple, starts: list, first: int) -> None:
        self.con.executemany(
            "INSERT INTO starts(config, target, idx, kind, status, success, cost, iterations, seconds, "
            "seconds_function_evals) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
            [
                (*key, first + i, s["kind"], s["status"], int(bool(s["success"])), s.get("cost"), s.get("iterations"),
                 s.get("seconds"), s.get("seconds_function_evals"))
                for i, s in enumerate(starts)
            ],
        )

    def replace_result(self, rec: "dict | SolutionRecord") -> None:
        """Replace a finished task's result by a better one found later (see :mod:`.repair`), in one transaction.

        The task's columns and trajectory take ``rec``'s values; ``rec["starts"]``
        are appended after the task's existing start rows, so every start ever
        tried stays on record. ``rec`` is a :class:`SolutionRecord` or its row, as for :meth:`write_result`.
        The task's ``peak_memory_mb`` becomes the larger of the stored and ``rec``'s (the task needed both solves).
        """
        rec, key = self._result_row(rec)
        with self._transaction():
            stored_peak = self.con.execute("SELECT peak_memory_mb FROM tasks WHERE config = ? AND target = ?",
                                           key).fetchone()
            peaks = [p for p in (stored_peak[0] if stored_peak else None, rec.get("peak_memory_mb")) if p is not None]
            rec = {**rec, "peak_memory_mb": max(peaks) if peaks else None}
            replaced = self._set_result(
                rec, key, "done", "solve_seconds = COALESCE(solve_seconds, 0) + ?, worker = ?, error = NULL, finished_at = ?",
                (rec.get("solve_seconds") or 0.0, rec.get("worker"), now()),
            )
            if not replaced:
                raise StoreError(f"{self.path}: task {key} has no finished result to replace")
            (first,) = self.con.execute(
                "SELECT COALESCE(MAX(idx) + 1, 0) FROM starts WHERE config = ? AND target = ?", key
            ).fetchone()
            self._insert_starts(key, rec.get("starts") or [], first=first)
            self.con.execute("DELETE FROM trajectories WHERE config = ? AND target = ?", key)
            self._insert_trajectory(key, rec)


def open_store(store: "str | Path | Store") -> Store:
    """``store`` if it is a :class:`Store`, else :meth:`Store.open` of the path."""
    return store if isinstance(store, Store) else Store.open(store)


def wait_for(path: str | Path, done: int, timeout: float = 60.0, interval: float = 0.1) -> int:
    """Poll ``path`` until at least ``done`` tasks are stored (for scripts and tests); returns the count."""
    deadline = time.monotonic() + timeout
    n = 0
    while time.monotonic() < deadline:
        try:
            with Store.open(path) as s:
                n = s.counts()["done"]
        except (StoreError, sqlite3.OperationalError):
            n = 0
        if n >= done:
            return n
        time.sleep(interval)
    raise TimeoutError(f"{path}: {n} < {done} tasks stored after {timeout} s")
