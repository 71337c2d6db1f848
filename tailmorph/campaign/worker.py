"""The function a worker runs: one task (a configuration on a target, every start).

:func:`run_task` takes a plain JSON-able dict and returns the
:meth:`~tailmorph.trajopt.record.SolutionRecord.to_row` of the task's record
(JSON-able values plus one ``bytes`` field), so both travel through a process
pool or a Dask cluster unchanged.
It never raises: an exception inside the solve becomes a failed result whose
``status`` is ``"Error: <Type>: <message>"`` (:func:`~tailmorph.trajopt.status.error_status`)
and whose ``error`` holds the traceback. The NLP cache of :func:`tailmorph.trajopt.nlp.build_nlp` lives in
the worker process, so consecutive tasks of one configuration reuse it.
"""

from __future__ import annotations

import os
import socket
import sys
import time
import traceback

from ..provenance import code_provenance
from ..trajopt.record import SolutionRecord
from ..trajopt.status import error_status

# The provenance of the code this worker runs, taken when this module is loaded (with the solver's modules: the
# local pool's forkserver preloads both, engines.PRELOAD; a Dask worker loads the solver on its first task), not
# when a result is written: an edit to the checkout during a solve was credited with it (measured: a per-vertebra
# solve recorded the commit made 8 minutes after its worker had loaded the code).
code_provenance()


def watch_client(pid: int, interval: float = 1.0) -> None:
    """Pool-worker initializer: exit this process as soon as the client ``pid`` is gone.

    A killed client (SIGKILL, a crash) can no longer store results, so its
    local workers stop instead of finishing their solve and idling forever.
    """
    import threading

    def watch() -> None:
        while True:
            time.sleep(interval)
            try:
                os.kill(pid, 0)
            except ProcessLookupError:
                os._exit(1)
            except PermissionError:  # pragma: no cover - pid reused by another user's process
                os._exit(1)

    threading.Thread(target=watch, name="tailmorph-watch-client", daemon=True).start()


def worker_id() -> str:
    return f"{socket.gethostname()}:{os.getpid()}"


def peak_memory_mb() -> float | None:
    """Peak resident memory of this process so far, MB (Linux/macOS ``getrusage``; None elsewhere)."""
    try:
        import resource
    except ImportError:  # pragma: no cover - Windows
        return None
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak / 1024.0 if sys.platform != "darwin" else peak / 2**20  # KiB on Linux, bytes on macOS


def _refined(record: SolutionRecord, factor: int) -> SolutionRecord:
    """``record`` with its refinement; an error on the finer grid is recorded, never fatal to the answer."""
    from ..trajopt.refine import Refinement, refine

    t0 = time.perf_counter()
    try:
        refinement = refine(record, factor)
    except Exception as exc:  # e.g. MemoryError building the finer NLP: the coarse result stands
        nan = float("nan")
        refinement = Refinement(dt=record.problem.grid.dt / factor, status=error_status(exc), success=False, cost=nan,
                                relative_change=nan, iterations=0, seconds=time.perf_counter() - t0)
    return record.with_refinement(refinement)


def run_task(payload: dict) -> dict:
    """Solve ``payload["problem"]`` (a :meth:`Problem.to_dict`) and return its record's row.

    With ``payload["refine_factor"] = k`` a converged answer is also re-solved on a
    grid k times finer (:func:`~tailmorph.trajopt.refine.refine`); the result is
    the record's ``validation.refinement`` (stored as ``"refinement"`` in its validation JSON). ``payload["blas_threads"]`` (optional) is this
    worker's BLAS thread count (:func:`~tailmorph.trajopt.options.set_worker_blas_threads`).

    Returns
    -------
    dict
        :meth:`SolutionRecord.to_row <tailmorph.trajopt.record.SolutionRecord.to_row>`:
        ``config, target, success, status, cost, best_start, iterations,
        lengths, metrics, validation, starts (list of dicts), build_seconds,
        solve_seconds, wall_seconds, worker, error, code (provenance), peak_memory_mb,
        arrays (npz bytes)``.
    """
    t0 = time.perf_counter()
    config, target = payload["config"], int(payload["target"])
    try:
        from ..trajopt.blas import set_worker_blas_threads
        from ..trajopt.problem import Problem
        from ..trajopt.solve import solve

        set_worker_blas_threads(payload.get("blas_threads"))

        record = solve(Problem.from_dict(payload["problem"])).with_(config=config, worker=worker_id())
        if payload.get("refine_factor") and record.success:
            record = _refined(record, int(payload["refine_factor"]))
    except Exception as exc:  # recorded as a failed row, never dropped
        record = SolutionRecord(
            config=config, target_id=target, problem=None, success=False, status=error_status(exc), cost=float("nan"),
            best_start=None, iterations=0, lengths=payload["problem"]["design"]["lengths"], worker=worker_id(),
            error=traceback.format_exc(),
        )
    return record.with_(wall_seconds=time.perf_counter() - t0, code=code_provenance(),
                        peak_memory_mb=peak_memory_mb()).to_row()
