"""Reference results shipped with the package: a finished campaign as one compact table, loaded without solving.

A reference table is built from a finished campaign store by :func:`build`
(``python -m tailmorph.reference build --store STORE``) into the package-data
folder ``tailmorph/data/reference/``:

``<name>.parquet``
    one row per (configuration, target): every column of
    :func:`tailmorph.campaign.load.load` (status, success, cost, lengths, tip
    speed, effort-limit activity, the validation figures, timings, …) plus
    ``joint_effort`` (per-joint effort of a kept result, N²·m²·s, base first;
    None when it failed), the code that solved it (:data:`CODE_COLUMNS`) and
    ``peak_memory_mb`` (the worker's peak resident memory, MB).
``<name>.json``
    how it was made (:func:`store_metadata`): the spec it came from, the
    command, the code mix, the dates of the first and last result, the wall
    time while tasks ran, the core-hours, the hosts, and whether the store was
    complete (a store with pending tasks is refused unless
    ``allow_incomplete=True``; its metadata then says ``"incomplete: k of n tasks"``).
``<name>.md``
    the same, for a reader (:func:`render_sheet`).

:func:`study` returns the results frame with exactly the columns of
:func:`~tailmorph.campaign.load.load`, so every function of
:mod:`tailmorph.stats` takes it; :func:`load_reference` gives the effort and
lengths tables too. While no table is shipped, both raise
:class:`ReferenceNotShipped`, naming the folder.
"""

from __future__ import annotations

import hashlib
import json
import os
import platform
from dataclasses import dataclass
from datetime import datetime, timezone
from importlib import resources
from pathlib import Path

import numpy as np
import pandas as pd

from .provenance import code_provenance, describe
from .schema import KEY_COLUMNS

__all__ = ["DEFAULT_NAME", "CODE_COLUMNS", "Reference", "ReferenceNotShipped", "IncompleteStoreError", "reference_dir",
           "code_by_task", "build", "load_reference", "study", "store_metadata", "render_sheet"]

#: The reference table of the study at full power (the ``study100`` preset).
DEFAULT_NAME = "study100"
#: Layout version of the files :func:`build` writes.
FORMAT_VERSION = 1
#: Provenance dict key → column of the reference table (and of :func:`code_by_task`).
CODE_COLUMNS = {"version": "code_version", "commit": "code_commit", "sources": "code_sources"}
#: Columns of the table beyond :func:`~tailmorph.campaign.load.load`'s.
EXTRA_COLUMNS = (*CODE_COLUMNS.values(), "peak_memory_mb", "joint_effort")


class ReferenceNotShipped(FileNotFoundError):
    """No reference table of that name is in the folder (none is shipped yet, or the name is wrong)."""


class IncompleteStoreError(ValueError):
    """:func:`build` was given a store with pending tasks (pass ``allow_incomplete=True`` to build anyway)."""


def reference_dir() -> Path:
    """The package-data folder of the shipped reference tables (``tailmorph/data/reference``)."""
    return Path(str(resources.files("tailmorph").joinpath("data", "reference")))


def _paths(name: str, folder) -> dict[str, Path]:
    folder = Path(folder) if folder is not None else reference_dir()
    return {ext: folder / f"{name}.{ext}" for ext in ("parquet", "json", "md")}


# ------------------------------------------------------------------ from a store
def code_by_task(store) -> pd.DataFrame:
    """``config, target`` and :data:`CODE_COLUMNS` of every finished task (NaN where unrecorded), spec order."""
    from .campaign.load import load_provenance

    frame = load_provenance(store)
    codes = [c or {} for c in frame["code"]]
    out = frame[["config", "target"]].astype({"target": int}).reset_index(drop=True)
    for key, col in CODE_COLUMNS.items():
        out[col] = [c.get(key, np.nan) if c.get(key) is not None else np.nan for c in codes]
    return out


def _reference_frame(s) -> pd.DataFrame:
    """The results of open store ``s`` with :data:`EXTRA_COLUMNS` (torso drift filled where an old record lacks it)."""
    from .campaign.load import load, with_torso_drift

    from .campaign.load import load_effort, load_provenance

    results = with_torso_drift(load(s), s)
    extra = code_by_task(s)
    extra["peak_memory_mb"] = load_provenance(s)["peak_memory_mb"].to_numpy()  # NaN in older stores
    per_joint = load_effort(s).sort_values(["config", "target", "joint"])
    effort = {(c, int(t)): [float(e) for e in g["effort"]] for (c, t), g in per_joint.groupby(["config", "target"], sort=False)}
    extra["joint_effort"] = [effort.get((c, int(t))) for c, t in zip(extra["config"], extra["target"])]
    return results.merge(extra, on=["config", "target"], how="left", validate="one_to_one")


def _active_hours(start: np.ndarray, end: np.ndarray) -> float:
    """Length of the union of the intervals [start, end] (s → h): the time while at least one task ran."""
    total, reach = 0.0, -np.inf
    for a, b in sorted(zip(start, end)):
        if b <= reach:
            continue
        total += b - max(a, reach)
        reach = b
    return total / 3600.0


def _code_mix(frame: pd.DataFrame) -> list[dict]:
    """``[{"version", "commit", "sources", "tasks"}]`` of the rows of ``frame``, most tasks first (None: unrecorded)."""
    cols = list(CODE_COLUMNS.values())
    counts = frame.groupby(cols, dropna=False, sort=False).size().sort_values(ascending=False, kind="stable")
    return [{**{k: (None if pd.isna(v) else v) for k, v in zip(CODE_COLUMNS, key)}, "tasks": int(n)}
            for key, n in counts.items()]


def _machine() -> str:
    mem = ""
    try:
        mem = f", {os.sysconf('SC_PAGE_SIZE') * os.sysconf('SC_PHYS_PAGES') / 2**30:.0f} GB RAM"
    except (ValueError, OSError, AttributeError):  # pragma: no cover - not POSIX
        pass
    return f"{platform.system()} {platform.machine()}, {os.cpu_count()} CPUs{mem}, Python {platform.python_version()}"


def store_metadata(s, frame: pd.DataFrame, command: str | None = None, machine: str | None = None) -> dict:
    """How a reference table was made, from open store ``s`` and its :func:`_reference_frame` ``frame``."""
    from .campaign.load import load

    meta, counts = s.meta(), s.counts()
    raw = load(s)
    end = pd.to_datetime(raw["finished_at"], utc=True, format="ISO8601")
    wall = pd.to_numeric(raw["wall_seconds"], errors="coerce").fillna(0.0)
    start = end - pd.to_timedelta(wall, unit="s")
    zero = pd.Timestamp(0, tz="UTC")
    seconds = [(t - zero).dt.total_seconds().to_numpy() for t in (start, end)]
    repaired = int(frame["best_start"].fillna("").str.startswith("continuation(").sum())
    store_name = Path(s.path).name
    default_command = f"tailmorph campaign run {meta.get('spec_name')} --store {store_name}"
    if repaired:
        default_command += f" && tailmorph campaign repair --store {store_name}"
    complete = counts["pending"] == 0
    return {
        "format_version": FORMAT_VERSION,
        "name": None,  # set by build
        "complete": complete,
        "tasks": f"{'complete' if complete else 'incomplete'}: {counts['done']} of {counts['total']} tasks",
        "tasks_done": counts["done"], "tasks_total": counts["total"], "tasks_kept": int(frame["success"].sum()),
        "spec_name": meta.get("spec_name"), "spec_hash": meta.get("spec_hash"),
        "spec": json.loads(meta["spec_json"]),
        "store": store_name, "store_created": meta.get("created"),
        "command": command or default_command,
        "repaired_results": repaired,
        "first_result": end.min().isoformat() if len(end) else None,
        "last_result": end.max().isoformat() if len(end) else None,
        "wall_hours": round(_active_hours(*seconds), 3),
        "span_hours": round((end.max() - start.min()).total_seconds() / 3600.0, 3) if len(end) else 0.0,
        "core_hours": round(float(wall.sum()) / 3600.0, 3),
        "hosts": sorted({str(w).rsplit(":", 1)[0] for w in raw["worker"].dropna()}),
        "worker_processes": int(raw["worker"].nunique()),
        "max_peak_memory_mb": float(frame["peak_memory_mb"].max()) if frame["peak_memory_mb"].notna().any() else None,
        "code_mix": _code_mix(frame),
        "built": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "built_with": describe(code_provenance()),
        "machine": machine or _machine(),
        "results_columns": [c for c in frame.columns if c not in EXTRA_COLUMNS],
    }


def render_sheet(meta: dict) -> str:
    """The ``<name>.md`` sheet: how the table was made, for a reader."""
    code = "\n".join(f"  - {c['tasks']} task(s): {describe({k: c.get(k) for k in CODE_COLUMNS} if c.get('sources') else None)}"
                     for c in meta["code_mix"])
    return "\n".join([
        f"# Reference table `{meta['name']}`", "",
        f"{meta['tasks']} ({meta['tasks_kept']} kept) of campaign `{meta['spec_name']}` (spec hash "
        f"`{meta['spec_hash'][:12]}`; the spec is `spec` in `{meta['name']}.json`).", "",
        f"- command: `{meta['command']}`",
        f"- results stored from {meta['first_result']} to {meta['last_result']} (UTC)",
        f"- wall time while tasks ran: {meta['wall_hours']:.2f} h (first start to last result: {meta['span_hours']:.2f} h); "
        f"worker time: {meta['core_hours']:.2f} core-hours (tasks' wall seconds; `campaign repair`'s continuation "
        f"solves not included; {meta['repaired_results']} result(s) replaced by it)",
        f"- host(s): {', '.join(meta['hosts']) or 'unrecorded'}; {meta['worker_processes']} worker process(es); "
        f"largest worker peak memory " + (f"{meta['max_peak_memory_mb']:.0f} MB" if meta["max_peak_memory_mb"] else "unrecorded") + "",
        f"- code that solved the results:\n{code}",
        f"- built {meta['built']} with {meta['built_with']} on {meta['machine']}, from store `{meta['store']}`",
        "", "Load it with `tailmorph.reference.study()` (the columns of `tailmorph.campaign.load`), print its findings "
        "with `tailmorph findings --reference`.", "",
    ])


def build(store, folder=None, name: str | None = None, allow_incomplete: bool = False, command: str | None = None,
          machine: str | None = None) -> list[Path]:
    """Write the reference table of a finished campaign store (``<name>.parquet``, ``.json``, ``.md``) into ``folder``.

    Parameters
    ----------
    store : path or Store
        A campaign results store.
    folder : path, optional
        Where to write (default :func:`reference_dir`, the package data).
    name : str, optional
        Table name (default: the store's campaign name, e.g. ``study100``).
    allow_incomplete : bool
        Build from a store with pending tasks too; its metadata then says ``"incomplete: k of n tasks"``.
    command, machine : str, optional
        How the campaign was run and on what (defaults: the canonical run command, plus ``campaign
        repair`` when results were repaired; this machine's description).

    Raises
    ------
    IncompleteStoreError
        The store has pending tasks and ``allow_incomplete`` is False.
    """
    from .campaign.store import open_store

    s = open_store(store)
    try:
        counts = s.counts()
        if counts["pending"] and not allow_incomplete:
            raise IncompleteStoreError(
                f"{s.path}: {counts['pending']} of {counts['total']} tasks are still pending; a reference table is built "
                "from a finished campaign (resume it with `tailmorph campaign run`), or pass --allow-incomplete")
        frame = _reference_frame(s)
        meta = store_metadata(s, frame, command=command, machine=machine)
    finally:
        if s is not store:
            s.close()
    name = name or meta["spec_name"]
    paths = _paths(name, folder)
    paths["parquet"].parent.mkdir(parents=True, exist_ok=True)
    frame.to_parquet(paths["parquet"], index=False)
    meta["name"] = name
    meta["table"] = paths["parquet"].name
    meta["table_sha256"] = hashlib.sha256(paths["parquet"].read_bytes()).hexdigest()
    paths["json"].write_text(json.dumps(meta, indent=1) + "\n")
    paths["md"].write_text(render_sheet(meta))
    return [paths["parquet"], paths["json"], paths["md"]]


# ------------------------------------------------------------------ loading
@dataclass(frozen=True)
class Reference:
    """A loaded reference table: ``results`` (the columns of :func:`~tailmorph.campaign.load.load`), ``effort``
    and ``lengths`` (as ``load_effort`` / ``load_lengths``), ``code`` (``config, target`` + :data:`CODE_COLUMNS`),
    ``meta`` (the ``.json``)."""

    name: str
    results: pd.DataFrame
    effort: pd.DataFrame
    lengths: pd.DataFrame
    code: pd.DataFrame
    meta: dict
    location: str = "shipped in `tailmorph/data/reference/`"

    def describe(self) -> str:
        """One paragraph: what the table holds and how it was made (the findings print it first)."""
        m = self.meta
        flag = "" if m["complete"] else " (NOT the finished campaign)"
        return (f"Reference table `{self.name}` ({self.location}): {m['tasks']}{flag}, "
                f"{m['tasks_kept']} kept, of campaign `{m['spec_name']}` (spec `{m['spec_hash'][:12]}`), made by "
                f"`{m['command']}`; results stored {m['first_result'][:10]} to {m['last_result'][:10]}, "
                f"{m['wall_hours']:.1f} h of wall time while tasks ran, {m['core_hours']:.1f} core-hours, on "
                f"{', '.join(m['hosts']) or 'unrecorded hosts'} ({m['machine']}).")


def load_reference(name: str | None = None, folder=None) -> Reference:
    """The reference table ``name`` (default :data:`DEFAULT_NAME`) from ``folder`` (default: the package data).

    Raises
    ------
    ReferenceNotShipped
        ``folder`` has no ``<name>.parquet`` and ``<name>.json``.
    ValueError
        The files are there but do not belong together (another layout version, a table that is not the one
        the metadata describes).
    """
    from .campaign.load import read_table

    name = name or DEFAULT_NAME
    paths = _paths(name, folder)
    missing = [p.name for k, p in paths.items() if k != "md" and not p.is_file()]
    if missing:
        raise ReferenceNotShipped(
            f"no reference table {name!r} is shipped with this tailmorph: {paths['json'].parent} has no "
            f"{' and no '.join(missing)}. A reference table is built from a finished `{name}` campaign "
            "(python -m tailmorph.reference build --store STORE); until then read a store: "
            "tailmorph findings --store STORE")
    meta = json.loads(paths["json"].read_text())
    if meta.get("format_version") != FORMAT_VERSION:
        raise ValueError(f"{paths['json']}: format_version {meta.get('format_version')!r}, this tailmorph reads "
                         f"{FORMAT_VERSION}")
    digest = hashlib.sha256(paths["parquet"].read_bytes()).hexdigest()
    if digest != meta.get("table_sha256"):
        raise ValueError(f"{paths['parquet']}: its SHA-256 is not the one {paths['json'].name} records; rebuild both")
    frame = read_table(paths["parquet"])
    results = frame[meta["results_columns"]].copy()
    code = frame[["config", "target", *CODE_COLUMNS.values()]].copy()
    effort = pd.DataFrame(
        [(*key, j, float(e)) for key, efforts, ok in zip(frame[list(KEY_COLUMNS)].itertuples(index=False, name=None),
                                                         frame["joint_effort"], frame["success"])
         if ok and efforts is not None for j, e in enumerate(efforts, start=1)],
        columns=[*KEY_COLUMNS, "joint", "effort"]).astype({"n_links": int, "target": int, "joint": int, "effort": float})
    lengths = pd.DataFrame(
        [(r.config, r.n_links, r.lengths_mode, r.target, r.success, i, float(x))
         for r in results.itertuples() for i, x in enumerate(r.lengths, start=1)],
        columns=[*KEY_COLUMNS, "success", "link", "length"])
    here = paths["json"].parent
    location = (Reference.location if folder is None or here.resolve() == reference_dir().resolve()
                else f"from `{here.name}/`")
    return Reference(name, results, effort, lengths, code, meta, location)


def study(name: str | None = None, folder=None) -> pd.DataFrame:
    """The shipped study's results, one row per (configuration, target), the columns of
    :func:`tailmorph.campaign.load.load` (see :func:`load_reference`)."""
    return load_reference(name, folder).results


# ------------------------------------------------------------------ command line
def main(argv=None) -> int:
    """``python -m tailmorph.reference build --store STORE [--out DIR] [--name NAME] [--allow-incomplete]``."""
    import argparse

    p = argparse.ArgumentParser(prog="python -m tailmorph.reference", description=__doc__.split("\n")[0])
    sub = p.add_subparsers(dest="command", required=True)
    b = sub.add_parser("build", help="build a reference table from a finished campaign store")
    b.add_argument("--store", required=True, type=Path, help="campaign results store (SQLite)")
    b.add_argument("--out", type=Path, default=None, help=f"folder (default: the package data, {reference_dir()})")
    b.add_argument("--name", default=None, help="table name (default: the store's campaign name)")
    b.add_argument("--allow-incomplete", action="store_true", help="build from a store with pending tasks too")
    b.add_argument("--run-command", default=None, help="how the campaign was run (default: the canonical command)")
    b.add_argument("--machine", default=None, help="what it ran on (default: this machine)")
    a = p.parse_args(argv)
    if not a.store.exists():
        p.error(f"--store: {a.store} not found")
    try:
        paths = build(a.store, a.out, a.name, a.allow_incomplete, a.run_command, a.machine)
    except IncompleteStoreError as exc:
        print(f"error: {exc}")
        return 2
    for path in paths:
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
