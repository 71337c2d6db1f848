"""How ``store_3a0243f.sqlite``, its exported tables and ``solve_3a0243f.json`` were made (kept for the record).

Run once with tailmorph at commit 3a0243f (the last code whose ``tasks`` table holds
``tip_speed_max`` and ``max_total_effort`` as columns beside ``metrics_json``)::

    PYTHONPATH=<checkout at 3a0243f> python tests/data/make_store_3a0243f.py tests/data

It runs a small campaign (real IPOPT) with every kind of row the loaders meet: converged
results (uniform, variable), a result refined on a finer grid, ``Validation_Failed`` results
(a validation tolerance no trajectory meets), and a worker exception (a raw IPOPT option of the
wrong type, which CasADi rejects in the worker). Two tasks are then set back to pending exactly
as a store holds a task whose result has not arrived yet (every result column NULL, no start
rows, no trajectory): the store of a campaign still being written. The four tables of that
store are exported by that code (``store_3a0243f/<table>.parquet``, and ``results_with_pending.parquet``:
``load(store, include_pending=True)``), and ``tailmorph solve
--refine --json`` of that code writes ``solve_3a0243f.json``.
"""

from __future__ import annotations

import sqlite3
import subprocess
import sys
from pathlib import Path

from tailmorph.campaign import CampaignSpec, Configuration, export, load, run_campaign
from tailmorph.model.config import TailDesign
from tailmorph.targets import default_targets
from tailmorph.trajopt.problem import Grid, SolverOptions

#: The tasks set back to pending (a campaign still running).
PENDING = (("uniform-1", 1), ("variable-2", 1))

SPEC = CampaignSpec(
    name="branch-point-3a0243f",
    description="written by tailmorph at 3a0243f: tip_speed_max and max_total_effort columns; two tasks pending",
    configurations=(
        Configuration.uniform(1),
        Configuration.variable(2),
        Configuration("strict-2", TailDesign.uniform(2), False, "uniform", solver=(("validation_tol", 1e-12),)),
        Configuration("broken-1", TailDesign.uniform(1), False, "uniform", solver=(("extra", {"mu_init": "not_a_number"}),)),
    ),
    targets=tuple(default_targets([0, 1])),
    starts=("zero", "line"),
    grid=Grid(0.02, 0.5),
    solver=SolverOptions.flat(validation_tol=1.0, momentum_tol=1.0),
    refine_targets=(0,),
)


def main(folder: Path) -> None:
    store = folder / "store_3a0243f.sqlite"
    if store.exists():
        raise SystemExit(f"{store} exists; remove it first")
    run_campaign(SPEC, store, workers=1, progress=False)
    con = sqlite3.connect(store)
    with con:
        for config, target in PENDING:
            con.execute(
                "UPDATE tasks SET state = 'pending', success = NULL, status = NULL, cost = NULL, best_start = NULL, "
                "iterations = NULL, tip_speed_max = NULL, max_total_effort = NULL, lengths_json = NULL, "
                "metrics_json = NULL, validation_json = NULL, build_seconds = NULL, solve_seconds = NULL, "
                "wall_seconds = NULL, worker = NULL, error = NULL, finished_at = NULL, code_json = NULL, "
                "peak_memory_mb = NULL WHERE config = ? AND target = ?", (config, target))
            con.execute("DELETE FROM starts WHERE config = ? AND target = ?", (config, target))
            con.execute("DELETE FROM trajectories WHERE config = ? AND target = ?", (config, target))
    con.execute("PRAGMA wal_checkpoint(TRUNCATE)")
    con.execute("PRAGMA journal_mode=DELETE")  # one self-contained file
    con.execute("VACUUM")
    con.close()
    export(store, folder / "store_3a0243f", fmt="parquet", table="all")
    load(store, include_pending=True).to_parquet(folder / "store_3a0243f" / "results_with_pending.parquet", index=False)
    exe = Path(sys.executable).with_name("tailmorph")
    subprocess.run([str(exe), "solve", "--links", "1", "--target", "0", "--dt", "0.02", "--starts", "zero",
                    "--validation-tol", "1", "--momentum-tol", "1", "--refine",
                    "--json", str(folder / "solve_3a0243f.json")], check=True)


if __name__ == "__main__":
    main(Path(sys.argv[1]))
