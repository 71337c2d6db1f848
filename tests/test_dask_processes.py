"""A cluster user's engine: Dask's own command line, a killed worker and its nanny, a resume.

The scheduler and two workers are separate processes started with ``dask scheduler`` and
``dask worker --nworkers 1 --nthreads 1`` (each in its own session, so the test ends exactly the
processes it started); ``tailmorph campaign run tiny --scheduler tcp://…`` runs in a subprocess.
After the first result is stored, the worker process solving a task is SIGKILLed, then its nanny
(with whatever it restarted). The run must finish on the other worker with every task stored
exactly once, and a resume must store nothing new. Also: the README's batch-cluster recipe
(dask-jobqueue's SLURMCluster) builds its job script without a scheduler.
"""

from __future__ import annotations

import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tailmorph.campaign.spec import load_spec
from tailmorph.campaign.store import wait_for

pytestmark = pytest.mark.slow

TINY = load_spec("tiny")


def _cli(name: str) -> list[str]:
    """``name`` (dask, tailmorph) as installed beside this interpreter, else ``python -m``."""
    exe = Path(sys.executable).with_name(name)
    return [str(exe)] if exe.exists() else [sys.executable, "-m", name]


def _start(args: list[str], log: Path) -> subprocess.Popen:
    out = open(log, "w")
    return subprocess.Popen(args, stdout=out, stderr=subprocess.STDOUT, start_new_session=True, env=os.environ.copy())


def _end(proc: subprocess.Popen) -> None:
    """End ``proc`` and its session (this test's own processes only)."""
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass
    try:
        proc.wait(timeout=30)
    except subprocess.TimeoutExpired:  # pragma: no cover
        pass


def _ppid(pid: int) -> int:
    return int(Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[1])


def _rows(path: Path) -> dict:
    con = sqlite3.connect(path)
    try:
        tasks = {(c, t): (w, f) for c, t, w, f in con.execute(
            "SELECT config, target, worker, finished_at FROM tasks WHERE state = 'done'")}
        starts = dict(((c, t), n) for c, t, n in con.execute("SELECT config, target, COUNT(*) FROM starts GROUP BY 1, 2"))
        traj = con.execute("SELECT COUNT(*) FROM trajectories").fetchone()[0]
        full = con.execute("SELECT * FROM tasks ORDER BY config, target").fetchall()
    finally:
        con.close()
    return {"tasks": tasks, "starts": starts, "trajectories": traj, "full": full}


@pytest.fixture()
def cluster(tmp_path):
    """(scheduler address, {nanny pid: Popen}, {worker address: worker pid}) of a scheduler and two workers started
    from Dask's command line."""
    from distributed import Client

    file = tmp_path / "scheduler.json"
    procs = [_start(_cli("dask") + ["scheduler", "--host", "127.0.0.1", "--port", "0", "--dashboard-address", ":0",
                                     "--scheduler-file", str(file)], tmp_path / "scheduler.log")]
    try:
        deadline = time.monotonic() + 180
        while not file.exists() and time.monotonic() < deadline:
            assert procs[0].poll() is None, (tmp_path / "scheduler.log").read_text()
            time.sleep(0.5)
        address = json.loads(file.read_text())["address"]
        for name in ("w1", "w2"):
            procs.append(_start(_cli("dask") + ["worker", address, "--nworkers", "1", "--nthreads", "1", "--name", name,
                                                "--dashboard-address", ":0", "--death-timeout", "60"],
                                tmp_path / f"{name}.log"))
        with Client(address, timeout=120) as client:
            client.wait_for_workers(2, timeout=300)
            pids = client.run(os.getpid)  # while idle: a busy worker's event loop may wait for its solve
        yield address, {p.pid: p for p in procs[1:]}, pids
    finally:
        for p in reversed(procs):
            _end(p)


@pytest.mark.timeout(1800)
def test_a_killed_worker_and_its_nanny_lose_nothing_and_a_resume_adds_nothing(cluster, tmp_path):
    from distributed import Client

    address, nannies, pids = cluster
    store = tmp_path / "tiny.sqlite"
    run = _cli("tailmorph") + ["campaign", "run", "tiny", "--store", str(store), "--scheduler", address, "--no-progress"]
    proc = subprocess.Popen(run, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        wait_for(store, 1, timeout=600)
        with Client(address, timeout=60) as client:
            victim = None
            deadline = time.monotonic() + 120
            while victim is None and time.monotonic() < deadline:  # a worker with a task in flight
                victim = next((w for w, keys in client.processing().items() if keys and w in pids), None)
                time.sleep(0.05)
            assert victim is not None, "no task in flight after the first result: the kill could not land mid-run"
            worker_pid = pids[victim]
            nanny_pid = _ppid(worker_pid)
            assert nanny_pid in nannies, f"worker {worker_pid}'s parent {nanny_pid} is not a `dask worker` we started"
            survivor_pid = next(pid for w, pid in pids.items() if w != victim)
            killed_at = time.time()
            os.kill(worker_pid, signal.SIGKILL)  # the worker, mid-task
            time.sleep(1.0)
            os.killpg(nanny_pid, signal.SIGKILL)  # then its nanny, with any worker it restarted
            nannies[nanny_pid].wait(timeout=30)
        out, err = proc.communicate(timeout=900)
    finally:
        _end(proc)
    assert proc.returncode == 0, f"campaign run exited {proc.returncode}\n{out}\n{err}"
    assert "0 pending" in out and "dask engine" in out, out
    rows = _rows(store)
    assert sorted(rows["tasks"]) == sorted((t.config, t.target) for t in TINY.tasks())  # every task stored
    assert set(rows["starts"].values()) == {len(TINY.starts)} and rows["trajectories"] == TINY.n_tasks  # exactly once
    # what was still to do when the worker died was done by the other one
    import pandas as pd

    late = [w for w, finished in rows["tasks"].values() if pd.Timestamp(finished).timestamp() > killed_at + 1.0]
    assert late and all(w.endswith(f":{survivor_pid}") for w in late), (late, survivor_pid)

    resume = subprocess.run(run, capture_output=True, text=True, timeout=600)
    assert resume.returncode == 0, resume.stderr
    assert f"{TINY.n_tasks} already stored, 0 run now" in resume.stdout, resume.stdout
    assert _rows(store)["full"] == rows["full"]  # a resume stores nothing new and changes nothing


def test_the_readme_slurm_recipe_builds_its_job_script_without_a_scheduler():
    jq = pytest.importorskip("dask_jobqueue", reason="dask-jobqueue is not installed: pip install 'tailmorph[cluster]'")
    # The README's recipe (Campaigns, "On a batch cluster"): one single-threaded worker per job.
    job = jq.slurm.SLURMJob(scheduler="tcp://10.0.0.1:8786", name="tailmorph", cores=1, processes=1, memory="8GB",
                            walltime="12:00:00", job_script_prologue=["source ~/tailmorph-env/bin/activate",
                                                                       "export TAILMORPH_BLAS_THREADS=1"],
                            python="python")
    script = job.job_script()
    assert script.startswith("#!/usr/bin/env bash") and "#SBATCH -t 12:00:00" in script and "#SBATCH --mem=" in script
    assert "#SBATCH --cpus-per-task=1" in script and "source ~/tailmorph-env/bin/activate" in script
    worker_line = script.strip().splitlines()[-1]
    assert "distributed.cli.dask_worker tcp://10.0.0.1:8786" in worker_line and "--nthreads 1" in worker_line
    assert "--nanny" in worker_line
