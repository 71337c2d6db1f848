"""Figures of targets and solutions. Every function takes ``ax=None`` and returns the axes.

A solution is a :class:`~tailmorph.trajopt.record.SolutionRecord` (what
:func:`tailmorph.campaign.load_solution` returns), a
:class:`~tailmorph.trajopt.solve.Solution` or the solve JSON
(``Solution.to_dict()``); it is drawn with the body plan and the limits it was
solved with (``record.body``, ``record.limits``) unless ``body``/``limits`` are
given.

Bodies are placed by Pinocchio (:class:`~tailmorph.dynamics.reference.PinocchioModel`,
built from the design's URDF): the torso box by the ``torso`` frame, the tail by
the frames of its joints and tip (:func:`frame_points`). The figures carry no
kinematics of their own; the tracked angles are ``q[:, TORSO_SELECT]``.
"""

from __future__ import annotations

import functools
import math

import matplotlib.pyplot as plt
import numpy as np
import pinocchio as pin

from ..dynamics.reference import PinocchioModel
from ..model.config import BodyPlan, Limits, TailDesign
from ..model.urdf import TORSO_SELECT
from ..targets import AXES
from ..trajopt.record import as_record

AXIS_COLOURS = {"roll": "#1b9e77", "pitch": "#d95f02", "yaw": "#7570b3"}


def _ax(ax, projection=None):
    if ax is not None:
        return ax
    fig = plt.figure(figsize=(6, 4))
    return fig.add_subplot(111, projection=projection)


def plot_targets(targets, axis: str = "roll", ax=None, n_points: int = 201):
    """All target trajectories of one axis (deg vs s)."""
    ax = _ax(ax)
    i = AXES.index(axis)
    t = np.linspace(0, targets[0].duration, n_points)
    for tgt in targets:
        ax.plot(t, np.degrees(tgt.angles(t)[:, i]), color=AXIS_COLOURS[axis], alpha=0.25, lw=0.8)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(f"target {axis} [deg]")
    ax.set_title(f"{axis}: {len(targets)} targets")
    return ax


@functools.lru_cache(maxsize=64)
def _model(design: TailDesign) -> PinocchioModel:
    return PinocchioModel.from_design(design)


def _design(lengths, body: BodyPlan) -> TailDesign:
    """The design drawn: ``lengths`` (m) on ``body`` (its tail length set to their sum: kinematics need no more)."""
    lengths = tuple(float(v) for v in lengths)
    try:
        return TailDesign(lengths, body)
    except ValueError:
        return TailDesign(lengths, body.with_tail_length(sum(lengths)))


def _placements(q, lengths, body: BodyPlan):
    """Pinocchio model and data with the frame placements (``data.oMf``) of configuration ``q`` (nq,)."""
    pm = _model(_design(lengths, body))
    data = pm.create_data()
    pin.framesForwardKinematics(pm.model, data, np.asarray(q, dtype=float))
    return pm, data


def frame_points(q, lengths, body: BodyPlan = BodyPlan()) -> np.ndarray:
    """(n+1, 3) world points, m: the frames of joints ``tail_1_pitch`` … ``tail_n_pitch`` and ``tail_tip``.

    ``q`` (3 + 2n,) in the URDF's joint order (torso yaw, pitch, roll, then pitch/yaw per link).
    """
    n = len(lengths)
    pm, data = _placements(q, lengths, body)
    names = [f"tail_{i}_pitch" for i in range(1, n + 1)] + ["tail_tip"]
    return np.array([data.oMf[pm.model.getFrameId(name)].translation for name in names])


def torso_rotation(q, lengths, body: BodyPlan = BodyPlan()) -> np.ndarray:
    """(3, 3) rotation of the ``torso`` frame (world ← torso) at configuration ``q``."""
    pm, data = _placements(q, lengths, body)
    return np.array(data.oMf[pm.model.getFrameId("torso")].rotation)


def torso_angles(rpy) -> np.ndarray:
    """The torso joints (yaw, pitch, roll) in q order for tracked angles ``rpy`` = (roll, pitch, yaw), via TORSO_SELECT."""
    q = np.zeros(3)
    for k, qi in enumerate(TORSO_SELECT):
        q[qi] = rpy[k]
    return q


def rotation_ypr(yaw: float, pitch: float, roll: float) -> np.ndarray:
    """Torso rotation for torso joint angles (yaw, pitch, roll) in q order: Pinocchio's ``torso`` frame."""
    q = np.zeros(TailDesign.uniform(1).nq)
    q[:3] = yaw, pitch, roll
    return torso_rotation(q, (BodyPlan().tail_length,))


def _box_edges(box, R, centre=np.zeros(3)):
    hx, hy, hz = np.asarray(box) / 2
    corners = np.array([[sx * hx, sy * hy, sz * hz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    pts = corners @ R.T + centre
    edges = []
    for a in range(8):
        for b in range(a + 1, 8):
            if np.sum(np.abs(corners[a] - corners[b]) > 1e-12) == 1:
                edges.append((pts[a], pts[b]))
    return edges


def draw_box(ax, box, R, colour="0.3", alpha=1.0, lw=1.0, ls="-"):
    for p, q in _box_edges(box, R):
        ax.plot(*zip(p, q), color=colour, alpha=alpha, lw=lw, ls=ls)


def tail_polyline(q: np.ndarray, lengths, body: BodyPlan = BodyPlan()) -> np.ndarray:
    """(n+1, 3) world points: attachment, tail joints 2…n, tip, for configuration ``q`` (nq,): :func:`frame_points`."""
    return frame_points(q, lengths, body)


def _setup_3d(ax, extent=1.6):
    ax.set_xlim(-extent, extent)
    ax.set_ylim(-extent, extent)
    ax.set_zlim(-extent, extent)
    ticks = [-round(extent * 0.6, 1), 0.0, round(extent * 0.6, 1)]
    ax.set_xticks(ticks)
    ax.set_yticks(ticks)
    ax.set_zticks(ticks)
    ax.set_xlabel("X [m]")
    ax.set_ylabel("Y [m]")
    ax.set_zlabel("Z [m]")
    try:
        ax.set_box_aspect((1, 1, 1))
    except AttributeError:  # pragma: no cover
        pass


def plot_pose(q, lengths, target_rpy=None, body: BodyPlan = BodyPlan(), ax=None, colour="C0", alpha=1.0, label=None):
    """3D picture of torso box and tail at configuration ``q``; optional target torso as a dashed ghost."""
    ax = _ax(ax, projection="3d")
    draw_box(ax, body.torso_box, torso_rotation(q, lengths, body), colour=colour, alpha=alpha)
    pts = frame_points(q, lengths, body)
    ax.plot(pts[:, 0], pts[:, 1], pts[:, 2], "-o", color=colour, alpha=alpha, ms=3, lw=2, label=label)
    if target_rpy is not None:
        draw_box(ax, body.torso_box, rotation_ypr(*torso_angles(target_rpy)), colour="0.6", alpha=0.6, ls="--")
    _setup_3d(ax)
    return ax


def plot_target_poses(target, times=(0.0, 0.25, 0.5), body: BodyPlan = BodyPlan(), ax=None):
    """The target torso orientation at a few instants (boxes, coloured by time)."""
    ax = _ax(ax, projection="3d")
    cmap = plt.get_cmap("viridis")
    for k, t in enumerate(times):
        colour = cmap(k / max(1, len(times) - 1))
        draw_box(ax, body.torso_box, rotation_ypr(*torso_angles(target.angles([t])[0])), colour=colour)
        ax.plot([], [], color=colour, label=f"t = {t:.2f} s")
    ax.legend(loc="upper left", fontsize=8)
    _setup_3d(ax, 0.8)
    ax.set_title(f"target {target.target_id}: torso orientation")
    return ax


def plot_motion_snapshots(sol, n_snapshots: int = 5, body: BodyPlan | None = None, ax=None):
    """Overlay of the body at evenly spaced instants (earlier = lighter), target torso dashed at the end.

    ``body``: default the record's own body plan (``record.body``).
    """
    ax = _ax(ax, projection="3d")
    sol = as_record(sol)
    body = body or sol.body
    t, q = sol.t, sol.q
    idx = np.linspace(0, len(t) - 1, n_snapshots).round().astype(int)
    cmap = plt.get_cmap("plasma")
    for k, i in enumerate(idx):
        colour = cmap(0.15 + 0.7 * k / max(1, n_snapshots - 1))
        plot_pose(q[i], sol.lengths, None, body, ax=ax, colour=colour, alpha=0.35 + 0.65 * k / max(1, n_snapshots - 1), label=f"t = {t[i]:.2f} s")
    plot_pose(q[idx[-1]], sol.lengths, sol.target[idx[-1]], body, ax=ax, colour=cmap(0.85))
    ax.legend(loc="upper left", fontsize=7)
    return ax


def plot_tracking(sol, ax=None):
    """Torso roll, pitch, yaw (solid) against the target (dashed), deg vs s."""
    ax = _ax(ax)
    sol = as_record(sol)
    t, q, tgt = sol.t, sol.q, sol.target
    for k, (axis, qi) in enumerate(zip(AXES, TORSO_SELECT)):
        ax.plot(t, np.degrees(q[:, qi]), color=AXIS_COLOURS[axis], label=f"{axis}")
        ax.plot(t, np.degrees(tgt[:, k]), color=AXIS_COLOURS[axis], ls="--", lw=1)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("torso angle [deg] (dashed: target)")
    ax.legend(fontsize=8)
    return ax


def plot_constraint_activity(sol, limits: Limits | None = None, axes=None):
    """Four panels: tail joint angles, velocities, torques (per DOF) and total effort uᵀu over time, with limits.

    ``limits``: default the limits the record was solved under (``record.limits``).
    ``axes``: sequence of 4 axes or None (a new 2×2 figure). Returns the axes array.
    """
    sol = as_record(sol)
    limits = limits or sol.limits
    if axes is None:
        fig, axes = plt.subplots(2, 2, figsize=(10, 6), sharex=True, constrained_layout=True)
    axes = np.asarray(axes).ravel()
    t, q, v, u = sol.t, sol.q, sol.v, sol.u
    n = u.shape[1] // 2
    cmap = plt.get_cmap("viridis")
    panels = [
        (np.degrees(q[:, 3:]), math.degrees(limits.joint_range), "tail joint angle [deg]"),
        (np.degrees(v[:, 3:]), math.degrees(limits.joint_velocity), "tail joint velocity [deg/s]"),
        (u, limits.torque, "tail joint torque [N·m]"),
    ]
    for ax, (data, bound, label) in zip(axes[:3], panels):
        for j in range(data.shape[1]):
            ax.plot(t, data[:, j], color=cmap(j / max(1, data.shape[1] - 1)), lw=0.9, ls="-" if j % 2 == 0 else "--")
        ax.axhline(bound, color="k", lw=1, ls=":")
        ax.axhline(-bound, color="k", lw=1, ls=":")
        ax.set_ylabel(label)
    axes[3].plot(t, (u * u).sum(axis=1), color="C3")
    axes[3].axhline(limits.total_effort, color="k", lw=1, ls=":")
    axes[3].set_ylabel("total effort uᵀu [(N·m)²]")
    for ax in axes[2:]:
        ax.set_xlabel("time [s]")
    axes[0].set_title(f"{n} links: solid = pitch, dashed = yaw; dotted = limits", fontsize=9)
    return axes


def plot_lengths(lengths_by_n: dict, ax=None, palette=None):
    """Optimised link lengths from base to tip for each n (``{n: [(target, lengths), ...]}`` or {n: array (targets, n)})."""
    ax = _ax(ax)
    for n, arr in sorted(lengths_by_n.items()):
        arr = np.atleast_2d(np.asarray(arr, float))
        colour = palette[n] if palette is not None else None
        x = np.arange(1, arr.shape[1] + 1)
        for row in arr:
            ax.plot(x, row, color=colour, alpha=0.2, lw=0.8)
        ax.plot(x, arr.mean(axis=0), "-o", color=colour, lw=2, label=f"n = {n}")
    ax.set_xlabel("link (1 = base)")
    ax.set_ylabel("optimised length [m]")
    from matplotlib.ticker import MaxNLocator

    ax.xaxis.set_major_locator(MaxNLocator(integer=True, min_n_ticks=1))
    ax.legend(fontsize=8)
    ax.figure.tight_layout()
    return ax

