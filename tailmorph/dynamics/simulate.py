"""Forward simulation of the tailed body on Pinocchio's articulated-body algorithm.

One integrator for every re-simulation in the package: the start guesses
(torques replayed from rest), the validation's open-loop replay and its
one-interval shooting. The torques come in as a function of time, so this
module knows nothing of how a transcription interpolates them.
"""

from __future__ import annotations

from typing import Callable

import numpy as np
from scipy.integrate import solve_ivp

from ..model.config import Limits, TailDesign
from .reference import PinocchioModel

#: Relative and absolute tolerance of every re-simulation (scipy DOP853).
RTOL = ATOL = 1e-10


class SimulationError(RuntimeError):
    """The integrator gave up (reported with scipy's message)."""


def forward_simulate(
    model: PinocchioModel,
    data,
    torques: Callable[[float], np.ndarray],
    t_span: tuple[float, float],
    t_eval: np.ndarray,
    x0: np.ndarray | None = None,
    rtol: float = RTOL,
    atol: float = ATOL,
) -> tuple[np.ndarray, np.ndarray]:
    """Integrate q̈ = ABA(q, q̇, [0₃; u(t)]) with DOP853.

    ``torques(t)`` → (2n,) tail torques, N·m; ``x0`` (2·nq,) = [q, v] at ``t_span[0]``
    (default: rest). Returns (q, v) at ``t_eval``, each (len(t_eval), nq), rad and rad/s.
    Raises :class:`SimulationError` when the integrator fails.
    """
    nq = model.model.nq

    def rhs(time, x):
        return np.concatenate([x[nq:], model.aba(data, x[:nq], x[nq:], torques(time))])

    start = np.zeros(2 * nq) if x0 is None else np.asarray(x0, float)
    sol = solve_ivp(rhs, t_span, start, method="DOP853", t_eval=t_eval, rtol=rtol, atol=atol)
    if not sol.success:
        raise SimulationError(f"forward simulation failed: {sol.message}")
    return sol.y[:nq].T, sol.y[nq:].T


def simulate_from_rest(design: TailDesign, limits: Limits | None, torques: Callable[[float], np.ndarray],
                       t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The design at rest at ``t[0]`` driven by ``torques(t)`` (2n,) N·m: (q, v, a) at ``t``, each (len(t), nq)."""
    pm = PinocchioModel.from_design(design, limits)
    data = pm.create_data()
    q, v = forward_simulate(pm, data, torques, (t[0], t[-1]), t)
    a = np.array([pm.aba(data, qi, vi, torques(ti)) for ti, qi, vi in zip(t, q, v)])
    return q, v, a
