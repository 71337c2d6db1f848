"""Probe (fourth session, 2026-12-16): the default IPOPT options against the "warmB" set, zero start.

One line per (target, options). warmB = mu_init 1e-4, bound_push/bound_frac 1e-6,
warm_start_init_point yes and the warm-start bound pushes at 1e-6 (found by the Crocoddyl probe's
control run, ``benchmarks/probes/crocoddyl/crocoddyl.md``). Validation off, 300 s wall limit per
start. Usage::

    python benchmarks/probes/warm_barrier/warm_options.py 6 5,6,7,8,9      # uniform 6, targets 5–9

Archived: the lever was adopted. Since the sixth session (2026-12-17) the default
``IpoptOptions.barrier_start`` is ``"warm"`` (this set), so run today both rows solve with the
same options; the table it printed (``benchmarks/probes/sessions.md``, "warmB from the zero
start") was measured when the default was IPOPT's own barrier (today ``barrier_start =
"standard"``). To compare the two today: ``benchmarks/dynamics_validation.py N TARGETS DYNAMICS
standard`` against ``... warm``, or ``benchmarks/solve_times.py`` runs compared with
``benchmarks/compare_runs.py``.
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
