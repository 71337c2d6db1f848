"""The trajectory-optimisation problem as frozen configuration (docs/model.md §4)."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from ..dynamics.collision import CollisionGeometry, min_arc_lengths
from ..model.config import Limits, TailDesign
from ..targets import FourierTarget, SampledTarget, default_targets, target_from_dict

#: Initial-guess kinds of docs/model.md §4, in the order they are tried.
START_KINDS = ("zero", "feasible", "line", "random1", "random2", "random3")
#: Extra start kinds: continuation from a smaller chain's solution.
EXTRA_START_KINDS = ("continuation",)


def parse_starts(value, where: str = "starts") -> tuple[str, ...]:
    """Start kinds from ``"all"``, a comma-separated string or a list; ``ValueError`` naming ``where`` otherwise."""
    if value == "all":
        return START_KINDS
    if isinstance(value, str):
        value = [k.strip() for k in value.split(",") if k.strip()]
    if not isinstance(value, (list, tuple)) or not all(isinstance(k, str) for k in value):
        raise ValueError(f"{where}: give 'all', a comma-separated string or a list of start kinds, got {value!r}")
    bad = [k for k in value if k not in START_KINDS]
    if bad or not value:
        raise ValueError(f"{where}: unknown start kind(s) {bad}; choose from {', '.join(START_KINDS)} or 'all'")
    return tuple(value)


@dataclass(frozen=True)
class Grid:
    """Time grid: ``duration`` s split into steps of ``dt`` s (defaults 0.5 s, 0.004 s → 125 intervals)."""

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


#: How the dynamics enter the NLP (see :class:`SolverOptions`).
DYNAMICS_FORMS = ("implicit", "explicit", "momentum")

#: Upper bound of the ``obj_scaling = "auto"`` weight (400× the factor of a median default target).
MAX_OBJECTIVE_WEIGHT = 4.0e4


@dataclass(frozen=True)
class SolverOptions:
    """IPOPT options (through CasADi). ``extra`` passes any other IPOPT option verbatim.

    Attributes
    ----------
    tol : float
        IPOPT ``tol`` (default 1e-6).
    max_iter : int
        IPOPT ``max_iter`` (default 1000).
    max_cpu_time : float
        Per-start wall limit, s (IPOPT ``max_wall_time``; default 600).
    linear_solver : str
        Default ``"mumps"`` (shipped with CasADi's IPOPT).
    mu_strategy : str
        ``"adaptive"`` (default) or ``"monotone"``.
    accept_acceptable : bool
        Count IPOPT's ``Solved_To_Acceptable_Level`` as converged (default False:
        only ``Solve_Succeeded``).
    expand : bool or None
        Expand the NLP to CasADi SX (faster evaluation, slower build). ``None``
        (default) expands for n ≤ 12 links.
    obj_scaling : float or "auto"
        How the objective is scaled for IPOPT. A number is passed as IPOPT's
        ``obj_scaling_factor`` (100 was tuned to the default targets, whose
        optimal tracking errors are O(1e-2) rad²·s: unscaled, the dual residuals
        sit far below the tolerances that steer IPOPT's barrier updates; ×100
        cut iterations 3–4× at n ≥ 3, ``benchmarks/README.md``). ``"auto"``
        (default) follows the problem: the objective is multiplied by
        ``obj_scaling_reference / J_rest``, where J_rest (rad²·s) is the
        tracking error of the rest pose (the target's own ∫‖θ‖² dt), so a
        gentler or harsher target set meets IPOPT at the same scale. The
        weight is an NLP parameter (no rebuild per target).
    obj_scaling_reference : float
        The scaled rest-pose cost of ``obj_scaling = "auto"`` (default 24: the
        median J_rest of the 100 default targets is 0.24 rad²·s, so a median
        default target gets the former factor of 100).
    transcription : str
        ``"separated"`` (default) or ``"compressed"`` Hermite–Simpson: the
        compressed form drops the midpoint q, v from the decision vector (they
        are the Hermite interpolant of the knots; their bounds become
        constraints). Measured at n = 4: 10 % less linear algebra but 2× the
        function-evaluation time and 2.7× the build, so not the default.
    blas_threads : int
        Threads of the OpenBLAS that CasADi's MUMPS links against (default 1).
        The KKT blocks are small, so extra threads only spin against the other
        worker on a 2-core machine (measured 25–40 % slower with 2).
    dynamics : str
        ``"implicit"`` (default): accelerations are variables and inverse
        dynamics (RNEA) is a constraint at every point. ``"explicit"``: the
        accelerations are the articulated-body algorithm's, ``a = aba(q, v, u)``;
        the KKT system is a third of the size per interval (linear algebra per
        iteration −60 % at n = 4) but its second derivatives cost 3–4× more to
        evaluate and ABA is singular at torso pitch ±90°; measured slower at
        n = 2 and faster at n = 4 (``benchmarks/README.md``), so not the default.
    validation_mode : str
        What decides whether a converged solve is a result (``docs/model.md``,
        "Validation"). ``"local"`` (default): the transcription's own accuracy —
        every interval re-simulated alone from its collocation knot state stays
        within ``validation_tol`` rad of the collocation angles, **and** the
        total angular momentum about the pivot along the collocation trajectory
        stays below ``momentum_tol`` times the largest angular momentum any
        single body carries. ``"open_loop"`` (the former default): the torques
        replayed from rest over the whole horizon stay within ``validation_tol``
        — chains of 4+ links amplify any small difference open loop (measured:
        variable n = 4, target 0, open-loop gap 0.29 rad with a local gap of
        1.4e-4 rad), so that test measures the chain's sensitivity. Every
        :class:`~tailmorph.trajopt.validation.Validation` carries both gaps and
        the open-loop replay's tracking error, whatever the mode.
    momentum_tol : float
        ``"local"`` mode: largest allowed ‖h(q, v)‖ along the collocation
        trajectory relative to the largest single-body angular momentum about
        the pivot (default 1e-3; see ``docs/model.md`` for the measurements).
    acceleration_scale : float
        Implicit form only: the NLP holds ``a / acceleration_scale`` instead of
        the accelerations a (rad/s²), so that they are O(1) like the angles
        (default 1.0: unscaled). IPOPT is not scale invariant (its Hessian
        regularisation and convergence tests act on the variables as given);
        see ``benchmarks/README.md`` for what this measured.
    torque_regularisation : float
        Adds ``torque_regularisation · ∫ uᵀu dt`` ((N·m)²·s) to the objective
        (default 0: the objective is the tracking error alone, docs/model.md §4).
        Not the study's problem: it makes the optimum unique in the directions
        the tracking error barely sees (light distal links of long chains).
        The reported ``cost`` is always the tracking error of the solution
        found; the solution is optimal for the regularised objective, so its
        tracking error is an upper bound on the unregularised optimum's. The
        multi-start keeps the start with the lowest tracking error, and the
        monotonicity in n (``campaign repair``) is not guaranteed for ε > 0.
    validation_tol : float
        Largest allowed gap, rad, between re-simulated and collocation torso/tail
        angles (default 1e-3). A converged solution over it is reported as failed
        with status ``Validation_Failed``.
    """

    tol: float = 1e-6
    max_iter: int = 1000
    max_cpu_time: float = 600.0
    linear_solver: str = "mumps"
    mu_strategy: str = "adaptive"
    accept_acceptable: bool = False
    expand: bool | None = None
    obj_scaling: float | str = "auto"
    obj_scaling_reference: float = 24.0
    blas_threads: int = 1
    transcription: str = "separated"
    dynamics: str = "implicit"
    validation_mode: str = "local"
    validation_tol: float = 1e-3
    momentum_tol: float = 1e-3
    acceleration_scale: float = 1.0
    torque_regularisation: float = 0.0
    extra: tuple[tuple[str, object], ...] = ()

    def __post_init__(self) -> None:
        numbers = {"tol": (float, int), "max_cpu_time": (float, int), "validation_tol": (float, int),
                   "acceleration_scale": (float, int), "momentum_tol": (float, int), "obj_scaling_reference": (float, int)}
        if self.obj_scaling != "auto":
            numbers["obj_scaling"] = (float, int)
        for name, types in numbers.items():
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, types) or not v > 0:
                raise ValueError(f"solver.{name} must be a number > 0, got {v!r}")
        reg = self.torque_regularisation
        if isinstance(reg, bool) or not isinstance(reg, (float, int)) or not reg >= 0:
            raise ValueError(f"solver.torque_regularisation must be a number >= 0, got {reg!r}")
        for name in ("max_iter", "blas_threads"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise ValueError(f"solver.{name} must be an integer >= 1, got {v!r}")
        if self.mu_strategy not in ("adaptive", "monotone"):
            raise ValueError(f"solver.mu_strategy must be 'adaptive' or 'monotone', got {self.mu_strategy!r}")
        if not isinstance(self.linear_solver, str):
            raise ValueError(f"solver.linear_solver must be a string, got {self.linear_solver!r}")
        if self.transcription not in ("compressed", "separated"):
            raise ValueError(f"transcription must be 'compressed' or 'separated', got {self.transcription!r}")
        if self.validation_mode not in ("open_loop", "local"):
            raise ValueError(f"solver.validation_mode must be 'open_loop' or 'local', got {self.validation_mode!r}")
        if self.dynamics not in DYNAMICS_FORMS:
            raise ValueError(f"solver.dynamics must be one of {', '.join(map(repr, DYNAMICS_FORMS))}, got {self.dynamics!r}")
        if self.dynamics == "momentum" and self.transcription != "separated":
            raise ValueError("solver.dynamics = 'momentum' needs transcription = 'separated' (the compressed midpoint "
                             "would not satisfy h = 0)")
        if self.dynamics == "explicit" and self.acceleration_scale != 1.0:
            raise ValueError("solver.acceleration_scale applies to implicit dynamics only (explicit has no acceleration variables)")

    def ipopt_options(self) -> dict:
        opts = {
            "tol": self.tol,
            "max_iter": self.max_iter,
            "max_wall_time": self.max_cpu_time,
            "linear_solver": self.linear_solver,
            "mu_strategy": self.mu_strategy,
            "obj_scaling_factor": 1.0 if self.obj_scaling == "auto" else self.obj_scaling,
            "print_level": 0,
            "sb": "yes",
        }
        opts.update(dict(self.extra))
        return opts

    def to_dict(self) -> dict:
        d = {k: getattr(self, k) for k in ("tol", "max_iter", "max_cpu_time", "linear_solver", "mu_strategy", "accept_acceptable", "expand", "obj_scaling", "obj_scaling_reference", "blas_threads", "transcription", "dynamics", "validation_mode",
                                     "validation_tol", "momentum_tol", "acceleration_scale", "torque_regularisation")}
        d["extra"] = dict(self.extra)
        return d

    def objective_weight(self, rest_cost: float) -> float:
        """Factor on the objective for a target whose rest-pose tracking error is ``rest_cost`` (rad²·s).

        1 for a numeric ``obj_scaling`` (IPOPT applies it); ``obj_scaling_reference / rest_cost``
        for ``"auto"``, at most ``MAX_OBJECTIVE_WEIGHT`` (a target that is almost zero everywhere
        must not get an unbounded weight).
        """
        if self.obj_scaling != "auto" or not rest_cost > 0:
            return 1.0
        return min(self.obj_scaling_reference / rest_cost, MAX_OBJECTIVE_WEIGHT)

    @classmethod
    def from_dict(cls, d: dict) -> "SolverOptions":
        """Inverse of :meth:`to_dict`; missing fields take their defaults."""
        d = dict(d)
        extra = d.pop("extra", {}) or {}
        unknown = set(d) - set(cls.__dataclass_fields__)
        if unknown:
            raise ValueError(f"unknown solver option(s) {sorted(unknown)}; put raw IPOPT options under 'extra'")
        return cls(**d, extra=tuple(sorted(extra.items())))


@dataclass(frozen=True)
class Problem:
    """One trajectory-optimisation problem: a design tracking one target.

    Attributes
    ----------
    design : TailDesign
        Body plan and link lengths (for ``variable_lengths`` the lengths are the initial guess).
    target : FourierTarget or SampledTarget
        Torso trajectory to follow.
    variable_lengths : bool
        Link lengths are decision variables (Σ l = Γ, l ≥ ``limits.min_link_length``).
    limits, grid, solver, collision
        See :class:`Limits`, :class:`Grid`, :class:`SolverOptions`, :class:`CollisionGeometry`.
    starts : tuple of str
        Initial-guess kinds, from :data:`START_KINDS` (+ ``"continuation"`` when a
        ``warm_start`` is supplied to :func:`~tailmorph.trajopt.solve.solve`).
    seed : int
        Seed of the random starts (combined with the target id).
    """

    design: TailDesign
    target: FourierTarget | SampledTarget
    variable_lengths: bool = False
    limits: Limits = field(default_factory=Limits)
    grid: Grid = field(default_factory=Grid)
    solver: SolverOptions = field(default_factory=SolverOptions)
    collision: CollisionGeometry = field(default_factory=CollisionGeometry)
    starts: tuple[str, ...] = START_KINDS
    seed: int = 0

    def __post_init__(self) -> None:
        bad = [s for s in self.starts if s not in START_KINDS + EXTRA_START_KINDS]
        if bad:
            raise ValueError(f"unknown start kind(s) {bad}; choose from {START_KINDS + EXTRA_START_KINDS}")
        if not self.starts:
            raise ValueError("starts: give at least one initial-guess kind")
        if abs(self.target.duration - self.grid.duration) > 1e-9:
            raise ValueError(
                f"target duration {self.target.duration} s does not match grid duration {self.grid.duration} s"
            )
        if self.variable_lengths:
            n, lmin = self.design.n_links, self.limits.min_link_length
            if n * lmin > self.design.body.tail_length + 1e-12:
                raise ValueError(
                    f"variable lengths: {n} links × min_link_length {lmin} m exceeds the tail length "
                    f"{self.design.body.tail_length} m; lower Limits.min_link_length or use fewer links"
                )

    @property
    def n_links(self) -> int:
        return self.design.n_links

    @property
    def config_name(self) -> str:
        mode = "variable" if self.variable_lengths else ("uniform" if self.design.is_uniform else "custom")
        return f"{mode}-{self.n_links}"

    def with_(self, **changes) -> "Problem":
        return replace(self, **changes)

    def collision_pairs(self) -> tuple[tuple[int, int], ...]:
        """The (tail point, torso sphere) pairs this problem constrains (see :mod:`tailmorph.dynamics.collision`)."""
        arcs = min_arc_lengths(self.design.lengths, self.variable_lengths, self.limits.min_link_length,
                               self.design.body.tail_length)
        return self.collision.checked_pairs(arcs, self.design.body)

    def to_dict(self) -> dict:
        return {
            "design": self.design.to_dict(),
            "target": self.target.to_dict(),
            "variable_lengths": self.variable_lengths,
            "limits": self.limits.to_dict(),
            "grid": self.grid.to_dict(),
            "solver": self.solver.to_dict(),
            "collision": self.collision.to_dict(),
            "starts": list(self.starts),
            "seed": self.seed,
        }

    @classmethod
    def from_dict(cls, d: dict) -> "Problem":
        from ..model.config import BodyPlan

        design = TailDesign(lengths=tuple(d["design"]["lengths"]), body=BodyPlan.from_dict(d["design"]["body"]))
        grid = d.get("grid", {})
        return cls(
            design=design,
            target=target_from_dict(d["target"]),
            variable_lengths=bool(d.get("variable_lengths", False)),
            limits=Limits.from_dict(d.get("limits", {})),
            grid=Grid(dt=grid.get("dt", 0.004), duration=grid.get("duration", 0.5)),
            solver=SolverOptions.from_dict(d.get("solver", {})),
            collision=CollisionGeometry(**d.get("collision", {})),
            starts=tuple(d.get("starts", START_KINDS)),
            seed=int(d.get("seed", 0)),
        )


def default_problem(n_links: int, target_id: int = 0, variable_lengths: bool = False, **kw) -> Problem:
    """Convenience: uniform n-link design on default target ``target_id``."""
    return Problem(design=TailDesign.uniform(n_links), target=default_targets([target_id])[0], variable_lengths=variable_lengths, **kw)
