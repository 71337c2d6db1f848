"""Solver settings, one frozen dataclass per kind (docs/model.md §4).

:class:`SolverOptions` is three groups, because each answers another question:

- :class:`TranscriptionOptions` — how the problem becomes an NLP (Hermite–Simpson
  form, how the dynamics enter, variable scaling, SX expansion); it changes the
  NLP that is built.
- :class:`IpoptOptions` — how IPOPT solves that NLP (tolerances, limits, linear
  solver, barrier strategy, objective scaling, raw options).
- :class:`AcceptanceOptions` — which solves count as results (IPOPT statuses and
  the validation criterion).

Two former solver fields live elsewhere: the torque regulariser changes the
problem solved, so it is ``Problem.torque_regularisation``; the BLAS thread
count changes no result, so it is a worker setting (:func:`worker_blas_threads`)
outside the options and outside every spec hash.

Every field has one *flat name*, the name it had before the split (the only
rename: ``TranscriptionOptions.form`` is flat ``transcription``). Flat names are
what ``[solver]`` TOML tables, per-configuration overrides, CLI flags and
:meth:`SolverOptions.flat` take; :meth:`SolverOptions.to_dict` writes the nested
shape, and :meth:`SolverOptions.from_dict` reads both.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields, replace

from ..transcription.layout import FORMS as TRANSCRIPTION_FORMS
from .errors import SettingError, _choice, _integer, _number  # noqa: F401 (SettingError re-exported)
from .legacy import ADDED_SETTINGS, MOVED_KEYS, RENAMED_SETTINGS, renamed, split_legacy  # noqa: F401 (re-exported)

#: How the dynamics enter the NLP (see :class:`TranscriptionOptions`).
DYNAMICS_FORMS = ("implicit", "explicit", "momentum")
#: Which collision rows the NLP holds (see :class:`TranscriptionOptions`).
COLLISION_CONSTRAINTS = ("all", "lazy")
#: Validation criteria (see :class:`AcceptanceOptions`).
VALIDATION_MODES = ("local", "open_loop")
#: Upper bound of the ``obj_scaling = "auto"`` weight (400× the factor of a median default target).
MAX_OBJECTIVE_WEIGHT = 4.0e4
#: IPOPT initial-point settings by name (:attr:`IpoptOptions.barrier_start`). ``"standard"`` is IPOPT's
#: own (mu_init 0.1, bound push and frac 0.01). ``"warm"`` (the default) starts the barrier small and
#: keeps the start close to its bounds: it was found as the control run of the Crocoddyl probe and is
#: measured against ``"standard"`` in ``benchmarks/README.md`` ("warmB" there).
BARRIER_STARTS = {
    "standard": {},
    "warm": {"mu_init": 1e-4, "bound_push": 1e-6, "bound_frac": 1e-6, "warm_start_init_point": "yes",
             "warm_start_bound_push": 1e-6, "warm_start_bound_frac": 1e-6, "warm_start_mult_bound_push": 1e-6},
}


@dataclass(frozen=True)
class TranscriptionOptions:
    """How the problem becomes an NLP (changes the NLP built, not the problem).

    Attributes
    ----------
    form : str
        Hermite–Simpson form (flat name ``transcription``): ``"separated"`` (default) or
        ``"compressed"``, which drops the midpoint q, v from the decision vector (they are
        the Hermite interpolant of the knots; their bounds become constraints; needs dynamics
        ``"implicit"`` or ``"explicit"``). Measured at n = 4: 10 % less linear algebra but 2× the
        function-evaluation time and 2.7× the build.
    dynamics : str
        How the dynamics enter: ``"momentum"`` (default; the implicit rows, with zero angular
        momentum about the pivot at every point instead of the torso-rate defects; needs the
        separated form), ``"implicit"`` (accelerations are variables, inverse dynamics is a
        constraint at every point, the torso rates integrated from the torso accelerations) or
        ``"explicit"`` (accelerations from the articulated-body algorithm; a third of the KKT
        size, costlier second derivatives, singular at torso pitch ±90°). Why momentum is the
        default: docs/model.md, "Dynamics rows".
    acceleration_scale : float
        Implicit and momentum forms (they have acceleration variables): the NLP holds
        a / acceleration_scale instead of the accelerations
        a, rad/s², so that they are O(1) like the angles (default 1.0: unscaled).
    expand : bool or None
        Expand the NLP to CasADi SX (faster evaluation, slower build, much more memory); None
        (default) expands the full model for n ≤ 12 links and never an NLP in a joint-space
        basis. *Why not in a basis*: at n = 10 with 3 modes per plane the expanded NLP took
        6.2 GB (equal lengths) and 13.4 GB (optimised) and one with 6 modes did not fit in 15 GB,
        while unexpanded it takes under 1 GB and builds in 2–3 s instead of about a minute, for
        1.5× the time per iteration (n = 10, 4 modes: 1.16 s against 0.75 s; benchmarks/README.md).
    collision_constraints : str
        ``"all"`` (default): every checked (tail point, torso sphere) pair is a constraint at
        every point. ``"lazy"``: each start is solved with only the pairs found necessary so
        far; on a converged answer every pair is checked at every point, and if one is over
        its limit the pairs that are are added and the start is solved again, until none is.
        The answer then satisfies every constraint of the full problem and is a local optimum
        of it (it is one of a relaxation of it); the problem solved is the same.
    """

    form: str = "separated"
    dynamics: str = "momentum"
    acceleration_scale: float = 1.0
    expand: bool | None = None
    collision_constraints: str = "all"

    def __post_init__(self) -> None:
        _choice("transcription", self.form, TRANSCRIPTION_FORMS)
        _choice("collision_constraints", self.collision_constraints, COLLISION_CONSTRAINTS)
        _choice("dynamics", self.dynamics, DYNAMICS_FORMS)
        _number("acceleration_scale", self.acceleration_scale)
        if self.expand not in (None, True, False):
            raise SettingError(f"solver.expand must be true, false or unset, got {self.expand!r}", "expand")
        if self.dynamics == "momentum" and self.form != "separated":
            raise SettingError("solver.dynamics = 'momentum' needs transcription = 'separated' (the compressed midpoint "
                               "would not satisfy h = 0); momentum is the default dynamics: with transcription = "
                               "'compressed' set dynamics = 'implicit' or 'explicit'", "dynamics", "transcription")
        if self.dynamics == "explicit" and self.acceleration_scale != 1.0:
            raise SettingError("solver.acceleration_scale applies to implicit and momentum dynamics only (explicit has no "
                               "acceleration variables)", "acceleration_scale", "dynamics")

    def expands(self, n_links: int, basis: bool = False) -> bool:
        """Whether an ``n_links`` NLP (in a joint-space basis: ``basis``) is expanded to SX (``expand``; when unset,
        the full model at n ≤ 12 only)."""
        return bool(self.expand) if self.expand is not None else (n_links <= 12 and not basis)


#: MUMPS' fill-reducing orderings by name → IPOPT's ``mumps_pivot_order`` (``"mumps"``: MUMPS chooses, IPOPT's default).
PIVOT_ORDERS = {"amd": 0, "amf": 2, "scotch": 3, "pord": 4, "metis": 5, "qamd": 6, "mumps": 7}


@dataclass(frozen=True)
class IpoptOptions:
    """How IPOPT (through CasADi) solves the NLP. ``extra`` passes any other IPOPT option verbatim.

    Attributes
    ----------
    tol : float
        IPOPT ``tol`` (default 1e-6).
    max_iter : int
        IPOPT ``max_iter`` per start (default 1000).
    max_wall_time : float
        Wall-time limit per start, s (IPOPT ``max_wall_time``; default 600; ``max_cpu_time``
        before 2026-12-18, still read).
    linear_solver : str
        IPOPT ``linear_solver`` (default ``"mumps"``, shipped with CasADi's IPOPT).
    mu_strategy : str
        Barrier update: ``"adaptive"`` (default) or ``"monotone"``.
    barrier_start : str
        Initial barrier and bound push: ``"warm"`` (default: mu_init 1e-4, bound push and frac
        1e-6, IPOPT's warm-start initial point; the set is ``BARRIER_STARTS``) or ``"standard"``
        (IPOPT's own; the default before, and what the study's findings were measured with).
        Options in ``extra`` override it.
    obj_scaling : float or "auto"
        A number is IPOPT's ``obj_scaling_factor``; ``"auto"`` (default) multiplies the
        objective by obj_scaling_reference / J_rest, J_rest (rad²·s) being the target's
        rest-pose tracking error, as an NLP parameter (``benchmarks/README.md``).
    obj_scaling_reference : float
        Scaled rest-pose cost of ``obj_scaling = "auto"`` (default 24: a median default
        target, J_rest 0.24 rad²·s, gets the former factor of 100).
    pivot_order : str
        MUMPS' fill-reducing ordering (IPOPT ``mumps_pivot_order``; MUMPS only): ``"auto"``
        (default: ``"qamd"`` for optimised lengths in a joint-space basis, ``"mumps"`` otherwise),
        ``"amd"``, ``"amf"``, ``"scotch"``, ``"pord"``, ``"metis"``, ``"qamd"`` or ``"mumps"``
        (MUMPS' own automatic choice, IPOPT's default; :data:`PIVOT_ORDERS`).

        Why QAMD for lengths: the n length variables are a dense border of the KKT matrix (every point's rows
        touch them); MUMPS' automatic choice here is METIS, whose fill on that border made
        IPOPT's linear algebra 8× slower at n = 20 (56.4 s against 7.0 s for 6 iterations, iterates
        equal to 6 digits; ``benchmarks/pivot_order.py``), while QAMD detects quasi-dense rows and
        orders them last. Without length variables the two are alike (uniform 20: 12.2 s and 11.5 s);
        the study's own chains keep MUMPS' choice, with which their findings were measured.
    extra : tuple of (name, value)
        Raw IPOPT options, applied last (``[solver.extra]`` in TOML).
    """

    tol: float = 1e-6
    max_iter: int = 1000
    max_wall_time: float = 600.0
    linear_solver: str = "mumps"
    mu_strategy: str = "adaptive"
    barrier_start: str = "warm"
    obj_scaling: float | str = "auto"
    obj_scaling_reference: float = 24.0
    pivot_order: str = "auto"
    extra: tuple[tuple[str, object], ...] = ()

    def __post_init__(self) -> None:
        for name in ("tol", "max_wall_time", "obj_scaling_reference") + (() if self.obj_scaling == "auto" else ("obj_scaling",)):
            _number(name, getattr(self, name))
        _integer("max_iter", self.max_iter)
        _choice("mu_strategy", self.mu_strategy, ("adaptive", "monotone"))
        _choice("barrier_start", self.barrier_start, tuple(BARRIER_STARTS))
        _choice("pivot_order", self.pivot_order, ("auto",) + tuple(PIVOT_ORDERS))
        if self.pivot_order not in ("auto", "mumps") and str(self.linear_solver).lower() != "mumps":
            raise SettingError(f"solver.pivot_order = {self.pivot_order!r} orders MUMPS' factorisation; linear_solver is "
                               f"{self.linear_solver!r}", "pivot_order", "linear_solver")
        if not isinstance(self.linear_solver, str):
            raise SettingError(f"solver.linear_solver must be a string, got {self.linear_solver!r}", "linear_solver")
        if isinstance(self.extra, dict):
            object.__setattr__(self, "extra", tuple(sorted(self.extra.items())))

    def options(self, length_border: bool = False) -> dict:
        """The ``ipopt`` options dict given to CasADi's ``nlpsol`` (silent; the barrier start, then ``extra``, last).

        ``length_border``: the NLP's length variables border a joint-space basis (``pivot_order = "auto"``
        then orders with QAMD). MUMPS' own ordering is IPOPT's default and is not written.
        """
        opts = {
            "tol": self.tol,
            "max_iter": self.max_iter,
            "max_wall_time": self.max_wall_time,
            "linear_solver": self.linear_solver,
            "mu_strategy": self.mu_strategy,
            "obj_scaling_factor": 1.0 if self.obj_scaling == "auto" else self.obj_scaling,
            "print_level": 0,
            "sb": "yes",
        }
        order = self.pivot_order if self.pivot_order != "auto" else ("qamd" if length_border else "mumps")
        if self.linear_solver.lower() == "mumps" and order != "mumps":
            opts["mumps_pivot_order"] = PIVOT_ORDERS[order]
        opts.update(BARRIER_STARTS[self.barrier_start])
        opts.update(dict(self.extra))
        return opts

    def objective_weight(self, rest_cost: float) -> float:
        """Factor on the objective for a target whose rest-pose tracking error is ``rest_cost`` (rad²·s).

        1 for a numeric ``obj_scaling`` (IPOPT applies it); ``obj_scaling_reference / rest_cost``
        for ``"auto"``, at most ``MAX_OBJECTIVE_WEIGHT`` (a target that is almost zero everywhere
        must not get an unbounded weight).
        """
        if self.obj_scaling != "auto" or not rest_cost > 0:
            return 1.0
        return min(self.obj_scaling_reference / rest_cost, MAX_OBJECTIVE_WEIGHT)


@dataclass(frozen=True)
class AcceptanceOptions:
    """Which solves count as results (docs/model.md, "Validation").

    Attributes
    ----------
    accept_acceptable : bool
        Count IPOPT's ``Solved_To_Acceptable_Level`` as converged (default False: only
        ``Solve_Succeeded``).
    validation_mode : str
        ``"local"`` (default): every interval re-simulated from its knot stays within
        validation_tol rad, and the angular momentum about the pivot stays below momentum_tol
        of the largest single body's. ``"open_loop"``: the torques replayed from rest stay
        within validation_tol rad (a test of the chain's sensitivity at 4+ links).
    validation_tol : float
        Largest allowed angle gap, rad, between re-simulated and collocation torso/tail angles
        (default 1e-3); a converged solve over it is reported as ``Validation_Failed``.
    momentum_tol : float
        ``"local"`` mode: largest allowed ‖h(q, v)‖ relative to the largest single-body angular
        momentum about the pivot, dimensionless (default 1e-3).
    """

    accept_acceptable: bool = False
    validation_mode: str = "local"
    validation_tol: float = 1e-3
    momentum_tol: float = 1e-3

    def __post_init__(self) -> None:
        if not isinstance(self.accept_acceptable, bool):
            raise SettingError(f"solver.accept_acceptable must be true or false, got {self.accept_acceptable!r}",
                               "accept_acceptable")
        _choice("validation_mode", self.validation_mode, VALIDATION_MODES)
        _number("validation_tol", self.validation_tol)
        _number("momentum_tol", self.momentum_tol)


#: (group, field) → default of the settings :meth:`SolverOptions.to_dict` writes only when not at it. ``pivot_order``'s
#: ``"auto"`` gives every study chain the IPOPT options it had before the setting existed, so stores and specs from
#: before it keep their hash; for length variables in a basis it changes the ordering, which the code fingerprint of
#: every result records.
WRITTEN_UNLESS_DEFAULT = {("ipopt", "pivot_order"): "auto"}
_ALWAYS = object()

#: The groups of :class:`SolverOptions`, by attribute name.
GROUPS = {"transcription": TranscriptionOptions, "ipopt": IpoptOptions, "acceptance": AcceptanceOptions}
#: Flat name → (group, field) of every solver setting.
FLAT_NAMES = {("transcription" if f.name == "form" else f.name): (group, f.name)
              for group, cls in GROUPS.items() for f in fields(cls)}
#: (group, field) → flat name: the inverse of :data:`FLAT_NAMES`.
FIELD_NAMES = {where: name for name, where in FLAT_NAMES.items()}
#: The solver setting (flat name) that caps a start's time rather than changing its work: a start that converges
#: returns the same answer under any limit it finishes within. Problems that differ only in it are one problem to
#: the campaign planner's medians and to :func:`tailmorph.campaign.load_combined`.
TIME_LIMIT_SETTING = "max_wall_time"
@dataclass(frozen=True)
class SolverOptions:
    """Every solver setting: transcription, IPOPT and acceptance (see the module docstring).

    Build from flat names with :meth:`flat` (``SolverOptions.flat(dynamics="explicit",
    max_wall_time=300)``) or from the groups; change flat names with :meth:`with_`.
    """

    transcription: TranscriptionOptions = field(default_factory=TranscriptionOptions)
    ipopt: IpoptOptions = field(default_factory=IpoptOptions)
    acceptance: AcceptanceOptions = field(default_factory=AcceptanceOptions)

    @classmethod
    def flat(cls, **settings) -> "SolverOptions":
        """Options from flat names (the defaults elsewhere); ``extra`` may be a dict or pairs."""
        return cls().with_(**settings)

    def with_(self, **settings) -> "SolverOptions":
        """These options with the given flat names changed; ``extra`` entries are merged over the current ones."""
        unknown = sorted(set(settings) - set(FLAT_NAMES))
        if unknown:
            moved = [k for k in unknown if k in MOVED_KEYS]
            old = {k: RENAMED_SETTINGS[k] for k in unknown if k in RENAMED_SETTINGS}
            hint = (f"; {moved} are not solver options any more (Problem.torque_regularisation; the BLAS thread "
                    "count is a worker setting)" if moved else
                    f"; renamed: {', '.join(f'{k} is now {v}' for k, v in old.items())}" if old
                    else "; put raw IPOPT options under 'extra'")
            raise SettingError(f"unknown solver option(s) {unknown}{hint}", *unknown)
        changes: dict[str, dict] = {g: {} for g in GROUPS}
        for name, value in settings.items():
            group, fname = FLAT_NAMES[name]
            if name == "extra":
                value = tuple(sorted({**dict(self.ipopt.extra), **dict(value or ())}.items()))
            changes[group][fname] = value
        return replace(self, **{g: replace(getattr(self, g), **c) for g, c in changes.items() if c})

    def flat_dict(self) -> dict:
        """Every setting by flat name (``extra`` as a dict)."""
        d = {name: getattr(getattr(self, g), f) for name, (g, f) in FLAT_NAMES.items()}
        d["extra"] = dict(self.ipopt.extra)
        return d

    def to_dict(self) -> dict:
        """The nested shape ``{"transcription": {...}, "ipopt": {..., "extra": {...}}, "acceptance": {...}}``.

        Settings of :data:`WRITTEN_UNLESS_DEFAULT` are left out at their default, so that the specs and
        stores written before them keep their hash (a missing one reads back as the default).
        """
        d = {g: {f.name: getattr(getattr(self, g), f.name) for f in fields(cls)
                 if WRITTEN_UNLESS_DEFAULT.get((g, f.name), _ALWAYS) != getattr(getattr(self, g), f.name)}
             for g, cls in GROUPS.items()}
        d["ipopt"]["extra"] = dict(self.ipopt.extra)
        return d

    @classmethod
    def from_dict(cls, d: dict, stored: bool = False) -> "SolverOptions":
        """Inverse of :meth:`to_dict`; also reads flat tables (old stores, ``[solver]`` TOML). Missing fields take defaults.

        ``stored=True`` reads a table a store (or a solve record) wrote: a setting of
        :data:`ADDED_SETTINGS` it lacks takes the value stores used before it existed.
        A flat table's ``blas_threads`` is dropped (:func:`split_legacy`); a nonzero
        ``torque_regularisation`` raises — it belongs to the problem, so callers that read
        whole problems or specs take it out first with :func:`split_legacy`.
        """
        options = cls._from_table(d)
        if stored:
            given = set(d)  # flat names, or the groups' field names (as flat names) in the nested shape
            for g in GROUPS:
                given |= {FIELD_NAMES.get((g, k), k) for k in d[g]} if isinstance(d.get(g), dict) else set()
            missing = {k: v for k, v in ADDED_SETTINGS.items() if k not in given}
            options = options.with_(**missing) if missing else options
        return options

    @classmethod
    def _from_table(cls, d: dict) -> "SolverOptions":
        d = dict(d)
        if any(isinstance(d.get(g), dict) for g in GROUPS):
            unknown = sorted(set(d) - set(GROUPS))
            if unknown:
                raise ValueError(f"nested solver options: unknown group(s) {unknown}; use {', '.join(GROUPS)}")
            flat = {}
            for g, cls_ in GROUPS.items():
                group = renamed(dict(d.get(g) or {}))
                names = {f.name for f in fields(cls_)}
                if set(group) - names:
                    raise ValueError(f"unknown solver.{g} option(s) {sorted(set(group) - names)}")
                flat.update({FIELD_NAMES[g, k]: v for k, v in group.items()})
            return cls.flat(**flat)
        d, reg = split_legacy(d)
        if reg:
            raise ValueError(f"solver.torque_regularisation = {reg!r} belongs to the problem now: "
                             "set Problem.torque_regularisation (TOML: [objective] torque_regularisation)")
        return cls.flat(**d)
