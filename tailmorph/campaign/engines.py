"""The engines that run a campaign's tasks: a local process pool, or an existing Dask cluster.

Both take the payloads, a ``handle(record)`` called in the client for each result as it
arrives, and a :class:`~tailmorph.campaign.interrupt.SigintLatch`; both return the payloads
they lost (a dead worker: not a result of the solve, still pending). Neither blocks for
longer than :attr:`SigintLatch.POLL_SECONDS` without looking at the latch, so a Ctrl-C is
acted on within that time, at a point where the client holds no lock and is in no import.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import queue
import time
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool

from .interrupt import SigintLatch, sigint_ignored
from .worker import run_task, watch_client

#: Modules the local pool's forkserver imports once, so that each worker starts with the solver loaded.
PRELOAD = ["tailmorph.campaign.worker", "tailmorph.trajopt.solve"]


def default_workers() -> int:
    """CPUs available to this process."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - macOS/Windows
        return os.cpu_count() or 1


def mp_context():
    """``forkserver`` preloading :data:`PRELOAD` (``spawn`` where forkserver does not exist)."""
    if "forkserver" in mp.get_all_start_methods():
        ctx = mp.get_context("forkserver")
        ctx.set_forkserver_preload(PRELOAD)
        return ctx
    return mp.get_context("spawn")  # pragma: no cover - Windows


def start_forkserver() -> None:
    """Start the forkserver (if not running) with SIGINT ignored, before anything can be interrupted.

    A forkserver that gets the Ctrl-C while it imports :data:`PRELOAD` dies, and the pool
    then fails with an ``EOFError`` instead of stopping cleanly. Started under
    :func:`~.interrupt.sigint_ignored`, the server and every worker it forks ignore SIGINT; the
    client terminates them (and a worker exits by itself within a second of the client's
    death: :func:`~tailmorph.campaign.worker.watch_client`).
    """
    if "forkserver" not in mp.get_all_start_methods():  # pragma: no cover - Windows
        return
    from multiprocessing import forkserver

    mp_context()  # sets the preload list before the server starts
    with sigint_ignored():
        forkserver.ensure_running()


def terminate(executor: ProcessPoolExecutor) -> None:
    """Kill a pool's worker processes (Ctrl-C: do not wait for the solves in flight)."""
    procs = list(getattr(executor, "_processes", {}).values())  # no public API before Python 3.14
    executor.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        if p.is_alive():
            p.terminate()


def run_local(payloads: list[dict], workers: int, handle, max_restarts: int, latch: SigintLatch) -> list[dict]:
    """Run ``payloads`` on a process pool; ``handle(rec)`` per result; returns the payloads lost to a broken pool.

    A broken pool (usually the out-of-memory killer) is restarted up to ``max_restarts``
    times for its lost tasks, each time with half the workers (at least one). The caller
    starts the forkserver first (:func:`start_forkserver`, as :func:`~.runner.run_campaign` does).
    """
    todo = payloads
    for attempt in range(max_restarts + 1):
        if not todo:
            break
        if attempt:  # a broken pool: fewer workers, and the out-of-memory killer may have taken the server too
            workers = max(1, workers // 2)
            start_forkserver()
        lost = []
        finished: queue.SimpleQueue = queue.SimpleQueue()  # futures arrive here as they finish (done callback)
        ex = ProcessPoolExecutor(max_workers=min(workers, len(todo)), mp_context=mp_context(),
                                 initializer=watch_client, initargs=(os.getpid(),))
        try:
            futures = {}
            for p in todo:  # every worker is forked and registered before the first look at the latch
                fut = ex.submit(run_task, p)
                futures[fut] = p
                fut.add_done_callback(finished.put)
            remaining = len(futures)
            while remaining:
                latch.check()
                try:
                    fut = finished.get(timeout=SigintLatch.POLL_SECONDS)
                except queue.Empty:
                    continue
                remaining -= 1
                try:
                    rec = fut.result()
                except BrokenProcessPool:
                    lost.append(futures[fut])
                    continue
                handle(rec)
        except BaseException:
            terminate(ex)
            raise
        ex.shutdown(wait=True)
        todo = lost
    return todo


def run_dask(payloads: list[dict], client, spec_hash: str, handle, latch: SigintLatch) -> list[dict]:
    """Run ``payloads`` on an existing Dask cluster; ``handle(rec)`` per result; returns the payloads lost.

    Results are gathered by the client's own event loop as the futures finish
    (``as_completed(..., with_results=True)``), so this thread never waits on one
    future: a result that went down with its worker (finished, then lost) is
    recomputed and gathered in the background while the others are stored. Each task's
    Dask priority is its spec order, so such a recomputation runs next, not behind
    the whole queue (on a cluster shared with other clients these tasks also go before
    theirs). Lost: a future that ends in ``error`` (``KilledWorker``: its worker died
    too often) or ``cancelled``. Every poll also looks at the status of the futures
    not yet arrived, since ``as_completed`` never delivers a future whose background
    gather failed (a recomputation that ended in an error).
    """
    from distributed import as_completed as dask_as_completed

    futures = {}
    for i, p in enumerate(payloads):
        key = f"tailmorph-{spec_hash[:12]}-{p['config']}-{p['target']}"
        futures[client.submit(run_task, p, key=key, pure=False, priority=len(payloads) - i)] = p
    outstanding = dict(futures)
    lost = []
    arrivals = dask_as_completed(list(futures), loop=client.loop, with_results=True, raise_errors=False)
    try:
        while outstanding:
            latch.check()
            batch = arrivals.next_batch(block=False)
            for fut, result in batch:
                if outstanding.pop(fut, None) is None:  # already counted as lost below
                    continue
                if isinstance(result, dict):  # run_task's row (a failed solve is a row too)
                    handle(result)
                else:  # the error or the CancelledError of a future: not a result of the solve
                    lost.append(futures[fut])
                fut.release()
            if not batch:
                for fut in [f for f in outstanding if f.status in ("error", "cancelled")]:
                    lost.append(outstanding.pop(fut))
                    fut.release()
                time.sleep(SigintLatch.POLL_SECONDS)  # under the latch a Ctrl-C only sets its flag
    except BaseException:
        client.cancel(list(futures))
        raise
    return lost
