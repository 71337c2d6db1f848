"""What a campaign is: configurations × targets with shared settings, its tasks and its hash.

:class:`CampaignSpec`, :class:`Configuration`, :class:`Task` and
:func:`diff_specs`; reading them from TOML is :mod:`.spec_toml`. The spec's
contract (TOML layout, what the hash covers) is documented in :mod:`.spec`,
which re-exports both modules.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field, replace

from ..model.basis import ChainModel
from ..model.config import BodyPlan, TailDesign
from ..schema import LENGTHS_MODES, lengths_mode
from ..targets import FourierTarget, SampledTarget, target_from_dict
from ..trajopt.options import FLAT_NAMES, MOVED_KEYS
from ..trajopt.problem import Problem
from ..trajopt.settings import CarriesSettings, check_target_duration, ProblemSettings, merge_settings, parse_starts, split_settings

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
        Flat solver settings (:data:`~tailmorph.trajopt.options.FLAT_NAMES`) that differ for
        this configuration only (e.g. ``(("dynamics", "explicit"),)`` for long chains); a
        ``torque_regularisation`` here sets this configuration's problem's regulariser.
    labels : tuple of (key, value)
        What the configuration *is*, as data, for the tables that group configurations (e.g. a
        prediction's ``specimen``, ``grouping`` and ``uniform`` counterpart, see
        :mod:`tailmorph.predict.run`). Labels do not change a solve: they are stored with the
        spec but are not part of its hash.
    """

    name: str
    design: TailDesign
    variable_lengths: bool = False
    lengths_mode: str = ""
    starts: tuple[str, ...] = ()
    solver: tuple[tuple[str, object], ...] = ()
    labels: tuple[tuple[str, str], ...] = ()

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.strip():
            raise SpecError("configuration name must be a non-empty string")
        if not self.lengths_mode:
            object.__setattr__(self, "lengths_mode", lengths_mode(self.variable_lengths, self.design.is_uniform))
        if self.lengths_mode not in LENGTHS_MODES:
            raise SpecError(f"configuration {self.name!r}: lengths_mode {self.lengths_mode!r} is not one of {LENGTHS_MODES}")
        object.__setattr__(self, "starts", tuple(self.starts))
        solver = dict(self.solver)
        if isinstance(solver.get("extra"), dict):  # hashable and order-free, like SolverOptions.extra
            solver["extra"] = tuple(sorted(solver["extra"].items()))
        object.__setattr__(self, "solver", tuple(sorted(solver.items())))
        labels = dict(self.labels)
        if not all(isinstance(k, str) and isinstance(v, str) for k, v in labels.items()):
            raise SpecError(f"configuration {self.name!r}: labels must map strings to strings, got {labels!r}")
        object.__setattr__(self, "labels", tuple(sorted(labels.items())))
        if self.starts:
            try:
                parse_starts(self.starts, f"configuration {self.name!r} starts")
            except ValueError as exc:
                raise SpecError(str(exc)) from None
        unknown = sorted(set(dict(self.solver)) - set(FLAT_NAMES) - set(MOVED_KEYS))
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

    def label(self, key: str, default: str | None = None) -> str | None:
        """The value of label ``key`` (``default`` when the configuration has none)."""
        return dict(self.labels).get(key, default)

    def to_dict(self, labels: bool = True) -> dict:
        """JSON-ready; ``labels=False`` leaves the labels out (the hashed part of a spec)."""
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
        if labels and self.labels:
            d["labels"] = dict(self.labels)
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "Configuration":
        design = TailDesign(lengths=tuple(d["design"]["lengths"]), body=BodyPlan.from_dict(d["design"]["body"]))
        return cls(d["name"], design, bool(d["variable_lengths"]), d.get("lengths_mode", ""),
                   tuple(d.get("starts", ())), tuple((d.get("solver") or {}).items()),
                   tuple((d.get("labels") or {}).items()))


@dataclass(frozen=True)
class Task:
    """One unit of work: configuration ``config`` on target ``target`` (all starts)."""

    config: str
    target: int
    position: int = 0

    @property
    def key(self) -> str:
        return f"{self.config}|{self.target}"


@dataclass(frozen=True, init=False)
class CampaignSpec(CarriesSettings):
    """A campaign: configurations × targets under shared :class:`~tailmorph.trajopt.settings.ProblemSettings`.

    Build from TOML with :func:`load_spec`, or directly::

        CampaignSpec(name="mine", configurations=(Configuration.uniform(4),
                     Configuration.explicit("specimen-XYZ-4", lengths=(...))),
                     targets=tuple(default_targets(range(10))), grid=Grid(dt=0.01))

    The settings' attributes (``limits``, ``grid``, ``solver``, ``collision``, ``starts``,
    ``seed``, ``torque_regularisation``) may be given directly and read back as the
    spec's (``spec.grid`` is ``spec.settings.grid``). ``torque_regularisation`` (TOML
    ``[objective]``) enters the hash only when nonzero.
    """

    name: str
    configurations: tuple[Configuration, ...]
    targets: tuple[FourierTarget | SampledTarget, ...]
    settings: ProblemSettings
    description: str
    refine_targets: tuple[int, ...]
    refine_factor: int

    def __init__(self, name: str, configurations, targets, settings: ProblemSettings | None = None,
                 description: str = "", refine_targets=(), refine_factor: int = 2, **settings_attributes) -> None:
        try:
            settings = merge_settings(settings, settings_attributes, "CampaignSpec")
        except ValueError as exc:
            raise SpecError(str(exc)) from exc
        for key, value in (("name", name), ("configurations", tuple(configurations)), ("targets", tuple(targets)),
                           ("settings", settings), ("description", description),
                           ("refine_targets", tuple(int(i) for i in refine_targets)), ("refine_factor", refine_factor)):
            object.__setattr__(self, key, value)
        self._check()

    def _check(self) -> None:
        if not isinstance(self.refine_factor, int) or isinstance(self.refine_factor, bool) or self.refine_factor < 2:
            raise SpecError(f"[refine] factor must be an integer >= 2, got {self.refine_factor!r}")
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
        try:
            parse_starts(self.starts)  # a campaign task has no warm start: no continuation
        except ValueError as exc:
            raise SpecError(str(exc)) from None
        unknown = sorted(set(self.refine_targets) - set(ids))
        if unknown:
            raise SpecError(f"[refine] targets {unknown} are not targets of this campaign (it has {_short(ids)})")
        for t in self.targets:
            try:
                check_target_duration(t, self.grid)
            except ValueError as exc:
                raise SpecError(f"targets: {exc}") from None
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
        settings = self.settings.with_solver_overrides(dict(config.solver))
        if config.starts:
            settings = settings.with_(starts=config.starts)
        return Problem(config.design, target, config.variable_lengths, settings)

    def refines(self, task: Task) -> bool:
        """Whether ``task``'s converged answer is re-solved on a finer grid (``[refine] targets``).

        Only solutions :func:`~tailmorph.trajopt.refine.refinable` can be refined (not explicit dynamics).
        """
        if int(task.target) not in self.refine_targets:
            return False
        from ..trajopt.refine import refinable

        return refinable(self.problem(task).solver)

    def problem(self, task: Task) -> Problem:
        """The :class:`Problem` of ``task``."""
        return self.problem_for(self.configuration(task.config), self.target(task.target))

    # -------------------------------------------------------------- identity
    def solve_dict(self) -> dict:
        """Everything that determines the solves (the hashed part), JSON-ready."""
        return {
            "spec_version": SPEC_VERSION,
            "configurations": [c.to_dict(labels=False) for c in self.configurations],
            "targets": [t.to_dict() for t in self.targets],
            "starts": list(self.starts),
            "seed": int(self.seed),
            "grid": {"dt": self.grid.dt, "duration": self.grid.duration},
            "limits": self.limits.to_dict(),
            "solver": self.solver.to_dict(),
            "collision": self.collision.to_dict(),
            **({"objective": {"torque_regularisation": self.torque_regularisation}} if self.torque_regularisation else {}),
            **({"chain": self.chain.to_dict()} if self.chain != ChainModel() else {}),  # hashes of specs before it
            **({"refine": {"targets": list(self.refine_targets), "factor": self.refine_factor}} if self.refine_targets else {}),
        }

    def to_dict(self) -> dict:
        d = {"name": self.name, "description": self.description}
        d.update(self.solve_dict())
        d["configurations"] = [c.to_dict() for c in self.configurations]  # with their labels (not hashed)
        return d

    @property
    def hash(self) -> str:
        """SHA-256 (hex) of the canonical JSON of :meth:`solve_dict`."""
        text = json.dumps(self.solve_dict(), sort_keys=True, separators=(",", ":"), allow_nan=False)
        return hashlib.sha256(text.encode()).hexdigest()

    @classmethod
    def from_dict(cls, d: dict) -> "CampaignSpec":
        """Inverse of :meth:`to_dict` (e.g. the spec stored in a results store, also one written before the solver split)."""
        objective = d.get("objective") or {}
        table = {**d, **({"torque_regularisation": objective["torque_regularisation"]} if "torque_regularisation" in objective else {})}
        return cls(
            name=d.get("name", "campaign"),
            description=d.get("description", ""),
            configurations=tuple(Configuration.from_dict(c) for c in d["configurations"]),
            targets=tuple(target_from_dict(t) for t in d["targets"]),
            settings=ProblemSettings.from_dict(table, stored=True),
            refine_targets=tuple((d.get("refine") or {}).get("targets", ())),
            refine_factor=int((d.get("refine") or {}).get("factor", 2)),
        )

    def with_(self, **changes) -> "CampaignSpec":
        """This spec with attributes changed: its own and the settings' (``grid=``, ``solver=`` …)."""
        own, attributes = split_settings(changes)
        settings = own.pop("settings", self.settings)
        return replace(self, **own, settings=settings.with_(**attributes))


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
