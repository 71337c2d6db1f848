"""Probe (seventh session, 2026-12-17): uniform 6, target 6 from the zero start with IPOPT's timing log.

The one start of the seventh-session table that hit the wall limit; IPOPT's log (print level 5,
timing statistics) goes to ``/tmp/s7/u6t{TARGET}_{DYNAMICS}.log`` (kept as
``benchmarks/runs/2026-12-17/session7/u6t6_momentum_warm.log``; printed line in ``u6t6_probes.txt``
there). 300 s wall limit. Usage: ``python benchmarks/probes/u6t6_wall_limit/probe_u6t6.py [DYNAMICS] [TARGET]``
(default momentum 6).
"""
import sys, time
from tailmorph.trajopt.problem import SolverOptions, default_problem
from tailmorph.trajopt.solve import solve
dyn = sys.argv[1] if len(sys.argv) > 1 else "momentum"
target = int(sys.argv[2]) if len(sys.argv) > 2 else 6
extra = {"output_file": f"/tmp/s7/u6t{target}_{dyn}.log", "file_print_level": 5, "print_timing_statistics": "yes"}
p = default_problem(6, target, starts=("zero",), solver=SolverOptions.flat(dynamics=dyn, max_cpu_time=300.0, extra=extra))
t0 = time.perf_counter()
s = solve(p)
print(dyn, target, s.status, s.cost, [ (r.status, r.iterations) for r in s.starts], f"{time.perf_counter()-t0:.1f}s")
