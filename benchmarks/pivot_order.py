"""MUMPS ordering against the length border (issue 23): IPOPT's linear-algebra seconds per ordering.

Variable lengths put n length variables into every point's rows: a dense border of
the KKT matrix. This script solves the first ``--iterations`` IPOPT iterations of
one problem (``--links`` n, smooth basis with ``--modes`` per plane, motors,
self-collision rows, the study's grid, zero start, target 0, lengths optimised
with ``--min-link-length`` unless ``--uniform``) once per ordering
(``--orders``, names of ``tailmorph.trajopt.options.PIVOT_ORDERS``) and prints,
per ordering: IPOPT's ``PDSystemSolverTotal`` wall seconds (the linear algebra:
factorisations and back-solves), the function-evaluation seconds, the objective
after the last iteration (equal objectives: the same iterates) and the peak memory
of the process so far. The machine is shared: compare orderings within one run.

Example::

    python benchmarks/pivot_order.py --links 20 --iterations 6 --orders mumps,metis,qamd
"""

from __future__ import annotations

import argparse
import os
import re
import resource
import sys
import tempfile
from dataclasses import replace

from tailmorph.dynamics.collision import CollisionGeometry
from tailmorph.model.basis import ChainModel
from tailmorph.trajopt.nlp import build_nlp, clear_cache
from tailmorph.trajopt.problem import Grid, default_problem
from tailmorph.trajopt.settings import ProblemSettings
from tailmorph.trajopt.solve import solve


def _seconds(log: str, timer: str) -> float:
    m = re.search(rf"{timer}\.*:\s+[\d.]+ \(sys:\s+[\d.]+ wall:\s+([\d.]+)\)", log)
    return float(m.group(1)) if m else float("nan")


def _ipopt_output(run):
    """(``run()``, what was printed on file descriptor 1 meanwhile): IPOPT prints from C, not through sys.stdout."""
    with tempfile.TemporaryFile() as tmp:
        sys.stdout.flush()
        saved = os.dup(1)
        os.dup2(tmp.fileno(), 1)
        try:
            result = run()
        finally:
            os.dup2(saved, 1)
            os.close(saved)
        tmp.seek(0)
        return result, tmp.read().decode(errors="replace")


def measure(n: int, modes: int, iterations: int, order: str, variable: bool, min_link_length: float) -> dict:
    settings = ProblemSettings(grid=Grid(), starts=("zero",), chain=ChainModel("smooth", modes, "motors"),
                               collision=CollisionGeometry(self_collision=True)).with_settings(min_link_length=min_link_length)
    problem = default_problem(n, 0, variable_lengths=variable, settings=settings)
    ipopt = replace(problem.solver.ipopt, max_iter=iterations, pivot_order=order,
                    extra=(("print_level", 5), ("print_timing_statistics", "yes")))
    problem = replace(problem, solver=replace(problem.solver, ipopt=ipopt))
    clear_cache()
    nlp = build_nlp(problem)
    sol, log = _ipopt_output(lambda: solve(problem))
    last = [line for line in log.splitlines() if re.match(r"^\s*\d+\s+[-\d.e+]+\s", line)]
    return {"order": order, "linear_algebra_s": _seconds(log, "PDSystemSolverTotal"),
            "function_evaluations_s": _seconds(log, "Function Evaluations"), "iterations": sol.iterations,
            "objective": float(last[-1].split()[1]) if last else float("nan"), "rows": int(nlp.lbg.size),
            "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--links", type=int, default=20)
    ap.add_argument("--modes", type=int, default=3)
    ap.add_argument("--iterations", type=int, default=6)
    ap.add_argument("--orders", default="mumps,metis,qamd")
    ap.add_argument("--uniform", action="store_true", help="equal fixed lengths (no length border)")
    ap.add_argument("--min-link-length", type=float, default=0.01)
    a = ap.parse_args(argv)
    print(f"n = {a.links}, smooth {a.modes} modes per plane, motors, self-collision rows, "
          f"{'equal fixed' if a.uniform else 'optimised'} lengths, {a.iterations} IPOPT iterations, target 0")
    print(f"{'order':>7} {'linear algebra s':>17} {'f evals s':>10} {'iters':>6} {'objective':>14} {'rows':>7} {'peak MB':>8}")
    for order in a.orders.split(","):
        r = measure(a.links, a.modes, a.iterations, order, not a.uniform, a.min_link_length)
        print(f"{r['order']:>7} {r['linear_algebra_s']:>17.2f} {r['function_evaluations_s']:>10.2f} {r['iterations']:>6} "
              f"{r['objective']:>14.7e} {r['rows']:>7} {r['peak_mb']:>8.0f}", flush=True)


if __name__ == "__main__":
    sys.exit(main())
