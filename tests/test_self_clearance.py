"""Tail self-clearance (tailmorph.dynamics.self_clearance) on real Pinocchio kinematics."""

import numpy as np
import pytest

from tailmorph.dynamics.reference import PinocchioModel
from tailmorph.dynamics.self_clearance import self_clearance
from tailmorph.dynamics.collision import CollisionGeometry
from tailmorph.model.config import TailDesign


def test_tail_points_are_the_joints_and_the_tip_of_a_straight_tail():
    pm = PinocchioModel.from_design(TailDesign.uniform(4))
    p = pm.tail_points(pm.create_data(), np.zeros(3 + 8))
    steps = np.linalg.norm(np.diff(p, axis=0), axis=1)
    assert np.allclose(steps, 1.5 / 4) and np.isclose(np.linalg.norm(p[-1] - p[0]), 1.5)


def test_a_straight_tail_is_clear_and_a_curled_one_touches_itself():
    design = TailDesign.uniform(24)
    pm = PinocchioModel.from_design(design)
    r = CollisionGeometry().tail_sphere_radius(design.body)
    straight = self_clearance(pm, np.zeros((1, 3 + 48)))
    assert straight >= 2 * r - 1e-12
    # every joint bent 30° in pitch: 24 × 30° = 720°, two full turns of a 1.5 m tail (radius ≈ 0.12 m)
    q = np.zeros(3 + 48)
    q[3::2] = np.radians(30.0)
    assert self_clearance(pm, q[None, :]) < 0
    # a gentle bend (total 90°) stays clear
    q[3::2] = np.radians(90.0 / 24)
    assert self_clearance(pm, q[None, :]) > 0


def test_short_tails_have_no_far_pairs_to_compare():
    pm = PinocchioModel.from_design(TailDesign.uniform(1, ))
    assert self_clearance(pm, np.zeros((1, 5))) == pytest.approx(1.5 - 2 * CollisionGeometry().tail_sphere_radius(pm.design.body))


def test_a_tail_through_itself_fails_validation_and_an_unmeasured_one_is_unchanged():
    from tailmorph.trajopt.options import AcceptanceOptions
    from tailmorph.trajopt.validation import Validation

    ok = dict(max_state_error=0.0, max_angle_error=0.0, max_angular_momentum=0.0, max_angular_momentum_simulated=0.0,
              max_local_angle_error=1e-5, body_angular_momentum=1.0)
    acc = AcceptanceOptions()
    assert Validation(**ok).passes(acc)  # the study's chains: not computed (NaN), criterion unchanged
    assert Validation(**ok, min_self_clearance=0.02).passes(acc)
    assert not Validation(**ok, min_self_clearance=-0.01).passes(acc)
    assert Validation.from_dict(Validation(**ok, min_self_clearance=-0.01).to_dict()).min_self_clearance == -0.01
