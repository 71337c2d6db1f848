"""Numeric reference dynamics with Pinocchio, built from the design's URDF.

Used to validate the symbolic functions and to re-simulate optimised
trajectories. Gravity is zero (docs/model.md §2: no gravity, no air, no contact).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..model.config import Limits, TailDesign
from ..model.urdf import design_to_urdf


@dataclass(frozen=True)
class PinocchioModel:
    """Immutable Pinocchio model of a design; call :meth:`create_data` per worker."""

    design: TailDesign
    model: pin.Model

    @classmethod
    def from_design(cls, design: TailDesign, limits: Limits | None = None) -> "PinocchioModel":
        model = pin.buildModelFromXML(design_to_urdf(design, limits))
        model.gravity.setZero()
        return cls(design=design, model=model)

    def create_data(self) -> pin.Data:
        return self.model.createData()

    @property
    def tip_frame(self) -> int:
        return self.model.getFrameId("tail_tip")

    def aba(self, data, q, v, u) -> np.ndarray:
        """(nq,) accelerations for tail torques ``u`` (2n,), torso unactuated."""
        return pin.aba(self.model, data, q, v, np.concatenate([np.zeros(3), u]))

    def rnea(self, data, q, v, a) -> np.ndarray:
        return pin.rnea(self.model, data, q, v, a)

    def mass_matrix(self, data, q) -> np.ndarray:
        M = pin.crba(self.model, data, q)
        return np.triu(M) + np.triu(M, 1).T

    def tip(self, data, q, v) -> tuple[np.ndarray, np.ndarray]:
        """Tip position (3,) m and linear velocity (3,) m/s in the world frame."""
        pin.forwardKinematics(self.model, data, q, v)
        pin.updateFramePlacements(self.model, data)
        fid = self.tip_frame
        vel = pin.getFrameVelocity(self.model, data, fid, pin.LOCAL_WORLD_ALIGNED).linear
        return data.oMf[fid].translation.copy(), np.array(vel)

    def tail_points(self, data, q) -> np.ndarray:
        """(n + 1, 3) world positions, m, of every tail joint (the proximal end of each link) and of the tip."""
        from ..model.urdf import tail_joint_names

        pin.forwardKinematics(self.model, data, q)
        pin.updateFramePlacements(self.model, data)
        joints = [self.model.getJointId(name) for name in tail_joint_names(self.design.n_links)[0::2]]  # pitch joints
        points = [data.oMi[j].translation.copy() for j in joints]
        return np.array(points + [data.oMf[self.tip_frame].translation.copy()])

    def angular_momentum(self, data, q, v) -> np.ndarray:
        """(3,) total angular momentum about the pivot (world origin), world frame, kg·m²/s."""
        pin.computeCentroidalMomentum(self.model, data, q, v)
        return np.array(data.hg.angular + np.cross(data.com[0], data.hg.linear))

    def momentum_map(self, data, q) -> np.ndarray:
        """(3, nv) matrix A(q) with h = A(q) v: the angular momentum about the pivot (world origin), world frame."""
        ag = pin.computeCentroidalMap(self.model, data, q)
        c = pin.centerOfMass(self.model, data, q)
        skew = np.array([[0.0, -c[2], c[1]], [c[2], 0.0, -c[0]], [-c[1], c[0], 0.0]])
        return np.array(ag[3:] + skew @ ag[:3])

    def body_angular_momenta(self, data, q, v) -> np.ndarray:
        """(bodies, 3) each body's angular momentum about the pivot (world origin), world frame, kg·m²/s.

        One row per joint of the model (massless intermediate frames give zero rows);
        the rows sum to :meth:`angular_momentum`.
        """
        pin.forwardKinematics(self.model, data, q, v)
        rows = [data.oMi[i].act(self.model.inertias[i] * data.v[i]).angular for i in range(1, self.model.njoints)]
        return np.array(rows)
