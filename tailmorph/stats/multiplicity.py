"""Multiplicity adjustment of p-values, shared by the pairwise and paired tables."""

from __future__ import annotations

import numpy as np
from statsmodels.stats.multitest import multipletests

__all__ = ["adjust_pvalues"]


def adjust_pvalues(p: np.ndarray, method: str, alpha: float) -> np.ndarray:
    """Multiplicity-adjusted p-values over the finite entries of ``p``.

    ``method`` is ``"none"`` (or None: ``p`` unchanged) or any ``method`` of
    :func:`statsmodels.stats.multitest.multipletests`; NaN entries stay NaN and
    are left out of the family.
    """
    out = p.astype(float).copy()
    if method in (None, "none"):
        return out
    fin = np.isfinite(out)
    if fin.any():
        out[fin] = multipletests(out[fin], alpha=alpha, method=method)[1]
    return out
