"""The Ctrl-C latch of campaign runs: a SIGINT sets a flag, the runner acts on it at its next poll.

Real signals sent to this process (os.kill). A pytest-xdist worker ignores SIGINT, so each test
installs Python's own handler for its duration, as an interactive shell leaves it.
"""

from __future__ import annotations

import os
import signal

import pytest

from tailmorph.campaign.interrupt import SigintLatch, sigint_ignored


@pytest.fixture
def python_sigint():
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


def test_a_sigint_under_the_latch_only_sets_the_flag_and_check_raises(python_sigint):
    with SigintLatch() as latch:
        latch.check()  # nothing yet
        os.kill(os.getpid(), signal.SIGINT)  # the handler runs at the next bytecode: no KeyboardInterrupt here
        assert latch.fired
        with pytest.raises(KeyboardInterrupt):
            latch.check()
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # restored
    with pytest.raises(KeyboardInterrupt):  # outside the latch Python's default is back
        os.kill(os.getpid(), signal.SIGINT)
        for _ in range(1000):
            pass


def test_a_sigint_inside_a_finaliser_is_not_lost(python_sigint):
    """Without the latch a KeyboardInterrupt raised in a finaliser is printed as 'Exception ignored' and lost."""

    class Finalised:
        def __del__(self):
            os.kill(os.getpid(), signal.SIGINT)

    with SigintLatch() as latch:
        Finalised()  # collected at once; the signal arrives inside __del__
        with pytest.raises(KeyboardInterrupt):
            latch.check()


def test_a_process_that_ignores_sigint_keeps_ignoring_it():
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        with SigintLatch() as latch:
            assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
            os.kill(os.getpid(), signal.SIGINT)
            latch.check()  # ignored: no flag, no raise
            assert not latch.fired
    finally:
        signal.signal(signal.SIGINT, previous)


def test_ignored_block_sets_sig_ign_and_restores_the_latch(python_sigint):
    with SigintLatch() as latch:
        with sigint_ignored():
            assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
            os.kill(os.getpid(), signal.SIGINT)  # lost, by design (milliseconds, while a forkserver starts)
        assert not latch.fired
        os.kill(os.getpid(), signal.SIGINT)
        assert latch.fired


from test_predict_interrupt import SPEC  # 2 configurations × 6 targets at dt 0.05 s: seconds per task


def _ignores_sigint(pid: int) -> bool:
    """Whether process ``pid`` ignores SIGINT (Linux: the SigIgn mask of /proc/PID/status)."""
    for line in open(f"/proc/{pid}/status"):
        if line.startswith("SigIgn:"):
            return bool(int(line.split()[1], 16) & (1 << (signal.SIGINT - 1)))
    raise AssertionError(f"no SigIgn in /proc/{pid}/status")


@pytest.mark.slow
@pytest.mark.skipif(not os.path.exists("/proc/self/status"), reason="reads signal masks from /proc (Linux)")
def test_a_ctrl_c_in_a_local_run_stops_it_terminates_its_workers_and_restores_the_handler(python_sigint, tmp_path):
    import threading
    import time

    import psutil
    from multiprocessing import forkserver

    from tailmorph.campaign import run_campaign
    from tailmorph.campaign.store import wait_for

    spec = tmp_path / "ctrlc.toml"
    spec.write_text(SPEC)
    store = tmp_path / "s.sqlite"
    seen = {}

    def ctrl_c():
        wait_for(store, 1, timeout=300)
        server = psutil.Process(forkserver._forkserver._forkserver_pid)
        seen["workers"] = [p.pid for p in server.children()]
        seen["ignored"] = [_ignores_sigint(server.pid), *(_ignores_sigint(pid) for pid in seen["workers"])]
        os.kill(os.getpid(), signal.SIGINT)  # what a terminal's Ctrl-C sends the client

    threading.Thread(target=ctrl_c, daemon=True).start()
    summary = run_campaign(spec, store, workers=1, progress=False)
    assert summary.interrupted and 1 <= summary.ran < 12 and summary.pending == 12 - summary.ran
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # the latch is gone
    assert seen["workers"] and all(seen["ignored"])  # the server and its worker ignore Ctrl-C: the client decides
    deadline = time.monotonic() + 10
    while any(psutil.pid_exists(p) and psutil.Process(p).status() != psutil.STATUS_ZOMBIE for p in seen["workers"]):
        assert time.monotonic() < deadline, "the worker outlived the interrupted run"
        time.sleep(0.1)
