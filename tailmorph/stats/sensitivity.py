"""Sensitivity of the findings to the parameters the study leaves unstated.

A sensitivity study is a *base* campaign (a small subset of the study's design)
and a list of **variants**, each the base with one parameter changed: the
total-effort limit E, the torque-rate limit R, the collision spheres on/off,
the target set's aggressiveness (every Fourier coefficient × a factor), the
trial duration, or the start kinds. Every variant is an ordinary campaign with
a store of its own (``<folder>/<variant>.sqlite``: resumable, inspectable with
``tailmorph campaign status``); :func:`compare_variants` computes the headline
findings of each and says which hold in every variant.

TOML (the shipped one is ``tailmorph/presets/sensitivity/sensitivity.toml``)::

    name = "sensitivity"
    [base]                          # any campaign spec (see tailmorph.campaign.spec)
    starts = ["zero"]
    configurations = { uniform = [1, 3], variable = [3] }
    targets = { count = 5 }
    [[variants]]
    name = "E25"                    # store file name and row label
    factor = "total effort E"       # which parameter the variant probes
    limits = { total_effort = 25.0 }      # any of: limits, collision, solver (tables merged into the base),
    # target_scale = 0.5, duration = 0.7, starts = "all"
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import pandas as pd

from ..dynamics.collision import CollisionGeometry
from ..model.config import Limits
from ..schema import DF, PVAL, STATISTIC
from ..targets import TargetError, scaled_target, with_duration
from ..trajopt.problem import Grid, parse_starts
from ..campaign.spec import CampaignSpec, SpecError, spec_from_toml_dict

VARIANT_KEYS = {"name", "factor", "limits", "collision", "solver", "target_scale", "duration", "starts"}


@dataclass(frozen=True)
class Variant:
    """The base campaign with one parameter changed (see the module docstring)."""

    name: str
    factor: str = "base"
    limits: tuple = ()
    collision: tuple = ()
    solver: tuple = ()
    target_scale: float = 1.0
    duration: float | None = None
    starts: tuple[str, ...] = ()

    def apply(self, base: CampaignSpec) -> CampaignSpec:
        """The campaign spec of this variant."""
        where = f"variant {self.name!r}"
        try:
            settings = base.settings.with_solver_overrides(dict(self.solver)).with_(
                limits=Limits.from_dict({**base.limits.to_dict(), **dict(self.limits)}),
                collision=CollisionGeometry(**{**base.collision.to_dict(), **dict(self.collision)}),
                starts=self.starts or base.starts,
            )
            spec = base.with_(name=f"{base.name}-{self.name}", settings=settings)
            targets, grid = spec.targets, spec.grid
            if self.target_scale != 1.0:
                targets = tuple(scaled_target(t, self.target_scale) for t in targets)
            if self.duration is not None:
                targets = tuple(with_duration(t, self.duration) for t in targets)
                grid = Grid(dt=grid.dt, duration=float(self.duration))
            return spec.with_(targets=targets, grid=grid)
        except (TargetError, ValueError, TypeError) as exc:
            raise SpecError(f"{where}: {exc}") from exc


@dataclass(frozen=True)
class SensitivityStudy:
    """A base campaign and its variants."""

    name: str
    base: CampaignSpec
    variants: tuple[Variant, ...] = field(default_factory=tuple)
    description: str = ""

    def specs(self) -> dict[str, CampaignSpec]:
        """``{variant name: campaign spec}``, in order."""
        return {v.name: v.apply(self.base) for v in self.variants}

    def store_path(self, folder: Path, variant: str) -> Path:
        return Path(folder) / f"{variant}.sqlite"


def _variant_from(d: dict, i: int) -> Variant:
    where = f"[[variants]] #{i + 1}"
    if not isinstance(d, dict) or "name" not in d:
        raise SpecError(f"{where}: a table with at least 'name' is required")
    unknown = set(d) - VARIANT_KEYS
    if unknown:
        raise SpecError(f"{where} ({d['name']!r}): unknown key(s) {sorted(unknown)}; known: {sorted(VARIANT_KEYS)}")
    where = f"{where} ({d['name']!r})"
    for key in ("limits", "collision", "solver"):
        if not isinstance(d.get(key, {}), dict):
            raise SpecError(f"{where}: {key} must be a table")
    for key in ("target_scale", "duration"):
        value = d.get(key)
        if value is not None and (isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0):
            raise SpecError(f"{where}: {key} must be a number > 0, got {value!r}")
    try:
        starts = parse_starts(d["starts"], f"{where} starts") if "starts" in d else ()
    except ValueError as exc:
        raise SpecError(str(exc)) from exc
    return Variant(name=str(d["name"]), factor=str(d.get("factor", "base")), limits=tuple(d.get("limits", {}).items()),
                   collision=tuple(d.get("collision", {}).items()), solver=tuple(d.get("solver", {}).items()),
                   target_scale=float(d.get("target_scale", 1.0)), duration=d.get("duration"), starts=starts)


def load_sensitivity(source: "str | Path" = "sensitivity") -> SensitivityStudy:
    """A sensitivity study from a TOML path or the name of a shipped one (``"sensitivity"``)."""
    path = Path(source)
    if path.suffix == ".toml" or path.exists():
        if not path.exists():
            raise SpecError(f"{path}: sensitivity file not found")
        text, base_dir = path.read_text(), path.parent
    else:
        res = resources.files("tailmorph").joinpath("presets", "sensitivity", f"{source}.toml")
        if not res.is_file():
            raise SpecError(f"{source!r} is neither a sensitivity file nor a shipped sensitivity study")
        text, base_dir = res.read_text(), Path(".")
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SpecError(f"{source}: not valid TOML ({exc})") from exc
    unknown = set(doc) - {"name", "description", "base", "variants"}
    if unknown:
        raise SpecError(f"{source}: unknown top-level key(s) {sorted(unknown)}; use name, description, base, variants")
    if "base" not in doc:
        raise SpecError(f"{source}: [base] (a campaign spec) is required")
    name = str(doc.get("name", Path(str(source)).stem))
    base = spec_from_toml_dict({"name": name, **doc["base"]}, base=base_dir, default_name=name)
    variants = tuple(_variant_from(d, i) for i, d in enumerate(doc.get("variants", [])))
    names = [v.name for v in variants]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup or not variants:
        raise SpecError(f"{source}: variants need unique names and at least one variant (duplicates: {dup})")
    study = SensitivityStudy(name, base, variants, str(doc.get("description", "")))
    study.specs()  # every variant must build now, not an hour in
    return study


def run_sensitivity(study: SensitivityStudy, folder: "str | Path", workers: int | None = None, scheduler=None,
                    progress: bool = True) -> dict[str, Path]:
    """Run (or resume) every variant's campaign into ``folder``; returns ``{variant: store path}``.

    Ctrl-C stops the whole study, not just the variant being solved: :class:`~tailmorph.campaign.interrupt.CampaignInterrupted`
    names that variant's store (every stored result is kept; the same call resumes).
    """
    from ..campaign.interrupt import CampaignInterrupted
    from ..campaign.runner import run_campaign

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    out = {}
    for name, spec in study.specs().items():
        path = study.store_path(folder, name)
        summary = run_campaign(spec, path, workers=workers, scheduler=scheduler, progress=progress)
        if summary.interrupted:
            raise CampaignInterrupted(path, summary.skipped + summary.ran, summary.total)
        out[name] = path
    return out


# ------------------------------------------------------------------ comparing
def headline(results: pd.DataFrame, lengths: pd.DataFrame) -> dict:
    """The headline findings of one variant's results (the quantities :func:`compare_variants` compares).

    ``gain_links_pct`` — mean tracking error of the longest uniform chain vs uniform 1, %;
    ``gain_variable_pct``, ``statistic`` (t), ``df``, ``pval`` — variable vs uniform at the largest n in
    both modes (paired t-test, % change of the mean); ``shortest_link``, ``longest_link`` —
    the position (1 = base) most often shortest / longest among the optimised lengths, with
    the fraction of targets; ``lengths`` — mean optimised lengths, m; ``effort_active`` — mean
    fraction of points where the total-effort limit is active (largest uniform chain).
    """
    from .findings import compute_findings

    f = compute_findings(results, lengths=lengths)
    by = f.by_links
    uni = by.loc[by["lengths_mode"] == "uniform"].sort_values("n_links")
    row: dict = {"n_kept": int(results["success"].sum()), "n_tasks": len(results)}
    if len(uni) >= 2:
        row["gain_links_pct"] = float(uni["pct_mean_vs_1"].iloc[-1])
        row["links_compared"] = f"uniform {int(uni['n_links'].iloc[-1])} vs 1"
        row["effort_active"] = float(uni["effort_limit_active"].iloc[-1])
    vu = f.variable_vs_uniform
    if len(vu):
        last = vu.sort_values("n_links").iloc[-1]
        row.update({"gain_variable_pct": float(last["pct_change"]), STATISTIC: float(last[STATISTIC]), DF: last[DF],
                    PVAL: float(last[PVAL]), "n_pairs": int(last["n_pairs"])})
    lp = f.length_pattern
    if len(lp):
        last_n = lp["n_links"].max()
        sub = lp.loc[lp["n_links"] == last_n].set_index("position")
        row["shortest_link"] = int(sub["frac_shortest"].idxmax())
        row["shortest_frac"] = float(sub["frac_shortest"].max())
        row["longest_link"] = int(sub["frac_longest"].idxmax())
        row["longest_frac"] = float(sub["frac_longest"].max())
        row["lengths"] = ", ".join(f"{x:.3f}" for x in sub["mean_length"])
    return row


def compare_variants(stores: dict[str, Path], study: SensitivityStudy | None = None) -> pd.DataFrame:
    """One row per variant: its factor, whether its campaign is ``complete``, and the :func:`headline` findings.

    Variants with no store yet are skipped; a store still running is listed with ``complete = False``
    (and left out of :func:`robustness`).
    """
    from ..campaign.load import load, load_lengths

    factors = {v.name: v.factor for v in study.variants} if study else {}
    expected = {name: spec.n_tasks for name, spec in study.specs().items()} if study else {}
    rows = []
    for name, path in stores.items():
        if not Path(path).exists():
            continue
        results = load(path)
        complete = len(results) == expected.get(name, len(results))
        rows.append({"variant": name, "factor": factors.get(name, ""), "complete": complete,
                     **headline(results, load_lengths(path))})
    return pd.DataFrame(rows)


def robustness(table: pd.DataFrame) -> pd.DataFrame:
    """Which headline findings hold in every variant: one row per finding with ``holds_in`` / ``of`` and a verdict.

    Only complete variants count (``complete`` column, when present).
    """
    if "complete" in table:
        table = table.loc[table["complete"].astype(bool)].reset_index(drop=True)
    checks = {
        "more links track better (uniform n vs 1 lowers the mean error)": table.get("gain_links_pct", pd.Series(dtype=float)) < 0,
        "optimised lengths track better than equal ones (mean change < 0)": table.get("gain_variable_pct", pd.Series(dtype=float)) < 0,
        "… and significantly (paired t, p < 0.05)": (table.get("gain_variable_pct", pd.Series(dtype=float)) < 0)
        & (table.get(PVAL, pd.Series(dtype=float)) < 0.05),
    }
    if "shortest_link" in table:
        mode = table["shortest_link"].mode().iloc[0]
        checks[f"link {int(mode)} is the one most often shortest"] = table["shortest_link"] == mode
    if "longest_link" in table:
        mode = table["longest_link"].mode().iloc[0]
        checks[f"link {int(mode)} is the one most often longest"] = table["longest_link"] == mode
    rows = []
    for finding, mask in checks.items():
        mask = mask.reindex(table.index).fillna(False).astype(bool)
        failing = table.loc[~mask, "variant"].tolist()
        rows.append({"finding": finding, "holds_in": int(mask.sum()), "of": len(table),
                     "verdict": "robust" if not failing else "depends on: " + ", ".join(failing)})
    return pd.DataFrame(rows)
