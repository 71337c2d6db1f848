"""The decision-vector layout owns every per-point index, and the NLP built through it is the NLP of docs/model.md §4.

* The built NLP (bounds lbx/ubx/lbg/ubg, g and its Jacobian — values and
  sparsity —, the objective and its gradient at a random w) equals a reference
  written out here point by point with explicit index arithmetic on w and p
  (the layout's offsets as they were before :class:`Blocks`), for separated and
  compressed forms, implicit/explicit/momentum dynamics, fixed and variable
  lengths, scaled accelerations, SX and MX.
* ``trajopt/nlp.py`` slices nothing by hand: a source check refuses slices with
  bounds, numeric or arithmetic indices, reshapes and size arithmetic (and is
  shown to catch the patterns it replaced).
* :class:`Blocks` and :class:`ParameterLayout` name their blocks and refuse
  misshapen input with a message that names the block.
"""

from __future__ import annotations

import ast
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

import tailmorph.trajopt.nlp as nlp_module
from tailmorph.dynamics.symbolic import angular_momentum, forward_dynamics, inverse_dynamics
from tailmorph.trajopt.constraints import ConstraintTable
from tailmorph.trajopt.nlp import build_nlp
from tailmorph.trajopt.problem import Grid, SolverOptions, default_problem
from tailmorph.transcription.blocks import Blocks
from tailmorph.transcription.layout import Layout
from tailmorph.transcription.parameters import ParameterLayout

TINY = Grid(dt=0.05, duration=0.5)  # 10 intervals, 21 points


def _reference(problem):
    """(lbx, ubx, lbg, ubg, Function (w, p) → (f, g)) written out point by point, offsets by hand."""
    n, nq, nu = problem.n_links, 3 + 2 * problem.n_links, 2 * problem.n_links
    N, dt = problem.grid.intervals, problem.grid.dt
    P = 2 * N + 1
    tr = problem.solver.transcription
    explicit, momentum, compressed = tr.dynamics == "explicit", tr.dynamics == "momentum", tr.form == "compressed"
    S, variable = tr.acceleration_scale, problem.variable_lengths
    nz = (2 if explicit else 3) * nq + nu
    n_mid = nz - 2 * nq
    n_grid = N * (nz + n_mid) + nz if compressed else nz * P
    w = ca.SX.sym("w", n_grid + (n if variable else 0))
    p = ca.SX.sym("p", 3 * P + n + 1)
    L = w[n_grid:] if variable else p[3 * P : 3 * P + n]
    body, table = problem.design.body, ConstraintTable.for_problem(problem)
    aba, rnea, h = forward_dynamics(n, body), inverse_dynamics(n, body), angular_momentum(n, body)

    q, v, a, u = ([None] * P for _ in range(4))
    for j in range(0, P, 2) if compressed else range(P):  # every stored z_j: [q, v, (a / S), u]
        o = (j // 2) * (nz + n_mid) if compressed else j * nz
        q[j], v[j], u[j] = w[o : o + nq], w[o + nq : o + 2 * nq], w[o + nz - nu : o + nz]
        a[j] = aba(q[j], v[j], u[j], L) if explicit else S * w[o + 2 * nq : o + 3 * nq]
    if compressed:  # midpoints store [(a / S), u]; q, v are the Hermite interpolant of the knots
        for k in range(N):
            j, o = 2 * k + 1, k * (nz + n_mid) + nz
            u[j] = w[o + n_mid - nu : o + n_mid]
            q[j] = 0.5 * (q[j - 1] + q[j + 1]) + dt / 8 * (v[j - 1] - v[j + 1])
            v[j] = 0.5 * (v[j - 1] + v[j + 1]) + dt / 8 * (a[j - 1] - a[j + 1])
            a[j] = aba(q[j], v[j], u[j], L) if explicit else S * w[o : o + nq]

    g, lbg, ubg = [], [], []

    def rows(exprs, lo, hi):
        for e in exprs:
            g.append(e)
            lbg.extend(np.broadcast_to(lo, (e.numel(),)))
            ubg.extend(np.broadcast_to(hi, (e.numel(),)))

    lim = problem.limits
    if not explicit:
        rows([rnea(q[j], v[j], a[j], L) - ca.vertcat(0, 0, 0, u[j]) for j in range(P)], 0.0, 0.0)
    rows([ca.dot(u[j], u[j]) for j in range(P)], -np.inf, lim.total_effort)
    rows([table.collision_function(q[j][3:], L) for j in range(P)], -np.inf, 0.0)
    keep = list(range(nq)) + list(range(nq + 3, 2 * nq)) if momentum else list(range(2 * nq))
    x = [ca.vertcat(q[j], v[j])[keep] for j in range(P)]
    f = [ca.vertcat(v[j], a[j])[keep] for j in range(P)]
    defects = []
    for k in range(N):
        i, m, e = 2 * k, 2 * k + 1, 2 * k + 2
        mid = x[m] - (0.5 * (x[i] + x[e]) + dt / 8 * (f[i] - f[e]))
        simpson = x[e] - x[i] - dt / 6 * (f[i] + 4 * f[m] + f[e])
        defects.append(simpson if compressed else ca.vertcat(mid, simpson))
    rows(defects, 0.0, 0.0)
    rows([ca.vertcat((-3 * u[2 * k] + 4 * u[2 * k + 1] - u[2 * k + 2]) / dt,
                     (u[2 * k] - 4 * u[2 * k + 1] + 3 * u[2 * k + 2]) / dt) for k in range(N)],
         -lim.torque_rate, lim.torque_rate)
    if momentum:
        rows([h(q[j], v[j], L) for j in range(P)], 0.0, 0.0)
    state_bound = np.r_[[lim.torso_range] * 3, [lim.joint_range] * nu, [lim.torso_velocity] * 3, [lim.joint_velocity] * nu]
    if compressed:
        rows([ca.vertcat(q[2 * k + 1], v[2 * k + 1]) for k in range(N)], -state_bound, state_bound)
    if variable:
        rows([ca.sum1(L)], body.tail_length, body.tail_length)

    quad = np.zeros(P)
    quad[0:-1:2] += dt / 6
    quad[2::2] += dt / 6
    quad[1::2] = 4 * dt / 6
    tracking = sum(quad[j] * ca.sumsqr(ca.vertcat(q[j][2], q[j][1], q[j][0]) - p[3 * j : 3 * j + 3]) for j in range(P))
    effort = sum(quad[j] * ca.dot(u[j], u[j]) for j in range(P))
    cost = p[3 * P + n] * (tracking + problem.torque_regularisation * effort)

    z_bound = np.r_[state_bound, [np.inf] * (0 if explicit else nq), [lim.torque] * nu]
    per_interval = np.r_[z_bound, z_bound[2 * nq :]] if compressed else z_bound
    grid_bound = np.r_[np.tile(per_interval, N), z_bound] if compressed else np.tile(z_bound, P)
    lmin = lim.min_link_length
    lbx = np.r_[-grid_bound, [lmin] * (n if variable else 0)]
    ubx = np.r_[grid_bound, [body.tail_length - (n - 1) * lmin] * (n if variable else 0)]
    lbx[: 2 * nq] = ubx[: 2 * nq] = 0.0  # rest at t = 0: the first point's q, v
    G = ca.vertcat(*[ca.vec(e) for e in g])
    fn = ca.Function("reference", [w, p], [cost, G, ca.jacobian(G, w), ca.gradient(cost, w), tracking])
    return lbx, ubx, np.array(lbg), np.array(ubg), fn, n_grid


STRUCTURES = [
    dict(transcription="separated", dynamics="implicit"),
    dict(transcription="separated", dynamics="implicit", acceleration_scale=20.0, variable=True, reg=0.01),
    dict(transcription="separated", dynamics="explicit"),
    dict(transcription="separated", dynamics="momentum", variable=True),
    dict(transcription="separated", dynamics="momentum", acceleration_scale=20.0),
    dict(transcription="compressed", dynamics="implicit", acceleration_scale=20.0),
    dict(transcription="compressed", dynamics="implicit", variable=True, reg=0.01),
    dict(transcription="compressed", dynamics="explicit", variable=True),
    dict(transcription="compressed", dynamics="explicit", expand=False),
]


@pytest.mark.parametrize("structure", STRUCTURES, ids=lambda s: "-".join(str(v) for v in s.values()))
def test_nlp_is_the_reference_written_out_by_hand(structure):
    s = dict(structure)
    variable, reg = s.pop("variable", False), s.pop("reg", 0.0)
    problem = default_problem(2, 1, variable_lengths=variable, grid=TINY, torque_regularisation=reg,
                              solver=SolverOptions.flat(**s))
    nlp = build_nlp(problem)
    lbx, ubx, lbg, ubg, reference, n_grid = _reference(problem)
    for name, ref in (("lbx", lbx), ("ubx", ubx), ("lbg", lbg), ("ubg", ubg)):
        np.testing.assert_array_equal(getattr(nlp, name), ref, err_msg=name)

    rng = np.random.default_rng(11)
    w = rng.normal(size=lbx.size) * 0.3
    w[n_grid:] = rng.uniform(0.5, 0.9, size=lbx.size - n_grid)  # positive lengths
    p = np.r_[rng.normal(size=3 * nlp.n_points) * 0.2, problem.design.lengths, 1.7]
    np.testing.assert_array_equal(nlp.params(p[: 3 * nlp.n_points].reshape(-1, 3), problem.design.lengths, 1.7), p)
    built = nlp.solver.oracle().factory("built", ["x", "p"], ["f", "g", "jac:g:x", "grad:f:x"])
    f, g, J, grad = built(w, p)
    f_ref, g_ref, J_ref, grad_ref, tracking_ref = reference(w, p)
    assert J.sparsity() == J_ref.sparsity(), "Jacobian sparsity"
    assert float(f) == pytest.approx(float(f_ref), rel=1e-12)
    assert float(nlp.tracking_cost(w, p)) == pytest.approx(float(tracking_ref), rel=1e-12)
    for name, x, ref in (("g", g, g_ref), ("jac_g", J.nonzeros(), J_ref.nonzeros()), ("grad_f", grad, grad_ref)):
        x, ref = np.asarray(x, float).ravel(), np.asarray(ref, float).ravel()
        np.testing.assert_allclose(x, ref, rtol=1e-11, atol=1e-11 * max(1.0, np.abs(ref).max()), err_msg=name)


# ---------------------------------------------------------------- nlp.py indexes nothing by hand
SIZES = {"nq", "nz", "nu", "n_grid", "n_points", "n_pts", "n_coords", "n_mid", "n_int", "n_intervals"}


def hand_indexing(source: str) -> list[str]:
    """Places in ``source`` that slice or index a vector by hand: bounded slices, numeric or computed
    indices, reshapes, arithmetic on sizes, and size locals (``nq = …``)."""
    found = []

    def where(node, what):
        found.append(f"line {node.lineno}: {what}: {ast.unparse(node)}")

    def name_of(node):
        return node.id if isinstance(node, ast.Name) else node.attr if isinstance(node, ast.Attribute) else None

    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Slice) and any(b is not None for b in (node.lower, node.upper, node.step)):
            where(node, "bounded slice")
        elif isinstance(node, ast.Subscript):
            index = node.slice.elts if isinstance(node.slice, ast.Tuple) else [node.slice]
            for i in index:
                numeric = isinstance(i, ast.Constant) and not isinstance(i.value, (str, type(...)))
                if isinstance(i, (ast.BinOp, ast.UnaryOp)) or numeric:
                    where(node, "computed or numeric index")
        elif isinstance(node, ast.Call) and name_of(node.func) == "reshape":
            where(node, "reshape")
        elif isinstance(node, ast.BinOp) and {name_of(node.left), name_of(node.right)} & SIZES:
            where(node, "size arithmetic")
        elif isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store) and node.id in SIZES:
            where(node, "a size as a local")
    return found


@pytest.mark.parametrize("snippet", [
    "q = z[:nq]", "v = z[nq : 2 * nq]", "u = z[lay.nz - lay.nu :]", "U = Zf[3 * nq :, :]", "r = zk[3 * nq :]",
    "F = K[nq : 2 * nq, :]", "X = Zs[: 2 * nq, :]", "t = ca.reshape(p[: 3 * n_pts], 3, n_pts)", "L = p[3 * n_pts + n]",
    "a = z[3]", "m = Z[:, 0:-1:2]", "nq = lay.nq", "k = 2 * lay.nq + lay.nu", "b = x[-1]",
])
def test_the_source_check_catches_hand_indexing(snippet):
    assert hand_indexing(snippet), snippet


def test_nlp_module_indexes_nothing_by_hand():
    source = Path(nlp_module.__file__).read_text()
    assert hand_indexing(source) == []
    assert len(source.splitlines()) <= 400


# ---------------------------------------------------------------- the vocabulary itself
def test_blocks_name_their_places_and_refuse_misshapen_values():
    b = Blocks.of(q=3, v=3, a=3, u=2)
    assert b.size == 11 and b.slice("q") == slice(0, 3) and b.slice("v", "a") == slice(3, 9) and b.slice("u") == slice(9, 11)
    rows = b.place({"q": np.arange(3.0), "v": 1.0, "a": np.full((4, 3), 2.0), "u": [5.0, 6.0]}, 4)
    assert rows.shape == (4, 11)
    np.testing.assert_array_equal(rows[2], [0, 1, 2, 1, 1, 1, 2, 2, 2, 5, 6])
    assert {k: v.tolist() for k, v in b.split(rows[2]).items()} == {"q": [0, 1, 2], "v": [1, 1, 1], "a": [2, 2, 2], "u": [5, 6]}
    with pytest.raises(ValueError, match="block 'u'"):
        b.place({"q": 0.0, "v": 0.0, "a": 0.0, "u": np.zeros(3)}, 4)
    with pytest.raises(ValueError, match="exactly"):
        b.place({"q": 0.0, "v": 0.0, "u": 0.0}, 4)
    with pytest.raises(KeyError, match="'x'"):
        b.slice("x")
    with pytest.raises(ValueError, match="before"):
        b.slice("a", "q")
    assert Layout(nq=7, nu=4, n_intervals=2, dt=0.1).defect_rows(skip_torso_rates=True) == [*range(7), 10, 11, 12, 13]


def test_parameter_layout_refuses_a_misshapen_target():
    par = ParameterLayout(n_points=5, n_lengths=2)
    assert par.size == 5 * 3 + 2 + 1
    np.testing.assert_array_equal(par.pack(np.arange(15.0).reshape(5, 3), [0.4, 0.6], 2.0), np.r_[np.arange(15.0), 0.4, 0.6, 2.0])
    with pytest.raises(ValueError, match="target angles"):
        par.pack(np.zeros((3, 5)), [0.4, 0.6], 1.0)
    with pytest.raises(ValueError, match="lengths"):
        par.pack(np.zeros((5, 3)), [0.4, 0.6, 0.1], 1.0)
