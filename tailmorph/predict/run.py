"""Predict a specimen's inertial-manoeuvring capability.

For each specimen: its skeletal design (:mod:`.design`) and an equal-length
tail with the same number of links, body plan and limits are solved over the
target set as a campaign (resumable store, same engines as
:mod:`tailmorph.campaign`). Predictions of several specimens can share one
store: the store's spec is **extended** with the new configurations (targets,
grid, starts, limits and solver must be the same as the store's).

Reported per specimen (:func:`summarise`):

* tracking error of the measured morphology and of the uniform tail: median and IQR, rad²·s;
* paired improvement over uniform on the targets both solved:
  mean of 100·(cost_uniform − cost_specimen)/cost_uniform (%, > 0 = the measured
  tail tracks better), and a paired t-test on the costs,
  :func:`~tailmorph.stats.ttest.paired_t` (uniform, specimen): ``statistic``
  (t), ``df`` (pairs − 1), ``pval``, so t > 0 also means the measured tail is better;
* max tip speed (median, m/s) and per-joint effort (mean over targets, N²·m²·s);
* rank among the specimens predicted in the same store *with the same mode,
  link count and body plan* (by mean improvement; 1 = best; only comparable
  predictions are ranked together).
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from ..campaign import CampaignSpec, Configuration, load, load_effort, run_campaign
from ..model.config import Limits
from ..schema import DF, PVAL, STATISTIC, TEST
from ..stats.paired import TTEST_REL
from ..stats.ttest import paired_t
from ..targets import default_targets
from ..trajopt.problem import START_KINDS, Grid, SolverOptions
from .design import PredictError, SkeletalDesign


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9._-]+", "_", str(text)).strip("_") or "specimen"


def config_names(sd: SkeletalDesign, body_tag: str | None) -> tuple[str, str]:
    """(specimen configuration name, matching uniform configuration name)."""
    mode = "pv" if sd.mode == "per-vertebra" else "k"
    spec_name = f"specimen-{_slug(sd.specimen)}-{mode}{sd.n_links}"
    uni = f"uniform-{sd.n_links}" if body_tag is None else f"uniform-{sd.n_links}-body-{_slug(body_tag)}"
    if body_tag is not None:
        spec_name += f"-body-{_slug(body_tag)}"
    return spec_name, uni


@dataclass(frozen=True)
class PredictionSettings:
    """Shared settings of a prediction campaign.

    ``torque_regularisation`` is the problems' regulariser (:class:`~tailmorph.trajopt.problem.Problem`);
    ``blas_threads`` the workers' BLAS thread count (a worker setting, outside the spec and its hash;
    None: each worker's ``$TAILMORPH_BLAS_THREADS`` or 1).
    """

    targets: int = 100
    starts: tuple[str, ...] = START_KINDS
    grid: Grid = Grid()
    limits: Limits = Limits()
    solver: SolverOptions = SolverOptions()
    torque_regularisation: float = 0.0
    blas_threads: int | None = None


def build_spec(designs: list[tuple[SkeletalDesign, str | None]], settings: PredictionSettings) -> CampaignSpec:
    configs = []
    seen = set()
    for sd, tag in designs:
        name, uni = config_names(sd, tag)
        configs.append(Configuration(name, sd.design, False, "explicit"))
        if uni not in seen:
            configs.append(Configuration.uniform(sd.n_links, body=sd.design.body, name=uni))
            seen.add(uni)
    return CampaignSpec(
        name="predict",
        description="tailmorph predict: measured morphologies vs equal-length tails",
        configurations=tuple(configs),
        targets=tuple(default_targets(range(settings.targets))),
        starts=tuple(settings.starts),
        grid=settings.grid,
        limits=settings.limits,
        solver=settings.solver,
        torque_regularisation=settings.torque_regularisation,
    )


def summarise(results: pd.DataFrame, effort: pd.DataFrame, config: str, uniform_config: str) -> dict:
    """Summary of one specimen configuration against its uniform counterpart (see module docstring)."""
    a = results[results.config == config].set_index("target")
    b = results[results.config == uniform_config].set_index("target")
    ok = a.success & b.reindex(a.index).success.fillna(False).astype(bool)
    pairs = a.index[ok.to_numpy()]
    out = {"config": config, "uniform_config": uniform_config, "targets": int(len(a)),
           "converged": int(a.success.sum()), "uniform_converged": int(b.success.sum()), "pairs": int(len(pairs))}

    def med_iqr(frame, col):
        x = frame.loc[frame.success, col].to_numpy(float)
        if x.size == 0:
            return float("nan"), float("nan")
        q1, q3 = np.percentile(x, [25, 75])
        return float(np.median(x)), float(q3 - q1)

    out["cost_median"], out["cost_iqr"] = med_iqr(a, "cost")
    out["uniform_cost_median"], out["uniform_cost_iqr"] = med_iqr(b, "cost")
    out["tip_speed_median"], _ = med_iqr(a, "tip_speed_max")
    out["uniform_tip_speed_median"], _ = med_iqr(b, "tip_speed_max")
    ca, cb = a.loc[pairs, "cost"].to_numpy(float), b.loc[pairs, "cost"].to_numpy(float)
    out["improvement_pct_mean"] = float(np.mean(100 * (cb - ca) / cb)) if len(pairs) else float("nan")
    test = paired_t(cb, ca)  # uniform − specimen: statistic > 0 when the measured morphology tracks better
    out.update({TEST: TTEST_REL, STATISTIC: test[STATISTIC], DF: test[DF], PVAL: test[PVAL]})
    for cfg, key in ((config, "joint_effort"), (uniform_config, "uniform_joint_effort")):
        e = effort[(effort.config == cfg) & effort.target.isin(pairs)]
        out[key] = e.groupby("joint")["effort"].mean().round(6).tolist()
    return out


def _peer_group(config: str) -> str:
    """Predictions are comparable when mode, link count and body tag agree: ``specimen-<id>-<mode><n>[-body-<tag>]``."""
    m = re.match(r"specimen-.+?-(pv|k)(\d+)(-body-.+)?$", config)
    if not m:
        return config
    return f"{m.group(1)}{m.group(2)}{'-own-body' if m.group(3) else ''}"


def rank_in_store(results: pd.DataFrame, effort: pd.DataFrame) -> pd.DataFrame:
    """Specimen configurations in the store with their mean improvement over their uniform tail.

    Columns: config, n_links, peer_group (mode + n + body kind), improvement_pct_mean,
    cost_median, rank (1 = best within its peer group; <NA> when it has no paired targets).
    """
    rows = []
    for cfg in sorted(c for c in results.config.unique() if str(c).startswith("specimen-")):
        n = int(results.loc[results.config == cfg, "n_links"].iloc[0])
        m = re.search(r"-body-(.+)$", cfg)
        uni = f"uniform-{n}" + (f"-body-{m.group(1)}" if m else "")
        if uni not in set(results.config):
            continue
        s = summarise(results, effort, cfg, uni)
        rows.append({"config": cfg, "n_links": n, "peer_group": _peer_group(cfg),
                     "improvement_pct_mean": s["improvement_pct_mean"], "cost_median": s["cost_median"]})
    df = pd.DataFrame(rows)
    if len(df):
        df["rank"] = (df.groupby("peer_group")["improvement_pct_mean"]
                      .rank(ascending=False, method="min", na_option="keep").astype("Int64"))
        df["peers"] = df.groupby("peer_group")["config"].transform("size")
        df = df.sort_values(["peer_group", "rank"])
    return df


def predict(
    designs: list[tuple[SkeletalDesign, str | None]],
    store: Path,
    out_dir: Path,
    settings: PredictionSettings = PredictionSettings(),
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool = True,
    synthetic: bool = False,
) -> dict:
    """Run the prediction campaign for ``designs`` and write URDFs and ``prediction.json`` to ``out_dir``."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    spec = build_spec(designs, settings)
    run_campaign(spec, store, workers=workers, scheduler=scheduler, progress=progress, extend=True,
                 blas_threads=settings.blas_threads)
    results, effort = load(store), load_effort(store)
    preds = []
    for sd, tag in designs:
        name, uni = config_names(sd, tag)
        s = summarise(results, effort, name, uni)
        if s["converged"] == 0:
            statuses = sorted(set(results.loc[results.config == name, "status"]))
            raise PredictError(
                f"specimen {sd.specimen}: no target converged ({statuses}). The body plan may make the problem "
                "infeasible: check --body-mass, --tail-mass, the torso dimensions and --tail-width, or use --links with fewer links"
            )
        urdf_path = out_dir / f"{name}.urdf"
        urdf_path.write_text(sd.design.to_urdf(name=name))
        from ..model.config import TailDesign

        uni_path = out_dir / f"{uni}.urdf"
        uni_path.write_text(TailDesign.uniform(sd.n_links, body=sd.design.body).to_urdf(name=uni))
        s.update(design_record(sd, urdf_path, uni_path))
        preds.append(s)
    ranking = rank_in_store(results, effort)
    for p in preds:
        r = ranking[ranking.config == p["config"]]
        p["rank_in_store"] = None if not len(r) or pd.isna(r["rank"].iloc[0]) else int(r["rank"].iloc[0])
        p["specimens_in_store"] = int(r["peers"].iloc[0]) if len(r) else 0
    ranking = ranking.astype(object).where(ranking.notna(), None)
    doc = {"store": str(store), "synthetic": bool(synthetic), "targets": settings.targets,
           "grid": settings.grid.to_dict(), "starts": list(settings.starts), "predictions": preds,
           "ranking": ranking.to_dict(orient="records")}
    (out_dir / "prediction.json").write_text(json.dumps(doc, indent=1, default=_json_default))
    return doc


def design_record(sd: SkeletalDesign, urdf: Path, uniform_urdf: Path) -> dict:
    """What ``prediction.json`` says of a predicted design: :meth:`SkeletalDesign.to_dict`, ``n_links`` and the URDFs."""
    return {**sd.to_dict(), "n_links": sd.n_links, "urdf": str(urdf), "uniform_urdf": str(uniform_urdf)}


def _json_default(x):
    if x is pd.NA:
        return None
    try:
        return float(x)
    except (TypeError, ValueError):
        return str(x)


def format_prediction(doc: dict) -> str:
    """Terminal table of a prediction document."""
    lines = []
    if doc.get("synthetic"):
        lines.append("NOTE: the specimen data are SYNTHETIC (generated, not measured).")
    lines.append("tracking error in rad²·s; improv.% = mean paired 100·(uniform − specimen)/uniform and t > 0: the measured tail is better;")
    lines.append("rank = among the specimens in this store with the same mode, link count and body plan (1 = best)")
    lines.append(f"{'specimen':<22}{'links':>6}{'cost median [IQR]':>26}{'uniform median [IQR]':>26}{'improv.%':>10}{'t':>8}{'p':>10}{'tip m/s':>9}{'rank':>7}")
    for p in doc["predictions"]:
        cost = f"{p['cost_median']:.4g} [{p['cost_iqr']:.3g}]"
        ucost = f"{p['uniform_cost_median']:.4g} [{p['uniform_cost_iqr']:.3g}]"
        rank = f"{p['rank_in_store']}/{p['specimens_in_store']}" if p.get("rank_in_store") else "-"
        lines.append(f"{p['specimen']:<22}{p['n_links']:>6}{cost:>26}{ucost:>26}{p['improvement_pct_mean']:>10.2f}"
                     f"{p[STATISTIC]:>8.2f}{p[PVAL]:>10.3g}{p['tip_speed_median']:>9.3g}{rank:>7}")
        lines.append(f"  grouping: {', '.join(p['grouping'][:12])}{' …' if len(p['grouping']) > 12 else ''}")
        lines.append(f"  lengths [m]: {', '.join(f'{l:.3f}' for l in p['lengths'][:12])}{' …' if len(p['lengths']) > 12 else ''}")
        lines.append(f"  converged {p['converged']}/{p['targets']} (uniform {p['uniform_converged']}), pairs {p['pairs']}; "
                     f"joint effort {', '.join(f'{e:.3g}' for e in p['joint_effort'][:8])}")
    return "\n".join(lines)

