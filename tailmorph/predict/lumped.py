"""A per-vertebra prediction set beside the same series lumped into k rigid links (``predict --per-vertebra``).

What does the skeletal detail buy? Each specimen's per-vertebra answer (one joint per
vertebra, in the joint-space basis, tail kept clear of itself) is paired, target by
target, with the answer of the *same* series lumped into ``k`` links
(:data:`LUMPED_LINKS` by default, ``--compare-links``), solved exactly as
``predict --links k`` solves it with the same flags (:func:`lumped_settings`: the full
model, the lumped defaults — 600 s per start, no self-collision rows unless the flags ask
for them — and the command's other settings: grid, limits, starts, targets; tested by
the two stores' spec hashes). The two are separate
prediction campaigns with their own stores, so the lumped one is also a complete
``--links k`` prediction.

Per specimen the comparison reports ``pct_mean``: the mean over the targets both solved
of 100·(lumped − per-vertebra)/lumped (%, > 0: every vertebra a joint tracks better),
with the t interval and p-value of :func:`~.words.improvement_ci`, and both medians.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Callable

import numpy as np
import pandas as pd

from ..model.basis import ChainModel
from ..trajopt.settings import ProblemSettings
from .words import CI_LEVEL, improvement_ci, paired_pct

#: Links of the lumped series a per-vertebra prediction is set beside, unless told otherwise (``--compare-links``).
LUMPED_LINKS = 4


def lumped_settings(resolve: Callable[[ProblemSettings], ProblemSettings]) -> ProblemSettings:
    """The settings ``predict --links k`` would solve with, given the same flags: ``resolve(base)`` applies the
    command's settings file and flags over ``base`` (:meth:`~tailmorph.cli.settings_flags.SettingsFlags.resolve`);
    the base is the lumped defaults (:func:`~.run.default_settings`), and the chain is the full model whatever
    ``--basis`` said (those flags are the per-vertebra tail's)."""
    from .run import default_settings

    return resolve(default_settings(per_vertebra=False)).with_(chain=ChainModel())


def lumped_paths(store: Path, out: Path, links: int) -> tuple[Path, Path]:
    """(store, output folder) of the lumped prediction beside a per-vertebra one in ``store`` and ``out``."""
    store = Path(store)
    return store.with_name(f"{store.stem}-links{links}{store.suffix}"), Path(out) / f"links{links}"


def compare_with_lumped(per_vertebra: pd.DataFrame, lumped: pd.DataFrame, pairs: list[tuple[str, str, str]]) -> list[dict]:
    """One record per specimen: its per-vertebra answer against its lumped one, paired over targets.

    ``per_vertebra``, ``lumped``: the two stores' results (:func:`~tailmorph.campaign.load`: ``config``,
    ``target``, ``success``, ``cost``); ``pairs``: (specimen, per-vertebra configuration, lumped configuration).
    Only converged results are paired.
    """
    out = []
    for specimen, pv_config, lumped_config in pairs:
        a = per_vertebra[(per_vertebra.config == pv_config) & per_vertebra.success].set_index("target")["cost"]
        b = lumped[(lumped.config == lumped_config) & lumped.success].set_index("target")["cost"]
        common = sorted(set(a.index) & set(b.index))
        pct = paired_pct(b[common].to_numpy(), a[common].to_numpy())
        record = {"specimen": specimen, "per_vertebra_config": pv_config, "lumped_config": lumped_config,
                  "pairs": len(common), "targets": [int(t) for t in common],  # medians: over these paired targets
                  "per_vertebra_cost_median": float(a[common].median()) if common else math.nan,
                  "lumped_cost_median": float(b[common].median()) if common else math.nan,
                  "pct_mean": float(pct.mean()) if len(pct) else math.nan}
        ci = improvement_ci(pct, CI_LEVEL) if len(pct) >= 2 else {}
        record.update({"pct_ci_low": ci.get("improvement_pct_ci_low", math.nan),
                       "pct_ci_high": ci.get("improvement_pct_ci_high", math.nan),
                       "pct_pval": ci.get("improvement_pct_pval", math.nan), "ci_level": CI_LEVEL})
        out.append(record)
    return out


def in_words(record: dict, links: int) -> str:
    """One sentence: how the per-vertebra answer compares with the lumped one."""
    n, x = record["pairs"], record["pct_mean"]
    if not n or not np.isfinite(x):
        return (f"{record['specimen']}: no comparison with {links} lumped links: no target was solved by both "
                "(see the status of each in the two stores)")
    word = "better" if x > 0 else "worse" if x < 0 else "as well"
    lo, hi = record["pct_ci_low"], record["pct_ci_high"]
    ci = (f"{100 * record['ci_level']:g} % CI {lo:+.3g} to {hi:+.3g} %" if np.isfinite(lo) and np.isfinite(hi)
          else "no CI: it needs at least 2 paired targets")
    how = "as well as" if word == "as well" else f"{abs(x):.3g} % {word} than"
    return (f"{record['specimen']}: every vertebra a joint tracks {how} the same series lumped into {links} rigid links "
            f"({ci}, + = per-vertebra better; over {n} target{'s' if n != 1 else ''})")
