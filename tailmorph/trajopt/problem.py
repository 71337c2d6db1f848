"""The trajectory-optimisation problem as frozen configuration (docs/model.md §4)."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from ..dynamics.collision import CollisionGeometry, min_arc_lengths
from ..model.config import Limits, TailDesign
from ..targets import FourierTarget, SampledTarget, default_targets, target_from_dict
from .options import DYNAMICS_FORMS, MAX_OBJECTIVE_WEIGHT, SolverOptions, split_legacy  # noqa: F401 (re-exported)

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


def check_torque_regularisation(value, name: str = "torque_regularisation") -> float:
    """``value`` as the regulariser ε ((N·m)⁻²·s⁻¹ weight, ≥ 0); ValueError naming ``name`` otherwise."""
    if isinstance(value, bool) or not isinstance(value, (float, int)) or not value >= 0:
        raise ValueError(f"{name} must be a number >= 0, got {value!r}")
    return float(value)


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
    torque_regularisation : float
        Adds torque_regularisation · ∫ uᵀu dt ((N·m)²·s) to the objective (default 0: the
        objective is the tracking error alone, docs/model.md §4). A property of the problem,
        not of the solver (before the split it was a solver option; old tables still load).
        Not the study's problem: it makes the optimum unique in the directions the tracking
        error barely sees (light distal links of long chains). The reported ``cost`` is always
        the tracking error of the solution found, an upper bound on the unregularised optimum's;
        the multi-start keeps the start with the lowest tracking error, and the monotonicity in
        n (``campaign repair``) is not guaranteed for ε > 0.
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
    torque_regularisation: float = 0.0

    def __post_init__(self) -> None:
        check_torque_regularisation(self.torque_regularisation)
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
            "torque_regularisation": self.torque_regularisation,
        }

    @classmethod
    def from_dict(cls, d: dict) -> "Problem":
        from ..model.config import BodyPlan

        design = TailDesign(lengths=tuple(d["design"]["lengths"]), body=BodyPlan.from_dict(d["design"]["body"]))
        grid = d.get("grid", {})
        solver, reg = split_legacy(d.get("solver", {}))  # a dict written before the split holds the regulariser
        return cls(
            design=design,
            target=target_from_dict(d["target"]),
            variable_lengths=bool(d.get("variable_lengths", False)),
            limits=Limits.from_dict(d.get("limits", {})),
            grid=Grid(dt=grid.get("dt", 0.004), duration=grid.get("duration", 0.5)),
            solver=SolverOptions.from_dict(solver, stored=True),
            collision=CollisionGeometry(**d.get("collision", {})),
            starts=tuple(d.get("starts", START_KINDS)),
            seed=int(d.get("seed", 0)),
            torque_regularisation=float(d.get("torque_regularisation", reg or 0.0)),
        )


def default_problem(n_links: int, target_id: int = 0, variable_lengths: bool = False, **kw) -> Problem:
    """Convenience: uniform n-link design on default target ``target_id``."""
    return Problem(design=TailDesign.uniform(n_links), target=default_targets([target_id])[0], variable_lengths=variable_lengths, **kw)
