"""Starts and monotonicity of a `study` store: the README's Findings, "Starts" and "Each added link".

Prints two tables for a store of the ``study`` preset (uniform n = 1–6, variable n = 1–4):

* per start kind (zero, feasible, line; uniform and variable 1–4, where each target has all
  three): ``missed`` — the fraction of (configuration, target) pairs where the start did not
  converge or its cost is above the best converged start of the pair by more than 1e-4
  relative; ``gave_kept`` — the fraction where it gave the kept answer; ``converged``;
* per added link: the targets where uniform n + 1 is worse than uniform n (beyond 1e-6
  relative), and where variable n is above uniform n by more than 1e-4 relative.

Flags: ``STORE`` (the campaign's SQLite store; positional). No solves: it only reads the store,
in a few seconds. The 2026-12-17 study re-run printed
``benchmarks/runs/2026-12-17/session8/study_starts.txt``. Usage::

    python benchmarks/study_starts.py reports/study.sqlite
"""
import argparse
import sys

from tailmorph.campaign.load import load_starts

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("store", help="SQLite store of a `study` campaign")
store = ap.parse_args().store
df = load_starts(store)
needed = [f"uniform-{n}" for n in range(1, 7)] + [f"variable-{n}" for n in range(1, 5)]
missing = [c for c in needed if c not in set(df.config)]
if missing:
    sys.exit(f"{store}: no results for configuration(s) {', '.join(missing)}; "
             "this script reads a store of the `study` preset (uniform 1-6, variable 1-4)")
three = [f"uniform-{n}" for n in range(1, 5)] + [f"variable-{n}" for n in range(1, 5)]
d = df[df.config.isin(three) & df.kind.isin(["zero", "feasible", "line"])]
best = d[d.success].groupby(["config", "target"]).cost.min().rename("best")
d = d.join(best, on=["config", "target"])
d = d.assign(miss=~d.success | (d.cost > d.best * (1 + 1e-4)))
print(f"{d.groupby(['config', 'target']).ngroups} (configuration, target) pairs with three starts")
print(d.groupby("kind").agg(missed=("miss", "mean"), gave_kept=("is_best", "mean"), converged=("success", "mean")).round(3))

b = df[df.is_best & df.success].pivot_table(index="target", columns="config", values="cost")
for n in range(1, 6):
    a, c = b[f"uniform-{n}"], b[f"uniform-{n + 1}"]
    worse = c > a * (1 + 1e-6)
    print(f"uniform {n + 1} worse than {n} on targets {list(b.index[worse])}, by {((c - a) / a)[worse].round(4).tolist()}")
for n in range(1, 5):
    a, c = b[f"uniform-{n}"], b[f"variable-{n}"]
    print(f"variable {n} above uniform {n} by > 1e-4 on targets {list(b.index[c > a * (1 + 1e-4)])}")
