"""Today's IPOPT options against the "warmB" set, both from the zero start: one line per (target, options).

warmB = mu_init 1e-4, bound_push/bound_frac 1e-6, warm_start_init_point yes and the warm-start
bound pushes at 1e-6 (found by the Crocoddyl probe's control run, ``crocoddyl.md``). Validation
off, 300 s wall limit per start. Usage::

    python benchmarks/warm_options.py 6 5,6,7,8,9      # uniform 6, targets 5–9
"""
import sys
from tailmorph.trajopt.problem import default_problem
from tailmorph.trajopt.options import SolverOptions
from tailmorph.trajopt.options import BARRIER_STARTS
from tailmorph.trajopt.solve import solve
WARMB = tuple(BARRIER_STARTS["warm"].items())
n = int(sys.argv[1]); tids = [int(x) for x in sys.argv[2].split(",")]
for tid in tids:
    for name, extra in (("default", ()), ("warmB", WARMB)):
        p = default_problem(n, tid, starts=("zero",), solver=SolverOptions.flat(max_cpu_time=300, extra=extra))
        s = solve(p, validate_solution=False)
        r = s.starts[0]
        print(f"u{n} t{tid} {name:8s} {r.status} cost={r.cost:.8g} it={r.iterations} {r.seconds:.1f}s", flush=True)
