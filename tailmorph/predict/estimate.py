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
* above n = 6 links the full model was not measured (a 20-link chain did not converge in 10
  minutes per start, see the README's Predict section): the estimate is *unknown*, except for
  equal-length-like tails in the smooth basis with 3 modes per plane (``predict --per-vertebra``'s
  default) of 10–40 links, timed by :data:`MEASURED_BASIS_S_PER_START` (n = 20 and 30, self-collision
  rows) and the power law through those two medians (≈ n^1.87; outside 20–30 an extrapolation);
* NLP build time (seconds, once per worker and configuration) and a busy machine are not counted.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

from ..model.basis import ChainModel

#: Median seconds per start at uniform n links (default solver, dt 0.004 s, zero start), benchmarks/README.md.
MEASURED_S_PER_START = {1: 1.20, 2: 3.50, 3: 8.74, 4: 17.58, 5: 30.98, 6: 52.01}
#: The grid the medians were measured on, s.
MEASURED_DT = 0.004
#: Where and when.
MEASURED_SOURCE = "benchmarks/README.md, medians measured 2026-12-17 at uniform n = 1–6, default solver, dt = 0.004 s"
#: Median seconds per start of equal-length tails of n links in :data:`MEASURED_BASIS_CHAIN` with self-collision rows
#: (dt 0.004 s, zero start, validation on; 10 and 5 targets, one otherwise idle core each), benchmarks/README.md.
MEASURED_BASIS_S_PER_START = {20: 73.2, 30: 156.1}
#: The chain those medians were measured in: ``predict --per-vertebra``'s default.
MEASURED_BASIS_CHAIN = ChainModel("smooth", 3, "motors")
#: Link counts the basis power law is used for (measured at 20 and 30; 10–19 and 31–40 are extrapolations).
BASIS_RULE_LINKS = range(10, 41)
#: Where and when.
MEASURED_BASIS_SOURCE = ("benchmarks/README.md, 'Long chains in the joint-space basis': medians measured 2026-12-24 at "
                         "n = 20 and 30, smooth basis with 3 modes, self-collision rows, dt = 0.004 s")
#: What is known of other long chains' time per start, said when the estimate is unknown.
LONG_CHAIN_MEASURED = "the full model of a 20-link tail did not converge in 600 s per start (benchmarks/README.md)"


def seconds_per_start(n_links: int, chain: ChainModel = ChainModel(), variable_lengths: bool = False) -> float | None:
    """The measured (or, in the basis, interpolated) median seconds per start at dt 0.004 s; None where nothing was measured.

    The full model: :data:`MEASURED_S_PER_START` (n = 1–6). In :data:`MEASURED_BASIS_CHAIN` with fixed lengths and
    n in :data:`BASIS_RULE_LINKS`: the power law t = t₂₀ · (n / 20)^k through the two medians of :data:`MEASURED_BASIS_S_PER_START`.
    Optimised lengths in a basis (200–400 iterations) were not measured as medians.
    """
    if chain.is_full:
        return MEASURED_S_PER_START.get(n_links)
    if chain != MEASURED_BASIS_CHAIN or variable_lengths or n_links not in BASIS_RULE_LINKS:
        return None
    (n0, t0), (n1, t1) = sorted(MEASURED_BASIS_S_PER_START.items())
    return t0 * (n_links / n0) ** (math.log(t1 / t0) / math.log(n1 / n0))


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
        link count has no measured median (n > 6 outside the measured basis).
    workers : int or None
        Workers solving at once (None: a Dask cluster of unknown size).
    seconds : float or None
        ``serial_seconds`` / min(workers, tasks): the wall-time estimate, s.
    unknown_links : tuple of int
        Link counts of the tasks to solve without a measured median.
    per_start : dict
        The seconds per start (at dt 0.004 s) used per link count.
    in_basis : bool
        The tasks are timed by the basis medians (:data:`MEASURED_BASIS_S_PER_START`).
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
    per_start: dict = None
    in_basis: bool = False

    @property
    def source(self) -> str:
        return MEASURED_BASIS_SOURCE if self.in_basis else MEASURED_SOURCE

    def to_dict(self) -> dict:
        return {**asdict(self), "tasks_by_links": {str(k): v for k, v in self.tasks_by_links.items()},
                "per_start": {str(k): v for k, v in (self.per_start or {}).items()}, "source": self.source}

    def text(self) -> str:
        """Two or three lines for the terminal, printed before the run starts."""
        head = f"estimate: {self.tasks} task(s) to solve" + (f" ({self.stored} already stored, skipped)" if self.stored else "")
        head += f" × {self.starts} start(s) each"
        if not self.tasks:
            return f"estimate: nothing to solve ({self.stored} task(s) already stored)"
        if self.serial_seconds is None:
            n = ", ".join(map(str, self.unknown_links))
            return (f"{head}: time unknown (no measured median above n = {max(MEASURED_S_PER_START)} links but in the "
                    f"smooth basis with 3 modes per plane, fixed lengths, n = {BASIS_RULE_LINKS.start}–{BASIS_RULE_LINKS.stop - 1}; "
                    f"this run has n = {n}; long chains may not converge within --max-wall-time per start; "
                    f"{LONG_CHAIN_MEASURED})")
        where = (f"≈ {duration(self.seconds)} with {self.workers} worker(s)" if self.workers
                 else f"≈ {duration(self.serial_seconds)} of solving on one core (divide by the cluster's workers)")
        measured = MEASURED_BASIS_S_PER_START if self.in_basis else MEASURED_S_PER_START
        rule = (f"per start: {', '.join(f'{self.per_start[n]:.3g} s at n = {n}' for n in sorted(self.tasks_by_links))}"
                + ("" if set(self.tasks_by_links) <= set(measured) else
                   f" (the power law through the medians at n = {' and '.join(map(str, measured))}, a rough rule)")
                + f" ({self.source})")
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
    serial, unknown, per_start = 0.0, set(), {}
    scale = MEASURED_DT / spec.grid.dt
    n_starts = len(spec.starts)
    for task in spec.tasks():
        if (task.config, task.target) in stored:
            continue
        config = spec.configuration(task.config)
        n = config.n_links
        by_links[n] = by_links.get(n, 0) + 1
        starts = len(config.starts) if config.starts else n_starts
        per_start[n] = seconds_per_start(n, spec.chain, config.variable_lengths)
        if per_start[n] is not None:
            serial += starts * per_start[n] * scale
        else:
            unknown.add(n)
    todo = sum(by_links.values())
    serial_s = None if unknown else serial
    seconds = serial_s / min(workers, todo) if serial_s is not None and workers and todo else (0.0 if not todo else None)
    return RunEstimate(tasks=todo, stored=spec.n_tasks - todo, starts=n_starts, dt=spec.grid.dt, scale=scale,
                       tasks_by_links=dict(sorted(by_links.items())), serial_seconds=serial_s, workers=workers,
                       seconds=seconds, unknown_links=tuple(sorted(unknown)),
                       per_start={n: t for n, t in sorted(per_start.items()) if t is not None}, in_basis=not spec.chain.is_full)
