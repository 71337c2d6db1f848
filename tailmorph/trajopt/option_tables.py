"""Solver tables in, options out: the one place a ``[solver]`` table (user TOML, CLI flags, a stored spec) is parsed."""

from __future__ import annotations

from .ipopt_check import check_ipopt_extra
from .legacy import RENAMED_SETTINGS, split_legacy
from .options import FIELD_NAMES, FLAT_NAMES, GROUPS, SolverOptions


def solver_from_table(table: dict, stored: bool = False, overrides: dict | None = None) -> tuple[SolverOptions, float | None]:
    """A solver table as options, and the ``torque_regularisation`` it held (None if none).

    The table is flat (:data:`FLAT_NAMES`; raw IPOPT options under ``extra``) or nested
    (:meth:`SolverOptions.to_dict`). The one place solver settings are parsed — a campaign
    spec's TOML ``[solver]`` table, a stored spec's ``solver``, the CLI's ``--settings-file``
    and flags. A table written before the split may hold the problem's regulariser
    (returned, for the caller to put on the problem) and ``blas_threads`` (a worker setting
    now: dropped). ``stored``: a store's table (:meth:`SolverOptions.from_dict`); any other
    is user input, whose raw IPOPT options are checked (:func:`check_ipopt_extra`).
    ``overrides``: flat settings over the table (CLI flags); a flat table and its overrides
    are checked together, so an override may mend what the table alone gets wrong.
    """
    rest, reg = split_legacy(table)
    overrides = overrides or {}
    if any(isinstance(rest.get(g), dict) for g in GROUPS):  # nested: read in its own shape, then the overrides
        options = SolverOptions.from_dict(rest, stored=stored).with_(**overrides)
    else:
        options = SolverOptions.from_dict({**rest, **overrides}, stored=stored)
    if not stored:
        check_ipopt_extra(options.ipopt.extra)
    return options, reg


def solver_over_base(base: SolverOptions, read: SolverOptions, table: dict, overrides: dict) -> SolverOptions:
    """``base`` with the solver settings a user table and its overrides *gave* (as ``read`` parsed them): a
    command's own solver defaults (``predict --per-vertebra``'s wall time) survive a file or flags that do not
    name them (flat or nested tables alike)."""
    if base == SolverOptions():
        return read
    nested = {FIELD_NAMES.get((g, RENAMED_SETTINGS.get(k, k))) for g in GROUPS if isinstance(table.get(g), dict) for k in table[g]}
    flat = {RENAMED_SETTINGS.get(k, k) for k in (*table, *overrides) if k not in GROUPS}
    given = (nested | flat) & set(FLAT_NAMES)
    return base.with_(**{k: getattr(getattr(read, FLAT_NAMES[k][0]), FLAT_NAMES[k][1]) for k in given})
