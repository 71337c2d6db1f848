"""Confidence intervals of the findings: Wilson for fractions, the bootstrap where no closed form exists.

One home for the level, the bootstrap's seed and resample count, and the words
that name each method in a table (``ci_method``), so every interval the
findings print says how it was made:

* :data:`T_CLOSED_FORM` — the t interval of a mean paired difference,
  mean ± t₀.₉₇₅(m − 1) · sd / √m (:func:`tailmorph.stats.ttest.paired_t`);
* :data:`WILSON` — the Wilson score interval of a fraction
  (:func:`wilson_interval`; it accepts the fractional counts of tied lengths);
* :func:`bootstrap_method` — a BCa bootstrap over targets with a fixed seed
  (:func:`bootstrap_interval`), for statistics without a closed-form interval
  (a ratio of means, Cohen's d_z, a rank-biserial correlation, η²).
"""

from __future__ import annotations

import warnings

import numpy as np
from scipy import stats as sps
from statsmodels.stats.proportion import proportion_confint

__all__ = ["CI_LEVEL", "BOOTSTRAP_SEED", "BOOTSTRAP_RESAMPLES", "T_CLOSED_FORM", "WILSON", "bootstrap_method",
           "wilson_interval", "bootstrap_interval"]

#: Level of every confidence interval of the findings.
CI_LEVEL = 0.95
#: Seed of the bootstrap's generator (``numpy.random.default_rng``): the same table on every run.
BOOTSTRAP_SEED = 0
#: Bootstrap resamples (scipy's default).
BOOTSTRAP_RESAMPLES = 9999
#: ``ci_method`` of the t interval of a mean paired difference.
T_CLOSED_FORM = "t (closed form)"
#: ``ci_method`` of a fraction's interval.
WILSON = "Wilson score"


def bootstrap_method(n_resamples: int = BOOTSTRAP_RESAMPLES, seed: int = BOOTSTRAP_SEED) -> str:
    """``ci_method`` of :func:`bootstrap_interval`: ``"bootstrap BCa (9999 resamples of targets, seed 0)"``."""
    return f"bootstrap BCa ({n_resamples} resamples of targets, seed {seed})"


def wilson_interval(count: float, n: int, level: float = CI_LEVEL) -> tuple[float, float]:
    """Wilson score interval of the fraction ``count / n`` (statsmodels ``proportion_confint(method="wilson")``).

    ``count`` may be fractional (a target whose shortest length is tied between k
    positions counts 1/k for each). ``n = 0`` gives NaN.
    """
    if n <= 0:
        return np.nan, np.nan
    low, high = proportion_confint(count, n, alpha=1 - level, method="wilson")
    return float(low), float(high)


def bootstrap_interval(statistic, *samples, level: float = CI_LEVEL, n_resamples: int = BOOTSTRAP_RESAMPLES,
                       seed: int = BOOTSTRAP_SEED) -> tuple[float, float]:
    """BCa bootstrap interval of ``statistic`` over paired samples (targets resampled together).

    Parameters
    ----------
    statistic : callable
        ``statistic(*samples, axis=-1)``, vectorised: each sample arrives with the
        resamples on leading axes and the targets on the last one.
    *samples : array_like
        One value per target each, the same length, element i of every sample
        belonging to target i (:func:`scipy.stats.bootstrap` with ``paired=True``).
    level, n_resamples, seed
        Confidence level, resamples, and the seed of ``numpy.random.default_rng``.

    Returns
    -------
    (low, high)
        Both equal the one value of a statistic that is the same on every resample
        (e.g. a rank-biserial correlation of −1 when every difference is negative;
        BCa is undefined there, the bootstrap distribution is a point mass); NaN
        with fewer than three targets or when the bootstrap fails otherwise.
    """
    samples = [np.asarray(s) for s in samples]
    if len({s.shape for s in samples}) != 1:
        raise ValueError(f"bootstrap_interval needs paired samples of one length, got {[s.shape for s in samples]}")
    if samples[0].size < 3:
        return np.nan, np.nan
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # degenerate resamples (e.g. all differences zero) give NaN: reported as such
        res = sps.bootstrap(tuple(samples), statistic, n_resamples=n_resamples, paired=True, vectorized=True,
                            confidence_level=level, method="BCa", rng=np.random.default_rng(seed), batch=2000)
    low, high = float(res.confidence_interval.low), float(res.confidence_interval.high)
    if np.isfinite(low) and np.isfinite(high):
        return low, high
    dist = np.asarray(res.bootstrap_distribution, dtype=float)
    if dist.size and np.isfinite(dist).all() and np.ptp(dist) == 0:  # every resample gives one value: a point mass
        return float(dist[0]), float(dist[0])
    return np.nan, np.nan
