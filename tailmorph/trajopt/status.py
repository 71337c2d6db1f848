"""The status words of a solved task: one home, read by the solve, the record, the store's loaders and the statistics.

A task's ``status`` is IPOPT's return status of the answer (or of the lowest-cost failed
start), or one of tailmorph's own words:

* :data:`VALIDATION_FAILED` — a start converged but its trajectory failed validation
  (:mod:`tailmorph.trajopt.validation`); not a result;
* ``"Error: …"`` (:data:`ERROR_PREFIX`) — an exception, e.g. in the campaign worker
  (:func:`error_status`) or in one start's evaluation;
* :data:`PENDING` — a campaign task whose result has not arrived (only in
  ``load(store, include_pending=True)``).

A task is a *success* when its answer converged (:func:`converged`) **and** passed validation.
"""

from __future__ import annotations

#: IPOPT statuses of a converged start.
CONVERGED = ("Solve_Succeeded",)
#: IPOPT statuses also accepted with ``AcceptanceOptions.accept_acceptable``.
ACCEPTABLE = ("Solved_To_Acceptable_Level",)
#: Status of a converged start whose trajectory fails validation (``AcceptanceOptions.validation_tol``).
VALIDATION_FAILED = "Validation_Failed"
#: Start of the status of an exception.
ERROR_PREFIX = "Error: "
#: Status of a task without a result yet (the loaders' ``include_pending=True`` rows).
PENDING = "pending"


def converged(status: str, accept_acceptable: bool = False) -> bool:
    """Whether IPOPT's ``status`` is a converged one (``Solved_To_Acceptable_Level`` too when ``accept_acceptable``)."""
    return status in CONVERGED or (accept_acceptable and status in ACCEPTABLE)


def error_status(exc: BaseException) -> str:
    """``"Error: <Type>: <last line of the message>"`` (CasADi puts the cause on the last line), at most 300 characters."""
    lines = [l.strip() for l in str(exc).splitlines() if l.strip()]
    return f"{ERROR_PREFIX}{type(exc).__name__}: {lines[-1] if lines else ''}"[:300]

