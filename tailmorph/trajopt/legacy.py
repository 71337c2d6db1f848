"""Settings tables written by older tailmorph: what was added, moved and renamed since, and how to read them.

A *stored* table (a results store's spec or problem, a solve JSON) must keep describing what
it ran: a solver setting added since it was written reads as the value stores used before it
existed (:data:`ADDED_SETTINGS`), keys that moved out of the solver are split off
(:func:`split_legacy`), and renamed keys are read under their new name (:data:`RENAMED_SETTINGS`).
"""

from __future__ import annotations

import warnings

from .blas import BLAS_THREADS_ENV

#: Solver settings renamed since stores began to be written: old flat name → today's.
RENAMED_SETTINGS = {"max_cpu_time": "max_wall_time"}


def renamed(table: dict) -> dict:
    """``table`` (flat, or one group of the nested shape) with old setting names read as today's."""
    out = {}
    for k, v in table.items():
        new = RENAMED_SETTINGS.get(k, k)
        if new in out and new != k:
            raise ValueError(f"solver: {k!r} is the old name of {new!r}; give only {new!r}")
        out[new] = v
    return out


#: Settings added after stores began to be written, by flat name, with the value every store written
#: before them used. A *stored* table (``from_dict(..., stored=True)``) that lacks one is read with
#: this value, not with today's default, so an old store keeps describing what it ran.
ADDED_SETTINGS = {"dynamics": "implicit", "validation_mode": "open_loop", "barrier_start": "standard",
                  "collision_constraints": "all"}
#: Keys of old flat solver tables that are no longer solver options (see :func:`split_legacy`).
MOVED_KEYS = ("torque_regularisation", "blas_threads")


def split_legacy(table: dict) -> tuple[dict, float | None]:
    """A flat solver table without the keys that moved out, and its ``torque_regularisation`` (None if absent).

    Stores and ``[solver]`` tables written before the split hold ``torque_regularisation``
    (now ``Problem.torque_regularisation``: the caller puts it there) and ``blas_threads``
    (now a worker setting: dropped, with a warning when it is not the default 1).
    """
    table = renamed(dict(table))
    threads = table.pop("blas_threads", 1)
    if threads != 1:
        warnings.warn(f"solver.blas_threads = {threads!r} is ignored: the BLAS thread count is a worker setting now "
                      f"(--blas-threads, or the {BLAS_THREADS_ENV} environment variable)", stacklevel=2)
    return table, table.pop("torque_regularisation", None)


