"""How long a prediction campaign will take, told before it starts (a rough rule, stated as one).

The estimate is Σ over the tasks still to solve of (starts per task) × (median seconds per
start at the task's link count) × (0.004 s / dt), divided by the workers working at once.

The medians are the campaign planner's measured tables (:func:`tailmorph.campaign.plan.measured_for`,
``benchmarks/README.md``): for the study's full model :data:`~tailmorph.campaign.plan.MEASURED`
(uniform tails of n = 1–6 links, the default solver, measured 2026-12-17), for the smooth
joint-space basis with 3 modes per plane (``predict --per-vertebra``'s default)
:data:`~tailmorph.campaign.plan.MEASURED_BASIS` (uniform tails of n = 20 and 30 with
self-collision rows, 2026-12-24). Both at the study grid dt = 0.004 s, one `zero` start per
target, one core each. What the rule leaves out, and the text says:

* a measured (non-uniform) tail is timed as the uniform tail of the same link count;
* in the basis, link counts between and around the measured ones (:data:`BASIS_RULE_LINKS`) are
  timed by the power law through the two medians (≈ n^1.87; outside 20–30 an extrapolation);
* other grids scale by 0.004/dt (about the number of intervals; iterations and the NLP's
  sparsity change too, so it is rough);
* other starts (feasible, line, random) are timed as a zero start (they often take longer);
* otherwise the estimate is *unknown*: the full model above 6 links (a 20-link chain did not
  converge in 10 minutes per start, see the README's Predict section), other bases, and optimised
  lengths in a basis (500–800 iterations per start; the campaign planner has medians at n = 20 and 30);
* NLP build time (seconds, once per worker and configuration) and a busy machine are not counted.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

from ..campaign.plan import MEASURED, MeasuredMedians, measured_for
from ..model.basis import ChainModel

#: Link counts a basis table's power law is used for (measured at 20 and 30; 10–19 and 31–40 are extrapolations).
BASIS_RULE_LINKS = range(10, 41)
#: Said when the full model of a long chain has no estimate.
LONG_CHAIN_MEASURED = "the full model of a 20-link tail did not converge in 600 s per start (benchmarks/README.md)"


def _source(medians: MeasuredMedians) -> str:
    return f"{medians.source}; measured {medians.date}: {medians.conditions}"


def seconds_per_start(n_links: int, chain: ChainModel = ChainModel(), variable_lengths: bool = False) -> float | None:
    """Median seconds per start at dt 0.004 s of a fixed-length tail of ``n_links`` in ``chain``; None where unmeasured.

    The full model: the measured uniform median of n (n = 1–6). A measured basis: its median at n, or for n in
    :data:`BASIS_RULE_LINKS` the power law t = t₀ · (n / n₀)^k through its two medians. Optimised lengths in a basis
    (``variable_lengths``) are not timed (500–800 iterations per start; the campaign planner's medians); in the full model they are timed
    as uniform tails, as every measured tail is.
    """
    medians = measured_for(chain)
    if medians is None or (variable_lengths and not chain.is_full):
        return None
    uniform = medians.uniform
    if n_links in uniform or chain.is_full:
        return uniform.get(n_links)
    if n_links not in BASIS_RULE_LINKS or len(uniform) < 2:
        return None
    (n0, t0), (n1, t1) = sorted(uniform.items())[:2]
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
        The seconds per start (at dt 0.004 s) used per link count (fixed-length tasks).
    chain : ChainModel
        The spec's chain: which measured table timed the tasks.
    unknown_optimised : tuple of int
        Link counts of tasks with optimised lengths in a basis (never timed).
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
    per_start: dict = field(default_factory=dict)
    chain: ChainModel = ChainModel()
    unknown_optimised: tuple[int, ...] = ()

    @property
    def medians(self) -> MeasuredMedians | None:
        return measured_for(self.chain)

    @property
    def source(self) -> str:
        return _source(self.medians) if self.medians else "no measured medians for this chain"

    def to_dict(self) -> dict:
        d = {**asdict(self), "tasks_by_links": {str(k): v for k, v in self.tasks_by_links.items()},
             "per_start": {str(k): v for k, v in self.per_start.items()}, "source": self.source}
        d["chain"] = self.chain.to_dict()
        return d

    def _unknown_text(self) -> str:
        """Why no estimate: what was measured for this chain, and which tasks it does not cover."""
        n = ", ".join(map(str, self.unknown_links))
        if self.unknown_optimised:
            measured = self.medians.by_mode("variable") if self.medians else {}
            planner = (f"; 'tailmorph campaign plan' times them by the campaign medians at "
                       + ", ".join(f"n = {n} ({duration(t)} per start)" for n, t in measured.items())) if measured else ""
            why = (f"optimised lengths in a joint-space basis (n = {', '.join(map(str, self.unknown_optimised))}) are "
                   f"not timed here (500–800 IPOPT iterations per start){planner}")
        elif self.chain.is_full:
            why = f"no measured median above n = {max(self.medians.uniform)} links; {LONG_CHAIN_MEASURED}"
        elif self.medians is None:
            why = (f"no measured medians in this basis ({self.chain.basis} with {self.chain.modes} modes per plane, "
                   f"{self.chain.actuation})")
        else:
            measured = " and ".join(map(str, self.medians.uniform))
            why = (f"in this basis medians were measured at n = {measured}, and the rule covers "
                   f"n = {BASIS_RULE_LINKS.start}–{BASIS_RULE_LINKS.stop - 1}")
        return f"time unknown ({why}; this run has n = {n}; long chains may not converge within --max-wall-time per start)"

    def text(self) -> str:
        """Two or three lines for the terminal, printed before the run starts."""
        head = f"estimate: {self.tasks} task(s) to solve" + (f" ({self.stored} already stored, skipped)" if self.stored else "")
        head += f" × {self.starts} start(s) each"
        if not self.tasks:
            return f"estimate: nothing to solve ({self.stored} task(s) already stored)"
        if self.serial_seconds is None:
            return f"{head}: {self._unknown_text()}"
        where = (f"≈ {duration(self.seconds)} with {self.workers} worker(s)" if self.workers
                 else f"≈ {duration(self.serial_seconds)} of solving on one core (divide by the cluster's workers)")
        measured = list(self.medians.uniform)
        rule = (f"per start: {', '.join(f'{self.per_start[n]:.4g} s at n = {n}' for n in sorted(self.tasks_by_links))}"
                + ("" if set(self.tasks_by_links) <= set(measured) else
                   f" (the power law through the medians at n = {' and '.join(map(str, measured))}, a rough rule)")
                + f" (medians measured {self.medians.date} on one core each; benchmarks/README.md; the full source is in "
                  "prediction.json)")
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
    serial, unknown, optimised, per_start = 0.0, set(), set(), {}
    scale = (measured_for(spec.chain) or MEASURED).dt / spec.grid.dt  # the grid the chain's medians were measured on
    n_starts = len(spec.starts)
    for task in spec.tasks():
        if (task.config, task.target) in stored:
            continue
        config = spec.configuration(task.config)
        n = config.n_links
        by_links[n] = by_links.get(n, 0) + 1
        starts = len(config.starts) if config.starts else n_starts
        t = seconds_per_start(n, spec.chain, config.variable_lengths)
        if t is None:
            unknown.add(n)
            if config.variable_lengths and not spec.chain.is_full:
                optimised.add(n)
            continue
        per_start[n] = t
        serial += starts * t * scale
    todo = sum(by_links.values())
    serial_s = None if unknown else serial
    seconds = serial_s / min(workers, todo) if serial_s is not None and workers and todo else (0.0 if not todo else None)
    return RunEstimate(tasks=todo, stored=spec.n_tasks - todo, starts=n_starts, dt=spec.grid.dt, scale=scale,
                       tasks_by_links=dict(sorted(by_links.items())), serial_seconds=serial_s, workers=workers,
                       seconds=seconds, unknown_links=tuple(sorted(unknown)),
                       per_start=dict(sorted(per_start.items())), chain=spec.chain,
                       unknown_optimised=tuple(sorted(optimised)))
