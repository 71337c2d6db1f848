"""Effect of the number of links n on a per-solution metric (docs/model.md §6).

Between-groups analysis (the study's): :func:`anova_by_links` then
:func:`tukey_by_links`. Repeated-measures analysis (every configuration sees the
same targets, so targets are the subjects): :func:`repeated_measures_by_links`
(AnovaRM + Friedman) then :func:`pairwise_wilcoxon` (Holm-corrected).
:func:`describe_by_links` gives the descriptive statistics behind both.

The functions live in :mod:`.between` and :mod:`.repeated`; this module
re-exports them. All functions drop failed solves (``success == False``) first and report how
many rows/targets that removed (``n_excluded``).
"""

from __future__ import annotations

from .between import anova_by_links, describe_by_links, tukey_by_links
from .repeated import pairwise_wilcoxon, repeated_measures_by_links

__all__ = [
    "describe_by_links",
    "anova_by_links",
    "tukey_by_links",
    "repeated_measures_by_links",
    "pairwise_wilcoxon",
]
