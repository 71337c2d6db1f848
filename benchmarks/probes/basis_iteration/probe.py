"""Probe (2026-12-24, issue 23): build seconds, rows, seconds per IPOPT iteration, Jacobian/Hessian seconds and peak
memory of the first K iterations of one basis problem (smooth m modes, self-collision rows, target 0, study grid).

Usage: python benchmarks/probes/basis_iteration/probe.py N M K {mx,sx,auto} {var,uni}   (IPOPT prints its timing table.)
"""
import sys, time, resource
from dataclasses import replace
from tailmorph.dynamics.collision import CollisionGeometry
from tailmorph.model.basis import ChainModel
from tailmorph.trajopt.problem import Grid, default_problem
from tailmorph.trajopt.settings import ProblemSettings
from tailmorph.trajopt.solve import solve
from tailmorph.trajopt.nlp import build_nlp
n = int(sys.argv[1]); m = int(sys.argv[2]); iters = int(sys.argv[3]); expand = {"mx": False, "sx": True, "auto": None}[sys.argv[4]]
var = sys.argv[5] == "var"
settings = ProblemSettings(grid=Grid(), starts=("zero",), chain=ChainModel("smooth", m, "motors"),
                           collision=CollisionGeometry(self_collision=True)).with_settings(min_link_length=0.01)
problem = default_problem(n, 0, variable_lengths=var, settings=settings)
s = problem.solver
problem = replace(problem, solver=replace(s, ipopt=replace(s.ipopt, max_iter=iters, extra=(("print_level", 5), ("print_timing_statistics", "yes"))), transcription=replace(s.transcription, expand=expand)))
t = time.perf_counter(); nlp = build_nlp(problem); b = time.perf_counter() - t
sol = solve(problem)
st = nlp.solver.stats()
print(sys.argv[1:], "build", round(b, 1), "ng", nlp.lbg.size, sol.status, sol.iterations, "it", round(sol.starts[0].seconds, 1), "s",
      "per it", round(sol.starts[0].seconds / max(sol.iterations, 1), 2), "jac_g", round(st["t_wall_nlp_jac_g"], 1), "hess", round(st["t_wall_nlp_hess_l"], 1),
      "peakMB", round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024), flush=True)
