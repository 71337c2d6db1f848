"""Probe (seventh session, 2026-12-17): uniform 6, target 6 with other solver settings (JSON keyword arguments).

``python benchmarks/probes/u6t6_wall_limit/probe2.py LABEL '{"barrier_start": "standard"}'``: the
standard barrier converged in 66 iterations, 102 s (printed line in
``benchmarks/runs/2026-12-17/session7/u6t6_probes.txt``). IPOPT's log goes to
``/tmp/s7/u6t6_{LABEL}.log`` (not kept). 300 s wall limit.
"""
import sys, time, json
from tailmorph.trajopt.problem import SolverOptions, default_problem
from tailmorph.trajopt.solve import solve
label, kw = sys.argv[1], json.loads(sys.argv[2])
extra = {"output_file": f"/tmp/s7/u6t6_{label}.log", "file_print_level": 5, **kw.pop("extra", {})}
p = default_problem(6, 6, starts=("zero",), solver=SolverOptions.flat(max_cpu_time=300.0, extra=extra, **kw))
t0 = time.perf_counter()
s = solve(p)
print(label, s.status, s.cost, [(r.status, r.iterations) for r in s.starts], f"{time.perf_counter()-t0:.1f}s", flush=True)
