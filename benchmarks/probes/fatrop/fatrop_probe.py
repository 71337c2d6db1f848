"""Issue 14, lever 2 (probe): FATROP on a genuinely stage-wise Hermite–Simpson NLP.

The same problem as tailmorph's default NLP (implicit inverse dynamics,
separated Hermite–Simpson, default grid), rewritten into FATROP's optimal
control form, stage k = 0..N (N intervals):

* stage state   x_k = [q_k, v_k, a_k, u_k]            (``--form full``, default: the brief's form)
                x_k = [q_k, v_k, a_k]                  (``--form reduced`` and ``condensed``)
                x_k = [q_k, v_k, a_k, u_k]             (``--form condensed_u``)
* stage control c_k = [z_m, z_{k+1}]: the midpoint's values and a copy of the
  next knot's values, z = [q, v, a, u] (full) or [q, v, a] (reduced);
  condensed: c_k = [a_m, a_{k+1}] only; condensed_u: c_k = [a_m, u_m, a_{k+1}, u_{k+1}];
* stage dynamics x_{k+1} = F(x_k, c_k): full/reduced a copy, c_k[next knot];
  condensed the Hermite–Simpson rule solved for the next knot,
  v_{k+1} = v_k + h/6 (a_k + 4 a_m + a_{k+1}), v_m = (v_k + v_{k+1})/2 + h/8 (a_k − a_{k+1}),
  q_{k+1} = q_k + h/6 (v_k + 4 v_m + v_{k+1}), q_m = (q_k + q_{k+1})/2 + h/8 (v_k − v_{k+1})
  (explicit in x_k and c_k, as FATROP needs; all four defects then hold exactly);
* stage equalities: inverse dynamics at the knot and the midpoint
  (full, condensed_u: rnea(q, v, a) = [0; u]; reduced/condensed: only its three torso rows,
  the torques being the expressions u = rnea_tail(q, v, a) — the tail is fully
  actuated), the Hermite–Simpson midpoint and Simpson defects of interval k
  (full/reduced; functions of x_k and c_k only);
* stage inequalities: |u| ≤ 5, uᵀu ≤ 50 at knot and midpoint, the torque rate
  at both interval ends |u̇| ≤ 500, the state box (torso ±180°, tail ±60°,
  rates ±360°/s) at knot and midpoint;
* x_0: q_0 = v_0 = 0 (rest).  Collision is left out (it was never active in
  the study; the IPOPT reference includes it and the table reports whether it
  is active there).

Why the knot acceleration and torque sit in the state (full form): the
Simpson defect of interval k uses f_k = (v_k, a_k) and that of interval k−1
uses the same a_k, and a_k is only defined implicitly (rnea rows), so it must
be carried across the stage boundary; u_k is the shared end value of two
quadratic controls (continuity, and the rate rows at both ends of both
intervals use it). The reduced and condensed forms drop u from the state by
using the tail rows of the inverse dynamics as the definition of u. All three
are the same NLP as tailmorph's (less collision) after eliminating equalities,
so they have the same optima.

Cost: objective weight × Simpson quadrature of ‖(roll, pitch, yaw)(q_j) − Θ_j‖²,
the weight being tailmorph's ``obj_scaling="auto"`` factor; the reported cost
is the unweighted tracking error (same number as ``SolutionRecord.cost``).

Usage (each solve in its own process, sequentially, 300 s wall cap each):

    .venv/bin/python benchmarks/probes/fatrop/fatrop_probe.py --n 2,4 --targets 0,1,2
    .venv/bin/python benchmarks/probes/fatrop/fatrop_probe.py --one fatrop 2 0 [--form reduced]   # one solve, JSON line

``--fatrop-opts JSON`` passes FATROP options (an unsupported name stops the solve with
"Fatrop option not supported"); ``--barrier-start warm|standard`` sets the IPOPT reference's
initial barrier; ``--check-collision`` evaluates the collision rows (left out of the FATROP NLP)
on the FATROP solution and adds ``coll_max`` (largest g, m², feasible iff <= 0) to the row.

The table gives per solve: wall seconds (solve only; build separately),
iterations, function-evaluation seconds (CasADi's t_wall of the nlp_* callbacks),
the rest of the solve (solver = linear algebra + FATROP's own work), per-iteration
values, and the cost.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import re
import signal
import subprocess
import sys
import time

import casadi as ca
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", ".."))  # the repository root

from tailmorph.dynamics.symbolic import inverse_dynamics  # noqa: E402
from tailmorph.model.config import BodyPlan, Limits  # noqa: E402
from tailmorph.model.urdf import TORSO_SELECT  # noqa: E402
from tailmorph.targets import default_targets  # noqa: E402
from tailmorph.transcription import hermite_simpson as hs  # noqa: E402

DT, DURATION = 0.004, 0.5
WALL_CAP = 300.0
SCRIPT = os.path.abspath(__file__)
#: cwd of the solves: CasADi's FATROP debug mode writes its structure matrices to the cwd
WORKDIR = "/tmp/fatrop_probe"


def objective_weight(t, target) -> float:
    """tailmorph's obj_scaling='auto' factor: 24 / J_rest (capped at 4e4)."""
    rest = float(hs.quadrature_weights((t.size - 1) // 2, DT) @ np.sum(target**2, axis=1))
    return min(24.0 / rest, 4.0e4) if rest > 0 else 1.0


def build_fatrop(n: int, tid: int, form: str = "full", fatrop_opts: dict | None = None):
    """Opti with variables created stage by stage (x_0, c_0, x_1, c_1, ..., x_N)."""
    lim, body = Limits(), BodyPlan()
    nq, nu = 3 + 2 * n, 2 * n
    N = hs.n_intervals(DURATION, DT)
    L = np.full(n, body.tail_length / n)  # TailDesign.uniform(n)
    t = hs.collocation_times(DURATION, DT)
    target = default_targets([tid])[0].angles(t)
    wq = hs.quadrature_weights(N, DT)
    weight = objective_weight(t, target)
    rnea = inverse_dynamics(n, body)
    full = form in ("full", "condensed_u")  # torques are variables (else rnea_tail expressions)
    condensed = form.startswith("condensed")
    nz = 3 * nq + (nu if full else 0)
    nc = 2 * (nz - 2 * nq) if condensed else 2 * nz
    state_bound = np.concatenate([[lim.torso_range] * 3, [lim.joint_range] * nu,
                                  [lim.torso_velocity] * 3, [lim.joint_velocity] * nu])

    opti = ca.Opti()
    X, C = [], []
    for k in range(N + 1):  # time order: FATROP's auto detection reads the stages from it
        X.append(opti.variable(nz))
        if k < N:
            C.append(opti.variable(nc))

    def parts(z):
        q, v, a = z[:nq], z[nq:2 * nq], z[2 * nq:3 * nq]
        tau = rnea(q, v, a, L)
        u = z[3 * nq:] if full else tau[3:]
        return q, v, a, u, tau

    def condensed_interval(xk, ck):
        """Hermite–Simpson solved for the midpoint and next knot from the knot and the two accelerations."""
        qk, vk, ak = xk[:nq], xk[nq:2 * nq], xk[2 * nq:3 * nq]
        half = nc // 2  # c_k = [a_m (, u_m), a_{k+1} (, u_{k+1})]
        am, a1 = ck[:nq], ck[half:half + nq]
        v1 = vk + DT / 6 * (ak + 4 * am + a1)
        vm = 0.5 * (vk + v1) + DT / 8 * (ak - a1)
        q1 = qk + DT / 6 * (vk + 4 * vm + v1)
        qm = 0.5 * (qk + q1) + DT / 8 * (vk - v1)
        return ca.vertcat(qm, vm, ck[:half]), ca.vertcat(q1, v1, ck[half:])

    cost = 0
    qs = []  # q at every point (knots and midpoints, in time order), for the collision check
    for k in range(N + 1):
        xk = X[k]
        if k < N:
            if condensed:
                zm, z1 = condensed_interval(xk, C[k])
            else:
                zm, z1 = C[k][:nz], C[k][nz:]
            opti.subject_to(X[k + 1] == z1)  # stage dynamics: explicit in x_k and c_k
        points = [(2 * k, xk)] + ([(2 * k + 1, zm)] if k < N else [])
        us = []
        for j, z in points:
            q, v, a, u, tau = parts(z)
            us.append(u)
            qs.append(q)
            if full:
                opti.subject_to(tau - ca.vertcat(ca.DM.zeros(3), u) == 0)
            else:
                opti.subject_to(tau[:3] == 0)
            opti.subject_to(opti.bounded(-lim.torque, u, lim.torque))
            opti.subject_to(ca.dot(u, u) <= lim.total_effort)
            if k == 0 and j == 0:
                opti.subject_to(z[:2 * nq] == 0)  # rest
            else:
                opti.subject_to(opti.bounded(-state_bound, z[:2 * nq], state_bound))
            e = ca.vertcat(*[q[i] for i in TORSO_SELECT]) - target[j]
            cost += wq[j] * ca.dot(e, e)
        if k < N:
            (qk, vk, ak, uk, _), (qm, vm, am, um, _), (q1, v1, a1, u1, _) = parts(xk), parts(zm), parts(z1)
            if not condensed:  # condensed: the defects hold by construction
                d_mid, d_simp = hs.defects(ca.vertcat(qk, vk), ca.vertcat(qm, vm), ca.vertcat(q1, v1),
                                           ca.vertcat(vk, ak), ca.vertcat(vm, am), ca.vertcat(v1, a1), DT)
                opti.subject_to(ca.vertcat(d_mid, d_simp) == 0)
            r0, r1 = hs.control_rates(uk, um, u1, DT)
            opti.subject_to(opti.bounded(-lim.torque_rate, ca.vertcat(r0, r1), lim.torque_rate))
    opti.minimize(weight * cost)
    for v in X + C:
        opti.set_initial(v, 0)  # tailmorph's zero start
    opts = {"structure_detection": "auto", "expand": True, "debug": True, "print_time": False,
            "fatrop": {"tol": 1e-6, "max_iter": 1000, **(fatrop_opts or {})}}
    opti.solver("fatrop", opts)
    tracking = ca.Function("J", [ca.vertcat(*X, *C)], [cost])
    points = ca.Function("Q", [ca.vertcat(*X, *C)], [ca.horzcat(*qs)])  # nq × (2N + 1)
    return opti, X, C, tracking, dict(nx=nz, nu=nc, N=N, weight=weight, points=points, lengths=L)


def collision_max(n: int, q_points: np.ndarray, lengths: np.ndarray) -> float:
    """Largest collision row value g (m²; feasible iff ≤ 0) over all points: tailmorph's default
    pairs and geometry (the rows the IPOPT reference holds and the FATROP NLPs leave out)."""
    from tailmorph.dynamics.collision import collision_function

    g = collision_function(n).map(q_points.shape[1])(q_points[3:, :], ca.repmat(ca.DM(lengths), 1, q_points.shape[1]))
    return float(np.max(np.asarray(g))) if g.numel() else float("-inf")


def run_fatrop(n: int, tid: int, form: str, fatrop_opts: dict | None = None, check_collision: bool = False) -> dict:
    t0 = time.perf_counter()
    opti, X, C, tracking, info = build_fatrop(n, tid, form, fatrop_opts)
    build = time.perf_counter() - t0
    for f in os.listdir(WORKDIR):
        if f.startswith("debug_fatrop_"):
            os.remove(os.path.join(WORKDIR, f))
    log = _log_path(form, n, tid)
    # FATROP prints from C++ to fd 1: send fd 1 to the log file (kept if the wall cap kills the process)
    sys.stdout.flush()
    saved = os.dup(1)
    fd = os.open(log, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
    os.dup2(fd, 1)
    os.close(fd)
    signal.alarm(int(WALL_CAP))  # the cap on the solve (default SIGALRM action: the process ends)
    t1 = time.perf_counter()
    status = "ok"
    try:
        sol = opti.solve()
        stats = sol.stats()
        xsol = sol.value(ca.vertcat(*X, *C))
    except RuntimeError as exc:
        status = str(exc).splitlines()[0][:80]
        stats = opti.stats()
        xsol = opti.debug.value(ca.vertcat(*X, *C))
    finally:
        signal.alarm(0)
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)
    wall = time.perf_counter() - t1
    with open(log) as fh:
        text = fh.read()
    timing = _fatrop_timing(text)
    structure = _detected_structure()
    fe_casadi = float(sum(v for k, v in stats.items() if k.startswith("t_wall_nlp")))
    out = dict(solver=f"fatrop-{form}", n=n, target=tid, status=str(stats.get("return_status", status)),
               success=bool(stats.get("success", False)), iterations=int(stats.get("iter_count", -1)),
               # solve = FATROP's own total (its loop incl. its function evaluations); the rest of the
               # opti.solve() wall time is CasADi's solver construction (expansion, structure detection)
               seconds=timing.get("total", wall), build=build + wall - timing.get("total", wall),
               fe=timing.get("function evaluation", fe_casadi), fe_casadi=fe_casadi,
               search_dir=timing.get("compute search dir", float("nan")),
               cost=float(tracking(xsol)), nx=info["nx"], nu=info["nu"], detected=structure, timing=timing,
               stats={k: v for k, v in stats.items() if isinstance(v, (int, float, str, bool))})
    out["log"] = log
    if check_collision:
        out["collision_max"] = collision_max(n, np.asarray(info["points"](xsol)), info["lengths"])
    return out


def _fatrop_timing(text: str) -> dict:
    """FATROP's closing timing table: operation -> seconds."""
    out = {}
    for line in text.splitlines():
        m = re.match(r"^\s*([a-zA-Z][a-zA-Z _/]*?)\s+([0-9.eE+-]+)(\s+[0-9.]+%)?\s*$", line)
        if m:
            out[m.group(1).strip()] = float(m.group(2))
    return out


def _detected_structure() -> dict:
    """Stage sizes from CasADi's FATROP debug matrices (written to the cwd): nx and nu of stage 0, check errors."""
    def entries(name):
        with open(os.path.join(WORKDIR, f"debug_fatrop_{name}.mtx")) as fh:
            lines = [ln for ln in fh if not ln.startswith("%")]
        nnz = int(lines[0].split()[2])
        return nnz, [tuple(map(int, ln.split())) for ln in lines[1:200]]

    try:
        _, B = entries("B")
        _, I = entries("I")
        n_err, _ = entries("errors")
        nx = min(c for _, c in B) - 1
        nxu = min(c for _, c in I) - 1
        return dict(nx=nx, nu=nxu - nx, check_errors=n_err)
    except (OSError, ValueError, IndexError) as exc:
        return dict(error=str(exc))


def _log_path(form: str, n: int, tid: int) -> str:
    return os.path.join(WORKDIR, f"fatrop_probe_{form}_{n}_{tid}.log")


def _last_iteration(form: str, n: int, tid: int) -> str:
    """The last iteration line of a FATROP log (a solve ended by the wall cap)."""
    try:
        with open(_log_path(form, n, tid)) as fh:
            lines = [ln for ln in fh if re.match(r"^\s*\d+\s+[-0-9.e+]+\s", ln)]
        return " ".join(lines[-1].split()[:4]) if lines else "no iteration"
    except OSError:
        return "no log"


def run_ipopt(n: int, tid: int, barrier_start: str = "standard") -> dict:
    from tailmorph.trajopt.problem import default_problem
    from tailmorph.trajopt.solve import solve

    pr = default_problem(n, tid, starts=("zero",))
    pr = pr.with_(solver=pr.solver.with_(max_cpu_time=WALL_CAP, barrier_start=barrier_start))
    t0 = time.perf_counter()
    sol = solve(pr, validate_solution=False)
    wall = time.perf_counter() - t0
    rec = sol.starts[0]
    act = sol.metrics.activity if sol.metrics is not None and hasattr(sol.metrics, "activity") else {}
    return dict(solver="ipopt", n=n, target=tid, status=rec.status, success=bool(rec.success),
                iterations=int(rec.iterations), seconds=float(rec.seconds), build=float(sol.build_seconds),
                fe=float(rec.seconds_function_evals), cost=float(sol.cost),
                collision_active=act.get("collision"),
                wall=wall)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--one", nargs=3, metavar=("SOLVER", "N", "TARGET"))
    ap.add_argument("--form", default="full", choices=("full", "reduced", "condensed", "condensed_u"))
    ap.add_argument("--n", default="2,4")
    ap.add_argument("--targets", default="0,1,2")
    ap.add_argument("--solvers", default="ipopt,fatrop")
    ap.add_argument("--fatrop-opts", default="{}", help="JSON object of FATROP options, e.g. '{\"mu_init\": 1e-4}'")
    ap.add_argument("--barrier-start", default="standard", help="IpoptOptions.barrier_start of the IPOPT reference")
    ap.add_argument("--check-collision", action="store_true",
                    help="FATROP: evaluate the (left-out) collision rows on the solution; the row gets coll_max "
                         "= the largest g in m² (feasible iff <= 0)")
    args = ap.parse_args()
    fatrop_opts = json.loads(args.fatrop_opts)
    os.makedirs(WORKDIR, exist_ok=True)
    os.chdir(WORKDIR)
    if args.one:
        s, n, tid = args.one[0], int(args.one[1]), int(args.one[2])
        res = (run_ipopt(n, tid, args.barrier_start) if s == "ipopt"
               else run_fatrop(n, tid, args.form, fatrop_opts, args.check_collision))
        print("RESULT " + json.dumps(res))
        return
    rows = []
    print(f"# uptime: {os.popen('uptime').read().strip()}")
    for n in [int(x) for x in args.n.split(",")]:
        for s in args.solvers.split(","):
            for tid in [int(x) for x in args.targets.split(",")]:
                cmd = [sys.executable, SCRIPT, "--one", s, str(n), str(tid), "--form", args.form,
                       "--fatrop-opts", args.fatrop_opts, "--barrier-start", args.barrier_start]
                cmd += ["--check-collision"] if args.check_collision else []
                try:
                    p = subprocess.run(cmd, capture_output=True, text=True, timeout=WALL_CAP + 900)
                    line = [ln for ln in p.stdout.splitlines() if ln.startswith("RESULT ")]
                    if line:
                        res = json.loads(line[-1][7:])
                    elif p.returncode == -signal.SIGALRM:
                        res = dict(solver=f"fatrop-{args.form}", n=n, target=tid,
                                   status=f"wall cap {WALL_CAP:.0f} s; last iteration: {_last_iteration(args.form, n, tid)}")
                    else:
                        res = dict(solver=s, n=n, target=tid, status=f"crash rc={p.returncode}: " + p.stderr[-200:])
                except subprocess.TimeoutExpired:
                    res = dict(solver=s, n=n, target=tid, status="killed by the parent (build + solve > 1200 s)")
                rows.append(res)
                print(_row(res), flush=True)
    print(f"# uptime: {os.popen('uptime').read().strip()}")


def _row(r: dict) -> str:
    if "seconds" not in r:
        return f"{r['solver']:<14} n={r['n']} t={r['target']}  {r['status']}"
    it = max(r["iterations"], 1)
    la = r["seconds"] - r["fe"]
    return (f"{r['solver']:<14} n={r['n']} t={r['target']} {r['status'][:22]:<22} it={r['iterations']:4d} "
            f"s={r['seconds']:7.2f} fe={r['fe']:6.2f} rest={la:6.2f} ms/it fe={1e3 * r['fe'] / it:6.1f} "
            f"rest={1e3 * la / it:6.1f} build={r['build']:5.1f} cost={r['cost']:.8f}"
            + (f" coll_active={r.get('collision_active')}" if r["solver"] == "ipopt" else
               f" sd/it={1e3 * r['search_dir'] / it:.1f}ms stage nx={r['detected'].get('nx')} nu={r['detected'].get('nu')}"
               + (f" coll_max={r['collision_max']:.3e}" if "collision_max" in r else "")))


if __name__ == "__main__":
    main()
