"""Campaigns: thousands of independent solves, in parallel, resumable, on a cluster.

A campaign is *configurations × targets* (:mod:`.spec`); one task is one
(configuration, target) solved from every start. :func:`run_campaign`
(:mod:`.runner`) sends the pending tasks to a local process pool or an existing
Dask cluster and writes each result, as it arrives, into a SQLite store
(:mod:`.store`); :func:`load` and friends (:mod:`.load`) read the store into the
tidy tables :mod:`tailmorph.stats` consumes.

Examples
--------
>>> from tailmorph.campaign import run_campaign, load          # doctest: +SKIP
>>> summary = run_campaign("quick", "results.sqlite", workers=2)
>>> df = load("results.sqlite")                               # one row per (config, target)
"""

from .combine import CombinedResults, load_combined
from .repair import find_violations, repair_monotonicity
from .load import export, load, load_effort, load_lengths, load_solution, load_starts, read_table
from .runner import CampaignSummary, default_workers, run_campaign
from .spec import CampaignSpec, Configuration, SpecError, Task, list_presets, load_spec
from .store import SpecMismatch, Store, StoreError

__all__ = [
    "CampaignSpec",
    "Configuration",
    "Task",
    "SpecError",
    "load_spec",
    "list_presets",
    "run_campaign",
    "CampaignSummary",
    "default_workers",
    "Store",
    "StoreError",
    "SpecMismatch",
    "load",
    "load_starts",
    "load_effort",
    "load_lengths",
    "load_solution",
    "export",
    "find_violations",
    "repair_monotonicity",
    "read_table",
    "load_combined",
    "CombinedResults",
]
