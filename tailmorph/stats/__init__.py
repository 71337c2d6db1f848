"""Statistics of a campaign (docs/model.md §6), as tidy DataFrames.

Modules: :mod:`.links` (effect of the number of links; re-exports
:mod:`.between` — ANOVA + Tukey — and :mod:`.repeated` — AnovaRM + Friedman +
pairwise Wilcoxon/Holm), :mod:`.paired` (variable vs uniform lengths, paired
t-tests), :mod:`.ttest` (the paired and Welch t-tests every layer uses),
:mod:`.multiplicity` (p-value adjustment), :mod:`.tables` (significance
matrix in the study's style), :mod:`.plots` (figures; ``ax=None`` in, axes out;
shared colours for n from :func:`link_palette`).

Input schema
------------
**results** — one row per (configuration, target):

==================  =======  ==================================================
column              dtype    meaning
==================  =======  ==================================================
``config``          str      configuration id, e.g. ``"uniform-3"``, ``"variable-3"``
``n_links``         int      number of links n
``lengths_mode``    str      ``"uniform"`` or ``"variable"``; ``"explicit"`` rows are left out
``target``          int      target id (the same targets for every configuration)
``success``         bool     converged (IPOPT) and passed validation; False rows are excluded everywhere
``status``          str      IPOPT return status, ``Validation_Failed`` or ``Error: …``
``cost``            float    tracking error, rad²·s (objective value)
``tip_speed_max``   float    max tail-tip speed, m/s
``max_total_effort`` float   max over time of total effort, (N·m)²
==================  =======  ==================================================

**effort** — long, one row per (configuration, target, joint): ``config,
n_links, lengths_mode, target`` as above, ``joint`` (int, 1 = base) and
``effort`` (float, N²·m²·s = ∫ (u_pitch² + u_yaw²) dt). Success is looked up in
the results table by (config, target).

Conventions shared by every function
------------------------------------
- Failed solves (``success == False``) are dropped before any statistic and
  counted in ``n_excluded``; a *successful* row with a non-finite metric raises
  (it is an upstream bug, not a failure to hide).
- Paired/repeated analyses use only targets solved in every member compared;
  targets dropped are counted (``n_excluded`` / ``n_targets_dropped``).
- Column names (the statistics vocabulary of :mod:`tailmorph.schema`, shared
  with :mod:`tailmorph.specimens.compare` and :mod:`tailmorph.predict`): ``test``
  (which test), ``statistic`` (F, χ², t or W — ``test`` says which test),
  ``df`` (the statistic's df; numerator df for F), ``df_denom`` (F's
  denominator df), ``pval`` (the p-value to read: already Tukey- or
  Holm-adjusted in pairwise tables, with the unadjusted one in ``pval_raw``),
  ``n`` (observations or subjects used), ``mean_diff`` (group2 − group1, or
  variable − uniform), ``group1``/``group2`` (link counts, group1 < group2).
"""

from ._schema import METRIC_LABELS, metric_label, pct_change
from .links import (
    anova_by_links,
    describe_by_links,
    pairwise_wilcoxon,
    repeated_measures_by_links,
    tukey_by_links,
)
from .paired import paired_variable_vs_uniform
from .plots import (
    DEFAULT_N_RANGE,
    link_palette,
    plot_metric_by_links,
    plot_paired,
    plot_significance_matrix,
)
from .tables import DEFAULT_BANDS, p_to_symbol, significance_matrix, significance_table

__all__ = [
    "pct_change",
    "METRIC_LABELS",
    "metric_label",
    "describe_by_links",
    "anova_by_links",
    "tukey_by_links",
    "repeated_measures_by_links",
    "pairwise_wilcoxon",
    "paired_variable_vs_uniform",
    "DEFAULT_BANDS",
    "p_to_symbol",
    "significance_matrix",
    "significance_table",
    "DEFAULT_N_RANGE",
    "link_palette",
    "plot_metric_by_links",
    "plot_paired",
    "plot_significance_matrix",
]
