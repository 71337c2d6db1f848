"""What is measured per solution (docs/model.md §5).

* tracking error — the objective, ∫‖Θ(q) − Θ_target‖² dt by Simpson quadrature, rad²·s;
* max tail-tip speed — max over collocation points of ‖ṗ_tip‖, m/s;
* per-joint effort — ∫ (u_pitch² + u_yaw²) dt per 2-DOF joint, Simpson, N²·m²·s;
* max total effort — max over points of uᵀu, (N·m)²;
* constraint activity — for each family (tail joint angle, tail joint velocity,
  torque, torque rate, total effort, collision) the fraction of collocation
  points (or interval ends, for the torque rate) at which some constraint of
  the family is within ``ACTIVE_TOL`` (relative, 1e-3) of its bound.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Mapping

import casadi as ca
import numpy as np
import pandas as pd

from ..dynamics.symbolic import tip_kinematics
from ..model.urdf import TORSO_SELECT
from ..schema import CONSTRAINT_FAMILIES
from ..transcription import hermite_simpson as hs
from .constraints import ACTIVE_TOL, ConstraintTable
from .problem import Problem
from .stored import float_or_nan

FAMILIES = CONSTRAINT_FAMILIES


@dataclass(frozen=True)
class Metrics:
    """Per-solution measurements; see the module docstring for definitions and units.

    Attributes
    ----------
    cost : float
        Tracking error, rad²·s.
    tip_speed_max : float
        Max tail-tip speed, m/s.
    joint_effort : tuple of float
        ∫ (u_pitch² + u_yaw²) dt per joint, base to tip, N²·m²·s.
    max_total_effort : float
        Max over the points of uᵀu, (N·m)².
    activity : dict
        ``{family: fraction of points where a constraint of the family is active}``.
    """

    cost: float
    tip_speed_max: float
    joint_effort: tuple[float, ...]
    max_total_effort: float
    activity: dict

    def __post_init__(self) -> None:
        object.__setattr__(self, "joint_effort", tuple(float(e) for e in self.joint_effort))
        object.__setattr__(self, "activity", dict(self.activity or {}))

    def to_dict(self) -> dict:
        """JSON-ready (``joint_effort`` a list): the ``metrics`` of the solve JSON and of the store."""
        d = asdict(self)
        d["joint_effort"] = list(self.joint_effort)
        return d

    @classmethod
    def from_dict(cls, d: Mapping) -> "Metrics":
        """Inverse of :meth:`to_dict` (a null number reads as NaN)."""
        return cls(cost=float_or_nan(d.get("cost")), tip_speed_max=float(d["tip_speed_max"]),
                   joint_effort=tuple(d["joint_effort"]), max_total_effort=float(d["max_total_effort"]),
                   activity={k: float_or_nan(v) for k, v in (d.get("activity") or {}).items()})


def tracking_cost(t: np.ndarray, q: np.ndarray, target: np.ndarray) -> float:
    n_int = (len(t) - 1) // 2
    w = hs.quadrature_weights(n_int, t[-1] / n_int)
    err = q[:, list(TORSO_SELECT)] - target
    return float(w @ (err * err).sum(axis=1))


def tip_speed(problem: Problem, q: np.ndarray, v: np.ndarray, lengths) -> np.ndarray:
    """(2N+1,) tail-tip speed, m/s."""
    tip = tip_kinematics(problem.n_links, problem.design.body)
    _, vel = tip.map(q.shape[0])(q.T, v.T, ca.repmat(ca.DM(lengths), 1, q.shape[0]))
    return np.linalg.norm(np.array(vel), axis=0)


def activity_series(problem: Problem, t, q, v, u, lengths) -> pd.DataFrame:
    """Tidy constraint usage over time: columns ``t, family, usage, active``.

    ``usage`` is the largest |value| / bound in the family at that time (1 = at
    the bound); for collision it is 1 + max g / (r₁ + r₂)² (1 = touching).
    Torque rates are evaluated at both ends of each interval and reported at
    the knots.
    """
    rows = ConstraintTable.for_problem(problem).usage(q, v, u, lengths)
    frames = []
    for fam in FAMILIES:
        usage = rows[fam]
        frames.append(pd.DataFrame({"t": t, "family": fam, "usage": usage, "active": usage >= 1 - ACTIVE_TOL}))
    return pd.concat(frames, ignore_index=True)


def compute_metrics(problem: Problem, t, q, v, u, target, lengths) -> Metrics:
    n_int = (len(t) - 1) // 2
    w = hs.quadrature_weights(n_int, t[-1] / n_int)
    u2 = u * u
    joint_effort = tuple(float(w @ (u2[:, 2 * i] + u2[:, 2 * i + 1])) for i in range(problem.n_links))
    act = activity_series(problem, t, q, v, u, lengths)
    activity = {}
    for fam, grp in act.groupby("family", sort=False):
        valid = grp["usage"].notna()
        activity[fam] = float(grp.loc[valid, "active"].mean()) if valid.any() else 0.0
    return Metrics(
        cost=tracking_cost(t, q, target),
        tip_speed_max=float(tip_speed(problem, q, v, lengths).max()),
        joint_effort=joint_effort,
        max_total_effort=float(u2.sum(axis=1).max()),
        activity=activity,
    )
