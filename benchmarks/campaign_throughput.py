"""Campaign throughput: solves per minute with 1 and 2 local workers.

Runs a campaign preset (default ``quick``: 15 tasks, 30 IPOPT solves) into a
fresh temporary store for each worker count and prints a table. Wall time
includes the pool start-up and every NLP build (cold caches), i.e. what a user
sees for a whole campaign.

    python benchmarks/campaign_throughput.py [--preset quick] [--workers 1,2]

Table columns: workers, tasks run, solves, wall s, tasks/min, solves/min, summed worker CPU s,
converged tasks, speed-up against the first worker count. How long: ``--preset tiny --workers 1``
took 76 s on 2026-12-18 (the other core busy); the default (``quick``, 1 and 2 workers) was not
timed in this repository, and no table of it is kept.
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

from tailmorph.campaign import load, load_spec, run_campaign


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="quick", help="preset name or spec file (default quick)")
    ap.add_argument("--workers", default="1,2", help="comma-separated worker counts (default 1,2)")
    args = ap.parse_args()
    spec = load_spec(args.preset)
    counts = [int(w) for w in args.workers.split(",")]
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for w in counts:
            store = Path(tmp) / f"w{w}.sqlite"
            s = run_campaign(spec, store, workers=w, progress=False)
            df = load(store)
            rows.append((w, s.ran, s.starts_solved, s.seconds, s.tasks_per_minute, s.solves_per_minute,
                         float(df["wall_seconds"].sum()), int(df["success"].sum())))
    base = rows[0][3]
    print(f"campaign {spec.name}: {spec.n_tasks} tasks x {len(spec.starts)} starts, dt = {spec.grid.dt} s")
    print(f"{'workers':>7} {'tasks':>5} {'solves':>6} {'wall s':>8} {'tasks/min':>9} {'solves/min':>10} "
          f"{'worker CPU s':>12} {'converged':>9} {'speed-up':>8}")
    for w, ran, starts, secs, tpm, spm, cpu, ok in rows:
        print(f"{w:>7} {ran:>5} {starts:>6} {secs:>8.1f} {tpm:>9.1f} {spm:>10.1f} {cpu:>12.1f} {ok:>9} {base / secs:>8.2f}")


if __name__ == "__main__":
    main()
