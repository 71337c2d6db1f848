"""Mesh-refinement evidence: re-solve a converged result on a finer grid.

A converged Hermite–Simpson solution is interpolated onto a grid ``factor``
times finer (states by the cubic Hermite interpolant the transcription
defines, torques and accelerations by its piecewise quadratics) and solved
again from that single start. If the discretisation were too coarse, the
finer grid would find a noticeably different optimum; the relative change of
the tracking error is the evidence (``docs/model.md``, "Mesh refinement").
"""

from __future__ import annotations

import time

import numpy as np

from ..transcription import hermite_simpson as hs
from .options import BARRIER_STARTS
from .problem import Grid
from .record import SolutionRecord
from .solve import solve
from .validation import Refinement

__all__ = ["NOT_REFINABLE", "Refinement", "interpolated_guess", "refinable", "refine"]

#: IPOPT options of the refined solve: the start is already near the optimum, so a small barrier
#: parameter and bound push keep IPOPT from throwing it back into the interior.
WARM_IPOPT = tuple((k, BARRIER_STARTS["warm"][k]) for k in ("bound_frac", "bound_push", "mu_init"))


#: Why explicit-dynamics solutions are not refined (measured).
NOT_REFINABLE = ("explicit-dynamics solutions are not refined — the finer grid's expanded articulated-body NLP "
                 "does not fit in memory (a uniform-5 refinement reached 17.8 GB)")


def refinable(solver) -> bool:
    """Whether solutions obtained with ``solver`` (:class:`SolverOptions`) can be refined: implicit or momentum dynamics (not explicit)."""
    return solver.transcription.dynamics != "explicit"


def interpolated_guess(solution: SolutionRecord, t_fine: np.ndarray) -> dict:
    """The solution's trajectory on the times ``t_fine`` (a collocation grid), as a start."""
    X = solution.interpolate(t_fine)
    return {"q": X["q"], "v": X["v"], "a": hs.interpolate_control(solution.t, solution.a, t_fine), "u": X["u"],
            "lengths": np.asarray(solution.lengths, float)}


def refine(solution: SolutionRecord, factor: int = 2) -> Refinement:
    """Re-solve a converged ``solution`` on a grid ``factor`` times finer from its interpolation.

    The evidence is returned, not attached: ``solution.with_refinement(refine(solution))`` is the
    record with it (what ``tailmorph solve --refine`` and a campaign's ``[refine]`` store).
    """
    if solution.q is None:
        raise ValueError("refine needs a converged solution (this one has no trajectory)")
    p = solution.problem
    if not refinable(p.solver):
        raise ValueError(f"refine: {NOT_REFINABLE}; solve with momentum (the default) or implicit dynamics to refine")
    grid = Grid(dt=p.grid.dt / factor, duration=p.grid.duration)
    solver = p.solver.with_(extra=WARM_IPOPT)  # merged over the solve's own raw IPOPT options
    fine = p.with_(grid=grid, solver=solver)
    if p.variable_lengths:  # the lengths are variables: start them at the coarse optimum
        fine = fine.with_(design=fine.design.__class__(tuple(solution.lengths), fine.design.body))
    t0 = time.perf_counter()
    t_fine = hs.collocation_times(grid.duration, grid.dt)
    sol = solve(fine, guesses={"interpolated": interpolated_guess(solution, t_fine)})
    seconds = time.perf_counter() - t0
    cost = sol.cost if sol.q is not None else float("nan")
    change = (cost - solution.cost) / solution.cost if np.isfinite(cost) and solution.cost > 0 else float("nan")
    return Refinement(grid.dt, sol.status, bool(sol.success), float(cost), float(change), int(sol.iterations), seconds)
