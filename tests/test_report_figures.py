"""The report figures draw what Pinocchio computes, track q[:, TORSO_SELECT], and count on integer axes."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pinocchio as pin  # noqa: E402
import pytest  # noqa: E402

from tailmorph.dynamics.reference import PinocchioModel  # noqa: E402
from tailmorph.model.config import BodyPlan, TailDesign  # noqa: E402
from tailmorph.model.urdf import TORSO_SELECT, design_to_urdf  # noqa: E402
from tailmorph.reports import figures  # noqa: E402
from tailmorph.specimens import plot_metric_by_group, plot_profiles  # noqa: E402
from tailmorph.targets import AXES  # noqa: E402
from tailmorph.trajopt.options import SolverOptions  # noqa: E402
from tailmorph.trajopt.problem import Grid, default_problem  # noqa: E402
from tailmorph.trajopt.solve import solve  # noqa: E402

BODY = BodyPlan(torso_box=(0.3, 0.8, 0.25), tail_attachment=(0.02, -0.4, 0.03))
DESIGN = TailDesign.from_proportions([0.5, 0.3, 0.2, 0.45], body=BODY)


def _random_q(seed: int = 7) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-1.2, 1.2, DESIGN.nq)


def _reference_points(q):
    """Joint placements of an independently built model: tail_i_pitch joints (oMi) and the tip frame."""
    model = pin.buildModelFromXML(design_to_urdf(DESIGN))
    data = model.createData()
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    joints = [data.oMi[model.getJointId(f"tail_{i}_pitch")].translation for i in range(1, DESIGN.n_links + 1)]
    tip = data.oMf[model.getFrameId("tail_tip")].translation
    torso = data.oMi[model.getJointId("torso_roll")].rotation
    return np.array([*joints, tip]), np.array(torso)


def test_drawn_tail_is_pinocchio_frame_placements_for_a_random_q():
    q = _random_q()
    points, torso = _reference_points(q)
    ax = figures.plot_pose(q, DESIGN.lengths, body=BODY)
    tail_lines = [ln for ln in ax.lines if len(ln.get_data_3d()[0]) == DESIGN.n_links + 1]
    assert len(tail_lines) == 1
    drawn = np.column_stack(tail_lines[0].get_data_3d())
    np.testing.assert_allclose(drawn, points, atol=1e-12)
    # The polyline's segments are the links (a fact of the model, not of Pinocchio).
    np.testing.assert_allclose(np.linalg.norm(np.diff(drawn, axis=0), axis=1), DESIGN.lengths, rtol=1e-12)
    # Its end is the tip of the dynamics' reference model, its start the attachment rotated with the torso.
    pm = PinocchioModel.from_design(DESIGN)
    tip, _ = pm.tip(pm.create_data(), q, np.zeros(DESIGN.nq))
    np.testing.assert_allclose(drawn[-1], tip, atol=1e-12)
    np.testing.assert_allclose(drawn[0], torso @ np.asarray(BODY.tail_attachment), atol=1e-12)
    plt.close(ax.figure)


def test_torso_box_is_drawn_with_pinocchios_torso_rotation():
    q = _random_q(11)
    _, torso = _reference_points(q)
    np.testing.assert_allclose(figures.torso_rotation(q, DESIGN.lengths, BODY), torso, atol=1e-12)
    np.testing.assert_allclose(figures.rotation_ypr(*q[:3]), torso, atol=1e-12)
    ax = figures.plot_pose(q, DESIGN.lengths, body=BODY)
    edges = [np.column_stack(ln.get_data_3d()) for ln in ax.lines if len(ln.get_data_3d()[0]) == 2]
    corners = {tuple(np.round(p, 9)) for e in edges for p in e}
    half = np.asarray(BODY.torso_box) / 2
    expected = {tuple(np.round(torso @ (half * np.array(s)), 9)) for s in np.ndindex(2, 2, 2) for s in [np.array(s) * 2 - 1]}
    assert corners == expected
    plt.close(ax.figure)


def test_target_ghost_and_tracking_use_torso_select():
    rpy = np.array([0.3, -0.2, 0.5])  # (roll, pitch, yaw) as targets give them
    q = figures.torso_angles(rpy)
    assert [q[i] for i in TORSO_SELECT] == list(rpy)
    # A real (coarse) solve: the tracked angles drawn are q[:, TORSO_SELECT], in AXES order, against the target.
    problem = default_problem(1, 0, starts=("zero",), grid=Grid(dt=0.05, duration=0.5),
                              solver=SolverOptions.flat(validation_tol=1.0, momentum_tol=1.0))
    rec = solve(problem)
    ax = figures.plot_tracking(rec)
    solid = [ln for ln in ax.lines if ln.get_linestyle() == "-"]
    dashed = [ln for ln in ax.lines if ln.get_linestyle() == "--"]
    assert [ln.get_label() for ln in solid] == list(AXES)
    for k, (ln, target) in enumerate(zip(solid, dashed)):
        np.testing.assert_allclose(ln.get_ydata(), np.degrees(rec.q[:, TORSO_SELECT[k]]))
        np.testing.assert_allclose(target.get_ydata(), np.degrees(rec.target[:, k]))
    plt.close(ax.figure)


def test_lengths_that_do_not_match_the_body_are_still_drawn():
    q = np.zeros(3 + 2 * 2)
    pts = figures.tail_polyline(q, (0.4, 0.3))  # default body has a 1.5 m tail
    np.testing.assert_allclose(np.linalg.norm(np.diff(pts, axis=0), axis=1), (0.4, 0.3))


def _tick_values(axis):
    lo, hi = axis.get_view_interval()
    return [v for v in axis.get_majorticklocs() if lo - 1e-9 <= v <= hi + 1e-9]


@pytest.mark.parametrize("values", [[22, 22, 22], [19, 20, 20, 21], [16, 33, 24]])
def test_vertebral_count_axis_has_integer_ticks(values):
    metrics = pd.DataFrame({"group": ["inertial_manoeuvrer", "non_specialist"] * 2,
                            "n_vertebrae": (values * 2)[:4], "source": "x"})
    ax = plot_metric_by_group(metrics, "n_vertebrae")
    ticks = _tick_values(ax.yaxis)
    assert ticks and all(float(v).is_integer() for v in ticks), ticks
    plt.close(ax.figure)


def test_vertebra_number_axis_and_link_axis_have_integer_ticks():
    rows = [dict(specimen=s, species="sp", group=g, vertebra=v, length_mm=1.0 + 0.1 * v, source="x")
            for s, g in (("A", "inertial_manoeuvrer"), ("B", "non_specialist")) for v in (1, 2)]
    ax = plot_profiles(pd.DataFrame(rows), x="vertebra")
    assert all(float(v).is_integer() for v in _tick_values(ax.xaxis))
    plt.close(ax.figure)
    ax = figures.plot_lengths({2: np.array([[0.8, 0.7], [0.9, 0.6]])})
    ticks = _tick_values(ax.xaxis)
    assert ticks and all(float(v).is_integer() for v in ticks), ticks
    plt.close(ax.figure)
