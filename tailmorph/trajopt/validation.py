"""Independent checks of an optimised trajectory (MODEL_SPEC §4, "Validation").

1. **Re-simulation**: the optimised torques, interpolated as the transcription
   assumes (piecewise quadratic), are applied to the Pinocchio model and
   integrated from rest with scipy's adaptive DOP853 (rtol = atol = 1e-10).
   The largest deviation of the simulated (q, v) from the collocation (q, v)
   over all collocation points is reported.
2. **Angular momentum**: no external moment acts about the pivot, so the total
   angular momentum about it stays zero. Its largest norm over the collocation
   states and over the simulated states is reported (Pinocchio, kg·m²/s).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from ..dynamics.reference import PinocchioModel
from ..model.config import TailDesign
from .guesses import simulate
from .problem import Problem


@dataclass(frozen=True)
class Validation:
    """Validation gaps of one solution.

    Attributes
    ----------
    max_state_error : float
        max |x_sim − x_colloc| over collocation points and states (rad or rad/s).
    max_angle_error : float
        Same, angles only, rad.
    max_angular_momentum : float
        max ‖h‖ over collocation states, kg·m²/s.
    max_angular_momentum_simulated : float
        max ‖h‖ over simulated states, kg·m²/s.
    """

    max_state_error: float
    max_angle_error: float
    max_angular_momentum: float
    max_angular_momentum_simulated: float

    def to_dict(self) -> dict:
        return asdict(self)


def validate(problem: Problem, t: np.ndarray, q: np.ndarray, v: np.ndarray, u: np.ndarray, lengths) -> Validation:
    """Re-simulate ``u`` (2N+1, 2n) and compare with the collocation states ``q``, ``v`` (2N+1, nq)."""
    q_sim, v_sim, _ = simulate(problem, t, u, lengths=lengths)
    design = TailDesign(tuple(lengths), problem.design.body)
    pm = PinocchioModel.from_design(design, problem.limits)
    data = pm.create_data()
    h_col = max(float(np.linalg.norm(pm.angular_momentum(data, qi, vi))) for qi, vi in zip(q, v))
    h_sim = max(float(np.linalg.norm(pm.angular_momentum(data, qi, vi))) for qi, vi in zip(q_sim, v_sim))
    ang = float(np.abs(q_sim - q).max())
    return Validation(
        max_state_error=max(ang, float(np.abs(v_sim - v).max())),
        max_angle_error=ang,
        max_angular_momentum=h_col,
        max_angular_momentum_simulated=h_sim,
    )
