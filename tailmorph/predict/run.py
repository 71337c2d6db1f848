"""Predict a specimen's inertial-manoeuvring capability.

For each specimen: its skeletal design (:mod:`.design`) and an equal-length
tail with the same number of links, body plan and limits are solved over the
target set as a campaign (resumable store, same engines as
:mod:`tailmorph.campaign`). Predictions of several specimens can share one
store: the store's spec is **extended** with the new configurations (grid,
starts, limits and solver must be the same as the store's), and a prediction
can be grown to more targets in the same store (``--targets 3``, then
``--targets 10`` solves only the 7 new targets of every tail).

Reported per specimen (:func:`summarise`):

* tracking error of the measured morphology and of the uniform tail: median and IQR, rad²·s;
* paired improvement over uniform on the targets both solved:
  mean of 100·(cost_uniform − cost_specimen)/cost_uniform (%, > 0 = the measured
  tail tracks better) with its 95 % t interval over targets (``improvement_pct_ci_low``,
  ``_high``; :mod:`.words`), and a paired t-test on the costs,
  :func:`~tailmorph.stats.ttest.paired_t` (uniform, specimen): ``statistic``
  (t), ``df`` (pairs − 1), ``pval``, so t > 0 also means the measured tail is better;
* max tip speed (median, m/s) and per-joint effort (mean over targets, N²·m²·s);
* rank among the specimens predicted in the same store *with the same mode,
  link count and body plan* (by mean improvement; 1 = best; only comparable
  predictions are ranked together).

Each record also says all that in words (``in_words``: the answer, a caution below 10
pairs, the scaling, the rank; :mod:`.words`), with the units of its numbers in the
document's ``units``. Ctrl-C during the campaign raises
:class:`~.interrupt.CampaignInterrupted` (a ``KeyboardInterrupt``) before anything is
written; every stored result stays and the same call resumes.

Each prediction configuration carries what it is as data, in its
:attr:`~tailmorph.campaign.spec.Configuration.labels` (stored with the spec,
not hashed): ``role`` (``specimen`` or ``uniform``), ``specimen`` (its id),
``grouping`` (``per-vertebra`` or ``lumped``), ``body`` (``study`` or ``own``)
and ``uniform`` (the name of its equal-length counterpart). The tables group
by those labels; configuration names are only ids.
"""

from __future__ import annotations

import json
import os
import re
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable

import numpy as np
import pandas as pd
from ..campaign import CampaignSpec, Configuration, load, load_effort, run_campaign
from ..model.basis import ChainModel
from ..model.config import TailDesign
from ..schema import DF, PVAL, STATISTIC, TEST
from ..stats.paired import TTEST_REL
from ..stats.ttest import paired_t
from ..targets import default_targets
from ..trajopt.settings import CarriesSettings, ProblemSettings, merge_settings
from ..model.urdf import design_to_urdf
from .design import PredictError, SkeletalDesign
from .estimate import RunEstimate, estimate_run
from ..campaign.interrupt import CampaignInterrupted, stored_keys
from .terminal import format_prediction
from .words import CI_LEVEL, CI_METHOD, DEFINITION, UNITS, improvement_ci, in_words, paired_pct, verdict

__all__ = ["DEFAULT_STARTS", "DEFAULT_TARGETS", "PredictionSettings", "build_spec", "default_settings", "config_names", "configurations", "format_prediction", "predict",
           "rank_in_store", "summarise"]


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9._-]+", "_", str(text)).strip("_") or "specimen"


def config_names(sd: SkeletalDesign, body_tag: str | None) -> tuple[str, str]:
    """(specimen configuration name, matching uniform configuration name): unique ids, never parsed."""
    mode = "pv" if sd.mode == "per-vertebra" else "k"
    spec_name = f"specimen-{_slug(sd.specimen)}-{mode}{sd.n_links}"
    uni = f"uniform-{sd.n_links}" if body_tag is None else f"uniform-{sd.n_links}-body-{_slug(body_tag)}"
    if body_tag is not None:
        spec_name += f"-body-{_slug(body_tag)}"
    return spec_name, uni


def configurations(sd: SkeletalDesign, body_tag: str | None) -> tuple[Configuration, Configuration]:
    """(the measured design's configuration, its equal-length counterpart), each with its labels."""
    name, uni = config_names(sd, body_tag)
    body = "study" if body_tag is None else "own"
    grouping = "per-vertebra" if sd.mode == "per-vertebra" else "lumped"
    specimen = Configuration(name, sd.design, False, "explicit", labels=(
        ("role", "specimen"), ("specimen", str(sd.specimen)), ("grouping", grouping), ("body", body), ("uniform", uni)))
    uniform = Configuration(uni, TailDesign.uniform(sd.n_links, body=sd.design.body), False, "uniform",
                            labels=(("role", "uniform"), ("body", body)))
    return specimen, uniform


#: A prediction's cheap default: the first 10 default targets, ...
DEFAULT_TARGETS = 10
#: ... one ``zero`` start each (``--targets 100 --starts all`` is the study-scale run).
DEFAULT_STARTS = ("zero",)


#: The joint-space basis of a per-vertebra prediction unless told otherwise (``--basis``, ``--modes``):
#: three smooth curvature modes per plane (docs/model.md, "Long chains": the full model of 20–40 joints does
#: not converge in hours; three modes were measured to converge in minutes at n = 20–30).
PER_VERTEBRA_CHAIN = ChainModel("smooth", 3)


#: Wall-time limit per start of a per-vertebra prediction unless told otherwise (``--max-wall-time``), s: the
#: 22-vertebra dolphin in the smooth basis took 8–10 min per start on this shared 2-core machine under load
#: (2026-12-18), and one of its first three targets hit the default 600 s.
PER_VERTEBRA_WALL_TIME = 1800.0


def default_settings(per_vertebra: bool = False) -> ProblemSettings:
    """The problem settings of a prediction unless told otherwise: the defaults with :data:`DEFAULT_STARTS`, and
    for ``per_vertebra`` the basis :data:`PER_VERTEBRA_CHAIN`, the tail kept clear of itself (``self_collision``:
    20–40 joints of ±60° can curl a tail through itself, and the first dolphin answer without the rows did) and
    :data:`PER_VERTEBRA_WALL_TIME` per start."""
    settings = ProblemSettings(starts=DEFAULT_STARTS)
    if not per_vertebra:
        return settings
    return settings.with_(chain=PER_VERTEBRA_CHAIN, collision=replace(settings.collision, self_collision=True)).with_settings(
        max_wall_time=PER_VERTEBRA_WALL_TIME)


@dataclass(frozen=True, init=False)
class PredictionSettings(CarriesSettings):
    """Shared settings of a prediction campaign: the target count and the problems' :class:`ProblemSettings`.

    ``PredictionSettings(targets=10, settings=None, blas_threads=None, **settings_attributes)``: the
    settings' attributes (``limits``, ``grid``, ``solver``, ``starts`` …) may be given directly.
    ``targets``: the first K default targets (default :data:`DEFAULT_TARGETS`); ``settings``
    default :func:`default_settings` (one zero start); ``blas_threads`` the workers' BLAS thread count (a
    worker setting, outside the spec and its hash; None: each worker's ``$TAILMORPH_BLAS_THREADS`` or 1).
    """

    targets: int
    settings: ProblemSettings
    blas_threads: int | None

    def __init__(self, targets: int = DEFAULT_TARGETS, settings: ProblemSettings | None = None,
                 blas_threads: int | None = None, **settings_attributes) -> None:
        object.__setattr__(self, "targets", int(targets))
        base = settings if settings is not None else default_settings()
        object.__setattr__(self, "settings", merge_settings(base, settings_attributes, "PredictionSettings"))
        object.__setattr__(self, "blas_threads", blas_threads)


def build_spec(designs: list[tuple[SkeletalDesign, str | None]], settings: PredictionSettings) -> CampaignSpec:
    configs: dict[str, Configuration] = {}
    for sd, tag in designs:
        for c in configurations(sd, tag):
            configs.setdefault(c.name, c)
    return CampaignSpec(
        name="predict",
        description="tailmorph predict: measured morphologies vs equal-length tails",
        configurations=tuple(configs.values()),
        targets=tuple(default_targets(range(settings.targets))),
        settings=settings.settings,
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
    improvement = paired_pct(cb, ca)
    out["improvement_pct_mean"] = float(np.mean(improvement)) if len(pairs) else float("nan")
    out.update(improvement_ci(improvement, CI_LEVEL))
    out["verdict"] = verdict(out["improvement_pct_mean"])
    test = paired_t(cb, ca)  # uniform − specimen: statistic > 0 when the measured morphology tracks better
    out.update({TEST: TTEST_REL, STATISTIC: test[STATISTIC], DF: test[DF], PVAL: test[PVAL]})
    for cfg, key in ((config, "joint_effort"), (uniform_config, "uniform_joint_effort")):
        e = effort[(effort.config == cfg) & effort.target.isin(pairs)]
        out[key] = e.groupby("joint")["effort"].mean().round(6).tolist()
    return out


def legacy_labels(config: Configuration) -> Configuration:
    """A configuration of a prediction store written before labels (its name was the only record of what it
    is: ``specimen-<id>-<pv|k><n>[-body-<tag>]``) with the labels :func:`configurations` gives today."""
    if config.labels or not config.name.startswith(("specimen-", "uniform-")):
        return config
    m = re.match(r"specimen-(.+?)-(pv|k)(\d+)(-body-(.+))?$", config.name)
    if m:
        uni = f"uniform-{m.group(3)}" + (f"-body-{m.group(5)}" if m.group(4) else "")
        labels = (("role", "specimen"), ("specimen", m.group(1)), ("grouping", "per-vertebra" if m.group(2) == "pv" else "lumped"),
                  ("body", "own" if m.group(4) else "study"), ("uniform", uni))
    else:
        labels = (("role", "uniform"), ("body", "own" if "-body-" in config.name else "study"))
    return replace(config, labels=labels)


def peer_group(config: Configuration) -> str:
    """Predictions are comparable when grouping, link count and body kind agree, e.g. ``"lumped 4, study body"``."""
    return f"{config.label('grouping')} {config.n_links}, {config.label('body')} body"


def prediction_configurations(spec: CampaignSpec) -> list[Configuration]:
    """The measured-design configurations of a prediction store's spec (labelled; legacy names read by
    :func:`legacy_labels`)."""
    labelled = [legacy_labels(c) for c in spec.configurations]
    return [c for c in labelled if c.label("role") == "specimen"]


def rank_in_store(results: pd.DataFrame, effort: pd.DataFrame, spec: CampaignSpec) -> pd.DataFrame:
    """Specimen configurations of ``spec`` (the store's) with their mean improvement over their uniform tail.

    Columns: config, n_links, peer_group (grouping + n + body kind), improvement_pct_mean,
    cost_median, rank (1 = best within its peer group; <NA> when it has no paired targets).
    """
    rows = []
    stored = set(results.config)
    for c in sorted(prediction_configurations(spec), key=lambda c: c.name):
        uni = c.label("uniform")
        if c.name not in stored or uni not in stored:
            continue
        s = summarise(results, effort, c.name, uni)
        rows.append({"config": c.name, "n_links": c.n_links, "peer_group": peer_group(c),
                     "improvement_pct_mean": s["improvement_pct_mean"], "cost_median": s["cost_median"]})
    df = pd.DataFrame(rows, columns=["config", "n_links", "peer_group", "improvement_pct_mean", "cost_median"])
    if len(df):
        df["rank"] = (df.groupby("peer_group")["improvement_pct_mean"]
                      .rank(ascending=False, method="min", na_option="keep").astype("Int64"))
        df["peers"] = df.groupby("peer_group")["config"].transform("size")
        df = df.sort_values(["peer_group", "rank"])
    else:
        df = df.assign(rank=pd.Series(dtype="Int64"), peers=pd.Series(dtype=int))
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
    announce: Callable[[RunEstimate], None] | None = None,
) -> dict:
    """Run the prediction campaign for ``designs`` and write URDFs and ``prediction.json`` to ``out_dir``.

    ``announce(estimate)`` is called with the :class:`~.estimate.RunEstimate` before any solve (the CLI
    prints it). Ctrl-C raises :class:`~tailmorph.campaign.interrupt.CampaignInterrupted` and writes nothing; the stored
    results stay and the same call resumes.
    """
    from ..campaign.runner import default_workers

    out_dir = Path(out_dir)
    spec = build_spec(designs, settings)
    estimate = estimate_run(spec, stored_keys(store) or set(), None if scheduler is not None else (workers or default_workers()))
    if announce is not None:
        announce(estimate)
    summary = run_campaign(spec, store, workers=workers, scheduler=scheduler, progress=progress, extend=True,
                           blas_threads=settings.blas_threads)
    if summary.interrupted:
        raise CampaignInterrupted(store, summary.skipped + summary.ran, summary.total)
    results, effort = load(store), load_effort(store)
    preds, bodies = [], {}
    for sd, tag in designs:
        name, uni = config_names(sd, tag)
        s = summarise(results, effort, name, uni)
        if s["converged"] == 0:
            statuses = sorted(set(results.loc[results.config == name, "status"]))
            if not statuses:  # nothing stored: the workers did not run (their error is above), not an infeasible body
                raise PredictError(f"specimen {sd.specimen}: no result was stored ({summary.lost} task(s) lost by the "
                                   "workers; see the messages above). Run the same command again to retry them.")
            raise PredictError(
                f"specimen {sd.specimen}: no target converged ({statuses}). The body plan may make the problem "
                "infeasible: check --body-mass, --tail-mass, the torso dimensions and --tail-width, or use --links with fewer links"
            )
        s.update(design_record(sd, out_dir / f"{name}.urdf", out_dir / f"{uni}.urdf"))
        bodies[name] = "study" if tag is None else "own"
        preds.append(s)
    from ..campaign.store import Store

    with Store.open(store) as st:
        ranking = rank_in_store(results, effort, st.spec())
    for p in preds:
        r = ranking[ranking.config == p["config"]]
        p["rank_in_store"] = None if not len(r) or pd.isna(r["rank"].iloc[0]) else int(r["rank"].iloc[0])
        p["specimens_in_store"] = int(r["peers"].iloc[0]) if len(r) else 0
        p["peer_group"] = str(r["peer_group"].iloc[0]) if len(r) else None
        p["in_words"] = in_words(p, bodies[p["config"]])
    ranking = ranking.astype(object).where(ranking.notna(), None)
    doc = {"store": str(store), "synthetic": bool(synthetic), "targets": settings.targets,
           "grid": settings.grid.to_dict(), "starts": list(settings.starts), "predictions": preds,
           "ranking": ranking.to_dict(orient="records"), "units": UNITS, "ci_method": CI_METHOD,
           "definition": DEFINITION, "estimate": estimate.to_dict(), "chain": settings.chain.to_dict()}
    out_dir.mkdir(parents=True, exist_ok=True)
    for (sd, tag), p in zip(designs, preds):
        _write(Path(p["urdf"]), design_to_urdf(sd.design, name=p["config"]))
        _write(Path(p["uniform_urdf"]), design_to_urdf(TailDesign.uniform(sd.n_links, body=sd.design.body), name=p["uniform_config"]))
    write_prediction(doc, out_dir)
    return doc


def write_prediction(doc: dict, out_dir: Path) -> Path:
    """Write ``doc`` as ``out_dir/prediction.json`` (whole or not at all); its path."""
    path = Path(out_dir) / "prediction.json"
    _write(path, json.dumps(doc, indent=1, default=_json_default))
    return path


def _write(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` whole or not at all (a temporary file renamed over it): Ctrl-C leaves no half file."""
    tmp = path.with_name(f".{path.name}.part")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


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
