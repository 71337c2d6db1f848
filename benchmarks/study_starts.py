"""Starts and monotonicity of the study re-run (README Findings, "Starts" and "Each added link").

Usage: python study_starts.py STORE.sqlite
A start "misses" when it did not converge or its cost is above the best converged
start of its (configuration, target) by more than 1e-4 relative.
"""
import sys

from tailmorph.campaign.load import load_starts

store = sys.argv[1]
df = load_starts(store)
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
