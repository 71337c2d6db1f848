"""Rigid-body dynamics of the tailed body in CasADi SX, with symbolic link lengths.

A compact recursive Newton–Euler implementation specialised to this chain
(every joint revolute about a local X, Y or Z axis, joint frames offset by
pure translations). Link lengths are a symbolic input, so one function serves
every design with ``n`` links, including the variable-length problem where the
lengths are decision variables. Masses and inertias follow the lengths at the
tail's uniform linear density ``body.tail_mass / body.tail_length``.

Conventions (identical to Pinocchio on the URDF of :mod:`tailmorph.model.urdf`):

* ``q, v, a``: (nq,) with nq = 3 + 2n, order torso yaw, pitch, roll, then
  ``tail_i_pitch, tail_i_yaw`` for i = 1…n. rad, rad/s, rad/s².
* ``u``: (2n,) tail joint torques, N·m, same order as the tail joints; the
  torso joints receive zero torque.
* ``lengths``: (n,) link lengths base to tip, m.

Why not a library: adam-robotics' parametric CasADi module builds symbolic
dynamics with link lengths as parameters, but it scales the URDF's *geometry
and inertia* by multiplicative factors of a nominal model and brings a heavy
dependency tree; this chain needs ~150 lines and we can check every function
against Pinocchio directly (``tests/test_dynamics_vs_pinocchio.py``).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np

from ..model.config import BodyPlan

_AXES = {"X": 0, "Y": 1, "Z": 2}


def _rot(axis: int, angle):
    """parent_R_child for a rotation ``angle`` about local ``axis``."""
    c, s = ca.cos(angle), ca.sin(angle)
    if axis == 0:
        return ca.vertcat(ca.horzcat(1, 0, 0), ca.horzcat(0, c, -s), ca.horzcat(0, s, c))
    if axis == 1:
        return ca.vertcat(ca.horzcat(c, 0, s), ca.horzcat(0, 1, 0), ca.horzcat(-s, 0, c))
    return ca.vertcat(ca.horzcat(c, -s, 0), ca.horzcat(s, c, 0), ca.horzcat(0, 0, 1))


def _unit(axis: int) -> ca.DM:
    e = np.zeros(3)
    e[axis] = 1.0
    return ca.DM(e)


@dataclass(frozen=True)
class _Joint:
    axis: int
    offset: object  # (3,) SX: joint origin in the parent frame
    mass: object  # SX scalar (0 for the massless intermediate frames)
    com: object  # (3,) SX in the joint's child frame
    inertia_diag: object  # (3,) SX principal moments about the com


def _chain(n_links: int, body: BodyPlan, lengths):
    """The 3 + 2n joints of the chain with their (symbolic) inertial data."""
    zero3 = ca.SX.zeros(3)
    rho = body.tail_density
    tx, tz = body.tail_box[0], body.tail_box[2]
    joints = [
        _Joint(_AXES["Z"], zero3, 0, zero3, zero3),
        _Joint(_AXES["X"], zero3, 0, zero3, zero3),
    ]
    bx, by, bz = body.torso_box
    m0 = body.torso_mass
    joints.append(
        _Joint(
            _AXES["Y"],
            zero3,
            m0,
            zero3,
            ca.SX(np.array([by * by + bz * bz, bx * bx + bz * bz, bx * bx + by * by]) * m0 / 12.0),
        )
    )
    offset = ca.SX(body.attachment)
    for i in range(n_links):
        l = lengths[i]
        m = rho * l
        inertia = m / 12.0 * ca.vertcat(l * l + tz * tz, tx * tx + tz * tz, tx * tx + l * l)
        joints.append(_Joint(_AXES["X"], offset, 0, zero3, zero3))
        joints.append(_Joint(_AXES["Z"], zero3, m, ca.vertcat(0, -l / 2, 0), inertia))
        offset = ca.vertcat(0, -l, 0)
    tip_offset = offset
    return joints, tip_offset


def _forward_pass(joints, q, v, a):
    """Per-joint world rotation/position and local spatial velocity/acceleration."""
    R_w, p_w = ca.SX.eye(3), ca.SX.zeros(3)
    w, lin_v = ca.SX.zeros(3), ca.SX.zeros(3)
    dw, lin_a = ca.SX.zeros(3), ca.SX.zeros(3)
    frames = []
    for j, jt in enumerate(joints):
        R = _rot(jt.axis, q[j])
        e = _unit(jt.axis)
        # Quantities of the parent expressed at the new origin, then rotated into the child frame.
        lin_v_o = lin_v + ca.cross(w, jt.offset)
        lin_a_o = lin_a + ca.cross(dw, jt.offset) + ca.cross(w, ca.cross(w, jt.offset))
        w_parent_local = R.T @ w
        w = w_parent_local + e * v[j]
        lin_v = R.T @ lin_v_o
        dw = R.T @ dw + e * a[j] + ca.cross(w_parent_local, e * v[j])
        lin_a = R.T @ lin_a_o
        p_w = p_w + R_w @ jt.offset
        R_w = R_w @ R
        frames.append((R, R_w, p_w, w, lin_v, dw, lin_a))
    return frames


def _rnea_expr(joints, q, v, a):
    frames = _forward_pass(joints, q, v, a)
    nq = len(joints)
    tau = [None] * nq
    F_child, N_child, R_child, off_child = ca.SX.zeros(3), ca.SX.zeros(3), ca.SX.eye(3), ca.SX.zeros(3)
    for j in reversed(range(nq)):
        jt = joints[j]
        R, _, _, w, _, dw, lin_a = frames[j]
        # Wrench of the child (expressed in the child frame at its origin) moved into this frame.
        F = R_child @ F_child
        N = R_child @ N_child + ca.cross(off_child, F)
        if not (isinstance(jt.mass, (int, float)) and jt.mass == 0):
            I = ca.diag(jt.inertia_diag)
            a_c = lin_a + ca.cross(dw, jt.com) + ca.cross(w, ca.cross(w, jt.com))
            f = jt.mass * a_c
            F = F + f
            N = N + I @ dw + ca.cross(w, I @ w) + ca.cross(jt.com, f)
        tau[j] = N[jt.axis]
        F_child, N_child, R_child, off_child = F, N, R, jt.offset
    return ca.vertcat(*tau)


def _tip_expr(joints, tip_offset, q, v):
    frames = _forward_pass(joints, q, v, ca.SX.zeros(len(joints)))
    _, R_w, p_w, w, lin_v, _, _ = frames[-1]
    pos = p_w + R_w @ tip_offset
    vel = R_w @ (lin_v + ca.cross(w, tip_offset))
    return pos, vel


def _momentum_expr(joints, q, v):
    frames = _forward_pass(joints, q, v, ca.SX.zeros(len(joints)))
    L = ca.SX.zeros(3)
    for jt, (_, R_w, p_w, w, lin_v, _, _) in zip(joints, frames):
        if isinstance(jt.mass, (int, float)) and jt.mass == 0:
            continue
        I = ca.diag(jt.inertia_diag)
        p_c = p_w + R_w @ jt.com
        v_c = R_w @ (lin_v + ca.cross(w, jt.com))
        L = L + jt.mass * ca.cross(p_c, v_c) + R_w @ (I @ w)
    return L


def _symbols(n_links: int):
    nq = 3 + 2 * n_links
    return (
        ca.SX.sym("q", nq),
        ca.SX.sym("v", nq),
        ca.SX.sym("a", nq),
        ca.SX.sym("u", 2 * n_links),
        ca.SX.sym("lengths", n_links),
    )


@lru_cache(maxsize=64)
def inverse_dynamics(n_links: int, body: BodyPlan = BodyPlan()) -> ca.Function:
    """``rnea(q, v, a, lengths) -> tau``: (nq,) generalised forces, N·m (torso entries included)."""
    q, v, a, _, L = _symbols(n_links)
    joints, _ = _chain(n_links, body, L)
    tau = _rnea_expr(joints, q, v, a)
    return ca.Function("rnea", [q, v, a, L], [tau], ["q", "v", "a", "lengths"], ["tau"])


@lru_cache(maxsize=64)
def mass_matrix(n_links: int, body: BodyPlan = BodyPlan()) -> ca.Function:
    """``crba(q, lengths) -> M``: (nq, nq) joint-space inertia, kg·m². RNEA is linear in ``a``, so M = ∂τ/∂a."""
    q, v, a, _, L = _symbols(n_links)
    joints, _ = _chain(n_links, body, L)
    M = ca.jacobian(_rnea_expr(joints, q, ca.SX.zeros(q.shape[0]), a), a)
    return ca.Function("crba", [q, L], [M], ["q", "lengths"], ["M"])


def _skew(p):
    return ca.vertcat(ca.horzcat(0, -p[2], p[1]), ca.horzcat(p[2], 0, -p[0]), ca.horzcat(-p[1], p[0], 0))


def _motion_cross(m):
    """Spatial motion cross-product matrix of m = [ω; v] (Featherstone's crm)."""
    W, V = _skew(m[:3]), _skew(m[3:])
    return ca.vertcat(ca.horzcat(W, ca.SX.zeros(3, 3)), ca.horzcat(V, W))


def _plucker(E, r):
    """Motion transform parent → child: child axes ``E`` (child = E·parent), origin at ``r`` (parent coords)."""
    return ca.vertcat(ca.horzcat(E, ca.SX.zeros(3, 3)), ca.horzcat(-E @ _skew(r), E))


def _spatial_inertia(jt):
    """6×6 spatial inertia of a joint's body about the joint origin, [ω; v] ordering."""
    C = _skew(jt.com)
    m = jt.mass
    I_o = ca.diag(jt.inertia_diag) + m * (C @ C.T)
    return ca.vertcat(ca.horzcat(I_o, m * C), ca.horzcat(m * C.T, m * ca.SX.eye(3)))


def _aba_expr(joints, q, v, tau):
    """Featherstone's articulated-body algorithm for the serial chain: O(n) operations.

    Generalised force ``tau`` (nq,) → accelerations (nq,). No gravity (docs/model.md §2).
    At torso pitch ±90° the Euler-angle chain is singular (yaw and roll axes align)
    and the yaw pivot's articulated inertia D → 0.
    """
    nq = len(joints)
    X, S, vel, bias, IA, pA = [], [], [], [], [], []
    v_parent = ca.SX.zeros(6)
    for j, jt in enumerate(joints):
        Xj = _plucker(_rot(jt.axis, q[j]).T, jt.offset)
        Sj = ca.vertcat(_unit(jt.axis), ca.DM.zeros(3))
        vj = Xj @ v_parent + Sj * v[j]
        massless = isinstance(jt.mass, (int, float)) and jt.mass == 0
        Ij = ca.SX.zeros(6, 6) if massless else _spatial_inertia(jt)
        X.append(Xj), S.append(Sj), vel.append(vj)
        bias.append(_motion_cross(vj) @ (Sj * v[j]))
        IA.append(Ij)
        pA.append(ca.SX.zeros(6) if massless else -_motion_cross(vj).T @ (Ij @ vj))
        v_parent = vj
    U, D, uu = [None] * nq, [None] * nq, [None] * nq
    for j in reversed(range(nq)):
        U[j] = IA[j] @ S[j]
        D[j] = ca.dot(S[j], U[j])
        uu[j] = tau[j] - ca.dot(S[j], pA[j])
        if j > 0:
            Ia = IA[j] - (U[j] @ U[j].T) / D[j]
            pa = pA[j] + Ia @ bias[j] + U[j] * (uu[j] / D[j])
            IA[j - 1] = IA[j - 1] + X[j].T @ Ia @ X[j]
            pA[j - 1] = pA[j - 1] + X[j].T @ pa
    acc, a_parent = [None] * nq, ca.SX.zeros(6)
    for j in range(nq):
        a_prime = X[j] @ a_parent + bias[j]
        acc[j] = (uu[j] - ca.dot(U[j], a_prime)) / D[j]
        a_parent = a_prime + S[j] * acc[j]
    return ca.vertcat(*acc)


@lru_cache(maxsize=64)
def forward_dynamics(n_links: int, body: BodyPlan = BodyPlan()) -> ca.Function:
    """``aba(q, v, u, lengths) -> a``: (nq,) accelerations, rad/s², with zero torso torque and tail torques ``u`` (N·m).

    Featherstone's articulated-body algorithm (:func:`_aba_expr`), O(n) in the
    number of links, so it stays small enough to differentiate twice for
    per-vertebra chains (n = 20–30). Used by the explicit-dynamics transcription
    (``TranscriptionOptions.dynamics = "explicit"``); validation uses Pinocchio's ABA.
    """
    q, v, _, u, L = _symbols(n_links)
    joints, _ = _chain(n_links, body, L)
    tau = ca.vertcat(ca.SX.zeros(3), u)
    return ca.Function("aba", [q, v, u, L], [_aba_expr(joints, q, v, tau)], ["q", "v", "u", "lengths"], ["a"])


@lru_cache(maxsize=64)
def tip_kinematics(n_links: int, body: BodyPlan = BodyPlan()) -> ca.Function:
    """``tip(q, v, lengths) -> (position, velocity)``: tail tip, world frame, m and m/s."""
    q, v, _, _, L = _symbols(n_links)
    joints, tip_offset = _chain(n_links, body, L)
    pos, vel = _tip_expr(joints, tip_offset, q, v)
    return ca.Function("tip", [q, v, L], [pos, vel], ["q", "v", "lengths"], ["position", "velocity"])


@lru_cache(maxsize=64)
def angular_momentum(n_links: int, body: BodyPlan = BodyPlan()) -> ca.Function:
    """``momentum(q, v, lengths) -> h``: (3,) total angular momentum about the pivot, world frame, kg·m²/s."""
    q, v, _, _, L = _symbols(n_links)
    joints, _ = _chain(n_links, body, L)
    return ca.Function(
        "momentum", [q, v, L], [_momentum_expr(joints, q, v)], ["q", "v", "lengths"], ["h"]
    )


@lru_cache(maxsize=64)
def tail_points(n_links: int, body: BodyPlan = BodyPlan()) -> ca.Function:
    """``tail_points(q_tail, lengths) -> P``: (3, n+1) tail joint positions 1…n and the tip, torso frame, m."""
    qt = ca.SX.sym("q_tail", 2 * n_links)
    L = ca.SX.sym("lengths", n_links)
    R, p = ca.SX.eye(3), ca.SX(body.attachment)
    pts = [p]
    for i in range(n_links):
        R = R @ _rot(0, qt[2 * i]) @ _rot(2, qt[2 * i + 1])
        p = p + R @ ca.vertcat(0, -L[i], 0)
        pts.append(p)
    return ca.Function("tail_points", [qt, L], [ca.horzcat(*pts)], ["q_tail", "lengths"], ["P"])
