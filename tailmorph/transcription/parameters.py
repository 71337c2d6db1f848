"""Where every value sits in the parameter vector p of a Hermite–Simpson NLP (:class:`ParameterLayout`)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import casadi as ca
import numpy as np

from .blocks import Blocks


@dataclass(frozen=True)
class ParameterLayout:
    """p = [target angles, lengths, objective weight].

    ``target``: (n_angles, 2N+1) per point roll, pitch, yaw (rad; p holds them
    point-major); ``lengths``: (n,) m, those of a fixed design (variable lengths
    are in w, and these are ignored); ``objective_weight``: (1,), the objective's
    scale factor.
    """

    n_points: int
    n_lengths: int
    n_angles: int = 3

    @cached_property
    def blocks(self) -> Blocks:
        return Blocks.of(target=self.n_angles * self.n_points, lengths=self.n_lengths, objective_weight=1)

    @property
    def size(self) -> int:
        return self.blocks.size

    def pack(self, target_angles, lengths, objective_weight: float) -> np.ndarray:
        """(2N+1, n_angles) target angles rad, (n,) lengths m and the objective weight → p (size,)."""
        target = np.asarray(target_angles, float)
        lengths = np.asarray(lengths, float)
        if target.shape != (self.n_points, self.n_angles):
            raise ValueError(f"target angles: shape {target.shape}, expected (points, angles) = "
                             f"({self.n_points}, {self.n_angles})")
        if lengths.shape != (self.n_lengths,):
            raise ValueError(f"lengths: shape {lengths.shape}, expected ({self.n_lengths},)")
        values = {"target": target.ravel(), "lengths": lengths, "objective_weight": float(objective_weight)}
        return self.blocks.place(values, 1)[0]

    def target(self, p):
        """Symbolic p → (n_angles, 2N+1) target angles, column per point."""
        return ca.reshape(p[self.blocks.slice("target")], self.n_angles, self.n_points)

    def lengths(self, p):
        return p[self.blocks.slice("lengths")]

    def objective_weight(self, p):
        return p[self.blocks.slice("objective_weight")]
