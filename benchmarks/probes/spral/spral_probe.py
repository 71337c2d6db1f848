import sys, time, json
from tailmorph.trajopt.problem import SolverOptions, default_problem
from tailmorph.trajopt.solve import solve
n, target, extra = int(sys.argv[1]), int(sys.argv[2]), json.loads(sys.argv[3])
p = default_problem(n, target, starts=("zero",), solver=SolverOptions.flat(max_cpu_time=300.0, extra=extra))
s = solve(p, validate_solution=False)
r = s.starts[0]
print(n, target, json.dumps(extra), r.status, f"cost={r.cost:.8g} it={r.iterations} s={r.seconds:.1f} fe={r.seconds_function_evals:.1f} build={s.build_seconds:.1f}", flush=True)
