"""The trajectory-optimisation problem as frozen configuration (docs/model.md §4)."""

from __future__ import annotations

from dataclasses import dataclass, replace

from ..dynamics.collision import CollisionGeometry, min_arc_lengths  # noqa: F401 (re-exported)
from ..model.config import Limits, TailDesign  # noqa: F401 (re-exported)
from ..targets import FourierTarget, SampledTarget, default_targets, target_from_dict
from .errors import SettingError
from .options import DYNAMICS_FORMS, MAX_OBJECTIVE_WEIGHT, SolverOptions  # noqa: F401 (re-exported)
from .settings import (  # noqa: F401 (re-exported: their home is .settings)
    EXTRA_START_KINDS, START_KINDS, CarriesSettings, Grid, check_target_duration, ProblemSettings, check_torque_regularisation, merge_settings,
    parse_starts, split_settings,
)

@dataclass(frozen=True, init=False)
class Problem(CarriesSettings):
    """One trajectory-optimisation problem: a design tracking one target under :class:`ProblemSettings`.

    ``Problem(design, target, variable_lengths=False, settings=None, **settings_attributes)``:
    the settings' attributes (``limits``, ``grid``, ``solver``, ``collision``, ``starts``,
    ``seed``, ``torque_regularisation``) may be given directly and are read back as
    attributes of the problem (``problem.limits`` is ``problem.settings.limits``).

    Attributes
    ----------
    design : TailDesign
        Body plan and link lengths (for ``variable_lengths`` the lengths are the initial guess).
    target : FourierTarget or SampledTarget
        Torso trajectory to follow.
    variable_lengths : bool
        Link lengths are decision variables (Σ l = Γ, l ≥ ``limits.min_link_length``).
    settings : ProblemSettings
        Limits, grid, solver, collision, starts, seed and the objective's torque regulariser
        (see :class:`~tailmorph.trajopt.settings.ProblemSettings`). The reported ``cost`` is
        always the tracking error; with ``torque_regularisation`` > 0 the monotonicity in n
        (``campaign repair``) is not guaranteed.
    """

    design: TailDesign
    target: FourierTarget | SampledTarget
    variable_lengths: bool
    settings: ProblemSettings

    def __init__(self, design: TailDesign, target, variable_lengths: bool = False,
                 settings: ProblemSettings | None = None, **settings_attributes) -> None:
        settings = merge_settings(settings, settings_attributes, "Problem")
        object.__setattr__(self, "design", design)
        object.__setattr__(self, "target", target)
        object.__setattr__(self, "variable_lengths", bool(variable_lengths))
        object.__setattr__(self, "settings", settings)
        self._check()

    def _check(self) -> None:
        check_target_duration(self.target, self.grid)
        if not self.chain.is_full:
            try:
                self.chain.n_modes(self.n_links)
            except ValueError as exc:
                raise SettingError(str(exc), "modes") from None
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
    def lengths_mode(self) -> str:
        """``"variable"``, ``"uniform"`` or ``"explicit"`` (the ``lengths_mode`` vocabulary of :mod:`tailmorph.schema`)."""
        from ..schema import lengths_mode

        return lengths_mode(self.variable_lengths, self.design.is_uniform)

    @property
    def config_name(self) -> str:
        return f"{self.lengths_mode}-{self.n_links}"

    def with_(self, **changes) -> "Problem":
        """This problem with attributes changed: its own (``design``, ``target``, ``variable_lengths``,
        ``settings``) and the settings' (``grid=``, ``solver=``, ``starts=`` …)."""
        own, attributes = split_settings(changes)
        settings = own.pop("settings", self.settings)
        return replace(self, **own, settings=settings.with_(**attributes))

    def collision_pairs(self) -> tuple[tuple[int, int], ...]:
        """The (tail point, torso sphere) pairs this problem constrains (see :mod:`tailmorph.dynamics.collision`)."""
        arcs = min_arc_lengths(self.design.lengths, self.variable_lengths, self.limits.min_link_length,
                               self.design.body.tail_length)
        return self.collision.checked_pairs(arcs, self.design.body)

    def self_pairs(self) -> tuple[tuple[int, int], ...]:
        """The (tail point, tail point) pairs this problem keeps apart (``collision.self_collision``): the far pairs
        of fixed lengths, every non-adjacent pair (rows gated by arc length) of variable ones; see
        :mod:`tailmorph.dynamics.collision`."""
        return self.collision.self_pairs(self.design.lengths, self.design.body, self.variable_lengths)

    def to_dict(self) -> dict:
        return {
            "design": self.design.to_dict(),
            "target": self.target.to_dict(),
            "variable_lengths": self.variable_lengths,
            **self.settings.to_dict(),
        }

    @classmethod
    def from_dict(cls, d: dict) -> "Problem":
        from ..model.config import BodyPlan

        design = TailDesign(lengths=tuple(d["design"]["lengths"]), body=BodyPlan.from_dict(d["design"]["body"]))
        return cls(design, target_from_dict(d["target"]), bool(d.get("variable_lengths", False)),
                   ProblemSettings.from_dict(d, stored=True))


def default_problem(n_links: int, target_id: int = 0, variable_lengths: bool = False, **kw) -> Problem:
    """Convenience: uniform n-link design on default target ``target_id``."""
    return Problem(design=TailDesign.uniform(n_links), target=default_targets([target_id])[0], variable_lengths=variable_lengths, **kw)
