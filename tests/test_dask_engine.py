"""The Dask engine's loop (tailmorph.campaign.engines.run_dask) on a real in-process cluster: a future cancelled
mid-run is counted lost (still pending), every other result is stored once, and the loop ends."""

from __future__ import annotations

import threading

import pytest

from tailmorph.campaign import load, run_campaign
from tailmorph.campaign.spec import load_spec
from tailmorph.campaign.store import wait_for

pytestmark = pytest.mark.slow


def test_a_cancelled_future_is_lost_the_others_are_stored_and_the_run_ends(tmp_path):
    from distributed import Client, Future, LocalCluster

    spec = load_spec("tiny")
    store = tmp_path / "d.sqlite"
    last = spec.tasks()[-1]
    key = f"tailmorph-{spec.hash[:12]}-{last.config}-{last.target}"  # run_dask's task key
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) as cluster, \
            Client(cluster) as client:

        def cancel_the_last_task():
            wait_for(store, 1, timeout=300)  # the run is under way; the last task (spec order) has not started
            Future(key, client).cancel()

        threading.Thread(target=cancel_the_last_task, daemon=True).start()
        summary = run_campaign(spec, store, scheduler=client, progress=False)
    assert summary.lost == 1 and summary.ran == spec.n_tasks - 1 and summary.pending == 1
    stored = load(store)
    assert len(stored) == spec.n_tasks - 1 and (last.config, last.target) not in set(zip(stored.config, stored.target))
