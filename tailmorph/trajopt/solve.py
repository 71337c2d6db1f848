"""``solve(problem) -> SolutionRecord``: multi-start IPOPT, validation and metrics.

Every start of ``problem.starts`` is solved from its initial guess (see
:mod:`tailmorph.trajopt.guesses`); each start's IPOPT status, cost, iterations
and wall time are recorded. The answer is the lowest-cost **converged** start
(IPOPT ``Solve_Succeeded``, or also ``Solved_To_Acceptable_Level`` when
``AcceptanceOptions.accept_acceptable``; the status words are
:mod:`tailmorph.trajopt.status`'s). A start that did not converge is never
the answer; if none converged the record has ``success = False``, the
status of the best failed start, and no metrics or validation. A converged
start whose trajectory fails validation — its angles differ from the
collocation angles by more than ``AcceptanceOptions.validation_tol`` (rad) when
each interval is re-simulated from its knot, or its angular momentum about the
pivot is not zero within ``AcceptanceOptions.momentum_tol`` (see
:mod:`tailmorph.trajopt.validation`) — is not a result either: its start record
reads ``Validation_Failed`` and the next-cheapest converged start is validated.
If none passes, the record is failed with status ``Validation_Failed`` (and
keeps the lowest-cost trajectory, its metrics and validation for inspection).
So ``success`` means converged **and** validated.

The answer is a :class:`~tailmorph.trajopt.record.SolutionRecord` — frozen, its
``metrics`` and ``validation`` typed — the same record a campaign stores and the
loaders read back. :func:`solve_run` also hands back the NLP it was solved on.

With ``TranscriptionOptions.collision_constraints = "lazy"`` a start is first solved
without collision rows; a converged answer that violates a pair is solved again, from
the same guess, with the violated pairs added (the pairs stay for the later starts). Its
record's iterations and seconds are those of all its runs; the builds count as build time.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from ..model.urdf import joint_names
from ..transcription import hermite_simpson as hs
from .constraints import ConstraintTable
from .guesses import make_guess
from .metrics import compute_metrics, tracking_cost
from .nlp import TranscribedNLP, build_nlp
from .problem import Problem
from .record import SolutionRecord
from .status import ERROR_PREFIX, VALIDATION_FAILED, converged as _is_converged
from .stored import StartRecord
from .validation import validate

__all__ = ["SolveRun", "solve", "solve_run"]


@dataclass(frozen=True)
class SolveRun:
    """What :func:`solve_run` returns: the ``record`` and the transient ``nlp`` it was solved on.

    ``nlp`` is the :class:`~tailmorph.trajopt.nlp.TranscribedNLP` built last (under
    ``collision_constraints = "lazy"`` it holds the collision pairs added: ``nlp.key.collision_pairs``).
    It is cached per structure and holds CasADi functions: use it in this process; it is never stored.
    """

    record: SolutionRecord
    nlp: TranscribedNLP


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
    return _is_converged(status, problem.solver.acceptance.accept_acceptable)


def solve(problem: Problem, warm_start: dict | None = None, validate_solution: bool = True,
          guesses: dict[str, dict] | None = None) -> SolutionRecord:
    """Solve ``problem`` from each of its starts; keep the lowest-cost converged one.

    Returns its :class:`~tailmorph.trajopt.record.SolutionRecord` (``config`` is ``problem.config_name``;
    change it with ``with_``). The arguments are :func:`solve_run`'s.
    """
    return solve_run(problem, warm_start, validate_solution, guesses).record


def solve_run(problem: Problem, warm_start: dict | None = None, validate_solution: bool = True,
              guesses: dict[str, dict] | None = None) -> SolveRun:
    """:func:`solve`, returning the record and the NLP it was solved on (:class:`SolveRun`).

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
            status, iters, evals, cost, w = f"{ERROR_PREFIX}{exc}".splitlines()[0][:200], 0, float("nan"), float("nan"), None
        ok = _converged(status, problem) and np.isfinite(cost)
        seconds = time.perf_counter() - t0
        records.append(StartRecord(kind, status, bool(ok), cost, iters, seconds, evals))
        if ok:
            converged.append((cost, kind, w, iters))
        if not ok and (best_failed is None or (np.isfinite(cost) and cost < best_failed[0])):
            best_failed = (cost if np.isfinite(cost) else np.inf, kind, status, max(iters, 0))
    solve_seconds = time.perf_counter() - t_all - rebuilds

    answer = dict(config=problem.config_name, target_id=int(problem.target.target_id), problem=problem,
                  build_seconds=float(build_seconds), solve_seconds=float(solve_seconds), t=t, target=target,
                  joint_names=tuple(joint_names(problem.n_links)))
    if not converged:
        record = SolutionRecord(**answer, success=False, status=best_failed[2] if best_failed else "no starts",
                                cost=float("nan"), best_start=None, iterations=best_failed[3] if best_failed else 0,
                                lengths=lengths0, starts=tuple(records))
        return SolveRun(record, nlp)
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
    record = SolutionRecord(**answer, success=bool(success), status=str(status), cost=float(cost), best_start=kind,
                            iterations=int(iters), lengths=lengths, starts=tuple(records), q=q, v=v, a=a, u=u,
                            validation=validation, metrics=metrics)
    return SolveRun(record, nlp)
