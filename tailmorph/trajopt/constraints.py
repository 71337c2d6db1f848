"""The constraint families of docs/model.md §3, each defined once.

Every limit of :class:`~tailmorph.model.config.Limits` (and the collision
spheres) is one :class:`Family` here: which values it constrains, its bound,
and how its *usage* is measured (1 = at the bound). The NLP assembles its
variable bounds and constraint rows from this table, the start guesses are
accepted when every usage is ≤ 1, and the metrics report the fraction of
points where a usage is within ``ACTIVE_TOL`` of 1. Three kinds:

* ``box`` — a bound on a decision variable: torso and tail angles and rates
  (rad, rad/s) and the tail torques (N·m), |x| ≤ bound;
* ``point`` — a function of one collocation point, ≤ its upper bound: the
  total effort uᵀu ≤ E ((N·m)²), the collision values g ≤ 0 (m²) and, when
  the tail is kept clear of itself, the self-collision values (m²);
* ``interval`` — the torque rate at both ends of each interval's quadratic
  control, |u̇| ≤ R (N·m/s).

Usage: |value| / bound for two-sided families, value / E for the effort and
1 + g / (r₁ + r₂)² for collision and 1 + g / (2 r)² for self-collision (1 = touching).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import casadi as ca
import numpy as np

from ..dynamics.collision import CollisionGeometry, collision_function, self_collision_function
from ..model.config import BodyPlan, Limits
from ..transcription import hermite_simpson as hs

#: A usage within this (relative) distance of 1 counts as active.
ACTIVE_TOL = 1e-3


@dataclass(frozen=True)
class Family:
    """One constraint family: its name, kind (``box``, ``point``, ``interval``) and bound.

    ``bound`` is in the family's units; ``lower``/``upper`` are the NLP's bounds on the
    family's value (for ``box`` families, on the variables themselves).
    """

    name: str
    kind: str
    bound: float
    lower: float
    upper: float
    usage_scale: float

    def usage(self, value: np.ndarray) -> np.ndarray:
        """Usage of numeric values (any shape): 1 at the bound."""
        value = np.asarray(value, float)
        if self.lower == -self.upper:  # two-sided
            return np.abs(value) / self.bound
        return 1.0 + (value - self.upper) / self.usage_scale


@dataclass(frozen=True)
class ConstraintTable:
    """The constraint families of one chain.

    ``pairs`` are the (tail point, torso sphere) pairs checked for collision
    (:meth:`tailmorph.trajopt.problem.Problem.collision_pairs`); ``dt`` (s) is
    the interval width the torque rate is measured over. ``synergy_basis``: Φ
    (2n × 2m, rows as tuples) when one actuator drives each basis column
    (:mod:`tailmorph.model.basis`): the torque bound, the rate limit and the effort
    limit then hold for the actuator forces f = Φᵀ τ, not for the joint torques τ. ``self_pairs``: the
    (tail point, tail point) pairs kept apart (:meth:`tailmorph.trajopt.problem.Problem.self_pairs`; empty: no
    self-collision rows, and no ``self_collision`` family in the values and usages); ``self_gated``: those rows
    are gated by the pairs' arc lengths (variable lengths, :func:`~tailmorph.dynamics.collision.arc_gate`).
    """

    n_links: int
    body: BodyPlan
    limits: Limits
    collision: CollisionGeometry
    pairs: tuple[tuple[int, int], ...]
    dt: float
    synergy_basis: tuple[tuple[float, ...], ...] | None = None
    self_pairs: tuple[tuple[int, int], ...] = ()
    self_gated: bool = False

    @classmethod
    def for_problem(cls, problem) -> "ConstraintTable":
        chain = problem.chain
        synergy = None
        if not chain.is_full and chain.actuation == "synergy":
            synergy = tuple(map(tuple, chain.tail_matrix(problem.design.lengths).tolist()))
        return cls(problem.n_links, problem.design.body, problem.limits, problem.collision,
                   problem.collision_pairs(), problem.grid.dt, synergy, problem.self_pairs(), problem.variable_lengths)

    @property
    def n_actuators(self) -> int:
        """Actuators per point: one per tail joint (2n), or one per basis column (synergy)."""
        return 2 * self.n_links if self.synergy_basis is None else len(self.synergy_basis[0])

    def actuator_forces(self, tau: np.ndarray) -> np.ndarray:
        """Point-major joint torques (m, 2n) → the bounded actuator values (m, n_actuators): τ, or τ Φ (synergy)."""
        return tau if self.synergy_basis is None else np.asarray(tau, float) @ np.array(self.synergy_basis, float)

    # ------------------------------------------------------------ the table
    @cached_property
    def families(self) -> dict[str, Family]:
        lim = self.limits

        def two_sided(name, kind, bound):
            return Family(name, kind, bound, -bound, bound, bound)

        fams = [
            two_sided("torso_angle", "box", lim.torso_range),
            two_sided("joint_angle", "box", lim.joint_range),
            two_sided("torso_velocity", "box", lim.torso_velocity),
            two_sided("joint_velocity", "box", lim.joint_velocity),
            two_sided("torque", "box", lim.torque),
            Family("total_effort", "point", lim.total_effort, -np.inf, lim.total_effort, lim.total_effort),
            Family("collision", "point", 0.0, -np.inf, 0.0, self.collision_scale),
            Family("self_collision", "point", 0.0, -np.inf, 0.0, self.collision.self_distance(self.body) ** 2),
            two_sided("torque_rate", "interval", lim.torque_rate),
        ]
        return {f.name: f for f in fams}

    @cached_property
    def collision_function(self) -> ca.Function:
        """``g(q_tail (2n,), lengths (n,)) -> (n_pairs,)``, ≤ 0 when clear, m²."""
        return collision_function(self.n_links, self.body, self.collision, pairs=self.pairs)

    @cached_property
    def self_collision_function(self) -> ca.Function:
        """``g(q_tail (2n,), lengths (n,)) -> (n_self_pairs,)``, ≤ 0 when the tail is clear of itself, m²."""
        return self_collision_function(self.n_links, self.self_pairs, self.body, self.collision, gated=self.self_gated)

    @property
    def n_collision(self) -> int:
        return self.collision_function.size1_out(0)

    @cached_property
    def collision_scale(self) -> float:
        """(r_tail + r_torso)², m²: the collision value's scale in the usage."""
        _, r_torso = self.collision.torso_centres_radius(self.body)
        return (r_torso + self.collision.tail_sphere_radius(self.body)) ** 2

    # ------------------------------------------------------------ box bounds
    def state_bound(self) -> np.ndarray:
        """(2·nq,) |[q, v]| ≤ bound: torso angles, tail angles, torso rates, tail rates."""
        bounds = self.joint_bounds()
        return np.concatenate([bounds["q"], bounds["v"]])

    def joint_bounds(self) -> dict[str, np.ndarray]:
        """Joint-space |q| and |v| bounds by name, (nq,) each: torso then tail (the halves of :meth:`state_bound`)."""
        f, n2 = self.families, 2 * self.n_links
        return {"q": np.array([f["torso_angle"].bound] * 3 + [f["joint_angle"].bound] * n2),
                "v": np.array([f["torso_velocity"].bound] * 3 + [f["joint_velocity"].bound] * n2)}

    def torque_bound(self) -> np.ndarray:
        """(n_actuators,) |u| ≤ bound, N·m."""
        return np.full(self.n_actuators, self.families["torque"].bound)

    # ------------------------------------------------------------ values (CasADi or NumPy)
    def point_values(self, q, u, lengths) -> dict:
        """Symbolic values of the ``point`` families at one point (CasADi columns)."""
        values = {"total_effort": ca.dot(u, u), "collision": self.collision_function(q[3:], lengths)}
        if self.self_pairs:
            values["self_collision"] = self.self_collision_function(q[3:], lengths)
        return values

    def interval_values(self, u_k, u_m, u_k1):
        """Torque rates (start, end) of an interval's quadratic control (CasADi or NumPy, shaped like the controls)."""
        return hs.control_rates(u_k, u_m, u_k1, self.dt)

    # ------------------------------------------------------------ numeric usage
    def usage(self, q: np.ndarray, v: np.ndarray, u: np.ndarray, lengths) -> dict[str, np.ndarray]:
        """Largest usage per family at every collocation point: name → (2N+1,).

        ``q, v`` (2N+1, nq), ``u`` (2N+1, 2n) joint torques, ``lengths`` (n,) m. Torque rates are
        evaluated at both ends of each interval and reported at the knots (NaN at
        midpoints); collision is NaN everywhere when no pair is checked. With synergy
        actuation the torque, effort and rate families are those of the actuator forces.
        """
        f = self.families
        m = q.shape[0]
        u = self.actuator_forces(u)
        out = {
            "torso_angle": f["torso_angle"].usage(q[:, :3]).max(axis=1),
            "joint_angle": f["joint_angle"].usage(q[:, 3:]).max(axis=1),
            "torso_velocity": f["torso_velocity"].usage(v[:, :3]).max(axis=1),
            "joint_velocity": f["joint_velocity"].usage(v[:, 3:]).max(axis=1),
            "torque": f["torque"].usage(u).max(axis=1),
            "total_effort": f["total_effort"].usage((u * u).sum(axis=1)),
        }
        r0, r1 = self.interval_values(u[0:-1:2], u[1::2], u[2::2])
        rate = np.full(m, np.nan)
        rate[0:-1:2] = f["torque_rate"].usage(r0).max(axis=1)
        rate[2::2] = np.fmax(rate[2::2], f["torque_rate"].usage(r1).max(axis=1))
        out["torque_rate"] = rate
        if self.n_collision:
            out["collision"] = f["collision"].usage(self.collision_values(q, lengths).max(axis=0))
        else:
            out["collision"] = np.full(m, np.nan)
        if self.self_pairs:
            L = np.tile(np.asarray(lengths, float)[:, None], m)
            g = np.array(self.self_collision_function.map(m)(q[:, 3:].T, L))
            out["self_collision"] = f["self_collision"].usage(g.max(axis=0))
        return out

    def collision_values(self, q: np.ndarray, lengths) -> np.ndarray:
        """(n_pairs, m) collision values at ``m`` points, m² (≤ 0 when clear); ``q`` (m, nq), ``lengths`` (n,) m."""
        m = q.shape[0]
        L = np.tile(np.asarray(lengths, float)[:, None], m)
        return np.array(self.collision_function.map(m)(q[:, 3:].T, L))

    def within(self, q, v, u, lengths) -> bool:
        """True when every family's usage is ≤ 1 at every point (the start guesses' test)."""
        return all(not (np.nan_to_num(x, nan=0.0) > 1.0).any() for x in self.usage(q, v, u, lengths).values())
