"""``SolutionRecord``: the one frozen result of a solved task, in every place it travels.

A record carries what the results store holds for one (configuration, target)
— status, cost, iterations, the typed :class:`~tailmorph.trajopt.metrics.Metrics`
and :class:`~tailmorph.trajopt.validation.Validation` (with the mesh refinement,
if any), timings, worker, error — the start rows, the grid arrays, and the
problem as solved (:class:`~tailmorph.trajopt.problem.Problem`, so the body plan
and the limits too). :func:`tailmorph.trajopt.solve.solve` returns it (the CLI,
the campaign worker and the monotonicity repair use that record); it is read
back from a store by :meth:`Store.record() <tailmorph.campaign.store.Store.record>`
(and so by :func:`tailmorph.campaign.load_solution`; the tables of
:mod:`tailmorph.campaign.load` are built from the store's records) and from the
solve JSON by :func:`tailmorph.reports.animation.load_solution_json`; the
figures and the animation draw it with its own body plan and limits. A record
is never changed: :meth:`SolutionRecord.with_` (e.g. the worker's ``config``
and ``worker``) and :meth:`SolutionRecord.with_refinement` return new ones.

Three shapes, one record:

* :meth:`SolutionRecord.to_dict` / :meth:`~SolutionRecord.from_dict` — the solve
  JSON (``tailmorph solve --json``, README "Solve JSON"), grid arrays as lists;
* :meth:`SolutionRecord.to_row` / :meth:`~SolutionRecord.from_row` — the store's
  row: plain JSON-able values plus the arrays as one ``npz`` blob
  (:func:`encode_arrays`), which is what travels from a worker to the store;
* :meth:`SolutionRecord.to_frame` — the tidy grid.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any, Mapping

import numpy as np
import pandas as pd

from ..model.urdf import joint_names as urdf_joint_names
from ..transcription import hermite_simpson as hs
from .metrics import Metrics
from .problem import Problem
from .stored import GRID_ARRAYS, StartRecord, decode_arrays, encode_arrays, finite_or_none, float_or_nan, frozen_array
from .validation import Refinement, Validation

__all__ = ["GRID_ARRAYS", "SolutionRecord", "StartRecord", "as_record", "decode_arrays", "encode_arrays"]



@dataclass(frozen=True, eq=False)
class SolutionRecord:
    """One solved task: store columns, start rows, grid arrays and the problem as solved.

    Attributes
    ----------
    config : str
        Configuration id (a campaign's name, or ``Problem.config_name`` for a single solve).
    target_id : int
        Target id.
    problem : Problem or None
        The problem as solved, every default filled in: its ``design.body`` and
        ``limits`` are the body plan and limits the figures draw. None only for
        a worker exception raised before the problem was rebuilt.
    success : bool
        The answer converged and passed validation.
    status : str
        IPOPT status of the answer (or of the lowest-cost failed start),
        ``Validation_Failed``, or ``Error: …`` for an exception in the worker.
    cost : float
        Tracking error of the answer, rad²·s (NaN when no start converged).
    best_start : str or None
        Start kind of the answer, e.g. ``zero`` or ``continuation(uniform-2)``.
    iterations : int
        IPOPT iterations of the start that ``status`` describes: the answer's
        start when some start converged (also for ``Validation_Failed``), the
        lowest-cost failed start otherwise; 0 after a worker exception. Stores
        written before this rule hold, for a task where no start converged, the
        sum over its starts (``starts`` has every start's count).
    lengths : (n,) array
        Link lengths of the answer, m, base to tip (optimised when variable).
    starts : tuple of StartRecord
        Every start tried, in order (a repair appends its continuation start).
    metrics : Metrics or None
        Measurements of the answer (also of a ``Validation_Failed`` one, kept for
        inspection); None when no start converged.
    validation : Validation or None
        Validation of the answer, its ``refinement`` the mesh-refinement evidence
        when asked for; None when no start converged or validation was skipped.
    t : (2N+1,) array or None
        Collocation times, s (None after a worker exception).
    q, v, a : (2N+1, nq) arrays or None
        Angles rad, rates rad/s, accelerations rad/s², ``joint_names`` order (None when failed).
    u : (2N+1, 2n) array or None
        Tail torques, N·m, tail-joint order.
    target : (2N+1, 3) array or None
        Target roll, pitch, yaw, rad.
    joint_names : tuple of str
        URDF/Pinocchio joint order of the q/v/a columns.
    build_seconds, solve_seconds, wall_seconds : float or None
        NLP build (0 when cached), IPOPT over all starts, and the worker's wall time, s.
    worker : str or None
        ``host:pid`` that solved it.
    error : str or None
        Traceback of an exception in the worker.
    code : dict or None
        :func:`~tailmorph.provenance.code_provenance` of the worker that solved it
        (``version``, ``commit``, ``sources``); None in stores written before it was recorded.
    peak_memory_mb : float or None
        Peak resident memory of the worker process so far (its lifetime peak, so it
        includes earlier tasks of the same worker), MB.

    Arrays are read-only copies; records compare by identity (``eq=False``).
    ``metrics`` and ``validation`` given as mappings (their ``to_dict``) are read into their types.
    """

    config: str
    target_id: int
    problem: Problem | None
    success: bool
    status: str
    cost: float
    best_start: str | None
    iterations: int
    lengths: np.ndarray
    starts: tuple[StartRecord, ...] = ()
    metrics: Metrics | None = None
    validation: Validation | None = None
    t: np.ndarray | None = None
    q: np.ndarray | None = None
    v: np.ndarray | None = None
    a: np.ndarray | None = None
    u: np.ndarray | None = None
    target: np.ndarray | None = None
    joint_names: tuple[str, ...] = field(default=())
    build_seconds: float | None = None
    solve_seconds: float | None = None
    wall_seconds: float | None = None
    worker: str | None = None
    error: str | None = None
    code: dict | None = None
    peak_memory_mb: float | None = None

    def __post_init__(self) -> None:
        for name in (*GRID_ARRAYS, "lengths"):
            object.__setattr__(self, name, frozen_array(getattr(self, name)))
        object.__setattr__(self, "target_id", int(self.target_id))
        object.__setattr__(self, "cost", float_or_nan(self.cost))
        object.__setattr__(self, "starts", tuple(s if isinstance(s, StartRecord) else StartRecord.from_dict(s)
                                                 for s in self.starts))
        if not self.joint_names:
            object.__setattr__(self, "joint_names", tuple(urdf_joint_names(len(self.lengths))))
        object.__setattr__(self, "joint_names", tuple(str(n) for n in self.joint_names))
        if isinstance(self.metrics, Mapping):
            object.__setattr__(self, "metrics", Metrics.from_dict(self.metrics))
        if isinstance(self.validation, Mapping):
            object.__setattr__(self, "validation", Validation.from_dict(self.validation))

    # ------------------------------------------------------------ views
    @property
    def n_links(self) -> int:
        return len(self.lengths)

    @property
    def body(self):
        """The body plan solved with (:class:`~tailmorph.model.config.BodyPlan`)."""
        return self._problem().design.body

    @property
    def limits(self):
        """The limits solved under (:class:`~tailmorph.model.config.Limits`)."""
        return self._problem().limits

    @property
    def has_trajectory(self) -> bool:
        """The record holds a state trajectory (q, v, u) to draw."""
        return self.q is not None and self.v is not None and self.u is not None

    @property
    def title(self) -> str:
        """``"<config> target <id>: cost <cost> rad²·s"``."""
        return f"{self.config} target {self.target_id}: cost {self.cost:.4g} rad²·s"

    def _problem(self) -> Problem:
        if self.problem is None:
            raise ValueError(f"record ({self.config!r}, {self.target_id}) has no problem (worker error: {self.status})")
        return self.problem

    def with_(self, **changes) -> "SolutionRecord":
        """A copy with ``changes`` (any fields, e.g. ``config=``, ``worker=``, ``wall_seconds=``)."""
        return replace(self, **changes)

    def with_refinement(self, refinement: Refinement) -> "SolutionRecord":
        """A copy whose ``validation.refinement`` is ``refinement`` (:func:`~tailmorph.trajopt.refine.refine`)."""
        if self.validation is None:
            raise ValueError(f"record ({self.config!r}, {self.target_id}) has no validation to attach a refinement to "
                             f"(status {self.status})")
        return replace(self, validation=self.validation.with_(refinement=refinement))

    def interpolate(self, times) -> dict:
        """``{"q", "v", "u"}`` at arbitrary ``times``, s: states by the transcription's cubic Hermite
        interpolant, torques by its piecewise quadratics."""
        if not self.has_trajectory or self.a is None:
            raise ValueError(f"record ({self.config!r}, {self.target_id}) has no trajectory to interpolate ({self.status})")
        times = np.asarray(times)
        X = hs.interpolate_state(self.t, np.hstack([self.q, self.v]), np.hstack([self.v, self.a]), times)
        nq = self.q.shape[1]
        return {"q": X[:, :nq], "v": X[:, nq:], "u": hs.interpolate_control(self.t, self.u, times)}

    def warm_start(self) -> dict:
        """``{"grid": {q, v, a, u}, "lengths"}``: the ``warm_start`` argument of :func:`~tailmorph.trajopt.solve.solve`."""
        return {"grid": {k: getattr(self, k) for k in ("q", "v", "a", "u")}, "lengths": self.lengths}

    def to_frame(self) -> pd.DataFrame:
        """Tidy grid: one row per collocation point with t, every q/v column, u columns and target."""
        if self.q is None:
            return pd.DataFrame({"t": self.t})
        names = self.joint_names
        cols = {"t": self.t}
        for i, nm in enumerate(names):
            cols[f"q_{nm}"] = self.q[:, i]
        for i, nm in enumerate(names):
            cols[f"v_{nm}"] = self.v[:, i]
        for i, nm in enumerate(names[3:]):
            cols[f"u_{nm}"] = self.u[:, i]
        for i, ax in enumerate(("roll", "pitch", "yaw")):
            cols[f"target_{ax}"] = self.target[:, i]
        return pd.DataFrame(cols)

    def starts_frame(self) -> pd.DataFrame:
        """One row per start: kind, status, success, cost, iterations, seconds."""
        return pd.DataFrame([s.to_dict() for s in self.starts])

    # ------------------------------------------------------- solve JSON
    def to_dict(self, include_grid: bool = True) -> dict:
        """The solve JSON (README "Solve JSON"): JSON-ready, grid arrays as lists under ``"grid"``.

        ``target`` is the target *id* here; the target angles are ``grid["target"]``.
        """
        p, m, val = self.problem, self.metrics, self.validation
        d = {
            "links": self.n_links,
            "variable_lengths": None if p is None else p.variable_lengths,
            "config": self.config,
            "target": self.target_id,
            "target_label": None if p is None else p.target.label,
            "lengths": [float(x) for x in self.lengths],
            "success": bool(self.success),
            "status": self.status,
            "cost": finite_or_none(self.cost),
            "iterations": int(self.iterations),
            "solve_seconds": self.solve_seconds,
            "build_seconds": self.build_seconds,
            "wall_seconds": self.wall_seconds,
            "starts": [s.to_dict() for s in self.starts],
            "best_start": self.best_start,
            "dt": None if p is None else p.grid.dt,
            "duration": None if p is None else p.grid.duration,
            "joint_names": list(self.joint_names),
            "validation": None if val is None else val.to_dict(),
            "tip_speed_max": m.tip_speed_max if m else None,
            "joint_effort": list(m.joint_effort) if m else None,
            "max_total_effort": m.max_total_effort if m else None,
            "constraint_activity": dict(m.activity) if m else None,
            "metrics": None if m is None else m.to_dict(),
            "worker": self.worker,
            "error": self.error,
            "code": self.code,
            "peak_memory_mb": self.peak_memory_mb,
            "problem": None if p is None else p.to_dict(),
        }
        if include_grid:
            d["grid"] = {k: None if getattr(self, k) is None else getattr(self, k).tolist() for k in GRID_ARRAYS}
        return d

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "SolutionRecord":
        """Inverse of :meth:`to_dict`; also reads solve JSON written before ``metrics`` was a key."""
        if d.get("problem") is None and d.get("error") is None:
            raise ValueError("a solution record needs its 'problem' (the problem as solved); this mapping has none")
        problem = None if d.get("problem") is None else Problem.from_dict(d["problem"])
        metrics = d.get("metrics")
        if metrics is None and d.get("tip_speed_max") is not None:  # solve JSON before the "metrics" key
            metrics = {"cost": d.get("cost"), "tip_speed_max": d["tip_speed_max"], "joint_effort": d["joint_effort"],
                       "max_total_effort": d["max_total_effort"], "activity": d.get("constraint_activity")}
        metrics = None if metrics is None else Metrics.from_dict(metrics)
        validation = None if d.get("validation") is None else Validation.from_dict(d["validation"])
        grid = d.get("grid") or {}
        lengths = d.get("lengths") or (problem.design.lengths if problem else ())
        return cls(
            config=d.get("config") or (problem.config_name if problem else ""),
            target_id=int(d["target"]) if d.get("target") is not None else int(problem.target.target_id),
            problem=problem, success=bool(d.get("success")), status=str(d.get("status")), cost=float_or_nan(d.get("cost")),
            best_start=d.get("best_start"), iterations=int(d.get("iterations") or 0), lengths=lengths,
            starts=tuple(d.get("starts") or ()), metrics=metrics, validation=validation,
            **{k: grid.get(k) for k in GRID_ARRAYS}, joint_names=tuple(d.get("joint_names") or ()),
            build_seconds=d.get("build_seconds"), solve_seconds=d.get("solve_seconds"),
            wall_seconds=d.get("wall_seconds"), worker=d.get("worker"), error=d.get("error"),
            code=d.get("code"), peak_memory_mb=d.get("peak_memory_mb"),
        )

    # --------------------------------------------------------- store row
    def to_row(self) -> dict:
        """The store's row: ``config, target`` (the id), the result columns, ``starts`` (dicts) and ``arrays`` (npz bytes).

        Plain JSON-able values plus one ``bytes`` field, so it travels through a
        process pool or a Dask cluster unchanged; :meth:`Store.write_result
        <tailmorph.campaign.store.Store.write_result>` stores it.
        """
        arrays = None
        if self.t is not None:
            arrays = encode_arrays({**{k: getattr(self, k) for k in GRID_ARRAYS},
                                    "lengths": self.lengths, "joint_names": np.array(self.joint_names)})
        return {
            "config": self.config, "target": self.target_id, "success": bool(self.success), "status": str(self.status),
            "cost": finite_or_none(self.cost), "best_start": self.best_start, "iterations": int(self.iterations),
            "lengths": [float(x) for x in self.lengths],
            "metrics": None if self.metrics is None else self.metrics.to_dict(),
            "validation": None if self.validation is None else self.validation.to_dict(),
            "starts": [s.to_dict() for s in self.starts], "build_seconds": finite_or_none(self.build_seconds),
            "solve_seconds": finite_or_none(self.solve_seconds), "wall_seconds": finite_or_none(self.wall_seconds),
            "worker": self.worker, "error": self.error, "code": self.code,
            "peak_memory_mb": finite_or_none(self.peak_memory_mb), "arrays": arrays,
        }

    @classmethod
    def from_row(cls, row: Mapping[str, Any], problem: Problem | None = None) -> "SolutionRecord":
        """Inverse of :meth:`to_row`, with the problem as solved (the store keeps it in its own column).

        Arrays missing from ``row["arrays"]`` read as None; the lengths fall back to
        ``row["lengths"]``, then to the problem's design.
        """
        arrays = decode_arrays(row["arrays"]) if row.get("arrays") is not None else {}
        lengths = arrays.get("lengths")
        if lengths is None:
            lengths = row.get("lengths") or (problem.design.lengths if problem is not None else ())
        names = arrays.get("joint_names")
        metrics, validation = row.get("metrics"), row.get("validation")
        return cls(
            config=row["config"], target_id=int(row["target"]), problem=problem, success=bool(row["success"]),
            status=row["status"], cost=float_or_nan(row.get("cost")), best_start=row.get("best_start"),
            iterations=int(row.get("iterations") or 0), lengths=lengths, starts=tuple(row.get("starts") or ()),
            metrics=None if metrics is None else Metrics.from_dict(metrics),
            validation=None if validation is None else Validation.from_dict(validation), **{k: arrays.get(k) for k in GRID_ARRAYS},
            joint_names=() if names is None else tuple(str(x) for x in names),
            build_seconds=row.get("build_seconds"), solve_seconds=row.get("solve_seconds"),
            wall_seconds=row.get("wall_seconds"), worker=row.get("worker"), error=row.get("error"),
            code=row.get("code"), peak_memory_mb=row.get("peak_memory_mb"),
        )


def as_record(sol) -> SolutionRecord:
    """``sol`` as a :class:`SolutionRecord`: a record (what :func:`~tailmorph.trajopt.solve.solve`
    returns) or a solve-JSON mapping (:meth:`SolutionRecord.from_dict`)."""
    if isinstance(sol, SolutionRecord):
        return sol
    if isinstance(sol, Mapping):
        return SolutionRecord.from_dict(sol)
    raise TypeError(f"expected a SolutionRecord or a solve-JSON mapping, got {type(sol).__name__}")
