"""A built NLP (:class:`TranscribedNLP`): the CasADi IPOPT solver, its bounds, and w ↔ joint-space arrays.

Built by :func:`tailmorph.trajopt.nlp.build_nlp`; read by the solve (:mod:`tailmorph.trajopt.solve`), which
packs its starts and unpacks its answers in joint space through :meth:`TranscribedNLP.pack` and
:meth:`TranscribedNLP.unpack` whatever the layout of w (with or without a joint-space basis).
"""

from __future__ import annotations

from dataclasses import dataclass
import casadi as ca
import numpy as np

from ..transcription.layout import Layout

@dataclass
class TranscribedNLP:
    """A built NLP: the CasADi IPOPT solver, bounds and the layout of ``w``."""

    key: object  # the NLPKey of tailmorph.trajopt.nlp (not imported here: nlp imports this module)
    layout: Layout
    solver: ca.Function
    lbx: np.ndarray
    ubx: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    build_seconds: float
    accelerations: ca.Function | None = None
    tracking_cost: ca.Function | None = None
    joint_torques: ca.Function | None = None

    @property
    def explicit(self) -> bool:
        return self.key.dynamics == "explicit"

    @property
    def n_points(self) -> int:
        return self.layout.n_points

    @property
    def nq(self) -> int:
        return self.layout.nq

    @property
    def nu(self) -> int:
        return self.layout.nu

    @property
    def nz(self) -> int:
        """Decision variables per collocation point: [q, v, a, u] (implicit) or [q, v, u] (explicit)."""
        return self.layout.nz

    @property
    def n_links(self) -> int:
        return self.key.n_links

    @property
    def n_grid_vars(self) -> int:
        """Length of ``w`` without the lengths."""
        return self.layout.n_grid

    def pack(self, q, v, a, u, lengths) -> np.ndarray:
        """Joint-space arrays q, v, a (2N+1, nq), tail torques u (2N+1, 2n) and lengths (n,) → w (see
        :class:`~tailmorph.transcription.layout.Layout`); with a basis, their least-squares coordinates (starts)."""
        lay = self.layout
        if lay.basis is None:
            return lay.pack(q, v, a, u, lengths)
        return lay.pack(lay.from_joint(q), lay.from_joint(v), lay.from_joint(a), lay.forces_from_joint(u), lengths)

    def _accelerations(self, Z: np.ndarray, lengths) -> np.ndarray:
        """Explicit form: (m, nz) points → (m, nq) accelerations from the articulated-body algorithm."""
        L, m = np.asarray(lengths, float), len(Z)
        return np.asarray(self.accelerations.map(m)(Z.T, np.tile(L, (m, 1)).T)).T

    def unpack(self, w, lengths=None) -> dict:
        """w → dict of q, v, a, u arrays (2N+1, ·) and lengths (n,) or None.

        In the explicit form the accelerations are evaluated from the states and
        torques; fixed designs must pass their ``lengths`` (m) for that.
        """
        lay = self.layout
        w = np.asarray(w, float).ravel()
        L = lay.lengths(w) if self.key.variable_lengths else lengths
        if self.explicit and L is None:
            raise ValueError("unpack of an explicit-dynamics NLP needs the design's lengths")
        out = lay.unpack(w, knot_accelerations=(lambda K: self._accelerations(K, L)) if self.explicit else None)
        if self.explicit:
            points = lay.stored.place({name: out[name] for name in lay.stored.names}, lay.n_points)
            out["a"] = self._accelerations(points, L)
        if lay.basis is not None:  # joint space for every reader; u: the joint torques along the motion
            out.update({k: lay.to_joint(out[k]) for k in ("q", "v", "a")})
            if lay.synergy:
                out["actuator_forces"] = out["u"]
                L = out["lengths"] if out["lengths"] is not None else lengths
                m = lay.n_points
                out["u"] = np.asarray(self.joint_torques.map(m)(out["q"].T, out["v"].T, out["a"].T,
                                                                np.tile(np.asarray(L, float), (m, 1)).T)).T
        return out

    def params(self, target_angles: np.ndarray, lengths, objective_weight: float) -> np.ndarray:
        """(2N+1, 3) target roll/pitch/yaw, (n,) lengths and the objective's scale factor → p (see :class:`ParameterLayout`)."""
        return self.key.parameters.pack(target_angles, lengths, objective_weight)
