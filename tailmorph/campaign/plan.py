"""How long a campaign will take and how many workers fit in memory: ``tailmorph campaign plan``.

Per configuration the time of one start is the median of a store's own
finished tasks of that configuration (``wall_seconds / n_starts``, which
includes validation and metrics) where a store with such tasks is given, and
otherwise the table of measured medians for the spec's chain (:func:`measured_for`):
:data:`MEASURED` for the study's full model, :data:`MEASURED_BASIS` for the
smooth joint-space basis with 3 modes per plane (IPOPT seconds per start, without
validation: a lower bound). The tasks still to run are
scheduled in spec order on the workers, each task to the worker free first
(the runner submits them so), and a worker builds a configuration's NLP the
first time it meets it. Memory: each stored result records its worker's peak
resident memory (``peak_memory_mb``); the largest over the spec's
configurations decides how many workers fit.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass, field

import pandas as pd

from ..model.basis import ChainModel
from ..trajopt.options import TIME_LIMIT_SETTING
from .spec import CampaignSpec, load_spec

__all__ = ["MeasuredMedians", "MEASURED", "MEASURED_BASIS", "measured_for", "CampaignPlan", "plan_campaign"]


@dataclass(frozen=True)
class MeasuredMedians:
    """Measured median IPOPT seconds per start and NLP build seconds per (lengths_mode, n_links), with where they come from."""

    date: str
    source: str
    conditions: str
    #: ``(lengths_mode, n_links, seconds per start, build seconds)``
    rows: tuple[tuple[str, int, float, float], ...]
    #: Grid and solver they were measured with: dt (s), duration (s); solver settings other than time limits are the defaults.
    dt: float = 0.004
    duration: float = 0.5
    #: The chain (joint-space basis) they were measured in, and whether the tail's self-collision rows were on.
    chain: ChainModel = ChainModel()
    self_collision: bool = False

    def __post_init__(self) -> None:
        keys = [(m, k) for m, k, _, _ in self.rows]
        if len(set(keys)) != len(keys):
            raise ValueError(f"measured medians of {self.date}: a (lengths_mode, n_links) row given twice")

    @property
    def by_key(self) -> dict[tuple[str, int], tuple[float, float]]:
        """(lengths_mode, n_links) → (median seconds per start, build seconds)."""
        return {(m, k): (s, b) for m, k, s, b in self.rows}

    @property
    def seconds_per_start(self) -> dict[tuple[str, int], float]:
        """(lengths_mode, n_links) → median seconds per start."""
        return {key: s for key, (s, _) in self.by_key.items()}

    def by_mode(self, lengths_mode: str) -> dict[int, float]:
        """n_links → median seconds per start of the rows of ``lengths_mode``."""
        return {n: s for (mode, n), s in self.seconds_per_start.items() if mode == lengths_mode}

    @property
    def uniform(self) -> dict[int, float]:
        """n_links → median seconds per start of the equal-length rows (the ones other tails are timed by)."""
        return self.by_mode("uniform")

    def frame(self) -> pd.DataFrame:
        return pd.DataFrame(self.rows, columns=["lengths_mode", "n_links", "seconds_per_start", "build_seconds"])

    def lookup(self, mode: str, n: int) -> tuple[float, float] | None:
        """(seconds per start, build seconds); an ``explicit`` design times as the ``uniform`` chain of its n."""
        return self.by_key.get(("uniform" if mode == "explicit" else mode, n))


#: The one table of measured per-configuration medians (zero start, study grid, default solver).
MEASURED = MeasuredMedians(
    date="2026-12-17",
    source="benchmarks/README.md, 'Seventh session' (rows: benchmarks/runs/2026-12-17/session7/momentum_uniform.csv "
           "and momentum_variable.csv; build: the largest of the configuration's 10 targets)",
    conditions="dt 0.004 s, 0.5 s trial, zero start, 10 default targets, the default solver (conserved-momentum dynamics, "
               "warm barrier), 300 s per start, one core each on a 2-core machine with both cores busy",
    rows=(("uniform", 1, 1.20, 4.1), ("uniform", 2, 3.50, 9.6), ("uniform", 3, 8.74, 17.2), ("uniform", 4, 17.58, 32.0),
          ("uniform", 5, 30.98, 48.7), ("uniform", 6, 52.01, 65.0),
          ("variable", 1, 1.50, 5.5), ("variable", 2, 8.92, 11.8), ("variable", 3, 18.25, 27.7), ("variable", 4, 29.08, 42.1),
          ("variable", 5, 45.01, 58.5), ("variable", 6, 59.32, 110.7)),
)

#: Medians of per-vertebra tails in the smooth basis (``predict --per-vertebra``'s default chain): equal lengths from
#: the benchmark on idle cores; optimised lengths from the vertebrae campaigns on busy cores (the conditions say both).
MEASURED_BASIS = MeasuredMedians(
    date="2026-12-24",
    source="benchmarks/README.md, 'Long chains in the joint-space basis' (rows: benchmarks/runs/2026-12-24/"
           "basis_n20_m3_10targets.csv and basis_n30_m3_5targets.csv); optimised lengths: the vertebrae and "
           "vertebrae30 campaigns (benchmarks/runs/2026-12-24/vertebrae20_30_results.sqlite.xz and "
           "vertebrae30_results.sqlite.xz, converged starts, read together by load_combined)",
    conditions="smooth basis with 3 modes per plane, motors, self-collision rows, dt 0.004 s, 0.5 s trial, zero start, "
               "default targets 0-9 (equal, n = 20) and 0-4 (otherwise), validation on; equal lengths on one otherwise "
               "idle core each, optimised lengths (5 starts at n = 20, 3 at n = 30) as 2 campaign workers on 2 shared "
               "cores, partly beside other work (there equal 20-vertebra starts took a median 124 s against the "
               "idle-core 73 s, so the optimised rows overstate an idle core's time)",
    rows=(("uniform", 20, 73.2, 3.3), ("uniform", 30, 156.1, 6.4),
          ("variable", 20, 2558.8, 26.9), ("variable", 30, 5967.0, 104.3)),
    chain=ChainModel("smooth", 3, "motors"),
    self_collision=True,
)


def measured_for(chain: ChainModel) -> MeasuredMedians | None:
    """The measured medians of ``chain``: :data:`MEASURED` (the full model), :data:`MEASURED_BASIS`, or None."""
    return next((m for m in (MEASURED, MEASURED_BASIS) if m.chain == chain), None)


def _solver_key(solver) -> dict:
    """The solver settings but the time limit (:data:`~tailmorph.trajopt.options.TIME_LIMIT_SETTING`, ignored when
    comparing with :data:`MEASURED`)."""
    return {k: v for k, v in solver.flat_dict().items() if k != TIME_LIMIT_SETTING}


def _differences(spec: CampaignSpec, c, medians: MeasuredMedians) -> list[str]:
    """How configuration ``c`` of ``spec`` differs from the conditions of ``medians``."""
    from ..trajopt.problem import SolverOptions

    p = spec.problem_for(c, spec.targets[0])
    out = []
    if (p.grid.dt, p.grid.duration) != (medians.dt, medians.duration):
        out.append(f"grid dt {p.grid.dt:g} s, {p.grid.duration:g} s (measured at {medians.dt:g} s, {medians.duration:g} s)")
    if p.collision.self_collision != medians.self_collision:
        out.append(f"self-collision rows {'on' if p.collision.self_collision else 'off'} (measured "
                   f"{'with' if medians.self_collision else 'without'})")
    default = _solver_key(SolverOptions())
    changed = sorted(k for k, v in _solver_key(p.solver).items() if default.get(k) != v)
    if changed:
        out.append("solver " + ", ".join(changed) + " not the default")
    return out


@dataclass
class CampaignPlan:
    """What :func:`plan_campaign` projects: ``table`` (one row per configuration) and the totals.

    ``table`` columns: ``config, lengths_mode, n_links, tasks, to_run, starts, seconds_per_start, build_seconds,
    source, peak_memory_mb, core_hours`` (of the tasks to run). ``wall_hours`` is on ``workers`` workers: the
    cores, or fewer when ``memory_gb`` holds fewer workers' peak memory (``workers_fit``).
    """

    spec_name: str
    cores: int
    memory_gb: float | None
    table: pd.DataFrame
    workers: int
    workers_fit: int | None
    peak_memory_mb: float | None
    core_hours: float
    wall_hours: float
    store: str | None = None
    notes: list[str] = field(default_factory=list)

    def to_frame(self) -> pd.DataFrame:
        return self.table.copy()

    def to_dict(self) -> dict:
        d = {k: getattr(self, k) for k in ("spec_name", "cores", "memory_gb", "workers", "workers_fit", "peak_memory_mb",
                                           "core_hours", "wall_hours", "store", "notes")}
        d["table"] = self.table.to_dict(orient="records")
        return d

    def __str__(self) -> str:
        t = self.table
        head = (f"plan for campaign {self.spec_name!r}: {int(t['tasks'].sum())} tasks, {int(t['to_run'].sum())} to run"
                + (f" (store {self.store})" if self.store else "") + f", on {self.cores} core(s)"
                + (f" and {self.memory_gb:g} GB" if self.memory_gb is not None else ""))
        with pd.option_context("display.width", 250, "display.max_columns", 20, "display.max_colwidth", 60):
            body = t.to_string(index=False, float_format=lambda x: f"{x:.4g}")
        lines = [head, "", body, "",
                 f"total: {self.core_hours:.2f} core-hours; projected wall time {self.wall_hours:.2f} h on "
                 f"{self.workers} worker(s) (tasks in spec order, each to the worker free first; the NLP built once per "
                 "configuration per worker)"]
        if self.peak_memory_mb is None:
            lines.append("memory: no stored peak_memory_mb for these configurations (run some tasks with --store, then "
                         "plan with that store)")
        else:
            fit = (f"{self.workers_fit} worker(s) fit in {self.memory_gb:g} GB" if self.memory_gb is not None
                   else "give --memory GB to count the workers that fit")
            lines.append(f"memory: the largest stored worker peak is {self.peak_memory_mb:.0f} MB: {fit}")
        lines += [f"note: {n}" for n in self.notes]
        return "\n".join(lines)


def _schedule(durations: list[tuple[str, float]], builds: dict[str, float], workers: int) -> float:
    """Makespan (s) of tasks ``(config, seconds)`` in order, each to the worker free first, plus a build per new config."""
    free = [(0.0, w) for w in range(workers)]
    built: list[set] = [set() for _ in range(workers)]
    end = 0.0
    for config, seconds in durations:
        t, w = heapq.heappop(free)
        if config not in built[w]:
            seconds += builds[config]
            built[w].add(config)
        t += seconds
        end = max(end, t)
        heapq.heappush(free, (t, w))
    return end


def _store_timings(store, spec: CampaignSpec) -> tuple[dict, dict, set | None, str]:
    """Per configuration of ``spec`` with finished tasks in ``store`` (same definition, grid and solver):
    (median wall s/start, tasks used, median nonzero build s), peak MB; the store's pending tasks if it is this spec's."""
    from .load import load, load_provenance
    from .store import open_store

    s = open_store(store)
    try:
        stored, frame = s.spec(), load(s)
        frame = frame.merge(load_provenance(s)[["config", "target", "peak_memory_mb"]], on=["config", "target"], how="left")
        pending = s.pending() if stored.hash == spec.hash else None  # hashed as this tailmorph reads it
        path = str(s.path)
    finally:
        if s is not store:
            s.close()
    same_setup = (stored.grid == spec.grid and _solver_key(stored.solver) == _solver_key(spec.solver))
    timings, peaks = {}, {}
    for c in spec.configurations:
        try:
            mine = stored.configuration(c.name)
        except KeyError:
            continue
        if not same_setup or mine.to_dict(labels=False) != c.to_dict(labels=False):
            continue
        rows = frame.loc[frame["config"] == c.name]
        if "peak_memory_mb" in rows and rows["peak_memory_mb"].notna().any():
            peaks[c.name] = float(rows["peak_memory_mb"].max())
        rows = rows.loc[(rows["n_starts"] > 0) & rows["wall_seconds"].notna()]
        if len(rows):
            builds = rows.loc[rows["build_seconds"] > 0, "build_seconds"]
            timings[c.name] = (float((rows["wall_seconds"] / rows["n_starts"]).median()), len(rows),
                               float(builds.median()) if len(builds) else None)
    return timings, peaks, pending, path


def plan_campaign(spec: "CampaignSpec | str", cores: int, memory_gb: float | None = None, store=None) -> CampaignPlan:
    """Project the wall time of ``spec`` on ``cores`` cores (and the workers that fit in ``memory_gb`` GB).

    ``store`` (optional): a results store whose finished tasks time their configurations (used for the
    configurations it defines alike, under the same grid and solver) and, when it is this spec's store,
    whose pending tasks are the ones to run. Raises ValueError for ``cores < 1`` or ``memory_gb <= 0``.
    """
    spec = load_spec(spec)
    if not isinstance(cores, int) or cores < 1:
        raise ValueError(f"cores must be an integer >= 1, got {cores!r}")
    if memory_gb is not None and not memory_gb > 0:
        raise ValueError(f"memory must be > 0 GB, got {memory_gb!r}")
    timings, peaks, pending, path = _store_timings(store, spec) if store is not None else ({}, {}, None, None)
    rows, durations, builds, notes = [], [], {}, []
    unknown = []
    medians = measured_for(spec.chain)
    for c in spec.configurations:
        p = spec.problem_for(c, spec.targets[0])
        starts = len(p.starts)
        measured = medians.lookup(c.lengths_mode, c.n_links) if medians else None
        if c.name in timings:
            per_start, used, build = timings[c.name]
            build = build if build is not None else (measured[1] if measured else 0.0)
            source = f"store: median wall s/start of {used} task(s)"
        elif measured:
            per_start, build = measured
            source = f"measured {medians.date} (IPOPT s/start)"
            diffs = _differences(spec, c, medians)
            if diffs:
                source += "; differs: " + "; ".join(diffs)
            if c.lengths_mode == "explicit":
                source += f"; as uniform-{c.n_links}"
        else:
            per_start = build = float("nan")
            source = "no measurement"
            unknown.append(c.name)
        to_run = [t for t in spec.targets if pending is None or (c.name, int(t.target_id)) in pending]
        seconds = starts * per_start
        if not math.isnan(seconds):
            durations += [(c.name, seconds)] * len(to_run)
            builds[c.name] = build
        rows.append(dict(config=c.name, lengths_mode=c.lengths_mode, n_links=c.n_links, tasks=len(spec.targets),
                         to_run=len(to_run), starts=starts, seconds_per_start=per_start, build_seconds=build,
                         source=source, peak_memory_mb=peaks.get(c.name, float("nan")),
                         core_hours=len(to_run) * seconds / 3600.0))
    table = pd.DataFrame(rows)
    known = [v for v in peaks.values()]
    peak = max(known) if known else None
    fit = int(memory_gb * 1024 // peak) if (peak and memory_gb is not None) else None
    workers = max(1, min(cores, fit)) if fit is not None else cores
    if fit == 0:
        notes.append(f"one worker's peak ({peak:.0f} MB) exceeds {memory_gb:g} GB: even one worker may be killed")
    if any(not str(s).startswith("store") for s in table["source"]):
        table_used = medians or MEASURED
        notes.append(f"measured medians: {table_used.source}; {table_used.conditions}. They are IPOPT time per start "
                     "without validation, so a lower bound of a task's wall time")
    if unknown:
        notes.append(f"no measurement for {', '.join(unknown)}: left out of the totals")
    wall = _schedule(durations, builds, workers) / 3600.0 if durations else 0.0
    return CampaignPlan(spec.name, cores, memory_gb, table, workers, fit, peak,
                        float(table["core_hours"].sum(skipna=True)), wall, path, notes)
