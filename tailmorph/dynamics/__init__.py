"""Dynamics: symbolic CasADi functions (checked against Pinocchio) and the Pinocchio reference."""

from .collision import CollisionGeometry, collision_function
from .symbolic import (
    angular_momentum,
    forward_dynamics,
    inverse_dynamics,
    mass_matrix,
    tail_points,
    tip_kinematics,
)

__all__ = [
    "CollisionGeometry",
    "collision_function",
    "angular_momentum",
    "forward_dynamics",
    "inverse_dynamics",
    "mass_matrix",
    "tail_points",
    "tip_kinematics",
]
