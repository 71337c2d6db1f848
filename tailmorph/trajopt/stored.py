"""How the values of a solved task are stored: numbers with nulls, the grid arrays as npz, a start's row.

Shared by :class:`~tailmorph.trajopt.record.SolutionRecord` and the typed parts it holds
(:class:`~tailmorph.trajopt.metrics.Metrics`, :class:`~tailmorph.trajopt.validation.Validation`),
whose ``from_dict`` read what a store or a solve JSON holds: a missing or null number reads as NaN
(:func:`float_or_nan`), and NaN is written as null where a column or key is nullable
(:func:`finite_or_none`).
"""

from __future__ import annotations

import io
from dataclasses import dataclass
from typing import Mapping

import numpy as np

#: Grid arrays of a record, all on the 2N+1 collocation points (``target``: roll, pitch, yaw).
GRID_ARRAYS = ("t", "q", "v", "a", "u", "target")


def encode_arrays(arrays: dict) -> bytes:
    """``np.savez_compressed`` of ``arrays`` (no pickles; None values left out) → bytes."""
    buf = io.BytesIO()
    np.savez_compressed(buf, **{k: np.asarray(v) for k, v in arrays.items() if v is not None})
    return buf.getvalue()


def decode_arrays(blob: bytes) -> dict:
    """Inverse of :func:`encode_arrays`."""
    with np.load(io.BytesIO(blob), allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


def finite_or_none(x) -> float | None:
    """``x`` as a float, or None when it is missing, not a number, NaN or infinite (a JSON/SQL null)."""
    try:
        x = float(x)
    except (TypeError, ValueError):
        return None
    return x if np.isfinite(x) else None


def float_or_nan(x) -> float:
    """A stored number, or NaN for a missing / null one."""
    return float("nan") if x is None else float(x)


def frozen_array(x) -> np.ndarray | None:
    """A read-only float copy of ``x`` (None stays None)."""
    if x is None:
        return None
    a = np.array(x, dtype=float)
    a.setflags(write=False)
    return a


@dataclass(frozen=True)
class StartRecord:
    """One start of the multi-start: ``kind``, IPOPT ``status``, ``success``, ``cost`` (rad²·s), ``iterations``, ``seconds``."""

    kind: str
    status: str
    success: bool
    cost: float
    iterations: int
    seconds: float
    seconds_function_evals: float = float("nan")

    def to_dict(self) -> dict:
        return dict(self.__dict__)

    @classmethod
    def from_dict(cls, d: Mapping) -> "StartRecord":
        """Inverse of :meth:`to_dict`; a stored NULL reads as NaN (numbers) or -1 (iterations)."""
        return cls(str(d["kind"]), str(d.get("status")), bool(d.get("success")), float_or_nan(d.get("cost")),
                   -1 if d.get("iterations") is None else int(d["iterations"]), float_or_nan(d.get("seconds")),
                   float_or_nan(d.get("seconds_function_evals")))
