"""Names shared by every layer: the campaign tables' key columns, lengths modes, constraint families, and the statistics vocabulary.

One home for each: the solver writes constraint activity under these family
names, the campaign loader turns them into ``activity_<family>`` columns, and
the statistics read tables keyed by these columns; every table of a statistical
test (campaign statistics, specimen group comparison, prediction summary) names
its statistic, degrees of freedom and p-value with the same words. This module
is their home because those three layers share it and it depends on nothing.
Import them; never retype.
"""

#: Columns that identify one row of the campaign tables: (configuration, target).
KEY_COLUMNS = ("config", "n_links", "lengths_mode", "target")

#: ``lengths_mode`` labels of campaign configurations.
LENGTHS_MODES = ("uniform", "variable", "explicit")


def lengths_mode(variable_lengths: bool, uniform: bool) -> str:
    """The :data:`LENGTHS_MODES` label of a design: optimised lengths, equal fixed ones, or given fixed ones."""
    return "variable" if variable_lengths else ("uniform" if uniform else "explicit")


#: The two modes the study's statistics compare (``explicit`` designs are left out).
COMPARED_MODES = ("uniform", "variable")

#: Constraint families whose activity is measured per solution (fraction of points at a bound).
CONSTRAINT_FAMILIES = ("joint_angle", "joint_velocity", "torque", "torque_rate", "total_effort", "collision")

# ---------------------------------------------------------------- statistics vocabulary
# Every table of a statistical test (``tailmorph.stats``, ``tailmorph.specimens.compare``,
# ``tailmorph.predict``) names its columns with these; ``test`` says which test produced
# the row, so one ``statistic`` column holds F, χ², t or W.

#: Which test produced the row, e.g. ``"ttest_rel"``, ``"welch"``, ``"anova"``.
TEST = "test"
#: The test statistic (F, χ², t or W: ``test`` says which).
STATISTIC = "statistic"
#: The statistic's degrees of freedom (numerator df for F; Welch–Satterthwaite df for Welch).
DF = "df"
#: F's denominator degrees of freedom.
DF_DENOM = "df_denom"
#: The p-value to read (two-sided; already adjusted in pairwise tables).
PVAL = "pval"
#: The unadjusted p-value, where ``pval`` is adjusted.
PVAL_RAW = "pval_raw"
