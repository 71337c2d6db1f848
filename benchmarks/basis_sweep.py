"""Joint-space basis sweep (issue 23): time, iterations, build, memory and cost against the number of modes.

For every tail length n (``--links``, equal links of the study's 1.5 m, 1.5 kg tail) and
every number of modes per plane m (``--modes``; ``full`` is the full model, no basis),
one zero start is solved on each of the first K default targets (``--targets``) at the
study's grid (``--dt`` 0.004 s) with the default solver and validation on. One row per
(n, m, target) is appended to ``--csv``; the table printed at the end has per (n, m):

* ``s/start``: median wall seconds of the start; ``iters``: median IPOPT iterations;
* ``build s``: seconds to build the NLP (once per structure and process);
* ``peak MB``: the process's peak resident memory after the configuration (a lifetime
  peak, so it only grows down the table: run one n per process for per-n memory);
* ``ok``: targets whose answer converged and passed validation, of K;
* ``cost``: median tracking error, rad²·s; ``vs full``: median over targets of
  cost / cost of the full model (when ``full`` is in the run) or of the largest m.

``--basis smooth|lumped`` (smooth), ``--actuation motors|synergy`` (motors),
``--max-wall-time`` s per start (600), ``--self-collision`` (tail self-collision rows,
as ``predict --per-vertebra`` solves; the rows' count is in ``self_pairs``),
``--first-target`` (0: resume a sweep at a later target), ``--variable-lengths`` with
``--min-link-length`` m (optimised lengths, Σl fixed, as the ``vertebrae`` preset's variable rows), ``--chain-range-links K`` (the
per-joint range 60° · K / n, which keeps the total range of a K-link study chain: the
sensitivity row of the per-joint range; default: the study's 60° per joint). The machine is shared and
noisy: quote medians. ``min_clearance`` is validation's self-clearance, m.

How long: per start about 9–17 s at n = 6 (m = 2–4; the issue's prototype), medians 73 s at
n = 20 and 156 s at n = 30 (m = 3, self-collision rows; 2026-12-24), on one otherwise idle core;
optimised lengths take 200–400 iterations. The full model at n = 20 does not converge in 600 s
(benchmarks/README.md, eighth session).

Rows of a table are grouped by n, lengths (equal, or optimised with their minimum), the
per-joint range and m; ``vs full`` is the cost over the full model's of the same group (or of
its largest m), "—" for the reference row itself.

Examples::

    python benchmarks/basis_sweep.py --links 6 --modes 2,3,4,full --targets 1
    python benchmarks/basis_sweep.py --links 20 --modes 2,3,4 --targets 3 --csv runs/basis_n20.csv
    python benchmarks/basis_sweep.py --table runs/basis_n20.csv runs/basis_n30.csv   # the table of earlier runs
"""

from __future__ import annotations

import argparse
import csv
import resource
import sys
import time
from pathlib import Path

import numpy as np

from tailmorph.dynamics.collision import CollisionGeometry
from tailmorph.model.basis import ChainModel
from tailmorph.model.config import Limits
from tailmorph.trajopt.problem import Grid, default_problem
from tailmorph.trajopt.settings import ProblemSettings
from tailmorph.trajopt.solve import solve

COLUMNS = ("n", "variable_lengths", "modes", "basis", "actuation", "target", "status", "success", "cost", "iterations", "seconds",
           "build_seconds", "peak_mb", "max_local_angle_error", "self_collision", "self_pairs", "min_clearance",
           "joint_range_deg", "min_link_length")


def _peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def run(links, modes, targets, dt, basis, actuation, max_wall_time, csv_path, self_collision=False, first_target=0,
        chain_range_links=None, variable_lengths=False, min_link_length=None):
    rows = []
    for n in links:
        for m in modes:
            chain = ChainModel() if m == "full" else ChainModel(basis, int(m), actuation)
            settings = ProblemSettings(grid=Grid(dt=dt), starts=("zero",), chain=chain,
                                       collision=CollisionGeometry(self_collision=self_collision)
                                       ).with_settings(max_wall_time=max_wall_time)
            if chain_range_links:
                settings = settings.with_settings(joint_range=Limits().joint_range * chain_range_links / n)
            if min_link_length is not None:
                settings = settings.with_settings(min_link_length=min_link_length)
            for t in range(first_target, targets):
                t0 = time.perf_counter()
                problem = default_problem(n, t, variable_lengths=variable_lengths, settings=settings)
                sol = solve(problem)
                row = {"n": n, "variable_lengths": variable_lengths, "modes": m, "basis": chain.basis, "actuation": chain.actuation, "target": t,
                       "status": sol.status, "success": sol.success, "cost": sol.cost, "iterations": sol.iterations,
                       "seconds": sol.starts[0].seconds, "build_seconds": sol.build_seconds, "peak_mb": _peak_mb(),
                       "max_local_angle_error": None if sol.validation is None else sol.validation.max_local_angle_error,
                       "self_collision": self_collision, "self_pairs": len(problem.self_pairs()),
                       "joint_range_deg": float(np.degrees(problem.limits.joint_range)),
                       "min_link_length": problem.limits.min_link_length if variable_lengths else None,
                       "min_clearance": None if sol.validation is None else sol.validation.min_self_clearance}
                rows.append(row)
                print(f"n={n} m={m} target {t}: {sol.status} cost {sol.cost:.6g} {row['iterations']} it "
                      f"{row['seconds']:.1f} s (build {sol.build_seconds:.1f} s, wall {time.perf_counter() - t0:.1f} s)",
                      file=sys.stderr, flush=True)
                if csv_path:
                    new = not Path(csv_path).exists()
                    if not new:
                        with open(csv_path, newline="") as fh:
                            header = next(csv.reader(fh), None)
                        if header != list(COLUMNS):
                            raise SystemExit(f"{csv_path}: its columns are not this script's {COLUMNS}; use a new --csv")
                    with open(csv_path, "a", newline="") as fh:
                        w = csv.DictWriter(fh, COLUMNS)
                        if new:
                            w.writeheader()
                        w.writerow(row)
    return rows


def _group(r) -> tuple:
    """What a table row is: n, equal or optimised lengths (and their minimum), the per-joint range."""
    variable = str(r.get("variable_lengths")) == "True"
    minimum = r.get("min_link_length") if variable else None
    return (int(r["n"]), variable, float(minimum) if minimum not in (None, "") else None,
            round(float(r.get("joint_range_deg") or 60.0), 1))


def table(rows) -> str:
    out = [f"{'n':>3} {'lengths':>14} {'range':>6} {'m':>5} {'s/start':>8} {'iters':>6} {'build s':>8} {'peak MB':>8} "
           f"{'ok':>5} {'cost':>10} {'vs full':>8}"]
    for key in sorted({_group(r) for r in rows}, key=lambda k: (k[0], k[1], k[2] or 0, k[3])):
        n, variable, minimum, joint_range = key
        mine = [r for r in rows if _group(r) == key]
        ref_m = "full" if any(r["modes"] == "full" for r in mine) else max(int(r["modes"]) for r in mine if r["modes"] != "full")
        ref = {r["target"]: r["cost"] for r in mine if str(r["modes"]) == str(ref_m) and r["success"]}
        lengths = (f"opt ≥ {minimum:g} m" if minimum is not None else "optimised") if variable else "equal"
        for m in sorted(set(r["modes"] for r in mine), key=lambda m: (m == "full", 0 if m == "full" else int(m))):
            rs = [r for r in mine if r["modes"] == m]
            ok = [r for r in rs if r["success"]]
            ratio = [r["cost"] / ref[r["target"]] for r in ok if r["target"] in ref]
            med = lambda k, xs=rs: float(np.median([r[k] for r in xs])) if xs else float("nan")  # noqa: E731
            vs = "—" if str(m) == str(ref_m) else (f"{np.median(ratio):.3f}" if ratio else "nan")
            out.append(f"{n:>3} {lengths:>14} {joint_range:>5g}° {str(m):>5} {med('seconds'):>8.1f} {med('iterations'):>6.0f} "
                       f"{max(r['build_seconds'] for r in rs):>8.1f} {max(r['peak_mb'] for r in rs):>8.0f} "
                       f"{len(ok):>2}/{len(rs):<2} {med('cost', ok):>10.5g} {vs:>8}")
    return "\n".join(out)


def read_rows(paths) -> list[dict]:
    """Rows of earlier ``--csv`` files, typed as :func:`run` returns them (for ``--table``)."""
    rows = []
    for path in paths:
        with open(path, newline="") as fh:
            for r in csv.DictReader(fh):
                r = dict(r)
                for key in ("n", "target", "iterations", "self_pairs"):
                    r[key] = int(r[key]) if r.get(key) not in (None, "") else r.get(key)
                for key in ("cost", "seconds", "build_seconds", "peak_mb"):
                    r[key] = float(r[key]) if r.get(key) not in (None, "") else float("nan")
                r["modes"] = r["modes"] if r["modes"] == "full" else int(r["modes"])
                r["success"] = r["success"] == "True"
                rows.append(r)
    return rows


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--links", default="6", help="tail lengths n, comma-separated (default 6)")
    ap.add_argument("--modes", default="2,3,4,full", help="modes per plane, comma-separated; 'full' = no basis")
    ap.add_argument("--targets", type=int, default=1, help="first K default targets (default 1)")
    ap.add_argument("--dt", type=float, default=0.004, help="time step, s (default 0.004)")
    ap.add_argument("--basis", default="smooth", choices=("smooth", "lumped"))
    ap.add_argument("--actuation", default="motors", choices=("motors", "synergy"))
    ap.add_argument("--max-wall-time", type=float, default=600.0, help="IPOPT wall limit per start, s (default 600)")
    ap.add_argument("--csv", default=None, help="append one row per solve to this CSV")
    ap.add_argument("--self-collision", action="store_true", help="tail self-collision rows (predict --per-vertebra's default)")
    ap.add_argument("--first-target", type=int, default=0, help="start at this target (resume a sweep; default 0)")
    ap.add_argument("--chain-range-links", type=int, default=None,
                    help="per-joint range 60 deg * K / n (the total range of a K-link chain); default: 60 deg per joint")
    ap.add_argument("--variable-lengths", action="store_true", help="optimise the lengths too (sum fixed)")
    ap.add_argument("--min-link-length", type=float, default=None, help="shortest optimised link, m (default the study's)")
    ap.add_argument("--table", nargs="+", default=None, metavar="CSV",
                    help="print the table of these earlier --csv files and solve nothing")
    a = ap.parse_args(argv)
    if a.table:
        print(table(read_rows(a.table)))
        return
    modes = [m if m == "full" else int(m) for m in a.modes.split(",")]
    rows = run([int(x) for x in a.links.split(",")], modes, a.targets, a.dt, a.basis, a.actuation, a.max_wall_time, a.csv,
               a.self_collision, a.first_target, a.chain_range_links, a.variable_lengths, a.min_link_length)
    print(table(rows))


if __name__ == "__main__":
    main()
