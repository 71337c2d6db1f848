"""The findings of several stores of one problem set: ``tailmorph findings --store A --store B``.

The stores are combined as :func:`tailmorph.campaign.load_combined` combines them (the same settings but
for the wall-time limit; an answer replaces another store's failure; an answer in two stores must
agree). Each table of :func:`~tailmorph.stats.findings.compute_findings` is then read from the store that
supplied each (configuration, target): results with the torso drift, per-joint effort, lengths and the
code that solved it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import pandas as pd

from .findings import Findings, compute_findings, criterion_text, findings_from_store


def _own_rows(frame: pd.DataFrame, keys: set) -> pd.DataFrame:
    """The rows of ``frame`` (one store's table) whose (config, target) this store supplied."""
    return frame[[(c, int(t)) in keys for c, t in zip(frame["config"], frame["target"])]]


def findings_from_stores(stores: "Sequence[str | Path]") -> Findings:
    """:func:`~tailmorph.stats.findings.compute_findings` of ``stores`` combined (one store: as
    :func:`~tailmorph.stats.findings.findings_from_store`); ``source`` names every store, its time limit and
    what the combination replaced.

    Raises
    ------
    ValueError
        Stores of different settings or problems, or answers that disagree (:func:`tailmorph.campaign.load_combined`).
    """
    from ..campaign import Store, load_combined
    from ..campaign.load import load, load_effort, load_lengths, with_torso_drift
    from ..reference import code_by_task

    if len(stores) == 1:
        return findings_from_store(stores[0])
    names = [str(p) for p in stores]
    combined = load_combined(stores, names=names)
    supplied = {name: set() for name in names}
    for c, t, name in zip(combined.results.config, combined.results.target, combined.results.store):
        supplied[name].add((c, int(t)))
    tables: dict[str, list] = {"results": [], "effort": [], "lengths": [], "code": []}
    lines, spec_names = [], []
    for path, name in zip(stores, names):
        with Store.open(path) as s:
            keys = supplied[name]
            tables["results"].append(_own_rows(with_torso_drift(load(s), s), keys))
            tables["effort"].append(_own_rows(load_effort(s), keys))
            tables["lengths"].append(_own_rows(load_lengths(s), keys))
            tables["code"].append(_own_rows(code_by_task(s), keys))
            spec_names.append(s.meta().get("spec_name"))
            lines.append(f"`{Path(name).name}` (campaign `{spec_names[-1]}`, {combined.time_limits[name]:g} s per "
                         f"start): {len(keys)} task(s)")
    frames = {k: pd.concat(v, ignore_index=True) for k, v in tables.items()}
    source = ("Stores combined (the same problems but for the time limit per start): " + "; ".join(lines) + ". "
              f"{len(combined.replaced)} failure(s) of one store replaced by another's answer; "
              f"{len(combined.also_failed)} further failure(s) of tasks no store answered.")
    return compute_findings(frames["results"], frames["effort"], frames["lengths"],
                            criterion_text(combined.settings.solver), code=frames["code"], source=source)
