"""Probe (issue 14, lever 3): Crocoddyl + mim-solvers as a warm start for IPOPT and as a long-chain backend.

Not a product feature: Crocoddyl and mim-solvers are *not* dependencies of
tailmorph. Run in a separate virtualenv (see ``benchmarks/probes/crocoddyl/crocoddyl.md``)::

    python3 -m venv /tmp/croc
    /tmp/croc/bin/pip install crocoddyl mim-solvers casadi pin scipy pandas
    /tmp/croc/bin/pip install -e . --no-deps
    OMP_NUM_THREADS=1 /tmp/croc/bin/python benchmarks/probes/crocoddyl/crocoddyl_probe.py --links 4 --targets 0,1,2,3,4 \
        --warm warmB --warm-from boxfddp@0.02,boxfddp@0.004
    /tmp/croc/bin/python benchmarks/probes/crocoddyl/crocoddyl_probe.py --table /tmp/crocoddyl_probe.jsonl   # table only

The optimal-control problem in Crocoddyl (same mechanics as tailmorph's NLP):

* model: ``PinocchioModel.from_design(design).model`` (zero gravity), state
  x = [q, v] (``StateMultibody``), forward dynamics by ABA
  (``DifferentialActionModelFreeFwdDynamics``), actuation τ = B u with
  B = [0₃ₓ₂ₙ; I₂ₙ] (a small Python ``ActuationModelAbstract``: torso unactuated);
* time: horizon 0.5 s, ``--croc-dt`` steps (0.004 s = tailmorph's grid, or 0.02 s),
  symplectic-Euler (``IntegratedActionModelEuler``, zero-order-hold torques) or
  RK4 (``--integrator rk4``); x₀ = 0 (rest);
* cost: objective weight × Σ_k dt ‖(roll, pitch, yaw)(q_k) − Θ(t_k)‖² (the torso
  angles are q[[2, 1, 0]]), terminal node weight dt/2, plus a small torque
  regulariser ``--u-reg`` · dt · ‖u‖² (DDP needs Quu > 0; the tracking error alone
  gives a singular Gauss–Newton Quu); the objective weight is tailmorph's
  ``IpoptOptions.objective_weight`` (24 / J_rest);
* limits: ``csqp`` (mim-solvers ``SolverCSQP``): |u| ≤ torque, |q|, |v| ≤ the
  state bounds and uᵀu ≤ E as *constraints* (``ConstraintModelResidual``; uᵀu is a
  small Python residual); ``boxfddp`` (Crocoddyl ``SolverBoxFDDP``): |u| ≤ torque
  as control bounds, state bounds and uᵀu ≤ E as quadratic-barrier *penalties*.
  The torque rate |u̇| ≤ R couples two nodes and is not expressible in either
  without augmenting the state, and collision is not modelled: both are only
  *measured* on the result.

Each Crocoddyl trajectory is mapped onto tailmorph's default Hermite–Simpson
grid (2N + 1 points): q, v by the cubic Hermite interpolant of the Crocoddyl
knots (knot derivatives v and ABA accelerations), u piecewise linear through the
zero-order-hold values placed at the step centres, a = ABA(q, v, u) at every
point. The tracking cost reported for Crocoddyl is tailmorph's
``metrics.tracking_cost`` (Simpson) on that grid; "viol" is the largest
constraint usage − 1 over tailmorph's constraint families on that grid
(``ConstraintTable.usage``; ≤ 0 = feasible), with the family that is worst.

IPOPT (tailmorph's default NLP, implicit dynamics) is then started from the
mapped trajectory (``solve(problem, guesses=...)``, primal values only: ``solve``
passes no multipliers) with the warm IPOPT options of ``--warm``
(:data:`WARM_SETS`) and compared with today's ``zero`` start. Rows are appended to
``--out`` (JSON lines) as they are measured; the table is printed at the end.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

import numpy as np

import crocoddyl
import pinocchio as pin

try:
    import mim_solvers
except ImportError:  # pragma: no cover
    mim_solvers = None

from tailmorph.dynamics.reference import PinocchioModel
from tailmorph.model.config import Limits, TailDesign
from tailmorph.targets import default_targets
from tailmorph.trajopt.constraints import ConstraintTable
from tailmorph.trajopt.metrics import tracking_cost
from tailmorph.trajopt.problem import Grid, SolverOptions, default_problem
from tailmorph.trajopt.solve import solve
from tailmorph.transcription import hermite_simpson as hs

#: Warm IPOPT option sets (raw IPOPT options through SolverOptions.extra).
WARM_SETS = {
    # refine.py's WARM_IPOPT: small barrier and bound push, primal start only (IPOPT's own multiplier init)
    "warmA": (("bound_frac", 1e-6), ("bound_push", 1e-6), ("mu_init", 1e-4)),
    # + warm_start_init_point (the multipliers passed by solve() are zero: IPOPT pushes the bound multipliers)
    "warmB": (("bound_frac", 1e-6), ("bound_push", 1e-6), ("mu_init", 1e-4), ("warm_start_init_point", "yes"),
              ("warm_start_bound_frac", 1e-6), ("warm_start_bound_push", 1e-6), ("warm_start_mult_bound_push", 1e-6)),
}


# ------------------------------------------------------------------ Crocoddyl models
class TailActuation(crocoddyl.ActuationModelAbstract):
    """τ = B u, B = [0₃ₓ₂ₙ; I₂ₙ]: the torso's three joints are unactuated."""

    def __init__(self, state, nu):
        super().__init__(state, nu)
        self.B = np.vstack([np.zeros((3, nu)), np.eye(nu)])

    def calc(self, data, x, u=None):
        if u is not None:
            data.tau[:] = self.B @ u

    def calcDiff(self, data, x, u=None):
        if u is not None:
            data.dtau_du[:, :] = self.B

    def commands(self, data, x, tau):
        data.u[:] = tau[3:]

    def torqueTransform(self, data, x, u):
        data.Mtau[:, :] = self.B.T


class EffortResidual(crocoddyl.ResidualModelAbstract):
    """r = uᵀu (1 row): the total effort."""

    def __init__(self, state, nu):
        super().__init__(state, 1, nu, False, False, True)

    def calc(self, data, x, u=None):
        data.r[0] = float(u @ u) if u is not None else 0.0

    def calcDiff(self, data, x, u=None):
        if u is not None:
            data.Ru[:] = 2.0 * u


def state_bounds(design: TailDesign, limits: Limits) -> np.ndarray:
    n2 = 2 * design.n_links
    return np.concatenate([[limits.torso_range] * 3, [limits.joint_range] * n2,
                           [limits.torso_velocity] * 3, [limits.joint_velocity] * n2])


def build_ocp(design, target, limits, dt, duration, solver_kind, integrator, weight, u_reg, penalty):
    model = PinocchioModel.from_design(design, limits).model
    state = crocoddyl.StateMultibody(model)
    nq, nu = model.nq, 2 * design.n_links
    actuation = TailActuation(state, nu)
    T = hs.n_intervals(duration, dt)
    times = np.arange(T + 1) * dt
    ref = target.angles(times)  # (T+1, 3) roll, pitch, yaw
    xb = state_bounds(design, limits)
    wq = np.zeros(2 * nq)
    wq[:3] = 1.0

    def diff_model(k, terminal):
        costs = crocoddyl.CostModelSum(state, nu)
        xref = np.zeros(2 * nq)
        xref[[2, 1, 0]] = ref[k]  # q[2] = roll, q[1] = pitch, q[0] = yaw
        track = crocoddyl.CostModelResidual(state, crocoddyl.ActivationModelWeightedQuad(wq),
                                            crocoddyl.ResidualModelState(state, xref, nu))
        # Crocoddyl's weighted quad is ½ rᵀWr: weight 2 makes it ‖err‖²; Euler multiplies running costs by dt.
        costs.addCost("track", track, 2.0 * weight * (0.5 * dt if terminal else 1.0))
        if not terminal:
            costs.addCost("ureg", crocoddyl.CostModelResidual(state, crocoddyl.ResidualModelControl(state, nu)),
                          2.0 * weight * u_reg)
        constraints = None
        if solver_kind == "csqp":
            constraints = crocoddyl.ConstraintModelManager(state, nu)
            constraints.addConstraint("x", crocoddyl.ConstraintModelResidual(
                state, crocoddyl.ResidualModelState(state, np.zeros(2 * nq), nu), -xb, xb))
            if not terminal:
                constraints.addConstraint("u", crocoddyl.ConstraintModelResidual(
                    state, crocoddyl.ResidualModelControl(state, nu), -limits.torque * np.ones(nu), limits.torque * np.ones(nu)))
                constraints.addConstraint("effort", crocoddyl.ConstraintModelResidual(
                    state, EffortResidual(state, nu), np.array([-np.inf]), np.array([limits.total_effort])))
        else:  # box-FDDP: state bounds and effort as quadratic-barrier penalties
            bx = crocoddyl.ActivationModelQuadraticBarrier(crocoddyl.ActivationBounds(-xb, xb))
            costs.addCost("xbound", crocoddyl.CostModelResidual(state, bx, crocoddyl.ResidualModelState(state, np.zeros(2 * nq), nu)),
                          penalty * (1.0 if terminal else 1.0))
            if not terminal:
                be = crocoddyl.ActivationModelQuadraticBarrier(crocoddyl.ActivationBounds(np.array([-1e9]), np.array([limits.total_effort])))
                costs.addCost("effort", crocoddyl.CostModelResidual(state, be, EffortResidual(state, nu)), penalty)
        if constraints is None:
            dm = crocoddyl.DifferentialActionModelFreeFwdDynamics(state, actuation, costs)
        else:
            dm = crocoddyl.DifferentialActionModelFreeFwdDynamics(state, actuation, costs, constraints)
        if not terminal:
            dm.u_lb = -limits.torque * np.ones(nu)
            dm.u_ub = limits.torque * np.ones(nu)
        step = 0.0 if terminal else dt
        if integrator == "rk4":
            return crocoddyl.IntegratedActionModelRK(dm, crocoddyl.RKType.four, step)
        return crocoddyl.IntegratedActionModelEuler(dm, step)

    running = [diff_model(k, False) for k in range(T)]
    terminal = diff_model(T, True)
    problem = crocoddyl.ShootingProblem(np.zeros(2 * nq), running, terminal)
    try:
        problem.nthreads = 1
    except AttributeError:
        pass
    return problem, model, times


def make_solver(problem, kind, tol):
    if kind == "csqp":
        s = mim_solvers.SolverCSQP(problem)
        s.termination_tolerance = tol
        s.eps_abs = 1e-4
        s.eps_rel = 0.0
        s.max_qp_iters = 200
        s.use_filter_line_search = True
        s.with_callbacks = False
    else:
        s = crocoddyl.SolverBoxFDDP(problem)
        s.th_stop = tol
    return s


def solve_croc(design, target, limits, args, dt, kind, weight):
    t0 = time.perf_counter()
    problem, model, times = build_ocp(design, target, limits, dt, args.duration, kind, args.integrator, weight,
                                      args.u_reg, args.penalty)
    build = time.perf_counter() - t0
    solver = make_solver(problem, kind, args.croc_tol)
    T = problem.T
    xs0 = [problem.x0.copy() for _ in range(T + 1)]
    us0 = [np.zeros(problem.runningModels[0].nu) for _ in range(T)]
    t0 = time.perf_counter()
    converged = solver.solve(xs0, us0, args.croc_iter, False)
    seconds = time.perf_counter() - t0
    xs, us = np.array(solver.xs), np.array(solver.us)
    return {"converged": bool(converged), "iterations": int(solver.iter), "seconds": seconds, "build": build,
            "xs": xs, "us": us, "times": times, "model": model, "croc_cost": float(solver.cost)}


# ------------------------------------------------------------------ mapping onto the HS grid
def to_hs_grid(res, design, t_hs):
    """Crocoddyl knots (zero-order-hold torques) → {q, v, a, u, lengths} on the collocation times ``t_hs``."""
    model = res["model"]
    data = model.createData()
    nq = model.nq
    xs, us, tc = res["xs"], res["us"], res["times"]
    dt = tc[1] - tc[0]
    B = np.vstack([np.zeros((3, us.shape[1])), np.eye(us.shape[1])])
    # torques: ZOH value u_k placed at the step centre, linear in between, held at the ends
    centres = tc[:-1] + 0.5 * dt
    u = np.column_stack([np.interp(t_hs, centres, us[:, i]) for i in range(us.shape[1])])
    # knot accelerations (the Hermite derivative of v) with the ZOH torque of the following step
    uk = np.vstack([us, us[-1:]])
    ak = np.array([pin.aba(model, data, x[:nq], x[nq:], B @ uu) for x, uu in zip(xs, uk)])
    k = np.clip(np.floor(t_hs / dt + 1e-9).astype(int), 0, len(tc) - 2)
    s = ((t_hs - tc[k]) / dt)[:, None]
    x0, x1 = xs[k], xs[k + 1]
    f0 = np.hstack([xs[k, nq:], ak[k]]) * dt
    f1 = np.hstack([xs[k + 1, nq:], ak[k + 1]]) * dt
    X = ((2 * s**3 - 3 * s**2 + 1) * x0 + (s**3 - 2 * s**2 + s) * f0 + (-2 * s**3 + 3 * s**2) * x1 + (s**3 - s**2) * f1)
    X[0] = 0.0  # rest at t = 0 exactly
    q, v = X[:, :nq], X[:, nq:]
    a = np.array([pin.aba(model, data, qq, vv, B @ uu) for qq, vv, uu in zip(q, v, u)])
    return {"q": q, "v": v, "a": a, "u": u, "lengths": np.asarray(design.lengths, float)}


def violation(problem, guess):
    usage = ConstraintTable.for_problem(problem).usage(guess["q"], guess["v"], guess["u"], guess["lengths"])
    worst = {k: float(np.nanmax(v)) if np.isfinite(v).any() else float("nan") for k, v in usage.items()}
    fam = max((k for k in worst if np.isfinite(worst[k])), key=lambda k: worst[k])
    return worst[fam] - 1.0, fam, worst


def hs_defect(guess, dt):
    q, v, a = guess["q"], guess["v"], guess["a"]
    x, f = np.hstack([q, v]), np.hstack([v, a])
    dm, dsimp = hs.defects(x[0:-1:2], x[1::2], x[2::2], f[0:-1:2], f[1::2], f[2::2], dt)
    return float(max(np.abs(dm).max(), np.abs(dsimp).max()))


# ------------------------------------------------------------------ IPOPT
def ipopt(problem, guesses=None):
    sol = solve(problem, guesses=guesses, validate_solution=False)
    r = sol.starts[0]
    return {"status": r.status, "ok": bool(r.success), "cost": float(r.cost), "iterations": int(r.iterations),
            "seconds": float(r.seconds), "build": float(sol.build_seconds)}


def emit(row, out):
    print(json.dumps(row), flush=True)
    if out:
        with open(out, "a") as fh:
            fh.write(json.dumps(row) + "\n")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--links", type=lambda s: [int(x) for x in s.split(",")], default=[4])
    ap.add_argument("--targets", type=lambda s: [int(x) for x in s.split(",")], default=[0, 1, 2, 3, 4])
    ap.add_argument("--duration", type=float, default=0.5)
    ap.add_argument("--croc", default="boxfddp@0.004,boxfddp@0.02,csqp@0.02",
                    help="Crocoddyl runs, solver@dt, comma-separated (solver: boxfddp or csqp)")
    ap.add_argument("--integrator", choices=("euler", "rk4"), default="euler")
    ap.add_argument("--croc-iter", type=int, default=300)
    ap.add_argument("--croc-tol", type=float, default=1e-4)
    ap.add_argument("--u-reg", type=float, default=1e-6, help="torque regulariser (relative to the tracking weight)")
    ap.add_argument("--penalty", type=float, default=1e3, help="box-FDDP barrier-penalty weight")
    ap.add_argument("--warm-from", default="boxfddp@0.02", help="Crocoddyl results that start IPOPT (solver@dt, comma-separated)")
    ap.add_argument("--warm", default="warmB", help="warm IPOPT option sets (WARM_SETS), comma-separated (none to skip)")
    ap.add_argument("--zero", action=argparse.BooleanOptionalAction, default=True, help="also time today's zero start")
    ap.add_argument("--warm-control", action="store_true",
                    help="also run the warm IPOPT options from the zero start (is it the options or the start?)")
    ap.add_argument("--max-seconds", type=float, default=300.0)
    ap.add_argument("--out", default="/tmp/crocoddyl_probe.jsonl")
    args = ap.parse_args(argv)
    limits = Limits()
    grid = Grid()
    t_hs = hs.collocation_times(grid.duration, grid.dt)
    warm_sets = [w for w in args.warm.split(",") if w and w != "none"]
    print(f"# crocoddyl {crocoddyl.__version__}, pinocchio {pin.__version__}, mim_solvers "
          f"{getattr(mim_solvers, '__version__', 'installed') if mim_solvers else 'missing'}, "
          f"integrator {args.integrator}, OMP_NUM_THREADS={os.environ.get('OMP_NUM_THREADS')}", flush=True)
    print(f"# load: {os.getloadavg()}", flush=True)
    for n in args.links:
        design = TailDesign.uniform(n)
        for tid in args.targets:
            target = default_targets([tid])[0]
            base = default_problem(n, tid, starts=("zero",), solver=SolverOptions.flat(max_cpu_time=args.max_seconds))
            rest = tracking_cost(t_hs, np.zeros((t_hs.size, design.nq)), target.angles(t_hs))
            weight = base.solver.ipopt.objective_weight(rest)
            guesses = {}
            for spec in args.croc.split(","):
                kind, dt = spec.split("@")[0], float(spec.split("@")[1])
                if True:
                    res = solve_croc(design, target, limits, args, dt, kind, weight)
                    g = to_hs_grid(res, design, t_hs)
                    viol, fam, _ = violation(base, g)
                    cost = tracking_cost(t_hs, g["q"], target.angles(t_hs))
                    name = f"{kind}@{dt:g}"
                    guesses[name] = g
                    emit({"n": n, "target": tid, "method": f"crocoddyl-{name}-{args.integrator}", "converged": res["converged"],
                          "iterations": res["iterations"], "seconds": res["seconds"], "build": res["build"], "cost": cost,
                          "viol": viol, "viol_family": fam, "hs_defect": hs_defect(g, grid.dt),
                          "load": os.getloadavg()[0]}, args.out)
            for src in args.warm_from.split(","):
                for wname in warm_sets:
                    if src not in guesses:
                        continue
                    p = base.with_(solver=SolverOptions.flat(max_cpu_time=args.max_seconds, extra=WARM_SETS[wname]))
                    r = ipopt(p, {"crocoddyl": guesses[src]})
                    emit({"n": n, "target": tid, "method": f"ipopt-{wname}-from-{src}", **r,
                          "load": os.getloadavg()[0]}, args.out)
            for wname in (warm_sets if args.warm_control else []):  # control: the same warm options from the zero start
                p = base.with_(solver=SolverOptions.flat(max_cpu_time=args.max_seconds, extra=WARM_SETS[wname]))
                r = ipopt(p)
                emit({"n": n, "target": tid, "method": f"ipopt-{wname}-from-zero", **r, "load": os.getloadavg()[0]}, args.out)
            if args.zero:
                r = ipopt(base)
                emit({"n": n, "target": tid, "method": "ipopt-zero", **r, "load": os.getloadavg()[0]}, args.out)
    table(args.out)
    return 0


def table(path):
    rows = [json.loads(line) for line in open(path)]
    from collections import defaultdict

    groups = defaultdict(list)
    for r in rows:
        groups[(r["n"], r["method"])].append(r)
    print(f"\n{'n':>3} {'method':<44}{'runs':>5}{'ok':>5}{'med s':>9}{'med it':>8}{'med cost':>12}{'max viol':>10}")
    for (n, m), rs in sorted(groups.items()):
        ok = sum(bool(r.get("ok", r.get("converged"))) for r in rs)
        viol = max((r["viol"] for r in rs if "viol" in r), default=float("nan"))
        print(f"{n:>3} {m:<44}{len(rs):>5}{ok:>5}{np.median([r['seconds'] for r in rs]):9.2f}"
              f"{np.median([r['iterations'] for r in rs]):8.0f}{np.median([r['cost'] for r in rs]):12.6f}{viol:10.3g}")
    # per target: each IPOPT warm start against the zero start (same optimum within 1e-4 relative?)
    by = {(r["n"], r["target"], r["method"]): r for r in rows}
    print(f"\n{'n':>3}{'target':>7} {'method':<40}{'status':>28}{'s':>8}{'it':>6}{'cost':>12}{'zero s':>8}{'zero it':>8}{'zero cost':>12}{'rel diff':>10}")
    for (n, tid, m), r in sorted(by.items()):
        if not m.startswith("ipopt-warm"):  # warm options from Crocoddyl or (control) from zero
            continue
        z = by.get((n, tid, "ipopt-zero"))
        zs, zi, zc = (z["seconds"], z["iterations"], z["cost"]) if z else (np.nan, np.nan, np.nan)
        rel = (r["cost"] - zc) / zc if z else np.nan
        print(f"{n:>3}{tid:>7} {m:<40}{r['status']:>28}{r['seconds']:8.1f}{r['iterations']:6d}{r['cost']:12.7f}"
              f"{zs:8.1f}{zi:8.0f}{zc:12.7f}{rel:10.2e}")


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--table":
        table(sys.argv[2] if len(sys.argv) > 2 else "/tmp/crocoddyl_probe.jsonl")
        sys.exit(0)
    sys.exit(main())
