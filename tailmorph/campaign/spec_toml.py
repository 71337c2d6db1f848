"""Read a :class:`~.spec_model.CampaignSpec` from TOML: a file, a shipped preset or a parsed document.

The TOML layout is documented in :mod:`.spec`.
"""

from __future__ import annotations

import json
import tomllib
from importlib import resources
from pathlib import Path

from ..model.config import BodyPlan, DesignError
from ..targets import TargetError, default_targets, load_targets_csv, target_from_dict
from ..textfile import TextFileError, read_user_text
from ..trajopt.settings import TOML_KEYS, parse_starts, settings_from_tables

from .spec_model import CampaignSpec, Configuration, SpecError


def _section(doc: dict, name: str) -> dict:
    s = doc.get(name, {})
    if not isinstance(s, dict):
        raise SpecError(f"[{name}] must be a table, got {s!r}")
    return s


def _int_list(value, where: str) -> list[int]:
    if isinstance(value, int) and not isinstance(value, bool):
        value = [value]
    if not isinstance(value, list) or not all(isinstance(v, int) and not isinstance(v, bool) for v in value):
        raise SpecError(f"{where} must be a list of integers, got {value!r}")
    return value


def _targets_from(sec: dict, base: Path) -> tuple:
    given = [k for k in ("ids", "count", "files", "json") if k in sec]
    unknown = set(sec) - {"ids", "count", "files", "json", "units"}
    if unknown:
        raise SpecError(f"[targets]: unknown key(s) {sorted(unknown)}; use one of ids, count, files, json")
    if len(given) != 1:
        raise SpecError(f"[targets]: give exactly one of ids, count, files, json (got {given or 'none'})")
    kind = given[0]
    try:
        if kind == "ids":
            return tuple(default_targets(_int_list(sec["ids"], "[targets] ids")))
        if kind == "count":
            n = sec["count"]
            if not isinstance(n, int) or n < 1:
                raise SpecError(f"[targets] count must be an integer >= 1, got {n!r}")
            return tuple(default_targets(range(n)))
        if kind == "files":
            files = sec["files"] if isinstance(sec["files"], list) else [sec["files"]]
            return tuple(
                load_targets_csv(base / f, units=sec.get("units"), target_id=i) for i, f in enumerate(files)
            )
        path = base / sec["json"]
        if not path.exists():
            raise SpecError(f"[targets] json: {path} not found")
        doc = json.loads(path.read_text())
        items = doc["targets"] if isinstance(doc, dict) else doc
        return tuple(target_from_dict(t) for t in items)
    except TargetError as exc:
        raise SpecError(f"[targets] {kind}: {exc}") from exc


def _with_overrides(configs: list[Configuration], overrides: dict) -> list[Configuration]:
    """Apply ``[configurations.overrides."<name>"]`` tables (``starts``, ``solver``) to the named configurations."""
    if not isinstance(overrides, dict):
        raise SpecError(f"[configurations.overrides] must be a table of configuration names, got {overrides!r}")
    names = [c.name for c in configs]
    for name, over in overrides.items():
        where = f"[configurations.overrides.{name!r}]"
        if name not in names:
            raise SpecError(f"{where}: no configuration {name!r}; the spec has {names}")
        if not isinstance(over, dict) or set(over) - {"starts", "solver"}:
            raise SpecError(f"{where}: give a table with 'starts' and/or 'solver', got {over!r}")
        try:
            starts = parse_starts(over["starts"], f"{where} starts") if "starts" in over else ()
        except ValueError as exc:
            raise SpecError(str(exc)) from exc
        solver = over.get("solver", {})
        if not isinstance(solver, dict):
            raise SpecError(f"{where} solver must be a table of flat solver settings, got {solver!r}")
        i = names.index(name)
        configs[i] = configs[i].with_overrides(starts, solver)
    return configs


def spec_from_toml_dict(doc: dict, base: Path | str = ".", default_name: str = "campaign") -> CampaignSpec:
    """Build a :class:`CampaignSpec` from a parsed TOML document (see the module docstring)."""
    base = Path(base)
    known = {"name", "description", "configurations", "targets", "body", "refine", *TOML_KEYS}
    unknown = set(doc) - known
    if unknown:
        raise SpecError(f"unknown top-level key(s) {sorted(unknown)}; known: {sorted(known)}")
    try:
        body = BodyPlan.from_dict(_section(doc, "body"))
        settings = settings_from_tables(doc)
    except (DesignError, ValueError, TypeError) as exc:
        raise SpecError(f"spec: {exc}") from exc

    conf = _section(doc, "configurations")
    unknown = set(conf) - {"uniform", "variable", "designs", "overrides"}
    if unknown:
        raise SpecError(f"[configurations]: unknown key(s) {sorted(unknown)}; use uniform, variable, designs, overrides")
    configs: list[Configuration] = []
    try:
        configs += [Configuration.uniform(n, body) for n in _int_list(conf.get("uniform", []), "[configurations] uniform")]
        configs += [Configuration.variable(n, body) for n in _int_list(conf.get("variable", []), "[configurations] variable")]
    except DesignError as exc:
        raise SpecError(f"[configurations]: {exc}") from exc
    for i, d in enumerate(conf.get("designs", [])):
        where = f"[[configurations.designs]] #{i + 1}"
        d = dict(d)
        allowed = {"name", "lengths", "proportions", "urdf", "body", "variable_lengths", "lengths_mode"}
        if set(d) - allowed:
            raise SpecError(f"{where}: unknown key(s) {sorted(set(d) - allowed)}; known: {sorted(allowed)}")
        if "name" not in d:
            raise SpecError(f"{where}: 'name' is required (it is the configuration id in the results)")
        if "urdf" in d:
            if {"lengths", "proportions", "body"} & set(d):
                raise SpecError(f"{where}: 'urdf' gives lengths and body plan; do not combine it with lengths, proportions or body")
            from ..model.urdf import design_from_urdf

            path = Path(base) / d["urdf"]
            try:
                design = design_from_urdf(path.read_text(), source=str(path))
            except OSError as exc:
                raise SpecError(f"{where} ({d['name']!r}): cannot read {path} ({exc})") from exc
            except DesignError as exc:
                raise SpecError(f"{where} ({d['name']!r}): {exc}") from exc
            configs.append(Configuration(d["name"], design, bool(d.get("variable_lengths", False)), d.get("lengths_mode", "")))
            continue
        try:
            dbody = BodyPlan.from_dict({**body.to_dict(), **d.get("body", {})}) if d.get("body") else body
            configs.append(
                Configuration.explicit(
                    d["name"], d.get("lengths"), dbody, d.get("proportions"), d.get("variable_lengths", False), d.get("lengths_mode", "")
                )
            )
        except DesignError as exc:
            raise SpecError(f"{where} ({d['name']!r}): {exc}") from exc

    configs = _with_overrides(configs, conf.get("overrides", {}))
    if "targets" not in doc:
        raise SpecError("[targets] is required (ids, count, files or json)")
    targets = _targets_from(_section(doc, "targets"), base)
    return CampaignSpec(
        name=str(doc.get("name", default_name)),
        description=str(doc.get("description", "")),
        configurations=tuple(configs),
        targets=targets,
        settings=settings,
        **_refine_from(_section(doc, "refine")),
    )


def _refine_from(sec: dict) -> dict:
    """``[refine] targets = [...], factor = 2`` → CampaignSpec keyword arguments."""
    unknown = set(sec) - {"targets", "factor"}
    if unknown:
        raise SpecError(f"[refine]: unknown key(s) {sorted(unknown)}; use targets, factor")
    out = {"refine_targets": tuple(_int_list(sec.get("targets", []), "[refine] targets"))}
    if "factor" in sec:
        out["refine_factor"] = sec["factor"]
    return out


def preset_path(name: str):
    """The shipped preset ``name`` (a ``importlib.resources`` traversable)."""
    return resources.files("tailmorph").joinpath("presets", f"{name}.toml")


def list_presets() -> list[str]:
    return sorted(p.name[:-5] for p in resources.files("tailmorph").joinpath("presets").iterdir() if p.name.endswith(".toml"))


#: Top-level tables an extending spec replaces whole (a campaign's designs and targets are not merged); its other
#: tables merge key by key over the base's, and its top-level keys replace the base's. ``name`` and ``description``
#: are never inherited.
REPLACED_WHOLE = ("configurations", "targets")


def _read_doc(spec: "str | Path") -> tuple[dict, Path, str]:
    """The parsed TOML of a spec file or preset, the folder its relative paths are read from, and its default name."""
    path = Path(spec)
    if path.suffix == ".toml" or path.exists():
        if not path.exists():
            raise SpecError(f"{path}: spec file not found (presets: {', '.join(list_presets())})")
        try:
            text = read_user_text(path, "a campaign spec", f"a TOML text file (layout: the README's Campaigns section) or a preset name "
                                  f"({', '.join(list_presets())})")
        except TextFileError as exc:
            raise SpecError(str(exc)) from None
        base, name = path.parent, path.stem
    else:
        res = preset_path(str(spec))
        if not res.is_file():
            raise SpecError(f"{spec!r} is neither a spec file nor a preset; presets: {', '.join(list_presets())}")
        text, base, name = res.read_text(encoding="utf-8"), Path("."), str(spec)
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SpecError(f"{spec}: not valid TOML ({exc})") from exc
    if not doc:
        raise SpecError(f"{spec}: no tables or keys in it (only comments); a spec needs at least [targets] and [configurations]")
    return doc, base, name


def _resolved(doc: dict, base: Path, where: str, seen: tuple = ()) -> dict:
    """``doc`` with its ``extends`` (a preset name, or a ``.toml`` spec file relative to ``base``) resolved: the base spec's
    document with this one's keys over it (:data:`REPLACED_WHOLE`). Relative paths in either are read from ``base``."""
    if "extends" not in doc:
        return doc
    parent = doc["extends"]
    if not isinstance(parent, str) or not parent:
        raise SpecError(f"{where}: extends must be a preset name or a spec file, got {parent!r}")
    target = str(base / parent) if parent.endswith(".toml") else parent  # a spec file, else a preset name
    if target in seen:
        raise SpecError(f"{where}: extends {parent!r} makes a circle ({' -> '.join((*seen, target))})")
    try:
        parent_doc, parent_base, _ = _read_doc(target)
    except SpecError as exc:
        raise SpecError(f"{where}: extends {parent!r}: {exc}") from None
    merged = {k: v for k, v in _resolved(parent_doc, parent_base, parent, (*seen, target)).items()
              if k not in ("name", "description")}
    for key, value in doc.items():
        if key == "extends":
            continue
        if isinstance(value, dict) and isinstance(merged.get(key), dict) and key not in REPLACED_WHOLE:
            merged[key] = {**merged[key], **value}
        else:
            merged[key] = value
    return merged


def load_spec(spec: "str | Path | CampaignSpec") -> CampaignSpec:
    """A spec from a TOML path, a preset name (``tiny``, ``quick``, ``paper``) or a spec (returned as is).

    A spec may start from another: ``extends = "vertebrae"`` (a preset, or a ``.toml`` file relative to this one) takes
    that spec's keys and tables, replaces ``[configurations]`` and ``[targets]`` whole where this one gives them,
    and merges its other tables key by key (``[solver] max_wall_time = 10800.0`` changes only that setting).
    """
    if isinstance(spec, CampaignSpec):
        return spec
    doc, base, name = _read_doc(spec)
    doc = _resolved(doc, base, str(spec), (str(spec),))
    return spec_from_toml_dict(doc, base=base, default_name=name)
