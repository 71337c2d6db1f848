"""The worker's BLAS thread count: a worker setting (``$TAILMORPH_BLAS_THREADS``), outside every spec hash.

It changes no result, so it is neither a solver option nor part of a spec; ``--blas-threads``
and the campaign runner's ``blas_threads`` set it in the process that solves.
"""

from __future__ import annotations

import os

from .errors import _integer

#: Environment variable of the worker's BLAS thread count (:func:`worker_blas_threads`).
BLAS_THREADS_ENV = "TAILMORPH_BLAS_THREADS"


def worker_blas_threads() -> int:
    """Threads of the OpenBLAS that CasADi's MUMPS links against: ``$TAILMORPH_BLAS_THREADS``, default 1.

    A worker setting, not a solver option: it changes no result, so it is in no spec hash.
    The KKT blocks are small, so extra threads only spin against the other worker on a
    2-core machine (measured 25–40 % slower with 2). ``--blas-threads`` and the campaign
    runner's ``blas_threads`` set the variable in the process that solves.
    """
    text = os.environ.get(BLAS_THREADS_ENV, "1")
    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 1:
        raise ValueError(f"{BLAS_THREADS_ENV} must be an integer >= 1, got {text!r}")
    return n


def check_blas_threads(n: int | None) -> int | None:
    """``n`` if it is a valid BLAS thread count (an integer >= 1) or None; :class:`SettingError` naming
    ``blas_threads`` otherwise. The one check: the runner, both CLIs and the worker use it."""
    if n is not None:
        _integer("blas_threads", n)
    return n


def set_worker_blas_threads(n: int | None) -> None:
    """Make ``n`` threads this process's :func:`worker_blas_threads` (None: leave it)."""
    if check_blas_threads(n) is None:
        return
    os.environ[BLAS_THREADS_ENV] = str(int(n))


def set_blas_threads(n_threads: int) -> bool:
    """Set the thread count of the OpenBLAS that CasADi's IPOPT/MUMPS loaded (process-wide).

    Returns False when that library is not loaded (nothing to do).
    """
    import ctypes

    try:
        with open("/proc/self/maps") as fh:
            paths = {line.split().pop() for line in fh if "libcasadi-tp-openblas" in line}  # the mapped file
    except OSError:
        return False
    for path in paths:
        try:
            ctypes.CDLL(path).openblas_set_num_threads(int(n_threads))
        except (OSError, AttributeError):
            return False
    return bool(paths)
