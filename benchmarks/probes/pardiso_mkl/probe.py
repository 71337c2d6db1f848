"""One tailmorph solve (default problem, zero start, dt = 0.004 s) with a chosen IPOPT linear solver.

IPOPT's log (print level 5, timing statistics) goes to LOG. Usage::

    PARDISO_SHIM=/path/libpardiso_mkl_shim.so PARDISO_MKL_RT=/path/libmkl_rt.so.3 MKL_NUM_THREADS=1 \
        python probe.py N TARGET {mumps,pardiso} LOG [MAX_ITER] [ipopt_option=value ...]

PARDISO_MKL_IPARM="20=0" sets MKL IPARM entries (zero-based) after the shim's mapping.
"""
import os, sys, time
from tailmorph.trajopt.problem import Grid, SolverOptions, default_problem
from tailmorph.trajopt.solve import solve

def main():
    n, target, lin, log = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3], sys.argv[4]
    max_iter = int(sys.argv[5]) if len(sys.argv) > 5 else 3000
    extra = [("output_file", log), ("file_print_level", 5), ("print_timing_statistics", "yes"), ("linear_solver", lin)]
    if lin == "pardiso":
        extra += [("pardisolib", os.environ.get("PARDISO_SHIM", "libpardiso_mkl_shim.so"))]
    for kv in sys.argv[6:]:
        k, v = kv.split("=")
        try:
            v = float(v) if "." in v or "e" in v else int(v)
        except ValueError:
            pass
        extra.append((k, v))
    solver = SolverOptions.flat(max_iter=max_iter, max_cpu_time=300.0, extra=tuple(extra))
    problem = default_problem(n, target, solver=solver, starts=("zero",), grid=Grid(dt=0.004))
    t = time.perf_counter()
    r = solve(problem, validate_solution=False)
    print(n, target, lin, r.status if hasattr(r, "status") else r, f"{time.perf_counter()-t:.1f}s", getattr(r, "cost", None))

if __name__ == "__main__":
    main()
