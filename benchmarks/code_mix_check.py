"""Does a store's code mix change an answer? Re-solve stored tasks with today's code and compare.

A campaign resumed across sessions holds results solved by several versions of the code
(``tailmorph campaign status`` lists them by commit and solver-sources fingerprint). For each
(solver-sources fingerprint, configuration) of the store other than today's, this script takes
the first stored task (lowest target), solves its stored problem again with the code imported
now, from the same start, and prints one row: the stored and the new cost (rad²·s), their
relative difference, both IPOPT iteration counts, both statuses. Equal costs and iteration
counts say the code mix does not change that configuration's answers.

Flags: ``--store S`` (the campaign store; required), ``--configs uniform-1,variable-2``
(default: every configuration), ``--per-code K`` tasks per (code, configuration) (default 1),
``--csv F`` (also write the table). One solve per row, as long as the configuration's solves.
Usage::

    python benchmarks/code_mix_check.py --store study100.sqlite --configs uniform-1,uniform-2,variable-1,variable-2
"""
import argparse

import pandas as pd

from tailmorph.campaign import load, load_solution
from tailmorph.campaign.load import load_provenance
from tailmorph.provenance import code_provenance
from tailmorph.trajopt.solve import solve

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("--store", required=True, help="SQLite results store")
ap.add_argument("--configs", default=None, help="comma-separated configurations (default: all)")
ap.add_argument("--per-code", type=int, default=1, help="tasks per (code, configuration)")
ap.add_argument("--csv", default=None, help="also write the table here")
args = ap.parse_args()

today = code_provenance()
who = load_provenance(args.store)
who["sources"] = [c.get("sources") if isinstance(c, dict) else None for c in who["code"]]
who["commit"] = [c.get("commit") if isinstance(c, dict) else None for c in who["code"]]
results = load(args.store).set_index(["config", "target"])
if args.configs:
    who = who[who["config"].isin([c.strip() for c in args.configs.split(",")])]
rows = []
for (sources, config), group in who[who["sources"] != today["sources"]].groupby(["sources", "config"], dropna=False):
    for target in sorted(group["target"])[: args.per_code]:
        stored = results.loc[(config, target)]
        if not bool(stored["success"]):
            continue
        record = load_solution(args.store, config, int(target))
        again = solve(record.problem)
        rows.append(dict(config=config, target=int(target), stored_sources=sources,
                         stored_commit=group["commit"].iloc[0], stored_cost=float(stored["cost"]),
                         new_cost=float(again.cost), rel_diff=abs(float(again.cost) - float(stored["cost"])) / float(stored["cost"]),
                         stored_iterations=int(stored["iterations"]), new_iterations=int(again.iterations),
                         stored_status=stored["status"], new_status=again.status))
        print(rows[-1], flush=True)
table = pd.DataFrame(rows)
print(f"\ntoday's code: commit {today.get('commit')}, sources {today['sources']}")
with pd.option_context("display.width", 200, "display.max_columns", 20):
    print(table.to_string(index=False) if len(table) else "(no task solved by other code)")
if args.csv:
    table.to_csv(args.csv, index=False)
