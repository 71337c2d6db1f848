"""Independent checks of an optimised trajectory (``docs/model.md``, "Validation").

1. **Re-simulation**: the optimised torques, interpolated as the transcription
   assumes (piecewise quadratic), are applied to the Pinocchio model and
   integrated from rest with scipy's adaptive DOP853 (rtol = atol = 1e-10).
   The largest deviation of the simulated (q, v) from the collocation (q, v)
   over all collocation points is reported.
   Open loop over 0.5 s, this gap also measures how strongly the chain
   amplifies small differences (for 4–6 links the re-simulation can drift by
   radians from a trajectory whose every interval is accurate), so a second,
   **local** figure is reported: each interval re-simulated alone from the
   collocation state at its first knot, compared at its midpoint and end
   (one-interval shooting). That is the transcription's own error.
2. **Angular momentum**: no external moment acts about the pivot, so the total
   angular momentum about it stays zero. Its largest norm over the collocation
   states and over the simulated states is reported (Pinocchio, kg·m²/s), with
   the scale it is judged against: the largest angular momentum about the pivot
   that any single body carries at any collocation point (the bodies' momenta
   cancel; a residual small against each of them is conservation). Under
   ``dynamics = "momentum"`` (the default) h = 0 is a constraint at every
   collocation point, so this figure holds there by construction and the
   per-interval re-simulation (1) is the independent check.
3. **Torso drift implied by the tail motion** (a figure, not a criterion):
   the torso is unactuated, so given the tail's collocated motion its rates
   follow from h = 0, v_torso = −A_torso(q)⁻¹ A_tail(q) v_tail (Pinocchio's
   momentum map). Integrating that from rest (DOP853, the tail's cubic
   Hermite interpolant) gives the torso orientation the collocated tail motion
   really produces; its largest difference from the collocation torso angles,
   rad, is the accuracy of the tracked angles themselves.
4. **Open-loop tracking error**: the tracking error (Simpson, rad²·s) of the
   open-loop replay against the same target — what the torques achieve when
   applied blind. With the open-loop gap it measures sensitivity, not
   correctness, and never decides whether a result is kept.

:meth:`Validation.passes` is the criterion (``AcceptanceOptions.validation_mode``):
``"local"`` — the local gap ≤ ``validation_tol`` and the relative momentum ≤
``momentum_tol``; ``"open_loop"`` — the open-loop gap ≤ ``validation_tol``.

5. **Mesh refinement** (when asked for): the answer re-solved on a finer grid
   (:func:`tailmorph.trajopt.refine.refine`); its :class:`Refinement` is the
   ``refinement`` field of the validation, set by :meth:`Validation.with_`.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields, replace
from typing import Mapping

import numpy as np

from scipy.integrate import solve_ivp

from ..dynamics.reference import PinocchioModel
from ..dynamics.self_clearance import SELF_CLEARANCE_TOL, self_clearance
from ..dynamics.simulate import ATOL, RTOL, SimulationError, forward_simulate, simulate_from_rest
from ..model.config import TailDesign
from ..transcription import hermite_simpson as hs
from .problem import Problem
from .stored import float_or_nan


@dataclass(frozen=True)
class Refinement:
    """Mesh-refinement evidence: the answer re-solved on a finer grid (:func:`~tailmorph.trajopt.refine.refine`).

    Attributes
    ----------
    dt : float
        Step of the finer grid, s (NaN in records stored before a failed refinement recorded it).
    status : str
        IPOPT status of the refined solve (``Validation_Failed`` when it converged
        but failed validation; ``Error: …`` when it raised, e.g. out of memory).
    success : bool
        The refined solve converged and passed validation.
    cost : float
        Tracking error on the finer grid, rad²·s (NaN when it did not converge).
    relative_change : float
        (cost_fine − cost_coarse) / cost_coarse (NaN when it did not converge).
    iterations : int
        IPOPT iterations of the refined solve (0 when it raised).
    seconds : float
        Wall time of the refined solve including its NLP build, s.
    """

    dt: float
    status: str
    success: bool
    cost: float
    relative_change: float
    iterations: int
    seconds: float

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: Mapping) -> "Refinement":
        """Inverse of :meth:`to_dict`; also reads the shorter record of a failed refinement stored before
        (``status, success, cost, relative_change``; null numbers read as NaN, iterations as 0)."""
        return cls(dt=float_or_nan(d.get("dt")), status=str(d["status"]), success=bool(d.get("success")),
                   cost=float_or_nan(d.get("cost")), relative_change=float_or_nan(d.get("relative_change")),
                   iterations=int(d.get("iterations") or 0), seconds=float_or_nan(d.get("seconds")))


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
    max_local_angle_error : float
        max angle gap, rad, when each interval is re-simulated alone from its
        collocation knot state (NaN when not computed). Small here but large in
        ``max_angle_error`` means the chain amplifies, not that the grid is coarse.
    body_angular_momentum : float
        max over collocation points and bodies of one body's angular momentum
        about the pivot, kg·m²/s (the scale of ``relative_angular_momentum``).
    open_loop_cost : float
        Tracking error of the open-loop replay against the same target, rad²·s.
    max_torso_drift : float
        max |torso angle implied by the tail motion through h = 0 − collocation torso angle|, rad.
    min_self_clearance : float
        Smallest tail self-clearance over the collocation points, m
        (:func:`~tailmorph.dynamics.self_clearance.self_clearance`; < 0: the tail passes through
        itself). Computed for problems in a joint-space basis (long chains, docs/model.md §9) and for
        problems with self-collision rows, where a value below −``SELF_CLEARANCE_TOL`` (1 mm) fails the
        criterion; None otherwise (the study's chains, whose criterion and records are unchanged).
    refinement : Refinement or None
        The answer re-solved on a finer grid, when asked for (set with :meth:`with_`).
    """

    max_state_error: float
    max_angle_error: float
    max_angular_momentum: float
    max_angular_momentum_simulated: float
    max_local_angle_error: float = float("nan")
    body_angular_momentum: float = float("nan")
    open_loop_cost: float = float("nan")
    max_torso_drift: float = float("nan")
    min_self_clearance: float | None = None
    refinement: Refinement | None = None

    @property
    def relative_angular_momentum(self) -> float:
        """``max_angular_momentum / body_angular_momentum`` (NaN when the bodies do not move, or the scale is
        unknown: records stored before it existed)."""
        if np.isnan(self.body_angular_momentum):
            return float("nan")
        if not self.body_angular_momentum > 0:
            return float("nan") if not self.max_angular_momentum > 0 else float("inf")
        return self.max_angular_momentum / self.body_angular_momentum

    def passes(self, acceptance) -> bool:
        """The criterion of ``acceptance`` (:class:`~tailmorph.trajopt.options.AcceptanceOptions`); NaN gaps fail."""
        clear = self.min_self_clearance is None or self.min_self_clearance >= -SELF_CLEARANCE_TOL  # None: not computed
        if acceptance.validation_mode == "open_loop":
            return bool(self.max_angle_error <= acceptance.validation_tol and clear)
        rel = self.relative_angular_momentum
        momentum_ok = rel <= acceptance.momentum_tol or (np.isnan(rel) and self.max_angular_momentum == 0)
        return bool(self.max_local_angle_error <= acceptance.validation_tol and momentum_ok and clear)

    def with_(self, **changes) -> "Validation":
        """A copy with ``changes`` (e.g. ``refinement=``)."""
        return replace(self, **changes)

    def to_dict(self) -> dict:
        """JSON-ready: the gaps, ``relative_angular_momentum``, and ``refinement`` (a dict) when there is one."""
        d = {f.name: getattr(self, f.name) for f in fields(self)
             if f.name != "refinement" and not (f.name == "min_self_clearance" and self.min_self_clearance is None)}
        d["relative_angular_momentum"] = self.relative_angular_momentum
        if self.refinement is not None:
            d["refinement"] = self.refinement.to_dict()
        return d

    @classmethod
    def from_dict(cls, d: Mapping) -> "Validation":
        """Inverse of :meth:`to_dict` (records from before a field existed read it as NaN)."""
        gaps = {f.name: float(d[f.name]) for f in fields(cls) if f.name != "refinement" and d.get(f.name) is not None}
        refinement = Refinement.from_dict(d["refinement"]) if d.get("refinement") else None
        return cls(**gaps, refinement=refinement)


def validate(problem: Problem, t: np.ndarray, q: np.ndarray, v: np.ndarray, u: np.ndarray, lengths,
             target: np.ndarray | None = None, a: np.ndarray | None = None) -> Validation:
    """Re-simulate ``u`` (2N+1, 2n) and compare with the collocation states ``q``, ``v`` (2N+1, nq).

    ``target`` (2N+1, 3) roll/pitch/yaw, rad, is the tracked target (default: the problem's, on ``t``);
    with the collocation accelerations ``a`` (2N+1, nq) the torso drift is computed too.
    """
    from .metrics import tracking_cost

    target = problem.target.angles(t) if target is None else target
    design = TailDesign(tuple(lengths), problem.design.body)
    q_sim, v_sim, _ = simulate_from_rest(design, problem.limits, hs.control_function(t, u), t)
    pm = PinocchioModel.from_design(design, problem.limits)
    data = pm.create_data()
    h_col = max(float(np.linalg.norm(pm.angular_momentum(data, qi, vi))) for qi, vi in zip(q, v))
    h_sim = max(float(np.linalg.norm(pm.angular_momentum(data, qi, vi))) for qi, vi in zip(q_sim, v_sim))
    h_body = max(float(np.linalg.norm(pm.body_angular_momenta(data, qi, vi), axis=1).max()) for qi, vi in zip(q, v))
    ang = float(np.abs(q_sim - q).max())
    return Validation(
        max_state_error=max(ang, float(np.abs(v_sim - v).max())),
        max_angle_error=ang,
        max_angular_momentum=h_col,
        max_angular_momentum_simulated=h_sim,
        max_local_angle_error=local_angle_error(pm, data, t, q, v, u),
        body_angular_momentum=h_body,
        open_loop_cost=tracking_cost(t, q_sim, target),
        max_torso_drift=torso_drift(pm, data, t, q, v, a) if a is not None else float("nan"),
        min_self_clearance=(self_clearance(pm, q, problem.collision)
                            if not problem.chain.is_full or problem.collision.self_collision else None),
    )


def torso_drift(pm: PinocchioModel, data, t: np.ndarray, q: np.ndarray, v: np.ndarray, a: np.ndarray,
                rtol: float = RTOL, atol: float = ATOL) -> float:
    """Largest gap, rad, between the collocation torso angles and those the tail motion implies through h = 0.

    The tail's (q, v) follow the transcription's cubic Hermite interpolant of the collocation
    points (``q``, ``v``, ``a``: (2N+1, nq)); the torso angles (the first three coordinates,
    whose rates are their velocities) are integrated from rest with v_torso = −A_t⁻¹ A_tail v_tail.
    """
    x, f = np.hstack([q, v]), np.hstack([v, a])
    nq = q.shape[1]

    def rhs(time, torso):
        X = hs.interpolate_state(t, x, f, np.array([time]))[0]
        qk = X[:nq].copy()
        qk[:3] = torso
        A = pm.momentum_map(data, qk)
        return -np.linalg.solve(A[:, :3], A[:, 3:] @ X[nq + 3 :])

    sol = solve_ivp(rhs, (t[0], t[-1]), np.zeros(3), method="DOP853", t_eval=t, rtol=rtol, atol=atol)
    if not sol.success:
        return float("nan")
    return float(np.abs(sol.y.T - q[:, :3]).max())


def local_angle_error(pm: PinocchioModel, data, t: np.ndarray, q: np.ndarray, v: np.ndarray, u: np.ndarray,
                      rtol: float = RTOL, atol: float = ATOL) -> float:
    """One-interval shooting: max angle gap, rad, at each interval's midpoint and end.

    Every interval [t_2k, t_2k+2] is integrated (Pinocchio ABA, DOP853) from the
    collocation state (q, v) at its first knot under the piecewise-quadratic
    torques ``u`` (2N+1, 2n), and compared with the collocation q at t_2k+1, t_2k+2.
    """
    torques = hs.control_function(t, u)
    worst = 0.0
    for k in range(0, len(t) - 1, 2):
        try:
            q_sim, _ = forward_simulate(pm, data, torques, (t[k], t[k + 2]), t[k + 1 : k + 3],
                                        x0=np.concatenate([q[k], v[k]]), rtol=rtol, atol=atol)
        except SimulationError:
            return float("nan")
        worst = max(worst, float(np.abs(q_sim - q[k + 1 : k + 3]).max()))
    return worst
