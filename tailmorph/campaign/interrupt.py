"""Ctrl-C in a command that runs campaigns (``predict``, ``report``, ``demo``, ``sensitivity``): the contract of ``campaign run``.

Return code :data:`EXIT_INTERRUPTED` (130, what a shell reports for SIGINT), one plain
message that names the store, says how much of the campaign it holds and that the same
command resumes, and nothing written from a partial campaign (the runner keeps every
stored result: :func:`~tailmorph.campaign.runner.run_campaign` returns with
``interrupted=True``).
"""

from __future__ import annotations

import contextlib
import signal
import sqlite3
import threading
from pathlib import Path

#: Exit code of an interrupted command (128 + SIGINT), as ``tailmorph campaign run``.
EXIT_INTERRUPTED = 130


class CampaignInterrupted(KeyboardInterrupt):
    """Ctrl-C stopped a campaign: ``done`` of its ``total`` tasks are in ``store`` (None: not known)."""

    def __init__(self, store: str | Path, done: int | None = None, total: int | None = None) -> None:
        super().__init__(f"interrupted: {done} of {total} tasks stored in {store}")
        self.store, self.done, self.total = Path(store), done, total


def stored_keys(store: str | Path) -> set[tuple[str, int]] | None:
    """(config, target) of every result in ``store``: empty without a store, None when it cannot be read
    (not a store: the run itself refuses it with a plain error)."""
    from .store import Store, StoreError

    if not Path(store).exists():
        return set()
    try:
        with Store.open(store) as st:
            return set(st.outcomes())
    except (StoreError, sqlite3.Error, OSError):
        return None


def stored_of(store: str | Path, spec) -> tuple[int | None, int]:
    """(tasks of ``spec`` stored in ``store``, tasks of ``spec``); None stored when the store cannot be read."""
    keys = stored_keys(store)
    if keys is None:
        return None, spec.n_tasks
    return sum((t.config, t.target) in keys for t in spec.tasks()), spec.n_tasks


def interrupted_message(store: str | Path, done: int | None, total: int | None, unwritten: str) -> str:
    """The message of an interrupted command; ``unwritten`` says what it did not write (``"No prediction.json …"``)."""
    if done == 0 and not Path(store).exists():
        return f"interrupted (Ctrl-C) before any solve was stored; nothing was written. {unwritten}".strip()
    held = f"{done} of {total} tasks" if done is not None else "every task finished so far"
    return (f"interrupted (Ctrl-C): {held} are stored in {store}, and nothing stored is lost. "
            f"Run the same command again to resume: stored tasks are skipped. {unwritten}").strip()


class SigintLatch:
    """Ctrl-C inside a campaign run, caught where it is safe to act on it.

    Python raises :class:`KeyboardInterrupt` wherever the main thread happens to be
    when SIGINT arrives: inside an import, a finaliser or a weakref callback (where it
    is printed as "Exception ignored …" and lost), or while the pool's forkserver is
    being started (which kills it). While the latch is active (``with SigintLatch() as
    latch:``) SIGINT only sets :attr:`fired`; the runner's wait loops call
    :meth:`check` every :data:`POLL_SECONDS` and raise there. A process that ignores
    SIGINT (started in the background, ``nohup``) keeps ignoring it, and off the main
    thread (where no handler can be installed), or where the handler in place was
    installed from C (``signal.getsignal`` gives None), the latch does nothing. A second
    Ctrl-C while the first waits for a poll is a hard stop: the previous handler is put
    back and :class:`KeyboardInterrupt` raised at once (for a run stuck in a blocking
    call: a cluster's connect timeout, a busy SQLite store).
    """

    #: Seconds between two looks at the latch in the runner's wait loops.
    POLL_SECONDS = 0.25

    def __init__(self) -> None:
        self.fired = False
        self._previous = None
        self._installed = False

    def _handler(self, signum, frame) -> None:
        if self.fired:  # the second Ctrl-C: stop now
            self._restore()
            raise KeyboardInterrupt
        self.fired = True

    def __enter__(self) -> "SigintLatch":
        if threading.current_thread() is threading.main_thread():
            current = signal.getsignal(signal.SIGINT)
            if current is not None and current is not signal.SIG_IGN:
                self._previous = signal.signal(signal.SIGINT, self._handler)
                self._installed = True
        return self

    def _restore(self) -> None:
        if self._installed:
            signal.signal(signal.SIGINT, self._previous)
            self._installed = False

    def __exit__(self, *exc) -> None:
        self._restore()

    def check(self) -> None:
        """Raise :class:`KeyboardInterrupt` if a Ctrl-C arrived since the latch was set."""
        if self.fired:
            raise KeyboardInterrupt


@contextlib.contextmanager
def sigint_ignored():
    """Context in which SIGINT is ignored (SIG_IGN), for starting processes that must not die of a Ctrl-C.

    SIG_IGN, unlike a Python handler, is inherited through ``exec``: a forkserver started inside
    this block (and every worker it forks) ignores Ctrl-C; the client alone acts on it and
    terminates them. A Ctrl-C during the block (milliseconds) is lost. Off the main thread it does nothing.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
