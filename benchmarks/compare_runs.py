"""Compare two ``solve_times.py --csv`` runs on the same configurations and targets: one line per configuration.

Columns (A = first file, B = second; one start per target is assumed, as in the benchmark's default;
``targets``: the targets of A's configuration, which every other column is over):

* ``s A/B``, ``it A/B``: median wall seconds and IPOPT iterations of one start;
* ``conv A/B``: targets where IPOPT converged (``Solve_Succeeded``, also when the answer then
  failed validation); ``valid A/B``: targets whose answer passed validation (``-`` when the
  run did not validate);
* ``same``: targets where both converged to the same optimum (|J_B − J_A| ≤ ``--rtol`` · J_A);
  ``B lower`` / ``B higher``: where both converged to different optima, with the largest relative
  difference in brackets;
* ``mono A/B``: targets on which monotonicity holds, over those where both sides of the check
  converged (uniform n against uniform n − 1, variable n against uniform n; 1e-4 relative).

Either file may also be the progress log ``solve_times.py`` writes to stderr (a run stopped
before it wrote its CSV): its per-start lines carry the status, cost, iterations and seconds.

Flags: ``A B`` (two CSV files or progress logs; positional), ``--rtol`` (same-optimum tolerance,
default 1e-6), ``--markdown`` (a Markdown table). No solves: a second or two. Its kept outputs:
``benchmarks/runs/2026-12-17/session7/compare_*.txt``. Usage::

    python benchmarks/compare_runs.py /tmp/default.csv /tmp/warmB.csv
    python benchmarks/compare_runs.py benchmarks/runs/2026-12-17/warm.csv \
        benchmarks/runs/2026-12-17/session7/momentum_uniform.csv --rtol 1e-4
"""

from __future__ import annotations

import argparse
import re
import sys

import pandas as pd

from tailmorph.trajopt.status import CONVERGED, VALIDATION_FAILED

MONOTONE_RTOL = 1e-4
#: IPOPT converged (the answer may then have failed validation).
IPOPT_CONVERGED = (*CONVERGED, VALIDATION_FAILED)
LOG_LINE = re.compile(r"^#\s+(uniform|variable) n=(\d+) target (\d+) (\S+): (\S+) cost=(\S+) it=(-?\d+) ([0-9.]+) s")


def read_run(path: str) -> pd.DataFrame:
    """A ``solve_times.py --csv`` file, or the per-start lines of its progress log."""
    if path.endswith(".csv"):
        return pd.read_csv(path)
    rows = []
    with open(path) as fh:
        for line in fh:
            m = LOG_LINE.match(line)
            if m:
                mode, n, tid, start, status, cost, it, secs = m.groups()
                rows.append({"lengths_mode": mode, "n_links": int(n), "target": int(tid), "start": start,
                             "status": status, "success": status in CONVERGED, "cost": float(cost),
                             "iterations": int(it), "seconds": float(secs)})
    if not rows:
        raise ValueError("no per-start lines found")
    return pd.DataFrame(rows)


def _best(frame: pd.DataFrame) -> pd.Series:
    """Best converged cost per (lengths_mode, n_links, target); NaN where no start converged."""
    conv = frame[frame["status"].isin(IPOPT_CONVERGED)]
    best = conv.groupby(["lengths_mode", "n_links", "target"])["cost"].min()
    keys = frame.groupby(["lengths_mode", "n_links", "target"]).size().index
    return best.reindex(keys)


def _monotone(best: pd.Series, mode: str, n: int) -> str:
    ref_key = ("uniform", n) if mode == "variable" else ("uniform", n - 1)
    if ref_key not in {(m, k) for m, k, _ in best.index} or (mode == "uniform" and n == 1):
        return "-"
    mine, ref = best.loc[(mode, n)], best.loc[ref_key]
    both = mine.notna() & ref.reindex(mine.index).notna()
    ok = (mine[both] <= ref.reindex(mine.index)[both] * (1 + MONOTONE_RTOL) + 1e-9).sum()
    return f"{ok}/{both.sum()}"


def compare(a: pd.DataFrame, b: pd.DataFrame, rtol: float) -> pd.DataFrame:
    """One row per configuration present in both runs (see the module docstring)."""
    best_a, best_b = _best(a), _best(b)
    rows = []
    for (mode, n), ga in a.groupby(["lengths_mode", "n_links"], sort=False):
        gb = b[(b["lengths_mode"] == mode) & (b["n_links"] == n) & b["target"].isin(ga["target"])]
        if gb.empty:
            continue
        ca, cb = best_a.loc[(mode, n)], best_b.loc[(mode, n)].reindex(best_a.loc[(mode, n)].index)
        both = ca.notna() & cb.notna()
        rel = ((cb - ca) / ca)[both]
        same = rel.abs() <= rtol
        lower, higher = rel[~same & (rel < 0)], rel[~same & (rel > 0)]

        def valid(g):
            if "answer_success" not in g:
                return "-"
            return int(g[g["is_best"]]["answer_success"].sum())

        rows.append({
            "config": f"{mode} {n}", "targets": len(ca),
            "s A": ga["seconds"].median(), "s B": gb["seconds"].median(),
            "it A": ga["iterations"].median(), "it B": gb["iterations"].median(),
            "conv A": int(ca.notna().sum()), "conv B": int(cb.notna().sum()),
            "valid A": valid(ga), "valid B": valid(gb),
            "same": int(same.sum()),
            "B lower": f"{len(lower)} ({lower.min():+.1e})" if len(lower) else "0",
            "B higher": f"{len(higher)} ({higher.max():+.1e})" if len(higher) else "0",
            "mono A": _monotone(best_a, mode, n), "mono B": _monotone(best_b, mode, n),
        })
    return pd.DataFrame(rows)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("a", help="first solve_times.py --csv file (A)")
    ap.add_argument("b", help="second solve_times.py --csv file (B)")
    ap.add_argument("--rtol", type=float, default=1e-6, help="relative tolerance of 'same optimum' (default 1e-6)")
    ap.add_argument("--markdown", action="store_true", help="print a Markdown table")
    args = ap.parse_args(argv)
    frames = []
    for path in (args.a, args.b):
        try:
            frames.append(read_run(path))
        except (OSError, ValueError, pd.errors.ParserError) as exc:
            ap.error(f"{path}: {exc}")
    table = compare(*frames, rtol=args.rtol)
    if table.empty:
        ap.error(f"{args.a} and {args.b} share no configuration")
    if args.markdown:
        cells = [[f"{v:.1f}" if isinstance(v, float) else str(v) for v in row] for row in table.itertuples(index=False)]
        print("| " + " | ".join(table.columns) + " |\n|" + "---|" * len(table.columns))
        print("\n".join("| " + " | ".join(row) + " |" for row in cells))
    else:
        with pd.option_context("display.width", 200, "display.max_columns", 20):
            print(table.to_string(index=False, float_format=lambda x: f"{x:.2f}"))
    print(f"# medians per start; 'same' within {args.rtol:g} relative; A = {args.a}, B = {args.b}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
