"""Run a campaign: send pending tasks to workers, write results as they arrive.

Engines
-------
* **local** (default): a ``concurrent.futures.ProcessPoolExecutor`` of
  ``workers`` processes started with ``forkserver`` (``spawn`` where
  forkserver does not exist), the forkserver preloading the solver modules.
* **dask**: ``scheduler="tcp://HOST:PORT"`` (or a ``distributed.Client``)
  submits every task to an existing Dask cluster; this module never starts
  a scheduler of its own. The workers must be able to import ``tailmorph``.

Tasks are submitted configuration-major (spec order), so each worker meets
runs of the same configuration and reuses its cached NLP. Results stream back
(``as_completed``) and the client — the store's only writer — commits each in
its own transaction.

Outcomes
--------
* A finished solve (converged or not) and an exception raised inside the
  solve are **results**: stored rows with their IPOPT status (or
  ``Error: …``), never dropped, never retried.
* A lost task (a worker process died, ``BrokenProcessPool``; Dask's
  ``KilledWorker``; a cancelled future) is not a result of the solve: it stays
  ``pending`` and the next run retries it. The local pool is restarted up to
  ``max_pool_restarts`` times per run for such tasks, each time with half the
  workers (at least one): the usual killer is the kernel's out-of-memory
  killer, and fewer solves in parallel need less memory (measured: two
  workers building the explicit-dynamics uniform-6 NLP at once, ≈ 12 GB each,
  do not fit in 24 GB; one does).
* Ctrl-C or SIGKILL of the client loses at most the tasks in flight; running
  the same spec on the same store resumes. A Ctrl-C is latched
  (:class:`~tailmorph.campaign.interrupt.SigintLatch`) and acted on at the
  engines' next poll (:mod:`.engines`, within 0.25 s), never in the middle of an
  import, a finaliser or the forkserver's start: the run returns with
  ``interrupted=True`` and the workers are terminated. Local workers ignore
  SIGINT (the client alone handles it) and watch the client's pid, exiting
  within a second of its death.
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

from ..trajopt.blas import check_blas_threads
from ..provenance import MixedCodeError, code_provenance, mixed_code_message
from .spec import CampaignSpec, load_spec
from .engines import default_workers, run_dask, run_local, start_forkserver
from .interrupt import SigintLatch
from .store import Store


@dataclass
class CampaignSummary:
    """What one :func:`run_campaign` call did.

    Attributes
    ----------
    store : Path
    spec_name, spec_hash : str
    engine : str
        ``"local"`` or ``"dask"``.
    workers : int
        Worker processes (local) or Dask workers at submission.
    total : int
        Tasks in the spec.
    skipped : int
        Tasks already in the store when the run started (resume).
    ran : int
        Results written by this run; ``succeeded + failed == ran``.
    succeeded, failed : int
    lost : int
        Tasks whose worker died (still pending; rerun to retry).
    pending : int
        Tasks of this run's selection without a result after it.
    pending_elsewhere : int
        Tasks of the store outside the selection still without a result (``only``; other specs' under ``extend``).
    starts_solved : int
        IPOPT solves (starts) of the results written by this run.
    seconds : float
        Wall time of the run, s.
    interrupted : bool
        Stopped by KeyboardInterrupt.
    """

    store: Path
    spec_name: str
    spec_hash: str
    engine: str
    workers: int
    total: int
    skipped: int
    ran: int = 0
    succeeded: int = 0
    failed: int = 0
    lost: int = 0
    pending: int = 0
    pending_elsewhere: int = 0
    starts_solved: int = 0
    seconds: float = 0.0
    interrupted: bool = False

    @property
    def tasks_per_minute(self) -> float:
        return 60.0 * self.ran / self.seconds if self.seconds > 0 else float("nan")

    @property
    def solves_per_minute(self) -> float:
        """IPOPT solves (starts) per minute."""
        return 60.0 * self.starts_solved / self.seconds if self.seconds > 0 else float("nan")

    def to_dict(self) -> dict:
        d = asdict(self)
        d["store"] = str(self.store)
        d["tasks_per_minute"] = self.tasks_per_minute
        d["solves_per_minute"] = self.solves_per_minute
        return d

    def __str__(self) -> str:
        lines = [
            f"campaign {self.spec_name} ({self.spec_hash[:12]}) -> {self.store}",
            f"  {self.total} tasks: {self.skipped} already stored, {self.ran} run now "
            f"({self.succeeded} converged, {self.failed} failed), {self.pending} pending",
            f"  {self.engine} engine, {self.workers} worker(s), {self.seconds:.1f} s, "
            f"{self.tasks_per_minute:.1f} tasks/min, {self.solves_per_minute:.1f} solves/min",
        ]
        if self.pending_elsewhere:
            lines.append(f"  the store has {self.pending_elsewhere} more pending task(s) outside this run's selection")
        if self.lost:
            lines.append(f"  {self.lost} task(s) lost to dead workers: run again to retry them")
        if self.interrupted:
            lines.append("  interrupted: run the same command again to resume")
        return "\n".join(lines)


def _payload(spec: CampaignSpec, task, blas_threads: int | None = None) -> dict:
    payload = {"config": task.config, "target": task.target, "problem": spec.problem(task).to_dict()}
    if blas_threads is not None:  # a worker setting: in the payload, not in the spec or its hash
        payload["blas_threads"] = int(blas_threads)
    if spec.refines(task):
        payload["refine_factor"] = spec.refine_factor
    return payload


def _progress(name: str, total: int, done: int, failed: int, enabled: bool):
    from tqdm.auto import tqdm

    bar = tqdm(
        total=total,
        initial=done,
        desc=name,
        unit="task",
        disable=not enabled,
        dynamic_ncols=True,
        smoothing=0.1,
        postfix=f"{failed} failed",
        bar_format="{desc}: {n_fmt}/{total_fmt} done{postfix} |{bar}| [{elapsed}<{remaining}, {rate_fmt}]",
    )
    return bar


def run_campaign(
    spec: "CampaignSpec | str | Path",
    store_path: str | Path,
    workers: int | None = None,
    scheduler=None,
    progress: bool = True,
    max_pool_restarts: int = 2,
    extend: bool = False,
    blas_threads: int | None = None,
    strict: bool = False,
    only: "Sequence[str] | None" = None,
    targets: "Sequence[int] | None" = None,
) -> CampaignSummary:
    """Run (or resume) a campaign into a results store.

    Parameters
    ----------
    spec : CampaignSpec, path or preset name
        What to solve (see :mod:`tailmorph.campaign.spec`).
    store_path : path
        SQLite results store; created if missing. A store made for another spec
        raises :class:`~tailmorph.campaign.store.SpecMismatch`.
    workers : int, optional
        Local worker processes (default: the CPUs available). Ignored with ``scheduler``.
    scheduler : str or distributed.Client, optional
        ``"tcp://HOST:PORT"`` of an existing Dask scheduler (or a connected client).
    progress : bool
        Show a tqdm bar (done/failed/total, rate, ETA) on stderr.
    max_pool_restarts : int
        Local engine: how many times to restart a broken pool for its lost tasks.
    extend : bool
        Accept a store made for a spec that this one only extends with new
        configurations (see :meth:`Store.create_or_open`); only this spec's tasks are run.
    blas_threads : int, optional
        BLAS threads of every worker (:func:`~tailmorph.trajopt.options.worker_blas_threads`;
        default: each worker's ``$TAILMORPH_BLAS_THREADS``, else 1). Not part of the spec hash.
    strict : bool
        Refuse (:class:`~tailmorph.provenance.MixedCodeError`) to resume a store whose stored results were
        solved by other code (another version or other solver sources, :mod:`tailmorph.provenance`);
        without it that case is a :class:`UserWarning` and the run goes on.
    only : sequence of str, optional
        Run only these configurations (names as in the spec, e.g. ``["variable-2"]``); the others stay
        pending for a later run. A name the spec does not have raises :class:`ValueError` naming those it has.
    targets : sequence of int, optional
        Run only these target ids (with ``only``: of those configurations); the others stay pending. An id
        the spec does not have raises :class:`ValueError` naming those it has.

    Returns
    -------
    CampaignSummary
    """
    spec = load_spec(spec)
    check_blas_threads(blas_threads)
    selected = selected_tasks(spec, only, targets)
    t0 = time.perf_counter()
    if scheduler is None:
        start_forkserver()  # before anything can be interrupted (engines.start_forkserver says why)
    with SigintLatch() as latch:  # a Ctrl-C from here on is acted on at the wait loops' polls
        summary = _run(spec, store_path, selected, latch, t0, workers=workers, scheduler=scheduler, progress=progress,
                       max_pool_restarts=max_pool_restarts, extend=extend, blas_threads=blas_threads, strict=strict)
        summary.interrupted = summary.interrupted or latch.fired  # one that came while the store was being closed
    return summary


def selected_tasks(spec: CampaignSpec, only: "Sequence[str] | None", targets: "Sequence[int] | None" = None) -> list:
    """The tasks of ``spec`` (spec order) whose configuration is in ``only`` and whose target id is in
    ``targets`` (either unset: all).

    Raises
    ------
    ValueError
        A name in ``only`` that is not a configuration of the spec, or an id in ``targets`` that is not one
        of its targets (the message lists those it has).
    """
    tasks = spec.tasks()
    if only is not None:
        wanted = _known([only] if isinstance(only, str) else list(only), [c.name for c in spec.configurations],
                        f"no configuration {{}} in spec {spec.name!r}; it has: {{}}", repr)
        tasks = [t for t in tasks if t.config in wanted]
    if targets is not None:
        wanted_ids = _known(list(targets), [int(t.target_id) for t in spec.targets],
                            f"no target {{}} in spec {spec.name!r}; its target ids are {{}}", str)
        tasks = [t for t in tasks if t.target in wanted_ids]
    return tasks


def _known(given: list, known: list, message: str, show) -> set:
    """``given`` as a set, when it is non-empty and every item is in ``known``; else ``ValueError(message)``
    with the unknown items and the known ones filled in."""
    unknown = [g for g in given if g not in known]
    if unknown or not given:
        raise ValueError(message.format(", ".join(map(show, unknown)) or "(none given)", ", ".join(map(str, known))))
    return set(given)


def _run(spec, store_path, selected, latch, t0, *, workers, scheduler, progress, max_pool_restarts, extend,
         blas_threads, strict) -> CampaignSummary:
    store = Store.create_or_open(store_path, spec, extend=extend)
    try:
        pending = store.pending()
        mixed = mixed_code_message(store.code_mix(), code_provenance()) if pending else None  # nothing to add: no mix
        if mixed and strict:
            raise MixedCodeError(f"{store_path}: {mixed}\nrefusing to resume with --strict")
        if mixed:
            warnings.warn(f"{store_path}: {mixed}", UserWarning, stacklevel=2)
        todo = [_payload(spec, t, blas_threads) for t in selected if (t.config, t.target) in pending]
        before = store.counts()
        mine = {(t.config, t.target) for t in selected}
        if extend or len(selected) < spec.n_tasks:  # the store holds other tasks (other configurations, or those not selected): count ours
            done_mine = len(mine - pending)
            failed_mine = sum(1 for key, ok in store.outcomes().items() if key in mine and not ok)
            before = {**before, "done": done_mine, "failed": failed_mine}
        engine = "local" if scheduler is None else "dask"
        summary = CampaignSummary(
            store=Path(store_path), spec_name=spec.name, spec_hash=spec.hash, engine=engine, workers=0,
            total=len(selected), skipped=before["done"],
        )
        bar = _progress(spec.name, len(selected), before["done"], before["failed"], progress)
        failed_total = [before["failed"]]

        def handle(rec: dict) -> None:
            if not store.write_result(rec):
                return
            summary.ran += 1
            summary.starts_solved += len(rec.get("starts") or [])
            if rec["success"]:
                summary.succeeded += 1
            else:
                summary.failed += 1
                failed_total[0] += 1
                bar.set_postfix_str(f"{failed_total[0]} failed", refresh=False)
            bar.update(1)

        lost: list[dict] = []
        try:
            latch.check()  # a Ctrl-C while the store was opened
            if not todo:
                pass
            elif scheduler is None:
                n = int(workers) if workers else default_workers()
                if n < 1:
                    raise ValueError(f"workers must be >= 1, got {workers}")
                summary.workers = n
                lost = run_local(todo, n, handle, max_pool_restarts, latch)
            else:
                from distributed import Client

                own = not isinstance(scheduler, Client)
                client = Client(scheduler) if own else scheduler
                try:
                    summary.workers = len(client.scheduler_info().get("workers", {}))
                    lost = run_dask(todo, client, spec.hash, handle, latch)
                finally:
                    if own:
                        client.close()
            latch.check()  # one that came after the last poll counts too
        except KeyboardInterrupt:
            summary.interrupted = True
        finally:
            bar.close()
        summary.lost = len(lost)
        summary.pending = len(mine & store.pending())
        summary.pending_elsewhere = store.counts()["pending"] - summary.pending
        summary.seconds = time.perf_counter() - t0
    finally:
        store.close()
    return summary
