"""How long a prediction campaign will take, told before it starts (a rough rule, stated as one).

The estimate is Σ over the tasks still to solve of (starts per task) × (median seconds per
start at the task's link count) × (0.004 s / dt), divided by the workers working at once.

The medians (:data:`MEASURED_S_PER_START`) are the benchmarks' (``benchmarks/README.md``,
seventh session, measured 2026-12-17; the momentum column of "s/start implicit → momentum"):
uniform tails of n = 1–6 links, the default solver, the study grid dt = 0.004 s, one `zero`
start per target on targets 0–9, one core each. What the rule leaves out, and the text says:

* a measured (non-uniform) tail is timed as the uniform tail of the same link count;
* other grids scale by 0.004/dt (about the number of intervals; iterations and the NLP's
  sparsity change too, so it is rough);
* other starts (feasible, line, random) are timed as a zero start (they often take longer);
* above n = 6 links nothing was measured: the estimate is *unknown* (a 20-link chain did not
  converge in 10 minutes per start, see the README's Predict section);
* NLP build time (seconds, once per worker and configuration) and a busy machine are not counted.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

#: Median seconds per start at uniform n links (default solver, dt 0.004 s, zero start), benchmarks/README.md.
MEASURED_S_PER_START = {1: 1.20, 2: 3.50, 3: 8.74, 4: 17.58, 5: 30.98, 6: 52.01}
#: The grid the medians were measured on, s.
MEASURED_DT = 0.004
#: Where and when.
MEASURED_SOURCE = "benchmarks/README.md, medians measured 2026-12-17 at uniform n = 1–6, default solver, dt = 0.004 s"
#: What is known of a long chain's time per start (no median: single measurements), said when the estimate is unknown.
LONG_CHAIN_MEASURED = ("measured once: 22 vertebrae in the smooth basis with 3 modes and self-collision rows, "
                       "10.5 min per start at dt = 0.004 s (2026-12-18, one core of a loaded machine; README, 'Long chains')")


@dataclass(frozen=True)
class RunEstimate:
    """The estimated time of a prediction campaign.

    Attributes
    ----------
    tasks : int
        Tasks (configuration × target) still to solve.
    stored : int
        Tasks of the campaign already in the store (skipped: a resume).
    starts : int
        Starts (IPOPT solves) per task.
    dt : float
        The grid's time step, s.
    scale : float
        0.004 / dt, the rough grid rule applied to the medians.
    tasks_by_links : dict
        Tasks still to solve per link count n.
    serial_seconds : float or None
        Σ starts × median s/start × scale over the tasks to solve, one core; None when some
        link count has no measured median (n > 6).
    workers : int or None
        Workers solving at once (None: a Dask cluster of unknown size).
    seconds : float or None
        ``serial_seconds`` / min(workers, tasks): the wall-time estimate, s.
    unknown_links : tuple of int
        Link counts of the tasks to solve without a measured median.
    """

    tasks: int
    stored: int
    starts: int
    dt: float
    scale: float
    tasks_by_links: dict
    serial_seconds: float | None
    workers: int | None
    seconds: float | None
    unknown_links: tuple[int, ...]

    def to_dict(self) -> dict:
        return {**asdict(self), "tasks_by_links": {str(k): v for k, v in self.tasks_by_links.items()},
                "source": MEASURED_SOURCE}

    def text(self) -> str:
        """Two or three lines for the terminal, printed before the run starts."""
        head = f"estimate: {self.tasks} task(s) to solve" + (f" ({self.stored} already stored, skipped)" if self.stored else "")
        head += f" × {self.starts} start(s) each"
        if not self.tasks:
            return f"estimate: nothing to solve ({self.stored} task(s) already stored)"
        if self.serial_seconds is None:
            n = ", ".join(map(str, self.unknown_links))
            return (f"{head}: time unknown (no measured median above n = {max(MEASURED_S_PER_START)} links; "
                    f"this run has n = {n}; long chains may not converge within --max-wall-time per start; "
                    f"{LONG_CHAIN_MEASURED})")
        where = (f"≈ {duration(self.seconds)} with {self.workers} worker(s)" if self.workers
                 else f"≈ {duration(self.serial_seconds)} of solving on one core (divide by the cluster's workers)")
        rule = (f"per start: {', '.join(f'{MEASURED_S_PER_START[n]:g} s at n = {n}' for n in sorted(self.tasks_by_links))}"
                f" ({MEASURED_SOURCE})")
        grid = "" if self.scale == 1 else f"; × {self.scale:.3g} for dt = {self.dt:g} s (0.004/dt, a rough rule)"
        return (f"{head}: {where}\n  {rule}{grid}; NLP builds and a busy machine not counted, "
                "measured tails timed as uniform ones of the same n")


def duration(seconds: float) -> str:
    """``"40 s"``, ``"3.5 min"``, ``"2.1 h"``."""
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.1f} min"
    return f"{seconds / 3600:.1f} h"


def estimate_run(spec, stored: set | frozenset = frozenset(), workers: int | None = None) -> RunEstimate:
    """The :class:`RunEstimate` of campaign ``spec`` (a :class:`~tailmorph.campaign.spec.CampaignSpec`) with the
    ``(config, target)`` keys in ``stored`` already solved, on ``workers`` local workers (None: unknown)."""
    by_links: dict[int, int] = {}
    serial, unknown = 0.0, set()
    scale = MEASURED_DT / spec.grid.dt
    n_starts = len(spec.starts)
    for task in spec.tasks():
        if (task.config, task.target) in stored:
            continue
        config = spec.configuration(task.config)
        n = config.n_links
        by_links[n] = by_links.get(n, 0) + 1
        starts = len(config.starts) if config.starts else n_starts
        if n in MEASURED_S_PER_START:
            serial += starts * MEASURED_S_PER_START[n] * scale
        else:
            unknown.add(n)
    todo = sum(by_links.values())
    serial_s = None if unknown else serial
    seconds = serial_s / min(workers, todo) if serial_s is not None and workers and todo else (0.0 if not todo else None)
    return RunEstimate(tasks=todo, stored=spec.n_tasks - todo, starts=n_starts, dt=spec.grid.dt, scale=scale,
                       tasks_by_links=dict(sorted(by_links.items())), serial_seconds=serial_s, workers=workers,
                       seconds=seconds, unknown_links=tuple(sorted(unknown)))
