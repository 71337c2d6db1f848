"""One solve per target with validation: which dynamics form gives validated answers, and how fast.

Prints status, the answer's status after validation, cost, iterations, seconds and the
validation figures (local re-simulation gap, rad; momentum residual relative to the largest
body's; implied torso drift, rad). Zero start, default grid, 300 s wall limit.

Arguments (positional, no flags): ``N`` uniform link count, ``TARGETS`` comma-separated target
ids, ``DYNAMICS`` (``TranscriptionOptions.dynamics``: momentum, implicit, explicit), ``BARRIER``
(``IpoptOptions.barrier_start``: warm, standard). How long: one build plus one solve and its
validation per target — uniform 6 with momentum + warm took 27–63 s per target after a 44 s
build (``benchmarks/runs/2026-12-17/momentum_u6.txt``); ``1 0 momentum warm`` takes about 20 s.
Usage::

    python benchmarks/dynamics_validation.py N TARGETS DYNAMICS BARRIER    # e.g. 6 0,1,2,3,4 momentum warm
"""
import sys

from tailmorph.trajopt.options import SolverOptions
from tailmorph.trajopt.problem import default_problem
from tailmorph.trajopt.solve import solve

n = int(sys.argv[1]); tids = [int(x) for x in sys.argv[2].split(",")]; dynamics = sys.argv[3]; barrier = sys.argv[4]
for tid in tids:
    p = default_problem(n, tid, starts=("zero",),
                        solver=SolverOptions.flat(max_wall_time=300, barrier_start=barrier, dynamics=dynamics))
    s = solve(p)
    r = s.starts[0]
    v = s.validation
    figures = (f"local_gap={v.max_local_angle_error:.2e} momentum={v.relative_angular_momentum:.2e} "
               f"drift={v.max_torso_drift:.2e}") if v is not None else ""
    print(f"u{n} t{tid} {dynamics} {barrier} {r.status} answer={s.status} cost={r.cost:.9g} it={r.iterations} "
          f"{r.seconds:.1f}s fe={r.seconds_function_evals:.1f} build={s.build_seconds:.1f} {figures}", flush=True)
