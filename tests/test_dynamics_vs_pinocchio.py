"""Symbolic CasADi dynamics (tailmorph.dynamics.symbolic) against Pinocchio.

Pinocchio is the independent reference: it is built here directly from the
design's URDF with ``pin.buildModelFromXML`` (gravity set to zero, docs/model.md
§2) and called through its own numeric algorithms (rnea, crba, aba,
forwardKinematics + getFrameVelocity, per-body spatial momenta), not through
``tailmorph.dynamics.reference``; that wrapper is checked separately below.

Tolerance: every comparison is ``max|symbolic − pinocchio| ≤ 1e-9 ·
max(1, max|pinocchio|)`` per random state (absolute for O(1) values,
relative for large ones). The max error of each (function, n, kind) is one
memoised computation (:func:`_errors`) shared by the per-function tests and
:func:`test_error_summary`, which prints the table (run with ``-s``), records it
with ``record_property`` and computes whatever no other test has: it does not
depend on which tests ran before it.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import pinocchio as pin
import pytest

from tailmorph.dynamics import (
    angular_momentum,
    forward_dynamics,
    inverse_dynamics,
    mass_matrix,
    tip_kinematics,
)
from tailmorph.dynamics.reference import PinocchioModel
from tailmorph.model import BodyPlan, TailDesign
from tailmorph.model.urdf import design_to_urdf

N_STATES = 50
ATOL = 1e-9
N_LINKS = (1, 2, 3, 4, 5, 6)
FUNCTIONS = ("rnea", "mass_matrix", "aba", "tip_position", "tip_velocity", "angular_momentum")

# A non-default body plan (different masses, boxes, tail length and an
# off-axis attachment) so that no default constant can hide in the code.
CUSTOM_BODY = BodyPlan(
    torso_mass=4.0,
    torso_box=(0.25, 0.8, 0.35),
    tail_mass=2.0,
    tail_box=(0.08, 1.2, 0.12),
    tail_attachment=(0.02, -0.4, 0.05),
)

def _design(n: int, kind: str) -> TailDesign:
    rng = np.random.default_rng(1000 + n)
    if kind == "uniform":
        return TailDesign.uniform(n)
    if kind == "nonuniform":
        # Random proportions in [0.2, 1): ratios up to 5 between links. For n = 1
        # the only admissible length is the full tail, so this equals uniform.
        return TailDesign.from_proportions(rng.uniform(0.2, 1.0, n))
    if kind == "custom_body":
        return TailDesign.from_proportions(rng.uniform(0.2, 1.0, n), body=CUSTOM_BODY)
    raise ValueError(kind)


def _states(nq: int, nu: int, seed: int):
    """N_STATES random (q, v, a, u).

    Torso pitch (q[1]) is sampled within ±80°: the torso's yaw–pitch–roll
    joints are singular at pitch = ±90° (yaw and roll axes align, M becomes
    singular), so ABA is ill-conditioned there. Away from it cond(M) stays
    moderate and the fixed 1e-9 scaled tolerance holds; we do not scale the
    tolerance by cond(M). Tail angles go beyond the ±60° range of motion
    (±90°) since the dynamics must be right everywhere.
    """
    rng = np.random.default_rng(seed)
    q = np.empty((N_STATES, nq))
    q[:, 0] = rng.uniform(-np.pi, np.pi, N_STATES)
    q[:, 1] = rng.uniform(-np.radians(80), np.radians(80), N_STATES)
    q[:, 2] = rng.uniform(-np.pi, np.pi, N_STATES)
    q[:, 3:] = rng.uniform(-np.pi / 2, np.pi / 2, (N_STATES, nq - 3))
    v = rng.uniform(-2 * np.pi, 2 * np.pi, (N_STATES, nq))
    a = rng.uniform(-50.0, 50.0, (N_STATES, nq))
    u = rng.uniform(-5.0, 5.0, (N_STATES, nu))
    return q, v, a, u


class Case:
    """Design, Pinocchio model/data, symbolic functions and random states for one (n, kind)."""

    def __init__(self, n: int, kind: str):
        self.n, self.kind = n, kind
        self.design = _design(n, kind)
        self.lengths = np.asarray(self.design.lengths)
        self.model = pin.buildModelFromXML(design_to_urdf(self.design))
        self.model.gravity.setZero()
        self.data = self.model.createData()
        body = self.design.body
        self.rnea = inverse_dynamics(n, body)
        self.crba = mass_matrix(n, body)
        self.aba = forward_dynamics(n, body)
        self.tip = tip_kinematics(n, body)
        self.momentum = angular_momentum(n, body)
        self.q, self.v, self.a, self.u = _states(self.model.nq, 2 * n, seed=10 * n + len(kind))


# Plus per-vertebra chain lengths (predict --per-vertebra): the O(n) ABA must hold there too.
CASES = [(n, kind) for n in N_LINKS for kind in ("uniform", "nonuniform")] + [(3, "custom_body"), (6, "custom_body"), (20, "nonuniform"), (30, "uniform")]


@lru_cache(maxsize=None)
def _case(n: int, kind: str) -> Case:
    return Case(n, kind)


@pytest.fixture(scope="module", params=CASES, ids=[f"n{n}-{k}" for n, k in CASES])
def case(request) -> Case:
    return _case(*request.param)


def _rnea_pairs(case: Case):
    return [(np.asarray(case.rnea(q, v, a, case.lengths)).ravel(), pin.rnea(case.model, case.data, q, v, a))
            for q, v, a in zip(case.q, case.v, case.a)]


def _mass_matrix_pairs(case: Case):
    pairs = []
    for q in case.q:
        M = pin.crba(case.model, case.data, q)
        M = np.triu(M) + np.triu(M, 1).T  # crba fills the upper triangle only
        sym = np.asarray(case.crba(q, case.lengths))
        assert np.allclose(sym, sym.T, atol=1e-12, rtol=0)
        pairs.append((sym, M))
    return pairs


def _aba_pairs(case: Case):
    return [(np.asarray(case.aba(q, v, u, case.lengths)).ravel(),
             pin.aba(case.model, case.data, q, v, np.concatenate([np.zeros(3), u])))
            for q, v, u in zip(case.q, case.v, case.u)]


def _tip_pairs(case: Case, which: int):
    """(symbolic, Pinocchio) tip position (``which = 0``) or velocity (``which = 1``) per state."""
    fid = case.model.getFrameId("tail_tip")
    pairs = []
    for q, v in zip(case.q, case.v):
        pin.forwardKinematics(case.model, case.data, q, v)
        pin.updateFramePlacements(case.model, case.data)
        ref = (case.data.oMf[fid].translation.copy(),
               pin.getFrameVelocity(case.model, case.data, fid, pin.LOCAL_WORLD_ALIGNED).linear.copy())[which]
        pairs.append((np.asarray(case.tip(q, v, case.lengths)[which]).ravel(), ref))
    return pairs


def _momentum_pairs(case: Case):
    return [(np.asarray(case.momentum(q, v, case.lengths)).ravel(), _pin_momentum_about_origin(case.model, case.data, q, v))
            for q, v in zip(case.q, case.v)]


#: function name -> (case -> [(symbolic, Pinocchio)] per random state).
PAIRS = {
    "rnea": _rnea_pairs,
    "mass_matrix": _mass_matrix_pairs,
    "aba": _aba_pairs,
    "tip_position": lambda case: _tip_pairs(case, 0),
    "tip_velocity": lambda case: _tip_pairs(case, 1),
    "angular_momentum": _momentum_pairs,
}


@lru_cache(maxsize=None)
def _errors(name: str, n: int, kind: str) -> tuple[float, float]:
    """(max absolute, max scaled) error of ``name`` over the random states of (n, kind); computed once."""
    abs_err, scaled_err = 0.0, 0.0
    for sym, ref in PAIRS[name](_case(n, kind)):
        sym, ref = np.asarray(sym, dtype=float), np.asarray(ref, dtype=float)
        assert sym.shape == ref.shape, (name, sym.shape, ref.shape)
        assert np.all(np.isfinite(sym)), name
        e = float(np.max(np.abs(sym - ref)))
        abs_err = max(abs_err, e)
        scaled_err = max(scaled_err, e / max(1.0, float(np.max(np.abs(ref)))))
    return abs_err, scaled_err


def _compare(name: str, case: Case) -> None:
    """Assert max|sym − ref| ≤ ATOL · max(1, max|ref|) over the random states of ``case``."""
    abs_err, scaled_err = _errors(name, case.n, case.kind)
    assert scaled_err <= ATOL, f"{name} n={case.n} {case.kind}: max scaled error {scaled_err:.3e} (abs {abs_err:.3e})"


def test_joint_order_matches_pinocchio(case):
    # The symbolic functions assume the URDF/Pinocchio order; all checks below rely on it.
    assert case.model.nq == case.model.nv == 3 + 2 * case.n
    assert case.rnea.size1_in(0) == case.model.nq
    assert case.aba.size1_in(2) == 2 * case.n
    assert case.rnea.name() == "rnea" and case.aba.name() == "aba"
    assert case.rnea.name_in() == ["q", "v", "a", "lengths"]
    assert case.aba.name_in() == ["q", "v", "u", "lengths"]


def test_rnea(case):
    _compare("rnea", case)


def test_mass_matrix(case):
    _compare("mass_matrix", case)


def test_aba(case):
    _compare("aba", case)


def test_aba_inverts_rnea_torso_unactuated(case):
    # Consistency within the symbolic model: rnea(aba(u)) = [0, 0, 0, u].
    for q, v, u in zip(case.q[:10], case.v[:10], case.u[:10]):
        acc = np.asarray(case.aba(q, v, u, case.lengths)).ravel()
        tau = np.asarray(case.rnea(q, v, acc, case.lengths)).ravel()
        np.testing.assert_allclose(tau, np.concatenate([np.zeros(3), u]), rtol=0, atol=1e-9)


def test_tip_kinematics(case):
    assert case.model.getFrameId("tail_tip") < case.model.nframes
    _compare("tip_position", case)
    _compare("tip_velocity", case)


def test_tip_at_rest_is_straight_behind_torso(case):
    # Hand computation: at q = 0 the tail lies along −Y from the attachment, tip at attachment − (0, Γ, 0).
    nq = case.model.nq
    pos, vel = case.tip(np.zeros(nq), np.zeros(nq), case.lengths)
    expected = case.design.body.attachment - np.array([0.0, case.design.body.tail_length, 0.0])
    np.testing.assert_allclose(np.asarray(pos).ravel(), expected, atol=1e-12)
    np.testing.assert_allclose(np.asarray(vel).ravel(), 0.0, atol=1e-15)


def _pin_momentum_about_origin(model, data, q, v) -> np.ndarray:
    """Σ over bodies of the world-frame spatial momentum's angular part about the world origin (the pivot)."""
    pin.forwardKinematics(model, data, q, v)
    h = np.zeros(3)
    for j in range(1, model.njoints):
        local = model.inertias[j] * data.v[j]  # body momentum in the joint frame
        h += data.oMi[j].act(local).angular
    return h


def test_angular_momentum(case):
    for q, v in zip(case.q, case.v):
        ref = _pin_momentum_about_origin(case.model, case.data, q, v)
        # Second route through Pinocchio: centroidal momentum moved from the CoM to the pivot.
        pin.computeCentroidalMomentum(case.model, case.data, q, v)
        alt = case.data.hg.angular + np.cross(case.data.com[0], case.data.hg.linear)
        np.testing.assert_allclose(alt, ref, rtol=0, atol=1e-10 * max(1.0, np.max(np.abs(ref))))
    _compare("angular_momentum", case)


def test_momentum_is_mass_matrix_torso_rows_at_zero_torso_angles(case):
    # With all torso angles zero the torso joint axes are world Z, X, Y, so the world
    # angular momentum (x, y, z) is (M v)[torso_pitch, torso_roll, torso_yaw].
    q = case.q[0].copy()
    q[:3] = 0.0
    v = case.v[0]
    Mv = np.asarray(case.crba(q, case.lengths)) @ v
    h = np.asarray(case.momentum(q, v, case.lengths)).ravel()
    np.testing.assert_allclose(h, [Mv[1], Mv[2], Mv[0]], rtol=0, atol=1e-9 * max(1.0, np.max(np.abs(h))))


def test_reference_wrapper_matches_pinocchio(case):
    # tailmorph.dynamics.reference.PinocchioModel is what re-simulation uses; it must equal the direct calls.
    pm = PinocchioModel.from_design(case.design)
    assert np.allclose(pm.model.gravity.linear, 0.0)
    data = pm.create_data()
    fid = case.model.getFrameId("tail_tip")
    for q, v, a, u in zip(case.q[:5], case.v[:5], case.a[:5], case.u[:5]):
        np.testing.assert_allclose(pm.rnea(data, q, v, a), pin.rnea(case.model, case.data, q, v, a), atol=1e-12)
        tau = np.concatenate([np.zeros(3), u])
        np.testing.assert_allclose(pm.aba(data, q, v, u), pin.aba(case.model, case.data, q, v, tau), atol=1e-12)
        M = pin.crba(case.model, case.data, q)
        np.testing.assert_allclose(pm.mass_matrix(data, q), np.triu(M) + np.triu(M, 1).T, atol=1e-12)
        pos, vel = pm.tip(data, q, v)
        pin.forwardKinematics(case.model, case.data, q, v)
        pin.updateFramePlacements(case.model, case.data)
        np.testing.assert_allclose(pos, case.data.oMf[fid].translation, atol=1e-12)
        ref_vel = pin.getFrameVelocity(case.model, case.data, fid, pin.LOCAL_WORLD_ALIGNED).linear
        np.testing.assert_allclose(vel, ref_vel, atol=1e-12)
        ref_h = _pin_momentum_about_origin(case.model, case.data, q, v)
        np.testing.assert_allclose(pm.angular_momentum(data, q, v), ref_h, atol=1e-10 * max(1, np.max(np.abs(ref_h))))


def test_symbolic_lengths_input_changes_the_model():
    # One function serves every design with n links: evaluating the n = 3 function at
    # non-uniform lengths must equal Pinocchio on that design's URDF, not on the uniform one.
    design = TailDesign(lengths=(0.3, 0.9, 0.3))
    model = pin.buildModelFromXML(design_to_urdf(design))
    model.gravity.setZero()
    data = model.createData()
    q, v, a, _ = _states(model.nq, 6, seed=7)
    f = inverse_dynamics(3)
    uniform = np.full(3, 0.5)
    for qi, vi, ai in zip(q[:5], v[:5], a[:5]):
        ref = pin.rnea(model, data, qi, vi, ai)
        np.testing.assert_allclose(np.asarray(f(qi, vi, ai, design.lengths)).ravel(), ref, atol=1e-9 * max(1, np.abs(ref).max()))
        assert np.max(np.abs(np.asarray(f(qi, vi, ai, uniform)).ravel() - ref)) > 1e-3


def test_error_summary(record_property):
    """The max-error table (``pytest -s``) of every function, n and kind; runs alone or in any order."""
    kinds = ("uniform", "nonuniform")
    errors = {(fn, n, kind): _errors(fn, n, kind) for fn in FUNCTIONS for n in N_LINKS for kind in kinds}
    lines = ["", "max |symbolic - pinocchio| over random states (scaled error = abs / max(1, |ref|))"]
    header = f"{'function':<18}{'kind':<13}" + "".join(f"{'n=' + str(n):>11}" for n in N_LINKS)
    for label, idx in (("absolute", 0), ("scaled", 1)):
        lines += ["", f"[{label}]", header]
        for fn in FUNCTIONS:
            for kind in kinds:
                lines.append(f"{fn:<18}{kind:<13}" + "".join(f"{errors[(fn, n, kind)][idx]:>11.2e}" for n in N_LINKS))
    print("\n".join(lines))
    record_property("max_errors", {f"{f}/n{n}/{k}": v for (f, n, k), v in errors.items()})
    assert max(v[1] for v in errors.values()) <= ATOL
