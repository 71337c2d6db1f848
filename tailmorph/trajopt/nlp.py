"""The collocation NLP of docs/model.md §4, built once per structure and reused.

Decision vector ``w`` (time-major, so the KKT matrix is banded; the lengths,
when they are variables, form a dense border at the end), default form::

    w = [z_0, z_1, …, z_2N, (lengths)]       z_j = [q_j, v_j, a_j, u_j]

with collocation points j = 0 … 2N (knots even, midpoints odd), q, v, a ∈ R^nq
and u ∈ R^2n. Dynamics are **implicit** (inverse dynamics at every point):
``rnea(q_j, v_j, a_j, L) = [0₃; u_j]``; the accelerations are decision variables
and the state derivative is f = (v, a).

Constraints (in this order, per point then per interval):

* per point j: dynamics residual (nq, = 0); total effort u_jᵀu_j ≤ E (1);
  collision g(q_tail, L) ≤ 0 (one per checked tail-sphere/torso-sphere pair);
* per interval k: Hermite–Simpson midpoint and Simpson defects (2·2nq, = 0);
  torque rates at both ends of the quadratic control (2·2n, |·| ≤ R);
* with variable lengths: Σ l_i = Γ.

Bounds: q_0 = v_0 = 0 (rest); torso angles ±180°, rates ±360°/s; tail angles
and rates per :class:`~tailmorph.model.config.Limits`; |u| ≤ torque;
l_i ∈ [l_min, Γ − (n−1) l_min].

Parameters ``p = [target (3·(2N+1), point-major roll, pitch, yaw), lengths (n)]``;
for variable lengths the length parameter is ignored by the NLP.

Cost: Simpson quadrature of ‖(roll, pitch, yaw)(q_j) − Θ_j‖² (rad²·s).

``SolverOptions.dynamics = "explicit"`` drops the accelerations from ``w``
(``z_j = [q_j, v_j, u_j]``): they are ``a_j = aba(q_j, v_j, u_j, L)``
(:func:`~tailmorph.dynamics.symbolic.forward_dynamics`, O(n)), there is no
dynamics constraint group, and in the compressed form the midpoint block is
``[u]``. The interval defects are the same functions of the full points
``[q, v, a, u]``. Measured in ``benchmarks/README.md``; implicit stays the default.

``SolverOptions.transcription = "compressed"`` instead drops the midpoint q, v
from ``w`` (``w = [z_0, m_0, z_2, m_2, …, z_2N]`` with m = [a, u] at the
midpoint): they are the Hermite interpolant of the neighbouring knots, the
midpoint defect is then identically zero and is dropped, and the midpoint
state bounds become a ``midpoint_state_bounds`` constraint group. ``pack`` /
``unpack`` hide the layout. Measured slower overall (``benchmarks/README.md``).

Speed notes (measured in ``benchmarks/README.md``): the IPOPT
objective is scaled ×100 (``SolverOptions.obj_scaling``) and the OpenBLAS under
MUMPS is limited to ``SolverOptions.blas_threads`` threads.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from functools import lru_cache

import casadi as ca
import numpy as np

from ..dynamics.collision import CollisionGeometry, collision_function, min_arc_lengths
from ..dynamics.symbolic import forward_dynamics, inverse_dynamics
from ..model.config import BodyPlan, Limits
from ..transcription import hermite_simpson as hs
from .problem import Grid, Problem

#: Torso angles in q order are (yaw, pitch, roll); the tracked vector is (roll, pitch, yaw).
TORSO_SELECT = (2, 1, 0)


@dataclass(frozen=True)
class NLPKey:
    n_links: int
    variable_lengths: bool
    grid: Grid
    body: BodyPlan
    limits: Limits
    collision: CollisionGeometry
    collision_pairs: tuple[tuple[int, int], ...]
    expand: bool
    ipopt: tuple
    form: str = "separated"
    dynamics: str = "implicit"
    acceleration_scale: float = 1.0
    torque_regularisation: float = 0.0


@dataclass
class TranscribedNLP:
    """A built NLP: the CasADi IPOPT solver, bounds and the layout of ``w``."""

    key: NLPKey
    solver: ca.Function
    lbx: np.ndarray
    ubx: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    n_points: int
    nq: int
    nu: int
    build_seconds: float
    constraint_groups: dict = field(default_factory=dict)
    point_constraints: ca.Function | None = None
    accelerations: ca.Function | None = None
    tracking_cost: ca.Function | None = None

    @property
    def explicit(self) -> bool:
        return self.key.dynamics == "explicit"

    @property
    def nz(self) -> int:
        """Decision variables per collocation point: [q, v, a, u] (implicit) or [q, v, u] (explicit)."""
        return (2 if self.explicit else 3) * self.nq + self.nu

    @property
    def n_links(self) -> int:
        return self.key.n_links

    @property
    def n_mid(self) -> int:
        """Compressed form: variables kept per midpoint, [a, u] (implicit) or [u] (explicit)."""
        return self.nu if self.explicit else self.nq + self.nu

    @property
    def n_grid_vars(self) -> int:
        """Length of ``w`` without the lengths."""
        if self.key.form == "compressed":
            n_int = (self.n_points - 1) // 2
            return n_int * (self.nz + self.n_mid) + self.nz
        return self.nz * self.n_points

    def pack(self, q, v, a, u, lengths) -> np.ndarray:
        """Arrays (2N+1, nq|nu) and (n,) → w (compressed form: midpoint q, v dropped; explicit: a dropped)."""
        Z = np.hstack([q, v, u] if self.explicit else [q, v, np.asarray(a, float) / self.key.acceleration_scale, u])
        if self.key.form == "compressed":
            knots, mids = Z[0:-1:2], Z[1::2, 2 * self.nq :]
            w = np.concatenate([np.hstack([knots, mids]).ravel(), Z[-1]])
        else:
            w = Z.ravel()
        if self.key.variable_lengths:
            w = np.concatenate([w, np.asarray(lengths, float)])
        return w

    def _accelerations(self, Z: np.ndarray, lengths) -> np.ndarray:
        """Explicit form: (m, nz) points → (m, nq) accelerations from the articulated-body algorithm."""
        L = np.asarray(lengths, float)
        return np.asarray(self.accelerations.map(Z.shape[0])(Z.T, np.repeat(L[:, None], Z.shape[0], axis=1))).T

    def unpack(self, w, lengths=None) -> dict:
        """w → dict of q, v, a, u arrays (2N+1, ·) and lengths (n,) or None.

        In the compressed form the midpoint q, v are recovered from the knots by
        the Hermite interpolation that defines them. In the explicit form the
        accelerations are evaluated from the states and torques; fixed designs
        must pass their ``lengths`` (m) for that.
        """
        w = np.asarray(w, float).ravel()
        nq, nz, n_grid = self.nq, self.nz, self.n_grid_vars
        L = w[n_grid:] if self.key.variable_lengths else lengths
        if self.explicit and L is None:
            raise ValueError("unpack of an explicit-dynamics NLP needs the design's lengths")
        if self.key.form == "compressed":
            n_int = (self.n_points - 1) // 2
            B = w[: n_grid - nz].reshape(n_int, nz + self.n_mid)
            K = np.vstack([B[:, :nz], w[n_grid - nz : n_grid][None, :]])
            Z = np.empty((self.n_points, nz))
            Z[0::2] = K
            Z[1::2, 2 * nq :] = B[:, nz:]
            h = self.key.grid.dt
            a_knots = self._accelerations(K, L) if self.explicit else K[:, 2 * nq : 3 * nq] * self.key.acceleration_scale
            x, f = K[:, : 2 * nq], np.hstack([K[:, nq : 2 * nq], a_knots])
            Z[1::2, : 2 * nq] = 0.5 * (x[:-1] + x[1:]) + h / 8.0 * (f[:-1] - f[1:])
        else:
            Z = w[:n_grid].reshape(self.n_points, nz)
        if not self.explicit and self.key.acceleration_scale != 1.0:
            Z = Z.copy()
            Z[:, 2 * nq : 3 * nq] *= self.key.acceleration_scale
        if self.explicit:
            out = {"q": Z[:, :nq], "v": Z[:, nq : 2 * nq], "a": self._accelerations(Z, L), "u": Z[:, 2 * nq :]}
        else:
            out = {"q": Z[:, :nq], "v": Z[:, nq : 2 * nq], "a": Z[:, 2 * nq : 3 * nq], "u": Z[:, 3 * nq :]}
        out["lengths"] = w[n_grid:] if self.key.variable_lengths else None
        return out

    def params(self, target_angles: np.ndarray, lengths, objective_weight: float) -> np.ndarray:
        """(2N+1, 3) target roll/pitch/yaw, (n,) lengths and the objective's scale factor → p."""
        return np.concatenate([np.asarray(target_angles, float).ravel(), np.asarray(lengths, float), [float(objective_weight)]])


def nlp_key(problem: Problem) -> NLPKey:
    n = problem.n_links
    body = problem.design.body
    checked = collision_pairs(problem)
    expand = problem.solver.expand if problem.solver.expand is not None else n <= 12
    return NLPKey(
        n,
        problem.variable_lengths,
        problem.grid,
        body,
        problem.limits,
        problem.collision,
        checked,
        bool(expand),
        tuple(sorted(problem.solver.ipopt_options().items(), key=lambda kv: kv[0])),
        problem.solver.transcription,
        problem.solver.dynamics,
        float(problem.solver.acceleration_scale),
        float(problem.solver.torque_regularisation),
    )


def build_nlp(problem: Problem) -> TranscribedNLP:
    """The (cached) NLP for this problem's structure; targets and fixed lengths are parameters."""
    nlp = _build(nlp_key(problem))
    set_blas_threads(problem.solver.blas_threads)
    return nlp


def set_blas_threads(n_threads: int) -> bool:
    """Set the thread count of the OpenBLAS that CasADi's IPOPT/MUMPS loaded (process-wide).

    Returns False when that library is not loaded (nothing to do).
    """
    import ctypes

    try:
        with open("/proc/self/maps") as fh:
            paths = {line.split()[-1] for line in fh if "libcasadi-tp-openblas" in line}
    except OSError:
        return False
    for path in paths:
        try:
            ctypes.CDLL(path).openblas_set_num_threads(int(n_threads))
        except (OSError, AttributeError):
            return False
    return bool(paths)


def collision_pairs(problem: Problem) -> tuple[tuple[int, int], ...]:
    """The (tail point, torso sphere) pairs this problem constrains (see :mod:`tailmorph.dynamics.collision`)."""
    arcs = min_arc_lengths(problem.design.lengths, problem.variable_lengths, problem.limits.min_link_length,
                           problem.design.body.tail_length)
    return problem.collision.checked_pairs(arcs, problem.design.body)


def _collision_for_key(key: NLPKey) -> ca.Function:
    return collision_function(key.n_links, key.body, key.collision, pairs=key.collision_pairs)


@lru_cache(maxsize=32)
def _build(key: NLPKey) -> TranscribedNLP:
    t0 = time.perf_counter()
    n, lim, body = key.n_links, key.limits, key.body
    nq, nu = 3 + 2 * n, 2 * n
    n_int = key.grid.intervals
    h = key.grid.dt
    n_pts = 2 * n_int + 1

    # --- per-point and per-interval functions (SX) ---
    explicit = key.dynamics == "explicit"
    nz = (2 if explicit else 3) * nq + nu
    coll = _collision_for_key(key)
    z = ca.SX.sym("z", nz)
    L = ca.SX.sym("L", n)
    q, v = z[:nq], z[nq : 2 * nq]
    u = z[2 * nq :] if explicit else z[3 * nq :]
    if explicit:  # first output: the accelerations a = aba(q, v, u)
        first, first_name = forward_dynamics(n, body)(q, v, u, L), "accelerations"
    else:  # first output: the inverse-dynamics residual
        first, first_name = inverse_dynamics(n, body)(q, v, z[2 * nq : 3 * nq], L) - ca.vertcat(ca.SX.zeros(3), u), "dynamics"
    point = ca.Function(
        "point_constraints",
        [z, L],
        [first, ca.dot(u, u), coll(q[3:], L)],
        ["z", "lengths"],
        [first_name, "effort", "collision"],
    )
    accelerations = ca.Function("accelerations", [z, L], [first], ["z", "lengths"], ["a"]) if explicit else None
    nzf = 3 * nq + nu  # the interval function always sees full points [q, v, a, u]
    zk, zm, zk1 = ca.SX.sym("zk", nzf), ca.SX.sym("zm", nzf), ca.SX.sym("zk1", nzf)

    def xf(zz):
        return ca.vertcat(zz[:nq], zz[nq : 2 * nq]), ca.vertcat(zz[nq : 2 * nq], zz[2 * nq : 3 * nq])

    (xk, fk), (xm, fm), (xk1, fk1) = xf(zk), xf(zm), xf(zk1)
    d_mid, d_simp = hs.defects(xk, xm, xk1, fk, fm, fk1, h)
    r0, r1 = hs.control_rates(zk[3 * nq :], zm[3 * nq :], zk1[3 * nq :], h)
    interval = ca.Function(
        "interval_constraints", [zk, zm, zk1], [ca.vertcat(d_mid, d_simp), ca.vertcat(r0, r1)], ["zk", "zm", "zk1"], ["defects", "rates"]
    )
    n_coll = coll.size1_out(0)

    # --- assemble ---
    Sym = ca.SX if key.expand else ca.MX
    compressed = key.form == "compressed"
    nm = nu if explicit else nq + nu  # compressed midpoint block: [u] or [a, u]
    n_grid = n_int * (nz + nm) + nz if compressed else nz * n_pts
    n_w = n_grid + (n if key.variable_lengths else 0)
    w = Sym.sym("w", n_w)
    p = Sym.sym("p", 3 * n_pts + n + 1)
    Lvar = w[n_grid:] if key.variable_lengths else p[3 * n_pts : 3 * n_pts + n]
    objective_weight = p[3 * n_pts + n]
    target = ca.reshape(p[: 3 * n_pts], 3, n_pts)

    def interleave(knots, mids):
        """(r, N+1) knot and (r, N) midpoint columns → (r, 2N+1) in time order."""
        r = knots.size1()
        return ca.horzcat(ca.reshape(ca.vertcat(knots[:, :-1], mids), r, 2 * mids.size2()), knots[:, -1])

    def full(Z, acc):
        """Points [q, v, u] plus their accelerations → [q, v, a, u] (explicit form)."""
        return ca.vertcat(Z[: 2 * nq, :], acc, Z[2 * nq :, :]) if explicit else Z

    a_scale = key.acceleration_scale

    def physical(Zp, a_row):
        """Rows a_row:a_row + nq of Zp hold a / a_scale (implicit form): → a."""
        if explicit or a_scale == 1.0:
            return Zp
        return ca.vertcat(Zp[:a_row, :], a_scale * Zp[a_row : a_row + nq, :], Zp[a_row + nq :, :])

    if compressed:
        B = physical(physical(ca.reshape(w[: n_grid - nz], nz + nm, n_int), 2 * nq), nz)
        K = ca.horzcat(B[:nz, :], physical(w[n_grid - nz : n_grid], 2 * nq))
        if explicit:
            first_K, eff_K, col_K = point.map(n_int + 1)(K, ca.repmat(Lvar, 1, n_int + 1))
            Fk = ca.vertcat(K[nq : 2 * nq, :], first_K)
        else:
            Fk = K[nq : 3 * nq, :]
        Xk = K[: 2 * nq, :]
        Xm = 0.5 * (Xk[:, :-1] + Xk[:, 1:]) + h / 8.0 * (Fk[:, :-1] - Fk[:, 1:])
        Zm = ca.vertcat(Xm, B[nz:, :])
        if explicit:
            first_m, eff_m, col_m = point.map(n_int)(Zm, ca.repmat(Lvar, 1, n_int))
            first_all, eff_all, col_all = interleave(first_K, first_m), interleave(eff_K, eff_m), interleave(col_K, col_m)
            Zs = interleave(K, Zm)
        else:
            Zs = interleave(K, Zm)
            first_all, eff_all, col_all = point.map(n_pts)(Zs, ca.repmat(Lvar, 1, n_pts))
    else:
        Zs = physical(ca.reshape(w[:n_grid], nz, n_pts), 2 * nq)
        first_all, eff_all, col_all = point.map(n_pts)(Zs, ca.repmat(Lvar, 1, n_pts))
    Zf = full(Zs, first_all)

    defs_all, rates_all = interval.map(n_int)(Zf[:, 0:-1:2], Zf[:, 1::2], Zf[:, 2::2])
    weights = hs.quadrature_weights(n_int, h)
    torso = ca.vertcat(*[Zf[i, :] for i in TORSO_SELECT])
    err = torso - target
    tracking = ca.sum2(ca.sum1(err * err) * ca.DM(weights).T)
    cost = tracking
    if key.torque_regularisation > 0:
        U = Zf[3 * nq :, :]
        cost = tracking + key.torque_regularisation * ca.sum2(ca.sum1(U * U) * ca.DM(weights).T)
    cost = objective_weight * cost  # the problem's objective scaling (a parameter: no rebuild per target)

    if compressed:  # the midpoint defect holds by construction; keep Simpson's
        defs_all = defs_all[2 * nq :, :]
    n_def = (2 if compressed else 4) * nq * n_int
    g_parts = [ca.vec(eff_all), ca.vec(col_all), ca.vec(defs_all), ca.vec(rates_all)]
    sizes = [n_pts, n_coll * n_pts, n_def, 2 * nu * n_int]
    names = ["effort", "collision", "defects", "torque_rate"]
    lbg = [np.full(sizes[0], -np.inf), np.full(sizes[1], -np.inf), np.zeros(sizes[2]), np.full(sizes[3], -lim.torque_rate)]
    ubg = [np.full(sizes[0], lim.total_effort), np.zeros(sizes[1]), np.zeros(sizes[2]), np.full(sizes[3], lim.torque_rate)]
    if not explicit:
        g_parts.insert(0, ca.vec(first_all))
        sizes.insert(0, nq * n_pts)
        names.insert(0, "dynamics")
        lbg.insert(0, np.zeros(nq * n_pts))
        ubg.insert(0, np.zeros(nq * n_pts))
    x_bound = np.concatenate(
        [[lim.torso_range] * 3, [lim.joint_range] * (2 * n), [lim.torso_velocity] * 3, [lim.joint_velocity] * (2 * n)]
    )
    if compressed:  # midpoint states are expressions now: their bounds become constraints
        g_parts.append(ca.vec(Xm))
        sizes.append(2 * nq * n_int)
        names.append("midpoint_state_bounds")
        lbg.append(np.tile(-x_bound, n_int))
        ubg.append(np.tile(x_bound, n_int))
    if key.variable_lengths:
        g_parts.append(ca.sum1(Lvar))
        sizes.append(1)
        names.append("length_sum")
        lbg.append(np.array([body.tail_length]))
        ubg.append(np.array([body.tail_length]))
    groups, offset = {}, 0
    for name, size in zip(names, sizes):
        groups[name] = slice(offset, offset + size)
        offset += size
    g = ca.vertcat(*g_parts)

    # --- bounds on w ---
    big = np.inf
    lo_z = np.concatenate(
        [
            [-lim.torso_range] * 3,
            [-lim.joint_range] * (2 * n),
            [-lim.torso_velocity] * 3,
            [-lim.joint_velocity] * (2 * n),
            [] if explicit else [-big] * nq,
            [-lim.torque] * nu,
        ]
    )
    if compressed:
        lo_blk = np.concatenate([lo_z, lo_z[2 * nq :]])
        lbx = np.concatenate([np.tile(lo_blk, n_int), lo_z])
    else:
        lbx = np.tile(lo_z, n_pts)
    ubx = -lbx.copy()
    lbx[: 2 * nq] = 0.0  # rest at t = 0: q_0 = v_0 = 0
    ubx[: 2 * nq] = 0.0
    if key.variable_lengths:
        lmin = lim.min_link_length
        lbx = np.concatenate([lbx, np.full(n, lmin)])
        ubx = np.concatenate([ubx, np.full(n, body.tail_length - (n - 1) * lmin)])

    nlp = {"x": w, "p": p, "f": cost, "g": g}
    opts = {"ipopt": dict(key.ipopt), "print_time": False, "error_on_fail": False}
    if not key.expand:
        opts["expand"] = False
    solver = ca.nlpsol(f"tailmorph_{n}{'v' if key.variable_lengths else 'u'}", "ipopt", nlp, opts)
    return TranscribedNLP(
        key=key,
        solver=solver,
        lbx=lbx,
        ubx=ubx,
        lbg=np.concatenate(lbg),
        ubg=np.concatenate(ubg),
        n_points=n_pts,
        nq=nq,
        nu=nu,
        build_seconds=time.perf_counter() - t0,
        constraint_groups=groups,
        point_constraints=point,
        accelerations=accelerations,
        tracking_cost=ca.Function("tracking_cost", [w, p], [tracking], ["w", "p"], ["cost"]),
    )


def clear_cache() -> None:
    _build.cache_clear()
