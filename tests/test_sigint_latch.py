"""The Ctrl-C latch of campaign runs: a SIGINT sets a flag, the runner acts on it at its next poll.

Real signals sent to this process (os.kill). A pytest-xdist worker ignores SIGINT, so each test
installs Python's own handler for its duration, as an interactive shell leaves it.
"""

from __future__ import annotations

import os
import signal

import pytest

from tailmorph.campaign.interrupt import SigintLatch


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
        with SigintLatch.ignored():
            assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
            os.kill(os.getpid(), signal.SIGINT)  # lost, by design (milliseconds, while a forkserver starts)
        assert not latch.fired
        os.kill(os.getpid(), signal.SIGINT)
        assert latch.fired
