"""``ProblemSettings``: everything that defines a problem besides its design and its target, declared once.

A :class:`~tailmorph.trajopt.problem.Problem` is a design tracking a target under
:class:`ProblemSettings`; a campaign spec (:class:`~tailmorph.campaign.spec.CampaignSpec`)
and a prediction (:class:`~tailmorph.predict.run.PredictionSettings`) carry the same
object, so a setting is declared, checked and named in this module only:

============================  ======================  =========================================
section (attribute)           TOML                    what
============================  ======================  =========================================
``limits`` (:class:`Limits`)  ``[limits]``            physical limits (angles, rates, torques, R, E)
``grid`` (:class:`Grid`)      ``[grid]``              time step and duration
``solver``                    ``[solver]``            transcription, IPOPT and acceptance
                                                      (:class:`~tailmorph.trajopt.options.SolverOptions`)
``collision``                 ``[collision]``         torso/tail sphere layout
``starts``, ``seed``          top-level keys          initial guesses and the random starts' seed
``torque_regularisation``     ``[objective]``         the objective's optional torque term
============================  ======================  =========================================

Every setting has one **name** (:data:`SETTING_NAMES`), the same as a TOML key
in its section, a keyword of :meth:`ProblemSettings.with_settings` and, with
dashes, a command-line flag (``torque_rate`` → ``--torque-rate``); the solver's
names are its flat names (:data:`~tailmorph.trajopt.options.FLAT_NAMES`). The
one exception is ``collision`` (flag ``--collision/--no-collision``), the
``enabled`` field of ``[collision]``. A new field of any section is a new
setting everywhere, with no other edit (``tests/test_settings.py`` adds one).
"""

from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass, field, fields, replace

from ..dynamics.collision import CollisionGeometry
from ..model.basis import ChainModel
from ..model.config import Limits
from .options import FLAT_NAMES, SettingError, SolverOptions, split_legacy

#: Initial-guess kinds of docs/model.md §4, in the order they are tried.
START_KINDS = ("zero", "feasible", "line", "random1", "random2", "random3")
#: Extra start kinds: continuation from a smaller chain's solution (needs a warm start; not in campaign specs).
EXTRA_START_KINDS = ("continuation",)


def parse_starts(value, where: str = "starts", allow_extra: bool = False) -> tuple[str, ...]:
    """Start kinds from ``"all"``, a comma-separated string or a list; ``ValueError`` naming ``where`` otherwise.

    The one check of start kinds: :data:`START_KINDS` (and :data:`EXTRA_START_KINDS` with ``allow_extra``).
    """
    if value == "all":
        return START_KINDS
    if isinstance(value, str):
        value = [k.strip() for k in value.split(",") if k.strip()]
    if not isinstance(value, (list, tuple)) or not all(isinstance(k, str) for k in value):
        raise ValueError(f"{where}: give 'all', a comma-separated string or a list of start kinds, got {value!r}")
    known = START_KINDS + (EXTRA_START_KINDS if allow_extra else ())
    bad = [k for k in value if k not in known]
    if bad or not value:
        raise ValueError(f"{where}: unknown start kind(s) {bad}; choose from {', '.join(known)} or 'all'"
                         if value else f"{where}: give at least one initial-guess kind ({', '.join(known)} or 'all')")
    return tuple(value)


@dataclass(frozen=True)
class Grid:
    """Time grid: ``duration`` s split into steps of ``dt`` s (defaults 0.5 s, 0.004 s → 125 intervals).

    Attributes
    ----------
    dt : float
        Time step of the collocation grid, s (default 0.004, the study's).
    duration : float
        Duration of the manoeuvre, s (default 0.5; the default targets last 0.5 s).
    """

    dt: float = 0.004
    duration: float = 0.5

    def __post_init__(self) -> None:
        from ..transcription.hermite_simpson import n_intervals

        if not (self.dt > 0 and self.duration > 0):
            raise ValueError(f"dt and duration must be > 0, got dt={self.dt}, duration={self.duration}")
        n_intervals(self.duration, self.dt)

    @property
    def intervals(self) -> int:
        from ..transcription.hermite_simpson import n_intervals

        return n_intervals(self.duration, self.dt)

    def to_dict(self) -> dict:
        return {"dt": self.dt, "duration": self.duration, "intervals": self.intervals}

    @classmethod
    def from_dict(cls, d: dict) -> "Grid":
        """Inverse of :meth:`to_dict` (``intervals`` is derived, so ignored); unknown keys raise."""
        d = {k: v for k, v in d.items() if k != "intervals"}
        unknown = sorted(set(d) - {"dt", "duration"})
        if unknown:
            raise ValueError(f"unknown grid setting(s) {unknown}; known: dt, duration")
        return cls(**d)


def check_target_duration(target, grid: Grid) -> None:
    """The one check that a target lasts as long as the grid; :class:`SettingError` naming ``duration`` otherwise."""
    if abs(target.duration - grid.duration) > 1e-9:
        raise SettingError(f"target {target.target_id} lasts {target.duration} s but the grid duration (grid.duration, --duration) is "
                           f"{grid.duration} s (the default targets last 0.5 s; give a targets file for another "
                           "duration)", "duration")


def check_torque_regularisation(value, name: str = "torque_regularisation") -> float:
    """``value`` as the regulariser ε ((N·m)⁻²·s⁻¹ weight, ≥ 0); ValueError naming ``name`` otherwise."""
    if isinstance(value, bool) or not isinstance(value, (float, int)) or not value >= 0:
        raise ValueError(f"{name} must be a number >= 0, got {value!r}")
    return float(value)


def _check_seed(value) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise ValueError(f"seed must be an integer, got {value!r}")
    return int(value)


#: The dataclass sections of :class:`ProblemSettings` (attribute → class; their defaults are the settings').
SECTIONS = {"limits": Limits, "grid": Grid, "solver": SolverOptions, "collision": CollisionGeometry, "chain": ChainModel}


def _default(section: str):
    return field(default_factory=lambda: SECTIONS[section]())


@dataclass(frozen=True)
class ProblemSettings:
    """What defines a problem besides its design and target (see the module docstring).

    Attributes
    ----------
    limits : Limits
        Physical limits shared by every morphology.
    grid : Grid
        Collocation time grid.
    solver : SolverOptions
        Transcription, IPOPT and acceptance settings.
    collision : CollisionGeometry
        Collision sphere layout (``enabled = False`` drops the collision rows).
    chain : ChainModel
        How the tail's joints move and are driven: the joint-space basis, its modes per plane and the
        actuation (default: every joint free and its own motor, the study's model).
    starts : tuple of str
        Initial-guess kinds, comma-separated: zero, feasible, line, random1, random2, random3, or all
        (``continuation`` too when the solve is given a warm start).
    seed : int
        Seed of the random starts (combined with the target id).
    torque_regularisation : float
        Weight ε of an optional ε · ∫ uᵀu dt term in the objective, (N·m)⁻²·s⁻¹ (default 0:
        the objective is the tracking error alone). Not the study's problem: it makes the
        optimum unique in the directions the tracking error barely sees (light distal links
        of long chains); the reported cost is always the tracking error.
    """

    limits: Limits = _default("limits")
    grid: Grid = _default("grid")
    solver: SolverOptions = _default("solver")
    collision: CollisionGeometry = _default("collision")
    chain: ChainModel = _default("chain")
    starts: tuple[str, ...] = START_KINDS
    seed: int = 0
    torque_regularisation: float = 0.0

    def __post_init__(self) -> None:
        for name, cls in SECTIONS.items():
            if not isinstance(getattr(self, name), cls):
                raise TypeError(f"{name} must be a {cls.__name__}, got {type(getattr(self, name)).__name__}")
        if not self.chain.is_full:
            tr = self.solver.transcription
            if tr.dynamics == "explicit" or tr.form != "separated":
                raise SettingError(f"basis = {self.chain.basis!r} needs the separated transcription with implicit or "
                                   f"momentum dynamics (got {tr.form}, {tr.dynamics})", "basis", "dynamics", "transcription")
        object.__setattr__(self, "starts", parse_starts(tuple(self.starts), allow_extra=True))
        object.__setattr__(self, "seed", _check_seed(self.seed))
        object.__setattr__(self, "torque_regularisation", check_torque_regularisation(self.torque_regularisation))

    def with_(self, **changes) -> "ProblemSettings":
        """These settings with whole attributes replaced (``grid=Grid(0.01)``, ``starts=("zero",)``)."""
        return replace(self, **changes)

    def with_settings(self, **named) -> "ProblemSettings":
        """These settings with settings changed by name (:data:`SETTING_NAMES`: ``torque_rate=300, dt=0.01,
        dynamics="implicit", starts="zero,line"``); solver ``extra`` entries merge over the current ones.

        Raises ``ValueError`` naming the setting for an unknown name or a bad value.
        """
        unknown = sorted(set(named) - set(SETTING_NAMES))
        if unknown:
            raise ValueError(f"unknown setting(s) {unknown}; known: {', '.join(SETTING_NAMES)}")
        by_section: dict[str, dict] = {}
        top: dict = {}
        for name, value in named.items():
            section, fname = SETTING_NAMES[name]
            if section is None:
                top[fname] = parse_starts(value, name, allow_extra=True) if fname == "starts" else value
            else:
                by_section.setdefault(section, {})[fname] = value
        changes = dict(top)
        for section, values in by_section.items():
            current = getattr(self, section)
            names = [n for n in named if SETTING_NAMES[n][0] == section]
            with _blaming(names):
                changes[section] = current.with_(**values) if section == "solver" else replace(current, **values)
        with _blaming([n for n in named if SETTING_NAMES[n][0] is None]):
            return replace(self, **changes)

    def with_solver_overrides(self, flat: dict) -> "ProblemSettings":
        """These settings under per-configuration solver overrides (flat solver names; raw IPOPT options under
        ``extra`` merge over these settings'); a legacy ``torque_regularisation`` among them sets this problem's
        regulariser (configuration overrides written before it moved to ``[objective]``).

        The one merge of overrides: campaign configurations and sensitivity variants use it.
        """
        over, reg = split_legacy(dict(flat))
        out = replace(self, solver=self.solver.with_(**over)) if over else self
        return out if reg is None else replace(out, torque_regularisation=float(reg))

    def value(self, name: str):
        """The current value of setting ``name`` (:data:`SETTING_NAMES`)."""
        section, fname = SETTING_NAMES[name]
        if section is None:
            return getattr(self, fname)
        if section == "solver":
            return self.solver.flat_dict()[fname]
        return getattr(getattr(self, section), fname)

    def to_dict(self) -> dict:
        """The problem-record shape: ``limits, grid, solver, collision, starts, seed, torque_regularisation``,
        and ``chain`` when it is not the full model (records written before it existed read as the full model)."""
        d = {
            "limits": self.limits.to_dict(),
            "grid": self.grid.to_dict(),
            "solver": self.solver.to_dict(),
            "collision": self.collision.to_dict(),
            "starts": list(self.starts),
            "seed": self.seed,
            "torque_regularisation": self.torque_regularisation,
        }
        if self.chain != ChainModel():
            d["chain"] = self.chain.to_dict()
        return d

    @classmethod
    def from_dict(cls, d: dict, stored: bool = True) -> "ProblemSettings":
        """Inverse of :meth:`to_dict` (missing keys take defaults).

        ``stored`` (default): a table a store or a solve record wrote — solver settings added
        since then read as the value stores used before them
        (:data:`~tailmorph.trajopt.options.ADDED_SETTINGS`), and a solver table from before the
        split may hold the regulariser.
        """
        solver, reg = split_legacy(d.get("solver", {}))
        return cls(
            limits=Limits.from_dict(d.get("limits", {})),
            grid=Grid.from_dict(d.get("grid", {})),
            solver=SolverOptions.from_dict(solver, stored=stored),
            collision=CollisionGeometry(**d.get("collision", {})),
            chain=ChainModel(**d.get("chain", {})),
            starts=tuple(d.get("starts", START_KINDS)),
            seed=int(d.get("seed", 0)),
            torque_regularisation=float(d.get("torque_regularisation", reg or 0.0)),
        )


@contextmanager
def _blaming(names: list[str]):
    """Re-raise a ValueError as a :class:`~tailmorph.trajopt.options.SettingError` naming ``names`` (the settings
    being changed), so that a command line can say which flag is at fault without reading the message."""
    try:
        yield
    except SettingError:
        raise
    except (ValueError, TypeError) as exc:
        raise SettingError(str(exc), *names) from exc


class CarriesSettings:
    """Mixin of the objects that carry a ``settings`` (:class:`ProblemSettings`): a problem, a campaign spec,
    a prediction. The settings' attributes read as the carrier's (``spec.grid`` is ``spec.settings.grid``)."""

    settings: ProblemSettings

    def __getattr__(self, name: str):
        # Only called for names the carrier does not have itself.
        if name.startswith("__") or name == "settings":
            raise AttributeError(name)
        try:
            return getattr(self.settings, name)
        except AttributeError:
            raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}") from None


def merge_settings(settings: "ProblemSettings | None", attributes: dict, owner: str) -> "ProblemSettings":
    """``settings`` (default: the defaults) with whole attributes replaced by ``attributes`` (``grid=``,
    ``solver=`` …), for a carrier's constructor; ``TypeError`` naming ``owner`` for an unknown one."""
    settings = settings if settings is not None else ProblemSettings()
    if not attributes:
        return settings
    unknown = sorted(set(attributes) - {f.name for f in fields(ProblemSettings)})
    if unknown:
        raise TypeError(f"{owner}() got unknown argument(s) {unknown}")
    return settings.with_(**attributes)


def split_settings(changes: dict) -> tuple[dict, dict]:
    """``changes`` split into (the carrier's own, the settings' attributes)."""
    names = {f.name for f in fields(ProblemSettings)}
    return ({k: v for k, v in changes.items() if k not in names}, {k: v for k, v in changes.items() if k in names})


#: Settings outside a section (top-level TOML keys, except ``torque_regularisation``: ``[objective]``).
TOP_LEVEL = ("starts", "seed", "torque_regularisation")
#: Names whose TOML key in their section differs from the name (flag ``--collision``, ``[collision] enabled``).
RENAMED = {("collision", "enabled"): "collision"}


def _setting_names() -> dict[str, tuple[str | None, str]]:
    names: dict[str, tuple[str | None, str]] = {}
    for section, cls in SECTIONS.items():
        keys = FLAT_NAMES if section == "solver" else [f.name for f in fields(cls)]
        for key in keys:
            name = RENAMED.get((section, key), key)
            if name in names:  # pragma: no cover - a new field that clashes must be renamed in RENAMED
                raise RuntimeError(f"setting name {name!r} is used by {names[name]} and {section}.{key}")
            names[name] = (section, key)
    for key in TOP_LEVEL:
        names[key] = (None, key)
    return names


#: Top-level TOML tables of the settings (``[objective]`` holds ``torque_regularisation``).
TABLES = (*SECTIONS, "objective")
#: Every top-level key of a TOML document that the settings own (the tables, ``starts`` and ``seed``).
TOML_KEYS = (*TABLES, "starts", "seed")


def settings_from_tables(doc: dict, overrides: dict | None = None, base: "ProblemSettings | None" = None) -> "ProblemSettings":
    """Settings from user TOML tables: ``[limits]``, ``[grid]``, ``[solver]``, ``[collision]``, ``[objective]``
    and the top-level ``starts`` and ``seed`` (other keys of ``doc`` are ignored: the caller owns them).

    The one reader of settings given by a user: campaign specs and the CLI's ``--settings-file``
    use it. ``overrides``: settings by name (:data:`SETTING_NAMES`, e.g. the CLI's flags) over the
    tables; a ``[solver]`` table and its solver overrides are checked together, so an override may
    mend what the table alone gets wrong. Raw IPOPT options are checked
    (:func:`~tailmorph.trajopt.options.check_ipopt_extra`). Errors are ``ValueError`` naming the table
    and key (a :class:`~tailmorph.trajopt.options.SettingError` for solver settings).
    """
    from .option_tables import solver_from_table, solver_over_base

    overrides = dict(overrides or {})
    base = base or ProblemSettings()
    tables = {}
    for name in TABLES:
        t = doc.get(name, {})
        if not isinstance(t, dict):
            raise ValueError(f"[{name}] must be a table, got {t!r}")
        tables[name] = dict(t)
    solver_over = {k: overrides.pop(k) for k in list(overrides) if SETTING_NAMES.get(k, (None,))[0] == "solver"}
    solver, old_reg = solver_from_table(tables["solver"], overrides=solver_over)
    changes: dict = {"solver": solver_over_base(base.solver, solver, tables["solver"], solver_over)}
    for section in ("limits", "grid", "collision", "chain"):
        cls = SECTIONS[section]
        table = tables[section]
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(table) - known)
        if unknown:
            raise ValueError(f"[{section}]: unknown key(s) {unknown}; known: {', '.join(sorted(known))}")
        with _blaming(sorted(RENAMED.get((section, k), k) for k in table)):
            changes[section] = replace(getattr(base, section), **table)
    objective = tables["objective"]
    unknown = sorted(set(objective) - {"torque_regularisation"})
    if unknown:
        raise ValueError(f"[objective]: unknown key(s) {unknown}; use torque_regularisation")
    if old_reg is not None and "torque_regularisation" in objective:
        raise ValueError("torque_regularisation is given in [objective] and in [solver]: keep the [objective] one")
    reg = objective.get("torque_regularisation", old_reg if old_reg is not None else base.torque_regularisation)
    changes["torque_regularisation"] = check_torque_regularisation(reg, "[objective] torque_regularisation")
    if "starts" in doc:
        changes["starts"] = parse_starts(doc["starts"])
    if "seed" in doc:
        changes["seed"] = _check_seed(doc["seed"])
    return replace(base, **changes).with_settings(**overrides)


#: Every setting by its one name → (section attribute or None, field name in that section / flat solver name).
SETTING_NAMES = _setting_names()
