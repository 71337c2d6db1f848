"""Long chains (one link per vertebra): optimised against equal lengths, target by target, and the optimised profile.

The study's open question (does the advantage of optimised lengths grow with the
number of vertebrae, and does the optimised profile rise and fall?) is answered
per (n, target) pair: a chain of n equal links and a chain of n optimised links,
both kept (converged and validated), on the same target.

*Rise and fall* (crescendo–decrescendo) is the measure applied to real caudal
series (:func:`tailmorph.specimens.metrics.profile_metrics`, lengths normalised by
the first): the longest link is neither the first nor the last, the lengths rise
towards it (crescendo slope > 0) and fall after it (decrescendo slope < 0).

Inputs are the tidy frames of :func:`tailmorph.campaign.load` (``results``: one row
per configuration and target, with ``n_links``, ``lengths_mode``, ``target``,
``success``, ``cost``, ``iterations``) and :func:`tailmorph.campaign.load_lengths`
(``lengths``: one row per link, ``link`` 1 = base, ``length`` in m).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..specimens.metrics import profile_metrics

#: Variable tails with at least this many links are "long chains" (the study's own chains have 1–6).
LONG_CHAIN_LINKS = 7

#: A link counts as "at the minimum" when it is within this many m of the shortest link of its tail.
AT_MINIMUM_TOL = 1e-4

PROFILE_COLUMNS = ["config", "n_links", "target", "longest_position", "crescendo_slope", "decrescendo_slope",
                   "max_length_norm", "links_at_minimum", "rise_and_fall"]
PAIR_COLUMNS = ["n_links", "target", "equal_cost", "optimised_cost", "change_pct", "equal_iterations",
                "optimised_iterations", "links_at_minimum", "rise_and_fall", "lengths"]


def rises_and_falls(metrics: dict) -> bool:
    """The crescendo–decrescendo criterion on one :func:`profile_metrics` result (see the module docstring)."""
    return bool(0 < metrics["longest_position"] < 1 and metrics["crescendo_slope"] > 0 and metrics["decrescendo_slope"] < 0)


def profiles(lengths: pd.DataFrame, min_links: int = LONG_CHAIN_LINKS) -> pd.DataFrame:
    """One row per kept variable tail of ``min_links`` links or more: its profile metrics (:data:`PROFILE_COLUMNS`).

    ``links_at_minimum``: how many links lie within :data:`AT_MINIMUM_TOL` m of the tail's shortest link.
    """
    long = lengths[(lengths.lengths_mode == "variable") & (lengths.n_links >= min_links) & lengths.success.astype(bool)]
    rows = []
    for (config, n, target), g in long.groupby(["config", "n_links", "target"]):
        ls = g.sort_values("link").length.to_numpy(dtype=float)
        m = profile_metrics(ls)
        rows.append({"config": config, "n_links": int(n), "target": int(target),
                     **{k: m[k] for k in ("longest_position", "crescendo_slope", "decrescendo_slope", "max_length_norm")},
                     "links_at_minimum": int(np.sum(ls <= ls.min() + AT_MINIMUM_TOL)), "rise_and_fall": rises_and_falls(m)})
    return pd.DataFrame(rows, columns=PROFILE_COLUMNS)


def optimised_vs_equal(results: pd.DataFrame, lengths: pd.DataFrame, min_links: int = LONG_CHAIN_LINKS) -> pd.DataFrame:
    """One row per (n_links, target) kept with both equal and optimised lengths (:data:`PAIR_COLUMNS`).

    ``change_pct`` = 100·(optimised − equal)/equal (%, < 0: optimised lengths track better);
    ``lengths``: the optimised lengths base to tip (tuple, m). A store may hold one
    configuration per (mode, n) only; a second one is an error, not silently merged.
    """
    kept = results[results.success.astype(bool) & (results.n_links >= min_links)]
    dup = kept.groupby(["lengths_mode", "n_links", "target"]).size()
    if (dup > 1).any():
        raise ValueError(f"more than one configuration per (lengths_mode, n_links, target): {dup[dup > 1].index.tolist()}")
    equal = kept[kept.lengths_mode == "uniform"].set_index(["n_links", "target"])
    opt = kept[kept.lengths_mode == "variable"].set_index(["n_links", "target"])
    prof = profiles(lengths, min_links).set_index(["n_links", "target"])
    per_link = lengths[lengths.lengths_mode == "variable"].sort_values("link").groupby(["n_links", "target"]).length
    rows = []
    for key in sorted(set(equal.index) & set(opt.index)):
        e, o = equal.loc[key], opt.loc[key]
        rows.append({"n_links": int(key[0]), "target": int(key[1]), "equal_cost": float(e.cost), "optimised_cost": float(o.cost),
                     "change_pct": 100.0 * (o.cost - e.cost) / e.cost, "equal_iterations": int(e.iterations),
                     "optimised_iterations": int(o.iterations), "links_at_minimum": int(prof.loc[key, "links_at_minimum"]),
                     "rise_and_fall": bool(prof.loc[key, "rise_and_fall"]),
                     "lengths": tuple(float(x) for x in per_link.get_group(key))})
    return pd.DataFrame(rows, columns=PAIR_COLUMNS)


def by_n(pairs: pd.DataFrame) -> pd.DataFrame:
    """Per n_links: ``pairs``, the mean per-target ``change_pct`` (and its min, max), the change of the mean error
    (%), the mean ``links_at_minimum`` and how many profiles rise and fall."""
    g = pairs.groupby("n_links")
    out = pd.DataFrame({
        "pairs": g.size(),
        "change_pct_mean": g.change_pct.mean(), "change_pct_min": g.change_pct.min(), "change_pct_max": g.change_pct.max(),
        "change_of_mean_pct": 100.0 * (g.optimised_cost.mean() - g.equal_cost.mean()) / g.equal_cost.mean(),
        "links_at_minimum_mean": g.links_at_minimum.mean(), "rise_and_fall": g.rise_and_fall.sum().astype(int),
    })
    return out.reset_index()


def to_markdown(pairs: pd.DataFrame) -> str:
    """The README's table: one row per (n, target), costs in rad²·s, change in %, lengths base to tip in m."""
    lines = ["| n | target | equal, rad²·s | optimised, rad²·s | change | iterations (equal / optimised) "
             "| links at the minimum | rises and falls | optimised lengths, base to tip (m) |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in pairs.itertuples():
        lengths = " ".join(f"{x:.2f}" for x in r.lengths)
        lines.append(f"| {r.n_links} | {r.target} | {r.equal_cost:.6f} | {r.optimised_cost:.6f} | {signed_pct(r.change_pct)} "
                     f"| {r.equal_iterations} / {r.optimised_iterations} | {r.links_at_minimum} of {r.n_links} "
                     f"| {'yes' if r.rise_and_fall else 'no'} | {lengths} |")
    return "\n".join(lines)


def signed_pct(x: float) -> str:
    """``−19.6 %`` (a true minus sign) or ``+3.0 %``."""
    return f"{'−' if x < 0 else '+'}{abs(x):.1f} %"
