"""Collision rows "lazy" against "all", one line per (target, mode): status, cost, iterations, seconds.

Zero start, 300 s wall limit, validation off; ``BARRIER`` is ``IpoptOptions.barrier_start``.

Arguments (positional, no flags): ``N`` link count, ``TARGETS`` comma-separated target ids,
``BARRIER`` (warm, standard), optionally ``v`` (variable lengths; any other word: uniform) and
``DT`` (grid step, s; default 0.004). How long: two solves per target — uniform 4 took 10–49 s
per solve after a 26–38 s build per mode (``benchmarks/runs/2026-12-17/lazy_u4.txt``);
``1 0 warm u 0.02`` takes a few seconds.
Usage::

    python benchmarks/collision_rows.py N TARGETS BARRIER          # e.g. 4 0,1,2,3,4 warm
    python benchmarks/collision_rows.py N TARGETS BARRIER v [DT]   # variable lengths, grid step DT s
"""
import sys

from tailmorph.trajopt.options import SolverOptions
from tailmorph.trajopt.problem import Grid, default_problem
from tailmorph.trajopt.solve import solve

n = int(sys.argv[1]); tids = [int(x) for x in sys.argv[2].split(",")]; barrier = sys.argv[3]
variable = len(sys.argv) > 4 and sys.argv[4] == "v"
dt = float(sys.argv[5]) if len(sys.argv) > 5 else 0.004
for tid in tids:
    for mode in ("lazy", "all"):
        p = default_problem(n, tid, variable_lengths=variable, starts=("zero",), grid=Grid(dt=dt, duration=0.5),
                            solver=SolverOptions.flat(max_wall_time=300, barrier_start=barrier, collision_constraints=mode))
        s = solve(p, validate_solution=False)
        r = s.starts[0]
        print(f"{'v' if variable else 'u'}{n} t{tid} {mode:4s} {barrier} {r.status} cost={r.cost:.9g} it={r.iterations} "
              f"{r.seconds:.1f}s fe={r.seconds_function_evals:.1f} build={s.build_seconds:.1f}", flush=True)
