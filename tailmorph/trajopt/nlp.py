"""The collocation NLP of docs/model.md §4: the choice of dynamics and the assembly, built once per structure.

Where every value sits — in ``w`` (every form; each point's q, v, a, u, the
start and the bounds alike) and in ``p`` — is
:class:`~tailmorph.transcription.layout.Layout`'s and
:class:`~tailmorph.transcription.parameters.ParameterLayout`'s: this module indexes
neither by hand (tests/test_nlp_layout.py checks the source). Which values are
constrained and their bounds are :class:`~tailmorph.trajopt.constraints.ConstraintTable`'s.
This module chooses how the dynamics enter (``TranscriptionOptions.dynamics``):

* ``"implicit"``: z_j = [q_j, v_j, a_j, u_j]; inverse dynamics at
  every point, ``rnea(q_j, v_j, a_j, L) = [0₃; u_j]``; state derivative (v, a).
* ``"explicit"``: z_j = [q_j, v_j, u_j]; a_j = aba(q_j, v_j, u_j, L)
  (:func:`~tailmorph.dynamics.symbolic.forward_dynamics`, O(n)); no dynamics rows.
* ``"momentum"`` (default): the implicit layout and rows, but the torso's rows are used
  integrated once: nothing acts about the pivot and the body starts at rest,
  so the total angular momentum about the pivot is zero. h(q_j, v_j) = 0 at
  every point (3 rows) replaces the torso-rate defects (the torso rates are
  pinned pointwise instead of integrated from the torso accelerations, which
  then only serve the inverse dynamics that gives the tail torques). Same
  mechanics, a different discretisation: h = 0 holds exactly at the
  collocation points. Separated form only.

Constraints, in this order: per point the dynamics residual (nq, = 0; not for
explicit), total effort uᵀu ≤ E, collision g ≤ 0; per interval the
Hermite–Simpson defects and the torque rates at both ends (|·| ≤ R); then h = 0
per point (momentum), the midpoint state bounds (compressed form: the midpoint
states are expressions there), Σ l_i = Γ (variable lengths). Bounds on w:
q_0 = v_0 = 0 (rest), the box families of the constraint table, lengths in
[l_min, Γ − (n−1) l_min].

Parameters ``p = [target (3·(2N+1), point-major roll, pitch, yaw), lengths (n),
objective weight]`` (:class:`~tailmorph.transcription.parameters.ParameterLayout`);
for variable lengths the length parameter is ignored.
Cost: the objective weight × Simpson quadrature of ‖(roll, pitch, yaw)(q_j) − Θ_j‖²
(rad²·s), plus the optional torque regulariser; ``tracking_cost`` is the
unweighted tracking error. Speed of each form: ``benchmarks/README.md``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from functools import cached_property, lru_cache

import casadi as ca
import numpy as np

from ..dynamics.collision import CollisionGeometry
from ..dynamics.symbolic import angular_momentum, forward_dynamics, inverse_dynamics
from ..model.basis import ChainModel
from ..model.config import BodyPlan, Limits
from ..model.urdf import TORSO_SELECT, joint_names
from ..transcription import hermite_simpson as hs
from ..transcription.layout import Layout
from ..transcription.parameters import ParameterLayout
from .constraints import ConstraintTable
from .blas import set_blas_threads, worker_blas_threads
from .transcribed import TranscribedNLP
from .problem import Grid, Problem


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
    form: str
    dynamics: str
    acceleration_scale: float
    torque_regularisation: float
    chain: ChainModel = ChainModel()
    basis: tuple[tuple[float, ...], ...] | None = None
    self_pairs: tuple[tuple[int, int], ...] = ()

    @property
    def synergy(self) -> bool:
        """One actuator per basis column (a basis with synergy actuation)."""
        return self.basis is not None and self.chain.actuation == "synergy"

    @cached_property
    def layout(self) -> Layout:
        """w's layout: every joint (torso, then tail) a coordinate, one torque per tail joint — or, with a
        joint-space basis, the torso's angles and the basis coordinates (and, with synergy, one force per column)."""
        n = self.n_links
        return Layout(len(joint_names(n)), self.chain.n_actuators(n), self.grid.intervals, self.grid.dt, self.form,
                      has_accelerations=self.dynamics != "explicit", acceleration_scale=self.acceleration_scale,
                      n_lengths=self.n_links if self.variable_lengths else 0, basis=self.basis, synergy=self.synergy)

    @cached_property
    def parameters(self) -> ParameterLayout:
        """p's layout: the tracked (roll, pitch, yaw) per point, the lengths, the objective weight."""
        return ParameterLayout(self.layout.n_points, self.n_links, len(TORSO_SELECT))

    @cached_property
    def constraints(self) -> ConstraintTable:
        return ConstraintTable(self.n_links, self.body, self.limits, self.collision, self.collision_pairs, self.grid.dt,
                               self.basis if self.synergy else None, self.self_pairs, self.variable_lengths)


def nlp_key(problem: Problem, collision_pairs: tuple[tuple[int, int], ...] | None = None) -> NLPKey:
    """The structure of ``problem``'s NLP; ``collision_pairs`` (default: all the problem checks) are its collision rows."""
    n = problem.n_links
    tr = problem.solver.transcription
    chain = problem.chain
    basis = None if chain.is_full else tuple(map(tuple, chain.tail_matrix(problem.design.lengths).tolist()))
    return NLPKey(
        n,
        problem.variable_lengths,
        problem.grid,
        problem.design.body,
        problem.limits,
        problem.collision,
        problem.collision_pairs() if collision_pairs is None else tuple(collision_pairs),
        tr.expands(n, basis=basis is not None),
        tuple(sorted(problem.solver.ipopt.options(length_border=problem.variable_lengths and basis is not None).items())),
        tr.form,
        tr.dynamics,
        float(tr.acceleration_scale),
        float(problem.torque_regularisation),
        chain,
        basis,
        problem.self_pairs(),
    )


def build_nlp(problem: Problem, collision_pairs: tuple[tuple[int, int], ...] | None = None) -> TranscribedNLP:
    """The (cached) NLP for this problem's structure; targets and fixed lengths are parameters.

    ``collision_pairs`` (default: every pair the problem checks) are the collision rows it holds
    (a subset for ``collision_constraints = "lazy"``).
    """
    nlp = _build(nlp_key(problem, collision_pairs))
    set_blas_threads(worker_blas_threads())
    return nlp


# ---------------------------------------------------------------- the choice of dynamics
def _point_function(key: NLPKey) -> ca.Function:
    """Per point z (nz,) and lengths (n,): the dynamics output, then the point families (and h for ``momentum``).

    The dynamics output is the inverse-dynamics residual rnea(q, v, a) − [0₃; u]
    (implicit, momentum) or the accelerations aba(q, v, u) (explicit).
    """
    lay, table, n, body = key.layout, key.constraints, key.n_links, key.body
    z, L = ca.SX.sym("z", lay.nz), ca.SX.sym("L", n)
    x = lay.joint(z)
    if key.dynamics == "explicit":
        outputs = {"accelerations": forward_dynamics(n, body)(x["q"], x["v"], x["u"], L)}
    else:
        rnea = inverse_dynamics(n, body)(x["q"], x["v"], x["a"], L)
        outputs = {"dynamics": lay.dynamics_rows(rnea) - lay.generalised_forces(x["u"])}
    outputs.update(table.point_values(x["q"], x["u"], L))
    if lay.basis is not None:  # the tail's joint-space angles and rates: rows, as they are not variables
        outputs["joint_box"] = ca.vertcat(lay.tail(x["q"]), lay.tail(x["v"]))
    if key.dynamics == "momentum":
        outputs["momentum"] = angular_momentum(n, body)(x["q"], x["v"], L)
    return ca.Function("point", [z, L], list(outputs.values()), ["z", "lengths"], list(outputs))


def _interval_function(key: NLPKey) -> ca.Function:
    """Per interval, on full points [q, v, a, u]: (midpoint defects, Simpson defects, torque rates at both ends).

    The defects are of the state rows :meth:`Layout.defect_rows` names (momentum: not the torso rates).
    """
    lay = key.layout
    zk, zm, zk1 = (ca.SX.sym(name, lay.full.size) for name in ("zk", "zm", "zk1"))
    rows = lay.defect_rows(skip_torso_rates=key.dynamics == "momentum")

    def state_and_rate(zz):
        x, f = lay.state_and_rate(zz)
        return x[rows], f[rows]

    (xk, fk), (xm, fm), (xk1, fk1) = state_and_rate(zk), state_and_rate(zm), state_and_rate(zk1)
    d_mid, d_simp = hs.defects(xk, xm, xk1, fk, fm, fk1, lay.dt)
    r0, r1 = key.constraints.interval_values(*[lay.joint(zz, full=True)["u"] for zz in (zk, zm, zk1)])
    return ca.Function("interval", [zk, zm, zk1], [d_mid, d_simp, ca.vertcat(r0, r1)],
                       ["zk", "zm", "zk1"], ["midpoint_defects", "simpson_defects", "rates"])


def _points(key: NLPKey, point: ca.Function, w, lengths):
    """Evaluate the point function over the grid: (full points [q, v, a, u] (·, 2N+1), outputs by name, midpoint states).

    Midpoint states are returned (compressed form only, else None) because their bounds become constraints.
    """
    lay = key.layout
    explicit = key.dynamics == "explicit"
    names = point.name_out()

    def evaluate(Z):  # columns of points → outputs by name, one column per point
        return dict(zip(names, point.map(Z.size2())(Z, ca.repmat(lengths, 1, Z.size2()))))

    K, M = lay.symbolic_blocks(w)
    Xm = None
    if not lay.compressed:
        Zs, out = K, evaluate(K)
    else:
        out_k = evaluate(K) if explicit else None  # the midpoint states need the knot accelerations
        Xm = lay.midpoint_states(*lay.state_and_rate(lay.full_points(K, None if out_k is None else out_k["accelerations"])))
        Zm = lay.midpoint_points(Xm, M)
        Zs = lay.interleave(K, Zm)
        if explicit:
            out_m = evaluate(Zm)
            out = {name: lay.interleave(out_k[name], out_m[name]) for name in names}
        else:
            out = evaluate(Zs)
    return lay.full_points(Zs, out.get("accelerations")), out, Xm  # explicit: the interval function sees a too


# ---------------------------------------------------------------- assembly
def _variable_bounds(key: NLPKey) -> tuple[np.ndarray, np.ndarray]:
    """(lbx, ubx): the table's boxes on every point's q, v, u (a free), q_0 = v_0 = 0 (rest),
    lengths in [l_min, Γ − (n−1) l_min].

    Packed by :meth:`Layout.pack`, as the start is. Without a basis the boxes are the joint-space ones;
    with one, only the torso's coordinates are boxed (the tail's joint-space angles and rates are rows).
    """
    lay, table, n = key.layout, key.constraints, key.n_links
    joint = table.joint_bounds()

    def from_rest(bound):  # zero at t = 0, the bound at every later point
        return lay.point_rows(np.zeros_like(bound), bound)

    lmin = key.limits.min_link_length
    q_bound, v_bound = lay.coordinate_bound(joint["q"]), lay.coordinate_bound(joint["v"])
    lbx = lay.pack(from_rest(-q_bound), from_rest(-v_bound), -np.inf, -table.torque_bound(), np.full(n, lmin))
    ubx = lay.pack(from_rest(q_bound), from_rest(v_bound), np.inf, table.torque_bound(),
                   np.full(n, key.body.tail_length - (n - 1) * lmin))
    return lbx, ubx


@lru_cache(maxsize=32)
def _build(key: NLPKey) -> TranscribedNLP:
    t0 = time.perf_counter()
    n, body = key.n_links, key.body
    lay, table, par = key.layout, key.constraints, key.parameters
    point, interval = _point_function(key), _interval_function(key)

    Sym = ca.SX if key.expand else ca.MX
    w = Sym.sym("w", lay.size)
    p = Sym.sym("p", par.size)
    Lvar = lay.lengths(w) if key.variable_lengths else par.lengths(p)

    Zf, out, Xm = _points(key, point, w, Lvar)
    d_mid, d_simp, rates = interval.map(lay.n_intervals)(*lay.intervals(Zf))

    # --- objective: Simpson quadrature of the tracking error (and the optional torque regulariser)
    weights = ca.DM(hs.quadrature_weights(lay.n_intervals, lay.dt)).T
    x = lay.joint(Zf, full=True)
    torso = ca.vertcat(*[x["q"][i, :] for i in TORSO_SELECT])
    err = torso - par.target(p)
    tracking = ca.sum2(ca.sum1(err * err) * weights)
    cost = tracking
    if key.torque_regularisation > 0:
        cost = tracking + key.torque_regularisation * ca.sum2(ca.sum1(x["u"] * x["u"]) * weights)
    cost = par.objective_weight(p) * cost  # the problem's objective scaling (a parameter: no rebuild per target)

    # --- constraints: (expression, lbg, ubg) per group, in this order
    defects = d_simp if lay.compressed else ca.vertcat(d_mid, d_simp)  # compressed: the midpoint defect holds by construction
    groups = []
    if "dynamics" in out:
        groups.append((out["dynamics"], 0.0, 0.0))
    for name in ("total_effort", "collision", "self_collision"):
        if name not in out:  # self-collision rows only when the tail is kept clear of itself
            continue
        fam = table.families[name]
        groups.append((out[name], fam.lower, fam.upper))
    groups.append((defects, 0.0, 0.0))
    rate = table.families["torque_rate"]
    groups.append((rates, rate.lower, rate.upper))
    if "momentum" in out:
        groups.append((out["momentum"], 0.0, 0.0))
    if "joint_box" in out:  # with a basis: the tail's joint angles and rates at every point
        joint = table.joint_bounds()
        box = np.concatenate([lay.tail(joint["q"]), lay.tail(joint["v"])])
        groups.append((out["joint_box"], np.tile(-box, lay.n_points), np.tile(box, lay.n_points)))
    if Xm is not None:  # midpoint states are expressions now: their bounds become constraints
        state_bound = table.state_bound()
        groups.append((Xm, np.tile(-state_bound, lay.n_intervals), np.tile(state_bound, lay.n_intervals)))
    if key.variable_lengths:
        groups.append((ca.sum1(Lvar), body.tail_length, body.tail_length))
    g = ca.vertcat(*[ca.vec(expr) for expr, _, _ in groups])
    lbg = np.concatenate([np.broadcast_to(lo, (expr.numel(),)) for expr, lo, _ in groups])
    ubg = np.concatenate([np.broadcast_to(hi, (expr.numel(),)) for expr, _, hi in groups])
    lbx, ubx = _variable_bounds(key)

    opts = {"ipopt": dict(key.ipopt), "print_time": False, "error_on_fail": False}
    if not key.expand:
        opts["expand"] = False
    solver = ca.nlpsol(f"tailmorph_{n}{'v' if key.variable_lengths else 'u'}", "ipopt",
                       {"x": w, "p": p, "f": cost, "g": g}, opts)
    accelerations = None
    if key.dynamics == "explicit":
        z, L = ca.SX.sym("z", lay.nz), ca.SX.sym("L", n)
        accelerations = ca.Function("accelerations", [z, L], [point(z=z, lengths=L)["accelerations"]], ["z", "lengths"], ["a"])
    joint_torques = None
    if lay.synergy:
        q, v, a, L = (ca.SX.sym(name, size) for name, size in (("q", lay.nq), ("v", lay.nq), ("a", lay.nq), ("L", n)))
        tau = lay.tail(inverse_dynamics(n, body)(q, v, a, L))
        joint_torques = ca.Function("joint_torques", [q, v, a, L], [tau], ["q", "v", "a", "lengths"], ["tau"])
    return TranscribedNLP(
        key=key,
        layout=lay,
        solver=solver,
        lbx=lbx,
        ubx=ubx,
        lbg=lbg,
        ubg=ubg,
        build_seconds=time.perf_counter() - t0,
        accelerations=accelerations,
        tracking_cost=ca.Function("tracking_cost", [w, p], [tracking], ["w", "p"], ["cost"]),
        joint_torques=joint_torques,
    )


def clear_cache() -> None:
    _build.cache_clear()
