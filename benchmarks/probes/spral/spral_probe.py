"""Probe (seventh session, 2026-12-17): one solve with raw IPOPT options, e.g. ``linear_solver spral``.

Measured and dropped: SPRAL at uniform 2, target 0 took 76.7 s against MUMPS' 5.3 s (same 30
iterations and cost); raw output ``benchmarks/runs/2026-12-17/session7/spral.txt``. Zero start,
default grid, today's defaults, 300 s wall limit, no validation. Usage::

    OMP_NUM_THREADS=1 OMP_CANCELLATION=TRUE OMP_PROC_BIND=TRUE \
        python benchmarks/probes/spral/spral_probe.py N TARGET '{"linear_solver": "spral", "spral_use_gpu": "no"}'
"""
import sys, time, json
from tailmorph.trajopt.problem import SolverOptions, default_problem
from tailmorph.trajopt.solve import solve
n, target, extra = int(sys.argv[1]), int(sys.argv[2]), json.loads(sys.argv[3])
p = default_problem(n, target, starts=("zero",), solver=SolverOptions.flat(max_cpu_time=300.0, extra=extra))
s = solve(p, validate_solution=False)
r = s.starts[0]
print(n, target, json.dumps(extra), r.status, f"cost={r.cost:.8g} it={r.iterations} s={r.seconds:.1f} fe={r.seconds_function_evals:.1f} build={s.build_seconds:.1f}", flush=True)
