"""Initial guesses for the multi-start (docs/model.md §4).

Each guess is a dict of arrays on the collocation grid: ``q, v, a`` (2N+1, nq),
``u`` (2N+1, 2n) and ``lengths`` (n,). Kinds:

* ``zero`` — everything zero (the rest pose held still).
* ``feasible`` — small smooth torques u_k(t) = A sin(2π t / T + φ_k) (φ_k spread
  over the joints), forward-simulated with Pinocchio's ABA (scipy DOP853), so
  the guess satisfies the dynamics; A starts at 1 N·m and is halved until every
  bound, the torque rate, the effort and the collision constraints hold (after
  12 halvings it falls back to the zero guess and the start is recorded as
  ``feasible(zero-fallback)``).
* ``line`` — torso angles on a straight line from rest to the target's final
  orientation (constant rate), tail at rest.
* ``random1…3`` — smooth random torques (each a sum of three random sinusoids,
  peak between 20 % and 100 % of ``RANDOM_FRACTION`` (50 %) of the torque
  bound, scaled to respect the total effort), forward-simulated and halved
  until every constraint holds, exactly as ``feasible``: the guess obeys the
  dynamics and the limits. (Measured before: random *states* that ignore the
  dynamics failed on 6 of 6 tries at n = 1; random torques whose simulated
  states were *clipped* to their bounds — inconsistent with the dynamics — hit
  a 150 s wall limit on all three random starts at variable 3, target 0,
  where zero, feasible and line converged in 14–26 s.) Seeded by
  (problem seed, target id, start index): reproducible.
* ``continuation`` — a solution of another chain (usually n − 1 links) mapped
  onto this one: torso trajectory copied, each old tail joint's angle, rate,
  acceleration and torque added to the new joint nearest in arc length.
"""

from __future__ import annotations

import numpy as np

from ..dynamics.simulate import simulate_from_rest
from ..model.config import TailDesign
from ..model.urdf import TORSO_SELECT
from ..transcription import hermite_simpson as hs
from .constraints import ConstraintTable
from .problem import Problem

RANDOM_FRACTION = 0.5
MAX_HALVINGS = 12


def _empty(problem: Problem, t: np.ndarray) -> dict:
    nq, nu = problem.design.nq, 2 * problem.n_links
    z = np.zeros((t.size, nq))
    return {"q": z.copy(), "v": z.copy(), "a": z.copy(), "u": np.zeros((t.size, nu)), "lengths": np.asarray(problem.design.lengths)}


def zero_guess(problem: Problem, t: np.ndarray) -> dict:
    return _empty(problem, t)


def line_guess(problem: Problem, t: np.ndarray) -> dict:
    g = _empty(problem, t)
    final = problem.target.angles([t[-1]])[0]  # roll, pitch, yaw
    T = t[-1]
    for k, qi in enumerate(TORSO_SELECT):
        g["q"][:, qi] = final[k] * t / T
        g["v"][1:, qi] = final[k] / T
    return g


def _smooth_random(rng, t, n_cols, amplitude):
    T = t[-1]
    out = np.zeros((t.size, n_cols))
    for c in range(n_cols):
        for _ in range(3):
            f = rng.uniform(0.5, 2.0)
            out[:, c] += rng.normal() * np.sin(2 * np.pi * f * t / T + rng.uniform(0, 2 * np.pi))
        peak = np.abs(out[:, c]).max()
        if peak > 0:
            out[:, c] *= amplitude[c] / peak
    return out


def random_guess(problem: Problem, t: np.ndarray, index: int) -> dict:
    """Smooth random torques forward-simulated, halved until every constraint holds (as ``feasible``)."""
    lim, n = problem.limits, problem.n_links
    rng = np.random.default_rng([problem.seed, int(problem.target.target_id), index])
    amplitude = np.full(2 * n, lim.torque * RANDOM_FRACTION) * rng.uniform(0.2, 1.0, 2 * n)
    shape = _smooth_random(rng, t, 2 * n, amplitude)
    effort = (shape * shape).sum(axis=1).max()
    if effort > lim.total_effort:
        shape *= np.sqrt(lim.total_effort / effort)
    return _halved_until_feasible(problem, t, shape)


def _halved_until_feasible(problem: Problem, t: np.ndarray, u: np.ndarray) -> dict:
    """Forward-simulate torques ``u`` (2N+1, 2n), halving them until every constraint holds.

    After ``MAX_HALVINGS`` halvings the zero guess is returned with ``fallback = "zero"``
    (recorded as ``<kind>(zero-fallback)``).
    """
    table = ConstraintTable.for_problem(problem)
    lengths = np.asarray(problem.design.lengths)
    for _ in range(MAX_HALVINGS):
        q, v, a = _replay(problem, t, u)
        if table.within(q, v, u, lengths):
            return {"q": q, "v": v, "a": a, "u": u, "lengths": lengths}
        u = 0.5 * u
    g = zero_guess(problem, t)
    g["fallback"] = "zero"
    return g


def _replay(problem: Problem, t: np.ndarray, u_grid: np.ndarray, lengths=None) -> tuple:
    """The transcription's piecewise-quadratic torques ``u_grid`` (2N+1, 2n) replayed from rest.

    Returns (q, v, a) at the collocation times ``t``, each (len(t), nq); the design's
    lengths unless ``lengths`` (n,) m are given.
    """
    design = problem.design if lengths is None else TailDesign(tuple(lengths), problem.design.body)
    return simulate_from_rest(design, problem.limits, hs.control_function(t, u_grid), t)


def feasible_guess(problem: Problem, t: np.ndarray) -> dict:
    n = problem.n_links
    phases = np.linspace(0, 2 * np.pi, 2 * n, endpoint=False)
    T = t[-1]
    return _halved_until_feasible(problem, t, np.sin(2 * np.pi * t[:, None] / T + phases[None, :]))


def continuation_guess(problem: Problem, t: np.ndarray, previous: dict, previous_lengths) -> dict:
    """Map a solution of another chain (grid arrays ``previous``) onto this problem's chain."""
    g = _empty(problem, t)
    n_new = problem.n_links
    prev_L = np.asarray(previous_lengths, float)
    n_old = prev_L.size
    s_old = np.concatenate([[0.0], np.cumsum(prev_L)[:-1]]) / prev_L.sum()
    new_L = np.asarray(problem.design.lengths, float)
    s_new = np.concatenate([[0.0], np.cumsum(new_L)[:-1]]) / new_L.sum()
    target_joint = [int(np.argmin(np.abs(s_new - s))) for s in s_old]
    lim = problem.limits
    for key in ("q", "v", "a"):
        g[key][:, :3] = previous[key][:, :3]
        for j_old, j_new in enumerate(target_joint):
            for dof in range(2):
                g[key][:, 3 + 2 * j_new + dof] += previous[key][:, 3 + 2 * j_old + dof]
    for j_old, j_new in enumerate(target_joint):
        for dof in range(2):
            g["u"][:, 2 * j_new + dof] += previous["u"][:, 2 * j_old + dof]
    g["q"][:, 3:] = np.clip(g["q"][:, 3:], -lim.joint_range, lim.joint_range)
    g["v"][:, 3:] = np.clip(g["v"][:, 3:], -lim.joint_velocity, lim.joint_velocity)
    g["u"] = np.clip(g["u"], -lim.torque, lim.torque)
    assert n_old >= 1 and n_new >= 1
    return g


def make_guess(kind: str, problem: Problem, t: np.ndarray, warm_start: dict | None = None) -> dict:
    if kind == "zero":
        return zero_guess(problem, t)
    if kind == "feasible":
        return feasible_guess(problem, t)
    if kind == "line":
        return line_guess(problem, t)
    if kind.startswith("random"):
        return random_guess(problem, t, int(kind.removeprefix("random")))
    if kind == "continuation":
        if warm_start is None:
            raise ValueError("start 'continuation' needs a warm_start solution")
        return continuation_guess(problem, t, warm_start["grid"], warm_start["lengths"])
    raise ValueError(f"unknown start kind {kind!r}")
