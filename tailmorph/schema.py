"""Names shared by every layer: the campaign tables' key columns, lengths modes, constraint families.

One home for each: the solver writes constraint activity under these family
names, the campaign loader turns them into ``activity_<family>`` columns, and
the statistics read tables keyed by these columns. Import them; never retype.
"""

#: Columns that identify one row of the campaign tables: (configuration, target).
KEY_COLUMNS = ("config", "n_links", "lengths_mode", "target")

#: ``lengths_mode`` labels of campaign configurations.
LENGTHS_MODES = ("uniform", "variable", "explicit")
#: The two modes the study's statistics compare (``explicit`` designs are left out).
COMPARED_MODES = ("uniform", "variable")

#: Constraint families whose activity is measured per solution (fraction of points at a bound).
CONSTRAINT_FAMILIES = ("joint_angle", "joint_velocity", "torque", "torque_rate", "total_effort", "collision")
