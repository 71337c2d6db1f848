"""Joint-space bases for long tails: q_tail(t) = Φ c(t) (docs/model.md, "Long chains").

A tail of n links has 2n joint angles (pitch and yaw of each joint, URDF order
``tail_1_pitch, tail_1_yaw, tail_2_pitch, …``). A basis restricts them to
q_tail = Φ c with Φ ∈ R^{2n×2m}: m functions φ_j of the joint's place along the
tail, the same for both planes, so Φ = φ ⊗ I₂ in that interleaved order
(column 2j is mode j in pitch, 2j+1 mode j in yaw) and c holds
``c_0_pitch, c_0_yaw, c_1_pitch, …``. Three kinds (:data:`BASES`):

* ``identity`` — φ = I (m = n): the full model, every joint free.
* ``lumped`` — k rigid groups of contiguous links with equal link counts (sizes
  differ by at most one, the extra links proximal): φ selects the first joint of
  each group and locks the others. The lumped k-link tail: with synergy
  actuation it *is* the k-link model of the grouped lengths.
* ``smooth`` — Legendre polynomials P_0 … P_{m−1} of the joint's normalised
  position along the tail, weighted by its link's share of the tail length:
  φ_ij = P_j(2 s_i − 1) · l_i / L, where s_i = (l_1 + … + l_{i−1}) / L is where
  joint i sits (at the proximal end of link i) and L the tail length. This is
  the modal (Chirikjian–Burdick) description of a backbone: c_j is the j-th
  Legendre coefficient of the curvature along the arc length, so a joint's share
  of the bend follows where the bones are and how long they are, not its index,
  and the same coefficients give the same backbone shape whatever n (c_0 is the
  tail's total bend, rad). The bases are nested: smooth(m) ⊂ smooth(m + 1), and
  smooth(n) spans the same motions as identity (Legendre polynomials of degree
  < n are independent on n distinct positions).

Actuation (:data:`ACTUATIONS`): ``motors`` (the study's: every joint has its
motor, its torque τ_i = RNEA along the restricted motion keeps the per-joint
bound and rate limit, and τᵀτ ≤ E) or ``synergy`` (one actuator per basis column,
a muscle or branched tendon driving several joints: its generalised force
f = Φᵀ τ carries the bound, the rate limit and the effort limit; the constraint
torques that keep the joints on the basis are not actuator effort).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .config import DesignError

#: Joint-space bases (see the module docstring).
BASES = ("identity", "smooth", "lumped")
#: Actuation models (see the module docstring).
ACTUATIONS = ("motors", "synergy")


def equal_count_groups(n_links: int, k: int) -> list[list[int]]:
    """k contiguous groups of link numbers (1-based) with sizes differing by at most one, larger groups proximal."""
    if not isinstance(k, (int, np.integer)) or isinstance(k, bool) or k < 1:
        raise DesignError(f"the number of groups must be an integer >= 1, got {k!r}")
    if k > n_links:
        raise DesignError(f"{k} groups is more than the tail's {n_links} links")
    return [list(map(int, g + 1)) for g in np.array_split(np.arange(n_links), int(k))]


def joint_positions(lengths) -> np.ndarray:
    """(n,) normalised position s_i ∈ [0, 1) of each tail joint along the tail (joint i at the proximal end of link i)."""
    lengths = np.asarray(lengths, float)
    return np.concatenate([[0.0], np.cumsum(lengths)[:-1]]) / lengths.sum()


@dataclass(frozen=True)
class ChainModel:
    """How the tail's joints move and are driven (docs/model.md, "Long chains").

    Attributes
    ----------
    basis : str
        Joint-space basis: identity (default: every joint free, the study's model), smooth (Legendre
        curvature modes along the tail) or lumped (rigid groups of equal link counts).
    modes : int or None
        Basis functions per plane (pitch and yaw): Legendre modes for smooth, rigid groups for lumped;
        unset for identity.
    actuation : str
        motors (default: every joint its own motor, the study's) or synergy (one actuator per basis
        column, a muscle or tendon driving several joints).
    """

    basis: str = "identity"
    modes: int | None = None
    actuation: str = "motors"

    def __post_init__(self) -> None:
        if self.basis not in BASES:
            raise DesignError(f"basis must be one of {', '.join(BASES)}, got {self.basis!r}")
        if self.actuation not in ACTUATIONS:
            raise DesignError(f"actuation must be one of {', '.join(ACTUATIONS)}, got {self.actuation!r}")
        if self.basis == "identity":
            if self.modes is not None:
                raise DesignError("modes applies to the smooth and lumped bases; the identity basis has one mode per joint")
        elif isinstance(self.modes, bool) or not isinstance(self.modes, (int, np.integer)) or self.modes < 1:
            raise DesignError(f"the {self.basis} basis needs modes, an integer >= 1 (basis functions per plane), "
                              f"got {self.modes!r}")

    @property
    def is_full(self) -> bool:
        """The full model (identity basis): the NLP is the study's, whatever the actuation."""
        return self.basis == "identity"

    def to_dict(self) -> dict:
        return {"basis": self.basis, "modes": self.modes, "actuation": self.actuation}

    def n_modes(self, n_links: int) -> int:
        """Basis functions per plane for an ``n_links`` tail (n for identity)."""
        m = n_links if self.basis == "identity" else int(self.modes)
        if m > n_links:
            raise DesignError(f"modes = {m} is more than the tail's {n_links} links; use modes <= {n_links}")
        return m

    def n_actuators(self, n_links: int) -> int:
        """Actuators per point: one per tail joint (2n) with motors or the full model, one per basis column (2m)
        with synergy."""
        return 2 * (self.n_modes(n_links) if self.actuation == "synergy" and not self.is_full else n_links)

    def plane_matrix(self, lengths) -> np.ndarray:
        """φ, (n, m): joint i's weight in mode j, one plane (see the module docstring)."""
        lengths = np.asarray(lengths, float)
        n = lengths.size
        m = self.n_modes(n)
        if self.basis == "identity":
            return np.eye(n)
        if self.basis == "lumped":
            phi = np.zeros((n, m))
            for j, group in enumerate(equal_count_groups(n, m)):
                phi[group[0] - 1, j] = 1.0
            return phi
        x = 2.0 * joint_positions(lengths) - 1.0
        legendre = np.polynomial.legendre.legvander(x, m - 1)  # (n, m): P_j(x_i)
        return legendre * (lengths / lengths.sum())[:, None]

    def tail_matrix(self, lengths) -> np.ndarray:
        """Φ, (2n, 2m): q_tail = Φ c in URDF joint order (pitch, yaw per joint), c interleaved the same way."""
        return np.kron(self.plane_matrix(lengths), np.eye(2))

    def coordinate_matrix(self, lengths) -> np.ndarray:
        """T, (3 + 2n, 3 + 2m): q = T [torso; c] (the torso's three angles are not restricted)."""
        phi = self.tail_matrix(lengths)
        T = np.zeros((3 + phi.shape[0], 3 + phi.shape[1]))
        T[:3, :3] = np.eye(3)
        T[3:, 3:] = phi
        return T

    def project(self, q_tail: np.ndarray, lengths) -> np.ndarray:
        """Least-squares basis coordinates of joint-space tail values: (…, 2n) → (…, 2m) (initial guesses)."""
        phi = self.tail_matrix(lengths)
        return np.linalg.lstsq(phi, np.asarray(q_tail, float).T, rcond=None)[0].T
