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
