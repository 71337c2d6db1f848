"""``solve(problem) -> Solution``: multi-start IPOPT, validation and metrics.

Every start of ``problem.starts`` is solved from its initial guess (see
:mod:`tailmorph.trajopt.guesses`); each start's IPOPT status, cost, iterations
and wall time are recorded. The answer is the lowest-cost **converged** start
(IPOPT ``Solve_Succeeded``, or also ``Solved_To_Acceptable_Level`` when
``AcceptanceOptions.accept_acceptable``). A start that did not converge is never
the answer; if none converged the solution has ``success = False``, the
status of the best failed start, and no metrics or validation. A converged
start whose trajectory fails validation — its angles differ from the
collocation angles by more than ``AcceptanceOptions.validation_tol`` (rad) when
each interval is re-simulated from its knot, or its angular momentum about the
pivot is not zero within ``AcceptanceOptions.momentum_tol`` (see
:mod:`tailmorph.trajopt.validation`) — is not a result either: its start record
reads ``Validation_Failed`` and the next-cheapest converged start is validated.
If none passes, the solution is failed with status ``Validation_Failed`` (and
keeps the lowest-cost trajectory for inspection).

With ``TranscriptionOptions.collision_constraints = "lazy"`` a start is first solved
without collision rows; a converged answer that violates a pair is solved again, from
the same guess, with the violated pairs added (the pairs stay for the later starts). Its
record's iterations and seconds are those of all its runs; the builds count as build time.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

from ..model.urdf import joint_names
from ..transcription import hermite_simpson as hs
from .constraints import ConstraintTable
from .guesses import make_guess
from .metrics import Metrics, compute_metrics, tracking_cost
from .nlp import build_nlp
from .problem import Problem
from .record import SolutionRecord, StartRecord
from .refine import Refinement
from .validation import Validation, validate

CONVERGED = ("Solve_Succeeded",)
#: Status of a converged start whose re-simulation differs by more than ``AcceptanceOptions.validation_tol``.
VALIDATION_FAILED = "Validation_Failed"
ACCEPTABLE = ("Solved_To_Acceptable_Level",)


@dataclass
class Solution:
    """The result of :func:`solve`.

    Attributes
    ----------
    problem : Problem
        The problem as solved (every default filled in).
    success : bool
        Some start converged.
    status : str
        IPOPT status of the answer (or of the lowest-cost failed start).
    cost : float
        Tracking error of the answer, rad²·s (NaN when no start converged). A
        ``Validation_Failed`` solution keeps its cost, grid and metrics for
        inspection but has ``success = False``.
    best_start : str or None
    starts : list of StartRecord
    t : (2N+1,) collocation times, s
    q, v, a : (2N+1, nq) angles rad, rates rad/s, accelerations rad/s², in ``joint_names`` order
    u : (2N+1, 2n) tail torques, N·m, tail-joint order
    target : (2N+1, 3) target roll, pitch, yaw, rad
    lengths : (n,) link lengths of the answer, m (optimised when variable)
    build_seconds, solve_seconds : float
    iterations : int
        IPOPT iterations of the start that ``status`` describes: the answer's start
        when some start converged (also for ``Validation_Failed``), else the
        lowest-cost failed start (the one whose status is reported).
    validation : Validation or None
    metrics : Metrics or None
    refinement : Refinement or None
        Mesh-refinement evidence (:func:`tailmorph.trajopt.refine.refine`), when asked for.
    """

    problem: Problem
    success: bool
    status: str
    cost: float
    best_start: str | None
    starts: list[StartRecord]
    t: np.ndarray
    q: np.ndarray | None
    v: np.ndarray | None
    a: np.ndarray | None
    u: np.ndarray | None
    target: np.ndarray
    lengths: np.ndarray
    build_seconds: float
    solve_seconds: float
    iterations: int
    validation: Validation | None = None
    metrics: Metrics | None = None
    refinement: "Refinement | None" = None

    @property
    def joint_names(self) -> list[str]:
        return joint_names(self.problem.n_links)

    def interpolate(self, times) -> dict:
        """States (cubic Hermite) and torques (quadratic) at arbitrary ``times``, s."""
        x = np.hstack([self.q, self.v])
        f = np.hstack([self.v, self.a])
        X = hs.interpolate_state(self.t, x, f, np.asarray(times))
        nq = self.q.shape[1]
        return {"q": X[:, :nq], "v": X[:, nq:], "u": hs.interpolate_control(self.t, self.u, np.asarray(times))}

    def to_record(self, **changes) -> SolutionRecord:
        """This solution as a :class:`~tailmorph.trajopt.record.SolutionRecord`; ``changes`` override its fields.

        The campaign passes e.g. ``config=`` (its configuration name; default
        ``problem.config_name``), ``worker=`` and ``wall_seconds=``.
        """
        p = self.problem
        record = SolutionRecord(
            config=p.config_name, target_id=int(p.target.target_id), problem=p, success=bool(self.success),
            status=str(self.status), cost=self.cost, best_start=self.best_start, iterations=int(self.iterations),
            lengths=np.asarray(self.lengths, float), starts=tuple(self.starts),
            metrics=self.metrics.to_dict() if self.metrics else None, validation=self.validation_dict(),
            t=self.t, q=self.q, v=self.v, a=self.a, u=self.u, target=self.target, joint_names=tuple(self.joint_names),
            build_seconds=float(self.build_seconds), solve_seconds=float(self.solve_seconds),
        )
        return record.with_(**changes) if changes else record

    def to_dict(self, include_grid: bool = True) -> dict:
        """JSON-ready dict (README "Solve JSON"): :meth:`SolutionRecord.to_dict` of :meth:`to_record`."""
        return self.to_record().to_dict(include_grid)

    def validation_dict(self) -> dict | None:
        """The validation record, with the refinement (if any) under ``"refinement"``: the shape stores hold too."""
        if self.validation is None:
            return None
        d = self.validation.to_dict()
        if self.refinement is not None:
            d["refinement"] = self.refinement.to_dict()
        return d

    def starts_frame(self) -> pd.DataFrame:
        """One row per start: kind, status, success, cost, iterations, seconds."""
        return self.to_record().starts_frame()

    def to_frame(self) -> pd.DataFrame:
        """Tidy grid: one row per collocation point with t, every q/v column, u columns and target."""
        return self.to_record().to_frame()


def _trajectory(nlp, w: np.ndarray, lengths0: np.ndarray, tail_length: float) -> tuple:
    """(q, v, a, u, lengths) of a decision vector; optimised lengths rescaled to the exact tail length."""
    parts = nlp.unpack(w, lengths0)
    lengths = parts["lengths"] if parts["lengths"] is not None else lengths0
    lengths = np.asarray(lengths) * (tail_length / float(np.sum(lengths)))  # remove IPOPT round-off
    return parts["q"], parts["v"], parts["a"], parts["u"], lengths


def _timed_build(problem: Problem, pairs) -> tuple:
    """(NLP holding these collision pairs, build seconds — 0 when it came from the cache)."""
    t0 = time.perf_counter()
    nlp = build_nlp(problem, collision_pairs=pairs)
    seconds = time.perf_counter() - t0
    return nlp, (0.0 if seconds < 0.5 * nlp.build_seconds else seconds)  # cached: its cost was reported once


def _iterations(stats: dict) -> int:
    """IPOPT's iteration count from CasADi's solver stats.

    When IPOPT stops before its first iteration (e.g. ``Invalid_Option``) CasADi leaves
    ``iter_count`` unset, and it reads as garbage. IPOPT then evaluated nothing: 0.
    """
    count = int(stats.get("iter_count", 0))
    calls = [int(v) for k, v in stats.items() if k.startswith("n_call_nlp_")]
    return 0 if count < 0 or (calls and max(calls) == 0) else count


def _run_ipopt(nlp, w0: np.ndarray, params) -> tuple[str, int, float, float, np.ndarray]:
    """One IPOPT run from ``w0``: (status, iterations, function-evaluation s, tracking error rad²·s, w)."""
    res = nlp.solver(x0=w0, p=params, lbx=nlp.lbx, ubx=nlp.ubx, lbg=nlp.lbg, ubg=nlp.ubg)
    stats = nlp.solver.stats()
    w = np.array(res["x"]).ravel()
    # The tracking error: the objective may carry a weight and a torque regularisation.
    return (str(stats.get("return_status", "unknown")), _iterations(stats),
            float(sum(v for k, v in stats.items() if k.startswith("t_wall_nlp"))), float(nlp.tracking_cost(w, params)), w)


#: A collision pair the NLP does not hold counts as violated above this value of its constraint, m²
#: (IPOPT holds the pairs it has to about this accuracy).
COLLISION_CHECK_TOL = 1e-8


def _collision_violations(table: ConstraintTable, nlp, w: np.ndarray, lengths0, held) -> tuple:
    """The pairs of ``table`` not in ``held`` whose collision value exceeds :data:`COLLISION_CHECK_TOL` at some point."""
    if not table.n_collision:
        return ()
    parts = nlp.unpack(w, lengths0)
    lengths = parts["lengths"] if parts["lengths"] is not None else lengths0
    worst = table.collision_values(parts["q"], lengths).max(axis=1)
    return tuple(pair for pair, g in zip(table.pairs, worst) if g > COLLISION_CHECK_TOL and pair not in held)


def _converged(status: str, problem: Problem) -> bool:
    return status in CONVERGED or (problem.solver.acceptance.accept_acceptable and status in ACCEPTABLE)


def solve(problem: Problem, warm_start: dict | None = None, validate_solution: bool = True,
          guesses: dict[str, dict] | None = None) -> Solution:
    """Solve ``problem`` from each of its starts; keep the lowest-cost converged one.

    Parameters
    ----------
    problem : Problem
    warm_start : dict, optional
        ``{"grid": {"q","v","a","u"}, "lengths": (n',)}`` of a solution of another
        chain (e.g. ``solution.to_dict()``-like arrays for n − 1 links), used by
        the ``"continuation"`` start kind (appended automatically when given).
    validate_solution : bool
        Re-simulate the answer (default True).
    guesses : dict, optional
        ``{kind: {"q","v","a","u","lengths"}}`` ready-made starts on this problem's
        grid (e.g. an interpolated coarser solution); when given they *replace*
        ``problem.starts``.
    """
    starts = tuple(problem.starts)
    if warm_start is not None and "continuation" not in starts:
        starts = starts + ("continuation",)
        problem = problem.with_(starts=starts)
    lazy = problem.solver.transcription.collision_constraints == "lazy"
    every_pair = ConstraintTable.for_problem(problem)
    working: tuple[tuple[int, int], ...] = () if lazy else every_pair.pairs  # the collision rows the NLP holds
    nlp, build_seconds = _timed_build(problem, working)
    t = hs.collocation_times(problem.grid.duration, problem.grid.dt)
    target = problem.target.angles(t)
    lengths0 = np.asarray(problem.design.lengths)
    rest_cost = tracking_cost(t, np.zeros((t.size, problem.design.nq)), target)
    params = nlp.params(target, lengths0, problem.solver.ipopt.objective_weight(rest_cost))

    records: list[StartRecord] = []
    converged: list[tuple[float, str, np.ndarray, int]] = []  # (cost, kind, w, iterations)
    best_failed = None  # (cost, kind, status, iterations) of the lowest-cost failed start
    t_all, rebuilds = time.perf_counter(), 0.0
    for kind in (starts if guesses is None else tuple(guesses)):
        t0 = time.perf_counter()
        try:
            guess = make_guess(kind, problem, t, warm_start) if guesses is None else guesses[kind]
            if guess.get("fallback"):
                kind = f"{kind}({guess['fallback']}-fallback)"
            w0 = nlp.pack(guess["q"], guess["v"], guess["a"], guess["u"], guess["lengths"])
            status, iters, evals, cost, w = _run_ipopt(nlp, w0, params)
            while lazy and _converged(status, problem):
                over = _collision_violations(every_pair, nlp, w, lengths0, working)
                if not over:
                    break
                working = tuple(sorted(set(working) | set(over)))
                t_rebuild = time.perf_counter()
                nlp, seconds = _timed_build(problem, working)
                build_seconds += seconds
                rebuilds += time.perf_counter() - t_rebuild
                t0 += time.perf_counter() - t_rebuild  # a build is not part of the start's time
                status, more, more_evals, cost, w = _run_ipopt(nlp, w0, params)
                iters, evals = iters + more, evals + more_evals
        except RuntimeError as exc:  # CasADi evaluation errors (e.g. NaN) or a failed guess simulation
            status, iters, evals, cost, w = f"Error: {exc}".splitlines()[0][:200], 0, float("nan"), float("nan"), None
        ok = _converged(status, problem) and np.isfinite(cost)
        seconds = time.perf_counter() - t0
        records.append(StartRecord(kind, status, bool(ok), cost, iters, seconds, evals))
        if ok:
            converged.append((cost, kind, w, iters))
        if not ok and (best_failed is None or (np.isfinite(cost) and cost < best_failed[0])):
            best_failed = (cost if np.isfinite(cost) else np.inf, kind, status, max(iters, 0))
    solve_seconds = time.perf_counter() - t_all - rebuilds

    if not converged:
        return Solution(
            problem=problem,
            success=False,
            status=best_failed[2] if best_failed else "no starts",
            cost=float("nan"),
            best_start=None,
            starts=records,
            t=t,
            q=None,
            v=None,
            a=None,
            u=None,
            target=target,
            lengths=lengths0,
            build_seconds=build_seconds,
            solve_seconds=solve_seconds,
            iterations=best_failed[3] if best_failed else 0,
        )
    # Lowest cost first; a converged start whose trajectory fails validation is not a result, so the
    # next one is validated (validation runs only until one passes).
    converged.sort(key=lambda c: c[0])
    checked = []  # (candidate, arrays, validation)
    for candidate in converged:
        arrays = _trajectory(nlp, candidate[2], lengths0, problem.design.body.tail_length)
        q, v, a, u, lengths = arrays
        validation = validate(problem, t, q, v, u, lengths, target, a) if validate_solution else None
        checked.append((candidate, arrays, validation))
        if validation is None or validation.passes(problem.solver.acceptance):
            break
        records = [replace(r, success=False, status=VALIDATION_FAILED) if r.kind == candidate[1] else r for r in records]
    success = validation is None or validation.passes(problem.solver.acceptance)
    # The answer: the first that passed, or (none passed) the lowest-cost one, kept for inspection as failed.
    (cost, kind, w, iters), (q, v, a, u, lengths), validation = checked[-1] if success else checked[0]
    metrics = compute_metrics(problem, t, q, v, u, target, lengths)
    status = VALIDATION_FAILED if not success else next(r.status for r in records if r.kind == kind)
    return Solution(
        problem=problem,
        success=success,
        status=status,
        cost=cost,
        best_start=kind,
        starts=records,
        t=t,
        q=q,
        v=v,
        a=a,
        u=u,
        target=target,
        lengths=np.asarray(lengths),
        build_seconds=build_seconds,
        solve_seconds=solve_seconds,
        iterations=iters,
        validation=validation,
        metrics=metrics,
    )
