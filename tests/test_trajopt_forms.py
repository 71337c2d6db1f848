"""The transcription variants are the same NLP: implicit vs explicit dynamics, separated vs compressed.

Each variant removes variables by substitution (explicit: the accelerations,
via the articulated-body algorithm; compressed: the midpoint states, via the
Hermite interpolant), so from the same start IPOPT must reach the same optimum.
Coarse grid (dt = 0.02 s) and n = 2 keep it fast; accuracy is not the point here.
"""

from __future__ import annotations

import numpy as np
import pytest

from tailmorph.model.config import TailDesign
from tailmorph.trajopt.nlp import build_nlp
from tailmorph.trajopt.problem import Grid, Problem, SolverOptions, default_problem
from tailmorph.trajopt.solve import solve

COARSE = Grid(dt=0.02, duration=0.5)


def _problem(variable: bool, torque_regularisation: float = 0.0, **solver) -> Problem:
    return default_problem(2, 1, variable_lengths=variable, grid=COARSE, starts=("zero",), torque_regularisation=torque_regularisation,
                           solver=SolverOptions.flat(validation_tol=1.0, momentum_tol=1.0, **{"dynamics": "implicit", **solver}))


@pytest.fixture(scope="module", params=[False, True], ids=["uniform", "variable"])
def reference(request):
    return request.param, solve(_problem(request.param), validate_solution=False)


@pytest.mark.parametrize(
    "form",
    [{"dynamics": "explicit"}, {"dynamics": "explicit", "transcription": "compressed"}, {"transcription": "compressed"},
     {"acceleration_scale": 100.0}, {"acceleration_scale": 100.0, "transcription": "compressed"}],
    ids=["explicit", "explicit-compressed", "compressed", "scaled-a", "scaled-a-compressed"],
)
def test_variant_reaches_the_same_optimum(reference, form):
    variable, ref = reference
    assert ref.success
    sol = solve(_problem(variable, **form), validate_solution=False)
    assert sol.success, sol.status
    assert sol.cost == pytest.approx(ref.cost, rel=1e-5)
    # Same trajectory: accelerations of the explicit form are evaluated, not optimised.
    for name in ("q", "v", "a", "u"):
        scale = max(1.0, float(np.abs(getattr(ref, name)).max()))
        np.testing.assert_allclose(getattr(sol, name), getattr(ref, name), atol=2e-3 * scale, err_msg=name)
    np.testing.assert_allclose(sol.lengths, ref.lengths, atol=1e-4)


@pytest.mark.parametrize("form", ["separated", "compressed"])
@pytest.mark.parametrize("variable", [False, True])
def test_explicit_pack_unpack_round_trip(form, variable):
    p = Problem(design=TailDesign.uniform(2), target=default_problem(2, 0).target, grid=COARSE, variable_lengths=variable,
                solver=SolverOptions.flat(dynamics="explicit", transcription=form))
    nlp = build_nlp(p)
    rng = np.random.default_rng(0)
    n_pts, nq, nu = nlp.n_points, nlp.nq, nlp.nu
    q, v, u = rng.normal(size=(n_pts, nq)) * 0.1, rng.normal(size=(n_pts, nq)) * 0.1, rng.normal(size=(n_pts, nu))
    lengths = np.array([0.6, 0.9])
    w = nlp.pack(q, v, None, u, lengths)
    assert w.size == nlp.lbx.size
    back = nlp.unpack(w, lengths)
    knots = slice(0, None, 2) if form == "compressed" else slice(None)
    np.testing.assert_array_equal(back["q"][knots], q[knots])
    np.testing.assert_array_equal(back["u"], u)
    # The accelerations are the articulated-body algorithm's for the unpacked states.
    a_ref = np.asarray(nlp.accelerations(np.concatenate([back["q"][3], back["v"][3], u[3]]), lengths)).ravel()
    np.testing.assert_allclose(back["a"][3], a_ref, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("form", ["separated", "compressed"])
def test_scaled_accelerations_pack_unpack_round_trip(form):
    """With acceleration_scale S the NLP holds a / S; pack and unpack convert both ways."""
    p = Problem(design=TailDesign.uniform(2), target=default_problem(2, 0).target, grid=COARSE,
                solver=SolverOptions.flat(acceleration_scale=50.0, transcription=form, dynamics="implicit"))
    nlp = build_nlp(p)
    rng = np.random.default_rng(1)
    n_pts, nq, nu = nlp.n_points, nlp.nq, nlp.nu
    q, v, a, u = (rng.normal(size=(n_pts, k)) for k in (nq, nq, nq, nu))
    w = nlp.pack(q, v, a * 100.0, u, None)
    unscaled = build_nlp(Problem(design=TailDesign.uniform(2), target=p.target, grid=COARSE, solver=SolverOptions.flat(transcription=form, dynamics="implicit")))
    w_unscaled = unscaled.pack(q, v, a * 100.0, u, None)
    back = nlp.unpack(w)
    np.testing.assert_allclose(back["a"][0::2], a[0::2] * 100.0, rtol=1e-12)
    np.testing.assert_allclose(back["a"][1::2], a[1::2] * 100.0, rtol=1e-12)
    # The stored accelerations are 1/50 of the physical ones; nothing else changes.
    a_rows = np.zeros(nlp.nz, bool)
    a_rows[2 * nq : 3 * nq] = True
    if form == "compressed":  # blocks [knot q, v, a, u | midpoint a, u] per interval, then the last knot
        block = np.concatenate([a_rows, np.r_[np.ones(nq, bool), np.zeros(nu, bool)]])
        is_a = np.concatenate([np.tile(block, (n_pts - 1) // 2), a_rows])
    else:
        is_a = np.tile(a_rows, n_pts)
    np.testing.assert_allclose(w[is_a], w_unscaled[is_a] / 50.0, rtol=1e-12)
    np.testing.assert_array_equal(w[~is_a], w_unscaled[~is_a])
    np.testing.assert_allclose(back["q"], unscaled.unpack(w_unscaled)["q"], rtol=1e-12)


def test_scaled_accelerations_reach_the_momentum_optimum():
    """The default (momentum) form has acceleration variables too; scaling them changes no optimum."""
    ref = solve(_problem(False, dynamics="momentum"), validate_solution=False)
    sol = solve(_problem(False, dynamics="momentum", acceleration_scale=100.0), validate_solution=False)
    assert ref.success and sol.success, (ref.status, sol.status)
    assert sol.cost == pytest.approx(ref.cost, rel=1e-5)
    np.testing.assert_allclose(sol.q, ref.q, atol=2e-3 * max(1.0, float(np.abs(ref.q).max())))


def test_acceleration_scale_must_be_positive_and_not_explicit():
    with pytest.raises(ValueError, match="acceleration_scale"):
        SolverOptions.flat(acceleration_scale=0.0)
    with pytest.raises(ValueError, match="implicit and momentum dynamics only"):
        SolverOptions.flat(acceleration_scale=10.0, dynamics="explicit")


def test_explicit_unpack_of_a_fixed_design_needs_lengths():
    nlp = build_nlp(Problem(design=TailDesign.uniform(1), target=default_problem(1, 0).target, grid=COARSE,
                            solver=SolverOptions.flat(dynamics="explicit")))
    with pytest.raises(ValueError, match="lengths"):
        nlp.unpack(np.zeros(nlp.lbx.size))


def test_unknown_dynamics_is_rejected():
    with pytest.raises(ValueError, match="solver.dynamics"):
        SolverOptions.flat(dynamics="semi")


def test_torque_regularisation_reports_the_tracking_error():
    """With ε·∫uᵀu added to the objective, ``cost`` is still the tracking error of the solution found.

    The regularised optimum tracks no better than the unregularised one, and by
    optimality of each for its own objective: J(u_ε) − J(u_0) ≤ ε·(∫u_0ᵀu_0 − ∫u_εᵀu_ε).
    """
    from tailmorph.transcription import hermite_simpson as hs

    plain = solve(_problem(False), validate_solution=False)
    eps = 1e-4
    reg = solve(_problem(False, torque_regularisation=eps), validate_solution=False)
    assert plain.success and reg.success
    weights = hs.quadrature_weights((plain.u.shape[0] - 1) // 2, COARSE.dt)
    effort_plain = float(weights @ (plain.u ** 2).sum(axis=1))
    effort_reg = float(weights @ (reg.u ** 2).sum(axis=1))
    assert reg.cost >= plain.cost * (1 - 1e-6)
    assert reg.cost - plain.cost <= eps * (effort_plain - effort_reg) + 1e-7
    assert reg.cost > plain.cost * (1 + 1e-6)  # the regulariser did change the solution
    # The reported cost is the tracking integral of the returned trajectory.
    angles = reg.q[:, [2, 1, 0]]  # q holds (yaw, pitch, roll); the target is (roll, pitch, yaw)
    assert float(weights @ ((angles - reg.target) ** 2).sum(axis=1)) == pytest.approx(reg.cost, rel=1e-8)


def test_torque_regularisation_must_be_non_negative():
    with pytest.raises(ValueError, match="torque_regularisation"):
        _problem(False, torque_regularisation=-1.0)


def test_torque_regularisation_is_not_a_solver_option():
    """It changes the problem (Problem.torque_regularisation); a flat solver table that still holds a nonzero one is refused, not dropped."""
    with pytest.raises(ValueError, match="unknown solver option.*torque_regularisation.*Problem"):
        SolverOptions.flat(torque_regularisation=1e-4)
    with pytest.raises(ValueError, match="belongs to the problem"):
        SolverOptions.from_dict({"tol": 1e-6, "torque_regularisation": 1e-4})
    assert SolverOptions.from_dict({"tol": 1e-6, "torque_regularisation": 0.0}) == SolverOptions()  # an old store's default
