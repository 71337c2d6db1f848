"""A prediction in a biologist's terms: better or worse than a uniform tail, by how much, how sure, at what scale.

:func:`improvement_ci` gives the numbers, :func:`in_words` the sentences that
``prediction.json`` stores under ``in_words`` and the terminal prints:

* ``answer``: "this tail tracks 4.2 % better than a uniform tail of the same length and
  mass with 4 equal links (95 % CI 1.0–7.4 % better over 12 targets, t interval)". *x % better* means its
  tracking error is on average x % lower: the mean over the paired targets of
  100·(uniform − this)/uniform. The CI is the **t interval** of that mean (Student t,
  pairs − 1 degrees of freedom, over targets; :func:`~tailmorph.stats.ttest.paired_t`
  of the per-target percentages against 0; its p is ``improvement_pct_pval``). The
  ``t`` and ``p`` of the table are the paired t-test of the *costs* (uniform −
  specimen), the test of the study's tables. The two can disagree: the costs of the
  default targets differ by orders of magnitude, so the test of the costs is ruled by
  the hardest targets, the interval of the percentages weighs every target alike.
* ``caution``: fewer than :data:`MIN_PAIRS` paired targets is a smoke test, not evidence.
* ``scaling``: lengths as measured (mm, per link the sum of its vertebrae) and as modelled
  (m): scaled to the study's tail (only proportions kept) or the animal's own body plan.
* ``rank``: what the rank in the store compares.
"""

from __future__ import annotations

import math

import numpy as np

from ..schema import PVAL
from ..stats.ttest import paired_t

#: Level of the CI of the mean improvement.
CI_LEVEL = 0.95
#: Below this many paired targets a prediction is flagged as a smoke test.
MIN_PAIRS = 10
#: How the CI is computed (stored in prediction.json).
CI_METHOD = ("t interval (Student t, pairs − 1 degrees of freedom) of the mean over targets of the per-target "
             "improvement 100·(uniform − specimen)/uniform, %")
#: What "x % better" means (stored in prediction.json, printed under the table).
DEFINITION = ("x % better = the tail's tracking error is on average x % lower than the uniform tail's "
              "(mean over the targets both solved of 100·(uniform − specimen)/uniform)")
#: Units of the numbers of a prediction record (prediction.json ``units``).
UNITS = {
    "cost_median": "rad²·s", "cost_iqr": "rad²·s", "uniform_cost_median": "rad²·s", "uniform_cost_iqr": "rad²·s",
    "improvement_pct_mean": "%", "improvement_pct_ci_low": "%", "improvement_pct_ci_high": "%",
    "improvement_pct_ci_level": "1", "improvement_pct_pval": "1 (two-sided, t-test of the per-target %)",
    "statistic": "1 (t of the paired costs)", "df": "pairs − 1", "pval": "1 (two-sided)",
    "tip_speed_median": "m/s", "uniform_tip_speed_median": "m/s",
    "joint_effort": "N²·m²·s (∫ u² dt per joint, mean over targets)", "uniform_joint_effort": "N²·m²·s",
    "lengths": "m (modelled)", "link_lengths_mm": "mm (measured, per link the sum of its vertebrae)",
    "vertebra_lengths_mm": "mm (measured)", "measured_total_mm": "mm", "model_scale": "1 (modelled / measured length)",
}


def paired_pct(reference_cost, cost) -> np.ndarray:
    """Per paired target, how much lower ``cost`` is than ``reference_cost``: 100·(reference − cost)/reference, %
    (positive: ``cost`` tracks better). Both are arrays of tracking errors (rad²·s) over the same targets."""
    ref = np.asarray(reference_cost, dtype=float)
    return 100.0 * (ref - np.asarray(cost, dtype=float)) / ref


def improvement_ci(improvement_pct, level: float = CI_LEVEL) -> dict:
    """``improvement_pct_ci_low`` / ``_high`` (%): the t interval of the mean of ``improvement_pct`` (one value
    per paired target, %), its ``improvement_pct_ci_level``, and ``improvement_pct_pval``, the two-sided p of the
    same one-sample t-test (mean = 0; it agrees with the interval); NaN with fewer than two targets or when they
    are all equal."""
    x = np.asarray(improvement_pct, dtype=float)
    test = paired_t(x, np.zeros_like(x), confidence=level)
    return {"improvement_pct_ci_low": test["ci_low"], "improvement_pct_ci_high": test["ci_high"],
            "improvement_pct_ci_level": level, "improvement_pct_pval": test[PVAL]}


def verdict(mean_pct: float) -> str | None:
    """``"better"``, ``"worse"``, ``"same"`` (the measured tail against the uniform one), None without pairs."""
    if mean_pct is None or not math.isfinite(mean_pct):
        return None
    return "better" if mean_pct > 0 else "worse" if mean_pct < 0 else "same"


def _pct(v: float) -> str:
    return f"{abs(v):.3g}"


def ci_phrase(p: dict) -> str:
    """``"95 % CI 1.0–7.4 % better"``, ``"95 % CI from 2.1 % worse to 3.3 % better"``, or why there is none."""
    lo, hi, n = p.get("improvement_pct_ci_low"), p.get("improvement_pct_ci_high"), p["pairs"]
    level = f"{100 * p.get('improvement_pct_ci_level', CI_LEVEL):g} % CI"
    if lo is None or hi is None or not (math.isfinite(lo) and math.isfinite(hi)):
        return f"no {level}: it needs at least 2 paired targets" if n < 2 else f"no {level}: the {n} improvements are all equal"
    if lo >= 0:
        return f"{level} {_pct(lo)}–{_pct(hi)} % better"
    if hi <= 0:
        return f"{level} {_pct(hi)}–{_pct(lo)} % worse"
    return f"{level} from {_pct(lo)} % worse to {_pct(hi)} % better"


def answer(p: dict) -> str:
    """The one sentence of a prediction record (see the module docstring)."""
    n, x = p["pairs"], p["improvement_pct_mean"]
    uniform = f"a uniform tail of the same length and mass with {p['n_links']} equal link{'s' if p['n_links'] != 1 else ''}"
    word = verdict(x)
    if word is None:
        return f"no comparison: no target was solved by both this tail and {uniform}"
    how = "as well as" if word == "same" else f"{_pct(x)} % {word} than"
    return f"this tail tracks {how} {uniform} ({ci_phrase(p)} over {n} target{'s' if n != 1 else ''}, t interval)"


def caution(p: dict) -> str | None:
    """``"n = 3 pairs: a smoke test, not evidence …"`` below :data:`MIN_PAIRS` paired targets, else None."""
    n = p["pairs"]
    if n >= MIN_PAIRS:
        return None
    return (f"n = {n} pair{'s' if n != 1 else ''}: a smoke test, not evidence (fewer than {MIN_PAIRS} targets solved by "
            f"both tails; predict with --targets {MIN_PAIRS} or more)")


def scaling(p: dict, body: str) -> str:
    """How the measured lengths became the model's: ``body`` is ``"study"`` or ``"own"`` (the configuration's label)."""
    b = p["body"]
    tail_m, tail_kg = b["tail_box"][1], b["tail_mass"]
    total, scale = p["measured_total_mm"], p["model_scale"]
    measured = f"measured {total:.4g} mm in all"
    if body == "study":
        return (f"scaled to the model's {tail_m:g} m, {tail_kg:g} kg tail: only proportions kept ({measured}; "
                f"the model tail is {scale:.3g} × the animal's)")
    same = abs(scale - 1) < 1e-9
    return (f"the animal's own body plan: tail {tail_m:.4g} m, {tail_kg:g} kg, torso {b['torso_mass']:g} kg "
            f"({measured}" + ("; lengths as measured)" if same else f"; the model tail is {scale:.3g} × the measured one)"))


def rank_phrase(p: dict) -> str:
    """What ``rank_in_store`` compares: ``"rank 1 of 2 specimens predicted in this store with …"``."""
    group, peers, rank = p.get("peer_group", ""), p.get("specimens_in_store", 0), p.get("rank_in_store")
    same = f"with the same grouping, link count and body ({group})"
    if rank is None:
        return f"not ranked: no paired targets ({peers} specimen(s) predicted in this store {same})"
    if peers == 1:
        return (f"rank 1 of 1: the only specimen predicted in this store {same}; predict others into the same --store "
                "to rank them")
    return f"rank {rank} of {peers} specimens predicted in this store {same}; 1 = the largest mean improvement"


def in_words(p: dict, body: str) -> dict:
    """The sentences of a prediction record: ``answer``, ``caution`` (or None), ``scaling``, ``rank``."""
    return {"answer": answer(p), "caution": caution(p), "scaling": scaling(p, body), "rank": rank_phrase(p)}
