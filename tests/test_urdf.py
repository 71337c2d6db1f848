"""URDF export (tailmorph.model.urdf): Pinocchio and yourdfpy read the same model.

Expected values come from docs/model.md §2 (Table 1 defaults: 5 kg torso,
1.5 kg tail, total 6.5 kg) and the uniform-box formula of
``tailmorph.model.config.box_inertia``; the torso moments are also checked
against a hand computation.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest
import yourdfpy

from tailmorph.model import (
    BodyPlan,
    Limits,
    TailDesign,
    TORSO_JOINTS,
    box_inertia,
    design_to_urdf,
    joint_names,
    tail_joint_names,
)

DESIGNS = [TailDesign.uniform(n) for n in range(1, 7)] + [
    TailDesign(lengths=(0.2, 0.5, 0.8)),
    TailDesign.from_proportions([1.0, 3.0, 2.0, 0.5, 1.5]),
]
IDS = [f"n{d.n_links}-{'uniform' if d.is_uniform else 'nonuniform'}" for d in DESIGNS]


def _pin_model(design: TailDesign) -> pin.Model:
    return pin.buildModelFromXML(design_to_urdf(design))


def _yourdfpy(design: TailDesign, tmp_path) -> yourdfpy.URDF:
    path = tmp_path / "tail.urdf"
    path.write_text(design_to_urdf(design))
    return yourdfpy.URDF.load(str(path), build_scene_graph=False, load_meshes=False)


def test_joint_name_helpers_document_the_order():
    assert TORSO_JOINTS == ("torso_yaw", "torso_pitch", "torso_roll")
    assert tail_joint_names(2) == ["tail_1_pitch", "tail_1_yaw", "tail_2_pitch", "tail_2_yaw"]
    assert joint_names(1) == ["torso_yaw", "torso_pitch", "torso_roll", "tail_1_pitch", "tail_1_yaw"]
    assert len(joint_names(6)) == 3 + 12


@pytest.mark.parametrize("design", DESIGNS, ids=IDS)
def test_pinocchio_structure(design):
    n = design.n_links
    model = _pin_model(design)
    assert model.nq == model.nv == 3 + 2 * n
    assert list(model.names)[1:] == joint_names(n)
    # Axes: torso yaw Z, pitch X, roll Y; every tail link pitch X then yaw Z (docs/model.md §2).
    axes = [model.joints[j].shortname() for j in range(1, model.njoints)]
    assert axes == ["JointModelRZ", "JointModelRX", "JointModelRY"] + ["JointModelRX", "JointModelRZ"] * n
    # A chain: each joint's parent is the previous one.
    assert list(model.parents)[1:] == list(range(model.njoints - 1))
    assert math.isclose(pin.computeTotalMass(model), 6.5, rel_tol=0, abs_tol=1e-12)


@pytest.mark.parametrize("design", DESIGNS, ids=IDS)
def test_pinocchio_inertias_equal_box_formula(design):
    model = _pin_model(design)
    body = design.body
    torso = model.inertias[model.getJointId("torso_roll")]
    assert torso.mass == pytest.approx(5.0, abs=1e-12)
    np.testing.assert_allclose(torso.lever, 0.0, atol=1e-15)
    np.testing.assert_allclose(torso.inertia, np.diag(box_inertia(5.0, body.torso_box)), atol=1e-14)
    for name in ("torso_yaw", "torso_pitch"):
        assert model.inertias[model.getJointId(name)].mass == 0.0
    masses = []
    for i, length in enumerate(design.lengths, start=1):
        assert model.inertias[model.getJointId(f"tail_{i}_pitch")].mass == 0.0  # massless intermediate frame
        link = model.inertias[model.getJointId(f"tail_{i}_yaw")]
        m = length * 1.5 / 1.5  # uniform density: 1.5 kg over 1.5 m
        assert link.mass == pytest.approx(m, rel=1e-14)
        np.testing.assert_allclose(link.lever, [0.0, -length / 2, 0.0], atol=1e-15)
        np.testing.assert_allclose(link.inertia, np.diag(box_inertia(m, (0.1, length, 0.1))), rtol=1e-13, atol=1e-16)
        masses.append(link.mass)
    assert sum(masses) == pytest.approx(1.5, abs=1e-12)


def test_torso_box_inertia_hand_computed():
    # Ixx = m (Y² + Z²)/12 = 5 (1 + 0.09)/12; Iyy = 5 (0.09 + 0.09)/12; Izz = 5 (0.09 + 1)/12.
    np.testing.assert_allclose(box_inertia(5.0, (0.3, 1.0, 0.3)), [5.45 / 12, 0.9 / 12, 5.45 / 12], rtol=1e-15)


@pytest.mark.parametrize("design", DESIGNS, ids=IDS)
def test_pinocchio_placements_and_limits(design):
    n = design.n_links
    model = _pin_model(design)
    placements = model.jointPlacements
    for name in TORSO_JOINTS:
        np.testing.assert_allclose(placements[model.getJointId(name)].translation, 0.0, atol=0)
    np.testing.assert_allclose(placements[model.getJointId("tail_1_pitch")].translation, [0, -0.5, 0], atol=1e-15)
    for i in range(2, n + 1):
        expected = [0.0, -design.lengths[i - 2], 0.0]
        np.testing.assert_allclose(placements[model.getJointId(f"tail_{i}_pitch")].translation, expected, atol=1e-15)
    for i in range(1, n + 1):
        np.testing.assert_allclose(placements[model.getJointId(f"tail_{i}_yaw")].translation, 0.0, atol=0)
    tip = model.frames[model.getFrameId("tail_tip")]
    np.testing.assert_allclose(tip.placement.translation, [0.0, -design.lengths[-1], 0.0], atol=1e-15)
    for R in [p.rotation for p in placements]:
        np.testing.assert_allclose(R, np.eye(3), atol=0)
    # Only tail joints are actuated and limited to the range of motion (±60°, ±360°/s, ±5 N·m).
    np.testing.assert_allclose(model.effortLimit, [0.0] * 3 + [5.0] * (2 * n))
    np.testing.assert_allclose(model.upperPositionLimit[3:], math.radians(60))
    np.testing.assert_allclose(model.lowerPositionLimit[3:], -math.radians(60))
    np.testing.assert_allclose(model.velocityLimit[3:], math.radians(360))
    np.testing.assert_allclose(model.upperPositionLimit[:3], math.pi)


def test_custom_limits_are_written():
    text = design_to_urdf(TailDesign.uniform(2), limits=Limits(joint_range=0.5, torque=3.0, joint_velocity=4.0))
    model = pin.buildModelFromXML(text)
    np.testing.assert_allclose(model.upperPositionLimit[3:], 0.5)
    np.testing.assert_allclose(model.effortLimit[3:], 3.0)
    np.testing.assert_allclose(model.velocityLimit[3:], 4.0)


def test_custom_body_plan_masses_and_attachment():
    body = BodyPlan(torso_mass=3.0, tail_mass=0.9, tail_box=(0.05, 0.9, 0.07), tail_attachment=(0.01, -0.45, 0.02))
    design = TailDesign(lengths=(0.2, 0.3, 0.4), body=body)
    model = pin.buildModelFromXML(design_to_urdf(design))
    assert pin.computeTotalMass(model) == pytest.approx(3.9, abs=1e-12)
    np.testing.assert_allclose(model.jointPlacements[model.getJointId("tail_1_pitch")].translation, [0.01, -0.45, 0.02])
    link2 = model.inertias[model.getJointId("tail_2_yaw")]
    assert link2.mass == pytest.approx(0.9 * 0.3 / 0.9)
    np.testing.assert_allclose(link2.inertia, np.diag(box_inertia(0.3, (0.05, 0.3, 0.07))), rtol=1e-13)


@pytest.mark.parametrize("design", DESIGNS, ids=IDS)
def test_yourdfpy_reads_same_model(design, tmp_path):
    n = design.n_links
    robot = _yourdfpy(design, tmp_path)
    joints = robot.robot.joints
    assert len(joints) == 3 + 2 * n + 1  # revolute joints plus the fixed tip joint
    assert [j.name for j in joints if j.type == "revolute"] == joint_names(n)
    assert robot.actuated_joint_names == joint_names(n)
    assert [j.type for j in joints if j.name == "tail_tip_joint"] == ["fixed"]
    links = {link.name: link for link in robot.robot.links}
    total = sum(link.inertial.mass for link in links.values() if link.inertial is not None)
    assert total == pytest.approx(6.5, abs=1e-12)
    np.testing.assert_allclose(links["torso"].inertial.inertia, np.diag(box_inertia(5.0, (0.3, 1.0, 0.3))), atol=1e-14)
    model = _pin_model(design)
    for i, length in enumerate(design.lengths, start=1):
        inertial = links[f"tail_{i}"].inertial
        pin_link = model.inertias[model.getJointId(f"tail_{i}_yaw")]
        assert inertial.mass == pytest.approx(pin_link.mass, rel=1e-15)
        np.testing.assert_allclose(inertial.inertia, pin_link.inertia, rtol=1e-14, atol=1e-16)
        np.testing.assert_allclose(inertial.origin[:3, 3], pin_link.lever, atol=1e-15)
    axes = {j.name: tuple(j.axis) for j in joints if j.type == "revolute"}
    assert axes["torso_yaw"] == (0, 0, 1) and axes["torso_pitch"] == (1, 0, 0) and axes["torso_roll"] == (0, 1, 0)
    assert all(axes[f"tail_{i}_pitch"] == (1, 0, 0) and axes[f"tail_{i}_yaw"] == (0, 0, 1) for i in range(1, n + 1))


def test_urdf_is_well_formed_and_lossless():
    # Floats are written with 17 significant digits, so lengths round-trip exactly.
    design = TailDesign.from_proportions([0.1234567, 0.7654321, 0.333])
    root = ET.fromstring(design_to_urdf(design))
    assert root.tag == "robot" and root.get("name") == "tailmorph_3link"
    boxes = [tuple(map(float, b.get("size").split())) for b in root.iter("box")]
    assert [b[1] for b in boxes[1:]] == list(design.lengths)
    assert design_to_urdf(TailDesign.uniform(2), name="a<b").count('name="a&lt;b"') == 1
