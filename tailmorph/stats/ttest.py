"""The t-tests of tailmorph: paired (:func:`paired_t`) and Welch's two-sample (:func:`welch_test`).

One home for both, so the campaign statistics (:mod:`.paired`), the specimen
group comparison (:mod:`tailmorph.specimens.compare`) and the prediction
summary (:mod:`tailmorph.predict.run`) compute a t-test the same way and name
its result with the same words (:data:`tailmorph.schema.STATISTIC`,
:data:`~tailmorph.schema.DF`, :data:`~tailmorph.schema.PVAL`).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
from scipy import special
from scipy import stats as sps

from ..schema import DF, PVAL, STATISTIC

__all__ = ["paired_t", "welch_test"]


def paired_t(a, b, confidence: float = 0.95) -> dict:
    """Paired t-test of ``a − b`` (two-sided), with the CI of the mean difference and Cohen's d_z.

    Parameters
    ----------
    a, b : array_like
        Paired values, same length, element i of ``a`` paired with element i of
        ``b`` (align and drop missing pairs first).
    confidence : float
        Level of the CI of ``mean_diff``.

    Returns
    -------
    dict
        ``n_pairs``; ``mean_diff`` — mean of a − b; ``sd_diff`` (ddof = 1);
        ``statistic`` — t (positive when a is larger); ``df`` — n_pairs − 1
        (NaN without pairs); ``pval`` — two-sided; ``ci_low, ci_high`` — CI of
        ``mean_diff``; ``cohen_dz`` — mean_diff / sd_diff.

    Notes
    -----
    :func:`scipy.stats.ttest_rel` (a, b): t = mean(d) / (sd(d)/√m), d = a − b.
    With fewer than two pairs, or differences that are all identical (e.g.
    n = 1 links, where the only length is fixed by the total), statistic, p,
    CI and d_z are NaN.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    if a.shape != b.shape:
        raise ValueError(f"paired_t needs paired samples of one length, got {a.shape} and {b.shape}")
    d = a - b
    m = d.size
    nan = float("nan")
    row = {
        "n_pairs": int(m),
        "mean_diff": float(d.mean()) if m else nan,
        "sd_diff": float(d.std(ddof=1)) if m > 1 else nan,
        STATISTIC: nan,
        DF: int(m - 1) if m >= 1 else nan,
        PVAL: nan,
        "ci_low": nan,
        "ci_high": nan,
        "cohen_dz": nan,
    }
    if m >= 2 and row["sd_diff"] > 0:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            res = sps.ttest_rel(a, b)
        ci = res.confidence_interval(confidence)
        row.update({STATISTIC: float(res.statistic), DF: int(res.df), PVAL: float(res.pvalue),
                    "ci_low": float(ci.low), "ci_high": float(ci.high),
                    "cohen_dz": row["mean_diff"] / row["sd_diff"]})
    return row


def welch_test(a, b) -> dict:
    """Welch's two-sample t-test (unequal variances) with Cohen's d and Hedges' g.

    Parameters
    ----------
    a, b : array_like
        The two samples (NaNs are dropped).

    Returns
    -------
    dict
        ``n_a, n_b, mean_a, mean_b, sd_a, sd_b, mean_diff, statistic, df, pval,
        cohen_d, hedges_g, note`` (see
        :func:`tailmorph.specimens.compare_groups`); ``statistic`` is Welch's t
        (positive when a is larger), ``df`` the Welch–Satterthwaite df.

    Notes
    -----
    With sample variances :math:`s_a^2, s_b^2` (``ddof=1``):

    .. math::

        t = \\frac{\\bar a - \\bar b}{\\sqrt{s_a^2/n_a + s_b^2/n_b}}, \\quad
        \\nu = \\frac{(s_a^2/n_a + s_b^2/n_b)^2}
                    {\\frac{(s_a^2/n_a)^2}{n_a - 1} + \\frac{(s_b^2/n_b)^2}{n_b - 1}}

    (Welch–Satterthwaite), two-sided :math:`p = 2\\,P(T_\\nu > |t|)`.
    Cohen's :math:`d = (\\bar a - \\bar b)/s_p` with the pooled SD
    :math:`s_p^2 = ((n_a-1)s_a^2 + (n_b-1)s_b^2)/(n_a+n_b-2)`; Hedges'
    :math:`g = J\\,d` with the exact small-sample correction
    :math:`J = \\Gamma(m/2) / (\\sqrt{m/2}\\,\\Gamma((m-1)/2))`, :math:`m = n_a+n_b-2`.

    References
    ----------
    Welch, B. L. (1947) Biometrika 34, 28–35. Hedges, L. V. (1981) J. Educ. Stat. 6, 107–128.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    a, b = a[~np.isnan(a)], b[~np.isnan(b)]
    na, nb = len(a), len(b)
    nan = float("nan")
    out = dict(n_a=na, n_b=nb, mean_a=float(a.mean()) if na else nan, mean_b=float(b.mean()) if nb else nan,
               sd_a=float(a.std(ddof=1)) if na > 1 else nan, sd_b=float(b.std(ddof=1)) if nb > 1 else nan,
               **{STATISTIC: nan, DF: nan, PVAL: nan}, cohen_d=nan, hedges_g=nan, note="")
    out["mean_diff"] = out["mean_a"] - out["mean_b"]
    if na < 2 or nb < 2:
        out["note"] = "fewer than 2 values in a group: no test"
        return out
    va, vb = out["sd_a"] ** 2, out["sd_b"] ** 2
    se2 = va / na + vb / nb
    if se2 == 0:
        out["note"] = "no variation within either group: no test"
        return out
    t = out["mean_diff"] / math.sqrt(se2)
    df = se2**2 / ((va / na) ** 2 / (na - 1) + (vb / nb) ** 2 / (nb - 1))
    out.update({STATISTIC: t, DF: df, PVAL: float(2 * sps.t.sf(abs(t), df))})
    m = na + nb - 2
    sp = math.sqrt(((na - 1) * va + (nb - 1) * vb) / m)
    if sp > 0:
        d = out["mean_diff"] / sp
        j = math.exp(special.gammaln(m / 2) - 0.5 * math.log(m / 2) - special.gammaln((m - 1) / 2))
        out.update(cohen_d=d, hedges_g=j * d)
    return out
