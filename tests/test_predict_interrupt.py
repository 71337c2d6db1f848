"""Ctrl-C in ``predict`` and ``report``: the contract of ``campaign run``.

Return code 130, one plain message naming the store and saying that the same command
resumes, nothing stored lost, nothing written from a partial run; then the same command
completes from where it stopped. Real processes, real solves (dt 0.05 s, 2 targets, zero
start), SIGINT sent to the command's process group as a terminal's Ctrl-C does.
"""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tailmorph.campaign import load
from tailmorph.campaign.store import Store, StoreError, wait_for

REPO = Path(__file__).resolve().parents[1]
SYNTHETIC = REPO / "data" / "specimens" / "synthetic_example_specimens.xlsx"
CMD = [sys.executable, "-m", "tailmorph"]


def _wait_created(store: Path, timeout: float = 120.0) -> None:
    """Until ``store`` exists with its tasks (the campaign has started, nothing solved yet)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            with Store.open(store) as st:
                if st.counts()["total"]:
                    return
        except (StoreError, sqlite3.Error):  # not there yet, or being created
            pass
        time.sleep(0.05)
    raise TimeoutError(f"{store} not created in {timeout} s")


#: Targets of the interrupted predict run (2 configurations each): enough tasks that a loaded machine cannot finish
#: them all between the first stored result and the signal.
TARGETS = 6


def _ctrl_c(args: list[str], when) -> tuple[int, str, str]:
    """Run ``tailmorph args``, call ``when()`` (it waits for the moment), send SIGINT to its process group."""
    # SIGINT as a terminal's shell leaves it (a suite started in the background, or a pytest-xdist worker, ignores
    # SIGINT, and an ignored signal is inherited: the command would never see the Ctrl-C)
    proc = subprocess.Popen(CMD + args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        when()
        os.killpg(proc.pid, signal.SIGINT)  # what a terminal's Ctrl-C does: the client and its workers
        out, err = proc.communicate(timeout=600)
    finally:
        try:
            os.killpg(proc.pid, signal.SIGKILL)  # safety net: this test's own session only
        except (ProcessLookupError, PermissionError):
            pass
    return proc.returncode, out, err


def _rows(store: Path) -> dict:
    """(config, target) → (status, cost) of every stored result."""
    df = load(store)
    return {(r.config, int(r.target)): (r.status, float(r.cost)) for r in df.itertuples()}


def _flat(text: str) -> str:
    return " ".join(text.split())


@pytest.mark.slow  # minutes of end-to-end runs: scheduled first (tests/conftest.py)
def test_predict_ctrl_c_with_none_then_some_done_and_the_same_command_resumes(tmp_path):
    out = tmp_path / "pred"
    store = out / "predict.sqlite"
    args = ["predict", str(SYNTHETIC), "--specimen", "SYN-001", "--links", "2", "--targets", str(TARGETS), "--dt", "0.05",
            "--validation-tol", "1", "--momentum-tol", "1", "-o", str(out), "--workers", "1", "--no-report"]

    # 1. Ctrl-C before any task is stored (it used to blame the body plan).
    rc, stdout, err = _ctrl_c(args, lambda: _wait_created(store))
    msg = _flat(err)
    assert rc == 130, err
    assert "Traceback" not in err and "body plan" not in err
    assert f"0 of {2 * TARGETS} tasks are stored in {store}" in msg and "Run the same command again to resume" in msg
    assert not (out / "prediction.json").exists() and not list(out.glob("*.urdf"))

    # 2. Ctrl-C once a task is stored (it used to end in an AttributeError traceback).
    rc, stdout, err = _ctrl_c(args, lambda: wait_for(store, 1, timeout=240))
    msg = _flat(err)
    assert rc == 130, err
    assert "Traceback" not in err
    before = _rows(store)
    assert 1 <= len(before) < 2 * TARGETS, "the interrupt should land part way"
    assert f"{len(before)} of {2 * TARGETS} tasks are stored in {store}" in msg and "nothing stored is lost" in msg
    assert "Run the same command again to resume" in msg and "No prediction.json or report was written" in msg
    assert not (out / "prediction.json").exists() and not list(out.glob("*.urdf")) and not list(out.glob(".*.part"))
    assert all(status == "Solve_Succeeded" for status, _ in before.values()), before  # no solve stored as cut short

    # 3. The same command: it skips what is stored and completes.
    done = subprocess.run(CMD + args, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert f"({len(before)} already stored, skipped)" in done.stdout
    after = _rows(store)
    assert len(after) == 2 * TARGETS
    for key, row in before.items():
        assert after[key] == row  # the results stored before the interrupt are untouched
    assert (out / "prediction.json").exists()


SPEC = """name = "ctrlc"
starts = "zero"
[grid]
dt = 0.05
[configurations]
uniform = [1, 2]
[targets]
ids = [0, 1, 2, 3, 4, 5]
[solver]
validation_tol = 1.0
momentum_tol = 1.0
"""


@pytest.mark.slow
def test_report_ctrl_c_writes_no_report_and_the_campaign_resumes(tmp_path):
    spec = tmp_path / "ctrlc.toml"
    spec.write_text(SPEC)
    store, out = tmp_path / "r.sqlite", tmp_path / "reports"
    rc, stdout, err = _ctrl_c(["report", "--preset", str(spec), "--store", str(store), "--out", str(out), "--workers", "1"],
                              lambda: wait_for(store, 1, timeout=240))
    msg = _flat(err)
    assert rc == 130, err
    assert "Traceback" not in err
    before = _rows(store)
    assert 1 <= len(before) < 12
    assert f"{len(before)} of 12 tasks are stored in {store}" in msg and "Run the same command again to resume" in msg
    assert "No report was written" in msg
    assert not (out / "index.html").exists() and not list(out.glob("*.html")) and not list(out.glob("*.ipynb"))
    # The campaign the report runs first resumes from where it stopped (the notebooks are the reports' tests' job).
    done = subprocess.run(CMD + ["campaign", "run", str(spec), "--store", str(store), "--workers", "1", "--no-progress"],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert f"{len(before)} already stored, {12 - len(before)} run now" in done.stdout and "0 pending" in done.stdout
    after = _rows(store)
    assert len(after) == 12 and all(after[k] == v for k, v in before.items())


@pytest.mark.parametrize("stored, total, expect", [(0, 4, "0 of 4 tasks are stored in"), (None, 4, "every task finished so far")])
def test_interrupt_message_names_the_store_and_the_resume(tmp_path, stored, total, expect):
    from tailmorph.campaign.interrupt import interrupted_message

    store = tmp_path / "s.sqlite"
    store.touch()
    msg = interrupted_message(store, stored, total, "No report was written.")
    assert expect in msg and str(store) in msg and "Run the same command again to resume" in msg
    assert msg.endswith("No report was written.")


@pytest.mark.slow
def test_demo_ctrl_c_during_its_prediction(tmp_path):
    out = tmp_path / "demo"
    store = out / "predict" / "predict.sqlite"
    rc, stdout, err = _ctrl_c(["demo", "--out", str(out), "--workers", "1"], lambda: _wait_created(store))
    msg = _flat(err)
    assert rc == 130, err
    assert "Traceback" not in err and f"tasks are stored in {store}" in msg and "Run the same command again to resume" in msg
    assert not (out / "predict" / "prediction.json").exists() and not (out / "index.html").exists()
