"""Campaign specification: which solves a campaign is made of.

A campaign is the cross product *configurations × targets*; one **task** is one
(configuration, target) pair solved from every start of the spec (the task's
result is the lowest-cost converged start plus the per-start table).

A spec is read from TOML (:func:`load_spec` takes a path or a preset name) or
built in Python (:class:`CampaignSpec`, :class:`Configuration`). TOML layout,
every section optional except ``configurations`` and ``targets``::

    name = "quick"
    description = "..."
    seed = 0                          # seed of the random starts
    starts = ["zero", "line"]         # or "all" (default: all six)

    [configurations]
    uniform = [1, 2, 3]               # n equal links, fixed         -> "uniform-n"
    variable = [2, 3]                 # lengths optimised (start equal) -> "variable-n"

    [[configurations.designs]]        # explicit designs (fixed lengths unless variable_lengths)
    name = "specimen-XYZ-4"           # required, unique, the config id in the results
    lengths = [0.5, 0.4, 0.35, 0.25]  # m, base to tip; or proportions = [...] (scaled to the tail length)
                                      # or urdf = "tail.urdf" (a tailmorph URDF: lengths and body plan read from it)
    body = { tail_mass = 1.2 }        # optional, on top of the campaign [body]
    lengths_mode = "explicit"         # optional label; default "uniform"/"variable"/"explicit"

    [configurations.overrides."uniform-6"]   # per-configuration starts and solver options
    starts = ["zero"]
    solver = { dynamics = "explicit" }

    [targets]                         # exactly one of:
    ids = [0, 1, 2]                   #   default-set ids
    count = 3                         #   the first `count` default targets
    files = ["a.csv", "b.csv"]        #   CSVs (t, roll, pitch, yaw); ids 0, 1, … in order; units = "deg"
    json = "targets.json"             #   {"targets": [target dicts]} as in tailmorph/data/targets_default.json

    [grid]    dt = 0.01, duration = 0.5
    [limits]  any tailmorph.model.config.Limits field
    [body]    any BodyPlan field (torso_mass, torso_box, tail_mass, tail_box, tail_attachment)
    [solver]  any SolverOptions field; raw IPOPT options under [solver.extra]
    [collision] any CollisionGeometry field
    [refine]  targets = [0], factor = 2   # re-solve these targets' answers on a grid 2x finer (mesh-refinement evidence)

Relative file paths are resolved against the spec file's folder.

The **spec hash** (:attr:`CampaignSpec.hash`) is the SHA-256 of the canonical
JSON of everything that determines the solves — the resolved configurations
(lengths and body plan), the full target definitions, starts, seed, grid,
limits, solver and collision options — and not of ``name`` or
``description``. A store records the hash and refuses a spec with another one.
"""

from __future__ import annotations

import hashlib
import json
import tomllib
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path

from ..dynamics.collision import CollisionGeometry
from ..model.config import BodyPlan, DesignError, Limits, TailDesign
from ..targets import (
    FourierTarget,
    SampledTarget,
    TargetError,
    default_targets,
    load_targets_csv,
    target_from_dict,
)
from ..schema import LENGTHS_MODES
from ..trajopt.problem import START_KINDS, Grid, Problem, SolverOptions, parse_starts

SPEC_VERSION = 1


class SpecError(ValueError):
    """An invalid campaign spec; the message names the section and key."""


@dataclass(frozen=True)
class Configuration:
    """One tail configuration of a campaign.

    Attributes
    ----------
    name : str
        Configuration id used in the store and every table (``"uniform-3"``,
        ``"variable-3"``, or a user-given name for explicit designs).
    design : TailDesign
        Body plan and link lengths (the initial guess when ``variable_lengths``).
    variable_lengths : bool
        Link lengths are decision variables.
    lengths_mode : str
        Label in the ``lengths_mode`` column: ``"uniform"``, ``"variable"`` or ``"explicit"``.
    starts : tuple of str
        Start kinds of this configuration only (empty: the campaign's).
    solver : tuple of (name, value)
        :class:`SolverOptions` fields that differ for this configuration only
        (e.g. ``(("dynamics", "explicit"),)`` for long chains).
    """

    name: str
    design: TailDesign
    variable_lengths: bool = False
    lengths_mode: str = ""
    starts: tuple[str, ...] = ()
    solver: tuple[tuple[str, object], ...] = ()

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.strip():
            raise SpecError("configuration name must be a non-empty string")
        if not self.lengths_mode:
            mode = "variable" if self.variable_lengths else ("uniform" if self.design.is_uniform else "explicit")
            object.__setattr__(self, "lengths_mode", mode)
        if self.lengths_mode not in LENGTHS_MODES:
            raise SpecError(f"configuration {self.name!r}: lengths_mode {self.lengths_mode!r} is not one of {LENGTHS_MODES}")
        object.__setattr__(self, "starts", tuple(self.starts))
        solver = dict(self.solver)
        if isinstance(solver.get("extra"), dict):  # hashable and order-free, like SolverOptions.extra
            solver["extra"] = tuple(sorted(solver["extra"].items()))
        object.__setattr__(self, "solver", tuple(sorted(solver.items())))
        bad = [k for k in self.starts if k not in START_KINDS]
        if bad:
            raise SpecError(f"configuration {self.name!r}: unknown start kind(s) {bad}; choose from {START_KINDS}")
        unknown = sorted(set(dict(self.solver)) - set(SolverOptions.__dataclass_fields__) - {"extra"})
        if unknown:
            raise SpecError(f"configuration {self.name!r}: unknown solver option(s) {unknown}")

    @property
    def n_links(self) -> int:
        return self.design.n_links

    @classmethod
    def uniform(cls, n_links: int, body: BodyPlan | None = None, name: str | None = None) -> "Configuration":
        """``n_links`` equal fixed links, named ``"uniform-n"``."""
        return cls(name or f"uniform-{n_links}", TailDesign.uniform(n_links, body=body), False, "uniform")

    @classmethod
    def variable(cls, n_links: int, body: BodyPlan | None = None, name: str | None = None) -> "Configuration":
        """``n_links`` links whose lengths are optimised (equal initial guess), named ``"variable-n"``."""
        return cls(name or f"variable-{n_links}", TailDesign.uniform(n_links, body=body), True, "variable")

    @classmethod
    def explicit(
        cls,
        name: str,
        lengths=None,
        body: BodyPlan | None = None,
        proportions=None,
        variable_lengths: bool = False,
        lengths_mode: str = "",
    ) -> "Configuration":
        """A given design: ``lengths`` (m, summing to the tail length) or ``proportions`` (any scale)."""
        body = body or BodyPlan()
        if (lengths is None) == (proportions is None):
            raise SpecError(f"design {name!r}: give exactly one of lengths or proportions")
        if lengths is not None:
            design = TailDesign(lengths=tuple(lengths), body=body)
        else:
            design = TailDesign.from_proportions(proportions, body=body)
        return cls(name, design, bool(variable_lengths), lengths_mode)

    def with_overrides(self, starts=(), solver=None) -> "Configuration":
        """This configuration with its own start kinds and/or solver options."""
        return replace(self, starts=tuple(starts) or self.starts, solver=tuple({**dict(self.solver), **(solver or {})}.items()))

    def to_dict(self) -> dict:
        d = {
            "name": self.name,
            "n_links": self.n_links,
            "lengths_mode": self.lengths_mode,
            "variable_lengths": self.variable_lengths,
            "design": self.design.to_dict(),
        }
        if self.starts:  # written only when set: specs without overrides keep their hash
            d["starts"] = list(self.starts)
        if self.solver:
            d["solver"] = {k: dict(v) if k == "extra" else v for k, v in self.solver}
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "Configuration":
        design = TailDesign(lengths=tuple(d["design"]["lengths"]), body=BodyPlan.from_dict(d["design"]["body"]))
        return cls(d["name"], design, bool(d["variable_lengths"]), d.get("lengths_mode", ""),
                   tuple(d.get("starts", ())), tuple((d.get("solver") or {}).items()))


@dataclass(frozen=True)
class Task:
    """One unit of work: configuration ``config`` on target ``target`` (all starts)."""

    config: str
    target: int
    position: int = 0

    @property
    def key(self) -> str:
        return f"{self.config}|{self.target}"


@dataclass(frozen=True)
class CampaignSpec:
    """A campaign: configurations × targets, with shared starts, grid, limits and solver options.

    Build from TOML with :func:`load_spec`, or directly::

        CampaignSpec(name="mine", configurations=(Configuration.uniform(4),
                     Configuration.explicit("specimen-XYZ-4", lengths=(...))),
                     targets=tuple(default_targets(range(10))))
    """

    name: str
    configurations: tuple[Configuration, ...]
    targets: tuple[FourierTarget | SampledTarget, ...]
    starts: tuple[str, ...] = START_KINDS
    grid: Grid = field(default_factory=Grid)
    limits: Limits = field(default_factory=Limits)
    solver: SolverOptions = field(default_factory=SolverOptions)
    collision: CollisionGeometry = field(default_factory=CollisionGeometry)
    seed: int = 0
    description: str = ""
    refine_targets: tuple[int, ...] = ()
    refine_factor: int = 2

    def __post_init__(self) -> None:
        object.__setattr__(self, "refine_targets", tuple(int(i) for i in self.refine_targets))
        if not isinstance(self.refine_factor, int) or isinstance(self.refine_factor, bool) or self.refine_factor < 2:
            raise SpecError(f"[refine] factor must be an integer >= 2, got {self.refine_factor!r}")
        object.__setattr__(self, "configurations", tuple(self.configurations))
        object.__setattr__(self, "targets", tuple(self.targets))
        object.__setattr__(self, "starts", tuple(self.starts))
        if not self.configurations:
            raise SpecError("configurations: the campaign has no configuration")
        if not self.targets:
            raise SpecError("targets: the campaign has no target")
        names = [c.name for c in self.configurations]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise SpecError(f"configurations: duplicate configuration name(s) {dup}")
        ids = [int(t.target_id) for t in self.targets]
        dup = sorted({i for i in ids if ids.count(i) > 1})
        if dup:
            raise SpecError(f"targets: duplicate target id(s) {dup}")
        bad = [s for s in self.starts if s not in START_KINDS]
        if bad or not self.starts:
            raise SpecError(f"starts: unknown start kind(s) {bad}; choose from {START_KINDS} or 'all'")
        unknown = sorted(set(self.refine_targets) - set(ids))
        if unknown:
            raise SpecError(f"[refine] targets {unknown} are not targets of this campaign (it has {_short(ids)})")
        for t in self.targets:
            if abs(t.duration - self.grid.duration) > 1e-9:
                raise SpecError(
                    f"targets: target {t.target_id} lasts {t.duration} s but grid.duration is {self.grid.duration} s"
                )
        for c in self.configurations:  # fail now, not in a worker an hour in
            try:
                self.problem_for(c, self.targets[0])
            except ValueError as exc:
                raise SpecError(f"configuration {c.name!r}: {exc}") from exc

    # ----------------------------------------------------------------- tasks
    @property
    def n_tasks(self) -> int:
        return len(self.configurations) * len(self.targets)

    def tasks(self) -> list[Task]:
        """Every task, configuration-major (all targets of a configuration in a row, so a
        worker meets runs of the same NLP structure), in spec order."""
        out = []
        for c in self.configurations:
            for t in self.targets:
                out.append(Task(c.name, int(t.target_id), len(out)))
        return out

    def configuration(self, name: str) -> Configuration:
        for c in self.configurations:
            if c.name == name:
                return c
        raise KeyError(f"no configuration {name!r}; the spec has {[c.name for c in self.configurations]}")

    def target(self, target_id: int):
        for t in self.targets:
            if int(t.target_id) == int(target_id):
                return t
        raise KeyError(f"no target {target_id}; the spec has {[int(t.target_id) for t in self.targets]}")

    def problem_for(self, config: Configuration, target) -> Problem:
        solver = self.solver
        if config.solver:
            over = dict(config.solver)
            extra = {**dict(solver.extra), **dict(over.pop("extra", None) or ())}
            solver = SolverOptions.from_dict({**solver.to_dict(), **over, "extra": extra})
        return Problem(
            design=config.design,
            target=target,
            variable_lengths=config.variable_lengths,
            limits=self.limits,
            grid=self.grid,
            solver=solver,
            collision=self.collision,
            starts=config.starts or self.starts,
            seed=self.seed,
        )

    def refines(self, task: Task) -> bool:
        """Whether ``task``'s converged answer is re-solved on a finer grid (``[refine] targets``).

        Only solutions :func:`~tailmorph.trajopt.refine.refinable` can be refined (not explicit dynamics).
        """
        if int(task.target) not in self.refine_targets:
            return False
        from ..trajopt.refine import refinable

        dynamics = dict(self.configuration(task.config).solver).get("dynamics", self.solver.dynamics)
        return refinable(replace(self.solver, dynamics=dynamics))

    def problem(self, task: Task) -> Problem:
        """The :class:`Problem` of ``task``."""
        return self.problem_for(self.configuration(task.config), self.target(task.target))

    # -------------------------------------------------------------- identity
    def solve_dict(self) -> dict:
        """Everything that determines the solves (the hashed part), JSON-ready."""
        return {
            "spec_version": SPEC_VERSION,
            "configurations": [c.to_dict() for c in self.configurations],
            "targets": [t.to_dict() for t in self.targets],
            "starts": list(self.starts),
            "seed": int(self.seed),
            "grid": {"dt": self.grid.dt, "duration": self.grid.duration},
            "limits": self.limits.to_dict(),
            "solver": self.solver.to_dict(),
            "collision": self.collision.to_dict(),
            **({"refine": {"targets": list(self.refine_targets), "factor": self.refine_factor}} if self.refine_targets else {}),
        }

    def to_dict(self) -> dict:
        d = {"name": self.name, "description": self.description}
        d.update(self.solve_dict())
        return d

    @property
    def hash(self) -> str:
        """SHA-256 (hex) of the canonical JSON of :meth:`solve_dict`."""
        text = json.dumps(self.solve_dict(), sort_keys=True, separators=(",", ":"), allow_nan=False)
        return hashlib.sha256(text.encode()).hexdigest()

    @classmethod
    def from_dict(cls, d: dict) -> "CampaignSpec":
        """Inverse of :meth:`to_dict` (e.g. the spec stored in a results store)."""
        return cls(
            name=d.get("name", "campaign"),
            description=d.get("description", ""),
            configurations=tuple(Configuration.from_dict(c) for c in d["configurations"]),
            targets=tuple(target_from_dict(t) for t in d["targets"]),
            starts=tuple(d["starts"]),
            seed=int(d.get("seed", 0)),
            grid=Grid(**d["grid"]),
            limits=Limits.from_dict(d["limits"]),
            solver=SolverOptions.from_dict(d["solver"]),
            collision=CollisionGeometry(**d["collision"]),
            refine_targets=tuple((d.get("refine") or {}).get("targets", ())),
            refine_factor=int((d.get("refine") or {}).get("factor", 2)),
        )

    def with_(self, **changes) -> "CampaignSpec":
        return replace(self, **changes)


def diff_specs(a: dict, b: dict) -> list[str]:
    """Top-level keys (and configuration/target counts) in which two :meth:`CampaignSpec.solve_dict` differ."""
    out = []
    for k in sorted(set(a) | set(b)):
        if a.get(k) == b.get(k):
            continue
        va, vb = a.get(k), b.get(k)
        if k == "configurations" and isinstance(va, list) and isinstance(vb, list):
            na, nb = [c["name"] for c in va], [c["name"] for c in vb]
            if na != nb:
                out.append(f"configurations: store has {na}, spec has {nb}")
            else:
                changed = [x["name"] for x, y in zip(va, vb) if x != y]
                out.append(f"configurations: {changed} differ (lengths, body plan or mode)")
        elif k == "targets" and isinstance(va, list) and isinstance(vb, list):
            ia, ib = [t["target_id"] for t in va], [t["target_id"] for t in vb]
            if ia != ib:
                out.append(f"targets: store has {len(ia)} ({_short(ia)}), spec has {len(ib)} ({_short(ib)})")
            else:
                out.append("targets: same ids, different definitions")
        elif isinstance(va, dict) and isinstance(vb, dict):
            keys = sorted(kk for kk in set(va) | set(vb) if va.get(kk) != vb.get(kk))
            out.append(f"{k}: " + ", ".join(f"{kk} {va.get(kk)!r} -> {vb.get(kk)!r}" for kk in keys))
        else:
            out.append(f"{k}: {va!r} -> {vb!r}")
    return out


def _short(ids: list) -> str:
    return ", ".join(map(str, ids)) if len(ids) <= 6 else ", ".join(map(str, ids[:3])) + ", …, " + str(ids[-1])


# ---------------------------------------------------------------------- TOML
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
            raise SpecError(f"{where} solver must be a table of SolverOptions fields, got {solver!r}")
        i = names.index(name)
        configs[i] = configs[i].with_overrides(starts, solver)
    return configs


def spec_from_toml_dict(doc: dict, base: Path | str = ".", default_name: str = "campaign") -> CampaignSpec:
    """Build a :class:`CampaignSpec` from a parsed TOML document (see the module docstring)."""
    base = Path(base)
    known = {"name", "description", "seed", "starts", "configurations", "targets", "grid", "limits", "body", "solver", "collision",
             "refine"}
    unknown = set(doc) - known
    if unknown:
        raise SpecError(f"unknown top-level key(s) {sorted(unknown)}; known: {sorted(known)}")
    try:
        body = BodyPlan.from_dict(_section(doc, "body"))
        limits = Limits.from_dict(_section(doc, "limits"))
        solver = SolverOptions.from_dict(_section(doc, "solver"))
        grid = Grid(**_section(doc, "grid"))
        collision = CollisionGeometry(**_section(doc, "collision"))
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
    try:
        starts = parse_starts(doc.get("starts", "all"))
    except ValueError as exc:
        raise SpecError(str(exc)) from exc
    return CampaignSpec(
        name=str(doc.get("name", default_name)),
        description=str(doc.get("description", "")),
        configurations=tuple(configs),
        targets=targets,
        starts=tuple(starts),
        grid=grid,
        limits=limits,
        solver=solver,
        collision=collision,
        seed=int(doc.get("seed", 0)),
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


def load_spec(spec: "str | Path | CampaignSpec") -> CampaignSpec:
    """A spec from a TOML path, a preset name (``tiny``, ``quick``, ``paper``) or a spec (returned as is)."""
    if isinstance(spec, CampaignSpec):
        return spec
    path = Path(spec)
    if path.suffix == ".toml" or path.exists():
        if not path.exists():
            raise SpecError(f"{path}: spec file not found (presets: {', '.join(list_presets())})")
        text, base, name = path.read_text(), path.parent, path.stem
    else:
        res = preset_path(str(spec))
        if not res.is_file():
            raise SpecError(f"{spec!r} is neither a spec file nor a preset; presets: {', '.join(list_presets())}")
        text, base, name = res.read_text(), Path("."), str(spec)
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SpecError(f"{spec}: not valid TOML ({exc})") from exc
    return spec_from_toml_dict(doc, base=base, default_name=name)

