"""Hermite–Simpson direct collocation (separated form).

The time grid has N intervals of width h and 2N + 1 collocation points: knots
at even indices 2k and interval midpoints at odd indices 2k + 1. States are
cubic per interval, controls quadratic (through the knot, midpoint and knot
values). For dynamics ẋ = f:

* midpoint (Hermite interpolation): x_m = (x_k + x_{k+1}) / 2 + h (f_k − f_{k+1}) / 8
* Simpson quadrature:               x_{k+1} = x_k + h (f_k + 4 f_m + f_{k+1}) / 6

Everything here is pure arithmetic on arrays, usable with CasADi symbols or
NumPy, so the same code defines the NLP and interpolates its solution.
"""

from __future__ import annotations

import numpy as np


def n_intervals(duration: float, dt: float) -> int:
    """Number of intervals; ``duration`` must be a whole number of ``dt`` (within 1e-9 relative)."""
    n = round(duration / dt)
    if n < 1 or abs(n * dt - duration) > 1e-9 * duration:
        raise ValueError(f"duration {duration} s is not a whole number of time steps dt = {dt} s")
    return int(n)


def collocation_times(duration: float, dt: float) -> np.ndarray:
    """(2N + 1,) times of knots and midpoints, s."""
    return np.linspace(0.0, duration, 2 * n_intervals(duration, dt) + 1)


def hermite_midpoint(x_k, x_k1, f_k, f_k1, h):
    """The cubic Hermite interpolant at the interval's midpoint, from the knot states and derivatives."""
    return 0.5 * (x_k + x_k1) + h / 8.0 * (f_k - f_k1)


def defects(x_k, x_m, x_k1, f_k, f_m, f_k1, h):
    """(midpoint defect, Simpson defect), each shaped like ``x``; both are zero on a solution."""
    mid = x_m - hermite_midpoint(x_k, x_k1, f_k, f_k1, h)
    simpson = x_k1 - x_k - h / 6.0 * (f_k + 4.0 * f_m + f_k1)
    return mid, simpson


def quadrature_weights(n_int: int, h: float) -> np.ndarray:
    """(2N + 1,) Simpson weights over collocation points: ∫ g dt ≈ Σ w_j g_j."""
    w = np.zeros(2 * n_int + 1)
    w[0:-1:2] += h / 6.0
    w[2::2] += h / 6.0
    w[1::2] = 4.0 * h / 6.0
    return w


def control_rates(u_k, u_m, u_k1, h):
    """(u̇ at start, u̇ at end) of the interval's quadratic control; u̇ is linear in t, so these bound it."""
    return (-3.0 * u_k + 4.0 * u_m - u_k1) / h, (u_k - 4.0 * u_m + 3.0 * u_k1) / h


def interpolate_control(t_grid: np.ndarray, u_grid: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Evaluate the piecewise-quadratic control at times ``t``.

    ``t_grid`` (2N+1,), ``u_grid`` (2N+1, m) → (len(t), m).
    """
    t = np.atleast_1d(t)
    n_int = (len(t_grid) - 1) // 2
    T = t_grid[-1]
    h = T / n_int
    k = np.clip(np.floor(t / h).astype(int), 0, n_int - 1)
    s = (t - k * h) / h  # 0..1 within the interval
    u0, um, u1 = u_grid[2 * k], u_grid[2 * k + 1], u_grid[2 * k + 2]
    # Lagrange basis on s = 0, 1/2, 1.
    b0 = (2 * s - 1) * (s - 1)
    bm = 4 * s * (1 - s)
    b1 = s * (2 * s - 1)
    return b0[:, None] * u0 + bm[:, None] * um + b1[:, None] * u1


def control_function(t_grid: np.ndarray, u_grid: np.ndarray):
    """The piecewise-quadratic control as a function of one time: ``u(t)`` → (m,)."""
    return lambda t: interpolate_control(t_grid, u_grid, np.array([t]))[0]


def interpolate_state(t_grid: np.ndarray, x_grid: np.ndarray, f_grid: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Evaluate the cubic Hermite state at times ``t`` from knot values and derivatives.

    ``x_grid``, ``f_grid``: (2N+1, m) states and their time derivatives → (len(t), m).
    """
    t = np.atleast_1d(t)
    n_int = (len(t_grid) - 1) // 2
    h = t_grid[-1] / n_int
    k = np.clip(np.floor(t / h).astype(int), 0, n_int - 1)
    s = ((t - k * h) / h)[:, None]
    x0, x1 = x_grid[2 * k], x_grid[2 * k + 2]
    f0, f1 = f_grid[2 * k] * h, f_grid[2 * k + 2] * h
    h00 = 2 * s**3 - 3 * s**2 + 1
    h10 = s**3 - 2 * s**2 + s
    h01 = -2 * s**3 + 3 * s**2
    h11 = s**3 - s**2
    return h00 * x0 + h10 * f0 + h01 * x1 + h11 * f1
