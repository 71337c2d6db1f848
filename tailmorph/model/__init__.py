"""The model: body plan, limits, tail designs and their URDF."""

from .config import BodyPlan, DesignError, Limits, TailDesign, box_inertia
from .urdf import TORSO_JOINTS, design_to_urdf, joint_names, tail_joint_names

__all__ = [
    "BodyPlan",
    "DesignError",
    "Limits",
    "TailDesign",
    "box_inertia",
    "TORSO_JOINTS",
    "design_to_urdf",
    "joint_names",
    "tail_joint_names",
]
