"""What limits IPOPT's linear algebra (issue 4): size and cost of the KKT factorisation against n.

For each link count, a few IPOPT iterations of the default problem (target 0,
``zero`` start) are run with IPOPT's detailed log written to a file
(``output_file``, ``file_print_level 7``), and the log is parsed for:

* ``vars`` / ``eq`` / ``ineq``: size of the NLP;
* ``nnz KKT``: nonzeros of the Hessian + both Jacobians (the KKT matrix IPOPT factorises);
* ``factor Mdbl``: doubles MUMPS needs to hold the factor (``INFO(9)``, median
  over the factorisations), in millions — the fill-in;
* ``fill``: factor doubles / KKT nonzeros;
* ``fact/it``: numerical factorisations per iteration, not counting the one
  IPOPT makes before the first iteration for its starting multipliers (more
  than 1 means inertia correction: IPOPT re-factorises with a larger
  regularisation when the inertia is wrong);
* ``wrong inertia``: factorisations rejected for wrong inertia;
* ``s/fact``: linear-system seconds (factorisations and their solves) / factorisations.

A block-banded KKT matrix whose blocks are w wide costs ≈ N·w³ per
factorisation; the dense inverse-dynamics rows make w grow with n, so the
cost per factorisation grows roughly like n³. The machine is shared and noisy.

Flags: ``--links`` (1–6), ``--iterations`` (4), ``--dt`` (0.004 s), ``--dynamics`` (implicit or
explicit; the default is implicit, the form of the kept table, not the package default). How
long: one NLP build per link count plus that many IPOPT iterations; the 20-iteration table in
``benchmarks/README.md`` (third session) did not record its wall time;
``--links 1 --iterations 2 --dt 0.02`` takes a few seconds.

Example::

    python benchmarks/kkt_factor.py --links 1,2,3,4,5,6 --iterations 4
"""

from __future__ import annotations

import argparse
import re
import statistics
import sys
import tempfile
from pathlib import Path

from tailmorph.trajopt.problem import Grid, SolverOptions, default_problem
from tailmorph.trajopt.solve import solve


def _parse(log: str) -> dict:
    def grab(pattern, cast=int):
        m = re.search(pattern, log)
        return cast(m.group(1)) if m else float("nan")

    factor = [int(x) for x in re.findall(r"Number of doubles for MUMPS to hold factorization \(INFO\(9\)\) = (\d+)", log)]
    n_fact = len(re.findall(r"Calling MUMPS-2 for numerical factorization", log))
    wrong_inertia = len(re.findall(r"Factorization failed with retval = 2", log))
    iters = grab(r"Number of Iterations\.+:\s+(\d+)")
    pd_wall = grab(r"PDSystemSolverTotal\.+:\s+[\d.]+ \(sys:\s+[\d.]+ wall:\s+([\d.]+)\)", float)
    nnz = sum(grab(p) for p in (r"equality constraint Jacobian\.+:\s+(\d+)", r"inequality constraint Jacobian\.:\s+(\d+)",
                                 r"Lagrangian Hessian\.+:\s+(\d+)"))
    return {
        "vars": grab(r"Total number of variables\.+:\s+(\d+)"),
        "eq": grab(r"Total number of equality constraints\.+:\s+(\d+)"),
        "ineq": grab(r"Total number of inequality constraints\.+:\s+(\d+)"),
        "nnz": nnz,
        "factor": statistics.median(factor) if factor else float("nan"),
        "n_fact": n_fact,
        "wrong_inertia": wrong_inertia,
        "iters": iters,
        "pd_wall": pd_wall,
    }


def measure(n: int, iterations: int, dt: float, dynamics: str) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        log_path = Path(tmp) / "ipopt.log"
        solver = SolverOptions.flat(max_iter=iterations, dynamics=dynamics,
                                    extra=(("output_file", str(log_path)), ("file_print_level", 7), ("print_timing_statistics", "yes")))
        problem = default_problem(n, 0, solver=solver, starts=("zero",), grid=Grid(dt=dt))
        solve(problem, validate_solution=False)
        return _parse(log_path.read_text())


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--links", default="1,2,3,4,5,6", help="comma-separated link counts (default 1–6)")
    ap.add_argument("--iterations", type=int, default=4, help="IPOPT iterations per link count (default 4)")
    ap.add_argument("--dt", type=float, default=0.004, help="time step, s (default 0.004)")
    ap.add_argument("--dynamics", choices=("implicit", "explicit"), default="implicit")
    args = ap.parse_args(argv)
    links = [int(x) for x in args.links.split(",") if x.strip()]
    print(f"# dt={args.dt} dynamics={args.dynamics} target 0, zero start, first {args.iterations} iterations")
    print(f"{'n':>3}{'vars':>8}{'eq':>8}{'ineq':>8}{'nnz KKT':>10}{'factor Mdbl':>13}{'fill':>7}{'fact/it':>9}{'wrong inertia':>15}{'s/fact':>9}")
    for n in links:
        r = measure(n, args.iterations, args.dt, args.dynamics)
        fill = r["factor"] / r["nnz"]
        per_it = (r["n_fact"] - 1) / max(r["iters"], 1)
        s_fact = r["pd_wall"] / max(r["n_fact"], 1)
        print(f"{n:>3}{r['vars']:>8}{r['eq']:>8}{r['ineq']:>8}{r['nnz']:>10}{r['factor'] / 1e6:>13.2f}{fill:>7.1f}{per_it:>9.2f}{r['wrong_inertia']:>15}{s_fact:>9.3f}",
              flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
