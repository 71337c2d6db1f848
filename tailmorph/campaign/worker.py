"""The function a worker runs: one task (a configuration on a target, every start).

:func:`run_task` takes and returns plain JSON-able dicts (plus one ``bytes``
field), so it travels through a process pool or a Dask cluster unchanged.
It never raises: an exception inside the solve becomes a failed result whose
``status`` is ``"Error: <Type>: <message>"`` and whose ``error`` holds the
traceback. The NLP cache of :func:`tailmorph.trajopt.nlp.build_nlp` lives in
the worker process, so consecutive tasks of one configuration reuse it.
"""

from __future__ import annotations

import io
import os
import socket
import time
import traceback

import numpy as np


def _finite_or_none(x) -> float | None:
    try:
        x = float(x)
    except (TypeError, ValueError):
        return None
    return x if np.isfinite(x) else None


def encode_arrays(arrays: dict) -> bytes:
    """``np.savez_compressed`` of ``arrays`` (no pickles) → bytes."""
    buf = io.BytesIO()
    np.savez_compressed(buf, **{k: np.asarray(v) for k, v in arrays.items() if v is not None})
    return buf.getvalue()


def decode_arrays(blob: bytes) -> dict:
    """Inverse of :func:`encode_arrays`."""
    with np.load(io.BytesIO(blob), allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


def _error_status(exc: BaseException) -> str:
    """``"Error: <Type>: <last line of the message>"`` (CasADi puts the cause on the last line)."""
    lines = [l.strip() for l in str(exc).splitlines() if l.strip()]
    return f"Error: {type(exc).__name__}: {lines[-1] if lines else ''}"[:300]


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


def _refinement(sol, factor: int) -> dict:
    """The refinement record of a kept answer; an error on the finer grid is recorded, never fatal to the answer."""
    from ..trajopt.refine import refine

    try:
        return refine(sol, factor).to_dict()
    except Exception as exc:  # e.g. MemoryError building the finer NLP: the coarse result stands
        return {"status": _error_status(exc), "success": False, "cost": None, "relative_change": None}


def run_task(payload: dict) -> dict:
    """Solve ``payload["problem"]`` (a :meth:`Problem.to_dict`) and return a result record.

    With ``payload["refine_factor"] = k`` a converged answer is also re-solved on a
    grid k times finer (:func:`~tailmorph.trajopt.refine.refine`); the result is
    stored as ``validation["refinement"]``.

    Returns
    -------
    dict with ``config, target, success, status, cost, best_start, iterations,
    lengths, metrics, validation, starts (list of dicts), build_seconds,
    solve_seconds, wall_seconds, worker, error, arrays (npz bytes)``.
    """
    t0 = time.perf_counter()
    base = {"config": payload["config"], "target": int(payload["target"]), "worker": worker_id()}
    try:
        from ..trajopt.problem import Problem
        from ..trajopt.solve import solve

        problem = Problem.from_dict(payload["problem"])
        sol = solve(problem)
        validation = sol.validation_dict()
        if payload.get("refine_factor") and sol.success:
            validation["refinement"] = _refinement(sol, int(payload["refine_factor"]))
        arrays = {
            "t": sol.t,
            "q": sol.q,
            "v": sol.v,
            "a": sol.a,
            "u": sol.u,
            "target": sol.target,
            "lengths": np.asarray(sol.lengths, float),
            "joint_names": np.array(sol.joint_names),
        }
        rec = {
            **base,
            "success": bool(sol.success),
            "status": str(sol.status),
            "cost": _finite_or_none(sol.cost),
            "best_start": sol.best_start,
            "iterations": int(sol.iterations),
            "lengths": [float(x) for x in sol.lengths],
            "metrics": sol.metrics.to_dict() if sol.metrics else None,
            "validation": validation,
            "starts": [s.to_dict() for s in sol.starts],
            "build_seconds": float(sol.build_seconds),
            "solve_seconds": float(sol.solve_seconds),
            "error": None,
            "arrays": encode_arrays(arrays),
        }
    except Exception as exc:  # recorded as a failed row, never dropped
        rec = {
            **base,
            "success": False,
            "status": _error_status(exc),
            "cost": None,
            "best_start": None,
            "iterations": 0,
            "lengths": list(payload["problem"]["design"]["lengths"]),
            "metrics": None,
            "validation": None,
            "starts": [],
            "build_seconds": None,
            "solve_seconds": None,
            "error": traceback.format_exc(),
            "arrays": None,
        }
    rec["wall_seconds"] = time.perf_counter() - t0
    return rec
