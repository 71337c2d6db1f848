"""One home per fact in the NLP: the constraint table, the transcription's layout, the momentum form.

* The NLP's variable bounds and constraint rows are the constraint table's:
  evaluating the built NLP's g on a random trajectory gives the same effort,
  collision and torque-rate values the table computes numerically for the
  start checks and the metrics.
* :class:`~tailmorph.transcription.layout.Layout` packs and unpacks every form
  and is the NLP's size.
* ``dynamics = "momentum"`` (h = 0 at every point instead of the torso's
  acceleration rows) reaches the implicit form's optimum, with h = 0 at the
  collocation points to round-off and a validated answer.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from tailmorph.dynamics.reference import PinocchioModel
from tailmorph.dynamics.simulate import simulate_from_rest
from tailmorph.model.config import Limits
from tailmorph.trajopt.constraints import ConstraintTable
from tailmorph.trajopt.metrics import activity_series
from tailmorph.trajopt.nlp import build_nlp
from tailmorph.trajopt.problem import Grid, SolverOptions, default_problem
from tailmorph.trajopt.solve import solve
from tailmorph.transcription import hermite_simpson as hs
from tailmorph.transcription.layout import Layout

COARSE = Grid(dt=0.02, duration=0.5)


def _random_trajectory(problem, rng, scale=0.3):
    nq, nu = problem.design.nq, 2 * problem.n_links
    m = 2 * problem.grid.intervals + 1
    return (rng.normal(size=(m, nq)) * scale, rng.normal(size=(m, nq)) * scale,
            rng.normal(size=(m, nq)), rng.normal(size=(m, nu)) * 3.0)


@pytest.mark.parametrize("form", ["separated", "compressed"])
@pytest.mark.parametrize("accelerations", [True, False])
@pytest.mark.parametrize("n_lengths", [0, 3])
def test_layout_round_trip(form, accelerations, n_lengths):
    lay = Layout(nq=9, nu=6, n_intervals=5, dt=0.1, form=form, has_accelerations=accelerations,
                 acceleration_scale=10.0 if accelerations else 1.0, n_lengths=n_lengths)
    rng = np.random.default_rng(1)
    q, v, a, u = (rng.normal(size=(11, k)) for k in (9, 9, 9, 6))
    if form == "compressed":  # midpoint states are the Hermite interpolant of the knots: make them so
        X = np.hstack([q, v])
        F = np.hstack([v, a])
        X[1::2] = lay.midpoint_states(X[0::2].T, F[0::2].T).T
        q, v = X[:, :9], X[:, 9:]
    lengths = rng.uniform(size=n_lengths)
    w = lay.pack(q, v, a, u, lengths)
    assert w.size == lay.size
    back = lay.unpack(w, knot_accelerations=lambda K: a[0::2])
    np.testing.assert_allclose(back["q"], q, atol=1e-12)
    np.testing.assert_allclose(back["v"], v, atol=1e-12)
    np.testing.assert_allclose(back["u"], u, atol=1e-12)
    if accelerations:
        np.testing.assert_allclose(back["a"], a, atol=1e-12)
    else:
        assert back["a"] is None
    if n_lengths:
        np.testing.assert_allclose(back["lengths"], lengths)
    with pytest.raises(ValueError, match="entries"):
        lay.unpack(w[:-1])


def test_hermite_midpoint_is_the_interpolant_at_half_interval():
    rng = np.random.default_rng(2)
    t = np.linspace(0.0, 1.0, 5)
    x, f = rng.normal(size=(5, 3)), rng.normal(size=(5, 3))
    mid = hs.interpolate_state(t, x, f, np.array([0.25, 0.75]))
    np.testing.assert_allclose(mid.T, hs.hermite_midpoint(x[[0, 2]].T, x[[2, 4]].T, f[[0, 2]].T, f[[2, 4]].T, 0.5))


@pytest.mark.parametrize("dynamics", ["implicit", "explicit", "momentum"])
def test_nlp_rows_and_bounds_come_from_the_constraint_table(dynamics):
    problem = default_problem(2, 0, grid=COARSE, solver=SolverOptions.flat(dynamics=dynamics),
                              limits=Limits(total_effort=30.0))
    nlp = build_nlp(problem)
    table = ConstraintTable.for_problem(problem)
    assert nlp.layout.size == nlp.lbx.size
    rng = np.random.default_rng(3)
    q, v, a, u = _random_trajectory(problem, rng)
    lengths = np.asarray(problem.design.lengths)
    w = nlp.pack(q, v, a, u, lengths)
    p = nlp.params(np.zeros((q.shape[0], 3)), lengths, 1.0)
    g = np.asarray(nlp.solver.oracle()(w, p)[1]).ravel()
    assert g.size == nlp.lbg.size
    usage = table.usage(q, v, u, lengths)
    m, nq = q.shape[0], problem.design.nq
    offset = 0 if dynamics == "explicit" else nq * m  # the dynamics rows come first
    effort = g[offset : offset + m]
    np.testing.assert_allclose(effort / problem.limits.total_effort, usage["total_effort"], rtol=1e-10)
    assert np.all(nlp.ubg[offset : offset + m] == problem.limits.total_effort)
    n_coll = table.n_collision
    coll = g[offset + m : offset + m + n_coll * m].reshape(m, n_coll)
    np.testing.assert_allclose(1.0 + coll.max(axis=1) / table.collision_scale, usage["collision"], rtol=1e-10)
    # bounds on w: the table's, in the layout's places
    bound = nlp.layout.unpack(nlp.ubx)
    np.testing.assert_array_equal(bound["q"][1:], np.tile(table.state_bound()[:nq], (m - 1, 1)))
    np.testing.assert_array_equal(bound["u"][1:], np.tile(table.torque_bound(), (m - 1, 1)))
    assert np.all(bound["q"][0] == 0) and np.all(bound["v"][0] == 0)  # rest at t = 0


def test_usage_is_one_at_each_bound_and_within_rejects_any_excess():
    problem = default_problem(1, 0)  # dt = 4 ms: one interval at the torque rate bound stays under the torque bound
    table = ConstraintTable.for_problem(problem)
    lim = problem.limits
    m, nq = 2 * problem.grid.intervals + 1, problem.design.nq
    q, v, u = np.zeros((m, nq)), np.zeros((m, nq)), np.zeros((m, 2))
    lengths = problem.design.lengths
    assert table.within(q, v, u, lengths)
    q[5, 3] = lim.joint_range
    assert table.usage(q, v, u, lengths)["joint_angle"][5] == pytest.approx(1.0)
    assert table.within(q, v, u, lengths)
    for family, change in [("joint_angle", lambda q, v, u: q.__setitem__((5, 3), 1.01 * lim.joint_range)),
                           ("torso_velocity", lambda q, v, u: v.__setitem__((7, 0), 1.01 * lim.torso_velocity)),
                           ("torque", lambda q, v, u: u.__setitem__((9, 1), 1.01 * lim.torque))]:
        qq, vv, uu = np.zeros_like(q), np.zeros_like(v), np.zeros_like(u)
        change(qq, vv, uu)
        assert table.usage(qq, vv, uu, lengths)[family].max() == pytest.approx(1.01), family
        assert not table.within(qq, vv, uu, lengths), family
    # A torque ramp whose rate exceeds R by 1 %: rejected, and the metrics report the same usage.
    uu = np.zeros_like(u)
    t = np.linspace(0.0, problem.grid.duration, m)
    knee = t[2]  # a knot: the ramp stops there, so every interval is exactly linear
    uu[:, 0] = 1.01 * lim.torque_rate * np.minimum(t, knee)
    assert uu[:, 0].max() < lim.torque
    usage = table.usage(q * 0, v * 0, uu, lengths)
    assert np.nanmax(usage["torque_rate"]) == pytest.approx(1.01)
    assert not table.within(q * 0, v * 0, uu, lengths)
    act = activity_series(problem, t, q * 0, v * 0, uu, lengths)
    assert act.loc[act.family == "torque_rate", "usage"].max() == pytest.approx(1.01)


def test_forward_simulation_conserves_angular_momentum():
    problem = default_problem(3, 0)
    t = np.linspace(0.0, 0.5, 51)
    torques = lambda time: 2.0 * np.sin(2 * np.pi * time / 0.5 + np.arange(6))  # noqa: E731
    q, v, _ = simulate_from_rest(problem.design, problem.limits, torques, t)
    pm = PinocchioModel.from_design(problem.design, problem.limits)
    data = pm.create_data()
    h = max(np.linalg.norm(pm.angular_momentum(data, qi, vi)) for qi, vi in zip(q, v))
    body = max(np.linalg.norm(pm.body_angular_momenta(data, qi, vi), axis=1).max() for qi, vi in zip(q, v))
    assert body > 0.1  # the tail really moved
    assert h < 1e-8 * body


@pytest.mark.parametrize("n_links", [1, 2])
def test_momentum_form_reaches_the_implicit_optimum(n_links):
    """Same mechanics, a different discretisation of the torso's rows: optima agree to O(h⁴)."""
    ref = solve(default_problem(n_links, 1, starts=("zero",), solver=SolverOptions.flat(dynamics="implicit")))
    sol = solve(default_problem(n_links, 1, starts=("zero",), solver=SolverOptions.flat(dynamics="momentum")))
    assert ref.success and sol.success, (ref.status, sol.status)
    assert sol.cost == pytest.approx(ref.cost, rel=1e-4)
    np.testing.assert_allclose(sol.q, ref.q, atol=1e-3)
    val = sol.validation
    assert val.max_angular_momentum <= 1e-9 * val.body_angular_momentum  # h = 0 at every point, to round-off
    assert val.max_local_angle_error <= 1e-3
    assert val.max_angular_momentum < ref.validation.max_angular_momentum


def test_momentum_form_needs_the_separated_transcription():
    with pytest.raises(ValueError, match="separated"):
        SolverOptions.flat(dynamics="momentum", transcription="compressed")
    with pytest.raises(ValueError, match="momentum"):
        SolverOptions.flat(dynamics="lagrangian")
