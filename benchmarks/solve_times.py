"""Solve-time benchmark (issue 4): medians per configuration and the projected campaign time.

For every configuration (uniform n, variable n) and each of the first K default
targets, :func:`tailmorph.trajopt.solve.solve` is run with the given starts
(validation off: it is not what is timed). Per configuration it prints

* ``s/start``: median wall seconds of one start (over targets × starts);
* ``iters``: median IPOPT iterations of one start;
* ``ok``: targets with a converged start, out of K;
* ``cost``: median over targets of the best converged cost, rad²·s;
* ``fe s`` / ``la s``: median seconds of one start in CasADi function
  evaluations (``t_wall_nlp_*`` of ``solver.stats()``) and in the rest of
  IPOPT (linear algebra, mostly), i.e. wall − fe;
* ``build s``: seconds to build the NLP (once per configuration and process);
* ``mono``: targets on which the monotonicity of issue 4 holds, out of the
  targets where both sides converged — uniform: best(n) ≤ best(n − 1) (needs
  n − 1 in the list); variable: best_variable(n) ≤ best_uniform(n) (needs
  uniform n in the list) — with tolerance ``--rtol`` relative + 1e-9 absolute;
* ``won``: start kinds that gave the best cost, with counts.

``--extra name=value,...`` passes raw IPOPT options (``--extra warmB`` is the
warm-barrier set of ``benchmarks/README.md``); ``--validate`` re-simulates each
answer and adds ``valid`` (targets whose answer passed validation); ``--csv F``
writes one row per (configuration, target, start) for ``compare_runs.py``.

With ``--continuation`` each uniform n > smallest also gets a ``continuation``
start from the uniform n − 1 answer and each variable n one from the uniform n
answer (docs/model.md §4 mapping; see ``tailmorph.trajopt.guesses``).

Projected campaign: 100 targets × (uniform 1–6 + variable 1–6) × 6 starts on 2
cores = Σ_config median(s/start) × 100 × 6 / 2 + builds. Configurations not
measured are extrapolated from a log-linear fit of s/start against n over the
measured ones of the same mode (marked ``*``). The machine is shared and noisy:
quote medians, not means.

Flags (``--help`` lists them with defaults): ``--targets K`` (10), ``--uniform`` / ``--variable``
link counts (1–6 each; ``none`` skips a mode), ``--starts`` (zero), ``--dt`` (0.004 s),
``--duration`` (0.5 s), ``--max-seconds`` (IPOPT wall limit per start, 600 s), ``--dynamics``
(the package default), ``--extra``, ``--validate``, ``--csv``, ``--continuation``, ``--rtol``
(1e-4). The projection line reads ``nan h`` unless both modes are in the run.

How long: the default run (10 targets, uniform and variable 1–6) is about 65–70 min on this
shared 2-core machine — the sixth session's run of all 12 configurations in one process took
3997 s; the seventh session's uniform and variable halves (today's defaults, ``--validate
--max-seconds 300``) took 1928 s and 2286 s, one core each (their tables:
``benchmarks/runs/2026-12-17/session7/momentum_uniform.txt``, ``momentum_variable.txt``).
``--targets 2 --uniform 1,2,3,4 --variable 1,2,3`` took 171 s (first session);
``--targets 1 --uniform 1 --variable none --dt 0.02`` takes a few seconds.

Examples::

    python benchmarks/solve_times.py --targets 3 --uniform 1,2,3,4 --variable 1,2,3,4
    python benchmarks/solve_times.py --targets 10 --starts zero,feasible --continuation
"""

from __future__ import annotations

import argparse
import sys
import time
from collections import Counter

import numpy as np
import pandas as pd

from tailmorph.trajopt.options import BARRIER_STARTS
from tailmorph.trajopt.problem import DYNAMICS_FORMS, START_KINDS, Grid, SolverOptions, default_problem
from tailmorph.trajopt.solve import solve

CAMPAIGN = {"targets": 100, "starts": 6, "cores": 2, "links": range(1, 7)}
#: The warm-barrier IPOPT option set ("warmB" in benchmarks/README.md).
WARMB = BARRIER_STARTS["warm"]
CSV_ROWS: list[dict] = []


def _extra(text: str) -> dict:
    """``name=value,...`` (numbers parsed; ``warmB`` expands to :data:`WARMB`) → IPOPT options."""
    out = {}
    for item in (x.strip() for x in text.split(",") if x.strip()):
        if item == "warmB":
            out.update(WARMB)
            continue
        name, sep, value = (x.strip() for x in item.partition("="))
        if not sep or not name:
            raise argparse.ArgumentTypeError(f"expected name=value or warmB, got {item!r}")
        try:
            number = float(value)
            out[name] = int(number) if number.is_integer() and "." not in value and "e" not in value.lower() else number
        except ValueError:
            out[name] = value
    return out


def _int_list(text: str) -> list[int]:
    if text.strip() in ("", "none"):
        return []
    try:
        out = [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated link counts, got {text!r}") from None
    if any(x < 1 for x in out):
        raise argparse.ArgumentTypeError(f"link counts must be ≥ 1, got {text!r}")
    return out


def _starts(text: str) -> tuple[str, ...]:
    kinds = tuple(x.strip() for x in text.split(",") if x.strip())
    bad = [k for k in kinds if k not in START_KINDS]
    if bad or not kinds:
        raise argparse.ArgumentTypeError(f"unknown start kind(s) {bad}; choose from {START_KINDS}")
    return kinds


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--targets", type=int, default=10, help="first K default targets (default 10)")
    ap.add_argument("--uniform", type=_int_list, default=_int_list("1,2,3,4,5,6"), help="uniform link counts, e.g. 1,2,3 ('none' to skip)")
    ap.add_argument("--variable", type=_int_list, default=_int_list("1,2,3,4,5,6"), help="variable-length link counts ('none' to skip)")
    ap.add_argument("--starts", type=_starts, default=("zero",), help="start kinds, comma-separated (default zero)")
    ap.add_argument("--dt", type=float, default=0.004, help="time step, s (default 0.004)")
    ap.add_argument("--duration", type=float, default=0.5, help="horizon, s (default 0.5)")
    ap.add_argument("--max-seconds", type=float, default=600.0, help="IPOPT wall limit per start, s (default 600)")
    ap.add_argument("--continuation", action="store_true", help="add continuation starts (n−1 → n, uniform → variable)")
    ap.add_argument("--dynamics", choices=DYNAMICS_FORMS, default=SolverOptions().transcription.dynamics,
                    help="SolverOptions.dynamics (default: the package default, %(default)s)")
    ap.add_argument("--extra", type=_extra, default={}, help="raw IPOPT options name=value,... ('warmB' for the warm-barrier set)")
    ap.add_argument("--validate", action="store_true", help="re-simulate each answer; adds the 'valid' column")
    ap.add_argument("--csv", default=None, help="write one row per (configuration, target, start) to this CSV")
    ap.add_argument("--rtol", type=float, default=1e-4, help="relative tolerance of the monotonicity check (default 1e-4)")
    args = ap.parse_args(argv)
    if args.targets < 1:
        ap.error("--targets must be ≥ 1")
    if not args.uniform and not args.variable:
        ap.error("nothing to run: give --uniform and/or --variable")
    return args


def run_config(n, variable, args, warm_starts):
    """Solve the first K targets for one configuration; returns (records, best per target, solutions)."""
    solver = SolverOptions.flat(max_wall_time=args.max_seconds, dynamics=args.dynamics, extra=args.extra)
    grid = Grid(dt=args.dt, duration=args.duration)
    rows, best, sols, build = [], {}, {}, 0.0
    for tid in range(args.targets):
        problem = default_problem(n, tid, variable_lengths=variable, solver=solver, starts=args.starts, grid=grid)
        sol = solve(problem, warm_start=warm_starts.get(tid), validate_solution=args.validate)
        for r in sol.starts:
            CSV_ROWS.append({"lengths_mode": "variable" if variable else "uniform", "n_links": n, "target": tid,
                             "start": r.kind, "status": r.status, "success": r.success, "cost": r.cost,
                             "iterations": r.iterations, "seconds": r.seconds,
                             "seconds_function_evals": r.seconds_function_evals, "build_seconds": sol.build_seconds,
                             "is_best": r.kind == sol.best_start, "answer_status": sol.status,
                             "answer_success": sol.success})
            print(f"#   {'variable' if variable else 'uniform'} n={n} target {tid} {r.kind}: {r.status} "
                  f"cost={r.cost:.6g} it={r.iterations} {r.seconds:.1f} s", file=sys.stderr, flush=True)
        build = max(build, sol.build_seconds)
        rows.extend(sol.starts)
        sols[tid] = sol
        best[tid] = (sol.cost if sol.success else np.nan, sol.best_start)
    return rows, best, sols, build


def _warm(sol):
    if sol is None or not sol.success:
        return None
    return {"grid": {"q": sol.q, "v": sol.v, "a": sol.a, "u": sol.u}, "lengths": sol.lengths}


def _mono(mine, ref, rtol):
    ok = tot = 0
    for tid, (c, _) in mine.items():
        r = ref.get(tid, (np.nan, None))[0]
        if np.isfinite(c) and np.isfinite(r):
            tot += 1
            ok += c <= r * (1 + rtol) + 1e-9
    return f"{ok}/{tot}"


def main(argv=None) -> int:
    args = parse_args(argv)
    results = {}
    sols = {}
    t_all = time.perf_counter()
    configs = [(n, False) for n in sorted(args.uniform)] + [(n, True) for n in sorted(args.variable)]
    for n, variable in configs:
        warm = {}
        if args.continuation:
            src = sols.get((n, False)) if variable else sols.get((n - 1, False))
            if src:
                warm = {tid: _warm(s) for tid, s in src.items() if _warm(s) is not None}
        rows, best, s, build = run_config(n, variable, args, warm)
        if args.csv:  # rewritten after every configuration: a run that is stopped keeps what it measured
            pd.DataFrame(CSV_ROWS).to_csv(args.csv, index=False)
        results[(n, variable)] = (rows, best, build)
        sols[(n, variable)] = s
        print(f"# done {'variable' if variable else 'uniform'} n={n} ({time.perf_counter() - t_all:.0f} s)", file=sys.stderr, flush=True)

    hdr = (f"{'config':<12}{'s/start':>9}{'iters':>7}{'ok':>7}{'valid':>7}{'cost':>12}{'fe s':>8}{'la s':>8}"
           f"{'build s':>9}{'mono':>7}  won")
    extra = ",".join(f"{k}={v}" for k, v in sorted(args.extra.items()))
    print(f"# dt={args.dt} duration={args.duration} targets={args.targets} starts={','.join(args.starts)} dynamics={args.dynamics}"
          f"{' +continuation' if args.continuation else ''}{' extra=' + extra if extra else ''}")
    print(hdr)
    medians = {}
    for (n, variable), (rows, best, build) in results.items():
        secs = np.median([r.seconds for r in rows])
        its = np.median([r.iterations for r in rows])
        fe = np.nanmedian([r.seconds_function_evals for r in rows])
        la = np.nanmedian([r.seconds - r.seconds_function_evals for r in rows])
        costs = [c for c, _ in best.values() if np.isfinite(c)]
        ok = len(costs)
        cost = np.median(costs) if costs else np.nan
        if variable:
            ref = results.get((n, False))
        else:
            ref = results.get((n - 1, False))
        mono = _mono(best, ref[1], args.rtol) if ref else "-"
        won = ",".join(f"{k}:{v}" for k, v in Counter(k for _, k in best.values() if k).most_common())
        name = f"{'variable' if variable else 'uniform'} {n}"
        medians[(n, variable)] = (secs, build)
        mode = "variable" if variable else "uniform"
        valid = (sum(r["answer_success"] for r in CSV_ROWS if r["is_best"] and r["n_links"] == n and r["lengths_mode"] == mode)
                 if args.validate else "-")
        print(f"{name:<12}{secs:9.2f}{its:7.0f}{ok:>4}/{args.targets:<2}{valid:>7}{cost:12.6f}{fe:8.2f}{la:8.2f}{build:9.1f}{mono:>7}  {won}")

    total, notes = 0.0, []
    per_start = CAMPAIGN["targets"] * CAMPAIGN["starts"] / CAMPAIGN["cores"]
    for variable in (False, True):
        measured = {n: v for (n, var), v in medians.items() if var == variable}
        fit = None
        if len(measured) >= 2:
            ns = np.array(sorted(measured))
            fit = np.polyfit(ns, np.log([measured[n][0] for n in ns]), 1)
        for n in CAMPAIGN["links"]:
            if n in measured:
                secs, build = measured[n]
            elif fit is not None:
                secs, build = float(np.exp(np.polyval(fit, n))), max(b for _, b in measured.values())
                notes.append(f"{'variable' if variable else 'uniform'} {n}*")
            else:
                total = np.nan
                continue
            total += secs * per_start + build * CAMPAIGN["cores"]
    extra = f" (extrapolated: {', '.join(notes)})" if notes else ""
    print(f"projected campaign (100 targets × 12 configs × 6 starts, 2 cores): {total / 3600:.2f} h{extra}")
    print(f"# benchmark wall time {time.perf_counter() - t_all:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
