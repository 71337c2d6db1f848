"""The ``tailmorph predict`` command.

Cheap by default (:data:`~.run.DEFAULT_TARGETS` targets × one ``zero`` start: the
command's own base settings, :func:`~.run.default_settings`, under ``--settings-file``
and the flags); the time estimate (:mod:`.estimate`) is printed before any solve;
Ctrl-C ends with return code 130 and the message of :mod:`.interrupt`.
"""

from __future__ import annotations

import re
import tomllib
from pathlib import Path
from typing import Optional

import typer

from ..model.config import BodyPlan, DesignError
from .settings_flags import settings_flags
from ..predict.design import PredictError, animal_body_plan, skeletal_design
from ..campaign.interrupt import EXIT_INTERRUPTED, CampaignInterrupted, interrupted_message, stored_of
from ..predict.lumped import LUMPED_LINKS
from ..predict.run import DEFAULT_STARTS, DEFAULT_TARGETS, default_settings

BODY_FIELDS = "torso_mass, torso_box, tail_mass, tail_box (and optionally tail_attachment)"


@settings_flags
def predict_command(
    file: Path = typer.Argument(..., help="Specimen spreadsheet (.xlsx or .csv, long or wide layout)."),
    specimen: Optional[list[str]] = typer.Option(None, "--specimen", "-s", help="Specimen id (repeatable)."),
    all_specimens: bool = typer.Option(False, "--all", help="Predict every specimen in FILE."),
    per_vertebra: bool = typer.Option(False, "--per-vertebra", help="One link per vertebra (the real morphology), "
                                      "solved in a joint-space basis: --basis smooth --modes 3 unless given."),
    links: Optional[int] = typer.Option(None, "--links", "-k", help="Lump the series into k contiguous links (equal vertebra counts)."),
    compare_links: Optional[int] = typer.Option(None, "--compare-links", help="With --per-vertebra: also predict the "
                                                "series lumped into K links (as --links K does; default 4, 0: not) "
                                                "and compare the two, target by target."),
    targets: int = typer.Option(DEFAULT_TARGETS, "--targets", help="Use the first K default targets (1-100); "
                                "--targets 100 --starts all is the study-scale run."),
    store: Optional[Path] = typer.Option(None, "--store", help="Results store (default: OUT/predict.sqlite); shared stores rank specimens."),
    out: Path = typer.Option(Path("reports/predict"), "-o", "--out", help="Output folder: prediction.json, URDFs, report."),
    workers: Optional[int] = typer.Option(None, "--workers", help="Local worker processes (default: the CPUs available)."),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", help="Dask scheduler tcp://HOST:PORT."),
    body_mass: Optional[float] = typer.Option(None, "--body-mass", help="Animal's torso mass, kg (own body plan; needs --tail-mass and --torso)."),
    tail_mass: Optional[float] = typer.Option(None, "--tail-mass", help="Animal's tail mass, kg."),
    torso: Optional[str] = typer.Option(None, "--torso", help="Torso box X,Y,Z (width,length,height), m."),
    tail_width: Optional[float] = typer.Option(None, "--tail-width", help="Tail cross-section side, m (default: study proportion)."),
    body_file: Optional[Path] = typer.Option(None, "--body-file", help=f"TOML with BodyPlan fields ({BODY_FIELDS}), SI units."),
    report: bool = typer.Option(True, "--report/--no-report", help="Execute the predict notebook into OUT."),
    allow_implausible: bool = typer.Option(False, "--allow-implausible", help="Keep lengths outside the plausible "
                                           "range for mammal caudal centra (see 'tailmorph specimens check'); refused by default."),
    settings_flags=None,
) -> None:
    """Predict the inertial-manoeuvring capability of measured tails against equal-length tails.

    Cheap by default: --targets 10 --starts zero (one start on each of 10 targets; the time estimate is
    printed before solving). The study-scale run is one flag pair away: --targets 100 --starts all.
    Ctrl-C keeps every stored solve: run the same command again to resume.
    """
    where = {}  # what the interrupt message needs once known: the store and the campaign
    try:
        _predict(file, specimen, all_specimens, per_vertebra, links, targets, store, out, workers, scheduler, body_mass,
                 tail_mass, torso, tail_width, body_file, report, settings_flags, where, allow_implausible, compare_links)
    except CampaignInterrupted as exc:
        _stop(exc.store, exc.done, exc.total, out)
    except KeyboardInterrupt:
        if "spec" not in where:
            typer.echo("interrupted (Ctrl-C) before any solve started: nothing was stored or written.", err=True)
            raise typer.Exit(code=EXIT_INTERRUPTED)
        _stop(where["store"], *stored_of(where["store"], where["spec"]), out)


def _stop(store: Path, done: int | None, total: int | None, out: Path) -> None:
    earlier = (out / "prediction.json").exists()
    unwritten = "No prediction.json or report was written from this partial run" + (
        f" ({out / 'prediction.json'} is an earlier run's, left as it was)." if earlier else ".")
    typer.echo(interrupted_message(store, done, total, unwritten), err=True)
    raise typer.Exit(code=EXIT_INTERRUPTED)


def read_body_file(path: Path) -> BodyPlan:
    """The body plan of ``--body-file``; ``typer.BadParameter`` naming the file and what is wrong with it."""
    from ..textfile import TextFileError, read_user_text

    try:
        doc = tomllib.loads(read_user_text(path, "a body file", f"a TOML text file with {BODY_FIELDS}"))
    except TextFileError as exc:
        raise typer.BadParameter(str(exc), param_hint="--body-file")
    except tomllib.TOMLDecodeError as exc:
        raise typer.BadParameter(f"{path}: not valid TOML ({exc})", param_hint="--body-file")
    if not doc:
        raise typer.BadParameter(f"{path}: no body-plan fields in it (only comments); give {BODY_FIELDS}", param_hint="--body-file")
    for key in ("torso_box", "tail_box", "tail_attachment"):
        if key in doc and not isinstance(doc[key], list):
            raise typer.BadParameter(f"{path}: {key} must be a list of 3 numbers X, Y, Z in m (e.g. {key} = [0.1, 0.3, 0.1]), "
                                     f"got {doc[key]!r}", param_hint="--body-file")
    try:
        return BodyPlan.from_dict(doc)
    except (DesignError, TypeError, ValueError) as exc:
        raise typer.BadParameter(f"{path}: {exc}", param_hint="--body-file")


def _predict(file, specimen, all_specimens, per_vertebra, links, targets, store, out, workers, scheduler, body_mass,
             tail_mass, torso, tail_width, body_file, report, settings_flags, where, allow_implausible, compare_links) -> None:
    import warnings

    from ..specimens import SpecimenError, is_synthetic, lengths_of, load_specimens
    from ..predict.run import PredictionSettings, build_spec, format_prediction, predict

    if not file.exists():
        raise typer.BadParameter(f"{file} does not exist", param_hint="FILE")
    if per_vertebra == (links is not None):
        raise typer.BadParameter("give exactly one of --per-vertebra or --links k", param_hint="--links")
    if compare_links is not None and (not per_vertebra or compare_links < 0):
        raise typer.BadParameter("--compare-links K needs --per-vertebra and K >= 0 (0: no comparison)",
                                 param_hint="--compare-links")
    if not 1 <= targets <= 100:
        raise typer.BadParameter(f"--targets must be between 1 and 100, got {targets}", param_hint="--targets")
    settings = settings_flags.resolve(base=default_settings(per_vertebra))  # the small files first: they fail fast
    file_body = read_body_file(body_file) if body_file is not None else None
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            df = load_specimens(file, allow_implausible=allow_implausible)
        except SpecimenError as exc:
            raise typer.BadParameter(f"{file}: {exc}", param_hint="FILE")
    for w in caught:  # an inferred unit or a value kept under --allow-implausible: the user must see it
        if issubclass(w.category, UserWarning):
            typer.echo(f"warning: {w.message}", err=True)
    available = sorted(df["specimen"].unique())
    if all_specimens:
        ids = available
    elif specimen:
        unknown = [s for s in specimen if s not in available]
        if unknown:
            raise typer.BadParameter(f"unknown specimen(s) {unknown}; available: {', '.join(available)}", param_hint="--specimen")
        ids = list(specimen)
    else:
        raise typer.BadParameter(f"give --specimen ID or --all; available: {', '.join(available)}", param_hint="--specimen")
    own_body = any(v is not None for v in (body_mass, tail_mass, torso)) or file_body is not None
    designs, series = [], []  # series: (specimen, lengths mm, body, tag) of each design, for the lumped comparison
    for sid in ids:
        mm = lengths_of(df, sid)
        body, tag = BodyPlan(), None
        try:
            if file_body is not None:
                body, tag = file_body, sid
            elif own_body:
                if body_mass is None or tail_mass is None or torso is None:
                    raise PredictError("the animal's own body plan needs --body-mass, --tail-mass and --torso X,Y,Z")
                box = tuple(float(x) for x in torso.split(","))
                body, tag = animal_body_plan(mm, body_mass, tail_mass, box, tail_width), sid
            designs.append((skeletal_design(sid, mm, links=links, per_vertebra=per_vertebra, body=body), tag))
            series.append((sid, mm, body, tag))
        except (PredictError, DesignError, ValueError) as exc:
            raise typer.BadParameter(str(exc), param_hint="--links" if "link" in str(exc) else "--body-mass")
    store = store or out / "predict.sqlite"
    from ..campaign import SpecMismatch, StoreError

    prediction = PredictionSettings(targets=targets, settings=settings, blas_threads=settings_flags.blas_threads)
    where.update(store=store, spec=build_spec(designs, prediction))
    try:
        doc = predict(designs, store, out, prediction, workers=workers, scheduler=scheduler, synthetic=is_synthetic(df),
                      announce=lambda estimate: typer.echo(estimate.text()))
    except SpecMismatch as exc:
        raise typer.BadParameter(f"{exc}\nWith predict: give the --targets, --starts and other settings the store was "
                                 "made with (a store made with an earlier tailmorph's defaults needs --targets 100 "
                                 "--starts all), or another --store.", param_hint="--store")
    except StoreError as exc:
        raise typer.BadParameter(str(exc), param_hint="--store")
    except PredictError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(code=2)
    typer.echo(format_prediction(doc))
    k = (LUMPED_LINKS if compare_links is None else compare_links) if per_vertebra else 0
    if k:
        _beside_lumped(doc, series, k, store, out, prediction, settings_flags.resolve, workers, scheduler,
                       is_synthetic(df))
    typer.echo(f"wrote {out / 'prediction.json'}")
    if report:
        _report(file, store, out)


def _beside_lumped(doc, series, k, store, out, prediction, resolve, workers, scheduler, synthetic) -> None:
    """The per-vertebra prediction ``doc`` beside the same series lumped into ``k`` links (:mod:`tailmorph.predict.lumped`):
    run that prediction in its own store, add the comparison to ``doc`` and rewrite ``prediction.json``."""
    from ..campaign import SpecMismatch, StoreError, load
    from ..predict.lumped import compare_with_lumped, in_words, lumped_paths, lumped_settings
    from ..predict.run import PredictionSettings, build_spec, config_names, predict, write_prediction

    designs, pv_names = [], []
    for (sid, mm, body, tag), p in zip(series, doc["predictions"]):
        try:
            designs.append((skeletal_design(sid, mm, links=k, body=body), tag))
            pv_names.append((sid, p["config"]))
        except (PredictError, DesignError, ValueError) as exc:  # e.g. more links than vertebrae
            typer.echo(f"warning: no comparison of {sid} with {k} lumped links: {exc}", err=True)
    if not designs:
        return
    lumped_store, lumped_out = lumped_paths(store, out, k)
    settings = PredictionSettings(targets=prediction.targets, settings=lumped_settings(resolve),
                                  blas_threads=prediction.blas_threads)
    typer.echo(f"the same series lumped into {k} links (as --links {k} with the same flags) -> {lumped_store}")
    try:
        predict(designs, lumped_store, lumped_out, settings, workers=workers, scheduler=scheduler, synthetic=synthetic,
                announce=lambda estimate: typer.echo(estimate.text()))
    except (PredictError, SpecMismatch, StoreError) as exc:  # the per-vertebra answer stands, written; said so
        typer.echo(f"warning: no comparison with {k} lumped links ({lumped_store}): {exc}", err=True)
        return
    except KeyboardInterrupt as exc:  # the per-vertebra prediction.json is written (without the comparison)
        done = (exc.done, exc.total) if isinstance(exc, CampaignInterrupted) else stored_of(lumped_store, build_spec(designs, settings))
        typer.echo(interrupted_message(lumped_store, *done, f"The per-vertebra prediction is written ({out / 'prediction.json'}), "
                                       "without the comparison with lumped links: run the same command again to add it."), err=True)
        raise typer.Exit(code=EXIT_INTERRUPTED)
    pairs = [(sid, name, config_names(sd, tag)[0]) for (sid, name), (sd, tag) in zip(pv_names, designs)]
    comparison = compare_with_lumped(load(store), load(lumped_store), pairs)
    doc["lumped"] = {"links": k, "store": str(lumped_store), "prediction": str(lumped_out / "prediction.json"),
                     "comparison": comparison, "in_words": [in_words(r, k) for r in comparison]}
    for line in doc["lumped"]["in_words"]:
        typer.echo(line + ".")
    write_prediction(doc, out)


def _report(file: Path, store: Path, out: Path) -> None:
    from ..reports.runner import execute_notebook

    stopped = ("interrupted (Ctrl-C) while writing the report: prediction.json is complete; run the same command "
               "again to redo the report (every solve is stored, none is repeated).")
    try:
        run = execute_notebook("predict", {"store": str(store), "specimens": str(file), "out_dir": str(out),
                                           "preset": "predict", "prediction": str(out / "prediction.json")}, out)
    except KeyboardInterrupt:
        typer.echo(stopped, err=True)
        raise typer.Exit(code=EXIT_INTERRUPTED)
    if not run.ok and str(run.error).startswith("KeyboardInterrupt"):  # the kernel got the Ctrl-C first
        typer.echo(stopped, err=True)
        raise typer.Exit(code=EXIT_INTERRUPTED)
    typer.echo(f"report: {run.html}" if run.ok else f"report FAILED: {run.error}")
    if not run.ok:
        raise typer.Exit(code=1)


def _say_default(command, name: str, shown: str) -> None:
    """Make the help of settings flag ``name`` of ``command`` show this command's own default ``shown``
    (the flags' help states ProblemSettings' defaults; predict starts from :func:`~.run.default_settings`)."""
    option = command.__signature__.parameters[name].default
    option.help = re.sub(r"\\\[default: [^\]]*\]", lambda _: f"\\[default here: {shown}; the study's: all]", option.help)


_say_default(predict_command, "starts", ",".join(DEFAULT_STARTS))
