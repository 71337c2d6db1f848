"""Input schema, validation and failed-solve exclusion shared by ``tailmorph.stats``.

Everything here is private; the public contract is documented in
:mod:`tailmorph.stats`.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..schema import COMPARED_MODES, KEY_COLUMNS
from ..schema import LENGTHS_MODES as CAMPAIGN_LENGTHS_MODES

#: Columns every results table must carry.
RESULTS_COLUMNS = KEY_COLUMNS + ("success",)
#: Columns every effort table must carry.
EFFORT_COLUMNS = KEY_COLUMNS + ("joint", "effort")
#: The lengths modes the statistics accept.
LENGTHS_MODES = COMPARED_MODES

#: Axis labels with units, keyed by metric column name.
METRIC_LABELS = {
    "cost": "tracking error [rad²·s]",
    "tip_speed_max": "max tip speed [m/s]",
    "max_total_effort": "max total effort [(N·m)²]",
    "effort": "joint effort [N²·m²·s]",
}


def metric_label(metric: str) -> str:
    """Axis label (with units) for ``metric``; the bare name if unknown."""
    return METRIC_LABELS.get(metric, metric)


def _require(df: pd.DataFrame, columns, what: str) -> None:
    missing = [c for c in columns if c not in df.columns]
    if missing:
        raise ValueError(f"{what} table is missing column(s) {missing}; has {list(df.columns)}")


def compared_rows(table: pd.DataFrame) -> pd.DataFrame:
    """The rows of the compared lengths modes (uniform, variable) of a results or effort table.

    Rows of the campaign's other modes (``explicit`` designs, e.g. a prediction's
    specimens) are left out, as :func:`~tailmorph.stats.findings.compute_findings`
    does; a mode no campaign writes raises.
    """
    if "lengths_mode" not in table.columns:
        return table  # the column check names what is missing
    bad = set(table["lengths_mode"].unique()) - set(CAMPAIGN_LENGTHS_MODES)
    if bad:
        raise ValueError(f"unknown lengths_mode value(s) {sorted(bad)}; expected {CAMPAIGN_LENGTHS_MODES}")
    return table.loc[table["lengths_mode"].isin(LENGTHS_MODES)]


def check_results(results: pd.DataFrame, metric: str | None = None) -> None:
    """Validate a results table (columns, modes, one row per (config, target))."""
    _require(results, RESULTS_COLUMNS, "results")
    if metric is not None:
        _require(results, [metric], "results")
    bad = set(results["lengths_mode"].unique()) - set(LENGTHS_MODES)
    if bad:
        raise ValueError(f"unknown lengths_mode value(s) {sorted(bad)}; expected {LENGTHS_MODES}")
    dup = results.duplicated(["config", "target"])
    if dup.any():
        raise ValueError(
            f"results has {int(dup.sum())} duplicated (config, target) row(s); expected one row per pair"
        )
    # Statistics group by (lengths_mode, n_links): two configurations there (e.g. two body
    # plans) would be pooled silently. Refuse; the caller selects the rows to compare.
    per_group = results.groupby(["lengths_mode", "n_links"])["config"].nunique()
    clash = per_group[per_group > 1]
    if len(clash):
        (mode, n), _ = next(iter(clash.items()))
        names = sorted(results.loc[(results.lengths_mode == mode) & (results.n_links == n), "config"].unique())
        raise ValueError(
            f"configurations {names} share lengths_mode={mode!r} and n_links={n}; statistics would pool them. "
            "Select one configuration per (lengths_mode, n_links) first"
        )


def successful(results: pd.DataFrame, metric: str | None = None) -> tuple[pd.DataFrame, int]:
    """Rows with ``success == True`` and the number of rows excluded.

    A successful row whose ``metric`` is not finite is an upstream bug (a
    converged solve always has a value), so it raises instead of being dropped.
    """
    check_results(results, metric)
    ok_mask = results["success"].astype(bool).to_numpy()
    ok = results.loc[ok_mask]
    if metric is not None:
        vals = pd.to_numeric(ok[metric], errors="coerce").to_numpy(dtype=float)
        if not np.isfinite(vals).all():
            bad = ok.loc[~np.isfinite(vals), ["config", "target"]]
            raise ValueError(
                f"{len(bad)} successful row(s) have a non-finite {metric!r}, e.g. "
                f"{bad.head(3).to_dict('records')}; fix the campaign output or mark them failed"
            )
    return ok, int((~ok_mask).sum())


def select_mode(results: pd.DataFrame, lengths_mode: str) -> pd.DataFrame:
    if lengths_mode not in LENGTHS_MODES:
        raise ValueError(f"lengths_mode must be one of {LENGTHS_MODES}, got {lengths_mode!r}")
    return results.loc[results["lengths_mode"] == lengths_mode]


def groups_by_links(ok: pd.DataFrame, metric: str, min_groups: int = 2) -> dict[int, np.ndarray]:
    """``{n_links: values}`` sorted by n; raises if fewer than ``min_groups``."""
    groups = {
        int(n): g[metric].to_numpy(dtype=float) for n, g in ok.groupby("n_links", sort=True)
    }
    if len(groups) < min_groups:
        raise ValueError(
            f"need at least {min_groups} link counts with successful solves, got {sorted(groups)}"
        )
    return groups


def complete_cases(sub: pd.DataFrame, metric: str) -> tuple[pd.DataFrame, int]:
    """Wide table targets × n_links of ``metric`` over complete cases.

    ``sub`` is one lengths mode's rows *including* failed ones (they define the
    target set and the link counts). A target is kept only if it was solved
    successfully for every n present in ``sub``. Returns the wide table (index
    ``target``, columns ``n_links``, sorted) and the number of targets dropped.
    """
    ok = sub.loc[sub["success"].astype(bool)]
    ns = sorted(int(n) for n in sub["n_links"].unique())
    targets = sorted(sub["target"].unique())
    wide = ok.pivot(index="target", columns="n_links", values=metric)
    wide = wide.reindex(index=targets, columns=ns)
    keep = wide.notna().all(axis=1)
    return wide.loc[keep].astype(float), int((~keep).sum())


def pct_change(new: float, ref: float) -> float:
    """100·(new − ref)/ref, %; NaN when ``ref`` is zero or not finite."""
    return 100.0 * (new - ref) / ref if np.isfinite(ref) and ref != 0 else np.nan
