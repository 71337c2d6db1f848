"""Long chains (one link per vertebra): optimised against equal lengths, target by target, and the optimised profile.

The study's open question (does the advantage of optimised lengths grow with the
number of vertebrae, and does the optimised profile rise and fall?) is answered
per (n, target) pair: a chain of n equal links and a chain of n optimised links,
both kept (converged and validated), on the same target.

*Rise and fall* (crescendo–decrescendo) is the measure applied to real caudal
series (:func:`tailmorph.specimens.metrics.profile_metrics`, lengths normalised by
the first; :func:`~tailmorph.specimens.metrics.rises_and_falls`): the longest link is
neither the first nor the last, the lengths rise towards it (crescendo slope > 0) and
fall after it (decrescendo slope < 0).

*Links at the bound*: links within :data:`AT_BOUND_TOL` m of the shortest length
the optimiser was allowed (``Limits.min_link_length``, the store's
``spec().settings.limits``), the bones it crowds together.

The input is the results frame of :func:`tailmorph.campaign.load`: one row per
configuration and target, with ``n_links``, ``lengths_mode``, ``target``,
``success``, ``cost``, ``iterations`` and ``lengths`` (the link lengths base to
tip, m). Only kept results (``success``) enter.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from ..specimens.metrics import profile_metrics, rises_and_falls
from ..stats import pct_change

#: Variable tails with at least this many links are "long chains" (the study's own chains have 1–6).
LONG_CHAIN_LINKS = 7

#: A link is "at the bound" when it is within this many m of the optimiser's minimum link length (0.1 mm).
AT_BOUND_TOL = 1e-4

PROFILE_COLUMNS = ["config", "n_links", "target", "longest_position", "crescendo_slope", "decrescendo_slope",
                   "max_length_norm", "links_at_bound", "rise_and_fall", "lengths"]
PAIR_COLUMNS = ["n_links", "target", "equal_cost", "optimised_cost", "change_pct", "equal_iterations",
                "optimised_iterations", "links_at_bound", "rise_and_fall", "lengths"]


def _kept(results: pd.DataFrame, min_links: int) -> pd.DataFrame:
    return results[results.success.eq(True) & (results.n_links >= min_links)]


def profiles(results: pd.DataFrame, bound: float, min_links: int = LONG_CHAIN_LINKS) -> pd.DataFrame:
    """One row per kept variable tail of ``min_links`` links or more (:data:`PROFILE_COLUMNS`).

    ``bound``: the optimiser's minimum link length, m (``links_at_bound`` counts the links within
    :data:`AT_BOUND_TOL` of it). A kept result without lengths is an error that names it.
    """
    rows = []
    for r in _kept(results, min_links).query("lengths_mode == 'variable'").itertuples():
        ls = np.asarray(r.lengths, dtype=float)
        if ls.size != r.n_links:
            raise ValueError(f"{r.config}, target {r.target}: {ls.size} stored lengths for {r.n_links} links")
        m = profile_metrics(ls)
        rows.append({"config": r.config, "n_links": int(r.n_links), "target": int(r.target),
                     **{k: m[k] for k in ("longest_position", "crescendo_slope", "decrescendo_slope", "max_length_norm")},
                     "links_at_bound": int(np.sum(ls <= bound + AT_BOUND_TOL)), "rise_and_fall": rises_and_falls(m),
                     "lengths": tuple(float(x) for x in ls)})
    return pd.DataFrame(rows, columns=PROFILE_COLUMNS)


def optimised_vs_equal(results: pd.DataFrame, bound: float, min_links: int = LONG_CHAIN_LINKS) -> pd.DataFrame:
    """One row per (n_links, target) kept with both equal and optimised lengths (:data:`PAIR_COLUMNS`).

    ``change_pct`` = 100·(optimised − equal)/equal (%, < 0: optimised lengths track better);
    ``lengths``: the optimised lengths base to tip (tuple, m); ``bound`` as in :func:`profiles`.
    One configuration per (mode, n) only: a second one is an error, not silently merged.
    """
    kept = _kept(results, min_links)
    dup = kept.groupby(["lengths_mode", "n_links", "target"]).size()
    if (dup > 1).any():
        raise ValueError(f"more than one configuration per (lengths_mode, n_links, target): {dup[dup > 1].index.tolist()}")
    equal = kept[kept.lengths_mode == "uniform"].set_index(["n_links", "target"])
    prof = profiles(results, bound, min_links).set_index(["n_links", "target"])
    opt = kept[kept.lengths_mode == "variable"].set_index(["n_links", "target"])
    rows = []
    for key in sorted(set(equal.index) & set(opt.index)):
        e, o, pr = equal.loc[key], opt.loc[key], prof.loc[key]
        rows.append({"n_links": int(key[0]), "target": int(key[1]), "equal_cost": float(e.cost), "optimised_cost": float(o.cost),
                     "change_pct": pct_change(float(o.cost), float(e.cost)), "equal_iterations": int(e.iterations),
                     "optimised_iterations": int(o.iterations), "links_at_bound": int(pr.links_at_bound),
                     "rise_and_fall": bool(pr.rise_and_fall), "lengths": pr.lengths})
    return pd.DataFrame(rows, columns=PAIR_COLUMNS)


def by_n(pairs: pd.DataFrame) -> pd.DataFrame:
    """Per n_links: ``pairs``, the mean per-target ``change_pct`` (and its min, max), the change of the mean error
    (%), the mean ``links_at_bound`` and how many profiles rise and fall."""
    rows = []
    for n, g in pairs.groupby("n_links"):
        rows.append({"n_links": int(n), "pairs": len(g), "change_pct_mean": g.change_pct.mean(),
                     "change_pct_min": g.change_pct.min(), "change_pct_max": g.change_pct.max(),
                     "change_of_mean_pct": pct_change(g.optimised_cost.mean(), g.equal_cost.mean()),
                     "links_at_bound_mean": g.links_at_bound.mean(), "rise_and_fall": int(g.rise_and_fall.sum())})
    return pd.DataFrame(rows, columns=["n_links", "pairs", "change_pct_mean", "change_pct_min", "change_pct_max",
                                       "change_of_mean_pct", "links_at_bound_mean", "rise_and_fall"])


def to_markdown(pairs: pd.DataFrame) -> str:
    """The README's table: one row per (n, target), costs in rad²·s, change in %, lengths base to tip in m."""
    lines = ["| n | target | equal, rad²·s | optimised, rad²·s | change | iterations (equal / optimised) "
             "| links at the bound | rises and falls | optimised lengths, base to tip (m) |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in pairs.itertuples():
        lengths = " ".join(f"{x:.3f}" for x in r.lengths)
        lines.append(f"| {r.n_links} | {r.target} | {r.equal_cost:.6f} | {r.optimised_cost:.6f} | {signed_pct(r.change_pct)} "
                     f"| {r.equal_iterations} / {r.optimised_iterations} | {r.links_at_bound} of {r.n_links} "
                     f"| {'yes' if r.rise_and_fall else 'no'} | {lengths} |")
    return "\n".join(lines)


def signed_pct(x: float) -> str:
    """``−19.6 %`` (a true minus sign), ``+3.0 %``, ``0.0 %``; ``—`` when not a number."""
    if not math.isfinite(x):
        return "—"
    x = round(x, 1)
    return "0.0 %" if x == 0 else f"{'−' if x < 0 else '+'}{abs(x):.1f} %"
